//! One FMU instance: the FMI 2.0 layer — the co-simulation and model-exchange state machines,
//! value-reference dispatch, input derivatives, continuous states, directional derivatives,
//! logging and FMU state — around a [`DynModel`] (the version-independent model layer of
//! [`crate::model`]). Nothing here is model physics. The FMI 3.0 layer ([`crate::fmi3`]) uses
//! the same instance: its state machine maps onto the same [`Mode`]s (FMI 3.0's Step Mode is
//! [`Mode::StepComplete`]) with masks of its own, and its instances log through
//! [`Logger::Fmi3`].
//!
//! Every call is checked against the state machine first (a bit mask per function, as in the
//! standard's table); a refused call returns [`Fmi2Status::Error`] with the reason logged and
//! leaves the instance exactly as it was, so the importer may go on using it. Every value is
//! checked against the core's input domain ([`suspension::domain`]) before it is used: an
//! argument outside it is refused, so the model never computes with a number it cannot handle.
//! A call that changes more than one thing runs as a transaction ([`Instance::transaction`]):
//! on error the saved fields and model state are put back directly, never by re-running the
//! failed path.

use crate::fmi2::{Fmi2CallbackLogger, Fmi2ComponentEnvironment, Fmi2Status};
use crate::model::{boxed, DynModel, HeldStep};
use crate::variables::{fmt_number, fnv1a_128, Causality, ModelInfo};
use fmi_types::fmi3::{Fmi3InstanceEnvironment, Fmi3LogMessageCallback, Fmi3Status};
use std::ffi::CString;
use suspension::domain::Quantity;

/// The log categories (name, description), in the order of the model description.
pub const LOG_CATEGORIES: [(&str, &str); 6] = [
    (
        "logEvents",
        "Mode changes: instantiation, initialisation, termination, reset, FMU state",
    ),
    ("logStatusWarning", "Calls that return fmi2Warning"),
    ("logStatusDiscard", "Calls that return fmi2Discard"),
    (
        "logStatusError",
        "Calls that return fmi2Error, with the reason",
    ),
    ("logStatusFatal", "Calls that return fmi2Fatal"),
    ("logAll", "Everything, including every fmi2DoStep"),
];

/// Index of a category in [`LOG_CATEGORIES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogCategory {
    /// `logEvents`
    Events = 0,
    /// `logStatusWarning`
    Warning = 1,
    /// `logStatusDiscard`
    Discard = 2,
    /// `logStatusError`
    Error = 3,
    /// `logStatusFatal`
    Fatal = 4,
    /// `logAll`
    All = 5,
}

/// Which FMI 2.0 interface an instance was created for (`fmi2Instantiate`'s fmuType).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    /// fmi2CoSimulation: the FMU steps itself (fmi2DoStep).
    CoSimulation,
    /// fmi2ModelExchange: the importer integrates the continuous states.
    ModelExchange,
}

impl Interface {
    /// The interface's bit in the [`mask`]s.
    fn bit(self) -> u32 {
        match self {
            Interface::CoSimulation => mask::CS,
            Interface::ModelExchange => mask::ME,
        }
    }
}

/// The states of the co-simulation and model-exchange state machines, each one bit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated = 1 << 0,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode = 1 << 1,
    /// Stepping.
    StepComplete = 1 << 2,
    /// A step failed (never entered: a failing step is refused and leaves StepComplete).
    StepFailed = 1 << 3,
    /// After fmi2Terminate.
    Terminated = 1 << 4,
    /// Model Exchange: after fmi2ExitInitializationMode or fmi2EnterEventMode.
    EventMode = 1 << 5,
    /// Model Exchange: after fmi2EnterContinuousTimeMode.
    ContinuousTimeMode = 1 << 6,
}

impl Mode {
    fn code(self) -> f64 {
        (self as u32) as f64
    }

    fn from_code(c: f64) -> Option<Self> {
        [
            Mode::Instantiated,
            Mode::InitializationMode,
            Mode::StepComplete,
            Mode::StepFailed,
            Mode::Terminated,
            Mode::EventMode,
            Mode::ContinuousTimeMode,
        ]
        .into_iter()
        .find(|m| m.code() == c)
    }

    /// Whether an instance of `interface` can be in this mode.
    fn of(self, interface: Interface) -> bool {
        match self {
            Mode::StepComplete | Mode::StepFailed => interface == Interface::CoSimulation,
            Mode::EventMode | Mode::ContinuousTimeMode => interface == Interface::ModelExchange,
            _ => true,
        }
    }
}

/// Bit masks of the modes in which each function may be called (the standard's state tables,
/// sections 3.2.3 and 4.2.4), with the interfaces it belongs to ([`CS`](mask::CS), [`ME`](mask::ME)).
pub mod mask {
    use super::Mode::*;
    /// The function belongs to Co-Simulation.
    pub const CS: u32 = 1 << 16;
    /// The function belongs to Model Exchange.
    pub const ME: u32 = 1 << 17;
    const BOTH: u32 = CS | ME;
    const ALL: u32 = Instantiated as u32
        | InitializationMode as u32
        | StepComplete as u32
        | StepFailed as u32
        | Terminated as u32
        | EventMode as u32
        | ContinuousTimeMode as u32
        | BOTH;
    const STEPPING: u32 = StepComplete as u32 | EventMode as u32 | ContinuousTimeMode as u32 | BOTH;
    /// fmi2SetDebugLogging
    pub const SET_DEBUG_LOGGING: u32 = ALL;
    /// fmi2SetupExperiment
    pub const SETUP_EXPERIMENT: u32 = Instantiated as u32 | BOTH;
    /// fmi2EnterInitializationMode
    pub const ENTER_INITIALIZATION_MODE: u32 = Instantiated as u32 | BOTH;
    /// fmi2ExitInitializationMode
    pub const EXIT_INITIALIZATION_MODE: u32 = InitializationMode as u32 | BOTH;
    /// fmi2Terminate
    pub const TERMINATE: u32 = STEPPING | StepFailed as u32;
    /// fmi2Reset
    pub const RESET: u32 = ALL;
    /// fmi2GetReal/Integer/Boolean/String
    pub const GET: u32 =
        InitializationMode as u32 | STEPPING | StepFailed as u32 | Terminated as u32;
    /// fmi2SetReal/Integer/Boolean/String
    pub const SET: u32 = Instantiated as u32 | InitializationMode as u32 | STEPPING;
    /// fmi2Get/Set/FreeFMUstate, serialisation
    pub const FMU_STATE: u32 = ALL;
    /// fmi2GetDirectionalDerivative
    pub const GET_DIRECTIONAL_DERIVATIVE: u32 = GET;
    /// fmi2SetRealInputDerivatives
    pub const SET_REAL_INPUT_DERIVATIVES: u32 =
        Instantiated as u32 | InitializationMode as u32 | StepComplete as u32 | CS;
    /// fmi2GetRealOutputDerivatives
    pub const GET_REAL_OUTPUT_DERIVATIVES: u32 =
        StepComplete as u32 | StepFailed as u32 | Terminated as u32 | CS;
    /// fmi2DoStep
    pub const DO_STEP: u32 = StepComplete as u32 | CS;
    /// fmi2CancelStep (only while an asynchronous step is pending: never here)
    pub const CANCEL_STEP: u32 = CS;
    /// fmi2Get*Status
    pub const GET_STATUS: u32 = StepComplete as u32 | StepFailed as u32 | Terminated as u32 | CS;
    /// fmi2EnterEventMode
    pub const ENTER_EVENT_MODE: u32 = EventMode as u32 | ContinuousTimeMode as u32 | ME;
    /// fmi2NewDiscreteStates
    pub const NEW_DISCRETE_STATES: u32 = EventMode as u32 | ME;
    /// fmi2EnterContinuousTimeMode
    pub const ENTER_CONTINUOUS_TIME_MODE: u32 = EventMode as u32 | ME;
    /// fmi2CompletedIntegratorStep
    pub const COMPLETED_INTEGRATOR_STEP: u32 = ContinuousTimeMode as u32 | ME;
    /// fmi2SetTime
    pub const SET_TIME: u32 = EventMode as u32 | ContinuousTimeMode as u32 | ME;
    /// fmi2SetContinuousStates
    pub const SET_CONTINUOUS_STATES: u32 = ContinuousTimeMode as u32 | ME;
    /// fmi2GetEventIndicators, fmi2GetContinuousStates
    pub const GET_CONTINUOUS_STATES: u32 = InitializationMode as u32
        | EventMode as u32
        | ContinuousTimeMode as u32
        | Terminated as u32
        | ME;
    /// fmi2GetDerivatives
    pub const GET_DERIVATIVES: u32 =
        EventMode as u32 | ContinuousTimeMode as u32 | Terminated as u32 | ME;
    /// fmi2GetNominalsOfContinuousStates
    pub const GET_NOMINALS: u32 =
        Instantiated as u32 | EventMode as u32 | ContinuousTimeMode as u32 | Terminated as u32 | ME;
}

/// Where an instance's messages go: the importer's callback of the FMI version it was
/// instantiated through, with the environment pointer handed back to it.
#[derive(Debug, Clone, Copy)]
pub enum Logger {
    /// `fmi2CallbackLogger` (printf-style, with the instance name).
    Fmi2(Fmi2CallbackLogger, Fmi2ComponentEnvironment),
    /// `fmi3LogMessageCallback` (the message as is).
    Fmi3(Fmi3LogMessageCallback, Fmi3InstanceEnvironment),
}

/// How far `currentCommunicationPoint` may be from the FMU's time: 1e-9 relative (1 ns at 1 s).
pub fn time_tolerance(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

const STATE_MAGIC: &[u8; 8] = b"SUSPFMU2";
const STATE_VERSION: u32 = 1;
const STATE_HEADER: usize = 8 + 16 + 4 + 4;

/// An FMU instance.
pub struct Instance {
    name: String,
    c_name: CString,
    info: &'static ModelInfo,
    interface: Interface,
    model: Box<dyn DynModel>,
    /// Value references of the inputs (the only variables with derivatives).
    inputs: Vec<u32>,
    values: Vec<f64>,
    derivatives: Vec<f64>,
    /// Whether an input's derivative is not 0 (kept with `derivatives`, see
    /// [`Instance::derivatives_changed`]): a step with every input held skips the glue's scan.
    moving: bool,
    mode: Mode,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    /// The latest end a step may have: `stopTime` plus its tolerance, and at most the end of
    /// the time domain ([`Quantity::Time`]) (kept
    /// with `stop_time` by [`Instance::set_stop_time`]: the step checks one number).
    step_limit: f64,
    log_enabled: [bool; 6],
    logger: Logger,
}

// SAFETY: the FMI standard lets an importer use an instance from one thread at a time; the raw
// pointers are the importer's logger environment, only handed back to its logger.
unsafe impl Send for Instance {}

type Res<T> = Result<T, String>;

impl Instance {
    /// A new instance of `model`. Logging of errors is on; the other categories follow
    /// `logging_on`.
    pub fn new(
        name: &str,
        interface: Interface,
        model: Box<dyn DynModel>,
        logger: Fmi2CallbackLogger,
        environment: Fmi2ComponentEnvironment,
        logging_on: bool,
    ) -> Self {
        Self::with_logger(
            name,
            interface,
            model,
            Logger::Fmi2(logger, environment),
            logging_on,
        )
    }

    /// A new instance of `model` logging to `logger` (of either FMI version); see
    /// [`Instance::new`].
    pub fn with_logger(
        name: &str,
        interface: Interface,
        model: Box<dyn DynModel>,
        logger: Logger,
        logging_on: bool,
    ) -> Self {
        let info = model.info();
        let mut log_enabled = [logging_on; 6];
        for c in [
            LogCategory::Warning,
            LogCategory::Discard,
            LogCategory::Error,
            LogCategory::Fatal,
        ] {
            log_enabled[c as usize] = true;
        }
        let mut inst = Self {
            name: name.to_string(),
            c_name: CString::new(name.replace('\0', "")).unwrap_or_default(),
            info,
            interface,
            model,
            inputs: info.with_causality(Causality::Input),
            values: Vec::new(),
            derivatives: Vec::new(),
            moving: false,
            mode: Mode::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            step_limit: Quantity::Time.bounds().1,
            log_enabled,
            logger,
        };
        inst.set_defaults();
        inst
    }

    fn set_defaults(&mut self) {
        self.values = self
            .info
            .variables
            .iter()
            .map(|v| v.start.unwrap_or(0.0))
            .collect();
        self.derivatives = vec![0.0; self.values.len()];
        self.derivatives_changed();
        self.time = 0.0;
        self.start_time = 0.0;
        self.set_stop_time(None);
        self.mode = Mode::Instantiated;
        // An unconfigured model holds no state: loading nothing drops it.
        let _ = self.model.load(&self.values, &[]);
    }

    /// Everything a refused call must leave as it was (the serialized state, in memory).
    fn saved(&self) -> Saved {
        Saved {
            values: self.values.clone(),
            derivatives: self.derivatives.clone(),
            mode: self.mode,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            model: self.model.save(),
        }
    }

    /// Puts `s` back. The model data came from this model with these values, so it always
    /// loads; were it ever refused, the instance falls back to its start values (and says so)
    /// rather than retrying: nothing here can recurse.
    fn put_back(&mut self, s: Saved) {
        self.values = s.values;
        self.derivatives = s.derivatives;
        self.derivatives_changed();
        self.mode = s.mode;
        self.time = s.time;
        self.start_time = s.start_time;
        self.set_stop_time(s.stop_time);
        let restored = self.model.load(&self.values, &s.model);
        if let Err(e) = restored {
            self.set_defaults();
            self.log(
                Fmi2Status::Error,
                LogCategory::Error,
                &format!("internal error: the state before a refused call could not be put back ({e}); the instance was reset"),
            );
        }
    }

    /// Runs `f`; if it fails, everything it may have changed is put back before the error is
    /// returned.
    pub fn transaction(&mut self, f: impl FnOnce(&mut Self) -> Res<()>) -> Res<()> {
        let before = self.saved();
        let result = f(self);
        if result.is_err() {
            self.put_back(before);
        }
        result
    }

    /// The instance name (copied at instantiation).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The model's description.
    pub fn info(&self) -> &'static ModelInfo {
        self.info
    }

    /// The interface it was instantiated for.
    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// The current mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The FMU's time \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Sends `message` to the importer's logger if `category` is enabled.
    pub fn log(&self, status: Fmi2Status, category: LogCategory, message: &str) {
        if !self.log_enabled[category as usize] && !self.log_enabled[LogCategory::All as usize] {
            return;
        }
        let category = LOG_CATEGORIES[category as usize].0;
        match self.logger {
            Logger::Fmi2(logger, env) => {
                log_to(logger, env, &self.c_name, status, category, message)
            }
            Logger::Fmi3(logger, env) => {
                let message = crate::fmi3::fmi3_names(self.info, message);
                log3_to(logger, env, status.into(), category, &message)
            }
        }
    }

    /// The current mode as its FMI version names it (FMI 3.0's Step Mode is
    /// [`Mode::StepComplete`]).
    pub fn mode_name(&self) -> &'static str {
        match (self.mode, self.is_fmi3()) {
            (Mode::Instantiated, _) => "Instantiated",
            (Mode::InitializationMode, _) => "InitializationMode",
            (Mode::StepComplete, false) => "StepComplete",
            (Mode::StepComplete, true) => "StepMode",
            (Mode::StepFailed, _) => "StepFailed",
            (Mode::Terminated, _) => "Terminated",
            (Mode::EventMode, _) => "EventMode",
            (Mode::ContinuousTimeMode, _) => "ContinuousTimeMode",
        }
    }

    /// Whether it was instantiated through the FMI 3.0 functions.
    pub fn is_fmi3(&self) -> bool {
        matches!(self.logger, Logger::Fmi3(..))
    }

    /// Whether `category` is logged.
    pub fn logs(&self, category: LogCategory) -> bool {
        self.log_enabled[category as usize] || self.log_enabled[LogCategory::All as usize]
    }

    /// Logs `message` as an error of `function` and returns fmi2Error.
    pub fn error(&self, function: &str, message: &str) -> Fmi2Status {
        self.log(
            Fmi2Status::Error,
            LogCategory::Error,
            &format!("{function}: {message}"),
        );
        Fmi2Status::Error
    }

    /// Runs `f` if the instance is in one of the modes of `mask`; turns its error into a logged
    /// fmi2Error. Inlined into each export: the check and the call are one function.
    #[inline(always)]
    pub fn call(
        &mut self,
        function: &str,
        mask: u32,
        f: impl FnOnce(&mut Self) -> Res<()>,
    ) -> Fmi2Status {
        self.call_with(function, mask, f)
    }

    /// [`Instance::call`] for an `f` of any error type (the steps' [`HeldStep`]).
    #[inline(always)]
    pub fn call_with<E: Into<String>>(
        &mut self,
        function: &str,
        mask: u32,
        f: impl FnOnce(&mut Self) -> Result<(), E>,
    ) -> Fmi2Status {
        if mask & self.interface.bit() == 0 || mask & self.mode as u32 == 0 {
            return self.refuse_call(function, mask);
        }
        match f(self) {
            Ok(()) => Fmi2Status::Ok,
            Err(e) => self.fail(function, e.into()),
        }
    }

    /// Refuses `function` (not of this interface, or not in this mode): logs why.
    #[cold]
    #[inline(never)]
    fn refuse_call(&self, function: &str, mask: u32) -> Fmi2Status {
        let why = if mask & self.interface.bit() == 0 {
            format!(
                "not a function of the {:?} interface this instance was instantiated for",
                self.interface
            )
        } else {
            format!(
                "Illegal call sequence (instance is in {})",
                self.mode_name()
            )
        };
        self.error(function, &why)
    }

    /// Logs the error `e` of `function` and returns fmi2Error (out of the calls' hot path).
    #[cold]
    #[inline(never)]
    fn fail(&self, function: &str, e: String) -> Fmi2Status {
        self.error(function, &e)
    }

    /// fmi2SetDebugLogging: `categories` empty sets every category to `on`.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Res<()> {
        if categories.is_empty() {
            self.log_enabled = [on; 6];
            return Ok(());
        }
        let mut idx = Vec::new();
        for c in categories {
            match LOG_CATEGORIES.iter().position(|(n, _)| n == c) {
                Some(i) => idx.push(i),
                None => return Err(format!("unknown log category `{c}`")),
            }
        }
        for i in idx {
            self.log_enabled[i] = on;
        }
        Ok(())
    }

    /// Sets `stopTime` (`None`: not defined) and the step limit that follows from it.
    fn set_stop_time(&mut self, stop: Option<f64>) {
        self.stop_time = stop;
        let t_hi = Quantity::Time.bounds().1;
        self.step_limit = stop.map_or(t_hi, |stop| (stop + time_tolerance(stop)).min(t_hi));
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Res<()> {
        check_time("startTime", start)?;
        if let Some(s) = stop {
            check_time("stopTime", s)?;
            if s < start {
                return Err(format!("stopTime {s} is before startTime {start}"));
            }
        }
        self.start_time = start;
        self.time = start;
        self.set_stop_time(stop);
        Ok(())
    }

    fn configure(&mut self) -> Res<()> {
        self.model.configure(&self.values)?;
        for &vr in &self.inputs {
            let d = self.derivatives[vr as usize];
            if d != 0.0 {
                self.model.set_input(vr, self.values[vr as usize], d)?;
            }
        }
        Ok(())
    }

    /// fmi3EnterInitializationMode: the experiment's times, then initialization mode, as one
    /// transaction.
    pub fn enter_initialization_mode_at(&mut self, start: f64, stop: Option<f64>) -> Res<()> {
        self.transaction(|s| {
            s.setup_experiment(start, stop)?;
            s.enter_initialization_mode()
        })
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Res<()> {
        self.transaction(|s| s.configure())?;
        self.time = self.start_time;
        self.mode = Mode::InitializationMode;
        self.log(
            Fmi2Status::Ok,
            LogCategory::Events,
            "entered initialization mode",
        );
        Ok(())
    }

    /// fmi2ExitInitializationMode: the model starts at rest over the inputs as set now.
    pub fn exit_initialization_mode(&mut self) -> Res<()> {
        self.transaction(|s| s.configure())?;
        self.mode = match self.interface {
            Interface::CoSimulation => Mode::StepComplete,
            Interface::ModelExchange => Mode::EventMode,
        };
        self.log(
            Fmi2Status::Ok,
            LogCategory::Events,
            &format!("initialized at t = {}", self.time),
        );
        Ok(())
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Res<()> {
        self.mode = Mode::Terminated;
        self.log(
            Fmi2Status::Ok,
            LogCategory::Events,
            &format!("terminated at t = {}", self.time),
        );
        Ok(())
    }

    /// fmi2Reset: back to just instantiated, start values restored, logging kept.
    pub fn reset(&mut self) -> Res<()> {
        self.set_defaults();
        self.log(Fmi2Status::Ok, LogCategory::Events, "reset");
        Ok(())
    }

    fn variable_for(&self, vr: u32) -> Res<&'static crate::variables::Variable> {
        self.info.variable(vr).ok_or_else(|| {
            format!(
                "unknown value reference {vr} (the model has 0..{})",
                self.info.variables.len()
            )
        })
    }

    /// Refuses a value reference that is not a variable of the type asked for (`integer`:
    /// fmi2Get/SetInteger, else fmi2Get/SetReal and FMI 3.0's Float64).
    fn check_type(&self, vrs: &[u32], integer: bool) -> Res<()> {
        for &vr in vrs {
            let var = self.variable_for(vr)?;
            if var.integer != integer {
                return Err(format!(
                    "unknown value reference {vr} for this type: `{}` is {}, not {}",
                    var.name,
                    if var.integer { "an Integer" } else { "a Real" },
                    if integer { "an Integer" } else { "a Real" }
                ));
            }
        }
        Ok(())
    }

    /// fmi2GetInteger: the Integer variables (parameters), held as whole numbers.
    pub fn get_integer(&self, vrs: &[u32], out: &mut [i32]) -> Res<()> {
        self.check_type(vrs, true)?;
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = self.values[vr as usize] as i32;
        }
        Ok(())
    }

    /// fmi2SetInteger: checked and applied as [`Instance::set_real`] does.
    pub fn set_integer(&mut self, vrs: &[u32], vals: &[i32]) -> Res<()> {
        self.check_type(vrs, true)?;
        let vals: Vec<f64> = vals.iter().map(|&v| f64::from(v)).collect();
        self.set_values(vrs, &vals)
    }

    /// fmi2GetReal.
    pub fn get_real(&self, vrs: &[u32], out: &mut [f64]) -> Res<()> {
        self.check_type(vrs, false)?;
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = if self.info.variables[vr as usize].causality.is_computed() {
                self.model.output(vr)
            } else {
                self.values[vr as usize]
            };
            // A finite state can still overflow an output (e.g. k3 = 1e300): never answer
            // fmi2OK with a value that is not a number.
            if !o.is_finite() {
                return Err(format!(
                    "`{}` is not finite ({o}): the parameters are beyond the model's numerical \
                     range",
                    self.info.variables[vr as usize].name
                ));
            }
        }
        Ok(())
    }

    /// fmi2SetReal: all values are checked before any is applied; setting an input resets its
    /// derivative to 0 (held until fmi2SetRealInputDerivatives gives a new one).
    pub fn set_real(&mut self, vrs: &[u32], vals: &[f64]) -> Res<()> {
        self.check_type(vrs, false)?;
        self.set_values(vrs, vals)
    }

    /// [`Instance::set_real`] after the type check (of either type).
    fn set_values(&mut self, vrs: &[u32], vals: &[f64]) -> Res<()> {
        for (&vr, &v) in vrs.iter().zip(vals) {
            let var = self.variable_for(vr)?;
            match (var.causality, self.mode) {
                (c, _) if c.is_computed() => {
                    return Err(format!(
                        "`{}` is {} and cannot be set",
                        var.name,
                        if c == Causality::Output {
                            "an output"
                        } else {
                            "a computed local"
                        }
                    ))
                }
                (Causality::Parameter, m) if self.stepping(m) => {
                    return Err(format!(
                        "`{}` is a fixed parameter: it cannot be set after initialization",
                        var.name
                    ))
                }
                _ => {}
            }
            var.check(v).map_err(|e| format!("{e}; nothing was set"))?;
        }
        self.transaction(|s| s.apply_set(vrs, vals))
    }

    fn apply_set(&mut self, vrs: &[u32], vals: &[f64]) -> Res<()> {
        for (&vr, &v) in vrs.iter().zip(vals) {
            self.values[vr as usize] = v;
            self.derivatives[vr as usize] = 0.0;
            self.derivatives_changed();
            if self.stepping(self.mode) {
                self.model.set_input(vr, v, 0.0)?;
            }
        }
        if self.mode == Mode::InitializationMode {
            self.configure()?;
        }
        Ok(())
    }

    /// fmi2SetRealInputDerivatives: first order only; the input then moves as value + der·τ over
    /// the next steps.
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        vals: &[f64],
    ) -> Res<()> {
        if self.info().co_simulation_only {
            // Its description says canInterpolateInputs="false": a sampled controller holds
            // the inputs of the step's start.
            return Err(
                "this model does not interpolate inputs (canInterpolateInputs=\"false\")".into(),
            );
        }
        for ((&vr, &order), &v) in vrs.iter().zip(orders).zip(vals) {
            let var = self.variable_for(vr)?;
            if var.causality != Causality::Input {
                return Err(format!("`{}` is not an input", var.name));
            }
            if order != 1 {
                return Err(format!(
                    "derivative order {order} of `{}`: only order 1 is supported",
                    var.name
                ));
            }
            var.check_derivative(v)
                .map_err(|e| format!("{e}; nothing was set"))?;
        }
        self.transaction(|s| {
            for (&vr, &v) in vrs.iter().zip(vals) {
                s.derivatives[vr as usize] = v;
                s.derivatives_changed();
                if s.mode != Mode::Instantiated {
                    s.model.set_input(vr, s.values[vr as usize], v)?;
                }
            }
            Ok(())
        })
    }

    /// fmi2DoStep and fmi3DoStep (after the state mask): the step's domain, then the model's
    /// step. Inlined into both exports, so that a call is one state-mask check and one dynamic
    /// call (to the model's step).
    #[inline(always)]
    pub fn do_step(&mut self, t: f64, h: f64) -> HeldStep {
        // The common step in a few comparisons; every refusal is explained out of line.
        let (lo, hi) = Quantity::Step.bounds();
        let end = t + h;
        let on_time = (t - self.time).abs() <= time_tolerance(self.time);
        // NaN fails every comparison, so a NaN t or h (or an infinite one, via `end`) is
        // refused here; the step limit is at most the end of the time domain. (One branch per
        // test: as one condition the compiler evaluates them all, branch-free, every step.)
        if !(h >= lo && h <= hi) {
            return Err(self.refused_step(t, h));
        }
        if !on_time {
            return Err(self.refused_step(t, h));
        }
        if !(end <= self.step_limit && end >= Quantity::Time.bounds().0) {
            return Err(self.refused_step(t, h));
        }
        if self.moving {
            self.moving_step(h).map_err(boxed)?;
        } else {
            // Every input held where the model has it: the one dynamic call of the step.
            self.model.do_held_step(h)?;
        }
        self.time = end;
        if self.logs(LogCategory::All) {
            self.log_step();
        }
        Ok(())
    }

    /// A step with some input moving (out of the held step's path): the model checks that the
    /// moving inputs stay in their domains (see [`DynModel::do_step`]).
    #[inline(never)]
    fn moving_step(&mut self, h: f64) -> Res<()> {
        self.model.do_step(h, &mut self.values, &self.derivatives)
    }

    /// Recomputes [`Instance::moving`] after `derivatives` changed.
    fn derivatives_changed(&mut self) {
        self.moving = self
            .inputs
            .iter()
            .any(|&vr| self.derivatives.get(vr as usize).is_some_and(|&d| d != 0.0));
    }

    /// Why fmi2DoStep refuses (t, h): the first check that fails.
    #[cold]
    #[inline(never)]
    fn refused_step(&self, t: f64, h: f64) -> Box<str> {
        self.step_refusal(t, h).into_boxed_str()
    }

    /// The message of [`Instance::refused_step`].
    fn step_refusal(&self, t: f64, h: f64) -> String {
        if !Quantity::Step.contains(h) {
            let (lo, hi) = Quantity::Step.bounds();
            return format!(
                "communicationStepSize {h} is outside [{}, {}] s",
                fmt_number(lo),
                fmt_number(hi)
            );
        }
        if !t.is_finite() || (t - self.time).abs() > time_tolerance(self.time) {
            return format!(
                "currentCommunicationPoint {t} does not match the FMU's time {} (tolerance {:e})",
                self.time,
                time_tolerance(self.time)
            );
        }
        if let Err(e) = check_time("the step's end time", t + h) {
            return e;
        }
        match self.stop_time {
            Some(stop) if t + h > self.step_limit => {
                format!("a step to {} would pass stopTime {stop}", t + h)
            }
            _ => "the step is refused".into(),
        }
    }

    /// Logs a step taken (category logAll).
    #[cold]
    #[inline(never)]
    fn log_step(&self) {
        self.log(
            Fmi2Status::Ok,
            LogCategory::All,
            &format!(
                "{} to t = {}",
                if self.is_fmi3() {
                    "fmi3DoStep"
                } else {
                    "fmi2DoStep"
                },
                self.time
            ),
        );
    }

    /// Past initialisation and not terminated: inputs go to the model at once, fixed
    /// parameters are refused.
    fn stepping(&self, m: Mode) -> bool {
        matches!(
            m,
            Mode::StepComplete | Mode::EventMode | Mode::ContinuousTimeMode
        )
    }

    /// fmi2EnterEventMode, fmi2EnterContinuousTimeMode: the model has no events, so the modes
    /// differ only in what may be called.
    pub fn enter_mode(&mut self, mode: Mode) -> Res<()> {
        self.mode = mode;
        Ok(())
    }

    /// fmi2NewDiscreteStates: the model's event update (the slack tyre's contact switch,
    /// [`DynModel::update_discrete_states`]); one iteration settles it (no further one is
    /// needed, no time event). Flags `valuesOfContinuousStatesChanged` when it switched.
    pub fn new_discrete_states(&mut self) -> Res<fmi_types::Fmi2EventInfo> {
        let changed = self.update_discrete_states()?;
        Ok(fmi_types::Fmi2EventInfo {
            values_of_continuous_states_changed: fmi_types::Fmi2Boolean::from(changed),
            ..fmi_types::Fmi2EventInfo::default()
        })
    }

    /// fmi2NewDiscreteStates and fmi3UpdateDiscreteStates: the model's event update; whether
    /// the continuous states changed. A refused update changes nothing.
    pub fn update_discrete_states(&mut self) -> Res<bool> {
        self.model.update_discrete_states()
    }

    /// fmi2SetTime: the time of the next fmi2GetDerivatives (the model is time-invariant).
    /// A time past stopTime is accepted: integrators (CVode) evaluate beyond the end and
    /// interpolate back.
    pub fn set_time(&mut self, t: f64) -> Res<()> {
        check_time("time", t)?;
        self.time = t;
        Ok(())
    }

    fn check_states_len(&self, n: usize) -> Res<()> {
        let want = self.model.n_states();
        if n == want {
            Ok(())
        } else {
            Err(format!(
                "nx = {n}, but the model has {want} continuous states"
            ))
        }
    }

    /// fmi2SetContinuousStates.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Res<()> {
        self.check_states_len(x.len())?;
        self.transaction(|s| s.model.set_states(x))
    }

    /// fmi2GetContinuousStates.
    pub fn get_continuous_states(&self, x: &mut [f64]) -> Res<()> {
        self.check_states_len(x.len())?;
        self.model.states(x);
        Ok(())
    }

    /// fmi2GetDerivatives.
    pub fn get_derivatives(&self, dx: &mut [f64]) -> Res<()> {
        self.check_states_len(dx.len())?;
        self.model.derivatives(dx)
    }

    /// fmi2GetNominalsOfContinuousStates: 1 (the states' scale is not known in advance).
    pub fn get_nominals(&self, x: &mut [f64]) -> Res<()> {
        self.check_states_len(x.len())?;
        x.fill(1.0);
        Ok(())
    }

    /// fmi2GetEventIndicators and fmi3GetEventIndicators: `z` must have exactly the
    /// model's number of indicators ([`ModelInfo::n_event_indicators`]).
    pub fn get_event_indicators(&self, z: &mut [f64]) -> Res<()> {
        let want = self.info.n_event_indicators();
        if z.len() != want {
            return Err(format!(
                "ni = {}, but the model has {want} event indicator{}",
                z.len(),
                if want == 1 { "" } else { "s" }
            ));
        }
        if want == 0 {
            return Ok(());
        }
        self.model.event_indicators(z)
    }

    /// fmi2GetDirectionalDerivative: `dv_unknown = J·dv_known`, exact from the model's linear
    /// model. Unknowns are outputs (and, in Model Exchange, state derivatives); knowns are
    /// inputs (and, in Model Exchange, continuous states).
    pub fn get_directional_derivative(
        &self,
        unknown: &[u32],
        known: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Res<()> {
        let me = self.interface == Interface::ModelExchange;
        let states = self.info.state_vrs();
        for &vr in unknown {
            let var = self.variable_for(vr)?;
            let ok = var.causality == Causality::Output || (me && var.derivative_of.is_some());
            if !ok {
                return Err(format!(
                    "unknown `{}` is not an output{}",
                    var.name,
                    if me { " or a state derivative" } else { "" }
                ));
            }
        }
        for &vr in known {
            let var = self.variable_for(vr)?;
            let ok = var.causality == Causality::Input || (me && states.contains(&vr));
            if !ok {
                return Err(format!(
                    "known `{}` is not an input{}",
                    var.name,
                    if me { " or a continuous state" } else { "" }
                ));
            }
        }
        if let Some(v) = dv_known.iter().find(|v| !v.is_finite()) {
            return Err(format!("a seed dvKnown is not finite ({v})"));
        }
        self.model
            .directional_derivative(unknown, known, dv_known, dv_unknown)
    }

    /// fmi3GetAdjointDerivative: `sensitivity = Jᵀ·seed` over the same unknowns and knowns as
    /// [`Instance::get_directional_derivative`] (`seed` per unknown, `sensitivity` per known),
    /// from the same exact Jacobian, one column per known.
    pub fn get_adjoint_derivative(
        &self,
        unknown: &[u32],
        known: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Res<()> {
        let mut column = vec![0.0; unknown.len()];
        // Checks the unknowns even when there is no known.
        self.get_directional_derivative(unknown, &[], &[], &mut column)?;
        if let Some(v) = seed.iter().find(|v| !v.is_finite()) {
            return Err(format!("a seed is not finite ({v})"));
        }
        for (s, &k) in sensitivity.iter_mut().zip(known) {
            self.get_directional_derivative(unknown, &[k], &[1.0], &mut column)?;
            *s = seed.iter().zip(&column).map(|(a, b)| a * b).sum();
        }
        match sensitivity.iter().find(|v| !v.is_finite()) {
            None => Ok(()),
            Some(v) => Err(format!(
                "an adjoint derivative is not finite ({v}): the state or parameters are \
                 beyond the model's numerical range"
            )),
        }
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> f64 {
        self.time
    }

    /// The hash of the model's GUID (FMI 2.0) or instantiation token (FMI 3.0) that heads its
    /// serialized states: a state of another model, or of the other FMI version's instances,
    /// is refused as foreign.
    fn guid_hash(&self) -> [u8; 16] {
        let id = if self.is_fmi3() {
            crate::fmi3::instantiation_token(self.info)
        } else {
            crate::guid_of(self.info)
        };
        fnv1a_128(id.as_bytes()).to_le_bytes()
    }

    /// The whole state as bytes: header (magic, model hash, version, count), the numbers, and a
    /// checksum.
    pub fn serialize(&self) -> Vec<u8> {
        let model = self.model.save();
        let mut nums = vec![
            self.mode.code(),
            self.time,
            self.start_time,
            self.stop_time.unwrap_or(f64::NAN),
            self.values.len() as f64,
        ];
        nums.extend(&self.values);
        nums.extend(&self.derivatives);
        nums.push(model.len() as f64);
        nums.extend(&model);
        let mut b = Vec::with_capacity(STATE_HEADER + 8 * nums.len() + 16);
        b.extend(STATE_MAGIC);
        b.extend(self.guid_hash());
        b.extend(STATE_VERSION.to_le_bytes());
        b.extend((nums.len() as u32).to_le_bytes());
        for x in nums {
            b.extend(x.to_le_bytes());
        }
        let sum = fnv1a_128(&b);
        b.extend(sum.to_le_bytes());
        b
    }

    /// Restores a state from [`Instance::serialize`]'s bytes; a truncated, corrupted or foreign
    /// state is refused and the instance left as it was.
    pub fn deserialize(&mut self, b: &[u8]) -> Res<()> {
        if b.len() < STATE_HEADER + 16 {
            return Err(format!(
                "serialized state of {} bytes is truncated",
                b.len()
            ));
        }
        if &b[0..8] != STATE_MAGIC {
            return Err("not a serialized state of this FMU (wrong magic)".into());
        }
        if b[8..24] != self.guid_hash() {
            return Err(format!(
                "serialized state is of another model, not {}",
                self.info.identifier
            ));
        }
        let version = u32::from_le_bytes(b[24..28].try_into().expect("4 bytes"));
        if version != STATE_VERSION {
            return Err(format!(
                "serialized state version {version}, expected {STATE_VERSION}"
            ));
        }
        let count = u32::from_le_bytes(b[28..32].try_into().expect("4 bytes")) as usize;
        let expected = STATE_HEADER + 8 * count + 16;
        if b.len() != expected {
            return Err(format!(
                "serialized state has {} bytes, its header says {expected}",
                b.len()
            ));
        }
        let body = &b[..expected - 16];
        if fnv1a_128(body).to_le_bytes() != b[expected - 16..] {
            return Err("serialized state is corrupted (checksum mismatch)".into());
        }
        let nums: Vec<f64> = body[STATE_HEADER..]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        let n = self.values.len();
        let bad = || "serialized state is inconsistent".to_string();
        if nums.len() < 6 + 2 * n || nums[4].to_bits() != (n as f64).to_bits() {
            return Err(bad());
        }
        let mode = Mode::from_code(nums[0])
            .filter(|&m| m != Mode::StepFailed && m.of(self.interface))
            .ok_or_else(bad)?;
        let (time, start) = (nums[1], nums[2]);
        // Bit patterns are compared where a number has one genuine encoding (counts, the 0 of
        // an unused slot, the NaN of "no stop time"): a state restores bit for bit.
        let stop = if nums[3].to_bits() == f64::NAN.to_bits() {
            None
        } else {
            Some(nums[3])
        };
        let values = nums[5..5 + n].to_vec();
        let derivatives = nums[5 + n..5 + 2 * n].to_vec();
        let m = nums[5 + 2 * n];
        let model = &nums[6 + 2 * n..];
        if m.to_bits() != (model.len() as f64).to_bits()
            || !Quantity::Time.contains(time)
            || !Quantity::Time.contains(start)
        {
            return Err(bad());
        }
        // A configured model exactly when past instantiation; a stop time after the time (in
        // Co-Simulation: Model Exchange's time may pass it, see `set_time`).
        let cs = self.interface == Interface::CoSimulation;
        if model.is_empty() != (mode == Mode::Instantiated)
            || stop.is_some_and(|s| {
                !Quantity::Time.contains(s) || s < start || (cs && s + time_tolerance(s) < time)
            })
        {
            return Err(bad());
        }
        for ((var, &v), &d) in self.info.variables.iter().zip(&values).zip(&derivatives) {
            // Outputs are computed: their slots hold 0, as do the derivatives of anything but
            // an input.
            if var.causality.is_computed() {
                if v.to_bits() != 0 {
                    return Err(bad());
                }
            } else {
                var.check(v).map_err(|e| format!("serialized {e}"))?;
            }
            // FMI 3.0 has no input derivatives: an FMI 3.0 instance's state holds none (a
            // forged one would move the inputs over every step, unseen and unsettable).
            if var.causality == Causality::Input && !self.is_fmi3() {
                var.check_derivative(d)
                    .map_err(|e| format!("serialized {e}"))?;
            } else if d.to_bits() != 0 {
                return Err(bad());
            }
        }
        self.transaction(|s| {
            s.values = values;
            s.derivatives = derivatives;
            s.derivatives_changed();
            s.model.load(&s.values, model)?;
            if !model.is_empty() {
                // A restored state answers fmi2GetReal: its outputs must be numbers.
                if let Some(vr) = (0..s.values.len() as u32).find(|&vr| {
                    s.info.variables[vr as usize].causality.is_computed()
                        && !s.model.output(vr).is_finite()
                }) {
                    return Err(format!(
                        "output `{}` would not be finite",
                        s.info.variables[vr as usize].name
                    ));
                }
            }
            s.mode = mode;
            s.time = time;
            s.start_time = start;
            s.set_stop_time(stop);
            Ok(())
        })
        .map_err(|e| format!("serialized state refused: {e}"))?;
        self.log(
            Fmi2Status::Ok,
            LogCategory::Events,
            &format!("FMU state restored at t = {}", self.time),
        );
        Ok(())
    }
}

/// What [`Instance::transaction`] puts back on error.
struct Saved {
    values: Vec<f64>,
    derivatives: Vec<f64>,
    mode: Mode,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    model: Vec<f64>,
}

/// Checks a time against the core's [`Quantity::Time`] domain.
fn check_time(what: &str, t: f64) -> Res<()> {
    if Quantity::Time.contains(t) {
        return Ok(());
    }
    let (lo, hi) = Quantity::Time.bounds();
    Err(format!(
        "{what} {t} is outside [{}, {}] s",
        fmt_number(lo),
        fmt_number(hi)
    ))
}

/// Sends one message to `logger` as `"%s"`, so that `%` in it is printed, not interpreted.
///
/// `env` is only handed to the logger, never dereferenced here.
#[allow(clippy::not_unsafe_ptr_arg_deref)]
pub fn log_to(
    logger: Fmi2CallbackLogger,
    env: Fmi2ComponentEnvironment,
    name: &CString,
    status: Fmi2Status,
    category: &str,
    message: &str,
) {
    let Some(logger) = logger else { return };
    let cat = CString::new(category).unwrap_or_default();
    let msg = CString::new(message.replace('\0', "")).unwrap_or_default();
    // SAFETY: the importer's logger takes (env, name, status, category, format, ...); all strings
    // are NUL-terminated and outlive the call.
    unsafe {
        logger(
            env,
            name.as_ptr(),
            status,
            cat.as_ptr(),
            c"%s".as_ptr(),
            msg.as_ptr(),
        )
    };
}

/// Sends one message to an FMI 3.0 `logger` (no format string: the message is passed as is).
///
/// `env` is only handed to the logger, never dereferenced here.
#[allow(clippy::not_unsafe_ptr_arg_deref)]
pub fn log3_to(
    logger: Fmi3LogMessageCallback,
    env: Fmi3InstanceEnvironment,
    status: Fmi3Status,
    category: &str,
    message: &str,
) {
    let Some(logger) = logger else { return };
    let cat = CString::new(category).unwrap_or_default();
    let msg = CString::new(message.replace('\0', "")).unwrap_or_default();
    // SAFETY: the importer's callback takes (env, status, category, message); both strings are
    // NUL-terminated and outlive the call.
    unsafe { logger(env, status, cat.as_ptr(), msg.as_ptr()) };
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::{Quantity, Variable};
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;

    static VARIABLES: [Variable; 2] = [
        Variable::parameter("p", 1.0, Quantity::Mass, "a parameter"),
        Variable::output("y", "m", "an output", &[]),
    ];
    static INFO: ModelInfo = ModelInfo {
        identifier: "Mock",
        description: "a model that fails on demand",
        variables: &VARIABLES,
        default_experiment: (0.0, 1.0, 0.1),
        states: &[],
        co_simulation_only: false,
        event_indicator: None,
    };

    /// Configured state: one number; `configure` and `load` fail while told to.
    #[derive(Default)]
    struct Mock {
        state: Option<f64>,
        fail_configure: Arc<AtomicBool>,
        fail_load: Arc<AtomicBool>,
    }

    impl crate::model::Model for Mock {
        type Snapshot = Option<f64>;
        const INFO: &'static ModelInfo = &INFO;
        fn configure(&mut self, values: &[f64]) -> Result<(), String> {
            // Half-done work before failing: the instance must undo it.
            self.state = Some(values[0]);
            if self.fail_configure.load(Ordering::SeqCst) {
                return Err("configure failed".into());
            }
            Ok(())
        }
        fn set_input(&mut self, _: u32, _: f64, _: f64) -> Result<(), String> {
            Ok(())
        }
        fn output(&self, _: u32) -> f64 {
            self.state.unwrap_or(f64::NAN)
        }
        fn step(&mut self, _: f64, _: &[f64], _: &[f64]) -> Result<(), String> {
            Ok(())
        }
        fn held_step(&mut self, _: f64) -> crate::model::HeldStep {
            Ok(())
        }
        fn snapshot(&self) -> Option<Option<f64>> {
            Some(self.state)
        }
        fn restore(&mut self, s: Option<&Option<f64>>) {
            self.state = s.copied().flatten();
        }
        fn save(&self) -> Vec<f64> {
            self.state.into_iter().collect()
        }
        fn load(&mut self, _: &[f64], data: &[f64]) -> Result<(), String> {
            if data.is_empty() {
                self.state = None;
                return Ok(());
            }
            self.state = Some(data[0]);
            if self.fail_load.load(Ordering::SeqCst) {
                return Err("load failed".into());
            }
            Ok(())
        }
        fn states(&self, _: &mut [f64]) {}
        fn set_states(&mut self, _: &[f64]) -> Result<(), String> {
            Ok(())
        }
        fn derivatives(&self, _: &mut [f64]) {}
        fn jacobian(&self) -> nalgebra::DMatrix<f64> {
            nalgebra::DMatrix::zeros(2, 0)
        }
    }

    fn instance() -> (Instance, Arc<AtomicBool>, Arc<AtomicBool>) {
        let m = Mock::default();
        let (c, l) = (m.fail_configure.clone(), m.fail_load.clone());
        let inst = Instance::new(
            "mock",
            Interface::CoSimulation,
            Box::new(crate::model::Glued::new(m)),
            None,
            std::ptr::null_mut(),
            false,
        );
        (inst, c, l)
    }

    #[test]
    fn a_refused_call_leaves_the_instance_as_it_was() {
        let (mut inst, fail_configure, _) = instance();
        let before = inst.serialize();
        fail_configure.store(true, Ordering::SeqCst);
        // The configure ran half-way (the model holds a state) and failed: all undone.
        assert!(inst.enter_initialization_mode().is_err());
        assert_eq!(inst.mode(), Mode::Instantiated);
        assert_eq!(inst.serialize(), before);
        fail_configure.store(false, Ordering::SeqCst);
        inst.enter_initialization_mode().unwrap();
        let before = inst.serialize();
        fail_configure.store(true, Ordering::SeqCst);
        assert!(inst.set_real(&[0], &[2.0]).is_err());
        assert_eq!(inst.serialize(), before);
    }

    #[test]
    fn a_refused_restore_puts_the_previous_state_back_without_recursion() {
        let (mut inst, _, fail_load) = instance();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        let good = inst.serialize();
        fail_load.store(true, Ordering::SeqCst);
        // The restore fails, and so does putting the previous state back (the defect that
        // recursed until the stack overflowed): the instance falls back to its start values.
        assert!(inst.deserialize(&good).is_err());
        assert_eq!(inst.mode(), Mode::Instantiated);
        fail_load.store(false, Ordering::SeqCst);
        inst.deserialize(&good).unwrap();
        assert_eq!(inst.serialize(), good);
    }
}
