//! The FMI 2.0 C ABI: types, the callback functions the importer passes, and the table of
//! functions loaded from the FMU's shared library.

use crate::FmuError;
use libloading::Library;
use std::ffi::{c_char, c_int, c_void, CStr};
use std::path::Path;
use std::sync::Mutex;

/// `fmi2Component`.
pub type Component = *mut c_void;
/// `fmi2FMUstate`.
pub type FmuState = *mut c_void;
/// `fmi2Status`.
pub type Status = c_int;
/// `fmi2ValueReference`.
pub type ValueReference = u32;

/// fmi2OK.
pub const OK: Status = 0;
/// fmi2Warning.
pub const WARNING: Status = 1;
/// fmi2Error.
pub const ERROR: Status = 3;
/// fmi2Fatal.
pub const FATAL: Status = 4;

/// The name of an fmi2Status.
pub fn status_name(s: Status) -> &'static str {
    match s {
        0 => "fmi2OK",
        1 => "fmi2Warning",
        2 => "fmi2Discard",
        3 => "fmi2Error",
        4 => "fmi2Fatal",
        5 => "fmi2Pending",
        _ => "an unknown fmi2Status",
    }
}

/// `fmi2CallbackLogger`, variadic in C. The importer's is [`logger`], written in C
/// (`src/fmu/logger.c`, built by `build.rs` through the `cc` crate) so that it formats with the
/// platform's `vsnprintf` under any calling convention.
pub type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

extern "C" {
    /// The C logger (`src/fmu/logger.c`): formats the message, then calls
    /// [`suspension_rapier_log_text`].
    #[link_name = "suspension_rapier_logger"]
    pub fn logger(
        env: *mut c_void,
        instance: *const c_char,
        status: Status,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    /// Logger (variadic in C, see [`logger`]).
    pub logger: Logger,
    /// calloc.
    pub allocate_memory: extern "C" fn(usize, usize) -> *mut c_void,
    /// free.
    pub free_memory: extern "C" fn(*mut c_void),
    /// Asynchronous step callback (unused).
    pub step_finished: Option<extern "C" fn(*mut c_void, Status)>,
    /// The environment handed back to the logger: a [`LogSink`].
    pub component_environment: *mut c_void,
}

/// Where an instance's log messages go (the last few are kept for error reports).
#[derive(Debug, Default)]
pub struct LogSink {
    messages: Mutex<Vec<String>>,
}

impl LogSink {
    /// Most messages kept.
    const KEEP: usize = 16;

    fn push(&self, m: String) {
        if let Ok(mut v) = self.messages.lock() {
            if v.len() >= Self::KEEP {
                v.remove(0);
            }
            v.push(m);
        }
    }

    /// Takes the messages logged so far, joined.
    pub fn take(&self) -> String {
        self.messages
            .lock()
            .map(|mut v| std::mem::take(&mut *v).join("; "))
            .unwrap_or_default()
    }
}

fn c_str(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: the FMU passes NUL-terminated strings valid for the call.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// Called by the C logger with the formatted text: keeps it in the instance's [`LogSink`].
/// Never unwinds into C.
#[no_mangle]
pub extern "C" fn suspension_rapier_log_text(
    env: *mut c_void,
    status: Status,
    category: *const c_char,
    text: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: `env` is the LogSink the importer owns for the instance's whole life (the
        // C logger passes on the FMU's componentEnvironment, which the importer set to it).
        let sink = unsafe { &*(env as *const LogSink) };
        sink.push(format!(
            "[{}] {}: {}",
            status_name(status),
            c_str(category),
            c_str(text)
        ));
    });
}

extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// calloc for the FMU.
pub(crate) extern "C" fn allocate_memory(n: usize, size: usize) -> *mut c_void {
    // SAFETY: plain C allocation.
    unsafe { calloc(n, size) }
}

/// free for the FMU.
pub(crate) extern "C" fn free_memory(p: *mut c_void) {
    // SAFETY: `p` came from `allocate_memory` (or is NULL).
    unsafe { free(p) }
}

macro_rules! fmi2_functions {
    ($($field:ident : $sym:literal => fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        /// The fmi2 functions the importer calls, resolved from the library.
        #[allow(missing_docs)]
        pub struct Functions {
            $(pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
            _library: Library,
        }

        impl Functions {
            /// Loads `path` and resolves every function, naming the first one missing.
            pub fn load(path: &Path) -> Result<Self, FmuError> {
                // SAFETY: loading a shared library runs its initialisers; that is what
                // importing an FMU means.
                let library = unsafe { Library::new(path) }.map_err(|e| FmuError::LoadFailed {
                    path: path.to_path_buf(),
                    reason: e.to_string(),
                })?;
                $(
                    // SAFETY: the symbol's type is the one the FMI 2.0 standard gives it.
                    let $field = *unsafe {
                        library.get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(
                            concat!($sym, "\0").as_bytes(),
                        )
                    }
                    .map_err(|_| FmuError::MissingSymbol($sym.to_string()))?;
                )*
                Ok(Self { $($field,)* _library: library })
            }
        }
    };
}

fmi2_functions! {
    get_version: "fmi2GetVersion" => fn() -> *const c_char;
    instantiate: "fmi2Instantiate" => fn(*const c_char, c_int, *const c_char, *const c_char, *const CallbackFunctions, c_int, c_int) -> Component;
    free_instance: "fmi2FreeInstance" => fn(Component);
    setup_experiment: "fmi2SetupExperiment" => fn(Component, c_int, f64, f64, c_int, f64) -> Status;
    enter_initialization_mode: "fmi2EnterInitializationMode" => fn(Component) -> Status;
    exit_initialization_mode: "fmi2ExitInitializationMode" => fn(Component) -> Status;
    terminate: "fmi2Terminate" => fn(Component) -> Status;
    reset: "fmi2Reset" => fn(Component) -> Status;
    get_real: "fmi2GetReal" => fn(Component, *const ValueReference, usize, *mut f64) -> Status;
    set_real: "fmi2SetReal" => fn(Component, *const ValueReference, usize, *const f64) -> Status;
    get_fmu_state: "fmi2GetFMUstate" => fn(Component, *mut FmuState) -> Status;
    set_fmu_state: "fmi2SetFMUstate" => fn(Component, FmuState) -> Status;
    free_fmu_state: "fmi2FreeFMUstate" => fn(Component, *mut FmuState) -> Status;
    set_real_input_derivatives: "fmi2SetRealInputDerivatives" => fn(Component, *const ValueReference, usize, *const c_int, *const f64) -> Status;
    do_step: "fmi2DoStep" => fn(Component, f64, f64, c_int) -> Status;
}

#[cfg(test)]
mod tests {
    use super::{logger, LogSink};
    use std::ffi::{c_void, CString};

    /// The C logger formats with the platform's printf, floats and all, and files the text
    /// under the status and category.
    #[test]
    fn logger_formats_with_printf() {
        let sink = LogSink::default();
        let env = &sink as *const LogSink as *mut c_void;
        let (cat, fmt, name) = (
            CString::new("logStatusError").unwrap(),
            CString::new("%s = %d, %lu%% of %g (%5.2f) %c").unwrap(),
            CString::new("c1").unwrap(),
        );
        // SAFETY: the arguments match the format's conversions; `env` is a live LogSink.
        unsafe {
            logger(
                env,
                std::ptr::null(),
                3,
                cat.as_ptr(),
                fmt.as_ptr(),
                name.as_ptr(),
                -3i32,
                7u64,
                0.25f64,
                1.23456f64,
                b'A' as i32,
            );
            logger(env, std::ptr::null(), 0, cat.as_ptr(), std::ptr::null());
            logger(
                std::ptr::null_mut(),
                std::ptr::null(),
                0,
                cat.as_ptr(),
                fmt.as_ptr(),
            );
        }
        assert_eq!(
            sink.take(),
            "[fmi2Error] logStatusError: c1 = -3, 7% of 0.25 ( 1.23) A; [fmi2OK] logStatusError: "
        );
    }

    /// A message longer than the C buffer is cut, not overrun.
    #[test]
    fn long_messages_are_cut() {
        let sink = LogSink::default();
        let env = &sink as *const LogSink as *mut c_void;
        let long = CString::new("y".repeat(10_000)).unwrap();
        let (cat, fmt) = (CString::new("c").unwrap(), CString::new("%s").unwrap());
        // SAFETY: one %s, one C string.
        unsafe {
            logger(
                env,
                std::ptr::null(),
                1,
                cat.as_ptr(),
                fmt.as_ptr(),
                long.as_ptr(),
            )
        };
        let text = sink.take();
        assert!(text.starts_with("[fmi2Warning] c: yyy"));
        assert_eq!(text.len(), "[fmi2Warning] c: ".len() + 2047);
    }
}
