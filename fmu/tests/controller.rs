//! The controller FMU (`SemiActiveController`) through the C ABI of the built library: the
//! closed loop with the quarter-car FMU as a co-simulation master runs it (libcosim's fixed-step
//! loop: every FMU steps, then outputs go to the connected inputs), compared with the core's
//! closed loop; then its variables, its refusals and its FMU state.
//!
//! **Timing of the loop.** The car's output at t_k reaches the controller's inputs at t_k; the
//! controller's `fmi2DoStep(t_k, h)` computes c1 from them, and that c1 reaches the car at
//! t_{k+1}: the car holds over step k the c1 of its outputs at t_{k−1} (and over step 0 the
//! controller's initial c1, the law's demand at rest). The core's closed loop
//! (`DamperControl::Controller`) holds over step k the c1 of its outputs at t_k: the master
//! adds one step of delay.
//!
//! Two comparisons:
//! 1. against the core with the same one-step delay reproduced in the core alone (a
//!    `DamperControl::Callback` around the core's own `SemiActive` that returns the previous
//!    step's coefficient; no FMU code): 1e-12 of each output's peak (measured 0: the FMUs run
//!    the core's solver and controller);
//! 2. against the core's undelayed loop, within the bound a one-step delay allows (below).
//!
//! **The one-step-delay bound.** The delayed loop holds over step k the coefficient c_{k−1}
//! instead of c_k: the damper force differs by (c_{k−1} − c_k)·v_k, an impulse of
//! h·|c_k − c_{k−1}|·|v_k| per step (v the damper velocity). Passed on to the body through k2
//! (m3 is 1 kg against m1's 200 kg), the impulses change the body velocity by at most their sum
//! over m1 while the springs have not yet redistributed it (a free-mass, first-order estimate
//! that ignores the feedback of the changed motion on the controller):
//!
//!   |Δż| ≤ B(h) = (h/m1)·Σ_k |c_k − c_{k−1}|·|v_k|.
//!
//! Σ_k |c_k − c_{k−1}| is the coefficient's total variation (≤ rate·T with a rate limit, or
//! (c_max − c_min) per switch of an on-off law), so B is O(h): halving h halves it. The test
//! computes B from the undelayed run, requires the measured error below it at h = 1 ms and
//! 0.5 ms, and requires the error to shrink with h as B does (ratio within 0.5 ± 0.2).

mod common;

use common::quarter_car::{outputs, vr as car_vr, worst, OUTPUTS};
use common::{Fmi2, Fmu, ERR, OK};
use suspension::control::{SemiActive, Sensors, C1_MAX, C1_MIN};
use suspension::road::Step;
use suspension::{
    simulate, ChangingStiffnessModel, ChangingStiffnessParams, DamperControl, Outputs, RunOptions,
    SolverKind, Trajectory,
};
use suspension_fmu::controller::{VARIABLES, VR_C1, VR_LAW};
use suspension_fmu::fmi2::Fmi2Status;

/// Run length [s].
const T_END: f64 = 0.6;

/// The controller variable called `name`.
fn vr(name: &str) -> u32 {
    VARIABLES
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("the controller has no variable {name}")) as u32
}

/// The sensor inputs, by the car outputs of the same names.
const SENSORS: [&str; 4] = ["z_dot", "z_ddot", "y_dot", "z1_dot"];

fn controller(api: &Fmi2) -> Fmu<'_> {
    Fmu::new(api, &suspension_fmu::guids().3, "ctrl")
}

fn set_int(f: &Fmu, vrs: &[u32], vals: &[i32]) -> Fmi2Status {
    unsafe { (f.api.fmi2SetInteger)(f.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
}

fn get_int(f: &Fmu, vrs: &[u32]) -> (Fmi2Status, Vec<i32>) {
    let mut out = vec![-1; vrs.len()];
    let s = unsafe { (f.api.fmi2GetInteger)(f.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
    (s, out)
}

/// A controller case: the law's index, its (name, value) parameters, and the core's twin.
struct Case {
    law: i32,
    params: Vec<(&'static str, f64)>,
    core: SemiActive,
}

fn cases() -> Vec<Case> {
    vec![
        Case {
            law: 1,
            params: vec![("c_sky", 2500.0), ("rate_limit", 2e5)],
            core: SemiActive::skyhook(2500.0)
                .unwrap()
                .with_rate_limit(2e5)
                .unwrap(),
        },
        Case {
            law: 0,
            params: vec![],
            core: SemiActive::skyhook_on_off(),
        },
        Case {
            law: 3,
            params: vec![("gain", 1800.0), ("alpha", 0.7), ("c1_min", 400.0)],
            core: SemiActive::hybrid(1800.0, 0.7)
                .unwrap()
                .with_bounds(400.0, C1_MAX)
                .unwrap(),
        },
        Case {
            law: 2,
            params: vec![("c_gnd", 3000.0), ("c1_max", 2000.0)],
            core: SemiActive::groundhook(3000.0)
                .unwrap()
                .with_bounds(C1_MIN, 2000.0)
                .unwrap(),
        },
        Case {
            law: 4,
            params: vec![("rate_limit", 5e5)],
            core: SemiActive::add().with_rate_limit(5e5).unwrap(),
        },
    ]
}

/// The libcosim-style loop: car and controller FMUs, road step x = 0.01 from t = 0; the car's
/// outputs at every sample (t = 0 and after each step) and the c1 it held over each step.
fn co_simulate(api: &Fmi2, case: &Case, h: f64) -> (Vec<Vec<f64>>, Vec<f64>) {
    let steps = (T_END / h).round() as usize;
    let car = Fmu::quarter_car(api);
    let ctrl = controller(api);
    assert_eq!(set_int(&ctrl, &[VR_LAW], &[case.law]), OK);
    for &(name, value) in &case.params {
        assert_eq!(ctrl.set(&[vr(name)], &[value]), OK, "{name}");
    }
    car.init();
    ctrl.init();
    assert_eq!(car.set(&[car_vr("x")], &[0.01]), OK, "road step");
    let car_sensors: Vec<u32> = SENSORS.iter().map(|n| car_vr(n)).collect();
    let ctrl_sensors: Vec<u32> = SENSORS.iter().map(|n| vr(n)).collect();
    // The exchange after initialisation, as after every step: the controller's c1 to the car.
    let exchange = || {
        let (s, c1) = ctrl.get(&[VR_C1]);
        assert_eq!(s, OK);
        assert_eq!(car.set(&[car_vr("c1")], &c1), OK, "c1 = {c1:?}");
        c1[0]
    };
    let mut c1 = exchange();
    let mut rows = vec![outputs(&car)];
    let mut held = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = k as f64 * h;
        // The other half of the exchange: the car's outputs to the controller's inputs.
        let (s, sensors) = car.get(&car_sensors);
        assert_eq!(s, OK);
        assert_eq!(ctrl.set(&ctrl_sensors, &sensors), OK, "sensors at step {k}");
        held.push(c1);
        assert_eq!(car.step(t, h), OK, "car step {k}");
        assert_eq!(
            ctrl.step(t, h),
            OK,
            "controller step {k}: {:?}",
            ctrl.errors()
        );
        // Read before the exchange, as the core records: damper_force with the c1 of the step.
        rows.push(outputs(&car));
        c1 = exchange();
    }
    (rows, held)
}

fn options(h: f64) -> RunOptions {
    RunOptions {
        t_end: T_END,
        dt: h,
        solver: SolverKind::Exact,
    }
}

fn core_run(damper: DamperControl, h: f64) -> Trajectory {
    let model = ChangingStiffnessModel::new(ChangingStiffnessParams::default());
    simulate(&model, &Step::default(), &options(h), damper, None).unwrap()
}

/// The core's loop with the master's one-step delay, built from the core alone: a callback
/// around the core's controller that holds over step k the coefficient of the outputs at
/// t_{k−1} (over step 0 the demand at rest, the FMU's initial c1).
fn delayed_core(case: &Case, h: f64) -> Trajectory {
    let mut c = case.core.clone();
    let mut held = c.update(0.0, &Sensors::default()).unwrap();
    let mut probed = false;
    let callback = move |_t: f64, out: &Outputs| {
        // The core first asks once at rest, before the run (its t = 0 sample reports it).
        if !probed {
            probed = true;
            return held;
        }
        let now = held;
        held = c.update(h, &Sensors::from_outputs(out)).unwrap();
        now
    };
    core_run(DamperControl::Callback(Box::new(callback)), h)
}

/// (i) The closed loop of the two FMUs is the core's loop with a one-step delay, to rounding,
/// for every law (bounds, rate limits and gains other than the defaults).
#[test]
fn the_fmu_loop_is_the_cores_loop_with_a_one_step_delay() {
    let api = Fmi2::load();
    for case in cases() {
        let (rows, held) = co_simulate(&api, &case, 1e-3);
        let reference = delayed_core(&case, 1e-3);
        // The coefficient the car held over each step is the reference's, bit for bit.
        // (The trajectory's damper[k + 1] is the coefficient held over step k.)
        assert_eq!(held, reference.damper[1..], "law {}", case.law);
        let (e, name) = worst(&rows, &reference.outputs);
        eprintln!("law {}: worst {e:e} ({name})", case.law);
        // Measured 0 for every law: both loops step the core's solver and controller. The bound
        // leaves room for a different order of the same operations (1e-16 per step).
        assert!(
            e <= 1e-12,
            "law {}: {name} off by {e:e} of its peak",
            case.law
        );
        // The laws really act: the coefficient moves.
        let (lo, hi) = held
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &c| (a.min(c), b.max(c)));
        assert!(hi - lo > 100.0, "law {}: c1 only in [{lo}, {hi}]", case.law);
    }
}

/// Peak |a − b| over the run and the peak of b, for output `name`.
fn error_of(rows: &[Vec<f64>], core: &[Outputs], name: &str) -> (f64, f64) {
    let i = OUTPUTS.iter().position(|n| *n == name).unwrap();
    rows.iter()
        .zip(core)
        .fold((0.0f64, 0.0f64), |(e, p), (a, b)| {
            let b = b.values()[i];
            (e.max((a[i] - b).abs()), p.max(b.abs()))
        })
}

/// B(h) of the module docs from the undelayed run.
fn delay_bound(run: &Trajectory, h: f64) -> f64 {
    let m1 = ChangingStiffnessParams::default().m1;
    let sum: f64 = (1..run.damper.len() - 1)
        .map(|k| {
            let v = Sensors::from_outputs(&run.outputs[k]).damper_velocity;
            (run.damper[k] - run.damper[k - 1]).abs() * v.abs()
        })
        .sum();
    h * sum / m1
}

/// (ii) Against the core's undelayed loop: the body-velocity error is under the one-step-delay
/// bound B(h) at h = 1 ms and 0.5 ms, and shrinks with h as B does.
#[test]
fn the_fmu_loop_is_within_the_one_step_delay_bound_of_the_undelayed_core() {
    let api = Fmi2::load();
    for case in cases() {
        let (mut errors, mut bounds) = (Vec::new(), Vec::new());
        for h in [1e-3, 5e-4] {
            let (rows, _) = co_simulate(&api, &case, h);
            let core = core_run(DamperControl::Controller(case.core.clone()), h);
            let bound = delay_bound(&core, h);
            let (e, peak) = error_of(&rows, &core.outputs, "z_dot");
            let (ez, pz) = error_of(&rows, &core.outputs, "z");
            eprintln!(
                "law {} h = {h:e}: |dz_dot| {e:.3e} m/s ({:.2e} of peak), bound {bound:.3e}; |dz| {ez:.3e} m ({:.2e} of peak)",
                case.law,
                e / peak,
                ez / pz
            );
            assert!(
                e <= bound,
                "law {} h = {h}: {e:e} above the bound {bound:e}",
                case.law
            );
            errors.push(e);
            bounds.push(bound);
        }
        let ratio = errors[1] / errors[0];
        eprintln!(
            "law {}: error ratio {ratio:.3}, bound ratio {:.3}",
            case.law,
            bounds[1] / bounds[0]
        );
        assert!(
            ratio <= 0.7,
            "law {}: error ratio {ratio} for half the step (O(h): 0.5 or less)",
            case.law
        );
    }
}

/// The law's index is the core's `Law::name` order; `law` is an Integer (fmi2SetReal refuses
/// it, fmi2GetInteger reads it back).
#[test]
fn law_is_an_integer_in_the_cores_order() {
    for (i, case) in cases().iter().enumerate() {
        assert_eq!(
            suspension::control::LawKind::ALL[case.law as usize].name(),
            case.core.law().name(),
            "case {i}"
        );
    }
    let api = Fmi2::load();
    let f = controller(&api);
    assert_eq!(get_int(&f, &[VR_LAW]).0, ERR, "not before initialisation");
    f.init();
    assert_eq!(get_int(&f, &[VR_LAW]), (OK, vec![1]), "default skyhook");
    assert_eq!(f.set(&[VR_LAW], &[2.0]), ERR);
    f.assert_error("is an Integer");
    assert_eq!(f.get(&[VR_LAW]).0, ERR);
    assert_eq!(get_int(&f, &[VR_C1]).0, ERR);
    f.assert_error("is a Real");
    // Model Exchange is not offered.
    let logs = common::Logs::default();
    let cb = common::callbacks(&logs);
    let guid = std::ffi::CString::new(suspension_fmu::guids().3.as_str()).unwrap();
    let c = unsafe {
        (api.fmi2Instantiate)(
            c"me".as_ptr(),
            suspension_fmu::fmi2::FMI2_MODEL_EXCHANGE,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert!(logs.any("Co-Simulation only"));
}

/// Each refused value returns fmi2Error and leaves the instance byte for byte as it was.
fn refused(f: &Fmu, what: &str, status: Fmi2Status, before: &[u8]) {
    assert_eq!(status, ERR, "{what} was accepted");
    assert!(!f.errors().is_empty(), "{what}: no error logged");
    assert_eq!(f.serialize(), before, "{what} changed the instance");
}

/// fmi2SetReal of each of `values` to `name` is refused and changes nothing.
fn refuses_each(f: &Fmu, name: &str, values: &[f64]) {
    for &v in values {
        let before = f.serialize();
        refused(
            f,
            &format!("{name} = {v}"),
            f.set(&[vr(name)], &[v]),
            &before,
        );
    }
}

#[test]
fn bad_parameters_and_inputs_are_refused_and_change_nothing() {
    let api = Fmi2::load();
    let f = controller(&api);
    assert_eq!(f.setup(0.0, None), OK);
    assert_eq!(f.enter(), OK);
    let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e308, -1.0];
    for name in [
        "c_sky",
        "c_gnd",
        "gain",
        "alpha",
        "c1_min",
        "c1_max",
        "rate_limit",
    ] {
        refuses_each(&f, name, &bad);
    }
    let before = f.serialize();
    refused(&f, "alpha = 1.5", f.set(&[vr("alpha")], &[1.5]), &before);
    // c1_min above c1_max: the core's with_bounds refuses it.
    refused(
        &f,
        "c1_min > c1_max",
        f.set(&[vr("c1_min")], &[3000.0]),
        &before,
    );
    for law in [-1, 5, i32::MAX, i32::MIN] {
        refused(
            &f,
            &format!("law = {law}"),
            set_int(&f, &[VR_LAW], &[law]),
            &before,
        );
    }
    assert_eq!(f.exit(), OK);
    // canInterpolateInputs="false": input derivatives are refused, nothing changes.
    let before = f.serialize();
    refused(
        &f,
        "input derivative",
        f.der(&[vr("z_dot")], &[1.0]),
        &before,
    );
    assert_eq!(f.step(0.0, 1e-3), OK);
    for name in SENSORS {
        // Any finite acceleration is a reading; a velocity is at most 1e4 m/s.
        let bad: &[f64] = if name == "z_ddot" {
            &bad[..3]
        } else {
            &bad[..4]
        };
        refuses_each(&f, name, bad);
    }
    // A damper velocity z1_dot − y_dot beyond the core's 1e4 m/s, from two readings in range.
    assert_eq!(f.set(&[vr("y_dot")], &[-6e3]), OK);
    let before = f.serialize();
    refused(
        &f,
        "z1_dot − y_dot = 1.2e4",
        f.set(&[vr("z1_dot")], &[6e3]),
        &before,
    );
    // Outputs, parameters after initialisation, huge, zero and negative steps.
    refused(&f, "set c1", f.set(&[VR_C1], &[500.0]), &before);
    refused(
        &f,
        "c_sky after init",
        f.set(&[vr("c_sky")], &[100.0]),
        &before,
    );
    refused(&f, "law after init", set_int(&f, &[VR_LAW], &[0]), &before);
    for h in [0.0, -1e-3, 1e308, f64::NAN, f64::INFINITY] {
        refused(&f, &format!("step {h}"), f.step(1e-3, h), &before);
    }
}

/// The rate limit's memory (the last c1) is FMU state: restored, the run goes on bit for bit.
#[test]
fn the_state_round_trip_keeps_the_rate_limit_memory() {
    let api = Fmi2::load();
    let case = &cases()[0];
    let (_, held) = co_simulate(&api, case, 1e-3);
    // Replay the recorded loop on one controller, saving after step 100, going on to 200,
    // restoring and redoing 100..200.
    let car = Fmu::quarter_car(&api);
    let ctrl = controller(&api);
    for &(name, value) in &case.params {
        assert_eq!(ctrl.set(&[vr(name)], &[value]), OK);
    }
    car.init();
    ctrl.init();
    assert_eq!(car.set(&[car_vr("x")], &[0.01]), OK);
    let car_sensors: Vec<u32> = SENSORS.iter().map(|n| car_vr(n)).collect();
    let ctrl_sensors: Vec<u32> = SENSORS.iter().map(|n| vr(n)).collect();
    let run = |from: usize, to: usize| -> Vec<f64> {
        let mut got = Vec::new();
        for k in from..to {
            let (_, c1) = ctrl.get(&[VR_C1]);
            assert_eq!(car.set(&[car_vr("c1")], &c1), OK);
            let (_, s) = car.get(&car_sensors);
            assert_eq!(ctrl.set(&ctrl_sensors, &s), OK);
            got.push(c1[0]);
            assert_eq!(car.step(k as f64 * 1e-3, 1e-3), OK);
            assert_eq!(ctrl.step(k as f64 * 1e-3, 1e-3), OK);
        }
        got
    };
    assert_eq!(run(0, 100), held[..100]);
    let (car_state, ctrl_state) = (car.serialize(), ctrl.serialize());
    let first = run(100, 200);
    assert_eq!(first, held[100..200]);
    assert_eq!(car.restore(&car_state), OK);
    assert_eq!(ctrl.restore(&ctrl_state), OK);
    assert_eq!(run(100, 200), first, "replayed after restoring");
    // A forged c1 outside the bounds is refused (the state's last number; checksum redone by
    // the fuzzer's forgeries, here the checksum check refuses it first).
    let mut forged = ctrl_state.clone();
    let n = forged.len();
    forged[n - 20] ^= 0x40;
    assert_eq!(ctrl.restore(&forged), ERR);
}

/// The law table is the core's: `law` = i is `LawKind::ALL[i]` with exactly that kind's
/// parameters taken from the FMU parameters of their names (`LawKind::parameters`), and the
/// description's numbers (bounds' starts, `law`'s range) are the core's constants, not copies
/// typed into the text.
#[test]
fn the_law_table_and_the_bounds_are_the_cores() {
    use suspension::control::{ControllerSpec, LawKind, C1_MAX, C1_MIN};
    use suspension_fmu::controller::{spec_of, INFO};
    let mut values: Vec<f64> = VARIABLES.iter().map(|v| v.start.unwrap_or(0.0)).collect();
    for (i, &kind) in LawKind::ALL.iter().enumerate() {
        values[VR_LAW as usize] = i as f64;
        for (k, name) in ["c_sky", "c_gnd", "gain", "alpha"].iter().enumerate() {
            // Distinct numbers per parameter, so a swapped one shows.
            let v = if *name == "alpha" {
                0.25
            } else {
                1000.0 + k as f64
            };
            values[INFO.vr(name).unwrap() as usize] = v;
        }
        let spec = spec_of(&values).unwrap();
        let mut want = ControllerSpec::new(kind);
        want.c_sky = kind.parameters().contains(&"c_sky").then_some(1000.0);
        want.c_gnd = kind.parameters().contains(&"c_gnd").then_some(1001.0);
        want.gain = kind.parameters().contains(&"gain").then_some(1002.0);
        want.alpha = kind.parameters().contains(&"alpha").then_some(0.25);
        want.c1_min = Some(C1_MIN);
        want.c1_max = Some(C1_MAX);
        assert_eq!(spec, want, "law {i}");
        assert!(spec.build().is_ok(), "law {i}");
    }
    values[VR_LAW as usize] = LawKind::ALL.len() as f64;
    assert!(spec_of(&values).is_err());
    let law = &VARIABLES[VR_LAW as usize];
    assert_eq!(law.bounds(), Some((0.0, (LawKind::ALL.len() - 1) as f64)));
    for (i, kind) in LawKind::ALL.iter().enumerate() {
        assert!(
            law.description.contains(&format!("{i} {}", kind.name())),
            "{i} {kind}"
        );
    }
    // The bounds' numbers come from the core (start values); the text names no number.
    let xml = INFO.model_description();
    for (name, c) in [("c1_min", C1_MIN), ("c1_max", C1_MAX)] {
        let v = &VARIABLES[INFO.vr(name).unwrap() as usize];
        assert_eq!(v.start, Some(c));
        assert!(
            !v.description.contains("330") && !v.description.contains("2239"),
            "{name}"
        );
    }
    assert!(xml.contains(&format!(
        "start=\"{}\"",
        suspension_fmu::variables::fmt_number(C1_MAX)
    )));
}
