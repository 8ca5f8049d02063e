//! `fmu/src/controller.rs` through the `Model` trait where `fmu/tests/controller.rs` leaves it
//! loose (survivors of cargo-mutants, see docs/mutants-fmu.md): an empty saved state, the
//! refusal of Model Exchange and of continuous states, a step with moving inputs and the
//! rollback of a snapshot. Every check is exact (names, NaN, equality of saved states).

use suspension_fmu::controller::{ControllerFmu, VARIABLES, VR_C1};
use suspension_fmu::model::Model;

/// The controller's start values (its default law and bounds).
fn values() -> Vec<f64> {
    VARIABLES.iter().map(|v| v.start.unwrap_or(0.0)).collect()
}

fn configured() -> ControllerFmu {
    let mut c = ControllerFmu::default();
    c.configure(&values()).unwrap();
    c
}

#[test]
fn an_empty_state_unconfigures_the_controller_and_model_exchange_and_states_are_refused() {
    let v = values();
    let mut c = configured();
    assert!(c.output(VR_C1).is_finite());
    assert_eq!(c.save().len(), 1);
    c.load(&v, &[]).unwrap();
    assert!(c.save().is_empty());
    assert!(c.output(VR_C1).is_nan());
    let e = configured().linearizable().unwrap_err();
    assert!(e.contains("Co-Simulation only"), "{e}");
    // No continuous states: none accepted, any refused.
    assert!(configured().set_states(&[]).is_ok());
    let e = configured().set_states(&[0.0]).unwrap_err();
    assert!(e.contains("no continuous states"), "{e}");
}

#[test]
fn a_step_with_moving_inputs_changes_c1_and_a_snapshot_takes_it_back() {
    let mut c = configured();
    let before = c.save();
    let snap = c.snapshot();
    assert!(snap.is_some());
    // The body moving up at 0.5 m/s with the damper extending (z, z1 velocities 0.5, the
    // wheel at rest) and z̈ = 1: every law but groundhook asks for more than at rest.
    let mut end = values();
    end[..4].copy_from_slice(&[0.5, 0.0, 0.5, 1.0]);
    let der = vec![0.0; end.len()];
    // A step's c1 is computed from the inputs at its start (the master's values at t_k):
    // the first step takes the new inputs in, the second acts on them.
    c.step(1e-3, &end, &der).unwrap();
    assert_eq!(c.save(), before);
    c.step(1e-3, &end, &der).unwrap();
    assert_ne!(c.save(), before, "c1 at rest {before:?}");
    c.restore(snap.as_ref());
    assert_eq!(c.save(), before);
}
