//! The two plugin mutants that no test saw (docs/mutants-plugin.md, "Not killed, not
//! equivalent"), each against a reference derived by hand, sharing no code with the plugin:
//!
//! - the time at which a function terrain's normal is read (`Terrain::normal(end, time + h)` in
//!   `Vehicle::update`): a plane that tilts at a known rate pushes the car downhill by
//!   s(t + h)·F_up per wheel and step, so the car's generalised momentum after N steps is the sum
//!   of those pushes;
//! - the spin's reaction torque `I·Δω/h + R·F_x` on the wheel body: with a large spin inertia the
//!   drive's load transfer (read from the tyres' normal loads) follows a rigid-body moment
//!   balance in which the whole drive torque T reaches the chassis.

mod common;

use std::sync::Arc;
use suspension_rapier::rapier3d_f64::prelude::*;
use suspension_rapier::terrain::{Flat, Terrain};
use suspension_rapier::{
    ChangingStiffnessParams, CornerBuilder, CornerHandle, Ground, Vehicle, GRAVITY,
};

const SPRUNG: f64 = 800.0;
/// Half wheelbase a (front and rear alike) and half track [m].
const HALF_WHEELBASE: f64 = 1.35;
const HALF_TRACK: f64 = 0.775;
const RADIUS: f64 = 0.3;
/// Chassis centre of mass (and the struts' hard points) above the road at rest [m].
const CG_HEIGHT: f64 = 0.6;
const DT: f64 = 1.0 / 60.0;

struct Car {
    world: PhysicsWorld,
    vehicle: Vehicle,
    corners: Vec<CornerHandle>,
}

/// The decoupled car of `tests/vehicle.rs` (800 kg on four Table 1 corners, 12 kg wheels, equal
/// corner loads) at its design height on `ground` (height 0) at `speed`, each wheel's spin
/// inertia `inertia`.
fn car(ground: Arc<dyn Terrain>, speed: f64, inertia: f64) -> Car {
    let p = ChangingStiffnessParams::default();
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, -GRAVITY, 0.0);
    world.integration_parameters = IntegrationParameters {
        dt: DT,
        num_solver_iterations: 1,
        num_internal_pgs_iterations: 8,
        ..IntegrationParameters::default()
    };
    let (a, t) = (HALF_WHEELBASE, HALF_TRACK);
    let chassis = world.insert_body(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(0.0, CG_HEIGHT, 0.0))
            .linvel(Vector::new(speed, 0.0, 0.0))
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                SPRUNG,
                Vector::new(SPRUNG * t * t, SPRUNG * (a * a + t * t), SPRUNG * a * a),
            ))
            .can_sleep(false),
    );
    let mut vehicle = Vehicle::new(&mut world.bodies, chassis, Ground::Terrain(ground)).unwrap();
    let mut corners = Vec::new();
    for x in [a, -a] {
        for z in [-t, t] {
            let (shock, tyre) = common::table1_corner(SPRUNG, p.m3);
            let corner = CornerBuilder::new(Vector::new(x, 0.0, z), Box::new(shock), tyre)
                .rest_length(CG_HEIGHT - RADIUS)
                .radius(RADIUS)
                .wheel(p.m2, inertia);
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
}

/// A level road (height 0) whose normal tilts downhill towards +x at a known rate: slope
/// s(t) = `rate`·t, normal (s, 1, 0)/√(1 + s²). The height stays 0, so only the road-plane
/// forces and the normal reaction's downhill part feel the tilt.
struct TiltingPlane {
    rate: f64,
}

impl Terrain for TiltingPlane {
    fn height(&self, _position: Vector, _t: f64) -> f64 {
        0.0
    }
    fn normal(&self, _position: Vector, t: f64) -> Option<Vector> {
        Some(Vector::new(self.rate * t, 1.0, 0.0).normalize())
    }
}

/// The car's generalised momentum along x: every body's m·v_x, each m3's (it moves with the
/// chassis; its inertia acts at the chassis mounts) and each spin's I·ω/R (a road force F_x on
/// a wheel changes the bodies' momentum by h·F_x and the spin's I·ω/R by −h·F_x). `spin`: ω
/// of corner k (the outputs' before the first update are not yet the spin's).
fn momentum(c: &Car, inertia: f64, spin: impl Fn(usize) -> f64) -> f64 {
    let p = ChangingStiffnessParams::default();
    let chassis = c.chassis();
    let mut sum = chassis.mass() * chassis.linvel().x + 4.0 * p.m3 * chassis.linvel().x;
    for (i, &k) in c.corners.iter().enumerate() {
        let w = &c.world.bodies[c.vehicle.wheel(k).unwrap()];
        sum += w.mass() * w.linvel().x + inertia * spin(i) / RADIUS;
    }
    sum
}

#[test]
fn a_tilting_terrains_normal_is_read_at_the_end_of_the_step() {
    let p = ChangingStiffnessParams::default();
    let (rate, inertia, speed) = (0.1, 1.0, 10.0);
    let mut c = car(Arc::new(TiltingPlane { rate }), speed, inertia);
    // The wheels are built rolling freely with the chassis: ω = V/R.
    let p0 = momentum(&c, inertia, |_| speed / RADIUS);
    let n = 30; // 0.5 s, the slope reaching 0.05
    for _ in 0..n {
        c.step();
    }
    let dp = momentum(&c, inertia, |i| {
        c.vehicle.outputs(c.corners[i]).unwrap().slip.omega
    }) - p0;
    // By hand: the update at t_k = k·h reads the normal under the wheel's end-of-step position
    // at t_k + h; the normal reaction's level part F_up·(n/(n·up) − up) = F_up·(s, 0, 0) pushes
    // each wheel, and the four vertical tyres carry the weight W = (M + 4·m2 + 4·m3)·g, so
    //   ΔP = Σ_k h·W·rate·(t_k + h) = W·rate·h²·N(N + 1)/2.
    // (Read at t_k − h it would be W·rate·h²·N(N − 3)/2, 12.9 % less; at t_k·h, 98 % less.)
    let w = (SPRUNG + 4.0 * p.m2 + 4.0 * p.m3) * GRAVITY;
    let nf = n as f64;
    let expected = w * rate * DT * DT * nf * (nf + 1.0) / 2.0;
    let early = w * rate * DT * DT * nf * (nf - 3.0) / 2.0;
    let err = dp / expected - 1.0;
    println!("ΔP {dp:.6} N·s vs {expected:.6} (t − h: {early:.6}): {err:+.3e}");
    // Measured +2.86e-4 (the tyres' loads move about W as the pushes, at the contact points,
    // pitch the car; the spins' backward-Euler step linearises F_x; the tyres' F_x tilt with
    // the road, their x part F_x/√(1 + s²)); bound 4.5e-4 ≈ 1.5×. The mutants are 12.9 % and
    // 98 % away.
    assert!(err.abs() < 4.5e-4, "ΔP {dp} vs {expected}: {err:+e}");
}

#[test]
fn the_drive_torque_reaches_the_chassis_through_the_wheel_body() {
    let p = ChangingStiffnessParams::default();
    // A large spin inertia, so that the torque accelerating the spins, I·ω̇ per wheel, is a
    // large part of the drive torque T (with Table 1's 1 kg·m² it is 3.7 N·m of 150 N·m).
    let (inertia, force, speed) = (50.0, 500.0, 10.0);
    let mut c = car(Arc::new(Flat), speed, inertia);
    // At rest the front axle carries half the weight (equal corner loads).
    let w = (SPRUNG + 4.0 * p.m2 + 4.0 * p.m3) * GRAVITY;
    let front_static = w / 2.0;
    for &k in &c.corners[2..] {
        c.vehicle.set_engine_force(k, force).unwrap();
    }
    // 4 s to settle (the pitch mode is near critically damped at 0.8 Hz), then the mean over
    // the fifth second.
    let (settle, window) = (240, 60);
    for _ in 0..settle {
        c.step();
    }
    let v0 = c.chassis().linvel().x;
    let (mut front, mut total, mut pitch) = (0.0, 0.0, 0.0);
    for _ in 0..window {
        c.step();
        let loads: Vec<f64> = c
            .corners
            .iter()
            .map(|&k| c.vehicle.outputs(k).unwrap().f_z)
            .collect();
        front += (loads[0] + loads[1]) / window as f64;
        total += loads.iter().sum::<f64>() / window as f64;
        pitch += c.chassis().rotation().to_scaled_axis().z / window as f64;
    }
    let accel = (c.chassis().linvel().x - v0) / (window as f64 * DT);
    // By hand, a moment balance of the car's bodies (chassis, wheels) about a point on the
    // road, steady acceleration a, no angular acceleration, up Y, forward X, moments about +Z
    // (nose up): the road's normal loads N_i at the contact points, its forces F_x at the axles
    // (height R), each driven wheel's drive torque T reacted by its body (the engine on the
    // chassis; the spin's I·ω̇ is what the road's R·F_x does not balance), gravity, and the
    // inertia −m·a at each body's centre of mass: the chassis and the m3s (at the hard points)
    // at CG_HEIGHT, the wheels at R. With Σ F_x = (M + 4·m2 + 4·m3)·a, the change of the front
    // axle's load from rest is
    //   L·ΔN_f = −[(M + 4·m3)·(CG_HEIGHT − R)·a + 2·T] − d·θ·(M + 4·m3)·g,
    // the last term because a nose-up pitch θ swings the wheels (hanging d = CG_HEIGHT − R
    // below the hard points) forward under the chassis. θ from the corners' static compliance
    // c = 1/k1 + 1/k3 (k1 carries the static load, the k2 branch none, in series with the
    // tyre): a wheel's balance along its strut, tilted by θ, gives the spring's load change
    // ΔS = ΔN − (F_x − m2·a)·θ, so θ·L = c·(ΔS_rear − ΔS_front) = c·(−ΔN_f − θ·T/R) (the
    // driven wheels' F_x exceed the others' by T/R):
    //   θ = −c·ΔN_f/(L + c·T/R),   ΔN_f = −[(M + 4·m3)·d·a + 2·T]/(L − d·(M + 4·m3)·g·c/(L + c·T/R)).
    let (l, d) = (2.0 * HALF_WHEELBASE, CG_HEIGHT - RADIUS);
    let body = SPRUNG + 4.0 * p.m3;
    let compliance = 1.0 / p.k1 + 1.0 / p.k3;
    let torque = force * RADIUS;
    let swing = l - d * body * GRAVITY * compliance / (l + compliance * force);
    let transfer = -(body * d * accel + 2.0 * torque) / swing;
    let theta = -compliance * transfer / (l + compliance * force);
    // Without the spin's I·ω̇ in the reaction (the mutants `/ h` → `* h`, `% h`), each driven
    // body would get R·F_x = T − I·a/R only.
    let mutant = -(body * d * accel + 2.0 * torque - 2.0 * inertia * accel / RADIUS) / swing;
    let measured = front - front_static;
    let err = measured / transfer - 1.0;
    println!(
        "a {accel:.5} m/s²; ΔN_f {measured:.4} N vs {transfer:.4} ({err:+.3e}; mutant {mutant:.4}); \
         pitch {pitch:.6} rad vs {theta:.6}; ΣN/W − 1 {:+.2e}",
        total / w - 1.0
    );
    // Measured +6.5e-4 (ΔN_f −149.368 N against −149.272 N; the mutants' −106.54 N are 28.6 %
    // away; with I·ω̇ but without the struts' tilt θ·F_x, −149.62 N, −1.7e-3) and the pitch
    // +1.2e-3 (0.010439 rad against 0.010426); the loads' sum W to 1.9e-7. Bounds ≈ 1.5×.
    assert!(err.abs() < 1e-3, "ΔN_f {measured} vs {transfer}: {err:+e}");
    assert!(
        (pitch / theta - 1.0).abs() < 1.8e-3,
        "pitch {pitch} vs {theta}"
    );
    assert!((total / w - 1.0).abs() < 3e-7, "ΣN {total} vs W {w}");
}

/// A level road whose normal leans `lean` rad from up towards +x everywhere: steeper than
/// `vehicle::MIN_NORMAL_UP` (n·up = 0.5, 60°) it is a face the vehicle counts as level.
struct SteepFace {
    lean: f64,
}

impl Terrain for SteepFace {
    fn height(&self, _position: Vector, _t: f64) -> f64 {
        0.0
    }
    fn normal(&self, _position: Vector, _t: f64) -> Option<Vector> {
        Some(Vector::new(self.lean.sin(), self.lean.cos(), 0.0))
    }
}

#[test]
fn a_face_steeper_than_the_limit_counts_as_level() {
    // n·up = cos 70° = 0.342 < 0.5: the car must move exactly as on a flat road (its up is
    // exactly Y, so "level" and "up" are the same vector); read as a normal, the face would
    // push each wheel forward by F_up·tan 70° = 2.7·F_up.
    let (inertia, speed) = (1.0, 10.0);
    let mut steep = car(
        Arc::new(SteepFace {
            lean: 70f64.to_radians(),
        }),
        speed,
        inertia,
    );
    let mut flat = car(Arc::new(Flat), speed, inertia);
    for _ in 0..30 {
        steep.step();
        flat.step();
    }
    let (v_steep, v_flat) = (steep.chassis().linvel(), flat.chassis().linvel());
    // Exact: the same arithmetic on the same numbers.
    assert_eq!(v_steep, v_flat, "steep {v_steep:?} vs flat {v_flat:?}");
    assert_eq!(steep.chassis().translation(), flat.chassis().translation());
}

#[test]
fn the_friction_ellipse_divides_each_force_by_its_own_peak() {
    use suspension_rapier::{GripParams, MagicFormula};
    // A longitudinal peak D_x = 0.82 (wet) against a lateral D_y = 1 (dry): with D = 1 on
    // both (every other test) dividing by D, multiplying by it and taking the remainder
    // agree.
    let (wet, dry) = (MagicFormula::WET_TARMAC, MagicFormula::DRY_TARMAC);
    let grip = GripParams {
        longitudinal: wet,
        lateral: dry,
        ..GripParams::default()
    };
    let (kappa, alpha, fz) = (0.15, 0.12, 3000.0);
    // By hand (the formula retyped): pure slip μ = D·sin(C·atan(B·x − E·(B·x − atan(B·x)))),
    // scaled by r = √((μ_x/D_x)² + (μ_y/D_y)²) where r > 1.
    let mu = |f: MagicFormula, x: f64| {
        let bx = f.b * x;
        f.d * (f.c * (bx - f.e * (bx - bx.atan())).atan()).sin()
    };
    let (mx, my) = (mu(wet, kappa), mu(dry, alpha));
    let r = ((mx / 0.82).powi(2) + (my / 1.0).powi(2)).sqrt();
    assert!(r > 1.2, "the case must be on the ellipse: r = {r}");
    let [fx, fy] = grip.force(kappa, alpha, fz);
    let (fx_ref, fy_ref) = (fz * mx / r, fz * my / r);
    println!("F {fx:.9} {fy:.9} N vs {fx_ref:.9} {fy_ref:.9}; r {r:.6}");
    // Measured: equal to rounding (the same operations); bound 1e-12 relative. Multiplying
    // by D_x instead gives r = 1.17 for 1.37 (the forces 17 % high), the remainder 1.25 (9 %).
    assert!((fx / fx_ref - 1.0).abs() < 1e-12, "F_x {fx} vs {fx_ref}");
    assert!((fy / fy_ref - 1.0).abs() < 1e-12, "F_y {fy} vs {fy_ref}");
}
