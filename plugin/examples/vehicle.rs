//! A car on four changing-stiffness shocks driven at rapier's default 1/60 s over a box bump
//! (a collider on the ground) and through a 3.5 m lane change, with a one-line summary.
//!
//! ```text
//! cargo run --release -p suspension-rapier --example vehicle            # native shocks
//! cargo run --release -p suspension-rapier --example vehicle -- --fmu   # FMU shocks
//! ```
//! (the FMU needs `cargo run --release -p suspension-fmu --bin package-fmu` first). Only this
//! crate and its re-exports are used. `cargo test` runs the test at the bottom.

use suspension_rapier::rapier3d_f64::prelude::*;
use suspension_rapier::{
    ChangingStiffnessParams, CornerBuilder, CornerHandle, FmuShock, FmuShockOptions, Ground,
    NativeShock, PluginError, ShockBackend, ShockParams, TyreParams, Vehicle, GRAVITY,
};

/// Speed [m/s], wheelbase and track [m], sprung mass [kg], wheel radius [m].
const SPEED: f64 = 15.0;
const WHEELBASE: f64 = 2.7;
const TRACK: f64 = 1.55;
const SPRUNG: f64 = 800.0;
const RADIUS: f64 = 0.3;
/// The bump: 5 cm high, 0.5 m long, across the road at x = 20 m.
const BUMP_X: f64 = 20.0;
/// The lane change: 3.5 m to the left between x = 60 m and x = 100 m.
const LANE: (f64, f64, f64) = (60.0, 100.0, 3.5);

/// What the run measured.
#[derive(Debug, Clone, Copy)]
pub struct Summary {
    /// Largest chassis heave from its design height over the bump [m].
    pub max_heave: f64,
    /// Largest roll angle [deg].
    pub max_roll: f64,
    /// Lateral offset at the end (left positive) [m].
    pub lateral_offset: f64,
    /// Largest overshoot of the lane's offset [m].
    pub overshoot: f64,
    /// Smallest vertical tyre load [N].
    pub min_tyre_load: f64,
    /// Speed at the end [m/s].
    pub final_speed: f64,
}

/// The lane's offset and heading at x.
fn lane(x: f64) -> (f64, f64) {
    let (x0, x1, w) = LANE;
    if x <= x0 || x >= x1 {
        return (if x >= x1 { w } else { 0.0 }, 0.0);
    }
    let u = std::f64::consts::PI * (x - x0) / (x1 - x0);
    let y = 0.5 * w * (1.0 - u.cos());
    let slope = 0.5 * w * u.sin() * std::f64::consts::PI / (x1 - x0);
    (y, slope.atan())
}

fn shock(p: &ChangingStiffnessParams, fmu: bool) -> Result<Box<dyn ShockBackend>, PluginError> {
    let params = ShockParams {
        m3: p.m3,
        k1: p.k1,
        k2: p.k2,
        preload: (SPRUNG / 4.0 + p.m3) * GRAVITY,
    };
    Ok(if fmu {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let path = FmuShock::default_path(&root);
        Box::new(FmuShock::load(
            &path,
            params,
            p.c1,
            &FmuShockOptions::default(),
        )?)
    } else {
        Box::new(NativeShock::new(params, p.c1)?)
    })
}

/// Builds the scene and drives to x = 160 m.
pub fn run(fmu: bool) -> Result<Summary, PluginError> {
    let p = ChangingStiffnessParams::default();
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, -GRAVITY, 0.0);
    // Rapier's default 1/60 s, one substep (the plugin requires it).
    world.integration_parameters = IntegrationParameters {
        num_solver_iterations: 1,
        num_internal_pgs_iterations: 8,
        ..IntegrationParameters::default()
    };
    let ground = world.insert_body(RigidBodyBuilder::fixed());
    world.insert_collider(
        ColliderBuilder::cuboid(500.0, 0.5, 500.0).translation(Vector::new(0.0, -0.5, 0.0)),
        Some(ground),
    );
    world.insert_collider(
        ColliderBuilder::cuboid(0.25, 0.025, 5.0).translation(Vector::new(BUMP_X, 0.025, 0.0)),
        Some(ground),
    );
    let (a, t) = (WHEELBASE / 2.0, TRACK / 2.0);
    let chassis = world.insert_body(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(0.0, 0.6, 0.0))
            .linvel(Vector::new(SPEED, 0.0, 0.0))
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                SPRUNG,
                Vector::new(SPRUNG * t * t, SPRUNG * (a * a + t * t), SPRUNG * a * a),
            ))
            .can_sleep(false),
    );
    // The body shell overlaps the wheels: the vehicle keeps them from colliding.
    world.insert_collider(
        ColliderBuilder::cuboid(2.0, 0.3, 0.9).density(0.0),
        Some(chassis),
    );
    let mut car = Vehicle::new(&mut world.bodies, chassis, Ground::Colliders)?;
    let mut corners: Vec<CornerHandle> = Vec::new();
    for x in [a, -a] {
        for z in [-t, t] {
            let tyre = TyreParams {
                stiffness: p.k3,
                damping: p.c2,
                static_load: (SPRUNG / 4.0 + p.m2 + p.m3) * GRAVITY,
            };
            let corner = CornerBuilder::new(Vector::new(x, 0.0, z), shock(&p, fmu)?, tyre)
                .rest_length(0.6 - RADIUS)
                .radius(RADIUS)
                .wheel(p.m2, 1.0)
                .collider(
                    ColliderBuilder::cylinder(0.1, RADIUS)
                        .rotation(Vector::X * std::f64::consts::FRAC_PI_2),
                );
            let w = &mut world;
            corners.push(car.add_corner(
                &mut w.bodies,
                &mut w.colliders,
                &mut w.impulse_joints,
                corner,
            )?);
        }
    }
    let mut s = Summary {
        max_heave: 0.0,
        max_roll: 0.0,
        lateral_offset: 0.0,
        overshoot: 0.0,
        min_tyre_load: f64::INFINITY,
        final_speed: SPEED,
    };
    loop {
        let body = &world.bodies[chassis];
        let (pos, rot) = (body.translation(), body.position().rotation);
        if pos.x > 160.0 {
            break;
        }
        let forward = rot * Vector::X;
        let heading = (-forward.z).atan2(forward.x);
        let (y_lane, heading_lane) = lane(pos.x + 0.5 * WHEELBASE);
        let offset = -pos.z;
        // A driver: steer to the lane's heading and offset, rear drive holds the speed.
        let steer = (0.08 * (y_lane - offset) + 1.2 * (heading_lane - heading)).clamp(-0.3, 0.3);
        let speed = body.linvel().length();
        for &k in &corners[..2] {
            car.set_steering(k, steer)?;
        }
        for &k in &corners[2..] {
            car.set_engine_force(k, 300.0 * (SPEED - speed))?;
        }
        car.update_world(&mut world)?;
        world.step();
        let body = &world.bodies[chassis];
        let rot = body.position().rotation;
        if body.translation().x < BUMP_X + 10.0 {
            s.max_heave = s.max_heave.max((body.translation().y - 0.6).abs());
        }
        s.max_roll = s
            .max_roll
            .max((rot * Vector::Z).y.abs().asin().to_degrees());
        s.lateral_offset = -body.translation().z;
        s.overshoot = s.overshoot.max(s.lateral_offset - LANE.2);
        s.final_speed = body.linvel().length();
        for &k in &corners {
            let tyre = car.tyre(k)?.outputs();
            s.min_tyre_load = s.min_tyre_load.min(tyre.force);
        }
    }
    Ok(s)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let fmu = std::env::args().any(|a| a == "--fmu");
    let s = run(fmu)?;
    println!(
        "vehicle ({}, dt 1/60 s, {SPEED} m/s): bump 5 cm max heave {:.1} mm; lane change {:.2} m \
         (overshoot {:.2} m), max roll {:.2} deg; min tyre load {:.0} N; final speed {:.2} m/s",
        if fmu { "FMU" } else { "native" },
        s.max_heave * 1e3,
        s.lateral_offset,
        s.overshoot,
        s.max_roll,
        s.min_tyre_load,
        s.final_speed
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_car_clears_the_bump_and_changes_lane() {
        let s = super::run(false).unwrap();
        println!("{s:?}");
        // Measured: heave 6.7 mm, offset 3.50 m (overshoot 0.18 m), roll 5.43 deg (the
        // paper's soft k1: 2.4 m/s² at 0.6 m over 12.5 kN·m/rad), min load 0 N (a wheel flies
        // off the 5 cm bump at 15 m/s), final speed 15.00 m/s. Bounds: the car must feel the
        // bump, end in its lane within 5 cm, roll, keep its speed within 1 %, no NaN.
        assert!(s.max_heave > 2e-3 && s.max_heave < 0.05, "{s:?}");
        assert!((s.lateral_offset - 3.5).abs() < 0.05, "{s:?}");
        assert!(s.max_roll > 2.0 && s.max_roll < 10.0, "{s:?}");
        assert!(
            s.min_tyre_load.is_finite() && s.min_tyre_load >= 0.0,
            "{s:?}"
        );
        assert!((s.final_speed - super::SPEED).abs() < 0.15, "{s:?}");
    }

    #[test]
    fn fmu_shocks_drive_the_same_car() {
        // Needs `cargo run --release -p suspension-fmu --bin package-fmu` first.
        let (n, f) = (super::run(false).unwrap(), super::run(true).unwrap());
        let pairs = [
            (n.max_heave, f.max_heave),
            (n.max_roll, f.max_roll),
            (n.lateral_offset, f.lateral_offset),
            (n.min_tyre_load, f.min_tyre_load),
            (n.final_speed, f.final_speed),
        ];
        let worst = pairs.iter().map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        println!("native {n:?}\nfmu    {f:?}\nworst difference {worst:.3e}");
        // Measured 1.2e-14 (rounding; the roll angle in degrees the largest); bound 2e-14.
        assert!(worst < 2e-14, "native and FMU differ by {worst}");
    }
}
