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

/// The logger's type as the importer defines it: the five fixed arguments and the first four
/// integer-class variadic ones (x86-64 System V passes them like fixed ones).
pub type Logger = extern "C" fn(
    *mut c_void,
    *const c_char,
    Status,
    *const c_char,
    *const c_char,
    usize,
    usize,
    usize,
    usize,
);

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

/// Expands a printf format with integer-class arguments: `%s`, `%d`/`%i`/`%u`/`%x` (with `l`,
/// `z` modifiers) and `%%`; floating-point conversions (passed in other registers) print as `?`.
///
/// # Safety
/// Every `%s` must have a valid NUL-terminated string (or NULL) in its argument.
unsafe fn format_message(fmt: &str, args: &[usize]) -> String {
    let mut out = String::new();
    let mut next = args.iter();
    let mut chars = fmt.chars().peekable();
    while let Some(c) = chars.next() {
        if c != '%' {
            out.push(c);
            continue;
        }
        // Skip flags, width, precision and length modifiers.
        let mut conv = None;
        for d in chars.by_ref() {
            if d.is_ascii_alphabetic() && !matches!(d, 'l' | 'z' | 'h' | 'j' | 't' | 'L')
                || d == '%'
            {
                conv = Some(d);
                break;
            }
        }
        match conv {
            Some('%') => out.push('%'),
            Some('s') => match next.next() {
                Some(&p) => out.push_str(&c_str(p as *const c_char)),
                None => out.push_str("%s"),
            },
            Some('d' | 'i') => match next.next() {
                Some(&v) => out.push_str(&(v as i64).to_string()),
                None => out.push('?'),
            },
            Some('u' | 'x' | 'X' | 'p') => match next.next() {
                Some(&v) => out.push_str(&v.to_string()),
                None => out.push('?'),
            },
            _ => out.push('?'),
        }
    }
    out
}

/// The logger passed to the FMU. Never unwinds into C.
#[allow(clippy::too_many_arguments)]
pub extern "C" fn logger(
    env: *mut c_void,
    _instance: *const c_char,
    status: Status,
    category: *const c_char,
    message: *const c_char,
    a0: usize,
    a1: usize,
    a2: usize,
    a3: usize,
) {
    let _ = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: `env` is the LogSink the importer owns for the instance's whole life.
        let sink = unsafe { &*(env as *const LogSink) };
        // SAFETY: the FMU's format string tells which arguments it passed.
        let text = unsafe { format_message(&c_str(message), &[a0, a1, a2, a3]) };
        sink.push(format!(
            "[{}] {}: {}",
            status_name(status),
            c_str(category),
            text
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
    use super::format_message;
    use std::ffi::CString;

    #[test]
    fn printf_subset() {
        let s = CString::new("c1").unwrap();
        let args = [s.as_ptr() as usize, (-3i64) as usize, 7];
        // SAFETY: the %s argument is a valid C string.
        let out = unsafe { format_message("%s = %d, %lu%% of %g", &args) };
        assert_eq!(out, "c1 = -3, 7% of ?");
    }
}
