//! Through the FMI 2.0 C ABI, for the survivors of cargo-mutants on `fmu/src/instance.rs`
//! beyond its Model Exchange, Integer and setter functions (see docs/mutants-fmu.md): the
//! state machine's masks (every masked function in every mode this FMU reaches, in both
//! interfaces, the refusal naming the mode) and fmi2DoStep's refusal messages (the check that
//! failed first: the stop time for a step on time, the end time leaving the time domain).
//!
//! Reference: the allowed modes are typed here from the FMI 2.0 standard's state tables
//! (sections 3.2.3, Model Exchange, and 4.2.4, Co-Simulation), not read from `mask`.

mod common;

use common::{Fmi2, Fmu, ERR, OK};
use std::ffi::c_int;
use suspension_fmu::fmi2::{Fmi2Status, FMI2_LAST_SUCCESSFUL_TIME};

/// The modes a passive-car instance reaches (StepFailed, StepInProgress and StepCanceled never:
/// its steps are synchronous and a failing step is refused).
#[derive(Debug, Clone, Copy, PartialEq)]
enum M {
    Instantiated,
    Initialization,
    StepComplete,
    Event,
    ContinuousTime,
    Terminated,
}
use M::*;

/// The mode as the FMU's messages name it (the standard's state names, capitalised).
fn name(m: M) -> &'static str {
    match m {
        Instantiated => "Instantiated",
        Initialization => "InitializationMode",
        StepComplete => "StepComplete",
        Event => "EventMode",
        ContinuousTime => "ContinuousTimeMode",
        Terminated => "Terminated",
    }
}

const CS_MODES: [M; 4] = [Instantiated, Initialization, StepComplete, Terminated];
const ME_MODES: [M; 5] = [
    Instantiated,
    Initialization,
    Event,
    ContinuousTime,
    Terminated,
];

/// The passive car's 4 continuous states (z, z_dot, y, y_dot_shifted).
const N: usize = 4;

/// A fresh passive car of the interface (`cs`) brought to mode `m`.
fn at(api: &Fmi2, cs: bool, m: M) -> Fmu<'_> {
    let guid = &suspension_fmu::guids().2;
    let f = if cs {
        Fmu::new(api, guid, "cs")
    } else {
        Fmu::model_exchange(api, guid, "me")
    };
    match m {
        Instantiated => {}
        Initialization => {
            assert_eq!(f.setup(0.0, None), OK);
            assert_eq!(f.enter(), OK);
        }
        StepComplete | Event => f.init(),
        ContinuousTime => f.init_me(),
        Terminated => {
            if cs {
                f.init()
            } else {
                f.init_me()
            }
            // SAFETY: a live instance.
            assert_eq!(unsafe { (api.fmi2Terminate)(f.c) }, OK);
        }
    }
    f
}

type Call = fn(&Fmu) -> Fmi2Status;

/// One function: its name, a call with valid arguments, the modes the standard allows it in
/// for Co-Simulation and Model Exchange (`None`: not a function of that interface).
struct Row {
    name: &'static str,
    call: Call,
    cs: Option<&'static [M]>,
    me: Option<&'static [M]>,
}

const ALL_CS: &[M] = &CS_MODES;
const ALL_ME: &[M] = &ME_MODES;

// SAFETY (every call below): a live instance, in-bounds buffers of the lengths passed.
fn table() -> Vec<Row> {
    vec![
        Row {
            name: "fmi2SetDebugLogging",
            call: |f| unsafe { (f.api.fmi2SetDebugLogging)(f.c, 0, 0, std::ptr::null()) },
            cs: Some(ALL_CS),
            me: Some(ALL_ME),
        },
        Row {
            name: "fmi2SetupExperiment",
            call: |f| f.setup(0.0, None),
            cs: Some(&[Instantiated]),
            me: Some(&[Instantiated]),
        },
        Row {
            name: "fmi2EnterInitializationMode",
            call: |f| f.enter(),
            cs: Some(&[Instantiated]),
            me: Some(&[Instantiated]),
        },
        Row {
            name: "fmi2ExitInitializationMode",
            call: |f| f.exit(),
            cs: Some(&[Initialization]),
            me: Some(&[Initialization]),
        },
        Row {
            name: "fmi2Terminate",
            call: |f| unsafe { (f.api.fmi2Terminate)(f.c) },
            cs: Some(&[StepComplete]),
            me: Some(&[Event, ContinuousTime]),
        },
        Row {
            name: "fmi2Reset",
            call: |f| unsafe { (f.api.fmi2Reset)(f.c) },
            cs: Some(ALL_CS),
            me: Some(ALL_ME),
        },
        Row {
            name: "fmi2GetReal",
            call: |f| f.get(&[1]).0,
            cs: Some(&[Initialization, StepComplete, Terminated]),
            me: Some(&[Initialization, Event, ContinuousTime, Terminated]),
        },
        Row {
            name: "fmi2SetReal",
            call: |f| f.set(&[0], &[0.0]),
            cs: Some(&[Instantiated, Initialization, StepComplete]),
            me: Some(&[Instantiated, Initialization, Event, ContinuousTime]),
        },
        Row {
            name: "fmi2GetFMUstate",
            call: |f| unsafe {
                let mut st = std::ptr::null_mut();
                let s = (f.api.fmi2GetFMUstate)(f.c, &mut st);
                if !st.is_null() {
                    (f.api.fmi2FreeFMUstate)(f.c, &mut st);
                }
                s
            },
            cs: Some(ALL_CS),
            me: Some(ALL_ME),
        },
        Row {
            name: "fmi2GetDirectionalDerivative",
            call: |f| f.directional(&[1], &[0], &[1.0]).0,
            cs: Some(&[Initialization, StepComplete, Terminated]),
            me: Some(&[Initialization, Event, ContinuousTime, Terminated]),
        },
        Row {
            name: "fmi2SetRealInputDerivatives",
            call: |f| f.der(&[0], &[0.0]),
            cs: Some(&[Instantiated, Initialization, StepComplete]),
            me: None,
        },
        Row {
            name: "fmi2GetRealOutputDerivatives",
            call: |f| unsafe {
                let mut v = [f64::NAN];
                (f.api.fmi2GetRealOutputDerivatives)(
                    f.c,
                    [1].as_ptr(),
                    1,
                    [1].as_ptr(),
                    v.as_mut_ptr(),
                )
            },
            cs: Some(&[StepComplete, Terminated]),
            me: None,
        },
        Row {
            name: "fmi2DoStep",
            call: |f| f.step(0.0, 1e-3),
            cs: Some(&[StepComplete]),
            me: None,
        },
        Row {
            name: "fmi2CancelStep",
            call: |f| unsafe { (f.api.fmi2CancelStep)(f.c) },
            cs: Some(&[]),
            me: None,
        },
        Row {
            name: "fmi2GetRealStatus",
            call: |f| unsafe {
                let mut v = f64::NAN;
                (f.api.fmi2GetRealStatus)(f.c, FMI2_LAST_SUCCESSFUL_TIME, &mut v)
            },
            cs: Some(&[StepComplete, Terminated]),
            me: None,
        },
        Row {
            name: "fmi2EnterEventMode",
            call: |f| unsafe { (f.api.fmi2EnterEventMode)(f.c) },
            cs: None,
            me: Some(&[Event, ContinuousTime]),
        },
        Row {
            name: "fmi2NewDiscreteStates",
            call: |f| unsafe {
                let mut info = suspension_fmu::fmi2::Fmi2EventInfo::default();
                (f.api.fmi2NewDiscreteStates)(f.c, &mut info)
            },
            cs: None,
            me: Some(&[Event]),
        },
        Row {
            name: "fmi2EnterContinuousTimeMode",
            call: |f| unsafe { (f.api.fmi2EnterContinuousTimeMode)(f.c) },
            cs: None,
            me: Some(&[Event]),
        },
        Row {
            name: "fmi2CompletedIntegratorStep",
            call: |f| unsafe {
                let (mut a, mut b): (c_int, c_int) = (0, 0);
                (f.api.fmi2CompletedIntegratorStep)(f.c, 1, &mut a, &mut b)
            },
            cs: None,
            me: Some(&[ContinuousTime]),
        },
        Row {
            name: "fmi2SetTime",
            call: |f| f.set_time(0.0),
            cs: None,
            me: Some(&[Event, ContinuousTime]),
        },
        Row {
            name: "fmi2SetContinuousStates",
            call: |f| f.set_states(&[0.0; N]),
            cs: None,
            me: Some(&[ContinuousTime]),
        },
        Row {
            name: "fmi2GetContinuousStates",
            call: |f| f.states(N).0,
            cs: None,
            me: Some(&[Initialization, Event, ContinuousTime, Terminated]),
        },
        Row {
            name: "fmi2GetEventIndicators",
            call: |f| unsafe { (f.api.fmi2GetEventIndicators)(f.c, [0.0f64; 1].as_mut_ptr(), 0) },
            cs: None,
            me: Some(&[Initialization, Event, ContinuousTime, Terminated]),
        },
        Row {
            name: "fmi2GetDerivatives",
            call: |f| f.derivatives(N).0,
            cs: None,
            me: Some(&[Event, ContinuousTime, Terminated]),
        },
        Row {
            name: "fmi2GetNominalsOfContinuousStates",
            call: |f| unsafe {
                let mut v = [f64::NAN; N];
                (f.api.fmi2GetNominalsOfContinuousStates)(f.c, v.as_mut_ptr(), N)
            },
            cs: None,
            me: Some(&[Instantiated, Event, ContinuousTime, Terminated]),
        },
    ]
}

/// Every masked function in every reachable mode of both interfaces, each on a fresh
/// instance (25 functions × 9 modes = 225 calls). Allowed by the standard: not refused by the
/// state machine (no "Illegal call sequence" or "not a function of" logged; the body may still
/// refuse, e.g. a directional derivative of a Co-Simulation instance). Not allowed: fmi2Error
/// with "Illegal call sequence" (or, for the other interface's functions, "not a function of
/// the … interface") and the serialized state byte for byte as before. Exact: no tolerance.
#[test]
fn every_fmi2_function_is_refused_exactly_outside_its_modes() {
    let api = Fmi2::load();
    let mut wrong = Vec::new();
    for row in table() {
        for (cs, modes, allowed) in [
            (true, &CS_MODES[..], row.cs),
            (false, &ME_MODES[..], row.me),
        ] {
            for &m in modes {
                let f = at(&api, cs, m);
                f.logs.take();
                let before = f.serialize();
                let s = (row.call)(&f);
                let errors = f.errors();
                let machine = |needle: &str| errors.iter().any(|e| e.contains(needle));
                let what = format!(
                    "{} in {} {m:?}: {s:?} {errors:?}",
                    row.name,
                    if cs { "CS" } else { "ME" }
                );
                let ok = match allowed {
                    Some(a) if a.contains(&m) => {
                        !machine("Illegal call sequence") && !machine("not a function of")
                    }
                    Some(_) => {
                        s == ERR
                            && machine(&format!(
                                "{}: Illegal call sequence (instance is in {})",
                                row.name,
                                name(m)
                            ))
                            && f.serialize() == before
                    }
                    None => s == ERR && machine("not a function of") && f.serialize() == before,
                };
                if !ok {
                    wrong.push(what);
                }
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "{} wrong:\n{}",
        wrong.len(),
        wrong.join("\n")
    );
}

/// `t` with an FMU time of `now`: a step from it refused, the message naming the check that
/// failed first, and the instance unchanged.
fn assert_step_refused_with(f: &Fmu, t: f64, h: f64, says: &str, not: &str) {
    let before = f.serialize();
    f.logs.take();
    assert_eq!(f.step(t, h), ERR);
    let e = f.errors();
    assert!(
        e.iter().any(|m| m.contains(says)) && !e.iter().any(|m| m.contains(not)),
        "step ({t}, {h}): expected `{says}`, not `{not}`: {e:?}"
    );
    assert_eq!(f.serialize(), before, "a refused step changed the instance");
}

/// A step on time (exactly, or exactly the tolerance 1e-9·max(1, |time|) off) that would pass
/// stopTime is refused for the stop time, not as off time: at time 0 (t = 1e-9) and after a
/// step to 0.5 (t = 0.5, where |t − time| is 0 and |t + time|, t / time are not). Exact.
#[test]
fn a_step_on_time_past_the_stop_time_is_refused_for_the_stop_time() {
    use suspension_fmu::instance::time_tolerance;
    let api = Fmi2::load();
    let f = Fmu::shock(&api);
    assert_eq!(f.setup(0.0, Some(1.0)), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.exit(), OK);
    let off = "does not match the FMU's time";
    assert_step_refused_with(
        &f,
        time_tolerance(0.0),
        2.0,
        "a step to 2.000000001 would pass stopTime 1",
        off,
    );
    assert_eq!(f.step(0.0, 0.5), OK, "{:?}", f.errors());
    assert_step_refused_with(&f, 0.5, 1.0, "a step to 1.5 would pass stopTime 1", off);
}

/// Without a stop time, a step whose end t + h leaves the time domain [−1e9, 1e9] s is
/// refused with that end time: from 1e9 − 1 by 5 s the end is 1000000004 (exact in f64).
#[test]
fn a_step_leaving_the_time_domain_is_refused_with_its_end_time() {
    let api = Fmi2::load();
    let f = Fmu::shock(&api);
    let t = 1e9 - 1.0;
    assert_eq!(f.setup(t, None), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.exit(), OK);
    assert_step_refused_with(
        &f,
        t,
        5.0,
        "the step's end time 1000000004 is outside [-1e9, 1e9] s",
        "the step is refused",
    );
}
