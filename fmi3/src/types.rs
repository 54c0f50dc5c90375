//! The fmi3 C types (fmi3PlatformTypes.h, fmi3FunctionTypes.h).

use libc::{c_char, c_void};

pub type Fmi3Instance = *mut c_void;
pub type Fmi3InstanceEnvironment = *mut c_void;
pub type Fmi3FmuState = *mut c_void;
pub type Fmi3ValueReference = u32;
pub type Fmi3Float64 = f64;
pub type Fmi3Int32 = i32;
/// C `bool`.
pub type Fmi3Boolean = bool;
pub type Fmi3String = *const c_char;
pub type Fmi3Byte = u8;
/// An enum in C: `int`.
pub type Fmi3Status = libc::c_int;
pub type Fmi3DependencyKind = libc::c_int;

pub const FMI3_OK: Fmi3Status = 0;
pub const FMI3_WARNING: Fmi3Status = 1;
pub const FMI3_DISCARD: Fmi3Status = 2;
pub const FMI3_ERROR: Fmi3Status = 3;
pub const FMI3_FATAL: Fmi3Status = 4;

pub const FMI3_DEPENDENT: Fmi3DependencyKind = 5;

pub type Fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(Fmi3InstanceEnvironment, Fmi3Status, Fmi3String, Fmi3String)>;
pub type Fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        Fmi3InstanceEnvironment,
        Fmi3Float64,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Float64,
    ),
>;
pub type Fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(Fmi3InstanceEnvironment)>;
pub type Fmi3PreemptionCallback = Option<unsafe extern "C" fn()>;

/// What `fmi3DoStep` reports beside its status.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepReport {
    pub event_handling_needed: bool,
    pub terminate_simulation: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

/// What `fmi3UpdateDiscreteStates` reports beside its status.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventReport {
    pub discrete_states_need_update: bool,
    pub terminate_simulation: bool,
    pub next_event_time: Option<f64>,
}
