//! One FMU instance: the FMI 2.0 state machine (section 4.2.4) and logger around the
//! version-neutral [`Engine`] (get/set over the variable table, the committed step, FMU state
//! bytes). Every public method returns an fmi2Status; an error moves the instance to the Error
//! state in one place ([`Instance::fail`]).

use std::any::Any;
use std::ffi::{CStr, CString};

pub use fmu_core::boundary::c_str;
use fmu_core::boundary::{FmuStates, Guarded};
use fmu_core::engine::{Engine, Phase, Snapshot, StateFormat};
use fmu_core::logging::{LogCtx, LogSink};

use super::types::*;
use super::{FmuModel, Kind, Log};

/// Instance states of FMI 2.0 co-simulation (StepInProgress never occurs: doStep is synchronous).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Instantiated = 1,
    InitializationMode = 2,
    StepComplete = 4,
    StepFailed = 8,
    Terminated = 16,
    Error = 32,
}

/// States in which each function may be called: the whole state machine in one table.
pub mod allowed {
    use super::State::*;
    const fn mask(states: &[super::State]) -> u32 {
        let mut m = 0;
        let mut i = 0;
        while i < states.len() {
            m |= states[i] as u32;
            i += 1;
        }
        m
    }
    pub const ANY: u32 = mask(&[
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
    ]);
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
    const OK: i32 = FMI2_OK;
    const WARNING: i32 = FMI2_WARNING;
    const ERROR: i32 = FMI2_ERROR;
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

/// What an FMU state (fmi2FMUstate) holds.
#[derive(Clone)]
pub struct Fmi2Snapshot<M> {
    pub engine: Snapshot<M>,
    pub state: State,
}

/// The layout of a serialized fmi2FMUstate (see [`StateFormat`]).
const STATE_FORMAT: StateFormat = StateFormat {
    magic: b"FMI2STA\0",
    version: 2,
    states: &[1, 2, 4, 8, 16, 32],
    extra: 0,
};

/// Model-independent operations the C exports call.
pub trait Component: FmuStates {
    fn ctx(&self) -> &Ctx;
    fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Fmi2Status;
    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Fmi2Status;
    fn enter_initialization(&mut self) -> Fmi2Status;
    fn exit_initialization(&mut self) -> Fmi2Status;
    fn terminate(&mut self) -> Fmi2Status;
    fn reset(&mut self) -> Fmi2Status;
    fn get(&mut self, function: &str, kind: Kind, vrs: &[u32], out: &mut [f64]) -> Fmi2Status;
    fn set(&mut self, function: &str, kind: Kind, vrs: &[u32], values: &[f64]) -> Fmi2Status;
    fn do_step(&mut self, t: f64, h: f64) -> Fmi2Status;
    fn unsupported(&mut self, function: &str) -> Fmi2Status;
    fn last_successful_time(&mut self) -> Result<f64, Fmi2Status>;
    fn terminated(&mut self) -> Result<bool, Fmi2Status>;
}

pub struct Instance<M: FmuModel> {
    pub ctx: Ctx,
    pub engine: Engine<M>,
    pub state: State,
    guid: String,
}

fn state_name(s: State) -> &'static str {
    match s {
        State::Instantiated => "Instantiated",
        State::InitializationMode => "Initialization Mode",
        State::StepComplete => "Step Complete",
        State::StepFailed => "Step Failed",
        State::Terminated => "Terminated",
        State::Error => "Error",
    }
}

fn state_from(code: u32) -> State {
    [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepFailed,
        State::Terminated,
        State::Error,
    ]
    .into_iter()
    .find(|s| *s as u32 == code)
    .unwrap_or(State::Error)
}

impl<M: FmuModel> Instance<M> {
    pub fn new(ctx: Ctx, guid: String) -> Self {
        Self {
            ctx,
            engine: Engine::new(),
            state: State::Instantiated,
            guid,
        }
    }

    /// Logs an engine's refusal as `function: msg` and moves to Error.
    fn or_fail(&mut self, function: &str, r: Result<(), String>) -> Fmi2Status {
        match r {
            Ok(()) => FMI2_OK,
            Err(e) => self.fail(function, &e),
        }
    }
}

/// The boundary's view of an instance: the state check and the one escalation path.
impl<M: FmuModel> Guarded for Instance<M> {
    fn fail(&mut self, function: &str, msg: &str) -> Fmi2Status {
        self.ctx
            .error(&format!("{} {function}: {msg}", M::info().identifier));
        self.state = State::Error;
        FMI2_ERROR
    }

    fn check(&mut self, function: &str, mask: u32) -> Result<(), Fmi2Status> {
        if self.state as u32 & mask == 0 {
            let msg = format!(
                "illegal call sequence (called in {})",
                state_name(self.state)
            );
            return Err(self.fail(function, &msg));
        }
        Ok(())
    }
}

impl<M: FmuModel> Component for Instance<M> {
    fn ctx(&self) -> &Ctx {
        &self.ctx
    }

    fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Fmi2Status {
        let unknown = self.ctx.set_debug_logging(on, categories);
        let function = format!("{} fmi2SetDebugLogging", M::info().identifier);
        self.ctx.unknown_categories(&function, &unknown)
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

    fn reset(&mut self) -> Fmi2Status {
        // Exactly what fmi2Instantiate built: fresh model, table, clock and state.
        self.engine.reset();
        self.state = State::Instantiated;
        self.ctx.event("reset");
        FMI2_OK
    }

    fn get(&mut self, function: &str, kind: Kind, vrs: &[u32], out: &mut [f64]) -> Fmi2Status {
        let checked = self.state != State::Error;
        let r = self.engine.get(kind, vrs, out, checked, &self.ctx);
        self.or_fail(function, r)
    }

    fn set(&mut self, function: &str, kind: Kind, vrs: &[u32], values: &[f64]) -> Fmi2Status {
        let phase = match self.state {
            State::Instantiated | State::InitializationMode => Phase::Configuring,
            _ => Phase::Running,
        };
        let r = self
            .engine
            .set(kind, vrs, values, phase, state_name(self.state), &self.ctx);
        self.or_fail(function, r)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Fmi2Status {
        let r = self.engine.do_step(t, h, &self.ctx);
        self.or_fail("fmi2DoStep", r)
    }

    fn unsupported(&mut self, function: &str) -> Fmi2Status {
        self.fail(function, "not supported by this FMU")
    }

    fn last_successful_time(&mut self) -> Result<f64, Fmi2Status> {
        Ok(self.engine.clock.last_successful_time)
    }

    fn terminated(&mut self) -> Result<bool, Fmi2Status> {
        Ok(self.state == State::Terminated)
    }
}

/// FMU states of this version: the engine's snapshot and the instance state.
impl<M: FmuModel> FmuStates for Instance<M> {
    fn get_fmu_state(&mut self) -> Result<Box<dyn Any + Send>, Fmi2Status> {
        Ok(Box::new(Fmi2Snapshot {
            engine: self.engine.snapshot(),
            state: self.state,
        }))
    }

    fn set_fmu_state(&mut self, state: &(dyn Any + Send)) -> Fmi2Status {
        let Some(s) = state.downcast_ref::<Fmi2Snapshot<M>>() else {
            return self.fail("fmi2SetFMUstate", "the FMU state belongs to another model");
        };
        self.engine.restore(&s.engine);
        self.state = s.state;
        FMI2_OK
    }

    fn serialize(&mut self, state: &(dyn Any + Send)) -> Result<Vec<u8>, Fmi2Status> {
        let Some(s) = state.downcast_ref::<Fmi2Snapshot<M>>() else {
            return Err(self.fail(
                "fmi2SerializeFMUstate",
                "the FMU state belongs to another model",
            ));
        };
        Ok(STATE_FORMAT.encode(&self.guid, s.state as u32, &s.engine, &[]))
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<Box<dyn Any + Send>, Fmi2Status> {
        match STATE_FORMAT.decode::<M>(&self.guid, bytes) {
            Ok(d) => Ok(Box::new(Fmi2Snapshot {
                engine: d.snapshot,
                state: state_from(d.state),
            })),
            Err(e) => Err(self.fail("fmi2DeSerializeFMUstate", &e)),
        }
    }
}
