//! Design sweeps (`suspension::sweep`): grid expansion order, rows against independent single
//! runs (`simulate_with_contact` + `ride_metrics` on the same road), bit for bit, whatever the
//! thread count; refused cases in their own rows; the CSV and the command line.
//!
//! Tolerance: none. A sweep row is the single run's figures computed by the same sequential
//! code on one thread, so every figure must have the same bits (measured: 0 differences).

use suspension::control::{ControllerSpec, LawKind};
use suspension::lift_off::{simulate_with_contact, TireContact};
use suspension::metrics::{ride_metrics, RideSummary};
use suspension::road::{GridSampled, IsoClass, IsoRoad};
use suspension::sweep::{
    parse_classes, parse_integers, parse_openings, parse_values, run_case, sweep_cases, write_csv,
    DamperSetting, SweepCase, SweepError, SweepGrid, SweepRow, MAX_SWEEP_CASES, SWEEP_COLUMNS,
};
use suspension::{
    c1_for_openings, ChangingStiffnessModel, ChangingStiffnessParams, DamperControl, RunOptions,
    SolverKind,
};

/// A short case (2 s) so that a test runs many.
fn short_case() -> SweepCase {
    SweepCase {
        t_end: 2.0,
        ..SweepCase::table_1()
    }
}

/// The cases the bit-for-bit tests run: different k2, m3, openings and c1, scales, classes,
/// speeds, seeds and both tyres; two of them share a road.
fn varied_cases() -> Vec<SweepCase> {
    let c = short_case();
    vec![
        c.clone(),
        SweepCase {
            k2: 20_000.0,
            m3: 0.5,
            damper: DamperSetting::Openings(10),
            ..c.clone()
        },
        SweepCase {
            damper: DamperSetting::C1(800.0),
            damper_scale: 1.7,
            class: IsoClass::D,
            speed: 12.5,
            seed: 9,
            ..c.clone()
        },
        SweepCase {
            class: IsoClass::A,
            speed: 30.0,
            seed: 3,
            slack_tire: false,
            dt: 5e-4,
            t_end: 1.0,
            ..c.clone()
        },
        SweepCase {
            k2: 80_000.0,
            damper: DamperSetting::Openings(6),
            damper_scale: 0.0,
            slack_tire: false,
            ..c.clone()
        },
        // Controllers: on the first case's road (shared), slack and bonded, one with
        // parameters, bounds and a rate limit.
        SweepCase {
            controller: Some(ControllerSpec::new(LawKind::Skyhook)),
            ..c.clone()
        },
        SweepCase {
            controller: Some(ControllerSpec {
                c_gnd: Some(3000.0),
                c1_min: Some(500.0),
                rate_limit: Some(2e5),
                ..ControllerSpec::new(LawKind::Groundhook)
            }),
            slack_tire: false,
            ..c
        },
    ]
}

/// The road of `case` tabulated on its run's grid (t = k·dt, k = 0…n + 1), and its run options,
/// built here as the case's documentation says.
fn road_and_run(case: &SweepCase) -> (GridSampled, RunOptions) {
    let n = (case.t_end / case.dt).round() as usize;
    let iso = IsoRoad::new(case.class, case.speed, case.seed).unwrap();
    let road = GridSampled::new(&iso, case.dt, n + 2).unwrap();
    let opts = RunOptions {
        t_end: case.t_end,
        dt: case.dt,
        solver: SolverKind::Exact,
    };
    (road, opts)
}

/// The figures of `case` computed here from the library's single-run API, without the sweep.
fn independent(case: &SweepCase) -> RowBits {
    let b = case.base;
    let mut p = ChangingStiffnessParams {
        m1: b.m1,
        m2: b.m2,
        k1: b.k1,
        k3: b.k3,
        c2: b.c2,
        ..Default::default()
    };
    p.k2 = case.k2;
    p.m3 = case.m3;
    p.c1 = match case.damper {
        DamperSetting::Openings(n) => c1_for_openings(n).unwrap(),
        DamperSetting::C1(c) => c,
    } * case.damper_scale;
    let (road, opts) = road_and_run(case);
    let contact = if case.slack_tire {
        TireContact::Slack
    } else {
        TireContact::Bonded
    };
    let model = ChangingStiffnessModel::new(p);
    // A controller case: the core's closed loop from the spec's controller.
    let control = match &case.controller {
        None => DamperControl::Fixed,
        Some(spec) => DamperControl::Controller(spec.build().unwrap()),
    };
    let traj = simulate_with_contact(&model, &road, &opts, control, contact).unwrap();
    let m = ride_metrics(&traj, p.static_tire_load()).unwrap();
    bits(&SweepRow {
        case: case.clone(),
        // The c1 column: the fixed c1, none under a controller (it sets c1 at every step).
        c1: case.controller.is_none().then_some(p.c1),
        metrics: RideSummary {
            wk_rms: m.wk_rms,
            vdv: m.vdv,
            tire_load_ratio: m.tire_load_ratio,
            travel_rms: m.travel_rms,
            travel_peak: m.travel_peak,
            airborne_fraction: m.airborne_fraction,
            lift_off: m.lift_off,
        },
    })
}

/// A row's c1, its six figures and lift-off, as bits.
type RowBits = (Option<u64>, [u64; 6], bool);

fn bits(r: &SweepRow) -> RowBits {
    let m = &r.metrics;
    (
        r.c1.map(f64::to_bits),
        [
            m.wk_rms,
            m.vdv,
            m.tire_load_ratio,
            m.travel_rms,
            m.travel_peak,
            m.airborne_fraction,
        ]
        .map(f64::to_bits),
        m.lift_off,
    )
}

fn all_bits(rows: &[Result<SweepRow, SweepError>]) -> Vec<Result<RowBits, String>> {
    rows.iter()
        .map(|r| r.as_ref().map(bits).map_err(|e| e.message.clone()))
        .collect()
}

#[test]
fn cases_and_rows_are_plain_data() {
    fn plain<T: Clone + Send + Sync + serde::Serialize + serde::de::DeserializeOwned>() {}
    plain::<SweepCase>();
    plain::<SweepRow>();
    plain::<SweepError>();
    plain::<SweepGrid>();
    // A case survives a trip through JSON (what another process receives), class as a letter.
    for c in varied_cases() {
        let text = serde_json::to_string(&c).unwrap();
        assert!(
            text.contains(&format!("\"class\":\"{:?}\"", c.class)),
            "{text}"
        );
        let back: SweepCase = serde_json::from_str(&text).unwrap();
        assert_eq!(back, c);
    }
    let e = serde_json::from_str::<SweepCase>(
        &serde_json::to_string(&short_case())
            .unwrap()
            .replace("\"C\"", "\"Q\""),
    )
    .unwrap_err();
    assert!(e.to_string().contains("class `Q`"), "{e}");
}

#[test]
fn rows_equal_independent_single_runs_bit_for_bit() {
    let cases = varied_cases();
    let rows = sweep_cases(&cases);
    assert_eq!(rows.len(), cases.len());
    for (case, row) in cases.iter().zip(&rows) {
        let row = row.as_ref().unwrap();
        assert_eq!(&row.case, case);
        let (c1, figures, lift_off) = independent(case);
        assert_eq!(bits(row), (c1, figures, lift_off), "{case:?}");
        assert_eq!(
            bits(&run_case(case).unwrap()),
            bits(row),
            "run_case {case:?}"
        );
    }
    // The compared figures are not all alike: the cases really differ (and the slack ones fly).
    let wk: Vec<f64> = rows
        .iter()
        .map(|r| r.as_ref().unwrap().metrics.wk_rms)
        .collect();
    for (i, a) in wk.iter().enumerate() {
        for b in &wk[i + 1..] {
            assert_ne!(a, b);
        }
    }
    let first = rows[0].as_ref().unwrap();
    assert!(first.metrics.airborne_fraction > 0.0, "{first:?}");
    assert_eq!(rows[3].as_ref().unwrap().metrics.airborne_fraction, 0.0);
}

#[test]
fn rows_do_not_depend_on_the_thread_count() {
    // Eleven cases, some sharing roads, so that two threads interleave their runs.
    let mut cases = varied_cases();
    for seed in 1..=6 {
        cases.push(SweepCase {
            seed: seed % 3,
            damper: DamperSetting::Openings(2 * (seed as u32 % 5) + 2),
            t_end: 1.0,
            ..short_case()
        });
    }
    let pool = |n: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let one = pool(1).install(|| sweep_cases(&cases));
    let two = pool(2).install(|| sweep_cases(&cases));
    let default = sweep_cases(&cases);
    assert!(one.iter().all(Result::is_ok));
    assert_eq!(all_bits(&one), all_bits(&two));
    assert_eq!(all_bits(&one), all_bits(&default));
    assert_eq!(one, default);
}

#[test]
fn grid_expands_in_the_documented_order() {
    let k2 = [30_000.0, 49_050.0];
    let m3 = [0.5, 1.0, 2.0];
    let damper = [DamperSetting::Openings(2), DamperSetting::C1(700.0)];
    let scale = [1.0, 0.5];
    let class = [IsoClass::B, IsoClass::C];
    let speed = [10.0, 20.0, 25.0];
    let seed = [7, 1];
    let grid = SweepGrid {
        k2: k2.to_vec(),
        m3: m3.to_vec(),
        damper: damper.to_vec(),
        damper_scale: scale.to_vec(),
        class: class.to_vec(),
        speed: speed.to_vec(),
        seed: seed.to_vec(),
        ..SweepGrid::of(&short_case())
    };
    let cases = grid.cases().unwrap();
    let n = 2 * 3 * 2 * 2 * 2 * 3 * 2;
    assert_eq!(grid.case_count().unwrap(), n);
    assert_eq!(cases.len(), n);
    // Mixed radix, the seed the fastest digit, k2 the slowest.
    for (i, c) in cases.iter().enumerate() {
        let mut r = i;
        let mut digit = |len: usize| {
            let d = r % len;
            r /= len;
            d
        };
        let (i_seed, i_speed, i_class, i_scale, i_damper, i_m3, i_k2) = (
            digit(2),
            digit(3),
            digit(2),
            digit(2),
            digit(2),
            digit(3),
            digit(2),
        );
        let want = SweepCase {
            k2: k2[i_k2],
            m3: m3[i_m3],
            damper: damper[i_damper],
            damper_scale: scale[i_scale],
            class: class[i_class],
            speed: speed[i_speed],
            seed: seed[i_seed],
            ..short_case()
        };
        assert_eq!(c, &want, "case {i}");
    }
}

#[test]
fn refused_cases_get_their_error_and_the_others_run() {
    let ok = short_case();
    let bad = [
        (
            SweepCase {
                k2: f64::NAN,
                ..ok.clone()
            },
            "k2: must be a finite number",
        ),
        (
            SweepCase {
                m3: 0.0,
                ..ok.clone()
            },
            "m3: must be positive",
        ),
        (
            SweepCase {
                damper: DamperSetting::Openings(3),
                ..ok.clone()
            },
            "openings: 3 orifice openings is not in Table 2",
        ),
        (
            SweepCase {
                damper_scale: -1.0,
                ..ok.clone()
            },
            "damper_scale: must be a finite number ≥ 0, got -1",
        ),
        (
            SweepCase {
                damper: DamperSetting::C1(1e6),
                damper_scale: 1.5,
                ..ok.clone()
            },
            "c1: 1.5e6 is outside [0, 1e6] N.s/m (damper_scale 1.5",
        ),
        (
            SweepCase {
                speed: 1e308,
                ..ok.clone()
            },
            "speed: 1e308 is outside",
        ),
        (
            SweepCase {
                t_end: 0.0,
                ..ok.clone()
            },
            "t_end: must be positive",
        ),
        (
            SweepCase {
                dt: f64::INFINITY,
                ..ok.clone()
            },
            "dt: must be a finite number",
        ),
        (
            SweepCase {
                t_end: 1e5,
                dt: 1e-3,
                ..ok.clone()
            },
            "more than the 1e7 a run may take",
        ),
    ];
    let mut cases = vec![ok.clone()];
    for (c, _) in &bad {
        cases.push(c.clone());
    }
    cases.push(SweepCase { seed: 5, ..ok });
    let rows = sweep_cases(&cases);
    for (i, (_, want)) in bad.iter().enumerate() {
        let e = rows[i + 1].as_ref().unwrap_err();
        assert!(
            e.message.contains(want),
            "case {}: {e} (wanted {want})",
            i + 1
        );
        assert_eq!(&run_case(&cases[i + 1]).unwrap_err(), e);
    }
    for i in [0, cases.len() - 1] {
        assert_eq!(
            bits(rows[i].as_ref().unwrap()),
            bits(&run_case(&cases[i]).unwrap())
        );
    }
}

#[test]
fn oversized_sweeps_are_refused_before_any_work() {
    let grid = SweepGrid {
        seed: (0..MAX_SWEEP_CASES as u64 + 1).collect(),
        ..SweepGrid::of(&short_case())
    };
    let e = grid.cases().unwrap_err();
    assert!(
        e.message.contains("100001 cases, more than the 100000"),
        "{e}"
    );
    // 1,000 runs of 2,000,000 steps: 2e9 steps.
    let grid = SweepGrid {
        seed: (0..1000).collect(),
        t_end: 2000.0,
        ..SweepGrid::of(&short_case())
    };
    let e = grid.case_count().unwrap_err();
    assert!(e.message.contains("2.000e9 steps in all"), "{e}");
    let cases = vec![
        SweepCase {
            t_end: 10_000.0,
            ..short_case()
        };
        101
    ];
    // Refused as a whole, at once (101 runs of 10⁷ steps would take hours).
    let start = std::time::Instant::now();
    let rows = sweep_cases(&cases);
    assert!(start.elapsed().as_secs() < 60);
    assert!(rows
        .iter()
        .all(|r| r.as_ref().unwrap_err().message.contains("steps in all")));
    let e = SweepGrid {
        class: vec![],
        ..SweepGrid::of(&short_case())
    }
    .cases()
    .unwrap_err();
    assert_eq!(e.message, "class: the axis has no values");
}

#[test]
fn value_lists_and_ranges_parse_strictly() {
    use suspension::domain::Quantity;
    assert_eq!(
        parse_values("--k2", "1000, 2e3,3000..5000:3", Quantity::Stiffness).unwrap(),
        [1000.0, 2000.0, 3000.0, 4000.0, 5000.0]
    );
    // The range's last value is its end, exactly.
    let v = parse_values("--c1", "330..2239.2128:7", Quantity::Damping).unwrap();
    assert_eq!(v.len(), 7);
    assert_eq!((v[0], v[6]), (330.0, 2239.2128));
    assert_eq!(
        parse_integers("--seeds", "1..4,9").unwrap(),
        [1, 2, 3, 4, 9]
    );
    assert_eq!(
        parse_classes("--class", "a,C..E").unwrap(),
        [IsoClass::A, IsoClass::C, IsoClass::D, IsoClass::E]
    );
    assert_eq!(
        parse_openings("--openings", "2,10").unwrap(),
        [DamperSetting::Openings(2), DamperSetting::Openings(10)]
    );
    let errors = [
        parse_values("--k2", "1,,2", Quantity::Stiffness).unwrap_err(),
        parse_values("--k2", "-1", Quantity::Stiffness).unwrap_err(),
        parse_values("--k2", "nan", Quantity::Stiffness).unwrap_err(),
        parse_values("--m3", "1..2", Quantity::Mass).unwrap_err(),
        parse_values("--m3", "1..2:1", Quantity::Mass).unwrap_err(),
        parse_values("--m3", "0..2:3", Quantity::Mass).unwrap_err(),
        parse_values("--speed", "10..1e9:2", Quantity::Speed).unwrap_err(),
        parse_integers("--seeds", "4..1").unwrap_err(),
        parse_integers("--seeds", "-1").unwrap_err(),
        parse_integers("--seeds", "0..18446744073709551615").unwrap_err(),
        parse_classes("--class", "C..A").unwrap_err(),
        parse_classes("--class", "I").unwrap_err(),
        parse_openings("--openings", "5").unwrap_err(),
        parse_openings("--openings", "4294967298").unwrap_err(),
    ];
    for e in &errors {
        assert!(e.starts_with("--") && !e.contains('\n'), "{e}");
    }
    assert_eq!(errors[1], "--k2: must not be negative, got -1");
    assert_eq!(errors[4], "--m3: `1..2:1` asks for 1 values, 2 … 100000");
}

#[test]
fn the_csv_has_the_documented_columns_and_every_bit() {
    let mut cases = varied_cases()[..2].to_vec();
    cases.push(SweepCase {
        m3: -1.0,
        ..short_case()
    });
    let rows = sweep_cases(&cases);
    let mut out = Vec::new();
    write_csv(&cases, &rows, &mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let names: Vec<&str> = SWEEP_COLUMNS.iter().map(|c| c.0).collect();
    assert_eq!(lines[0], names.join(","));
    assert_eq!(lines.len(), 4);
    let col = |line: &str, name: &str| -> String {
        let i = names.iter().position(|n| *n == name).unwrap();
        line.split(',').nth(i).unwrap().to_string()
    };
    for (i, r) in rows[..2].iter().enumerate() {
        let r = r.as_ref().unwrap();
        let line = lines[i + 1];
        assert_eq!(col(line, "case"), i.to_string());
        let read = |name: &str| col(line, name).parse::<f64>().unwrap().to_bits();
        assert_eq!(read("wk_rms"), r.metrics.wk_rms.to_bits());
        assert_eq!(read("vdv"), r.metrics.vdv.to_bits());
        assert_eq!(read("travel_peak"), r.metrics.travel_peak.to_bits());
        assert_eq!(read("k2"), r.case.k2.to_bits());
        assert_eq!(read("c1"), r.c1.unwrap().to_bits());
        assert_eq!(col(line, "class"), "C");
        assert_eq!(col(line, "error"), "");
    }
    assert_eq!(col(lines[1], "openings"), "2");
    // The refused row: its parameters, empty figures, the error.
    let bad = lines[3];
    assert_eq!(col(bad, "m3"), "-1");
    assert_eq!(col(bad, "wk_rms"), "");
    assert_eq!(col(bad, "lift_off"), "");
    // Quoted: the message holds a comma; then the controller column.
    assert!(
        bad.ends_with(",\"m3: must be positive, got -1\",none,linear"),
        "{bad}"
    );
}

/// The CSV the library writes for `grid`'s sweep.
fn library_csv(grid: &SweepGrid) -> String {
    let cases = grid.cases().unwrap();
    let mut want = Vec::new();
    write_csv(&cases, &sweep_cases(&cases), &mut want).unwrap();
    String::from_utf8(want).unwrap()
}

/// `suspension sweep ARGS --out DIR/NAME`, which must succeed; the CSV it wrote.
fn sweep_csv(dir: &std::path::Path, args: &[&str], name: &str) -> String {
    let out = dir.join(name);
    let mut all = vec!["sweep"];
    all.extend_from_slice(args);
    all.extend(["--out", out.to_str().unwrap()]);
    let (ok, _, err) = cli(&all);
    assert!(ok, "{all:?}: {err}");
    std::fs::read_to_string(out).unwrap()
}

#[path = "common/cli.rs"]
mod cli_run;
use cli_run::cli;

#[test]
fn the_command_writes_the_library_rows() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rows.csv");
    let (ok, _, err) = cli(&[
        "sweep",
        "--k2",
        "30000,49050",
        "--openings",
        "2,10",
        "--class",
        "B..C",
        "--seeds",
        "1..2",
        "--t-end",
        "0.5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let grid = SweepGrid {
        k2: vec![30_000.0, 49_050.0],
        damper: vec![DamperSetting::Openings(2), DamperSetting::Openings(10)],
        class: vec![IsoClass::B, IsoClass::C],
        seed: vec![1, 2],
        ..SweepGrid::of(&SweepCase {
            t_end: 0.5,
            ..SweepCase::table_1()
        })
    };
    assert_eq!(text, library_csv(&grid));
    assert_eq!(text.lines().count(), 17);
}

/// `--openings A..B` stands for Table 2's counts from A to B (a range of whole numbers would
/// hold counts Table 2 does not list); a range with none of them is refused.
#[test]
fn an_openings_range_is_table_2s_counts_in_it() {
    use suspension::sweep::parse_openings;
    let counts = |text: &str| -> Vec<u32> {
        parse_openings("--openings", text)
            .unwrap()
            .into_iter()
            .map(|d| d.openings().unwrap())
            .collect()
    };
    assert_eq!(counts("2..10"), vec![2, 4, 6, 8, 10]);
    assert_eq!(counts("3..7"), vec![4, 6]);
    assert_eq!(counts("10,2..4"), vec![10, 2, 4]);
    for (bad, why) in [
        ("3..3", "none of Table 2"),
        ("11..40", "none of Table 2"),
        ("8..4", "backwards"),
        ("3", "not in Table 2"),
        ("..4", "empty item"),
    ] {
        let e = parse_openings("--openings", bad).unwrap_err();
        assert!(e.starts_with("--openings") && e.contains(why), "{bad}: {e}");
    }
}

/// The table's figure columns are the core's one list of ride figures, in its order.
#[test]
fn the_figure_columns_are_ride_summary_names_in_order() {
    let names: Vec<&str> = SWEEP_COLUMNS.iter().map(|c| c.0).collect();
    let first = names
        .iter()
        .position(|n| *n == RideSummary::NAMES[0])
        .expect("the first figure is a column");
    assert_eq!(
        &names[first..first + RideSummary::NAMES.len()],
        &RideSummary::NAMES[..]
    );
    // Nothing else in the table is named like a figure.
    for n in RideSummary::NAMES {
        assert_eq!(names.iter().filter(|c| **c == n).count(), 1, "{n}");
    }
}

/// A case's base holds m1, m2, k1, k3 and c2 only: k2, m3 or c1 inside it are refused by
/// name (the case's own would silently replace them), and the JSON of a case written before
/// (a base of those five fields) reads as it did.
#[test]
fn the_base_holds_only_what_the_case_does_not_set() {
    use suspension::sweep::SweepBase;
    let old = r#"{"base":{"m1":200.0,"m2":12.0,"k1":5190.0,"k3":365600.0,"c2":100.0},
        "k2":49050.0,"m3":1.0,"damper":{"openings":2},"damper_scale":1.0,"class":"C",
        "speed":20.0,"seed":1,"t_end":20.0,"dt":0.001,"slack_tire":true}"#;
    let case: SweepCase = serde_json::from_str(old).unwrap();
    assert_eq!(case, SweepCase::table_1());
    assert_eq!(case.params().unwrap(), ChangingStiffnessParams::default());
    for field in ["k2", "m3", "c1"] {
        let bad = old.replace("\"c2\":100.0}", &format!("\"c2\":100.0,\"{field}\":1.0}}"));
        let e = serde_json::from_str::<SweepCase>(&bad).unwrap_err();
        assert!(
            e.to_string().contains(&format!("unknown field `{field}`")),
            "{e}"
        );
    }
    // The base's five fields and the case's three make the car.
    let p = ChangingStiffnessParams {
        m1: 250.0,
        m2: 30.0,
        m3: 2.0,
        k1: 6000.0,
        k2: 30_000.0,
        k3: 200_000.0,
        c1: 900.0,
        c2: 50.0,
    };
    assert_eq!(SweepBase::from(p).with(p.k2, p.m3, p.c1), p);
    let text = serde_json::to_string(&SweepBase::from(p)).unwrap();
    assert_eq!(
        text,
        r#"{"m1":250.0,"m2":30.0,"k1":6000.0,"k3":200000.0,"c2":50.0}"#
    );
}

/// The control study's spellings are accepted by `sweep` with the same meaning: `--classes`,
/// `--speeds` and `--duration` give the rows `--class`, `--speed` and `--t-end` give.
#[test]
fn the_command_accepts_the_control_studys_spellings() {
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str], name: &str| {
        let mut all = vec!["--openings", "2,10", "--seeds", "1,2"];
        all.extend_from_slice(args);
        sweep_csv(dir.path(), &all, name)
    };
    let a = run(
        &["--class", "B", "--speed", "15,25", "--t-end", "0.3"],
        "a.csv",
    );
    let b = run(
        &["--classes", "B", "--speeds", "15,25", "--duration", "0.3"],
        "b.csv",
    );
    assert_eq!(a, b);
    assert_eq!(a.lines().count(), 1 + 2 * 2 * 2);
    // The help prints the core's bounds, not copies of them.
    let (ok, help, _) = cli(&["sweep", "--help"]);
    assert!(ok);
    assert!(
        help.contains(&format!("At most {MAX_SWEEP_CASES} cases")),
        "{help}"
    );
    let (lo, hi) = suspension::domain::Quantity::Speed.bounds();
    assert!(help.contains(&format!("{lo} … {hi}")), "{help}");
}

/// Controllers in sweeps: an old case (no `controller`) is c1 fixed; a controller's spec is
/// checked before any work (a parameter its law does not take, a scale other than 1); the
/// grid's controller axis expands after the damper scale; the CLI's `--controller` axis gives
/// the fixed rows unchanged and the controller rows of the library, with a `controller`
/// column.
#[test]
fn controllers_are_an_axis_checked_before_any_work() {
    use suspension::sweep::parse_controllers;
    assert_eq!(SweepCase::table_1().controller, None);
    let sky = SweepCase {
        controller: Some(ControllerSpec::new(LawKind::Skyhook)),
        ..short_case()
    };
    assert_eq!(sky.controller_label(), "skyhook");
    let json = serde_json::to_string(&sky).unwrap();
    assert!(json.contains(r#""controller":{"law":"skyhook"}"#), "{json}");
    assert_eq!(serde_json::from_str::<SweepCase>(&json).unwrap(), sky);
    let bad = |c: SweepCase, needle: &str| {
        let e = c.validate().unwrap_err().message;
        assert!(e.contains(needle), "{e}");
        let rows = sweep_cases(&[c]);
        assert!(rows[0].as_ref().unwrap_err().message.contains(needle));
    };
    bad(
        SweepCase {
            controller: Some(ControllerSpec {
                c_gnd: Some(1e3),
                ..ControllerSpec::new(LawKind::Skyhook)
            }),
            ..short_case()
        },
        "control.c_gnd",
    );
    bad(
        SweepCase {
            damper_scale: 2.0,
            ..sky.clone()
        },
        "damper_scale: must be 1 with a controller",
    );
    bad(
        SweepCase {
            controller: Some(ControllerSpec {
                rate_limit: Some(f64::NAN),
                ..ControllerSpec::new(LawKind::Add)
            }),
            ..short_case()
        },
        "rate_limit",
    );
    assert_eq!(
        parse_controllers("--controller", "none,skyhook,add").unwrap(),
        vec![
            None,
            Some(ControllerSpec::new(LawKind::Skyhook)),
            Some(ControllerSpec::new(LawKind::Add))
        ]
    );
    for text in ["", "sky", "none,", "Skyhook"] {
        let e = parse_controllers("--controller", text).unwrap_err();
        assert!(e.starts_with("--controller: "), "{text}: {e}");
    }
    // The axis: after damper_scale, before class.
    let grid = SweepGrid {
        controller: vec![None, Some(ControllerSpec::new(LawKind::Groundhook))],
        class: vec![IsoClass::B, IsoClass::C],
        ..SweepGrid::of(&short_case())
    };
    let cases = grid.cases().unwrap();
    let labels: Vec<(String, IsoClass)> = cases
        .iter()
        .map(|c| (c.controller_label(), c.class))
        .collect();
    assert_eq!(
        labels,
        vec![
            ("none".into(), IsoClass::B),
            ("none".into(), IsoClass::C),
            ("groundhook".into(), IsoClass::B),
            ("groundhook".into(), IsoClass::C)
        ]
    );
    // A grid written before the axis existed reads with `[None]`.
    let mut v = serde_json::to_value(SweepGrid::of(&short_case())).unwrap();
    v.as_object_mut().unwrap().remove("controller");
    let old: SweepGrid = serde_json::from_value(v).unwrap();
    assert_eq!(old.controller, vec![None]);

    // The command: `--controller none,skyhook` on 0.5 s runs.
    let dir = tempfile::tempdir().unwrap();
    let run = |extra: &[&str], name: &str| {
        let mut args = vec!["--openings", "2,10", "--t-end", "0.5"];
        args.extend_from_slice(extra);
        sweep_csv(dir.path(), &args, name)
    };
    let fixed = run(&[], "fixed.csv");
    let both = run(&["--controller", "none,skyhook"], "both.csv");
    let grid = SweepGrid {
        damper: vec![DamperSetting::Openings(2), DamperSetting::Openings(10)],
        controller: vec![None, Some(ControllerSpec::new(LawKind::Skyhook))],
        ..SweepGrid::of(&SweepCase {
            t_end: 0.5,
            ..SweepCase::table_1()
        })
    };
    assert_eq!(both, library_csv(&grid));
    let without_case = |l: &str| l.split_once(',').unwrap().1.to_string();
    let f: Vec<&str> = fixed.lines().collect();
    let b: Vec<&str> = both.lines().collect();
    assert_eq!(f[0], b[0]);
    assert!(f[0].ends_with(",error,controller,damper_law"), "{}", f[0]);
    // Rows 0 and 2 of `both` (openings 2 and 10, no controller) are `fixed`'s rows.
    assert_eq!(without_case(b[1]), without_case(f[1]));
    assert_eq!(without_case(b[3]), without_case(f[2]));
    assert!(
        b[2].ends_with(",skyhook,linear") && b[1].ends_with(",none,linear"),
        "{both}"
    );
    // The controller changes the ride.
    assert_ne!(without_case(b[2]), without_case(b[1]));
}

/// The controller column names the parameters a spec gives.
#[test]
fn the_controller_column_names_given_parameters() {
    let case = SweepCase {
        controller: Some(ControllerSpec {
            c_gnd: Some(3000.0),
            rate_limit: Some(2e5),
            ..ControllerSpec::new(LawKind::Groundhook)
        }),
        ..short_case()
    };
    assert_eq!(
        case.controller_label(),
        "groundhook c_gnd=3000 rate_limit=200000"
    );
}

/// The damper table of the parameter file documentation (`src/damper.rs`): rebound and
/// compression branches differ.
fn doc_table() -> suspension::damper::DamperTable {
    suspension::damper::DamperTable {
        velocity: vec![-1.5, -0.3, 0.0, 0.3, 1.5],
        force: vec![-1900.0, -700.0, 0.0, 300.0, 1100.0],
    }
}

/// The figures of a table case computed here from the library's single nonlinear run
/// (`simulate_nonlinear` with the table's forces times the scale, written out here, on the
/// case's tabulated road) and `ride_metrics`, without the sweep.
fn independent_table_run(case: &SweepCase) -> RideSummary {
    let t = case.damper_table.as_ref().unwrap();
    let scaled = suspension::damper::DamperTable {
        velocity: t.velocity.clone(),
        force: t.force.iter().map(|f| f * case.damper_scale).collect(),
    };
    let p = case.base.with(case.k2, case.m3, case.damper.c1().unwrap());
    let (road, opts) = road_and_run(case);
    let traj = suspension::nonlinear::simulate_nonlinear(
        &p,
        Some(&scaled),
        None,
        &road,
        &opts,
        &suspension::nonlinear::StiffSettings::default(),
    )
    .unwrap();
    ride_metrics(&traj, p.static_tire_load()).unwrap().summary()
}

/// Damper-table scale: a case with a damper table runs the nonlinear car with the table's
/// forces times `damper_scale` (bonded tyre); its row is that single run's figures, bit for
/// bit (tolerance none: the same sequential code), whatever the sweep around it; the scale
/// acts (rows differ); table + slack tyre, table + controller and a scale that takes the table
/// out of the force/slope domain are refused before any work, each with one line naming why;
/// the row's `c1` and `openings` are empty and `damper_law` is `table`.
#[test]
fn damper_table_scale_rows_are_single_nonlinear_runs_bit_for_bit() {
    let table_case = SweepCase {
        t_end: 1.0,
        slack_tire: false,
        damper_table: Some(doc_table()),
        ..SweepCase::table_1()
    };
    let grid = SweepGrid {
        damper_scale: vec![0.5, 1.0, 2.0],
        seed: vec![1, 2],
        ..SweepGrid::of(&table_case)
    };
    let cases = grid.cases().unwrap();
    assert_eq!(cases.len(), 6);
    let rows = sweep_cases(&cases);
    for (case, row) in cases.iter().zip(&rows) {
        let row = row.as_ref().unwrap();
        assert_eq!(row.c1, None);
        let want = independent_table_run(case);
        assert_eq!(
            row.metrics.values().map(f64::to_bits),
            want.values().map(f64::to_bits),
            "scale {} seed {}",
            case.damper_scale,
            case.seed
        );
        assert_eq!(run_case(case).unwrap(), *row);
    }
    // The scale acts: a stiffer table, a smaller travel on the same road.
    let travel = |i: usize| rows[i].as_ref().unwrap().metrics.travel_rms;
    assert!(travel(0) > travel(2) && travel(2) > travel(4), "{rows:?}");
    // A case round-trips through JSON with its table (what Python and Dask workers are sent).
    let json = serde_json::to_string(&cases[1]).unwrap();
    assert!(json.contains(r#""damper_table":{"velocity":"#), "{json}");
    assert_eq!(serde_json::from_str::<SweepCase>(&json).unwrap(), cases[1]);
    // The CSV: c1 and openings empty, the law named.
    let mut out = Vec::new();
    write_csv(&cases[..1], &rows[..1], &mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    let names: Vec<&str> = SWEEP_COLUMNS.iter().map(|c| c.0).collect();
    let line: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    let col = |n: &str| line[names.iter().position(|x| *x == n).unwrap()];
    assert_eq!((col("c1"), col("openings")), ("", ""));
    assert_eq!((col("damper_scale"), col("damper_law")), ("0.5", "table"));
    // Refusals, each before any work and in the row.
    let refused = |c: SweepCase, needle: &str| {
        let e = c.validate().unwrap_err().message;
        assert!(e.contains(needle) && !e.contains('\n'), "{e}");
        assert_eq!(sweep_cases(&[c])[0].as_ref().unwrap_err().message, e);
    };
    refused(
        SweepCase {
            slack_tire: true,
            ..table_case.clone()
        },
        "slack_tire: a damper table runs on the nonlinear solver, which has no slack tyre",
    );
    refused(
        SweepCase {
            controller: Some(ControllerSpec::new(LawKind::Skyhook)),
            ..table_case.clone()
        },
        "controller: a damper table",
    );
    // Slope 1000 N·s/m × 1e4 = 1e7, beyond the damping domain's 1e6.
    refused(
        SweepCase {
            damper_scale: 1e4,
            ..table_case.clone()
        },
        "× the table's forces",
    );

    // The command: the parameter file's table, --damper-scale an axis, bonded tyre.
    let dir = tempfile::tempdir().unwrap();
    // The shipped sample: the issue's damper table, no stops.
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/data/damper-table.toml");
    let got = sweep_csv(
        dir.path(),
        &[
            "--params",
            p,
            "--tire",
            "bonded",
            "--damper-scale",
            "0.5,1,2",
            "--seeds",
            "1,2",
            "--t-end",
            "1",
        ],
        "table.csv",
    );
    assert_eq!(got, library_csv(&grid));
    for (extra, needle) in [
        (&[][..], "--tire slack: the parameter file's damper table runs on the nonlinear solver, which has no slack tyre"),
        (&["--tire", "bonded", "--openings", "2"][..], "--openings does not apply"),
        (&["--tire", "bonded", "--controller", "skyhook"][..], "--controller does not apply"),
    ] {
        let mut args = vec!["sweep", "--params", p, "--t-end", "0.1"];
        args.extend_from_slice(extra);
        let (ok, _, err) = cli(&args);
        assert!(!ok && err.contains(needle) && err.lines().count() == 1, "{extra:?}: {err}");
    }
}

/// Controller rows: a controller sets c1 from t = 0, so the damper axis does not act on its
/// run: the grid makes each controller's case once per (k2, m3, class, speed, seed), at the
/// first setting with scale 1, and its row's `openings` and `c1` are empty. Fixed rows keep
/// every setting and scale, in the documented order.
#[test]
fn a_controller_runs_once_per_road_not_once_per_damper_setting() {
    let grid = SweepGrid {
        damper: vec![
            DamperSetting::Openings(2),
            DamperSetting::Openings(6),
            DamperSetting::Openings(10),
        ],
        damper_scale: vec![0.5, 1.0],
        controller: vec![None, Some(ControllerSpec::new(LawKind::Skyhook))],
        seed: vec![1, 2],
        ..SweepGrid::of(&SweepCase {
            t_end: 0.3,
            ..SweepCase::table_1()
        })
    };
    let cases = grid.cases().unwrap();
    // 3 settings × 2 scales fixed + 1 skyhook, per seed.
    assert_eq!(cases.len(), (3 * 2 + 1) * 2);
    assert_eq!(grid.case_count().unwrap(), cases.len());
    let key = |c: &SweepCase| {
        (
            c.damper.openings(),
            c.damper_scale,
            c.controller_label(),
            c.seed,
        )
    };
    let got: Vec<_> = cases.iter().map(key).collect();
    let sky = || "skyhook".to_string();
    let none = || "none".to_string();
    assert_eq!(
        got,
        vec![
            (Some(2), 0.5, none(), 1),
            (Some(2), 0.5, none(), 2),
            // The controller: at the first setting, scale 1 (the setting does not act).
            (Some(2), 1.0, sky(), 1),
            (Some(2), 1.0, sky(), 2),
            (Some(2), 1.0, none(), 1),
            (Some(2), 1.0, none(), 2),
            (Some(6), 0.5, none(), 1),
            (Some(6), 0.5, none(), 2),
            (Some(6), 1.0, none(), 1),
            (Some(6), 1.0, none(), 2),
            (Some(10), 0.5, none(), 1),
            (Some(10), 0.5, none(), 2),
            (Some(10), 1.0, none(), 1),
            (Some(10), 1.0, none(), 2),
        ]
    );
    // Every case is valid (the controller's scale is 1), and its row shows no setting.
    let rows = sweep_cases(&cases);
    let mut out = Vec::new();
    write_csv(&cases, &rows, &mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    let names: Vec<&str> = SWEEP_COLUMNS.iter().map(|c| c.0).collect();
    let col = |line: &str, n: &str| {
        let i = names.iter().position(|x| *x == n).unwrap();
        line.split(',').nth(i).unwrap().to_string()
    };
    for (i, line) in text.lines().skip(1).enumerate() {
        assert_eq!(col(line, "error"), "", "{line}");
        let controlled = cases[i].controller.is_some();
        assert_eq!(col(line, "openings").is_empty(), controlled, "{line}");
        assert_eq!(col(line, "c1").is_empty(), controlled, "{line}");
        assert_eq!(col(line, "damper_scale").is_empty(), controlled, "{line}");
    }
    // The command gives the library's rows.
    let dir = tempfile::tempdir().unwrap();
    let cli_rows = sweep_csv(
        dir.path(),
        &[
            "--openings",
            "2,6,10",
            "--damper-scale",
            "0.5,1",
            "--controller",
            "none,skyhook",
            "--seeds",
            "1,2",
            "--t-end",
            "0.3",
        ],
        "ctl.csv",
    );
    assert_eq!(cli_rows, text);
    // --help says so (whitespace normalised: clap wraps).
    let (ok, help, _) = cli(&["sweep", "--help"]);
    assert!(ok);
    let help = help.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        help.contains("runs once per (k2, m3, class, speed, seed), not once per damper setting"),
        "{help}"
    );
}
