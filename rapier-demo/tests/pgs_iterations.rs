//! How many PGS iterations the car needs: the accuracy of the coupled car against the core's
//! linear full car (the validation scenario of `validation.rs`) for 1, 2, 4 and 8 iterations,
//! at 1 ms and at rapier's default 1/60 s.

use rapier_demo::car::{CarParams, Corner};
use rapier_demo::record::run;
use rapier_demo::reference::{full_car, full_car_corner, z_error_percent_of_peak};
use rapier_demo::road::TwoTrackRoad;
use rapier_demo::scenario::DamperSetting;
use rapier_demo::shock_car::{Backend, ShockCar, ShockCarOptions};
/// Worst corner z RMS error against the full car [% of peak] and the wall time per step [µs].
fn worst_error(pgs: usize, dt: f64) -> (f64, f64) {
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
    let t = std::time::Instant::now();
    let rec = run(&mut sim, 3.0).expect("run");
    let per_step = t.elapsed().as_secs_f64() * 1e6 / (3.0 / dt);
    let reference = full_car(&car, &road, &damper, 3.0, dt).expect("reference");
    let worst = Corner::ALL
        .iter()
        .map(|c| {
            z_error_percent_of_peak(rec.corner(*c), &full_car_corner(&reference, *c))
                .expect("error")
        })
        .fold(0.0, f64::max);
    (worst, per_step)
}

/// Measured with the car a plugin `Vehicle` (plg4; worst corner, % of peak; 1, 4, 8 sweeps):
/// 1 ms 0.2086, 0.2086, 0.2086; 1/60 s 5.9159, 5.9159, 5.9159 (equal to 4 digits), and 1, 2
/// and 4 sweeps all hold the car at rest on a flat road to 5e-16 m at both steps. The default
/// (4) and a single sweep are asserted within 0.5 % of 8 sweeps' error at both steps. (The
/// hand-built car before it measured 1 ms 0.2121, 0.2105, 0.2105 and 1/60 s 7.632, 5.905,
/// 5.904, and sagged 25 µm at rest with 2 sweeps: the vehicle computes the bodies' mass
/// properties before the first step, whose strut forces otherwise act as torques about the
/// world origin, most likely the difference; not isolated.) Instructions per step (callgrind,
/// this test's runs, mostly 1 ms): 104.9 k hand-built, 105.6 k as a `Vehicle`.
#[test]
fn four_pgs_iterations_are_as_accurate_as_eight() {
    let default = ShockCarOptions::default().pgs_iterations;
    assert_eq!(default, 4);
    for dt in [1e-3, 1.0 / 60.0] {
        let (eight, _) = worst_error(8, dt);
        let (chosen, us) = worst_error(default, dt);
        let (one, _) = worst_error(1, dt);
        println!("dt {dt:.5}: 8 sweeps {eight:.4} %, {default} sweeps {chosen:.4} % ({us:.1} µs/step), 1 sweep {one:.4} %");
        assert!(chosen <= 1.005 * eight, "dt {dt}: {chosen} against {eight}");
        assert!(
            one <= 1.005 * eight,
            "dt {dt}: one sweep {one} against {eight}"
        );
    }
}
