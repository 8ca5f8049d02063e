//! The library's FMI 3.0 functions, loaded with libloading as an importer does, and a small
//! instance wrapper for the tests.

use super::library_path;
use fmi_types::fmi3::Fmi3Status;
use std::ffi::{c_char, c_void, CStr, CString};
use std::sync::Mutex;
use suspension_fmu::fmi3::TIME_VR;

pub type I = *mut c_void;

macro_rules! api3 {
    ($($name:ident : $ty:ty),* $(,)?) => {
        /// The FMI 3.0 functions of the library.
        pub struct Fmi3 {
            _lib: libloading::Library,
            $(pub $name: $ty,)*
        }
        /// The names of every FMI 3.0 function.
        pub const FUNCTIONS3: &[&str] = &[$(stringify!($name)),*];
        impl Fmi3 {
            pub fn load() -> Self {
                // SAFETY: loading the FMU's library runs no initialisers; the symbol types are
                // the FMI 3.0 signatures of `fmi-types`.
                unsafe {
                    let lib = libloading::Library::new(library_path()).expect("dlopen");
                    $(let $name: $ty = *lib.get::<$ty>(concat!(stringify!($name), "\0").as_bytes()).expect(stringify!($name));)*
                    Self { _lib: lib, $($name,)* }
                }
            }
        }
    };
}

fmi_types::with_fmi3_functions!(api3);

pub const OK3: Fmi3Status = Fmi3Status::Ok;
pub const ERR3: Fmi3Status = Fmi3Status::Error;

/// Messages an instance logged: (status, category, message).
#[derive(Default)]
pub struct Logs3(pub Mutex<Vec<(Fmi3Status, String, String)>>);

impl Logs3 {
    pub fn any(&self, needle: &str) -> bool {
        self.0.lock().unwrap().iter().any(|l| l.2.contains(needle))
    }
    pub fn take(&self) -> Vec<(Fmi3Status, String, String)> {
        std::mem::take(&mut *self.0.lock().unwrap())
    }
}

/// The FMI 3.0 logger: the environment is a [`Logs3`].
pub unsafe extern "C" fn logger3(
    env: *mut c_void,
    status: Fmi3Status,
    category: *const c_char,
    message: *const c_char,
) {
    let s = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: a NUL-terminated string from the FMU, valid during the call.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    if env.is_null() {
        return;
    }
    // SAFETY: the environment is the Logs3 the test keeps alive.
    let logs = unsafe { &*(env as *const Logs3) };
    logs.0
        .lock()
        .unwrap()
        .push((status, s(category), s(message)));
}

/// The instantiation tokens of (quarter car, shock), from the checked-in descriptions.
pub fn tokens() -> (String, String) {
    let t = suspension_fmu::fmi3::tokens();
    (t[0].clone(), t[1].clone())
}

/// One FMI 3.0 instance with its own log, freed on drop.
pub struct Fmu3<'a> {
    pub api: &'a Fmi3,
    pub c: I,
    pub logs: Box<Logs3>,
    pub info: &'static suspension_fmu::variables::ModelInfo,
    pub me: bool,
}

impl<'a> Fmu3<'a> {
    /// A Co-Simulation (`me` false) or Model-Exchange instance of the model with `token`.
    pub fn new(api: &'a Fmi3, token: &str, me: bool) -> Self {
        let logs = Box::new(Logs3::default());
        let env = &*logs as *const Logs3 as *mut c_void;
        let name = CString::new("fmi3-test").unwrap();
        let tok = CString::new(token).unwrap();
        // SAFETY: valid strings and callback; the environment outlives the instance.
        let c = unsafe {
            if me {
                (api.fmi3InstantiateModelExchange)(
                    name.as_ptr(),
                    tok.as_ptr(),
                    std::ptr::null(),
                    false,
                    false,
                    env,
                    Some(logger3),
                )
            } else {
                (api.fmi3InstantiateCoSimulation)(
                    name.as_ptr(),
                    tok.as_ptr(),
                    std::ptr::null(),
                    false,
                    false,
                    false,
                    false,
                    std::ptr::null(),
                    0,
                    env,
                    Some(logger3),
                    None,
                )
            }
        };
        assert!(!c.is_null(), "instantiation failed: {:?}", logs.take());
        let info = suspension_fmu::models()
            .into_iter()
            .zip(suspension_fmu::fmi3::tokens())
            .find(|(_, t)| **t == token)
            .map(|(info, _)| info)
            .expect("one of the library's tokens");
        Self {
            api,
            c,
            logs,
            info,
            me,
        }
    }

    pub fn enter(&self, start: f64, stop: Option<f64>) -> Fmi3Status {
        // SAFETY: a live instance.
        unsafe {
            (self.api.fmi3EnterInitializationMode)(
                self.c,
                false,
                0.0,
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn exit(&self) -> Fmi3Status {
        // SAFETY: a live instance.
        unsafe { (self.api.fmi3ExitInitializationMode)(self.c) }
    }

    /// Initialised at t = 0 with no stop time (ME: and in Continuous-Time Mode).
    pub fn init(&self) {
        assert_eq!(self.enter(0.0, None), OK3);
        assert_eq!(self.exit(), OK3);
        if self.me {
            assert_eq!(self.update_discrete_states(), OK3);
            // SAFETY: a live instance.
            assert_eq!(
                unsafe { (self.api.fmi3EnterContinuousTimeMode)(self.c) },
                OK3
            );
        }
    }

    pub fn update_discrete_states(&self) -> Fmi3Status {
        let mut f = [true; 5];
        let mut t = -1.0;
        let [a, b, c, d, e] = &mut f;
        // SAFETY: a live instance, writable out pointers.
        unsafe { (self.api.fmi3UpdateDiscreteStates)(self.c, a, b, c, d, e, &mut t) }
    }

    pub fn set(&self, vrs: &[u32], vals: &[f64]) -> Fmi3Status {
        // SAFETY: arrays of the stated lengths.
        unsafe {
            (self.api.fmi3SetFloat64)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr(), vals.len())
        }
    }

    pub fn get(&self, vrs: &[u32]) -> (Fmi3Status, Vec<f64>) {
        self.get_n(vrs, vrs.len())
    }

    /// fmi3GetFloat64 of `vrs` with `n_values` values (arrays count their elements).
    pub fn get_n(&self, vrs: &[u32], n_values: usize) -> (Fmi3Status, Vec<f64>) {
        let mut v = vec![f64::NAN; n_values];
        // SAFETY: arrays of the stated lengths.
        let s = unsafe {
            (self.api.fmi3GetFloat64)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len())
        };
        (s, v)
    }

    /// Every variable's value, in the order of the FMI 2.0 scalars (value references 0..n):
    /// FMI 3.0 reads an array's elements through the array's value reference, its first.
    pub fn all(&self) -> Vec<f64> {
        let vrs: Vec<u32> = suspension_fmu::fmi3::variables(self.info)
            .iter()
            .map(|v| v.vr)
            .collect();
        let (s, v) = self.get_n(&vrs, self.info.variables.len());
        assert_eq!(s, OK3, "{:?}", self.logs.take());
        v
    }

    pub fn time(&self) -> f64 {
        let (s, v) = self.get(&[TIME_VR]);
        assert_eq!(s, OK3);
        v[0]
    }

    /// fmi3DoStep; (status, lastSuccessfulTime).
    pub fn step(&self, t: f64, h: f64) -> (Fmi3Status, f64) {
        let (mut e, mut term, mut early, mut last) = (true, true, true, f64::NAN);
        // SAFETY: a live instance, writable out pointers.
        let s = unsafe {
            (self.api.fmi3DoStep)(
                self.c, t, h, false, &mut e, &mut term, &mut early, &mut last,
            )
        };
        if s == OK3 {
            assert!(!e && !term && !early);
        }
        (s, last)
    }

    pub fn set_time(&self, t: f64) -> Fmi3Status {
        // SAFETY: a live instance.
        unsafe { (self.api.fmi3SetTime)(self.c, t) }
    }

    pub fn set_states(&self, x: &[f64]) -> Fmi3Status {
        // SAFETY: an array of the stated length.
        unsafe { (self.api.fmi3SetContinuousStates)(self.c, x.as_ptr(), x.len()) }
    }

    pub fn states(&self, n: usize) -> (Fmi3Status, Vec<f64>) {
        let mut v = vec![f64::NAN; n];
        // SAFETY: an array of the stated length.
        let s = unsafe { (self.api.fmi3GetContinuousStates)(self.c, v.as_mut_ptr(), n) };
        (s, v)
    }

    pub fn derivatives(&self, n: usize) -> (Fmi3Status, Vec<f64>) {
        let mut v = vec![f64::NAN; n];
        // SAFETY: an array of the stated length.
        let s = unsafe { (self.api.fmi3GetContinuousStateDerivatives)(self.c, v.as_mut_ptr(), n) };
        (s, v)
    }

    /// fmi3GetDirectionalDerivative (`adjoint` false) or fmi3GetAdjointDerivative.
    pub fn derivative(
        &self,
        adjoint: bool,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
    ) -> (Fmi3Status, Vec<f64>) {
        let n = if adjoint {
            knowns.len()
        } else {
            unknowns.len()
        };
        let mut out = vec![f64::NAN; n];
        let f = if adjoint {
            self.api.fmi3GetAdjointDerivative
        } else {
            self.api.fmi3GetDirectionalDerivative
        };
        // SAFETY: arrays of the stated lengths.
        let s = unsafe {
            f(
                self.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                seed.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        (s, out)
    }

    /// The instance's state, serialized.
    pub fn serialize(&self) -> Vec<u8> {
        let mut s: *mut c_void = std::ptr::null_mut();
        // SAFETY: a live instance and writable pointers throughout.
        unsafe {
            assert_eq!((self.api.fmi3GetFMUState)(self.c, &mut s), OK3);
            let mut n = 0usize;
            assert_eq!(
                (self.api.fmi3SerializedFMUStateSize)(self.c, s, &mut n),
                OK3
            );
            let mut b = vec![0u8; n];
            assert_eq!(
                (self.api.fmi3SerializeFMUState)(self.c, s, b.as_mut_ptr(), n),
                OK3
            );
            assert_eq!((self.api.fmi3FreeFMUState)(self.c, &mut s), OK3);
            assert!(s.is_null());
            b
        }
    }

    /// Deserializes `bytes` and sets the state (the first refusal's status).
    pub fn restore(&self, bytes: &[u8]) -> Fmi3Status {
        let mut s: *mut c_void = std::ptr::null_mut();
        // SAFETY: a live instance and valid arrays and pointers.
        unsafe {
            let r = (self.api.fmi3DeserializeFMUState)(self.c, bytes.as_ptr(), bytes.len(), &mut s);
            if r != OK3 {
                return r;
            }
            let r = (self.api.fmi3SetFMUState)(self.c, s);
            assert_eq!((self.api.fmi3FreeFMUState)(self.c, &mut s), OK3);
            r
        }
    }

    /// The messages logged with fmi3Error.
    pub fn errors(&self) -> Vec<String> {
        self.logs
            .take()
            .into_iter()
            .filter(|l| l.0 == ERR3)
            .map(|l| l.2)
            .collect()
    }

    pub fn assert_error(&self, needle: &str) {
        let e = self.errors();
        assert!(
            e.iter().any(|m| m.contains(needle)),
            "no error containing {needle:?} in {e:?}"
        );
    }
}

impl Drop for Fmu3<'_> {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { (self.api.fmi3FreeInstance)(self.c) }
    }
}
