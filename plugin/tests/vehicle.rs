//! The vehicle API: a car of four corners at rest on colliders (with colliders on its own
//! bodies), on cuboid, heightfield and trimesh ground at known heights, over a box bump and a
//! ramp against the equivalent function terrain, straight-line braking at μ·g, and
//! steady-state cornering against the bicycle model's understeer relation.

mod common;

use std::sync::Arc;
use suspension_rapier::rapier3d_f64::geometry::Array2;
use suspension_rapier::rapier3d_f64::prelude::*;
use suspension_rapier::{
    ChangingStiffnessParams, CornerBuilder, CornerHandle, FmuError, GripParams, Ground,
    HeightField, MagicFormula, NativeShock, PluginError, ShockBackend, ShockParams, Vehicle,
    GRAVITY,
};

const WHEELBASE: f64 = 2.7;
const TRACK: f64 = 1.55;
const SPRUNG: f64 = 800.0;
const RADIUS: f64 = 0.3;
/// Chassis centre of mass above the road at the design position [m].
const CG_HEIGHT: f64 = 0.6;

struct Car {
    world: PhysicsWorld,
    vehicle: Vehicle,
    corners: Vec<CornerHandle>,
}

struct CarSpec {
    dt: f64,
    speed: f64,
    /// Road height under the car at the start [m].
    base: f64,
    ground: Ground,
    colliders_on_car: bool,
    front_grip: GripParams,
    rear_grip: GripParams,
    /// Every corner vertical-only (no road-plane tyre).
    vertical_only: bool,
    /// Each shock's m3 [kg] (Table 1's 1 kg by default).
    m3: f64,
    /// Per corner (in the order added), faults to inject through a [`Faulty`] backend (none by
    /// default: the plain [`NativeShock`]).
    faults: Vec<Option<Arc<Faults>>>,
}

impl Default for CarSpec {
    fn default() -> Self {
        Self {
            dt: 1.0 / 60.0,
            speed: 0.0,
            base: 0.0,
            ground: Ground::Colliders,
            colliders_on_car: false,
            front_grip: GripParams::default(),
            rear_grip: GripParams::default(),
            vertical_only: false,
            m3: ChangingStiffnessParams::default().m3,
            faults: Vec::new(),
        }
    }
}

/// Faults a [`Faulty`] backend injects while set.
#[derive(Default)]
struct Faults {
    /// `set_c1` takes the value, then fails (as an FMU whose fmi2GetReal of the outputs fails
    /// after its fmi2SetReal took the c1).
    set_c1: std::sync::atomic::AtomicBool,
    /// `advance` steps, then fails (as an FMU whose fmi2DoStep moved its state and returned
    /// fmi2Error: here in the probes of the coming step).
    advance: std::sync::atomic::AtomicBool,
    /// `advance` fails before changing anything (as the core's element refuses a motion).
    refuse_advance: std::sync::atomic::AtomicBool,
}

/// A backend test double: the core's element, failing after changing its state where its
/// [`Faults`] say.
struct Faulty {
    inner: NativeShock,
    faults: Arc<Faults>,
}

impl Faulty {
    fn fault(flag: &std::sync::atomic::AtomicBool, call: &str) -> Result<(), PluginError> {
        if flag.load(std::sync::atomic::Ordering::Relaxed) {
            Err(PluginError::Fmu(FmuError::CallFailed {
                function: "forged",
                status: "fmi2Error",
                message: format!("{call} failed after changing the state"),
            }))
        } else {
            Ok(())
        }
    }
}

impl ShockBackend for Faulty {
    fn params(&self) -> ShockParams {
        self.inner.params()
    }
    fn c1(&self) -> f64 {
        self.inner.c1()
    }
    fn set_c1(&mut self, c1: f64) -> Result<(), PluginError> {
        self.inner.set_c1(c1)?;
        Self::fault(&self.faults.set_c1, "set_c1")
    }
    fn mounts(&self) -> suspension::shock::MountMotion {
        self.inner.mounts()
    }
    fn set_mounts(&mut self, mounts: suspension::shock::MountMotion) -> Result<(), PluginError> {
        self.inner.set_mounts(mounts)
    }
    fn advance(&mut self, h: f64, end: suspension::shock::MountMotion) -> Result<(), PluginError> {
        Self::fault(&self.faults.refuse_advance, "advance refused")?;
        self.inner.advance(h, end)?;
        Self::fault(&self.faults.advance, "advance")
    }
    fn outputs(&self) -> suspension::shock::ShockOutputs {
        self.inner.outputs()
    }
    fn time(&self) -> f64 {
        self.inner.time()
    }
    fn save(&mut self) -> Result<(), PluginError> {
        self.inner.save()
    }
    fn restore(&mut self) -> Result<(), PluginError> {
        self.inner.restore()
    }
}

/// The decoupled car (800 kg on four Table 1 corners, 12 kg wheels, equal corner loads, pitch
/// and roll dynamic index 1) at its design height over a road at `spec.base`.
fn car(spec: CarSpec, scene: impl FnOnce(&mut PhysicsWorld)) -> Car {
    let p = ChangingStiffnessParams::default();
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, -GRAVITY, 0.0);
    world.integration_parameters = IntegrationParameters {
        dt: spec.dt,
        num_solver_iterations: 1,
        num_internal_pgs_iterations: 8,
        ..IntegrationParameters::default()
    };
    scene(&mut world);
    let (a, t) = (WHEELBASE / 2.0, TRACK / 2.0);
    let chassis = world.insert_body(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(0.0, spec.base + CG_HEIGHT, 0.0))
            .linvel(Vector::new(spec.speed, 0.0, 0.0))
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                SPRUNG,
                Vector::new(SPRUNG * t * t, SPRUNG * (a * a + t * t), SPRUNG * a * a),
            ))
            .can_sleep(false),
    );
    if spec.colliders_on_car {
        // A body shell that overlaps the wheels' balls: the strut's disabled contacts keep
        // them from pushing apart (the issue measured 0.807 m instead of 0.6 m).
        world.insert_collider(
            ColliderBuilder::cuboid(1.9, 0.25, 0.9).density(0.0),
            Some(chassis),
        );
    }
    let mut vehicle = Vehicle::new(&mut world.bodies, chassis, spec.ground).unwrap();
    let mut corners = Vec::new();
    for (x, grip) in [(a, spec.front_grip), (-a, spec.rear_grip)] {
        for z in [-t, t] {
            let (shock, tyre) = common::table1_corner(SPRUNG, spec.m3);
            let backend: Box<dyn ShockBackend> = match spec.faults.get(corners.len()) {
                Some(Some(faults)) => Box::new(Faulty {
                    inner: shock,
                    faults: faults.clone(),
                }),
                _ => Box::new(shock),
            };
            let mut corner = CornerBuilder::new(Vector::new(x, 0.0, z), backend, tyre)
                .rest_length(CG_HEIGHT - RADIUS)
                .radius(RADIUS)
                .wheel(p.m2, 1.0)
                .grip(grip);
            if spec.colliders_on_car {
                corner = corner.collider(ColliderBuilder::ball(RADIUS));
            }
            if spec.vertical_only {
                corner = corner.vertical_only();
            }
            let w = &mut world;
            corners.push(
                vehicle
                    .add_corner(
                        &mut w.bodies,
                        &mut w.colliders,
                        &mut w.impulse_joints,
                        corner,
                    )
                    .unwrap(),
            );
        }
    }
    Car {
        world,
        vehicle,
        corners,
    }
}

impl Car {
    fn step(&mut self) {
        self.vehicle.update_world(&mut self.world).unwrap();
        self.world.step();
    }
    fn chassis(&self) -> &RigidBody {
        &self.world.bodies[self.vehicle.chassis()]
    }
    fn wheel_height(&self, k: usize) -> f64 {
        self.world.bodies[self.vehicle.wheel(self.corners[k]).unwrap()]
            .translation()
            .y
    }
}

fn ground_slab(world: &mut PhysicsWorld, top: f64) -> ColliderHandle {
    let ground = world.insert_body(RigidBodyBuilder::fixed());
    world.insert_collider(
        ColliderBuilder::cuboid(1000.0, 0.5, 1000.0).translation(Vector::new(0.0, top - 0.5, 0.0)),
        Some(ground),
    )
}

#[test]
fn colliders_on_chassis_and_wheels_do_not_lift_the_car() {
    for dt in [1e-3, 1.0 / 60.0] {
        let mut slab = None;
        let mut c = car(
            CarSpec {
                dt,
                colliders_on_car: true,
                ..CarSpec::default()
            },
            |w| slab = Some(ground_slab(w, 0.0)),
        );
        let mut worst = 0.0f64;
        for _ in 0..(3.0 / dt) as usize {
            c.step();
            worst = worst.max((c.chassis().translation().y - CG_HEIGHT).abs());
        }
        // The control: the same car with the struts' contacts enabled and the wheels' colliders
        // solid, as a user would first build it, is pushed up.
        let mut lifted = car(
            CarSpec {
                dt,
                colliders_on_car: true,
                ..CarSpec::default()
            },
            |w| {
                ground_slab(w, 0.0);
            },
        );
        for &k in &lifted.corners {
            let joint = lifted.vehicle.strut(k).unwrap().joint();
            let collider = lifted.vehicle.wheel_collider(k).unwrap().unwrap();
            let w = &mut lifted.world;
            w.impulse_joints
                .get_mut(joint, true)
                .unwrap()
                .data
                .set_contacts_enabled(true);
            w.colliders[collider].set_solver_groups(InteractionGroups::all());
        }
        for _ in 0..(3.0 / dt) as usize {
            lifted.step();
        }
        let lift = lifted.chassis().translation().y - CG_HEIGHT;
        println!("dt {dt:.4}: with contacts between the car's bodies it sits {lift:.3} m higher");
        // Measured 0.247 m at both steps (the car: 0.207 m); bound 0.16 m.
        assert!(lift > 0.16, "the control did not lift: {lift} m");
        let hit = c.vehicle.outputs(c.corners[0]).unwrap().ground.unwrap();
        println!("dt {dt:.4}: chassis off its design height by at most {worst:.3e} m");
        assert_eq!(
            hit.collider, slab,
            "the wheel's ray must hit the ground slab"
        );
        // Measured 0 at 1 ms and 1.1e-16 m at 1/60 s (the colliders generate no force between
        // the car's bodies nor on the wheels); bound 1e-12 m.
        assert!(
            worst < 1e-12,
            "dt {dt}: the car moved {worst} m (0.247 m when they collide)"
        );
    }
}

#[test]
fn the_car_rests_on_cuboid_heightfield_and_trimesh_ground_at_their_heights() {
    type Scene = Box<dyn Fn(&mut PhysicsWorld)>;
    let cases: Vec<(&str, f64, Scene)> = vec![
        (
            "cuboid",
            0.1,
            Box::new(|w| {
                ground_slab(w, 0.1);
            }),
        ),
        (
            "heightfield",
            0.25,
            Box::new(|w| {
                let g = w.insert_body(RigidBodyBuilder::fixed());
                let heights = Array2::repeat(11, 11, 0.25);
                w.insert_collider(
                    ColliderBuilder::heightfield(heights, Vector::new(40.0, 1.0, 40.0)),
                    Some(g),
                );
            }),
        ),
        (
            "trimesh",
            -0.15,
            Box::new(|w| {
                let g = w.insert_body(RigidBodyBuilder::fixed());
                let y = -0.15;
                let v = vec![
                    Vector::new(-20.0, y, -20.0),
                    Vector::new(20.0, y, -20.0),
                    Vector::new(20.0, y, 20.0),
                    Vector::new(-20.0, y, 20.0),
                ];
                w.insert_collider(
                    ColliderBuilder::trimesh(v, vec![[0, 2, 1], [0, 3, 2]]).unwrap(),
                    Some(g),
                );
            }),
        ),
    ];
    for (name, base, scene) in cases {
        let mut c = car(
            CarSpec {
                base,
                ..CarSpec::default()
            },
            |w| scene(w),
        );
        let mut worst = 0.0f64;
        for _ in 0..180 {
            c.step();
            worst = worst.max((c.chassis().translation().y - base - CG_HEIGHT).abs());
        }
        let heights: Vec<f64> = c
            .corners
            .iter()
            .map(|&k| c.vehicle.outputs(k).unwrap().ground.unwrap().height)
            .collect();
        println!("{name}: road read {heights:?}, chassis off by at most {worst:.3e} m");
        for h in heights {
            assert!(
                (h - base).abs() < 1e-9,
                "{name}: read the road at {h}, not {base}"
            );
        }
        // Measured 1.1e-16 m on all three over 3 s (3.4e-10 m before the vehicle computed the
        // bodies' mass properties at creation); bound 1e-12 m.
        assert!(worst < 1e-12, "{name}: the car moved {worst} m at rest");
    }
}

/// Front-left wheel height over 3 s at 10 m/s on `scene`'s colliders and on `terrain`.
fn wheel_profiles(
    scene: impl Fn(&mut PhysicsWorld) + Clone,
    terrain: impl Fn(f64, f64) -> f64 + Send + Sync + 'static,
) -> (Vec<f64>, Vec<f64>) {
    let run = |ground: Ground| {
        let s = scene.clone();
        let mut c = car(
            CarSpec {
                speed: 10.0,
                ground,
                ..CarSpec::default()
            },
            move |w| s(w),
        );
        (0..180)
            .map(|_| {
                c.step();
                c.wheel_height(0)
            })
            .collect::<Vec<f64>>()
    };
    (
        run(Ground::Colliders),
        run(Ground::Terrain(Arc::new(HeightField(terrain)))),
    )
}

#[test]
fn a_box_bump_and_a_ramp_give_the_function_terrains_wheel_heights() {
    let bump = |w: &mut PhysicsWorld| {
        ground_slab(w, 0.0);
        let g = w.insert_body(RigidBodyBuilder::fixed());
        w.insert_collider(
            ColliderBuilder::cuboid(0.5, 0.015, 5.0).translation(Vector::new(8.0, 0.015, 0.0)),
            Some(g),
        );
    };
    let bump_height = |x: f64, _z: f64| if (7.5..=8.5).contains(&x) { 0.03 } else { 0.0 };
    // A ramp up 0.1 m over 4 m, a 2 m plateau and down again, as a trimesh.
    let profile = [
        (-50.0, 0.0),
        (6.0, 0.0),
        (10.0, 0.1),
        (12.0, 0.1),
        (16.0, 0.0),
        (80.0, 0.0),
    ];
    let ramp = move |w: &mut PhysicsWorld| {
        let g = w.insert_body(RigidBodyBuilder::fixed());
        let mut v = Vec::new();
        for (x, y) in profile {
            v.push(Vector::new(x, y, -5.0));
            v.push(Vector::new(x, y, 5.0));
        }
        let idx = (0..profile.len() as u32 - 1)
            .flat_map(|i| [[2 * i, 2 * i + 1, 2 * i + 3], [2 * i, 2 * i + 3, 2 * i + 2]])
            .collect();
        w.insert_collider(ColliderBuilder::trimesh(v, idx).unwrap(), Some(g));
    };
    let ramp_height = move |x: f64, _z: f64| {
        profile
            .windows(2)
            .find(|p| x >= p[0].0 && x <= p[1].0)
            .map_or(0.0, |p| {
                p[0].1 + (p[1].1 - p[0].1) * (x - p[0].0) / (p[1].0 - p[0].0)
            })
    };
    for (name, (cast, function), rise) in [
        ("box bump 3 cm", wheel_profiles(bump, bump_height), 0.03),
        ("ramp 10 cm", wheel_profiles(ramp, ramp_height), 0.1),
    ] {
        let worst = cast
            .iter()
            .zip(&function)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let travel = cast.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v)) - RADIUS;
        println!(
            "{name}: wheel rose {travel:.4} m; colliders vs function terrain max {worst:.3e} m"
        );
        assert!(
            travel > 0.5 * rise,
            "{name}: the wheel did not meet the obstacle"
        );
        // Measured 1.7e-16 m (bump) and 3.7e-15 m (ramp: the function's normal from central
        // differences, the trimesh's from its faces); bound 1e-12 m.
        assert!(worst < 1e-12, "{name}: profiles differ by {worst} m");
    }
}

#[test]
fn straight_line_braking_decelerates_at_the_sliding_friction() {
    let mut c = car(
        CarSpec {
            speed: 20.0,
            ..CarSpec::default()
        },
        |w| {
            ground_slab(w, 0.0);
        },
    );
    for _ in 0..30 {
        c.step();
    }
    for &k in &c.corners {
        c.vehicle.set_brake_torque(k, 5000.0).unwrap();
    }
    let (mut t18, mut t6) = (None, None);
    let mut t = 0.0;
    let h = c.world.integration_parameters.dt;
    // Over 18 → 6 m/s: the reported road forces' impulse against the car's momentum change,
    // and their vertical part against its weight.
    let (mut impulse, mut momentum, mut f_z, mut steps) = (0.0, 0.0, 0.0, 0);
    let p = ChangingStiffnessParams::default();
    let mass = SPRUNG + 4.0 * (p.m2 + p.m3);
    while t6.is_none() && t < 10.0 {
        let v0 = c.chassis().linvel().x;
        c.step();
        t += h;
        let v = c.chassis().linvel().x;
        if v < 18.0 && t18.is_none() {
            t18 = Some((t, v));
        }
        if v < 6.0 {
            t6 = Some((t, v));
        }
        if t18.is_some() && t6.is_none() {
            let out = c.corners.iter().map(|&k| c.vehicle.outputs(k).unwrap());
            let (fx, fz) = out.fold((0.0, 0.0), |(x, z), o| (x + o.f_x, z + o.f_z));
            impulse += h * fx;
            f_z += fz;
            momentum += mass * (v - v0);
            steps += 1;
        }
    }
    let weight = mass * GRAVITY;
    println!(
        "braking: road impulse {impulse:.3} N·s vs (M + Σm2 + Σm3)·Δv {momentum:.3} N·s; mean \
         Σf_z {:.2} N vs the weight {weight:.2} N",
        f_z / steps as f64
    );
    // Measured −10174.5 vs −10177.5 N·s (−2.9e-4: m3's inertia acts a step late) and 8344.1 vs
    // 8355.3 N (−0.13 %: the car dives over the window); bounds 4.5e-4 and 0.2 %. A reported
    // force lost, doubled or of the wrong sign fails both.
    assert!(
        (impulse / momentum - 1.0).abs() < 4.5e-4,
        "{impulse} vs {momentum}"
    );
    assert!((f_z / steps as f64 / weight - 1.0).abs() < 2e-3);
    let ((ta, va), (tb, vb)) = (t18.unwrap(), t6.unwrap());
    let decel = (va - vb) / (tb - ta);
    // Locked wheels slide at κ = −1: μ = |μ_x(−1)| of the dry-tarmac formula, re-typed here.
    let (b, cc, d, e) = (10.0f64, 1.9f64, 1.0f64, 0.97f64);
    let phi = -b - e * (-b - (-b).atan());
    let mu = (d * (cc * phi.atan()).sin()).abs();
    // The normal loads carry m3's weight and m3 resists across the strut too (the vehicle
    // applies its inertia at the chassis mounts): the whole car's μ·g.
    let expected = mu * GRAVITY;
    let omega = c.vehicle.outputs(c.corners[0]).unwrap().slip.omega;
    println!("braking: {decel:.4} m/s² vs μ·g = {expected:.4} (μ = {mu:.4}); wheel spin {omega}");
    assert_eq!(omega, 0.0, "the brake must lock the wheels");
    // Measured 8.9564 m/s², 0.13 % below μ·g (the pitch transient of the brake's onset; without
    // m3's inertia across the strut, before, 8.9943 m/s², +0.29 % above μ·g and 0.18 % below
    // μ·g·(m + Σm3)/m, m = M + 4·m2); bound 0.2 %, so the old figure fails.
    assert!(
        (decel / expected - 1.0).abs() < 2e-3,
        "deceleration {decel} vs {expected}"
    );
}

#[test]
fn steady_cornering_follows_the_bicycle_models_understeer() {
    let front = GripParams {
        lateral: MagicFormula {
            b: 8.0,
            ..MagicFormula::DRY_TARMAC
        },
        ..GripParams::default()
    };
    let (speed, delta) = (15.0, 0.03);
    let mut c = car(
        CarSpec {
            speed,
            front_grip: front,
            ..CarSpec::default()
        },
        |w| {
            ground_slab(w, 0.0);
        },
    );
    for &k in &c.corners[..2] {
        c.vehicle.set_steering(k, delta).unwrap();
    }
    let mut r = 0.0;
    for _ in 0..(10.0 * 60.0) as usize {
        // Rear drive holds the speed (P control on the chassis speed).
        let v = c.chassis().linvel().length();
        for &k in &c.corners[2..] {
            c.vehicle.set_engine_force(k, 400.0 * (speed - v)).unwrap();
        }
        c.step();
        r = c.chassis().angvel().y;
    }
    // Bicycle model with cornering stiffness B·C·D·F_z per wheel: W_f/C_f − W_r/C_r =
    // (1/B_f − 1/B_r)/(C·D) per g, whatever the load split; δ = L·r/V + K·V·r/g.
    let m = MagicFormula::DRY_TARMAC;
    let k_us = (1.0 / 8.0 - 1.0 / m.b) / (m.c * m.d);
    let expected = delta / (WHEELBASE / speed + k_us * speed / GRAVITY);
    let neutral = delta * speed / WHEELBASE;
    println!(
        "cornering: yaw rate {r:.5} rad/s vs bicycle {expected:.5} (neutral steer {neutral:.5})"
    );
    // Measured 0.14916 rad/s, 0.50 % below the bicycle model (the neutral-steer figure is
    // 11 % above it; without m3's inertia across the strut 0.14923, −0.45 %); bound 0.75 %.
    assert!(
        (r / expected - 1.0).abs() < 7.5e-3,
        "yaw rate {r} vs {expected}"
    );
}

/// The decoupled car at 1 ms on a 2 cm × 2 m bump at 10 m/s from 0.05 s (function terrain,
/// in time).
fn bump_car() -> Car {
    bump_car_with(Vec::new())
}

/// [`bump_car`] with faults injected per corner (see [`CarSpec::faults`]).
fn bump_car_with(faults: Vec<Option<Arc<Faults>>>) -> Car {
    let road = suspension_rapier::road::Bump {
        height: 0.02,
        length: 2.0,
        speed: 10.0,
        start: 0.05,
    };
    car(
        CarSpec {
            dt: 1e-3,
            ground: Ground::Terrain(Arc::new(suspension_rapier::RoadProfile(road))),
            faults,
            ..CarSpec::default()
        },
        |_| {},
    )
}

/// A car on a 2 cm bump (function terrain, in time) at 1 ms with damper control `setup`.
fn bump_run(setup: impl FnOnce(&mut Car)) -> Vec<f64> {
    let mut c = bump_car();
    setup(&mut c);
    (0..600)
        .map(|_| {
            c.step();
            c.chassis().translation().y
        })
        .collect()
}

#[test]
fn the_controller_sets_c1_each_step_from_the_corners_state() {
    use std::sync::{Arc as A, Mutex};
    let p = ChangingStiffnessParams::default();
    let passive = bump_run(|_| {});
    let soft = bump_run(|c| {
        for &k in &c.corners {
            c.vehicle.set_c1(k, 0.25 * p.c1).unwrap();
        }
    });
    let calls = A::new(Mutex::new(Vec::new()));
    let log = calls.clone();
    let controlled = bump_run(move |c| {
        for &k in &c.corners {
            let log = log.clone();
            c.vehicle
                .set_controller(
                    k,
                    Some(Box::new(move |s: &suspension_rapier::CornerState| {
                        log.lock().unwrap().push((s.corner, s.time, s.mounts, s.c1));
                        0.25 * p.c1
                    })),
                )
                .unwrap();
        }
    });
    let diff = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let calls = calls.lock().unwrap();
    println!(
        "soft vs passive {:.3e} m, controlled vs soft {:.3e} m, {} calls",
        diff(&soft, &passive),
        diff(&controlled, &soft),
        calls.len()
    );
    // The controller's c1 acts exactly like set_c1 before the step.
    assert_eq!(diff(&controlled, &soft), 0.0);
    assert!(diff(&soft, &passive) > 1e-4, "c1 must change the ride");
    // Once per corner and step, in corner order, with the state after the last step.
    assert_eq!(calls.len(), 4 * 600);
    for (i, (corner, t, mounts, c1)) in calls.iter().enumerate() {
        assert_eq!(corner.0, i % 4);
        assert!((t - (i / 4) as f64 * 1e-3).abs() < 1e-12);
        let expected_c1 = if i < 4 { p.c1 } else { 0.25 * p.c1 };
        assert_eq!(*c1, expected_c1);
        if (400..404).contains(&i) {
            // During the bump the mounts move.
            assert!(mounts.v_wheel.abs() > 0.0);
        }
    }
}

/// Mean acceleration along x between 1 s and 3 s with `setup` applied at the start.
fn acceleration(speed: f64, setup: impl Fn(&mut Car)) -> f64 {
    let mut c = car(
        CarSpec {
            speed,
            ..CarSpec::default()
        },
        |w| {
            ground_slab(w, 0.0);
        },
    );
    setup(&mut c);
    let mut v1 = 0.0;
    for i in 1..=180 {
        c.step();
        if i == 60 {
            v1 = c.chassis().linvel().x;
        }
    }
    (c.chassis().linvel().x - v1) / 2.0
}

#[test]
fn engine_and_brake_forces_accelerate_the_car_and_spin_the_wheels() {
    let p = ChangingStiffnessParams::default();
    // The whole car, m = M + 4·m2 + 4·m3 (m3's inertia across the strut acts at the chassis
    // mounts), plus each wheel's spin inertia seen at the road, I/R².
    let m = SPRUNG + 4.0 * p.m2 + 4.0 * p.m3 + 4.0 * 1.0 / (RADIUS * RADIUS);
    let drive = acceleration(0.0, |c| {
        for &k in &c.corners[2..] {
            c.vehicle.set_engine_force(k, 500.0).unwrap();
        }
    });
    let brake = acceleration(15.0, |c| {
        for &k in &c.corners {
            c.vehicle.set_brake_force(k, 300.0).unwrap();
        }
    });
    let (drive_ref, brake_ref) = (2.0 * 500.0 / m, -4.0 * 300.0 / m);
    println!("drive {drive:.5} m/s² vs {drive_ref:.5}; brake {brake:.5} m/s² vs {brake_ref:.5}");
    // Measured −0.024 % (drive) and +0.041 % (brake): the spin's inertia is in (without it
    // both would be 1.3 % off; without m3's inertia across the strut, before, +0.42 % and
    // +0.49 %); bound 0.065 %.
    assert!(
        (drive / drive_ref - 1.0).abs() < 6.5e-4,
        "drive {drive} vs {drive_ref}"
    );
    assert!(
        (brake / brake_ref - 1.0).abs() < 6.5e-4,
        "brake {brake} vs {brake_ref}"
    );
}

/// A downhill plane of slope `grade` from x = 0 on, flat before, as a trimesh.
fn downhill(w: &mut PhysicsWorld, grade: f64) {
    let g = w.insert_body(RigidBodyBuilder::fixed());
    let profile = [(-50.0, 0.0), (0.0, 0.0), (400.0, -400.0 * grade)];
    let mut v = Vec::new();
    for (x, y) in profile {
        v.push(Vector::new(x, y, -20.0));
        v.push(Vector::new(x, y, 20.0));
    }
    let idx = vec![[0, 1, 3], [0, 3, 2], [2, 3, 5], [2, 5, 4]];
    w.insert_collider(ColliderBuilder::trimesh(v, idx).unwrap(), Some(g));
}

#[test]
fn a_car_rolls_down_a_slope_and_holds_on_its_brakes() {
    let p = ChangingStiffnessParams::default();
    let grade = 0.1;
    let mut c = car(
        CarSpec {
            speed: 3.0,
            ..CarSpec::default()
        },
        |w| downhill(w, grade),
    );
    let along = |c: &Car| {
        let v = c.chassis().linvel();
        (v.x - grade * v.y) / (1.0 + grade * grade).sqrt()
    };
    // Coast until every wheel has been on the slope for 3 s, then 3 s more.
    let mut t = 0.0;
    let dt = 1.0 / 60.0;
    let mut window = Vec::new();
    while t < 12.0 {
        c.step();
        t += dt;
        let rear = c.world.bodies[c.vehicle.wheel(c.corners[2]).unwrap()]
            .translation()
            .x;
        if rear > 0.0 {
            window.push((t, along(&c)));
        }
        if window.len() as f64 * dt > 6.0 {
            break;
        }
    }
    let (t0, v0) = window[(3.0 / dt) as usize];
    let (t1, v1) = *window.last().unwrap();
    let a = (v1 - v0) / (t1 - t0);
    let sin = grade / (1.0 + grade * grade).sqrt();
    // m3 weighs and resists at the chassis mounts (its weight and its inertia across the
    // strut): the weight is m·g, the inertia down the slope m + 4I/R², m = M + Σm2 + Σm3.
    let m = SPRUNG + 4.0 * p.m2 + 4.0 * p.m3;
    let expected = GRAVITY * sin * m / (m + 4.0 * 1.0 / (RADIUS * RADIUS));
    println!("downhill: {a:.5} m/s² along the slope vs g·sinθ·m/(m + 4I/R²) = {expected:.5}");
    // Measured 0.92743 vs 0.92742 m/s² (+0.001 %; without the normal's downhill part the car would not roll at
    // all; without m3's inertia across the strut, before, 0.93159 m/s², +0.45 %; m3 weightless
    // before that, 0.92721 vs 0.92720); bound 0.01 %.
    assert!((a / expected - 1.0).abs() < 1e-4, "{a} vs {expected}");
    // Brakes on: the car stops and stays.
    for &k in &c.corners {
        c.vehicle.set_brake_torque(k, 3000.0).unwrap();
    }
    for _ in 0..(4.0 / dt) as usize {
        c.step();
    }
    // Then it rocks on its soft suspension and its tyres' slip springs (the body's pitch moves
    // its centre of mass fore and aft; at standstill the slips have no damping of their own)
    // about a place it settles to: 20 s parked, the mean position over one second at 10 s and
    // at 20 s, and the rocking's range over the first and the last second.
    let xs: Vec<f64> = (0..(20.0 / dt) as usize)
        .map(|_| {
            c.step();
            c.chassis().translation().x
        })
        .collect();
    let n = (1.0 / dt) as usize;
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let range = |s: &[f64]| {
        s.iter().fold(f64::NEG_INFINITY, |m, &x| m.max(x))
            - s.iter().fold(f64::INFINITY, |m, &x| m.min(x))
    };
    let drift = mean(&xs[xs.len() - n..]) - mean(&xs[9 * n..10 * n]);
    let (first, last) = (range(&xs[..n]), range(&xs[xs.len() - n..]));
    println!(
        "parked on the slope: drift {drift:.3e} m from 10 s to 20 s, rocking {first:.3e} m \
         in the first second, {last:.3e} m in the last"
    );
    // Measured: drift 0.30 mm (settling: 0.1 mm more from 20 s to 40 s), rocking 4.9 mm then
    // 0.16 mm (0.032×); bounds 0.45 mm and 0.05×.
    assert!(drift.abs() < 4.5e-4, "the parked car crept {drift} m");
    assert!(
        last < 0.05 * first,
        "the rocking does not decay: {first} then {last} m"
    );
    // Parked, the reported normal loads are the weight's part across the face, Σf_z = W·cos θ
    // (the brakes' friction along the face carries W·sin θ), mean over one second.
    let mut sum = 0.0;
    for _ in 0..n {
        c.step();
        sum += c
            .corners
            .iter()
            .map(|&k| c.vehicle.outputs(k).unwrap().f_z)
            .sum::<f64>();
    }
    let p = ChangingStiffnessParams::default();
    let cos = 1.0 / (1.0 + grade * grade).sqrt();
    let want = (SPRUNG + 4.0 * (p.m2 + p.m3)) * GRAVITY * cos;
    let got = sum / n as f64;
    println!("parked: Σf_z {got:.3} N vs W·cos θ {want:.3} N");
    // Measured 8313.788 vs 8313.800 N (−1.5e-6: the last rocking); bound 2.5e-6. A normal
    // load taken as F_up·cos θ, or a downhill push with a vertical part, is 1 % off.
    assert!((got / want - 1.0).abs() < 2.5e-6, "{got} vs {want}");
}

/// A plane across the car: the road rises by `grade` to the left (−Z), as a trimesh.
fn cross_slope(w: &mut PhysicsWorld, grade: f64) {
    let g = w.insert_body(RigidBodyBuilder::fixed());
    let mut v = Vec::new();
    for x in [-50.0, 50.0] {
        for z in [-20.0, 20.0] {
            v.push(Vector::new(x, -grade * z, z));
        }
    }
    w.insert_collider(
        ColliderBuilder::trimesh(v, vec![[0, 1, 3], [0, 3, 2]]).unwrap(),
        Some(g),
    );
}

#[test]
fn a_car_parked_across_a_slope_settles_to_the_tilted_static_deflection() {
    let p = ChangingStiffnessParams::default();
    let mut c = car(CarSpec::default(), |w| cross_slope(w, 0.1));
    for &k in &c.corners {
        c.vehicle.set_brake_torque(k, 3000.0).unwrap();
    }
    for _ in 0..(60.0 * 60.0) as usize {
        c.step();
    }
    // The chassis rolls with the slope (not exactly: the downhill load moves weight to the
    // lower wheels), so its struts lean by φ. Along its axis the chassis carries its weight and
    // m3's times cos φ, all through the shocks (the struts' joints act across the axis), and at
    // rest k1 alone carries it: each shock extends on average by (m1 + m3)·g·(1 − cos φ)/k1.
    let cos = (c.chassis().position().rotation * Vector::Y).y;
    let n = c.corners.len() as f64;
    let (mut travel, mut force, mut damper) = (0.0, 0.0, 0.0f64);
    for &k in &c.corners {
        let o = c.vehicle.strut(k).unwrap().outputs();
        travel += o.travel / n;
        force += o.f_chassis;
        damper = damper.max(o.damper_force.abs());
    }
    let m1 = SPRUNG / 4.0;
    let expected = (m1 + p.m3) * GRAVITY * (1.0 - cos) / p.k1;
    let weight = (SPRUNG + 4.0 * p.m3) * GRAVITY * cos;
    println!(
        "parked across a 10 % slope: roll {:.4} rad (slope {:.4}); mean extension {:.6e} m vs \
         (m1 + m3)·g·(1 − cos φ)/k1 = {expected:.6e} m; shocks {force:.4} N vs (M + Σm3)·g·cos φ \
         = {weight:.4} N; largest damper force {damper:.2e} N",
        cos.acos(),
        0.1f64.atan(),
        travel
    );
    // Measured after 60 s: roll 0.1217 rad on the 0.0997 rad slope, mean extension 2.80843 mm
    // vs 2.80816 mm (+9.5e-5), shocks 7826.2495 N vs 7826.2492 N (+4e-8), damper force ≤
    // 6.0e-3 N (3e-6 of a shock's load: the parked car's last rocking). Bounds 1.5×.
    assert!(
        cos.acos() > 0.1f64.atan() && cos.acos() < 0.13,
        "roll {}",
        cos.acos()
    );
    assert!(
        (travel / expected - 1.0).abs() < 1.45e-4,
        "{travel} vs {expected}"
    );
    assert!((force / weight - 1.0).abs() < 6e-8, "{force} vs {weight}");
    assert!(damper < 9e-3, "damper force {damper} N at rest");
}

#[test]
fn steady_cornering_keeps_the_shocks_coordinates_bounded() {
    let (speed, delta) = (15.0, 0.03);
    let mut c = car(
        CarSpec {
            speed,
            ..CarSpec::default()
        },
        |w| {
            ground_slab(w, 0.0);
        },
    );
    for &k in &c.corners[..2] {
        c.vehicle.set_steering(k, delta).unwrap();
    }
    let mut largest = 0.0f64;
    for _ in 0..(600.0 * 60.0) as usize {
        let v = c.chassis().linvel().length();
        for &k in &c.corners[2..] {
            c.vehicle.set_engine_force(k, 400.0 * (speed - v)).unwrap();
        }
        c.step();
        for &k in &c.corners {
            largest = largest.max(c.vehicle.strut(k).unwrap().mounts().x_chassis.abs());
        }
    }
    // In steady cornering the chassis rolls by φ, so its centripetal acceleration a has a part
    // A = a·axis along each strut: the element's mounts accelerate along the axis for ever. The
    // drift frame takes it (Ġ → A) and settles the fed displacement at A/ω² (ω =
    // DRIFT_OMEGA), the fed velocity and the damper force at 0.
    let body = c.chassis();
    let a = body.angvel().cross(body.linvel());
    let axis = body.position().rotation * Vector::Y;
    let big_a = a.dot(axis);
    let w = suspension_rapier::strut::DRIFT_OMEGA;
    let mut worst = [0.0f64; 3];
    for &k in &c.corners {
        let s = c.vehicle.strut(k).unwrap();
        let (m, o) = (s.mounts(), s.outputs());
        worst[0] = worst[0].max((m.x_chassis / (big_a / (w * w)) - 1.0).abs());
        worst[1] = worst[1].max(m.v_chassis.abs());
        worst[2] = worst[2].max(o.damper_force.abs());
    }
    println!(
        "steady cornering 600 s: A = a·axis = {big_a:.4} m/s², fed displacement vs A/ω² {:.2e} \
         off, |fed velocity| ≤ {:.2e} m/s, |damper force| ≤ {:.2e} N; largest |x_chassis| over \
         the run {largest:.2} m",
        worst[0], worst[1], worst[2]
    );
    // Measured: A = −0.2971 m/s², the fed displacement 0.96 % off A/ω² (the corners' own
    // centripetal accelerations differ from the centre of mass's), fed velocity ≤ 2.3e-5 m/s,
    // damper force ≤ 0.042 N, largest |x_chassis| 333 m. Without the drift frame the mounts
    // went to 11 m in 10 s, quadratically (the FMU refuses them beyond 1e4 m: after 4.3 min
    // here), and the damper kept 4.2 N. Bounds 1.5×.
    assert!(worst[0] < 0.0144, "{worst:?}");
    assert!(worst[1] < 3.5e-5 && worst[2] < 0.063, "{worst:?}");
    assert!(largest < 1.5 * (big_a / (w * w)).abs(), "{largest}");
}

#[test]
fn absurd_gravity_is_refused_and_changes_nothing() {
    let mut car = car(CarSpec::default(), |_| {});
    let before = car.vehicle.gravity();
    for g in [
        Vector::new(0.0, f64::NAN, 0.0),
        Vector::new(0.0, f64::NEG_INFINITY, 0.0),
        Vector::new(0.0, -1e308, 0.0),
        Vector::new(2e3, 0.0, 0.0),
    ] {
        let err = car.vehicle.set_gravity(g).unwrap_err().to_string();
        assert!(err.contains("gravity"), "{err}");
        assert_eq!(car.vehicle.gravity(), before);
        car.world.gravity = g;
        assert!(car.vehicle.update_world(&mut car.world).is_err());
        assert_eq!(car.vehicle.gravity(), before);
    }
    car.vehicle
        .set_gravity(Vector::new(0.0, -9.81, 0.0))
        .unwrap();
}

#[test]
fn a_heavier_m3_weighs_and_resists_and_the_accessors_answer() {
    // m3 = 2.5 kg (Table 1's 1 kg hides a weight or inertia multiplied or divided by m3).
    let m3 = 2.5;
    let p = ChangingStiffnessParams::default();
    let mut c = car(
        CarSpec {
            speed: 5.0,
            m3,
            ..CarSpec::default()
        },
        |w| {
            ground_slab(w, 0.0);
        },
    );
    assert_eq!(c.vehicle.corners().collect::<Vec<_>>(), c.corners);
    assert_eq!(c.vehicle.suspension().struts().count(), 4);
    assert_eq!(c.vehicle.up(), Vector::Y);
    assert_eq!(c.vehicle.gravity(), Vector::new(0.0, -GRAVITY, 0.0));
    // Refused brake torques change nothing.
    for bad in [-1.0, f64::INFINITY, f64::NAN] {
        assert!(c.vehicle.set_brake_torque(c.corners[0], bad).is_err());
    }
    assert!(c.vehicle.set_steering(c.corners[0], f64::NAN).is_err());
    assert!(c
        .vehicle
        .set_engine_force(c.corners[0], f64::INFINITY)
        .is_err());
    let h = c.world.integration_parameters.dt;
    let y0 = c.chassis().translation().y;
    for _ in 0..45 {
        c.step();
    }
    c.vehicle
        .sync(&c.world.bodies, &c.world.impulse_joints)
        .unwrap();
    assert!((c.vehicle.time() - 45.0 * h).abs() < 1e-12);
    // At its design height: the preload (m1 + m3)·g holds only if m3's weight is m3·g.
    let dy = c.chassis().translation().y - y0;
    // The wheels were made rolling with the chassis (ω = V/R): no slip, no loss of speed.
    let (v, omega) = (
        c.chassis().linvel().x,
        c.vehicle.outputs(c.corners[0]).unwrap().slip.omega,
    );
    // Rear drive 2 × 500 N: F/(M + 4·m2 + 4·m3 + 4·I/R²).
    for &k in &c.corners[2..] {
        c.vehicle.set_engine_force(k, 500.0).unwrap();
    }
    for _ in 0..60 {
        c.step();
    }
    let v1 = c.chassis().linvel().x;
    for _ in 0..120 {
        c.step();
    }
    let a = (c.chassis().linvel().x - v1) / 2.0;
    let want = 1000.0 / (SPRUNG + 4.0 * (p.m2 + m3) + 4.0 / (RADIUS * RADIUS));
    println!(
        "m3 = {m3} kg: height {dy:.3e} m; coasting {v:.6} m/s, ω·R {:.6}; drive {a:.5} vs \
         {want:.5} m/s²",
        omega * RADIUS
    );
    // Measured: height 0 m, speed and ω·R 5.000000 m/s, drive −0.023 %; bounds 1e-9 m, 1e-3 m/s
    // (a wheel made without its spin slides at κ = −1 for its first steps), 0.065 %.
    assert!((v - 5.0).abs() < 1e-3 && (omega * RADIUS - v).abs() < 1e-3);
    assert!(dy.abs() < 1e-9, "height {dy}");
    assert!((a / want - 1.0).abs() < 6.5e-4, "{a} vs {want}");
}

/// Per-corner semi-active control: each corner of the decoupled car (a quarter car of Table 1
/// in heave: 800 kg on four equal corners, dynamic index 1, the same road under every wheel)
/// runs continuous skyhook through [`suspension_rapier::vehicle::semi_active`], one update per
/// step. The core's quarter car under the same law ([`suspension::DamperControl::Controller`],
/// the exact solver) is the reference: the two differ by rapier's integration only, as they do
/// with c1 fixed, and by how the law sees rapier's velocities.
#[test]
fn per_corner_skyhook_follows_the_cores_quarter_car_under_the_same_law() {
    use suspension::control::{SemiActive, C1_MAX, C1_MIN};
    use suspension::{simulate, ChangingStiffnessModel, DamperControl, RunOptions, SolverKind};
    use suspension_rapier::vehicle::semi_active;
    let sky = || SemiActive::skyhook(2000.0).unwrap();
    let calls = Arc::new(std::sync::Mutex::new(Vec::new()));
    let log = calls.clone();
    let fixed = bump_run(|_| {});
    let controlled = bump_run(move |c| {
        for &k in &c.corners {
            let mut law = semi_active(sky());
            let log = log.clone();
            c.vehicle
                .set_controller(
                    k,
                    Some(Box::new(move |s: &suspension_rapier::CornerState| {
                        let c1 = law.c1(s).unwrap();
                        log.lock().unwrap().push(c1);
                        c1
                    })),
                )
                .unwrap();
        }
    });
    let road = suspension_rapier::road::Bump {
        height: 0.02,
        length: 2.0,
        speed: 10.0,
        start: 0.05,
    };
    let opts = RunOptions {
        t_end: 0.6,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    let model = ChangingStiffnessModel::default();
    let core_fixed = simulate(&model, &road, &opts, DamperControl::Fixed, None).unwrap();
    let core_sky = simulate(&model, &road, &opts, sky().into(), None).unwrap();
    // bump_run's sample k is the chassis height after step k + 1.
    let error = |car: &[f64], core: &suspension::Trajectory| {
        car.iter()
            .enumerate()
            .map(|(k, y)| (y - CG_HEIGHT - core.outputs[k + 1].z).abs())
            .fold(0.0, f64::max)
    };
    let peak = core_sky
        .series("z")
        .iter()
        .fold(0.0f64, |m, z| m.max(z.abs()));
    let (e_fixed, e_sky) = (error(&fixed, &core_fixed), error(&controlled, &core_sky));
    let effect = error(&controlled, &core_fixed);
    println!(
        "per-corner skyhook: car vs core {e_sky:.3e} m ({:.3} % of peak {peak:.4} m); \
         c1 fixed {e_fixed:.3e} m; skyhook vs fixed core {effect:.3e} m",
        100.0 * e_sky / peak
    );
    let calls = calls.lock().unwrap();
    assert_eq!(calls.len(), 4 * 600, "one update per corner and step");
    assert!(calls.iter().all(|c| (C1_MIN..=C1_MAX).contains(c)));
    assert!(calls.iter().any(|c| *c > C1_MIN) && calls.iter().any(|c| *c < C1_MAX));
    // Measured: 3.05e-5 m (0.42 % of the 7.2 mm peak) under skyhook, 1.4e-6 m with c1 fixed,
    // and the skyhook car 8.4e-3 m from the fixed core run. The controlled car is further from
    // its reference than the fixed one because the law reads velocities, and rapier's differ
    // from the exact solution's by O(dt) (its first-order step: with c1 fixed, at 0.25 s the
    // wheel mount read ẏ = −0.0073 m/s against the core's −0.0054, the chassis −0.0236
    // against −0.0227, while the chassis heights agree to 1.4e-6 m), and skyhook's c_sky·ż/v
    // magnifies them where v is small. Bound ≈ 1.5× the measured error; the law's effect
    // must dwarf it.
    assert!(e_sky < 4.5e-5, "{e_sky:e}");
    assert!(effect > 100.0 * e_sky, "{effect:e} vs {e_sky:e}");
}

/// Everything a refused update must leave as it was: every body's pose, velocities and user
/// forces, every corner's c1, shock and tyre outputs and road-plane outputs, and the time (as
/// text: `{:?}` prints each f64 exactly).
fn vehicle_state(c: &Car) -> String {
    let bodies: Vec<_> = c
        .world
        .bodies
        .iter()
        .map(|(_, b)| {
            (
                *b.position(),
                b.linvel(),
                b.angvel(),
                b.user_force(),
                b.user_torque(),
            )
        })
        .collect();
    let corners: Vec<_> = c
        .corners
        .iter()
        .map(|&k| {
            let s = c.vehicle.strut(k).unwrap();
            (
                s.c1(),
                s.outputs(),
                s.mounts(),
                c.vehicle.tyre(k).unwrap().outputs(),
                c.vehicle.outputs(k).unwrap(),
            )
        })
        .collect();
    format!("{bodies:?} {corners:?} {}", c.vehicle.time())
}

/// A vertical-only car (`CornerBuilder::vertical_only`) has no road-plane tyre: with engine
/// force, brake torque and steering set on every corner it keeps its speed and heading over
/// 1 s at 1 ms on a level collider ground (nothing acts in the road plane: measured v_x
/// exactly 10 m/s, |v_z| 2e-26 m/s, |ω_y| 4e-22 rad/s; limits 1e-12, at which a road-plane
/// force of 1 µN over the second would show), and reports no road-plane force, while the
/// same car with its grip slows under the brakes.
#[test]
fn a_vertical_only_car_keeps_its_speed_and_heading_whatever_it_is_told() {
    let run = |vertical_only: bool| {
        let mut c = car(
            CarSpec {
                dt: 1e-3,
                speed: 10.0,
                vertical_only,
                ..CarSpec::default()
            },
            |w| {
                ground_slab(w, 0.0);
            },
        );
        for &k in &c.corners.clone() {
            c.vehicle.set_engine_force(k, 500.0).unwrap();
            c.vehicle.set_brake_torque(k, 2000.0).unwrap();
            c.vehicle.set_steering(k, 0.2).unwrap();
        }
        for _ in 0..1000 {
            c.step();
        }
        let out: Vec<_> = c
            .corners
            .iter()
            .map(|&k| c.vehicle.outputs(k).unwrap())
            .collect();
        (c.chassis().linvel(), c.chassis().angvel(), out)
    };
    let (v, w, out) = run(true);
    println!("vertical-only: v {v:?}, ω {w:?}");
    assert!((v.x - 10.0).abs() < 1e-12 && v.z.abs() < 1e-12, "{v:?}");
    assert!(w.y.abs() < 1e-12, "{w:?}");
    for o in &out {
        assert_eq!((o.f_x, o.f_y), (0.0, 0.0));
        // No slip advances: the spin of a wheel rolling with the chassis at 10 m/s, as built.
        assert_eq!(
            o.slip,
            suspension_rapier::SlipState {
                omega: 10.0 / RADIUS,
                ..Default::default()
            }
        );
        // The slab's top, at 0, found by the corner's ray cast (measured exactly 0).
        let ground = o.ground.expect("a collider under the wheel");
        assert!(
            ground.collider.is_some() && ground.height.abs() < 1e-12,
            "{ground:?}"
        );
        // The corner's static load, (m1 + m2 + m3)·g = (200 + 12 + 1)·g, within 1 %.
        assert!((o.f_z / (213.0 * GRAVITY) - 1.0).abs() < 0.01, "{}", o.f_z);
    }
    let (v, _, _) = run(false);
    assert!(v.x < 9.0, "the grip car did not brake: {v:?}");
}

/// A controller with memory that rolls back (a user's [`CornerControl`]): a call count.
struct Counter {
    calls: u32,
    before: Option<u32>,
}

impl suspension_rapier::CornerControl for Counter {
    fn c1(&mut self, _: &suspension_rapier::CornerState) -> Result<f64, PluginError> {
        self.before = Some(self.calls);
        self.calls += 1;
        Ok(500.0 + self.calls as f64)
    }
    fn rollback(&mut self) {
        self.calls = self.before.take().expect("rollback after a call");
    }
}

/// A refused update is atomic over the corners. Corners 0–2's controllers all have memory (a
/// call count, ADD's last ż, skyhook's rate-limited last c1), and their c1 changes every
/// step (corner 3's too, without memory). Refused mid-bump, each with nothing changed, bodies,
/// shocks and controllers alike: corner 3's controller asking for NaN (after corners 0–2's
/// ran); corner 3's backend failing in `set_c1` after taking the value (after corners 0–2 took
/// theirs); corner 0's backend
/// failing in the probe of the coming step (after all four took their c1); a NaN dt; 4
/// substeps; a NaN `set_c1`. The car then runs bit for bit as its twin that was never
/// refused (so every controller's memory was rolled back).
#[test]
fn a_refused_update_changes_no_body_c1_or_controller_memory() {
    use std::sync::atomic::{AtomicBool, Ordering::Relaxed};
    use suspension::control::SemiActive;
    use suspension_rapier::vehicle::semi_active;
    use suspension_rapier::CornerState;
    let make = |refuse: Arc<AtomicBool>, faults: Vec<Option<Arc<Faults>>>| {
        let mut c = bump_car_with(faults);
        let controllers: [suspension_rapier::DamperController; 4] = [
            Box::new(Counter {
                calls: 0,
                before: None,
            }),
            semi_active(SemiActive::add()),
            semi_active(
                SemiActive::skyhook(2000.0)
                    .unwrap()
                    .with_rate_limit(1e5)
                    .unwrap(),
            ),
            // No memory, a new c1 every step.
            Box::new(move |s: &CornerState| {
                if refuse.load(Relaxed) {
                    f64::NAN
                } else {
                    1000.0 + 1e4 * s.time
                }
            }),
        ];
        for (&k, control) in c.corners.clone().iter().zip(controllers) {
            c.vehicle.set_controller(k, Some(control)).unwrap();
        }
        c
    };
    let flag = Arc::new(AtomicBool::new(false));
    let (f0, f3) = (Arc::new(Faults::default()), Arc::new(Faults::default()));
    let mut a = make(
        flag.clone(),
        vec![Some(f0.clone()), None, None, Some(f3.clone())],
    );
    let mut b = make(Arc::new(AtomicBool::new(false)), Vec::new());
    let mut worst_gap = 0.0f64;
    for step in 0..300 {
        if step == 100 {
            // Mid-bump: every controller's output is moving.
            a.vehicle
                .sync(&a.world.bodies, &a.world.impulse_joints)
                .unwrap();
            let before = vehicle_state(&a);
            flag.store(true, Relaxed);
            let e = a.vehicle.update_world(&mut a.world).unwrap_err();
            assert_eq!(vehicle_state(&a), before, "refused controller");
            assert!(
                matches!(e, PluginError::Controller { corner: 3, time, .. } if (time - 0.1).abs() < 1e-12),
                "{e}"
            );
            assert!(e.to_string().contains("NaN"), "{e}");
            flag.store(false, Relaxed);
            for (faults, call) in [(&f3.set_c1, "set_c1"), (&f0.advance, "advance")] {
                faults.store(true, Relaxed);
                let e = a.vehicle.update_world(&mut a.world).expect_err(call);
                faults.store(false, Relaxed);
                assert!(e.to_string().contains(call), "{call}: {e}");
                assert_eq!(vehicle_state(&a), before, "{call} failing");
            }
            for (dt, substeps) in [(f64::NAN, 1), (-1e-3, 1), (1e-3, 4)] {
                a.world.integration_parameters.dt = dt;
                a.world.integration_parameters.num_solver_iterations = substeps;
                assert!(a.vehicle.update_world(&mut a.world).is_err());
                assert_eq!(vehicle_state(&a), before, "dt {dt}, {substeps} substeps");
            }
            a.world.integration_parameters.dt = 1e-3;
            a.world.integration_parameters.num_solver_iterations = 1;
            assert!(a.vehicle.set_c1(a.corners[2], f64::NAN).is_err());
            assert_eq!(vehicle_state(&a), before, "set_c1(NaN)");
        }
        a.step();
        b.step();
        assert_eq!(vehicle_state(&a), vehicle_state(&b), "step {step}");
        worst_gap = worst_gap.max(
            a.corners
                .iter()
                .map(|&k| (a.vehicle.strut(k).unwrap().c1() - 1000.0).abs())
                .fold(0.0, f64::max),
        );
    }
    // The controllers did change c1 (so an update that had run them would show).
    assert!(worst_gap > 100.0, "{worst_gap}");
}

/// Completing the last step is resumed, not repeated, after a failure: corner 2's backend
/// refusing its advance (before changing anything, as the core's element refuses a motion)
/// fails the update with corners 0 and 1 completed and corners 2 and 3 not (their backends'
/// time), and fails it again with nothing changed; once the backend takes the motion the next
/// update completes corners 2 and 3 only, and the car (pitching and rolling) runs on bit for
/// bit as its twin that never failed.
#[test]
fn a_failed_completion_of_the_last_step_resumes_where_it_failed() {
    use std::sync::atomic::Ordering::Relaxed;
    let f2 = Arc::new(Faults::default());
    let mut a = bump_car_with(vec![None, None, Some(f2.clone())]);
    let mut b = bump_car();
    // Pitching and rolling (the bump alone only heaves the car), so that the struts' axes
    // turn: a completion that changed a strut before its backend refused would show.
    for c in [&mut a, &mut b] {
        let chassis = c.vehicle.chassis();
        c.world.bodies[chassis].set_angvel(Vector::new(0.05, 0.0, 0.05), true);
    }
    let backend_times = |c: &Car| -> Vec<f64> {
        c.corners
            .iter()
            .map(|&k| c.vehicle.strut(k).unwrap().backend().time())
            .collect()
    };
    for step in 0..200 {
        if step == 100 {
            // The step taken last (99) is pending.
            let (t, before) = (a.vehicle.time(), backend_times(&a));
            f2.refuse_advance.store(true, Relaxed);
            for attempt in 0..2 {
                let e = a.vehicle.update_world(&mut a.world).expect_err("refused");
                assert!(e.to_string().contains("advance refused"), "{e}");
                let now = backend_times(&a);
                assert_eq!(a.vehicle.time(), t, "attempt {attempt}");
                assert_eq!(
                    [now[2], now[3]],
                    [before[2], before[3]],
                    "attempt {attempt}"
                );
                assert!(now[0] > before[0] && now[0] == now[1], "attempt {attempt}");
            }
            f2.refuse_advance.store(false, Relaxed);
        }
        a.step();
        b.step();
        assert_eq!(vehicle_state(&a), vehicle_state(&b), "step {step}");
    }
}

/// A closure controller cannot be rolled back (documented on `CornerControl`): a refused
/// update that had called it leaves its captures as the call left them, exactly one call.
#[test]
fn a_refused_update_leaves_a_closures_captures_as_its_one_call_left_them() {
    use std::sync::atomic::{AtomicU32, Ordering::Relaxed};
    let mut c = bump_car();
    let calls = Arc::new(AtomicU32::new(0));
    let seen = calls.clone();
    let k0 = c.corners[0];
    c.vehicle
        .set_controller(
            k0,
            Some(Box::new(move |_: &suspension_rapier::CornerState| {
                seen.fetch_add(1, Relaxed);
                1000.0
            })),
        )
        .unwrap();
    c.vehicle
        .set_controller(
            c.corners[1],
            Some(Box::new(|_: &suspension_rapier::CornerState| -1.0)),
        )
        .unwrap();
    assert!(c.vehicle.update_world(&mut c.world).is_err());
    assert_eq!(calls.load(Relaxed), 1);
    assert_eq!(
        c.vehicle.strut(k0).unwrap().c1(),
        ChangingStiffnessParams::default().c1
    );
}

/// The semi-active controller's refusal of a reading is its error (not a NaN), naming the
/// corner, the time and the reading; its memory is left for the next good reading.
#[test]
fn semi_active_refuses_a_bad_reading_with_an_error() {
    use suspension::control::SemiActive;
    use suspension_rapier::vehicle::semi_active;
    use suspension_rapier::{CornerHandle, CornerState, PluginError};
    let mut law = semi_active(SemiActive::skyhook(2000.0).unwrap());
    let mut s = CornerState {
        corner: CornerHandle(2),
        time: 0.25,
        shock: Default::default(),
        mounts: Default::default(),
        tyre: Default::default(),
        c1: 1000.0,
    };
    s.mounts.v_chassis = f64::NAN;
    let e = law.c1(&s).unwrap_err();
    assert!(matches!(e, PluginError::Controller { corner: 2, time, .. } if time == 0.25));
    let text = e.to_string();
    assert!(
        text.contains("sensors.z_dot") && text.contains("t = 0.25 s"),
        "{text}"
    );
    // At rest skyhook asks for its floor, Table 2's least c1.
    s.mounts.v_chassis = 0.0;
    assert_eq!(law.c1(&s).unwrap(), suspension::control::C1_MIN);
}

/// `CornerState::mounts` (the element's mount motion) is taken in the strut's drift frame, which
/// follows the chassis mount below `DRIFT_OMEGA` = 0.03 rad/s (critically damped, see
/// `suspension_rapier::strut::DRIFT_OMEGA`): not a reference point, a static sag or a lever
/// arm. Over the 2 cm bump at 1 ms the chassis mount (at the hard point) rises as the chassis
/// centre, and x_chassis reads less by the frame's displacement D, which to first order in
/// ω·t is 2ω·∫x_chassis dt (Ġ ≈ 2ω·ẋ, G ≈ 2ω·x); the mount velocities differ by the frame's
/// G ≈ 2ω·x likewise; the damper's rate ż1 − ẏ is the same in any frame.
#[test]
fn the_mount_motion_is_read_in_the_struts_drift_frame() {
    const OMEGA: f64 = 0.03;
    let mut c = bump_car();
    let k = c.corners[0];
    let hard_point = Vector::new(WHEELBASE / 2.0, 0.0, -TRACK / 2.0);
    let mount = |c: &Car| c.chassis().position().transform_point(hard_point);
    let start = mount(&c);
    let (mut integral, mut last) = (0.0, 0.0);
    for _ in 0..250 {
        c.step();
        c.vehicle
            .sync(&c.world.bodies, &c.world.impulse_joints)
            .unwrap();
        let x = c.vehicle.strut(k).unwrap().mounts().x_chassis;
        integral += 0.5e-3 * (x + last);
        last = x;
    }
    let m = c.vehicle.strut(k).unwrap().mounts();
    let rise = (mount(&c) - start).y;
    let offset = rise - m.x_chassis;
    let predicted = 2.0 * OMEGA * integral;
    let v_gap = c.chassis().velocity_at_point(mount(&c)).y - m.v_chassis;
    println!(
        "at 0.25 s: mount rise {rise:.6} m, x_chassis {:.6} m, offset {offset:.3e} m, \
         2ω∫x {predicted:.3e} m; velocity gap {v_gap:.3e} m/s vs 2ω·x {:.3e}",
        m.x_chassis,
        2.0 * OMEGA * m.x_chassis
    );
    // Measured: rise 0.014438 m, x_chassis 0.014365 m, offset 7.227e-5 m against 2ω∫x
    // 7.222e-5 m (0.07 %: second order in ω·t = 0.0075 and the trapezoid); bound 0.1 %. The
    // velocities differ by 2.2e-3 m/s: the frame's 2ω·x = 8.6e-4 m/s and the element's
    // end-of-step extrapolation (3·v' − v)/2 of rapier's mid-step velocity (`Strut::finish`).
    assert!(offset > 5e-5, "{offset:e}");
    assert!(
        (offset / predicted - 1.0).abs() < 1e-3,
        "{offset:e} vs {predicted:e}"
    );
}

/// [`suspension_rapier::vehicle::semi_active`]'s own arithmetic, in closed form: dt is the
/// time since its last accepted update (0 at the first and at a repeated time), z̈ the
/// backward difference of the chassis mount's ż over it. Times and velocities are binary
/// fractions (dt = 2⁻⁶ s), so every figure below is exact.
#[test]
fn semi_active_takes_dt_and_the_acceleration_from_its_last_update() {
    use suspension::control::{SemiActive, C1_MAX, C1_MIN};
    use suspension_rapier::vehicle::semi_active;
    use suspension_rapier::{CornerHandle, CornerState};
    let state = |time: f64, z_dot: f64, v: f64| {
        let mut s = CornerState {
            corner: CornerHandle(0),
            time,
            shock: Default::default(),
            mounts: Default::default(),
            tyre: Default::default(),
            c1: 1000.0,
        };
        s.mounts.v_chassis = z_dot;
        // The damper's rate ż1 − ẏ = v.
        s.shock.z1_dot = v;
        s
    };
    let dt = 0.015625;
    // ADD: c_max when z̈·v > 0. ż from −dt to +dt over dt: z̈ = +2 m/s² with v > 0.
    let mut add = semi_active(SemiActive::add());
    assert_eq!(
        add.c1(&state(0.5, -dt, 0.1)).unwrap(),
        C1_MIN,
        "z̈ = 0 at the first"
    );
    assert_eq!(add.c1(&state(0.5 + dt, dt, 0.1)).unwrap(), C1_MAX, "z̈ = +2");
    // Repeated time: dt = 0, z̈ = 0 (not 0/0).
    assert_eq!(
        add.c1(&state(0.5 + dt, dt, 0.1)).unwrap(),
        C1_MIN,
        "same time"
    );
    // Decelerating: z̈ = (0 − dt)/dt = −1 < 0.
    assert_eq!(add.c1(&state(0.5 + 2.0 * dt, 0.0, 0.1)).unwrap(), C1_MIN);
    // Skyhook on-off with a rate limit of 1e4 N·s/m per s: from c_min (ż·v < 0) to c_max
    // (ż·v > 0) moves 1e4·dt = 156.25 N·s/m, then nothing at a repeated time.
    let mut sky = semi_active(SemiActive::skyhook_on_off().with_rate_limit(1e4).unwrap());
    assert_eq!(sky.c1(&state(0.5, -0.1, 0.1)).unwrap(), C1_MIN);
    assert_eq!(sky.c1(&state(0.5 + dt, 0.1, 0.1)).unwrap(), C1_MIN + 156.25);
    assert_eq!(sky.c1(&state(0.5 + dt, 0.1, 0.1)).unwrap(), C1_MIN + 156.25);
    assert_eq!(
        sky.c1(&state(0.5 + 3.0 * dt, 0.1, 0.1)).unwrap(),
        C1_MIN + 3.0 * 156.25
    );
}

/// `Vehicle::set_c1_all` is all or none: with corner 3's backend failing to take a new c1 (as
/// an FMU whose outputs cannot be read after its fmi2SetReal took it), the call is refused and
/// the car is left exactly as before (bodies, forces, every corner's c1 and shock outputs), and
/// it then runs bit for bit as a twin that was never asked; an invalid c1 (NaN, −1) is refused
/// likewise. The same change made as a loop of per-corner `set_c1` calls (the demo's before
/// plg5) leaves corners 0–2 changed: that is what this guards against (a `set_c1_all` written
/// as that loop fails the first assertion). Exact comparisons: nothing may change at all.
#[test]
fn a_refused_set_c1_all_changes_no_corner() {
    use std::sync::atomic::Ordering::Relaxed;
    let faulty = || {
        let faults = Arc::new(Faults::default());
        (
            bump_car_with(vec![None, None, None, Some(faults.clone())]),
            faults,
        )
    };
    let (mut car, faults) = faulty();
    let (mut twin, _) = faulty();
    for _ in 0..100 {
        car.step();
        twin.step();
    }
    let c1 = car.vehicle.strut(car.corners[0]).unwrap().c1();
    let before = vehicle_state(&car);
    faults.set_c1.store(true, Relaxed);
    assert!(car.vehicle.set_c1_all(c1 / 2.0).is_err());
    assert_eq!(
        vehicle_state(&car),
        before,
        "a refused set_c1_all changed the car"
    );
    for bad in [f64::NAN, -1.0, f64::INFINITY] {
        assert!(car.vehicle.set_c1_all(bad).is_err(), "c1 = {bad} accepted");
        assert_eq!(vehicle_state(&car), before, "c1 = {bad} changed the car");
    }
    faults.set_c1.store(false, Relaxed);
    for _ in 0..300 {
        car.step();
        twin.step();
    }
    assert_eq!(vehicle_state(&car), vehicle_state(&twin));
    // Accepted, it changes every corner (and the car's motion).
    car.vehicle.set_c1_all(c1 / 2.0).unwrap();
    for &k in &car.corners {
        assert_eq!(car.vehicle.strut(k).unwrap().c1(), c1 / 2.0);
    }
    // The per-corner loop is not atomic: the refusal on corner 3 comes after corners 0–2
    // took the change.
    let (mut looped, faults) = faulty();
    looped.step();
    faults.set_c1.store(true, Relaxed);
    let refused = looped
        .corners
        .clone()
        .iter()
        .try_for_each(|&k| looped.vehicle.set_c1(k, c1 / 2.0));
    assert!(refused.is_err());
    let changed: Vec<f64> = (0..4)
        .map(|i| looped.vehicle.strut(looped.corners[i]).unwrap().c1())
        .collect();
    assert_eq!(changed, [c1 / 2.0, c1 / 2.0, c1 / 2.0, c1]);
}

/// The update reuses what completing the last step measured (each strut's mounts, each
/// wheel's height and velocity) for planning the next one, within the same call. A car whose
/// last step is completed by `Vehicle::sync` right after the pipeline step plans from fresh
/// measurements instead (that call's measurements are forgotten when the update starts): the
/// two run bit for bit alike over the bump, steered and driven (exact: the reuse may change
/// nothing).
#[test]
fn reusing_the_completions_measurements_changes_nothing() {
    let run = |sync_after_step: bool| {
        let mut c = bump_car();
        c.vehicle.set_steering(c.corners[0], 0.01).unwrap();
        c.vehicle.set_steering(c.corners[1], 0.01).unwrap();
        c.vehicle.set_engine_force(c.corners[2], 200.0).unwrap();
        let mut states = Vec::new();
        for _ in 0..400 {
            c.step();
            if sync_after_step {
                c.vehicle
                    .sync(&c.world.bodies, &c.world.impulse_joints)
                    .unwrap();
            }
            // The bodies (the vehicle's outputs differ until the step is completed).
            let bodies: Vec<_> = c
                .world
                .bodies
                .iter()
                .map(|(_, b)| (*b.position(), b.linvel(), b.angvel()))
                .collect();
            states.push(format!("{bodies:?}"));
        }
        c.vehicle
            .sync(&c.world.bodies, &c.world.impulse_joints)
            .unwrap();
        states.push(vehicle_state(&c));
        states
    };
    let (reused, fresh) = (run(false), run(true));
    assert_eq!(reused.len(), fresh.len());
    for (k, (a, b)) in reused.iter().zip(&fresh).enumerate() {
        assert_eq!(a, b, "step {k}");
    }
}

/// A body moved between a `Vehicle::sync` and the next update is measured afresh by that
/// update (the completion's measurements are reused only within one update call): on the bump
/// car at rest (step 20 of 1 ms, before the bump), car A is completed by `sync`, then wheel 0
/// is given 0.5 m/s more upward velocity and wheel 1 is lifted 0.2 m, and updated; its twin B is
/// updated without the nudge. Corner 0's strut must predict the wheel mount 0.5·(axis·Y) m/s
/// faster than B's and the chassis mount as B's (measured: wheel 0.5 − 1.1e-16 m/s, one ulp
/// of 0.5, with axis·Y = 1; chassis exactly 0; bound 5e-16 m/s, a few ulps, against the 0.5
/// m/s a stale reading misses); corner 1's tyre, 0.2 m above the road, must plan no contact
/// while B's plans it (its static deflection (200 + 12 + 1) kg·g/k3 is 5.7 mm). A stale reading gives A B's figures.
#[test]
fn a_body_moved_after_sync_is_measured_afresh_by_the_next_update() {
    let run = |nudge: bool| {
        let mut c = bump_car();
        for _ in 0..20 {
            c.step();
        }
        c.vehicle
            .sync(&c.world.bodies, &c.world.impulse_joints)
            .unwrap();
        if nudge {
            let w0 = c.vehicle.wheel(c.corners[0]).unwrap();
            let v = c.world.bodies[w0].linvel() + Vector::new(0.0, 0.5, 0.0);
            c.world.bodies[w0].set_linvel(v, true);
            let w1 = c.vehicle.wheel(c.corners[1]).unwrap();
            let p = c.world.bodies[w1].translation() + Vector::new(0.0, 0.2, 0.0);
            c.world.bodies[w1].set_translation(p, true);
        }
        c.vehicle.update_world(&mut c.world).unwrap();
        let strut = c.vehicle.strut(c.corners[0]).unwrap();
        let axis_y = (*c.world.bodies[c.vehicle.chassis()].rotation() * Vector::Y).y;
        (
            strut.step_response().predicted,
            axis_y,
            c.vehicle.tyre(c.corners[1]).unwrap().outputs().in_contact,
        )
    };
    let ((moved, axis_y, lifted_contact), (still, _, still_contact)) = (run(true), run(false));
    let dv = [moved[0] - still[0], moved[1] - still[1]];
    println!("Δ predicted (chassis, wheel) {dv:?}, axis·Y {axis_y}");
    assert!(dv[0].abs() < 5e-16, "chassis mount {dv:?}");
    assert!((dv[1] - 0.5 * axis_y).abs() < 5e-16, "wheel mount {dv:?}");
    assert!(still_contact, "the tyre at rest plans contact");
    assert!(!lifted_contact, "a wheel lifted 0.2 m plans contact");
}

/// `Vehicle::update` with the world's parts is `update_world` (which calls it with the world's
/// gravity, here the vehicle's own): two bump cars, one updated each way, run bit for bit
/// alike over 200 steps of 1 ms, and the bump moves the chassis (exact: the same calls).
#[test]
fn update_with_the_worlds_parts_is_update_world() {
    let run = |parts: bool| {
        let mut c = bump_car();
        for _ in 0..200 {
            if parts {
                let w = &mut c.world;
                let queries = w.broad_phase.as_query_pipeline_mut(
                    w.narrow_phase.query_dispatcher(),
                    &mut w.bodies,
                    &mut w.colliders,
                    QueryFilter::default(),
                );
                c.vehicle
                    .update(&w.integration_parameters, &mut w.impulse_joints, queries)
                    .unwrap();
                w.step();
            } else {
                c.step();
            }
        }
        c.vehicle
            .sync(&c.world.bodies, &c.world.impulse_joints)
            .unwrap();
        (vehicle_state(&c), c.chassis().translation().y)
    };
    let ((parts, y), (world, _)) = (run(true), run(false));
    assert_eq!(parts, world);
    // Design height 0.6 m; the 2 cm bump reaches the chassis from 0.05 s.
    assert!(
        (y - CG_HEIGHT).abs() > 1e-4,
        "the chassis did not move: {y}"
    );
}

/// A refused update takes back the semi-active law's memory of the call it made (its last
/// time and ż, the law's own state): ADD (which reads z̈ = Δż/Δt from its last update) on
/// corners 0–2, corner 3's controller asking for NaN on every 7th step of the bump (after
/// corners 0–2's ran); each refused update is retried at once and the car runs bit for bit as
/// its twin that was never refused (exact). Without the take-back the retry sees its own
/// time again (Δt = 0, z̈ = 0) and ADD chooses otherwise.
#[test]
fn a_refused_update_rolls_back_the_semi_active_laws_memory() {
    use std::sync::atomic::{AtomicBool, Ordering::Relaxed};
    use suspension::control::SemiActive;
    use suspension_rapier::vehicle::semi_active;
    use suspension_rapier::CornerState;
    let run = |refusals: bool| {
        let mut c = bump_car();
        let refuse = Arc::new(AtomicBool::new(false));
        for &k in &c.corners[..3] {
            c.vehicle
                .set_controller(k, Some(semi_active(SemiActive::add())))
                .unwrap();
        }
        let flag = refuse.clone();
        let last: suspension_rapier::DamperController =
            Box::new(
                move |_: &CornerState| {
                    if flag.load(Relaxed) {
                        f64::NAN
                    } else {
                        1500.0
                    }
                },
            );
        c.vehicle.set_controller(c.corners[3], Some(last)).unwrap();
        let mut states = Vec::new();
        let mut refused = 0;
        for k in 0..300 {
            if refusals && k % 7 == 3 {
                refuse.store(true, Relaxed);
                assert!(c.vehicle.update_world(&mut c.world).is_err());
                refuse.store(false, Relaxed);
                refused += 1;
            }
            c.step();
            states.push(vehicle_state(&c));
        }
        (states, refused)
    };
    let ((refused, n), (twin, _)) = (run(true), run(false));
    assert!(n > 40);
    for (k, (a, b)) in refused.iter().zip(&twin).enumerate() {
        assert_eq!(a, b, "step {k}");
    }
}
