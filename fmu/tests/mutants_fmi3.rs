//! Through the FMI 3.0 C ABI, for the survivors of cargo-mutants on the state masks of
//! `fmu/src/fmi3/mod.rs` (see docs/mutants-fmu.md): every masked FMI 3.0 function called in
//! every mode this FMU reaches, in both interfaces. Where the standard allows the call it is
//! not refused by the state machine (fmi3OK, or for what the FMU does not provide the body's own
//! error, not "Illegal call sequence"); where it does not, fmi3Error with "Illegal call
//! sequence" (or "not a function of the … interface" for the other interface's functions) and
//! the instance unchanged, serialized state compared byte for byte.
//!
//! Reference: the table below, typed from the FMI 3.0 standard's state machines (sections 3.2
//! and 4.2; Co-Simulation without Event Mode, as the description declares), not from the masks
//! it checks.

mod common;

use common::fmi3::{Fmi3, Fmu3, ERR3, OK3};
use fmi_types::fmi3::Fmi3Status;
use suspension_fmu::fmi3::TIME_VR;

/// The modes this FMU reaches through the FMI 3.0 functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum M {
    Instantiated,
    Initialization,
    /// Co-Simulation's Step Mode.
    Step,
    Event,
    ContinuousTime,
    Terminated,
}
use M::*;

const CS_MODES: [M; 4] = [Instantiated, Initialization, Step, Terminated];
const ME_MODES: [M; 5] = [
    Instantiated,
    Initialization,
    Event,
    ContinuousTime,
    Terminated,
];
const ALL: &[M] = &[
    Instantiated,
    Initialization,
    Step,
    Event,
    ContinuousTime,
    Terminated,
];

/// The shock (2 continuous states) in `mode` of the interface `me`.
fn in_mode<'a>(api: &'a Fmi3, token: &str, me: bool, mode: M) -> Fmu3<'a> {
    let f = Fmu3::new(api, token, me);
    // SAFETY: a live instance throughout.
    unsafe {
        match mode {
            Instantiated => {}
            Initialization => assert_eq!(f.enter(0.0, None), OK3),
            Step | Event => {
                assert_eq!(f.enter(0.0, None), OK3);
                assert_eq!(f.exit(), OK3);
            }
            ContinuousTime => f.init(),
            Terminated => {
                assert_eq!(f.enter(0.0, None), OK3);
                assert_eq!(f.exit(), OK3);
                assert_eq!((api.fmi3Terminate)(f.c), OK3);
            }
        }
    }
    f
}

/// One masked function: its name, the modes the standard allows it in for Co-Simulation and
/// for Model Exchange, whether its body refuses it anyway (not provided), and the call.
struct Case {
    name: &'static str,
    cs: &'static [M],
    me: &'static [M],
    not_provided: bool,
    call: fn(&Fmu3) -> Fmi3Status,
}

const NONE: &[M] = &[];
const GET_MODES: &[M] = &[Initialization, Step, Event, ContinuousTime, Terminated];

fn cases() -> Vec<Case> {
    // SAFETY (every call below): a live instance; arrays and out pointers of the stated lengths.
    vec![
        Case {
            name: "fmi3SetDebugLogging",
            cs: ALL,
            me: ALL,
            not_provided: false,
            call: |f| unsafe { (f.api.fmi3SetDebugLogging)(f.c, true, 0, std::ptr::null()) },
        },
        Case {
            name: "fmi3EnterInitializationMode",
            cs: &[Instantiated],
            me: &[Instantiated],
            not_provided: false,
            call: |f| f.enter(0.0, None),
        },
        Case {
            name: "fmi3ExitInitializationMode",
            cs: &[Initialization],
            me: &[Initialization],
            not_provided: false,
            call: |f| f.exit(),
        },
        Case {
            name: "fmi3EnterEventMode",
            cs: NONE,
            me: &[ContinuousTime],
            not_provided: false,
            call: |f| unsafe { (f.api.fmi3EnterEventMode)(f.c) },
        },
        Case {
            name: "fmi3Terminate",
            cs: &[Step],
            me: &[Event, ContinuousTime],
            not_provided: false,
            call: |f| unsafe { (f.api.fmi3Terminate)(f.c) },
        },
        Case {
            name: "fmi3Reset",
            cs: ALL,
            me: ALL,
            not_provided: false,
            call: |f| unsafe { (f.api.fmi3Reset)(f.c) },
        },
        Case {
            name: "fmi3GetFloat64",
            cs: GET_MODES,
            me: GET_MODES,
            not_provided: false,
            call: |f| f.get(&[TIME_VR]).0,
        },
        Case {
            name: "fmi3SetFloat64",
            cs: &[Instantiated, Initialization, Step],
            me: &[Instantiated, Initialization, Event, ContinuousTime],
            not_provided: false,
            call: |f| f.set(&[], &[]),
        },
        Case {
            name: "fmi3GetFMUState",
            cs: ALL,
            me: ALL,
            not_provided: false,
            call: |f| unsafe {
                let mut s = std::ptr::null_mut();
                let r = (f.api.fmi3GetFMUState)(f.c, &mut s);
                if r == OK3 {
                    assert_eq!((f.api.fmi3FreeFMUState)(f.c, &mut s), OK3);
                }
                r
            },
        },
        Case {
            name: "fmi3EnterConfigurationMode",
            cs: &[Instantiated, Step],
            me: &[Instantiated],
            not_provided: true,
            call: |f| unsafe { (f.api.fmi3EnterConfigurationMode)(f.c) },
        },
        Case {
            name: "fmi3ActivateModelPartition",
            cs: ALL,
            me: ALL,
            not_provided: true,
            call: |f| unsafe { (f.api.fmi3ActivateModelPartition)(f.c, 0, 0.0) },
        },
        Case {
            name: "fmi3GetNumberOfVariableDependencies",
            cs: GET_MODES,
            me: GET_MODES,
            not_provided: true,
            call: |f| unsafe {
                let mut n = 0usize;
                (f.api.fmi3GetNumberOfVariableDependencies)(f.c, 0, &mut n)
            },
        },
        Case {
            name: "fmi3EvaluateDiscreteStates",
            cs: NONE,
            me: &[Event, ContinuousTime],
            not_provided: false,
            call: |f| unsafe { (f.api.fmi3EvaluateDiscreteStates)(f.c) },
        },
        Case {
            name: "fmi3GetNominalsOfContinuousStates",
            cs: NONE,
            me: &[Instantiated, Event, ContinuousTime, Terminated],
            not_provided: false,
            call: |f| unsafe {
                let mut x = [f64::NAN; 2];
                (f.api.fmi3GetNominalsOfContinuousStates)(f.c, x.as_mut_ptr(), 2)
            },
        },
        Case {
            name: "fmi3GetNumberOfContinuousStates",
            cs: NONE,
            me: ALL,
            not_provided: false,
            call: |f| unsafe {
                let mut n = 9usize;
                let r = (f.api.fmi3GetNumberOfContinuousStates)(f.c, &mut n);
                if r == OK3 {
                    assert_eq!(n, 2);
                }
                r
            },
        },
        Case {
            // Only after Event Mode, which Co-Simulation does not use here: never reached.
            name: "fmi3EnterStepMode",
            cs: NONE,
            me: NONE,
            not_provided: false,
            call: |f| unsafe { (f.api.fmi3EnterStepMode)(f.c) },
        },
        Case {
            name: "fmi3DoStep",
            cs: &[Step],
            me: NONE,
            not_provided: false,
            call: |f| f.step(0.0, 1e-3).0,
        },
        Case {
            name: "fmi3GetOutputDerivatives",
            cs: &[Step, Terminated],
            me: NONE,
            not_provided: true,
            call: |f| unsafe {
                let mut v = [f64::NAN];
                (f.api.fmi3GetOutputDerivatives)(
                    f.c,
                    [0u32].as_ptr(),
                    1,
                    [1].as_ptr(),
                    v.as_mut_ptr(),
                    1,
                )
            },
        },
    ]
}

/// Every case in every mode of both interfaces (the shock; the masks do not depend on the
/// model). A refusal by the state machine is fmi3Error with the standard's reason and leaves
/// the serialized state as it was; an allowed call is not refused by it.
#[test]
fn every_fmi3_function_is_refused_exactly_outside_its_modes() {
    let api = Fmi3::load();
    let token = suspension_fmu::fmi3::tokens()[1].clone();
    let mut checked = 0;
    for case in cases() {
        for me in [false, true] {
            let (modes, allowed): (&[M], &[M]) = if me {
                (&ME_MODES, case.me)
            } else {
                (&CS_MODES, case.cs)
            };
            // Whether the function belongs to this interface (Enter Step Mode is Co-Simulation's,
            // though allowed in no mode it reaches).
            let of_interface = !(if me { case.me } else { case.cs }).is_empty()
                || (case.name == "fmi3EnterStepMode" && !me);
            for &mode in modes {
                let f = in_mode(&api, &token, me, mode);
                let before = f.serialize();
                f.logs.take();
                let status = (case.call)(&f);
                let errors = f.errors();
                let what = format!(
                    "{} in {mode:?} (ME: {me}): {status:?} {errors:?}",
                    case.name
                );
                let refused_by_mask = errors.iter().any(|e| {
                    e.contains("Illegal call sequence") || e.contains("not a function of the")
                });
                if allowed.contains(&mode) {
                    assert!(!refused_by_mask, "allowed but refused: {what}");
                    let expected = if case.not_provided { ERR3 } else { OK3 };
                    assert_eq!(status, expected, "{what}");
                } else {
                    assert_eq!(status, ERR3, "{what}");
                    let reason = if of_interface {
                        "Illegal call sequence"
                    } else {
                        "not a function of the"
                    };
                    assert!(
                        errors.iter().any(|e| e.contains(reason)),
                        "expected {reason:?}: {what}"
                    );
                    assert!(
                        f.serialize() == before,
                        "a refused call changed the state: {what}"
                    );
                }
                checked += 1;
            }
        }
    }
    // 18 cases × (4 + 5) modes.
    assert_eq!(checked, 18 * 9);
}

/// An element of the damper table other than the first is not an FMI 3.0 variable: fmi3Get- and
/// fmi3SetFloat64 refuse its value reference, even with nValues the array's 16, by name, and
/// the instance is unchanged (serialized state). The array's own value reference reads 16.
#[test]
fn an_inner_element_of_an_array_is_not_a_value_reference() {
    use suspension_fmu::quarter_car::{TABLE_POINTS, VR_DAMPER_VELOCITY_1};
    let api = Fmi3::load();
    let f = Fmu3::new(&api, &suspension_fmu::fmi3::tokens()[0], false);
    f.init();
    let (s, v) = f.get_n(&[VR_DAMPER_VELOCITY_1], TABLE_POINTS);
    assert_eq!(s, OK3, "{:?}", f.errors());
    let before = f.serialize();
    for inner in [VR_DAMPER_VELOCITY_1 + 1, VR_DAMPER_VELOCITY_1 + 15] {
        let (s, _) = f.get_n(&[inner], TABLE_POINTS);
        assert_eq!(s, ERR3, "get of element vr {inner}");
        f.assert_error(&format!("unknown value reference {inner}"));
        // SAFETY: arrays of the stated lengths.
        let s = unsafe { (api.fmi3SetFloat64)(f.c, [inner].as_ptr(), 1, v.as_ptr(), v.len()) };
        assert_eq!(s, ERR3, "set of element vr {inner}");
        f.assert_error(&format!("unknown value reference {inner}"));
        assert!(f.serialize() == before, "a refused call changed the state");
    }
}
