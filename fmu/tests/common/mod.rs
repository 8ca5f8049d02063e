//! Loads the built `libsuspension_fmu.so` with libloading and wraps its C ABI for the tests.

#![allow(dead_code, non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::PathBuf;
use std::sync::Mutex;
use suspension_fmu::fmi2::{Fmi2CallbackFunctions, Fmi2Status};

pub mod fmi3;
pub mod quarter_car;
pub mod state;

pub type C = *mut c_void;
type Vr = u32;

/// One logged message.
#[derive(Debug, Clone)]
pub struct Log {
    pub instance: String,
    pub status: Fmi2Status,
    pub category: String,
    pub message: String,
}

/// A message sink per instance (its address is the component environment).
#[derive(Default)]
pub struct Logs(pub Mutex<Vec<Log>>);

impl Logs {
    pub fn take(&self) -> Vec<Log> {
        std::mem::take(&mut *self.0.lock().unwrap())
    }
    pub fn any(&self, needle: &str) -> bool {
        self.0
            .lock()
            .unwrap()
            .iter()
            .any(|l| l.message.contains(needle))
    }
}

// Called through the variadic logger type with exactly one variadic argument ("%s", msg): on
// x86-64 System V the fixed and variadic pointer arguments travel the same way.
unsafe extern "C" fn logger(
    env: *mut c_void,
    name: *const c_char,
    status: Fmi2Status,
    category: *const c_char,
    format: *const c_char,
    arg: *const c_char,
) {
    let s = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            CStr::from_ptr(p).to_string_lossy().into_owned()
        }
    };
    assert_eq!(s(format), "%s", "the FMU must log through a %s format");
    if env.is_null() {
        return;
    }
    let logs = &*(env as *const Logs);
    logs.0.lock().unwrap().push(Log {
        instance: s(name),
        status,
        category: s(category),
        message: s(arg),
    });
}

/// The callbacks with `logs` as environment.
pub fn callbacks(logs: &Logs) -> Fmi2CallbackFunctions {
    Fmi2CallbackFunctions {
        // SAFETY: see `logger`.
        logger: unsafe {
            std::mem::transmute::<*const (), suspension_fmu::fmi2::Fmi2CallbackLogger>(
                logger as *const (),
            )
        },
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: logs as *const Logs as *mut c_void,
    }
}

/// Path of the shared library this test run was built with.
///
/// `cargo test` rebuilds the cdylib in `target/<profile>/deps/`, next to the test executable,
/// but copies it up to `target/<profile>/` only on `cargo build`: the copy up there can be an
/// old build (a mutation run once tested a stale library that way), so the one in `deps/` comes
/// first and the profile directory is the fallback (a test executable run from elsewhere).
pub fn library_path() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    let fresh = deps.join("libsuspension_fmu.so");
    if fresh.exists() {
        return fresh;
    }
    let p = deps.parent().unwrap().join("libsuspension_fmu.so");
    assert!(p.exists(), "{} not built", p.display());
    p
}

macro_rules! api {
    ($($name:ident : $ty:ty),* $(,)?) => {
        /// The FMI 2.0 functions of the library.
        pub struct Fmi2 {
            _lib: libloading::Library,
            $(pub $name: $ty,)*
        }
        impl Fmi2 {
            pub fn load() -> Self {
                unsafe {
                    let lib = libloading::Library::new(library_path()).expect("dlopen");
                    $(let $name: $ty = *lib.get::<$ty>(concat!(stringify!($name), "\0").as_bytes()).expect(stringify!($name));)*
                    Self { _lib: lib, $($name,)* }
                }
            }
        }
    };
}

// Every FMI 2.0 function, with the shared declarations of `fmi-types`.
suspension_fmu::fmi2::with_fmi2_functions!(api);

pub const OK: Fmi2Status = Fmi2Status::Ok;
pub const ERR: Fmi2Status = Fmi2Status::Error;

/// An instance of one of the models, with its own log.
pub struct Fmu<'a> {
    pub api: &'a Fmi2,
    pub c: C,
    pub logs: Box<Logs>,
    pub n_vars: usize,
}

// SAFETY: an instance is used by one thread at a time.
unsafe impl Send for Fmu<'_> {}

impl<'a> Fmu<'a> {
    /// Instantiates the model with `guid` for Co-Simulation; panics if the FMU refuses.
    pub fn new(api: &'a Fmi2, guid: &str, name: &str) -> Self {
        Self::of_type(api, guid, name, suspension_fmu::fmi2::FMI2_CO_SIMULATION)
    }

    /// Instantiates the model with `guid` for Model Exchange; panics if the FMU refuses.
    pub fn model_exchange(api: &'a Fmi2, guid: &str, name: &str) -> Self {
        Self::of_type(api, guid, name, suspension_fmu::fmi2::FMI2_MODEL_EXCHANGE)
    }

    /// Instantiates the model with `guid` for interface `fmu_type`; panics if the FMU refuses.
    pub fn of_type(api: &'a Fmi2, guid: &str, name: &str, fmu_type: c_int) -> Self {
        let logs = Box::new(Logs::default());
        let cb = callbacks(&logs);
        let n = CString::new(name).unwrap();
        let g = CString::new(guid).unwrap();
        let c = unsafe {
            (api.fmi2Instantiate)(
                n.as_ptr(),
                fmu_type,
                g.as_ptr(),
                std::ptr::null(),
                &cb,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "instantiate failed: {:?}", logs.take());
        let n_vars = suspension_fmu::fmi2_models()
            .iter()
            .find(|m| m.guid() == guid)
            .unwrap()
            .variables
            .len();
        Self {
            api,
            c,
            logs,
            n_vars,
        }
    }

    pub fn quarter_car(api: &'a Fmi2) -> Self {
        Self::new(api, &suspension_fmu::guids().0, "qc")
    }

    pub fn shock(api: &'a Fmi2) -> Self {
        Self::new(api, &suspension_fmu::guids().1, "shock")
    }

    pub fn passive(api: &'a Fmi2) -> Self {
        Self::new(api, &suspension_fmu::guids().2, "passive")
    }

    pub fn setup(&self, start: f64, stop: Option<f64>) -> Fmi2Status {
        unsafe {
            (self.api.fmi2SetupExperiment)(
                self.c,
                0,
                0.0,
                start,
                stop.is_some() as c_int,
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn enter(&self) -> Fmi2Status {
        unsafe { (self.api.fmi2EnterInitializationMode)(self.c) }
    }
    pub fn exit(&self) -> Fmi2Status {
        unsafe { (self.api.fmi2ExitInitializationMode)(self.c) }
    }
    /// setup(0, none), enter, exit: all must succeed.
    pub fn init(&self) {
        assert_eq!(self.setup(0.0, None), OK);
        assert_eq!(self.enter(), OK);
        assert_eq!(self.exit(), OK);
    }
    pub fn set(&self, vrs: &[u32], vals: &[f64]) -> Fmi2Status {
        assert_eq!(vrs.len(), vals.len());
        unsafe { (self.api.fmi2SetReal)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    pub fn get(&self, vrs: &[u32]) -> (Fmi2Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        let s =
            unsafe { (self.api.fmi2GetReal)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
    /// Every variable's value.
    pub fn all(&self) -> Vec<f64> {
        let vrs: Vec<u32> = (0..self.n_vars as u32).collect();
        let (s, v) = self.get(&vrs);
        assert_eq!(s, OK);
        v
    }
    pub fn der(&self, vrs: &[u32], vals: &[f64]) -> Fmi2Status {
        let order = vec![1; vrs.len()];
        unsafe {
            (self.api.fmi2SetRealInputDerivatives)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                order.as_ptr(),
                vals.as_ptr(),
            )
        }
    }
    /// Model Exchange: fmi2SetTime.
    pub fn set_time(&self, t: f64) -> Fmi2Status {
        unsafe { (self.api.fmi2SetTime)(self.c, t) }
    }
    /// Model Exchange: fmi2SetContinuousStates.
    pub fn set_states(&self, x: &[f64]) -> Fmi2Status {
        unsafe { (self.api.fmi2SetContinuousStates)(self.c, x.as_ptr(), x.len()) }
    }
    /// Model Exchange: fmi2GetContinuousStates of `n` states.
    pub fn states(&self, n: usize) -> (Fmi2Status, Vec<f64>) {
        let mut x = vec![f64::NAN; n];
        let s = unsafe { (self.api.fmi2GetContinuousStates)(self.c, x.as_mut_ptr(), n) };
        (s, x)
    }
    /// Model Exchange: fmi2GetDerivatives of `n` states.
    pub fn derivatives(&self, n: usize) -> (Fmi2Status, Vec<f64>) {
        let mut dx = vec![f64::NAN; n];
        let s = unsafe { (self.api.fmi2GetDerivatives)(self.c, dx.as_mut_ptr(), n) };
        (s, dx)
    }
    /// fmi2GetDirectionalDerivative.
    pub fn directional(
        &self,
        unknown: &[u32],
        known: &[u32],
        seed: &[f64],
    ) -> (Fmi2Status, Vec<f64>) {
        assert_eq!(known.len(), seed.len());
        let mut out = vec![f64::NAN; unknown.len()];
        let s = unsafe {
            (self.api.fmi2GetDirectionalDerivative)(
                self.c,
                unknown.as_ptr(),
                unknown.len(),
                known.as_ptr(),
                known.len(),
                seed.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        (s, out)
    }
    /// Model Exchange: setup(0, none), enter, exit (event mode), enter continuous-time mode.
    pub fn init_me(&self) {
        self.init();
        unsafe {
            let mut info = suspension_fmu::fmi2::Fmi2EventInfo::default();
            assert_eq!((self.api.fmi2NewDiscreteStates)(self.c, &mut info), OK);
            assert_eq!(info.new_discrete_states_needed, 0);
            assert_eq!((self.api.fmi2EnterContinuousTimeMode)(self.c), OK);
        }
    }
    pub fn step(&self, t: f64, h: f64) -> Fmi2Status {
        unsafe { (self.api.fmi2DoStep)(self.c, t, h, 0) }
    }
    /// The serialized state.
    pub fn serialize(&self) -> Vec<u8> {
        unsafe {
            let mut st: *mut c_void = std::ptr::null_mut();
            assert_eq!((self.api.fmi2GetFMUstate)(self.c, &mut st), OK);
            let mut n = 0usize;
            assert_eq!(
                (self.api.fmi2SerializedFMUstateSize)(self.c, st, &mut n),
                OK
            );
            let mut buf = vec![0u8; n];
            assert_eq!(
                (self.api.fmi2SerializeFMUstate)(self.c, st, buf.as_mut_ptr() as *mut c_char, n),
                OK
            );
            assert_eq!((self.api.fmi2FreeFMUstate)(self.c, &mut st), OK);
            assert!(st.is_null());
            buf
        }
    }
    /// Restores serialized bytes; the status of deserialisation or of setting.
    pub fn restore(&self, bytes: &[u8]) -> Fmi2Status {
        unsafe {
            let mut st: *mut c_void = std::ptr::null_mut();
            let s = (self.api.fmi2DeSerializeFMUstate)(
                self.c,
                bytes.as_ptr() as *const c_char,
                bytes.len(),
                &mut st,
            );
            if s != OK {
                assert!(st.is_null());
                return s;
            }
            let s = (self.api.fmi2SetFMUstate)(self.c, st);
            assert_eq!((self.api.fmi2FreeFMUstate)(self.c, &mut st), OK);
            s
        }
    }
    /// The messages logged with fmi2Error since the last call.
    pub fn errors(&self) -> Vec<String> {
        self.logs
            .take()
            .into_iter()
            .filter(|l| l.status == Fmi2Status::Error)
            .map(|l| l.message)
            .collect()
    }
    /// Asserts that the last calls logged an error containing `needle`.
    pub fn assert_error(&self, needle: &str) {
        let e = self.errors();
        assert!(
            e.iter().any(|m| m.contains(needle)),
            "expected an error containing `{needle}`, got {e:?}"
        );
    }
}

impl Drop for Fmu<'_> {
    fn drop(&mut self) {
        unsafe { (self.api.fmi2FreeInstance)(self.c) }
    }
}

/// One classic RK4 step of the FMU's ODE from (t, x) over h, through fmi2SetTime,
/// fmi2SetContinuousStates and fmi2GetDerivatives, after `inputs(t)` has set the inputs at
/// each stage's time; leaves the FMU on the new state at t + h.
pub fn rk4_step(f: &Fmu, t: f64, x: &[f64], h: f64, inputs: impl Fn(f64)) -> Vec<f64> {
    let n = x.len();
    let deriv = |t: f64, x: &[f64]| {
        assert_eq!(f.set_time(t), OK);
        inputs(t);
        assert_eq!(f.set_states(x), OK);
        let (s, dx) = f.derivatives(n);
        assert_eq!(s, OK, "{:?}", f.errors());
        dx
    };
    let add = |x: &[f64], k: &[f64], a: f64| -> Vec<f64> {
        x.iter().zip(k).map(|(x, k)| x + a * k).collect()
    };
    let k1 = deriv(t, x);
    let k2 = deriv(t + h / 2.0, &add(x, &k1, h / 2.0));
    let k3 = deriv(t + h / 2.0, &add(x, &k2, h / 2.0));
    let k4 = deriv(t + h, &add(x, &k3, h));
    let next: Vec<f64> = (0..n)
        .map(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
        .collect();
    assert_eq!(f.set_time(t + h), OK);
    inputs(t + h);
    assert_eq!(f.set_states(&next), OK);
    next
}

/// A 6 cm, 20 ms bump at 15 m/s sampled every `h` (t and x, one sample past `steps`): enough to
/// throw either car's wheel off the road.
pub fn bump_samples(steps: usize, h: f64) -> (Vec<f64>, Vec<f64>) {
    use suspension::road::{Bump, Road};
    let bump = Bump {
        height: 0.06,
        length: 0.3,
        speed: 15.0,
        start: 0.1,
    };
    let t: Vec<f64> = (0..=steps + 1).map(|k| k as f64 * h).collect();
    let x = t.iter().map(|&t| bump.x(t)).collect();
    (t, x)
}

/// `f` over the sampled road `(t, x)` through its input `vr_x` with input derivatives (the same
/// piecewise-linear road; `t` evenly spaced), `outputs` read after the next segment's derivative is set (the core
/// reports the right derivative at a sample).
pub fn on_samples(
    f: &Fmu,
    vr_x: u32,
    (t, x): (&[f64], &[f64]),
    steps: usize,
    outputs: impl Fn(&Fmu) -> Vec<f64>,
) -> Vec<Vec<f64>> {
    let mut rows = Vec::new();
    for k in 0..=steps {
        assert_eq!(f.set(&[vr_x], &[x[k]]), Fmi2Status::Ok);
        let slope = (x[k + 1] - x[k]) / (t[k + 1] - t[k]);
        assert_eq!(f.der(&[vr_x], &[slope]), Fmi2Status::Ok);
        rows.push(outputs(f));
        if k < steps {
            // One step length for all (the samples' own differences round differently).
            let h = t[1] - t[0];
            assert_eq!(
                f.step(t[k], h),
                Fmi2Status::Ok,
                "step {k}: {:?}",
                f.errors()
            );
        }
    }
    rows
}

/// `f` over the sampled road `(t, x)` (as [`on_samples`]) up to sample `k`, where its wheel is
/// in the air (`tire_force` = the static load `w`, checked); then its state is saved, it runs
/// 50 samples on, is restored (the state bit for bit the saved one) and runs them again: the
/// same rows bit for bit.
pub fn assert_restores_in_the_air(
    f: &Fmu,
    vr_x: u32,
    (t, x): (&[f64], &[f64]),
    k: usize,
    outputs: impl Fn(&Fmu) -> Vec<f64>,
    (i_tire, w): (usize, f64),
) {
    let h = t[1] - t[0];
    let set = |f: &Fmu, j: usize| {
        assert_eq!(f.set(&[vr_x], &[x[j]]), Fmi2Status::Ok);
        assert_eq!(f.der(&[vr_x], &[(x[j + 1] - x[j]) / h]), Fmi2Status::Ok);
    };
    for (j, &tj) in t.iter().enumerate().take(k) {
        set(f, j);
        assert_eq!(f.step(tj, h), Fmi2Status::Ok);
    }
    set(f, k);
    assert_eq!(
        outputs(f)[i_tire],
        w,
        "the wheel is in the air at sample {k}"
    );
    let saved = f.serialize();
    let run = |f: &Fmu| {
        (k..k + 50)
            .map(|j| {
                assert_eq!(f.step(t[j], h), Fmi2Status::Ok);
                set(f, j + 1);
                outputs(f)
            })
            .collect::<Vec<_>>()
    };
    let first = run(f);
    assert_eq!(f.restore(&saved), Fmi2Status::Ok, "{:?}", f.errors());
    assert_eq!(f.serialize(), saved);
    assert_eq!(run(f), first);
}
