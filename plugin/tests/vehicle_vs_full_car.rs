//! The vehicle against the core's linear full car (`suspension::full_car`): 60 % of the sprung
//! mass on the front axle, pitch index 0.8, roll index 1.2, the centre of mass 0.3 m above the
//! wheel centres, two different tracks, c1 switched by the corners' controllers mid-run.
//!
//! The road-plane tyres are switched off (peak friction 1e-9: the core's ride model has no
//! longitudinal or lateral tyre force); the car coasts at the road's speed on a function terrain
//! that puts the left and right roads under the wheels in space, the rear a wheelbase later.

use std::sync::Arc;
use suspension::full_car::{
    simulate_full_car, FullCarCorner, FullCarDamper, FullCarParams, TABLE_1_CORNER,
};
use suspension::{RunOptions, SolverKind};
use suspension_rapier::rapier3d_f64::prelude::*;
use suspension_rapier::road::{Bump, Road};
use suspension_rapier::{
    ChangingStiffnessParams, CornerBuilder, GripParams, Ground, MagicFormula, NativeShock,
    ShockParams, Terrain, TyreParams, Vehicle, GRAVITY,
};

const SPEED: f64 = 10.0;
const WHEELBASE: f64 = 2.7;
const TRACK: f64 = 1.55;
const SPRUNG: f64 = 800.0;
const FRONT_SHARE: f64 = 0.6;
const PITCH_INDEX: f64 = 0.8;
const ROLL_INDEX: f64 = 1.2;
const RADIUS: f64 = 0.3;
/// Centre of mass (and strut hard points) above the wheel centres [m].
const H: f64 = 0.3;
const WHEEL_INERTIA: f64 = 1.0;
const DURATION: f64 = 3.0;
const SWITCH: f64 = 1.0;

fn left(scale: f64) -> Bump {
    Bump {
        height: 0.02 * scale,
        length: 2.0,
        speed: SPEED,
        start: 0.1,
    }
}

fn right(scale: f64) -> Bump {
    Bump {
        height: 0.015 * scale,
        length: 1.2,
        speed: SPEED,
        start: 0.35,
    }
}

fn c1_at(t: f64) -> f64 {
    let p = ChangingStiffnessParams::default();
    if t < SWITCH {
        p.c1
    } else {
        0.4 * p.c1
    }
}

/// Distance from the centre of mass forward to the front axle and back to the rear one.
fn axles() -> (f64, f64) {
    ((1.0 - FRONT_SHARE) * WHEELBASE, FRONT_SHARE * WHEELBASE)
}

fn inertia() -> (f64, f64) {
    let (a, b) = axles();
    (
        PITCH_INDEX * SPRUNG * a * b,
        ROLL_INDEX * SPRUNG * (TRACK / 2.0).powi(2),
    )
}

/// Corner positions in the chassis frame (FL, FR, RL, RR; left is −Z) and sprung masses.
fn corners() -> [(f64, f64, f64); 4] {
    let (a, b) = axles();
    let (mf, mr) = (
        FRONT_SHARE * SPRUNG / 2.0,
        (1.0 - FRONT_SHARE) * SPRUNG / 2.0,
    );
    let t = TRACK / 2.0;
    [(a, -t, mf), (a, t, mf), (-b, -t, mr), (-b, t, mr)]
}

/// The two tracks as heights only: no normal, so the road's slope gives no horizontal push
/// (the linear reference has none; a `HeightField` would give one).
struct Tracks<F>(F);

impl<F: Fn(f64, f64) -> f64 + Send + Sync> Terrain for Tracks<F> {
    fn height(&self, position: Vector, _t: f64) -> f64 {
        (self.0)(position.x, position.z)
    }
}

/// Each corner's chassis mount height from its start, on the grid dt, the roads × `scale`.
fn vehicle_run(dt: f64, scale: f64) -> Vec<[f64; 4]> {
    let p = ChangingStiffnessParams::default();
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, -GRAVITY, 0.0);
    world.integration_parameters = IntegrationParameters {
        dt,
        num_solver_iterations: 1,
        num_internal_pgs_iterations: 8,
        ..IntegrationParameters::default()
    };
    let (ip, ir) = inertia();
    let chassis = world.insert_body(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(0.0, RADIUS + H, 0.0))
            .linvel(Vector::new(SPEED, 0.0, 0.0))
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                SPRUNG,
                Vector::new(ir, ip + ir, ip),
            ))
            .can_sleep(false),
    );
    // The front axle's x at t = 0 meets the roads at their t = 0.
    let x_front = axles().0;
    let (l, r) = (left(scale), right(scale));
    let terrain = Tracks(move |x: f64, z: f64| {
        let t = (x - x_front) / SPEED;
        if z < 0.0 {
            l.x(t)
        } else {
            r.x(t)
        }
    });
    let mut car = Vehicle::new(
        &mut world.bodies,
        chassis,
        Ground::Terrain(Arc::new(terrain)),
    )
    .unwrap();
    let no_grip = MagicFormula {
        d: 1e-9,
        ..MagicFormula::DRY_TARMAC
    };
    let grip = GripParams {
        longitudinal: no_grip,
        lateral: no_grip,
        ..GripParams::default()
    };
    let mut handles = Vec::new();
    for (x, z, m1) in corners() {
        let shock = NativeShock::new(
            ShockParams {
                m3: p.m3,
                k1: p.k1,
                k2: p.k2,
                // The vehicle applies m3's weight at the chassis mount: the shock carries it.
                preload: (m1 + p.m3) * GRAVITY,
            },
            c1_at(0.0),
        )
        .unwrap();
        let tyre = TyreParams {
            stiffness: p.k3,
            damping: p.c2,
            static_load: (m1 + p.m2 + p.m3) * GRAVITY,
        };
        let corner = CornerBuilder::new(Vector::new(x, 0.0, z), Box::new(shock), tyre)
            .rest_length(H)
            .radius(RADIUS)
            .wheel(p.m2, WHEEL_INERTIA)
            .grip(grip)
            .controller(|s| c1_at(s.time));
        let w = &mut world;
        handles.push(
            car.add_corner(
                &mut w.bodies,
                &mut w.colliders,
                &mut w.impulse_joints,
                corner,
            )
            .unwrap(),
        );
    }
    let mounts = corners().map(|(x, z, _)| Vector::new(x, 0.0, z));
    let height = |w: &PhysicsWorld| {
        let pose = w.bodies[chassis].position();
        mounts.map(|m| pose.transform_point(m).y)
    };
    let start = height(&world);
    let mut out = vec![[0.0; 4]];
    for _ in 0..(DURATION / dt).round() as usize {
        car.update_world(&mut world).unwrap();
        world.step();
        let h = height(&world);
        out.push([0, 1, 2, 3].map(|k| h[k] - start[k]));
    }
    out
}

/// The core's full car on the same roads: each corner's z.
fn reference(dt: f64, scale: f64) -> Vec<[f64; 4]> {
    let p = ChangingStiffnessParams::default();
    let (ip, ir) = inertia();
    // The struts lock the wheels' rotation to the chassis and swing them H below it: both add
    // to the chassis' pitch and roll inertia. Without road-plane tyre forces nothing holds the
    // car horizontally, so chassis and wheels turn about their common centre of mass: the
    // wheels' swing adds μ·H² with μ = M·Σm2/(M + Σm2), the reduced mass of chassis and wheels
    // (Σm2·H², the chassis' centre of mass held, left a floor of 0.0094 % of peak on the roads
    // × 0.01 that did not shrink with dt). m3's inertia across the strut acts at the chassis
    // mounts, level with the centre of mass: pitch and roll move them along the axis only.
    let wheels = 4.0 * p.m2;
    let locked = 4.0 * WHEEL_INERTIA + wheels * SPRUNG / (SPRUNG + wheels) * H * H;
    let corner = |m1: f64| FullCarCorner {
        shock: ShockParams {
            preload: m1 * GRAVITY,
            ..TABLE_1_CORNER.shock
        },
        c1: p.c1,
        ..TABLE_1_CORNER
    };
    let c = corners();
    let params = FullCarParams {
        sprung_mass: SPRUNG,
        pitch_inertia: ip + locked,
        roll_inertia: ir + locked,
        wheelbase: WHEELBASE,
        front_track: TRACK,
        rear_track: TRACK,
        cg_to_front_axle: axles().0,
        cg_lateral_offset: 0.0,
        cg_height: H,
        corners: c.map(|(_, _, m1)| corner(m1)),
    };
    let traj = simulate_full_car(
        &params,
        &left(scale),
        &right(scale),
        SPEED,
        &RunOptions {
            t_end: DURATION,
            dt,
            solver: SolverKind::Exact,
        },
        FullCarDamper::Callback(Box::new(|t, _| [c1_at(t); 4])),
    )
    .unwrap();
    traj.outputs
        .iter()
        .map(|o| [0, 1, 2, 3].map(|k| o.corners[k].z))
        .collect()
}

/// Worst corner's z RMS error as a share of its peak [%].
fn worst_error(dt: f64, scale: f64) -> f64 {
    let (car, core) = (vehicle_run(dt, scale), reference(dt, scale));
    assert_eq!(car.len(), core.len());
    (0..4)
        .map(|k| {
            let n = car.len() as f64;
            let rms = (car
                .iter()
                .zip(&core)
                .map(|(a, b)| (a[k] - b[k]).powi(2))
                .sum::<f64>()
                / n)
                .sqrt();
            let peak = core.iter().fold(0.0f64, |m, v| m.max(v[k].abs()));
            100.0 * rms / peak
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_vehicle_follows_the_cores_full_car() {
    let steps = [1e-3, 5e-4, 2.5e-4];
    let e: Vec<[f64; 2]> = steps
        .iter()
        .map(|&dt| [worst_error(dt, 1.0), worst_error(dt, 0.01)])
        .collect();
    eprintln!(
        "worst corner z RMS error, % of peak, at 1 / 0.5 / 0.25 ms: {:.4} / {:.4} / {:.4} \
         (roads × 0.01: {:.5} / {:.5} / {:.5})",
        e[0][0], e[1][0], e[2][0], e[0][1], e[1][1], e[2][1]
    );
    // Measured 0.0451 / 0.0451 / 0.0452 % on the roads as given, 0.0057 / 0.0017 / 0.0009 % on
    // the roads × 0.01 (before the struts' drift frame 0.0059 / 0.0017 / 0.0008 %, and
    // 0.0006 % at 0.125 ms). On the roads as given it does not shrink with
    // dt and scales with the road (0.0045 % at × 0.1): it is geometric, not in the linear
    // reference: the wheel hangs H below the chassis, so a pitch θ moves it H·θ along the road
    // (1.5 mm at θ = 5 mrad), where it reads a road sloped up to 0.03. On the small roads
    // (linear) the car converges to the reference, first order in dt.
    // Bounds 1.5× the measured figures.
    let full = [0.068, 0.068, 0.068];
    let small = [0.0085, 0.0026, 0.00135];
    for k in 0..3 {
        assert!(e[k][0] < full[k], "dt {}: {} % of peak", steps[k], e[k][0]);
        assert!(
            e[k][1] < small[k],
            "dt {}: {} % of peak on the roads × 0.01",
            steps[k],
            e[k][1]
        );
    }
    // The requirement: ≤ 0.05 % at 0.25 ms, and first-order convergence: the error on
    // the linear roads shrinks about as dt (measured 3.3× and 1.9× per halving).
    assert!(e[2][0] <= 0.05 && e[2][1] <= 0.05);
    assert!(e[0][1] > 1.7 * e[1][1] && e[1][1] > 1.7 * e[2][1], "{e:?}");
}
