//! One FMU instance: the FMI 2.0 state machine (section 4.2.4) and logger over the
//! version-neutral instance core of `fmu-core` (get/set over the variable table, the committed
//! step, FMU states, the one escalation path `fail`). Every call returns an fmi2Status.

use std::ffi::{CStr, CString};

pub use fmu_core::boundary::c_str;
use fmu_core::engine::StateFormat;
pub use fmu_core::instance::Calls;
use fmu_core::instance::{Core, FunctionNames, Version};
use fmu_core::logging::{LogCtx, LogSink};

use super::FmuModel;
use super::types::*;

fmu_core::instance_states! {
    /// Instance states of FMI 2.0 co-simulation (StepInProgress never occurs: doStep is synchronous).
    pub enum State {
        Instantiated = 1 => "Instantiated",
        InitializationMode = 2 => "Initialization Mode",
        StepComplete = 4 => "Step Complete",
        StepFailed = 8 => "Step Failed",
        Terminated = 16 => "Terminated",
        Error = 32 => "Error",
    }
}

/// States in which each function may be called: the whole state machine in one table.
pub mod allowed {
    use super::State::*;
    use super::mask;
    use fmu_core::instance::MachineState;
    pub const ANY: u32 = mask(<super::State as MachineState>::ALL);
    pub const SETUP_EXPERIMENT: u32 = mask(&[Instantiated]);
    pub const ENTER_INIT: u32 = mask(&[Instantiated]);
    pub const EXIT_INIT: u32 = mask(&[InitializationMode]);
    pub const TERMINATE: u32 = mask(&[StepComplete, StepFailed]);
    pub const GET: u32 = mask(&[
        InitializationMode,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
    ]);
    pub const SET: u32 = mask(&[Instantiated, InitializationMode, StepComplete]);
    pub const GET_STATE: u32 = mask(&[
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        Terminated,
    ]);
    /// fmi2SetFMUstate: in every state (a state saved before an error restores it).
    pub const SET_STATE: u32 = ANY;
    pub const DO_STEP: u32 = mask(&[StepComplete]);
    pub const STATUS: u32 = mask(&[StepComplete, StepFailed, Terminated]);
    pub const NEVER: u32 = 0;
}

/// The master's fmi2CallbackLogger with its environment and the instance's name.
#[derive(Clone)]
pub struct Fmi2Sink {
    logger: Fmi2CallbackLogger,
    env: Fmi2ComponentEnvironment,
    name: CString,
}

// SAFETY: the component environment is an opaque pointer owned by the master, only passed back
// to its own logger; the FMI standard lets an instance be used from one thread at a time.
unsafe impl Send for Fmi2Sink {}

impl LogSink for Fmi2Sink {
    fn deliver(&self, status: i32, category: &CStr, msg: &str) {
        let Some(logger) = self.logger else { return };
        let text = CString::new(msg).unwrap_or_default();
        // SAFETY: the logger comes from the master's fmi2CallbackFunctions; every string is a
        // valid NUL-terminated C string that outlives the call, and the message is passed as the
        // argument of a "%s" format so the master never interprets it as a format.
        unsafe {
            logger(
                self.env,
                self.name.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                text.as_ptr(),
            );
        }
    }
}

/// Logging through the master's callback, honouring loggingOn and the enabled categories.
/// Errors are always reported; everything else only with logging on.
pub type Ctx = LogCtx<Fmi2Sink>;

/// The log of an instance named `name`, through the master's `logger`.
pub fn ctx(
    logger: Fmi2CallbackLogger,
    env: Fmi2ComponentEnvironment,
    name: &str,
    logging_on: bool,
) -> Ctx {
    let name = CString::new(name.replace('\0', "")).unwrap_or_default();
    LogCtx::new(Fmi2Sink { logger, env, name }, logging_on)
}

/// FMI 2.0 as the shared instance core sees it.
pub struct Fmi2;

impl Version for Fmi2 {
    type Sink = Fmi2Sink;
    type State = State;
    type Options = ();
    type Saved = ();
    /// The layout of a serialized fmi2FMUstate (see [`StateFormat`]).
    const STATE_FORMAT: StateFormat = StateFormat {
        magic: b"FMI2STA\0",
        version: 2,
        extra: 0,
    };
    const NAMES: FunctionNames = FunctionNames {
        set_debug_logging: "fmi2SetDebugLogging",
        set_state: "fmi2SetFMUstate",
        serialize_state: "fmi2SerializeFMUstate",
        deserialize_state: "fmi2DeSerializeFMUstate",
    };
    fn configuring(state: State) -> bool {
        matches!(state, State::Instantiated | State::InitializationMode)
    }
}

/// The FMI 2.0 calls the C exports make beyond the shared ones.
pub trait Component: Calls {
    fn ctx(&self) -> &Ctx;
    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Fmi2Status;
    fn enter_initialization(&mut self) -> Fmi2Status;
    fn exit_initialization(&mut self) -> Fmi2Status;
    fn terminate(&mut self) -> Fmi2Status;
    fn do_step(&mut self, t: f64, h: f64) -> Fmi2Status;
    fn last_successful_time(&mut self) -> Result<f64, Fmi2Status>;
    fn terminated(&mut self) -> Result<bool, Fmi2Status>;
}

/// One instance of model `M`.
pub type Instance<M> = Core<Fmi2, M>;

impl<M: FmuModel> Component for Instance<M> {
    fn ctx(&self) -> &Ctx {
        &self.ctx
    }

    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Fmi2Status {
        let r = self.engine.start(start, stop);
        self.or_fail("fmi2SetupExperiment", r)
    }

    fn enter_initialization(&mut self) -> Fmi2Status {
        self.state = State::InitializationMode;
        self.engine.touch();
        FMI2_OK
    }

    fn exit_initialization(&mut self) -> Fmi2Status {
        let r = self.engine.exit_initialization(&self.ctx);
        if r.is_ok() {
            self.state = State::StepComplete;
        }
        self.or_fail("fmi2ExitInitializationMode", r)
    }

    fn terminate(&mut self) -> Fmi2Status {
        self.state = State::Terminated;
        FMI2_OK
    }

    fn do_step(&mut self, t: f64, h: f64) -> Fmi2Status {
        let r = self.engine.do_step(t, h, &self.ctx);
        self.or_fail("fmi2DoStep", r)
    }

    fn last_successful_time(&mut self) -> Result<f64, Fmi2Status> {
        Ok(self.engine.clock.last_successful_time)
    }

    fn terminated(&mut self) -> Result<bool, Fmi2Status> {
        Ok(self.state == State::Terminated)
    }
}
