//! The FMI 3.0 C ABI as Rust types, written from the standard's headers
//! (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`): the platform types, the status codes, the
//! logger callback and the type of every `fmi3…` function.
//!
//! As for FMI 2.0, [`Fmi3Status`] is a transparent `int` (any integer may come back from a
//! foreign FMU). `fmi3Boolean` is C's `bool`, one byte.

use core::ffi::{c_char, c_int, c_void};

/// `fmi3Instance`: the opaque instance pointer.
pub type Fmi3Instance = *mut c_void;
/// `fmi3InstanceEnvironment`: the importer's pointer handed back to its callbacks.
pub type Fmi3InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`: an opaque saved state.
pub type Fmi3FmuState = *mut c_void;
/// `fmi3ValueReference`.
pub type Fmi3ValueReference = u32;
/// `fmi3Float32`.
pub type Fmi3Float32 = f32;
/// `fmi3Float64`.
pub type Fmi3Float64 = f64;
/// `fmi3Int8`.
pub type Fmi3Int8 = i8;
/// `fmi3UInt8`.
pub type Fmi3UInt8 = u8;
/// `fmi3Int16`.
pub type Fmi3Int16 = i16;
/// `fmi3UInt16`.
pub type Fmi3UInt16 = u16;
/// `fmi3Int32`.
pub type Fmi3Int32 = i32;
/// `fmi3UInt32`.
pub type Fmi3UInt32 = u32;
/// `fmi3Int64`.
pub type Fmi3Int64 = i64;
/// `fmi3UInt64`.
pub type Fmi3UInt64 = u64;
/// `fmi3Boolean` (C `bool`).
pub type Fmi3Boolean = bool;
/// `fmi3Char`.
pub type Fmi3Char = c_char;
/// `fmi3String`.
pub type Fmi3String = *const c_char;
/// `fmi3Byte`.
pub type Fmi3Byte = u8;
/// `fmi3Binary`.
pub type Fmi3Binary = *const u8;
/// `fmi3Clock` (C `bool`).
pub type Fmi3Clock = bool;

/// `fmi3Status`: an `int` on the wire (the standard's values as associated constants).
#[repr(transparent)]
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Fmi3Status(pub c_int);

#[allow(non_upper_case_globals)]
impl Fmi3Status {
    /// `fmi3OK`.
    pub const Ok: Self = Self(0);
    /// `fmi3Warning`.
    pub const Warning: Self = Self(1);
    /// `fmi3Discard`.
    pub const Discard: Self = Self(2);
    /// `fmi3Error`.
    pub const Error: Self = Self(3);
    /// `fmi3Fatal`.
    pub const Fatal: Self = Self(4);

    /// The standard's name (`fmi3OK` …), or "an unknown fmi3Status" for any other integer.
    pub fn name(self) -> &'static str {
        match self.0 {
            0 => "fmi3OK",
            1 => "fmi3Warning",
            2 => "fmi3Discard",
            3 => "fmi3Error",
            4 => "fmi3Fatal",
            _ => "an unknown fmi3Status",
        }
    }

    /// Whether it is one of the five values the standard defines.
    pub fn is_known(self) -> bool {
        (0..=4).contains(&self.0)
    }
}

impl From<crate::Fmi2Status> for Fmi3Status {
    /// The same outcome: fmi2OK … fmi2Fatal have fmi3's values (fmi2Pending has no
    /// counterpart and becomes fmi3Error).
    #[inline]
    fn from(s: crate::Fmi2Status) -> Self {
        if (0..=4).contains(&s.0) {
            Self(s.0)
        } else {
            Self::Error
        }
    }
}

impl core::fmt::Debug for Fmi3Status {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        if self.is_known() {
            f.write_str(self.name())
        } else {
            write!(f, "fmi3Status({})", self.0)
        }
    }
}

impl core::fmt::Display for Fmi3Status {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        core::fmt::Debug::fmt(self, f)
    }
}

/// `fmi3DependencyKind`.
pub type Fmi3DependencyKind = c_int;
/// `fmi3IntervalQualifier`.
pub type Fmi3IntervalQualifier = c_int;

/// `fmi3LogMessageCallback`: (environment, status, category, message), no format string.
pub type Fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(Fmi3InstanceEnvironment, Fmi3Status, Fmi3String, Fmi3String)>;
/// `fmi3IntermediateUpdateCallback` (Co-Simulation).
pub type Fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        Fmi3InstanceEnvironment,
        Fmi3Float64,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Float64,
    ),
>;
/// `fmi3ClockUpdateCallback` (Scheduled Execution).
pub type Fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(Fmi3InstanceEnvironment)>;
/// `fmi3LockPreemptionCallback`, `fmi3UnlockPreemptionCallback`.
pub type Fmi3PreemptionCallback = Option<unsafe extern "C" fn()>;

/// The type of every FMI 3.0 function (`fmi3FunctionTypes.h`), named `Fmi3<Name>Fn` after
/// `fmi3<Name>TYPE`; functions of one shape share a type (`Fmi3InstanceFn`, `Fmi3Get<T>Fn` …).
pub mod functions {
    use super::*;

    /// `fmi3GetVersion`.
    pub type Fmi3GetVersionFn = unsafe extern "C" fn() -> *const c_char;
    /// `fmi3SetDebugLogging`.
    pub type Fmi3SetDebugLoggingFn =
        unsafe extern "C" fn(Fmi3Instance, Fmi3Boolean, usize, *const Fmi3String) -> Fmi3Status;
    /// `fmi3InstantiateModelExchange`.
    pub type Fmi3InstantiateModelExchangeFn = unsafe extern "C" fn(
        Fmi3String,
        Fmi3String,
        Fmi3String,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3InstanceEnvironment,
        Fmi3LogMessageCallback,
    ) -> Fmi3Instance;
    /// `fmi3InstantiateCoSimulation`.
    pub type Fmi3InstantiateCoSimulationFn = unsafe extern "C" fn(
        Fmi3String,
        Fmi3String,
        Fmi3String,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        *const Fmi3ValueReference,
        usize,
        Fmi3InstanceEnvironment,
        Fmi3LogMessageCallback,
        Fmi3IntermediateUpdateCallback,
    ) -> Fmi3Instance;
    /// `fmi3InstantiateScheduledExecution`.
    pub type Fmi3InstantiateScheduledExecutionFn = unsafe extern "C" fn(
        Fmi3String,
        Fmi3String,
        Fmi3String,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3InstanceEnvironment,
        Fmi3LogMessageCallback,
        Fmi3ClockUpdateCallback,
        Fmi3PreemptionCallback,
        Fmi3PreemptionCallback,
    ) -> Fmi3Instance;
    /// `fmi3FreeInstance`.
    pub type Fmi3FreeInstanceFn = unsafe extern "C" fn(Fmi3Instance);
    /// `fmi3EnterInitializationMode`.
    pub type Fmi3EnterInitializationModeFn = unsafe extern "C" fn(
        Fmi3Instance,
        Fmi3Boolean,
        Fmi3Float64,
        Fmi3Float64,
        Fmi3Boolean,
        Fmi3Float64,
    ) -> Fmi3Status;
    /// Functions of the instance alone (`fmi3ExitInitializationMode`, `fmi3EnterEventMode`,
    /// `fmi3Terminate`, `fmi3Reset`, `fmi3EnterConfigurationMode`,
    /// `fmi3ExitConfigurationMode`, `fmi3EvaluateDiscreteStates`,
    /// `fmi3EnterContinuousTimeMode`, `fmi3EnterStepMode`).
    pub type Fmi3InstanceFn = unsafe extern "C" fn(Fmi3Instance) -> Fmi3Status;
    /// `fmi3Get<T>` for a value type `T` (all but Binary and Clock).
    pub type Fmi3GetFn<T> = unsafe extern "C" fn(
        Fmi3Instance,
        *const Fmi3ValueReference,
        usize,
        *mut T,
        usize,
    ) -> Fmi3Status;
    /// `fmi3Set<T>` for a value type `T` (all but Binary and Clock).
    pub type Fmi3SetFn<T> = unsafe extern "C" fn(
        Fmi3Instance,
        *const Fmi3ValueReference,
        usize,
        *const T,
        usize,
    ) -> Fmi3Status;
    /// `fmi3GetBinary`.
    pub type Fmi3GetBinaryFn = unsafe extern "C" fn(
        Fmi3Instance,
        *const Fmi3ValueReference,
        usize,
        *mut usize,
        *mut Fmi3Binary,
        usize,
    ) -> Fmi3Status;
    /// `fmi3SetBinary`.
    pub type Fmi3SetBinaryFn = unsafe extern "C" fn(
        Fmi3Instance,
        *const Fmi3ValueReference,
        usize,
        *const usize,
        *const Fmi3Binary,
        usize,
    ) -> Fmi3Status;
    /// `fmi3GetClock`.
    pub type Fmi3GetClockFn = unsafe extern "C" fn(
        Fmi3Instance,
        *const Fmi3ValueReference,
        usize,
        *mut Fmi3Clock,
    ) -> Fmi3Status;
    /// `fmi3SetClock`.
    pub type Fmi3SetClockFn = unsafe extern "C" fn(
        Fmi3Instance,
        *const Fmi3ValueReference,
        usize,
        *const Fmi3Clock,
    ) -> Fmi3Status;
    /// `fmi3GetNumberOfVariableDependencies`.
    pub type Fmi3GetNumberOfVariableDependenciesFn =
        unsafe extern "C" fn(Fmi3Instance, Fmi3ValueReference, *mut usize) -> Fmi3Status;
    /// `fmi3GetVariableDependencies`.
    pub type Fmi3GetVariableDependenciesFn = unsafe extern "C" fn(
        Fmi3Instance,
        Fmi3ValueReference,
        *mut usize,
        *mut Fmi3ValueReference,
        *mut usize,
        *mut Fmi3DependencyKind,
        usize,
    ) -> Fmi3Status;
    /// `fmi3GetFMUState`.
    pub type Fmi3GetFmuStateFn =
        unsafe extern "C" fn(Fmi3Instance, *mut Fmi3FmuState) -> Fmi3Status;
    /// `fmi3SetFMUState`.
    pub type Fmi3SetFmuStateFn = unsafe extern "C" fn(Fmi3Instance, Fmi3FmuState) -> Fmi3Status;
    /// `fmi3FreeFMUState`.
    pub type Fmi3FreeFmuStateFn =
        unsafe extern "C" fn(Fmi3Instance, *mut Fmi3FmuState) -> Fmi3Status;
    /// `fmi3SerializedFMUStateSize`.
    pub type Fmi3SerializedFmuStateSizeFn =
        unsafe extern "C" fn(Fmi3Instance, Fmi3FmuState, *mut usize) -> Fmi3Status;
    /// `fmi3SerializeFMUState`.
    pub type Fmi3SerializeFmuStateFn =
        unsafe extern "C" fn(Fmi3Instance, Fmi3FmuState, *mut Fmi3Byte, usize) -> Fmi3Status;
    /// `fmi3DeserializeFMUState`.
    pub type Fmi3DeserializeFmuStateFn =
        unsafe extern "C" fn(Fmi3Instance, *const Fmi3Byte, usize, *mut Fmi3FmuState) -> Fmi3Status;
    /// `fmi3GetDirectionalDerivative`, `fmi3GetAdjointDerivative`.
    pub type Fmi3GetDerivativeFn = unsafe extern "C" fn(
        Fmi3Instance,
        *const Fmi3ValueReference,
        usize,
        *const Fmi3ValueReference,
        usize,
        *const Fmi3Float64,
        usize,
        *mut Fmi3Float64,
        usize,
    ) -> Fmi3Status;
    /// `fmi3GetIntervalDecimal`.
    pub type Fmi3GetIntervalDecimalFn = unsafe extern "C" fn(
        Fmi3Instance,
        *const Fmi3ValueReference,
        usize,
        *mut Fmi3Float64,
        *mut Fmi3IntervalQualifier,
    ) -> Fmi3Status;
    /// `fmi3GetIntervalFraction`.
    pub type Fmi3GetIntervalFractionFn = unsafe extern "C" fn(
        Fmi3Instance,
        *const Fmi3ValueReference,
        usize,
        *mut Fmi3UInt64,
        *mut Fmi3UInt64,
        *mut Fmi3IntervalQualifier,
    ) -> Fmi3Status;
    /// `fmi3GetShiftDecimal`.
    pub type Fmi3GetShiftDecimalFn = unsafe extern "C" fn(
        Fmi3Instance,
        *const Fmi3ValueReference,
        usize,
        *mut Fmi3Float64,
    ) -> Fmi3Status;
    /// `fmi3GetShiftFraction`.
    pub type Fmi3GetShiftFractionFn = unsafe extern "C" fn(
        Fmi3Instance,
        *const Fmi3ValueReference,
        usize,
        *mut Fmi3UInt64,
        *mut Fmi3UInt64,
    ) -> Fmi3Status;
    /// `fmi3SetIntervalDecimal`, `fmi3SetShiftDecimal`.
    pub type Fmi3SetDecimalFn = unsafe extern "C" fn(
        Fmi3Instance,
        *const Fmi3ValueReference,
        usize,
        *const Fmi3Float64,
    ) -> Fmi3Status;
    /// `fmi3SetIntervalFraction`, `fmi3SetShiftFraction`.
    pub type Fmi3SetFractionFn = unsafe extern "C" fn(
        Fmi3Instance,
        *const Fmi3ValueReference,
        usize,
        *const Fmi3UInt64,
        *const Fmi3UInt64,
    ) -> Fmi3Status;
    /// `fmi3UpdateDiscreteStates`.
    pub type Fmi3UpdateDiscreteStatesFn = unsafe extern "C" fn(
        Fmi3Instance,
        *mut Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Float64,
    ) -> Fmi3Status;
    /// `fmi3CompletedIntegratorStep`.
    pub type Fmi3CompletedIntegratorStepFn = unsafe extern "C" fn(
        Fmi3Instance,
        Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Boolean,
    ) -> Fmi3Status;
    /// `fmi3SetTime`.
    pub type Fmi3SetTimeFn = unsafe extern "C" fn(Fmi3Instance, Fmi3Float64) -> Fmi3Status;
    /// `fmi3SetContinuousStates`.
    pub type Fmi3SetContinuousStatesFn =
        unsafe extern "C" fn(Fmi3Instance, *const Fmi3Float64, usize) -> Fmi3Status;
    /// `fmi3GetContinuousStateDerivatives`, `fmi3GetEventIndicators`,
    /// `fmi3GetContinuousStates`, `fmi3GetNominalsOfContinuousStates`.
    pub type Fmi3GetFloat64ArrayFn =
        unsafe extern "C" fn(Fmi3Instance, *mut Fmi3Float64, usize) -> Fmi3Status;
    /// `fmi3GetNumberOfEventIndicators`, `fmi3GetNumberOfContinuousStates`.
    pub type Fmi3GetNumberFn = unsafe extern "C" fn(Fmi3Instance, *mut usize) -> Fmi3Status;
    /// `fmi3GetOutputDerivatives`.
    pub type Fmi3GetOutputDerivativesFn = unsafe extern "C" fn(
        Fmi3Instance,
        *const Fmi3ValueReference,
        usize,
        *const Fmi3Int32,
        *mut Fmi3Float64,
        usize,
    ) -> Fmi3Status;
    /// `fmi3DoStep`.
    pub type Fmi3DoStepFn = unsafe extern "C" fn(
        Fmi3Instance,
        Fmi3Float64,
        Fmi3Float64,
        Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Float64,
    ) -> Fmi3Status;
    /// `fmi3ActivateModelPartition`.
    pub type Fmi3ActivateModelPartitionFn =
        unsafe extern "C" fn(Fmi3Instance, Fmi3ValueReference, Fmi3Float64) -> Fmi3Status;
}

/// Calls `$m! { name: Type, … }` with every FMI 3.0 function, so that the exporter checks its
/// exports and an importer declares its table of loaded functions from this one list.
#[macro_export]
macro_rules! with_fmi3_functions {
    ($m:ident) => {
        $m! {
            fmi3GetVersion: $crate::fmi3::functions::Fmi3GetVersionFn,
            fmi3SetDebugLogging: $crate::fmi3::functions::Fmi3SetDebugLoggingFn,
            fmi3InstantiateModelExchange: $crate::fmi3::functions::Fmi3InstantiateModelExchangeFn,
            fmi3InstantiateCoSimulation: $crate::fmi3::functions::Fmi3InstantiateCoSimulationFn,
            fmi3InstantiateScheduledExecution: $crate::fmi3::functions::Fmi3InstantiateScheduledExecutionFn,
            fmi3FreeInstance: $crate::fmi3::functions::Fmi3FreeInstanceFn,
            fmi3EnterInitializationMode: $crate::fmi3::functions::Fmi3EnterInitializationModeFn,
            fmi3ExitInitializationMode: $crate::fmi3::functions::Fmi3InstanceFn,
            fmi3EnterEventMode: $crate::fmi3::functions::Fmi3InstanceFn,
            fmi3Terminate: $crate::fmi3::functions::Fmi3InstanceFn,
            fmi3Reset: $crate::fmi3::functions::Fmi3InstanceFn,
            fmi3GetFloat32: $crate::fmi3::functions::Fmi3GetFn<$crate::fmi3::Fmi3Float32>,
            fmi3GetFloat64: $crate::fmi3::functions::Fmi3GetFn<$crate::fmi3::Fmi3Float64>,
            fmi3GetInt8: $crate::fmi3::functions::Fmi3GetFn<$crate::fmi3::Fmi3Int8>,
            fmi3GetUInt8: $crate::fmi3::functions::Fmi3GetFn<$crate::fmi3::Fmi3UInt8>,
            fmi3GetInt16: $crate::fmi3::functions::Fmi3GetFn<$crate::fmi3::Fmi3Int16>,
            fmi3GetUInt16: $crate::fmi3::functions::Fmi3GetFn<$crate::fmi3::Fmi3UInt16>,
            fmi3GetInt32: $crate::fmi3::functions::Fmi3GetFn<$crate::fmi3::Fmi3Int32>,
            fmi3GetUInt32: $crate::fmi3::functions::Fmi3GetFn<$crate::fmi3::Fmi3UInt32>,
            fmi3GetInt64: $crate::fmi3::functions::Fmi3GetFn<$crate::fmi3::Fmi3Int64>,
            fmi3GetUInt64: $crate::fmi3::functions::Fmi3GetFn<$crate::fmi3::Fmi3UInt64>,
            fmi3GetBoolean: $crate::fmi3::functions::Fmi3GetFn<$crate::fmi3::Fmi3Boolean>,
            fmi3GetString: $crate::fmi3::functions::Fmi3GetFn<$crate::fmi3::Fmi3String>,
            fmi3GetBinary: $crate::fmi3::functions::Fmi3GetBinaryFn,
            fmi3GetClock: $crate::fmi3::functions::Fmi3GetClockFn,
            fmi3SetFloat32: $crate::fmi3::functions::Fmi3SetFn<$crate::fmi3::Fmi3Float32>,
            fmi3SetFloat64: $crate::fmi3::functions::Fmi3SetFn<$crate::fmi3::Fmi3Float64>,
            fmi3SetInt8: $crate::fmi3::functions::Fmi3SetFn<$crate::fmi3::Fmi3Int8>,
            fmi3SetUInt8: $crate::fmi3::functions::Fmi3SetFn<$crate::fmi3::Fmi3UInt8>,
            fmi3SetInt16: $crate::fmi3::functions::Fmi3SetFn<$crate::fmi3::Fmi3Int16>,
            fmi3SetUInt16: $crate::fmi3::functions::Fmi3SetFn<$crate::fmi3::Fmi3UInt16>,
            fmi3SetInt32: $crate::fmi3::functions::Fmi3SetFn<$crate::fmi3::Fmi3Int32>,
            fmi3SetUInt32: $crate::fmi3::functions::Fmi3SetFn<$crate::fmi3::Fmi3UInt32>,
            fmi3SetInt64: $crate::fmi3::functions::Fmi3SetFn<$crate::fmi3::Fmi3Int64>,
            fmi3SetUInt64: $crate::fmi3::functions::Fmi3SetFn<$crate::fmi3::Fmi3UInt64>,
            fmi3SetBoolean: $crate::fmi3::functions::Fmi3SetFn<$crate::fmi3::Fmi3Boolean>,
            fmi3SetString: $crate::fmi3::functions::Fmi3SetFn<$crate::fmi3::Fmi3String>,
            fmi3SetBinary: $crate::fmi3::functions::Fmi3SetBinaryFn,
            fmi3SetClock: $crate::fmi3::functions::Fmi3SetClockFn,
            fmi3GetNumberOfVariableDependencies: $crate::fmi3::functions::Fmi3GetNumberOfVariableDependenciesFn,
            fmi3GetVariableDependencies: $crate::fmi3::functions::Fmi3GetVariableDependenciesFn,
            fmi3GetFMUState: $crate::fmi3::functions::Fmi3GetFmuStateFn,
            fmi3SetFMUState: $crate::fmi3::functions::Fmi3SetFmuStateFn,
            fmi3FreeFMUState: $crate::fmi3::functions::Fmi3FreeFmuStateFn,
            fmi3SerializedFMUStateSize: $crate::fmi3::functions::Fmi3SerializedFmuStateSizeFn,
            fmi3SerializeFMUState: $crate::fmi3::functions::Fmi3SerializeFmuStateFn,
            fmi3DeserializeFMUState: $crate::fmi3::functions::Fmi3DeserializeFmuStateFn,
            fmi3GetDirectionalDerivative: $crate::fmi3::functions::Fmi3GetDerivativeFn,
            fmi3GetAdjointDerivative: $crate::fmi3::functions::Fmi3GetDerivativeFn,
            fmi3EnterConfigurationMode: $crate::fmi3::functions::Fmi3InstanceFn,
            fmi3ExitConfigurationMode: $crate::fmi3::functions::Fmi3InstanceFn,
            fmi3GetIntervalDecimal: $crate::fmi3::functions::Fmi3GetIntervalDecimalFn,
            fmi3GetIntervalFraction: $crate::fmi3::functions::Fmi3GetIntervalFractionFn,
            fmi3GetShiftDecimal: $crate::fmi3::functions::Fmi3GetShiftDecimalFn,
            fmi3GetShiftFraction: $crate::fmi3::functions::Fmi3GetShiftFractionFn,
            fmi3SetIntervalDecimal: $crate::fmi3::functions::Fmi3SetDecimalFn,
            fmi3SetIntervalFraction: $crate::fmi3::functions::Fmi3SetFractionFn,
            fmi3SetShiftDecimal: $crate::fmi3::functions::Fmi3SetDecimalFn,
            fmi3SetShiftFraction: $crate::fmi3::functions::Fmi3SetFractionFn,
            fmi3EvaluateDiscreteStates: $crate::fmi3::functions::Fmi3InstanceFn,
            fmi3UpdateDiscreteStates: $crate::fmi3::functions::Fmi3UpdateDiscreteStatesFn,
            fmi3EnterContinuousTimeMode: $crate::fmi3::functions::Fmi3InstanceFn,
            fmi3CompletedIntegratorStep: $crate::fmi3::functions::Fmi3CompletedIntegratorStepFn,
            fmi3SetTime: $crate::fmi3::functions::Fmi3SetTimeFn,
            fmi3SetContinuousStates: $crate::fmi3::functions::Fmi3SetContinuousStatesFn,
            fmi3GetContinuousStateDerivatives: $crate::fmi3::functions::Fmi3GetFloat64ArrayFn,
            fmi3GetEventIndicators: $crate::fmi3::functions::Fmi3GetFloat64ArrayFn,
            fmi3GetContinuousStates: $crate::fmi3::functions::Fmi3GetFloat64ArrayFn,
            fmi3GetNominalsOfContinuousStates: $crate::fmi3::functions::Fmi3GetFloat64ArrayFn,
            fmi3GetNumberOfEventIndicators: $crate::fmi3::functions::Fmi3GetNumberFn,
            fmi3GetNumberOfContinuousStates: $crate::fmi3::functions::Fmi3GetNumberFn,
            fmi3EnterStepMode: $crate::fmi3::functions::Fmi3InstanceFn,
            fmi3GetOutputDerivatives: $crate::fmi3::functions::Fmi3GetOutputDerivativesFn,
            fmi3DoStep: $crate::fmi3::functions::Fmi3DoStepFn,
            fmi3ActivateModelPartition: $crate::fmi3::functions::Fmi3ActivateModelPartitionFn,
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn abi_sizes_are_the_c_ones() {
        assert_eq!(
            core::mem::size_of::<Fmi3Status>(),
            core::mem::size_of::<c_int>()
        );
        // C99 bool is one byte on every platform the FMUs are built for.
        assert_eq!(core::mem::size_of::<Fmi3Boolean>(), 1);
        assert_eq!(
            core::mem::size_of::<Fmi3LogMessageCallback>(),
            core::mem::size_of::<*const c_void>()
        );
    }

    #[test]
    fn statuses_have_the_standards_values_and_map_from_fmi2() {
        let all = [
            Fmi3Status::Ok,
            Fmi3Status::Warning,
            Fmi3Status::Discard,
            Fmi3Status::Error,
            Fmi3Status::Fatal,
        ];
        for (i, s) in all.iter().enumerate() {
            assert_eq!(s.0, i as c_int);
            assert_eq!(Fmi3Status::from(crate::Fmi2Status(i as c_int)), *s);
        }
        assert_eq!(
            Fmi3Status::from(crate::Fmi2Status::Pending),
            Fmi3Status::Error
        );
        assert_eq!(Fmi3Status(9).name(), "an unknown fmi3Status");
    }
}
