//! # fmi-types
//!
//! The FMI 2.0 C ABI as Rust types (and, in [`fmi3`], the FMI 3.0 one), written once from the standard's headers
//! (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`): the platform types, the status codes, the
//! callback functions, the event info of Model Exchange, and the type of every `fmi2…` function.
//!
//! One declaration for the three sides of this workspace: the exporter (`suspension-fmu`, whose
//! exports are checked against [`functions`] at compile time), the test importer and fuzzer
//! (`fmu/tests`) and the rapier plugin's importer (`plugin/src/fmu`). No dependencies.
//!
//! [`Fmi2Status`] is a transparent `int`, not a Rust enum: an importer may receive any integer
//! from a foreign (or hostile) FMU, and reading one that is not a variant would be undefined
//! behaviour for an enum.

#![warn(missing_docs)]
#![no_std]

use core::ffi::{c_char, c_int, c_uint, c_void};

pub mod fmi3;

/// `fmi2Component`: the opaque instance pointer.
pub type Fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the importer's opaque pointer handed back to its callbacks.
pub type Fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: an opaque saved state.
pub type Fmi2FmuState = *mut c_void;
/// `fmi2ValueReference`.
pub type Fmi2ValueReference = c_uint;
/// `fmi2Real`.
pub type Fmi2Real = f64;
/// `fmi2Integer`.
pub type Fmi2Integer = c_int;
/// `fmi2Boolean` (an `int`, 0 false, 1 true).
pub type Fmi2Boolean = c_int;
/// `fmi2Char`.
pub type Fmi2Char = c_char;
/// `fmi2String`.
pub type Fmi2String = *const c_char;
/// `fmi2Byte`.
pub type Fmi2Byte = c_char;

/// `fmi2True`.
pub const FMI2_TRUE: Fmi2Boolean = 1;
/// `fmi2False`.
pub const FMI2_FALSE: Fmi2Boolean = 0;

/// `fmi2Status`: an `int` on the wire. The associated constants are the standard's values.
#[repr(transparent)]
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Fmi2Status(pub c_int);

#[allow(non_upper_case_globals)]
impl Fmi2Status {
    /// `fmi2OK`: all well.
    pub const Ok: Self = Self(0);
    /// `fmi2Warning`: something is not quite right, but the computation can continue.
    pub const Warning: Self = Self(1);
    /// `fmi2Discard`: the call was refused; the instance is as before it.
    pub const Discard: Self = Self(2);
    /// `fmi2Error`: the call failed.
    pub const Error: Self = Self(3);
    /// `fmi2Fatal`: the instance is unusable.
    pub const Fatal: Self = Self(4);
    /// `fmi2Pending`: an asynchronous step is still running.
    pub const Pending: Self = Self(5);

    /// The standard's name (`fmi2OK` …), or "an unknown fmi2Status" for any other integer.
    pub fn name(self) -> &'static str {
        match self.0 {
            0 => "fmi2OK",
            1 => "fmi2Warning",
            2 => "fmi2Discard",
            3 => "fmi2Error",
            4 => "fmi2Fatal",
            5 => "fmi2Pending",
            _ => "an unknown fmi2Status",
        }
    }

    /// Whether it is one of the six values the standard defines.
    pub fn is_known(self) -> bool {
        (0..=5).contains(&self.0)
    }
}

impl core::fmt::Debug for Fmi2Status {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        if self.is_known() {
            f.write_str(self.name())
        } else {
            write!(f, "fmi2Status({})", self.0)
        }
    }
}

impl core::fmt::Display for Fmi2Status {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        core::fmt::Debug::fmt(self, f)
    }
}

/// `fmi2Type`: which interface an instance is created for.
pub type Fmi2Type = c_int;
/// `fmi2ModelExchange`.
pub const FMI2_MODEL_EXCHANGE: Fmi2Type = 0;
/// `fmi2CoSimulation`.
pub const FMI2_CO_SIMULATION: Fmi2Type = 1;

/// `fmi2StatusKind`: what `fmi2Get*Status` is asked about.
pub type Fmi2StatusKind = c_int;
/// `fmi2DoStepStatus`.
pub const FMI2_DO_STEP_STATUS: Fmi2StatusKind = 0;
/// `fmi2PendingStatus`.
pub const FMI2_PENDING_STATUS: Fmi2StatusKind = 1;
/// `fmi2LastSuccessfulTime`.
pub const FMI2_LAST_SUCCESSFUL_TIME: Fmi2StatusKind = 2;
/// `fmi2Terminated`.
pub const FMI2_TERMINATED: Fmi2StatusKind = 3;

/// `fmi2CallbackLogger`: a C variadic `printf`-style logger.
pub type Fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        Fmi2ComponentEnvironment,
        Fmi2String,
        Fmi2Status,
        Fmi2String,
        Fmi2String,
        ...
    ),
>;
/// `fmi2CallbackAllocateMemory`.
pub type Fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
/// `fmi2CallbackFreeMemory`.
pub type Fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
/// `fmi2StepFinished`.
pub type Fmi2StepFinished = Option<unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2Status)>;

/// `fmi2CallbackFunctions`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct Fmi2CallbackFunctions {
    /// Message sink (NULL: the FMU logs nothing).
    pub logger: Fmi2CallbackLogger,
    /// Allocator.
    pub allocate_memory: Fmi2CallbackAllocateMemory,
    /// Deallocator.
    pub free_memory: Fmi2CallbackFreeMemory,
    /// Asynchronous step callback.
    pub step_finished: Fmi2StepFinished,
    /// Handed back as the first argument of `logger`.
    pub component_environment: Fmi2ComponentEnvironment,
}

/// `fmi2EventInfo` (Model Exchange: what `fmi2NewDiscreteStates` reports).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Fmi2EventInfo {
    /// Another event iteration is needed.
    pub new_discrete_states_needed: Fmi2Boolean,
    /// The FMU asks to stop the simulation.
    pub terminate_simulation: Fmi2Boolean,
    /// The nominal values of the continuous states changed.
    pub nominals_of_continuous_states_changed: Fmi2Boolean,
    /// The values of the continuous states changed.
    pub values_of_continuous_states_changed: Fmi2Boolean,
    /// `next_event_time` is defined.
    pub next_event_time_defined: Fmi2Boolean,
    /// The next time event \[s\].
    pub next_event_time: Fmi2Real,
}

/// The type of every FMI 2.0 function (`fmi2FunctionTypes.h`), named `Fmi2<Name>Fn` after
/// `fmi2<Name>`.
pub mod functions {
    use super::*;

    /// `fmi2GetTypesPlatform`.
    pub type Fmi2GetTypesPlatformFn = unsafe extern "C" fn() -> *const c_char;
    /// `fmi2GetVersion`.
    pub type Fmi2GetVersionFn = unsafe extern "C" fn() -> *const c_char;
    /// `fmi2SetDebugLogging`.
    pub type Fmi2SetDebugLoggingFn =
        unsafe extern "C" fn(Fmi2Component, Fmi2Boolean, usize, *const Fmi2String) -> Fmi2Status;
    /// `fmi2Instantiate`.
    pub type Fmi2InstantiateFn = unsafe extern "C" fn(
        Fmi2String,
        Fmi2Type,
        Fmi2String,
        Fmi2String,
        *const Fmi2CallbackFunctions,
        Fmi2Boolean,
        Fmi2Boolean,
    ) -> Fmi2Component;
    /// `fmi2FreeInstance`.
    pub type Fmi2FreeInstanceFn = unsafe extern "C" fn(Fmi2Component);
    /// `fmi2SetupExperiment`.
    pub type Fmi2SetupExperimentFn = unsafe extern "C" fn(
        Fmi2Component,
        Fmi2Boolean,
        Fmi2Real,
        Fmi2Real,
        Fmi2Boolean,
        Fmi2Real,
    ) -> Fmi2Status;
    /// `fmi2EnterInitializationMode`, `fmi2ExitInitializationMode`, `fmi2Terminate`,
    /// `fmi2Reset`, `fmi2CancelStep`, `fmi2EnterEventMode`, `fmi2EnterContinuousTimeMode`.
    pub type Fmi2ComponentFn = unsafe extern "C" fn(Fmi2Component) -> Fmi2Status;
    /// `fmi2GetReal`.
    pub type Fmi2GetRealFn = unsafe extern "C" fn(
        Fmi2Component,
        *const Fmi2ValueReference,
        usize,
        *mut Fmi2Real,
    ) -> Fmi2Status;
    /// `fmi2GetInteger`.
    pub type Fmi2GetIntegerFn = unsafe extern "C" fn(
        Fmi2Component,
        *const Fmi2ValueReference,
        usize,
        *mut Fmi2Integer,
    ) -> Fmi2Status;
    /// `fmi2GetBoolean`.
    pub type Fmi2GetBooleanFn = unsafe extern "C" fn(
        Fmi2Component,
        *const Fmi2ValueReference,
        usize,
        *mut Fmi2Boolean,
    ) -> Fmi2Status;
    /// `fmi2GetString`.
    pub type Fmi2GetStringFn = unsafe extern "C" fn(
        Fmi2Component,
        *const Fmi2ValueReference,
        usize,
        *mut Fmi2String,
    ) -> Fmi2Status;
    /// `fmi2SetReal`.
    pub type Fmi2SetRealFn = unsafe extern "C" fn(
        Fmi2Component,
        *const Fmi2ValueReference,
        usize,
        *const Fmi2Real,
    ) -> Fmi2Status;
    /// `fmi2SetInteger`.
    pub type Fmi2SetIntegerFn = unsafe extern "C" fn(
        Fmi2Component,
        *const Fmi2ValueReference,
        usize,
        *const Fmi2Integer,
    ) -> Fmi2Status;
    /// `fmi2SetBoolean`.
    pub type Fmi2SetBooleanFn = unsafe extern "C" fn(
        Fmi2Component,
        *const Fmi2ValueReference,
        usize,
        *const Fmi2Boolean,
    ) -> Fmi2Status;
    /// `fmi2SetString`.
    pub type Fmi2SetStringFn = unsafe extern "C" fn(
        Fmi2Component,
        *const Fmi2ValueReference,
        usize,
        *const Fmi2String,
    ) -> Fmi2Status;
    /// `fmi2GetFMUstate`.
    pub type Fmi2GetFmuStateFn =
        unsafe extern "C" fn(Fmi2Component, *mut Fmi2FmuState) -> Fmi2Status;
    /// `fmi2SetFMUstate`.
    pub type Fmi2SetFmuStateFn = unsafe extern "C" fn(Fmi2Component, Fmi2FmuState) -> Fmi2Status;
    /// `fmi2FreeFMUstate`.
    pub type Fmi2FreeFmuStateFn =
        unsafe extern "C" fn(Fmi2Component, *mut Fmi2FmuState) -> Fmi2Status;
    /// `fmi2SerializedFMUstateSize`.
    pub type Fmi2SerializedFmuStateSizeFn =
        unsafe extern "C" fn(Fmi2Component, Fmi2FmuState, *mut usize) -> Fmi2Status;
    /// `fmi2SerializeFMUstate`.
    pub type Fmi2SerializeFmuStateFn =
        unsafe extern "C" fn(Fmi2Component, Fmi2FmuState, *mut Fmi2Byte, usize) -> Fmi2Status;
    /// `fmi2DeSerializeFMUstate`.
    pub type Fmi2DeSerializeFmuStateFn = unsafe extern "C" fn(
        Fmi2Component,
        *const Fmi2Byte,
        usize,
        *mut Fmi2FmuState,
    ) -> Fmi2Status;
    /// `fmi2GetDirectionalDerivative`.
    pub type Fmi2GetDirectionalDerivativeFn = unsafe extern "C" fn(
        Fmi2Component,
        *const Fmi2ValueReference,
        usize,
        *const Fmi2ValueReference,
        usize,
        *const Fmi2Real,
        *mut Fmi2Real,
    ) -> Fmi2Status;
    /// `fmi2SetRealInputDerivatives`.
    pub type Fmi2SetRealInputDerivativesFn = unsafe extern "C" fn(
        Fmi2Component,
        *const Fmi2ValueReference,
        usize,
        *const Fmi2Integer,
        *const Fmi2Real,
    ) -> Fmi2Status;
    /// `fmi2GetRealOutputDerivatives`.
    pub type Fmi2GetRealOutputDerivativesFn = unsafe extern "C" fn(
        Fmi2Component,
        *const Fmi2ValueReference,
        usize,
        *const Fmi2Integer,
        *mut Fmi2Real,
    ) -> Fmi2Status;
    /// `fmi2DoStep`.
    pub type Fmi2DoStepFn =
        unsafe extern "C" fn(Fmi2Component, Fmi2Real, Fmi2Real, Fmi2Boolean) -> Fmi2Status;
    /// `fmi2GetStatus`.
    pub type Fmi2GetStatusFn =
        unsafe extern "C" fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Status) -> Fmi2Status;
    /// `fmi2GetRealStatus`.
    pub type Fmi2GetRealStatusFn =
        unsafe extern "C" fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Real) -> Fmi2Status;
    /// `fmi2GetIntegerStatus`.
    pub type Fmi2GetIntegerStatusFn =
        unsafe extern "C" fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Integer) -> Fmi2Status;
    /// `fmi2GetBooleanStatus`.
    pub type Fmi2GetBooleanStatusFn =
        unsafe extern "C" fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Boolean) -> Fmi2Status;
    /// `fmi2GetStringStatus`.
    pub type Fmi2GetStringStatusFn =
        unsafe extern "C" fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2String) -> Fmi2Status;
    /// `fmi2NewDiscreteStates`.
    pub type Fmi2NewDiscreteStatesFn =
        unsafe extern "C" fn(Fmi2Component, *mut Fmi2EventInfo) -> Fmi2Status;
    /// `fmi2CompletedIntegratorStep`.
    pub type Fmi2CompletedIntegratorStepFn = unsafe extern "C" fn(
        Fmi2Component,
        Fmi2Boolean,
        *mut Fmi2Boolean,
        *mut Fmi2Boolean,
    ) -> Fmi2Status;
    /// `fmi2SetTime`.
    pub type Fmi2SetTimeFn = unsafe extern "C" fn(Fmi2Component, Fmi2Real) -> Fmi2Status;
    /// `fmi2SetContinuousStates`.
    pub type Fmi2SetContinuousStatesFn =
        unsafe extern "C" fn(Fmi2Component, *const Fmi2Real, usize) -> Fmi2Status;
    /// `fmi2GetDerivatives`, `fmi2GetEventIndicators`, `fmi2GetContinuousStates`,
    /// `fmi2GetNominalsOfContinuousStates`.
    pub type Fmi2GetRealArrayFn =
        unsafe extern "C" fn(Fmi2Component, *mut Fmi2Real, usize) -> Fmi2Status;
}

/// Calls `$m! { name: Type, … }` with every FMI 2.0 function (common, Co-Simulation, Model
/// Exchange), so that an importer declares its table of loaded functions from this one list.
#[macro_export]
macro_rules! with_fmi2_functions {
    ($m:ident) => {
        $m! {
            fmi2GetTypesPlatform: $crate::functions::Fmi2GetTypesPlatformFn,
            fmi2GetVersion: $crate::functions::Fmi2GetVersionFn,
            fmi2SetDebugLogging: $crate::functions::Fmi2SetDebugLoggingFn,
            fmi2Instantiate: $crate::functions::Fmi2InstantiateFn,
            fmi2FreeInstance: $crate::functions::Fmi2FreeInstanceFn,
            fmi2SetupExperiment: $crate::functions::Fmi2SetupExperimentFn,
            fmi2EnterInitializationMode: $crate::functions::Fmi2ComponentFn,
            fmi2ExitInitializationMode: $crate::functions::Fmi2ComponentFn,
            fmi2Terminate: $crate::functions::Fmi2ComponentFn,
            fmi2Reset: $crate::functions::Fmi2ComponentFn,
            fmi2GetReal: $crate::functions::Fmi2GetRealFn,
            fmi2GetInteger: $crate::functions::Fmi2GetIntegerFn,
            fmi2GetBoolean: $crate::functions::Fmi2GetBooleanFn,
            fmi2GetString: $crate::functions::Fmi2GetStringFn,
            fmi2SetReal: $crate::functions::Fmi2SetRealFn,
            fmi2SetInteger: $crate::functions::Fmi2SetIntegerFn,
            fmi2SetBoolean: $crate::functions::Fmi2SetBooleanFn,
            fmi2SetString: $crate::functions::Fmi2SetStringFn,
            fmi2GetFMUstate: $crate::functions::Fmi2GetFmuStateFn,
            fmi2SetFMUstate: $crate::functions::Fmi2SetFmuStateFn,
            fmi2FreeFMUstate: $crate::functions::Fmi2FreeFmuStateFn,
            fmi2SerializedFMUstateSize: $crate::functions::Fmi2SerializedFmuStateSizeFn,
            fmi2SerializeFMUstate: $crate::functions::Fmi2SerializeFmuStateFn,
            fmi2DeSerializeFMUstate: $crate::functions::Fmi2DeSerializeFmuStateFn,
            fmi2GetDirectionalDerivative: $crate::functions::Fmi2GetDirectionalDerivativeFn,
            fmi2SetRealInputDerivatives: $crate::functions::Fmi2SetRealInputDerivativesFn,
            fmi2GetRealOutputDerivatives: $crate::functions::Fmi2GetRealOutputDerivativesFn,
            fmi2DoStep: $crate::functions::Fmi2DoStepFn,
            fmi2CancelStep: $crate::functions::Fmi2ComponentFn,
            fmi2GetStatus: $crate::functions::Fmi2GetStatusFn,
            fmi2GetRealStatus: $crate::functions::Fmi2GetRealStatusFn,
            fmi2GetIntegerStatus: $crate::functions::Fmi2GetIntegerStatusFn,
            fmi2GetBooleanStatus: $crate::functions::Fmi2GetBooleanStatusFn,
            fmi2GetStringStatus: $crate::functions::Fmi2GetStringStatusFn,
            fmi2EnterEventMode: $crate::functions::Fmi2ComponentFn,
            fmi2NewDiscreteStates: $crate::functions::Fmi2NewDiscreteStatesFn,
            fmi2EnterContinuousTimeMode: $crate::functions::Fmi2ComponentFn,
            fmi2CompletedIntegratorStep: $crate::functions::Fmi2CompletedIntegratorStepFn,
            fmi2SetTime: $crate::functions::Fmi2SetTimeFn,
            fmi2SetContinuousStates: $crate::functions::Fmi2SetContinuousStatesFn,
            fmi2GetDerivatives: $crate::functions::Fmi2GetRealArrayFn,
            fmi2GetEventIndicators: $crate::functions::Fmi2GetRealArrayFn,
            fmi2GetContinuousStates: $crate::functions::Fmi2GetRealArrayFn,
            fmi2GetNominalsOfContinuousStates: $crate::functions::Fmi2GetRealArrayFn,
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn abi_sizes_are_the_c_ones() {
        assert_eq!(
            core::mem::size_of::<Fmi2Status>(),
            core::mem::size_of::<c_int>()
        );
        // Five pointers (Option of a fn pointer is a nullable pointer).
        assert_eq!(
            core::mem::size_of::<Fmi2CallbackFunctions>(),
            5 * core::mem::size_of::<*const c_void>()
        );
        // Five ints, padding, one double.
        assert_eq!(core::mem::size_of::<Fmi2EventInfo>(), 32);
        assert_eq!(core::mem::offset_of!(Fmi2EventInfo, next_event_time), 24);
    }

    #[test]
    fn statuses_have_the_standards_values_and_names() {
        let all = [
            Fmi2Status::Ok,
            Fmi2Status::Warning,
            Fmi2Status::Discard,
            Fmi2Status::Error,
            Fmi2Status::Fatal,
            Fmi2Status::Pending,
        ];
        for (i, s) in all.iter().enumerate() {
            assert_eq!(s.0, i as c_int);
            assert!(s.is_known());
        }
        assert_eq!(Fmi2Status::Error.name(), "fmi2Error");
        assert!(!Fmi2Status(7).is_known());
        assert_eq!(Fmi2Status(7).name(), "an unknown fmi2Status");
    }
}
