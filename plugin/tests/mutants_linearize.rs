//! The probed step response of `suspension_rapier::linearize` against an independent reference:
//! m3's equation re-typed here and integrated by a finely stepped RK4 with the mount motion
//! linear over the step (what the Shock interface promises), and the closed forms of the
//! helpers. Written for the mutants that the coupling tests let through (docs/mutants-plugin.md).

#![allow(clippy::needless_range_loop)] // matrices indexed as in the equations

mod common;

use common::reference::Reference;
use suspension_rapier::linearize::{
    end_mounts, implicitness, probe_force, probe_step, JacobianCache, StepResponse,
};
use suspension_rapier::{MountMotion, NativeShock, ShockBackend, ShockParams};

/// Table 1's shock with a preload (N), k1, k2, m3 as in the paper.
fn params() -> ShockParams {
    ShockParams {
        m3: 1.0,
        k1: 5190.0,
        k2: 49050.0,
        preload: 1962.0,
    }
}

/// A shock and its reference away from rest: mounts moved and m3 stepped off its equilibrium
/// (the same three steps in both), so that every term of the response is non-zero.
fn moved(c1: f64) -> (NativeShock, Reference) {
    let start = MountMotion {
        x_chassis: 0.012,
        v_chassis: 0.3,
        x_wheel: -0.02,
        v_wheel: -0.7,
    };
    let mut shock = NativeShock::new(params(), c1).unwrap();
    shock.set_mounts(start).unwrap();
    let mut r = Reference {
        p: params(),
        c1,
        z1: 0.0,
        z1_dot: 0.0,
        m: start,
    };
    for (k, h) in [2e-3, 1e-3, 3e-3].into_iter().enumerate() {
        let m = shock.mounts();
        let end = MountMotion {
            x_chassis: m.x_chassis + h * (0.2 - 0.1 * k as f64),
            v_chassis: 0.2 - 0.1 * k as f64,
            x_wheel: m.x_wheel + h * 0.4,
            v_wheel: 0.4 + 0.3 * k as f64,
        };
        shock.advance(h, end).unwrap();
        r.advance(h, end, 4000);
    }
    (shock, r)
}

#[test]
fn end_mounts_move_positions_by_h_times_the_end_velocities() {
    let start = MountMotion {
        x_chassis: 0.25,
        v_chassis: -3.0,
        x_wheel: -0.5,
        v_wheel: 7.0,
    };
    let e = end_mounts(&start, 0.125, 2.0, -4.0);
    // Dyadic numbers: exact.
    assert_eq!(
        e,
        MountMotion {
            x_chassis: 0.25 + 0.125 * 2.0,
            v_chassis: 2.0,
            x_wheel: -0.5 - 0.125 * 4.0,
            v_wheel: -4.0,
        }
    );
}

#[test]
fn forces_at_is_the_affine_model_around_the_prediction() {
    let r = StepResponse {
        predicted: [0.5, -1.0],
        force: [10.0, -20.0],
        jacobian: [[2.0, 3.0], [5.0, 7.0]],
    };
    // d = (1.5 − 0.5, 2 + 1) = (1, 3): f = (10 + 2 + 9, −20 + 5 + 21), exact in binary.
    assert_eq!(r.forces_at([1.5, 2.0]), [21.0, 6.0]);
    assert_eq!(r.forces_at(r.predicted), r.force);
}

#[test]
fn the_jacobian_cache_holds_one_step_and_damper() {
    let mut cache = JacobianCache::default();
    assert_eq!(cache.get(1e-3, 2000.0), None);
    let j = [[1.0, -2.0], [3.0, -4.0]];
    cache.insert(1e-3, 2000.0, j);
    assert_eq!(cache.get(1e-3, 2000.0), Some(j));
    assert_eq!(cache.get(2e-3, 2000.0), None);
    assert_eq!(cache.get(1e-3, 2001.0), None);
    cache.insert(2e-3, 500.0, [[0.0; 2]; 2]);
    assert_eq!(cache.get(1e-3, 2000.0), None);
    assert_eq!(cache.get(2e-3, 500.0), Some([[0.0; 2]; 2]));
}

#[test]
fn probed_forces_and_jacobian_match_the_retyped_equations() {
    // Two steps: 1 ms (resolved) and 1/60 s; two dampers; end velocities away from the start.
    for (h, c1) in [(1e-3, 2239.2128), (1.0 / 60.0, 600.0)] {
        let (mut shock, reference) = moved(c1);
        let before = (shock.outputs(), shock.mounts(), shock.time(), shock.c1());
        let v = [0.35, -0.9];
        let r = probe_step(&mut shock, h, v).unwrap();
        let f = probe_force(&mut shock, h, v).unwrap();
        // Probing leaves the backend as it was.
        assert_eq!(
            (shock.outputs(), shock.mounts(), shock.time(), shock.c1()),
            before
        );
        let want = reference.end_forces(h, v);
        // The Jacobian from the reference by central differences (the response is affine).
        let dv = 0.5;
        let mut jac = [[0.0; 2]; 2];
        for j in 0..2 {
            let (mut up, mut down) = (v, v);
            up[j] += dv;
            down[j] -= dv;
            let (fu, fd) = (reference.end_forces(h, up), reference.end_forces(h, down));
            for i in 0..2 {
                jac[i][j] = (fu[i] - fd[i]) / (2.0 * dv);
            }
        }
        let scale = want[0].abs().max(want[1].abs());
        println!(
            "h {h:.5} c1 {c1}: forces {:?} vs {want:?}, J {:?} vs {jac:?}",
            r.force, r.jacobian
        );
        assert_eq!(r.predicted, v);
        assert_eq!(f, r.force, "one probe and three probes agree on f(p)");
        for i in 0..2 {
            // Measured: 2.7e-12 N, 1.8e-15 of the largest force (rounding: RK4 with 4000
            // substeps against the core's exponential). At rounding level 1.5× would flake, so
            // 1e-13 of it (0.14 mN); any lost term or sign moves a force by more than 1 N.
            assert!(
                (r.force[i] - want[i]).abs() < 1e-13 * scale,
                "force {i}: {} vs {}",
                r.force[i],
                want[i]
            );
            for j in 0..2 {
                // Entries 17 to 903 N·s/m; measured at most 1.6e-12 N·s/m (rounding of the
                // unit-probe differences of forces near 1.4e3 N): bound 1e-10 N·s/m.
                assert!(
                    (r.jacobian[i][j] - jac[i][j]).abs() < 1e-10,
                    "J[{i}][{j}]: {} vs {}",
                    r.jacobian[i][j],
                    jac[i][j]
                );
            }
        }
        // And the affine model reproduces a real step elsewhere.
        let w = [-1.25, 0.6];
        let (got, want) = (r.forces_at(w), reference.end_forces(h, w));
        for i in 0..2 {
            // The same rounding, with the Jacobian's times a velocity change of 2 m/s.
            assert!((got[i] - want[i]).abs() < 1e-12 * scale, "affine {i}");
        }
    }
}

#[test]
fn implicitness_has_its_closed_form_and_edges() {
    // θ = clamp(1/2 − 1/(2n), 0, 1/2) for finite n > 0, 0 for finite n ≤ 0, 1/2 otherwise.
    for n in [1e-3f64, 0.5, 1.0, 1.5, 2.0, 4.0, 10.0, 1e6] {
        let want = (0.5 - 0.5 / n).clamp(0.0, 0.5);
        assert!((implicitness(n) - want).abs() < 1e-15, "n = {n}");
    }
    assert_eq!(implicitness(2.0), 0.25);
    assert_eq!(implicitness(0.0), 0.0);
    assert_eq!(implicitness(-3.0), 0.0);
    assert_eq!(implicitness(f64::NAN), 0.5);
    assert_eq!(implicitness(f64::NEG_INFINITY), 0.5);
    assert_eq!(implicitness(f64::INFINITY), 0.5);
}
