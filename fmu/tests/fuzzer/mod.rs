//! The call-sequence fuzzer's engine: random orders and arguments over every exported FMI 2.0
//! function (common, Co-Simulation and Model Exchange instances of all four models, the
//! controller's Integer `law` included) of the built shared library (loaded with libloading, as an importer does), checked
//! against an oracle written from the standard and the FMU's documented contract.
//!
//! Per call it checks:
//! - the status is one the function may return, and never fmi2OK where the standard (or the
//!   declared min/max) requires an error ([`Expect::Error`]); calls that cannot legitimately
//!   fail ([`Expect::Ok`]) must succeed (so over-refusal, e.g. of c1 = 0, is caught too);
//! - no non-finite value, and no parameter or input outside its declared [min, max], comes back
//!   with fmi2OK (fmi2GetReal, fmi2GetRealStatus, and the instance's serialized state after
//!   every call);
//! - a refused call, a read-only call and any call on another or no instance leaves every
//!   instance bit-identical (serialized state before and after);
//! - the state machine, time and values follow the calls (a shadow model per instance: mode,
//!   time, start and stop times; after fmi2SetFMUstate the instance's serialized state is the
//!   state's, bit for bit);
//! - strings and sizes are what they should be.
//!
//! A watchdog thread aborts the process (exit code [`HANG_EXIT`]) when one call takes longer
//! than the timeout; the parent test reports the seed. Crashes are isolated by the parent
//! running seeds in child processes.

#![allow(dead_code, non_snake_case, clippy::missing_safety_doc)]

pub mod fmi3;

use quick_xml::events::Event;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::io::Write;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::OnceLock;
use std::time::{Duration, Instant};
use suspension::domain::Quantity;
use suspension_fmu::fmi2::{Fmi2CallbackFunctions, Fmi2CallbackLogger, Fmi2Status};

pub type C = *mut c_void;
type Vr = u32;
type St = Fmi2Status;

pub const OK: St = Fmi2Status::Ok;
pub const DISCARD: St = Fmi2Status::Discard;
pub const ERROR: St = Fmi2Status::Error;

/// Exit code of a child whose watchdog saw a call that did not return.
pub const HANG_EXIT: i32 = 86;

/// A struct `$api` of the library's functions `$name: $ty` loaded with libloading, and
/// `$names`, their names (both engines; statuses are transparent `int`s: an out-of-range
/// status must be seen, not be undefined behaviour of a Rust enum).
macro_rules! library_api {
    ($api:ident, $names:ident, $what:literal; $($name:ident : $ty:ty),* $(,)?) => {
        #[doc = concat!("Every exported ", $what, " function.")]
        pub struct $api {
            _lib: libloading::Library,
            $(pub $name: $ty,)*
        }
        #[doc = concat!("The names of every ", $what, " function the fuzzer drives.")]
        pub const $names: &[&str] = &[$(stringify!($name)),*];
        impl $api {
            pub fn load(path: &std::path::Path) -> Self {
                // SAFETY: loading the FMU's library runs its initialisers (none); the symbol
                // types are the signatures of `fmi-types`.
                unsafe {
                    let lib = libloading::Library::new(path).expect("dlopen");
                    $(let $name: $ty = *lib.get::<$ty>(concat!(stringify!($name), "\0").as_bytes()).expect(stringify!($name));)*
                    Self { _lib: lib, $($name,)* }
                }
            }
        }
    };
}

pub(crate) use library_api;

macro_rules! api {
    ($($t:tt)*) => {
        library_api!(Api, FUNCTIONS, "FMI 2.0"; $($t)*);
    };
}

// Every FMI 2.0 function, with the shared declarations of `fmi-types`.
suspension_fmu::fmi2::with_fmi2_functions!(api);

/// Index of a function in [`FUNCTIONS`].
fn fn_index(name: &str) -> usize {
    FUNCTIONS
        .iter()
        .position(|f| *f == name)
        .expect("a fuzzed function")
}

// ---------------------------------------------------------------------------------------------
// Deterministic randomness.

/// xorshift64*, seeded through splitmix64.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        let mut z = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        Self((z ^ (z >> 31)) | 1)
    }
    pub fn u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.u64() % n.max(1) as u64) as usize
    }
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    pub fn unit(&mut self) -> f64 {
        (self.u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn pick<'a, T>(&mut self, xs: &'a [T]) -> &'a T {
        &xs[self.below(xs.len())]
    }
    /// Log-uniform in [lo, hi] (both > 0).
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + self.unit() * (hi.ln() - lo.ln()))
            .exp()
            .clamp(lo, hi)
    }
}

/// The odd value references the FMI 2.0 engine mixes in: unknown, huge.
const VRS_ODD: [Vr; 4] = [99, 1000, u32::MAX, u32::MAX - 1];

// ---------------------------------------------------------------------------------------------
// Argument generators of both engines (FMI 2.0 here, FMI 3.0 in `fmi3`).

impl Rng {
    /// Any number: special values, random bits, small, log-uniform of either sign, large.
    pub fn real(&mut self) -> f64 {
        match self.below(6) {
            0 | 1 => *self.pick(&SPECIAL),
            2 => f64::from_bits(self.u64()),
            3 => (self.unit() - 0.5) * 0.1,
            4 => {
                let m = self.log_uniform(1e-12, 1e12);
                if self.chance(0.5) {
                    m
                } else {
                    -m
                }
            }
            _ => self.unit() * 1e4,
        }
    }

    /// A value for variable `vr` of `desc`: mostly inside its declared range, sometimes at or
    /// just beyond an end, sometimes anything.
    pub fn value_for(&mut self, desc: &Desc, vr: usize) -> f64 {
        let Some(v) = desc.vars.get(vr) else {
            return self.real();
        };
        let (lo, hi, start) = (v.min, v.max, v.start);
        if !lo.is_finite() {
            return self.real();
        }
        if let Some(a) = &v.allowed {
            if self.chance(0.7) {
                return *self.pick(a);
            }
        }
        match self.below(10) {
            0 => lo,
            1 => hi,
            2 => next_down(lo),
            3 => next_up(hi),
            4 | 5 => self.real(),
            6 => {
                if lo > 0.0 {
                    self.log_uniform(lo, hi)
                } else {
                    lo + (hi - lo) * self.unit()
                }
            }
            _ => {
                // Near the start value (a sensible run), clamped into the range.
                let s = if start == 0.0 { 0.01 } else { start };
                (s * (0.5 + self.unit()) * if self.chance(0.1) { -1.0 } else { 1.0 }).clamp(lo, hi)
            }
        }
    }

    /// Value references of `desc`: none, one, a few or many; mostly settable ones when
    /// `only_settable`, with chance `p_odd` one of `odd` (unknown, time, …) or the first value
    /// reference past the table.
    pub fn vrs(&mut self, desc: &Desc, only_settable: bool, odd: &[Vr], p_odd: f64) -> Vec<Vr> {
        let n_vars = desc.vars.len();
        let n = match self.below(8) {
            0 => 0,
            1..=4 => 1,
            5 | 6 => 1 + self.below(4),
            _ => 1 + self.below(2 * n_vars),
        };
        let settable: Vec<usize> = (0..n_vars).filter(|&i| desc.settable(i)).collect();
        (0..n)
            .map(|_| {
                if self.chance(p_odd) {
                    odd.get(self.below(odd.len() + 1))
                        .copied()
                        .unwrap_or(n_vars as Vr)
                } else if only_settable && self.chance(0.9) {
                    *self.pick(&settable) as Vr
                } else {
                    self.below(n_vars) as Vr
                }
            })
            .collect()
    }

    /// (pointer, length, valid) for an array argument: the array, NULL, or an implausible
    /// length (only lengths the FMU refuses before reading are ever larger than the array).
    pub fn array_arg<T>(&mut self, v: &[T]) -> (*const T, usize, bool) {
        match self.below(40) {
            0 => (std::ptr::null(), v.len(), v.is_empty()),
            1 => (v.as_ptr(), usize::MAX, false),
            2 => (v.as_ptr(), (1 << 24) + 1, false),
            3 if !v.is_empty() => (std::ptr::null(), 0, true),
            _ => (v.as_ptr(), v.len(), true),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The models, as their checked-in model descriptions declare them.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
    Local,
}

impl Causality {
    fn computed(self) -> bool {
        matches!(self, Causality::Output | Causality::Local)
    }
}

#[derive(Debug, Clone)]
pub struct Var {
    pub name: String,
    pub unit: String,
    pub causality: Causality,
    pub min: f64,
    pub max: f64,
    pub start: f64,
    /// The only values accepted inside [min, max], for a quantity of the core that takes a
    /// few (orifice openings, a switch): the core's [`Quantity::discrete_values`], which the
    /// model description's min/max cannot say.
    pub allowed: Option<Vec<f64>>,
    /// An Integer variable (the controller's `law`): fmi2Get/SetInteger, not fmi2Get/SetReal.
    pub integer: bool,
}

#[derive(Debug, Clone)]
pub struct Desc {
    pub identifier: String,
    pub guid: String,
    pub vars: Vec<Var>,
    /// Value references of the continuous states, in state order (from `<Derivatives>`).
    pub states: Vec<Vr>,
    /// Value references of their derivatives.
    pub derivatives: Vec<Vr>,
    /// `numberOfEventIndicators` (the cars: 1, the slack tyre's contact margin).
    pub event_indicators: usize,
    /// No `<ModelExchange>` element (the controller): a sampled model, Co-Simulation only, no
    /// input interpolation, no directional derivatives.
    pub co_simulation_only: bool,
}

impl Desc {
    fn settable(&self, vr: usize) -> bool {
        self.vars.get(vr).is_some_and(|v| !v.causality.computed())
    }
    fn in_range(&self, vr: usize, x: f64) -> bool {
        let v = &self.vars[vr];
        x.is_finite()
            && x >= v.min
            && x <= v.max
            && v.allowed.as_ref().is_none_or(|a| a.contains(&x))
    }
    /// The value reference of `name`.
    pub fn vr(&self, name: &str) -> Option<usize> {
        self.vars.iter().position(|v| v.name == name)
    }
}

/// The core quantity's few accepted values of variable `name` of model `id`, if it has such.
fn allowed_values(id: &str, name: &str) -> Option<Vec<f64>> {
    let info = suspension_fmu::models()
        .into_iter()
        .find(|m| m.identifier == id)?;
    let v = info.variables.iter().find(|v| v.name == name)?;
    v.quantity.and_then(Quantity::discrete_values)
}

/// Parses `modelDescription/<id>.xml`; every parameter and input must declare min and max.
pub fn load_description(id: &str) -> Desc {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../modelDescription/{id}.xml"));
    let xml = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = quick_xml::Reader::from_str(&xml);
    let mut guid = String::new();
    let mut event_indicators = 0;
    let mut model_exchange = false;
    let mut vars: Vec<Var> = Vec::new();
    let mut current: Option<(String, u32, Causality)> = None;
    // (derivative vr, state index + 1) from the `derivative` attributes.
    let mut ders: Vec<(Vr, usize)> = Vec::new();
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let attr = |k: &str| {
                    e.try_get_attribute(k)
                        .unwrap()
                        .map(|a| a.unescape_value().unwrap().into_owned())
                };
                match e.name().as_ref() {
                    b"fmiModelDescription" => {
                        guid = attr("guid").unwrap();
                        event_indicators = attr("numberOfEventIndicators")
                            .map_or(0, |n| n.parse().expect("a count"));
                    }
                    b"ModelExchange" => model_exchange = true,
                    b"ScalarVariable" => {
                        let causality = match attr("causality").unwrap().as_str() {
                            "parameter" => Causality::Parameter,
                            "input" => Causality::Input,
                            "output" => Causality::Output,
                            "local" => Causality::Local,
                            c => panic!("causality {c}"),
                        };
                        current = Some((
                            attr("name").unwrap(),
                            attr("valueReference").unwrap().parse().unwrap(),
                            causality,
                        ));
                    }
                    b"Real" | b"Integer" => {
                        let integer = e.name().as_ref() == b"Integer";
                        let (name, vr, causality) = current.take().expect("Real in a variable");
                        if let Some(k) = attr("derivative") {
                            ders.push((vr, k.parse().unwrap()));
                        }
                        assert_eq!(vr as usize, vars.len(), "value references are indices");
                        let num = |k: &str| attr(k).map(|s| s.parse::<f64>().unwrap());
                        let (min, max) = match causality {
                            Causality::Output | Causality::Local => {
                                (f64::NEG_INFINITY, f64::INFINITY)
                            }
                            _ => (
                                num("min").unwrap_or_else(|| panic!("{id}.{name} declares no min")),
                                num("max").unwrap_or_else(|| panic!("{id}.{name} declares no max")),
                            ),
                        };
                        vars.push(Var {
                            allowed: allowed_values(id, &name),
                            name,
                            unit: attr("unit").unwrap_or_default(),
                            causality,
                            min,
                            max,
                            start: num("start").unwrap_or(0.0),
                            integer,
                        });
                    }
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Desc {
        identifier: id.to_string(),
        guid,
        vars,
        states: ders.iter().map(|&(_, k)| (k - 1) as Vr).collect(),
        derivatives: ders.iter().map(|&(d, _)| d).collect(),
        event_indicators,
        co_simulation_only: !model_exchange,
    }
}

/// How many models the library has (FMI 2.0; the first [`fmi3::N_MODELS3`] are also FMI 3.0).
pub const N_MODELS: usize = 4;

pub fn descriptions() -> &'static [Desc; N_MODELS] {
    static D: OnceLock<[Desc; N_MODELS]> = OnceLock::new();
    D.get_or_init(|| {
        [
            load_description("ChangingStiffnessQuarterCar"),
            load_description("ChangingStiffnessShock"),
            load_description("PassiveQuarterCar"),
            load_description("SemiActiveController"),
        ]
    })
}

/// A model other than `model` (for foreign GUIDs and states).
fn other_model(model: usize, k: usize) -> usize {
    (model + 1 + k % (N_MODELS - 1)) % N_MODELS
}

// ---------------------------------------------------------------------------------------------
// The serialized state's layout (the fuzzer decodes and forges it).

const HEADER: usize = 32;

#[derive(Debug, Clone, PartialEq)]
pub struct Decoded {
    pub nums: Vec<f64>,
    pub n: usize,
}

impl Decoded {
    pub fn parse(b: &[u8], n: usize) -> Option<Self> {
        if b.len() < HEADER + 16 || (b.len() - HEADER - 16) % 8 != 0 {
            return None;
        }
        let nums: Vec<f64> = b[HEADER..b.len() - 16]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        (nums.len() >= 6 + 2 * n).then_some(Self { nums, n })
    }
    pub fn mode(&self) -> f64 {
        self.nums[0]
    }
    pub fn time(&self) -> f64 {
        self.nums[1]
    }
    pub fn start(&self) -> f64 {
        self.nums[2]
    }
    pub fn stop(&self) -> Option<f64> {
        (!self.nums[3].is_nan()).then_some(self.nums[3])
    }
    pub fn values(&self) -> &[f64] {
        &self.nums[5..5 + self.n]
    }
    pub fn derivatives(&self) -> &[f64] {
        &self.nums[5 + self.n..5 + 2 * self.n]
    }
    pub fn model(&self) -> &[f64] {
        &self.nums[6 + 2 * self.n..]
    }
}

/// Whether serialized state `b` (of a mode this fuzzer knows, or not parseable) may be
/// restored into an instance of the interface `me`: a mode of the other interface may not.
/// A Co-Simulation instance also refuses a time past the stop time (which Model Exchange's
/// fmi2SetTime may reach).
fn state_mode_of(b: &[u8], me: bool) -> bool {
    if b.len() < HEADER + 32 {
        return true;
    }
    let num =
        |i: usize| f64::from_le_bytes(b[HEADER + 8 * i..HEADER + 8 * i + 8].try_into().unwrap());
    let (code, time, stop) = (num(0), num(1), num(3));
    let past_stop = !stop.is_nan() && stop + 1e-9 * stop.abs().max(1.0) < time;
    Mode::from_code(code).is_none_or(|m| m.of(me)) && (me || !past_stop)
}

/// The value a set call of the first `n` of `vrs` = `vals` leaves in `vr`: the last one given
/// for it.
fn last_set<T: Copy>(vrs: &[Vr], vals: &[T], n: usize, vr: Vr) -> T {
    *vrs.iter()
        .zip(vals)
        .take(n)
        .rev()
        .find(|(&x, _)| x == vr)
        .expect("vr is one of vrs")
        .1
}

/// `b` with number `i` replaced by `v` and the checksum recomputed, as a forger would.
fn forge(b: &[u8], i: usize, v: f64) -> Vec<u8> {
    let mut out = b.to_vec();
    let at = HEADER + 8 * i;
    out[at..at + 8].copy_from_slice(&v.to_le_bytes());
    let body = out.len() - 16;
    let sum = suspension_fmu::variables::fnv1a_128(&out[..body]).to_le_bytes();
    out[body..].copy_from_slice(&sum);
    out
}

// ---------------------------------------------------------------------------------------------
// Watchdog.

static WATCH_START_NS: AtomicU64 = AtomicU64::new(0);
static WATCH_FN: AtomicUsize = AtomicUsize::new(0);
static WATCH_SEED: AtomicU64 = AtomicU64::new(0);
static WATCH_CALL: AtomicU64 = AtomicU64::new(0);
static WATCH_STARTED: AtomicBool = AtomicBool::new(false);

fn epoch() -> Instant {
    static E: OnceLock<Instant> = OnceLock::new();
    *E.get_or_init(Instant::now)
}

fn now_ns() -> u64 {
    epoch().elapsed().as_nanos() as u64 + 1
}

/// Starts the watchdog thread (once): a call running longer than `timeout` prints
/// `FUZZ-HANG` with the seed, call number and function, and exits with [`HANG_EXIT`].
pub fn start_watchdog(timeout: Duration) {
    if WATCH_STARTED.swap(true, Ordering::SeqCst) {
        return;
    }
    epoch();
    std::thread::spawn(move || loop {
        std::thread::sleep(Duration::from_millis(20));
        let start = WATCH_START_NS.load(Ordering::SeqCst);
        if start != 0 && now_ns().saturating_sub(start) > timeout.as_nanos() as u64 {
            println!(
                "FUZZ-HANG seed={} call={} fn={} after {:?}",
                WATCH_SEED.load(Ordering::SeqCst),
                WATCH_CALL.load(Ordering::SeqCst),
                function_name(WATCH_FN.load(Ordering::SeqCst)),
                timeout
            );
            let _ = std::io::stdout().flush();
            std::process::exit(HANG_EXIT);
        }
    });
}

/// The name of function slot `k` of the watchdog: an FMI 2.0 function, or an FMI 3.0 one at
/// [`fmi3::WATCH_OFFSET`] and above.
fn function_name(k: usize) -> &'static str {
    match k.checked_sub(fmi3::WATCH_OFFSET) {
        Some(j) => fmi3::FUNCTIONS3.get(j).copied().unwrap_or("?"),
        None => FUNCTIONS.get(k).copied().unwrap_or("?"),
    }
}

/// Runs `f` (one FMU call) under the watchdog.
fn watched<R>(func: usize, f: impl FnOnce() -> R) -> R {
    WATCH_FN.store(func, Ordering::SeqCst);
    WATCH_START_NS.store(now_ns(), Ordering::SeqCst);
    let r = f();
    WATCH_START_NS.store(0, Ordering::SeqCst);
    r
}

// ---------------------------------------------------------------------------------------------
// The logger the instances get.

/// Messages an instance logged (its address is the component environment).
#[derive(Default)]
pub struct Sink {
    pub messages: AtomicU64,
    pub bad_format: AtomicBool,
    /// The last message (for reports).
    pub last: std::sync::Mutex<String>,
}

// Called through the variadic logger type with one variadic argument ("%s", msg): on x86-64
// System V the fixed and variadic pointer arguments travel the same way.
unsafe extern "C" fn logger(
    env: *mut c_void,
    name: *const c_char,
    _status: c_int,
    category: *const c_char,
    format: *const c_char,
    arg: *const c_char,
) {
    if env.is_null() {
        return;
    }
    // SAFETY: the environment is the Sink the fuzzer passed and keeps alive.
    let sink = unsafe { &*(env as *const Sink) };
    sink.messages.fetch_add(1, Ordering::Relaxed);
    let ok = !name.is_null()
        && !category.is_null()
        && !format.is_null()
        && !arg.is_null()
        // SAFETY: non-NULL C strings from the FMU, valid during the call.
        && unsafe { CStr::from_ptr(format) }.to_bytes() == b"%s"
        // SAFETY: as above.
        && unsafe { CStr::from_ptr(arg) }.to_str().is_ok();
    if !ok {
        sink.bad_format.store(true, Ordering::Relaxed);
    } else if let Ok(mut last) = sink.last.lock() {
        last.clear();
        // SAFETY: checked non-NULL and UTF-8 above.
        last.push_str(unsafe { CStr::from_ptr(arg) }.to_str().unwrap_or(""));
    }
}

fn logger_fn() -> Fmi2CallbackLogger {
    // SAFETY: see `logger`.
    unsafe { std::mem::transmute::<*const (), Fmi2CallbackLogger>(logger as *const ()) }
}

// ---------------------------------------------------------------------------------------------
// The oracle.

/// What the standard (or the FMU's declared contract) allows a call to return.
#[derive(Debug, Clone, Copy)]
pub enum Expect {
    /// fmi2OK is required: the call cannot legitimately fail.
    Ok,
    /// fmi2Error is required; the reason.
    Error(&'static str),
    /// fmi2OK or fmi2Error.
    Either,
    /// fmi2OK, fmi2Discard or fmi2Error (status queries of unavailable kinds).
    OkDiscardError,
}

impl Expect {
    fn allows(self, s: St) -> bool {
        match self {
            Expect::Ok => s == OK,
            Expect::Error(_) => s == ERROR,
            Expect::Either => s == OK || s == ERROR,
            Expect::OkDiscardError => s == OK || s == DISCARD || s == ERROR,
        }
    }
    fn and(self, other: Expect) -> Expect {
        match (self, other) {
            (Expect::Error(r), _) | (_, Expect::Error(r)) => Expect::Error(r),
            (Expect::Either, _) | (_, Expect::Either) => Expect::Either,
            (Expect::OkDiscardError, _) | (_, Expect::OkDiscardError) => Expect::OkDiscardError,
            _ => Expect::Ok,
        }
    }
}

/// A call's status as [`judge`] reads it.
struct Called {
    /// As logged (`fmi2OK`, `fmi3Error`, …).
    status: String,
    /// Whether the expectation allows it.
    allowed: bool,
    /// Whether it is OK.
    ok: bool,
    /// The version's name of the error status.
    error: &'static str,
}

/// The checks after a call that both engines make: the status is one the expectation
/// allows, and every instance of `before` (index, serialized state) is bit-identical after the
/// call unless it is the `target` of a successful `mutating` call. Returns the target's
/// state after the call. An error is `Err(Ok(message))` for a violation, `Err(Err(…))` as
/// `snapshot` gave it.
fn judge(
    call: &Called,
    expect: Expect,
    target: Option<usize>,
    mutating: bool,
    before: &[(usize, Vec<u8>)],
    mut snapshot: impl FnMut(usize) -> Result<Vec<u8>, String>,
) -> Result<Option<Vec<u8>>, Result<String, String>> {
    if !call.allowed {
        return Err(Ok(match expect {
            Expect::Error(why) => {
                format!(
                    "returned {} where {} is required: {why}",
                    call.status, call.error
                )
            }
            _ => format!("returned {}, expected {expect:?}", call.status),
        }));
    }
    let mut target_after = None;
    for (i, b) in before {
        let after = snapshot(*i).map_err(Err)?;
        let may_change = Some(*i) == target && call.ok && mutating;
        if !may_change && after != *b {
            return Err(Ok(format!(
                "instance {i} changed although the call {} ({} → {} bytes)",
                if Some(*i) != target {
                    "was not on it"
                } else if call.ok {
                    "only reads"
                } else {
                    "was refused"
                },
                b.len(),
                after.len()
            )));
        }
        if Some(*i) == target {
            target_after = Some(after);
        }
    }
    Ok(target_after)
}

/// The checks of an instance's serialized state that both engines make: it parses, agrees
/// with the shadow `(mode, time, start, stop)`, every settable value lies in its declared range
/// and the derivatives and model data are finite. Returns the decoded state for the
/// engine's own checks.
fn check_decoded(
    desc: &Desc,
    bytes: &[u8],
    (mode, time, start, stop): (Mode, f64, f64, Option<f64>),
) -> Result<Decoded, String> {
    let d =
        Decoded::parse(bytes, desc.vars.len()).ok_or("the instance's own state does not parse")?;
    if Mode::from_code(d.mode()) != Some(mode)
        || d.time().to_bits() != time.to_bits()
        || d.start().to_bits() != start.to_bits()
        || d.stop().map(f64::to_bits) != stop.map(f64::to_bits)
    {
        return Err(format!(
            "state (mode {}, t {}, start {}, stop {:?}) differs from the shadow {mode:?} t \
             {time} start {start} stop {stop:?}",
            d.mode(),
            d.time(),
            d.start(),
            d.stop()
        ));
    }
    for (vr, v) in d.values().iter().enumerate() {
        if desc.settable(vr) && !desc.in_range(vr, *v) {
            return Err(format!(
                "`{}` = {v} is outside its declared range",
                desc.vars[vr].name
            ));
        }
    }
    if !d
        .derivatives()
        .iter()
        .chain(d.model())
        .all(|x| x.is_finite())
    {
        return Err("the instance's state is not finite".into());
    }
    Ok(d)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Instantiated,
    Init,
    StepComplete,
    Terminated,
    Event,
    Continuous,
}

impl Mode {
    fn code(self) -> f64 {
        match self {
            Mode::Instantiated => 1.0,
            Mode::Init => 2.0,
            Mode::StepComplete => 4.0,
            Mode::Terminated => 16.0,
            Mode::Event => 32.0,
            Mode::Continuous => 64.0,
        }
    }
    fn from_code(c: f64) -> Option<Self> {
        [
            Mode::Instantiated,
            Mode::Init,
            Mode::StepComplete,
            Mode::Terminated,
            Mode::Event,
            Mode::Continuous,
        ]
        .into_iter()
        .find(|m| m.code() == c)
    }
    /// Whether an instance of the interface (`me`: Model Exchange) can be in this mode.
    fn of(self, me: bool) -> bool {
        match self {
            Mode::StepComplete => !me,
            Mode::Event | Mode::Continuous => me,
            _ => true,
        }
    }
    /// Past initialisation and not terminated (fixed parameters refused, inputs applied).
    fn stepping(self) -> bool {
        matches!(self, Mode::StepComplete | Mode::Event | Mode::Continuous)
    }
    // The FMI 2.0 state tables (sections 3.2.3 and 4.2.4), for the states this FMU reaches.
    fn get(self) -> bool {
        self != Mode::Instantiated
    }
    fn set(self) -> bool {
        self != Mode::Terminated
    }
    fn status(self) -> bool {
        matches!(self, Mode::StepComplete | Mode::Terminated)
    }
}

/// The shadow of one live instance.
struct Inst {
    c: C,
    model: usize,
    /// A Model-Exchange instance.
    me: bool,
    mode: Mode,
    time: f64,
    start: f64,
    stop: Option<f64>,
    sink: Box<Sink>,
    /// Restored from a forged state: its outputs may overflow (fmi2GetReal may refuse).
    tainted: bool,
}

/// A state handle the fuzzer has seen.
struct StateRec {
    h: C,
    owner: C,
    model: usize,
    bytes: Vec<u8>,
    live: bool,
    tainted: bool,
}

/// Counts of statuses per function.
#[derive(Debug, Clone, Default)]
pub struct Stats {
    pub calls: u64,
    /// (ok, error, other) per function.
    pub per_fn: Vec<[u64; 3]>,
}

impl Stats {
    pub fn new() -> Self {
        Self::with_len(FUNCTIONS.len())
    }
    /// Counts for `n` functions (the FMI 3.0 engine's: [`fmi3::FUNCTIONS3`]).
    pub fn with_len(n: usize) -> Self {
        Self {
            calls: 0,
            per_fn: vec![[0; 3]; n],
        }
    }
    fn count(&mut self, f: usize, s: St) {
        self.calls += 1;
        let k = match s {
            OK => 0,
            ERROR => 1,
            _ => 2,
        };
        self.per_fn[f][k] += 1;
    }
    pub fn encode(&self) -> String {
        self.per_fn
            .iter()
            .map(|[a, b, c]| format!("{a}/{b}/{c}"))
            .collect::<Vec<_>>()
            .join(",")
    }
    pub fn add_encoded(&mut self, s: &str) {
        for (slot, t) in self.per_fn.iter_mut().zip(s.split(',')) {
            let v: Vec<u64> = t.split('/').map(|x| x.parse().unwrap_or(0)).collect();
            if v.len() == 3 {
                for (a, b) in slot.iter_mut().zip(v) {
                    *a += b;
                }
            }
        }
    }
}

/// Special numbers every real argument may take.
const SPECIAL: [f64; 36] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.01,
    -0.01,
    1e-3,
    1e-7,
    10.0,
    2239.2128,
    250.0,
    1e4,
    -1e4,
    1e5,
    1e6,
    1e8,
    1e9,
    -1e9,
    1e-300,
    -1e-300,
    5e-324,
    f64::MIN_POSITIVE,
    1e308,
    -1e308,
    f64::MAX,
    f64::MIN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
    1e35,
    1e72,
    1e50,
    1e70,
    1e100,
    1e-60,
    1e12,
];

fn next_up(x: f64) -> f64 {
    if x.is_nan() || x == f64::INFINITY {
        return x;
    }
    if x == 0.0 {
        return f64::from_bits(1);
    }
    let b = x.to_bits();
    f64::from_bits(if x > 0.0 { b + 1 } else { b - 1 })
}

fn next_down(x: f64) -> f64 {
    -next_up(-x)
}

/// The fuzzer for one seed.
pub struct Fuzzer<'a> {
    api: &'a Api,
    rng: Rng,
    seed: u64,
    descs: &'static [Desc; N_MODELS],
    insts: Vec<Inst>,
    freed: Vec<C>,
    states: Vec<StateRec>,
    pool: [Vec<Vec<u8>>; N_MODELS],
    pub stats: Stats,
    trace: bool,
    recent: std::collections::VecDeque<String>,
    call_no: u64,
    /// A buffer whose address serves as a forged handle.
    scratch: Vec<u8>,
    /// The instance a driving call is for.
    focus: Option<usize>,
}

type Res = Result<(), String>;

impl<'a> Fuzzer<'a> {
    pub fn new(api: &'a Api, seed: u64, trace: bool) -> Self {
        Self {
            api,
            rng: Rng::new(seed),
            seed,
            descs: descriptions(),
            insts: Vec::new(),
            freed: Vec::new(),
            states: Vec::new(),
            pool: std::array::from_fn(|_| Vec::new()),
            stats: Stats::new(),
            trace,
            recent: Default::default(),
            call_no: 0,
            scratch: vec![0; 64],
            focus: None,
        }
    }

    /// Runs `calls` fuzzed calls; the first violation ends the seed.
    pub fn run(&mut self, calls: u64) -> Res {
        WATCH_SEED.store(self.seed, Ordering::SeqCst);
        let result = (|| -> Res {
            while self.stats.calls < calls {
                self.one()?;
            }
            Ok(())
        })();
        self.cleanup();
        result.map_err(|e: String| {
            let recent: Vec<String> = self.recent.iter().cloned().collect();
            format!("{e}\n  last calls:\n    {}", recent.join("\n    "))
        })
    }

    fn cleanup(&mut self) {
        for i in std::mem::take(&mut self.insts) {
            // SAFETY: a live handle of ours.
            watched(fn_index("fmi2FreeInstance"), || unsafe {
                (self.api.fmi2FreeInstance)(i.c)
            });
        }
    }

    fn note(&mut self, f: usize, what: String) {
        self.call_no += 1;
        WATCH_CALL.store(self.call_no, Ordering::SeqCst);
        let line = format!("#{} {}({what})", self.call_no, FUNCTIONS[f]);
        if self.trace {
            eprintln!("{line}");
        }
        if self.recent.len() == 24 {
            self.recent.pop_front();
        }
        self.recent.push_back(line);
    }

    fn fail(&self, f: usize, msg: impl std::fmt::Display) -> String {
        let logged: Vec<String> = self
            .insts
            .iter()
            .map(|i| i.sink.last.lock().map(|s| s.clone()).unwrap_or_default())
            .filter(|s| !s.is_empty())
            .collect();
        format!(
            "seed {} call #{} {}: {msg}\n  last message logged by each instance: {logged:?}",
            self.seed, self.call_no, FUNCTIONS[f]
        )
    }

    // ---- argument generators -----------------------------------------------------------------

    /// (pointer, valid) for a second array of a call whose length is `n`: the array, or NULL
    /// (valid only when `n` is 0).
    fn second_arg<T>(&mut self, v: &[T], n: usize) -> (*const T, bool) {
        if self.rng.below(40) == 0 {
            (std::ptr::null(), n == 0)
        } else {
            (v.as_ptr(), true)
        }
    }

    /// A component: mostly a live instance, sometimes NULL, freed, or forged.
    fn component(&mut self) -> (C, Option<usize>) {
        if let Some(i) = self.focus {
            return (self.insts[i].c, Some(i));
        }
        if !self.insts.is_empty() && self.rng.chance(0.93) {
            let i = self.rng.below(self.insts.len());
            return (self.insts[i].c, Some(i));
        }
        let live: Vec<C> = self.insts.iter().map(|i| i.c).collect();
        loop {
            let c: C = match self.rng.below(6) {
                0 => std::ptr::null_mut(),
                1 if !self.freed.is_empty() => *self.rng.pick(&self.freed),
                2 if !live.is_empty() => {
                    // A live handle with other generation or index bits.
                    let base = *self.rng.pick(&live) as usize;
                    (base ^ (1usize << (self.rng.below(48)))) as C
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

    // ---- snapshots ---------------------------------------------------------------------------

    /// The serialized state of live instance `i` through the C ABI.
    fn snapshot(&self, i: usize) -> Result<Vec<u8>, String> {
        let c = self.insts[i].c;
        let api = self.api;
        let mut st: C = std::ptr::null_mut();
        let fail = |what: &str| {
            format!(
                "seed {} call #{}: snapshot: {what}",
                self.seed, self.call_no
            )
        };
        // SAFETY: live handle, valid out pointers and buffer sizes.
        unsafe {
            if watched(fn_index("fmi2GetFMUstate"), || {
                (api.fmi2GetFMUstate)(c, &mut st)
            }) != OK
            {
                return Err(fail("fmi2GetFMUstate refused"));
            }
            let mut n = 0usize;
            if watched(fn_index("fmi2SerializedFMUstateSize"), || {
                (api.fmi2SerializedFMUstateSize)(c, st, &mut n)
            }) != OK
            {
                return Err(fail("fmi2SerializedFMUstateSize refused"));
            }
            let mut buf = vec![0u8; n];
            if watched(fn_index("fmi2SerializeFMUstate"), || {
                (api.fmi2SerializeFMUstate)(c, st, buf.as_mut_ptr() as *mut c_char, n)
            }) != OK
            {
                return Err(fail("fmi2SerializeFMUstate refused"));
            }
            if watched(fn_index("fmi2FreeFMUstate"), || {
                (api.fmi2FreeFMUstate)(c, &mut st)
            }) != OK
                || !st.is_null()
            {
                return Err(fail("fmi2FreeFMUstate refused or left the pointer"));
            }
            Ok(buf)
        }
    }

    /// Whether instance `i` is configured with a slack tyre (`tire_contact` = 1), whose
    /// contact switches are Model-Exchange state events (an event update may switch them and
    /// report `valuesOfContinuousStatesChanged`) and whose Jacobian switches with them:
    /// directional derivatives are refused. (A damper table or stops are continuous with
    /// kinks: answered.)
    fn slack(&self, i: usize) -> Result<bool, String> {
        let desc = &self.descs[self.insts[i].model];
        let b = self.snapshot(i)?;
        let Some(d) = Decoded::parse(&b, desc.vars.len()) else {
            return Ok(false);
        };
        if d.model().is_empty() {
            return Ok(false);
        }
        let is =
            |name: &str, on: fn(f64) -> bool| desc.vr(name).is_some_and(|vr| on(d.values()[vr]));
        Ok(is("tire_contact", |v| v == 1.0))
    }

    fn snapshots(&self, which: &[usize]) -> Result<Vec<(usize, Vec<u8>)>, String> {
        which.iter().map(|&i| Ok((i, self.snapshot(i)?))).collect()
    }

    /// Checks the status, that instances which must be unchanged are, and the target's
    /// serialized state against its shadow; returns the target's state after the call.
    fn finish(
        &mut self,
        f: usize,
        status: St,
        expect: Expect,
        target: Option<usize>,
        mutating: bool,
        before: &[(usize, Vec<u8>)],
    ) -> Result<Option<Vec<u8>>, String> {
        self.stats.count(f, status);
        let call = Called {
            status: status.to_string(),
            allowed: expect.allows(status),
            ok: status == OK,
            error: "fmi2Error",
        };
        let target_after = judge(&call, expect, target, mutating, before, |i| {
            self.snapshot(i)
        })
        .map_err(|e| e.map_or_else(|snapshot| snapshot, |violation| self.fail(f, violation)))?;
        if let (Some(t), Some(after)) = (target, &target_after) {
            self.check_state(f, t, after)?;
        }
        Ok(target_after)
    }

    /// The instance's serialized state agrees with its shadow and the declared ranges.
    fn check_state(&mut self, f: usize, i: usize, bytes: &[u8]) -> Res {
        let s = &self.insts[i];
        let d = check_decoded(
            &self.descs[s.model],
            bytes,
            (s.mode, s.time, s.start, s.stop),
        )
        .map_err(|e| self.fail(f, e))?;
        if (s.mode == Mode::Instantiated) != d.model().is_empty() {
            return Err(self.fail(f, "model data present exactly when not instantiated"));
        }
        Ok(())
    }

    fn remember_bytes(&mut self, model: usize, bytes: &[u8]) {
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

    fn prune_states(&mut self) {
        if self.states.len() > 48 {
            if let Some(k) = self.states.iter().position(|s| !s.live) {
                self.states.remove(k);
            }
        }
    }

    // ---- one call ----------------------------------------------------------------------------

    fn one(&mut self) -> Res {
        // Keep at least one instance alive most of the time.
        if self.insts.is_empty() && self.rng.chance(0.9) {
            return self.instantiate(true);
        }
        // A third of the calls drive an instance on (the next sensible call for its mode), so
        // that every mode is reached deep into a run; the rest are anything.
        if !self.insts.is_empty() && self.rng.chance(0.35) {
            let i = self.rng.below(self.insts.len());
            self.focus = Some(i);
            let r = self.rng.below(10);
            let name = match self.insts[i].mode {
                Mode::Instantiated => match r {
                    0..=1 => "fmi2SetupExperiment",
                    2..=3 => "fmi2SetReal",
                    _ => "fmi2EnterInitializationMode",
                },
                Mode::Init => match r {
                    0..=2 => "fmi2SetReal",
                    _ => "fmi2ExitInitializationMode",
                },
                Mode::StepComplete => match r {
                    0 => "fmi2SetReal",
                    1 => "fmi2SetRealInputDerivatives",
                    2 => "fmi2GetFMUstate",
                    3 => "fmi2SetFMUstate",
                    4 => "fmi2GetReal",
                    _ => "fmi2DoStep",
                },
                Mode::Terminated => match r {
                    0..=5 => "fmi2Reset",
                    _ => "fmi2GetReal",
                },
                Mode::Event => match r {
                    0 => "fmi2SetReal",
                    1 => "fmi2NewDiscreteStates",
                    2 => "fmi2GetDirectionalDerivative",
                    3 => "fmi2GetFMUstate",
                    _ => "fmi2EnterContinuousTimeMode",
                },
                Mode::Continuous => match r {
                    0 => "fmi2SetReal",
                    1 | 2 => "fmi2SetTime",
                    3 | 4 => "fmi2SetContinuousStates",
                    5 => "fmi2GetDerivatives",
                    6 => "fmi2CompletedIntegratorStep",
                    7 => "fmi2GetDirectionalDerivative",
                    8 => "fmi2SetFMUstate",
                    _ => "fmi2EnterEventMode",
                },
            };
            let r = self.dispatch(name);
            self.focus = None;
            return r;
        }
        const WEIGHTS: [(&str, u32); 44] = [
            ("fmi2GetTypesPlatform", 1),
            ("fmi2GetVersion", 1),
            ("fmi2SetDebugLogging", 3),
            ("fmi2Instantiate", 3),
            ("fmi2FreeInstance", 1),
            ("fmi2SetupExperiment", 6),
            ("fmi2EnterInitializationMode", 6),
            ("fmi2ExitInitializationMode", 6),
            ("fmi2Terminate", 2),
            ("fmi2Reset", 1),
            ("fmi2GetReal", 10),
            ("fmi2GetInteger", 1),
            ("fmi2GetBoolean", 1),
            ("fmi2GetString", 1),
            ("fmi2SetReal", 16),
            ("fmi2SetInteger", 1),
            ("fmi2SetBoolean", 1),
            ("fmi2SetString", 1),
            ("fmi2GetFMUstate", 5),
            ("fmi2SetFMUstate", 5),
            ("fmi2FreeFMUstate", 4),
            ("fmi2SerializedFMUstateSize", 2),
            ("fmi2SerializeFMUstate", 2),
            ("fmi2DeSerializeFMUstate", 6),
            ("fmi2GetDirectionalDerivative", 4),
            ("fmi2SetRealInputDerivatives", 6),
            ("fmi2GetRealOutputDerivatives", 1),
            ("fmi2DoStep", 24),
            ("fmi2CancelStep", 1),
            ("fmi2GetStatus", 1),
            ("fmi2GetRealStatus", 1),
            ("fmi2GetIntegerStatus", 1),
            ("fmi2GetBooleanStatus", 1),
            ("fmi2GetStringStatus", 1),
            ("fmi2EnterEventMode", 3),
            ("fmi2NewDiscreteStates", 3),
            ("fmi2EnterContinuousTimeMode", 3),
            ("fmi2CompletedIntegratorStep", 3),
            ("fmi2SetTime", 6),
            ("fmi2SetContinuousStates", 6),
            ("fmi2GetDerivatives", 6),
            ("fmi2GetEventIndicators", 1),
            ("fmi2GetContinuousStates", 3),
            ("fmi2GetNominalsOfContinuousStates", 1),
        ];
        let total: u32 = WEIGHTS.iter().map(|w| w.1).sum();
        let mut r = self.rng.below(total as usize) as u32;
        let mut name = WEIGHTS[0].0;
        for (n, w) in WEIGHTS {
            if r < w {
                name = n;
                break;
            }
            r -= w;
        }
        self.dispatch(name)
    }

    fn dispatch(&mut self, name: &str) -> Res {
        match name {
            "fmi2GetTypesPlatform" | "fmi2GetVersion" => self.platform(name),
            "fmi2Instantiate" => self.instantiate(false),
            "fmi2FreeInstance" => self.free_instance(),
            "fmi2SetDebugLogging" => self.debug_logging(),
            "fmi2SetupExperiment" => self.setup(),
            "fmi2EnterInitializationMode"
            | "fmi2ExitInitializationMode"
            | "fmi2Terminate"
            | "fmi2Reset"
            | "fmi2CancelStep"
            | "fmi2EnterEventMode"
            | "fmi2EnterContinuousTimeMode" => self.transition(name),
            "fmi2NewDiscreteStates" => self.new_discrete_states(),
            "fmi2CompletedIntegratorStep" => self.completed_integrator_step(),
            "fmi2SetTime" => self.set_time(),
            "fmi2SetContinuousStates" => self.set_continuous_states(),
            "fmi2GetDerivatives"
            | "fmi2GetEventIndicators"
            | "fmi2GetContinuousStates"
            | "fmi2GetNominalsOfContinuousStates" => self.get_array(name),
            "fmi2GetReal" => self.get_real(),
            "fmi2SetReal" => self.set_real(),
            "fmi2GetInteger" | "fmi2SetInteger" => self.integers(name),
            "fmi2GetBoolean" | "fmi2GetString" | "fmi2SetBoolean" | "fmi2SetString" => {
                self.no_variables(name)
            }
            "fmi2GetFMUstate" => self.get_state(),
            "fmi2SetFMUstate" => self.set_state(),
            "fmi2FreeFMUstate" => self.free_state(),
            "fmi2SerializedFMUstateSize" | "fmi2SerializeFMUstate" => self.serialize(name),
            "fmi2DeSerializeFMUstate" => self.deserialize(),
            "fmi2GetDirectionalDerivative" => self.directional_derivative(),
            "fmi2GetRealOutputDerivatives" => self.not_provided(name),
            "fmi2SetRealInputDerivatives" => self.input_derivatives(),
            "fmi2DoStep" => self.do_step(),
            _ => self.status(name),
        }
    }

    /// Target and snapshots for a call on component `c` (`Some(i)`: live instance i).
    /// Runs the call `run` (given the library) on `target` under the watchdog, between
    /// [`Self::prepare`] and [`Self::finish`]: its status and the target's state after it.
    fn run_call(
        &mut self,
        f: usize,
        target: Option<usize>,
        expect: Expect,
        mutating: bool,
        run: impl FnOnce(&Api) -> St,
    ) -> Result<(St, Option<Vec<u8>>), String> {
        let (s, after, _) = self.run_call_with(f, target, expect, mutating, run, |_, _| Ok(()))?;
        Ok((s, after))
    }

    /// [`Self::run_call`] with `shadow`, run between the call and the verdict with its status
    /// (it updates the shadow model the verdict checks the state against); also gives the
    /// snapshots taken before the call.
    #[allow(clippy::type_complexity)]
    fn run_call_with(
        &mut self,
        f: usize,
        target: Option<usize>,
        expect: Expect,
        mutating: bool,
        run: impl FnOnce(&Api) -> St,
        shadow: impl FnOnce(&mut Self, St) -> Res,
    ) -> Result<(St, Option<Vec<u8>>, Vec<(usize, Vec<u8>)>), String> {
        let before = self.prepare(target)?;
        let api = self.api;
        let s = watched(f, || run(api));
        shadow(self, s)?;
        let after = self.finish(f, s, expect, target, mutating, &before)?;
        Ok((s, after, before))
    }

    fn prepare(&self, target: Option<usize>) -> Result<Vec<(usize, Vec<u8>)>, String> {
        match target {
            Some(i) => self.snapshots(&[i]),
            None => self.snapshots(&(0..self.insts.len()).collect::<Vec<_>>()),
        }
    }

    fn platform(&mut self, name: &str) -> Res {
        let f = fn_index(name);
        self.note(f, String::new());
        let api = self.api;
        // SAFETY: no arguments.
        let p = watched(f, || unsafe {
            if name == "fmi2GetTypesPlatform" {
                (api.fmi2GetTypesPlatform)()
            } else {
                (api.fmi2GetVersion)()
            }
        });
        self.stats.count(f, OK);
        let want: &[u8] = if name == "fmi2GetTypesPlatform" {
            b"default"
        } else {
            b"2.0"
        };
        // SAFETY: checked for NULL; the FMU's static string.
        if p.is_null() || unsafe { CStr::from_ptr(p) }.to_bytes() != want {
            return Err(self.fail(f, "wrong string"));
        }
        Ok(())
    }

    fn instantiate(&mut self, sensible: bool) -> Res {
        let f = fn_index("fmi2Instantiate");
        let model = self.rng.below(N_MODELS);
        let wild = !sensible && self.rng.chance(0.4);
        let full = self.insts.len() >= 4;
        let pick = |rng: &mut Rng, p: f64| wild && rng.chance(p);
        let name_kind = if pick(&mut self.rng, 0.3) {
            1 + self.rng.below(2)
        } else {
            0
        };
        let ty: c_int = if pick(&mut self.rng, 0.3) {
            *self.rng.pick(&[2, -1, 7])
        } else if self.rng.chance(0.4) {
            0
        } else {
            1
        };
        let guid_kind = if pick(&mut self.rng, 0.4) {
            1 + self.rng.below(4)
        } else {
            0
        };
        let null_callbacks = pick(&mut self.rng, 0.2);
        // Tracing keeps a logger on every instance (the draw is made all the same).
        let no_logger = self.rng.chance(0.2) && !self.trace;
        let logging_on = self.rng.chance(0.3) as c_int;
        let valid = name_kind == 0
            && (ty == 1 || (ty == 0 && !self.descs[model].co_simulation_only))
            && guid_kind == 0
            && !null_callbacks;
        if valid && full {
            // Enough instances: free one first instead.
            return self.free_instance();
        }
        let name = CString::new(format!("fz{}-{}", self.seed, self.call_no)).unwrap();
        let empty = CString::new("").unwrap();
        let guid = match guid_kind {
            0 => CString::new(self.descs[model].guid.clone()).unwrap(),
            1 => CString::new("{00000000-0000-0000-0000-000000000000}").unwrap(),
            2 => CString::new(
                self.descs[other_model(model, self.rng.below(2))].guid[..10].to_string(),
            )
            .unwrap(),
            3 => CString::new(format!("{} ", self.descs[model].guid)).unwrap(),
            _ => CString::new("").unwrap(),
        };
        let sink = Box::<Sink>::default();
        let cb = Fmi2CallbackFunctions {
            logger: if no_logger { None } else { logger_fn() },
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*sink as *const Sink as *mut c_void,
        };
        let name_p = match name_kind {
            0 => name.as_ptr(),
            1 => empty.as_ptr(),
            _ => std::ptr::null(),
        };
        let guid_p = if guid_kind == 4 && self.rng.chance(0.5) {
            std::ptr::null()
        } else {
            guid.as_ptr()
        };
        let cb_p: *const Fmi2CallbackFunctions = if null_callbacks {
            std::ptr::null()
        } else {
            &cb
        };
        self.note(
            f,
            format!(
                "name {name_kind}, type {ty}, guid {guid_kind}, callbacks {}, model {model}",
                !null_callbacks
            ),
        );
        let before = self.prepare(None)?;
        let api = self.api;
        let visible = self.rng.below(3) as c_int;
        // SAFETY: valid or NULL strings and callbacks, alive during the call.
        let c = watched(f, || unsafe {
            (api.fmi2Instantiate)(
                name_p,
                ty,
                guid_p,
                std::ptr::null(),
                cb_p,
                visible,
                logging_on,
            )
        });
        drop(name);
        self.finish(
            f,
            if c.is_null() { ERROR } else { OK },
            if valid {
                Expect::Ok
            } else {
                Expect::Error("invalid fmi2Instantiate arguments")
            },
            None,
            false,
            &before,
        )?;
        if !c.is_null() {
            if self.insts.iter().any(|i| i.c == c) || self.freed.contains(&c) {
                return Err(self.fail(f, "a new instance has a live or freed instance's handle"));
            }
            self.freed.retain(|&x| x != c);
            self.insts.push(Inst {
                c,
                model,
                me: ty == 0,
                mode: Mode::Instantiated,
                time: 0.0,
                start: 0.0,
                stop: None,
                sink,
                tainted: false,
            });
            let i = self.insts.len() - 1;
            let after = self.snapshot(i)?;
            self.check_state(f, i, &after)?;
            // Start values, as declared.
            let d = Decoded::parse(&after, self.descs[model].vars.len()).unwrap();
            for (vr, v) in self.descs[model].vars.iter().enumerate() {
                if !v.causality.computed() && d.values()[vr] != v.start {
                    return Err(
                        self.fail(f, format!("`{}` does not start at its start value", v.name))
                    );
                }
            }
        }
        Ok(())
    }

    fn free_instance(&mut self) -> Res {
        let f = fn_index("fmi2FreeInstance");
        let (c, target) = self.component();
        self.note(f, format!("{c:?} live={target:?}"));
        let before = match target {
            Some(i) => {
                let all: Vec<usize> = (0..self.insts.len()).filter(|&k| k != i).collect();
                self.snapshots(&all)?
            }
            None => self.prepare(None)?,
        };
        let api = self.api;
        // SAFETY: the FMU must cope with any handle value.
        watched(f, || unsafe { (api.fmi2FreeInstance)(c) });
        if let Some(i) = target {
            let inst = self.insts.remove(i);
            if inst.sink.bad_format.load(Ordering::Relaxed) {
                return Err(self.fail(f, "the instance logged without a %s format"));
            }
            for s in &mut self.states {
                if s.owner == c {
                    s.live = false;
                }
            }
            self.freed.push(c);
            if self.freed.len() > 16 {
                self.freed.remove(0);
            }
        }
        // Indices shift after a removal: compare by handle.
        self.stats.count(f, OK);
        for (i, b) in before {
            let i = if target.is_some_and(|t| i > t) {
                i - 1
            } else {
                i
            };
            if self.snapshot(i)? != b {
                return Err(self.fail(f, format!("instance {i} changed")));
            }
        }
        Ok(())
    }

    fn debug_logging(&mut self) -> Res {
        let f = fn_index("fmi2SetDebugLogging");
        let (c, target) = self.component();
        let names = [
            "logEvents",
            "logStatusWarning",
            "logStatusDiscard",
            "logStatusError",
            "logStatusFatal",
            "logAll",
            "logNothing",
            "",
        ];
        let cats: Vec<CString> = (0..self.rng.below(4))
            .map(|_| CString::new(*self.rng.pick(&names)).unwrap())
            .collect();
        let mut ptrs: Vec<*const c_char> = cats.iter().map(|c| c.as_ptr()).collect();
        let null_entry = !ptrs.is_empty() && self.rng.chance(0.1);
        if null_entry {
            ptrs[0] = std::ptr::null();
        }
        let (p, n, array_ok) = self.rng.array_arg(&ptrs);
        let mut on = self.rng.below(3) as c_int;
        if self.trace {
            // Tracing keeps every message on (the same calls otherwise: the draw is made).
            on = 1;
        }
        let known = cats
            .iter()
            .all(|c| names[..6].contains(&c.to_str().unwrap()));
        let expect = if target.is_none() {
            Expect::Error("not a live instance")
        } else if !array_ok || (n > 0 && (null_entry || !known)) {
            Expect::Error("bad categories")
        } else {
            Expect::Ok
        };
        self.note(f, format!("{c:?}, on {on}, {n} categories {cats:?}"));
        // SAFETY: arrays valid for n or refused by length.
        let (_, _) = self.run_call(f, target, expect, false, |api| unsafe {
            (api.fmi2SetDebugLogging)(c, on, n, p)
        })?;
        Ok(())
    }

    fn setup(&mut self) -> Res {
        let f = fn_index("fmi2SetupExperiment");
        let (c, target) = self.component();
        let sensible = self.rng.chance(0.6);
        let start = if sensible {
            *self.rng.pick(&[0.0, 0.0, 1.0, -5.0, 1e6])
        } else {
            self.rng.real()
        };
        let stop_defined = self.rng.chance(0.4) as c_int;
        let stop = if sensible {
            start + self.rng.log_uniform(1e-3, 1e3)
        } else {
            self.rng.real()
        };
        let tol = self.rng.real();
        let time_ok = |t: f64| Quantity::Time.contains(t);
        let expect = match target {
            None => Expect::Error("not a live instance"),
            Some(i) if self.insts[i].mode != Mode::Instantiated => {
                Expect::Error("fmi2SetupExperiment outside instantiated")
            }
            Some(_) if !time_ok(start) => Expect::Error("startTime outside the time domain"),
            Some(_) if stop_defined != 0 && (!time_ok(stop) || stop < start) => {
                Expect::Error("bad stopTime")
            }
            Some(_) => Expect::Ok,
        };
        self.note(
            f,
            format!("{c:?}, start {start:e}, stop {stop_defined} {stop:e}"),
        );
        let tol_defined = self.rng.below(2) as c_int;
        self.run_call_with(
            f,
            target,
            expect,
            true,
            // SAFETY: scalar arguments.
            |api| unsafe {
                (api.fmi2SetupExperiment)(c, tol_defined, tol, start, stop_defined, stop)
            },
            |this, s| {
                if s == OK {
                    if let Some(i) = target {
                        let inst = &mut this.insts[i];
                        inst.start = start;
                        inst.time = start;
                        inst.stop = (stop_defined != 0).then_some(stop);
                    }
                }
                Ok(())
            },
        )?;
        Ok(())
    }

    fn transition(&mut self, name: &str) -> Res {
        let f = fn_index(name);
        let (c, target) = self.component();
        let mode = target.map(|i| self.insts[i].mode);
        let expect = match (name, mode) {
            (_, None) => Expect::Error("not a live instance"),
            ("fmi2EnterInitializationMode", Some(Mode::Instantiated)) => Expect::Either,
            ("fmi2ExitInitializationMode", Some(Mode::Init)) => Expect::Either,
            ("fmi2Terminate", Some(m)) if m.stepping() => Expect::Ok,
            ("fmi2Reset", Some(_)) => Expect::Ok,
            ("fmi2CancelStep", _) => Expect::Error("no step is pending"),
            ("fmi2EnterEventMode", Some(Mode::Event | Mode::Continuous)) => Expect::Ok,
            ("fmi2EnterContinuousTimeMode", Some(Mode::Event)) => Expect::Ok,
            _ => Expect::Error("illegal call sequence"),
        };
        self.note(f, format!("{c:?} in {mode:?}"));
        let (s, after, _) = self.run_call_with(
            f,
            target,
            expect,
            true,
            // SAFETY: handle only.
            |api| unsafe {
                match name {
                    "fmi2EnterInitializationMode" => (api.fmi2EnterInitializationMode)(c),
                    "fmi2ExitInitializationMode" => (api.fmi2ExitInitializationMode)(c),
                    "fmi2Terminate" => (api.fmi2Terminate)(c),
                    "fmi2Reset" => (api.fmi2Reset)(c),
                    "fmi2EnterEventMode" => (api.fmi2EnterEventMode)(c),
                    "fmi2EnterContinuousTimeMode" => (api.fmi2EnterContinuousTimeMode)(c),
                    _ => (api.fmi2CancelStep)(c),
                }
            },
            |this, s| {
                if s == OK {
                    if let Some(i) = target {
                        let inst = &mut this.insts[i];
                        match name {
                            "fmi2EnterInitializationMode" => {
                                inst.mode = Mode::Init;
                                inst.time = inst.start;
                            }
                            "fmi2ExitInitializationMode" => {
                                inst.mode = if inst.me {
                                    Mode::Event
                                } else {
                                    Mode::StepComplete
                                }
                            }
                            "fmi2EnterEventMode" => inst.mode = Mode::Event,
                            "fmi2EnterContinuousTimeMode" => inst.mode = Mode::Continuous,
                            "fmi2Terminate" => inst.mode = Mode::Terminated,
                            "fmi2Reset" => {
                                inst.mode = Mode::Instantiated;
                                inst.time = 0.0;
                                inst.start = 0.0;
                                inst.stop = None;
                                inst.tainted = false;
                            }
                            _ => {}
                        }
                    }
                }
                Ok(())
            },
        )?;
        if let (Some(i), Some(after), true) = (target, after, s == OK && name == "fmi2Reset") {
            let model = self.insts[i].model;
            let d = Decoded::parse(&after, self.descs[model].vars.len()).unwrap();
            for (vr, v) in self.descs[model].vars.iter().enumerate() {
                if !v.causality.computed()
                    && (d.values()[vr] != v.start || d.derivatives()[vr] != 0.0)
                {
                    return Err(self.fail(f, format!("`{}` is not back at its start", v.name)));
                }
            }
        }
        Ok(())
    }

    fn get_real(&mut self) -> Res {
        let f = fn_index("fmi2GetReal");
        let (c, target) = self.component();
        let model = target.map_or(self.rng.below(N_MODELS), |i| self.insts[i].model);
        let vrs = self.rng.vrs(&self.descs[model], false, &VRS_ODD, 0.04);
        let mut out = vec![f64::NAN; vrs.len()];
        let (p, n, ok1) = self.rng.array_arg(&vrs);
        let (q, ok2) = self.second_arg(&out, n);
        let n_vars = self.descs[model].vars.len();
        let expect = match target {
            None => Expect::Error("not a live instance"),
            Some(i) if !self.insts[i].mode.get() => {
                Expect::Error("fmi2GetReal before initialization")
            }
            Some(_) if !(ok1 && ok2) => Expect::Error("bad arrays"),
            Some(_) if n > 0 && vrs.iter().any(|&v| v as usize >= n_vars) => {
                Expect::Error("unknown value reference")
            }
            Some(_)
                if vrs
                    .iter()
                    .take(n)
                    .any(|&v| self.descs[model].vars[v as usize].integer) =>
            {
                Expect::Error("an Integer variable read with fmi2GetReal")
            }
            Some(i) if self.insts[i].tainted => Expect::Either,
            Some(_) => Expect::Ok,
        };
        let q = if q.is_null() {
            std::ptr::null_mut()
        } else {
            out.as_mut_ptr()
        };
        self.note(f, format!("{c:?}, vrs {vrs:?} n {n}"));
        // SAFETY: arrays valid for n or refused by length.
        let (s, _) = self.run_call(f, target, expect, false, |api| unsafe {
            (api.fmi2GetReal)(c, p, n, q)
        })?;
        if s == OK && n > 0 {
            let desc = &self.descs[model];
            for (&vr, &v) in vrs.iter().zip(&out) {
                if !v.is_finite() {
                    return Err(self.fail(
                        f,
                        format!("fmi2OK with `{}` = {v}", desc.vars[vr as usize].name),
                    ));
                }
                if desc.settable(vr as usize) && !desc.in_range(vr as usize, v) {
                    return Err(self.fail(
                        f,
                        format!(
                            "`{}` = {v} is outside its declared range",
                            desc.vars[vr as usize].name
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    fn set_real(&mut self) -> Res {
        let f = fn_index("fmi2SetReal");
        let (c, target) = self.component();
        let model = target.map_or(self.rng.below(N_MODELS), |i| self.insts[i].model);
        let vrs = self.rng.vrs(&self.descs[model], true, &VRS_ODD, 0.04);
        let vals: Vec<f64> = vrs
            .iter()
            .map(|&vr| self.rng.value_for(&self.descs[model], vr as usize))
            .collect();
        let (p, n, ok1) = self.rng.array_arg(&vrs);
        let (q, ok2) = self.second_arg(&vals, n);
        let desc = &self.descs[model];
        let mode = target.map(|i| self.insts[i].mode);
        let mut expect = match mode {
            None => Expect::Error("not a live instance"),
            Some(m) if !m.set() => Expect::Error("fmi2SetReal after termination"),
            Some(_) if !(ok1 && ok2) => Expect::Error("bad arrays"),
            Some(Mode::Init) => Expect::Either,
            Some(_) => Expect::Ok,
        };
        if matches!(expect, Expect::Ok | Expect::Either) && n > 0 {
            for (&vr, &v) in vrs.iter().zip(&vals) {
                let e = match desc.vars.get(vr as usize) {
                    None => Expect::Error("unknown value reference"),
                    Some(var) if var.causality.computed() => {
                        Expect::Error("setting an output or a local")
                    }
                    Some(var) if var.integer => Expect::Error("an Integer set with fmi2SetReal"),
                    Some(var)
                        if var.causality == Causality::Parameter
                            && mode.is_some_and(Mode::stepping) =>
                    {
                        Expect::Error("setting a fixed parameter after initialization")
                    }
                    Some(_) if !desc.in_range(vr as usize, v) => {
                        Expect::Error("a value outside the declared [min, max]")
                    }
                    // The controller cross-checks its sensors (the damper velocity
                    // z1_dot − y_dot within 1e4 m/s) once it has them (after initialisation).
                    Some(var)
                        if desc.co_simulation_only
                            && var.causality == Causality::Input
                            && mode.is_some_and(Mode::stepping) =>
                    {
                        Expect::Either
                    }
                    Some(_) => Expect::Ok,
                };
                expect = expect.and(e);
            }
        }
        self.note(f, format!("{c:?}, vrs {vrs:?} = {vals:?}, n {n}"));
        // SAFETY: arrays valid for n or refused by length.
        let (s, after) = self.run_call(f, target, expect, true, |api| unsafe {
            (api.fmi2SetReal)(c, p, n, q)
        })?;
        if let (Some(after), true) = (after, s == OK) {
            let d = Decoded::parse(&after, desc.vars.len()).unwrap();
            for (&vr, &v) in vrs.iter().zip(&vals).take(n) {
                let last = &last_set(&vrs, &vals, n, vr);
                let _ = v;
                if d.values()[vr as usize].to_bits() != last.to_bits() {
                    return Err(self.fail(
                        f,
                        format!("`{}` is not what was set", desc.vars[vr as usize].name),
                    ));
                }
                if d.derivatives()[vr as usize] != 0.0 {
                    return Err(self.fail(f, "setting an input did not reset its derivative"));
                }
            }
        }
        Ok(())
    }

    /// fmi2GetInteger / fmi2SetInteger: the controller's `law` is the one Integer variable;
    /// every other value reference (Real, unknown) is refused. Set: in range, not a fixed
    /// parameter after initialisation, and read back as set.
    fn integers(&mut self, name: &str) -> Res {
        let f = fn_index(name);
        let (c, target) = self.component();
        let model = target.map_or(self.rng.below(N_MODELS), |i| self.insts[i].model);
        let desc = &self.descs[model];
        let ints: Vec<Vr> = (0..desc.vars.len())
            .filter(|&i| desc.vars[i].integer)
            .map(|i| i as Vr)
            .collect();
        let mut vrs = self.rng.vrs(desc, false, &VRS_ODD, 0.04);
        if !ints.is_empty() {
            // Mostly the Integer variables themselves.
            for v in vrs.iter_mut() {
                if self.rng.chance(0.8) {
                    *v = *self.rng.pick(&ints);
                }
            }
        }
        let set = name == "fmi2SetInteger";
        let mut vals: Vec<c_int> = vrs
            .iter()
            .map(|&vr| match desc.vars.get(vr as usize) {
                Some(v) if v.integer && self.rng.chance(0.7) => {
                    v.min as c_int + self.rng.below((v.max - v.min) as usize + 1) as c_int
                }
                _ => *self.rng.pick(&[-1, 0, 1, 5, c_int::MAX, c_int::MIN]),
            })
            .collect();
        let (p, n, ok1) = self.rng.array_arg(&vrs);
        let (q, ok2) = self.second_arg(&vals, n);
        let q = if q.is_null() {
            std::ptr::null_mut()
        } else {
            vals.as_mut_ptr()
        };
        let mode = target.map(|i| self.insts[i].mode);
        let mut expect = match mode {
            None => Expect::Error("not a live instance"),
            Some(m) if !set && !m.get() => Expect::Error("illegal call sequence"),
            Some(m) if set && !m.set() => Expect::Error("illegal call sequence"),
            Some(_) if !(ok1 && ok2) => Expect::Error("bad arrays"),
            Some(Mode::Init) if set => Expect::Either,
            Some(_) => Expect::Ok,
        };
        if matches!(expect, Expect::Ok | Expect::Either) && n > 0 {
            for (&vr, &v) in vrs.iter().zip(&vals).take(n) {
                let e = match desc.vars.get(vr as usize) {
                    None => Expect::Error("unknown value reference"),
                    Some(var) if !var.integer => Expect::Error("not an Integer variable"),
                    Some(_) if set && mode.is_some_and(Mode::stepping) => {
                        Expect::Error("setting a fixed parameter after initialization")
                    }
                    Some(var) if set && !(var.min..=var.max).contains(&f64::from(v)) => {
                        Expect::Error("a value outside the declared [min, max]")
                    }
                    Some(_) => Expect::Ok,
                };
                expect = expect.and(e);
            }
        }
        self.note(f, format!("{c:?}, vrs {vrs:?} = {vals:?}, n {n}"));
        // SAFETY: arrays valid for n or refused by length.
        let (s, after) = self.run_call(f, target, expect, set, |api| unsafe {
            if set {
                (api.fmi2SetInteger)(c, p, n, q as *const c_int)
            } else {
                (api.fmi2GetInteger)(c, p, n, q)
            }
        })?;
        if s == OK && n > 0 {
            let desc = &self.descs[model];
            match (set, after) {
                (true, Some(after)) => {
                    let d = Decoded::parse(&after, desc.vars.len()).unwrap();
                    for &vr in vrs.iter().take(n) {
                        let last = &last_set(&vrs, &vals, n, vr);
                        if d.values()[vr as usize] != f64::from(*last) {
                            return Err(self.fail(f, "an Integer is not what was set"));
                        }
                    }
                }
                _ => {
                    for (&vr, &v) in vrs.iter().zip(&vals).take(n) {
                        let var = &desc.vars[vr as usize];
                        if !(var.min..=var.max).contains(&f64::from(v)) {
                            return Err(self.fail(f, format!("`{}` = {v} out of range", var.name)));
                        }
                    }
                }
            }
        }
        Ok(())
    }

    fn no_variables(&mut self, name: &str) -> Res {
        let f = fn_index(name);
        let (c, target) = self.component();
        let model = target.map_or(0, |i| self.insts[i].model);
        let vrs = self.rng.vrs(&self.descs[model], false, &VRS_ODD, 0.04);
        let mut buf = vec![0u64; vrs.len()];
        let (p, n, ok1) = self.rng.array_arg(&vrs);
        let (q, ok2) = self.second_arg(&buf, n);
        let q = if q.is_null() {
            std::ptr::null_mut()
        } else {
            buf.as_mut_ptr()
        };
        let get = name.starts_with("fmi2Get");
        let expect = match target {
            None => Expect::Error("not a live instance"),
            Some(i) if get && !self.insts[i].mode.get() => Expect::Error("illegal call sequence"),
            Some(i) if !get && !self.insts[i].mode.set() => Expect::Error("illegal call sequence"),
            Some(_) if !(ok1 && ok2) => Expect::Error("bad arrays"),
            Some(_) if n > 0 => Expect::Error("the models have no such variables"),
            Some(_) => Expect::Ok,
        };
        self.note(f, format!("{c:?}, vrs {vrs:?} n {n}"));
        // SAFETY: arrays valid for n or refused by length; buffers of 8-byte elements are large
        // enough for every element type.
        let (_, _) = self.run_call(f, target, expect, false, |api| unsafe {
            match name {
                "fmi2GetInteger" => (api.fmi2GetInteger)(c, p, n, q as *mut c_int),
                "fmi2GetBoolean" => (api.fmi2GetBoolean)(c, p, n, q as *mut c_int),
                "fmi2GetString" => (api.fmi2GetString)(c, p, n, q as *mut *const c_char),
                "fmi2SetInteger" => (api.fmi2SetInteger)(c, p, n, q as *const c_int),
                "fmi2SetBoolean" => (api.fmi2SetBoolean)(c, p, n, q as *const c_int),
                _ => (api.fmi2SetString)(c, p, n, q as *const *const c_char),
            }
        })?;
        Ok(())
    }

    /// A state handle argument: a live one of ours, a freed one, a forged one, or NULL.
    fn state_arg(&mut self) -> C {
        let model = self.focus.map(|i| self.insts[i].model);
        let live: Vec<usize> = (0..self.states.len())
            .filter(|&k| self.states[k].live && model.is_none_or(|m| self.states[k].model == m))
            .collect();
        if !live.is_empty() && self.rng.chance(0.6) {
            return self.states[*self.rng.pick(&live)].h;
        }
        if !self.states.is_empty() && self.rng.chance(0.6) {
            let k = self.rng.below(self.states.len());
            return self.states[k].h;
        }
        let live: Vec<C> = self.states.iter().filter(|s| s.live).map(|s| s.h).collect();
        loop {
            let h: C = match self.rng.below(5) {
                0 => std::ptr::null_mut(),
                1 => self.rng.u64() as usize as C,
                2 => ((0x5354u64 << 48) | self.rng.below(1 << 20) as u64) as usize as C,
                3 if !self.insts.is_empty() => self.insts[0].c,
                _ => self.scratch.as_mut_ptr() as C,
            };
            if !live.contains(&h) || h.is_null() {
                return h;
            }
        }
    }

    fn get_state(&mut self) -> Res {
        let f = fn_index("fmi2GetFMUstate");
        let (c, target) = self.component();
        let null_ptr = self.rng.chance(0.03);
        let mut st: C = if self.rng.chance(0.6) {
            std::ptr::null_mut()
        } else {
            self.state_arg()
        };
        let initial = st;
        let overwrite = self.live_state(st);
        let expect = match target {
            None => Expect::Error("not a live instance"),
            Some(_) if null_ptr => Expect::Error("NULL FMUstate pointer"),
            Some(_) if st.is_null() || overwrite.is_some() => Expect::Ok,
            Some(_) => Expect::Error("*FMUstate is not a live state"),
        };
        self.note(f, format!("{c:?}, *state {st:?}, null ptr {null_ptr}"));
        let ptr: *mut C = if null_ptr {
            std::ptr::null_mut()
        } else {
            &mut st
        };
        let (s, _, before) = self.run_call_with(
            f,
            target,
            expect,
            false,
            // SAFETY: NULL or a valid out pointer.
            |api| unsafe { (api.fmi2GetFMUstate)(c, ptr) },
            |_, _| Ok(()),
        )?;
        if s == OK {
            let i = target.unwrap();
            let bytes = before.iter().find(|(k, _)| *k == i).unwrap().1.clone();
            let model = self.insts[i].model;
            let tainted = self.insts[i].tainted;
            if !tainted {
                self.remember_bytes(model, &bytes);
            }
            match overwrite {
                Some(k) => {
                    if st != initial {
                        return Err(self.fail(f, "overwriting a state changed its handle"));
                    }
                    self.states[k].bytes = bytes;
                    self.states[k].model = model;
                    self.states[k].tainted = tainted;
                }
                None => {
                    if st.is_null() || self.states.iter().any(|r| r.live && r.h == st) {
                        return Err(self.fail(f, "no new, distinct state handle"));
                    }
                    self.states.push(StateRec {
                        h: st,
                        owner: c,
                        model,
                        bytes,
                        live: true,
                        tainted,
                    });
                    self.prune_states();
                }
            }
            // Keep the number of live states bounded: free one now and then.
            if self.states.iter().filter(|s| s.live).count() > 12 {
                return self.free_state();
            }
        } else if st != initial {
            return Err(self.fail(f, "a refused call wrote *FMUstate"));
        }
        Ok(())
    }

    fn set_state(&mut self) -> Res {
        let f = fn_index("fmi2SetFMUstate");
        let (c, target) = self.component();
        let st = self.state_arg();
        let rec = self.live_state(st);
        let expect = match (target, rec) {
            (None, _) => Expect::Error("not a live instance"),
            (Some(_), None) => Expect::Error("not a live state"),
            (Some(i), Some(k)) if self.states[k].model != self.insts[i].model => {
                Expect::Error("a state of the other model")
            }
            (Some(i), Some(k)) if !state_mode_of(&self.states[k].bytes, self.insts[i].me) => {
                Expect::Error("a state in a mode of the other interface")
            }
            (Some(_), Some(_)) => Expect::Ok,
        };
        self.note(f, format!("{c:?}, state {st:?} (live {rec:?})"));
        let (s, after, _) = self.run_call_with(
            f,
            target,
            expect,
            true,
            // SAFETY: handles only.
            |api| unsafe { (api.fmi2SetFMUstate)(c, st) },
            |this, s| {
                if s == OK {
                    let (i, k) = (target.unwrap(), rec.unwrap());
                    this.adopt(i, &this.states[k].bytes.clone())?;
                    this.insts[i].tainted = this.states[k].tainted;
                }
                Ok(())
            },
        )?;
        if s == OK && after.as_deref() != Some(&self.states[rec.unwrap()].bytes[..]) {
            return Err(self.fail(
                f,
                "the restored instance's state is not the state's, bit for bit",
            ));
        }
        Ok(())
    }

    /// The shadow of instance `i` after it restored `bytes`.
    fn adopt(&mut self, i: usize, bytes: &[u8]) -> Res {
        let n = self.descs[self.insts[i].model].vars.len();
        let d = Decoded::parse(bytes, n).ok_or("state bytes do not parse")?;
        let inst = &mut self.insts[i];
        inst.mode = Mode::from_code(d.mode()).ok_or("a restored state with an unknown mode")?;
        inst.time = d.time();
        inst.start = d.start();
        inst.stop = d.stop();
        Ok(())
    }

    fn free_state(&mut self) -> Res {
        let f = fn_index("fmi2FreeFMUstate");
        let (c, target) = self.component();
        let null_ptr = self.rng.chance(0.05);
        // Prefer live states: keep their number bounded.
        let mut st = match self.states.iter().position(|s| s.live) {
            Some(k) if self.rng.chance(0.7) => self.states[k].h,
            _ => self.state_arg(),
        };
        let rec = self.live_state(st);
        let expect = match target {
            None => Expect::Error("not a live instance"),
            Some(_) if null_ptr || st.is_null() || rec.is_some() => Expect::Ok,
            Some(_) => Expect::Error("not a live state"),
        };
        self.note(
            f,
            format!("{c:?}, *state {st:?} (live {rec:?}), null ptr {null_ptr}"),
        );
        let ptr: *mut C = if null_ptr {
            std::ptr::null_mut()
        } else {
            &mut st
        };
        let (s, _) = self.run_call(
            f,
            target,
            expect,
            false,
            // SAFETY: NULL or a valid pointer.
            |api| unsafe { (api.fmi2FreeFMUstate)(c, ptr) },
        )?;
        if s == OK && !null_ptr {
            if !st.is_null() {
                return Err(self.fail(f, "fmi2FreeFMUstate did not set *FMUstate to NULL"));
            }
            if let Some(k) = rec {
                self.states[k].live = false;
            }
        }
        Ok(())
    }

    fn serialize(&mut self, name: &str) -> Res {
        let f = fn_index(name);
        let (c, target) = self.component();
        let st = self.state_arg();
        let rec = self.live_state(st);
        let len = rec.map_or(0, |k| self.states[k].bytes.len());
        let null_out = self.rng.chance(0.05);
        let size = match self.rng.below(6) {
            0 => len.saturating_sub(1 + self.rng.below(8)),
            1 => len + self.rng.below(16),
            2 => self.rng.below(600),
            _ => len,
        };
        let mut buf = vec![0xa5u8; size];
        let mut n: usize = 7;
        let expect = match (target, rec) {
            (None, _) => Expect::Error("not a live instance"),
            (Some(_), None) => Expect::Error("not a live state"),
            (Some(_), Some(_)) if null_out => Expect::Error("NULL output"),
            (Some(_), Some(_)) if name == "fmi2SerializeFMUstate" && size < len => {
                Expect::Error("buffer too small")
            }
            _ => Expect::Ok,
        };
        self.note(
            f,
            format!("{c:?}, state {st:?} (live {rec:?}), size {size} of {len}, null {null_out}"),
        );
        // SAFETY: buffers of the stated sizes or NULL.
        let (s, _) = self.run_call(f, target, expect, false, |api| unsafe {
            if name == "fmi2SerializedFMUstateSize" {
                (api.fmi2SerializedFMUstateSize)(
                    c,
                    st,
                    if null_out {
                        std::ptr::null_mut()
                    } else {
                        &mut n
                    },
                )
            } else {
                let p = if null_out {
                    std::ptr::null_mut()
                } else {
                    buf.as_mut_ptr() as *mut c_char
                };
                (api.fmi2SerializeFMUstate)(c, st, p, size)
            }
        })?;
        if s == OK {
            let want = &self.states[rec.unwrap()].bytes;
            let good = if name == "fmi2SerializedFMUstateSize" {
                n == want.len()
            } else {
                buf[..want.len()] == want[..] && buf[want.len()..].iter().all(|&b| b == 0xa5)
            };
            if !good {
                return Err(self.fail(f, "wrong size or bytes"));
            }
        }
        Ok(())
    }

    /// Bytes to deserialize into `model`, with what the FMU must do with them.
    fn bytes_for(&mut self, model: usize, me: bool) -> (Vec<u8>, Expect, &'static str) {
        // Only "forged" bytes that the FMU accepts are tainted.
        let own = !self.pool[model].is_empty();
        let foreign = other_model(model, self.rng.below(2));
        let other = !self.pool[foreign].is_empty();
        let n = self.descs[model].vars.len();
        match self.rng.below(10) {
            0..=2 if own => {
                let b = self.rng.pick(&self.pool[model]).clone();
                if state_mode_of(&b, me) {
                    (b, Expect::Ok, "genuine")
                } else {
                    (
                        b,
                        Expect::Error("a state in a mode of the other interface"),
                        "genuine",
                    )
                }
            }
            3 if other => {
                let b = self.rng.pick(&self.pool[foreign]).clone();
                (b, Expect::Error("a state of the other model"), "foreign")
            }
            4 if own => {
                let b = self.rng.pick(&self.pool[model]).clone();
                let k = self.rng.below(b.len());
                (b[..k].to_vec(), Expect::Error("truncated"), "truncated")
            }
            5 if own => {
                let mut b = self.rng.pick(&self.pool[model]).clone();
                let k = self.rng.below(b.len());
                b[k] ^= 1 << self.rng.below(8);
                (b, Expect::Error("corrupted (checksum)"), "bit flip")
            }
            6 if own => {
                let mut b = self.rng.pick(&self.pool[model]).clone();
                b.extend((0..1 + self.rng.below(16)).map(|_| self.rng.u64() as u8));
                (b, Expect::Error("trailing bytes"), "extended")
            }
            7 | 8 if own => {
                let b = self.rng.pick(&self.pool[model]).clone();
                let d = Decoded::parse(&b, n).unwrap();
                let i = self.rng.below(d.nums.len());
                let v = match self.rng.below(3) {
                    0 => *self.rng.pick(&SPECIAL),
                    1 => *self.rng.pick(&[1.0, 2.0, 4.0, 8.0, 16.0, 3.0, 0.0]),
                    _ => d.nums[i] * (1.0 + 1e-9),
                };
                let forged = forge(&b, i, v);
                let expect = if state_mode_of(&forged, me) {
                    self.forged_expect(model, &d, i, v)
                } else {
                    Expect::Error("a state in a mode of the other interface")
                };
                (forged, expect, "forged")
            }
            _ => {
                let len = self.rng.below(600);
                let mut b: Vec<u8> = (0..len).map(|_| self.rng.u64() as u8).collect();
                if b.len() >= 8 && self.rng.chance(0.5) {
                    b[..8].copy_from_slice(b"SUSPFMU2");
                }
                (b, Expect::Error("random bytes"), "random")
            }
        }
    }

    /// What a forged state (number `i` set to `v`, checksum fixed) must do.
    fn forged_expect(&self, model: usize, d: &Decoded, i: usize, v: f64) -> Expect {
        let n = d.n;
        let desc = &self.descs[model];
        let time_ok = Quantity::Time.contains(v);
        if v.to_bits() == d.nums[i].to_bits() {
            return Expect::Ok;
        }
        match i {
            0 => match Mode::from_code(v) {
                None => Expect::Error("an unknown mode"),
                Some(Mode::Instantiated) => Expect::Error("a mode without model data"),
                Some(_) if d.model().is_empty() => Expect::Error("a mode without model data"),
                Some(_) => Expect::Either,
            },
            1 | 2 if !time_ok => Expect::Error("a time outside the time domain"),
            // Only the canonical NaN means "no stop time".
            3 if v.is_nan() && v.to_bits() != f64::NAN.to_bits() => {
                Expect::Error("a non-canonical NaN stop time")
            }
            3 if !v.is_nan() && !time_ok => Expect::Error("a stop time outside the time domain"),
            1..=3 => Expect::Either,
            4 => Expect::Error("a wrong variable count"),
            k if (5..5 + n).contains(&k) => {
                let vr = k - 5;
                if !desc.settable(vr) {
                    Expect::Error("a value in an output's slot")
                } else if !desc.in_range(vr, v) {
                    Expect::Error("a value outside the declared [min, max]")
                } else {
                    Expect::Either
                }
            }
            k if (5 + n..5 + 2 * n).contains(&k) => {
                let vr = k - 5 - n;
                if !v.is_finite() {
                    Expect::Error("a non-finite derivative")
                } else if desc.vars[vr].unit == "m" && !Quantity::Velocity.contains(v) {
                    Expect::Error("a displacement moving faster than the velocity domain")
                } else if desc.vars[vr].causality != Causality::Input && v != 0.0 {
                    Expect::Error("a derivative of a non-input")
                } else {
                    Expect::Either
                }
            }
            k if k == 5 + 2 * n => Expect::Error("a wrong model-data count"),
            _ if !v.is_finite() => Expect::Error("non-finite model data"),
            _ => Expect::Either,
        }
    }

    fn deserialize(&mut self) -> Res {
        let f = fn_index("fmi2DeSerializeFMUstate");
        let (c, target) = self.component();
        let model = target.map_or(self.rng.below(N_MODELS), |i| self.insts[i].model);
        let me = target.is_some_and(|i| self.insts[i].me);
        let (bytes, mut expect, kind) = self.bytes_for(model, me);
        let tainted = kind == "forged";
        let null_ptr = self.rng.chance(0.03);
        let null_bytes = self.rng.chance(0.03);
        let huge = self.rng.chance(0.02);
        let mut st: C = if self.rng.chance(0.8) {
            std::ptr::null_mut()
        } else {
            self.state_arg()
        };
        let initial = st;
        let overwrite = self.live_state(st);
        expect = match target {
            None => Expect::Error("not a live instance"),
            Some(_) if null_ptr => Expect::Error("NULL FMUstate pointer"),
            Some(_) if huge => Expect::Error("implausible size"),
            Some(_) if null_bytes && !bytes.is_empty() => Expect::Error("NULL bytes"),
            Some(_) if !st.is_null() && overwrite.is_none() => {
                Expect::Error("*FMUstate is not a live state")
            }
            Some(_) => expect,
        };
        let size = if huge { usize::MAX } else { bytes.len() };
        self.note(
            f,
            format!("{c:?}, {kind} {} bytes, *state {st:?}", bytes.len()),
        );
        let p = if null_bytes {
            std::ptr::null()
        } else {
            bytes.as_ptr() as *const c_char
        };
        let ptr: *mut C = if null_ptr {
            std::ptr::null_mut()
        } else {
            &mut st
        };
        let (s, _) = self.run_call(
            f,
            target,
            expect,
            false,
            // SAFETY: `size` readable bytes (or a size the FMU refuses before reading).
            |api| unsafe { (api.fmi2DeSerializeFMUstate)(c, p, size, ptr) },
        )?;
        if s == OK {
            match overwrite {
                Some(k) => {
                    self.states[k].bytes = bytes;
                    self.states[k].model = model;
                    self.states[k].tainted = tainted;
                }
                None => {
                    if st.is_null() {
                        return Err(self.fail(f, "no state handle"));
                    }
                    self.states.push(StateRec {
                        h: st,
                        owner: c,
                        model,
                        bytes,
                        live: true,
                        tainted,
                    });
                    self.prune_states();
                }
            }
        } else if st != initial {
            return Err(self.fail(f, "a refused call wrote *FMUstate"));
        }
        Ok(())
    }

    fn not_provided(&mut self, name: &str) -> Res {
        let f = fn_index(name);
        let (c, target) = self.component();
        let model = target.map_or(0, |i| self.insts[i].model);
        let vrs = self.rng.vrs(&self.descs[model], false, &VRS_ODD, 0.04);
        let mut out = vec![0.0f64; vrs.len()];
        let ones = vec![1 as c_int; vrs.len()];
        let expect = match target {
            None => Expect::Error("not a live instance"),
            Some(_) => Expect::Error("not provided"),
        };
        self.note(f, format!("{c:?}, vrs {vrs:?}"));
        let _ = name;
        // SAFETY: arrays of the stated lengths.
        let (_, _) = self.run_call(f, target, expect, false, |api| unsafe {
            (api.fmi2GetRealOutputDerivatives)(
                c,
                vrs.as_ptr(),
                vrs.len(),
                ones.as_ptr(),
                out.as_mut_ptr(),
            )
        })?;
        Ok(())
    }

    // ---- Model Exchange and directional derivatives ---------------------------------------

    /// The mode check of an ME function allowed in `modes`.
    fn me_expect(&self, target: Option<usize>, modes: &[Mode]) -> Expect {
        match target {
            None => Expect::Error("not a live instance"),
            Some(i) if !self.insts[i].me => Expect::Error("a Model Exchange function"),
            Some(i) if !modes.contains(&self.insts[i].mode) => {
                Expect::Error("illegal call sequence")
            }
            Some(_) => Expect::Ok,
        }
    }

    fn new_discrete_states(&mut self) -> Res {
        let f = fn_index("fmi2NewDiscreteStates");
        let (c, target) = self.component();
        let null = self.rng.chance(0.05);
        let mut expect = self.me_expect(target, &[Mode::Event]);
        if matches!(expect, Expect::Ok) && null {
            expect = Expect::Error("NULL eventInfo");
        }
        // Only a slack tyre's contact may switch (a tainted instance's model is unknown).
        let may_switch = match target {
            Some(i) => self.insts[i].tainted || self.slack(i)?,
            None => false,
        };
        self.note(f, format!("{c:?}, null {null}"));
        let mut info = suspension_fmu::fmi2::Fmi2EventInfo {
            new_discrete_states_needed: 7,
            terminate_simulation: 7,
            nominals_of_continuous_states_changed: 7,
            values_of_continuous_states_changed: 7,
            next_event_time_defined: 7,
            next_event_time: f64::NAN,
        };
        let p = if null {
            std::ptr::null_mut()
        } else {
            &mut info as *mut _
        };
        // A slack tyre's switch changes its instance (the contact mode in its state).
        let (s, _) = self.run_call(
            f,
            target,
            expect,
            may_switch,
            // SAFETY: NULL or a valid out pointer.
            |api| unsafe { (api.fmi2NewDiscreteStates)(c, p) },
        )?;
        let changed = info.values_of_continuous_states_changed;
        if s == OK
            && (info.new_discrete_states_needed != 0
                || info.terminate_simulation != 0
                || info.nominals_of_continuous_states_changed != 0
                || !(changed == 0 || (may_switch && changed == 1))
                || info.next_event_time_defined != 0)
        {
            return Err(self.fail(f, format!("an event where there is none: {info:?}")));
        }
        Ok(())
    }

    fn completed_integrator_step(&mut self) -> Res {
        let f = fn_index("fmi2CompletedIntegratorStep");
        let (c, target) = self.component();
        let (null_a, null_b) = (self.rng.chance(0.05), self.rng.chance(0.05));
        let mut expect = self.me_expect(target, &[Mode::Continuous]);
        if matches!(expect, Expect::Ok) && (null_a || null_b) {
            expect = Expect::Error("NULL out pointer");
        }
        self.note(f, format!("{c:?}, nulls {null_a} {null_b}"));
        let (mut a, mut b): (c_int, c_int) = (7, 7);
        let pa = if null_a {
            std::ptr::null_mut()
        } else {
            &mut a as *mut c_int
        };
        let pb = if null_b {
            std::ptr::null_mut()
        } else {
            &mut b as *mut c_int
        };
        let no_prior = self.rng.below(2) as c_int;
        let (s, _) = self.run_call(
            f,
            target,
            expect,
            false,
            // SAFETY: NULL or valid out pointers.
            |api| unsafe { (api.fmi2CompletedIntegratorStep)(c, no_prior, pa, pb) },
        )?;
        if s == OK && (a != 0 || b != 0) {
            return Err(self.fail(f, "asks for an event or to terminate"));
        }
        Ok(())
    }

    fn set_time(&mut self) -> Res {
        let f = fn_index("fmi2SetTime");
        let (c, target) = self.component();
        let time = target.map_or(0.0, |i| self.insts[i].time);
        let t = match self.rng.below(6) {
            0 => self.rng.real(),
            1 => *self
                .rng
                .pick(&[1e9, -1e9, next_up(1e9), next_down(-1e9), -1.0]),
            _ => time + self.rng.log_uniform(1e-6, 1e-1),
        };
        let mut expect = self.me_expect(target, &[Mode::Event, Mode::Continuous]);
        if let Expect::Ok = expect {
            // A time past stopTime is fine (integrators overshoot and interpolate).
            expect = if !Quantity::Time.contains(t) {
                Expect::Error("a time outside the time domain")
            } else {
                Expect::Ok
            };
        }
        self.note(f, format!("{c:?}, t {t:e} (FMU {time:e})"));
        self.run_call_with(
            f,
            target,
            expect,
            true,
            // SAFETY: scalar arguments.
            |api| unsafe { (api.fmi2SetTime)(c, t) },
            |this, s| {
                if s == OK {
                    this.insts[target.unwrap()].time = t;
                }
                Ok(())
            },
        )?;
        Ok(())
    }

    fn set_continuous_states(&mut self) -> Res {
        let f = fn_index("fmi2SetContinuousStates");
        let (c, target) = self.component();
        let model = target.map_or(self.rng.below(N_MODELS), |i| self.insts[i].model);
        let nx = self.descs[model].states.len();
        let n = if self.rng.chance(0.05) {
            self.rng.below(2 * nx + 1)
        } else {
            nx
        };
        let x: Vec<f64> = (0..n)
            .map(|_| {
                if self.rng.chance(0.8) {
                    (self.rng.unit() - 0.5) * 0.02
                } else {
                    self.rng.real()
                }
            })
            .collect();
        let (p, len, ok) = self.rng.array_arg(&x);
        let mut expect = self.me_expect(target, &[Mode::Continuous]);
        if matches!(expect, Expect::Ok) {
            expect = if !ok {
                Expect::Error("bad array")
            } else if len != nx {
                Expect::Error("nx is not the number of states")
            } else if x.iter().any(|v| !v.is_finite()) {
                Expect::Error("a non-finite state")
            } else {
                // The core refuses states beyond its bound (diverged); inside, fmi2OK.
                Expect::Either
            };
        }
        self.note(f, format!("{c:?}, x {x:?}, n {len}"));
        // SAFETY: an array of `len` elements, or a length the FMU refuses before reading.
        let (s, _) = self.run_call(f, target, expect, true, |api| unsafe {
            (api.fmi2SetContinuousStates)(c, p, len)
        })?;
        if s == OK {
            // The states read back are the ones set, bit for bit.
            let mut back = vec![f64::NAN; nx];
            let api = self.api;
            // SAFETY: live instance, an array of nx elements.
            let r = watched(fn_index("fmi2GetContinuousStates"), || unsafe {
                (api.fmi2GetContinuousStates)(c, back.as_mut_ptr(), nx)
            });
            if r != OK || back.iter().zip(&x).any(|(a, b)| a.to_bits() != b.to_bits()) {
                return Err(self.fail(f, format!("states read back {back:?} ({r}), set {x:?}")));
            }
        }
        Ok(())
    }

    fn get_array(&mut self, name: &str) -> Res {
        let f = fn_index(name);
        let (c, target) = self.component();
        let model = target.map_or(self.rng.below(N_MODELS), |i| self.insts[i].model);
        let nx = if name == "fmi2GetEventIndicators" {
            self.descs[model].event_indicators
        } else {
            self.descs[model].states.len()
        };
        let n = if self.rng.chance(0.1) {
            self.rng.below(2 * nx + 2)
        } else {
            nx
        };
        let mut buf = vec![f64::NAN; n];
        let (p, len, ok) = self.rng.array_arg(&buf);
        let modes: &[Mode] = match name {
            "fmi2GetDerivatives" => &[Mode::Event, Mode::Continuous, Mode::Terminated],
            "fmi2GetNominalsOfContinuousStates" => &[
                Mode::Instantiated,
                Mode::Event,
                Mode::Continuous,
                Mode::Terminated,
            ],
            _ => &[Mode::Init, Mode::Event, Mode::Continuous, Mode::Terminated],
        };
        let mut expect = self.me_expect(target, modes);
        if let (Expect::Ok, Some(i)) = (expect, target) {
            expect = if !ok {
                Expect::Error("bad array")
            } else if len != nx {
                Expect::Error("the length is not the number of states or indicators")
            } else if name == "fmi2GetDerivatives" && self.insts[i].tainted {
                Expect::Either
            } else {
                Expect::Ok
            };
        }
        let q = if p.is_null() {
            std::ptr::null_mut()
        } else {
            buf.as_mut_ptr()
        };
        self.note(f, format!("{c:?}, n {len}"));
        // SAFETY: an array of `len` elements, or a length the FMU refuses before writing.
        let (s, _) = self.run_call(f, target, expect, false, |api| unsafe {
            match name {
                "fmi2GetDerivatives" => (api.fmi2GetDerivatives)(c, q, len),
                "fmi2GetEventIndicators" => (api.fmi2GetEventIndicators)(c, q, len),
                "fmi2GetContinuousStates" => (api.fmi2GetContinuousStates)(c, q, len),
                _ => (api.fmi2GetNominalsOfContinuousStates)(c, q, len),
            }
        })?;
        if s == OK {
            let bad = match name {
                "fmi2GetNominalsOfContinuousStates" => {
                    buf.iter().take(len).any(|v| !(*v > 0.0 && v.is_finite()))
                }
                _ => buf.iter().take(len).any(|v| !v.is_finite()),
            };
            if bad {
                return Err(self.fail(f, format!("fmi2OK with {buf:?}")));
            }
        }
        Ok(())
    }

    fn directional_derivative(&mut self) -> Res {
        let f = fn_index("fmi2GetDirectionalDerivative");
        let (c, target) = self.component();
        let model = target.map_or(self.rng.below(N_MODELS), |i| self.insts[i].model);
        let me = target.is_some_and(|i| self.insts[i].me);
        let desc = &self.descs[model];
        let n_vars = desc.vars.len();
        let outputs: Vec<Vr> = (0..n_vars as Vr)
            .filter(|&v| desc.vars[v as usize].causality == Causality::Output)
            .chain(desc.derivatives.iter().copied())
            .collect();
        let inputs: Vec<Vr> = (0..n_vars as Vr)
            .filter(|&v| desc.vars[v as usize].causality == Causality::Input)
            .chain(desc.states.iter().copied())
            .collect();
        let pick_vrs = |rng: &mut Rng, from: &[Vr]| -> Vec<Vr> {
            (0..rng.below(5))
                .map(|_| {
                    if rng.chance(0.9) {
                        *rng.pick(from)
                    } else {
                        rng.below(n_vars + 2) as Vr
                    }
                })
                .collect()
        };
        let unknown = pick_vrs(&mut self.rng, &outputs);
        let known = pick_vrs(&mut self.rng, &inputs);
        let seeds: Vec<f64> = known
            .iter()
            .map(|_| {
                if self.rng.chance(0.9) {
                    self.rng.unit() - 0.5
                } else {
                    self.rng.real()
                }
            })
            .collect();
        let mut out = vec![f64::NAN; unknown.len()];
        let (pu, nu, ok1) = self.rng.array_arg(&unknown);
        let (pk, nk, ok2) = self.rng.array_arg(&known);
        let (ps, ok3) = self.second_arg(&seeds, nk);
        let (po, ok4) = self.second_arg(&out, nu);
        let po = if po.is_null() {
            std::ptr::null_mut()
        } else {
            out.as_mut_ptr()
        };
        let desc = &self.descs[model];
        let is_state = |v: Vr| desc.states.contains(&v);
        let is_der = |v: Vr| desc.derivatives.contains(&v);
        let mut expect = match target {
            None => Expect::Error("not a live instance"),
            Some(i) if !self.insts[i].mode.get() => Expect::Error("illegal call sequence"),
            Some(_) if !(ok1 && ok2 && ok3 && ok4) => Expect::Error("bad arrays"),
            Some(_) if desc.co_simulation_only => {
                Expect::Error("a sampled model has no directional derivatives")
            }
            Some(i) if self.insts[i].tainted => Expect::Either,
            Some(i) if self.slack(i)? => {
                Expect::Error("a slack tyre: its Jacobian switches at its contact events")
            }
            Some(_) => Expect::Ok,
        };
        if !matches!(expect, Expect::Error(_)) {
            for &v in unknown.iter().take(nu) {
                let e = match desc.vars.get(v as usize) {
                    None => Expect::Error("unknown value reference"),
                    Some(var) if var.causality == Causality::Output => Expect::Ok,
                    Some(_) if me && is_der(v) => Expect::Ok,
                    Some(_) => Expect::Error("an unknown that is not an output (or derivative)"),
                };
                expect = expect.and(e);
            }
            for (&v, &d) in known.iter().zip(&seeds).take(nk) {
                let e = match desc.vars.get(v as usize) {
                    None => Expect::Error("unknown value reference"),
                    Some(var) if var.causality == Causality::Input => Expect::Ok,
                    Some(_) if me && is_state(v) => Expect::Ok,
                    Some(_) => Expect::Error("a known that is not an input (or state)"),
                };
                let e = if !d.is_finite() {
                    e.and(Expect::Error("a non-finite seed"))
                } else if d.abs() > 1e250 {
                    // J·dv may overflow (the FMU refuses a non-finite result).
                    e.and(Expect::Either)
                } else {
                    e
                };
                expect = expect.and(e);
            }
        }
        self.note(
            f,
            format!("{c:?}, unknown {unknown:?} known {known:?} = {seeds:?}, me {me}"),
        );
        // SAFETY: arrays of the stated lengths, or lengths the FMU refuses before reading.
        let (s, _) = self.run_call(f, target, expect, false, |api| unsafe {
            (api.fmi2GetDirectionalDerivative)(c, pu, nu, pk, nk, ps, po)
        })?;
        if s == OK && out.iter().take(nu).any(|v| !v.is_finite()) {
            return Err(self.fail(f, format!("fmi2OK with {out:?}")));
        }
        Ok(())
    }

    fn input_derivatives(&mut self) -> Res {
        let f = fn_index("fmi2SetRealInputDerivatives");
        let (c, target) = self.component();
        let model = target.map_or(self.rng.below(N_MODELS), |i| self.insts[i].model);
        let vrs = self.rng.vrs(&self.descs[model], true, &VRS_ODD, 0.04);
        let orders: Vec<c_int> = vrs
            .iter()
            .map(|_| {
                if self.rng.chance(0.93) {
                    1
                } else {
                    *self.rng.pick(&[0, 2, -1, 3])
                }
            })
            .collect();
        let vals: Vec<f64> = vrs
            .iter()
            .map(|_| {
                if self.rng.chance(0.7) {
                    (self.rng.unit() - 0.5) * 0.2
                } else {
                    self.rng.real()
                }
            })
            .collect();
        let (p, n, ok1) = self.rng.array_arg(&vrs);
        let (o, ok2) = self.second_arg(&orders, n);
        let (q, ok3) = self.second_arg(&vals, n);
        let desc = &self.descs[model];
        let mut expect = match target {
            None => Expect::Error("not a live instance"),
            Some(i) if !self.insts[i].mode.set() => Expect::Error("illegal call sequence"),
            Some(i) if self.insts[i].me => Expect::Error("a Co-Simulation function"),
            Some(_) if !(ok1 && ok2 && ok3) => Expect::Error("bad arrays"),
            Some(_) if desc.co_simulation_only => {
                Expect::Error("a sampled model does not interpolate inputs")
            }
            Some(_) => Expect::Ok,
        };
        if matches!(expect, Expect::Ok) && n > 0 {
            for ((&vr, &order), &v) in vrs.iter().zip(&orders).zip(&vals) {
                let e = match desc.vars.get(vr as usize) {
                    None => Expect::Error("unknown value reference"),
                    Some(var) if var.causality != Causality::Input => Expect::Error("not an input"),
                    Some(_) if order != 1 => Expect::Error("derivative order other than 1"),
                    Some(_) if !v.is_finite() => Expect::Error("a non-finite derivative"),
                    Some(var) if var.unit == "m" && !Quantity::Velocity.contains(v) => {
                        Expect::Error("a displacement moving faster than the velocity domain")
                    }
                    Some(_) => Expect::Ok,
                };
                expect = expect.and(e);
            }
        }
        self.note(
            f,
            format!("{c:?}, vrs {vrs:?} orders {orders:?} = {vals:?}, n {n}"),
        );
        // SAFETY: arrays valid for n or refused by length.
        let (s, after) = self.run_call(f, target, expect, true, |api| unsafe {
            (api.fmi2SetRealInputDerivatives)(c, p, n, o, q)
        })?;
        if let (Some(after), true) = (after, s == OK) {
            let d = Decoded::parse(&after, desc.vars.len()).unwrap();
            for &vr in vrs.iter().take(n) {
                let last = &last_set(&vrs, &vals, n, vr);
                if d.derivatives()[vr as usize].to_bits() != last.to_bits() {
                    return Err(self.fail(f, "the derivative is not what was set"));
                }
            }
        }
        Ok(())
    }

    fn do_step(&mut self) -> Res {
        let f = fn_index("fmi2DoStep");
        let (c, target) = self.component();
        let time = target.map_or(0.0, |i| self.insts[i].time);
        let tol = 1e-9 * time.abs().max(1.0);
        let t = match self.rng.below(12) {
            0 => self.rng.real(),
            1 => time + tol * 0.5 * (self.rng.unit() - 0.5),
            2 => {
                time + tol * (3.0 + self.rng.unit()) * if self.rng.chance(0.5) { 1.0 } else { -1.0 }
            }
            _ => time,
        };
        let h = match self.rng.below(12) {
            0 => self.rng.real(),
            1 => *self.rng.pick(&[
                1e-7,
                10.0,
                next_down(1e-7),
                next_up(10.0),
                0.0,
                -1e-3,
                1e35,
                1e72,
            ]),
            2 => self.rng.log_uniform(1e-7, 10.0),
            3..=5 => self.rng.log_uniform(1e-5, 1e-1),
            _ => *self.rng.pick(&[1e-3, 1e-3, 5e-4, 2e-3, 1e-2]),
        };
        let mut expect = Expect::Either;
        let mut ends: Vec<(usize, f64)> = Vec::new();
        match target {
            None => expect = Expect::Error("not a live instance"),
            Some(i) => {
                let inst = &self.insts[i];
                let model = inst.model;
                if inst.mode != Mode::StepComplete {
                    expect = Expect::Error("fmi2DoStep outside stepComplete");
                } else if !Quantity::Step.contains(h) {
                    expect = Expect::Error("a communication step outside the step domain");
                } else if !t.is_finite() || (t - time).abs() > 2.0 * tol {
                    expect = Expect::Error("currentCommunicationPoint is not the FMU's time");
                } else if inst
                    .stop
                    .is_some_and(|s| t + h > s + 2e-9 * s.abs().max(1.0))
                {
                    expect = Expect::Error("a step past stopTime");
                } else if !Quantity::Time.contains(t + h) {
                    expect = Expect::Error("an end time outside the time domain");
                } else {
                    // Inputs moving with their derivatives must stay in their declared range.
                    let bytes = self.snapshot(i)?;
                    let d = Decoded::parse(&bytes, self.descs[model].vars.len()).unwrap();
                    for (vr, var) in self.descs[model].vars.iter().enumerate() {
                        let der = d.derivatives()[vr];
                        if var.causality == Causality::Input && der != 0.0 {
                            let end = d.values()[vr] + der * h;
                            if !self.descs[model].in_range(vr, end) {
                                expect = Expect::Error(
                                    "an input extrapolated outside its declared range",
                                );
                            }
                            ends.push((vr, end));
                        }
                    }
                }
            }
        }
        self.note(f, format!("{c:?}, t {t:e} (FMU {time:e}), h {h:e}"));
        let no_prior = self.rng.below(2) as c_int;
        let (s, after, _) = self.run_call_with(
            f,
            target,
            expect,
            true,
            // SAFETY: scalar arguments.
            |api| unsafe { (api.fmi2DoStep)(c, t, h, no_prior) },
            |this, s| {
                if s == OK {
                    this.insts[target.unwrap()].time = t + h;
                }
                Ok(())
            },
        )?;
        if let (Some(after), true) = (after, s == OK) {
            let model = self.insts[target.unwrap()].model;
            let d = Decoded::parse(&after, self.descs[model].vars.len()).unwrap();
            for (vr, end) in ends {
                if d.values()[vr].to_bits() != end.to_bits() {
                    return Err(
                        self.fail(f, format!("input {vr} did not end on value + derivative·h"))
                    );
                }
            }
        }
        Ok(())
    }

    fn status(&mut self, name: &str) -> Res {
        let f = fn_index(name);
        let (c, target) = self.component();
        let kind: c_int = if self.rng.chance(0.8) {
            self.rng.below(4) as c_int
        } else {
            *self.rng.pick(&[-1, 4, 99, c_int::MAX])
        };
        let null = self.rng.chance(0.1);
        let mut buf = [u64::MAX; 1];
        let answered = matches!(
            (name, kind),
            ("fmi2GetRealStatus", 2) | ("fmi2GetBooleanStatus", 3)
        );
        let expect = match target {
            None => Expect::Error("not a live instance"),
            Some(i) if !self.insts[i].mode.status() => Expect::Error("illegal call sequence"),
            Some(i) if self.insts[i].me => Expect::Error("a Co-Simulation function"),
            Some(_) if null => Expect::Error("NULL value pointer"),
            Some(_) if answered => Expect::Ok,
            Some(_) => Expect::OkDiscardError,
        };
        self.note(f, format!("{c:?}, kind {kind}, null {null}"));
        let p = if null {
            std::ptr::null_mut()
        } else {
            buf.as_mut_ptr() as *mut c_void
        };
        let (s, _, _) = self.run_call_with(
            f,
            target,
            expect,
            false,
            // SAFETY: NULL or an 8-byte buffer, large enough for every value type.
            |api| unsafe {
                match name {
                    "fmi2GetStatus" => (api.fmi2GetStatus)(c, kind, p as *mut Fmi2Status),
                    "fmi2GetRealStatus" => (api.fmi2GetRealStatus)(c, kind, p as *mut f64),
                    "fmi2GetIntegerStatus" => (api.fmi2GetIntegerStatus)(c, kind, p as *mut c_int),
                    "fmi2GetBooleanStatus" => (api.fmi2GetBooleanStatus)(c, kind, p as *mut c_int),
                    _ => (api.fmi2GetStringStatus)(c, kind, p as *mut *const c_char),
                }
            },
            |_, _| Ok(()),
        )?;
        if s == OK && answered {
            let i = target.unwrap();
            let good = if name == "fmi2GetRealStatus" {
                f64::from_bits(buf[0]).to_bits() == self.insts[i].time.to_bits()
            } else {
                buf[0] as u32 == 0
            };
            if !good {
                return Err(self.fail(f, "wrong status value"));
            }
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Memory.

/// glibc's `mallinfo2` (heap in use: every arena), if the C library has it.
pub fn heap_in_use() -> Option<usize> {
    #[repr(C)]
    struct Mallinfo2 {
        arena: usize,
        ordblks: usize,
        smblks: usize,
        hblks: usize,
        hblkhd: usize,
        usmblks: usize,
        fsmblks: usize,
        uordblks: usize,
        fordblks: usize,
        keepcost: usize,
    }
    static F: OnceLock<Option<unsafe extern "C" fn() -> Mallinfo2>> = OnceLock::new();
    let f = F.get_or_init(|| {
        let this = libloading::os::unix::Library::this();
        // SAFETY: the symbol, if present, is glibc's `struct mallinfo2 mallinfo2(void)`.
        let f = unsafe { this.get::<unsafe extern "C" fn() -> Mallinfo2>(b"mallinfo2\0") }
            .ok()
            .map(|s| *s);
        std::mem::forget(this);
        f
    });
    // SAFETY: glibc's mallinfo2 takes nothing and returns the struct.
    f.map(|f| {
        let m = unsafe { f() };
        m.uordblks + m.hblkhd
    })
}

/// Resident set size from `/proc/self/statm` [bytes].
pub fn rss() -> usize {
    let s = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
    let pages: usize = s
        .split_whitespace()
        .nth(1)
        .and_then(|p| p.parse().ok())
        .unwrap_or(0);
    pages * 4096
}
