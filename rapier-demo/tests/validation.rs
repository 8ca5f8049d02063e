//! Validation of the full car against the core's standalone quarter car, symmetry and decay of
//! roll on a one-sided bump, and stability at rapier's default step on every scenario.

use rapier_demo::car::Corner;
use rapier_demo::experiment::{Experiment, Outcome};
use rapier_demo::record::{run, CarRecord};
use rapier_demo::scenario::{DamperSetting, ScenarioKind, ScenarioSpec};
use rapier_demo::shock_car::{Backend, ShockCar, ShockCarOptions};
use suspension::metrics::peak;

fn outcome(spec: ScenarioSpec, dt: f64) -> Outcome {
    let mut exp = Experiment::new(spec);
    exp.dt = dt;
    exp.raycast = false;
    exp.run()
        .unwrap_or_else(|e| panic!("{}: {e}", exp.scenario.kind.name()))
}

/// Decoupled car (equal corner masses, dynamic index 1 in pitch and roll), the same profile
/// under both tracks (the rear meeting it one wheelbase later): each corner is its quarter car.
#[test]
fn decoupled_car_matches_the_quarter_car_at_every_corner() {
    // Inputs small enough that no tyre lifts off (the standalone quarter car's tyre is
    // linear): a 5 mm bump and a 5 mm step at 10 m/s, the paper's 0.01 m sine at 1 Hz.
    for spec in ScenarioSpec::small_roads() {
        let name = spec.kind.name();
        let speed = spec.speed;
        let out = outcome(spec, 1e-3);
        // The rear tyres read the road the front ones read, one wheelbase later.
        let lag = out_lag_steps(&out, speed) as usize;
        let front = &out.ours.corner(Corner::FrontLeft).road;
        let rear = &out.ours.corner(Corner::RearLeft).road;
        let worst = (lag..front.len())
            .map(|k| (rear[k] - front[k - lag]).abs())
            .fold(0.0, f64::max);
        println!("{name}: rear road − front road L/V earlier: at most {worst:.2e} m");
        assert!(
            worst < 1e-3 * peak(front),
            "{name}: rear road off by {worst} m"
        );
        for c in Corner::ALL {
            let m = &out.metrics.shock_car.corners[c.name()];
            assert!(
                !m.wheel_left_road,
                "{name} {}: wheel left the road",
                c.name()
            );
            let quarter_pulls = out.quarter[c.index()]
                .series("tire_force")
                .iter()
                .any(|f| *f > m.static_load);
            assert!(
                !quarter_pulls,
                "{name} {}: the linear quarter car pulls",
                c.name()
            );
            let err = m
                .z_error_vs_quarter_car_percent
                .expect("the quarter car moves");
            println!("{name} {}: z RMS error {err:.3} % of peak", c.name());
            assert!(err < 1.0, "{name} {}: {err:.3} % of peak", c.name());
        }
    }
}

/// On a flat road the car stays at its design height (gravity, the shocks' preload and the
/// tyres' static loads balance), at 1 ms and at 1/60 s.
#[test]
fn car_at_rest_on_a_flat_road_keeps_its_design_height() {
    let mut spec = ScenarioSpec::new(ScenarioKind::BumpBoth);
    spec.bump_height = 0.0;
    spec.duration = 2.0;
    for dt in [1e-3, 1.0 / 60.0] {
        let out = outcome(spec.clone(), dt);
        for c in Corner::ALL {
            // One static tyre load everywhere: the core's (m1 + m2 + m3)·g, in the metrics too.
            let core = suspension::ChangingStiffnessParams::default().static_tire_load();
            assert_eq!(out.metrics.shock_car.corners[c.name()].static_load, core);
            let tr = out.ours.corner(c);
            let worst = peak(&tr.series("z")).max(peak(&tr.series("y")));
            // 1 µm: a static-load mismatch of 1 N would sag the 5190 N/m spring by 0.2 mm.
            assert!(worst < 1e-6, "dt = {dt}, {}: moved {worst} m", c.name());
        }
        assert!(peak(&out.ours.pitch).max(peak(&out.ours.roll)) < 1e-6);
    }
    // A coupled car (60 % on the front axle, pitch index 0.8) too, and its ray-cast twin.
    let mut exp = Experiment::new(spec);
    exp.car.front_fraction = 0.6;
    exp.car.pitch_index = 0.8;
    let out = exp.run().unwrap();
    for rec in [&out.ours, out.raycast.as_ref().unwrap()] {
        for c in Corner::ALL {
            assert!(
                peak(&rec.corner(c).series("z")) < 1e-6,
                "coupled car {}",
                c.name()
            );
        }
        assert!(peak(&rec.pitch) < 1e-6, "coupled car pitches at rest");
    }
}

/// The paper's 0.01 m step flings the wheels off the road for a moment: the plugin's slack tyre
/// against the core's slack-tyre quarter car (exact airborne dynamics), still per corner.
#[test]
fn decoupled_car_matches_the_slack_tyre_quarter_car_through_lift_off() {
    let out = outcome(ScenarioSpec::new(ScenarioKind::Step), 1e-3);
    for c in Corner::ALL {
        let m = &out.metrics.shock_car.corners[c.name()];
        assert!(m.wheel_left_road, "step {}: the wheel should fly", c.name());
        assert!(out.quarter[c.index()].airborne.iter().any(|a| *a));
        let err = m.z_error_vs_quarter_car_percent.unwrap();
        println!(
            "step 0.01 m {}: z RMS error {err:.3} % of peak, {:.3} s off the road",
            c.name(),
            m.time_off_road
        );
        assert!(err < 1.0, "step {}: {err:.3} % of peak", c.name());
    }
}

/// Steps of 1 ms the rear axle lags the front one: L/V.
fn out_lag_steps(out: &Outcome, speed: f64) -> f64 {
    (out.metrics.car.wheelbase / speed / 1e-3).round()
}

fn roll_run(spec: &ScenarioSpec) -> CarRecord {
    let exp = Experiment::new(spec.clone());
    let road = spec.road().unwrap();
    let mut car = ShockCar::new(
        exp.car,
        road,
        exp.damper.clone(),
        &Backend::Native,
        ShockCarOptions::default(),
    )
    .unwrap();
    run(&mut car, spec.duration).unwrap()
}

/// A bump under the left track only: the chassis rolls, the roll stays bounded and dies out;
/// the same bump under the right track gives the mirror image.
#[test]
fn one_sided_bump_rolls_boundedly_decays_and_mirrors() {
    let mut spec = ScenarioSpec::new(ScenarioKind::BumpOne);
    spec.duration = 4.0;
    let left = roll_run(&spec);
    let roll_peak = peak(&left.roll);
    assert!(roll_peak > 1e-4, "a one-sided bump must roll the car");
    assert!(roll_peak < 5f64.to_radians(), "roll {roll_peak} rad");
    // Peak |roll| over successive 0.5 s windows after the bump decreases to a small fraction.
    let window = |t0: f64, t1: f64| {
        let v: Vec<f64> = left
            .time
            .iter()
            .zip(&left.roll)
            .filter(|(t, _)| **t >= t0 && **t < t1)
            .map(|(_, r)| *r)
            .collect();
        peak(&v)
    };
    let w: Vec<f64> = (0..6)
        .map(|k| window(1.0 + 0.5 * k as f64, 1.5 + 0.5 * k as f64))
        .collect();
    println!(
        "roll peak {:.4}°, window peaks {:?}",
        roll_peak.to_degrees(),
        w
    );
    assert!(w[5] < 0.01 * roll_peak, "roll did not die out: {w:?}");
    assert!(w.windows(2).all(|p| p[1] < p[0]), "roll grew: {w:?}");

    // Mirror: the bump under the right track.
    let spec_r = ScenarioSpec { ..spec.clone() };
    let right = {
        let exp = Experiment::new(spec_r.clone());
        let road = spec_r.road().unwrap().mirrored();
        let mut car = ShockCar::new(
            exp.car,
            road,
            exp.damper.clone(),
            &Backend::Native,
            ShockCarOptions::default(),
        )
        .unwrap();
        run(&mut car, spec_r.duration).unwrap()
    };
    let mut worst_roll = 0f64;
    for (a, b) in left.roll.iter().zip(&right.roll) {
        worst_roll = worst_roll.max((a + b).abs());
    }
    let mut worst_z = 0f64;
    let z_peak = peak(&left.corner(Corner::FrontLeft).series("z"));
    for c in Corner::ALL {
        let a = left.corner(c).series("z");
        let b = right.corner(c.mirrored()).series("z");
        for (x, y) in a.iter().zip(&b) {
            worst_z = worst_z.max((x - y).abs());
        }
    }
    println!(
        "mirror: roll mismatch {:.2e} of peak, corner z mismatch {:.2e} of peak",
        worst_roll / roll_peak,
        worst_z / z_peak
    );
    assert!(
        worst_roll < 1e-6 * roll_peak,
        "roll not mirrored: {worst_roll}"
    );
    assert!(worst_z < 1e-6 * z_peak, "corners not mirrored: {worst_z}");
}

/// The chassis motion of a run: heave of the centre of mass [m], pitch and roll [rad].
fn chassis_motion(rec: &CarRecord) -> [(&'static str, Vec<f64>); 3] {
    let y0 = rec.chassis_translation[0][1];
    [
        (
            "heave",
            rec.chassis_translation.iter().map(|p| p[1] - y0).collect(),
        ),
        ("pitch", rec.pitch.clone()),
        ("roll", rec.roll.clone()),
    ]
}

/// Samples of `rec` with time in [t0, t1).
fn window(rec: &CarRecord, v: &[f64], t0: f64, t1: f64) -> Vec<f64> {
    rec.time
        .iter()
        .zip(v)
        .filter(|(t, _)| **t >= t0 - 1e-9 && **t < t1 - 1e-9)
        .map(|(_, x)| *x)
        .collect()
}

/// max − min.
fn spread(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - v.iter().copied().fold(f64::INFINITY, f64::min)
}

/// Below this a channel does not move (roll on a symmetric road): [m] or [rad].
const STILL: f64 = 1e-6;

/// At rapier's default step of 1/60 s, with the least damping of Table 2, both cars (ours and
/// the ray-cast one) stay stable on every scenario (the run refuses a non-finite or runaway
/// state); each car's chassis heave, pitch and roll stay within 3× its peaks in the same run at
/// 1 ms, overall and over the last second; after a transient event (bumps, step, the CSV road's
/// dying oscillation; 5 s runs) the last second's motion of both cars spans under a quarter of
/// what it spanned over 1.0–2.0 s. The persistent roads (sine, ISO) cannot die out: there the last-second bound
/// against the 1 ms run is the no-growth check.
#[test]
fn stable_at_sixty_hertz_on_every_scenario() {
    let dir = std::env::temp_dir().join(format!("rapier-demo-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("road.csv");
    let mut text = String::from("time,x\n");
    for k in 0..=500 {
        let t = k as f64 * 0.01;
        let x = if t < 0.5 {
            0.0
        } else {
            0.02 * (3.0 * (t - 0.5)).sin() * (-(t - 0.5) / 2.0).exp()
        };
        text.push_str(&format!("{t},{x}\n"));
    }
    std::fs::write(&csv, text).unwrap();
    let mut failures = Vec::new();
    for kind in ScenarioKind::ALL {
        let transient = !matches!(kind, ScenarioKind::Sine | ScenarioKind::Iso);
        let mut spec = ScenarioSpec::new(kind);
        spec.road_csv = Some(csv.clone());
        if transient {
            // Long enough for the least-damped transient to die out (the CSV road's 5 s too).
            spec.duration = 5.0;
        }
        let mut exp = Experiment::new(spec);
        exp.damper = DamperSetting::Constant(suspension::c1_for_openings(10).unwrap());
        let run_at = |dt: f64| {
            let mut e = exp.clone();
            e.dt = dt;
            e.run()
                .unwrap_or_else(|e| panic!("{} at dt = {dt}: {e}", kind.name()))
        };
        let (fine, coarse) = (run_at(1e-3), run_at(1.0 / 60.0));
        let end = exp.scenario.duration;
        let cars = [
            ("ours", &fine.ours, &coarse.ours),
            (
                "ray-cast",
                fine.raycast.as_ref().unwrap(),
                coarse.raycast.as_ref().unwrap(),
            ),
        ];
        for (car, fine, coarse) in cars {
            for ((what, f), (_, c)) in chassis_motion(fine).into_iter().zip(chassis_motion(coarse))
            {
                let (pf, pc) = (peak(&f), peak(&c));
                let (lf, lc) = (
                    peak(&window(fine, &f, end - 1.0, end + 1.0)),
                    peak(&window(coarse, &c, end - 1.0, end + 1.0)),
                );
                let (early, late) = (
                    spread(&window(coarse, &c, 1.0, 2.0)),
                    spread(&window(coarse, &c, end - 1.0, end + 1.0)),
                );
                println!(
                    "{:8} {car:8} {what:5}: peak 1 ms {pf:.3e}, 1/60 s {pc:.3e} (×{:.2}); last \
                     second 1 ms {lf:.3e}, 1/60 s {lc:.3e}; 1/60 s spread 1–2 s {early:.3e}, \
                     last second {late:.3e} (×{:.3})",
                    kind.name(),
                    pc / pf.max(STILL),
                    late / early.max(STILL)
                );
                let mut fail =
                    |why: String| failures.push(format!("{} {car} {what}: {why}", kind.name()));
                if pc > (3.0 * pf).max(STILL) {
                    fail(format!("peak {pc:.3e} > 3 × {pf:.3e} at 1 ms"));
                }
                if lc > (3.0 * lf).max(STILL) {
                    fail(format!("last second {lc:.3e} > 3 × {lf:.3e} at 1 ms"));
                }
                if transient && early > STILL && late >= 0.25 * early {
                    fail(format!("not dying out ({early:.3e} → {late:.3e})"));
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The coupled car against the linear full car (the reference for every configuration): 60 %
/// front, pitch index 0.8, roll index 1.2, CG 0.2 m above the wheel centres or at them, two
/// different tracks starting 1 cm and 0.5 cm up (references from rest over x(0)), c1 switched
/// 2239 → 330 → 1700 N·s/m. Worst corner z RMS error, % of peak (measured, this build):
/// CG at the wheels 0.210 / 0.065 / 0.022 at 1 / 0.5 / 0.25 ms; CG 0.2 m up 0.207 / 0.060 /
/// 0.017. Bounds ≈ 1.5× those.
#[test]
fn coupled_car_matches_the_full_car() {
    use rapier_demo::car::CarParams;
    use rapier_demo::reference::{full_car, full_car_corner, z_error_percent_of_peak};
    use rapier_demo::road::TwoTrackRoad;
    let road = TwoTrackRoad::validation();
    let damper = DamperSetting::Schedule(vec![(0.0, 2239.2128), (0.6, 330.0), (1.2, 1700.0)]);
    let mut failures = Vec::new();
    for (cg, bounds) in [(0.0, [0.32, 0.10, 0.033]), (0.2, [0.31, 0.09, 0.026])] {
        let car = CarParams {
            front_fraction: 0.6,
            pitch_index: 0.8,
            roll_index: 1.2,
            cg_above_wheel_centre: cg,
            ..CarParams::decoupled()
        };
        for (dt, bound) in [1e-3, 5e-4, 2.5e-4].into_iter().zip(bounds) {
            let options = ShockCarOptions {
                dt,
                ..ShockCarOptions::default()
            };
            let mut sim =
                ShockCar::new(car, road.clone(), damper.clone(), &Backend::Native, options)
                    .unwrap();
            let rec = run(&mut sim, 3.0).unwrap();
            let reference = full_car(&car, &road, &damper, 3.0, dt).unwrap();
            for c in Corner::ALL {
                let tyre = &rec.tyre_normal[c.index()];
                assert!(tyre.iter().all(|n| *n > 0.0), "a wheel lifted off");
                let err = z_error_percent_of_peak(rec.corner(c), &full_car_corner(&reference, c))
                    .unwrap();
                println!("CG {cg} m, dt {dt}: {} {err:.4} % of peak", c.name());
                if err > bound {
                    failures.push(format!(
                        "CG {cg}, dt {dt}, {}: {err:.4} % > {bound}",
                        c.name()
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// With the slack tyre the tyre force (compression) never goes below zero, on the 5 cm bumps
/// that fling the wheels (measured minimum: 0 N, wheels off the road), and a wheel counts as
/// off the road only from the tyre's contact flag.
#[test]
fn slack_tyre_never_pulls() {
    for kind in [ScenarioKind::BumpBoth, ScenarioKind::BumpOne] {
        let out = outcome(ScenarioSpec::new(kind), 1e-3);
        for c in Corner::ALL {
            let m = &out.metrics.shock_car.corners[c.name()];
            let min = out.ours.tyre_normal[c.index()]
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            println!("{} {}: min tyre force {min:.3} N", kind.name(), c.name());
            assert!(
                min >= 0.0,
                "{} {}: tyre pulled {min} N",
                kind.name(),
                c.name()
            );
            if c.is_left() || kind == ScenarioKind::BumpBoth {
                assert!(
                    m.wheel_left_road,
                    "{} {}: should fly",
                    kind.name(),
                    c.name()
                );
            }
        }
    }
}
