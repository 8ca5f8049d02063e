//! One `fmi2DoStep` and one `fmi3DoStep` through the C ABI (the library loaded with
//! libloading, as an importer does) against one core step (`QuarterCarSolver::advance`), in the
//! same run, same step and road.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use std::ffi::{c_char, c_int, c_void, CString};
use std::time::Duration;
use suspension::{ChangingStiffnessModel, ChangingStiffnessParams, QuarterCarSolver, SolverKind};
use suspension_fmu::fmi2::{Fmi2CallbackFunctions, Fmi2Status};

type C = *mut c_void;
const H: f64 = 1e-3;

fn library() -> std::path::PathBuf {
    // The cdylib `cargo bench` just built sits next to this executable in deps/; the copy in
    // target/<profile>/ is refreshed only by `cargo build` (see fmu/tests/common/mod.rs).
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    let fresh = deps.join("libsuspension_fmu.so");
    if fresh.exists() {
        return fresh;
    }
    deps.parent().unwrap().join("libsuspension_fmu.so")
}

fn bench(c: &mut Criterion) {
    let lib = unsafe { libloading::Library::new(library()).expect("build the library first") };
    unsafe {
        let instantiate = *lib
            .get::<unsafe extern "C" fn(
                *const c_char,
                c_int,
                *const c_char,
                *const c_char,
                *const Fmi2CallbackFunctions,
                c_int,
                c_int,
            ) -> C>(b"fmi2Instantiate\0")
            .unwrap();
        let setup = *lib
            .get::<unsafe extern "C" fn(C, c_int, f64, f64, c_int, f64) -> Fmi2Status>(
                b"fmi2SetupExperiment\0",
            )
            .unwrap();
        let enter = *lib
            .get::<unsafe extern "C" fn(C) -> Fmi2Status>(b"fmi2EnterInitializationMode\0")
            .unwrap();
        let exit = *lib
            .get::<unsafe extern "C" fn(C) -> Fmi2Status>(b"fmi2ExitInitializationMode\0")
            .unwrap();
        let set_real = *lib
            .get::<unsafe extern "C" fn(C, *const u32, usize, *const f64) -> Fmi2Status>(
                b"fmi2SetReal\0",
            )
            .unwrap();
        let do_step = *lib
            .get::<unsafe extern "C" fn(C, f64, f64, c_int) -> Fmi2Status>(b"fmi2DoStep\0")
            .unwrap();
        let free = *lib
            .get::<unsafe extern "C" fn(C)>(b"fmi2FreeInstance\0")
            .unwrap();
        let cb = Fmi2CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        };
        let name = CString::new("bench").unwrap();
        let guid = CString::new(suspension_fmu::guids().0.clone()).unwrap();
        let inst = instantiate(name.as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &cb, 0, 0);
        assert!(!inst.is_null());
        assert_eq!(setup(inst, 0, 0.0, 0.0, 0, 0.0), Fmi2Status::Ok);
        assert_eq!(enter(inst), Fmi2Status::Ok);
        assert_eq!(exit(inst), Fmi2Status::Ok);
        assert_eq!(
            set_real(inst, [0u32].as_ptr(), 1, [0.01].as_ptr()),
            Fmi2Status::Ok
        );

        let mut core = QuarterCarSolver::new(
            ChangingStiffnessModel::new(ChangingStiffnessParams::default()).with_damper(2239.2128),
            SolverKind::Exact,
        )
        .unwrap();
        core.settle_on(0.0).unwrap();
        core.set_road(0.01, 0.0).unwrap();

        let mut g = c.benchmark_group("one step, h = 1 ms");
        g.warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(2))
            .sample_size(30);
        g.bench_function("core QuarterCarSolver::advance", |b| {
            b.iter(|| core.advance(black_box(H), black_box(0.01), 0.0).unwrap())
        });
        let mut t = 0.0;
        g.bench_function("fmi2DoStep through the C ABI", |b| {
            b.iter(|| {
                let s = do_step(inst, black_box(t), black_box(H), 1);
                t += H;
                s
            })
        });

        // The same through the FMI 3.0 functions (the same model layer below).
        use fmi_types::fmi3::{functions as f3, Fmi3Status};
        let inst3 = *lib
            .get::<f3::Fmi3InstantiateCoSimulationFn>(b"fmi3InstantiateCoSimulation\0")
            .unwrap();
        let enter3 = *lib
            .get::<f3::Fmi3EnterInitializationModeFn>(b"fmi3EnterInitializationMode\0")
            .unwrap();
        let exit3 = *lib
            .get::<f3::Fmi3InstanceFn>(b"fmi3ExitInitializationMode\0")
            .unwrap();
        let set3 = *lib.get::<f3::Fmi3SetFn<f64>>(b"fmi3SetFloat64\0").unwrap();
        let step3 = *lib.get::<f3::Fmi3DoStepFn>(b"fmi3DoStep\0").unwrap();
        let free3 = *lib
            .get::<f3::Fmi3FreeInstanceFn>(b"fmi3FreeInstance\0")
            .unwrap();
        let token = CString::new(suspension_fmu::fmi3::tokens()[0].clone()).unwrap();
        let i3 = inst3(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            None,
            None,
        );
        assert!(!i3.is_null());
        assert_eq!(enter3(i3, false, 0.0, 0.0, false, 0.0), Fmi3Status::Ok);
        assert_eq!(exit3(i3), Fmi3Status::Ok);
        assert_eq!(
            set3(i3, [0u32].as_ptr(), 1, [0.01].as_ptr(), 1),
            Fmi3Status::Ok
        );
        let mut t3 = 0.0;
        let (mut e, mut term, mut early, mut last) = (false, false, false, 0.0);
        g.bench_function("fmi3DoStep through the C ABI", |b| {
            b.iter(|| {
                let s = step3(
                    i3,
                    black_box(t3),
                    black_box(H),
                    true,
                    &mut e,
                    &mut term,
                    &mut early,
                    &mut last,
                );
                t3 += H;
                s
            })
        });
        g.finish();
        free(inst);
        free3(i3);
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
