//! Scene-level behaviour: rest at design height, a chassis shared by two corners, bad settings.

mod common;

use common::native_rig;
use std::sync::Arc;
use suspension::road::{Bump, Step};
use suspension::ChangingStiffnessParams;
use suspension_rapier::rapier3d_f64::prelude::*;
use suspension_rapier::{
    NativeShock, PluginError, QuarterCarRig, RoadProfile, SuspensionSet, TyreParams,
};

#[test]
fn a_car_at_rest_stays_at_its_design_height() {
    for dt in [1e-3, 1.0 / 60.0] {
        let mut rig = native_rig(
            Step {
                amplitude: 0.0,
                time: 0.0,
            },
            dt,
        );
        let samples = rig.run(5.0).unwrap();
        let worst = samples
            .iter()
            .map(|s| s.z.abs().max(s.y.abs()))
            .fold(0.0, f64::max);
        println!("dt {dt:.6}: largest displacement at rest {worst:.3e} m");
        // Measured: 1 ms exactly 0; 1/60 s 1.1e-16 m (rounding only).
        assert!(worst < 1e-12, "dt {dt}: the car moved {worst} m at rest");
    }
}

/// A 400 kg chassis on two identical corners (vertical translation only) must move exactly like
/// the 200 kg quarter car: forces are reset once per body, not once per corner.
#[test]
fn a_chassis_shared_by_two_corners_matches_the_quarter_car() {
    let p = ChangingStiffnessParams::default();
    let g = 9.81;
    let dt = 1e-3;
    let road = Bump {
        height: 0.02,
        length: 2.0,
        speed: 10.0,
        start: 0.1,
    };
    let mut bodies = RigidBodySet::new();
    let mut joints = ImpulseJointSet::new();
    let ground = bodies.insert(RigidBodyBuilder::fixed());
    let vertical = |b: RigidBodyBuilder| {
        b.enabled_translations(false, true, false)
            .lock_rotations()
            .can_sleep(false)
    };
    let chassis = bodies.insert(
        vertical(RigidBodyBuilder::dynamic())
            .translation(Vector::new(0.0, 0.6, 0.0))
            .additional_mass(2.0 * p.m1),
    );
    let mut set = SuspensionSet::new();
    for x in [-0.8, 0.8] {
        let wheel = bodies.insert(
            vertical(RigidBodyBuilder::dynamic())
                .translation(Vector::new(x, 0.3, 0.0))
                .additional_mass(p.m2),
        );
        let strut = joints.insert(
            chassis,
            wheel,
            PrismaticJointBuilder::new(Vector::Y).local_anchor1(Vector::new(x, -0.3, 0.0)),
            true,
        );
        let shock = NativeShock::new(QuarterCarRig::shock_params(&p, g), p.c1).unwrap();
        set.insert_strut(&bodies, &mut joints, strut, Box::new(shock))
            .unwrap();
        set.insert_tyre(
            &bodies,
            &mut joints,
            ground,
            wheel,
            Vector::Y,
            TyreParams {
                stiffness: p.k3,
                damping: p.c2,
                static_load: (p.m1 + p.m2) * g,
            },
            Arc::new(RoadProfile(road)),
        )
        .unwrap();
    }
    let params = IntegrationParameters {
        dt,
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
    let mut single = native_rig(road, dt);
    let mut worst = 0.0f64;
    for _ in 0..1500 {
        set.step(&mut bodies, &mut joints, &params).unwrap();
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
        single.step().unwrap();
        let z = bodies[chassis].translation().y - 0.6;
        worst = worst.max((z - single.sample().z).abs());
    }
    println!("two corners vs quarter car: max |Δz| = {worst:.3e} m");
    assert!(
        worst < 1e-6,
        "the shared chassis moved differently by {worst} m"
    );
}

#[test]
fn substeps_are_refused() {
    let mut rig = native_rig(Step::default(), 1e-3);
    let params = IntegrationParameters::default(); // 4 substeps
    let err = rig.set.step(&mut rig.bodies, &mut rig.joints, &params);
    assert!(matches!(err, Err(PluginError::UnsupportedIntegration(_))));
}

/// A step that is not positive and finite is refused by the set itself (the `Vehicle` checks
/// dt before it, so only a bare `SuspensionSet` reaches this check): dt = 0, −1 ms, ±∞ and
/// NaN, each with one solver iteration, change nothing (the bodies' poses, velocities and user
/// forces, the joints' motors, every element's outputs and the set's time, compared as exact
/// text); the same parameters with dt = 1 ms are taken.
#[test]
fn a_step_that_is_not_positive_and_finite_is_refused_and_changes_nothing() {
    let mut rig = native_rig(Step::default(), 1e-3);
    rig.run(0.01).unwrap();
    let before = rig_state(&rig);
    let one = |dt| IntegrationParameters {
        dt,
        num_solver_iterations: 1,
        ..IntegrationParameters::default()
    };
    for dt in [0.0, -1e-3, f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
        let err = rig.set.step(&mut rig.bodies, &mut rig.joints, &one(dt));
        assert!(
            matches!(err, Err(PluginError::UnsupportedIntegration(_))),
            "dt {dt}: {err:?}"
        );
        assert_eq!(rig_state(&rig), before, "dt {dt}");
    }
    rig.set
        .step(&mut rig.bodies, &mut rig.joints, &one(1e-3))
        .unwrap();
}

/// A tyre whose joint was removed refuses the step before anything changes (what its prepare
/// would otherwise skip in silence, leaving the wheel without its tyre for the step): the error
/// names it, and the bodies, motors, outputs and time are as they were (exact text).
#[test]
fn a_removed_tyre_joint_is_refused_and_changes_nothing() {
    let mut rig = native_rig(Step::default(), 1e-3);
    rig.run(0.01).unwrap();
    let joint = rig.set.tyres().next().unwrap().1.joint();
    rig.joints.remove(joint, true);
    let before = rig_state(&rig);
    let params = IntegrationParameters {
        dt: 1e-3,
        num_solver_iterations: 1,
        ..IntegrationParameters::default()
    };
    let err = rig.set.step(&mut rig.bodies, &mut rig.joints, &params);
    assert!(
        matches!(&err, Err(PluginError::InvalidHandle(m)) if m.contains("tyre joint")),
        "{err:?}"
    );
    assert_eq!(rig_state(&rig), before);
}

/// What a refused step must leave as it was: the bodies' poses, velocities and user forces,
/// the joints' motors, the shocks' outputs and the set's time (as text: `{:?}` prints each f64
/// exactly).
fn rig_state(rig: &QuarterCarRig) -> String {
    let bodies: Vec<_> = rig
        .bodies
        .iter()
        .map(|(_, b)| (*b.position(), b.linvel(), b.user_force()))
        .collect();
    let motors: Vec<_> = rig.joints.iter().map(|(_, j)| j.data.motors).collect();
    let struts: Vec<_> = rig.set.struts().map(|(_, s)| s.outputs()).collect();
    format!("{bodies:?} {motors:?} {struts:?} {}", rig.set.time())
}
