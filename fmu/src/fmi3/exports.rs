//! The exported `extern "C"` FMI 3.0 functions (common, Co-Simulation and Model Exchange),
//! each checked at compile time against its type in [`fmi_types::fmi3::functions`].
//!
//! The plumbing is FMI 2.0's ([`crate::exports`]): an `fmi3Instance` is a handle of the same
//! instance table (never dereferenced: NULL, freed, forged and foreign values are refused
//! without reading memory), an `fmi3FMUState` a key of the same state registry, every array
//! is checked for NULL, length and alignment before a slice is made, and no panic crosses the
//! ABI. Each function checks the FMI 3.0 state machine first ([`super::mask`]) and then hands
//! over to [`Instance`], which checks every value against the core's domain and leaves the
//! instance exactly as it was when it refuses a call. An instance made by the `fmi2…`
//! functions is refused here (and the other way round).
//!
//! # What an importer may pass
//!
//! As for FMI 2.0, the importer is responsible for its pointers (an array points to its
//! stated number of elements or is NULL when that number is 0, a string is NUL-terminated,
//! an output pointer may be written, the logger is callable as declared, an `fmi3Boolean` is
//! a C `bool`): those are the preconditions of every `unsafe extern "C"` function here, and
//! the only thing the SAFETY comments rely on. `nValues` must equal the sum of the variables'
//! sizes (an array counts its elements, [`super::scalar_vrs`]).

#![allow(non_snake_case)]
#![deny(unsafe_op_in_unsafe_fn)]

use super::mask;
use crate::exports::no_step_event;
use crate::exports::{c_str, handles, with_version};
use crate::exports::{check_array, fmu_state, free_instance, guard, out, slice, slice_mut};
use crate::instance::{log3_to, Instance, Interface, LogCategory, Logger, Mode};
use crate::model::boxed;
use fmi_types::fmi3::*;
use fmi_types::Fmi2Status;
use std::os::raw::c_char;

type Res = Result<(), String>;

/// Runs `f` on the FMI 3.0 instance behind `c` (panic guard; anything else is fmi3Error).
#[inline(always)]
fn with3(c: Fmi3Instance, f: impl FnOnce(&mut Instance) -> Fmi2Status) -> Fmi3Status {
    with_version(c, true, f).into()
}

/// [`with3`] with the state-machine check of `mask` first: a refusal is logged and leaves the
/// instance as it was.
fn call3(
    c: Fmi3Instance,
    function: &str,
    mask: u32,
    f: impl FnOnce(&mut Instance) -> Res,
) -> Fmi3Status {
    with3(c, |inst| inst.call(function, mask, f))
}

/// Scalar variables only: one value per value reference.
fn scalars(n_vr: usize, n_values: usize) -> Res {
    if n_vr == n_values {
        Ok(())
    } else {
        Err(format!(
            "nValues = {n_values} for {n_vr} value references (the variables are scalars)"
        ))
    }
}

/// `fmi3GetVersion`.
#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// `fmi3SetDebugLogging`: no categories sets every category to `logging_on`.
///
/// # Safety
///
/// `categories` is NULL or `n_categories` NULL-or-NUL-terminated strings.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: Fmi3Instance,
    logging_on: Fmi3Boolean,
    n_categories: usize,
    categories: *const Fmi3String,
) -> Fmi3Status {
    call3(c, "fmi3SetDebugLogging", mask::SET_DEBUG_LOGGING, |inst| {
        // SAFETY: `n_categories` strings by the caller's contract.
        let cats = unsafe { slice(categories, n_categories) }?;
        let mut names = Vec::new();
        for &p in cats {
            // SAFETY: NULL or NUL-terminated by the caller's contract.
            names.push(unsafe { c_str(p) }.ok_or("NULL category name")?);
        }
        inst.set_debug_logging(logging_on, &names)
    })
}

/// The common part of both instantiate functions: NULL (with the reason logged, if there is
/// a logger) for an empty name, a token that is not one of this library's models, or a
/// refusal by `check`.
///
/// # Safety
///
/// The strings are NULL or NUL-terminated; `logger` (if any) may be called with
/// `environment` until fmi3FreeInstance.
#[allow(clippy::too_many_arguments)] // the instantiate functions' own arguments
unsafe fn instantiate(
    function: &str,
    interface: Interface,
    name: Fmi3String,
    token: Fmi3String,
    logging_on: bool,
    environment: Fmi3InstanceEnvironment,
    logger: Fmi3LogMessageCallback,
    check: impl FnOnce() -> Res,
) -> Fmi3Instance {
    guard(std::ptr::null_mut(), || {
        let fail = |msg: &str| {
            log3_to(
                logger,
                environment,
                Fmi3Status::Error,
                "logStatusError",
                &format!("{function}: {msg}"),
            );
            std::ptr::null_mut()
        };
        // SAFETY: NULL or NUL-terminated by the caller's contract.
        let name = unsafe { c_str(name) }.unwrap_or_default();
        if name.is_empty() {
            return fail("the instance name is NULL or empty");
        }
        if let Err(e) = check() {
            return fail(&e);
        }
        // SAFETY: NULL or NUL-terminated by the caller's contract.
        let Some(token) = (unsafe { c_str(token) }) else {
            return fail("instantiationToken is NULL");
        };
        let Some(model) = super::model_for_token(&token) else {
            let known: Vec<String> = crate::models()
                .iter()
                .zip(super::tokens())
                .map(|(info, t)| format!("{t} ({})", info.identifier))
                .collect();
            return fail(&format!(
                "instantiationToken {token} is none of {}",
                known.join(", ")
            ));
        };
        let inst = Instance::with_logger(
            &name,
            interface,
            model,
            Logger::Fmi3(logger, environment),
            logging_on,
        );
        inst.log(
            Fmi2Status::Ok,
            LogCategory::Events,
            &format!("instantiated {} ({function})", inst.info().identifier),
        );
        let c = handles::insert(inst);
        if c.is_null() {
            return fail("too many instances alive in this process");
        }
        c
    })
}

/// `fmi3InstantiateModelExchange`.
///
/// # Safety
///
/// The strings are NULL or NUL-terminated; `log_message` (if any) may be called with
/// `instance_environment` until fmi3FreeInstance.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instance_name: Fmi3String,
    instantiation_token: Fmi3String,
    _resource_path: Fmi3String,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    instance_environment: Fmi3InstanceEnvironment,
    log_message: Fmi3LogMessageCallback,
) -> Fmi3Instance {
    // SAFETY: forwarded contract.
    unsafe {
        instantiate(
            "fmi3InstantiateModelExchange",
            Interface::ModelExchange,
            instance_name,
            instantiation_token,
            logging_on,
            instance_environment,
            log_message,
            || Ok(()),
        )
    }
}

/// `fmi3InstantiateCoSimulation`: without Event Mode (`eventModeUsed = true` is refused:
/// `hasEventMode = false`), never returning early; intermediate variables are not used.
///
/// # Safety
///
/// As for [`fmi3InstantiateModelExchange`]; `required_intermediate_variables` is NULL or
/// `n_required` value references.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: Fmi3String,
    instantiation_token: Fmi3String,
    _resource_path: Fmi3String,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    event_mode_used: Fmi3Boolean,
    _early_return_allowed: Fmi3Boolean,
    required_intermediate_variables: *const Fmi3ValueReference,
    n_required: usize,
    instance_environment: Fmi3InstanceEnvironment,
    log_message: Fmi3LogMessageCallback,
    _intermediate_update: Fmi3IntermediateUpdateCallback,
) -> Fmi3Instance {
    let check = || {
        if event_mode_used {
            return Err("eventModeUsed = true, but the FMU has no Event Mode in \
                        Co-Simulation (hasEventMode = false)"
                .to_string());
        }
        check_array(required_intermediate_variables, n_required)?;
        if n_required > 0 {
            return Err(format!(
                "{n_required} required intermediate variables, but the FMU provides no \
                 intermediate update"
            ));
        }
        Ok(())
    };
    // SAFETY: forwarded contract.
    unsafe {
        instantiate(
            "fmi3InstantiateCoSimulation",
            Interface::CoSimulation,
            instance_name,
            instantiation_token,
            logging_on,
            instance_environment,
            log_message,
            check,
        )
    }
}

/// `fmi3InstantiateScheduledExecution`: not provided (NULL, with the reason logged).
///
/// # Safety
///
/// `log_message` (if any) is callable with `instance_environment`.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instance_name: Fmi3String,
    _instantiation_token: Fmi3String,
    _resource_path: Fmi3String,
    _visible: Fmi3Boolean,
    _logging_on: Fmi3Boolean,
    instance_environment: Fmi3InstanceEnvironment,
    log_message: Fmi3LogMessageCallback,
    _clock_update: Fmi3ClockUpdateCallback,
    _lock_preemption: Fmi3PreemptionCallback,
    _unlock_preemption: Fmi3PreemptionCallback,
) -> Fmi3Instance {
    guard(std::ptr::null_mut(), || {
        log3_to(
            log_message,
            instance_environment,
            Fmi3Status::Error,
            "logStatusError",
            "fmi3InstantiateScheduledExecution: Scheduled Execution is not provided (the \
             model description declares Model Exchange and Co-Simulation)",
        );
        std::ptr::null_mut()
    })
}

/// `fmi3FreeInstance`: frees the instance and its outstanding FMU states. NULL, an already
/// freed, a foreign or an FMI 2.0 instance is ignored.
///
/// # Safety
///
/// None: `c` is never dereferenced.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(c: Fmi3Instance) {
    free_instance(c, true)
}

/// `fmi3EnterInitializationMode`: the experiment's start and stop times (checked against the
/// core's time domain), then Initialization Mode, as one transaction.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: Fmi3Instance,
    _tolerance_defined: Fmi3Boolean,
    _tolerance: Fmi3Float64,
    start_time: Fmi3Float64,
    stop_time_defined: Fmi3Boolean,
    stop_time: Fmi3Float64,
) -> Fmi3Status {
    call3(
        c,
        "fmi3EnterInitializationMode",
        mask::ENTER_INITIALIZATION_MODE,
        |inst| {
            inst.enter_initialization_mode_at(start_time, stop_time_defined.then_some(stop_time))
        },
    )
}

/// `fmi3ExitInitializationMode`: to Step Mode (Co-Simulation) or Event Mode (Model
/// Exchange), at rest over the inputs as set now.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(c: Fmi3Instance) -> Fmi3Status {
    call3(
        c,
        "fmi3ExitInitializationMode",
        mask::EXIT_INITIALIZATION_MODE,
        Instance::exit_initialization_mode,
    )
}

/// `fmi3EnterEventMode` (Model Exchange, from Continuous-Time Mode).
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(c: Fmi3Instance) -> Fmi3Status {
    call3(c, "fmi3EnterEventMode", mask::ENTER_EVENT_MODE, |i| {
        i.enter_mode(Mode::EventMode)
    })
}

/// `fmi3Terminate`.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(c: Fmi3Instance) -> Fmi3Status {
    call3(c, "fmi3Terminate", mask::TERMINATE, Instance::terminate)
}

/// `fmi3Reset`: back to just instantiated, start values restored, logging kept.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(c: Fmi3Instance) -> Fmi3Status {
    call3(c, "fmi3Reset", mask::RESET, Instance::reset)
}

/// `fmi3GetFloat64` (also of `time`, [`super::TIME_VR`]).
///
/// # Safety
///
/// `vr` is NULL or `n_vr` value references; `values` NULL or `n_values` writable elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: *mut Fmi3Float64,
    n_values: usize,
) -> Fmi3Status {
    call3(c, "fmi3GetFloat64", mask::GET, |inst| {
        // SAFETY: arrays of the stated lengths by the caller's contract.
        let vrs = unsafe { slice(vr, n_vr) }?;
        let vrs = super::scalar_vrs(inst.info(), vrs, n_values)?;
        // SAFETY: as above, writable.
        let out = unsafe { slice_mut(values, n_values) }?;
        if !vrs.contains(&super::TIME_VR) {
            return inst.get_real(&vrs, out);
        }
        for (o, &vr) in out.iter_mut().zip(vrs.iter()) {
            if vr == super::TIME_VR {
                *o = inst.time();
            } else {
                inst.get_real(&[vr], std::slice::from_mut(o))?;
            }
        }
        Ok(())
    })
}

/// `fmi3SetFloat64`: every value is checked against its variable's declared range (the
/// core's domain) before any is applied.
///
/// # Safety
///
/// `vr` is NULL or `n_vr` value references; `values` NULL or `n_values` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: *const Fmi3Float64,
    n_values: usize,
) -> Fmi3Status {
    call3(c, "fmi3SetFloat64", mask::SET, |inst| {
        // SAFETY: arrays of the stated lengths by the caller's contract.
        let (vrs, vals) = unsafe { (slice(vr, n_vr)?, slice(values, n_values)?) };
        let vrs = super::scalar_vrs(inst.info(), vrs, n_values)?;
        if vrs.contains(&super::TIME_VR) {
            return Err(
                "`time` is the independent variable: it cannot be set; nothing was set".into(),
            );
        }
        inst.set_real(&vrs, vals)
    })
}

/// A getter or setter of a type the models have no variable of: an empty list is fine, any
/// value reference is unknown; the value array is only checked, never read or written.
///
/// # Safety
///
/// `vr` is NULL or `n_vr` value references.
unsafe fn no_variables<T>(
    c: Fmi3Instance,
    function: &str,
    mask: u32,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: *const T,
    n_values: usize,
) -> Fmi3Status {
    call3(c, function, mask, |_| {
        // SAFETY: an array of `n_vr` elements by the caller's contract.
        let vrs = unsafe { slice(vr, n_vr) }?;
        check_array(values, n_values)?;
        scalars(n_vr, n_values)?;
        match vrs.first() {
            None => Ok(()),
            Some(v) => Err(format!(
                "unknown value reference {v}: the model has no variable of this type (only \
                 Float64)"
            )),
        }
    })
}

/// The getters and setters of the types the models have no variable of, each a
/// [`no_variables`] call: `name, mask, what: (parameters after vr and nvr) => (the value
/// array, an array checked beside it, its length)`.
macro_rules! no_variables {
    ($($name:ident, $mask:ident, $what:literal:
        ($c:ident, $vr:ident, $n_vr:ident $(, $arg:ident: $ty:ty)*)
        => ($values:expr, $also:expr, $n_values:expr);)*) => {$(
        #[doc = concat!("`", stringify!($name), "`: the models have no ", $what, ".")]
        ///
        /// # Safety
        ///
        /// `vr` is NULL or `n_vr` value references.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            $c: Fmi3Instance,
            $vr: *const Fmi3ValueReference,
            $n_vr: usize,
            $($arg: $ty,)*
        ) -> Fmi3Status {
            if let Err(e) = check_array($also, $n_values) {
                return call3($c, stringify!($name), mask::$mask, |_| Err(e));
            }
            // SAFETY: forwarded contract.
            unsafe {
                no_variables($c, stringify!($name), mask::$mask, $vr, $n_vr, $values, $n_values)
            }
        }
    )*};
}

/// [`no_variables!`] for the types with a value array of `nValues` elements.
macro_rules! no_scalar_variables {
    ($($get:ident, $set:ident: $t:ty;)*) => {
        no_variables! {$(
            $get, GET, "variable of this type":
                (c, vr, n_vr, values: *mut $t, n_values: usize) => (values, values, n_values);
            $set, SET, "variable of this type":
                (c, vr, n_vr, values: *const $t, n_values: usize) => (values, values, n_values);
        )*}
    };
}

no_scalar_variables! {
    fmi3GetFloat32, fmi3SetFloat32: Fmi3Float32;
    fmi3GetInt8, fmi3SetInt8: Fmi3Int8;
    fmi3GetUInt8, fmi3SetUInt8: Fmi3UInt8;
    fmi3GetInt16, fmi3SetInt16: Fmi3Int16;
    fmi3GetUInt16, fmi3SetUInt16: Fmi3UInt16;
    fmi3GetInt32, fmi3SetInt32: Fmi3Int32;
    fmi3GetUInt32, fmi3SetUInt32: Fmi3UInt32;
    fmi3GetInt64, fmi3SetInt64: Fmi3Int64;
    fmi3GetUInt64, fmi3SetUInt64: Fmi3UInt64;
    fmi3GetBoolean, fmi3SetBoolean: Fmi3Boolean;
    fmi3GetString, fmi3SetString: Fmi3String;
}

no_variables! {
    fmi3GetBinary, GET, "Binary variable":
        (c, vr, n_vr, value_sizes: *mut usize, values: *mut Fmi3Binary, n_values: usize)
        => (values, value_sizes, n_values);
    fmi3SetBinary, SET, "Binary variable":
        (c, vr, n_vr, value_sizes: *const usize, values: *const Fmi3Binary, n_values: usize)
        => (values, value_sizes, n_values);
    // A clock's value array has one element per value reference.
    fmi3GetClock, GET, "clocks": (c, vr, n_vr, values: *mut Fmi3Clock) => (values, values, n_vr);
    fmi3SetClock, SET, "clocks": (c, vr, n_vr, values: *const Fmi3Clock) => (values, values, n_vr);
}

/// `fmi3GetNumberOfVariableDependencies`: not provided (`providesPerElementDependencies =
/// false`; the ModelStructure lists the dependencies).
///
/// # Safety
///
/// None: no pointer is read or written.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    c: Fmi3Instance,
    _dependent: Fmi3ValueReference,
    _n_dependencies: *mut usize,
) -> Fmi3Status {
    call3(
        c,
        "fmi3GetNumberOfVariableDependencies",
        mask::DEPENDENCIES,
        |_| Err("not provided (providesPerElementDependencies = false)".into()),
    )
}

/// `fmi3GetVariableDependencies`: not provided (see
/// [`fmi3GetNumberOfVariableDependencies`]).
///
/// # Safety
///
/// None: no pointer is read or written.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    c: Fmi3Instance,
    _dependent: Fmi3ValueReference,
    _element_indices_of_dependent: *mut usize,
    _independents: *mut Fmi3ValueReference,
    _element_indices_of_independents: *mut usize,
    _dependency_kinds: *mut Fmi3DependencyKind,
    _n_dependencies: usize,
) -> Fmi3Status {
    call3(c, "fmi3GetVariableDependencies", mask::DEPENDENCIES, |_| {
        Err("not provided (providesPerElementDependencies = false)".into())
    })
}

/// `fmi3GetFMUState`: a new state, or overwrites `*state` if it is a live one.
///
/// # Safety
///
/// `state` is NULL or readable and writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    call3(c, "fmi3GetFMUState", mask::FMU_STATE, |inst| {
        // SAFETY: forwarded contract.
        unsafe { fmu_state::get(inst, c, state) }
    })
}

/// `fmi3SetFMUState`: a foreign (another model's, or an FMI 2.0 instance's), forged or freed
/// state is refused and changes nothing.
///
/// # Safety
///
/// None: `state` is a handle, never dereferenced.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(c: Fmi3Instance, state: Fmi3FmuState) -> Fmi3Status {
    call3(c, "fmi3SetFMUState", mask::FMU_STATE, |inst| {
        fmu_state::set(inst, state)
    })
}

/// `fmi3FreeFMUState`: frees `*state` and sets it to NULL (NULL is a no-op).
///
/// # Safety
///
/// `state` is NULL or readable and writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    call3(c, "fmi3FreeFMUState", mask::FMU_STATE, |_| {
        // SAFETY: forwarded contract.
        unsafe { fmu_state::free(state) }
    })
}

/// `fmi3SerializedFMUStateSize`.
///
/// # Safety
///
/// `size` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    size: *mut usize,
) -> Fmi3Status {
    call3(c, "fmi3SerializedFMUStateSize", mask::FMU_STATE, |_| {
        // SAFETY: forwarded contract.
        unsafe { fmu_state::size(state, size) }
    })
}

/// `fmi3SerializeFMUState`.
///
/// # Safety
///
/// `serialized` is NULL or `size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    serialized: *mut Fmi3Byte,
    size: usize,
) -> Fmi3Status {
    call3(c, "fmi3SerializeFMUState", mask::FMU_STATE, |_| {
        // SAFETY: forwarded contract.
        unsafe { fmu_state::serialize(state, serialized, size) }
    })
}

/// `fmi3DeserializeFMUState`: checks the bytes (length, magic, model and FMI version,
/// checksum, the values' domain, consistency) before making a state of them.
///
/// # Safety
///
/// `serialized` is NULL or `size` readable bytes; `state` is NULL or readable and writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: Fmi3Instance,
    serialized: *const Fmi3Byte,
    size: usize,
    state: *mut Fmi3FmuState,
) -> Fmi3Status {
    call3(c, "fmi3DeserializeFMUState", mask::FMU_STATE, |inst| {
        // SAFETY: forwarded contract.
        unsafe { fmu_state::deserialize(inst, c, serialized, size, state) }
    })
}

/// A directional (`adjoint` false: `sensitivity = J·seed`, `nSeed = nKnowns`,
/// `nSensitivity = nUnknowns`) or adjoint derivative (`Jᵀ·seed`, the lengths swapped); the
/// unknowns and knowns are scalars.
///
/// # Safety
///
/// Each pointer is NULL or an array of its stated length (`sensitivity` writable, aliasing
/// none of the others).
unsafe fn derivative(
    c: Fmi3Instance,
    function: &str,
    adjoint: bool,
    (unknowns, n_unknowns): (*const Fmi3ValueReference, usize),
    (knowns, n_knowns): (*const Fmi3ValueReference, usize),
    (seed, n_seed): (*const Fmi3Float64, usize),
    (sensitivity, n_sensitivity): (*mut Fmi3Float64, usize),
) -> Fmi3Status {
    call3(c, function, mask::GET_DERIVATIVE, |inst| {
        let (n_in, n_out) = if adjoint {
            (n_unknowns, n_knowns)
        } else {
            (n_knowns, n_unknowns)
        };
        if n_seed != n_in || n_sensitivity != n_out {
            return Err(format!(
                "nSeed = {n_seed} and nSensitivity = {n_sensitivity} for {n_knowns} knowns and \
                 {n_unknowns} unknowns (they are scalars: nSeed must be {n_in}, nSensitivity \
                 {n_out})"
            ));
        }
        // SAFETY: arrays of the stated lengths by the caller's contract.
        let (u, k, s, out) = unsafe {
            (
                slice(unknowns, n_unknowns)?,
                slice(knowns, n_knowns)?,
                slice(seed, n_seed)?,
                slice_mut(sensitivity, n_sensitivity)?,
            )
        };
        if adjoint {
            inst.get_adjoint_derivative(u, k, s, out)
        } else {
            inst.get_directional_derivative(u, k, s, out)
        }
    })
}

/// `fmi3GetDirectionalDerivative`: `sensitivity = J·seed`, exact from the model's linear
/// model (see [`Instance::get_directional_derivative`]); `nSeed = nKnowns`,
/// `nSensitivity = nUnknowns` (scalars).
///
/// # Safety
///
/// `unknowns`, `knowns`, `seed` and `sensitivity` are NULL or arrays of their stated lengths
/// (`sensitivity` writable).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    c: Fmi3Instance,
    unknowns: *const Fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const Fmi3ValueReference,
    n_knowns: usize,
    seed: *const Fmi3Float64,
    n_seed: usize,
    sensitivity: *mut Fmi3Float64,
    n_sensitivity: usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        derivative(
            c,
            "fmi3GetDirectionalDerivative",
            false,
            (unknowns, n_unknowns),
            (knowns, n_knowns),
            (seed, n_seed),
            (sensitivity, n_sensitivity),
        )
    }
}

/// `fmi3GetAdjointDerivative`: `sensitivity = Jᵀ·seed` (see
/// [`Instance::get_adjoint_derivative`]); `nSeed = nUnknowns`, `nSensitivity = nKnowns`.
///
/// # Safety
///
/// As for [`fmi3GetDirectionalDerivative`].
#[no_mangle]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    c: Fmi3Instance,
    unknowns: *const Fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const Fmi3ValueReference,
    n_knowns: usize,
    seed: *const Fmi3Float64,
    n_seed: usize,
    sensitivity: *mut Fmi3Float64,
    n_sensitivity: usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        derivative(
            c,
            "fmi3GetAdjointDerivative",
            true,
            (unknowns, n_unknowns),
            (knowns, n_knowns),
            (seed, n_seed),
            (sensitivity, n_sensitivity),
        )
    }
}

/// `fmi3EnterConfigurationMode`: the models have no structural parameters.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: Fmi3Instance) -> Fmi3Status {
    call3(
        c,
        "fmi3EnterConfigurationMode",
        mask::ENTER_CONFIGURATION_MODE,
        |_| Err("the models have no structural parameters (no Configuration Mode)".into()),
    )
}

/// `fmi3ExitConfigurationMode`: never in Configuration Mode, so always an illegal call.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: Fmi3Instance) -> Fmi3Status {
    call3(
        c,
        "fmi3ExitConfigurationMode",
        mask::EXIT_CONFIGURATION_MODE,
        |_| Ok(()),
    )
}

/// A clock function: the models have no clocks (no pointer is read or written).
fn no_clocks(c: Fmi3Instance, function: &str) -> Fmi3Status {
    call3(c, function, mask::CLOCKS, |_| {
        Err("the model has no clocks".into())
    })
}

/// `fmi3GetIntervalDecimal`: no clocks.
///
/// # Safety
///
/// None: no pointer is read or written.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalDecimal(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n_vr: usize,
    _intervals: *mut Fmi3Float64,
    _qualifiers: *mut Fmi3IntervalQualifier,
) -> Fmi3Status {
    no_clocks(c, "fmi3GetIntervalDecimal")
}

/// `fmi3GetIntervalFraction`: no clocks.
///
/// # Safety
///
/// None: no pointer is read or written.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalFraction(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n_vr: usize,
    _counters: *mut Fmi3UInt64,
    _resolutions: *mut Fmi3UInt64,
    _qualifiers: *mut Fmi3IntervalQualifier,
) -> Fmi3Status {
    no_clocks(c, "fmi3GetIntervalFraction")
}

/// `fmi3GetShiftDecimal`: no clocks.
///
/// # Safety
///
/// None: no pointer is read or written.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftDecimal(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n_vr: usize,
    _shifts: *mut Fmi3Float64,
) -> Fmi3Status {
    no_clocks(c, "fmi3GetShiftDecimal")
}

/// `fmi3GetShiftFraction`: no clocks.
///
/// # Safety
///
/// None: no pointer is read or written.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftFraction(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n_vr: usize,
    _counters: *mut Fmi3UInt64,
    _resolutions: *mut Fmi3UInt64,
) -> Fmi3Status {
    no_clocks(c, "fmi3GetShiftFraction")
}

/// `fmi3SetIntervalDecimal`: no clocks.
///
/// # Safety
///
/// None: no pointer is read.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalDecimal(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n_vr: usize,
    _intervals: *const Fmi3Float64,
) -> Fmi3Status {
    no_clocks(c, "fmi3SetIntervalDecimal")
}

/// `fmi3SetIntervalFraction`: no clocks.
///
/// # Safety
///
/// None: no pointer is read.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalFraction(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n_vr: usize,
    _counters: *const Fmi3UInt64,
    _resolutions: *const Fmi3UInt64,
) -> Fmi3Status {
    no_clocks(c, "fmi3SetIntervalFraction")
}

/// `fmi3SetShiftDecimal`: no clocks.
///
/// # Safety
///
/// None: no pointer is read.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftDecimal(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n_vr: usize,
    _shifts: *const Fmi3Float64,
) -> Fmi3Status {
    no_clocks(c, "fmi3SetShiftDecimal")
}

/// `fmi3SetShiftFraction`: no clocks.
///
/// # Safety
///
/// None: no pointer is read.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftFraction(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n_vr: usize,
    _counters: *const Fmi3UInt64,
    _resolutions: *const Fmi3UInt64,
) -> Fmi3Status {
    no_clocks(c, "fmi3SetShiftFraction")
}

/// `fmi3ActivateModelPartition`: no clocks, so no model partitions.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi3ActivateModelPartition(
    c: Fmi3Instance,
    _clock: Fmi3ValueReference,
    _activation_time: Fmi3Float64,
) -> Fmi3Status {
    no_clocks(c, "fmi3ActivateModelPartition")
}

/// `fmi3EvaluateDiscreteStates`: there are no discrete states; nothing changes.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: Fmi3Instance) -> Fmi3Status {
    call3(
        c,
        "fmi3EvaluateDiscreteStates",
        mask::EVALUATE_DISCRETE_STATES,
        |_| Ok(()),
    )
}

/// `fmi3UpdateDiscreteStates`: the model's event update (the slack tyre's contact switch);
/// `valuesOfContinuousStatesChanged` when it switched, every other flag false, no next event
/// time.
///
/// # Safety
///
/// Each pointer is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    c: Fmi3Instance,
    discrete_states_need_update: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
    nominals_of_continuous_states_changed: *mut Fmi3Boolean,
    values_of_continuous_states_changed: *mut Fmi3Boolean,
    next_event_time_defined: *mut Fmi3Boolean,
    next_event_time: *mut Fmi3Float64,
) -> Fmi3Status {
    call3(
        c,
        "fmi3UpdateDiscreteStates",
        mask::UPDATE_DISCRETE_STATES,
        |inst| {
            // SAFETY: writable by the caller's contract.
            let flags = unsafe {
                [
                    out(discrete_states_need_update, "discreteStatesNeedUpdate")?,
                    out(terminate_simulation, "terminateSimulation")?,
                    out(
                        nominals_of_continuous_states_changed,
                        "nominalsOfContinuousStatesChanged",
                    )?,
                    out(
                        values_of_continuous_states_changed,
                        "valuesOfContinuousStatesChanged",
                    )?,
                    out(next_event_time_defined, "nextEventTimeDefined")?,
                ]
            };
            // SAFETY: as above.
            let t = unsafe { out(next_event_time, "nextEventTime") }?;
            let changed = inst.update_discrete_states()?;
            // valuesOfContinuousStatesChanged (the fourth flag) when the contact switched.
            for (i, f) in flags.into_iter().enumerate() {
                *f = i == 3 && changed;
            }
            *t = 0.0;
            Ok(())
        },
    )
}

/// `fmi3EnterContinuousTimeMode`.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: Fmi3Instance) -> Fmi3Status {
    call3(
        c,
        "fmi3EnterContinuousTimeMode",
        mask::ENTER_CONTINUOUS_TIME_MODE,
        |i| i.enter_mode(Mode::ContinuousTimeMode),
    )
}

/// `fmi3CompletedIntegratorStep`: never asks for an event or to terminate.
///
/// # Safety
///
/// `enter_event_mode` and `terminate_simulation` are NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    c: Fmi3Instance,
    _no_set_fmu_state_prior_to_current_point: Fmi3Boolean,
    enter_event_mode: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
) -> Fmi3Status {
    call3(
        c,
        "fmi3CompletedIntegratorStep",
        mask::COMPLETED_INTEGRATOR_STEP,
        // SAFETY: NULL or writable by the caller's contract.
        |_| unsafe { no_step_event(enter_event_mode, terminate_simulation, || false) },
    )
}

/// `fmi3SetTime`.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetTime(c: Fmi3Instance, time: Fmi3Float64) -> Fmi3Status {
    call3(c, "fmi3SetTime", mask::SET_TIME, |i| i.set_time(time))
}

/// `fmi3SetContinuousStates`.
///
/// # Safety
///
/// `x` is NULL or an array of `nx` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    c: Fmi3Instance,
    x: *const Fmi3Float64,
    nx: usize,
) -> Fmi3Status {
    call3(
        c,
        "fmi3SetContinuousStates",
        mask::SET_CONTINUOUS_STATES,
        |inst| {
            // SAFETY: an array of `nx` elements by the caller's contract.
            let x = unsafe { slice(x, nx) }?;
            inst.set_continuous_states(x)
        },
    )
}

/// One Model-Exchange getter of `n` numbers into `p`.
///
/// # Safety
///
/// `p` is NULL or `n` writable elements.
unsafe fn get_array(
    c: Fmi3Instance,
    function: &str,
    mask: u32,
    p: *mut Fmi3Float64,
    n: usize,
    f: impl FnOnce(&Instance, &mut [f64]) -> Res,
) -> Fmi3Status {
    call3(c, function, mask, |inst| {
        // SAFETY: `n` writable elements by the caller's contract.
        let v = unsafe { slice_mut(p, n) }?;
        f(inst, v)
    })
}

/// `fmi3GetContinuousStateDerivatives`.
///
/// # Safety
///
/// `derivatives` is NULL or `nx` writable elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    c: Fmi3Instance,
    derivatives: *mut Fmi3Float64,
    nx: usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        get_array(
            c,
            "fmi3GetContinuousStateDerivatives",
            mask::GET_CONTINUOUS_STATES,
            derivatives,
            nx,
            |i, v| i.get_derivatives(v),
        )
    }
}

/// `fmi3GetEventIndicators`: the model's indicators (ni must be their number: 1 for the cars,
/// the slack tyre's margin, 0 for the others).
///
/// # Safety
///
/// `indicators` is NULL or `ni` writable elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    c: Fmi3Instance,
    indicators: *mut Fmi3Float64,
    ni: usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        get_array(
            c,
            "fmi3GetEventIndicators",
            mask::GET_CONTINUOUS_STATES,
            indicators,
            ni,
            |i, v| i.get_event_indicators(v),
        )
    }
}

/// `fmi3GetContinuousStates`.
///
/// # Safety
///
/// `x` is NULL or `nx` writable elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    c: Fmi3Instance,
    x: *mut Fmi3Float64,
    nx: usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        get_array(
            c,
            "fmi3GetContinuousStates",
            mask::GET_CONTINUOUS_STATES,
            x,
            nx,
            |i, v| i.get_continuous_states(v),
        )
    }
}

/// `fmi3GetNominalsOfContinuousStates`.
///
/// # Safety
///
/// `nominals` is NULL or `nx` writable elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    c: Fmi3Instance,
    nominals: *mut Fmi3Float64,
    nx: usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        get_array(
            c,
            "fmi3GetNominalsOfContinuousStates",
            mask::GET_NOMINALS,
            nominals,
            nx,
            |i, v| i.get_nominals(v),
        )
    }
}

/// `fmi3GetNumberOfEventIndicators`: the model's (1 for the cars, 0 for the shock).
///
/// # Safety
///
/// `n` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    c: Fmi3Instance,
    n: *mut usize,
) -> Fmi3Status {
    call3(
        c,
        "fmi3GetNumberOfEventIndicators",
        mask::GET_NUMBER,
        |inst| {
            // SAFETY: writable by the caller's contract.
            *unsafe { out(n, "nEventIndicators") }? = inst.info().n_event_indicators();
            Ok(())
        },
    )
}

/// `fmi3GetNumberOfContinuousStates`.
///
/// # Safety
///
/// `n` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    c: Fmi3Instance,
    n: *mut usize,
) -> Fmi3Status {
    call3(
        c,
        "fmi3GetNumberOfContinuousStates",
        mask::GET_NUMBER,
        |inst| {
            // SAFETY: writable by the caller's contract.
            *unsafe { out(n, "nContinuousStates") }? = inst.info().states.len();
            Ok(())
        },
    )
}

/// `fmi3EnterStepMode`: only after Event Mode, which Co-Simulation does not use here.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(c: Fmi3Instance) -> Fmi3Status {
    call3(c, "fmi3EnterStepMode", mask::ENTER_STEP_MODE, |i| {
        i.enter_mode(Mode::StepComplete)
    })
}

/// `fmi3GetOutputDerivatives`: not provided (maxOutputDerivativeOrder = 0).
///
/// # Safety
///
/// None: no pointer is read or written.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    c: Fmi3Instance,
    _vr: *const Fmi3ValueReference,
    _n_vr: usize,
    _order: *const Fmi3Int32,
    _values: *mut Fmi3Float64,
    _n_values: usize,
) -> Fmi3Status {
    call3(
        c,
        "fmi3GetOutputDerivatives",
        mask::GET_OUTPUT_DERIVATIVES,
        |_| Err("not provided (maxOutputDerivativeOrder = 0)".into()),
    )
}

/// `fmi3DoStep`: the inputs are held over the step (FMI 3.0 has no input derivatives; a road
/// jump between communication points is the exact c2 impulse); never asks for an event or to
/// terminate, never returns early. `lastSuccessfulTime` is the FMU's time after the call (its
/// time before, if the step is refused).
///
/// # Safety
///
/// The four output pointers are NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    c: Fmi3Instance,
    current_communication_point: Fmi3Float64,
    communication_step_size: Fmi3Float64,
    _no_set_fmu_state_prior_to_current_communication_point: Fmi3Boolean,
    event_handling_needed: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
    early_return: *mut Fmi3Boolean,
    last_successful_time: *mut Fmi3Float64,
) -> Fmi3Status {
    with3(c, |inst| {
        inst.call_with("fmi3DoStep", mask::DO_STEP, |inst| {
            // SAFETY: writable by the caller's contract.
            let (e, t, r, last) = unsafe {
                (
                    out(event_handling_needed, "eventHandlingNeeded").map_err(boxed)?,
                    out(terminate_simulation, "terminateSimulation").map_err(boxed)?,
                    out(early_return, "earlyReturn").map_err(boxed)?,
                    out(last_successful_time, "lastSuccessfulTime").map_err(boxed)?,
                )
            };
            let result = inst.do_step(current_communication_point, communication_step_size);
            *e = false;
            *t = false;
            *r = false;
            *last = inst.time();
            result
        })
    })
}

/// Every export has its type in [`fmi_types::fmi3::functions`]: a signature that drifts from
/// the shared declaration does not compile.
macro_rules! check_signatures {
    ($($name:ident : $ty:ty),* $(,)?) => {
        $(const _: $ty = $name;)*
    };
}
fmi_types::with_fmi3_functions!(check_signatures);
