//! The rapier quarter-car rig against the core's standalone quarter car.

mod common;

use common::{core_z, native_rig, rms_error};
use suspension::road::{Bump, Road, Sine, Step};

fn compare<R: Road + Clone + 'static>(name: &str, road: R, dt: f64, t_end: f64) -> f64 {
    let mut rig = native_rig(road.clone(), dt);
    let samples = rig.run(t_end).unwrap();
    assert!(
        samples.iter().all(|s| s.z.is_finite() && s.y.is_finite()),
        "{name}: not finite"
    );
    let reference = core_z(&road, dt, t_end);
    let (rms, peak) = rms_error(&samples, &reference);
    let rel = rms / peak;
    println!(
        "{name} dt={dt:.6}: RMS error {rms:.3e} m, peak {peak:.3e} m, {:.3} % of peak",
        rel * 100.0
    );
    rel
}

fn validation_bump() -> Bump {
    Bump {
        height: 0.02,
        length: 2.0,
        speed: 10.0,
        start: 0.1,
    }
}

/// Runs one road at a step and returns the relative RMS error.
type Case = Box<dyn Fn(f64) -> f64>;

fn roads() -> Vec<(&'static str, Case)> {
    vec![
        (
            "step",
            Box::new(|dt| compare("step", Step::default(), dt, 3.0)),
        ),
        (
            "sine 1 Hz",
            Box::new(|dt| {
                compare(
                    "sine 1 Hz",
                    Sine {
                        amplitude: 0.01,
                        frequency: 1.0,
                    },
                    dt,
                    5.0,
                )
            }),
        ),
        (
            "sine 8 Hz",
            Box::new(|dt| {
                compare(
                    "sine 8 Hz",
                    Sine {
                        amplitude: 0.01,
                        frequency: 8.0,
                    },
                    dt,
                    3.0,
                )
            }),
        ),
        (
            "bump",
            Box::new(|dt| compare("bump", validation_bump(), dt, 3.0)),
        ),
    ]
}

#[test]
fn one_millisecond_within_one_percent_of_peak() {
    for (name, run) in roads() {
        let rel = run(1e-3);
        assert!(
            rel < 0.01,
            "{name}: RMS error {:.3} % of peak at 1 ms",
            rel * 100.0
        );
    }
}

#[test]
fn sixtieth_of_a_second_is_stable() {
    for (name, run) in roads() {
        let rel = run(1.0 / 60.0);
        // Stable and bounded: the error is reported, and must stay below the response itself.
        assert!(
            rel < 1.0,
            "{name}: RMS error {:.1} % of peak at 1/60 s",
            rel * 100.0
        );
    }
}

#[test]
fn lift_off_goes_slack() {
    // The default bump (5 cm over 0.5 m at 10 m/s) throws the wheel off the road.
    for dt in [1e-3, 1.0 / 60.0] {
        let mut rig = native_rig(Bump::default(), dt);
        let samples = rig.run(2.0).unwrap();
        let tyre = rig.set.tyre(rig.tyre()).unwrap();
        assert!(
            samples.iter().all(|s| s.z.is_finite() && s.z.abs() < 0.2),
            "dt {dt}: unbounded"
        );
        let min = samples
            .iter()
            .map(|s| s.tyre_force)
            .fold(f64::INFINITY, f64::min);
        let flights = samples.iter().filter(|s| s.tyre_force == 0.0).count();
        println!("dt {dt}: min tyre force {min:.3} N, {flights} samples in flight");
        assert!(flights > 0, "dt {dt}: the wheel never left the road");
        assert!(
            min > -1e-6 * tyre.params().static_load,
            "dt {dt}: the tyre pulled ({min} N)"
        );
    }
}
