//! Mutation-testing kills for the state handling of `src/solver.rs` (`restore`, `reset`,
//! `settle_on`; see `docs/mutants-rest.md`): each against what the state must be (rest,
//! static equilibrium solved here, a run resumed bit for bit), not against the code checked.

use suspension::road::Sine;
use suspension::solver::SolverSnapshot;
use suspension::{
    ChangingStiffnessModel, PassiveModel, QuarterCarModel, QuarterCarSolver, SolverKind,
};

const ROAD: Sine = Sine {
    amplitude: 0.01,
    frequency: 3.0,
};

fn run<M: QuarterCarModel<N> + Clone, const N: usize>(
    s: &mut QuarterCarSolver<M, N>,
    steps: usize,
) {
    for _ in 0..steps {
        s.advance_on(&ROAD, 1e-3).expect("step");
    }
}

/// A snapshot restored into a solver with another damper resumes the run bit for bit (so the
/// damper's dynamics come with it); a snapshot with a non-finite time, road or state entry,
/// or a bad damper, is refused and changes nothing.
#[test]
fn restore_resumes_bit_for_bit_and_refuses_bad_snapshots() {
    let model = ChangingStiffnessModel::default();
    let mut a = QuarterCarSolver::new(model.with_damper(1500.0), SolverKind::Exact).unwrap();
    a.settle_on(0.0).unwrap();
    run(&mut a, 50);
    let snap = a.snapshot();
    run(&mut a, 50);
    let mut b = QuarterCarSolver::new(model.with_damper(300.0), SolverKind::Exact).unwrap();
    b.settle_on(0.0).unwrap();
    run(&mut b, 7);
    b.restore(&snap).unwrap();
    assert_eq!(b.damper(), 1500.0);
    assert_eq!(b.time(), snap.time);
    run(&mut b, 50);
    assert_eq!(b.snapshot(), a.snapshot());
    assert_eq!(b.outputs(), a.outputs());

    let before = b.snapshot();
    let bad: Vec<(&str, SolverSnapshot<6>)> = vec![
        (
            "q[0] NaN",
            SolverSnapshot {
                q: snap.q.map(|v| v * f64::NAN),
                ..snap
            },
        ),
        ("q[5] ∞", {
            let mut s = snap;
            s.q[5] = f64::INFINITY;
            s
        }),
        (
            "x NaN",
            SolverSnapshot {
                x: f64::NAN,
                ..snap
            },
        ),
        (
            "x ∞",
            SolverSnapshot {
                x: f64::INFINITY,
                ..snap
            },
        ),
        (
            "time NaN",
            SolverSnapshot {
                time: f64::NAN,
                ..snap
            },
        ),
        (
            "time ∞",
            SolverSnapshot {
                time: f64::INFINITY,
                ..snap
            },
        ),
        (
            "road velocity NaN",
            SolverSnapshot {
                x_dot: f64::NAN,
                ..snap
            },
        ),
        (
            "damper NaN",
            SolverSnapshot {
                damper: f64::NAN,
                ..snap
            },
        ),
        (
            "damper < 0",
            SolverSnapshot {
                damper: -1.0,
                ..snap
            },
        ),
    ];
    for (what, s) in bad {
        assert!(b.restore(&s).is_err(), "{what} accepted");
        assert_eq!(b.snapshot(), before, "{what} changed the solver");
    }
    // One bad state entry alone (time and road finite) is refused too.
    let mut one = snap;
    one.q[2] = f64::NAN;
    assert!(b.restore(&one).is_err());
    assert_eq!(b.snapshot(), before);
}

/// `reset` is rest at time 0 over a flat road with the damper kept: the state is zero and the
/// run from there is a fresh solver's bit for bit.
#[test]
fn reset_is_rest_at_time_zero_with_the_damper_kept() {
    let model = PassiveModel::default();
    let mut a = QuarterCarSolver::new(model.with_damper(900.0), SolverKind::Exact).unwrap();
    a.settle_on(0.0).unwrap();
    run(&mut a, 40);
    assert!(a.state().amax() > 1e-4);
    a.reset();
    assert_eq!(a.time(), 0.0);
    assert_eq!(a.road(), 0.0);
    assert_eq!(a.damper(), 900.0);
    assert!(a.state().iter().all(|v| *v == 0.0), "{:?}", a.state());
    let mut fresh = QuarterCarSolver::new(model.with_damper(900.0), SolverKind::Exact).unwrap();
    fresh.settle_on(0.0).unwrap();
    run(&mut a, 40);
    run(&mut fresh, 40);
    assert_eq!(a.snapshot(), fresh.snapshot());
}

/// Static equilibrium over a road at x0: every body raised by x0, at rest (both models; the
/// residual |A·s + b·x0| ≤ 1e-15, measured 6.7e-16; z, y, z1 measured exactly x0); time and
/// damper kept; from rest on x0 = 0 every state entry is +0.
#[test]
fn settle_on_raises_every_body_by_the_road_height() {
    let cs = ChangingStiffnessModel::default();
    let mut s = QuarterCarSolver::new(cs.with_damper(1200.0), SolverKind::Exact).unwrap();
    s.settle_on(0.0).unwrap();
    run(&mut s, 30);
    let t = s.time();
    s.settle_on(0.05).unwrap();
    assert_eq!((s.time(), s.damper(), s.road()), (t, 1200.0, 0.05));
    let o = s.outputs();
    for (name, v) in [("z", o.z), ("y", o.y), ("z1", o.z1)] {
        assert!((v - 0.05).abs() <= 1e-15, "{name} = {v}");
    }
    for (name, v) in [("z_dot", o.z_dot), ("y_dot", o.y_dot), ("z1_dot", o.z1_dot)] {
        assert!(v.abs() <= 1e-15, "{name} = {v}");
    }
    let lin = cs.linear_model(1200.0);
    let r = lin.a * s.state() + lin.b * 0.05;
    assert!(r.amax() <= 1e-15, "residual {r}");

    let p = PassiveModel::default();
    let mut s = QuarterCarSolver::new(p.with_damper(800.0), SolverKind::Exact).unwrap();
    s.settle_on(-0.02).unwrap();
    let o = s.outputs();
    assert!(
        (o.z + 0.02).abs() <= 1e-15 && (o.y + 0.02).abs() <= 1e-15,
        "{o:?}"
    );
    s.settle_on(0.0).unwrap();
    assert!(
        s.state().iter().all(|v| v.to_bits() == 0),
        "{:?}",
        s.state()
    );
    // The solve gives −0 for the CS car's z1 entry (seen): the snapshot, which a state file
    // or an FMU state serializes, holds +0.
    let mut s = QuarterCarSolver::new(cs.with_damper(1200.0), SolverKind::Exact).unwrap();
    s.settle_on(0.0).unwrap();
    assert!(
        s.state().iter().all(|v| v.to_bits() == 0),
        "{:?}",
        s.state()
    );
    let q = s.snapshot().q;
    assert!(q.iter().all(|v| v.to_bits() == 0), "{q:?}");
}
