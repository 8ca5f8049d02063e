//! The call-sequence fuzzer's FMI 3.0 engine: random orders and arguments over every exported
//! `fmi3…` function (Co-Simulation and Model-Exchange instances of both models), checked
//! against an oracle written from the FMI 3.0 standard and the FMU's documented contract, as
//! the FMI 2.0 engine of the parent module is:
//!
//! - never fmi3OK where an error is required (wrong state, unknown or computed value
//!   references, values outside the declared [min, max], NaN/inf/1e308, bad or huge steps,
//!   communication points off the FMU's time, NULL arrays or out pointers, nValues that is not
//!   the sum of the variables' sizes (the quarter car's damper table is two arrays of 16, read
//!   from `modelDescription/fmi3/`'s `<Dimension>`), an array element's scalar value reference,
//!   truncated, corrupted, forged, foreign or FMI 2.0 states, unsupported functions);
//!   calls that cannot legitimately fail must succeed;
//! - no non-finite value with fmi3OK (fmi3GetFloat64, derivatives, states, directional and
//!   adjoint derivatives, lastSuccessfulTime), and no parameter or input outside its range in
//!   the serialized state after any call;
//! - a refused call, a read-only call and any call on another, a freed, a forged or no
//!   instance leave every instance bit-identical (serialized state before and after);
//! - the state machine and time follow the calls (a shadow per instance; after
//!   fmi3SetFMUState the instance's serialized state is the state's, bit for bit).
//!
//! Hangs are caught by the parent module's watchdog, crashes by the parent test running seeds
//! in child processes.

use super::*;

/// The models with FMI 3.0 archives: the first three of [`descriptions`] (the controller is
/// FMI 2.0 Co-Simulation only).
pub const N_MODELS3: usize = 3;

/// A model other than `model` among the FMI 3.0 ones (for foreign states).
fn other_model3(model: usize, k: usize) -> usize {
    (model + 1 + k % (N_MODELS3 - 1)) % N_MODELS3
}
use fmi_types::fmi3::{Fmi3Status, Fmi3ValueReference};
use suspension_fmu::fmi3::TIME_VR;

macro_rules! api3 {
    ($($t:tt)*) => {
        library_api!(Api3, FUNCTIONS3, "FMI 3.0"; $($t)*);
    };
}

fmi_types::with_fmi3_functions!(api3);

const OK3: Fmi3Status = Fmi3Status::Ok;
const ERR3: Fmi3Status = Fmi3Status::Error;

/// Offset of the FMI 3.0 functions' indices in the watchdog's function slot.
pub const WATCH_OFFSET: usize = 1000;

fn idx(name: &str) -> usize {
    FUNCTIONS3
        .iter()
        .position(|f| *f == name)
        .unwrap_or_else(|| panic!("{name} is not an FMI 3.0 function"))
}

fn watched3<R>(name: &str, f: impl FnOnce() -> R) -> R {
    watched(WATCH_OFFSET + idx(name), f)
}

/// The instantiation token of `modelDescription/fmi3/<id>.xml`.
fn load_token(id: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../modelDescription/fmi3/{id}.xml"));
    let xml = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = quick_xml::Reader::from_str(&xml);
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) if e.name().as_ref() == b"fmiModelDescription" => {
                return e
                    .try_get_attribute("instantiationToken")
                    .unwrap()
                    .expect("an instantiationToken")
                    .unescape_value()
                    .unwrap()
                    .into_owned();
            }
            Event::Eof => panic!("{id}: no fmiModelDescription"),
            _ => {}
        }
    }
}

/// The arrays of `modelDescription/fmi3/<id>.xml`: (value reference, `<Dimension start>`).
fn load_arrays(id: &str) -> Vec<(Vr, usize)> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../modelDescription/fmi3/{id}.xml"));
    let xml = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = quick_xml::Reader::from_str(&xml);
    let attr = |e: &quick_xml::events::BytesStart, name: &str| -> Option<String> {
        e.try_get_attribute(name)
            .unwrap()
            .map(|a| a.unescape_value().unwrap().into_owned())
    };
    let (mut open, mut arrays) = (None, Vec::new());
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) if e.name().as_ref() == b"Float64" => {
                open = attr(&e, "valueReference").map(|v| v.parse::<Vr>().unwrap());
            }
            Event::Empty(e) if e.name().as_ref() == b"Dimension" => {
                let n = attr(&e, "start")
                    .expect("a fixed dimension")
                    .parse()
                    .unwrap();
                arrays.push((open.expect("a Dimension inside a Float64"), n));
            }
            Event::Eof => return arrays,
            _ => {}
        }
    }
}

/// The FMI 3.0 arrays of each model (value reference, size), from its FMI 3.0 description.
pub fn arrays() -> &'static [Vec<(Vr, usize)>; N_MODELS3] {
    static A: OnceLock<[Vec<(Vr, usize)>; N_MODELS3]> = OnceLock::new();
    A.get_or_init(|| {
        [
            load_arrays("ChangingStiffnessQuarterCar"),
            load_arrays("ChangingStiffnessShock"),
            load_arrays("PassiveQuarterCar"),
        ]
    })
}

/// What FMI 3.0 value reference `vr` of `model` stands for: the scalar value references of
/// the FMI 2.0 table (an array's elements, which are the scalars from its own on), or `None`
/// for the scalar of an array element other than the first (not an FMI 3.0 variable).
fn expand(model: usize, vr: Vr) -> Option<Vec<Vr>> {
    for &(first, n) in &arrays()[model] {
        if vr == first {
            return Some((first..first + n as Vr).collect());
        }
        if (first..first + n as Vr).contains(&vr) {
            return None;
        }
    }
    Some(vec![vr])
}

/// The scalars behind `vrs`, or `None` if one is an element's scalar.
fn expand_all(model: usize, vrs: &[Vr]) -> Option<Vec<Vr>> {
    let mut out = Vec::with_capacity(vrs.len());
    for &vr in vrs {
        out.extend(expand(model, vr)?);
    }
    Some(out)
}

pub fn tokens() -> &'static [String; N_MODELS3] {
    static T: OnceLock<[String; N_MODELS3]> = OnceLock::new();
    T.get_or_init(|| {
        [
            load_token("ChangingStiffnessQuarterCar"),
            load_token("ChangingStiffnessShock"),
            load_token("PassiveQuarterCar"),
        ]
    })
}

// ---------------------------------------------------------------------------------------------
// The logger.

/// Messages an instance logged; a message without category or not UTF-8 is a defect.
#[derive(Default)]
pub struct Sink3 {
    pub messages: AtomicU64,
    pub bad: AtomicBool,
    pub last: std::sync::Mutex<String>,
}

pub unsafe extern "C" fn logger3(
    env: *mut c_void,
    _status: Fmi3Status,
    category: *const c_char,
    message: *const c_char,
) {
    if env.is_null() {
        return;
    }
    // SAFETY: the environment is the Sink3 the fuzzer passed and keeps alive.
    let sink = unsafe { &*(env as *const Sink3) };
    sink.messages.fetch_add(1, Ordering::Relaxed);
    // SAFETY: non-NULL C strings from the FMU, valid during the call.
    let ok = !category.is_null()
        && !message.is_null()
        && unsafe { CStr::from_ptr(message) }.to_str().is_ok();
    if !ok {
        sink.bad.store(true, Ordering::Relaxed);
    } else if let Ok(mut last) = sink.last.lock() {
        last.clear();
        // SAFETY: checked above.
        last.push_str(unsafe { CStr::from_ptr(message) }.to_str().unwrap_or(""));
    }
}

// ---------------------------------------------------------------------------------------------
// Shadows.

struct Inst3 {
    c: C,
    model: usize,
    me: bool,
    mode: Mode,
    time: f64,
    start: f64,
    stop: Option<f64>,
    sink: Box<Sink3>,
    tainted: bool,
}

struct State3 {
    h: C,
    owner: C,
    model: usize,
    bytes: Vec<u8>,
    live: bool,
    tainted: bool,
}

/// Counts of statuses per FMI 3.0 function: (ok, error, other).
#[derive(Debug, Clone)]
pub struct Stats3 {
    pub calls: u64,
    pub per_fn: Vec<[u64; 3]>,
}

impl Stats3 {
    fn new() -> Self {
        Self {
            calls: 0,
            per_fn: vec![[0; 3]; FUNCTIONS3.len()],
        }
    }
    fn count(&mut self, f: &str, s: Fmi3Status) {
        self.calls += 1;
        let k = match s {
            OK3 => 0,
            ERR3 => 1,
            _ => 2,
        };
        self.per_fn[idx(f)][k] += 1;
    }
    pub fn encode(&self) -> String {
        self.per_fn
            .iter()
            .map(|[a, b, c]| format!("{a}/{b}/{c}"))
            .collect::<Vec<_>>()
            .join(",")
    }
}

fn allows(e: Expect, s: Fmi3Status) -> bool {
    e.allows(Fmi2Status(s.0))
}

fn time_ok(t: f64) -> bool {
    Quantity::Time.contains(t)
}

fn tol(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

/// The fuzzer for one seed.
pub struct Fuzzer3<'a> {
    api: &'a Api3,
    rng: Rng,
    seed: u64,
    descs: &'static [Desc],
    insts: Vec<Inst3>,
    freed: Vec<C>,
    states: Vec<State3>,
    pool: [Vec<Vec<u8>>; N_MODELS3],
    pub stats: Stats3,
    trace: bool,
    recent: std::collections::VecDeque<String>,
    call_no: u64,
    scratch: Vec<u8>,
}

impl<'a> Fuzzer3<'a> {
    pub fn new(api: &'a Api3, seed: u64, trace: bool) -> Self {
        Self {
            api,
            rng: Rng::new(seed ^ 0x3333_0000_0000_0003),
            seed,
            descs: &descriptions()[..N_MODELS3],
            insts: Vec::new(),
            freed: Vec::new(),
            states: Vec::new(),
            pool: std::array::from_fn(|_| Vec::new()),
            stats: Stats3::new(),
            trace,
            recent: Default::default(),
            call_no: 0,
            scratch: vec![0; 64],
        }
    }

    /// Runs `calls` fuzzed calls; the first violation ends the seed.
    pub fn run(&mut self, calls: u64) -> Res {
        WATCH_SEED.store(self.seed, Ordering::SeqCst);
        let result = (|| -> Res {
            while self.stats.calls < calls {
                self.one()?;
            }
            for i in &self.insts {
                if i.sink.bad.load(Ordering::Relaxed) {
                    return Err(format!(
                        "seed {}: a message without category or not UTF-8",
                        self.seed
                    ));
                }
            }
            Ok(())
        })();
        for i in std::mem::take(&mut self.insts) {
            // SAFETY: a live handle of ours.
            watched3("fmi3FreeInstance", || unsafe {
                (self.api.fmi3FreeInstance)(i.c)
            });
        }
        result.map_err(|e: String| {
            let recent: Vec<String> = self.recent.iter().cloned().collect();
            format!("{e}\n  last calls:\n    {}", recent.join("\n    "))
        })
    }

    fn note(&mut self, f: &str, what: String) {
        self.call_no += 1;
        WATCH_CALL.store(self.call_no, Ordering::SeqCst);
        let line = format!("#{} {f}({what})", self.call_no);
        if self.trace {
            eprintln!("{line}");
        }
        if self.recent.len() == 24 {
            self.recent.pop_front();
        }
        self.recent.push_back(line);
    }

    fn fail(&self, f: &str, msg: impl std::fmt::Display) -> String {
        let logged: Vec<String> = self
            .insts
            .iter()
            .map(|i| i.sink.last.lock().map(|s| s.clone()).unwrap_or_default())
            .filter(|s| !s.is_empty())
            .collect();
        format!(
            "fmi3 seed {} call #{} {f}: {msg}\n  last message logged by each instance: {logged:?}",
            self.seed, self.call_no
        )
    }

    // ---- arguments -----------------------------------------------------------------------

    /// Value references: mostly of the model, sometimes time or nonsense; an array element's
    /// scalar mostly its array instead (else it is refused).
    fn vrs(&mut self, model: usize, settable: bool) -> Vec<Vr> {
        self.rng
            .vrs(
                &self.descs[model],
                settable,
                &[TIME_VR, 99, u32::MAX, TIME_VR + 1],
                0.05,
            )
            .into_iter()
            .map(|vr| {
                match arrays()[model]
                    .iter()
                    .find(|(f, n)| (*f..*f + *n as Vr).contains(&vr))
                {
                    Some(&(first, _)) if self.rng.chance(0.9) => first,
                    _ => vr,
                }
            })
            .collect()
    }

    /// nValues for `n_refs` value references standing for `n_scalars` values: mostly right,
    /// sometimes one off or the number of references.
    fn n_values(&mut self, n_refs: usize, n_scalars: usize) -> usize {
        match self.rng.below(40) {
            0 => n_scalars + 1,
            1 => n_scalars.saturating_sub(1),
            2 => n_refs,
            _ => n_scalars,
        }
    }

    /// An out pointer: `p`, or (rarely) NULL.
    fn out_ptr<T>(&mut self, p: *mut T) -> (*mut T, bool) {
        if self.rng.below(30) == 0 {
            (std::ptr::null_mut(), false)
        } else {
            (p, true)
        }
    }

    /// An instance: mostly a live one, sometimes NULL, freed, forged or a state handle.
    fn instance(&mut self) -> (C, Option<usize>) {
        if !self.insts.is_empty() && self.rng.chance(0.94) {
            let i = self.rng.below(self.insts.len());
            return (self.insts[i].c, Some(i));
        }
        let live: Vec<C> = self.insts.iter().map(|i| i.c).collect();
        loop {
            let c: C = match self.rng.below(6) {
                0 => std::ptr::null_mut(),
                1 if !self.freed.is_empty() => *self.rng.pick(&self.freed),
                2 if !live.is_empty() => {
                    let base = *self.rng.pick(&live) as usize;
                    (base ^ (1usize << self.rng.below(48))) as C
                }
                3 => self.rng.u64() as usize as C,
                4 => self.scratch.as_mut_ptr() as C,
                _ if !self.states.is_empty() => {
                    let k = self.rng.below(self.states.len());
                    self.states[k].h
                }
                _ => 1usize as C,
            };
            if !live.contains(&c) {
                return (c, None);
            }
        }
    }

    // ---- snapshots and checks ---------------------------------------------------------------

    fn snapshot(&self, i: usize) -> Result<Vec<u8>, String> {
        let (c, api) = (self.insts[i].c, self.api);
        let fail = |what: &str| {
            format!(
                "fmi3 seed {} call #{}: snapshot: {what}",
                self.seed, self.call_no
            )
        };
        let mut st: C = std::ptr::null_mut();
        // SAFETY: a live handle, valid out pointers and buffer sizes.
        unsafe {
            if watched3("fmi3GetFMUState", || (api.fmi3GetFMUState)(c, &mut st)) != OK3 {
                return Err(fail("fmi3GetFMUState refused"));
            }
            let mut n = 0usize;
            if watched3("fmi3SerializedFMUStateSize", || {
                (api.fmi3SerializedFMUStateSize)(c, st, &mut n)
            }) != OK3
            {
                return Err(fail("fmi3SerializedFMUStateSize refused"));
            }
            let mut buf = vec![0u8; n];
            if watched3("fmi3SerializeFMUState", || {
                (api.fmi3SerializeFMUState)(c, st, buf.as_mut_ptr(), n)
            }) != OK3
            {
                return Err(fail("fmi3SerializeFMUState refused"));
            }
            if watched3("fmi3FreeFMUState", || (api.fmi3FreeFMUState)(c, &mut st)) != OK3
                || !st.is_null()
            {
                return Err(fail("fmi3FreeFMUState refused or left the pointer"));
            }
            Ok(buf)
        }
    }

    /// Snapshots of the target and of one other live instance.
    fn before(&mut self, target: Option<usize>) -> Result<Vec<(usize, Vec<u8>)>, String> {
        let mut which: Vec<usize> = target.into_iter().collect();
        if !self.insts.is_empty() {
            let k = self.rng.below(self.insts.len());
            if Some(k) != target {
                which.push(k);
            }
        }
        which.iter().map(|&i| Ok((i, self.snapshot(i)?))).collect()
    }

    /// Checks the status and that instances which must be unchanged are; returns the
    /// target's state after the call.
    fn finish(
        &mut self,
        f: &str,
        s: Fmi3Status,
        expect: Expect,
        target: Option<usize>,
        mutating: bool,
        before: &[(usize, Vec<u8>)],
    ) -> Result<Option<Vec<u8>>, String> {
        self.stats.count(f, s);
        let call = Called {
            status: s.to_string(),
            allowed: allows(expect, s),
            ok: s == OK3,
            error: "fmi3Error",
        };
        judge(&call, expect, target, mutating, before, |i| {
            self.snapshot(i)
        })
        .map_err(|e| e.map_or_else(|snapshot| snapshot, |violation| self.fail(f, violation)))
    }

    /// The instance's serialized state agrees with its shadow and the declared ranges.
    fn check_state(&self, f: &str, i: usize, bytes: &[u8]) -> Res {
        let s = &self.insts[i];
        let d = check_decoded(
            &self.descs[s.model],
            bytes,
            (s.mode, s.time, s.start, s.stop),
        )
        .map_err(|e| self.fail(f, e))?;
        if d.derivatives().iter().any(|&x| x != 0.0) {
            return Err(self.fail(f, "FMI 3.0 has no input derivatives, yet one is set"));
        }
        Ok(())
    }

    /// One call on `target` (or a non-instance): notes it, snapshots, runs it, checks the
    /// status and the unchanged instances, and the target's state after a success.
    #[allow(clippy::too_many_arguments)]
    fn call(
        &mut self,
        f: &'static str,
        what: String,
        target: Option<usize>,
        expect: Expect,
        mutating: bool,
        run: impl FnOnce() -> Fmi3Status,
    ) -> Result<(Fmi3Status, Option<Vec<u8>>), String> {
        // A call on no instance must be refused.
        let expect = if target.is_none() {
            Expect::Error("not a live FMI 3.0 instance")
        } else {
            expect
        };
        self.note(f, what);
        let before = self.before(target)?;
        let s = watched3(f, run);
        let after = self.finish(f, s, expect, target, mutating, &before)?;
        Ok((s, after))
    }

    fn remember(&mut self, model: usize, bytes: &[u8]) {
        let p = &mut self.pool[model];
        if p.len() < 8 {
            p.push(bytes.to_vec());
        } else if self.rng.chance(0.05) {
            let k = self.rng.below(8);
            p[k] = bytes.to_vec();
        }
    }

    fn live_state(&self, h: C) -> Option<usize> {
        self.states
            .iter()
            .position(|s| s.live && s.h == h && !h.is_null())
    }

    // ---- one call ------------------------------------------------------------------------

    fn one(&mut self) -> Res {
        if self.insts.is_empty() && self.rng.chance(0.9) {
            return self.instantiate();
        }
        if self.insts.len() > 6 {
            return self.free_instance();
        }
        // A third of the calls drive an instance on, so that every mode is reached.
        if !self.insts.is_empty() && self.rng.chance(0.35) {
            let i = self.rng.below(self.insts.len());
            let r = self.rng.below(10);
            let name = match (self.insts[i].mode, self.insts[i].me) {
                (Mode::Instantiated, _) => match r {
                    0..=3 => "fmi3SetFloat64",
                    _ => "fmi3EnterInitializationMode",
                },
                (Mode::Init, _) => match r {
                    0..=2 => "fmi3SetFloat64",
                    _ => "fmi3ExitInitializationMode",
                },
                (Mode::StepComplete, _) => match r {
                    0 => "fmi3SetFloat64",
                    1 => "fmi3GetFMUState",
                    2 => "fmi3SetFMUState",
                    3 => "fmi3GetFloat64",
                    4 => "fmi3GetDirectionalDerivative",
                    _ => "fmi3DoStep",
                },
                (Mode::Terminated, _) => match r {
                    0..=5 => "fmi3Reset",
                    _ => "fmi3GetFloat64",
                },
                (Mode::Event, _) => match r {
                    0 => "fmi3SetFloat64",
                    1 | 2 => "fmi3UpdateDiscreteStates",
                    3 => "fmi3GetDirectionalDerivative",
                    _ => "fmi3EnterContinuousTimeMode",
                },
                (Mode::Continuous, _) => match r {
                    0 => "fmi3SetFloat64",
                    1 | 2 => "fmi3SetTime",
                    3 | 4 => "fmi3SetContinuousStates",
                    5 => "fmi3GetContinuousStateDerivatives",
                    6 => "fmi3CompletedIntegratorStep",
                    7 => "fmi3GetAdjointDerivative",
                    8 => "fmi3SetFMUState",
                    _ => "fmi3EnterEventMode",
                },
            };
            return self.dispatch(name, Some(i));
        }
        let name = *self.rng.pick(FUNCTIONS3);
        self.dispatch(name, None)
    }

    fn dispatch(&mut self, name: &'static str, focus: Option<usize>) -> Res {
        let (c, t) = match focus {
            Some(i) => (self.insts[i].c, Some(i)),
            None => self.instance(),
        };
        match name {
            "fmi3GetVersion" => {
                self.note("fmi3GetVersion", String::new());
                // SAFETY: no arguments; a static string back.
                let v = watched3(name, || unsafe {
                    CStr::from_ptr((self.api.fmi3GetVersion)())
                });
                self.stats.count(name, OK3);
                if v.to_bytes() != b"3.0" {
                    return Err(self.fail(name, format!("version {v:?}")));
                }
                Ok(())
            }
            "fmi3InstantiateModelExchange" | "fmi3InstantiateCoSimulation" => self.instantiate(),
            "fmi3InstantiateScheduledExecution" => {
                self.note(name, String::new());
                let sink = Sink3::default();
                let tok = CString::new(tokens()[0].clone()).unwrap();
                // SAFETY: valid strings and callback; the sink outlives the call.
                let h = watched3(name, || unsafe {
                    (self.api.fmi3InstantiateScheduledExecution)(
                        c"se".as_ptr(),
                        tok.as_ptr(),
                        std::ptr::null(),
                        false,
                        false,
                        &sink as *const Sink3 as *mut c_void,
                        Some(logger3),
                        None,
                        None,
                        None,
                    )
                });
                self.stats.count(name, if h.is_null() { ERR3 } else { OK3 });
                if !h.is_null() {
                    return Err(self.fail(
                        name,
                        "Scheduled Execution is not provided, yet an instance came back",
                    ));
                }
                Ok(())
            }
            "fmi3FreeInstance" => self.free_instance(),
            "fmi3SetDebugLogging" => self.set_debug_logging(c, t),
            "fmi3EnterInitializationMode" => self.enter_initialization_mode(c, t),
            "fmi3ExitInitializationMode" => {
                let ok = t.is_some_and(|i| self.insts[i].mode == Mode::Init);
                let e = if ok {
                    Expect::Either
                } else {
                    Expect::Error("not in Initialization Mode")
                };
                // SAFETY: the handle is never dereferenced.
                let (s, after) = self.call(name, String::new(), t, e, true, || unsafe {
                    (self.api.fmi3ExitInitializationMode)(c)
                })?;
                if let (Some(i), OK3) = (t, s) {
                    self.insts[i].mode = if self.insts[i].me {
                        Mode::Event
                    } else {
                        Mode::StepComplete
                    };
                    self.check_state(name, i, &after.unwrap())?;
                }
                Ok(())
            }
            "fmi3EnterEventMode"
            | "fmi3EnterContinuousTimeMode"
            | "fmi3Terminate"
            | "fmi3Reset"
            | "fmi3EvaluateDiscreteStates"
            | "fmi3EnterStepMode"
            | "fmi3EnterConfigurationMode"
            | "fmi3ExitConfigurationMode" => self.mode_change(name, c, t),
            "fmi3GetFloat64" => self.get_float64(c, t),
            "fmi3SetFloat64" => self.set_float64(c, t),
            "fmi3GetFMUState" => self.get_fmu_state(c, t),
            "fmi3SetFMUState" => self.set_fmu_state(c, t),
            "fmi3FreeFMUState" => self.free_fmu_state(c, t),
            "fmi3SerializedFMUStateSize" | "fmi3SerializeFMUState" => self.serialize(name, c, t),
            "fmi3DeserializeFMUState" => self.deserialize(c, t),
            "fmi3GetDirectionalDerivative" | "fmi3GetAdjointDerivative" => {
                self.derivative(name, c, t)
            }
            "fmi3UpdateDiscreteStates" => self.update_discrete_states(c, t),
            "fmi3CompletedIntegratorStep" => self.completed_integrator_step(c, t),
            "fmi3SetTime" => self.set_time(c, t),
            "fmi3SetContinuousStates" => self.set_continuous_states(c, t),
            "fmi3GetContinuousStateDerivatives"
            | "fmi3GetEventIndicators"
            | "fmi3GetContinuousStates"
            | "fmi3GetNominalsOfContinuousStates" => self.get_array(name, c, t),
            "fmi3GetNumberOfEventIndicators" | "fmi3GetNumberOfContinuousStates" => {
                self.get_number(name, c, t)
            }
            "fmi3DoStep" => self.do_step(c, t),
            _ => self.unsupported_or_other_type(name, c, t),
        }
    }

    // ---- instantiation -----------------------------------------------------------------------

    fn instantiate(&mut self) -> Res {
        let me = self.rng.chance(0.4);
        let model = self.rng.below(N_MODELS3);
        let token = match self.rng.below(12) {
            0 => Some(self.descs[model].guid.clone()), // the FMI 2.0 GUID
            1 => Some("{00000000-0000-0000-0000-000000000000}".to_string()),
            2 => None,
            _ => Some(tokens()[model].clone()),
        };
        let name = match self.rng.below(20) {
            0 => None,
            1 => Some(String::new()),
            _ => Some(format!("i{}", self.call_no)),
        };
        let event_mode = !me && self.rng.chance(0.05);
        let n_req = if !me && self.rng.chance(0.05) { 1 } else { 0 };
        let with_logger = self.rng.chance(0.95);
        let logging_on = self.rng.chance(0.2);
        let good = token.as_deref() == Some(tokens()[model].as_str())
            && name.as_deref().is_some_and(|n| !n.is_empty())
            && !event_mode
            && n_req == 0;
        let f = if me {
            "fmi3InstantiateModelExchange"
        } else {
            "fmi3InstantiateCoSimulation"
        };
        self.note(f, format!("model {model}, token {token:?}, name {name:?}, eventModeUsed {event_mode}, nRequired {n_req}"));
        let sink = Box::new(Sink3::default());
        let env = &*sink as *const Sink3 as *mut c_void;
        let tok = token.map(|t| CString::new(t).unwrap());
        let nm = name.map(|n| CString::new(n).unwrap());
        let p = |s: &Option<CString>| s.as_ref().map_or(std::ptr::null(), |s| s.as_ptr());
        let req = [0 as Fmi3ValueReference; 1];
        let logger = if with_logger {
            Some(logger3 as _)
        } else {
            None
        };
        // SAFETY: valid or NULL strings, a valid array and callback; the sink lives as long
        // as the instance (it is moved into the shadow).
        let c = watched3(f, || unsafe {
            if me {
                (self.api.fmi3InstantiateModelExchange)(
                    p(&nm),
                    p(&tok),
                    std::ptr::null(),
                    false,
                    logging_on,
                    env,
                    logger,
                )
            } else {
                (self.api.fmi3InstantiateCoSimulation)(
                    p(&nm),
                    p(&tok),
                    std::ptr::null(),
                    false,
                    false,
                    event_mode,
                    false,
                    req.as_ptr(),
                    n_req,
                    env,
                    logger,
                    None,
                )
            }
        });
        self.stats.count(f, if c.is_null() { ERR3 } else { OK3 });
        if good == c.is_null() {
            return Err(self.fail(
                f,
                if good {
                    "a valid instantiation failed"
                } else {
                    "an invalid instantiation succeeded"
                },
            ));
        }
        if !c.is_null() {
            self.insts.push(Inst3 {
                c,
                model,
                me,
                mode: Mode::Instantiated,
                time: 0.0,
                start: 0.0,
                stop: None,
                sink,
                tainted: false,
            });
            let i = self.insts.len() - 1;
            let b = self.snapshot(i)?;
            self.check_state(f, i, &b)?;
        }
        Ok(())
    }

    fn free_instance(&mut self) -> Res {
        let (c, t) = self.instance();
        self.note("fmi3FreeInstance", format!("{c:?}"));
        // Another instance must not change.
        let other = (0..self.insts.len()).find(|&k| Some(k) != t);
        let before = match other {
            Some(k) => Some(self.snapshot(k)?),
            None => None,
        };
        // SAFETY: the handle is never dereferenced.
        watched3("fmi3FreeInstance", || unsafe {
            (self.api.fmi3FreeInstance)(c)
        });
        self.stats.count("fmi3FreeInstance", OK3);
        if let Some(i) = t {
            let inst = self.insts.remove(i);
            for s in self.states.iter_mut().filter(|s| s.owner == inst.c) {
                s.live = false;
            }
            self.freed.push(inst.c);
        }
        if let (Some(k), Some(b)) = (other, before) {
            let k = if t.is_some_and(|i| i < k) { k - 1 } else { k };
            if self.snapshot(k)? != b {
                return Err(self.fail("fmi3FreeInstance", "freeing changed another instance"));
            }
        }
        // A freed handle is refused.
        if t.is_some() {
            // SAFETY: the handle is never dereferenced.
            let s = watched3("fmi3Reset", || unsafe { (self.api.fmi3Reset)(c) });
            if s != ERR3 {
                return Err(self.fail("fmi3Reset", "a freed instance was not refused"));
            }
        }
        Ok(())
    }

    // ---- common functions --------------------------------------------------------------------

    fn set_debug_logging(&mut self, c: C, t: Option<usize>) -> Res {
        let names = [
            "logEvents",
            "logStatusWarning",
            "logStatusDiscard",
            "logStatusError",
            "logStatusFatal",
            "logAll",
        ];
        let n = self.rng.below(4);
        let mut bad = false;
        let cats: Vec<CString> = (0..n)
            .map(|_| {
                if self.rng.chance(0.1) {
                    bad = true;
                    CString::new("logNothing").unwrap()
                } else {
                    CString::new(*self.rng.pick(&names)).unwrap()
                }
            })
            .collect();
        let mut ptrs: Vec<*const c_char> = cats.iter().map(|c| c.as_ptr()).collect();
        if n > 0 && self.rng.chance(0.05) {
            ptrs[0] = std::ptr::null();
            bad = true;
        }
        let (p, len, valid) = self.rng.array_arg(&ptrs);
        let on = self.rng.chance(0.3);
        let e = if !valid || (bad && len > 0) {
            Expect::Error("bad categories")
        } else {
            Expect::Ok
        };
        // SAFETY: arrays of the stated lengths or refused before being read.
        self.call(
            "fmi3SetDebugLogging",
            format!("{on}, {len}"),
            t,
            e,
            false,
            || unsafe { (self.api.fmi3SetDebugLogging)(c, on, len, p) },
        )?;
        Ok(())
    }

    fn enter_initialization_mode(&mut self, c: C, t: Option<usize>) -> Res {
        let start = if self.rng.chance(0.8) {
            self.rng.pick(&[0.0, 0.0, 1.0, 12.5]).to_owned()
        } else {
            self.rng.real()
        };
        let stop_defined = self.rng.chance(0.5);
        let stop = if self.rng.chance(0.8) {
            start + self.rng.log_uniform(1e-3, 100.0)
        } else {
            self.rng.real()
        };
        let ok_mode = t.is_some_and(|i| self.insts[i].mode == Mode::Instantiated);
        let e = if !ok_mode {
            Expect::Error("not in Instantiated")
        } else if !time_ok(start) || (stop_defined && (!time_ok(stop) || stop < start)) {
            Expect::Error("start or stop time outside the time domain or stop < start")
        } else {
            Expect::Either
        };
        // SAFETY: the handle is never dereferenced.
        let (s, after) = self.call(
            "fmi3EnterInitializationMode",
            format!("{start}, {stop_defined}, {stop}"),
            t,
            e,
            true,
            || unsafe {
                (self.api.fmi3EnterInitializationMode)(c, false, 0.0, start, stop_defined, stop)
            },
        )?;
        if let (Some(i), OK3) = (t, s) {
            let inst = &mut self.insts[i];
            inst.mode = Mode::Init;
            inst.start = start;
            inst.time = start;
            inst.stop = stop_defined.then_some(stop);
            self.check_state("fmi3EnterInitializationMode", i, &after.unwrap())?;
        }
        Ok(())
    }

    fn mode_change(&mut self, name: &'static str, c: C, t: Option<usize>) -> Res {
        let (mode, me) = t.map_or((Mode::Instantiated, false), |i| {
            (self.insts[i].mode, self.insts[i].me)
        });
        let (allowed, to) = match name {
            "fmi3EnterEventMode" => (me && mode == Mode::Continuous, Some(Mode::Event)),
            "fmi3EnterContinuousTimeMode" => (me && mode == Mode::Event, Some(Mode::Continuous)),
            "fmi3Terminate" => (
                matches!(mode, Mode::StepComplete | Mode::Event | Mode::Continuous),
                Some(Mode::Terminated),
            ),
            "fmi3Reset" => (true, Some(Mode::Instantiated)),
            "fmi3EvaluateDiscreteStates" => {
                (me && matches!(mode, Mode::Event | Mode::Continuous), None)
            }
            // No Event Mode in Co-Simulation, no Configuration Mode.
            _ => (false, None),
        };
        let e = if allowed {
            Expect::Ok
        } else {
            Expect::Error("not allowed in this mode or not provided")
        };
        let api = self.api;
        let f = match name {
            "fmi3EnterEventMode" => api.fmi3EnterEventMode,
            "fmi3EnterContinuousTimeMode" => api.fmi3EnterContinuousTimeMode,
            "fmi3Terminate" => api.fmi3Terminate,
            "fmi3Reset" => api.fmi3Reset,
            "fmi3EvaluateDiscreteStates" => api.fmi3EvaluateDiscreteStates,
            "fmi3EnterStepMode" => api.fmi3EnterStepMode,
            "fmi3EnterConfigurationMode" => api.fmi3EnterConfigurationMode,
            _ => api.fmi3ExitConfigurationMode,
        };
        // SAFETY: the handle is never dereferenced.
        let (s, after) = self.call(name, String::new(), t, e, to.is_some(), || unsafe { f(c) })?;
        if let (Some(i), OK3, Some(to)) = (t, s, to) {
            let inst = &mut self.insts[i];
            inst.mode = to;
            if name == "fmi3Reset" {
                inst.time = 0.0;
                inst.start = 0.0;
                inst.stop = None;
                inst.tainted = false;
            }
            self.check_state(name, i, &after.unwrap())?;
        }
        Ok(())
    }

    fn get_modes(mode: Mode) -> bool {
        mode != Mode::Instantiated
    }

    fn get_float64(&mut self, c: C, t: Option<usize>) -> Res {
        let model = t.map_or(0, |i| self.insts[i].model);
        let settable_only = self.rng.chance(0.3);
        let vrs = self.vrs(model, settable_only);
        let (p, n, valid) = self.rng.array_arg(&vrs);
        // What the FMU sees (the first n: all or none, when the arrays are valid).
        let eff = &vrs[..if valid { n } else { vrs.len() }];
        let scalars = expand_all(model, eff);
        let n_scalars = scalars.as_ref().map_or(eff.len(), Vec::len);
        let n_values = if self.rng.chance(0.03) {
            n.wrapping_add(1)
        } else if valid {
            self.n_values(n, n_scalars)
        } else {
            n
        };
        let mut out = vec![f64::NAN; n_scalars.max(n_values.min(1 << 16)) + 1];
        let (op, _) = self.out_ptr(out.as_mut_ptr());
        let op_ok = !op.is_null() || n_values == 0;
        let desc = &self.descs[model];
        let known = |v: &Vr| *v == TIME_VR || (*v as usize) < desc.vars.len();
        let e = match (&scalars, t) {
            (_, Some(i)) if !Self::get_modes(self.insts[i].mode) => {
                Expect::Error("not readable in Instantiated")
            }
            _ if !valid || !op_ok => Expect::Error("bad arrays"),
            (None, _) => Expect::Error("an array element's scalar value reference"),
            (Some(_), _) if n_values != n_scalars => {
                Expect::Error("nValues is not the sum of the sizes")
            }
            (Some(sc), _) if !sc.iter().all(known) => Expect::Error("unknown value reference"),
            (Some(sc), _)
                if sc
                    .iter()
                    .all(|&v| v == TIME_VR || desc.settable(v as usize)) =>
            {
                Expect::Ok
            }
            _ => Expect::Either,
        };
        // SAFETY: arrays at least as long as stated (out has room for nValues), or refused
        // before being read.
        let (s, _) = self.call(
            "fmi3GetFloat64",
            format!("{vrs:?}, nValues {n_values}"),
            t,
            e,
            false,
            || unsafe { (self.api.fmi3GetFloat64)(c, p, n, op, n_values) },
        )?;
        if let (Some(i), OK3, Some(sc)) = (t, s, &scalars) {
            for (k, &vr) in sc.iter().enumerate() {
                let v = out[k];
                if !v.is_finite() {
                    return Err(self.fail("fmi3GetFloat64", format!("vr {vr} = {v} with fmi3OK")));
                }
                if vr == TIME_VR && v.to_bits() != self.insts[i].time.to_bits() {
                    return Err(self.fail(
                        "fmi3GetFloat64",
                        format!("time {v}, the FMU's is {}", self.insts[i].time),
                    ));
                }
                if vr != TIME_VR && desc.settable(vr as usize) && !desc.in_range(vr as usize, v) {
                    return Err(
                        self.fail("fmi3GetFloat64", format!("vr {vr} = {v} outside its range"))
                    );
                }
            }
        }
        Ok(())
    }

    fn set_float64(&mut self, c: C, t: Option<usize>) -> Res {
        let model = t.map_or(0, |i| self.insts[i].model);
        let vrs = self.vrs(model, true);
        let (p, n, valid) = self.rng.array_arg(&vrs);
        let eff = &vrs[..if valid { n } else { vrs.len() }];
        // One value per scalar (an array's elements are the table's scalars from its own on);
        // an element's scalar reference stands for itself here (and is refused).
        let scalars = expand_all(model, eff);
        let flat: Vec<Vr> = scalars.clone().unwrap_or_else(|| eff.to_vec());
        let mut vals: Vec<f64> = flat
            .iter()
            .map(|&v| self.rng.value_for(&self.descs[model], v as usize))
            .collect();
        // One more, so that an nValues one over points into the array (and must be refused).
        vals.push(0.0);
        let vp = if self.rng.chance(0.03) {
            std::ptr::null()
        } else {
            vals.as_ptr()
        };
        let n_values = if self.rng.chance(0.03) {
            n.saturating_sub(1)
        } else if valid {
            self.n_values(n, flat.len())
        } else {
            n
        };
        let n_values = n_values.min(vals.len());
        let vvalid = !vp.is_null() || n_values == 0;
        let desc = &self.descs[model];
        let mode = t.map_or(Mode::Instantiated, |i| self.insts[i].mode);
        let stepping = mode.stepping();
        let mut why = None;
        if !mode.set() {
            why = Some("not settable in Terminated");
        } else if !valid || !vvalid {
            why = Some("bad arrays");
        } else if scalars.is_none() {
            why = Some("an array element's scalar value reference");
        } else if n_values != flat.len() {
            why = Some("nValues is not the sum of the sizes");
        } else {
            for (&vr, &v) in flat.iter().zip(&vals) {
                let Some(var) = desc.vars.get(vr as usize) else {
                    why = Some("unknown value reference or time");
                    break;
                };
                if var.causality.computed() {
                    why = Some("a computed variable");
                } else if var.causality == Causality::Parameter && stepping {
                    why = Some("a fixed parameter after initialisation");
                } else if !desc.in_range(vr as usize, v) {
                    why = Some("a value outside the declared range");
                }
                if why.is_some() {
                    break;
                }
            }
        }
        let e = why.map_or(Expect::Either, Expect::Error);
        // SAFETY: arrays at least as long as stated, or refused before being read.
        let (s, after) = self.call(
            "fmi3SetFloat64",
            format!(
                "{vrs:?} = {vals:?}, n {n}, nValues {n_values}, values NULL {}",
                vp.is_null()
            ),
            t,
            e,
            true,
            || unsafe { (self.api.fmi3SetFloat64)(c, p, n, vp, n_values) },
        )?;
        if let (Some(i), OK3) = (t, s) {
            self.check_state("fmi3SetFloat64", i, &after.unwrap())?;
        }
        Ok(())
    }

    // ---- FMU states --------------------------------------------------------------------------

    fn get_fmu_state(&mut self, c: C, t: Option<usize>) -> Res {
        // A new state, or overwriting a live one, or a freed one (refused).
        let reuse = if !self.states.is_empty() && self.rng.chance(0.3) {
            Some(self.rng.below(self.states.len()))
        } else {
            None
        };
        let mut h: C = reuse.map_or(std::ptr::null_mut(), |k| self.states[k].h);
        let (hp, hvalid) = self.out_ptr(&mut h as *mut C);
        let e = if !hvalid {
            Expect::Error("NULL FMUState pointer")
        } else if reuse.is_some_and(|k| !self.states[k].live) {
            Expect::Error("overwriting a freed state")
        } else {
            Expect::Ok
        };
        // SAFETY: a writable pointer or NULL.
        let (s, after) = self.call(
            "fmi3GetFMUState",
            format!("{reuse:?}"),
            t,
            e,
            false,
            || unsafe { (self.api.fmi3GetFMUState)(c, hp) },
        )?;
        if let (Some(i), OK3) = (t, s) {
            let bytes = after.unwrap();
            let (model, owner, tainted) = (self.insts[i].model, c, self.insts[i].tainted);
            match reuse {
                Some(k) => {
                    self.states[k].bytes = bytes.clone();
                    self.states[k].model = model;
                    self.states[k].tainted = tainted;
                }
                None => self.states.push(State3 {
                    h,
                    owner,
                    model,
                    bytes: bytes.clone(),
                    live: true,
                    tainted,
                }),
            }
            self.remember(model, &bytes);
            if self.states.len() > 48 {
                if let Some(k) = self.states.iter().position(|s| !s.live) {
                    self.states.remove(k);
                }
            }
        }
        Ok(())
    }

    fn set_fmu_state(&mut self, c: C, t: Option<usize>) -> Res {
        let k = (!self.states.is_empty()).then(|| self.rng.below(self.states.len()));
        let h = match (k, self.rng.below(20)) {
            (_, 0) => std::ptr::null_mut(),
            (_, 1) => self.scratch.as_mut_ptr() as C,
            (Some(k), _) => self.states[k].h,
            (None, _) => 7usize as C,
        };
        let rec = self.live_state(h);
        let e = match (t, rec) {
            (_, None) => Expect::Error("not a live FMU state"),
            (Some(i), Some(r)) if self.states[r].model != self.insts[i].model => {
                Expect::Error("another model's state")
            }
            (Some(i), Some(r)) if !state_mode_of(&self.states[r].bytes, self.insts[i].me) => {
                Expect::Error("a state of the other interface's modes")
            }
            _ => Expect::Either,
        };
        // SAFETY: the state handle is never dereferenced.
        let (s, after) = self.call("fmi3SetFMUState", format!("{h:?}"), t, e, true, || unsafe {
            (self.api.fmi3SetFMUState)(c, h)
        })?;
        if let (Some(i), OK3, Some(r)) = (t, s, rec) {
            let after = after.unwrap();
            if after != self.states[r].bytes {
                return Err(self.fail(
                    "fmi3SetFMUState",
                    "the restored state is not the state's, bit for bit",
                ));
            }
            let d = Decoded::parse(&after, self.descs[self.insts[i].model].vars.len())
                .ok_or_else(|| self.fail("fmi3SetFMUState", "restored state does not parse"))?;
            let inst = &mut self.insts[i];
            inst.mode = Mode::from_code(d.mode()).ok_or("mode")?;
            inst.time = d.time();
            inst.start = d.start();
            inst.stop = d.stop();
            inst.tainted = self.states[r].tainted;
            self.check_state("fmi3SetFMUState", i, &after)?;
        }
        Ok(())
    }

    fn free_fmu_state(&mut self, c: C, t: Option<usize>) -> Res {
        let k = (!self.states.is_empty()).then(|| self.rng.below(self.states.len()));
        let mut h: C = match (k, self.rng.below(10)) {
            (_, 0) => std::ptr::null_mut(),
            (Some(k), _) => self.states[k].h,
            (None, _) => 9usize as C,
        };
        let null_ptr = self.rng.chance(0.05);
        let rec = self.live_state(h);
        let e = if null_ptr || h.is_null() || rec.is_some() {
            Expect::Ok
        } else {
            Expect::Error("not a live FMU state")
        };
        let hp: *mut C = if null_ptr {
            std::ptr::null_mut()
        } else {
            &mut h
        };
        // SAFETY: a readable and writable pointer or NULL.
        let (s, _) = self.call(
            "fmi3FreeFMUState",
            format!("{h:?}"),
            t,
            e,
            false,
            || unsafe { (self.api.fmi3FreeFMUState)(c, hp) },
        )?;
        if let (Some(_), OK3, Some(r)) = (t, s, rec) {
            if !null_ptr {
                if !h.is_null() {
                    return Err(self.fail("fmi3FreeFMUState", "the pointer was not set to NULL"));
                }
                self.states[r].live = false;
            }
        }
        Ok(())
    }

    fn serialize(&mut self, name: &'static str, c: C, t: Option<usize>) -> Res {
        let k = (!self.states.is_empty()).then(|| self.rng.below(self.states.len()));
        let h = match (k, self.rng.below(15)) {
            (_, 0) => std::ptr::null_mut(),
            (Some(k), _) => self.states[k].h,
            (None, _) => 5usize as C,
        };
        let rec = self.live_state(h);
        let len = rec.map_or(0, |r| self.states[r].bytes.len());
        if name == "fmi3SerializedFMUStateSize" {
            let mut n = usize::MAX;
            let (np, nvalid) = self.out_ptr(&mut n as *mut usize);
            let e = if rec.is_some() && nvalid {
                Expect::Ok
            } else {
                Expect::Error("not a live state or NULL size")
            };
            // SAFETY: a writable pointer or NULL.
            let (s, _) = self.call(name, format!("{h:?}"), t, e, false, || unsafe {
                (self.api.fmi3SerializedFMUStateSize)(c, h, np)
            })?;
            if s == OK3 && t.is_some() && n != len {
                return Err(self.fail(name, format!("size {n}, the state has {len} bytes")));
            }
        } else {
            let size = match self.rng.below(10) {
                0 => len.saturating_sub(1),
                1 => len + 7,
                _ => len,
            };
            let mut buf = vec![0xAAu8; size.max(1)];
            let (bp, bvalid) = self.out_ptr(buf.as_mut_ptr());
            let e = if rec.is_some() && size >= len && (bvalid || len == 0) {
                Expect::Ok
            } else {
                Expect::Error("not a live state, a short buffer or NULL")
            };
            // SAFETY: a buffer of `size` bytes (at least one) or NULL.
            let (s, _) = self.call(name, format!("{h:?}, {size}"), t, e, false, || unsafe {
                (self.api.fmi3SerializeFMUState)(c, h, bp, size)
            })?;
            if let (OK3, Some(r), Some(_)) = (s, rec, t) {
                if buf[..len] != self.states[r].bytes[..] {
                    return Err(self.fail(name, "the serialized bytes are not the state's"));
                }
            }
        }
        Ok(())
    }

    fn deserialize(&mut self, c: C, t: Option<usize>) -> Res {
        let (model, me) = t.map_or((0, false), |i| (self.insts[i].model, self.insts[i].me));
        let own = (!self.pool[model].is_empty())
            .then(|| self.pool[model][self.rng.below(self.pool[model].len())].clone());
        let foreign = other_model3(model, self.rng.below(2));
        let other = (!self.pool[foreign].is_empty())
            .then(|| self.pool[foreign][self.rng.below(self.pool[foreign].len())].clone());
        let n_vars = self.descs[model].vars.len();
        // (bytes, why it must be refused, tainted)
        let (bytes, why, tainted): (Vec<u8>, Option<&'static str>, bool) =
            match (own, self.rng.below(9)) {
                (Some(b), 0) => {
                    let cut = self.rng.below(b.len());
                    (b[..cut].to_vec(), Some("truncated"), false)
                }
                (Some(mut b), 1) => {
                    let k = self.rng.below(b.len());
                    b[k] ^= 1 << self.rng.below(8);
                    (b, Some("corrupted (checksum)"), false)
                }
                (Some(b), 2) => {
                    // A settable value forged out of its range, checksum recomputed.
                    let settable: Vec<usize> = (0..n_vars)
                        .filter(|&v| self.descs[model].settable(v))
                        .collect();
                    let vr = *self.rng.pick(&settable);
                    let v = *self.rng.pick(&[f64::NAN, f64::INFINITY, 1e308, -1e308]);
                    (
                        forge(&b, 5 + vr, v),
                        Some("a value outside its range"),
                        false,
                    )
                }
                (Some(b), 3) => {
                    // Anything forged anywhere, checksum recomputed: may be accepted.
                    let n = (b.len() - 48) / 8;
                    let i = self.rng.below(n.max(1));
                    let v = self.rng.real();
                    (forge(&b, i, v), None, true)
                }
                (Some(mut b), 4) if b.len() >= 48 => {
                    // The same state claimed by the FMI 2.0 instances of the model.
                    let h = suspension_fmu::variables::fnv1a_128(self.descs[model].guid.as_bytes())
                        .to_le_bytes();
                    b[8..24].copy_from_slice(&h);
                    let body = b.len() - 16;
                    let sum = suspension_fmu::variables::fnv1a_128(&b[..body]).to_le_bytes();
                    b[body..].copy_from_slice(&sum);
                    (b, Some("an FMI 2.0 instance's state"), false)
                }
                (_, 5) if other.is_some() => (other.unwrap(), Some("another model's state"), false),
                (_, 6) => {
                    let n = self.rng.below(200);
                    (
                        (0..n).map(|_| self.rng.u64() as u8).collect(),
                        Some("random bytes"),
                        false,
                    )
                }
                (Some(b), _) => {
                    let why = (!state_mode_of(&b, me))
                        .then_some("a state of the other interface's modes");
                    (b, why, false)
                }
                (None, _) => (Vec::new(), Some("empty"), false),
            };
        let reuse = if !self.states.is_empty() && self.rng.chance(0.2) {
            Some(self.rng.below(self.states.len()))
        } else {
            None
        };
        let mut h: C = reuse.map_or(std::ptr::null_mut(), |k| self.states[k].h);
        let (hp, hvalid) = self.out_ptr(&mut h as *mut C);
        let (bp, n, bvalid) = self.rng.array_arg(&bytes);
        let e = if let Some(w) = why {
            Expect::Error(w)
        } else if !hvalid || !bvalid {
            Expect::Error("NULL pointer or implausible size")
        } else if reuse.is_some_and(|k| !self.states[k].live) {
            Expect::Error("overwriting a freed state")
        } else {
            Expect::Either
        };
        // SAFETY: arrays and pointers valid for what is stated, or refused before being read.
        let (s, _) = self.call(
            "fmi3DeserializeFMUState",
            format!("{} bytes, {why:?}", bytes.len()),
            t,
            e,
            false,
            || unsafe { (self.api.fmi3DeserializeFMUState)(c, bp, n, hp) },
        )?;
        if let (Some(_), OK3) = (t, s) {
            match reuse {
                Some(k) => {
                    self.states[k].bytes = bytes;
                    self.states[k].model = model;
                    self.states[k].tainted = tainted;
                }
                None => self.states.push(State3 {
                    h,
                    owner: c,
                    model,
                    bytes,
                    live: true,
                    tainted,
                }),
            }
        }
        Ok(())
    }

    // ---- derivatives ----------------------------------------------------------------------

    fn derivative(&mut self, name: &'static str, c: C, t: Option<usize>) -> Res {
        let (model, me, mode) = t.map_or((0, false, Mode::Instantiated), |i| {
            (self.insts[i].model, self.insts[i].me, self.insts[i].mode)
        });
        let desc = &self.descs[model];
        let outputs: Vec<Vr> = (0..desc.vars.len() as Vr)
            .filter(|&v| desc.vars[v as usize].causality == Causality::Output)
            .collect();
        let inputs: Vec<Vr> = (0..desc.vars.len() as Vr)
            .filter(|&v| desc.vars[v as usize].causality == Causality::Input)
            .collect();
        let mut unknown_pool = outputs.clone();
        let mut known_pool = inputs.clone();
        if me {
            unknown_pool.extend(&desc.derivatives);
            known_pool.extend(&desc.states);
        }
        let pick = |rng: &mut Rng, pool: &[Vr], n_vars: usize| -> Vr {
            if rng.chance(0.06) {
                rng.below(n_vars + 2) as Vr
            } else {
                *rng.pick(pool)
            }
        };
        let nu = self.rng.below(4);
        let nk = self.rng.below(4);
        let unknowns: Vec<Vr> = (0..nu)
            .map(|_| pick(&mut self.rng, &unknown_pool, desc.vars.len()))
            .collect();
        let knowns: Vec<Vr> = (0..nk)
            .map(|_| pick(&mut self.rng, &known_pool, desc.vars.len()))
            .collect();
        let adjoint = name == "fmi3GetAdjointDerivative";
        let n_seed = if adjoint { nu } else { nk };
        let n_sens = if adjoint { nk } else { nu };
        let seed: Vec<f64> = (0..n_seed)
            .map(|_| {
                if self.rng.chance(0.1) {
                    self.rng.real()
                } else {
                    self.rng.unit() - 0.5
                }
            })
            .collect();
        let mut sens = vec![f64::NAN; n_sens + 1];
        let mismatch = self.rng.chance(0.03);
        let n_seed_arg = if mismatch { n_seed + 1 } else { n_seed };
        let (up, un, uvalid) = self.rng.array_arg(&unknowns);
        let (kp, kn, kvalid) = (knowns.as_ptr(), knowns.len(), true);
        let e = if !Self::get_modes(mode) {
            Expect::Error("not readable in Instantiated")
        } else if !uvalid || !kvalid || mismatch || un != nu {
            Expect::Error("bad arrays")
        } else if !unknowns.iter().all(|u| unknown_pool.contains(u))
            || !knowns.iter().all(|k| known_pool.contains(k))
        {
            Expect::Error("an unknown that is not an output (or derivative) or a known that is not an input (or state)")
        } else if !seed.iter().all(|s| s.is_finite()) {
            Expect::Error("a seed that is not finite")
        } else {
            Expect::Either
        };
        let f = if adjoint {
            self.api.fmi3GetAdjointDerivative
        } else {
            self.api.fmi3GetDirectionalDerivative
        };
        let long_seed = vec![0.0; n_seed + 1];
        let seed_arg = if mismatch {
            long_seed.as_ptr()
        } else {
            seed.as_ptr()
        };
        // SAFETY: arrays at least as long as stated (the mismatched seed points to a longer
        // array), or refused before being read.
        let (s, _) = self.call(
            name,
            format!("{unknowns:?} / {knowns:?} seed {seed:?}"),
            t,
            e,
            false,
            || unsafe {
                f(
                    c,
                    up,
                    un,
                    kp,
                    kn,
                    seed_arg,
                    n_seed_arg,
                    sens.as_mut_ptr(),
                    n_sens,
                )
            },
        )?;
        if s == OK3 && !sens[..n_sens].iter().all(|v| v.is_finite()) {
            return Err(self.fail(name, format!("non-finite sensitivity {sens:?} with fmi3OK")));
        }
        Ok(())
    }

    // ---- Model Exchange -------------------------------------------------------------------

    fn update_discrete_states(&mut self, c: C, t: Option<usize>) -> Res {
        let ok = t.is_some_and(|i| self.insts[i].me && self.insts[i].mode == Mode::Event);
        let mut flags = [true; 5];
        let mut next = f64::NAN;
        let null = self.rng.chance(0.05);
        let e = if ok && !null {
            Expect::Ok
        } else {
            Expect::Error("not in Event Mode or a NULL pointer")
        };
        // valuesOfContinuousStatesChanged (flags[3]), and a changed instance, only where a slack
        // tyre's contact can switch: a model with an event indicator (the fuzzer does not
        // decode FMI 3.0 states to tell the tyre contact).
        let may_switch = t.is_some_and(|i| self.descs[self.insts[i].model].event_indicators > 0);
        let [a, b, d, f, g] = &mut flags;
        let np: *mut f64 = if null {
            std::ptr::null_mut()
        } else {
            &mut next
        };
        // SAFETY: writable pointers or NULL.
        let (s, _) = self.call(
            "fmi3UpdateDiscreteStates",
            String::new(),
            t,
            e,
            may_switch,
            || unsafe { (self.api.fmi3UpdateDiscreteStates)(c, a, b, d, f, g, np) },
        )?;
        let [a, b, d, f, g] = flags;
        if s == OK3 && (a || b || d || (f && !may_switch) || g || next != 0.0) {
            return Err(self.fail(
                "fmi3UpdateDiscreteStates",
                "a flag is set or a next event time given",
            ));
        }
        Ok(())
    }

    fn completed_integrator_step(&mut self, c: C, t: Option<usize>) -> Res {
        let ok = t.is_some_and(|i| self.insts[i].me && self.insts[i].mode == Mode::Continuous);
        let (mut e1, mut t1) = (true, true);
        let (ep, evalid) = self.out_ptr(&mut e1 as *mut bool);
        let e = if ok && evalid {
            Expect::Ok
        } else {
            Expect::Error("not in Continuous-Time Mode or NULL")
        };
        // SAFETY: writable pointers or NULL.
        let (s, _) = self.call(
            "fmi3CompletedIntegratorStep",
            String::new(),
            t,
            e,
            false,
            || unsafe { (self.api.fmi3CompletedIntegratorStep)(c, true, ep, &mut t1) },
        )?;
        if s == OK3 && (e1 || t1) {
            return Err(self.fail(
                "fmi3CompletedIntegratorStep",
                "asks for an event or to terminate",
            ));
        }
        Ok(())
    }

    fn set_time(&mut self, c: C, t: Option<usize>) -> Res {
        let now = t.map_or(0.0, |i| self.insts[i].time);
        let time = match self.rng.below(4) {
            0 => self.rng.real(),
            _ => now + self.rng.log_uniform(1e-6, 1e-2),
        };
        let ok = t.is_some_and(|i| {
            self.insts[i].me && matches!(self.insts[i].mode, Mode::Event | Mode::Continuous)
        });
        let e = if !ok {
            Expect::Error("not Model Exchange in Event or Continuous-Time Mode")
        } else if !time_ok(time) {
            Expect::Error("time outside the time domain")
        } else {
            Expect::Ok
        };
        // SAFETY: the handle is never dereferenced.
        let (s, after) = self.call("fmi3SetTime", format!("{time}"), t, e, true, || unsafe {
            (self.api.fmi3SetTime)(c, time)
        })?;
        if let (Some(i), OK3) = (t, s) {
            self.insts[i].time = time;
            self.check_state("fmi3SetTime", i, &after.unwrap())?;
        }
        Ok(())
    }

    fn set_continuous_states(&mut self, c: C, t: Option<usize>) -> Res {
        let model = t.map_or(0, |i| self.insts[i].model);
        let n = self.descs[model].states.len();
        let nx = if self.rng.chance(0.05) {
            self.rng.below(9)
        } else {
            n
        };
        let x: Vec<f64> = (0..nx)
            .map(|_| {
                if self.rng.chance(0.1) {
                    self.rng.real()
                } else {
                    (self.rng.unit() - 0.5) * 0.02
                }
            })
            .collect();
        let (p, len, valid) = self.rng.array_arg(&x);
        let ok = t.is_some_and(|i| self.insts[i].me && self.insts[i].mode == Mode::Continuous);
        let e = if !ok {
            Expect::Error("not in Continuous-Time Mode")
        } else if !valid || len != n {
            Expect::Error("nx is not the number of states, or a bad array")
        } else if !x.iter().all(|v| v.is_finite()) {
            Expect::Error("a state that is not finite")
        } else {
            Expect::Either
        };
        // SAFETY: an array at least as long as stated, or refused before being read.
        let (s, after) = self.call(
            "fmi3SetContinuousStates",
            format!("{x:?}"),
            t,
            e,
            true,
            || unsafe { (self.api.fmi3SetContinuousStates)(c, p, len) },
        )?;
        if let (Some(i), OK3) = (t, s) {
            self.check_state("fmi3SetContinuousStates", i, &after.unwrap())?;
        }
        Ok(())
    }

    fn get_array(&mut self, name: &'static str, c: C, t: Option<usize>) -> Res {
        let (model, me, mode) = t.map_or((0, false, Mode::Instantiated), |i| {
            (self.insts[i].model, self.insts[i].me, self.insts[i].mode)
        });
        let n = if name == "fmi3GetEventIndicators" {
            self.descs[model].event_indicators
        } else {
            self.descs[model].states.len()
        };
        let nx = if self.rng.chance(0.05) {
            self.rng.below(9)
        } else {
            n
        };
        let mut v = vec![f64::NAN; 9];
        let (p, pvalid) = self.out_ptr(v.as_mut_ptr());
        let modes_ok = match name {
            "fmi3GetNominalsOfContinuousStates" => matches!(
                mode,
                Mode::Instantiated | Mode::Event | Mode::Continuous | Mode::Terminated
            ),
            _ => matches!(
                mode,
                Mode::Init | Mode::Event | Mode::Continuous | Mode::Terminated
            ),
        };
        let e = if !me || !modes_ok {
            Expect::Error("not Model Exchange in a mode that allows it")
        } else if nx != n || (!pvalid && nx > 0) {
            Expect::Error("wrong count or NULL")
        } else if name == "fmi3GetContinuousStateDerivatives" {
            Expect::Either
        } else {
            Expect::Ok
        };
        let f = match name {
            "fmi3GetContinuousStateDerivatives" => self.api.fmi3GetContinuousStateDerivatives,
            "fmi3GetEventIndicators" => self.api.fmi3GetEventIndicators,
            "fmi3GetContinuousStates" => self.api.fmi3GetContinuousStates,
            _ => self.api.fmi3GetNominalsOfContinuousStates,
        };
        // SAFETY: a buffer of 9 elements (nx ≤ 8) or NULL.
        let (s, _) = self.call(name, format!("{nx}"), t, e, false, || unsafe {
            f(c, p, nx)
        })?;
        if s == OK3 {
            if !v[..nx].iter().all(|x| x.is_finite()) {
                return Err(self.fail(name, format!("{:?} with fmi3OK", &v[..nx])));
            }
            if name == "fmi3GetNominalsOfContinuousStates" && v[..nx].iter().any(|&x| x != 1.0) {
                return Err(self.fail(name, "nominals are 1"));
            }
        }
        Ok(())
    }

    fn get_number(&mut self, name: &'static str, c: C, t: Option<usize>) -> Res {
        let (model, me) = t.map_or((0, false), |i| (self.insts[i].model, self.insts[i].me));
        let want = if name == "fmi3GetNumberOfEventIndicators" {
            self.descs[model].event_indicators
        } else {
            self.descs[model].states.len()
        };
        let mut n = usize::MAX;
        let (p, valid) = self.out_ptr(&mut n as *mut usize);
        let e = if me && valid {
            Expect::Ok
        } else {
            Expect::Error("Co-Simulation, or NULL")
        };
        let f = if name == "fmi3GetNumberOfEventIndicators" {
            self.api.fmi3GetNumberOfEventIndicators
        } else {
            self.api.fmi3GetNumberOfContinuousStates
        };
        // SAFETY: a writable pointer or NULL.
        let (s, _) = self.call(name, String::new(), t, e, false, || unsafe { f(c, p) })?;
        if s == OK3 && n != want {
            return Err(self.fail(name, format!("{n}, the description says {want}")));
        }
        Ok(())
    }

    // ---- Co-Simulation -----------------------------------------------------------------------

    fn do_step(&mut self, c: C, t: Option<usize>) -> Res {
        let (now, stop) = t.map_or((0.0, None), |i| (self.insts[i].time, self.insts[i].stop));
        let tc = match self.rng.below(12) {
            0 => self.rng.real(),
            1 => now + tol(now) * (self.rng.unit() * 4.0 - 2.0),
            _ => now,
        };
        let h = match self.rng.below(10) {
            0 | 1 => self.rng.real(),
            2 => *self.rng.pick(&[
                1e-7,
                10.0,
                next_down(1e-7),
                next_up(10.0),
                1e35,
                1e72,
                -1e-3,
            ]),
            _ => self.rng.log_uniform(1e-5, 2e-2),
        };
        let (mut a, mut b, mut r, mut last) = (true, true, true, f64::NAN);
        let (lp, lvalid) = self.out_ptr(&mut last as *mut f64);
        let (sl, sh) = Quantity::Step.bounds();
        let ok_mode =
            t.is_some_and(|i| !self.insts[i].me && self.insts[i].mode == Mode::StepComplete);
        let off = (tc - now).abs();
        let e = if !ok_mode {
            Expect::Error("not Co-Simulation in Step Mode")
        } else if !lvalid {
            Expect::Error("NULL lastSuccessfulTime")
        } else if !(h >= sl && h <= sh) {
            Expect::Error("step size outside [1e-7, 10] s")
        } else if !tc.is_finite() || off > 1.01 * tol(now) {
            Expect::Error("communication point off the FMU's time")
        } else if stop.is_some_and(|s| tc + h > s + 1.01 * tol(s)) {
            Expect::Error("past the stop time")
        } else if !time_ok(tc + h) {
            Expect::Error("end time outside the time domain")
        } else {
            Expect::Either
        };
        // SAFETY: writable pointers or NULL.
        let (s, after) = self.call("fmi3DoStep", format!("{tc}, {h}"), t, e, true, || unsafe {
            (self.api.fmi3DoStep)(c, tc, h, false, &mut a, &mut b, &mut r, lp)
        })?;
        if let Some(i) = t {
            if lvalid && s == OK3 && last.to_bits() != (tc + h).to_bits() {
                return Err(self.fail(
                    "fmi3DoStep",
                    format!("lastSuccessfulTime {last}, the step ended at {}", tc + h),
                ));
            }
            if lvalid && s == ERR3 && ok_mode && last.to_bits() != now.to_bits() {
                return Err(self.fail(
                    "fmi3DoStep",
                    format!("refused, yet lastSuccessfulTime {last} is not the time {now}"),
                ));
            }
            if s == OK3 {
                if a || b || r {
                    return Err(self.fail("fmi3DoStep", "an event, termination or early return"));
                }
                self.insts[i].time = tc + h;
                self.check_state("fmi3DoStep", i, &after.unwrap())?;
            }
        }
        Ok(())
    }

    // ---- what the models do not have -------------------------------------------------------

    fn unsupported_or_other_type(&mut self, name: &'static str, c: C, t: Option<usize>) -> Res {
        let api = self.api;
        let mode = t.map_or(Mode::Instantiated, |i| self.insts[i].mode);
        let nvr = if self.rng.chance(0.6) {
            0
        } else {
            1 + self.rng.below(3)
        };
        let vrs: Vec<Vr> = (0..nvr).map(|_| self.rng.below(30) as Vr).collect();
        let (vp, n, valid) = self.rng.array_arg(&vrs);
        let mut buf = [0u64; 8];
        let bp = buf.as_mut_ptr() as *mut c_void;
        let typed = (name.starts_with("fmi3Get") || name.starts_with("fmi3Set"))
            && !name.contains("Interval")
            && !name.contains("Shift")
            && !name.contains("Dependencies")
            && name != "fmi3GetOutputDerivatives";
        let e = if typed {
            let mode_ok = if name.starts_with("fmi3Get") {
                Self::get_modes(mode)
            } else {
                mode.set()
            };
            if mode_ok && valid && n == 0 {
                Expect::Ok
            } else {
                Expect::Error("a variable of a type the models do not have, or a wrong mode")
            }
        } else {
            Expect::Error("not provided")
        };
        macro_rules! typed {
            ($($f:ident),*) => {
                match name {
                    $(stringify!($f) => {
                        // SAFETY: arrays at least as long as stated (the value buffer holds 8
                        // elements of any type), or refused before being read.
                        let (s, _) = self.call(name, format!("{vrs:?}"), t, e, false, || unsafe {
                            (api.$f)(c, vp, n, bp as _, n)
                        })?;
                        let _ = s;
                        return Ok(());
                    })*
                    _ => {}
                }
            };
        }
        typed!(
            fmi3GetFloat32,
            fmi3GetInt8,
            fmi3GetUInt8,
            fmi3GetInt16,
            fmi3GetUInt16,
            fmi3GetInt32,
            fmi3GetUInt32,
            fmi3GetInt64,
            fmi3GetUInt64,
            fmi3GetBoolean,
            fmi3GetString,
            fmi3SetFloat32,
            fmi3SetInt8,
            fmi3SetUInt8,
            fmi3SetInt16,
            fmi3SetUInt16,
            fmi3SetInt32,
            fmi3SetUInt32,
            fmi3SetInt64,
            fmi3SetUInt64,
            fmi3SetBoolean,
            fmi3SetString
        );
        let mut sizes = [0usize; 8];
        let sp = sizes.as_mut_ptr();
        let u = buf.as_mut_ptr();
        let d = buf.as_mut_ptr() as *mut f64;
        let q = sizes.as_mut_ptr() as *mut i32;
        // SAFETY: every pointer is a buffer of 8 elements (or the value references' array),
        // at least as long as any length passed; the FMU refuses these calls before reading.
        let (s, _) = self.call(name, format!("{vrs:?}"), t, e, false, || unsafe {
            match name {
                "fmi3GetBinary" => (api.fmi3GetBinary)(c, vp, n, sp, bp as _, n),
                "fmi3SetBinary" => (api.fmi3SetBinary)(c, vp, n, sp, bp as _, n),
                "fmi3GetClock" => (api.fmi3GetClock)(c, vp, n, bp as _),
                "fmi3SetClock" => (api.fmi3SetClock)(c, vp, n, bp as _),
                "fmi3GetNumberOfVariableDependencies" => {
                    (api.fmi3GetNumberOfVariableDependencies)(c, 0, sp)
                }
                "fmi3GetVariableDependencies" => {
                    (api.fmi3GetVariableDependencies)(c, 0, sp, u as _, sp, q, 0)
                }
                "fmi3GetIntervalDecimal" => (api.fmi3GetIntervalDecimal)(c, vp, n, d, q),
                "fmi3GetIntervalFraction" => (api.fmi3GetIntervalFraction)(c, vp, n, u, u, q),
                "fmi3GetShiftDecimal" => (api.fmi3GetShiftDecimal)(c, vp, n, d),
                "fmi3GetShiftFraction" => (api.fmi3GetShiftFraction)(c, vp, n, u, u),
                "fmi3SetIntervalDecimal" => (api.fmi3SetIntervalDecimal)(c, vp, n, d),
                "fmi3SetIntervalFraction" => (api.fmi3SetIntervalFraction)(c, vp, n, u, u),
                "fmi3SetShiftDecimal" => (api.fmi3SetShiftDecimal)(c, vp, n, d),
                "fmi3SetShiftFraction" => (api.fmi3SetShiftFraction)(c, vp, n, u, u),
                "fmi3GetOutputDerivatives" => (api.fmi3GetOutputDerivatives)(c, vp, n, q, d, n),
                "fmi3ActivateModelPartition" => (api.fmi3ActivateModelPartition)(c, 0, 0.0),
                other => panic!("the fuzzer does not drive {other}"),
            }
        })?;
        let _ = s;
        Ok(())
    }
}
