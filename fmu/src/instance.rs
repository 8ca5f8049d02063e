//! One FMU instance: the FMI 2.0 co-simulation state machine, value-reference dispatch,
//! input derivatives, logging and FMU state, around a [`Model`]. Nothing here is model physics.
//!
//! Every call is checked against the state machine first (a bit mask per function, as in the
//! standard's table); a refused call returns [`Fmi2Status::Error`] with the reason logged and
//! leaves the instance exactly as it was, so the importer may go on using it.

use crate::fmi2::{Fmi2CallbackLogger, Fmi2ComponentEnvironment, Fmi2Status};
use crate::model::Model;
use crate::variables::{fnv1a_128, Causality, ModelInfo};
use std::ffi::CString;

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

/// The states of the co-simulation state machine, each one bit.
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
        ]
        .into_iter()
        .find(|m| m.code() == c)
    }
}

/// Bit masks of the modes in which each function may be called.
pub mod mask {
    use super::Mode::*;
    const ALL: u32 = Instantiated as u32
        | InitializationMode as u32
        | StepComplete as u32
        | StepFailed as u32
        | Terminated as u32;
    /// fmi2SetDebugLogging
    pub const SET_DEBUG_LOGGING: u32 = ALL;
    /// fmi2SetupExperiment
    pub const SETUP_EXPERIMENT: u32 = Instantiated as u32;
    /// fmi2EnterInitializationMode
    pub const ENTER_INITIALIZATION_MODE: u32 = Instantiated as u32;
    /// fmi2ExitInitializationMode
    pub const EXIT_INITIALIZATION_MODE: u32 = InitializationMode as u32;
    /// fmi2Terminate
    pub const TERMINATE: u32 = StepComplete as u32 | StepFailed as u32;
    /// fmi2Reset
    pub const RESET: u32 = ALL;
    /// fmi2GetReal/Integer/Boolean/String
    pub const GET: u32 =
        InitializationMode as u32 | StepComplete as u32 | StepFailed as u32 | Terminated as u32;
    /// fmi2SetReal/Integer/Boolean/String
    pub const SET: u32 = Instantiated as u32 | InitializationMode as u32 | StepComplete as u32;
    /// fmi2Get/Set/FreeFMUstate, serialisation
    pub const FMU_STATE: u32 = ALL;
    /// fmi2GetDirectionalDerivative
    pub const GET_DIRECTIONAL_DERIVATIVE: u32 = GET;
    /// fmi2SetRealInputDerivatives
    pub const SET_REAL_INPUT_DERIVATIVES: u32 = SET;
    /// fmi2GetRealOutputDerivatives
    pub const GET_REAL_OUTPUT_DERIVATIVES: u32 =
        StepComplete as u32 | StepFailed as u32 | Terminated as u32;
    /// fmi2DoStep
    pub const DO_STEP: u32 = StepComplete as u32;
    /// fmi2CancelStep (only while an asynchronous step is pending: never here)
    pub const CANCEL_STEP: u32 = 0;
    /// fmi2Get*Status
    pub const GET_STATUS: u32 = StepComplete as u32 | StepFailed as u32 | Terminated as u32;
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
    model: Box<dyn Model>,
    values: Vec<f64>,
    derivatives: Vec<f64>,
    mode: Mode,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    log_enabled: [bool; 6],
    logger: Fmi2CallbackLogger,
    environment: Fmi2ComponentEnvironment,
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
        model: Box<dyn Model>,
        logger: Fmi2CallbackLogger,
        environment: Fmi2ComponentEnvironment,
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
            model,
            values: Vec::new(),
            derivatives: Vec::new(),
            mode: Mode::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            log_enabled,
            logger,
            environment,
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
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.mode = Mode::Instantiated;
        // An unconfigured model holds no state: loading nothing drops it.
        let _ = self.model.load(&[]);
    }

    /// The instance name (copied at instantiation).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The model's description.
    pub fn info(&self) -> &'static ModelInfo {
        self.info
    }

    /// The current mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The FMU's time [s].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Sends `message` to the importer's logger if `category` is enabled.
    pub fn log(&self, status: Fmi2Status, category: LogCategory, message: &str) {
        if !self.log_enabled[category as usize] && !self.log_enabled[LogCategory::All as usize] {
            return;
        }
        log_to(
            self.logger,
            self.environment,
            &self.c_name,
            status,
            LOG_CATEGORIES[category as usize].0,
            message,
        );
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
    /// fmi2Error.
    pub fn call(
        &mut self,
        function: &str,
        mask: u32,
        f: impl FnOnce(&mut Self) -> Res<()>,
    ) -> Fmi2Status {
        if mask & self.mode as u32 == 0 {
            return self.error(
                function,
                &format!("Illegal call sequence (instance is in {:?})", self.mode),
            );
        }
        match f(self) {
            Ok(()) => Fmi2Status::Ok,
            Err(e) => self.error(function, &e),
        }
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

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Res<()> {
        if !start.is_finite() {
            return Err(format!("startTime {start} is not finite"));
        }
        if let Some(s) = stop {
            if !s.is_finite() || s < start {
                return Err(format!(
                    "stopTime {s} is not finite or before startTime {start}"
                ));
            }
        }
        self.start_time = start;
        self.time = start;
        self.stop_time = stop;
        Ok(())
    }

    fn configure(&mut self) -> Res<()> {
        self.model.configure(&self.values)?;
        for vr in self.info.with_causality(Causality::Input) {
            let d = self.derivatives[vr as usize];
            if d != 0.0 {
                self.model.set_input(vr, self.values[vr as usize], d)?;
            }
        }
        Ok(())
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Res<()> {
        self.configure()?;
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
        self.configure()?;
        self.mode = Mode::StepComplete;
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

    /// fmi2GetReal.
    pub fn get_real(&self, vrs: &[u32], out: &mut [f64]) -> Res<()> {
        for &vr in vrs {
            self.variable_for(vr)?;
        }
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = match self.info.variables[vr as usize].causality {
                Causality::Output => self.model.output(vr),
                _ => self.values[vr as usize],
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
        for (&vr, &v) in vrs.iter().zip(vals) {
            let var = self.variable_for(vr)?;
            match (var.causality, self.mode) {
                (Causality::Output, _) => {
                    return Err(format!("`{}` is an output and cannot be set", var.name))
                }
                (Causality::Parameter, Mode::StepComplete) => {
                    return Err(format!(
                        "`{}` is a fixed parameter: it cannot be set after initialization",
                        var.name
                    ))
                }
                _ => {}
            }
            var.range
                .check(v)
                .map_err(|e| format!("`{}` = {e}; nothing was set", var.name))?;
        }
        let before = (
            self.values.clone(),
            self.derivatives.clone(),
            self.model.save(),
        );
        let result = self.apply_set(vrs, vals);
        if result.is_err() {
            self.values = before.0;
            self.derivatives = before.1;
            if self.mode != Mode::Instantiated {
                let _ = self.model.configure(&self.values);
                let _ = self.model.load(&before.2);
            }
        }
        result
    }

    fn apply_set(&mut self, vrs: &[u32], vals: &[f64]) -> Res<()> {
        for (&vr, &v) in vrs.iter().zip(vals) {
            self.values[vr as usize] = v;
            self.derivatives[vr as usize] = 0.0;
            if self.mode == Mode::StepComplete {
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
            if !v.is_finite() {
                return Err(format!(
                    "derivative of `{}` = {v} is not finite; nothing was set",
                    var.name
                ));
            }
        }
        for (&vr, &v) in vrs.iter().zip(vals) {
            self.derivatives[vr as usize] = v;
            if self.mode != Mode::Instantiated {
                self.model.set_input(vr, self.values[vr as usize], v)?;
            }
        }
        Ok(())
    }

    /// fmi2DoStep.
    pub fn do_step(&mut self, t: f64, h: f64) -> Res<()> {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "communicationStepSize {h} must be positive and finite"
            ));
        }
        if !t.is_finite() || (t - self.time).abs() > time_tolerance(self.time) {
            return Err(format!(
                "currentCommunicationPoint {t} does not match the FMU's time {} (tolerance {:e})",
                self.time,
                time_tolerance(self.time)
            ));
        }
        if let Some(stop) = self.stop_time {
            if t + h > stop + time_tolerance(stop) {
                return Err(format!("a step to {} would pass stopTime {stop}", t + h));
            }
        }
        self.model.do_step(h, &mut self.values, &self.derivatives)?;
        self.time = t + h;
        if self.logs(LogCategory::All) {
            self.log(
                Fmi2Status::Ok,
                LogCategory::All,
                &format!("fmi2DoStep to t = {}", self.time),
            );
        }
        Ok(())
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> f64 {
        self.time
    }

    fn guid_hash(&self) -> [u8; 16] {
        fnv1a_128(crate::guid_of(self.info).as_bytes()).to_le_bytes()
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
        if nums.len() < 6 + 2 * n || nums[4] != n as f64 {
            return Err(bad());
        }
        let mode = Mode::from_code(nums[0]).ok_or_else(bad)?;
        let (time, start) = (nums[1], nums[2]);
        let stop = if nums[3].is_nan() {
            None
        } else {
            Some(nums[3])
        };
        let values = nums[5..5 + n].to_vec();
        let derivatives = nums[5 + n..5 + 2 * n].to_vec();
        let m = nums[5 + 2 * n];
        let model = &nums[6 + 2 * n..];
        if m != model.len() as f64 || !time.is_finite() || !start.is_finite() {
            return Err(bad());
        }
        // A configured model exactly when past instantiation; a stop time after the time.
        if model.is_empty() != (mode == Mode::Instantiated)
            || stop.is_some_and(|s| !s.is_finite() || s < start || s + time_tolerance(s) < time)
        {
            return Err(bad());
        }
        for (var, &v) in self.info.variables.iter().zip(&values) {
            if var.causality != Causality::Output {
                var.range
                    .check(v)
                    .map_err(|e| format!("serialized `{}` = {e}", var.name))?;
            }
        }
        if derivatives.iter().any(|d| !d.is_finite()) {
            return Err(bad());
        }
        let previous = self.serialize();
        let apply = |s: &mut Self| -> Res<()> {
            s.values = values.clone();
            s.derivatives = derivatives.clone();
            if model.is_empty() {
                s.model.load(&[])?;
            } else {
                s.model.configure(&s.values)?;
                s.model.load(model)?;
            }
            s.mode = mode;
            s.time = time;
            s.start_time = start;
            s.stop_time = stop;
            Ok(())
        };
        if let Err(e) = apply(self) {
            apply_back(self, &previous);
            return Err(format!("serialized state refused: {e}"));
        }
        self.log(
            Fmi2Status::Ok,
            LogCategory::Events,
            &format!("FMU state restored at t = {}", self.time),
        );
        Ok(())
    }
}

fn apply_back(inst: &mut Instance, previous: &[u8]) {
    // Our own bytes always load; if not, the instance falls back to a fresh start.
    if inst.deserialize(previous).is_err() {
        inst.set_defaults();
    }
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
