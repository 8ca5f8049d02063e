#![cfg(feature = "nonlinear")]
//! Mutation-testing kills for the nonlinear car's run loop, `NonlinearCar::simulate` in
//! `src/nonlinear.rs` (see `docs/mutants-core.md`): the work bound checked before any work and
//! the rule that merges a breakpoint with an output time or the run's start. The expected
//! figures are typed here from the documented rules, not computed by the code under test.

use suspension::nonlinear::{NonlinearCar, NonlinearError, SolveStats, StiffSettings};
use suspension::road::Road;
use suspension::{ChangingStiffnessParams, RunOptions};

/// 1 cm steps at the times `at`, written out here (their breakpoints reported in the open
/// interval, unsorted as the trait allows).
struct Jumps {
    at: Vec<f64>,
}

impl Road for Jumps {
    fn x(&self, t: f64) -> f64 {
        0.01 * self.at.iter().filter(|&&a| t >= a).count() as f64
    }
    fn x_left(&self, t: f64) -> f64 {
        0.01 * self.at.iter().filter(|&&a| t > a).count() as f64
    }
    fn x_dot(&self, _t: f64) -> f64 {
        0.0
    }
    fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        self.at
            .iter()
            .copied()
            .filter(|&a| a > t0 && a < t1)
            .collect()
    }
    fn describe(&self) -> String {
        format!("1 cm steps at {:?} s", self.at)
    }
}

/// One 1 cm step at `at`.
fn jump_at(at: f64) -> Jumps {
    Jumps { at: vec![at] }
}

fn car() -> NonlinearCar {
    NonlinearCar::new(&ChangingStiffnessParams::default(), None, None).unwrap()
}

fn run(
    road: &dyn Road,
    t_end: f64,
    dt: f64,
    max_steps: usize,
) -> Result<SolveStats, NonlinearError> {
    let opts = RunOptions {
        t_end,
        dt,
        ..RunOptions::default()
    };
    let settings = StiffSettings {
        max_steps,
        ..StiffSettings::default()
    };
    car()
        .simulate(road, &opts, &settings)
        .map(|(_, stats)| stats)
}

/// More output steps than `max_steps` can never be taken (each output time is at least one
/// integrator step): refused before any work, at t = 0. Exactly `max_steps` output steps are
/// not refused up front (the run may still run out later, at a time past 0).
#[test]
fn more_output_steps_than_max_steps_are_refused_before_any_work() {
    let road = jump_at(10.0);
    for (n_out, max_steps) in [(4, 3), (40, 39)] {
        match run(&road, n_out as f64 * 0.25, 0.25, max_steps) {
            Err(NonlinearError::TooManySteps { max_steps: m, time }) => {
                assert_eq!((m, time), (max_steps, 0.0), "{n_out} outputs, {max_steps}");
            }
            other => panic!("{n_out} outputs, max_steps {max_steps}: {other:?}"),
        }
    }
    for n in [3, 39] {
        match run(&road, n as f64 * 0.25, 0.25, n) {
            Ok(_) => {}
            Err(NonlinearError::TooManySteps { max_steps, time }) => {
                assert_eq!(max_steps, n);
                assert!(time > 0.0, "{n} outputs, max_steps {n}: refused up front");
            }
            Err(e) => panic!("{n}: {e}"),
        }
    }
}

/// The merging tolerance typed from `simulate`'s rule: times closer than
/// 1e-9·dt + 1e4·ε·(t_final + dt) are one time.
fn tol(dt: f64, t_final: f64) -> f64 {
    1e-9 * dt + 1e4 * f64::EPSILON * (t_final + dt)
}

/// A jump just inside the tolerance of the last output time (or of the start) is that time:
/// one piece, one restart; just beyond it, its own piece: two restarts. dt = 0.25 s and one
/// output step (t_final = dt, t_final + dt = 0.5: neither 1, so that each `*` of the rule and
/// its `/` differ); the windows between the rule's tolerance and its mutants' are ≥ 9.7e-13 s
/// wide (10⁴ ulps of 0.25 s), the jumps put 5e-13 s inside and outside. Exact counts: no
/// tolerance needed.
#[test]
fn a_breakpoint_within_the_tolerance_of_an_output_time_is_that_time() {
    let dt = 0.25;
    let tol = tol(dt, dt);
    // The rule's tolerance: 2.5e-10 + 1.11e-12 s; with (t_final − dt) 2.5e-10, with
    // (t_final·dt) 2.5014e-10, with ε/(t_final + dt) 2.5444e-10, with 1e-9/dt 4e-9.
    assert!((tol - 2.5111e-10).abs() < 1e-14, "{tol:e}");
    for (delta, restarts) in [
        (0.4 * tol, 1),
        (tol - 5e-13, 1),
        (tol + 5e-13, 2),
        (1e-9, 2),
        (1e-7, 2),
    ] {
        for at in [dt - delta, delta] {
            let stats = run(&jump_at(at), dt, dt, 100_000).unwrap();
            assert_eq!(stats.restarts, restarts, "jump at {at} (δ = {delta:e})");
        }
    }
}

/// Two breakpoints closer than the tolerance are one piece end (the second adds no restart);
/// farther apart each ends a piece. Inside the run, at 0.1 s and 0.1 s + δ (listed in reverse:
/// the run sorts them), dt = 0.25 s. Exact counts.
#[test]
fn breakpoints_closer_than_the_tolerance_are_one_piece_end() {
    let dt = 0.25;
    let tol = tol(dt, dt);
    for (delta, restarts) in [
        (0.0, 2),
        (0.5 * tol, 2),
        (tol - 5e-13, 2),
        (2.0 * tol, 3),
        (0.05, 3),
    ] {
        let road = Jumps {
            at: vec![0.1 + delta, 0.1],
        };
        let stats = run(&road, dt, dt, 100_000).unwrap();
        assert_eq!(stats.restarts, restarts, "δ = {delta:e}");
    }
}
