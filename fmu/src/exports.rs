//! The exported `extern "C"` FMI 2.0 functions (common and co-simulation).
//!
//! Each one checks its pointers, catches any panic (none may cross the ABI), and hands over to
//! [`Instance`], which checks the state machine.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use crate::fmi2::*;
use crate::instance::{log_to, mask, Instance, LogCategory};
use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};

const HANDLE_MAGIC: u64 = 0x5355_5350_464d_5532;

#[repr(C)]
struct Handle {
    magic: u64,
    instance: Instance,
}

fn guard<R>(on_panic: R, f: impl FnOnce() -> R) -> R {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(on_panic)
}

/// The instance behind `c`, if `c` is one of ours.
unsafe fn instance<'a>(c: Fmi2Component) -> Option<&'a mut Instance> {
    if c.is_null() {
        return None;
    }
    let h = &mut *(c as *mut Handle);
    (h.magic == HANDLE_MAGIC).then_some(&mut h.instance)
}

unsafe fn c_str(p: *const c_char) -> Option<String> {
    (!p.is_null()).then(|| CStr::from_ptr(p).to_string_lossy().into_owned())
}

/// Runs `f` on the instance behind `c` with a panic guard: a panic becomes a logged fmi2Error.
unsafe fn with(c: Fmi2Component, f: impl FnOnce(&mut Instance) -> Fmi2Status) -> Fmi2Status {
    let Some(inst) = instance(c) else {
        return Fmi2Status::Error;
    };
    let ptr = inst as *mut Instance;
    match catch_unwind(AssertUnwindSafe(|| f(&mut *ptr))) {
        Ok(s) => s,
        Err(_) => guard(Fmi2Status::Error, || {
            (*ptr).error(
                "fmi2",
                "internal error (caught panic); the instance may be inconsistent: restore a \
                 saved state, fmi2Reset or free it",
            )
        }),
    }
}

/// Longest array an importer may pass: far above any real call, far below the
/// `isize::MAX` bytes `from_raw_parts` requires (a nonsense `nvr` such as `(size_t)-1` is
/// refused instead of being undefined behaviour).
const MAX_ARRAY: usize = 1 << 24;

/// Builds a slice from a C array, checking NULL (an empty array may be NULL) and the length.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Result<&'a [T], String> {
    if n > MAX_ARRAY {
        Err(format!("array length {n} is not plausible"))
    } else if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err("NULL array pointer".into())
    } else {
        Ok(std::slice::from_raw_parts(p, n))
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Result<&'a mut [T], String> {
    if n > MAX_ARRAY {
        Err(format!("array length {n} is not plausible"))
    } else if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err("NULL array pointer".into())
    } else {
        Ok(std::slice::from_raw_parts_mut(p, n))
    }
}

/// `fmi2GetTypesPlatform`.
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate`: NULL (with the reason logged) for a wrong GUID, an empty name or a
/// Model-Exchange request; NULL, unlogged, for NULL callbacks (there is no logger to log to).
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: Fmi2String,
    fmu_type: Fmi2Type,
    fmu_guid: Fmi2String,
    _fmu_resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    guard(std::ptr::null_mut(), || {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        let f = *functions;
        let name = c_str(instance_name).unwrap_or_default();
        let c_name = CString::new(name.clone()).unwrap_or_default();
        let fail = |msg: &str| {
            log_to(
                f.logger,
                f.component_environment,
                &c_name,
                Fmi2Status::Error,
                "logStatusError",
                &format!("fmi2Instantiate: {msg}"),
            );
            std::ptr::null_mut()
        };
        if name.is_empty() {
            return fail("the instance name is NULL or empty");
        }
        if fmu_type != FMI2_CO_SIMULATION {
            return fail(
                "this FMU implements Co-Simulation only (fmuType must be fmi2CoSimulation)",
            );
        }
        let Some(guid) = c_str(fmu_guid) else {
            return fail("fmuGUID is NULL");
        };
        let Some(model) = crate::model::model_for_guid(&guid) else {
            return fail(&format!(
                "GUID {guid} is not {} (ChangingStiffnessQuarterCar) nor {} (ChangingStiffnessShock)",
                crate::guids().0,
                crate::guids().1
            ));
        };
        let inst = Instance::new(
            &name,
            model,
            f.logger,
            f.component_environment,
            logging_on != 0,
        );
        inst.log(
            Fmi2Status::Ok,
            LogCategory::Events,
            &format!("instantiated {}", inst.info().identifier),
        );
        Box::into_raw(Box::new(Handle {
            magic: HANDLE_MAGIC,
            instance: inst,
        })) as Fmi2Component
    })
}

/// `fmi2FreeInstance`.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    guard((), || {
        if instance(c).is_some() {
            let mut h = Box::from_raw(c as *mut Handle);
            h.magic = 0;
            drop(h);
        }
    })
}

/// `fmi2SetDebugLogging`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n_categories: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2SetDebugLogging", mask::SET_DEBUG_LOGGING, |inst| {
            let cats = slice(categories, n_categories)?;
            let mut names = Vec::new();
            for &p in cats {
                names.push(c_str(p).ok_or("NULL category name")?);
            }
            inst.set_debug_logging(logging_on != 0, &names)
        })
    })
}

/// `fmi2SetupExperiment`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: Fmi2Real,
    start_time: Fmi2Real,
    stop_time_defined: Fmi2Boolean,
    stop_time: Fmi2Real,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2SetupExperiment", mask::SETUP_EXPERIMENT, |inst| {
            inst.setup_experiment(start_time, (stop_time_defined != 0).then_some(stop_time))
        })
    })
}

/// `fmi2EnterInitializationMode`.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    with(c, |inst| {
        inst.call(
            "fmi2EnterInitializationMode",
            mask::ENTER_INITIALIZATION_MODE,
            |i| i.enter_initialization_mode(),
        )
    })
}

/// `fmi2ExitInitializationMode`.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    with(c, |inst| {
        inst.call(
            "fmi2ExitInitializationMode",
            mask::EXIT_INITIALIZATION_MODE,
            |i| i.exit_initialization_mode(),
        )
    })
}

/// `fmi2Terminate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2Terminate", mask::TERMINATE, |i| i.terminate())
    })
}

/// `fmi2Reset`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    with(c, |inst| inst.call("fmi2Reset", mask::RESET, |i| i.reset()))
}

/// `fmi2GetReal`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2GetReal", mask::GET, |inst| {
            let vrs = slice(vr, nvr)?;
            let out = slice_mut(value, nvr)?;
            inst.get_real(vrs, out)
        })
    })
}

/// `fmi2SetReal`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Real,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2SetReal", mask::SET, |inst| {
            let vrs = slice(vr, nvr)?;
            let vals = slice(value, nvr)?;
            inst.set_real(vrs, vals)
        })
    })
}

/// The models have no Integer, Boolean or String variables: any value reference is unknown.
unsafe fn no_variables(
    c: Fmi2Component,
    function: &str,
    mask: u32,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const c_void,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call(function, mask, |_| {
            let vrs = slice(vr, nvr)?;
            slice(value as *const u8, nvr)?;
            match vrs.first() {
                None => Ok(()),
                Some(v) => Err(format!(
                    "unknown value reference {v}: the model has no variable of this type"
                )),
            }
        })
    })
}

/// `fmi2GetInteger`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Integer,
) -> Fmi2Status {
    no_variables(
        c,
        "fmi2GetInteger",
        mask::GET,
        vr,
        nvr,
        value as *const c_void,
    )
}

/// `fmi2GetBoolean`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    no_variables(
        c,
        "fmi2GetBoolean",
        mask::GET,
        vr,
        nvr,
        value as *const c_void,
    )
}

/// `fmi2GetString`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2String,
) -> Fmi2Status {
    no_variables(
        c,
        "fmi2GetString",
        mask::GET,
        vr,
        nvr,
        value as *const c_void,
    )
}

/// `fmi2SetInteger`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Integer,
) -> Fmi2Status {
    no_variables(
        c,
        "fmi2SetInteger",
        mask::SET,
        vr,
        nvr,
        value as *const c_void,
    )
}

/// `fmi2SetBoolean`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Boolean,
) -> Fmi2Status {
    no_variables(
        c,
        "fmi2SetBoolean",
        mask::SET,
        vr,
        nvr,
        value as *const c_void,
    )
}

/// `fmi2SetString`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2String,
) -> Fmi2Status {
    no_variables(
        c,
        "fmi2SetString",
        mask::SET,
        vr,
        nvr,
        value as *const c_void,
    )
}

const STATE_MAGIC: u64 = 0x5355_5350_5354_4154;

#[repr(C)]
struct SavedState {
    magic: u64,
    bytes: Vec<u8>,
}

unsafe fn saved<'a>(s: Fmi2FmuState) -> Result<&'a mut SavedState, String> {
    if s.is_null() {
        return Err("FMUstate is NULL".into());
    }
    let st = &mut *(s as *mut SavedState);
    if st.magic != STATE_MAGIC {
        return Err("FMUstate was not made by this FMU".into());
    }
    Ok(st)
}

/// `fmi2GetFMUstate`: a new state, or overwrites `*state` if it is one of ours.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2GetFMUstate", mask::FMU_STATE, |inst| {
            if state.is_null() {
                return Err("FMUstate pointer is NULL".into());
            }
            let bytes = inst.serialize();
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(SavedState {
                    magic: STATE_MAGIC,
                    bytes,
                })) as Fmi2FmuState;
            } else {
                saved(*state)?.bytes = bytes;
            }
            Ok(())
        })
    })
}

/// `fmi2SetFMUstate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2SetFMUstate", mask::FMU_STATE, |inst| {
            let s = saved(state)?;
            inst.deserialize(&s.bytes)
        })
    })
}

/// `fmi2FreeFMUstate`: frees `*state` and sets it to NULL (NULL is a no-op).
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2FreeFMUstate", mask::FMU_STATE, |_| {
            if state.is_null() || (*state).is_null() {
                return Ok(());
            }
            saved(*state)?;
            let mut b = Box::from_raw(*state as *mut SavedState);
            b.magic = 0;
            drop(b);
            *state = std::ptr::null_mut();
            Ok(())
        })
    })
}

/// `fmi2SerializedFMUstateSize`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2SerializedFMUstateSize", mask::FMU_STATE, |_| {
            let s = saved(state)?;
            if size.is_null() {
                return Err("size pointer is NULL".into());
            }
            *size = s.bytes.len();
            Ok(())
        })
    })
}

/// `fmi2SerializeFMUstate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: Fmi2FmuState,
    serialized: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2SerializeFMUstate", mask::FMU_STATE, |_| {
            let s = saved(state)?;
            if size < s.bytes.len() {
                return Err(format!(
                    "buffer of {size} bytes is too small: the state needs {}",
                    s.bytes.len()
                ));
            }
            let out = slice_mut(serialized as *mut u8, s.bytes.len())?;
            out.copy_from_slice(&s.bytes);
            Ok(())
        })
    })
}

/// `fmi2DeSerializeFMUstate`: checks the bytes (length, magic, model, checksum) before making
/// a state of them.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    serialized: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2DeSerializeFMUstate", mask::FMU_STATE, |inst| {
            if state.is_null() {
                return Err("FMUstate pointer is NULL".into());
            }
            let bytes = slice(serialized as *const u8, size)?.to_vec();
            // Check it by loading it into a scratch instance of the same model.
            let guid = crate::guid_of(inst.info());
            let model = crate::model::model_for_guid(&guid).ok_or("no model")?;
            let mut scratch = Instance::new("scratch", model, None, std::ptr::null_mut(), false);
            scratch.deserialize(&bytes)?;
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(SavedState {
                    magic: STATE_MAGIC,
                    bytes,
                })) as Fmi2FmuState;
            } else {
                saved(*state)?.bytes = bytes;
            }
            Ok(())
        })
    })
}

/// `fmi2GetDirectionalDerivative`: not provided (providesDirectionalDerivative = false).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    _unknown: *const Fmi2ValueReference,
    _n_unknown: usize,
    _known: *const Fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const Fmi2Real,
    _dv_unknown: *mut Fmi2Real,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call(
            "fmi2GetDirectionalDerivative",
            mask::GET_DIRECTIONAL_DERIVATIVE,
            |_| Err("not provided (providesDirectionalDerivative = false)".into()),
        )
    })
}

/// `fmi2SetRealInputDerivatives` (order 1).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    order: *const Fmi2Integer,
    value: *const Fmi2Real,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call(
            "fmi2SetRealInputDerivatives",
            mask::SET_REAL_INPUT_DERIVATIVES,
            |inst| {
                inst.set_real_input_derivatives(
                    slice(vr, nvr)?,
                    slice(order, nvr)?,
                    slice(value, nvr)?,
                )
            },
        )
    })
}

/// `fmi2GetRealOutputDerivatives`: not provided (maxOutputDerivativeOrder = 0).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const Fmi2Integer,
    _value: *mut Fmi2Real,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call(
            "fmi2GetRealOutputDerivatives",
            mask::GET_REAL_OUTPUT_DERIVATIVES,
            |_| Err("not provided (maxOutputDerivativeOrder = 0)".into()),
        )
    })
}

/// `fmi2DoStep`.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    current_communication_point: Fmi2Real,
    communication_step_size: Fmi2Real,
    _no_set_fmu_state_prior_to_current_point: Fmi2Boolean,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2DoStep", mask::DO_STEP, |inst| {
            inst.do_step(current_communication_point, communication_step_size)
        })
    })
}

/// `fmi2CancelStep`: steps are synchronous, so there is never one to cancel.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2CancelStep", mask::CANCEL_STEP, |_| Ok(()))
    })
}

unsafe fn status_query<T>(
    c: Fmi2Component,
    function: &str,
    kind: Fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&Instance, Fmi2StatusKind) -> Option<T>,
) -> Fmi2Status {
    with(c, |inst| {
        if value.is_null() {
            return inst.call(function, mask::GET_STATUS, |_| {
                Err("value pointer is NULL".into())
            });
        }
        let mut discard = false;
        let s = inst.call(function, mask::GET_STATUS, |inst| {
            match answer(inst, kind) {
                Some(v) => *value = v,
                None => discard = true,
            }
            Ok(())
        });
        if discard {
            inst.log(
                Fmi2Status::Discard,
                LogCategory::Discard,
                &format!("{function}: status kind {kind} is not available (steps are synchronous)"),
            );
            Fmi2Status::Discard
        } else {
            s
        }
    })
}

/// `fmi2GetStatus`: no asynchronous step, so fmi2Discard.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Status,
) -> Fmi2Status {
    status_query(c, "fmi2GetStatus", kind, value, |_, _| None)
}

/// `fmi2GetRealStatus`: fmi2LastSuccessfulTime.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    status_query(c, "fmi2GetRealStatus", kind, value, |i, k| {
        (k == FMI2_LAST_SUCCESSFUL_TIME).then(|| i.last_successful_time())
    })
}

/// `fmi2GetIntegerStatus`: nothing available.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Integer,
) -> Fmi2Status {
    status_query(c, "fmi2GetIntegerStatus", kind, value, |_, _| None)
}

/// `fmi2GetBooleanStatus`: fmi2Terminated (always false: the FMU never asks to stop).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    status_query(c, "fmi2GetBooleanStatus", kind, value, |_, k| {
        (k == FMI2_TERMINATED).then_some(FMI2_FALSE)
    })
}

/// `fmi2GetStringStatus`: nothing available.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2String,
) -> Fmi2Status {
    status_query(c, "fmi2GetStringStatus", kind, value, |_, _| None)
}
