//! Cost of the FMU backend against the native one, same run:
//! - the four-corner `Vehicle` driven 20 s over an ISO 8608 class C road at 10 m/s (tabulated once
//!   on a 1 ms grid, so the road's 2,000 sinusoids are not what is measured), at 1 ms and 1/60 s,
//!   with native shocks and with FMU shocks (logging off, one unpack, directional derivatives);
//! - one shock step alone: `FmuShock::advance` (fmi2SetRealInputDerivatives, fmi2DoStep,
//!   fmi2SetReal, fmi2GetReal) against `NativeShock::advance` (the core's exact step);
//! - the FMU's own calls through its C ABI, without the importer: fmi2DoStep alone (inputs held)
//!   and the four calls of one importer step;
//! - the end-of-step response the implicit strut needs: from the FMU's directional derivatives,
//!   from probing the FMU (fmi2GetFMUstate/fmi2SetFMUstate around a step), and native probing.
//!
//! Needs `target/fmu/ChangingStiffnessShock.fmu` (`cargo run --release -p suspension-fmu --bin
//! package-fmu`). Read the ratios of the lines of one group.

use criterion::{criterion_group, BatchSize, Criterion};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;
use suspension::road::{GridSampled, IsoClass, IsoRoad};
use suspension_rapier::fmu::ffi::{self, CallbackFunctions, Functions};
use suspension_rapier::fmu::FmuLibrary;
use suspension_rapier::linearize::{end_mounts, probe_force};
use suspension_rapier::rapier3d_f64::prelude::*;
use suspension_rapier::{
    ChangingStiffnessParams, CornerBuilder, FmuShock, FmuShockOptions, Ground, MountMotion,
    NativeShock, RoadProfile, ShockBackend, ShockParams, TyreParams, Vehicle, GRAVITY,
};

const SPRUNG: f64 = 800.0;
const SPEED: f64 = 10.0;
const DURATION: f64 = 20.0;

fn fmu_path() -> PathBuf {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let p = FmuShock::default_path(&root);
    assert!(
        p.is_file(),
        "{} missing: run package-fmu first",
        p.display()
    );
    p
}

fn shock_params() -> ShockParams {
    let p = ChangingStiffnessParams::default();
    ShockParams {
        m3: p.m3,
        k1: p.k1,
        k2: p.k2,
        preload: (SPRUNG / 4.0 + p.m3) * GRAVITY,
    }
}

fn backend(fmu: bool) -> Box<dyn ShockBackend> {
    let c1 = ChangingStiffnessParams::default().c1;
    if fmu {
        Box::new(
            FmuShock::load(&fmu_path(), shock_params(), c1, &FmuShockOptions::default()).unwrap(),
        )
    } else {
        Box::new(NativeShock::new(shock_params(), c1).unwrap())
    }
}

/// The car on the tabulated ISO road, ready to run.
fn car(dt: f64, road: &Arc<RoadProfile<GridSampled>>, fmu: bool) -> (PhysicsWorld, Vehicle) {
    let p = ChangingStiffnessParams::default();
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, -GRAVITY, 0.0);
    world.integration_parameters = IntegrationParameters {
        dt,
        num_solver_iterations: 1,
        num_internal_pgs_iterations: 8,
        ..IntegrationParameters::default()
    };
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
    let ground = Ground::Terrain(road.clone());
    let mut car = Vehicle::new(&mut world.bodies, chassis, ground).unwrap();
    let (a, t) = (1.35, 0.775);
    for (x, z) in [(a, -t), (a, t), (-a, -t), (-a, t)] {
        let tyre = TyreParams {
            stiffness: p.k3,
            damping: p.c2,
            static_load: (SPRUNG / 4.0 + p.m2 + p.m3) * GRAVITY,
        };
        let corner = CornerBuilder::new(Vector::new(x, 0.0, z), backend(fmu), tyre)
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

/// The measured part (not inlined, so that callgrind can count it alone: `--toggle-collect=*drive_car*`).
#[inline(never)]
fn drive_car(world: &mut PhysicsWorld, car: &mut Vehicle, steps: usize) {
    for _ in 0..steps {
        car.update_world(world).unwrap();
        world.step();
    }
}

fn bench(c: &mut Criterion) {
    let iso = IsoRoad::new(IsoClass::C, SPEED, 1).unwrap();
    let road = Arc::new(RoadProfile(
        GridSampled::new(&iso, 1e-3, (DURATION / 1e-3) as usize + 2).unwrap(),
    ));
    // Keeps one library open, so that building a car in the setup does not unpack each time.
    let _keep = backend(true);
    for (label, dt) in [("1 ms", 1e-3), ("1/60 s", 1.0 / 60.0)] {
        let steps = (DURATION / dt).round() as usize;
        let mut group = c.benchmark_group(format!("car 20 s ISO C road ({label})"));
        for (name, fmu) in [("native shocks", false), ("FMU shocks", true)] {
            group.bench_function(name, |b| {
                b.iter_batched(
                    || car(dt, &road, fmu),
                    |(mut world, mut car)| drive_car(&mut world, &mut car, steps),
                    BatchSize::PerIteration,
                )
            });
        }
        group.finish();
    }

    let h = 1e-3;
    let mut group = c.benchmark_group("shock step (1 ms)");
    for (name, fmu) in [
        ("core step (NativeShock)", false),
        ("FMU step (FmuShock)", true),
    ] {
        let mut shock = backend(fmu);
        let mut k = 0u64;
        group.bench_function(name, |b| {
            b.iter(|| {
                k += 1;
                // Mount motion that changes every step (no cached outputs can be reused).
                let s = (k as f64 * 1e-3).sin();
                let m = shock.mounts();
                let end = MountMotion {
                    x_chassis: 0.01 * s,
                    v_chassis: 0.1 * s,
                    x_wheel: 0.02 * s,
                    v_wheel: -0.2 * s,
                };
                let end = if end.x_chassis.is_finite() { end } else { m };
                shock.advance(h, end).unwrap();
                shock.outputs().f_wheel
            })
        });
    }

    raw_calls(&mut group, h);
    group.finish();

    let h = 1.0 / 60.0;
    let mut group = c.benchmark_group("end-of-step force at the predicted velocities (1/60 s)");
    let probing = FmuShockOptions {
        directional_derivatives: false,
        ..FmuShockOptions::default()
    };
    let c1 = ChangingStiffnessParams::default().c1;
    let cases: [(&str, Box<dyn ShockBackend>); 3] = [
        ("native probe (save, step, restore)", backend(false)),
        (
            "FMU probe (fmi2GetFMUstate, step, fmi2SetFMUstate)",
            Box::new(FmuShock::load(&fmu_path(), shock_params(), c1, &probing).unwrap()),
        ),
        ("FMU directional derivatives", backend(true)),
    ];
    for (name, mut shock) in cases {
        let m = shock.mounts();
        shock.advance(h, end_mounts(&m, h, 0.1, -0.3)).unwrap();
        group.bench_function(name, |b| {
            b.iter(|| probe_force(shock.as_mut(), h, [0.05, -0.1]).unwrap())
        });
    }
    group.finish();
}

/// The FMU's C ABI called directly (a second load of its binary from the unpacked folder): no
/// importer code between the calls.
fn raw_calls(group: &mut criterion::BenchmarkGroup<criterion::measurement::WallTime>, h: f64) {
    let lib = FmuLibrary::open(&fmu_path(), &FmuShockOptions::default()).unwrap();
    let so = lib
        .folder()
        .join("binaries/linux64/ChangingStiffnessShock.so");
    let fns = Functions::load(&so).unwrap();
    let callbacks = CallbackFunctions {
        logger: Some(ffi::logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    let name = c"raw";
    let guid = std::ffi::CString::new(lib.description().guid.clone()).unwrap();
    let resources = c"file:///tmp";
    let p = shock_params();
    let c1 = ChangingStiffnessParams::default().c1;
    let ok = |s: ffi::Status| assert!(s == ffi::OK, "{}", ffi::status_name(s));
    // SAFETY: the FMI 2.0 calls in their required order, with valid strings and arrays; the
    // callbacks outlive the instance, which is freed at the end.
    unsafe {
        let comp = (fns.instantiate)(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            resources.as_ptr(),
            &callbacks,
            0,
            0,
        );
        assert!(!comp.is_null());
        ok((fns.setup_experiment)(comp, 0, 0.0, 0.0, 0, 0.0));
        let params = [p.m3, p.k1, p.k2, p.preload];
        ok((fns.set_real)(
            comp,
            [11, 12, 13, 14].as_ptr(),
            4,
            params.as_ptr(),
        ));
        ok((fns.set_real)(comp, [0].as_ptr(), 1, [c1].as_ptr()));
        ok((fns.enter_initialization_mode)(comp));
        ok((fns.exit_initialization_mode)(comp));
        let mut t = 0.0;
        group.bench_function("fmi2DoStep alone (C ABI, inputs held)", |b| {
            b.iter(|| {
                ok((fns.do_step)(comp, t, h, 1));
                t += h;
            })
        });
        let (mounts, outputs) = ([1u32, 2, 3, 4], [5u32, 6, 7, 8, 9, 10]);
        let mut k = 0u64;
        let mut out = [0.0; 6];
        group.bench_function(
            "fmi2SetRealInputDerivatives + fmi2DoStep + fmi2SetReal + fmi2GetReal (C ABI)",
            |b| {
                b.iter(|| {
                    k += 1;
                    let s = (k as f64 * 1e-3).sin();
                    let v = [0.01 * s, 0.1 * s, 0.02 * s, -0.2 * s];
                    let d = [0.1, 0.2, -0.1, 0.3];
                    ok((fns.set_real_input_derivatives)(
                        comp,
                        mounts.as_ptr(),
                        4,
                        [1; 4].as_ptr(),
                        d.as_ptr(),
                    ));
                    ok((fns.do_step)(comp, t, h, 1));
                    t += h;
                    ok((fns.set_real)(comp, mounts.as_ptr(), 4, v.as_ptr()));
                    ok((fns.get_real)(comp, outputs.as_ptr(), 6, out.as_mut_ptr()));
                    out[1]
                })
            },
        );
        (fns.terminate)(comp);
        (fns.free_instance)(comp);
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(3))
        .sample_size(10);
    targets = bench
}
/// `FMU_BACKEND_ONLY=native|fmu,DT`: drives that car over the 20 s road at step DT (`1e-3` or
/// `60` for 1/60 s) and no criterion, for `valgrind --tool=callgrind
/// --toggle-collect='fmu_backend::drive_car'` (instructions of the whole drive).
fn only(spec: &str) {
    let (name, dt) = spec.split_once(',').expect("NAME,DT");
    let dt = if dt == "60" {
        1.0 / 60.0
    } else {
        dt.parse().expect("DT")
    };
    let iso = IsoRoad::new(IsoClass::C, SPEED, 1).unwrap();
    let road = Arc::new(RoadProfile(
        GridSampled::new(&iso, 1e-3, (DURATION / 1e-3) as usize + 2).unwrap(),
    ));
    let (mut world, mut car) = car(dt, &road, name == "fmu");
    drive_car(&mut world, &mut car, (DURATION / dt).round() as usize);
}

fn main() {
    if let Ok(spec) = std::env::var("FMU_BACKEND_ONLY") {
        only(&spec);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
