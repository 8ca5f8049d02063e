//! How many PGS iterations the car needs: the accuracy of the car for 1, 2, 4 and 8
//! iterations, at 1 ms and at rapier's default 1/60 s, against both references of
//! `validation.rs`: the coupled car against the core's linear full car, and the decoupled car's
//! corners against the core's exact quarter car (5 mm bump, 0.01 m 1 Hz sine, 5 mm step).

use rapier_demo::car::{CarParams, Corner};
use rapier_demo::experiment::Experiment;
use rapier_demo::record::run;
use rapier_demo::reference::{full_car, full_car_corner, z_error_percent_of_peak};
use rapier_demo::road::TwoTrackRoad;
use rapier_demo::scenario::{DamperSetting, ScenarioSpec};
use rapier_demo::shock_car::{Backend, ShockCar, ShockCarOptions};

/// Worst corner z RMS error of the coupled car against the full car \[% of peak\].
fn full_car_error(pgs: usize, dt: f64) -> f64 {
    let road = TwoTrackRoad::validation();
    let damper = DamperSetting::Schedule(vec![(0.0, 2239.2128), (0.6, 330.0), (1.2, 1700.0)]);
    let car = CarParams {
        front_fraction: 0.6,
        pitch_index: 0.8,
        roll_index: 1.2,
        ..CarParams::decoupled()
    };
    let options = ShockCarOptions {
        dt,
        pgs_iterations: pgs,
    };
    let mut sim =
        ShockCar::new(car, road.clone(), damper.clone(), &Backend::Native, options).expect("car");
    let rec = run(&mut sim, 3.0).expect("run");
    let reference = full_car(&car, &road, &damper, 3.0, dt).expect("reference");
    Corner::ALL
        .iter()
        .map(|c| {
            z_error_percent_of_peak(rec.corner(*c), &full_car_corner(&reference, *c))
                .expect("error")
        })
        .fold(0.0, f64::max)
}

/// Worst corner z RMS error of the decoupled car against the quarter car \[% of peak\] on
/// `validation.rs`'s small roads (no wheel leaves the road): bump, sine, step.
fn quarter_car_errors(pgs: usize, dt: f64) -> [f64; 3] {
    ScenarioSpec::small_roads().map(|spec| {
        let mut exp = Experiment::new(spec);
        exp.dt = dt;
        exp.raycast = false;
        exp.pgs_iterations = pgs;
        let out = exp.run().expect("run");
        Corner::ALL
            .iter()
            .map(|c| {
                out.metrics.shock_car.corners[c.name()]
                    .z_error_vs_quarter_car_percent
                    .expect("the quarter car moves")
            })
            .fold(0.0, f64::max)
    })
}

/// Measured (plg5, worst corner, % of peak; full car, quarter car bump / sine / step):
/// 1 ms, all sweep counts: 0.208551; 0.029843 / 0.052252 / 0.066812 (1 sweep at most 2.1e-6
/// relative from 8 sweeps, 2 sweeps 3.8e-8, 4 sweeps 8.2e-11); 1/60 s, 8 sweeps 5.915907;
/// 1.778576 / 2.930848 / 1.485560, 1 sweep 5.915938; 1.778582 / 2.930788 / 1.485569 (at most
/// 2.1e-5 relative). So the default is 1 sweep (as rapier's ray-cast car), 11 % fewer
/// instructions a car step than 4. Asserted: the default within 0.5 % (relative) of 8 sweeps'
/// error on every road at both steps (measured 2.1e-5: the bound is loose on purpose, a sweep
/// count that failed to converge the wheels' two motors, as the hand-built car before plg4
/// with 1 sweep at 1/60 s, 7.63 % against 5.90 %, is off by 29 %).
#[test]
fn one_pgs_iteration_is_as_accurate_as_eight() {
    let default = ShockCarOptions::default().pgs_iterations;
    let mut failures = Vec::new();
    for dt in [1e-3, 1.0 / 60.0] {
        let errors: Vec<(usize, f64, [f64; 3])> = [1, 2, 4, 8]
            .into_iter()
            .map(|pgs| (pgs, full_car_error(pgs, dt), quarter_car_errors(pgs, dt)))
            .collect();
        let (_, eight_full, eight_q) = errors[3];
        for (pgs, full, [bump, sine, step]) in &errors {
            let off = [
                full / eight_full,
                bump / eight_q[0],
                sine / eight_q[1],
                step / eight_q[2],
            ]
            .iter()
            .fold(0.0f64, |m, r| m.max((r - 1.0).abs()));
            println!(
                "dt {dt:.5}, {pgs} sweeps: full car {full:.6} %; quarter car bump {bump:.6} %, sine {sine:.6} %, step {step:.6} %; at most {off:.1e} off 8 sweeps'"
            );
        }
        let &(_, full, q) = errors.iter().find(|e| e.0 == default).expect("measured");
        let pairs = [(full, eight_full)]
            .into_iter()
            .chain(q.into_iter().zip(eight_q));
        for (chosen, eight) in pairs {
            if chosen > 1.005 * eight {
                failures.push(format!("dt {dt}: {chosen} % against 8 sweeps' {eight} %"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    assert_eq!(default, 1);
}
