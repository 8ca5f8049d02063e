//! The vertical tyre's coupling step by step against its equations re-typed here (the module
//! docs of `suspension_rapier::tyre`): the force and motor it sets before each step, the contact
//! decision from the free-flight velocity, and what it reports after the step, checked against
//! the wheel's momentum balance m·Δṡ/h + m·g (a wheel alone on a vertical slide over a moving
//! road, so that the tyre and gravity are all it feels). Written for the mutants that the
//! validation tests let through (docs/mutants-plugin.md).

use std::sync::Arc;
use suspension_rapier::rapier3d_f64::prelude::*;
use suspension_rapier::{SuspensionSet, Terrain, TyreHandle, TyreParams};

const M: f64 = 12.0;
const G: f64 = 9.81;
const K: f64 = 365_600.0;
const C: f64 = 100.0;
/// The ground body's origin (the tyre measures heights from it) and the wheel's world height:
/// the design height above the road is their difference.
const GROUND: [f64; 3] = [0.4, -0.25, -0.7];
const WHEEL_Y: f64 = 0.3;
const DESIGN: f64 = WHEEL_Y - GROUND[1];
/// The floor of θ (`suspension_rapier::tyre::MIN_IMPLICITNESS`), re-typed.
const MIN_THETA: f64 = 0.005;

/// A road a·sin(2π·f·t) under the wheel wherever it is.
struct Wave {
    amplitude: f64,
    frequency: f64,
}

impl Terrain for Wave {
    fn height(&self, _position: Vector, t: f64) -> f64 {
        self.amplitude * (2.0 * std::f64::consts::PI * self.frequency * t).sin()
    }
}

/// What the re-typed tyre remembers between steps.
struct Memory {
    last_velocity: Option<f64>,
    road_start: f64,
    previous_road: Option<f64>,
    force: f64,
}

/// Counts of what a run went through.
#[derive(Debug, Default)]
struct Seen {
    contact: usize,
    flight: usize,
    motor: usize,
}

fn run(dt: f64, steps: usize, road: Wave) -> Seen {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, -G, 0.0);
    world.integration_parameters = IntegrationParameters {
        dt,
        num_solver_iterations: 1,
        num_internal_pgs_iterations: 8,
        ..IntegrationParameters::default()
    };
    let ground = world.insert_body(
        RigidBodyBuilder::fixed().translation(Vector::new(GROUND[0], GROUND[1], GROUND[2])),
    );
    let wheel = world.insert_body(
        RigidBodyBuilder::dynamic()
            .enabled_translations(false, true, false)
            .lock_rotations()
            .can_sleep(false)
            .translation(Vector::new(0.0, WHEEL_Y, 0.0))
            .additional_mass_properties(MassProperties::new(Vector::ZERO, M, Vector::splat(M))),
    );
    world.bodies[wheel].recompute_mass_properties_from_colliders(&world.colliders);
    let params = TyreParams {
        stiffness: K,
        damping: C,
        static_load: M * G,
    };
    let road: Arc<Wave> = Arc::new(road);
    let mut set = SuspensionSet::new();
    let tyre: TyreHandle = set
        .insert_tyre(
            &world.bodies,
            &mut world.impulse_joints,
            ground,
            wheel,
            Vector::Y,
            params,
            road.clone(),
        )
        .unwrap();
    let joint = set.tyre(tyre).unwrap().joint();
    assert_eq!(set.tyre(tyre).unwrap().wheel(), wheel);
    assert_eq!(set.tyre(tyre).unwrap().design_height(), DESIGN);
    let mut mem = Memory {
        last_velocity: None,
        road_start: 0.0,
        previous_road: None,
        force: M * G,
    };
    let mut seen = Seen::default();
    let h = dt;
    let mut load = M * G;
    for k in 0..steps {
        if k == steps / 2 {
            // A new static load from the next step on (a bad one is refused, nothing changed).
            load *= 1.05;
            let t = set.tyre_mut(tyre).unwrap();
            let new = TyreParams {
                static_load: load,
                ..params
            };
            let bad = TyreParams {
                stiffness: -1.0,
                ..params
            };
            t.set_params(new).unwrap();
            assert!(t.set_params(bad).is_err());
            assert_eq!(*t.params(), new);
        }
        let t = k as f64 * h;
        let (s, s_dot) = {
            let b = &world.bodies[wheel];
            (b.translation().y - GROUND[1], b.linvel().y)
        };
        // The tyre law re-typed: F_up = L + k3·δ + c2·(ẋ − ṡ), δ = x + y_d − s.
        let v_free = match mem.last_velocity {
            Some(v) => s_dot + (s_dot - v) - h * mem.force / M,
            None => s_dot,
        };
        let road_end = road.height(Vector::ZERO, t + h);
        let x_dot = (road_end - mem.road_start) / h;
        let n = h * (K * h + C) / M;
        let theta = (0.5 - 0.5 / n).clamp(0.0, 0.5).max(MIN_THETA);
        let resolved = theta <= MIN_THETA;
        let (s_dot_c, x_dot_c) = match (mem.last_velocity, mem.previous_road) {
            (Some(v), Some(r)) if resolved => (1.5 * s_dot - 0.5 * v, (road_end - r) / (2.0 * h)),
            _ => (s_dot, x_dot),
        };
        let f_start = load + K * (mem.road_start + DESIGN - s) + C * (x_dot_c - s_dot_c);
        let f_end_part = load + K * (road_end + DESIGN - s) + C * x_dot;
        let a = (1.0 - theta) * f_start + theta * f_end_part;
        let slope = theta * (K * h + C);
        let contact = a - slope * v_free > 0.0;
        let explicit = match (contact, slope > 0.0) {
            (true, true) => a - slope * s_dot,
            (true, false) => a,
            _ => 0.0,
        };
        set.step(
            &mut world.bodies,
            &mut world.impulse_joints,
            &world.integration_parameters,
        )
        .unwrap();
        let f = world.bodies[wheel].user_force().y;
        let m = world.impulse_joints.get(joint).unwrap().data.motors[0];
        let scale = load.max(a.abs());
        // Rounding of forces near 1e3 N (k3·δ with δ ~ 1e-3 m): measured below 1e-10 N.
        assert!(
            (f - explicit).abs() < 1e-9 * scale,
            "step {k}: force {f} vs {explicit}"
        );
        assert_eq!(
            set.tyre(tyre).unwrap().outputs().in_contact,
            contact,
            "step {k}"
        );
        if contact && slope > 0.0 {
            seen.motor += 1;
            assert!((m.damping - slope).abs() < 1e-12 * slope, "step {k}");
            assert_eq!(
                (m.target_vel, m.max_force),
                (s_dot, f64::INFINITY),
                "step {k}"
            );
        } else {
            assert_eq!((m.target_vel, m.damping, m.max_force), (0.0, 0.0, 0.0));
        }
        world.step();
        set.sync(&world.bodies, &world.impulse_joints).unwrap();
        let (s1, s1_dot) = {
            let b = &world.bodies[wheel];
            (b.translation().y - GROUND[1], b.linvel().y)
        };
        let out = set.tyre(tyre).unwrap().outputs();
        // What the road did to the wheel over the step, from its momentum.
        let balance = M * (s1_dot - s_dot) / h + M * G;
        if contact {
            seen.contact += 1;
            // The motor's impulse converges with the Gauss–Seidel sweeps; alone on its body it
            // is exact to rounding: measured 3e-12 of the load; bound 1e-9.
            assert!(
                (out.force - balance).abs() < 1e-9 * scale,
                "step {k}: reported {} vs m·Δṡ/h + m·g = {balance}",
                out.force
            );
        } else {
            seen.flight += 1;
            assert_eq!(out.force, 0.0);
            assert!(
                balance.abs() < 1e-9 * load,
                "in flight the tyre pushes: {balance}"
            );
        }
        assert!((out.deflection - (road_end + DESIGN - s1)).abs() < 1e-15);
        assert_eq!(out.road, road_end);
        mem = Memory {
            last_velocity: Some(s_dot),
            road_start: road_end,
            previous_road: Some(mem.road_start),
            force: out.force,
        };
    }
    seen
}

#[test]
fn the_tyre_follows_its_equations_at_1_ms_in_contact_and_in_flight() {
    // 1 cm at 8 Hz: the road's acceleration peaks at 25 m/s² > g, the wheel flies (measured
    // 165 steps in contact, 835 in flight: it bounces, nothing damps it in the air).
    let seen = run(
        1e-3,
        1000,
        Wave {
            amplitude: 0.01,
            frequency: 8.0,
        },
    );
    println!("1 ms: {seen:?}");
    assert!(
        seen.contact > 100 && seen.flight > 20 && seen.motor > 100,
        "{seen:?}"
    );
}

#[test]
fn the_tyre_follows_its_equations_at_one_sixtieth_in_contact_and_in_flight() {
    // 1 cm at 6 Hz: 14.2 m/s² > g (measured 89 steps in contact, 91 in flight).
    let seen = run(
        1.0 / 60.0,
        180,
        Wave {
            amplitude: 0.01,
            frequency: 6.0,
        },
    );
    println!("1/60 s: {seen:?}");
    assert!(
        seen.contact > 20 && seen.flight > 5 && seen.motor > 20,
        "{seen:?}"
    );
}
