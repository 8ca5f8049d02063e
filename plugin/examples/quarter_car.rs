//! A quarter car built by hand in a rapier scene: a chassis body, a wheel on a prismatic strut,
//! the changing-stiffness shock on the strut and a tyre under the wheel, driven over a bump.
//!
//! ```text
//! cargo run --release -p suspension-rapier --example quarter_car            # native backend
//! cargo run --release -p suspension-rapier --example quarter_car -- --fmu   # FMU backend
//! ```
//! (the FMU backend needs `cargo run --release -p suspension-fmu --bin package-fmu` first).

use std::sync::Arc;
use suspension::road::Bump;
use suspension_rapier::rapier3d_f64::prelude::*;
use suspension_rapier::{
    FmuShock, FmuShockOptions, NativeShock, RoadProfile, ShockBackend, ShockParams, SuspensionSet,
    TyreParams,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let use_fmu = std::env::args().any(|a| a == "--fmu");
    let (m_body, m_wheel, g) = (200.0, 12.0, 9.81);

    let mut bodies = RigidBodySet::new();
    let mut joints = ImpulseJointSet::new();
    let ground = bodies.insert(RigidBodyBuilder::fixed());
    let vertical =
        |b: RigidBodyBuilder| b.enabled_translations(false, true, false).lock_rotations();
    let chassis = bodies.insert(
        vertical(RigidBodyBuilder::dynamic())
            .translation(Vector::new(0.0, 0.6, 0.0))
            .additional_mass(m_body),
    );
    let wheel = bodies.insert(
        vertical(RigidBodyBuilder::dynamic())
            .translation(Vector::new(0.0, 0.3, 0.0))
            .additional_mass(m_wheel),
    );
    // The strut: body1 the chassis, body2 the wheel, the shock acts along its axis.
    let strut = joints.insert(
        chassis,
        wheel,
        PrismaticJointBuilder::new(Vector::Y).local_anchor1(Vector::new(0.0, -0.3, 0.0)),
        true,
    );

    // The shock carries the body's weight at the design position (preload).
    let params = ShockParams {
        m3: 1.0,
        k1: 5190.0,
        k2: 49050.0,
        preload: m_body * g,
    };
    let c1 = suspension::c1_for_openings(2)?;
    let backend: Box<dyn ShockBackend> = if use_fmu {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        Box::new(FmuShock::load(
            &FmuShock::default_path(&root),
            params,
            c1,
            &FmuShockOptions::default(),
        )?)
    } else {
        Box::new(NativeShock::new(params, c1)?)
    };

    let mut set = SuspensionSet::new();
    let shock = set.insert_strut(&bodies, &mut joints, strut, backend)?;
    let bump = Bump {
        height: 0.03,
        length: 1.0,
        speed: 10.0,
        start: 0.2,
    };
    set.insert_tyre(
        &bodies,
        &mut joints,
        ground,
        wheel,
        Vector::Y,
        TyreParams {
            stiffness: 365_600.0,
            damping: 100.0,
            static_load: (m_body + m_wheel) * g,
        },
        Arc::new(RoadProfile(bump)),
    )?;

    // Rapier's default 1/60 s step; one substep (the plugin requires it).
    let params = IntegrationParameters {
        num_solver_iterations: 1,
        num_internal_pgs_iterations: 8,
        ..IntegrationParameters::default()
    };
    let mut pipeline = PhysicsPipeline::new();
    let (mut islands, mut broad, mut narrow) = (
        IslandManager::new(),
        BroadPhaseBvh::new(),
        NarrowPhase::new(),
    );
    let (mut colliders, mut multibody, mut soft, mut ccd) = (
        ColliderSet::new(),
        MultibodyJointSet::new(),
        SoftBodySet::new(),
        CCDSolver::new(),
    );

    println!("backend: {}", if use_fmu { "FMU" } else { "native" });
    println!("   t [s]    z [mm]    y [mm]  travel [mm]  tyre [N]");
    for k in 0..90 {
        if k == 45 {
            // Semi-active control: softer damper from 0.75 s on.
            set.strut_mut(shock)
                .unwrap()
                .set_c1(suspension::c1_for_openings(4)?)?;
        }
        set.step(&mut bodies, &mut joints, &params)?;
        pipeline.step(
            Vector::new(0.0, -g, 0.0),
            &params,
            &mut islands,
            &mut broad,
            &mut narrow,
            &mut bodies,
            &mut colliders,
            &mut joints,
            &mut multibody,
            &mut soft,
            &mut ccd,
            &(),
            &(),
        );
        set.sync(&bodies, &joints)?;
        if k % 6 == 5 {
            let s = set.strut(shock).unwrap().outputs();
            let t = set.tyres().next().unwrap().1.outputs();
            println!(
                "{:8.3} {:9.3} {:9.3} {:12.3} {:9.1}",
                set.time(),
                (bodies[chassis].translation().y - 0.6) * 1e3,
                (bodies[wheel].translation().y - 0.3) * 1e3,
                s.travel * 1e3,
                t.force
            );
        }
    }
    Ok(())
}
