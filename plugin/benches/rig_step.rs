//! Cost of one quarter-car rig step at 1 ms and at 1/60 s: the plugin with the native backend, with the FMU
//! backend, and the same rig with rapier's own joint motors as springs only (no plugin), in one
//! run.

use criterion::{criterion_group, criterion_main, Criterion};
use std::sync::Arc;
use std::time::Duration;
use suspension::road::Sine;
use suspension::ChangingStiffnessParams;
use suspension_rapier::rapier3d_f64::prelude::*;
use suspension_rapier::{
    FmuShock, FmuShockOptions, NativeShock, QuarterCarRig, RigOptions, RoadProfile,
};

fn road() -> Arc<RoadProfile<Sine>> {
    Arc::new(RoadProfile(Sine {
        amplitude: 0.01,
        frequency: 2.0,
    }))
}

/// The same bodies and joints, the strut a motor spring k1 + damper c1 and the tyre a motor
/// spring k3 + c2 (no m3, no changing stiffness: what rapier offers by itself).
struct MotorRig {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    joints: ImpulseJointSet,
    multibody: MultibodyJointSet,
    soft: SoftBodySet,
    islands: IslandManager,
    broad: BroadPhaseBvh,
    narrow: NarrowPhase,
    ccd: CCDSolver,
    pipeline: PhysicsPipeline,
    params: IntegrationParameters,
}

impl MotorRig {
    fn new(p: &ChangingStiffnessParams, dt: f64) -> Self {
        let mut bodies = RigidBodySet::new();
        let mut joints = ImpulseJointSet::new();
        let vertical = |b: RigidBodyBuilder| {
            b.enabled_translations(false, true, false)
                .lock_rotations()
                .can_sleep(false)
        };
        let ground = bodies.insert(RigidBodyBuilder::fixed());
        let chassis = bodies.insert(
            vertical(RigidBodyBuilder::dynamic())
                .translation(Vector::new(0.0, 0.6, 0.0))
                .additional_mass(p.m1),
        );
        let wheel = bodies.insert(
            vertical(RigidBodyBuilder::dynamic())
                .translation(Vector::new(0.0, 0.3, 0.0))
                .additional_mass(p.m2),
        );
        let strut = PrismaticJointBuilder::new(Vector::Y)
            .local_anchor1(Vector::new(0.0, -0.3, 0.0))
            .motor_model(MotorModel::ForceBased)
            .motor_position(-0.3, p.k1, p.c1);
        joints.insert(chassis, wheel, strut, true);
        let tyre = PrismaticJointBuilder::new(Vector::Y)
            .local_anchor2(Vector::ZERO)
            .motor_model(MotorModel::ForceBased)
            .motor_position(0.3, p.k3, p.c2);
        joints.insert(ground, wheel, tyre, true);
        Self {
            bodies,
            colliders: ColliderSet::new(),
            joints,
            multibody: MultibodyJointSet::new(),
            soft: SoftBodySet::new(),
            islands: IslandManager::new(),
            broad: BroadPhaseBvh::new(),
            narrow: NarrowPhase::new(),
            ccd: CCDSolver::new(),
            pipeline: PhysicsPipeline::new(),
            params: IntegrationParameters {
                dt,
                num_solver_iterations: 1,
                num_internal_pgs_iterations: RigOptions::default().pgs_iterations,
                ..IntegrationParameters::default()
            },
        }
    }

    fn step(&mut self) {
        self.pipeline.step(
            Vector::new(0.0, -9.81, 0.0),
            &self.params,
            &mut self.islands,
            &mut self.broad,
            &mut self.narrow,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.joints,
            &mut self.multibody,
            &mut self.soft,
            &mut self.ccd,
            &(),
            &(),
        );
    }
}

fn bench(c: &mut Criterion) {
    let p = ChangingStiffnessParams::default();
    for (label, dt) in [("1 ms", 1e-3), ("1/60 s", 1.0 / 60.0)] {
        let opts = RigOptions {
            dt,
            ..RigOptions::default()
        };
        let shock = QuarterCarRig::shock_params(&p, opts.gravity);
        let mut group = c.benchmark_group(format!("rig step ({label})"));

        let mut native = QuarterCarRig::new(
            &p,
            Box::new(NativeShock::new(shock, p.c1).unwrap()),
            road(),
            opts,
        )
        .unwrap();
        group.bench_function("plugin, native backend", |b| {
            b.iter(|| native.step().unwrap())
        });

        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        match FmuShock::load(
            &FmuShock::default_path(&root),
            shock,
            p.c1,
            &FmuShockOptions::default(),
        ) {
            Ok(backend) => {
                let mut fmu = QuarterCarRig::new(&p, Box::new(backend), road(), opts).unwrap();
                group.bench_function("plugin, FMU backend", |b| b.iter(|| fmu.step().unwrap()));
            }
            Err(e) => eprintln!("FMU backend skipped ({e}): run package-fmu first"),
        }

        let mut motors = MotorRig::new(&p, dt);
        group.bench_function("rapier joint motors only", |b| b.iter(|| motors.step()));
        group.finish();
    }

    // A 2 kg wheel at 1/60 s: the strut is implicit (θ > 0), so every step probes the
    // end-of-step force once (one save, advance, restore of the backend).
    let light = ChangingStiffnessParams { m2: 2.0, ..p };
    let opts = RigOptions {
        dt: 1.0 / 60.0,
        ..RigOptions::default()
    };
    let shock = QuarterCarRig::shock_params(&light, opts.gravity);
    let mut group = c.benchmark_group("rig step (1/60 s, 2 kg wheel, implicit strut)");
    let mut native = QuarterCarRig::new(
        &light,
        Box::new(NativeShock::new(shock, light.c1).unwrap()),
        road(),
        opts,
    )
    .unwrap();
    group.bench_function("plugin, native backend", |b| {
        b.iter(|| native.step().unwrap())
    });
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    if let Ok(backend) = FmuShock::load(
        &FmuShock::default_path(&root),
        shock,
        light.c1,
        &FmuShockOptions::default(),
    ) {
        let mut fmu = QuarterCarRig::new(&light, Box::new(backend), road(), opts).unwrap();
        group.bench_function("plugin, FMU backend", |b| b.iter(|| fmu.step().unwrap()));
    }
    let mut motors = MotorRig::new(&light, 1.0 / 60.0);
    group.bench_function("rapier joint motors only", |b| b.iter(|| motors.step()));
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2))
        .sample_size(20);
    targets = bench
}
criterion_main!(benches);
