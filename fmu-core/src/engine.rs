//! The version-neutral part of an FMU instance: get/set over the variable table with the type,
//! settability, range and per-value checks, the lazy output update, the communication step that
//! commits only when every output is finite, the clock, and the FMU state as self-contained
//! bytes. The FMI 2.0 and FMI 3.0 adapters put their state machine and C ABI around an
//! [`Engine`]; every message here is what the adapter logs before returning its error status.

use crate::instance::MachineState;
use crate::{Causality, FmuModel, Kind, Log, Variability, Variable, fnv1a};

/// Where an instance is on its time axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    pub time: f64,
    pub stop_time: Option<f64>,
    pub last_successful_time: f64,
}

impl Clock {
    const START: Clock = Clock {
        time: 0.0,
        stop_time: None,
        last_successful_time: 0.0,
    };
}

/// Whether fixed parameters may still be set: before the end of initialization they may, after
/// it only tunable ones (and a change runs the model's joint checks).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Configuring,
    Running,
}

/// What an FMU state holds beside the adapter's own instance state.
#[derive(Clone)]
pub struct Snapshot<M> {
    pub model: M,
    pub clock: Clock,
}

pub struct Engine<M: FmuModel> {
    pub model: M,
    pub vars: Vec<Variable<M>>,
    pub clock: Clock,
    dirty: bool,
}

impl<M: FmuModel> Default for Engine<M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<M: FmuModel> Engine<M> {
    /// A fresh model with every variable at its start value, at time 0.
    pub fn new() -> Self {
        Self {
            model: M::new(),
            vars: M::variables(),
            clock: Clock::START,
            dirty: true,
        }
    }

    /// Back to what [`Engine::new`] built.
    pub fn reset(&mut self) {
        *self = Self::new();
    }

    /// The experiment's start and (optional) stop time.
    pub fn start(&mut self, start: f64, stop: Option<f64>) -> Result<(), String> {
        if !start.is_finite() || stop.is_some_and(|s| !s.is_finite() || s < start) {
            return Err(format!("invalid start time {start} or stop time {stop:?}"));
        }
        self.clock = Clock {
            time: start,
            stop_time: stop,
            last_successful_time: start,
        };
        self.dirty = true;
        Ok(())
    }

    /// Outputs must be recomputed before the next read.
    pub fn touch(&mut self) {
        self.dirty = true;
    }

    /// Recomputes the outputs if an input or parameter changed since the last update.
    pub fn refresh(&mut self, log: &dyn Log) -> Result<(), String> {
        if self.dirty {
            self.model.update(self.clock.time, log)?;
            self.dirty = false;
        }
        Ok(())
    }

    fn variable(&self, vr: u32, kind: Kind) -> Result<&Variable<M>, String> {
        Self::typed(&self.vars, vr, kind)
    }

    fn typed(vars: &[Variable<M>], vr: u32, kind: Kind) -> Result<&Variable<M>, String> {
        match vars.get(vr as usize) {
            Some(v) if v.kind == kind => Ok(v),
            Some(v) => Err(format!(
                "value reference {vr} ('{}') is not of type {kind:?}",
                v.name
            )),
            None => Err(format!("unknown value reference {vr}")),
        }
    }

    /// Reads `vrs` into `out`. `checked`: update the outputs first and refuse a non-finite value
    /// (an instance in its error state reports what it has, unchecked).
    pub fn get(
        &mut self,
        kind: Kind,
        vrs: &[u32],
        out: &mut [f64],
        checked: bool,
        log: &dyn Log,
    ) -> Result<(), String> {
        if vrs.is_empty() {
            return Ok(());
        }
        if checked {
            self.refresh(log)?;
        }
        for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
            let v = self.variable(*vr, kind)?;
            let value = (v.get)(&self.model);
            if checked && !value.is_finite() {
                return Err(format!(
                    "'{}' evaluated to {value}, not a finite number",
                    v.name
                ));
            }
            *slot = value;
        }
        Ok(())
    }

    /// Whether `v` may be set in `phase`.
    fn settable(v: &Variable<M>, phase: Phase, state_name: &str) -> Result<(), String> {
        let ok = matches!(
            (v.causality, v.variability, phase),
            (Causality::Input, _, _)
                | (Causality::Parameter, Variability::Tunable, _)
                | (Causality::Parameter, _, Phase::Configuring)
        );
        if ok && v.set.is_some() {
            Ok(())
        } else if v.causality == Causality::Parameter {
            Err(format!(
                "fixed parameter '{}' cannot be set in {state_name}",
                v.name
            ))
        } else {
            Err(format!("'{}' is an output and cannot be set", v.name))
        }
    }

    /// The value `value` of `v` checked against finiteness, its range and its own check.
    fn admissible(v: &Variable<M>, value: f64) -> Result<(), String> {
        if !value.is_finite() {
            return Err(format!("'{}' = {value} is not finite", v.name));
        }
        if v.min.is_some_and(|m| value < m) || v.max.is_some_and(|m| value > m) {
            let bound = |b: Option<f64>, inf: &str| b.map_or(inf.to_string(), |x| x.to_string());
            let unit = if v.unit == "1" { "" } else { v.unit };
            return Err(format!(
                "'{}' = {value} is outside its range [{}, {}] {unit}",
                v.name,
                bound(v.min, "-inf"),
                bound(v.max, "inf"),
            ));
        }
        v.check.as_ref().map_or(Ok(()), |c| c(value))
    }

    /// Writes `values` to `vrs`, each checked before it is set (the first refusal stops the
    /// call). A tunable parameter changed while `Running` runs the model's joint checks and its
    /// retuning.
    pub fn set(
        &mut self,
        kind: Kind,
        vrs: &[u32],
        values: &[f64],
        phase: Phase,
        state_name: &str,
        log: &dyn Log,
    ) -> Result<(), String> {
        let mut tunable_changed = false;
        for (vr, value) in vrs.iter().zip(values.iter()) {
            let v = Self::typed(&self.vars, *vr, kind)?;
            Self::settable(v, phase, state_name)?;
            Self::admissible(v, *value)?;
            if let Some(set) = &v.set {
                set(&mut self.model, *value);
            }
            tunable_changed |= v.causality == Causality::Parameter && phase == Phase::Running;
            self.dirty = true;
        }
        if tunable_changed {
            self.model.validate()?;
            self.model.tunables_changed(log)?;
            log.event("tunable parameters changed");
        }
        Ok(())
    }

    /// Leaves initialization: the parameters' joint checks, then the model's own.
    pub fn exit_initialization(&mut self, log: &dyn Log) -> Result<(), String> {
        self.model.validate()?;
        let time = self.clock.time;
        self.model.exit_initialization(time, log)?;
        self.dirty = true;
        log.event(&format!("initialized at t = {time}"));
        Ok(())
    }

    /// Checks a communication step from `t` over `h` against the clock and the stop time.
    pub fn check_step(&self, t: f64, h: f64) -> Result<(), String> {
        if !(t.is_finite() && h.is_finite() && h > 0.0) {
            return Err(format!("invalid communication point {t} or step size {h}"));
        }
        let tol = 1e-9 * t.abs().max(1.0) + 1e-6 * h;
        if (t - self.clock.time).abs() > tol {
            return Err(format!(
                "communication point {t} differs from the FMU's time {}",
                self.clock.time
            ));
        }
        if let Some(stop) = self.clock.stop_time
            && t + h > stop + 1e-9 * stop.abs().max(1.0) + 1e-6 * h
        {
            return Err(format!("step to {} passes the stop time {stop}", t + h));
        }
        Ok(())
    }

    /// Runs `advance` (a communication step, a hold, an event) on a copy of the model; commits
    /// it, moving the clock to `t + h`, only when it succeeds and leaves every output finite
    /// (a model that [`crate::FmuModel::steps_atomically`] steps in place).
    /// A failed step never becomes the model's state (the copy also keeps a re-entrant call from
    /// the logger, refused by the exports, from ever seeing half a step).
    pub fn commit_with(
        &mut self,
        t: f64,
        h: f64,
        log: &dyn Log,
        advance: impl FnOnce(&mut M, &dyn Log) -> Result<(), String>,
    ) -> Result<(), String> {
        self.refresh(log)?;
        if M::steps_atomically() {
            // The model's own step is all or nothing: no copy to commit.
            advance(&mut self.model, log)?;
        } else {
            let mut next = self.model.clone();
            advance(&mut next, log)?;
            if let Some(v) = self
                .vars
                .iter()
                .find(|v| v.causality == Causality::Output && !(v.get)(&next).is_finite())
            {
                return Err(format!(
                    "the step left output '{}' non-finite; state not committed",
                    v.name
                ));
            }
            self.model = next;
        }
        self.clock.time = t + h;
        self.clock.last_successful_time = self.clock.time;
        self.dirty = true;
        Ok(())
    }

    /// A communication step of the model's own `do_step`.
    pub fn do_step(&mut self, t: f64, h: f64, log: &dyn Log) -> Result<(), String> {
        self.check_step(t, h)?;
        self.commit_with(t, h, log, |m, log| m.do_step(t, h, log))
    }

    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            model: self.model.clone(),
            clock: self.clock,
        }
    }

    pub fn restore(&mut self, s: &Snapshot<M>) {
        self.model = s.model.clone();
        self.clock = s.clock;
        self.dirty = true;
    }
}

/// The byte layout of a serialized FMU state: no pointers, so a state saved in one process
/// restores in another, and every byte is checked on the way back in (a state is untrusted).
///
/// Little endian: `magic` (8 bytes, the adapter's), format version u32, FNV-1a hash of the
/// instantiation token u64, payload length u32 (count of f64), payload, FNV-1a checksum u64 of
/// everything before it. The payload is `[state, time, stop_time_defined, stop_time,
/// last_successful_time, extra..., model...]`, `state` the adapter's instance state code and
/// `extra` a fixed count of the adapter's own numbers.
pub struct StateFormat {
    pub magic: &'static [u8; 8],
    pub version: u32,
    /// How many adapter numbers follow the clock.
    pub extra: usize,
}

/// A decoded FMU state.
pub struct Decoded<M, S> {
    pub state: S,
    pub snapshot: Snapshot<M>,
    pub extra: Vec<f64>,
}

const SEED: u64 = 0xcbf2_9ce4_8422_2325;

impl StateFormat {
    pub fn encode<M: FmuModel, S: MachineState>(
        &self,
        token: &str,
        state: S,
        s: &Snapshot<M>,
        extra: &[f64],
    ) -> Vec<u8> {
        debug_assert_eq!(extra.len(), self.extra);
        let mut payload = vec![
            state.bits() as f64,
            s.clock.time,
            s.clock.stop_time.is_some() as u8 as f64,
            s.clock.stop_time.unwrap_or(0.0),
            s.clock.last_successful_time,
        ];
        payload.extend_from_slice(extra);
        s.model.save(&mut payload);
        let mut out = Vec::with_capacity(32 + 8 * payload.len());
        out.extend_from_slice(self.magic);
        out.extend_from_slice(&self.version.to_le_bytes());
        out.extend_from_slice(&fnv1a(token.as_bytes(), SEED).to_le_bytes());
        out.extend_from_slice(&(payload.len() as u32).to_le_bytes());
        for v in &payload {
            out.extend_from_slice(&v.to_le_bytes());
        }
        let sum = fnv1a(&out, SEED);
        out.extend_from_slice(&sum.to_le_bytes());
        out
    }

    /// The state in `bytes`, its instance state one of `S`'s.
    pub fn decode<M: FmuModel, S: MachineState>(
        &self,
        token: &str,
        bytes: &[u8],
    ) -> Result<Decoded<M, S>, String> {
        let header = 8 + 4 + 8 + 4;
        if bytes.len() < header + 8 {
            return Err(format!(
                "serialized state too short ({} bytes)",
                bytes.len()
            ));
        }
        if &bytes[..8] != self.magic {
            return Err("not a serialized FMU state of this layer (bad magic)".into());
        }
        let word = |r: std::ops::Range<usize>| -> [u8; 4] { bytes[r].try_into().unwrap() };
        let long = |r: std::ops::Range<usize>| -> [u8; 8] { bytes[r].try_into().unwrap() };
        let version = u32::from_le_bytes(word(8..12));
        if version != self.version {
            return Err(format!(
                "serialized state has format version {version}, this FMU reads {}",
                self.version
            ));
        }
        let (body, sum) = bytes.split_at(bytes.len() - 8);
        if fnv1a(body, SEED) != u64::from_le_bytes(sum.try_into().unwrap()) {
            return Err("serialized state is corrupted (checksum mismatch)".into());
        }
        if u64::from_le_bytes(long(12..20)) != fnv1a(token.as_bytes(), SEED) {
            return Err("serialized state belongs to another model (GUID mismatch)".into());
        }
        let n = u32::from_le_bytes(word(20..24)) as usize;
        if body.len() != header + 8 * n {
            return Err("serialized state length does not match its header".into());
        }
        let payload: Vec<f64> = body[header..]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        if payload.len() < 5 + self.extra {
            return Err("serialized state payload too short".into());
        }
        let state = S::ALL
            .iter()
            .copied()
            .find(|s| s.bits() as f64 == payload[0])
            .ok_or("serialized state has an invalid instance state")?;
        let (time, stop_flag, stop, last) = (payload[1], payload[2], payload[3], payload[4]);
        if !(time.is_finite() && last.is_finite() && stop.is_finite())
            || !(stop_flag == 0.0 || stop_flag == 1.0)
            || (stop_flag == 1.0 && stop < time)
            || last > time
        {
            return Err("serialized state has an invalid clock (time, stop time)".into());
        }
        let mut model = M::new();
        model.load(&payload[5 + self.extra..])?;
        Ok(Decoded {
            state,
            snapshot: Snapshot {
                model,
                clock: Clock {
                    time,
                    stop_time: (stop_flag != 0.0).then_some(stop),
                    last_successful_time: last,
                },
            },
            extra: payload[5..5 + self.extra].to_vec(),
        })
    }
}
