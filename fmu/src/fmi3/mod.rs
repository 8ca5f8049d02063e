//! The FMI 3.0 layer: Co-Simulation and Model Exchange over the same model layer
//! ([`crate::model`]) and the same [`crate::instance::Instance`] as FMI 2.0, Reference-FMUs
//! style (one plumbing layer per FMI version):
//!
//! - [`mask`]: the FMI 3.0 state tables as bit masks over [`Mode`], checked at the top of
//!   every call (a call in a wrong state is refused with "Illegal call sequence" logged);
//! - [`exports`]: the `fmi3…` C functions, exported from the same shared library as the
//!   `fmi2…` ones (the names differ), each with a panic guard and a SAFETY comment on every
//!   unsafe block;
//! - [`description`]: the FMI 3.0 `modelDescription.xml`, generated from the one variable
//!   table of [`crate::variables`];
//! - [`package`]: the `.fmu` archives (`binaries/x86_64-linux/`).
//!
//! The model identifiers are FMI 2.0's (`ChangingStiffnessQuarterCar`,
//! `ChangingStiffnessShock`). Each model's instantiation token is made like its FMI 2.0 GUID: a
//! 128-bit FNV-1a hash of its FMI 3.0 description without the token. Instances made by the
//! `fmi3…` functions are refused by the `fmi2…` ones and the other way round, and so are their
//! FMU states (serialized states carry the token's hash).
//!
//! What is not provided (declared so in the description, refused with fmi3Error when called):
//! Scheduled Execution, Event Mode in Co-Simulation (`hasEventMode = false`: an
//! `eventModeUsed = true` instantiation is refused, as the standard requires), intermediate
//! update, early return, output derivatives, configuration mode (no structural parameters:
//! see [`ArrayGroup`]), clocks, per-element dependencies. The models have Float64 variables
//! only: the other types' getters and setters accept only empty lists.
//!
//! **Arrays.** The model layer and FMI 2.0 have scalars only; FMI 3.0 declares the quarter
//! car's damper table as two arrays (`damper_table_velocity`, `damper_table_force`, 16
//! values each, the count in the scalar `damper_points`; `damper_force` is the output). The mapping lives here, once ([`ArrayGroup`],
//! [`scalar_vrs`]): an array is the run of consecutive scalars of the variable table that
//! starts at its value reference.

pub mod description;
pub mod exports;
pub mod package;

use crate::instance::Mode;
use crate::variables::ModelInfo;
use std::borrow::Cow;
use std::sync::OnceLock;

/// Bit masks of the modes in which each FMI 3.0 function may be called (the standard's state
/// machines, sections 3.2 and 4.2, for the states this FMU reaches), with the interfaces it
/// belongs to ([`CS`](mask::CS), [`ME`](mask::ME)). Step Mode is [`Mode::StepComplete`].
pub mod mask {
    use super::Mode::*;
    pub use crate::instance::mask::{CS, ME};
    const BOTH: u32 = CS | ME;
    const ANY: u32 = Instantiated as u32
        | InitializationMode as u32
        | StepComplete as u32
        | Terminated as u32
        | EventMode as u32
        | ContinuousTimeMode as u32;
    /// fmi3SetDebugLogging
    pub const SET_DEBUG_LOGGING: u32 = ANY | BOTH;
    /// fmi3EnterInitializationMode
    pub const ENTER_INITIALIZATION_MODE: u32 = Instantiated as u32 | BOTH;
    /// fmi3ExitInitializationMode
    pub const EXIT_INITIALIZATION_MODE: u32 = InitializationMode as u32 | BOTH;
    /// fmi3EnterEventMode (Model Exchange; Co-Simulation has no Event Mode here)
    pub const ENTER_EVENT_MODE: u32 = ContinuousTimeMode as u32 | ME;
    /// fmi3Terminate
    pub const TERMINATE: u32 =
        StepComplete as u32 | EventMode as u32 | ContinuousTimeMode as u32 | BOTH;
    /// fmi3Reset
    pub const RESET: u32 = ANY | BOTH;
    /// fmi3Get{Type}
    pub const GET: u32 = InitializationMode as u32
        | StepComplete as u32
        | EventMode as u32
        | ContinuousTimeMode as u32
        | Terminated as u32
        | BOTH;
    /// fmi3Set{Type} (which variables may be set in which mode is checked per variable)
    pub const SET: u32 = Instantiated as u32
        | InitializationMode as u32
        | StepComplete as u32
        | EventMode as u32
        | ContinuousTimeMode as u32
        | BOTH;
    /// fmi3Get/Set/FreeFMUState, serialization
    pub const FMU_STATE: u32 = ANY | BOTH;
    /// fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative
    pub const GET_DERIVATIVE: u32 = GET;
    /// fmi3EnterConfigurationMode (no structural parameters: refused in every mode)
    pub const ENTER_CONFIGURATION_MODE: u32 = Instantiated as u32 | StepComplete as u32 | BOTH;
    /// fmi3ExitConfigurationMode (never in Configuration Mode)
    pub const EXIT_CONFIGURATION_MODE: u32 = BOTH;
    /// Clocks, intervals, shifts, model partitions (refused in every mode: no clocks)
    pub const CLOCKS: u32 = ANY | BOTH;
    /// fmi3GetNumberOfVariableDependencies, fmi3GetVariableDependencies (not provided)
    pub const DEPENDENCIES: u32 = InitializationMode as u32
        | StepComplete as u32
        | EventMode as u32
        | ContinuousTimeMode as u32
        | Terminated as u32
        | BOTH;
    /// fmi3UpdateDiscreteStates: as fmi2NewDiscreteStates.
    pub const UPDATE_DISCRETE_STATES: u32 = crate::instance::mask::NEW_DISCRETE_STATES;
    /// fmi3EvaluateDiscreteStates (no discrete states: nothing to evaluate)
    pub const EVALUATE_DISCRETE_STATES: u32 = EventMode as u32 | ContinuousTimeMode as u32 | ME;
    // fmi3EnterContinuousTimeMode, fmi3CompletedIntegratorStep, fmi3SetTime,
    // fmi3SetContinuousStates and (with fmi3GetContinuousStateDerivatives) fmi3GetEventIndicators
    // and fmi3GetContinuousStates: the modes of their FMI 2.0 namesakes.
    pub use crate::instance::mask::{
        COMPLETED_INTEGRATOR_STEP, ENTER_CONTINUOUS_TIME_MODE, GET_CONTINUOUS_STATES,
        SET_CONTINUOUS_STATES, SET_TIME,
    };
    /// fmi3GetNominalsOfContinuousStates
    pub const GET_NOMINALS: u32 =
        Instantiated as u32 | EventMode as u32 | ContinuousTimeMode as u32 | Terminated as u32 | ME;
    /// fmi3GetNumberOfEventIndicators, fmi3GetNumberOfContinuousStates
    pub const GET_NUMBER: u32 = ANY | ME;
    /// fmi3EnterStepMode (only after Event Mode, which Co-Simulation does not use here)
    pub const ENTER_STEP_MODE: u32 = EventMode as u32 | CS;
    /// fmi3DoStep
    pub const DO_STEP: u32 = StepComplete as u32 | CS;
    /// fmi3GetOutputDerivatives (not provided)
    pub const GET_OUTPUT_DERIVATIVES: u32 = StepComplete as u32 | Terminated as u32 | CS;
}

/// The value reference of the independent variable `time` that FMI 3.0 requires in the
/// model description: outside every variable table (whose value references are the indices
/// 0..n), fixed so that it does not move when a table grows. fmi3GetFloat64 gives the FMU's
/// time; it cannot be set.
pub const TIME_VR: u32 = 1000;

/// An FMI 3.0 array variable made of `len` consecutive scalar variables of a model's table:
/// value reference `first` (that of its first element, so the array has the first scalar's
/// value reference) to `first + len - 1`, whose number of used elements is the scalar
/// `count` (a parameter). The element scalars other than the first are not FMI 3.0 variables.
///
/// The size is fixed (`<Dimension start="16"/>`), not a structural parameter: fmpy 0.3.32's
/// `simulate_fmu` never enters Configuration Mode and sizes an array from its structural
/// parameter's start value (`model_description.py`, "resolve dimension variables"), so a
/// structural `damper_points` of 5 would make it refuse a 5-point table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ArrayGroup {
    /// The array's FMI 3.0 name.
    pub name: &'static str,
    /// Value reference of the first element scalar, and so of the array.
    pub first: u32,
    /// Number of elements (the array's fixed dimension).
    pub len: usize,
    /// Value reference of the scalar parameter that says how many elements are used.
    pub count: u32,
    /// The array's description.
    pub description: &'static str,
}

impl ArrayGroup {
    /// The element scalars' value references.
    pub fn elements(&self) -> std::ops::Range<u32> {
        self.first..self.first + self.len as u32
    }
}

/// The quarter car's damper table as FMI 3.0 arrays `damper_table_velocity` and
/// `damper_table_force` (FMI 2.0: `damper_velocity_1…16`, `damper_force_1…16`; the name
/// `damper_force` is the output's).
pub const QUARTER_CAR_ARRAYS: [ArrayGroup; 2] = {
    use crate::quarter_car::{
        TABLE_POINTS, VR_DAMPER_FORCE_1, VR_DAMPER_POINTS, VR_DAMPER_VELOCITY_1,
    };
    [
        ArrayGroup {
            name: "damper_table_velocity",
            first: VR_DAMPER_VELOCITY_1,
            len: TABLE_POINTS,
            count: VR_DAMPER_POINTS,
            description: "Damper table: velocities z1_dot - y_dot of the points (the first \
                          damper_points are used, strictly increasing)",
        },
        ArrayGroup {
            name: "damper_table_force",
            first: VR_DAMPER_FORCE_1,
            len: TABLE_POINTS,
            count: VR_DAMPER_POINTS,
            description: "Damper table: forces at damper_table_velocity (tension positive, as \
                          damper_force)",
        },
    ]
};

/// The FMI 3.0 arrays of `info` (none but the quarter car's damper table).
pub fn arrays(info: &ModelInfo) -> &'static [ArrayGroup] {
    if info.identifier == crate::quarter_car::INFO.identifier {
        &QUARTER_CAR_ARRAYS
    } else {
        &[]
    }
}

/// `message` with the FMI 2.0 scalar names of `info`'s array elements (`damper_force_3`) as
/// FMI 3.0 names them (`damper_table_force[3]`, counted from 1): an FMI 3.0 user never sees
/// the scalar names. The highest index first, so `_1` never matches inside `_16`.
pub fn fmi3_names(info: &ModelInfo, message: &str) -> String {
    let mut out = message.to_string();
    for group in arrays(info) {
        for (k, vr) in group.elements().enumerate().rev() {
            if let Some(v) = info.variable(vr) {
                out = out.replace(v.name, &format!("{}[{}]", group.name, k + 1));
            }
        }
    }
    out
}

/// One FMI 3.0 variable of a model: a scalar of its table, or an [`ArrayGroup`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable3 {
    /// Its value reference (an array's is its first element's).
    pub vr: u32,
    /// The (first) scalar of the variable table: causality, quantity, unit.
    pub scalar: &'static crate::variables::Variable,
    /// The array it is, if it is one.
    pub array: Option<&'static ArrayGroup>,
}

impl Variable3 {
    /// The FMI 3.0 name.
    pub fn name(&self) -> &'static str {
        self.array.map_or(self.scalar.name, |a| a.name)
    }

    /// Number of values (1 for a scalar).
    pub fn size(&self) -> usize {
        self.array.map_or(1, |a| a.len)
    }
}

/// The FMI 3.0 variables of `info` in value-reference order (without `time`): the table's
/// scalars, with each array's element scalars replaced by the array.
pub fn variables(info: &ModelInfo) -> Vec<Variable3> {
    let groups = arrays(info);
    let table = info.variables;
    (0..table.len() as u32)
        .filter_map(|vr| {
            let array = groups.iter().find(|a| a.elements().contains(&vr));
            match array {
                Some(a) if a.first != vr => None,
                _ => Some(Variable3 {
                    vr,
                    scalar: &table[vr as usize],
                    array,
                }),
            }
        })
        .collect()
}

/// The model's scalar value references behind FMI 3.0 value references `vrs` (an array
/// stands for its elements, [`TIME_VR`] for itself) when `n_values` is the sum of their
/// sizes, as the standard requires; an element of an array other than the first is not an FMI
/// 3.0 variable and is refused. Borrows `vrs` when the model has no array among them.
pub fn scalar_vrs<'a>(
    info: &ModelInfo,
    vrs: &'a [u32],
    n_values: usize,
) -> Result<std::borrow::Cow<'a, [u32]>, String> {
    let groups = arrays(info);
    let group = |vr: u32| groups.iter().find(|a| a.elements().contains(&vr));
    if !vrs.iter().any(|&vr| group(vr).is_some()) {
        return if vrs.len() == n_values {
            Ok(vrs.into())
        } else {
            Err(format!(
                "nValues = {n_values} for {} scalar variables: it must be the sum of the \
                 variables' sizes ({})",
                vrs.len(),
                vrs.len()
            ))
        };
    }
    let mut out = Vec::new();
    for &vr in vrs {
        match group(vr) {
            None => out.push(vr),
            Some(a) if a.first == vr => out.extend(a.elements()),
            Some(a) => {
                return Err(format!(
                    "unknown value reference {vr}: FMI 3.0 declares these values as the array \
                     `{}` (value reference {}, {} values); nothing was done",
                    a.name, a.first, a.len
                ))
            }
        }
    }
    if out.len() != n_values {
        return Err(format!(
            "nValues = {n_values}: it must be the sum of the variables' sizes ({}, arrays \
             counted by their elements); nothing was done",
            out.len()
        ));
    }
    Ok(out.into())
}

/// The FMI 3.0 instantiation tokens of this library's models, in the order of
/// [`crate::models`], computed once.
pub fn tokens() -> &'static [String; 3] {
    static TOKENS: OnceLock<[String; 3]> = OnceLock::new();
    TOKENS.get_or_init(|| crate::models().map(description::token))
}

/// The instantiation token of `info` (cached for this library's models).
pub fn instantiation_token(info: &ModelInfo) -> Cow<'static, str> {
    match crate::models().iter().position(|m| *m == info) {
        Some(i) => tokens()[i].as_str().into(),
        None => description::token(info).into(),
    }
}

/// The model whose FMI 3.0 instantiation token is `token`, if it is one of this library's.
pub fn model_for_token(token: &str) -> Option<Box<dyn crate::model::DynModel>> {
    crate::models()
        .into_iter()
        .find(|info| instantiation_token(info) == token)
        .and_then(|info| crate::model::model_for_guid(&crate::guid_of(info)))
}
