//! The strut's coupling checked term by term against re-typed equations: the forces it puts on
//! the bodies before a step ((1 − θ)·f(start) + θ·f(end), the damper switch's mean), its
//! motor, θ from the reduced mass, the travel it feeds the shock after the step, its stored
//! energy and accessors. A strut alone between two bodies on vertical slides (no tyre, no
//! gravity), so that the bodies' user forces are the strut's alone. Written for the mutants that
//! the validation tests let through (docs/mutants-plugin.md).

mod common;

use common::reference::Reference;
use suspension_rapier::rapier3d_f64::prelude::*;
use suspension_rapier::{NativeShock, ShockParams, StrutHandle, SuspensionSet};

const M1: f64 = 200.0;
/// Table 1's wheel, and a 2 kg one that the strut's damping at 1/60 s does not resolve.
const M2: f64 = 12.0;
const LIGHT_M2: f64 = 2.0;
const C1: f64 = 2239.2128;

fn params() -> ShockParams {
    ShockParams {
        m3: 1.0,
        k1: 5190.0,
        k2: 49050.0,
        preload: 300.0,
    }
}

struct Scene {
    world: PhysicsWorld,
    set: SuspensionSet,
    strut: StrutHandle,
    chassis: RigidBodyHandle,
    wheel: RigidBodyHandle,
    joint: ImpulseJointHandle,
}

impl Scene {
    /// Chassis 0.6 m up moving up, wheel (mass `m2`) 0.3 m up moving down, step `dt`.
    fn new(dt: f64) -> Self {
        Self::with_wheel(dt, M2)
    }

    fn with_wheel(dt: f64, m2: f64) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters = IntegrationParameters {
            dt,
            num_solver_iterations: 1,
            num_internal_pgs_iterations: 8,
            ..IntegrationParameters::default()
        };
        let body = |y: f64, v: f64, m: f64| {
            RigidBodyBuilder::dynamic()
                .enabled_translations(false, true, false)
                .lock_rotations()
                .can_sleep(false)
                .translation(Vector::new(0.0, y, 0.0))
                .linvel(Vector::new(0.0, v, 0.0))
                .additional_mass_properties(MassProperties::new(Vector::ZERO, m, Vector::splat(m)))
        };
        let chassis = world.insert_body(body(0.6, 0.3, M1));
        let wheel = world.insert_body(body(0.3, -0.7, m2));
        for b in [chassis, wheel] {
            world.bodies[b].recompute_mass_properties_from_colliders(&world.colliders);
        }
        let joint = world.impulse_joints.insert(
            chassis,
            wheel,
            PrismaticJointBuilder::new(Vector::Y)
                .local_anchor1(Vector::new(0.0, -0.3, 0.0))
                .contacts_enabled(false),
            true,
        );
        let mut set = SuspensionSet::new();
        let shock = NativeShock::new(params(), C1).unwrap();
        let strut = set
            .insert_strut(
                &world.bodies,
                &mut world.impulse_joints,
                joint,
                Box::new(shock),
            )
            .unwrap();
        Self {
            world,
            set,
            strut,
            chassis,
            wheel,
            joint,
        }
    }

    /// Prepares the next step (the strut's forces and motor are then set on the bodies).
    fn prepare(&mut self) {
        let w = &mut self.world;
        self.set
            .step(
                &mut w.bodies,
                &mut w.impulse_joints,
                &w.integration_parameters,
            )
            .unwrap();
    }

    /// Prepares, steps and completes `n` steps.
    fn run(&mut self, n: usize) {
        for _ in 0..n {
            self.prepare();
            self.world.step();
            self.set
                .sync(&self.world.bodies, &self.world.impulse_joints)
                .unwrap();
        }
    }

    fn h(&self) -> f64 {
        self.world.integration_parameters.dt
    }

    /// The reference shock in the strut's state now.
    fn reference(&self) -> Reference {
        let s = self.set.strut(self.strut).unwrap();
        let o = s.outputs();
        Reference {
            p: params(),
            c1: s.c1(),
            z1: o.z1,
            z1_dot: o.z1_dot,
            m: s.mounts(),
        }
    }

    /// The user forces along Y on (chassis, wheel).
    fn forces(&self) -> [f64; 2] {
        let b = &self.world.bodies;
        [b[self.chassis].user_force().y, b[self.wheel].user_force().y]
    }

    /// The bodies' velocities along Y (chassis, wheel).
    fn velocities(&self) -> [f64; 2] {
        let b = &self.world.bodies;
        [b[self.chassis].linvel().y, b[self.wheel].linvel().y]
    }

    /// The strut joint's motor (target velocity, damping, max force).
    fn motor(&self) -> (f64, f64, f64) {
        let m = self
            .world
            .impulse_joints
            .get(self.joint)
            .unwrap()
            .data
            .motors[0];
        (m.target_vel, m.damping, m.max_force)
    }
}

/// The m3 inertia of the drift frame that the strut applies at the chassis mount, −m3·Ġ (not
/// visible from outside): measured 0.017 N (1 ms) and 0.023 N (1/60 s) here, about m3·2ω·v_c
/// (ω = 0.03 rad/s); the chassis force is checked to 1.5× the larger, the wheel's to rounding.
const DRIFT_FORCE: f64 = 0.035;

#[test]
fn the_accessors_name_the_joint_and_its_bodies() {
    let mut sc = Scene::new(1e-3);
    sc.run(3);
    let s = sc.set.strut(sc.strut).unwrap();
    assert_eq!(s.chassis(), sc.chassis);
    assert_eq!(s.wheel(), sc.wheel);
    assert_eq!(s.joint(), sc.joint);
    assert_eq!(s.c1(), C1);
    assert_eq!(s.backend().c1(), C1);
    assert_eq!(s.outputs(), s.backend().outputs());
    assert_eq!(s.mounts(), s.backend().mounts());
    assert_eq!(s.backend().time(), 3.0 * 1e-3);
}

#[test]
fn stored_energy_is_the_springs_and_m3s_kinetic_energy() {
    let mut sc = Scene::new(1e-3);
    sc.run(40);
    let s = sc.set.strut(sc.strut).unwrap();
    let (o, m, p) = (s.outputs(), s.mounts(), params());
    // ½k1(z − y)² + ½k2(z − z1)² + ½m3·ż1², preload excluded, re-typed.
    let want = 0.5 * p.k1 * (m.x_chassis - m.x_wheel).powi(2)
        + 0.5 * p.k2 * (m.x_chassis - o.z1).powi(2)
        + 0.5 * p.m3 * o.z1_dot * o.z1_dot;
    println!("stored energy {} J vs {want} J", s.stored_energy());
    assert!(want > 1.0, "the shock must be loaded: {want} J");
    // Rounding only: 1e-12 of it.
    assert!((s.stored_energy() - want).abs() < 1e-12 * want);
}

#[test]
fn the_travel_fed_to_the_shock_is_the_bodies_relative_displacement() {
    for dt in [1e-3, 1.0 / 60.0] {
        let mut sc = Scene::new(dt);
        sc.run(24);
        let v_before = sc.velocities();
        sc.run(1);
        let v_after = sc.velocities();
        let b = &sc.world.bodies;
        // Displacements from the design position (chassis 0.6 m, wheel 0.3 m).
        let (z, y) = (
            b[sc.chassis].translation().y - 0.6,
            b[sc.wheel].translation().y - 0.3,
        );
        let s = sc.set.strut(sc.strut).unwrap();
        let (o, m) = (s.outputs(), s.mounts());
        println!("dt {dt}: travel {} vs z − y {}", o.travel, z - y);
        assert!((z - y).abs() > 1e-3, "the strut must have moved");
        // Rounding of positions near 0.5 m: 1e-13 m.
        assert!((o.travel - (z - y)).abs() < 1e-13);
        assert!((m.x_chassis - m.x_wheel - (z - y)).abs() < 1e-13);
        // The end velocities fed: where the step resolves the element (1 ms) extrapolated to
        // the step's end, (3·v' − v)/2, else rapier's v'; both less the same drift frame's
        // velocity (measured 4.3e-4 m/s at 1 ms, 8.8e-3 m/s at 1/60 s, where the pair has
        // drifted longer; bound 0.013): the offsets agree to rounding, and a lost or flipped
        // term moves a velocity by 0.1 m/s or more.
        let want = |i: usize| {
            if dt < 2e-3 {
                1.5 * v_after[i] - 0.5 * v_before[i]
            } else {
                v_after[i]
            }
        };
        println!(
            "dt {dt}: fed ({}, {}) vs ({}, {})",
            m.v_chassis,
            m.v_wheel,
            want(0),
            want(1)
        );
        let offset = [want(0) - m.v_chassis, want(1) - m.v_wheel];
        assert!(offset[0].abs() < 0.013, "{offset:?}");
        assert!((offset[0] - offset[1]).abs() < 1e-12, "{offset:?}");
    }
}

#[test]
fn a_resolved_step_applies_the_start_forces_and_a_switch_their_mean() {
    let mut sc = Scene::new(1e-3);
    sc.run(20);
    // Stiffness number h·(c1 + …)/μ ≈ 0.2 at 1 ms: explicit (θ = 0), motor off.
    let before = sc.reference();
    let old = before.forces();
    let new_c1 = 0.25 * C1;
    sc.set.strut_mut(sc.strut).unwrap().set_c1(new_c1).unwrap();
    let after = sc.reference();
    let new = after.forces();
    assert!(
        (new[1] - old[1]).abs() > 10.0,
        "the switch must change the damper force"
    );
    sc.prepare();
    let s = sc.set.strut(sc.strut).unwrap();
    assert_eq!(s.implicitness(), 0.0);
    assert_eq!(sc.motor(), (0.0, 0.0, 0.0), "motor off at θ = 0");
    let f = sc.forces();
    println!(
        "switch: wheel {} vs mean {} (old {}, new {}); chassis {} vs {}",
        f[1],
        0.5 * (old[1] + new[1]),
        old[1],
        new[1],
        f[0],
        new[0]
    );
    // Rapier's kick is half a step either side of the switch: the mean of both dampers' forces
    // (re-typed from the outputs: k1(z − y) + c1(ż1 − ẏ) − preload); rounding 1e-9 N.
    assert!((f[1] - 0.5 * (old[1] + new[1])).abs() < 1e-9);
    // The chassis force has no damper term: unchanged by the switch.
    assert!((f[0] - new[0]).abs() < DRIFT_FORCE);
    // The step after it: the new damper's start force alone.
    sc.world.step();
    sc.set
        .sync(&sc.world.bodies, &sc.world.impulse_joints)
        .unwrap();
    let start = sc.reference().forces();
    sc.prepare();
    let f = sc.forces();
    assert!((f[1] - start[1]).abs() < 1e-9, "{} vs {}", f[1], start[1]);
    assert!((f[0] - start[0]).abs() < DRIFT_FORCE);
    // Setting the same c1 again is no switch.
    sc.world.step();
    sc.set
        .sync(&sc.world.bodies, &sc.world.impulse_joints)
        .unwrap();
    sc.set.strut_mut(sc.strut).unwrap().set_c1(new_c1).unwrap();
    let start = sc.reference().forces();
    sc.prepare();
    assert!((sc.forces()[1] - start[1]).abs() < 1e-9);
}

#[test]
fn an_unresolved_step_mixes_start_and_end_forces_and_drives_the_motor() {
    let mut sc = Scene::with_wheel(1.0 / 60.0, LIGHT_M2);
    sc.run(6);
    let h = sc.h();
    let start = sc.reference();
    let f_start = start.forces();
    sc.prepare();
    let s = sc.set.strut(sc.strut).unwrap();
    let r = *s.step_response();
    // The end forces at the predicted velocities and the wheel's Jacobian entry, re-typed.
    let f_end = start.end_forces(h, r.predicted);
    let dv = 0.5;
    let j_ww = (start.end_forces(h, [r.predicted[0], r.predicted[1] + dv])[1]
        - start.end_forces(h, [r.predicted[0], r.predicted[1] - dv])[1])
        / (2.0 * dv);
    // θ from the stiffness number with the reduced mass μ = m1·m2/(m1 + m2).
    let mu = M1 * LIGHT_M2 / (M1 + LIGHT_M2);
    let n = h * (-j_ww) / mu;
    let theta = (0.5 - 0.5 / n).clamp(0.0, 0.5);
    println!(
        "1/60 s: n {n:.3}, θ {} vs {theta}; J_ww {} vs {j_ww}; f_end {:?} vs {f_end:?}",
        s.implicitness(),
        r.jacobian[1][1],
        r.force
    );
    assert!(theta > 0.2, "unresolved: θ = {theta}");
    // Rounding of the re-typed RK4 and central difference: measured 3e-13 N·s/m in J and
    // 1e-12 N in forces near 300 N.
    assert!((s.implicitness() - theta).abs() < 1e-12);
    assert!((r.jacobian[1][1] - j_ww).abs() < 1e-9);
    for (got, want) in r.force.iter().zip(f_end) {
        assert!((got - want).abs() < 1e-9, "f_end {got} vs {want}");
    }
    // The predicted velocities are the bodies' less the drift frame's velocity G (the pair
    // drifts up at 0.28 m/s and G follows the chassis below ω: measured 2.2e-3 m/s; bound
    // 3.5e-3), the same for both.
    let b = &sc.world.bodies;
    let (v_c, v_w) = (b[sc.chassis].linvel().y, b[sc.wheel].linvel().y);
    println!("predicted {:?} vs bodies {v_c} {v_w}", r.predicted);
    assert!((r.predicted[0] - v_c).abs() < 3.5e-3 && (r.predicted[1] - v_w).abs() < 3.5e-3);
    assert!((r.predicted[1] - r.predicted[0] - (v_w - v_c)).abs() < 1e-15);
    // Forces: (1 − θ)·f(start) + θ·f(end).
    let f = sc.forces();
    let want = [0, 1].map(|i| (1.0 - theta) * f_start[i] + theta * f_end[i]);
    println!("forces {f:?} vs {want:?}");
    assert!(
        (f[1] - want[1]).abs() < 1e-9,
        "wheel {} vs {}",
        f[1],
        want[1]
    );
    assert!(
        (f[0] - want[0]).abs() < DRIFT_FORCE,
        "chassis {} vs {}",
        f[0],
        want[0]
    );
    // The motor: damping −θ·J_ww about the predicted relative velocity, unlimited.
    let (target, damping, max_force) = sc.motor();
    assert!((damping - (-theta * j_ww)).abs() < 1e-9);
    assert_eq!(target, r.predicted[1] - r.predicted[0]);
    assert_eq!(max_force, f64::INFINITY);
}

#[test]
fn the_drift_frame_follows_its_semi_implicit_filter() {
    // Ġ = (2ω·u + ω²·(ξ + h·u))/(1 + 2ω·h + ω²·h²) of the fed chassis velocity u and
    // displacement ξ, G += h·Ġ; re-typed with ω = 0.03 rad/s. G is visible as the bodies'
    // velocity less the predicted one (the axis does not turn here), Ġ in the chassis force.
    let omega = 0.03;
    assert_eq!(suspension_rapier::strut::DRIFT_OMEGA, omega);
    for (dt, m2) in [(1e-3, M2), (1.0 / 60.0, LIGHT_M2)] {
        let mut sc = Scene::with_wheel(dt, m2);
        let h = dt;
        let (mut g, mut g_dot) = (0.0, 0.0);
        let mut largest = 0.0f64;
        for k in 0..120 {
            let start = sc.reference().forces();
            sc.prepare();
            let s = sc.set.strut(sc.strut).unwrap();
            let (r, theta) = (*s.step_response(), s.implicitness());
            let v_c = sc.velocities()[0];
            let seen = v_c - r.predicted[0];
            // Both sides computed alike from the same numbers: rounding of v_c ≈ 0.3 m/s.
            assert!((seen - g).abs() < 1e-15, "step {k}: G {seen} vs {g}");
            let want = (1.0 - theta) * start[0] + theta * r.force[0] - params().m3 * g_dot;
            let f = sc.forces()[0];
            assert!((f - want).abs() < 1e-10, "step {k}: chassis {f} vs {want}");
            sc.world.step();
            sc.set
                .sync(&sc.world.bodies, &sc.world.impulse_joints)
                .unwrap();
            let m = sc.set.strut(sc.strut).unwrap().mounts();
            let (u, xi) = (m.v_chassis, m.x_chassis);
            g_dot = (2.0 * omega * u + omega * omega * (xi + h * u))
                / (1.0 + 2.0 * omega * h + omega * omega * h * h);
            g += h * g_dot;
            largest = largest.max(g_dot.abs());
        }
        println!("dt {dt}: G {g:.3e} m/s, largest Ġ {largest:.3e} m/s²");
        assert!(g.abs() > 1e-4, "the frame must have moved: {g}");
    }
}
