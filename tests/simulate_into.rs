//! `simulate_into` against `simulate`: the same samples bit for bit into a reused trajectory
//! (whose storage is kept), a refused run leaves the trajectory as it was, a run that fails
//! during its steps leaves it empty.

use suspension::road::{Road, Sine, Step};
use suspension::{
    simulate, simulate_into, ChangingStiffnessModel, DamperControl, RunOptions, SolverError,
    Trajectory,
};

fn bits(t: &Trajectory) -> Vec<u64> {
    let mut v: Vec<u64> = t.time.iter().map(|x| x.to_bits()).collect();
    for o in &t.outputs {
        v.extend(o.values().iter().map(|x| x.to_bits()));
    }
    v.extend(
        t.road
            .iter()
            .chain(&t.damper)
            .chain(&t.energy)
            .map(|x| x.to_bits()),
    );
    v.extend(t.airborne.iter().map(|b| u64::from(*b)));
    v
}

#[test]
fn simulate_into_is_simulate_bit_for_bit_and_reuses_storage() {
    let model = ChangingStiffnessModel::default();
    let opts = RunOptions {
        t_end: 2.0,
        ..RunOptions::default()
    };
    let sine = Sine {
        amplitude: 0.01,
        frequency: 3.0,
    };
    let roads: [&dyn Road; 2] = [&Step::default(), &sine];
    let mut traj = Trajectory::default();
    for road in roads {
        let want = simulate(&model, road, &opts, DamperControl::Fixed, None).unwrap();
        for _ in 0..2 {
            simulate_into(&model, road, &opts, DamperControl::Fixed, None, &mut traj).unwrap();
            assert_eq!(traj.time.len(), 2001);
            assert!(bits(&traj) == bits(&want), "{}", road.describe());
        }
    }
    // The storage of the first run is kept (no reallocation for a run of the same length).
    let ptr = traj.outputs.as_ptr();
    simulate_into(&model, &sine, &opts, DamperControl::Fixed, None, &mut traj).unwrap();
    assert_eq!(traj.outputs.as_ptr(), ptr);
}

#[test]
fn a_refused_run_leaves_the_trajectory_and_a_failed_one_empties_it() {
    let model = ChangingStiffnessModel::default();
    let opts = RunOptions {
        t_end: 1.0,
        ..RunOptions::default()
    };
    let mut traj = Trajectory::default();
    simulate_into(
        &model,
        &Step::default(),
        &opts,
        DamperControl::Fixed,
        None,
        &mut traj,
    )
    .unwrap();
    let kept = bits(&traj);
    // Refused before work: options, the damper at t = 0, a road that is not finite at 0.
    let bad_opts = RunOptions {
        dt: f64::NAN,
        ..opts
    };
    assert!(simulate_into(
        &model,
        &Step::default(),
        &bad_opts,
        DamperControl::Fixed,
        None,
        &mut traj
    )
    .is_err());
    let nan_step = Step {
        amplitude: f64::NAN,
        time: 0.0,
    };
    assert!(simulate_into(
        &model,
        &nan_step,
        &opts,
        DamperControl::Fixed,
        None,
        &mut traj
    )
    .is_err());
    let bad_damper = DamperControl::Callback(Box::new(|_, _| -1.0));
    assert!(simulate_into(&model, &Step::default(), &opts, bad_damper, None, &mut traj).is_err());
    assert!(bits(&traj) == kept);
    // Failing at t = 0.5 s (the road turns NaN): nothing that looks like a run is left.
    let late = Step {
        amplitude: f64::NAN,
        time: 0.5,
    };
    let e = simulate_into(&model, &late, &opts, DamperControl::Fixed, None, &mut traj).unwrap_err();
    assert!(matches!(e, SolverError::InvalidRoad(..)), "{e:?}");
    assert!(traj.time.is_empty() && traj.outputs.is_empty() && traj.energy.is_empty());
    // `simulate` returns the same error (NaN ≠ NaN: compared as text).
    assert_eq!(
        simulate(&model, &late, &opts, DamperControl::Fixed, None)
            .unwrap_err()
            .to_string(),
        e.to_string()
    );
}
