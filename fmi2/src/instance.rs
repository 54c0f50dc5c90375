//! One FMU instance: the state machine (FMI 2.0 section 4.2.4), get/set dispatch over the
//! variable table, logging, and FMU state. Every public method returns an fmi2Status; an error
//! moves the instance to the Error state in one place ([`Instance::fail`]).

use std::any::Any;
use std::ffi::{CStr, CString};

use super::serialize;
use super::types::*;
use super::xml::LOG_CATEGORIES;
use super::{Causality, FmuModel, Kind, Log, Variability, Variable};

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

/// Logging through the master's callback, honouring loggingOn and the enabled categories.
/// Errors are always reported; everything else only with logging on.
#[derive(Clone)]
pub struct Ctx {
    logger: Fmi2CallbackLogger,
    env: Fmi2ComponentEnvironment,
    name: CString,
    logging_on: bool,
    enabled: [bool; 4],
}

// SAFETY: the component environment is an opaque pointer owned by the master, only passed back
// to its own logger; the FMI standard lets an instance be used from one thread at a time.
unsafe impl Send for Ctx {}

impl Ctx {
    pub fn new(
        logger: Fmi2CallbackLogger,
        env: Fmi2ComponentEnvironment,
        name: &str,
        logging_on: bool,
    ) -> Self {
        Self {
            logger,
            env,
            name: CString::new(name.replace('\0', "")).unwrap_or_default(),
            logging_on,
            enabled: [true; 4],
        }
    }

    /// Enables the named categories (all when empty); returns the names it does not know, which
    /// are ignored.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Vec<String> {
        self.logging_on = on;
        if categories.is_empty() {
            self.enabled = [true; 4];
            return Vec::new();
        }
        let mut enabled = [false; 4];
        let mut unknown = Vec::new();
        for c in categories {
            match LOG_CATEGORIES.iter().position(|n| n == c) {
                Some(i) => enabled[i] = true,
                None => unknown.push(c.clone()),
            }
        }
        self.enabled = enabled;
        unknown
    }

    /// Logs whatever the logging settings (for a warning the master must see).
    pub fn emit_forced(&self, status: Fmi2Status, category: usize, msg: &str) {
        self.emit_with(status, category, msg, true);
    }

    fn emit(&self, status: Fmi2Status, category: usize, msg: &str) {
        self.emit_with(status, category, msg, false);
    }

    fn emit_with(&self, status: Fmi2Status, category: usize, msg: &str, force: bool) {
        let Some(logger) = self.logger else { return };
        let forced = force || status >= FMI2_ERROR;
        if !forced && !(self.logging_on && (self.enabled[category] || self.enabled[3])) {
            return;
        }
        let cat = CString::new(LOG_CATEGORIES[category]).unwrap_or_default();
        let text = CString::new(msg.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the logger comes from the master's fmi2CallbackFunctions; every string is a
        // valid NUL-terminated C string that outlives the call, and the message is passed as the
        // argument of a "%s" format so the master never interprets it as a format.
        unsafe {
            logger(
                self.env,
                self.name.as_ptr(),
                status,
                cat.as_ptr(),
                c"%s".as_ptr(),
                text.as_ptr(),
            );
        }
    }
}

/// The categories of [`LOG_CATEGORIES`]: events, warnings, errors, everything.
impl fmu_core::Log for Ctx {
    fn event(&self, msg: &str) {
        self.emit(FMI2_OK, 0, msg);
    }
    fn warning(&self, msg: &str) {
        self.emit(FMI2_WARNING, 1, msg);
    }
    fn error(&self, msg: &str) {
        self.emit(FMI2_ERROR, 2, msg);
    }
    fn debug(&self, msg: &str) {
        self.emit(FMI2_OK, 3, msg);
    }
}

/// What an FMU state (fmi2FMUstate) holds.
#[derive(Clone)]
pub struct Snapshot<M> {
    pub model: M,
    pub state: State,
    pub time: f64,
    pub stop_time: Option<f64>,
    pub last_successful_time: f64,
}

/// Model-independent operations the C exports call.
pub trait Component: Send {
    fn ctx(&self) -> &Ctx;
    /// Logs `function: msg` and moves the instance to Error (the one escalation path).
    fn fail(&mut self, function: &str, msg: &str) -> Fmi2Status;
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
    fn check(&mut self, function: &str, mask: u32) -> Result<(), Fmi2Status>;
    fn last_successful_time(&mut self) -> Result<f64, Fmi2Status>;
    fn terminated(&mut self) -> Result<bool, Fmi2Status>;
    fn get_fmu_state(&mut self) -> Result<Box<dyn Any + Send>, Fmi2Status>;
    fn set_fmu_state(&mut self, state: &(dyn Any + Send)) -> Fmi2Status;
    fn serialize(&mut self, state: &(dyn Any + Send)) -> Result<Vec<u8>, Fmi2Status>;
    fn deserialize(&mut self, bytes: &[u8]) -> Result<Box<dyn Any + Send>, Fmi2Status>;
}

pub struct Instance<M: FmuModel> {
    pub ctx: Ctx,
    pub model: M,
    pub vars: Vec<Variable<M>>,
    pub state: State,
    pub time: f64,
    pub stop_time: Option<f64>,
    pub last_successful_time: f64,
    dirty: bool,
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

impl<M: FmuModel> Instance<M> {
    pub fn new(ctx: Ctx, guid: String) -> Self {
        Self {
            ctx,
            model: M::new(),
            vars: M::variables(),
            state: State::Instantiated,
            time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            dirty: true,
            guid,
        }
    }

    fn refresh(&mut self, function: &str) -> Result<(), Fmi2Status> {
        if self.dirty {
            let time = self.time;
            if let Err(e) = self.model.update(time, &self.ctx) {
                return Err(self.fail(function, &e));
            }
            self.dirty = false;
        }
        Ok(())
    }

    fn settable(&self, v: &Variable<M>) -> Result<(), String> {
        let ok = matches!(
            (v.causality, v.variability, self.state),
            (Causality::Input, _, _)
                | (Causality::Parameter, Variability::Tunable, _)
                | (
                    Causality::Parameter,
                    _,
                    State::Instantiated | State::InitializationMode
                )
        );
        if ok && v.set.is_some() {
            Ok(())
        } else if v.causality == Causality::Parameter {
            Err(format!(
                "fixed parameter '{}' cannot be set in {}",
                v.name,
                state_name(self.state)
            ))
        } else {
            Err(format!("'{}' is an output and cannot be set", v.name))
        }
    }
}

impl<M: FmuModel> Component for Instance<M> {
    fn ctx(&self) -> &Ctx {
        &self.ctx
    }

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

    fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Fmi2Status {
        let unknown = self.ctx.set_debug_logging(on, categories);
        if unknown.is_empty() {
            return FMI2_OK;
        }
        let known: Vec<&str> = LOG_CATEGORIES.to_vec();
        self.ctx.emit_forced(
            FMI2_WARNING,
            1,
            &format!(
                "{} fmi2SetDebugLogging: unknown log categories {unknown:?} ignored (known: {})",
                M::info().identifier,
                known.join(", ")
            ),
        );
        FMI2_WARNING
    }

    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Fmi2Status {
        const F: &str = "fmi2SetupExperiment";
        if !start.is_finite() || stop.is_some_and(|s| !s.is_finite() || s < start) {
            return self.fail(
                F,
                &format!("invalid start time {start} or stop time {stop:?}"),
            );
        }
        self.time = start;
        self.last_successful_time = start;
        self.stop_time = stop;
        self.dirty = true;
        FMI2_OK
    }

    fn enter_initialization(&mut self) -> Fmi2Status {
        self.state = State::InitializationMode;
        self.dirty = true;
        FMI2_OK
    }

    fn exit_initialization(&mut self) -> Fmi2Status {
        const F: &str = "fmi2ExitInitializationMode";
        if let Err(e) = self.model.validate() {
            return self.fail(F, &e);
        }
        let time = self.time;
        if let Err(e) = self.model.exit_initialization(time, &self.ctx) {
            return self.fail(F, &e);
        }
        self.dirty = true;
        self.state = State::StepComplete;
        self.ctx.event(&format!("initialized at t = {time}"));
        FMI2_OK
    }

    fn terminate(&mut self) -> Fmi2Status {
        self.state = State::Terminated;
        FMI2_OK
    }

    fn reset(&mut self) -> Fmi2Status {
        // Exactly what fmi2Instantiate built: fresh model, table, clock and state.
        self.model = M::new();
        self.vars = M::variables();
        self.state = State::Instantiated;
        self.time = 0.0;
        self.stop_time = None;
        self.last_successful_time = 0.0;
        self.dirty = true;
        self.ctx.event("reset");
        FMI2_OK
    }

    fn get(&mut self, function: &str, kind: Kind, vrs: &[u32], out: &mut [f64]) -> Fmi2Status {
        if vrs.is_empty() {
            return FMI2_OK;
        }
        if self.state != State::Error
            && let Err(s) = self.refresh(function)
        {
            return s;
        }
        for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
            match self.vars.get(*vr as usize) {
                Some(v) if v.kind == kind => {
                    let value = (v.get)(&self.model);
                    if !value.is_finite() && self.state != State::Error {
                        let msg = format!("'{}' evaluated to {value}, not a finite number", v.name);
                        return self.fail(function, &msg);
                    }
                    *slot = value;
                }
                Some(v) => {
                    let msg = format!(
                        "value reference {vr} ('{}') is not of type {kind:?}",
                        v.name
                    );
                    return self.fail(function, &msg);
                }
                None => return self.fail(function, &format!("unknown value reference {vr}")),
            }
        }
        FMI2_OK
    }

    fn set(&mut self, function: &str, kind: Kind, vrs: &[u32], values: &[f64]) -> Fmi2Status {
        let mut tunable_changed = false;
        for (vr, value) in vrs.iter().zip(values.iter()) {
            let Some(v) = self.vars.get(*vr as usize) else {
                return self.fail(function, &format!("unknown value reference {vr}"));
            };
            if v.kind != kind {
                let msg = format!(
                    "value reference {vr} ('{}') is not of type {kind:?}",
                    v.name
                );
                return self.fail(function, &msg);
            }
            if let Err(e) = self.settable(v) {
                return self.fail(function, &e);
            }
            let bad = if !value.is_finite() {
                Some(format!("'{}' = {value} is not finite", v.name))
            } else if v.min.is_some_and(|m| *value < m) || v.max.is_some_and(|m| *value > m) {
                let bound =
                    |b: Option<f64>, inf: &str| b.map_or(inf.to_string(), |x| x.to_string());
                let unit = if v.unit == "1" { "" } else { v.unit };
                Some(format!(
                    "'{}' = {value} is outside its range [{}, {}] {unit}",
                    v.name,
                    bound(v.min, "-inf"),
                    bound(v.max, "inf"),
                ))
            } else {
                v.check.as_ref().and_then(|c| c(*value).err())
            };
            if let Some(msg) = bad {
                return self.fail(function, &msg);
            }
            if let Some(set) = &v.set {
                set(&mut self.model, *value);
            }
            tunable_changed |=
                v.causality == Causality::Parameter && self.state == State::StepComplete;
            self.dirty = true;
        }
        if tunable_changed {
            if let Err(e) = self.model.validate() {
                return self.fail(function, &e);
            }
            if let Err(e) = self.model.tunables_changed(&self.ctx) {
                return self.fail(function, &e);
            }
            self.ctx.event("tunable parameters changed");
        }
        FMI2_OK
    }

    fn do_step(&mut self, t: f64, h: f64) -> Fmi2Status {
        const F: &str = "fmi2DoStep";
        if !(t.is_finite() && h.is_finite() && h > 0.0) {
            return self.fail(
                F,
                &format!("invalid communication point {t} or step size {h}"),
            );
        }
        let tol = 1e-9 * t.abs().max(1.0) + 1e-6 * h;
        if (t - self.time).abs() > tol {
            return self.fail(
                F,
                &format!(
                    "communication point {t} differs from the FMU's time {}",
                    self.time
                ),
            );
        }
        if let Some(stop) = self.stop_time
            && t + h > stop + 1e-9 * stop.abs().max(1.0) + 1e-6 * h
        {
            return self.fail(F, &format!("step to {} passes the stop time {stop}", t + h));
        }
        if let Err(s) = self.refresh(F) {
            return s;
        }
        // A failed step never becomes the model's state: work on a copy, check every output, then
        // commit. (The copy also keeps a re-entrant call from the logger, refused by the exports,
        // from ever seeing half a step.)
        let mut next = self.model.clone();
        if let Err(e) = next.do_step(t, h, &self.ctx) {
            return self.fail(F, &e);
        }
        if let Some(v) = self
            .vars
            .iter()
            .find(|v| v.causality == Causality::Output && !(v.get)(&next).is_finite())
        {
            let msg = format!(
                "the step left output '{}' non-finite; state not committed",
                v.name
            );
            return self.fail(F, &msg);
        }
        self.model = next;
        self.time = t + h;
        self.last_successful_time = self.time;
        self.dirty = true;
        FMI2_OK
    }

    fn unsupported(&mut self, function: &str) -> Fmi2Status {
        self.fail(function, "not supported by this FMU")
    }

    fn last_successful_time(&mut self) -> Result<f64, Fmi2Status> {
        Ok(self.last_successful_time)
    }

    fn terminated(&mut self) -> Result<bool, Fmi2Status> {
        Ok(self.state == State::Terminated)
    }

    fn get_fmu_state(&mut self) -> Result<Box<dyn Any + Send>, Fmi2Status> {
        Ok(Box::new(Snapshot {
            model: self.model.clone(),
            state: self.state,
            time: self.time,
            stop_time: self.stop_time,
            last_successful_time: self.last_successful_time,
        }))
    }

    fn set_fmu_state(&mut self, state: &(dyn Any + Send)) -> Fmi2Status {
        const F: &str = "fmi2SetFMUstate";
        let Some(s) = state.downcast_ref::<Snapshot<M>>() else {
            return self.fail(F, "the FMU state belongs to another model");
        };
        self.model = s.model.clone();
        self.state = s.state;
        self.time = s.time;
        self.stop_time = s.stop_time;
        self.last_successful_time = s.last_successful_time;
        self.dirty = true;
        FMI2_OK
    }

    fn serialize(&mut self, state: &(dyn Any + Send)) -> Result<Vec<u8>, Fmi2Status> {
        const F: &str = "fmi2SerializeFMUstate";
        let Some(s) = state.downcast_ref::<Snapshot<M>>() else {
            return Err(self.fail(F, "the FMU state belongs to another model"));
        };
        Ok(serialize::encode(&self.guid, s))
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<Box<dyn Any + Send>, Fmi2Status> {
        const F: &str = "fmi2DeSerializeFMUstate";
        let mut model = M::new();
        match serialize::decode(&self.guid, bytes, &mut model) {
            Ok(s) => Ok(Box::new(s)),
            Err(e) => Err(self.fail(F, &e)),
        }
    }
}

/// Reads a C string, or None for NULL.
///
/// # Safety
/// `p` is NULL or a valid NUL-terminated string.
pub unsafe fn c_str(p: Fmi2String) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: guaranteed by the caller.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
}
