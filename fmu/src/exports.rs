//! The exported `extern "C"` FMI 2.0 functions (common, co-simulation and model exchange),
//! each checked at compile time against its type in [`fmi_types::functions`].
//!
//! Each one checks its pointers, catches any panic (none may cross the ABI), and hands over to
//! [`Instance`], which checks the state machine.
//!
//! # What an importer may pass
//!
//! The FMI 2.0 standard makes the importer responsible for its pointers: an array argument
//! points to `n` elements of its type (or is NULL when `n` is 0), a string is NUL-terminated,
//! an output pointer may be written, the callback functions are callable as declared. Those
//! are the preconditions of every `unsafe extern "C"` function here, and the only thing the
//! SAFETY comments rely on. Everything the FMU can check, it checks instead of trusting:
//!
//! - **Components and FMU states are handles, not pointers.** An `fmi2Component` is an index
//!   into a table of instance slots plus the slot's generation; an `fmi2FMUstate` is a key of
//!   the state registry. Nothing the importer passes as either is ever dereferenced, so NULL,
//!   freed (double `fmi2FreeInstance`, a state used after `fmi2FreeFMUstate`), stale, forged or
//!   foreign values are refused with fmi2Error (or ignored by `fmi2FreeInstance`) without
//!   reading any memory that was freed or never ours. Slots are recycled, never freed, and a
//!   recycled slot has a new generation: an old handle never reaches the new instance.
//! - **`fmi2FreeInstance` frees the instance's outstanding FMU states** (those made by
//!   `fmi2GetFMUstate` or `fmi2DeSerializeFMUstate` on it and not freed).
//! - NULL arrays with a length, lengths above [`MAX_ARRAY`], misaligned arrays and NULL output
//!   pointers are refused before a slice is made.
//! - Two threads may use two instances at once; one instance is used by one thread at a time
//!   (FMI 2.0, section 2.1.2), which is what makes the `&mut Instance` of a call exclusive.

#![allow(non_snake_case)]
#![deny(unsafe_op_in_unsafe_fn)]

use crate::fmi2::*;
use crate::instance::{log_to, mask, Instance, Interface, LogCategory, Mode};
use std::ffi::{CStr, CString};
use std::os::raw::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{Mutex, MutexGuard};

/// A lock that a caught panic may have poisoned: the data it guards is always consistent
/// between statements, so the poison is ignored.
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// The instance table: `fmi2Component` handles, checked without dereferencing them.
pub(crate) mod handles {
    use super::lock;
    use crate::fmi2::Fmi2Component;
    use crate::instance::Instance;
    use std::cell::UnsafeCell;
    use std::sync::atomic::{AtomicPtr, AtomicU32, Ordering};
    use std::sync::Mutex;

    // The handle layout needs 64-bit pointers (the FMUs are built for linux64 only).
    const _: () = assert!(usize::BITS == 64, "component handles need 64-bit pointers");

    /// Slots per chunk.
    const CHUNK: usize = 64;
    /// Most chunks: 262,144 instances alive at once.
    const MAX_CHUNKS: usize = 4096;
    /// High 16 bits of every component handle ("SU").
    const TAG: u64 = 0x5355 << 48;
    /// The tag and the unused bits between the generation and the tag (0 in every handle).
    const TAG_MASK: u64 = !((1 << (INDEX_BITS + 24)) - 1);
    /// Exactly the bits of a slot index: a decoded index is always inside the table, so the
    /// lookup needs no bound check.
    const INDEX_BITS: u32 = 18;
    const _: () = assert!(CHUNK * MAX_CHUNKS == 1 << INDEX_BITS);
    const INDEX_MASK: u64 = (1 << INDEX_BITS) - 1;
    const GEN_MASK: u64 = (1 << 24) - 1;

    /// One instance's place. Never freed: a freed instance's slot is recycled with a new
    /// generation.
    pub struct Slot {
        /// Odd while an instance lives here; incremented at every instantiation and free.
        generation: AtomicU32,
        instance: UnsafeCell<Option<Instance>>,
    }

    // SAFETY: a slot's instance is written only by `insert` (while the slot is free, so no
    // handle reaches it) and `remove` (under the table lock, after the generation has made
    // every handle to it stale), and otherwise reached only through a live handle by the one
    // thread the importer calls that instance from (FMI 2.0 allows no concurrent calls on one
    // instance). `Instance` is `Send`.
    unsafe impl Sync for Slot {}

    static CHUNKS: [AtomicPtr<Slot>; MAX_CHUNKS] =
        [const { AtomicPtr::new(std::ptr::null_mut()) }; MAX_CHUNKS];

    struct Table {
        chunks: usize,
        free: Vec<u32>,
    }

    static TABLE: Mutex<Table> = Mutex::new(Table {
        chunks: 0,
        free: Vec::new(),
    });

    fn slot_at(index: usize) -> Option<&'static Slot> {
        let chunk = CHUNKS.get(index / CHUNK)?.load(Ordering::Acquire);
        if chunk.is_null() {
            return None;
        }
        // SAFETY: a published chunk is a leaked `[Slot; CHUNK]` (never freed) and
        // `index % CHUNK < CHUNK`.
        Some(unsafe { &*chunk.add(index % CHUNK) })
    }

    fn decode(c: Fmi2Component) -> Option<(usize, u64)> {
        let v = c as usize as u64;
        (v & TAG_MASK == TAG).then_some(((v & INDEX_MASK) as usize, (v >> INDEX_BITS) & GEN_MASK))
    }

    fn live(slot: &Slot, generation: u64) -> bool {
        let g = slot.generation.load(Ordering::Acquire);
        g & 1 == 1 && u64::from(g) & GEN_MASK == generation
    }

    /// Stores `instance` in a free slot and returns its handle (NULL if the table is full).
    pub fn insert(instance: Instance) -> Fmi2Component {
        let mut t = lock(&TABLE);
        let index = match t.free.pop() {
            Some(i) => i as usize,
            None => {
                if t.chunks == MAX_CHUNKS {
                    return std::ptr::null_mut();
                }
                let chunk: Box<[Slot]> = (0..CHUNK)
                    .map(|_| Slot {
                        generation: AtomicU32::new(0),
                        instance: UnsafeCell::new(None),
                    })
                    .collect();
                let base = t.chunks * CHUNK;
                CHUNKS[t.chunks].store(Box::leak(chunk).as_mut_ptr(), Ordering::Release);
                t.chunks += 1;
                t.free
                    .extend((base + 1..base + CHUNK).rev().map(|i| i as u32));
                base
            }
        };
        let slot = slot_at(index).expect("a slot of a published chunk");
        // SAFETY: the slot is free (even generation): no handle reaches it and only this
        // function, under the table lock, writes a free slot.
        unsafe { *slot.instance.get() = Some(instance) };
        let generation = slot.generation.load(Ordering::Relaxed).wrapping_add(1);
        slot.generation.store(generation, Ordering::Release);
        (TAG | (u64::from(generation) & GEN_MASK) << INDEX_BITS | index as u64) as usize
            as Fmi2Component
    }

    /// The live instance behind handle `c`, if it is one.
    ///
    /// # Safety
    ///
    /// The caller is the only thread using this instance until the reference is dropped
    /// (FMI 2.0: one thread per instance at a time) and does not free it meanwhile.
    pub unsafe fn get(c: Fmi2Component) -> Option<*mut Instance> {
        let (index, generation) = decode(c)?;
        let slot = slot_at(index)?;
        if !live(slot, generation) {
            return None;
        }
        // SAFETY: live slot, so it holds an instance; exclusive by the caller's contract.
        unsafe { (*slot.instance.get()).as_mut().map(|i| i as *mut Instance) }
    }

    /// Takes the instance out of handle `c`'s slot and frees the slot (None if `c` is not
    /// live). From here on `c` is refused everywhere.
    pub fn remove(c: Fmi2Component) -> Option<Instance> {
        let (index, generation) = decode(c)?;
        let slot = slot_at(index)?;
        let mut t = lock(&TABLE);
        let g = slot.generation.load(Ordering::Acquire);
        if !(g & 1 == 1 && u64::from(g) & GEN_MASK == generation) {
            return None;
        }
        slot.generation.store(g.wrapping_add(1), Ordering::Release);
        // SAFETY: the generation is even now, so no handle reaches the slot any more, and the
        // importer does not call the instance it is freeing from another thread (FMI 2.0).
        let instance = unsafe { (*slot.instance.get()).take() };
        t.free.push(index as u32);
        instance
    }
}

/// The FMU-state registry: `fmi2FMUstate` handles are keys, never pointers.
pub(crate) mod states {
    use super::lock;
    use crate::fmi2::{Fmi2Component, Fmi2FmuState};
    use std::collections::BTreeMap;
    use std::sync::atomic::{AtomicU64, Ordering};
    use std::sync::Mutex;

    /// High 16 bits of every state handle ("ST").
    const TAG: u64 = 0x5354 << 48;

    struct Saved {
        /// The component that made it: freed with it.
        owner: usize,
        bytes: Vec<u8>,
    }

    static NEXT: AtomicU64 = AtomicU64::new(1);
    static STATES: Mutex<BTreeMap<u64, Saved>> = Mutex::new(BTreeMap::new());

    fn key(s: Fmi2FmuState) -> u64 {
        s as usize as u64
    }

    fn unknown() -> String {
        "FMUstate is not a live state of this FMU (never made here, or already freed with \
         fmi2FreeFMUstate or with its instance)"
            .into()
    }

    /// A new state of `owner` holding `bytes`.
    pub fn insert(owner: Fmi2Component, bytes: Vec<u8>) -> Fmi2FmuState {
        let k = TAG | NEXT.fetch_add(1, Ordering::Relaxed);
        let saved = Saved {
            owner: owner as usize,
            bytes,
        };
        lock(&STATES).insert(k, saved);
        k as usize as Fmi2FmuState
    }

    /// Replaces the bytes of live state `s`.
    pub fn overwrite(s: Fmi2FmuState, bytes: Vec<u8>) -> Result<(), String> {
        let mut m = lock(&STATES);
        let saved = m.get_mut(&key(s)).ok_or_else(unknown)?;
        saved.bytes = bytes;
        Ok(())
    }

    /// `f` of the bytes of live state `s`.
    pub fn read<R>(s: Fmi2FmuState, f: impl FnOnce(&[u8]) -> R) -> Result<R, String> {
        let m = lock(&STATES);
        m.get(&key(s))
            .map(|saved| f(&saved.bytes))
            .ok_or_else(unknown)
    }

    /// Frees live state `s`.
    pub fn remove(s: Fmi2FmuState) -> Result<(), String> {
        lock(&STATES).remove(&key(s)).map(drop).ok_or_else(unknown)
    }

    /// Frees every state `owner` made and did not free.
    pub fn remove_owned_by(owner: Fmi2Component) {
        let owner = owner as usize;
        let gone: Vec<Saved> = {
            let mut m = lock(&STATES);
            let keys: Vec<u64> = m
                .iter()
                .filter(|(_, s)| s.owner == owner)
                .map(|(&k, _)| k)
                .collect();
            keys.into_iter().filter_map(|k| m.remove(&k)).collect()
        };
        drop(gone);
    }
}

pub(crate) fn guard<R>(on_panic: R, f: impl FnOnce() -> R) -> R {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(on_panic)
}

/// A copy of the C string at `p` (None for NULL).
///
/// # Safety
///
/// `p` is NULL or a NUL-terminated string (the importer's contract).
pub(crate) unsafe fn c_str(p: *const c_char) -> Option<String> {
    // SAFETY: non-NULL, and NUL-terminated by the caller's contract.
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

/// Runs `f` on the instance behind `c` with a panic guard: a panic becomes a logged fmi2Error.
/// A `c` that is not a live instance is fmi2Error (nothing to log to).
fn with(c: Fmi2Component, f: impl FnOnce(&mut Instance) -> Fmi2Status) -> Fmi2Status {
    with_version(c, false, f)
}

/// [`with`] for the instances of one FMI version: an instance made by the other version's
/// functions is refused like a handle that is not one (its state machine is the other's).
/// Inlined into each export (the handle lookup, guard and call are one function).
#[inline(always)]
pub(crate) fn with_version(
    c: Fmi2Component,
    fmi3: bool,
    f: impl FnOnce(&mut Instance) -> Fmi2Status,
) -> Fmi2Status {
    // SAFETY: this call is the only one on the instance until it returns (FMI 2.0 and 3.0: one
    // thread per instance at a time); nothing in `f` frees an instance.
    let Some(ptr) = (unsafe { handles::get(c) }) else {
        return Fmi2Status::Error;
    };
    // SAFETY: `ptr` is the live instance, exclusively ours for this call (see above).
    if unsafe { &*ptr }.is_fmi3() != fmi3 {
        return Fmi2Status::Error;
    }
    // SAFETY: `ptr` is the live instance, exclusively ours for this call (see above).
    match catch_unwind(AssertUnwindSafe(|| f(unsafe { &mut *ptr }))) {
        Ok(s) => s,
        Err(_) => guard(Fmi2Status::Error, || {
            // SAFETY: as above; the closure that panicked no longer holds its reference.
            unsafe { &*ptr }.error(
                if fmi3 { "fmi3" } else { "fmi2" },
                "internal error (caught panic); the instance may be inconsistent: restore a \
                 saved state, fmi2Reset or free it",
            )
        }),
    }
}

/// Longest array an importer may pass: far above any real call, far below the
/// `isize::MAX` bytes `from_raw_parts` requires (a nonsense `nvr` such as `(size_t)-1` is
/// refused instead of being undefined behaviour).
pub const MAX_ARRAY: usize = 1 << 24;

pub(crate) fn check_array<T>(p: *const T, n: usize) -> Result<bool, String> {
    if n > MAX_ARRAY {
        Err(format!("array length {n} is not plausible"))
    } else if n == 0 {
        Ok(false)
    } else if p.is_null() {
        Err("NULL array pointer".into())
    } else if !p.is_aligned() {
        Err("misaligned array pointer".into())
    } else {
        Ok(true)
    }
}

/// Builds a slice from a C array, checking NULL (an empty array may be NULL), the length and
/// the alignment.
///
/// # Safety
///
/// A non-NULL `p` points to `n` initialised elements that stay valid and unchanged for `'a`.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize) -> Result<&'a [T], String> {
    if !check_array(p, n)? {
        return Ok(&[]);
    }
    // SAFETY: non-NULL, aligned, `n` elements by the caller's contract; n ≤ MAX_ARRAY keeps
    // the size within isize::MAX for the element types used here (≤ 8 bytes).
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// [`slice`] for an output array.
///
/// # Safety
///
/// A non-NULL `p` points to `n` writable elements not aliased elsewhere for `'a`.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Result<&'a mut [T], String> {
    if !check_array(p, n)? {
        return Ok(&mut []);
    }
    // SAFETY: as in `slice`, and writable and unaliased by the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// The single value an output pointer designates, checked for NULL and alignment.
///
/// # Safety
///
/// A non-NULL `p` may be written for `'a`.
#[inline]
pub(crate) unsafe fn out<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, String> {
    if p.is_null() || !p.is_aligned() {
        return Err(refused_out(p.is_null(), what));
    }
    // SAFETY: non-NULL, aligned, writable by the caller's contract.
    Ok(unsafe { &mut *p })
}

/// `fmi2CompletedIntegratorStep` and `fmi3CompletedIntegratorStep`: the model never asks for an
/// event or to terminate after an integrator step: writes `no` (the version's false) to both
/// flags, each checked as [`out`] checks it.
///
/// # Safety
///
/// Each pointer is NULL or writable.
pub(crate) unsafe fn no_step_event<B>(
    enter_event_mode: *mut B,
    terminate_simulation: *mut B,
    no: fn() -> B,
) -> Result<(), String> {
    // SAFETY: writable by the caller's contract.
    let (e, t) = unsafe {
        (
            out(enter_event_mode, "enterEventMode")?,
            out(terminate_simulation, "terminateSimulation")?,
        )
    };
    *e = no();
    *t = no();
    Ok(())
}

/// Why [`out`] refuses a pointer (out of the calls' hot path).
#[cold]
#[inline(never)]
fn refused_out(null: bool, what: &str) -> String {
    if null {
        format!("{what} pointer is NULL")
    } else {
        format!("{what} pointer is misaligned")
    }
}

/// `fmi2GetTypesPlatform`.
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate`: NULL (with the reason logged) for a wrong GUID, an empty name or an
/// fmuType that is neither fmi2ModelExchange nor fmi2CoSimulation; NULL, unlogged, for NULL
/// callbacks (there is no logger to log to).
///
/// # Safety
///
/// The strings are NULL or NUL-terminated; `functions` is NULL or points to the callbacks,
/// whose logger (if any) may be called with `componentEnvironment` until fmi2FreeInstance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: Fmi2String,
    fmu_type: Fmi2Type,
    fmu_guid: Fmi2String,
    _fmu_resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    guard(std::ptr::null_mut(), || {
        if functions.is_null() || !functions.is_aligned() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-NULL, aligned, pointing to the callbacks by the caller's contract.
        let f = unsafe { *functions };
        // SAFETY: NULL or NUL-terminated by the caller's contract.
        let name = unsafe { c_str(instance_name) }.unwrap_or_default();
        let c_name = CString::new(name.clone()).unwrap_or_default();
        let fail = |msg: &str| {
            log_to(
                f.logger,
                f.component_environment,
                &c_name,
                Fmi2Status::Error,
                "logStatusError",
                &format!("fmi2Instantiate: {msg}"),
            );
            std::ptr::null_mut()
        };
        if name.is_empty() {
            return fail("the instance name is NULL or empty");
        }
        let interface = match fmu_type {
            FMI2_CO_SIMULATION => Interface::CoSimulation,
            FMI2_MODEL_EXCHANGE => Interface::ModelExchange,
            _ => {
                return fail(&format!(
                    "fmuType {fmu_type} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
                ))
            }
        };
        // SAFETY: NULL or NUL-terminated by the caller's contract.
        let Some(guid) = (unsafe { c_str(fmu_guid) }) else {
            return fail("fmuGUID is NULL");
        };
        let Some(model) = crate::model::model_for_guid(&guid) else {
            return fail(&format!(
                "GUID {guid} is not {} (ChangingStiffnessQuarterCar), {} (ChangingStiffnessShock), \
                 {} (PassiveQuarterCar) nor {} (SemiActiveController)",
                crate::guids().0,
                crate::guids().1,
                crate::guids().2,
                crate::guids().3
            ));
        };
        if interface == Interface::ModelExchange && model.info().co_simulation_only {
            return fail(&format!(
                "{} is Co-Simulation only (a sampled controller has no Model Exchange form)",
                model.info().identifier
            ));
        }
        let inst = Instance::new(
            &name,
            interface,
            model,
            f.logger,
            f.component_environment,
            logging_on != 0,
        );
        inst.log(
            Fmi2Status::Ok,
            LogCategory::Events,
            &format!("instantiated {}", inst.info().identifier),
        );
        let c = handles::insert(inst);
        if c.is_null() {
            return fail("too many instances alive in this process");
        }
        c
    })
}

/// `fmi2FreeInstance`: frees the instance and every FMU state it made that is still
/// outstanding. NULL, an already freed or a foreign component is ignored.
///
/// # Safety
///
/// None beyond the module's: `c` is never dereferenced.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    free_instance(c, false)
}

/// Frees the live instance behind `c` if it was made by the functions of that FMI version
/// (`fmi3`), with its outstanding FMU states; anything else is ignored.
pub(crate) fn free_instance(c: Fmi2Component, fmi3: bool) {
    guard((), || {
        // SAFETY: the importer is not using this instance from another thread while freeing
        // it (FMI 2.0 and 3.0), and the reference ends before the removal.
        let ours = unsafe { handles::get(c) }.is_some_and(|p| unsafe { &*p }.is_fmi3() == fmi3);
        if !ours {
            return;
        }
        if let Some(inst) = handles::remove(c) {
            states::remove_owned_by(c);
            drop(inst);
        }
    })
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
///
/// `categories` is NULL or `n_categories` NULL-or-NUL-terminated strings.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n_categories: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2SetDebugLogging", mask::SET_DEBUG_LOGGING, |inst| {
            // SAFETY: `n_categories` strings by the caller's contract.
            let cats = unsafe { slice(categories, n_categories) }?;
            let mut names = Vec::new();
            for &p in cats {
                // SAFETY: NULL or NUL-terminated by the caller's contract.
                names.push(unsafe { c_str(p) }.ok_or("NULL category name")?);
            }
            inst.set_debug_logging(logging_on != 0, &names)
        })
    })
}

/// `fmi2SetupExperiment`.
///
/// # Safety
///
/// None beyond the module's (no pointer arguments besides the handle).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: Fmi2Real,
    start_time: Fmi2Real,
    stop_time_defined: Fmi2Boolean,
    stop_time: Fmi2Real,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2SetupExperiment", mask::SETUP_EXPERIMENT, |inst| {
            inst.setup_experiment(start_time, (stop_time_defined != 0).then_some(stop_time))
        })
    })
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    with(c, |inst| {
        inst.call(
            "fmi2EnterInitializationMode",
            mask::ENTER_INITIALIZATION_MODE,
            |i| i.enter_initialization_mode(),
        )
    })
}

/// `fmi2ExitInitializationMode`.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    with(c, |inst| {
        inst.call(
            "fmi2ExitInitializationMode",
            mask::EXIT_INITIALIZATION_MODE,
            |i| i.exit_initialization_mode(),
        )
    })
}

/// `fmi2Terminate`.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2Terminate", mask::TERMINATE, |i| i.terminate())
    })
}

/// `fmi2Reset`.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    with(c, |inst| inst.call("fmi2Reset", mask::RESET, |i| i.reset()))
}

/// `fmi2GetReal`.
///
/// # Safety
///
/// `vr` and `value` are NULL or arrays of `nvr` elements (`value` writable).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2GetReal", mask::GET, |inst| {
            // SAFETY: arrays of `nvr` elements by the caller's contract.
            let vrs = unsafe { slice(vr, nvr) }?;
            // SAFETY: as above, writable.
            let out = unsafe { slice_mut(value, nvr) }?;
            inst.get_real(vrs, out)
        })
    })
}

/// `fmi2SetReal`.
///
/// # Safety
///
/// `vr` and `value` are NULL or arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Real,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2SetReal", mask::SET, |inst| {
            // SAFETY: arrays of `nvr` elements by the caller's contract.
            let vrs = unsafe { slice(vr, nvr) }?;
            // SAFETY: as above.
            let vals = unsafe { slice(value, nvr) }?;
            inst.set_real(vrs, vals)
        })
    })
}

/// The models have no Boolean or String variables: any value reference is unknown.
/// The value array is only checked (NULL, length), never read or written.
///
/// # Safety
///
/// `vr` is NULL or an array of `nvr` value references.
unsafe fn no_variables<T>(
    c: Fmi2Component,
    function: &str,
    mask: u32,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const T,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call(function, mask, |_| {
            // SAFETY: an array of `nvr` elements by the caller's contract.
            let vrs = unsafe { slice(vr, nvr) }?;
            check_array(value, nvr)?;
            match vrs.first() {
                None => Ok(()),
                Some(v) => Err(format!(
                    "unknown value reference {v}: the model has no variable of this type"
                )),
            }
        })
    })
}

/// `fmi2GetInteger`: the Integer variables (the controller's `law`); any other value reference is
/// refused.
///
/// # Safety
///
/// `vr` and `value` are NULL or arrays of `nvr` elements (`value` writable).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Integer,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2GetInteger", mask::GET, |inst| {
            // SAFETY: arrays of `nvr` elements by the caller's contract.
            let vrs = unsafe { slice(vr, nvr) }?;
            // SAFETY: as above, writable.
            let out = unsafe { slice_mut(value, nvr) }?;
            inst.get_integer(vrs, out)
        })
    })
}

/// `fmi2GetBoolean`.
///
/// # Safety
///
/// `vr` is NULL or an array of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { no_variables(c, "fmi2GetBoolean", mask::GET, vr, nvr, value) }
}

/// `fmi2GetString`.
///
/// # Safety
///
/// `vr` is NULL or an array of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2String,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { no_variables(c, "fmi2GetString", mask::GET, vr, nvr, value) }
}

/// `fmi2SetInteger`: the Integer variables (the controller's `law`); any other value reference is
/// refused.
///
/// # Safety
///
/// `vr` and `value` are NULL or arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Integer,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2SetInteger", mask::SET, |inst| {
            // SAFETY: arrays of `nvr` elements by the caller's contract.
            let vrs = unsafe { slice(vr, nvr) }?;
            // SAFETY: as above.
            let vals = unsafe { slice(value, nvr) }?;
            inst.set_integer(vrs, vals)
        })
    })
}

/// `fmi2SetBoolean`.
///
/// # Safety
///
/// `vr` is NULL or an array of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Boolean,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { no_variables(c, "fmi2SetBoolean", mask::SET, vr, nvr, value) }
}

/// `fmi2SetString`.
///
/// # Safety
///
/// `vr` is NULL or an array of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2String,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { no_variables(c, "fmi2SetString", mask::SET, vr, nvr, value) }
}

/// The FMU-state functions' work, shared by the FMI 2.0 and FMI 3.0 exports (the handle and
/// pointer types are the same `*mut c_void`): each runs inside the instance's state-machine
/// check and returns the reason of a refusal.
pub(crate) mod fmu_state {
    use super::{out, slice, slice_mut, states};
    use crate::fmi2::{Fmi2Component, Fmi2FmuState};
    use crate::instance::{Instance, Logger};

    /// Get FMU state: a new state in `*state`, or overwrites `*state` if it is a live one.
    ///
    /// # Safety
    ///
    /// `state` is NULL or readable and writable.
    pub unsafe fn get(
        inst: &Instance,
        c: Fmi2Component,
        state: *mut Fmi2FmuState,
    ) -> Result<(), String> {
        // SAFETY: readable and writable by the caller's contract.
        let state = unsafe { out(state, "FMUstate") }?;
        let bytes = inst.serialize();
        if state.is_null() {
            *state = states::insert(c, bytes);
            Ok(())
        } else {
            states::overwrite(*state, bytes)
        }
    }

    /// Set FMU state: restores live state `state` (a foreign, forged or truncated one is
    /// refused by [`Instance::deserialize`] and changes nothing).
    pub fn set(inst: &mut Instance, state: Fmi2FmuState) -> Result<(), String> {
        if state.is_null() {
            return Err("FMUstate is NULL".into());
        }
        let bytes = states::read(state, <[u8]>::to_vec)?;
        inst.deserialize(&bytes)
    }

    /// Free FMU state: frees `*state` and sets it to NULL (NULL, or a NULL `*state`, is a
    /// no-op).
    ///
    /// # Safety
    ///
    /// `state` is NULL or readable and writable.
    pub unsafe fn free(state: *mut Fmi2FmuState) -> Result<(), String> {
        if state.is_null() {
            return Ok(());
        }
        // SAFETY: readable and writable by the caller's contract.
        let state = unsafe { out(state, "FMUstate") }?;
        if state.is_null() {
            return Ok(());
        }
        states::remove(*state)?;
        *state = std::ptr::null_mut();
        Ok(())
    }

    /// Serialized FMU state size.
    ///
    /// # Safety
    ///
    /// `size` is NULL or writable.
    pub unsafe fn size(state: Fmi2FmuState, size: *mut usize) -> Result<(), String> {
        let n = states::read(state, <[u8]>::len)?;
        // SAFETY: writable by the caller's contract.
        *unsafe { out(size, "size") }? = n;
        Ok(())
    }

    /// Serialize FMU state into `serialized` (`size` bytes, at least the state's).
    ///
    /// # Safety
    ///
    /// `serialized` is NULL or `size` writable bytes.
    pub unsafe fn serialize(
        state: Fmi2FmuState,
        serialized: *mut u8,
        size: usize,
    ) -> Result<(), String> {
        states::read(state, |bytes| {
            if size < bytes.len() {
                return Err(format!(
                    "buffer of {size} bytes is too small: the state needs {}",
                    bytes.len()
                ));
            }
            // SAFETY: `size` ≥ len writable bytes by the caller's contract.
            let dst = unsafe { slice_mut(serialized, bytes.len()) }?;
            dst.copy_from_slice(bytes);
            Ok(())
        })?
    }

    /// Deserialize FMU state: checks the bytes (length, magic, model and FMI version,
    /// checksum, the values' domain, consistency) by loading them into a scratch instance of
    /// the same model, interface and FMI version, then makes a state of them in `*state` (a
    /// new one, or overwriting a live `*state`).
    ///
    /// # Safety
    ///
    /// `serialized` is NULL or `size` readable bytes; `state` is NULL or readable and
    /// writable.
    pub unsafe fn deserialize(
        inst: &Instance,
        c: Fmi2Component,
        serialized: *const u8,
        size: usize,
        state: *mut Fmi2FmuState,
    ) -> Result<(), String> {
        // SAFETY: readable and writable by the caller's contract.
        let state = unsafe { out(state, "FMUstate") }?;
        // SAFETY: `size` readable bytes by the caller's contract.
        let bytes = unsafe { slice(serialized, size) }?.to_vec();
        let guid = crate::guid_of(inst.info());
        let model = crate::model::model_for_guid(&guid).ok_or("no model")?;
        let logger = if inst.is_fmi3() {
            Logger::Fmi3(None, std::ptr::null_mut())
        } else {
            Logger::Fmi2(None, std::ptr::null_mut())
        };
        let mut scratch = Instance::with_logger("scratch", inst.interface(), model, logger, false);
        scratch.deserialize(&bytes)?;
        if state.is_null() {
            *state = states::insert(c, bytes);
            Ok(())
        } else {
            states::overwrite(*state, bytes)
        }
    }
}

/// `fmi2GetFMUstate`: a new state, or overwrites `*state` if it is a live one.
///
/// # Safety
///
/// `state` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2GetFMUstate", mask::FMU_STATE, |inst| {
            // SAFETY: forwarded contract.
            unsafe { fmu_state::get(inst, c, state) }
        })
    })
}

/// `fmi2SetFMUstate`.
///
/// # Safety
///
/// None beyond the module's: `state` is a handle, never dereferenced.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2SetFMUstate", mask::FMU_STATE, |inst| {
            fmu_state::set(inst, state)
        })
    })
}

/// `fmi2FreeFMUstate`: frees `*state` and sets it to NULL (NULL is a no-op).
///
/// # Safety
///
/// `state` is NULL or readable and writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2FreeFMUstate", mask::FMU_STATE, |_| {
            // SAFETY: forwarded contract.
            unsafe { fmu_state::free(state) }
        })
    })
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
///
/// `size` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2SerializedFMUstateSize", mask::FMU_STATE, |_| {
            // SAFETY: forwarded contract.
            unsafe { fmu_state::size(state, size) }
        })
    })
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
///
/// `serialized` is NULL or `size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: Fmi2FmuState,
    serialized: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2SerializeFMUstate", mask::FMU_STATE, |_| {
            // SAFETY: forwarded contract.
            unsafe { fmu_state::serialize(state, serialized as *mut u8, size) }
        })
    })
}

/// `fmi2DeSerializeFMUstate`: checks the bytes (length, magic, model, checksum, the values'
/// domain, consistency) before making a state of them.
///
/// # Safety
///
/// `serialized` is NULL or `size` readable bytes; `state` is NULL or readable and writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    serialized: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2DeSerializeFMUstate", mask::FMU_STATE, |inst| {
            // SAFETY: forwarded contract.
            unsafe { fmu_state::deserialize(inst, c, serialized as *const u8, size, state) }
        })
    })
}

/// `fmi2GetDirectionalDerivative`: exact, from the model's linear model (see
/// [`Instance::get_directional_derivative`]).
///
/// # Safety
///
/// `unknown` and `dv_unknown` are NULL or arrays of `n_unknown` elements (`dv_unknown`
/// writable), `known` and `dv_known` NULL or arrays of `n_known`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    unknown: *const Fmi2ValueReference,
    n_unknown: usize,
    known: *const Fmi2ValueReference,
    n_known: usize,
    dv_known: *const Fmi2Real,
    dv_unknown: *mut Fmi2Real,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call(
            "fmi2GetDirectionalDerivative",
            mask::GET_DIRECTIONAL_DERIVATIVE,
            |inst| {
                // SAFETY: arrays of the stated lengths by the caller's contract.
                let (u, k, dk) = unsafe {
                    (
                        slice(unknown, n_unknown)?,
                        slice(known, n_known)?,
                        slice(dv_known, n_known)?,
                    )
                };
                // SAFETY: as above, writable and not aliasing the inputs.
                let du = unsafe { slice_mut(dv_unknown, n_unknown) }?;
                inst.get_directional_derivative(u, k, dk, du)
            },
        )
    })
}

/// `fmi2SetRealInputDerivatives` (order 1).
///
/// # Safety
///
/// `vr`, `order` and `value` are NULL or arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    order: *const Fmi2Integer,
    value: *const Fmi2Real,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call(
            "fmi2SetRealInputDerivatives",
            mask::SET_REAL_INPUT_DERIVATIVES,
            |inst| {
                // SAFETY: arrays of `nvr` elements by the caller's contract.
                let (vrs, orders, vals) =
                    unsafe { (slice(vr, nvr)?, slice(order, nvr)?, slice(value, nvr)?) };
                inst.set_real_input_derivatives(vrs, orders, vals)
            },
        )
    })
}

/// `fmi2GetRealOutputDerivatives`: not provided (maxOutputDerivativeOrder = 0).
///
/// # Safety
///
/// None: no pointer is read.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const Fmi2Integer,
    _value: *mut Fmi2Real,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call(
            "fmi2GetRealOutputDerivatives",
            mask::GET_REAL_OUTPUT_DERIVATIVES,
            |_| Err("not provided (maxOutputDerivativeOrder = 0)".into()),
        )
    })
}

/// `fmi2DoStep`.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    current_communication_point: Fmi2Real,
    communication_step_size: Fmi2Real,
    _no_set_fmu_state_prior_to_current_point: Fmi2Boolean,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call_with("fmi2DoStep", mask::DO_STEP, |inst| {
            inst.do_step(current_communication_point, communication_step_size)
        })
    })
}

/// `fmi2CancelStep`: steps are synchronous, so there is never one to cancel.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2CancelStep", mask::CANCEL_STEP, |_| Ok(()))
    })
}

/// One `fmi2Get*Status`: `answer` gives the value, or None for fmi2Discard.
///
/// # Safety
///
/// `value` is NULL or writable.
unsafe fn status_query<T>(
    c: Fmi2Component,
    function: &str,
    kind: Fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&Instance, Fmi2StatusKind) -> Option<T>,
) -> Fmi2Status {
    with(c, |inst| {
        let mut discard = false;
        let s = inst.call(function, mask::GET_STATUS, |inst| {
            // SAFETY: writable by the caller's contract.
            let value = unsafe { out(value, "value") }?;
            match answer(inst, kind) {
                Some(v) => *value = v,
                None => discard = true,
            }
            Ok(())
        });
        if discard {
            inst.log(
                Fmi2Status::Discard,
                LogCategory::Discard,
                &format!("{function}: status kind {kind} is not available (steps are synchronous)"),
            );
            Fmi2Status::Discard
        } else {
            s
        }
    })
}

/// `fmi2GetStatus`: no asynchronous step, so fmi2Discard.
///
/// # Safety
///
/// `value` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Status,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { status_query(c, "fmi2GetStatus", kind, value, |_, _| None) }
}

/// `fmi2GetRealStatus`: fmi2LastSuccessfulTime.
///
/// # Safety
///
/// `value` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        status_query(c, "fmi2GetRealStatus", kind, value, |i, k| {
            (k == FMI2_LAST_SUCCESSFUL_TIME).then(|| i.last_successful_time())
        })
    }
}

/// `fmi2GetIntegerStatus`: nothing available.
///
/// # Safety
///
/// `value` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Integer,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { status_query(c, "fmi2GetIntegerStatus", kind, value, |_, _| None) }
}

/// `fmi2GetBooleanStatus`: fmi2Terminated (always false: the FMU never asks to stop).
///
/// # Safety
///
/// `value` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        status_query(c, "fmi2GetBooleanStatus", kind, value, |_, k| {
            (k == FMI2_TERMINATED).then_some(FMI2_FALSE)
        })
    }
}

/// `fmi2GetStringStatus`: nothing available.
///
/// # Safety
///
/// `value` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2String,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { status_query(c, "fmi2GetStringStatus", kind, value, |_, _| None) }
}

// ---------------------------------------------------------------------------------------------
// Model Exchange.

/// `fmi2EnterEventMode`.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: Fmi2Component) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2EnterEventMode", mask::ENTER_EVENT_MODE, |i| {
            i.enter_mode(Mode::EventMode)
        })
    })
}

/// `fmi2NewDiscreteStates`: the model's event update (the slack tyre's contact switch); see
/// [`Instance::new_discrete_states`].
///
/// # Safety
///
/// `event_info` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(
    c: Fmi2Component,
    event_info: *mut Fmi2EventInfo,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2NewDiscreteStates", mask::NEW_DISCRETE_STATES, |inst| {
            // SAFETY: writable by the caller's contract.
            let info = unsafe { out(event_info, "fmi2EventInfo") }?;
            *info = inst.new_discrete_states()?;
            Ok(())
        })
    })
}

/// `fmi2EnterContinuousTimeMode`.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: Fmi2Component) -> Fmi2Status {
    with(c, |inst| {
        inst.call(
            "fmi2EnterContinuousTimeMode",
            mask::ENTER_CONTINUOUS_TIME_MODE,
            |i| i.enter_mode(Mode::ContinuousTimeMode),
        )
    })
}

/// `fmi2CompletedIntegratorStep`: never asks for an event or to terminate.
///
/// # Safety
///
/// `enter_event_mode` and `terminate_simulation` are NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: Fmi2Component,
    _no_set_fmu_state_prior_to_current_point: Fmi2Boolean,
    enter_event_mode: *mut Fmi2Boolean,
    terminate_simulation: *mut Fmi2Boolean,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call(
            "fmi2CompletedIntegratorStep",
            mask::COMPLETED_INTEGRATOR_STEP,
            // SAFETY: NULL or writable by the caller's contract.
            |_| unsafe { no_step_event(enter_event_mode, terminate_simulation, || FMI2_FALSE) },
        )
    })
}

/// `fmi2SetTime`.
///
/// # Safety
///
/// None beyond the module's.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: Fmi2Component, time: Fmi2Real) -> Fmi2Status {
    with(c, |inst| {
        inst.call("fmi2SetTime", mask::SET_TIME, |i| i.set_time(time))
    })
}

/// `fmi2SetContinuousStates`.
///
/// # Safety
///
/// `x` is NULL or an array of `nx` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: Fmi2Component,
    x: *const Fmi2Real,
    nx: usize,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call(
            "fmi2SetContinuousStates",
            mask::SET_CONTINUOUS_STATES,
            |inst| {
                // SAFETY: an array of `nx` elements by the caller's contract.
                let x = unsafe { slice(x, nx) }?;
                inst.set_continuous_states(x)
            },
        )
    })
}

/// One ME getter of `n` reals into `p`.
///
/// # Safety
///
/// `p` is NULL or `n` writable elements.
unsafe fn get_array(
    c: Fmi2Component,
    function: &str,
    mask: u32,
    p: *mut Fmi2Real,
    n: usize,
    f: impl FnOnce(&Instance, &mut [f64]) -> Result<(), String>,
) -> Fmi2Status {
    with(c, |inst| {
        inst.call(function, mask, |inst| {
            // SAFETY: `n` writable elements by the caller's contract.
            let v = unsafe { slice_mut(p, n) }?;
            f(inst, v)
        })
    })
}

/// `fmi2GetDerivatives`.
///
/// # Safety
///
/// `derivatives` is NULL or `nx` writable elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(
    c: Fmi2Component,
    derivatives: *mut Fmi2Real,
    nx: usize,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        get_array(
            c,
            "fmi2GetDerivatives",
            mask::GET_DERIVATIVES,
            derivatives,
            nx,
            |i, v| i.get_derivatives(v),
        )
    }
}

/// `fmi2GetEventIndicators`: the model's indicators (ni must be their number: 1 for the cars,
/// the slack tyre's margin, 0 for the others).
///
/// # Safety
///
/// `indicators` is NULL or `ni` writable elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: Fmi2Component,
    indicators: *mut Fmi2Real,
    ni: usize,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        get_array(
            c,
            "fmi2GetEventIndicators",
            mask::GET_CONTINUOUS_STATES,
            indicators,
            ni,
            |i, v| i.get_event_indicators(v),
        )
    }
}

/// `fmi2GetContinuousStates`.
///
/// # Safety
///
/// `x` is NULL or `nx` writable elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(
    c: Fmi2Component,
    x: *mut Fmi2Real,
    nx: usize,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        get_array(
            c,
            "fmi2GetContinuousStates",
            mask::GET_CONTINUOUS_STATES,
            x,
            nx,
            |i, v| i.get_continuous_states(v),
        )
    }
}

/// `fmi2GetNominalsOfContinuousStates`.
///
/// # Safety
///
/// `x_nominal` is NULL or `nx` writable elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: Fmi2Component,
    x_nominal: *mut Fmi2Real,
    nx: usize,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        get_array(
            c,
            "fmi2GetNominalsOfContinuousStates",
            mask::GET_NOMINALS,
            x_nominal,
            nx,
            |i, v| i.get_nominals(v),
        )
    }
}

/// Every export has its type in [`fmi_types::functions`] (the one the importers load it as):
/// a signature that drifts from the shared declaration does not compile.
macro_rules! check_signatures {
    ($($name:ident : $ty:ty),* $(,)?) => {
        $(const _: $ty = $name;)*
    };
}
fmi_types::with_fmi2_functions!(check_signatures);
