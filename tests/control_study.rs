//! The control study end to end: its rows are the core's own runs, bit for bit, whatever the
//! thread count; the Pareto front and the aggregates are right on hand-made numbers; the report
//! names the winners the rows give.

use suspension::control::SemiActive;
use suspension::control_study::{
    aggregate, candidates, mean_std, pareto_front, report, run_columns, run_control_study,
    run_rows, CandidateKind, ControlStudyOptions, ControlStudyResults, RunRow,
};
use suspension::lift_off::{simulate_with_contact, TireContact};
use suspension::metrics::{ride_metrics, RideMetrics, RideSummary};
use suspension::road::{GridSampled, IsoClass, IsoRoad};
use suspension::{
    c1_for_openings, ChangingStiffnessModel, DamperControl, ParameterSet, PassiveModel,
    QuarterCarModel, RunOptions,
};

fn small() -> ControlStudyOptions {
    ControlStudyOptions {
        classes: vec![IsoClass::C],
        speeds: vec![20.0],
        seeds: vec![7],
        duration: 4.0,
        dt: 1e-3,
    }
}

/// The ride metrics of `model` over `road` on the slack tyre, straight from the core.
fn slack_run<M: QuarterCarModel<N> + Clone, const N: usize>(
    model: &M,
    road: &GridSampled,
    run: &RunOptions,
    control: DamperControl,
) -> RideMetrics {
    let t = simulate_with_contact(model, road, run, control, TireContact::Slack).unwrap();
    ride_metrics(&t, model.static_tire_load()).unwrap()
}

/// Parses a `{:e}` field back to the same f64.
fn num(s: &str) -> f64 {
    s.parse()
        .unwrap_or_else(|_| panic!("`{s}` is not a number"))
}

#[test]
fn small_study_rows_equal_direct_runs_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let params = ParameterSet::default();
    let opts = small();
    let r = run_control_study(&params, &opts, dir.path()).unwrap();
    for f in ["runs.csv", "aggregate.csv", "pareto_20mps.svg", "report.md"] {
        let len = std::fs::metadata(dir.path().join(f)).map_or(0, |m| m.len());
        assert!(len > 100, "{f}: {len} bytes");
    }
    let text = std::fs::read_to_string(dir.path().join("runs.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), run_columns().join(","));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // Every candidate once: 5 Table 2 settings, 2 passive cars, the controllers.
    assert_eq!(rows.len(), candidates(&params).len());
    assert_eq!(rows.len(), r.rows.len());

    // The independent recomputation: the road, the cars and the runs built here from the
    // public pieces, not through the study.
    let iso = IsoRoad::new(IsoClass::C, 20.0, 7).unwrap();
    let run = RunOptions {
        t_end: 4.0,
        dt: 1e-3,
        ..Default::default()
    };
    let road = GridSampled::new(&iso, 1e-3, 4000 + 2).unwrap();
    let cs = ChangingStiffnessModel::new(params.changing_stiffness);
    let mut checked = 0;
    for row in &rows {
        let (label, kind) = (row[0], row[1]);
        assert_eq!((row[2], row[3], row[4]), ("C", "20", "7"), "{row:?}");
        let metrics = if let Some(n) = label.strip_prefix("cs-") {
            assert_eq!(kind, "fixed");
            let model = cs.with_damper(c1_for_openings(n.parse().unwrap()).unwrap());
            slack_run(&model, &road, &run, DamperControl::Fixed)
        } else if let Some(spring) = label.strip_prefix("passive-") {
            assert_eq!(kind, "passive");
            let mut p = params.passive;
            p.ks = match spring {
                "k1" => params.changing_stiffness.k1,
                "k1+k2" => params.changing_stiffness.k1 + params.changing_stiffness.k2,
                other => panic!("unknown passive car {other}"),
            };
            let model = PassiveModel::new(p);
            slack_run(&model, &road, &run, DamperControl::Fixed)
        } else {
            assert_eq!(kind, "controller", "{label}");
            // The documented default tuning: 2000 N·s/m gains, hybrid α = 0.5, Table 2 bounds.
            let c = match label {
                "skyhook-on-off" => SemiActive::skyhook_on_off(),
                "skyhook" => SemiActive::skyhook(2000.0).unwrap(),
                "groundhook" => SemiActive::groundhook(2000.0).unwrap(),
                "hybrid" => SemiActive::hybrid(2000.0, 0.5).unwrap(),
                "add" => SemiActive::add(),
                other => panic!("unknown controller {other}"),
            };
            assert_eq!(c.bounds(), (330.0, 2239.2128));
            slack_run(&cs, &road, &run, DamperControl::Controller(c))
        };
        let want = [
            metrics.wk_rms,
            metrics.vdv,
            metrics.tire_load_ratio,
            metrics.travel_rms,
            metrics.travel_peak,
            metrics.airborne_fraction,
        ];
        for (k, w) in want.iter().enumerate() {
            let got = num(row[5 + k]);
            assert_eq!(
                got.to_bits(),
                w.to_bits(),
                "{label} {}: {got} vs {w}",
                run_columns()[5 + k]
            );
        }
        checked += 1;
    }
    assert_eq!(
        checked, 12,
        "five Table 2 settings, two passive cars, five controllers"
    );
    // Class C at 20 m/s lifts the CS wheel (FIELD-NOTES): the slack tyre is in use.
    assert!(rows.iter().any(|r| num(r[10]) > 0.0));

    // The report's comfort winner is the row with the least Wk RMS (one seed: mean = row).
    let least = r
        .rows
        .iter()
        .min_by(|a, b| a.figures.wk_rms.total_cmp(&b.figures.wk_rms))
        .unwrap();
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    let winners = report
        .lines()
        .find(|l| l.starts_with("| C | 20 |"))
        .expect("winners row");
    // Columns: class, speed, seeds, best comfort, …
    let comfort = winners.split('|').nth(4).unwrap();
    assert!(
        comfort.contains(&format!("`{}`", least.configuration)),
        "{winners} / least {}",
        least.configuration
    );
    let svg = std::fs::read_to_string(dir.path().join("pareto_20mps.svg")).unwrap();
    assert!(svg.contains("class C") && svg.contains("cs-10") && svg.contains("passive-k1"));
}

#[test]
fn rows_do_not_depend_on_the_thread_count() {
    let params = ParameterSet::default();
    let cands = candidates(&params);
    let opts = ControlStudyOptions {
        classes: vec![IsoClass::B, IsoClass::D],
        speeds: vec![10.0, 30.0],
        seeds: vec![1, 2],
        duration: 1.5,
        dt: 1e-3,
    };
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let one = pool(1).install(|| run_rows(&cands, &opts)).unwrap();
    let many = pool(4).install(|| run_rows(&cands, &opts)).unwrap();
    let default = run_rows(&cands, &opts).unwrap();
    assert_eq!(one.len(), cands.len() * 8);
    let bits = |rows: &[RunRow]| -> Vec<(String, u64, Vec<u64>)> {
        rows.iter()
            .map(|r| {
                (
                    r.configuration.clone(),
                    r.seed,
                    r.metrics().iter().map(|v| v.to_bits()).collect(),
                )
            })
            .collect()
    };
    assert_eq!(bits(&one), bits(&many));
    assert_eq!(bits(&one), bits(&default));
    // In the documented order: class, speed, seed, candidate.
    assert_eq!(one[0].class, IsoClass::B);
    assert_eq!(one[cands.len()].seed, 2);
    assert_eq!(one.last().unwrap().class, IsoClass::D);
    assert_eq!(one.last().unwrap().speed, 30.0);
}

#[test]
fn pareto_front_on_hand_made_points() {
    let pts = [
        (1.0, 5.0),      // 0: front (least a)
        (2.0, 3.0),      // 1: front
        (3.0, 4.0),      // 2: dominated by 1
        (4.0, 1.0),      // 3: front (least b)
        (2.0, 3.0),      // 4: equal to 1, kept
        (f64::NAN, 0.0), // 5: NaN: never on the front, dominates nothing
        (5.0, 5.0),      // 6: dominated
        (1.0, 6.0),      // 7: same a as 0, worse b: dominated
        (4.5, 1.0),      // 8: same b as 3, worse a: dominated
    ];
    assert_eq!(pareto_front(&pts), vec![0, 1, 3, 4]);
    assert_eq!(pareto_front(&[]), Vec::<usize>::new());
    assert_eq!(pareto_front(&[(3.0, 3.0)]), vec![0]);
    // A single point that beats all others is the whole front.
    assert_eq!(pareto_front(&[(2.0, 2.0), (1.0, 1.0), (1.0, 3.0)]), vec![1]);
}

#[test]
fn aggregates_are_mean_and_sample_spread_over_seeds() {
    let (m, s) = mean_std(&[1.0, 2.0, 3.0, 6.0]);
    assert_eq!(m, 3.0);
    // Σ(x − 3)² = 4 + 1 + 0 + 9 = 14, over n − 1 = 3.
    assert!((s - (14.0f64 / 3.0).sqrt()).abs() < 1e-15, "{s}");
    assert_eq!(mean_std(&[4.0]), (4.0, 0.0));
    let row = |seed: u64, wk: f64| RunRow {
        configuration: "cs-2".into(),
        kind: CandidateKind::Fixed,
        class: IsoClass::A,
        speed: 10.0,
        seed,
        figures: RideSummary {
            wk_rms: wk,
            vdv: 1.0,
            tire_load_ratio: 0.5,
            travel_rms: 0.01,
            travel_peak: 0.02,
            airborne_fraction: 0.0,
            lift_off: false,
        },
    };
    let mut other = row(1, 9.0);
    other.speed = 20.0;
    let aggs = aggregate(&[row(1, 1.0), other, row(2, 3.0)]);
    assert_eq!(aggs.len(), 2);
    assert_eq!((aggs[0].speed, aggs[0].seeds), (10.0, 2));
    assert_eq!(aggs[0].mean[0], 2.0);
    assert!((aggs[0].std[0] - 2f64.sqrt()).abs() < 1e-15);
    assert_eq!(
        (aggs[1].speed, aggs[1].seeds, aggs[1].std[0]),
        (20.0, 1, 0.0)
    );
    // In aggregate.csv a single seed's spread is an empty cell (no sample s.d.), two seeds'
    // the number: `wk_rms_std` is the sixth column.
    let csv = suspension::control_study::aggregate_csv(&aggs);
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows[0][6].parse::<f64>().unwrap(), aggs[0].std[0], "{csv}");
    assert_eq!(rows[1][6], "", "{csv}");
    assert_eq!(rows[1][5].parse::<f64>().unwrap(), 9.0, "{csv}");
    assert!(
        rows[1][6..].iter().step_by(2).all(|c| c.is_empty()),
        "{csv}"
    );
}

/// A hand-made row of the control study (only Wk RMS and the tyre load ratio matter here).
fn hand_row(configuration: &str, kind: CandidateKind, seed: u64, wk: f64, load: f64) -> RunRow {
    RunRow {
        configuration: configuration.into(),
        kind,
        class: IsoClass::C,
        speed: 20.0,
        seed,
        figures: RideSummary {
            wk_rms: wk,
            vdv: 1.0,
            tire_load_ratio: load,
            travel_rms: 0.01,
            travel_peak: 0.02,
            airborne_fraction: 0.0,
            lift_off: false,
        },
    }
}

/// The study's results on hand-made rows (not through the simulation path).
fn hand_results(rows: Vec<RunRow>) -> ControlStudyResults {
    let mut candidates: Vec<(String, CandidateKind)> = Vec::new();
    let mut seeds: Vec<u64> = Vec::new();
    for r in &rows {
        if !candidates.iter().any(|c| c.0 == r.configuration) {
            candidates.push((r.configuration.clone(), r.kind));
        }
        if !seeds.contains(&r.seed) {
            seeds.push(r.seed);
        }
    }
    ControlStudyResults {
        options: ControlStudyOptions {
            classes: vec![IsoClass::C],
            speeds: vec![20.0],
            seeds,
            duration: 4.0,
            dt: 1e-3,
        },
        candidates,
        aggregates: aggregate(&rows),
        rows,
    }
}

/// The one-line verdict of the report's only cell.
fn verdict_line(report: &str) -> &str {
    report
        .lines()
        .find(|l| l.starts_with("- class C at 20 m/s"))
        .unwrap_or_else(|| panic!("no verdict line in\n{report}"))
}

#[test]
fn report_verdict_compares_with_every_other_candidate() {
    use CandidateKind::{Controller, Fixed, Passive};
    // The controller beats the best fixed setting on road holding, the passive car beats it.
    let mut rows = Vec::new();
    for (seed, d) in [(1, 0.0), (2, 0.02)] {
        rows.push(hand_row("cs-10", Fixed, seed, 1.0 + d, 0.60 + d));
        rows.push(hand_row("passive-k1+k2", Passive, seed, 1.2 + d, 0.40 + d));
        rows.push(hand_row("skyhook", Controller, seed, 0.9 + d, 0.50 + d));
    }
    let text = report(&hand_results(rows));
    let line = verdict_line(&text);
    assert!(
        line.contains("road holding: passive `passive-k1+k2` wins"),
        "{line}"
    );
    // Comfort: 1 − 0.91/1.01 = 9.9 %, against the best other candidate, the fixed cs-10.
    assert!(
        line.contains("comfort: controller `skyhook` wins, 9.9 % better than the best other candidate, fixed `cs-10`"),
        "{line}"
    );
    // Road holding: 1 − 0.51/0.41 = −24.4 %.
    assert!(line.contains("(`skyhook`) is 24.4 % worse"), "{line}");
    assert!(!text.contains("NaN"), "{text}");
}

/// cs-2 on seeds 1–3 (Wk RMS 2, 3, 100), `add` on seeds 1 and 2 only (1, 4.2), as when a run
/// fails; the same tyre load everywhere.
fn missing_run_rows() -> Vec<RunRow> {
    use CandidateKind::{Controller, Fixed};
    vec![
        hand_row("cs-2", Fixed, 1, 2.0, 0.5),
        hand_row("cs-2", Fixed, 2, 3.0, 0.5),
        hand_row("cs-2", Fixed, 3, 100.0, 0.5),
        hand_row("add", Controller, 1, 1.0, 0.5),
        hand_row("add", Controller, 2, 4.2, 0.5),
    ]
}

#[test]
fn report_picks_winner_and_gain_on_one_paired_basis() {
    // Shared seeds 1 and 2: controller mean 2.6, fixed mean 2.5, so the fixed setting wins
    // (the controller is 1 − 2.6/2.5 = −4.0 %) although the mean of the per-seed gains,
    // (0.5 − 0.4)/2 = +5 %, is positive; cs-2's seed 3 (no controller run on it) is left
    // out of the comparison (with it cs-2's mean would be 35).
    let rows = missing_run_rows();
    let text = report(&hand_results(rows));
    let line = verdict_line(&text);
    assert!(
        line.contains("comfort: fixed `cs-2` wins (best of every fixed setting and passive car), the best controller (`add`) is 4.0 % worse"),
        "{line}"
    );
    // The winners table names the same winner, on the 2 shared seeds.
    assert!(
        text.contains("| C | 20 | 2 | `cs-2` 2.5000 ± 0.7071 |"),
        "{text}"
    );
    assert!(text.contains("-4.0 % (seeds -40.0 … +50.0 %)"), "{text}");
}

#[test]
fn report_says_one_seed_and_no_paired_seeds() {
    use CandidateKind::{Controller, Fixed};
    let one = report(&hand_results(vec![
        hand_row("cs-2", Fixed, 4, 2.0, 0.5),
        hand_row("skyhook", Controller, 4, 1.0, 0.6),
    ]));
    assert!(
        one.contains("`skyhook` 1.0000 (1 seed, no spread)"),
        "{one}"
    );
    assert!(!one.contains("± 0.0000"), "{one}");
    assert!(one.contains("+50.0 % (1 seed)"), "{one}");
    let none = report(&hand_results(vec![
        hand_row("cs-2", Fixed, 1, 2.0, 0.5),
        hand_row("skyhook", Controller, 2, 1.0, 0.6),
    ]));
    assert!(
        verdict_line(&none)
            .contains("no paired seeds (the candidates share no road seed), no verdict"),
        "{none}"
    );
    assert!(!none.contains("NaN") && !none.contains("inf"), "{none}");
}

/// `--seeds`: a count N is seeds 1 … N (its meaning before lists existed), text with `..` or
/// `,` a list read by the sweep's parser; bad text is refused naming the option.
#[test]
fn seeds_are_a_count_or_a_list() {
    let p = |t: &str| ControlStudyOptions::parse_seeds("--seeds", t);
    assert_eq!(p("3").unwrap(), vec![1, 2, 3]);
    assert_eq!(p("1").unwrap(), vec![1]);
    assert_eq!(p("1..3,7").unwrap(), vec![1, 2, 3, 7]);
    assert_eq!(p("1,5").unwrap(), vec![1, 5]);
    assert_eq!(p("4..4").unwrap(), vec![4]);
    assert_eq!(
        p("1..3").unwrap(),
        suspension::sweep::parse_integers("--seeds", "1..3").unwrap()
    );
    for bad in ["0", "1001", "-1", "x", "", "1,", "3..1", "1e9"] {
        let e = p(bad).unwrap_err();
        assert!(e.starts_with("--seeds: "), "{bad}: {e}");
    }
    // A list that repeats a seed is refused by the options' check, before any work.
    let o = ControlStudyOptions {
        seeds: p("1..3,2").unwrap(),
        ..small()
    };
    let e = o.check(1).unwrap_err();
    assert!(e.contains("--seeds: seed 2 is given twice"), "{e}");
}

/// The command line takes the sweep's spellings (`--class`, `--speed`, `--t-end`) and a
/// seed list, and its help prints the core's bounds (Table 2's c1 range, the damping domain).
#[test]
fn the_command_takes_the_sweeps_spellings() {
    use std::process::Command;
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str], name: &str| {
        let out = dir.path().join(name);
        let mut all = vec!["control-study"];
        all.extend_from_slice(args);
        all.extend(["--out", out.to_str().unwrap()]);
        let o = Command::new(env!("CARGO_BIN_EXE_suspension"))
            .args(&all)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{all:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        std::fs::read_to_string(out.join("runs.csv")).unwrap()
    };
    let a = run(
        &[
            "--classes",
            "B",
            "--speeds",
            "15",
            "--duration",
            "0.2",
            "--seeds",
            "2,5",
        ],
        "a",
    );
    let b = run(
        &[
            "--class", "B", "--speed", "15", "--t-end", "0.2", "--seeds", "2,5",
        ],
        "b",
    );
    assert_eq!(a, b);
    let seeds: Vec<&str> = a
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(4).unwrap())
        .collect();
    assert!(seeds.iter().all(|s| *s == "2" || *s == "5"), "{seeds:?}");
    assert_eq!(seeds.len(), 2 * candidates(&ParameterSet::default()).len());
    let help = Command::new(env!("CARGO_BIN_EXE_suspension"))
        .args(["simulate", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&help.stdout);
    for want in [
        format!("Table 2's smallest c1, {}", suspension::control::C1_MIN),
        format!("Table 2's largest c1, {}", suspension::control::C1_MAX),
        format!("0 … {:e}", suspension::domain::Quantity::Damping.bounds().1),
    ] {
        assert!(help.contains(&want), "no `{want}` in\n{help}");
    }
}

/// The Pareto figure and the report on one basis: with a run missing (cs-2 ran seed 3, the
/// controller did not, as when a run fails), the all-seed means would put `add` alone on the
/// front (cs-2's mean Wk RMS 35 with seed 3's 100), the paired means over seeds 1 and 2 put
/// cs-2 (2.5 against 2.6, same tyre load) alone on it. The figure's panel holds the paired
/// means and the report's front. Tolerance: none (the same means, compared bit for bit).
#[test]
fn pareto_figure_and_report_use_the_same_paired_basis() {
    use suspension::control_study::{pareto_panels, PairedCell};
    use CandidateKind::{Controller, Fixed};
    let rows = missing_run_rows();
    let r = hand_results(rows);
    // The all-seed basis would name the other front.
    let all_seed: Vec<(f64, f64)> = r
        .aggregates
        .iter()
        .map(|a| (a.tire_load_ratio(), a.wk_rms()))
        .collect();
    assert_eq!(pareto_front(&all_seed), vec![1], "{all_seed:?}");
    let panels = pareto_panels(&r, 20.0);
    assert_eq!(panels.len(), 1);
    let p = &panels[0];
    assert_eq!(p.title, "class C (2 seeds)");
    let pc = PairedCell::of(&r, IsoClass::C, 20.0);
    for (pt, c) in p.points.iter().zip(&pc.candidates) {
        assert_eq!((pt.x, pt.y), (c.mean[2], c.mean[0]), "{}", c.configuration);
        assert_eq!((pt.x_spread, pt.y_spread), (c.std[2], c.std[0]));
    }
    assert_eq!(p.points[0].y, 2.5);
    assert_eq!(p.front, vec![0], "cs-2 alone");
    let text = report(&r);
    assert!(text.contains("| `cs-2` |"), "the front column: {text}");
    let winners = text.lines().find(|l| l.starts_with("| C | 20 |")).unwrap();
    assert!(winners.contains("| `cs-2` | "), "{winners}");
    // No paired seeds: an empty panel that says so.
    let none = hand_results(vec![
        hand_row("cs-2", Fixed, 1, 2.0, 0.5),
        hand_row("add", Controller, 2, 1.0, 0.6),
    ]);
    let p = &pareto_panels(&none, 20.0)[0];
    assert!(p.points.is_empty() && p.title.contains("no paired seeds"));
}
