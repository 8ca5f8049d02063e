//! Drives the built shared library through its C ABI (the path an importer or the rapier plugin
//! takes): state machine, every refused call, independence of instances, FMU state, reset.

mod common;

use common::{Fmi2, Fmu, ERR, OK};
use std::ffi::{c_char, c_void, CString};
use suspension::{ChangingStiffnessModel, ChangingStiffnessParams, QuarterCarSolver, SolverKind};
use suspension_fmu::fmi2::Fmi2Status;
use suspension_fmu::quarter_car::{VR_C1, VR_FIRST_OUTPUT, VR_FIRST_PARAMETER, VR_X};

const H: f64 = 1e-3;

fn outputs(f: &Fmu) -> Vec<f64> {
    let vrs: Vec<u32> = (VR_FIRST_OUTPUT..VR_FIRST_OUTPUT + 12).collect();
    let (s, v) = f.get(&vrs);
    assert_eq!(s, OK);
    v
}

/// A road with a jump, a ramp through input derivatives, and a damper change: the outputs at
/// every point.
fn scripted_run(f: &Fmu, steps: usize, t0: f64) -> Vec<Vec<f64>> {
    let mut out = Vec::new();
    let mut t = t0;
    for k in 0..steps {
        if k == 3 {
            assert_eq!(f.set(&[VR_X], &[0.01]), OK);
        }
        if k == 10 {
            assert_eq!(f.der(&[VR_X], &[-0.2]), OK);
        }
        if k == 20 {
            assert_eq!(f.set(&[VR_C1], &[550.0]), OK);
        }
        assert_eq!(f.step(t, H), OK);
        t += H;
        out.push(outputs(f));
    }
    out
}

#[test]
fn platform_and_version() {
    let api = Fmi2::load();
    unsafe {
        assert_eq!(
            std::ffi::CStr::from_ptr((api.fmi2GetTypesPlatform)())
                .to_str()
                .unwrap(),
            "default"
        );
        assert_eq!(
            std::ffi::CStr::from_ptr((api.fmi2GetVersion)())
                .to_str()
                .unwrap(),
            "2.0"
        );
    }
}

#[test]
fn instantiate_refuses_wrong_guid_empty_name_and_null_pointers() {
    let api = Fmi2::load();
    let logs = common::Logs::default();
    let cb = common::callbacks(&logs);
    let guid = CString::new(suspension_fmu::guids().0.clone()).unwrap();
    let name = CString::new("car").unwrap();
    let empty = CString::new("").unwrap();
    let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    let null = std::ptr::null();
    unsafe {
        let inst = |n: *const c_char, ty: i32, g: *const c_char, cb: *const _| {
            (api.fmi2Instantiate)(n, ty, g, null, cb, 0, 0)
        };
        assert!(inst(name.as_ptr(), 1, wrong.as_ptr(), &cb).is_null());
        assert!(logs.any("GUID {00000000-0000-0000-0000-000000000000} is not"));
        assert!(inst(empty.as_ptr(), 1, guid.as_ptr(), &cb).is_null());
        assert!(inst(null, 1, guid.as_ptr(), &cb).is_null());
        assert!(logs.any("instance name is NULL or empty"));
        for ty in [2, -1] {
            assert!(inst(name.as_ptr(), ty, guid.as_ptr(), &cb).is_null());
        }
        assert!(logs.any("is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"));
        assert!(inst(name.as_ptr(), 1, null, &cb).is_null());
        assert!(logs.any("fmuGUID is NULL"));
        assert!(inst(name.as_ptr(), 1, guid.as_ptr(), std::ptr::null()).is_null());
        // A NULL logger is allowed: the FMU then stays silent.
        let mut quiet = cb;
        quiet.logger = None;
        let c = inst(name.as_ptr(), 1, guid.as_ptr(), &quiet);
        assert!(!c.is_null());
        assert_eq!((api.fmi2DoStep)(c, 0.0, H, 0), ERR);
        (api.fmi2FreeInstance)(c);
        // NULL component everywhere: an error, not a crash.
        let nc = std::ptr::null_mut();
        assert_eq!((api.fmi2EnterInitializationMode)(nc), ERR);
        assert_eq!((api.fmi2DoStep)(nc, 0.0, H, 0), ERR);
        assert_eq!((api.fmi2Reset)(nc), ERR);
        (api.fmi2FreeInstance)(nc);
    }
}

#[test]
fn instance_name_is_copied() {
    let api = Fmi2::load();
    let logs = common::Logs::default();
    let cb = common::callbacks(&logs);
    let guid = CString::new(suspension_fmu::guids().0.clone()).unwrap();
    // The importer's buffer is overwritten in place after fmi2Instantiate: a borrowed name
    // would then read "xxxxxxxxxx".
    let mut name = *b"front-left\0";
    let c = unsafe {
        (api.fmi2Instantiate)(
            name.as_ptr() as *const c_char,
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            1,
        )
    };
    name[..10].copy_from_slice(b"xxxxxxxxxx");
    std::hint::black_box(&name);
    unsafe {
        assert_eq!((api.fmi2DoStep)(c, 0.0, H, 0), ERR);
        (api.fmi2FreeInstance)(c);
    }
    let l = logs.take();
    assert!(l.iter().all(|l| l.instance == "front-left"), "{l:?}");
}

#[test]
fn state_machine_refuses_illegal_sequences_and_stays_usable() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    let c = f.c;
    unsafe {
        assert_eq!(f.step(0.0, H), ERR);
        f.assert_error("fmi2DoStep: Illegal call sequence");
        assert_eq!(f.exit(), ERR);
        f.assert_error("fmi2ExitInitializationMode: Illegal call sequence");
        assert_eq!((api.fmi2Terminate)(c), ERR);
        f.assert_error("Illegal call sequence");
        assert_eq!(f.get(&[VR_X]).0, ERR);
        f.assert_error("fmi2GetReal: Illegal call sequence");
        assert_eq!((api.fmi2CancelStep)(c), ERR);
        f.assert_error("fmi2CancelStep: Illegal call sequence");
        assert_eq!(f.setup(0.0, Some(1.0)), OK);
        assert_eq!(f.enter(), OK);
        assert_eq!(f.enter(), ERR);
        f.assert_error("fmi2EnterInitializationMode: Illegal call sequence");
        assert_eq!(f.setup(0.0, None), ERR);
        assert_eq!(f.step(0.0, H), ERR);
        assert_eq!(f.exit(), OK);
        assert_eq!(f.exit(), ERR);
        assert_eq!(f.setup(0.0, None), ERR);
        // Still fine after all those refusals.
        assert_eq!(f.step(0.0, H), OK);
        let mut s = Fmi2Status::Ok;
        assert_eq!((api.fmi2GetStatus)(c, 0, &mut s), Fmi2Status::Discard);
        let mut t = 0.0;
        assert_eq!((api.fmi2GetRealStatus)(c, 2, &mut t), OK);
        assert_eq!(t, H);
        let mut b = 7;
        assert_eq!((api.fmi2GetBooleanStatus)(c, 3, &mut b), OK);
        assert_eq!(b, 0);
        assert_eq!((api.fmi2GetRealStatus)(c, 2, std::ptr::null_mut()), ERR);
        assert_eq!((api.fmi2Terminate)(c), OK);
        assert_eq!(f.step(H, H), ERR);
        f.assert_error("Illegal call sequence");
        assert_eq!(f.set(&[VR_X], &[0.0]), ERR);
        assert_eq!(f.get(&[VR_X]).0, OK);
        assert_eq!((api.fmi2Reset)(c), OK);
        f.init();
        assert_eq!(f.step(0.0, H), OK);
    }
}

#[test]
fn unknown_references_outputs_parameters_and_null_arrays_are_errors() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    f.init();
    let before = f.serialize();
    assert_eq!(f.get(&[99]).0, ERR);
    f.assert_error("unknown value reference 99");
    assert_eq!(f.set(&[VR_X, 99], &[0.01, 1.0]), ERR);
    f.assert_error("unknown value reference 99");
    assert_eq!(f.set(&[VR_FIRST_OUTPUT], &[1.0]), ERR);
    f.assert_error("`z` is an output");
    assert_eq!(f.set(&[VR_FIRST_PARAMETER], &[300.0]), ERR);
    f.assert_error("`m1` is a fixed parameter");
    unsafe {
        assert_eq!(
            (api.fmi2GetReal)(f.c, std::ptr::null(), 1, [0.0].as_mut_ptr()),
            ERR
        );
        assert_eq!(
            (api.fmi2SetReal)(f.c, [0u32].as_ptr(), 1, std::ptr::null()),
            ERR
        );
        f.assert_error("NULL array pointer");
        assert_eq!(
            (api.fmi2GetReal)(f.c, std::ptr::null(), 0, std::ptr::null_mut()),
            OK
        );
        let mut i = 0;
        assert_eq!((api.fmi2GetInteger)(f.c, [0u32].as_ptr(), 1, &mut i), ERR);
        assert_eq!((api.fmi2SetBoolean)(f.c, [0u32].as_ptr(), 1, &1), ERR);
        let mut s: *const c_char = std::ptr::null();
        assert_eq!((api.fmi2GetString)(f.c, [0u32].as_ptr(), 1, &mut s), ERR);
        f.assert_error("no variable of this type");
        // Directional derivatives: of a parameter, or with respect to an output (in
        // Co-Simulation the knowns are inputs only), are refused.
        for (unknown, known, why) in [
            (VR_FIRST_PARAMETER, 0u32, "is not an output"),
            (2u32, 3u32, "is not an input"),
            (2u32, 99u32, "unknown value reference 99"),
        ] {
            assert_eq!(
                (api.fmi2GetDirectionalDerivative)(
                    f.c,
                    [unknown].as_ptr(),
                    1,
                    [known].as_ptr(),
                    1,
                    [1.0].as_ptr(),
                    [0.0].as_mut_ptr()
                ),
                ERR
            );
            f.assert_error(why);
        }
        assert_eq!(
            (api.fmi2GetRealOutputDerivatives)(
                f.c,
                [2u32].as_ptr(),
                1,
                [1].as_ptr(),
                [0.0].as_mut_ptr()
            ),
            ERR
        );
        f.assert_error("maxOutputDerivativeOrder = 0");
    }
    assert_eq!(f.serialize(), before, "refused calls changed the instance");
}

#[test]
fn non_finite_inputs_are_refused_and_leave_the_state_untouched() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    f.init();
    scripted_run(&f, 5, 0.0);
    let before = f.serialize();
    for (vr, v) in [
        (VR_X, f64::NAN),
        (VR_X, f64::INFINITY),
        (VR_C1, f64::NAN),
        (VR_C1, -5.0),
        (VR_C1, 1e300),
        (VR_X, 1e308),
        (VR_X, -1e4 - 1e-9),
    ] {
        assert_eq!(f.set(&[VR_X, vr], &[0.02, v]), ERR, "{vr} = {v}");
        f.assert_error("nothing was set");
        assert_eq!(f.serialize(), before);
    }
    assert_eq!(f.der(&[VR_X], &[f64::NAN]), ERR);
    assert_eq!(f.der(&[VR_FIRST_OUTPUT], &[1.0]), ERR);
    let order = [2];
    unsafe {
        assert_eq!(
            (api.fmi2SetRealInputDerivatives)(
                f.c,
                [VR_X].as_ptr(),
                1,
                order.as_ptr(),
                [1.0].as_ptr()
            ),
            ERR
        );
    }
    f.assert_error("only order 1");
    assert_eq!(f.serialize(), before);
    // Parameters are checked the same way, before initialization …
    let g = Fmu::quarter_car(&api);
    assert_eq!(g.set(&[VR_FIRST_PARAMETER], &[-1.0]), ERR);
    g.assert_error("`m1` = -1 is outside [0.001, 1e5] kg");
    assert_eq!(g.set(&[VR_FIRST_PARAMETER], &[f64::NAN]), ERR);
    g.assert_error("`m1` = NaN is not a finite number");
    // … and in initialization mode, where a good one reconfigures the model and a bad one
    // leaves it as it was.
    assert_eq!(g.setup(0.0, None), OK);
    assert_eq!(g.enter(), OK);
    let before = g.serialize();
    assert_eq!(g.set(&[VR_FIRST_PARAMETER], &[-1.0]), ERR);
    g.assert_error("`m1` = -1 is outside");
    assert_eq!(g.serialize(), before);
    assert_eq!(g.set(&[VR_FIRST_PARAMETER], &[250.0]), OK);
    assert_eq!(g.get(&[VR_FIRST_PARAMETER]).1, vec![250.0]);
    assert_eq!(g.exit(), OK);
}

/// fmi2GetReal of every variable either answers finite values or refuses with a reason.
fn assert_finite_or_refused(f: &Fmu, what: &str) {
    let vrs: Vec<u32> = (0..f.n_vars as u32).collect();
    let (status, values) = f.get(&vrs);
    if status == OK {
        assert!(
            values.iter().all(|v| v.is_finite()),
            "{what}: fmi2OK with {values:?}"
        );
    } else {
        f.assert_error("is not finite");
    }
}

#[test]
fn values_outside_the_core_domain_are_refused_before_any_work() {
    let api = Fmi2::load();
    // Each of these made fmi2DoStep hang in nalgebra's matrix exponential, or a restore
    // recurse until the stack overflowed; all are now refused where they are given, with the
    // instance unchanged. (The declared min/max are the core's `suspension::domain`.)
    let qc = &suspension_fmu::quarter_car::INFO;
    let shock = &suspension_fmu::shock::INFO;
    for (info, name, v) in [
        (qc, "m1", 1e-300),
        (qc, "m3", 1e-60),
        (qc, "k2", 1e100),
        (qc, "k3", 1e300),
        (qc, "c2", 1e7),
        (shock, "m3", 1e-60),
        (shock, "k2", 1e100),
        (shock, "preload", 1e308),
    ] {
        let f = Fmu::new(&api, &info.guid(), "domain");
        let vr = info.vr(name).unwrap();
        let before = f.serialize();
        assert_eq!(f.set(&[vr], &[v]), ERR, "{name} = {v}");
        f.assert_error(&format!("`{name}` = "));
        assert_eq!(f.serialize(), before);
        f.init();
    }
    for (info, name, v) in [(qc, "x", 1e308), (qc, "c1", 1e50), (shock, "c1", 1e70)] {
        let f = Fmu::new(&api, &info.guid(), "domain");
        f.init();
        assert_eq!(f.step(0.0, H), OK);
        let before = f.serialize();
        assert_eq!(f.set(&[info.vr(name).unwrap()], &[v]), ERR, "{name} = {v}");
        assert_eq!(f.serialize(), before);
        // The sequence that overflowed the stack: get and set the instance's own state.
        assert_eq!(f.restore(&before), OK);
        assert_eq!(f.serialize(), before);
    }
    // Communication steps outside [1e-7, 10] s.
    for info in [qc, shock] {
        let f = Fmu::new(&api, &info.guid(), "steps");
        f.init();
        let before = f.serialize();
        for h in [1e35, 1e72, 10.0 * (1.0 + 1e-15), 1e-8, f64::MAX] {
            assert_eq!(f.step(0.0, h), ERR, "h = {h}");
            f.assert_error("communicationStepSize");
        }
        assert_eq!(f.serialize(), before);
        assert_eq!(f.step(0.0, 10.0), OK);
        assert_eq!(f.step(10.0, 1e-7), OK);
    }
}

#[test]
fn the_ends_of_the_domain_run_finite_or_are_refused_never_hang() {
    let api = Fmi2::load();
    let qc = &suspension_fmu::quarter_car::INFO;
    // The stiffest, lightest and most damped car the domain allows, stepped at the longest
    // step: every call returns (quickly), and fmi2OK always comes with finite outputs.
    let f = Fmu::quarter_car(&api);
    for (name, v) in [
        ("m1", 1e-3),
        ("m2", 1e-3),
        ("m3", 1e-3),
        ("k1", 1e8),
        ("k2", 1e8),
        ("k3", 1e8),
        ("c2", 1e6),
        ("c1", 1e6),
    ] {
        assert_eq!(f.set(&[qc.vr(name).unwrap()], &[v]), OK, "{name}");
    }
    f.init();
    assert_eq!(f.set(&[VR_X], &[1e4]), OK);
    let t0 = std::time::Instant::now();
    let mut t = 0.0;
    for h in [10.0, 1e-7, 1.0, 1e-3, 10.0] {
        let before = f.serialize();
        if f.step(t, h) == OK {
            t += h;
            assert_finite_or_refused(&f, "domain ends");
        } else {
            assert_eq!(f.serialize(), before, "a refused step changed the instance");
        }
    }
    assert!(t0.elapsed().as_secs() < 10, "{:?}", t0.elapsed());
}

#[test]
fn a_zero_damper_is_valid_and_runs_as_the_core() {
    let api = Fmi2::load();
    // c1 = 0 (Quantity::Damping's lower end): m3 then rides on k2 alone.
    let f = Fmu::quarter_car(&api);
    assert_eq!(f.set(&[VR_C1], &[0.0]), OK);
    f.init();
    let mut core = QuarterCarSolver::new(
        ChangingStiffnessModel::new(ChangingStiffnessParams {
            c1: 0.0,
            ..Default::default()
        })
        .with_damper(0.0),
        SolverKind::Exact,
    )
    .unwrap();
    core.settle_on(0.0).unwrap();
    assert_eq!(f.set(&[VR_X], &[0.01]), OK);
    core.set_road(0.01, 0.0).unwrap();
    for k in 0..500 {
        assert_eq!(f.step(k as f64 * H, H), OK);
        core.advance(H, 0.01, 0.0).unwrap();
        assert_eq!(outputs(&f), core.outputs().values().to_vec(), "step {k}");
    }
    assert_finite_or_refused(&f, "c1 = 0");
    // And set at a communication point, and through a derivative down to exactly 0.
    assert_eq!(f.set(&[VR_C1], &[1000.0]), OK);
    assert_eq!(f.der(&[VR_C1], &[-1e6]), OK);
    assert_eq!(f.step(500.0 * H, H), OK);
    assert_eq!(f.get(&[VR_C1]).1[0], 0.0);
    // The shock too.
    let s = Fmu::shock(&api);
    assert_eq!(s.set(&[0], &[0.0]), OK);
    s.init();
    assert_eq!(s.set(&[1, 3], &[0.01, -0.01]), OK);
    for k in 0..200 {
        assert_eq!(s.step(k as f64 * H, H), OK);
    }
    assert_finite_or_refused(&s, "shock c1 = 0");
    let v = s.all();
    assert_eq!(v[9], 0.0, "no damper force with c1 = 0");
}

#[test]
fn a_state_refused_after_reconfiguring_puts_the_previous_one_back() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    f.init();
    scripted_run(&f, 8, 0.0);
    let good = f.serialize();
    // A forged state whose x (a value) disagrees with the solver's road (model data): it
    // passes every per-number check, reconfigures the model, and is refused when the model
    // data is loaded. The instance must be exactly as before, without recursion.
    let at = 32 + 8 * (5 + VR_X as usize);
    let mut forged = good.clone();
    forged[at..at + 8].copy_from_slice(&0.02f64.to_le_bytes());
    let body = forged.len() - 16;
    let sum = suspension_fmu::variables::fnv1a_128(&forged[..body]).to_le_bytes();
    forged[body..].copy_from_slice(&sum);
    assert_eq!(f.restore(&forged), ERR);
    f.assert_error("disagrees with the inputs");
    assert_eq!(f.serialize(), good);
    assert_eq!(f.step(8.0 * H, H), OK);
}

#[test]
fn an_instance_restores_every_state_it_gives() {
    // Found by the fuzzer (seed 791): restoring used to settle the model over the state's
    // inputs before loading the saved state over it. For a nearly singular car of the domain
    // (c1 = 0, k1 = 5.7e-303, m3 = 1e5) the settle over x = 0.0105 is not finite, so a state
    // taken after x changed at a communication point was refused by the instance that had
    // just made it. Restoring now loads the state without settling.
    let api = Fmi2::load();
    let qc = &suspension_fmu::quarter_car::INFO;
    let f = Fmu::quarter_car(&api);
    for (k, v) in [
        ("c1", 0.0),
        ("m1", 200.0),
        ("m2", 12.0),
        ("m3", 1e5),
        ("k1", 5.676748857909107e-303),
        ("k2", 60788.63295089847),
        ("k3", 365600.0),
        ("c2", 100.0),
    ] {
        assert_eq!(f.set(&[qc.vr(k).unwrap()], &[v]), OK);
    }
    f.init();
    assert_eq!(f.set(&[VR_X], &[0.0105180149804379]), OK);
    assert_eq!(f.step(0.0, 0.0329), OK);
    let state = f.serialize();
    assert_eq!(f.restore(&state), OK, "{:?}", f.errors());
    assert_eq!(f.serialize(), state);
}

#[test]
fn free_instance_frees_outstanding_states_and_tolerates_double_free() {
    let api = Fmi2::load();
    let a = Fmu::quarter_car(&api);
    let b = Fmu::quarter_car(&api);
    a.init();
    b.init();
    let mut st: *mut c_void = std::ptr::null_mut();
    unsafe {
        assert_eq!((api.fmi2GetFMUstate)(a.c, &mut st), OK);
        // A state of one instance may be restored into another of the same model.
        assert_eq!((api.fmi2SetFMUstate)(b.c, st), OK);
        (api.fmi2FreeInstance)(a.c);
        // Freed with its instance: refused everywhere, nothing read.
        assert_eq!((api.fmi2SetFMUstate)(b.c, st), ERR);
        b.assert_error("not a live state");
        assert_eq!((api.fmi2FreeFMUstate)(b.c, &mut st), ERR);
        // Double free and use after free of the component.
        (api.fmi2FreeInstance)(a.c);
        assert_eq!((api.fmi2DoStep)(a.c, 0.0, H, 0), ERR);
        assert_eq!((api.fmi2Reset)(a.c), ERR);
        // A forged component is refused too (it is a handle, never dereferenced).
        let forged = (a.c as usize ^ (1 << 30)) as *mut c_void;
        assert_eq!((api.fmi2EnterInitializationMode)(forged), ERR);
        (api.fmi2FreeInstance)(forged);
        (api.fmi2FreeInstance)(0xdead_beef as *mut c_void);
    }
    assert_eq!(b.step(0.0, H), OK);
    // `a` was freed by hand: keep its Drop from freeing again (harmless, but not the point).
    std::mem::forget(a);
}

#[test]
fn null_pointers_and_implausible_lengths_are_errors() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    f.init();
    let null_i: *const std::ffi::c_int = std::ptr::null();
    let null_f: *const f64 = std::ptr::null();
    unsafe {
        let vr = [VR_X];
        assert_eq!(
            (api.fmi2SetRealInputDerivatives)(f.c, vr.as_ptr(), 1, null_i, [1.0].as_ptr()),
            ERR
        );
        assert_eq!(
            (api.fmi2SetRealInputDerivatives)(f.c, vr.as_ptr(), 1, [1].as_ptr(), null_f),
            ERR
        );
        // A nonsense length is refused, not turned into a slice.
        let mut out = [0.0f64; 1];
        assert_eq!(
            (api.fmi2GetReal)(f.c, vr.as_ptr(), usize::MAX, out.as_mut_ptr()),
            ERR
        );
        f.assert_error("not plausible");
        let mut st: *mut c_void = std::ptr::null_mut();
        assert_eq!((api.fmi2GetFMUstate)(f.c, &mut st), OK);
        assert_eq!(
            (api.fmi2SerializedFMUstateSize)(f.c, st, std::ptr::null_mut()),
            ERR
        );
        let mut n = 0usize;
        assert_eq!((api.fmi2SerializedFMUstateSize)(f.c, st, &mut n), OK);
        assert_eq!(
            (api.fmi2SerializeFMUstate)(f.c, st, std::ptr::null_mut(), n),
            ERR
        );
        let mut small = vec![0u8; n - 1];
        assert_eq!(
            (api.fmi2SerializeFMUstate)(f.c, st, small.as_mut_ptr() as *mut c_char, n - 1),
            ERR
        );
        assert_eq!((api.fmi2FreeFMUstate)(f.c, &mut st), OK);
        assert_eq!((api.fmi2SetDebugLogging)(f.c, 1, 2, std::ptr::null()), ERR);
    }
    // Still usable after all of that.
    assert_eq!(f.step(0.0, H), OK);
}

#[test]
fn forged_states_with_inconsistent_modes_are_refused() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    let fresh = f.serialize(); // Instantiated: no model data
    f.init();
    assert_eq!(f.step(0.0, H), OK);
    let stepping = f.serialize();
    // Take the stepping state's header (mode) onto the fresh state's body: a StepComplete
    // state without a model. Recompute the checksum as a forger would.
    let forge = |mut b: Vec<u8>, mode_from: &[u8]| {
        let header = 32;
        b[header..header + 8].copy_from_slice(&mode_from[header..header + 8]);
        let body = b.len() - 16;
        let sum = suspension_fmu::variables::fnv1a_128(&b[..body]).to_le_bytes();
        b[body..].copy_from_slice(&sum);
        b
    };
    let forged = forge(fresh.clone(), &stepping);
    let before = f.serialize();
    assert_eq!(f.restore(&forged), ERR);
    f.assert_error("inconsistent");
    assert_eq!(f.serialize(), before);
    // The genuine states restore.
    assert_eq!(f.restore(&fresh), OK);
    assert_eq!(f.restore(&stepping), OK);
}

#[test]
fn bad_steps_and_communication_points_are_refused_jitter_is_accepted() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    assert_eq!(f.setup(0.0, Some(0.01)), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.exit(), OK);
    let before = f.serialize();
    for h in [0.0, -H, f64::NAN, f64::INFINITY] {
        assert_eq!(f.step(0.0, h), ERR);
        f.assert_error("communicationStepSize");
    }
    assert_eq!(f.step(0.5, H), ERR);
    f.assert_error("does not match the FMU's time");
    assert_eq!(f.step(f64::NAN, H), ERR);
    assert_eq!(f.step(0.0, 0.02), ERR);
    f.assert_error("would pass stopTime");
    assert_eq!(f.serialize(), before);
    let mut t = 0.0;
    for k in 0..10 {
        let jitter = if k % 2 == 0 { 1e-15 } else { -1e-15 };
        assert_eq!(f.step(t + jitter, H), OK, "step {k}");
        t += H;
    }
    assert_eq!(f.step(t, H), ERR, "past stopTime");
}

/// An initialised quarter-car instance and the core's solver at Table 2's c1 for 2 openings
/// (the input's start value), both at rest over x = 0.
fn initialised_with_core(api: &Fmi2) -> (Fmu<'_>, QuarterCarSolver<ChangingStiffnessModel, 6>) {
    let f = Fmu::quarter_car(api);
    f.init();
    let mut core = QuarterCarSolver::new(
        ChangingStiffnessModel::new(ChangingStiffnessParams::default()).with_damper(2239.2128),
        SolverKind::Exact,
    )
    .unwrap();
    core.settle_on(0.0).unwrap();
    (f, core)
}

#[test]
fn input_derivatives_make_the_road_exact_and_match_the_core() {
    let api = Fmi2::load();
    let (f, mut core) = initialised_with_core(&api);
    let mut t = 0.0;
    let mut x = 0.0;
    for k in 0..200 {
        let slope = 0.01 * ((k / 50) as f64 - 1.5);
        assert_eq!(f.set(&[VR_X], &[x]), OK);
        assert_eq!(f.der(&[VR_X], &[slope]), OK);
        core.set_road(x, slope).unwrap();
        assert_eq!(f.step(t, H), OK);
        core.advance(H, x + slope * H, slope).unwrap();
        x += slope * H;
        t += H;
        let a = outputs(&f);
        let b = core.outputs().values();
        assert_eq!(
            a,
            b.to_vec(),
            "step {k}: the FMU must be the core, bit for bit"
        );
    }
    // Without derivatives the road is held: the FMU's x stays where it was set.
    assert_eq!(f.set(&[VR_X], &[0.003]), OK);
    assert_eq!(f.step(t, H), OK);
    assert_eq!(f.get(&[VR_X]).1[0], 0.003);
}

#[test]
fn inputs_set_before_setup_and_during_initialization_are_honoured() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    assert_eq!(f.set(&[VR_X, VR_FIRST_PARAMETER], &[0.02, 250.0]), OK);
    assert_eq!(f.setup(0.0, None), OK);
    assert_eq!(f.enter(), OK);
    let (_, v) = f.get(&[VR_FIRST_OUTPUT]);
    assert!(
        (v[0] - 0.02).abs() < 1e-12,
        "z over x = 0.02 at rest: {v:?}"
    );
    assert_eq!(f.set(&[VR_X], &[0.03]), OK);
    assert_eq!(f.exit(), OK);
    let all = f.all();
    assert!((all[VR_FIRST_OUTPUT as usize] - 0.03).abs() < 1e-12);
    assert_eq!(all[VR_FIRST_PARAMETER as usize], 250.0);
    // At rest: it stays there.
    assert_eq!(f.step(0.0, 0.1), OK);
    let z = f.get(&[VR_FIRST_OUTPUT, VR_FIRST_OUTPUT + 1]).1;
    assert!((z[0] - 0.03).abs() < 1e-12 && z[1].abs() < 1e-12, "{z:?}");
}

#[test]
fn declared_direct_dependencies_are_the_real_ones() {
    let api = Fmi2::load();
    for (info, inputs, drive) in [
        (&suspension_fmu::quarter_car::INFO, vec![0u32, 1], 0u32),
        (&suspension_fmu::shock::INFO, vec![0u32, 1, 2, 3, 4], 1u32),
    ] {
        for &input in &inputs {
            let f = Fmu::new(&api, &info.guid(), "deps");
            f.init();
            // Put it in motion first.
            assert_eq!(f.set(&[drive], &[0.01]), OK);
            for k in 0..7 {
                assert_eq!(f.step(k as f64 * H, H), OK);
            }
            let outs = info.with_causality(suspension_fmu::variables::Causality::Output);
            let before = f.get(&outs).1;
            let v = f.get(&[input]).1[0];
            assert_eq!(f.set(&[input], &[v * 1.5 + 0.013]), OK);
            let after = f.get(&outs).1;
            for (i, &o) in outs.iter().enumerate() {
                let var = info.variable(o).unwrap();
                let declared = var.depends_on.contains(&info.variable(input).unwrap().name);
                let changed = before[i].to_bits() != after[i].to_bits();
                assert_eq!(
                    declared,
                    changed,
                    "{}: output {} on input {}",
                    info.identifier,
                    var.name,
                    info.variable(input).unwrap().name
                );
            }
        }
    }
}

#[test]
fn fmu_state_round_trips_resume_bit_identically() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    f.init();
    scripted_run(&f, 12, 0.0);
    let t = 12.0 * H;
    // Opaque state.
    let mut st: *mut c_void = std::ptr::null_mut();
    unsafe { assert_eq!((api.fmi2GetFMUstate)(f.c, &mut st), OK) };
    let first = scripted_run(&f, 30, t);
    unsafe { assert_eq!((api.fmi2SetFMUstate)(f.c, st), OK) };
    let again = scripted_run(&f, 30, t);
    assert_eq!(first, again);
    // Overwriting an existing state, then freeing it.
    unsafe {
        assert_eq!((api.fmi2GetFMUstate)(f.c, &mut st), OK);
        assert_eq!((api.fmi2FreeFMUstate)(f.c, &mut st), OK);
        assert!(st.is_null());
        assert_eq!((api.fmi2SetFMUstate)(f.c, std::ptr::null_mut()), ERR);
        let mut fake = [0u64; 8];
        assert_eq!(
            (api.fmi2SetFMUstate)(f.c, fake.as_mut_ptr() as *mut c_void),
            ERR
        );
        f.assert_error("not a live state of this FMU");
    }
    // Serialized, into another instance.
    assert_eq!(f.restore(&f.serialize()), OK);
    let bytes = {
        let g = Fmu::quarter_car(&api);
        g.init();
        scripted_run(&g, 12, 0.0);
        g.serialize()
    };
    let h = Fmu::quarter_car(&api);
    assert_eq!(h.restore(&bytes), OK);
    assert_eq!(scripted_run(&h, 30, t), first);
    // Shock, too.
    let s = Fmu::shock(&api);
    s.init();
    let run = |s: &Fmu, t0: f64| -> Vec<Vec<f64>> {
        (0..20)
            .map(|k| {
                assert_eq!(s.set(&[1, 3], &[0.01 * k as f64, -0.002]), OK);
                assert_eq!(s.der(&[2, 4], &[0.3, -0.1]), OK);
                assert_eq!(s.step(t0 + k as f64 * H, H), OK);
                s.all()
            })
            .collect()
    };
    run(&s, 0.0);
    let b = s.serialize();
    let one = run(&s, 20.0 * H);
    assert_eq!(s.restore(&b), OK);
    assert_eq!(run(&s, 20.0 * H), one);
}

#[test]
fn truncated_corrupted_and_foreign_states_are_refused() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    f.init();
    scripted_run(&f, 5, 0.0);
    let good = f.serialize();
    let before = f.all();
    assert_eq!(f.restore(&good[..good.len() - 1]), ERR);
    f.assert_error("bytes");
    assert_eq!(f.restore(&good[..10]), ERR);
    f.assert_error("truncated");
    let mut flipped = good.clone();
    flipped[60] ^= 0x40;
    assert_eq!(f.restore(&flipped), ERR);
    f.assert_error("checksum");
    let mut magic = good.clone();
    magic[0] = b'X';
    assert_eq!(f.restore(&magic), ERR);
    f.assert_error("wrong magic");
    let s = Fmu::shock(&api);
    s.init();
    assert_eq!(f.restore(&s.serialize()), ERR);
    f.assert_error("another model");
    unsafe {
        let mut st: *mut c_void = std::ptr::null_mut();
        assert_eq!(
            (api.fmi2DeSerializeFMUstate)(f.c, std::ptr::null(), 10, &mut st),
            ERR
        );
        assert_eq!(
            (api.fmi2DeSerializeFMUstate)(
                f.c,
                good.as_ptr() as *const c_char,
                good.len(),
                std::ptr::null_mut()
            ),
            ERR
        );
        assert_eq!((api.fmi2GetFMUstate)(f.c, std::ptr::null_mut()), ERR);
    }
    assert_eq!(f.all(), before, "a refused state changed the instance");
    assert_eq!(f.step(5.0 * H, H), OK);
}

#[test]
fn reset_gives_a_fresh_run() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    f.init();
    let first = scripted_run(&f, 40, 0.0);
    assert_eq!(f.set(&[VR_C1], &[330.0]), OK);
    unsafe { assert_eq!((api.fmi2Reset)(f.c), OK) };
    assert_eq!(f.get(&[VR_X]).0, ERR, "reset goes back to instantiated");
    f.init();
    assert_eq!(f.get(&[VR_C1]).1[0], 2239.2128, "start values are back");
    assert_eq!(scripted_run(&f, 40, 0.0), first);
}

#[test]
fn two_instances_side_by_side_and_on_two_threads_are_independent() {
    let api = Fmi2::load();
    let reference = {
        let f = Fmu::quarter_car(&api);
        f.init();
        scripted_run(&f, 60, 0.0)
    };
    // Interleaved: the second instance is driven differently between the first one's steps.
    let a = Fmu::quarter_car(&api);
    let b = Fmu::quarter_car(&api);
    a.init();
    b.init();
    assert_eq!(b.set(&[VR_X], &[-0.05]), OK);
    let mut got = Vec::new();
    let mut t = 0.0;
    for k in 0..60 {
        if k == 3 {
            assert_eq!(a.set(&[VR_X], &[0.01]), OK);
        }
        if k == 10 {
            assert_eq!(a.der(&[VR_X], &[-0.2]), OK);
        }
        if k == 20 {
            assert_eq!(a.set(&[VR_C1], &[550.0]), OK);
        }
        assert_eq!(b.step(t, H), OK);
        assert_eq!(a.step(t, H), OK);
        assert_eq!(b.set(&[VR_C1], &[1000.0 + k as f64]), OK);
        t += H;
        got.push(outputs(&a));
    }
    assert_eq!(got, reference);
    // Two threads, each its own instance.
    let results: Vec<Vec<Vec<f64>>> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..2)
            .map(|_| {
                s.spawn(|| {
                    let f = Fmu::quarter_car(&api);
                    f.init();
                    scripted_run(&f, 60, 0.0)
                })
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(results[0], reference);
    assert_eq!(results[1], reference);
}

#[test]
fn debug_logging_is_honoured() {
    let api = Fmi2::load();
    let f = Fmu::quarter_car(&api);
    let cat = CString::new("logStatusError").unwrap();
    let bogus = CString::new("logNothing").unwrap();
    unsafe {
        assert_eq!(
            (api.fmi2SetDebugLogging)(f.c, 0, 1, [cat.as_ptr()].as_ptr()),
            OK
        );
        assert_eq!(f.step(0.0, H), ERR);
        assert!(f.errors().is_empty(), "logStatusError was switched off");
        assert_eq!(
            (api.fmi2SetDebugLogging)(f.c, 1, 1, [bogus.as_ptr()].as_ptr()),
            ERR
        );
        assert_eq!((api.fmi2SetDebugLogging)(f.c, 1, 0, std::ptr::null()), OK);
        f.init();
        assert_eq!(f.step(0.0, H), OK);
        let l = f.logs.take();
        assert!(
            l.iter()
                .any(|l| l.category == "logEvents" && l.message.contains("initialized")),
            "{l:?}"
        );
        assert!(l
            .iter()
            .any(|l| l.category == "logAll" && l.message.contains("fmi2DoStep")));
        assert_eq!((api.fmi2SetDebugLogging)(f.c, 0, 0, std::ptr::null()), OK);
        assert_eq!(f.step(H, H), OK);
        assert!(f.logs.take().is_empty());
    }
}

#[test]
fn shock_fmu_is_the_core_element() {
    use suspension::shock::{ChangingStiffnessShock, MountMotion, ShockParams};
    let api = Fmi2::load();
    let f = Fmu::shock(&api);
    assert_eq!(f.set(&[14], &[120.0]), OK); // preload
    f.init();
    let mut core = ChangingStiffnessShock::new(
        ShockParams {
            preload: 120.0,
            ..Default::default()
        },
        2239.2128,
    )
    .unwrap();
    core.settle();
    let mut t = 0.0;
    for k in 0..100 {
        let w = 2.0 * std::f64::consts::PI * 3.0;
        let tk = k as f64 * H;
        let m = MountMotion {
            x_chassis: 0.01 * (w * tk).sin(),
            v_chassis: 0.01 * w * (w * tk).cos(),
            x_wheel: 0.02 * (2.0 * w * tk).sin(),
            v_wheel: 0.04 * w * (2.0 * w * tk).cos(),
        };
        let d = [
            m.v_chassis,
            -0.01 * w * w * (w * tk).sin(),
            m.v_wheel,
            -0.08 * w * w * (2.0 * w * tk).sin(),
        ];
        assert_eq!(
            f.set(
                &[1, 2, 3, 4],
                &[m.x_chassis, m.v_chassis, m.x_wheel, m.v_wheel]
            ),
            OK
        );
        assert_eq!(f.der(&[1, 2, 3, 4], &d), OK);
        core.set_mounts(m).unwrap();
        assert_eq!(f.step(t, H), OK);
        let end = MountMotion {
            x_chassis: m.x_chassis + d[0] * H,
            v_chassis: m.v_chassis + d[1] * H,
            x_wheel: m.x_wheel + d[2] * H,
            v_wheel: m.v_wheel + d[3] * H,
        };
        core.advance(H, end).unwrap();
        t += H;
        let o = core.outputs();
        assert_eq!(
            f.get(&[5, 6, 7, 8, 9, 10]).1,
            vec![
                o.f_chassis,
                o.f_wheel,
                o.z1,
                o.z1_dot,
                o.damper_force,
                o.travel
            ]
        );
    }
}

#[test]
fn a_damper_derivative_uses_the_mid_step_value() {
    let api = Fmi2::load();
    let (f, mut core) = initialised_with_core(&api);
    assert_eq!(f.set(&[VR_X], &[0.01]), OK);
    core.set_road(0.01, 0.0).unwrap();
    assert_eq!(f.der(&[VR_C1], &[-50_000.0]), OK);
    let mut c1 = 2239.2128;
    for k in 0..20 {
        assert_eq!(f.step(k as f64 * H, H), OK);
        core.set_damper(c1 - 0.5 * 50_000.0 * H).unwrap();
        core.advance(H, 0.01, 0.0).unwrap();
        c1 -= 50_000.0 * H;
        core.set_damper(c1).unwrap();
        assert_eq!(f.get(&[VR_C1]).1[0], c1);
        assert_eq!(outputs(&f), core.outputs().values().to_vec(), "step {k}");
    }
    // A derivative that would drive c1 through zero is refused, and nothing changes.
    let before = f.serialize();
    assert_eq!(f.der(&[VR_C1], &[-1e7]), OK);
    assert_eq!(f.step(20.0 * H, H), ERR);
    f.assert_error("extrapolated with its derivative -10000000 over the step, `c1` = ");
    assert_eq!(f.der(&[VR_C1], &[-50_000.0]), OK);
    assert_eq!(f.serialize(), before);
}
