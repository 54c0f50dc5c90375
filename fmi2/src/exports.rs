//! The 34 fmi2 C functions. Each one taking a component is declared by [`fmi2_function!`] with
//! the states it may be called in (the Reference FMUs' pattern), converts pointers to slices,
//! runs inside `catch_unwind`, and never lets a panic or a NULL pointer cross the boundary.

use std::panic::{AssertUnwindSafe, catch_unwind};

use fmu_core::boundary::{self, c_str, null_arg, slice, too_many};

use libc::{c_char, c_int, size_t};

use super::instance::{Component, allowed};

use super::types::*;
use super::{Kind, Log, resource_path};
pub use fmu_core::boundary::{MAX_COUNT, quiet_panics};

/// Runs `f` on the instance behind `c` when its state is in `mask` (the shared boundary of
/// `fmu_core::boundary`: NULL, re-entry, the state check and panics handled there).
fn with(
    c: Fmi2Component,
    function: &str,
    mask: u32,
    f: impl FnOnce(&mut (dyn Component + 'static)) -> Fmi2Status,
) -> Fmi2Status {
    boundary::with::<dyn Component>(c, function, mask, f)
}

/// One fmi2 function taking a component: its C name, the arguments, the states it may be
/// called in (a mask of [`allowed`]) and its body, run by [`with`] (NULL component, re-entry,
/// state check and panics handled there). The generated export is `unsafe extern "C"`: its
/// contract is the FMI standard's (a component from fmi2Instantiate, arrays of the stated
/// length); every pointer is still checked for NULL before use.
macro_rules! fmi2_function {
    ($(#[$doc:meta])* fn $name:ident($c:ident: Fmi2Component $(, $arg:ident: $ty:ty)* $(,)?) [$mask:ident] |$comp:tt| $body:expr) => {
        $(#[$doc])*
        /// # Safety
        /// The component is NULL or from fmi2Instantiate and not freed; pointer arguments are
        /// NULL or valid for the sizes passed with them (FMI 2.0).
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name($c: Fmi2Component $(, $arg: $ty)*) -> Fmi2Status {
            with($c, stringify!($name), allowed::$mask, |$comp| $body)
        }
    };
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

fmi2_function! {
    fn fmi2SetDebugLogging(c: Fmi2Component, logging_on: Fmi2Boolean, n_categories: size_t, categories: *const Fmi2String) [ANY] |comp| {
        if let Some(s) = too_many(comp, "fmi2SetDebugLogging", "nCategories", n_categories) {
            return s;
        }
    // SAFETY: the master passes n_categories valid strings (or NULL with 0).
        let Some(cats) = (unsafe { slice(categories, n_categories) }) else {
            return null_arg(comp, "fmi2SetDebugLogging", "categories");
        };
    // SAFETY: each element is NULL or a NUL-terminated string.
        let names: Vec<String> = cats.iter().filter_map(|p| unsafe { c_str(*p) }).collect();
        comp.set_debug_logging(logging_on != 0, &names)
}
}

/// # Safety
/// The strings are NULL or NUL-terminated; `functions` is NULL or points to the master's
/// callbacks (FMI 2.0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: Fmi2String,
    fmu_type: Fmi2Type,
    fmu_guid: Fmi2String,
    fmu_resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-NULL `functions` points to the master's callback struct, valid during this
        // call; logger and environment are copied by value.
        let (logger, env) = unsafe { ((*functions).logger, (*functions).component_environment) };
        // SAFETY: the strings are NULL or NUL-terminated (FMI 2.0 section 2.1.5).
        let (name, guid, resources) = unsafe {
            (
                c_str(instance_name),
                c_str(fmu_guid),
                c_str(fmu_resource_location),
            )
        };
        let ctx =
            super::instance::ctx(logger, env, name.as_deref().unwrap_or("?"), logging_on != 0);
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            ctx.error("fmi2Instantiate: instanceName is NULL or empty");
            return std::ptr::null_mut();
        };
        if fmu_type != FMI2_CO_SIMULATION {
            ctx.error(&format!(
                "fmi2Instantiate: {name}: only co-simulation is supported (fmuType = {fmu_type})"
            ));
            return std::ptr::null_mut();
        }
        let Some(guid) = guid else {
            ctx.error("fmi2Instantiate: fmuGUID is NULL");
            return std::ptr::null_mut();
        };
        let Some(entry) = crate::registry().into_iter().find(|e| (e.guid)() == guid) else {
            ctx.error(&format!(
                "fmi2Instantiate: GUID {guid} does not match this FMU's modelDescription.xml"
            ));
            return std::ptr::null_mut();
        };
        if let Some(uri) = &resources {
            ctx.debug(&format!("resources at {:?}", resource_path(uri)));
        }
        ctx.event(&format!("instantiated {} as '{name}'", entry.identifier));
        boundary::into_raw::<dyn Component>(Box::new(ctx.clone()), (entry.create)(ctx, guid))
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` is NULL or from fmi2Instantiate and not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    // SAFETY: `c` is NULL or came from into_raw::<dyn Component> in the instantiate function
    // and is not yet freed (FMI contract).
    unsafe { boundary::free::<dyn Component>(c, "fmi2FreeInstance") }
}

fmi2_function! {
    fn fmi2SetupExperiment(c: Fmi2Component, _tolerance_defined: Fmi2Boolean, _tolerance: Fmi2Real, start_time: Fmi2Real, stop_time_defined: Fmi2Boolean, stop_time: Fmi2Real) [SETUP_EXPERIMENT] |comp| {
        comp.setup_experiment(start_time, (stop_time_defined != 0).then_some(stop_time))
}
}

fmi2_function! {
    fn fmi2EnterInitializationMode(c: Fmi2Component) [ENTER_INIT] |comp| {
        comp.enter_initialization()
}
}

fmi2_function! {
    fn fmi2ExitInitializationMode(c: Fmi2Component) [EXIT_INIT] |comp| {
        comp.exit_initialization()
}
}

fmi2_function! {
    fn fmi2Terminate(c: Fmi2Component) [TERMINATE] |comp| comp.terminate()
}

fmi2_function! {
    fn fmi2Reset(c: Fmi2Component) [ANY] |comp| comp.reset()
}

/// The argument names of fmi2Get*/fmi2Set*, for messages.
const VALUE_ARGS: boundary::ValueArgs = boundary::ValueArgs {
    count: "nvr",
    values_count: "nvr",
    arrays: "vr or value",
};

/// One fmi2 getter or setter: `vr`, `nvr` and `value` as the master passes them.
macro_rules! fmi2_values {
    ($mask:ident, $body:ident: $(fn $name:ident($kind:ident, $ptr:ty, $convert:expr);)+) => {$(
        fmi2_function! {
            fn $name(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: size_t, value: $ptr) [$mask] |comp| {
                // SAFETY: the master passes nvr value references and nvr values (FMI 2.0).
                unsafe { boundary::$body(comp, (stringify!($name), Kind::$kind), &VALUE_ARGS, (vr, nvr), (value, nvr), $convert) }
            }
        }
    )+};
}

/// Getters and setters of types this FMU has no variables of (Boolean, String).
macro_rules! fmi2_no_variables {
    ($mask:ident: $(fn $name:ident($ptr:ty);)+) => {$(
        fmi2_function! {
            fn $name(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: size_t, _value: $ptr) [$mask] |comp| {
                // SAFETY: the master passes nvr value references.
                unsafe { boundary::no_variables(comp, stringify!($name), vr, nvr) }
            }
        }
    )+};
}

fmi2_values! { GET, get_values:
    fn fmi2GetReal(Real, *mut Fmi2Real, |v| v);
    fn fmi2GetInteger(Integer, *mut Fmi2Integer, |v| v as c_int);
}

fmi2_values! { SET, set_values:
    fn fmi2SetReal(Real, *const Fmi2Real, |v| v);
    fn fmi2SetInteger(Integer, *const Fmi2Integer, |v| v as f64);
}

fmi2_no_variables! { GET:
    fn fmi2GetBoolean(*mut Fmi2Boolean);
    fn fmi2GetString(*mut Fmi2String);
}

fmi2_no_variables! { SET:
    fn fmi2SetBoolean(*const Fmi2Boolean);
    fn fmi2SetString(*const Fmi2String);
}

fmi2_function! {
    fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) [GET_STATE] |comp| {
        // SAFETY: the master passes NULL or a slot holding NULL or a state of this library.
        unsafe { boundary::get_state(comp, "fmi2GetFMUstate", "FMUstate", state) }
    }
}

fmi2_function! {
    fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) [SET_STATE] |comp| {
        // SAFETY: `state` is NULL or was returned by this library and not freed.
        unsafe { boundary::set_state(comp, "fmi2SetFMUstate", "FMUstate", state) }
    }
}

fmi2_function! {
    fn fmi2FreeFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) [ANY] |_| {
    // SAFETY: `state` is NULL or points to NULL or to a state this library created.
        unsafe { boundary::free_state(state) };
        FMI2_OK
}
}

fmi2_function! {
    fn fmi2SerializedFMUstateSize(c: Fmi2Component, state: Fmi2FmuState, size: *mut size_t) [SET_STATE] |comp| {
        // SAFETY: `state` as in SetFMUState; `size` is NULL or valid.
        unsafe { boundary::state_size(comp, "fmi2SerializedFMUstateSize", "FMUstate", state, size) }
    }
}

fmi2_function! {
    fn fmi2SerializeFMUstate(c: Fmi2Component, state: Fmi2FmuState, bytes: *mut Fmi2Byte, size: size_t) [SET_STATE] |comp| {
        // SAFETY: `state` as in SetFMUState; `bytes` has room for `size` bytes.
        unsafe { boundary::serialize_state(comp, "fmi2SerializeFMUstate", "FMUstate", state, bytes as *mut u8, size) }
    }
}

fmi2_function! {
    fn fmi2DeSerializeFMUstate(c: Fmi2Component, bytes: *const Fmi2Byte, size: size_t, state: *mut Fmi2FmuState) [SET_STATE] |comp| {
        // SAFETY: `bytes` holds `size` bytes; `state` as in GetFMUState.
        unsafe { boundary::deserialize_state(comp, "fmi2DeSerializeFMUstate", "FMUstate", bytes as *const u8, size, state) }
    }
}

fmi2_function! {
    fn fmi2GetDirectionalDerivative(c: Fmi2Component, _unknown: *const Fmi2ValueReference, _n_unknown: size_t, _known: *const Fmi2ValueReference, _n_known: size_t, _dv_known: *const Fmi2Real, _dv_unknown: *mut Fmi2Real) [ANY] |comp| {
        comp.unsupported("fmi2GetDirectionalDerivative")
}
}

fmi2_function! {
    fn fmi2SetRealInputDerivatives(c: Fmi2Component, _vr: *const Fmi2ValueReference, _nvr: size_t, _order: *const Fmi2Integer, _value: *const Fmi2Real) [ANY] |comp| {
        comp.unsupported("fmi2SetRealInputDerivatives")
}
}

fmi2_function! {
    fn fmi2GetRealOutputDerivatives(c: Fmi2Component, _vr: *const Fmi2ValueReference, _nvr: size_t, _order: *const Fmi2Integer, _value: *mut Fmi2Real) [ANY] |comp| {
        comp.unsupported("fmi2GetRealOutputDerivatives")
}
}

fmi2_function! {
    fn fmi2DoStep(c: Fmi2Component, current_communication_point: Fmi2Real, communication_step_size: Fmi2Real, _no_set_fmu_state_prior: Fmi2Boolean) [DO_STEP] |comp| {
        comp.do_step(current_communication_point, communication_step_size)
}
}

fmi2_function! {
    // doStep never returns fmi2Pending, so there is never a step to cancel.
    fn fmi2CancelStep(c: Fmi2Component) [NEVER] |comp| {
        comp.unsupported("fmi2CancelStep")
}
}

fmi2_function! {
    fn fmi2GetStatus(c: Fmi2Component, _kind: Fmi2StatusKind, _value: *mut Fmi2Status) [STATUS] |comp| {
        comp.unsupported("fmi2GetStatus")
}
}

fmi2_function! {
    fn fmi2GetRealStatus(c: Fmi2Component, kind: Fmi2StatusKind, value: *mut Fmi2Real) [STATUS] |comp| {
        if kind != FMI2_LAST_SUCCESSFUL_TIME {
            return comp.unsupported("fmi2GetRealStatus");
        }
        if value.is_null() {
            return null_arg(comp, "fmi2GetRealStatus", "value");
        }
        match comp.last_successful_time() {
            Ok(t) => {
                // SAFETY: non-NULL pointer to an fmi2Real.
                unsafe { *value = t };
                FMI2_OK
            }
            Err(s) => s,
        }
}
}

fmi2_function! {
    fn fmi2GetIntegerStatus(c: Fmi2Component, _kind: Fmi2StatusKind, _value: *mut Fmi2Integer) [STATUS] |comp| {
        comp.unsupported("fmi2GetIntegerStatus")
}
}

fmi2_function! {
    fn fmi2GetBooleanStatus(c: Fmi2Component, kind: Fmi2StatusKind, value: *mut Fmi2Boolean) [STATUS] |comp| {
        if kind != FMI2_TERMINATED {
            return comp.unsupported("fmi2GetBooleanStatus");
        }
        if value.is_null() {
            return null_arg(comp, "fmi2GetBooleanStatus", "value");
        }
        match comp.terminated() {
            Ok(t) => {
                // SAFETY: non-NULL pointer to an fmi2Boolean.
                unsafe { *value = t as Fmi2Boolean };
                FMI2_OK
            }
            Err(s) => s,
        }
}
}

fmi2_function! {
    fn fmi2GetStringStatus(c: Fmi2Component, _kind: Fmi2StatusKind, _value: *mut Fmi2String) [STATUS] |comp| {
        comp.unsupported("fmi2GetStringStatus")
}
}
