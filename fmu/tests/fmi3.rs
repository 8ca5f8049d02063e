//! The FMI 3.0 functions of the shared library, through the C ABI as an importer calls them:
//! the same results as the FMI 2.0 functions (bit for bit), directional and adjoint
//! derivatives against finite differences, the state machine, the input domain, FMU states
//! (forged, foreign, truncated), the separation of the two versions' instances and the damper
//! table's arrays.

mod common;

use common::fmi3::{tokens, Fmi3, Fmu3, ERR3, OK3};
use common::{Fmi2, Fmu, OK};
use std::ffi::{c_void, CString};
use suspension_fmu::fmi3::TIME_VR;
use suspension_fmu::quarter_car::{
    TABLE_POINTS, VR_C1, VR_DAMPER_FORCE_1, VR_DAMPER_POINTS, VR_DAMPER_VELOCITY_1, VR_X,
};
use suspension_fmu::variables::{Causality, ModelInfo};

fn info(qc: bool) -> &'static ModelInfo {
    if qc {
        &suspension_fmu::quarter_car::INFO
    } else {
        &suspension_fmu::shock::INFO
    }
}

fn token(qc: bool) -> String {
    let (a, b) = tokens();
    if qc {
        a
    } else {
        b
    }
}

/// An input schedule: at step k, (vr, value) pairs set before the step.
fn schedule(qc: bool, k: usize) -> Vec<(u32, f64)> {
    let t = k as f64 * 1e-3;
    if qc {
        let mut v = vec![(VR_X, if t >= 0.01 { 0.01 } else { 0.0 })];
        if k == 300 {
            v.push((VR_C1, 330.0));
        }
        v
    } else {
        let vr = |n: &str| info(false).vr(n).unwrap();
        let w = 2.0 * std::f64::consts::PI * 3.0;
        vec![
            (vr("x_wheel"), 0.02 * (w * t).sin()),
            (vr("v_wheel"), 0.02 * w * (w * t).cos()),
            (vr("c1"), if k >= 200 { 1000.0 } else { 2239.2128 }),
        ]
    }
}

#[test]
fn co_simulation_is_the_fmi2_co_simulation_bit_for_bit() {
    let (api2, api3) = (Fmi2::load(), Fmi3::load());
    for qc in [true, false] {
        let f2 = if qc {
            Fmu::quarter_car(&api2)
        } else {
            Fmu::shock(&api2)
        };
        let f3 = Fmu3::new(&api3, &token(qc), false);
        f2.init();
        f3.init();
        assert_eq!(f3.all(), f2.all());
        let h = 1e-3;
        for k in 0..600 {
            for (vr, v) in schedule(qc, k) {
                assert_eq!(f2.set(&[vr], &[v]), OK);
                assert_eq!(f3.set(&[vr], &[v]), OK3);
            }
            let t = k as f64 * h;
            assert_eq!(f2.step(t, h), OK);
            let (s, last) = f3.step(t, h);
            assert_eq!(s, OK3, "{:?}", f3.logs.take());
            assert_eq!(last, t + h);
            // Tolerance 0: one model layer under both versions.
            let (a, b) = (f2.all(), f3.all());
            assert!(
                a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
                "step {k}: {a:?} != {b:?}"
            );
            assert!(b.iter().all(|v| v.is_finite()));
        }
        assert_eq!(f3.time(), 600.0 * h);
        // The motion is real: the body moved.
        assert!(f3.all()[if qc { 2 } else { 6 }].abs() > 1e-4);
    }
}

#[test]
fn model_exchange_derivatives_are_the_fmi2_ones_bit_for_bit() {
    let (api2, api3) = (Fmi2::load(), Fmi3::load());
    for qc in [true, false] {
        let g = if qc {
            suspension_fmu::guids().0.clone()
        } else {
            suspension_fmu::guids().1.clone()
        };
        let f2 = Fmu::model_exchange(&api2, &g, "me2");
        let f3 = Fmu3::new(&api3, &token(qc), true);
        f2.init_me();
        f3.init();
        let n = info(qc).states.len();
        // SAFETY: a live instance and a writable pointer.
        let mut nx = 0usize;
        assert_eq!(
            unsafe { (api3.fmi3GetNumberOfContinuousStates)(f3.c, &mut nx) },
            OK3
        );
        assert_eq!(nx, n);
        for k in 0..50 {
            let x: Vec<f64> = (0..n)
                .map(|i| 1e-3 * ((k * 7 + i * 3) % 11) as f64 - 5e-3)
                .collect();
            for (vr, v) in schedule(qc, k * 10) {
                assert_eq!(f2.set(&[vr], &[v]), OK);
                assert_eq!(f3.set(&[vr], &[v]), OK3);
            }
            let t = k as f64 * 1e-2;
            assert_eq!(f2.set_time(t), OK);
            assert_eq!(f3.set_time(t), OK3);
            assert_eq!(f2.set_states(&x), OK);
            assert_eq!(f3.set_states(&x), OK3);
            let (s2, d2) = f2.derivatives(n);
            let (s3, d3) = f3.derivatives(n);
            assert_eq!((s2, s3), (OK, OK3));
            assert_eq!(d2, d3);
            assert_eq!(f3.states(n), (OK3, x.clone()));
            assert_eq!(f2.all(), f3.all());
            assert_eq!(f3.time(), t);
        }
    }
}

/// Central differences of `f` (outputs) over `knowns` at the FMU's current point, against
/// the directional derivative along each known's unit seed; and the adjoint against the
/// transposed Jacobian. Returns the largest error relative to the Jacobian's largest entry.
fn check_derivatives(
    f: &Fmu3,
    unknowns: &[u32],
    knowns: &[u32],
    perturb: &dyn Fn(&Fmu3, u32, f64),
    eval: &dyn Fn(&Fmu3) -> Vec<f64>,
) -> f64 {
    let mut jac = vec![vec![0.0; knowns.len()]; unknowns.len()];
    let mut fd = jac.clone();
    for (j, &k) in knowns.iter().enumerate() {
        let mut seed = vec![0.0; knowns.len()];
        seed[j] = 1.0;
        let (s, col) = f.derivative(false, unknowns, knowns, &seed);
        assert_eq!(s, OK3, "{:?}", f.logs.take());
        let before = f.serialize();
        let d = 1e-6;
        perturb(f, k, d);
        let plus = eval(f);
        assert_eq!(f.restore(&before), OK3);
        perturb(f, k, -d);
        let minus = eval(f);
        assert_eq!(f.restore(&before), OK3);
        for i in 0..unknowns.len() {
            jac[i][j] = col[i];
            fd[i][j] = (plus[i] - minus[i]) / (2.0 * d);
        }
    }
    let scale = jac
        .iter()
        .flatten()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(1e-300);
    let mut err = 0.0f64;
    for i in 0..unknowns.len() {
        for j in 0..knowns.len() {
            err = err.max((jac[i][j] - fd[i][j]).abs() / scale);
        }
    }
    // The adjoint with each unit seed is a row of the same Jacobian; a mixed seed is Jᵀ·seed.
    let seed: Vec<f64> = (0..unknowns.len()).map(|i| 0.5 + i as f64).collect();
    let (s, adj) = f.derivative(true, unknowns, knowns, &seed);
    assert_eq!(s, OK3, "{:?}", f.logs.take());
    for (j, a) in adj.iter().enumerate() {
        let want: f64 = (0..unknowns.len()).map(|i| seed[i] * jac[i][j]).sum();
        assert!(
            (a - want).abs() <= 1e-12 * scale * seed.len() as f64,
            "{a} vs {want}"
        );
    }
    err
}

#[test]
fn directional_and_adjoint_derivatives_match_finite_differences() {
    let api = Fmi3::load();
    for qc in [true, false] {
        let inf = info(qc);
        let inputs = inf.with_causality(Causality::Input);
        let outputs = inf.with_causality(Causality::Output);
        // Model Exchange: derivatives and outputs with respect to states and inputs.
        let f = Fmu3::new(&api, &token(qc), true);
        f.init();
        let n = inf.states.len();
        let x: Vec<f64> = (0..n).map(|i| 1e-3 * (i as f64 + 1.0)).collect();
        assert_eq!(f.set_states(&x), OK3);
        let mut unknowns = outputs.clone();
        unknowns.extend(inf.derivative_vrs());
        let mut knowns = inf.state_vrs();
        knowns.extend(&inputs);
        let states = inf.state_vrs();
        let perturb = |f: &Fmu3, k: u32, d: f64| {
            if let Some(i) = states.iter().position(|&s| s == k) {
                let (_, mut x) = f.states(n);
                x[i] += d;
                assert_eq!(f.set_states(&x), OK3);
            } else {
                let (_, v) = f.get(&[k]);
                assert_eq!(f.set(&[k], &[v[0] + d]), OK3);
            }
        };
        let eval = |f: &Fmu3| f.get(&unknowns).1;
        let err = check_derivatives(&f, &unknowns, &knowns, &perturb, &eval);
        // Measured 2.4e-13 (quarter car) and 6.4e-14 (shock), and in Co-Simulation below
        // 8.5e-13 and 2.6e-13: the model is linear, so this is the rounding of the
        // differences (bound 1.5x the largest).
        assert!(err < 1.3e-12, "ME {}: {err:e}", inf.identifier);
        println!(
            "ME {}: max error against central differences {err:.1e}",
            inf.identifier
        );
        // Co-Simulation: outputs with respect to inputs after a few steps.
        let f = Fmu3::new(&api, &token(qc), false);
        f.init();
        for k in 0..20 {
            for (vr, v) in schedule(qc, k + 100) {
                assert_eq!(f.set(&[vr], &[v]), OK3);
            }
            assert_eq!(f.step(k as f64 * 1e-3, 1e-3).0, OK3);
        }
        let perturb = |f: &Fmu3, k: u32, d: f64| {
            let (_, v) = f.get(&[k]);
            assert_eq!(f.set(&[k], &[v[0] + d]), OK3);
        };
        let eval = |f: &Fmu3| f.get(&outputs).1;
        let err = check_derivatives(&f, &outputs, &inputs, &perturb, &eval);
        assert!(err < 1.3e-12, "CS {}: {err:e}", inf.identifier);
        println!(
            "CS {}: max error against central differences {err:.1e}",
            inf.identifier
        );
        // Co-Simulation has no states to differentiate by, and no unknown may be an input.
        let (s, _) = f.derivative(false, &outputs[..1], &[inf.state_vrs()[0]], &[1.0]);
        assert_eq!(s, ERR3);
        f.assert_error("is not an input");
        assert_eq!(
            f.derivative(false, &inputs[..1], &inputs[..1], &[1.0]).0,
            ERR3
        );
        assert_eq!(
            f.derivative(false, &outputs[..1], &inputs[..1], &[f64::NAN])
                .0,
            ERR3
        );
        // nSeed must be nKnowns (scalars).
        let mut out = [0.0];
        // SAFETY: arrays at least as long as stated.
        let s = unsafe {
            (api.fmi3GetDirectionalDerivative)(
                f.c,
                outputs.as_ptr(),
                1,
                inputs.as_ptr(),
                1,
                [1.0, 2.0].as_ptr(),
                2,
                out.as_mut_ptr(),
                1,
            )
        };
        assert_eq!(s, ERR3);
    }
}

#[test]
fn the_state_machine_is_fmi3s() {
    let api = Fmi3::load();
    let f = Fmu3::new(&api, &token(true), false);
    // Not before initialisation.
    assert_eq!(f.step(0.0, 1e-3).0, ERR3);
    f.assert_error("Illegal call sequence");
    assert_eq!(f.get(&[2]).0, ERR3);
    // Model-Exchange functions on a Co-Simulation instance.
    assert_eq!(f.states(6).0, ERR3);
    f.assert_error("not a function of the CoSimulation interface");
    assert_eq!(f.enter(0.0, Some(1.0)), OK3);
    assert_eq!(f.step(0.0, 1e-3).0, ERR3);
    assert_eq!(f.exit(), OK3);
    // Step Mode: no Event Mode in Co-Simulation.
    // SAFETY: a live instance.
    assert_eq!(unsafe { (api.fmi3EnterEventMode)(f.c) }, ERR3);
    assert_eq!(unsafe { (api.fmi3EnterStepMode)(f.c) }, ERR3);
    assert_eq!(unsafe { (api.fmi3EnterConfigurationMode)(f.c) }, ERR3);
    assert_eq!(f.step(0.0, 1e-3), (OK3, 1e-3));
    // SAFETY: a live instance.
    assert_eq!(unsafe { (api.fmi3ExitInitializationMode)(f.c) }, ERR3);
    f.assert_error("Illegal call sequence (instance is in StepMode)");
    // Refused steps report the time before them as lastSuccessfulTime.
    assert_eq!(f.step(0.5, 1e-3), (ERR3, 1e-3));
    assert_eq!(f.step(1e-3, 2.0), (ERR3, 1e-3));
    // SAFETY: a live instance.
    assert_eq!(unsafe { (api.fmi3Terminate)(f.c) }, OK3);
    assert_eq!(f.step(1e-3, 1e-3).0, ERR3);
    assert_eq!(f.get(&[2]).0, OK3);
    assert_eq!(unsafe { (api.fmi3Reset)(f.c) }, OK3);
    // Instantiated again: nothing to get yet; initialised, back at t = 0.
    assert_eq!(f.get(&[TIME_VR]).0, ERR3);
    f.init();
    assert_eq!(f.time(), 0.0);
    // Model Exchange: Event Mode, Continuous-Time Mode and back.
    let m = Fmu3::new(&api, &token(false), true);
    assert_eq!(m.enter(0.0, None), OK3);
    assert_eq!(m.exit(), OK3);
    assert_eq!(m.set_states(&[0.0, 0.0]), ERR3); // Event Mode
    assert_eq!(m.update_discrete_states(), OK3);
    // SAFETY: a live instance and writable pointers.
    unsafe {
        assert_eq!((api.fmi3EnterContinuousTimeMode)(m.c), OK3);
        assert_eq!(m.set_states(&[1e-3, 0.0]), OK3);
        let (mut e, mut t) = (true, true);
        assert_eq!(
            (api.fmi3CompletedIntegratorStep)(m.c, true, &mut e, &mut t),
            OK3
        );
        assert!(!e && !t);
        assert_eq!(m.update_discrete_states(), ERR3); // Continuous-Time Mode
        assert_eq!((api.fmi3EnterEventMode)(m.c), OK3);
        let mut ni = 9usize;
        assert_eq!((api.fmi3GetNumberOfEventIndicators)(m.c, &mut ni), OK3);
        assert_eq!(ni, 0);
        assert_eq!(m.step(0.0, 1e-3).0, ERR3); // not Co-Simulation
    }
}

#[test]
fn instantiation_refuses_what_the_fmu_does_not_provide() {
    let api = Fmi3::load();
    let logs = Box::new(common::fmi3::Logs3::default());
    let env = &*logs as *const common::fmi3::Logs3 as *mut c_void;
    let name = CString::new("x").unwrap();
    let good = CString::new(token(true)).unwrap();
    let guid2 = CString::new(suspension_fmu::guids().0.clone()).unwrap();
    let cs = |tok: &CString, event_mode: bool, nreq: usize| {
        let req = [0u32; 1];
        // SAFETY: valid strings, arrays and callback.
        unsafe {
            (api.fmi3InstantiateCoSimulation)(
                name.as_ptr(),
                tok.as_ptr(),
                std::ptr::null(),
                false,
                true,
                event_mode,
                false,
                req.as_ptr(),
                nreq,
                env,
                Some(common::fmi3::logger3),
                None,
            )
        }
    };
    // The FMI 2.0 GUID is not an FMI 3.0 token.
    assert!(cs(&guid2, false, 0).is_null());
    assert!(logs.any("instantiationToken"));
    assert!(cs(&good, true, 0).is_null());
    assert!(logs.any("hasEventMode = false"));
    assert!(cs(&good, false, 1).is_null());
    assert!(logs.any("intermediate update"));
    // SAFETY: valid strings and callback.
    let se = unsafe {
        (api.fmi3InstantiateScheduledExecution)(
            name.as_ptr(),
            good.as_ptr(),
            std::ptr::null(),
            false,
            true,
            env,
            Some(common::fmi3::logger3),
            None,
            None,
            None,
        )
    };
    assert!(se.is_null());
    assert!(logs.any("Scheduled Execution is not provided"));
    let c = cs(&good, false, 0);
    assert!(!c.is_null());
    assert!(logs.any("instantiated ChangingStiffnessQuarterCar"));
    // SAFETY: a live instance, freed once; a second free and a free of NULL are ignored.
    unsafe {
        (api.fmi3FreeInstance)(c);
        (api.fmi3FreeInstance)(c);
        (api.fmi3FreeInstance)(std::ptr::null_mut());
        assert_eq!((api.fmi3Reset)(c), ERR3);
    }
}

#[test]
fn values_outside_the_domain_are_refused_and_change_nothing() {
    let api = Fmi3::load();
    let f = Fmu3::new(&api, &token(true), false);
    f.init();
    assert_eq!(f.set(&[VR_X], &[0.01]), OK3);
    assert_eq!(f.step(0.0, 1e-3).0, OK3);
    let before = f.serialize();
    let m1 = info(true).vr("m1").unwrap();
    for (vrs, vals) in [
        (vec![VR_X], vec![f64::NAN]),
        (vec![VR_X], vec![1e308]),
        (vec![VR_C1], vec![-1.0]),
        (vec![VR_C1], vec![f64::INFINITY]),
        (vec![m1], vec![2.0]), // a fixed parameter after initialisation
        (vec![2], vec![0.0]),  // an output
        (vec![TIME_VR], vec![1.0]),
        (vec![9999], vec![0.0]),
        (vec![VR_X, VR_C1], vec![0.0, f64::NAN]), // all or nothing
    ] {
        assert_eq!(f.set(&vrs, &vals), ERR3, "{vrs:?} = {vals:?}");
        assert_eq!(f.serialize(), before, "{vrs:?} = {vals:?}");
    }
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY, 1e308, 1e35, 11.0] {
        assert_eq!(f.step(1e-3, h).0, ERR3, "h = {h}");
        assert_eq!(f.serialize(), before, "h = {h}");
    }
    // nValues must equal nvr; NULL arrays with a length are refused.
    let mut v = [0.0; 2];
    // SAFETY: arrays at least as long as stated, or NULL.
    unsafe {
        assert_eq!(
            (api.fmi3GetFloat64)(f.c, [2u32].as_ptr(), 1, v.as_mut_ptr(), 2),
            ERR3
        );
        assert_eq!(
            (api.fmi3GetFloat64)(f.c, std::ptr::null(), 1, v.as_mut_ptr(), 1),
            ERR3
        );
        assert_eq!(
            (api.fmi3SetFloat64)(f.c, [0u32].as_ptr(), 1, std::ptr::null(), 1),
            ERR3
        );
        // The other types: empty lists only.
        assert_eq!(
            (api.fmi3GetInt32)(f.c, std::ptr::null(), 0, std::ptr::null_mut(), 0),
            OK3
        );
        let mut b = [false];
        assert_eq!(
            (api.fmi3GetBoolean)(f.c, [0u32].as_ptr(), 1, b.as_mut_ptr(), 1),
            ERR3
        );
        let (mut e, mut t, mut r) = (false, false, false);
        assert_eq!(
            (api.fmi3DoStep)(
                f.c,
                1e-3,
                1e-3,
                false,
                &mut e,
                &mut t,
                &mut r,
                std::ptr::null_mut()
            ),
            ERR3
        );
    }
    assert_eq!(f.serialize(), before);
    // The time is the FMU's: readable with the outputs.
    let (s, v) = f.get(&[TIME_VR, 2, TIME_VR]);
    assert_eq!(s, OK3);
    assert_eq!((v[0], v[2]), (1e-3, 1e-3));
}

#[test]
fn fmu_states_round_trip_and_forged_foreign_or_truncated_ones_are_refused() {
    let (api2, api3) = (Fmi2::load(), Fmi3::load());
    let f = Fmu3::new(&api3, &token(true), false);
    f.init();
    assert_eq!(f.set(&[VR_X], &[0.01]), OK3);
    assert_eq!(f.step(0.0, 1e-3).0, OK3);
    let s1 = f.serialize();
    let out1 = f.all();
    assert_eq!(f.step(1e-3, 1e-3).0, OK3);
    assert_ne!(f.all(), out1);
    // Restored bit for bit, and it runs on from there as before.
    assert_eq!(f.restore(&s1), OK3);
    assert_eq!(f.all(), out1);
    assert_eq!(f.serialize(), s1);
    let now = f.serialize();
    // Truncated, corrupted (checksum), forged with a consistent checksum but a NaN value.
    let mut corrupt = s1.clone();
    corrupt[40] ^= 1;
    let mut forged = s1.clone();
    let at = 32 + 8 * 5; // the first value (x)
    forged[at..at + 8].copy_from_slice(&f64::NAN.to_le_bytes());
    let body = forged.len() - 16;
    let sum = suspension_fmu::variables::fnv1a_128(&forged[..body]).to_le_bytes();
    forged[body..].copy_from_slice(&sum);
    // Foreign: the shock's, and the FMI 2.0 instance's of the same model.
    let shock = Fmu3::new(&api3, &token(false), false);
    shock.init();
    let f2 = Fmu::quarter_car(&api2);
    f2.init();
    assert_eq!(f2.set(&[VR_X], &[0.01]), OK);
    assert_eq!(f2.step(0.0, 1e-3), OK);
    let fmi2_state = f2.serialize();
    for (what, bytes, needle) in [
        ("truncated", s1[..s1.len() - 1].to_vec(), "bytes"),
        ("empty", Vec::new(), "truncated"),
        ("corrupted", corrupt, "checksum"),
        ("forged", forged, "serialized"),
        ("another model's", shock.serialize(), "another model"),
        ("an FMI 2.0 instance's", fmi2_state.clone(), "another model"),
    ] {
        assert_eq!(f.restore(&bytes), ERR3, "{what}");
        f.assert_error(needle);
        assert_eq!(f.serialize(), now, "{what} changed the instance");
    }
    // And the FMI 2.0 instance refuses the FMI 3.0 state of the same model.
    assert_ne!(f2.restore(&s1), OK);
    assert_eq!(f2.serialize(), fmi2_state);
    // A handle that is not a state, and a freed one.
    // SAFETY: handles are never dereferenced by the FMU.
    unsafe {
        assert_eq!((api3.fmi3SetFMUState)(f.c, std::ptr::null_mut()), ERR3);
        assert_eq!((api3.fmi3SetFMUState)(f.c, 0x1234 as *mut c_void), ERR3);
        let mut s: *mut c_void = std::ptr::null_mut();
        assert_eq!((api3.fmi3GetFMUState)(f.c, &mut s), OK3);
        let kept = s;
        assert_eq!((api3.fmi3FreeFMUState)(f.c, &mut s), OK3);
        assert_eq!((api3.fmi3SetFMUState)(f.c, kept), ERR3);
        let mut n = 0usize;
        assert_eq!((api3.fmi3SerializedFMUStateSize)(f.c, kept, &mut n), ERR3);
    }
    assert_eq!(f.serialize(), now);
}

#[test]
fn the_versions_do_not_mix_their_instances() {
    let (api2, api3) = (Fmi2::load(), Fmi3::load());
    let f3 = Fmu3::new(&api3, &token(true), false);
    let f2 = Fmu::quarter_car(&api2);
    // SAFETY: handles are never dereferenced by the FMU.
    unsafe {
        assert_eq!((api2.fmi2Reset)(f3.c), common::ERR);
        assert_eq!((api3.fmi3Reset)(f2.c), ERR3);
        // Freeing through the other version's function is ignored: both stay alive.
        (api2.fmi2FreeInstance)(f3.c);
        (api3.fmi3FreeInstance)(f2.c);
        assert_eq!((api3.fmi3Reset)(f3.c), OK3);
        assert_eq!((api2.fmi2Reset)(f2.c), OK);
    }
}

#[test]
fn fmi3_strings_and_unsupported_functions() {
    let api = Fmi3::load();
    // SAFETY: a static C string.
    let v = unsafe { std::ffi::CStr::from_ptr((api.fmi3GetVersion)()) };
    assert_eq!(v.to_str().unwrap(), "3.0");
    let f = Fmu3::new(&api, &token(false), false);
    f.init();
    // SAFETY: a live instance; the unsupported functions read and write nothing.
    unsafe {
        let mut n = 0usize;
        assert_eq!(
            (api.fmi3GetNumberOfVariableDependencies)(f.c, 0, &mut n),
            ERR3
        );
        assert_eq!(
            (api.fmi3GetOutputDerivatives)(
                f.c,
                [5u32].as_ptr(),
                1,
                [1].as_ptr(),
                [0.0].as_mut_ptr(),
                1
            ),
            ERR3
        );
        assert_eq!((api.fmi3ActivateModelPartition)(f.c, 0, 0.0), ERR3);
        f.assert_error("no clocks");
        assert_eq!((api.fmi3ExitConfigurationMode)(f.c), ERR3);
        let cats = [c"logAll".as_ptr()];
        assert_eq!((api.fmi3SetDebugLogging)(f.c, true, 1, cats.as_ptr()), OK3);
        let bad = [c"noSuchCategory".as_ptr()];
        assert_eq!((api.fmi3SetDebugLogging)(f.c, true, 1, bad.as_ptr()), ERR3);
    }
    // With logAll on, a step is logged through the FMI 3.0 logger.
    f.logs.take();
    assert_eq!(f.step(0.0, 1e-3).0, OK3);
    assert!(f.logs.any("fmi3DoStep to t = 0.001"), "{:?}", f.logs.take());
}

/// A 5-point asymmetric table (velocities strictly increasing), then the start values of the
/// 11 points it does not use: (count, velocities, forces).
fn table5() -> (f64, Vec<f64>, Vec<f64>) {
    let start = |vr: u32| info(true).variables[vr as usize].start.unwrap();
    let mut v = vec![-1.0, -0.2, 0.0, 0.3, 1.5];
    let mut f = vec![-2500.0, -700.0, 0.0, 1500.0, 5200.0];
    for i in 5..TABLE_POINTS as u32 {
        v.push(start(VR_DAMPER_VELOCITY_1 + i));
        f.push(start(VR_DAMPER_FORCE_1 + i));
    }
    (5.0, v, f)
}

/// `[count, velocities…, forces…]`: the values of the FMI 3.0 list
/// `[damper_points, damper_table_velocity, damper_table_force]`.
fn table_values((n, v, f): &(f64, Vec<f64>, Vec<f64>)) -> Vec<f64> {
    std::iter::once(*n)
        .chain(v.iter().copied())
        .chain(f.iter().copied())
        .collect()
}

#[test]
fn the_damper_table_is_two_arrays_and_wrong_n_values_change_nothing() {
    let api = Fmi3::load();
    let f = Fmu3::new(&api, &token(true), false);
    let (va, fa) = (VR_DAMPER_VELOCITY_1, VR_DAMPER_FORCE_1);
    let n = TABLE_POINTS;
    // The FMI 3.0 variables: the arrays in place of their 32 scalars.
    let vars = suspension_fmu::fmi3::variables(info(true));
    let names: Vec<&str> = vars.iter().map(|v| v.name()).collect();
    assert!(names.contains(&"damper_table_velocity") && names.contains(&"damper_table_force"));
    assert!(!names.iter().any(|n| n.starts_with("damper_velocity_")));
    assert_eq!(
        vars.iter().map(|v| v.size()).sum::<usize>(),
        info(true).variables.len()
    );
    // Getting before initialisation is refused (FMI 3.0: not in Instantiated)...
    assert_eq!(f.get_n(&[va, fa], 2 * n).0, ERR3);
    f.logs.take();
    let table = table5();
    let vals = table_values(&table);
    assert_eq!(vals.len(), 1 + 2 * n);
    // ...setting is fine: count and both arrays in one call, nValues = 1 + 16 + 16.
    let vrs = [VR_DAMPER_POINTS, va, fa];
    // SAFETY: arrays of the stated lengths.
    let set = |vrs: &[u32], vals: &[f64], n_values: usize| unsafe {
        (api.fmi3SetFloat64)(f.c, vrs.as_ptr(), vrs.len(), vals.as_ptr(), n_values)
    };
    let before = f.serialize();
    // nValues that is not the sum of the sizes: the number of references, one short, one
    // over (the array is longer than stated), and an element reference other than the first.
    let mut longer = vals.clone();
    longer.push(0.0);
    for (vrs, vals, n_values) in [
        (&vrs[..], &vals[..], 3),
        (&vrs[..], &vals[..], vals.len() - 1),
        (&vrs[..], &longer[..], longer.len()),
        (&[va + 1][..], &vals[..1], 1),
        (&[fa + 15][..], &vals[..1], 1),
        (&[va][..], &vals[1..2], 1),
    ] {
        assert_eq!(
            set(vrs, vals, n_values),
            ERR3,
            "{vrs:?}, nValues {n_values}"
        );
        assert_eq!(f.serialize(), before, "{vrs:?}, nValues {n_values}");
    }
    f.assert_error("nValues = 3");
    // One element outside its domain refuses the whole call.
    let mut bad = vals.clone();
    bad[1 + 3] = f64::NAN;
    assert_eq!(set(&vrs, &bad, bad.len()), ERR3);
    assert_eq!(f.serialize(), before);
    // The refusal names the element as FMI 3.0 sees it (the velocity array's 4th, counted from
    // 1), never the FMI 2.0 scalar `damper_velocity_4` this FMU has no variable for.
    f.assert_error("damper_table_velocity[4]");
    assert!(!f.logs.any("damper_velocity_"), "{:?}", f.logs.take());
    let mut bad = vals.clone();
    bad[1 + n + 15] = f64::INFINITY;
    assert_eq!(set(&vrs, &bad, bad.len()), ERR3);
    f.assert_error("damper_table_force[16]");
    f.logs.take();
    assert_eq!(set(&vrs, &vals, vals.len()), OK3, "{:?}", f.logs.take());
    assert_ne!(f.serialize(), before);
    f.init();
    // Read back bit for bit, in any order of the list, and each array alone.
    let (s, got) = f.get_n(&[fa, VR_DAMPER_POINTS, va], 1 + 2 * n);
    assert_eq!(s, OK3, "{:?}", f.logs.take());
    let expect: Vec<f64> = table
        .2
        .iter()
        .chain([&table.0])
        .chain(&table.1)
        .copied()
        .collect();
    assert!(got
        .iter()
        .zip(&expect)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    assert_eq!(f.get_n(&[va], n), (OK3, table.1.clone()));
    // Getters refuse a wrong nValues (and element references) too.
    for (vrs, n_values) in [(&[va][..], 1), (&[va][..], n + 1), (&[va + 2][..], 1)] {
        assert_eq!(
            f.get_n(vrs, n_values).0,
            ERR3,
            "{vrs:?}, nValues {n_values}"
        );
    }
    // A fixed parameter array cannot be set once initialised.
    assert_eq!(set(&[va], &table.1, n), ERR3);
    f.assert_error("fixed parameter");
}

#[test]
fn a_table_through_the_arrays_runs_as_the_fmi2_scalars_bit_for_bit() {
    let (api2, api3) = (Fmi2::load(), Fmi3::load());
    let f2 = Fmu::quarter_car(&api2);
    let f3 = Fmu3::new(&api3, &token(true), false);
    let table = table5();
    // FMI 2.0: 33 scalars.
    let vrs2: Vec<u32> = std::iter::once(VR_DAMPER_POINTS)
        .chain(VR_DAMPER_VELOCITY_1..VR_DAMPER_VELOCITY_1 + TABLE_POINTS as u32)
        .chain(VR_DAMPER_FORCE_1..VR_DAMPER_FORCE_1 + TABLE_POINTS as u32)
        .collect();
    assert_eq!(f2.set(&vrs2, &table_values(&table)), OK);
    // FMI 3.0: a scalar and two arrays.
    let vrs3 = [VR_DAMPER_POINTS, VR_DAMPER_VELOCITY_1, VR_DAMPER_FORCE_1];
    let vals = table_values(&table);
    // SAFETY: arrays of the stated lengths.
    let s = unsafe { (api3.fmi3SetFloat64)(f3.c, vrs3.as_ptr(), 3, vals.as_ptr(), vals.len()) };
    assert_eq!(s, OK3, "{:?}", f3.logs.take());
    f2.init();
    f3.init();
    let h = 1e-3;
    for k in 0..200 {
        // A 2 cm road bump from 10 ms to 60 ms: the damper runs through the table.
        let x = if (10..60).contains(&k) { 0.02 } else { 0.0 };
        assert_eq!(f2.set(&[VR_X], &[x]), OK);
        assert_eq!(f3.set(&[VR_X], &[x]), OK3);
        let t = k as f64 * h;
        assert_eq!(f2.step(t, h), OK);
        assert_eq!(f3.step(t, h).0, OK3, "{:?}", f3.logs.take());
        // Tolerance 0: the arrays are the same scalars of the same model layer.
        let (a, b) = (f2.all(), f3.all());
        assert!(
            a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
            "step {k}: {a:?} != {b:?}"
        );
    }
    // The table is in use: the damper force at the end differs from the linear c1 run's.
    let lin = Fmu3::new(&api3, &token(true), false);
    lin.init();
    for k in 0..200 {
        let x = if (10..60).contains(&k) { 0.02 } else { 0.0 };
        assert_eq!(lin.set(&[VR_X], &[x]), OK3);
        assert_eq!(lin.step(k as f64 * h, h).0, OK3);
    }
    let z = info(true).vr("z").unwrap() as usize;
    let (a, b) = (f3.all()[z], lin.all()[z]);
    assert!(
        (a - b).abs() > 1e-6 * b.abs().max(1e-6),
        "table {a} vs linear {b}"
    );
}
