//! What the C boundary of every FMI version shares: the handle behind an instance pointer (one
//! call at a time, a re-entrant call refused), panics caught and logged, slices from C arrays
//! with their NULL and count checks, FMU state boxes and C strings. The adapters' exports are
//! thin functions over these; this module and the adapters' exports are the only unsafe code.

use std::any::Any;
use std::cell::UnsafeCell;
use std::ffi::CStr;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, Ordering};

use libc::{c_char, c_void, size_t};

use crate::instance::Calls;
use crate::{Kind, Log};

/// A status as both versions' C ABIs return it (their status enums are C ints with the same
/// codes for OK, Warning and Error).
pub type Status = libc::c_int;
pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const ERROR: Status = 3;

/// Largest element count accepted for any array argument (value references, categories, bytes
/// of a serialized state): nothing is allocated or sliced for more.
pub const MAX_COUNT: usize = 1 << 24;

/// The part of an adapter's instance the boundary needs.
pub trait Guarded: Send {
    /// Whether `function` may be called in the instance's state (`mask` of the adapter's
    /// states); logs and returns the error status when not.
    fn check(&mut self, function: &str, mask: u32) -> Result<(), Status>;
    /// Logs `function: msg`, moves the instance to its error state, returns the error status.
    fn fail(&mut self, function: &str, msg: &str) -> Status;
}

/// What an instance pointer points to. Only shared references to it are ever made: the
/// component is reached through the `UnsafeCell` by the one call that holds `busy`, so a call
/// re-entering from the master's logger is refused instead of aliasing the instance.
pub struct Handle<C: ?Sized> {
    busy: AtomicBool,
    /// A copy of the instance's logger, for refusing re-entrant calls.
    log: Box<dyn Log + Send>,
    component: UnsafeCell<Box<C>>,
}

thread_local! {
    /// Set while an FMI call runs on this thread.
    static IN_CALL: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Panics inside an FMI call are caught and reported through the logger; the default hook
/// would also print them on the host's stderr. Panics elsewhere in the host keep the hook they
/// had.
pub fn quiet_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !IN_CALL.with(|c| c.get()) {
                previous(info)
            }
        }))
    });
}

fn panic_text(p: Box<dyn Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// A new instance pointer owning `component` (freed by [`free`]).
pub fn into_raw<C: ?Sized>(log: Box<dyn Log + Send>, component: Box<C>) -> *mut c_void {
    quiet_panics();
    Box::into_raw(Box::new(Handle {
        busy: AtomicBool::new(false),
        log,
        component: UnsafeCell::new(component),
    })) as *mut c_void
}

/// Runs `f` on the instance behind `instance` when its state is in `mask`: NULL, a re-entrant
/// call or an illegal call sequence gives the error status, a panic the error status with a
/// log.
pub fn with<C: Guarded + ?Sized>(
    instance: *mut c_void,
    function: &str,
    mask: u32,
    f: impl FnOnce(&mut C) -> Status,
) -> Status {
    if instance.is_null() {
        return ERROR;
    }
    // SAFETY: a non-NULL instance was returned by the adapter's instantiate (into_raw of a
    // Handle<C>) and not yet freed (FMI contract); only shared references to the Handle exist.
    let handle = unsafe { &*(instance as *const Handle<C>) };
    if handle.busy.swap(true, Ordering::Acquire) {
        handle.log.error(&format!(
            "{function}: refused, called while another call on this instance is running (from the logger callback?)"
        ));
        return ERROR;
    }
    // SAFETY: `busy` was false and is now ours: no other reference to the component exists
    // until it is released below.
    let component = unsafe { &mut *handle.component.get() };
    IN_CALL.with(|c| c.set(true));
    let run = || match component.check(function, mask) {
        Ok(()) => f(component.as_mut()),
        Err(status) => status,
    };
    let status = match catch_unwind(AssertUnwindSafe(run)) {
        Ok(status) => status,
        Err(p) => {
            let msg = panic_text(p);
            catch_unwind(AssertUnwindSafe(|| {
                component.fail(function, &format!("internal error (panic): {msg}"))
            }))
            .unwrap_or(ERROR)
        }
    };
    IN_CALL.with(|c| c.set(false));
    handle.busy.store(false, Ordering::Release);
    status
}

/// Frees the instance behind `instance` (NULL: nothing); refused while a call runs on it.
///
/// # Safety
/// `instance` is NULL or from [`into_raw`] with the same `C`, and not yet freed.
pub unsafe fn free<C: ?Sized>(instance: *mut c_void, function: &str) {
    if instance.is_null() {
        return;
    }
    // SAFETY: guaranteed by the caller.
    let handle = unsafe { &*(instance as *const Handle<C>) };
    if handle.busy.swap(true, Ordering::Acquire) {
        handle.log.error(&format!(
            "{function}: refused, called while another call on this instance is running"
        ));
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `instance` came from Box::into_raw in into_raw and is freed once (FMI
        // contract); no other call is running on it (busy was false).
        drop(unsafe { Box::from_raw(instance as *mut Handle<C>) });
    }));
}

/// A slice from a C array; None when the pointer is NULL but n > 0, or n is above
/// [`MAX_COUNT`].
///
/// # Safety
/// `p` is NULL or points to `n` valid elements.
pub unsafe fn slice<'a, T>(p: *const T, n: size_t) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() || n > MAX_COUNT {
        None
    } else {
        // SAFETY: guaranteed by the caller.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// # Safety
/// `p` is NULL or points to `n` writable elements.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: size_t) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() || n > MAX_COUNT {
        None
    } else {
        // SAFETY: guaranteed by the caller.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// `what is NULL`, logged as the call's error.
pub fn null_arg<C: Guarded + ?Sized>(comp: &mut C, function: &str, what: &str) -> Status {
    comp.fail(function, &format!("{what} is NULL"))
}

/// Refuses an element count beyond [`MAX_COUNT`] before anything is sliced or allocated.
pub fn too_many<C: Guarded + ?Sized>(
    comp: &mut C,
    function: &str,
    what: &str,
    n: size_t,
) -> Option<Status> {
    (n > MAX_COUNT).then(|| {
        comp.fail(
            function,
            &format!("{what} = {n} exceeds the limit {MAX_COUNT}"),
        )
    })
}

/// What an FMU state pointer points to.
struct StateBox(Box<dyn Any + Send>);

/// Puts `snapshot` into the slot `*state`: a new state when it holds NULL, else the existing
/// one is overwritten in place (GetFMUState / DeserializeFMUState semantics of both versions).
///
/// # Safety
/// `state` is a valid pointer whose target is NULL or a state created by this function.
pub unsafe fn store_state(state: *mut *mut c_void, snapshot: Box<dyn Any + Send>) {
    // SAFETY: guaranteed by the caller.
    unsafe {
        if (*state).is_null() {
            *state = Box::into_raw(Box::new(StateBox(snapshot))) as *mut c_void;
        } else {
            (*((*state) as *mut StateBox)).0 = snapshot;
        }
    }
}

/// The state behind an FMU state pointer, or None for NULL.
///
/// # Safety
/// `state` is NULL or was created by [`store_state`] and not freed.
pub unsafe fn state_ref<'a>(state: *mut c_void) -> Option<&'a (dyn Any + Send)> {
    if state.is_null() {
        None
    } else {
        // SAFETY: guaranteed by the caller.
        Some(unsafe { &*(*(state as *const StateBox)).0 })
    }
}

/// Frees the state in the slot `*state` and sets it to NULL (NULL slot or state: nothing).
///
/// # Safety
/// `state` is NULL or points to NULL or to a state created by [`store_state`].
pub unsafe fn free_state(state: *mut *mut c_void) {
    // SAFETY: guaranteed by the caller.
    unsafe {
        if !state.is_null() && !(*state).is_null() {
            drop(Box::from_raw((*state) as *mut StateBox));
            *state = std::ptr::null_mut();
        }
    }
}

/// Reads a C string, or None for NULL.
///
/// # Safety
/// `p` is NULL or a valid NUL-terminated string.
pub unsafe fn c_str(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: guaranteed by the caller.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
}

/// An instance's FMU states, as both versions' state functions reach them.
pub trait FmuStates: Guarded {
    fn get_fmu_state(&mut self) -> Result<Box<dyn Any + Send>, Status>;
    fn set_fmu_state(&mut self, state: &(dyn Any + Send)) -> Status;
    fn serialize(&mut self, state: &(dyn Any + Send)) -> Result<Vec<u8>, Status>;
    fn deserialize(&mut self, bytes: &[u8]) -> Result<Box<dyn Any + Send>, Status>;
}

/// The body of GetFMUState: a new state in `*state`, or the one there overwritten. `word` is
/// the version's name for an FMU state in messages (`FMUstate`, `FMUState`).
///
/// # Safety
/// `state` is NULL or a valid slot holding NULL or a state of [`store_state`].
pub unsafe fn get_state<C: FmuStates + ?Sized>(
    comp: &mut C,
    function: &str,
    word: &str,
    state: *mut *mut c_void,
) -> Status {
    if state.is_null() {
        return null_arg(comp, function, word);
    }
    match comp.get_fmu_state() {
        Ok(snapshot) => {
            // SAFETY: checked non-NULL; the rest is guaranteed by the caller.
            unsafe { store_state(state, snapshot) };
            OK
        }
        Err(s) => s,
    }
}

/// The body of SetFMUState.
///
/// # Safety
/// `state` is NULL or a state of [`store_state`] not yet freed.
pub unsafe fn set_state<C: FmuStates + ?Sized>(
    comp: &mut C,
    function: &str,
    word: &str,
    state: *mut c_void,
) -> Status {
    // SAFETY: guaranteed by the caller.
    match unsafe { state_ref(state) } {
        Some(s) => comp.set_fmu_state(s),
        None => null_arg(comp, function, word),
    }
}

/// The body of SerializedFMUStateSize.
///
/// # Safety
/// `state` as in [`set_state`]; `size` is NULL or valid for a write.
pub unsafe fn state_size<C: FmuStates + ?Sized>(
    comp: &mut C,
    function: &str,
    word: &str,
    state: *mut c_void,
    size: *mut size_t,
) -> Status {
    // SAFETY: guaranteed by the caller.
    let Some(s) = (unsafe { state_ref(state) }) else {
        return null_arg(comp, function, word);
    };
    if size.is_null() {
        return null_arg(comp, function, "size");
    }
    match comp.serialize(s) {
        Ok(bytes) => {
            // SAFETY: checked non-NULL.
            unsafe { *size = bytes.len() };
            OK
        }
        Err(st) => st,
    }
}

/// The body of SerializeFMUState: the state's bytes into a buffer of `size` bytes.
///
/// # Safety
/// `state` as in [`set_state`]; `bytes` is NULL or has room for `size` bytes.
pub unsafe fn serialize_state<C: FmuStates + ?Sized>(
    comp: &mut C,
    function: &str,
    word: &str,
    state: *mut c_void,
    bytes: *mut u8,
    size: size_t,
) -> Status {
    // SAFETY: guaranteed by the caller.
    let Some(s) = (unsafe { state_ref(state) }) else {
        return null_arg(comp, function, word);
    };
    let data = match comp.serialize(s) {
        Ok(d) => d,
        Err(st) => return st,
    };
    if size < data.len() {
        return comp.fail(
            function,
            &format!("buffer of {size} bytes, {} needed", data.len()),
        );
    }
    // SAFETY: `bytes` has room for `size` >= data.len() bytes (guaranteed by the caller).
    let Some(out) = (unsafe { slice_mut(bytes, data.len()) }) else {
        return null_arg(comp, function, "serializedState");
    };
    out.copy_from_slice(&data);
    OK
}

/// The body of DeserializeFMUState: a state from `size` untrusted bytes into `*state`.
///
/// # Safety
/// `bytes` is NULL or holds `size` bytes; `state` as in [`get_state`].
pub unsafe fn deserialize_state<C: FmuStates + ?Sized>(
    comp: &mut C,
    function: &str,
    word: &str,
    bytes: *const u8,
    size: size_t,
    state: *mut *mut c_void,
) -> Status {
    if let Some(s) = too_many(comp, function, "size", size) {
        return s;
    }
    // SAFETY: guaranteed by the caller.
    let Some(data) = (unsafe { slice(bytes, size) }) else {
        return null_arg(comp, function, "serializedState");
    };
    if state.is_null() {
        return null_arg(comp, function, word);
    }
    match comp.deserialize(data) {
        Ok(snapshot) => {
            // SAFETY: checked non-NULL; the rest is guaranteed by the caller.
            unsafe { store_state(state, snapshot) };
            OK
        }
        Err(s) => s,
    }
}

/// The names a version gives the arguments of its get/set functions, for messages.
pub struct ValueArgs {
    /// The number of value references (`nvr`, `nValueReferences`).
    pub count: &'static str,
    /// The number of values, where the version passes it apart (`nValues`).
    pub values_count: &'static str,
    /// The two arrays (`vr or value`).
    pub arrays: &'static str,
}

/// The number of value references, refused above [`MAX_COUNT`] or when it is not the number of
/// values (every variable is a scalar).
fn value_counts<C: Calls + ?Sized>(
    comp: &mut C,
    function: &str,
    args: &ValueArgs,
    nvr: size_t,
    n_values: size_t,
) -> Option<Status> {
    if let Some(s) = too_many(comp, function, args.count, nvr) {
        return Some(s);
    }
    (n_values != nvr).then(|| {
        let msg = format!(
            "{} = {n_values} but {} = {nvr} (every variable is a scalar)",
            args.values_count, args.count
        );
        comp.fail(function, &msg)
    })
}

/// The body of a getter: `nvr` values of `kind` into `value`, each converted to the C type.
///
/// # Safety
/// `vr` is NULL or holds `nvr` value references; `value` is NULL or has room for `n_values`.
pub unsafe fn get_values<C: Calls + ?Sized, T: Copy>(
    comp: &mut C,
    (function, kind): (&str, Kind),
    args: &ValueArgs,
    (vr, nvr): (*const u32, size_t),
    (value, n_values): (*mut T, size_t),
    convert: fn(f64) -> T,
) -> Status {
    if let Some(s) = value_counts(comp, function, args, nvr, n_values) {
        return s;
    }
    // SAFETY: guaranteed by the caller (n_values == nvr, checked).
    let (Some(vrs), Some(out)) = (unsafe { slice(vr, nvr) }, unsafe { slice_mut(value, nvr) })
    else {
        return null_arg(comp, function, args.arrays);
    };
    // In chunks through a buffer on the stack: no allocation per call.
    let mut tmp = [0.0; CHUNK];
    for (vrs, out) in vrs.chunks(CHUNK).zip(out.chunks_mut(CHUNK)) {
        let tmp = &mut tmp[..vrs.len()];
        let status = comp.get(function, kind, vrs, tmp);
        if status != OK {
            return status;
        }
        for (o, v) in out.iter_mut().zip(tmp.iter()) {
            *o = convert(*v);
        }
    }
    OK
}

/// Values converted per chunk of a getter or setter call.
const CHUNK: usize = 32;

/// The body of a setter: `nvr` values of `kind` from `value`, each converted from the C type.
///
/// # Safety
/// `vr` is NULL or holds `nvr` value references; `value` is NULL or holds `n_values` values.
pub unsafe fn set_values<C: Calls + ?Sized, T: Copy>(
    comp: &mut C,
    (function, kind): (&str, Kind),
    args: &ValueArgs,
    (vr, nvr): (*const u32, size_t),
    (value, n_values): (*const T, size_t),
    convert: fn(T) -> f64,
) -> Status {
    if let Some(s) = value_counts(comp, function, args, nvr, n_values) {
        return s;
    }
    // SAFETY: guaranteed by the caller (n_values == nvr, checked).
    let (Some(vrs), Some(vals)) = (unsafe { slice(vr, nvr) }, unsafe { slice(value, nvr) }) else {
        return null_arg(comp, function, args.arrays);
    };
    let mut tmp = [0.0; CHUNK];
    for (vrs, vals) in vrs.chunks(CHUNK).zip(vals.chunks(CHUNK)) {
        let tmp = &mut tmp[..vrs.len()];
        for (t, v) in tmp.iter_mut().zip(vals) {
            *t = convert(*v);
        }
        let status = comp.set(function, kind, vrs, tmp);
        if status != OK {
            return status;
        }
    }
    OK
}

/// The body of a getter or setter of a type this FMU has no variables of: only an empty
/// request succeeds.
///
/// # Safety
/// `vr` is NULL or holds `nvr` value references.
pub unsafe fn no_variables<C: Guarded + ?Sized>(
    comp: &mut C,
    function: &str,
    vr: *const u32,
    nvr: size_t,
) -> Status {
    if nvr == 0 {
        return OK;
    }
    // SAFETY: guaranteed by the caller.
    let first = unsafe { slice(vr, nvr) }.and_then(|s| s.first().copied());
    comp.fail(
        function,
        &format!("unknown value reference {first:?}: this FMU has no variables of this type"),
    )
}
