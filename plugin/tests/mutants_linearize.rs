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

#[test]
fn the_native_backend_reports_sets_and_restores_what_it_was_given() {
    // Not Table 1 (whose values are the defaults): every field distinct.
    let p = ShockParams {
        m3: 1.7,
        k1: 6100.0,
        k2: 30_500.0,
        preload: 845.0,
    };
    let mut shock = NativeShock::new(p, 1500.0).unwrap();
    assert_eq!(shock.params(), p);
    assert_eq!(*shock.shock().params(), p);
    assert_eq!(shock.c1(), 1500.0);
    shock.set_c1(700.0).unwrap();
    assert_eq!((shock.c1(), shock.shock().c1()), (700.0, 700.0));
    let start = MountMotion {
        x_chassis: 0.01,
        v_chassis: 0.2,
        x_wheel: -0.03,
        v_wheel: -0.5,
    };
    shock.set_mounts(start).unwrap();
    assert_eq!(shock.mounts(), start);
    // At rest with m3 at 0: the forces from the mounts alone, re-typed (the damper's relative
    // velocity is −ẏ): f_c = −k1(z − y) − k2·z + P, f_w = k1(z − y) − c1·ẏ − P.
    let o = shock.outputs();
    let want_c = -p.k1 * 0.04 - p.k2 * 0.01 + p.preload;
    let want_w = p.k1 * 0.04 + 700.0 * 0.5 - p.preload;
    assert!((o.f_chassis - want_c).abs() < 1e-12 * p.k2 && (o.f_wheel - want_w).abs() < 1e-9);
    assert_eq!(o.travel, 0.04);
    // A step moves time, mounts and m3 (as the re-typed reference does).
    let end = end_mounts(&start, 2e-3, 0.1, 0.3);
    let mut r = Reference {
        p,
        c1: 700.0,
        z1: 0.0,
        z1_dot: 0.0,
        m: start,
    };
    shock.save().unwrap();
    shock.advance(2e-3, end).unwrap();
    r.advance(2e-3, end, 4000);
    assert_eq!((shock.time(), shock.mounts()), (2e-3, end));
    let o = shock.outputs();
    // m3 moved by ~1e-4 m; the reference's RK4 to 1e-15 m.
    assert!((o.z1 - r.z1).abs() < 1e-14 && (o.z1_dot - r.z1_dot).abs() < 1e-11);
    assert!(o.z1.abs() > 1e-6, "m3 must have moved");
    // Restore goes back to the saved state exactly; without a save it is refused.
    shock.restore().unwrap();
    assert_eq!(
        (shock.time(), shock.mounts(), shock.outputs().z1),
        (0.0, start, 0.0)
    );
    assert!(NativeShock::new(p, 1.0).unwrap().restore().is_err());
    // Refusals: a bad c1 or mounts or step changes nothing.
    assert!(shock.set_c1(-1.0).is_err());
    let bad = MountMotion {
        x_chassis: f64::NAN,
        ..start
    };
    assert!(shock.set_mounts(bad).is_err());
    assert!(shock.advance(-1e-3, end).is_err());
    assert!(shock.advance(1e-3, bad).is_err());
    assert_eq!(
        (shock.c1(), shock.mounts(), shock.time()),
        (700.0, start, 0.0)
    );
    // The trait's default has no response of its own (the probes step the backend).
    assert_eq!(shock.end_response(1e-3, [0.0, 0.0]).unwrap(), None);
}
