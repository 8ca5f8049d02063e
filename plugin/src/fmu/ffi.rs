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

// The logger below stands in for a C variadic function; that is only sound where the calling
// convention makes it so.
#[cfg(not(all(target_os = "linux", target_arch = "x86_64")))]
compile_error!(
    "the FMU importer's logger relies on the x86-64 System V calling convention \
     (linux x86_64 only): see `ffi::Logger`"
);

/// The logger's type as the importer defines it: the five fixed arguments and the first four
/// integer-class variadic ones.
///
/// `fmi2CallbackLogger` is variadic in C (`..., fmi2String message, ...)`); Rust cannot define a
/// variadic function on stable, so the importer passes a fixed-argument one. On x86-64 System V
/// (the only target this module compiles for, see the `compile_error!` above) that is sound for
/// the arguments it reads: a variadic call passes its arguments exactly like a fixed-argument
/// call with the same types (integer-class ones in rdi, rsi, rdx, rcx, r8, r9, then in 8-byte
/// stack slots in order; doubles in xmm0-7, counted in al, which a fixed-argument callee
/// ignores), and the caller pops the stack. So `a0` is the first variadic integer-class
/// argument (r9) and `a1..a3` the next three (the first stack slots). Those the caller did not
/// pass read whatever is in the slot (registers or the caller's own frame, always mapped): the
/// values are only used where [`plan`] finds a conversion for them in the format, in order, and
/// it stops expanding at any conversion (such as a long double) that would change where the
/// following arguments are.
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

/// One piece of a printf format, as [`plan`] parses it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Piece {
    /// Text printed as it is (including `%%` as `%`).
    Text(String),
    /// `%s`: a C string from the next integer-class argument.
    Str,
    /// `%d`/`%i` (with `hh h l ll j z t` modifiers): a signed integer argument.
    Signed,
    /// `%u`/`%x`/`%X`/`%o`/`%p`: an unsigned integer argument.
    Unsigned,
    /// `%c`: a character from an integer argument.
    Char,
    /// A `*` width or precision: an `int` argument, consumed and ignored.
    Star,
    /// `%f`/`%e`/`%g`/`%a` (not `L`): a double, passed in a vector register, so it consumes no
    /// integer-class argument; printed as `?`.
    Float,
}

/// Most integer-class variadic arguments the logger receives (see [`Logger`]).
pub(crate) const MAX_ARGS: usize = 4;

/// Parses `fmt` into pieces, consuming one integer-class argument for each `%s`, `%d`, `%u`,
/// `%c`, `*`... in order. At the first conversion it cannot follow (unknown, `%n`, `%ls`,
/// `%Lf`, a long double that would sit among the stack arguments, or a fifth integer-class
/// argument), the rest of the format is kept verbatim as text, so no later argument is ever
/// read at the wrong position.
pub(crate) fn plan(fmt: &str) -> Vec<Piece> {
    let mut out = Vec::new();
    let mut text = String::new();
    let mut used = 0usize;
    let b = fmt.as_bytes();
    let mut i = 0;
    'outer: while i < b.len() {
        if b[i] != b'%' {
            let next = fmt[i..].find('%').map_or(fmt.len(), |k| i + k);
            text.push_str(&fmt[i..next]);
            i = next;
            continue;
        }
        let start = i;
        let mut j = i + 1;
        let mut pieces = Vec::new();
        // Flags.
        while j < b.len() && matches!(b[j], b'-' | b'+' | b' ' | b'#' | b'0' | b'\'') {
            j += 1;
        }
        // Width, then precision: digits or `*`.
        for first in [true, false] {
            if !first {
                if j < b.len() && b[j] == b'.' {
                    j += 1;
                } else {
                    break;
                }
            }
            if j < b.len() && b[j] == b'*' {
                pieces.push(Piece::Star);
                j += 1;
            } else {
                while j < b.len() && b[j].is_ascii_digit() {
                    j += 1;
                }
            }
        }
        // Length modifiers.
        let m0 = j;
        while j < b.len() && matches!(b[j], b'h' | b'l' | b'j' | b'z' | b't' | b'L' | b'q') {
            j += 1;
        }
        let modifier = &fmt[m0..j];
        let conv = b.get(j).copied();
        let piece = match (conv, modifier) {
            (Some(b'%'), "") if pieces.is_empty() => None,
            (Some(b's'), "") => Some(Piece::Str),
            (Some(b'c'), "") => Some(Piece::Char),
            (Some(b'd' | b'i'), "" | "hh" | "h" | "l" | "ll" | "j" | "z" | "t") => {
                Some(Piece::Signed)
            }
            (Some(b'u' | b'x' | b'X' | b'o'), "" | "hh" | "h" | "l" | "ll" | "j" | "z" | "t") => {
                Some(Piece::Unsigned)
            }
            (Some(b'p'), "") => Some(Piece::Unsigned),
            (Some(b'f' | b'F' | b'e' | b'E' | b'g' | b'G' | b'a' | b'A'), "" | "l") => {
                Some(Piece::Float)
            }
            _ => {
                // Unsupported: everything from here on is printed as it is.
                text.push_str(&fmt[start..]);
                break 'outer;
            }
        };
        let Some(piece) = piece else {
            text.push('%');
            i = j + 1;
            continue;
        };
        pieces.push(piece);
        let needs = pieces.iter().filter(|p| **p != Piece::Float).count();
        if used + needs > MAX_ARGS {
            text.push_str(&fmt[start..]);
            break;
        }
        used += needs;
        if !text.is_empty() {
            out.push(Piece::Text(std::mem::take(&mut text)));
        }
        out.extend(pieces);
        i = j + 1;
    }
    if !text.is_empty() {
        out.push(Piece::Text(text));
    }
    out
}

/// Expands a printf format with integer-class arguments following [`plan`]: `%s`, `%d`/`%i`,
/// `%u`/`%x`/`%o`/`%p`, `%c`, `*` and `%%`; floating-point conversions (passed in other
/// registers) print as `?`; width and precision are not applied.
///
/// # Safety
/// Every argument [`plan`] assigns to a `%s` must be a valid NUL-terminated string (or NULL).
unsafe fn format_message(fmt: &str, args: &[usize]) -> String {
    let mut out = String::new();
    let mut next = args.iter().copied();
    for piece in plan(fmt) {
        match piece {
            Piece::Text(t) => out.push_str(&t),
            Piece::Float => out.push('?'),
            Piece::Star => {
                next.next();
            }
            Piece::Str => match next.next() {
                Some(p) => out.push_str(&c_str(p as *const c_char)),
                None => out.push_str("%s"),
            },
            Piece::Signed => match next.next() {
                Some(v) => out.push_str(&(v as i64).to_string()),
                None => out.push('?'),
            },
            Piece::Unsigned => match next.next() {
                Some(v) => out.push_str(&v.to_string()),
                None => out.push('?'),
            },
            Piece::Char => match next.next() {
                Some(v) => out.push(char::from(v as u8)),
                None => out.push('?'),
            },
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
    use super::{format_message, plan, Piece};
    use std::ffi::CString;

    #[test]
    fn printf_subset() {
        let s = CString::new("c1").unwrap();
        let args = [s.as_ptr() as usize, (-3i64) as usize, 7];
        // SAFETY: the %s argument is a valid C string.
        let out = unsafe { format_message("%s = %d, %lu%% of %g", &args) };
        assert_eq!(out, "c1 = -3, 7% of ?");
    }

    fn t(s: &str) -> Piece {
        Piece::Text(s.into())
    }

    #[test]
    fn char_and_star_consume_an_argument() {
        use Piece::*;
        assert_eq!(plan("%c then %s"), [Char, t(" then "), Str]);
        assert_eq!(plan("%*d|%.*s"), [Star, Signed, t("|"), Star, Str]);
        assert_eq!(plan("%-*.*f %s"), [Star, Star, Float, t(" "), Str]);
        // Without consuming for `c`, the `%s` would take the character as a pointer.
        let s = CString::new("x").unwrap();
        let args = [b'A' as usize, s.as_ptr() as usize];
        // SAFETY: the plan puts the C string at the `%s`.
        assert_eq!(unsafe { format_message("%c=%s", &args) }, "A=x");
        let args = [5, s.as_ptr() as usize];
        // SAFETY: as above.
        assert_eq!(unsafe { format_message("[%*s]", &args) }, "[x]");
    }

    #[test]
    fn unsupported_conversions_stop_the_expansion() {
        use Piece::*;
        for (fmt, rest) in [
            ("%d %n %s", "%n %s"),
            ("%d %ls %s", "%ls %s"),
            ("%d %Lf %s", "%Lf %s"),
            ("%d %q %s", "%q %s"),
            ("%d %", "%"),
            ("%d %*% %s", "%*% %s"),
        ] {
            assert_eq!(plan(fmt), [Signed, t(&format!(" {rest}"))], "{fmt}");
        }
        // A fifth integer-class argument is never read.
        assert_eq!(
            plan("%d%d%d%d%s"),
            [Signed, Signed, Signed, Signed, t("%s")]
        );
        assert_eq!(plan("%*d%*d%s"), [Star, Signed, Star, Signed, t("%s")]);
        // Doubles do not use integer-class arguments.
        assert_eq!(plan("%g%d%d%d%d"), [Float, Signed, Signed, Signed, Signed]);
        assert_eq!(plan("100%% %%s"), [t("100% %s")]);
    }
}
