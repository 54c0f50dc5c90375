//! The fmi3 C functions (every one of fmi3Functions.h, so any importer binds them all). Each
//! one taking an instance is declared by [`fmi3_function!`] with the states it may be called
//! in, converts pointers to slices, runs inside `catch_unwind`, and never lets a panic or a
//! NULL pointer cross the boundary. Model Exchange, Scheduled Execution, clocks and
//! derivatives are not provided: those calls log why and return fmi3Error.

use std::panic::{AssertUnwindSafe, catch_unwind};

use fmu_core::boundary::{self, c_str, null_arg, slice, slice_mut, too_many};

use libc::{c_char, size_t};

use super::instance::{Component, Ctx, Options, allowed};

use super::types::*;
use super::{Kind, Log};
pub use fmu_core::boundary::{MAX_COUNT, quiet_panics};

/// Runs `f` on the instance behind `c` when its state is in `mask` (the shared boundary of
/// `fmu_core::boundary`: NULL, re-entry, the state check and panics handled there).
fn with(
    c: Fmi3Instance,
    function: &str,
    mask: u32,
    f: impl FnOnce(&mut (dyn Component + 'static)) -> Fmi3Status,
) -> Fmi3Status {
    boundary::with::<dyn Component>(c, function, mask, f)
}

/// One fmi3 function taking an instance: its C name, the arguments, the states it may be
/// called in (a mask of [`allowed`]) and its body, run by [`with`]. The generated export is
/// `unsafe extern "C"`: its contract is the FMI standard's (an instance from
/// fmi3InstantiateCoSimulation, arrays of the stated length); every pointer is still checked
/// for NULL before use.
macro_rules! fmi3_function {
    ($(#[$doc:meta])* fn $name:ident($c:ident: Fmi3Instance $(, $arg:ident: $ty:ty)* $(,)?) [$mask:ident] |$comp:tt| $body:expr) => {
        $(#[$doc])*
        /// # Safety
        /// The instance is NULL or from fmi3InstantiateCoSimulation and not freed; pointer
        /// arguments are NULL or valid for the sizes passed with them (FMI 3.0).
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name($c: Fmi3Instance $(, $arg: $ty)*) -> Fmi3Status {
            with($c, stringify!($name), allowed::$mask, |$comp| $body)
        }
    };
}

/// fmi3 functions this FMU does not provide: each logs that and returns fmi3Error.
macro_rules! fmi3_unsupported {
    ($(fn $name:ident($($arg:ident: $ty:ty),* $(,)?);)+) => {$(
        fmi3_function! {
            fn $name(c: Fmi3Instance $(, $arg: $ty)*) [ANY] |comp| comp.unsupported(stringify!($name))
        }
    )+};
}

/// Getters and setters of variable types this FMU has none of: only empty requests succeed.
macro_rules! fmi3_no_variables {
    ($mask:ident: $(fn $name:ident($($arg:ident: $ty:ty),* $(,)?);)+) => {$(
        fmi3_function! {
            fn $name(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t $(, $arg: $ty)*) [$mask] |comp| {
                // SAFETY: the master passes nvr value references.
                unsafe { boundary::no_variables(comp, stringify!($name), vr, nvr) }
            }
        }
    )+};
}

/// The getter and setter of a scalar type this FMU has no variables of.
macro_rules! fmi3_no_scalars {
    ($($get:ident, $set:ident: $ty:ty;)+) => {$(
        fmi3_no_variables! { GET: fn $get(_values: *mut $ty, _n: size_t); }
        fmi3_no_variables! { SET: fn $set(_values: *const $ty, _n: size_t); }
    )+};
}

/// Writes `value` through `p` when it is not NULL (optional out-arguments).
///
/// # Safety
/// `p` is NULL or valid for a write.
unsafe fn put<T>(p: *mut T, value: T) {
    if !p.is_null() {
        // SAFETY: guaranteed by the caller.
        unsafe { *p = value };
    }
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

fmi3_function! {
    fn fmi3SetDebugLogging(c: Fmi3Instance, logging_on: Fmi3Boolean, n_categories: size_t, categories: *const Fmi3String) [ANY] |comp| {
        if let Some(s) = too_many(comp, "fmi3SetDebugLogging", "nCategories", n_categories) {
            return s;
        }
        // SAFETY: the master passes n_categories valid strings (or NULL with 0).
        let Some(cats) = (unsafe { slice(categories, n_categories) }) else {
            return null_arg(comp, "fmi3SetDebugLogging", "categories");
        };
        // SAFETY: each element is NULL or a NUL-terminated string.
        let names: Vec<String> = cats.iter().filter_map(|p| unsafe { c_str(*p) }).collect();
        comp.set_debug_logging(logging_on, &names)
    }
}

/// Creates an instance of the registered model whose token is `token`; NULL (with a log) when
/// anything is missing or unknown.
fn instantiate(
    name: Option<String>,
    token: Option<String>,
    resources: Option<String>,
    ctx: Ctx,
    options: Options,
) -> Fmi3Instance {
    let Some(name) = name.filter(|n| !n.is_empty()) else {
        ctx.error("fmi3InstantiateCoSimulation: instanceName is NULL or empty");
        return std::ptr::null_mut();
    };
    let Some(token) = token else {
        ctx.error("fmi3InstantiateCoSimulation: instantiationToken is NULL");
        return std::ptr::null_mut();
    };
    let Some(entry) = crate::registry().into_iter().find(|e| (e.token)() == token) else {
        ctx.error(&format!(
            "fmi3InstantiateCoSimulation: instantiation token {token} does not match this FMU's modelDescription.xml"
        ));
        return std::ptr::null_mut();
    };
    if let Some(path) = &resources {
        ctx.debug(&format!("resources at {path:?}"));
    }
    ctx.event(&format!(
        "instantiated {} as '{name}' (eventModeUsed = {}, earlyReturnAllowed = {})",
        entry.identifier, options.event_mode_used, options.early_return_allowed
    ));
    boundary::into_raw::<dyn Component>(Box::new(ctx.clone()), (entry.create)(ctx, token, options))
}

/// # Safety
/// The strings are NULL or NUL-terminated; `required_intermediate` is NULL or holds `n_required`
/// value references (FMI 3.0).
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: Fmi3String,
    instantiation_token: Fmi3String,
    resource_path: Fmi3String,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    event_mode_used: Fmi3Boolean,
    early_return_allowed: Fmi3Boolean,
    _required_intermediate: *const Fmi3ValueReference,
    n_required: size_t,
    instance_environment: Fmi3InstanceEnvironment,
    log_message: Fmi3LogMessageCallback,
    _intermediate_update: Fmi3IntermediateUpdateCallback,
) -> Fmi3Instance {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the strings are NULL or NUL-terminated (FMI 3.0 section 2.3.1).
        let (name, token, resources) = unsafe {
            (
                c_str(instance_name),
                c_str(instantiation_token),
                c_str(resource_path),
            )
        };
        let ctx = super::instance::ctx(
            log_message,
            instance_environment,
            name.as_deref().unwrap_or("?"),
            logging_on,
        );
        if n_required > 0 {
            ctx.error(
                "fmi3InstantiateCoSimulation: this FMU provides no intermediate update (requiredIntermediateVariables must be empty)",
            );
            return std::ptr::null_mut();
        }
        let options = Options {
            event_mode_used,
            early_return_allowed,
        };
        instantiate(name, token, resources, ctx, options)
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// The instantiate functions of interface types this FMU does not provide: each has the
/// arguments every instantiate function starts with, then its own, and returns NULL with a log.
macro_rules! fmi3_refused_interface {
    ($($(#[$doc:meta])* fn $name:ident($($arg:ident: $ty:ty),* $(,)?);)+) => {$(
        $(#[$doc])*
        ///
        /// # Safety
        /// The strings are NULL or NUL-terminated.
        #[unsafe(no_mangle)]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn $name(
            instance_name: Fmi3String,
            _instantiation_token: Fmi3String,
            _resource_path: Fmi3String,
            _visible: Fmi3Boolean,
            logging_on: Fmi3Boolean,
            instance_environment: Fmi3InstanceEnvironment,
            log_message: Fmi3LogMessageCallback,
            $($arg: $ty),*
        ) -> Fmi3Instance {
            // SAFETY: NULL or NUL-terminated (the caller's guarantee).
            unsafe {
                co_simulation_only(
                    stringify!($name),
                    instance_name,
                    (instance_environment, log_message, logging_on),
                )
            }
        }
    )+};
}

fmi3_refused_interface! {
    /// Model Exchange is not provided: NULL, with a log.
    fn fmi3InstantiateModelExchange();
    /// Scheduled Execution is not provided: NULL, with a log.
    fn fmi3InstantiateScheduledExecution(
        _clock_update: Fmi3ClockUpdateCallback,
        _lock_preemption: Fmi3PreemptionCallback,
        _unlock_preemption: Fmi3PreemptionCallback,
    );
}

/// The refusal of an interface type this FMU does not provide: logged, NULL.
///
/// # Safety
/// `instance_name` is NULL or NUL-terminated.
unsafe fn co_simulation_only(
    function: &str,
    instance_name: Fmi3String,
    (environment, log_message, logging_on): (
        Fmi3InstanceEnvironment,
        Fmi3LogMessageCallback,
        Fmi3Boolean,
    ),
) -> Fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: NULL or NUL-terminated.
        let name = unsafe { c_str(instance_name) }.unwrap_or_default();
        super::instance::ctx(log_message, environment, &name, logging_on)
            .error(&format!("{function}: this FMU supports co-simulation only"));
    }));
    std::ptr::null_mut()
}

/// # Safety
/// `c` is NULL or from fmi3InstantiateCoSimulation and not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(c: Fmi3Instance) {
    // SAFETY: `c` is NULL or came from into_raw::<dyn Component> in the instantiate function
    // and is not yet freed (FMI contract).
    unsafe { boundary::free::<dyn Component>(c, "fmi3FreeInstance") }
}

fmi3_function! {
    fn fmi3EnterInitializationMode(c: Fmi3Instance, _tolerance_defined: Fmi3Boolean, _tolerance: Fmi3Float64, start_time: Fmi3Float64, stop_time_defined: Fmi3Boolean, stop_time: Fmi3Float64) [ENTER_INIT] |comp| {
        comp.enter_initialization(start_time, stop_time_defined.then_some(stop_time))
    }
}

fmi3_function! {
    fn fmi3ExitInitializationMode(c: Fmi3Instance) [EXIT_INIT] |comp| comp.exit_initialization()
}

fmi3_function! {
    fn fmi3EnterEventMode(c: Fmi3Instance) [ENTER_EVENT] |comp| comp.enter_event_mode()
}

fmi3_function! {
    fn fmi3EnterStepMode(c: Fmi3Instance) [ENTER_STEP] |comp| comp.enter_step_mode()
}

fmi3_function! {
    fn fmi3Terminate(c: Fmi3Instance) [TERMINATE] |comp| comp.terminate()
}

fmi3_function! {
    fn fmi3Reset(c: Fmi3Instance) [ANY] |comp| comp.reset()
}

fmi3_function! {
    fn fmi3UpdateDiscreteStates(c: Fmi3Instance, discrete_states_need_update: *mut Fmi3Boolean, terminate_simulation: *mut Fmi3Boolean, nominals_changed: *mut Fmi3Boolean, values_changed: *mut Fmi3Boolean, next_event_time_defined: *mut Fmi3Boolean, next_event_time: *mut Fmi3Float64) [UPDATE_DISCRETE] |comp| {
        match comp.update_discrete_states() {
            Ok(r) => {
                // SAFETY: each out-argument is NULL or points to the master's variable.
                unsafe {
                    put(discrete_states_need_update, r.discrete_states_need_update);
                    put(terminate_simulation, r.terminate_simulation);
                    put(nominals_changed, false);
                    put(values_changed, false);
                    put(next_event_time_defined, r.next_event_time.is_some());
                    put(next_event_time, r.next_event_time.unwrap_or(0.0));
                }
                FMI3_OK
            }
            Err(s) => s,
        }
    }
}

fmi3_function! {
    fn fmi3DoStep(c: Fmi3Instance, current_communication_point: Fmi3Float64, communication_step_size: Fmi3Float64, _no_set_fmu_state_prior: Fmi3Boolean, event_handling_needed: *mut Fmi3Boolean, terminate_simulation: *mut Fmi3Boolean, early_return: *mut Fmi3Boolean, last_successful_time: *mut Fmi3Float64) [DO_STEP] |comp| {
        if event_handling_needed.is_null() || terminate_simulation.is_null() || early_return.is_null() || last_successful_time.is_null() {
            return null_arg(comp, "fmi3DoStep", "an out-argument (eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime)");
        }
        match comp.do_step(current_communication_point, communication_step_size) {
            Ok(r) => {
                // SAFETY: checked non-NULL; they point to the master's variables.
                unsafe {
                    *event_handling_needed = r.event_handling_needed;
                    *terminate_simulation = r.terminate_simulation;
                    *early_return = r.early_return;
                    *last_successful_time = r.last_successful_time;
                }
                FMI3_OK
            }
            Err(s) => s,
        }
    }
}

/// The argument names of fmi3Get*/fmi3Set*, for messages.
const VALUE_ARGS: boundary::ValueArgs = boundary::ValueArgs {
    count: "nValueReferences",
    values_count: "nValues",
    arrays: "valueReferences or values",
};

/// One fmi3 getter or setter of scalars: the arrays and their counts as the master passes them.
macro_rules! fmi3_values {
    ($mask:ident, $body:ident: $(fn $name:ident($kind:ident, $ptr:ty, $convert:expr);)+) => {$(
        fmi3_function! {
            fn $name(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, values: $ptr, n_values: size_t) [$mask] |comp| {
                // SAFETY: the master passes nvr value references and n_values values (FMI 3.0).
                unsafe { boundary::$body(comp, (stringify!($name), Kind::$kind), &VALUE_ARGS, (vr, nvr), (values, n_values), $convert) }
            }
        }
    )+};
}

fmi3_values! { GET, get_values:
    fn fmi3GetFloat64(Real, *mut Fmi3Float64, |v| v);
    fn fmi3GetInt32(Integer, *mut Fmi3Int32, |v| v as i32);
}

fmi3_values! { SET, set_values:
    fn fmi3SetFloat64(Real, *const Fmi3Float64, |v| v);
    fn fmi3SetInt32(Integer, *const Fmi3Int32, |v| v as f64);
}

fmi3_no_scalars! {
    fmi3GetFloat32, fmi3SetFloat32: f32;
    fmi3GetInt8, fmi3SetInt8: i8;
    fmi3GetUInt8, fmi3SetUInt8: u8;
    fmi3GetInt16, fmi3SetInt16: i16;
    fmi3GetUInt16, fmi3SetUInt16: u16;
    fmi3GetUInt32, fmi3SetUInt32: u32;
    fmi3GetInt64, fmi3SetInt64: i64;
    fmi3GetUInt64, fmi3SetUInt64: u64;
    fmi3GetBoolean, fmi3SetBoolean: Fmi3Boolean;
    fmi3GetString, fmi3SetString: Fmi3String;
}

fmi3_no_variables! { GET:
    fn fmi3GetBinary(_sizes: *mut size_t, _values: *mut *const Fmi3Byte, _n: size_t);
}

fmi3_no_variables! { SET:
    fn fmi3SetBinary(_sizes: *const size_t, _values: *const *const Fmi3Byte, _n: size_t);
}

fmi3_no_variables! { ANY:
    fn fmi3GetClock(_values: *mut Fmi3Boolean);
    fn fmi3SetClock(_values: *const Fmi3Boolean);
    fn fmi3GetIntervalDecimal(_intervals: *mut f64, _qualifiers: *mut libc::c_int);
    fn fmi3GetIntervalFraction(_counters: *mut u64, _resolutions: *mut u64, _qualifiers: *mut libc::c_int);
    fn fmi3GetShiftDecimal(_shifts: *mut f64);
    fn fmi3GetShiftFraction(_counters: *mut u64, _resolutions: *mut u64);
    fn fmi3SetIntervalDecimal(_intervals: *const f64);
    fn fmi3SetIntervalFraction(_counters: *const u64, _resolutions: *const u64);
    fn fmi3SetShiftDecimal(_shifts: *const f64);
    fn fmi3SetShiftFraction(_counters: *const u64, _resolutions: *const u64);
}

fmi3_function! {
    fn fmi3GetNumberOfVariableDependencies(c: Fmi3Instance, vr: Fmi3ValueReference, n: *mut size_t) [ANY] |comp| {
        if n.is_null() {
            return null_arg(comp, "fmi3GetNumberOfVariableDependencies", "nDependencies");
        }
        match comp.dependencies("fmi3GetNumberOfVariableDependencies", vr) {
            Ok(deps) => {
                // SAFETY: checked non-NULL.
                unsafe { *n = deps.len() };
                FMI3_OK
            }
            Err(s) => s,
        }
    }
}

fmi3_function! {
    fn fmi3GetVariableDependencies(c: Fmi3Instance, dependent: Fmi3ValueReference, element_of_dependent: *mut size_t, independents: *mut Fmi3ValueReference, element_of_independents: *mut size_t, kinds: *mut Fmi3DependencyKind, n: size_t) [ANY] |comp| {
        const F: &str = "fmi3GetVariableDependencies";
        let deps = match comp.dependencies(F, dependent) {
            Ok(d) => d,
            Err(s) => return s,
        };
        if n != deps.len() {
            let msg = format!("nDependencies = {n}, the variable has {}", deps.len());
            return comp.fail(F, &msg);
        }
        // SAFETY: the master passes four arrays of n elements.
        let arrays = unsafe {
            (
                slice_mut(element_of_dependent, n),
                slice_mut(independents, n),
                slice_mut(element_of_independents, n),
                slice_mut(kinds, n),
            )
        };
        let (Some(e_dep), Some(ind), Some(e_ind), Some(k)) = arrays else {
            return null_arg(comp, F, "an output array");
        };
        for (i, d) in deps.iter().enumerate() {
            e_dep[i] = 0;
            ind[i] = *d;
            e_ind[i] = 0;
            k[i] = FMI3_DEPENDENT;
        }
        FMI3_OK
    }
}

fmi3_function! {
    fn fmi3GetFMUState(c: Fmi3Instance, state: *mut Fmi3FmuState) [GET_STATE] |comp| {
        // SAFETY: the master passes NULL or a slot holding NULL or a state of this library.
        unsafe { boundary::get_state(comp, "fmi3GetFMUState", "FMUState", state) }
    }
}

fmi3_function! {
    fn fmi3SetFMUState(c: Fmi3Instance, state: Fmi3FmuState) [SET_STATE] |comp| {
        // SAFETY: `state` is NULL or was returned by this library and not freed.
        unsafe { boundary::set_state(comp, "fmi3SetFMUState", "FMUState", state) }
    }
}

fmi3_function! {
    fn fmi3FreeFMUState(c: Fmi3Instance, state: *mut Fmi3FmuState) [ANY] |_| {
        // SAFETY: `state` is NULL or points to NULL or to a state this library created.
        unsafe { boundary::free_state(state) };
        FMI3_OK
    }
}

fmi3_function! {
    fn fmi3SerializedFMUStateSize(c: Fmi3Instance, state: Fmi3FmuState, size: *mut size_t) [SET_STATE] |comp| {
        // SAFETY: `state` as in SetFMUState; `size` is NULL or valid.
        unsafe { boundary::state_size(comp, "fmi3SerializedFMUStateSize", "FMUState", state, size) }
    }
}

fmi3_function! {
    fn fmi3SerializeFMUState(c: Fmi3Instance, state: Fmi3FmuState, bytes: *mut Fmi3Byte, size: size_t) [SET_STATE] |comp| {
        // SAFETY: `state` as in SetFMUState; `bytes` has room for `size` bytes.
        unsafe { boundary::serialize_state(comp, "fmi3SerializeFMUState", "FMUState", state, bytes, size) }
    }
}

fmi3_function! {
    fn fmi3DeserializeFMUState(c: Fmi3Instance, bytes: *const Fmi3Byte, size: size_t, state: *mut Fmi3FmuState) [SET_STATE] |comp| {
        // SAFETY: `bytes` holds `size` bytes; `state` as in GetFMUState.
        unsafe { boundary::deserialize_state(comp, "fmi3DeserializeFMUState", "FMUState", bytes, size, state) }
    }
}

fmi3_unsupported! {
    fn fmi3GetDirectionalDerivative(_unknowns: *const Fmi3ValueReference, _n_unknowns: size_t, _knowns: *const Fmi3ValueReference, _n_knowns: size_t, _seed: *const f64, _n_seed: size_t, _sensitivity: *mut f64, _n_sensitivity: size_t);
    fn fmi3GetAdjointDerivative(_unknowns: *const Fmi3ValueReference, _n_unknowns: size_t, _knowns: *const Fmi3ValueReference, _n_knowns: size_t, _seed: *const f64, _n_seed: size_t, _sensitivity: *mut f64, _n_sensitivity: size_t);
    fn fmi3EnterConfigurationMode();
    fn fmi3ExitConfigurationMode();
    fn fmi3EvaluateDiscreteStates();
    fn fmi3GetOutputDerivatives(_vr: *const Fmi3ValueReference, _nvr: size_t, _orders: *const Fmi3Int32, _values: *mut f64, _n_values: size_t);
    fn fmi3ActivateModelPartition(_clock: Fmi3ValueReference, _activation_time: f64);
    fn fmi3EnterContinuousTimeMode();
    fn fmi3CompletedIntegratorStep(_no_prior: Fmi3Boolean, _enter_event_mode: *mut Fmi3Boolean, _terminate: *mut Fmi3Boolean);
    fn fmi3SetTime(_time: f64);
    fn fmi3SetContinuousStates(_x: *const f64, _nx: size_t);
    fn fmi3GetContinuousStateDerivatives(_dx: *mut f64, _nx: size_t);
    fn fmi3GetEventIndicators(_z: *mut f64, _nz: size_t);
    fn fmi3GetContinuousStates(_x: *mut f64, _nx: size_t);
    fn fmi3GetNominalsOfContinuousStates(_nominals: *mut f64, _nx: size_t);
    fn fmi3GetNumberOfEventIndicators(_n: *mut size_t);
    fn fmi3GetNumberOfContinuousStates(_n: *mut size_t);
}
