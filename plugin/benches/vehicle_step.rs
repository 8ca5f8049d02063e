//! Cost of one step of the four-corner car at 1/60 s and 1 ms, on a ground collider, in one
//! run: the plugin's `Vehicle` (native shocks, ray casts against the collider), the same bodies
//! and joints in bare rapier (the struts and tyres as joint motor springs: no m3, no changing
//! stiffness, no road-plane tyre, no casts), and rapier's `DynamicRayCastVehicleController` on
//! the same chassis (no wheel bodies) for scale, and bare rapier with a force set on each
//! dynamic body every step (rapier's cost of touching a body). Read the ratios to the bare
//! lines of the same run. Two controlled cars as well: the core's skyhook on every corner
//! (`semi_active`), and a closure on every corner that keeps a growing log of its states (a
//! controller whose memory grows: an update that copied controllers copied the log).

use criterion::{criterion_group, Criterion};
use std::sync::Arc;
use std::time::Duration;
use suspension_rapier::rapier3d_f64::control::{DynamicRayCastVehicleController, WheelTuning};
use suspension_rapier::rapier3d_f64::prelude::*;
use suspension_rapier::vehicle::{semi_active, SemiActive};
use suspension_rapier::{
    ChangingStiffnessParams, CornerBuilder, CornerState, DamperController, Flat, Ground,
    NativeShock, ShockParams, TyreParams, Vehicle, GRAVITY,
};

const SPRUNG: f64 = 800.0;
const SPEED: f64 = 10.0;

/// Gauss–Seidel sweeps per step of every world here: `VEHICLE_STEP_PGS` (e.g. 1, 2, 4, 8),
/// default 8, the same for the car and the bare lines (same solver settings).
fn pgs_iterations() -> usize {
    std::env::var("VEHICLE_STEP_PGS").map_or(8, |s| s.parse().expect("VEHICLE_STEP_PGS"))
}

/// The world with a ground slab, its integration parameters, and the chassis moving at SPEED.
fn world(dt: f64) -> (PhysicsWorld, RigidBodyHandle) {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, -GRAVITY, 0.0);
    world.integration_parameters = IntegrationParameters {
        dt,
        num_solver_iterations: 1,
        num_internal_pgs_iterations: pgs_iterations(),
        ..IntegrationParameters::default()
    };
    let ground = world.insert_body(RigidBodyBuilder::fixed());
    world.insert_collider(
        ColliderBuilder::cuboid(1e5, 0.5, 100.0).translation(Vector::new(0.0, -0.5, 0.0)),
        Some(ground),
    );
    let chassis = world.insert_body(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(0.0, 0.6, 0.0))
            .linvel(Vector::new(SPEED, 0.0, 0.0))
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                SPRUNG,
                Vector::new(480.5, 1938.5, 1458.0),
            ))
            .can_sleep(false),
    );
    (world, chassis)
}

fn mounts() -> [Vector; 4] {
    let (a, t) = (1.35, 0.775);
    [(a, -t), (a, t), (-a, -t), (-a, t)].map(|(x, z)| Vector::new(x, 0.0, z))
}

/// The damper controllers of a car: none, the core's skyhook on each corner, or a closure on
/// each corner logging every state it sees (its memory grows by a state a step).
#[derive(Clone, Copy)]
enum Control {
    None,
    Skyhook,
    Log,
}

fn controlled(dt: f64, ground: Ground, control: Control) -> (PhysicsWorld, Vehicle) {
    let (world, mut car) = vehicle(dt, ground);
    let corners: Vec<_> = car.corners().collect();
    for k in corners {
        let c: Option<DamperController> = match control {
            Control::None => None,
            Control::Skyhook => Some(semi_active(SemiActive::skyhook(2000.0).unwrap())),
            Control::Log => {
                let mut log: Vec<CornerState> = Vec::new();
                Some(Box::new(move |s: &CornerState| {
                    log.push(*s);
                    1000.0 + (log.len() % 2) as f64
                }))
            }
        };
        car.set_controller(k, c).unwrap();
    }
    (world, car)
}

fn vehicle(dt: f64, ground: Ground) -> (PhysicsWorld, Vehicle) {
    let p = ChangingStiffnessParams::default();
    let (mut world, chassis) = world(dt);
    let mut car = Vehicle::new(&mut world.bodies, chassis, ground).unwrap();
    for m in mounts() {
        let shock = ShockParams {
            m3: p.m3,
            k1: p.k1,
            k2: p.k2,
            preload: (SPRUNG / 4.0 + p.m3) * GRAVITY,
        };
        let tyre = TyreParams {
            stiffness: p.k3,
            damping: p.c2,
            static_load: (SPRUNG / 4.0 + p.m2 + p.m3) * GRAVITY,
        };
        let corner = CornerBuilder::new(m, Box::new(NativeShock::new(shock, p.c1).unwrap()), tyre)
            .rest_length(0.3)
            .radius(0.3)
            .wheel(p.m2, 1.0);
        let w = &mut world;
        car.add_corner(
            &mut w.bodies,
            &mut w.colliders,
            &mut w.impulse_joints,
            corner,
        )
        .unwrap();
    }
    (world, car)
}

/// The same bodies and joints: wheel bodies on prismatic struts with a motor spring k1 + c1,
/// tyre joints to a fixed body with a motor spring k3 + c2 along up.
fn bare(dt: f64) -> PhysicsWorld {
    let p = ChangingStiffnessParams::default();
    let (mut world, chassis) = world(dt);
    let anchor = world.insert_body(RigidBodyBuilder::fixed());
    for m in mounts() {
        let wheel = world.insert_body(
            RigidBodyBuilder::dynamic()
                .translation(m + Vector::new(0.0, 0.3, 0.0))
                .linvel(Vector::new(SPEED, 0.0, 0.0))
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    p.m2,
                    Vector::splat(1.0),
                ))
                .can_sleep(false),
        );
        let strut = PrismaticJointBuilder::new(Vector::Y)
            .local_anchor1(m)
            .local_anchor2(Vector::Y * 0.3)
            .contacts_enabled(false)
            .motor_model(MotorModel::ForceBased)
            .motor_position(0.0, p.k1, p.c1);
        world.impulse_joints.insert(chassis, wheel, strut, true);
        let tyre = GenericJointBuilder::new(JointAxesMask::empty())
            .local_axis1(Vector::Y)
            .local_axis2(Vector::Y)
            .motor_model(JointAxis::LinX, MotorModel::ForceBased)
            .motor_position(JointAxis::LinX, 0.3, p.k3, p.c2)
            .contacts_enabled(false)
            .build();
        world.impulse_joints.insert(anchor, wheel, tyre, true);
    }
    world
}

fn raycast(dt: f64) -> (PhysicsWorld, DynamicRayCastVehicleController) {
    let (world, chassis) = world(dt);
    let mut car = DynamicRayCastVehicleController::new(chassis);
    for m in mounts() {
        car.add_wheel(m, -Vector::Y, Vector::Z, 0.3, 0.3, &WheelTuning::default());
    }
    (world, car)
}

/// One vehicle step (not inlined, so that callgrind can count it alone:
/// `--toggle-collect=*car_step*`; likewise `bare_step`).
#[inline(never)]
fn car_step(w: &mut PhysicsWorld, car: &mut Vehicle) {
    car.update_world(w).unwrap();
    w.step();
}

/// One step of the bare rapier world (not inlined, see [`car_step`]).
#[inline(never)]
fn bare_step(w: &mut PhysicsWorld) {
    w.step();
}

/// The world's dynamic bodies.
fn dynamic_bodies(w: &PhysicsWorld) -> Vec<RigidBodyHandle> {
    w.bodies
        .iter()
        .filter(|(_, b)| b.is_dynamic())
        .map(|(h, _)| h)
        .collect()
}

/// One step of the bare world with a force set on each body of `dynamic` (see [`car_step`]).
#[inline(never)]
fn bare_forces_step(w: &mut PhysicsWorld, dynamic: &[RigidBodyHandle]) {
    for &h in dynamic {
        let body = &mut w.bodies[h];
        body.reset_forces(false);
        body.add_force(Vector::new(0.0, 1.0, 0.0), true);
    }
    w.step()
}

/// One step of the bare world with each joint's motor target velocity set anew (what the
/// tyres' and implicit struts' motors cost, see [`car_step`]); `k` makes the value change.
#[inline(never)]
fn bare_joints_step(w: &mut PhysicsWorld, joints: &[ImpulseJointHandle], k: usize) {
    let v = 1e-9 * (k % 2) as f64;
    for &j in joints {
        let joint = w.impulse_joints.get_mut(j, true).unwrap();
        let m = joint.data.motors[0];
        joint
            .data
            .set_motor(JointAxis::LinX, m.target_pos, v, m.stiffness, m.damping);
    }
    w.step()
}

/// `VEHICLE_STEP_ONLY=name[,steps]`: runs that one configuration at 1/60 s (`car-colliders`,
/// `car-terrain`, `car-skyhook`, `car-log` (both on colliders), `bare`, `bare-forces`,
/// `bare-joints`) for `steps` steps (default 3000) and
/// no criterion, for `valgrind --tool=callgrind --toggle-collect='*_step*'` (instructions per
/// step: the step function's inclusive count over its calls).
fn only(spec: &str) {
    let mut parts = spec.split(',');
    let name = parts.next().unwrap_or_default();
    let steps: usize = parts.next().map_or(3000, |s| s.parse().expect("steps"));
    let dt = 1.0 / 60.0;
    match name {
        "car-colliders" | "car-terrain" | "car-skyhook" | "car-log" => {
            let ground = if name == "car-terrain" {
                Ground::Terrain(Arc::new(Flat))
            } else {
                Ground::Colliders
            };
            let control = match name {
                "car-skyhook" => Control::Skyhook,
                "car-log" => Control::Log,
                _ => Control::None,
            };
            let (mut w, mut car) = controlled(dt, ground, control);
            for _ in 0..steps {
                car_step(&mut w, &mut car);
            }
        }
        "bare" => {
            let mut w = bare(dt);
            for _ in 0..steps {
                bare_step(&mut w);
            }
        }
        "bare-forces" => {
            let mut w = bare(dt);
            let dynamic = dynamic_bodies(&w);
            for _ in 0..steps {
                bare_forces_step(&mut w, &dynamic);
            }
        }
        "bare-joints" => {
            let mut w = bare(dt);
            let joints: Vec<ImpulseJointHandle> = w.impulse_joints.iter().map(|(h, _)| h).collect();
            for k in 0..steps {
                bare_joints_step(&mut w, &joints, k);
            }
        }
        other => panic!("unknown configuration {other}"),
    }
}

fn bench(c: &mut Criterion) {
    for (label, dt) in [("1/60 s", 1.0 / 60.0), ("1 ms", 1e-3)] {
        let mut group = c.benchmark_group(format!("car step ({label})"));
        for (name, ground) in [
            (
                "plugin Vehicle, native shocks, collider ground",
                Ground::Colliders,
            ),
            (
                "plugin Vehicle, native shocks, function terrain (flat)",
                Ground::Terrain(Arc::new(Flat)),
            ),
        ] {
            let (mut w, mut car) = vehicle(dt, ground);
            group.bench_function(name, |b| b.iter(|| car_step(&mut w, &mut car)));
        }
        for (name, control) in [
            (
                "plugin Vehicle, collider ground, skyhook on each corner",
                Control::Skyhook,
            ),
            (
                "plugin Vehicle, collider ground, a closure logging its states on each corner",
                Control::Log,
            ),
        ] {
            let (mut w, mut car) = controlled(dt, Ground::Colliders, control);
            group.bench_function(name, |b| b.iter(|| car_step(&mut w, &mut car)));
        }
        let mut w = bare(dt);
        group.bench_function("bare rapier, same bodies and joints (motor springs)", |b| {
            b.iter(|| bare_step(&mut w))
        });
        // What any force element pays in rapier 0.36: `RigidBodySet::get_mut` marks a body
        // modified and the pipeline then redoes part of its island and solver set-up.
        let mut w = bare(dt);
        let dynamic = dynamic_bodies(&w);
        group.bench_function("bare rapier + a force on each dynamic body", |b| {
            b.iter(|| bare_forces_step(&mut w, &dynamic))
        });
        let (mut w, mut car) = raycast(dt);
        group.bench_function("rapier DynamicRayCastVehicleController", |b| {
            b.iter(|| {
                let chassis = car.chassis;
                let q = w.broad_phase.as_query_pipeline_mut(
                    w.narrow_phase.query_dispatcher(),
                    &mut w.bodies,
                    &mut w.colliders,
                    QueryFilter::exclude_dynamic().exclude_rigid_body(chassis),
                );
                car.update_vehicle(w.integration_parameters.dt, q);
                w.step();
            })
        });
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2))
        .sample_size(20);
    targets = bench
}
fn main() {
    if let Ok(spec) = std::env::var("VEHICLE_STEP_ONLY") {
        only(&spec);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
