//! Smooth roads are read at the samples only: a run whose step cannot resolve the road's
//! shortest feature (a bump, a sine's period, a chirp's highest frequency) is refused before any
//! work, by every run over a road. The reference for "would have been wrong": the bump's own
//! closed form, x = h·(1 − cos 2πs/L)/2, is 0 at every 1 ms sample of a 1 mm bump at 20 m/s
//! (it lasts 50 µs and starts at 0.1 s, a sample), so a coarse run could only answer z ≡ 0.

use suspension::full_car::{simulate_full_car, FullCarDamper, FullCarParams};
use suspension::lift_off::{simulate_with_contact, TireContact};
use suspension::road::{check_resolved, Bump, Chirp, Road, Sine, MIN_STEPS_PER_FEATURE};
use suspension::{simulate, ChangingStiffnessModel, DamperControl, RunOptions, SolverKind};

fn short_bump() -> Bump {
    Bump {
        height: 0.05,
        length: 1e-3,
        speed: 20.0,
        start: 0.1,
    }
}

fn opts(dt: f64) -> RunOptions {
    RunOptions {
        t_end: 0.2,
        dt,
        solver: SolverKind::Exact,
    }
}

#[test]
fn a_bump_between_two_samples_is_refused_and_a_fine_enough_step_sees_it() {
    let bump = short_bump();
    // Every 1 ms sample of the bump reads 0: the coarse run would be the flat road's.
    assert!((0..=200).all(|k| bump.x(k as f64 * 1e-3) == 0.0));
    let model = ChangingStiffnessModel::default();
    let e = simulate(&model, &bump, &opts(1e-3), DamperControl::Fixed, None).unwrap_err();
    let e = e.to_string();
    assert!(
        e.contains("dt") && e.contains("shortest feature lasts 5e-5 s"),
        "{e}"
    );
    // 10 µs steps: 5 over the bump, which lifts the wheel (y > 0 somewhere after the bump).
    let t = simulate(&model, &bump, &opts(1e-5), DamperControl::Fixed, None).unwrap();
    let y = t.series("y");
    assert!(
        y.iter().cloned().fold(0.0, f64::max) > 1e-5,
        "the bump is seen"
    );
}

#[test]
fn every_run_over_a_road_checks_it() {
    let bump = short_bump();
    let model = ChangingStiffnessModel::default();
    let coarse = opts(1e-3);
    let slack = simulate_with_contact(
        &model,
        &bump,
        &coarse,
        DamperControl::Fixed,
        TireContact::Slack,
    );
    assert!(slack.unwrap_err().to_string().contains("shortest feature"));
    let params = FullCarParams::default();
    let flat = suspension::road::Step {
        amplitude: 0.0,
        time: 0.0,
    };
    for (left, right) in [(&bump as &dyn Road, &flat as &dyn Road), (&flat, &bump)] {
        let e = simulate_full_car(&params, left, right, 20.0, &coarse, FullCarDamper::Fixed)
            .unwrap_err();
        assert!(e.to_string().contains("shortest feature"), "{e}");
    }
    // A batch refuses every case when one case's road is not resolved; no case runs.
    let cases = [
        suspension::batch::BatchCase {
            model,
            road: &flat as &dyn Road,
        },
        suspension::batch::BatchCase {
            model,
            road: &bump as &dyn Road,
        },
    ];
    let runs = suspension::batch::simulate_batch(&cases, &coarse);
    assert_eq!(runs.len(), 2);
    assert!(runs.iter().all(|r| r
        .as_ref()
        .unwrap_err()
        .to_string()
        .contains("shortest feature")));
}

/// The limit is Nyquist's, more than two steps a feature, on each smooth road; roads with no
/// time scale of their own (steps, CSV profiles) are never refused.
#[test]
fn the_limit_is_more_than_two_steps_over_the_shortest_feature() {
    assert_eq!(MIN_STEPS_PER_FEATURE, 2.0);
    let dt = 1e-3;
    let sine = |frequency| Sine {
        amplitude: 0.01,
        frequency,
    };
    assert!(check_resolved(&sine(490.0), dt).is_ok()); // 2.04 steps a period
    assert!(check_resolved(&sine(500.0), dt).is_err()); // exactly 2: every sample can read 0
    assert!(check_resolved(&sine(510.0), dt).is_err());
    let chirp = |f0, f1| Chirp {
        amplitude: 0.01,
        f0,
        f1,
        duration: 1.0,
    };
    assert!(check_resolved(&chirp(0.5, 490.0), dt).is_ok());
    assert!(check_resolved(&chirp(510.0, 0.5), dt).is_err()); // its highest frequency first
    assert!(check_resolved(&chirp(0.5, 510.0), dt).is_err());
    let bump = |length| Bump {
        height: 0.05,
        length,
        speed: 10.0,
        start: 0.1,
    };
    assert!(check_resolved(&bump(0.021), dt).is_ok()); // 2.1 ms
    assert!(check_resolved(&bump(0.019), dt).is_err());
    // rapier's 1/60 s over the default bump (0.5 m at 10 m/s: 50 ms, 3 steps) is taken.
    assert!(check_resolved(&Bump::default(), 1.0 / 60.0).is_ok());
    assert!(check_resolved(&suspension::road::Step::default(), 10.0).is_ok());
}
