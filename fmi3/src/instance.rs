//! One FMU instance: the FMI 3.0 co-simulation state machine (with event mode and early
//! return) and logger around the version-neutral [`Engine`] of `fmu-core`, the same engine the
//! FMI 2.0 adapter runs. Every public method returns an fmi3Status; an error moves the instance
//! to the Error state in one place ([`Instance::fail`]).
//!
//! Time events: a model with an [`FmuModel::event_period`] (a sampled controller) takes its
//! samples as time events when the master instantiated it with `eventModeUsed`: the sample is
//! taken in `fmi3UpdateDiscreteStates`, which reports the next one as `nextEventTime`; a step
//! that reaches it sets `eventHandlingNeeded`, one that would pass it returns early at it (with
//! `earlyReturnAllowed`) or is refused. Without event mode every communication point is a
//! sample, as in FMI 2.0, and a step longer than the period returns early after one period
//! when the master allows it.

use std::ffi::{CStr, CString};

use fmu_core::boundary::Guarded;
pub use fmu_core::boundary::c_str;
use fmu_core::engine::{Engine, StateFormat};
pub use fmu_core::instance::Calls;
use fmu_core::instance::{Core, FunctionNames, Version};
use fmu_core::logging::{LogCtx, LogSink};

use super::FmuModel;
use super::types::*;
use super::xml::TIME_VR;

fmu_core::instance_states! {
    /// Instance states of FMI 3.0 co-simulation that this layer uses (no structural parameters,
    /// so no Configuration Mode; doStep never discards, so no Step Discarded).
    pub enum State {
        Instantiated = 1 => "Instantiated",
        InitializationMode = 2 => "Initialization Mode",
        EventMode = 4 => "Event Mode",
        StepMode = 8 => "Step Mode",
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
    pub const ENTER_INIT: u32 = mask(&[Instantiated]);
    pub const EXIT_INIT: u32 = mask(&[InitializationMode]);
    /// Only with `eventModeUsed` (checked by the instance).
    pub const ENTER_EVENT: u32 = mask(&[StepMode]);
    pub const ENTER_STEP: u32 = mask(&[EventMode]);
    pub const UPDATE_DISCRETE: u32 = mask(&[EventMode]);
    pub const TERMINATE: u32 = mask(&[EventMode, StepMode]);
    pub const GET: u32 = mask(&[InitializationMode, EventMode, StepMode, Terminated, Error]);
    pub const SET: u32 = mask(&[Instantiated, InitializationMode, EventMode, StepMode]);
    pub const GET_STATE: u32 = mask(&[
        Instantiated,
        InitializationMode,
        EventMode,
        StepMode,
        Terminated,
    ]);
    /// fmi3SetFMUState: in every state (a state saved before an error restores it).
    pub const SET_STATE: u32 = ANY;
    pub const DO_STEP: u32 = mask(&[StepMode]);
}

/// The master's fmi3LogMessageCallback with its environment and the instance's name.
#[derive(Clone)]
pub struct Fmi3Sink {
    logger: Fmi3LogMessageCallback,
    env: Fmi3InstanceEnvironment,
    name: String,
}

// SAFETY: the instance environment is an opaque pointer owned by the master, only passed back
// to its own logger; the FMI standard lets an instance be used from one thread at a time.
unsafe impl Send for Fmi3Sink {}

impl LogSink for Fmi3Sink {
    fn deliver(&self, status: i32, category: &CStr, msg: &str) {
        let Some(logger) = self.logger else { return };
        // FMI 3.0 has no instance name argument: the message carries it.
        let text = CString::new(format!("[{}] {msg}", self.name)).unwrap_or_default();
        // SAFETY: the logger comes from the master's fmi3Instantiate* call; both strings are
        // valid NUL-terminated C strings that outlive the call (FMI 3.0 passes the message as
        // data, never as a format).
        unsafe { logger(self.env, status, category.as_ptr(), text.as_ptr()) };
    }
}

/// Logging through the master's callback, honouring loggingOn and the enabled categories.
/// Errors are always reported; everything else only with logging on.
pub type Ctx = LogCtx<Fmi3Sink>;

/// The log of an instance named `name`, through the master's `logger`.
pub fn ctx(
    logger: Fmi3LogMessageCallback,
    env: Fmi3InstanceEnvironment,
    name: &str,
    logging_on: bool,
) -> Ctx {
    let name = name.replace('\0', "");
    LogCtx::new(Fmi3Sink { logger, env, name }, logging_on)
}

/// How the master instantiated the FMU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    pub event_mode_used: bool,
    pub early_return_allowed: bool,
}

/// What an instance saves with an FMU state beside the engine.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventClock {
    /// The model's next time event, once its first sample is taken (event mode).
    pub next_event: Option<f64>,
}

/// FMI 3.0 as the shared instance core sees it.
pub struct Fmi3;

impl Version for Fmi3 {
    type Sink = Fmi3Sink;
    type State = State;
    type Options = Options;
    type Saved = EventClock;
    /// The layout of a serialized fmi3FMUState (see [`StateFormat`]); the extra numbers are
    /// `[next_event_defined, next_event]`.
    const STATE_FORMAT: StateFormat = StateFormat {
        magic: b"FMI3STA\0",
        version: 1,
        extra: 2,
    };
    const NAMES: FunctionNames = FunctionNames {
        set_debug_logging: "fmi3SetDebugLogging",
        set_state: "fmi3SetFMUState",
        serialize_state: "fmi3SerializeFMUState",
        deserialize_state: "fmi3DeserializeFMUState",
    };
    const TIME_VR: Option<u32> = Some(TIME_VR);
    fn configuring(state: State) -> bool {
        matches!(state, State::Instantiated | State::InitializationMode)
    }
    fn prepare<M: FmuModel>(engine: &mut Engine<M>, options: &Options) {
        engine.model.use_time_events(options.event_mode_used);
    }
    fn refuses(state: State, options: &Options) -> Option<&'static str> {
        (state == State::EventMode && !options.event_mode_used).then_some(
            "the FMU state was saved in Event Mode; this instance was instantiated with eventModeUsed = false",
        )
    }
    fn encode_saved(saved: &EventClock) -> Vec<f64> {
        let next = saved.next_event;
        vec![next.is_some() as u8 as f64, next.unwrap_or(0.0)]
    }
    fn decode_saved(extra: &[f64]) -> Result<EventClock, &'static str> {
        let (flag, next) = (extra[0], extra[1]);
        if !(flag == 0.0 || flag == 1.0) || !next.is_finite() {
            return Err("serialized state has an invalid next event time");
        }
        Ok(EventClock {
            next_event: (flag == 1.0).then_some(next),
        })
    }
}

/// The FMI 3.0 calls the C exports make beyond the shared ones.
pub trait Component: Calls {
    fn ctx(&self) -> &Ctx;
    fn enter_initialization(&mut self, start: f64, stop: Option<f64>) -> Fmi3Status;
    fn exit_initialization(&mut self) -> Fmi3Status;
    fn enter_event_mode(&mut self) -> Fmi3Status;
    fn enter_step_mode(&mut self) -> Fmi3Status;
    fn update_discrete_states(&mut self) -> Result<EventReport, Fmi3Status>;
    fn terminate(&mut self) -> Fmi3Status;
    fn do_step(&mut self, t: f64, h: f64) -> Result<StepReport, Fmi3Status>;
    /// The value references `vr` depends on directly (ModelStructure).
    fn dependencies(&mut self, function: &str, vr: u32) -> Result<Vec<u32>, Fmi3Status>;
}

/// One instance of model `M`.
pub type Instance<M> = Core<Fmi3, M>;

/// Two communication points are the same instant (the tolerance of the FMI 2.0 adapter's
/// clock check).
fn same_time(a: f64, b: f64, step: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0) + 1e-6 * step.abs()
}

/// The time events of a sampled model.
trait TimeEvents {
    fn period(&self) -> Option<f64>;
    fn take_event(&mut self, period: f64) -> Result<(), String>;
    fn event_due(&self, step: f64) -> bool;
}

impl<M: FmuModel> TimeEvents for Instance<M> {
    /// Whether samples are time events here: event mode and a model with a period.
    fn period(&self) -> Option<f64> {
        self.engine
            .model
            .event_period()
            .filter(|_| self.options.event_mode_used)
    }

    /// Takes the model's time event at the current time.
    fn take_event(&mut self, period: f64) -> Result<(), String> {
        let t = self.engine.clock.time;
        self.engine
            .commit_with(t, 0.0, &self.ctx, |m, log| m.time_event(t, log))?;
        self.engine.clock.time = t;
        self.saved.next_event = Some(t + period);
        Ok(())
    }

    /// Whether the model's sample at the current time is due and not yet taken.
    fn event_due(&self, step: f64) -> bool {
        let t = self.engine.clock.time;
        self.saved
            .next_event
            .is_none_or(|te| te <= t || same_time(te, t, step))
    }
}

impl<M: FmuModel> Component for Instance<M> {
    fn ctx(&self) -> &Ctx {
        &self.ctx
    }

    fn enter_initialization(&mut self, start: f64, stop: Option<f64>) -> Fmi3Status {
        if let Err(e) = self.engine.start(start, stop) {
            return self.fail("fmi3EnterInitializationMode", &e);
        }
        self.state = State::InitializationMode;
        FMI3_OK
    }

    fn exit_initialization(&mut self) -> Fmi3Status {
        let r = self.engine.exit_initialization(&self.ctx);
        if r.is_ok() {
            self.saved.next_event = None;
            self.state = if self.options.event_mode_used {
                State::EventMode
            } else {
                State::StepMode
            };
        }
        self.or_fail("fmi3ExitInitializationMode", r)
    }

    fn enter_event_mode(&mut self) -> Fmi3Status {
        if !self.options.event_mode_used {
            return self.fail(
                "fmi3EnterEventMode",
                "the FMU was instantiated with eventModeUsed = false",
            );
        }
        self.state = State::EventMode;
        FMI3_OK
    }

    fn enter_step_mode(&mut self) -> Fmi3Status {
        self.state = State::StepMode;
        FMI3_OK
    }

    fn update_discrete_states(&mut self) -> Result<EventReport, Fmi3Status> {
        if let Some(period) = self.period()
            && self.event_due(0.0)
            && let Err(e) = self.take_event(period)
        {
            return Err(self.fail("fmi3UpdateDiscreteStates", &e));
        }
        Ok(EventReport {
            discrete_states_need_update: false,
            terminate_simulation: false,
            next_event_time: self.period().and(self.saved.next_event),
        })
    }

    fn terminate(&mut self) -> Fmi3Status {
        self.state = State::Terminated;
        FMI3_OK
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<StepReport, Fmi3Status> {
        const F: &str = "fmi3DoStep";
        if let Err(e) = self.engine.check_step(t, h) {
            return Err(self.fail(F, &e));
        }
        let mut report = StepReport::default();
        let mut step = h;
        let r = match self.period() {
            Some(period) => {
                // Event mode: the sample of this instant, if the master skipped
                // fmi3UpdateDiscreteStates; then the hold up to the next sample at most.
                if self.event_due(h)
                    && let Err(e) = self.take_event(period)
                {
                    return Err(self.fail(F, &e));
                }
                let next = self.saved.next_event.unwrap_or(t + period);
                let end = t + h;
                if end > next && !same_time(end, next, h) {
                    if !self.options.early_return_allowed {
                        let msg = format!(
                            "the step from {t} to {end} s passes the sample at {next} s: with eventModeUsed a step ends at the time event the FMU reported (nextEventTime), or instantiate with earlyReturnAllowed"
                        );
                        return Err(self.fail(F, &msg));
                    }
                    step = next - t;
                    report.early_return = true;
                }
                let reaches = same_time(t + step, next, h);
                report.event_handling_needed = reaches;
                let r = self
                    .engine
                    .commit_with(t, step, &self.ctx, |m, log| m.hold(t, step, log));
                if r.is_ok() && reaches {
                    self.engine.clock.time = next;
                    self.engine.clock.last_successful_time = next;
                }
                r
            }
            None => {
                // Plain stepping: every communication point is a sample (as in FMI 2.0); a
                // step longer than a sampled model's period ends after one period when the
                // master allows early return.
                if let Some(period) = self.engine.model.event_period()
                    && self.options.early_return_allowed
                    && h > period
                    && !same_time(h, period, h)
                {
                    step = period;
                    report.early_return = true;
                }
                self.engine.do_step(t, step, &self.ctx)
            }
        };
        if let Err(e) = r {
            return Err(self.fail(F, &e));
        }
        report.last_successful_time = self.engine.clock.last_successful_time;
        Ok(report)
    }

    fn dependencies(&mut self, function: &str, vr: u32) -> Result<Vec<u32>, Fmi3Status> {
        let vars = &self.engine.vars;
        let Some(v) = vars.get(vr as usize) else {
            return Err(self.fail(function, &format!("unknown value reference {vr}")));
        };
        Ok(v.depends_on
            .iter()
            .filter_map(|n| vars.iter().position(|w| w.name == *n))
            .map(|i| i as u32)
            .collect())
    }
}
