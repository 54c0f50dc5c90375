//! The controller FMU of any [`ControllerSetup`]: measurements in, the input u and the sample's
//! outputs out. Written once: the lazy sample at the first read after new inputs, the output
//! hold when no input arrived, the latency, tuning between steps and the state serialization.

use std::marker::PhantomData;

use dobscc::controller::CertifiedSet;
use dobscc::qp::QpStatus;
use dobscc::setup::{ControllerSetup, OUTPUTS, SampledController, check_inputs};
use dobscc::{Mode, StepOutput};

use super::{input, model_info, output, parameter};
use fmu_core::{FmuModel, Kind, Log, ModelInfo, Variable};

/// The controller FMU of setup `S`.
pub struct ControllerFmu<S: ControllerSetup> {
    pub params: S::Params,
    /// The measurements, in the order of `S::inputs()`.
    pub measured: Vec<f64>,
    controller: Option<S::Controller>,
    /// Parameters changed since the controller was built (Instantiated / Initialization Mode).
    stale: bool,
    initialized: bool,
    out: Option<StepOutput>,
    pending: Option<<S::Controller as SampledController>::Pending>,
    /// An input was set since the last step: reading outputs takes a new sample.
    inputs_fresh: bool,
    /// Outputs of the last committed sample, reported (held) until new inputs arrive.
    committed: Option<StepOutput>,
    /// Samples are time events (FMI 3.0 event mode): taken only by `time_event`, the outputs
    /// held between them whatever inputs arrive.
    time_events: bool,
    setup: PhantomData<fn() -> S>,
}

impl<S: ControllerSetup> Clone for ControllerFmu<S> {
    fn clone(&self) -> Self {
        Self {
            params: self.params,
            measured: self.measured.clone(),
            controller: self.controller.clone(),
            stale: self.stale,
            initialized: self.initialized,
            out: self.out,
            pending: self.pending.clone(),
            inputs_fresh: self.inputs_fresh,
            committed: self.committed,
            time_events: self.time_events,
            setup: PhantomData,
        }
    }
}

impl<S: ControllerSetup> ControllerFmu<S> {
    fn out(&self) -> StepOutput {
        self.out.unwrap_or_default()
    }

    /// The outputs reported now (before the first sample: zeros, certified as the controller).
    fn reported(&self) -> StepOutput {
        StepOutput {
            certified: self.certified(),
            ..self.out()
        }
    }

    /// Whether the run is certified up to the sample reported now.
    fn certified(&self) -> bool {
        match (&self.out, &self.controller) {
            (Some(o), _) => o.certified,
            (None, Some(c)) => c.certified(),
            (None, None) => true,
        }
    }

    fn sample(
        &self,
        time: f64,
    ) -> Result<(StepOutput, <S::Controller as SampledController>::Pending), String> {
        let c = self.controller.as_ref().ok_or("controller not built")?;
        check_inputs(S::inputs(), &self.measured)?;
        c.evaluate(time, &self.measured)
            .map_err(|e| format!("t = {time}: {e}"))
    }

    /// Takes the sample at `time` and commits it: evaluated at the first read after the
    /// inputs were set, or now (no read, held outputs read without new inputs, a time event).
    fn take_sample(&mut self, time: f64, log: &dyn Log) -> Result<(), String> {
        let (out, pending) = match self.pending.take() {
            Some(p) => (self.out(), p),
            None => {
                let (o, p) = self.sample(time)?;
                self.out = Some(o);
                (o, p)
            }
        };
        let units = S::units();
        if out.qp_status != QpStatus::Solved {
            log.warning(&format!(
                "t = {time}: no certified input, fallback u = {:.4} {} applied (h = {:.4} {})",
                out.u, units.input, out.h, units.barrier
            ));
        }
        let controller = self.controller.as_mut().ok_or("controller not built")?;
        // The set the last sample certified (a run starts certified).
        let was = self
            .committed
            .map_or(CertifiedSet::Barrier, |o| o.certified_set);
        if out.class_violation && was != CertifiedSet::None {
            log.warning(&format!(
                "t = {time}: {}: not certified until the class holds again",
                controller.violation_text(&out.violations)
            ));
        }
        if S::mode(&self.params) == Mode::DobsccSampled && was != out.certified_set {
            let hu = units.barrier;
            match out.certified_set {
                CertifiedSet::Barrier => {
                    log.event(&format!("t = {time}: h = {:.4} {hu} certified again", out.h))
                }
                CertifiedSet::Collision => log.warning(&format!(
                    "t = {time}: h = {:.4} {hu} not certified: the collision barrier h_c = {:.4} {hu} is, while h is restored",
                    out.h, out.h_c
                )),
                CertifiedSet::None => log.warning(&format!(
                    "t = {time}: h = {:.4} {hu}, h_c = {:.4} {hu}: no set certified ({})",
                    out.h,
                    out.h_c,
                    if out.qp_status == QpStatus::Solved {
                        "the proper response applied"
                    } else {
                        "the fallback applied"
                    }
                )),
            }
        }
        controller.commit(pending);
        self.committed = Some(out);
        self.inputs_fresh = false;
        if log.debug_enabled() {
            log.debug(&format!(
                "t = {time}: u = {:.4} {}, h = {:.4} {}, psi = {:.4} {}",
                out.u, units.input, out.h, units.barrier, out.psi, units.barrier_rate
            ));
        }
        Ok(())
    }

    fn build(&mut self) -> Result<&mut S::Controller, String> {
        if self.controller.is_none() || self.stale {
            self.controller = Some(S::build(&self.params).map_err(|e| e.to_string())?);
            self.stale = false;
        }
        Ok(self.controller.as_mut().expect("just built"))
    }
}

impl<S: ControllerSetup> FmuModel for ControllerFmu<S> {
    fn info() -> ModelInfo {
        model_info(
            S::info(),
            [
                ModelInfo::LOG_CATEGORIES[0],
                "Warnings: a run that is not or no longer certified, a sample with no certified input (fallback applied)",
                ModelInfo::LOG_CATEGORIES[2],
                ModelInfo::LOG_CATEGORIES[3],
            ],
            // A step longer than T_s is refused.
            Some(S::period(&S::Params::default())),
        )
    }

    fn variables() -> Vec<Variable<Self>> {
        let defaults = S::Params::default();
        let units = S::units();
        let names: Vec<&'static str> = S::inputs().iter().map(|i| i.name).collect();
        let mut vars: Vec<Variable<Self>> = Vec::new();
        let mut late_inputs: Vec<Variable<Self>> = Vec::new();
        for (k, spec) in S::inputs().iter().enumerate() {
            let mut var = input(
                spec.name,
                spec.unit,
                spec.description,
                spec.start,
                move |m: &Self| m.measured[k],
                move |m: &mut Self, x| {
                    m.measured[k] = x;
                    m.inputs_fresh = true;
                },
            );
            (var.min, var.max) = (Some(spec.min), Some(spec.max));
            if spec.after_parameters {
                late_inputs.push(var);
            } else {
                vars.push(var);
            }
        }
        let out_var = |o: &'static dobscc::setup::OutputSpec| {
            output(
                o.name,
                if o.is_integer() {
                    Kind::Integer
                } else {
                    Kind::Real
                },
                o.quantity.unit(units),
                o.description,
                if o.feedthrough {
                    names.clone()
                } else {
                    Vec::new()
                },
                move |m: &Self| (o.get)(&m.reported()),
            )
        };
        vars.extend(OUTPUTS.iter().filter(|o| !o.after_parameters).map(out_var));
        let param = |spec| {
            parameter(
                spec,
                &defaults,
                |m: &Self| &m.params,
                |m| &mut m.params,
                |m| m.stale = true,
            )
        };
        let params = || S::params().iter().filter(|p| !p.after_inputs);
        vars.extend(params().filter(|p| !p.after_outputs).map(param));
        vars.extend(OUTPUTS.iter().filter(|o| o.after_parameters).map(out_var));
        vars.extend(params().filter(|p| p.after_outputs).map(param));
        vars.extend(late_inputs);
        vars.extend(S::params().iter().filter(|p| p.after_inputs).map(param));
        vars
    }

    fn new() -> Self {
        Self {
            params: S::Params::default(),
            measured: S::inputs().iter().map(|i| i.start).collect(),
            controller: None,
            stale: true,
            initialized: false,
            out: None,
            pending: None,
            inputs_fresh: false,
            committed: None,
            time_events: false,
            setup: PhantomData,
        }
    }

    fn validate(&self) -> Result<(), String> {
        Ok(S::validate(&self.params)?)
    }

    fn tunables_changed(&mut self, log: &dyn Log) -> Result<(), String> {
        // Tunable parameters change the QP only; the observer and its history stay.
        let p = self.params;
        if let Some(c) = self.controller.as_mut() {
            S::tune(c, &p);
            let tuned: Vec<String> = S::params()
                .iter()
                .filter(|s| s.tunable)
                .map(|s| format!("{} = {}", s.name, (s.get)(&p)))
                .collect();
            log.event(&format!("tuned: {}", tuned.join(", ")));
        }
        self.stale = false;
        Ok(())
    }

    fn update(&mut self, time: f64, _log: &dyn Log) -> Result<(), String> {
        if !self.initialized {
            self.build()?;
        }
        let c = self.controller.as_ref().ok_or("controller not built")?;
        if let (true, Some(held)) = (self.time_events, self.committed) {
            // Between time events: the sample's outputs, the input it applies over this hold.
            self.out = Some(held);
            self.pending = None;
            return Ok(());
        }
        if let (false, Some(held)) = (self.inputs_fresh, self.committed) {
            // No new measurement since the last step (a Jacobi master reading after doStep):
            // report the last sample, with the input already decided for the next hold.
            self.out = Some(StepOutput {
                u: c.applied_next(),
                ..held
            });
            self.pending = None;
            return Ok(());
        }
        let (out, pending) = self.sample(time)?;
        self.out = Some(out);
        self.pending = Some(pending);
        Ok(())
    }

    fn exit_initialization(&mut self, time: f64, log: &dyn Log) -> Result<(), String> {
        self.stale = true;
        self.build()?;
        for w in S::warnings(&self.params) {
            log.warning(&w);
        }
        self.initialized = true;
        self.update(time, log)?;
        let out = self.out();
        if !out.certified && S::mode(&self.params) != Mode::Scc {
            let hu = S::units().barrier;
            log.warning(&format!(
                "the run is not certified from its first sample: h(x0) = {:.4} {hu}, h_e(x0, 0) = {:.4} {hu}, qp_status = {} (mode 2 needs h(x0) >= 0 and a certified input; mode 1 needs h_e(x0, 0) > 0: start the observer from a better initial estimate with a smaller initial error bound, or use a smaller beta)",
                out.h,
                out.h_e,
                (out.qp_status != QpStatus::Solved) as u8
            ));
        }
        Ok(())
    }

    fn do_step(&mut self, time: f64, step: f64, log: &dyn Log) -> Result<(), String> {
        let t_s = S::period(&self.params);
        if step > t_s * (1.0 + dobscc::controller::HOLD_TOLERANCE) {
            return Err(format!(
                "communication step {step} s exceeds T_s = {t_s} s: the sampled-data certificate only covers holds up to T_s; step at most T_s (fmpy coarsens its output grid above 1000 points: pass --output-interval {t_s})"
            ));
        }
        self.take_sample(time, log)
    }

    fn event_period(&self) -> Option<f64> {
        Some(S::period(&self.params))
    }

    fn use_time_events(&mut self, on: bool) {
        self.time_events = on;
    }

    fn time_event(&mut self, time: f64, log: &dyn Log) -> Result<(), String> {
        self.take_sample(time, log)
    }

    /// A sample is evaluated whole (every output checked finite) before anything of it is
    /// committed, and a refused step changes nothing.
    fn steps_atomically() -> bool {
        true
    }

    /// Between samples the controller only holds its input.
    fn hold(&mut self, _time: f64, _step: f64, _log: &dyn Log) -> Result<(), String> {
        Ok(())
    }
    fn save(&self, out: &mut Vec<f64>) {
        out.extend(S::params().iter().map(|p| (p.get)(&self.params)));
        out.extend(&self.measured);
        out.push(self.initialized as u8 as f64);
        match &self.controller {
            Some(c) if self.initialized => {
                out.push(1.0);
                c.save(out);
                out.extend([
                    self.committed.is_some() as u8 as f64,
                    self.inputs_fresh as u8 as f64,
                ]);
                let held = self.committed.unwrap_or(self.out());
                out.extend(held_numbers(&held));
            }
            _ => out.push(0.0),
        }
    }

    /// A state blob is untrusted: parameters are checked like `fmi2SetReal`, the measurements
    /// against their ranges, the controller state by the controller, the held outputs for
    /// finiteness and bounds.
    fn load(&mut self, data: &[f64]) -> Result<(), String> {
        let name = S::info().name;
        let n = S::params().len();
        let n_in = S::inputs().len();
        if data.len() < n + n_in + 2 {
            return Err(format!("serialized {name} state too short"));
        }
        let mut params = S::Params::default();
        for (spec, v) in S::params().iter().zip(&data[..n]) {
            spec.check(*v)?;
            (spec.set)(&mut params, *v);
        }
        S::validate(&params)?;
        let rest = &data[n..];
        let flag = |v: f64, what: &str| match v {
            0.0 => Ok(false),
            1.0 => Ok(true),
            _ => Err(format!(
                "serialized {name} state: {what} flag {v} is not 0 or 1"
            )),
        };
        let mut fresh = Self::new();
        fresh.params = params;
        fresh.measured = rest[..n_in].to_vec();
        check_inputs(S::inputs(), &fresh.measured)
            .map_err(|e| format!("serialized {name} state: {e}"))?;
        let rest = &rest[n_in..];
        fresh.initialized = flag(rest[0], "initialized")?;
        if flag(rest[1], "controller")? {
            let mut ctrl = S::build(&params).map_err(|e| e.to_string())?;
            let body = &rest[2..];
            let held_len = held_len() + 2;
            if body.len() < held_len {
                return Err(format!("serialized {name} controller state too short"));
            }
            let (ctrl_data, tail) = body.split_at(body.len() - held_len);
            ctrl.load(ctrl_data)?;
            let committed = flag(tail[0], "committed")?;
            fresh.inputs_fresh = flag(tail[1], "inputs")?;
            let held = held_from(&tail[2..], ctrl.input_bounds())
                .map_err(|e| format!("serialized {name} state: {e}"))?;
            fresh.committed = committed.then_some(held);
            fresh.controller = Some(ctrl);
            fresh.stale = false;
        } else if rest.len() != 2 {
            return Err(format!("serialized {name} state has the wrong length"));
        }
        *self = fresh;
        Ok(())
    }
}

/// Outputs of a held sample, as saved: every output of [`OUTPUTS`] (the one declaration),
/// then the command and whether the CBF was active (held, not outputs).
fn held_len() -> usize {
    OUTPUTS.len() + 2
}

fn held_numbers(o: &StepOutput) -> Vec<f64> {
    let mut out: Vec<f64> = OUTPUTS.iter().map(|spec| (spec.get)(o)).collect();
    out.extend([o.u_command, o.cbf_active as u8 as f64]);
    out
}

fn held_from(h: &[f64], (u_min, u_max): (f64, f64)) -> Result<StepOutput, String> {
    if h.len() != held_len() || h.iter().any(|v| !v.is_finite()) {
        return Err("held outputs are invalid".into());
    }
    let (outputs, rest) = h.split_at(OUTPUTS.len());
    let flag = |v: f64| v == 0.0 || v == 1.0;
    if !flag(rest[1])
        || OUTPUTS
            .iter()
            .zip(outputs)
            .any(|(spec, v)| spec.is_integer() && !spec.valid(*v))
    {
        return Err("held flags are invalid".into());
    }
    let mut o = StepOutput {
        u_command: rest[0],
        cbf_active: rest[1] != 0.0,
        ..Default::default()
    };
    for (spec, v) in OUTPUTS.iter().zip(outputs) {
        (spec.set)(&mut o, *v);
    }
    if !(u_min <= o.u && o.u <= u_max && u_min <= o.u_command && o.u_command <= u_max) {
        return Err("held input outside the input bounds".into());
    }
    Ok(o)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The held encoding is the output table's: every output and the two held extras come back.
    #[test]
    fn held_outputs_round_trip_through_the_output_table() {
        let o = StepOutput {
            u: 1.5,
            u_command: -2.5,
            u_bar: 3.0,
            d_hat: 4.0,
            h: 5.0,
            h_cert: 4.5,
            h_e: 6.0,
            clf: 7.0,
            delta: 8.0,
            phi: 9.0,
            psi: 10.0,
            e_bound: 11.0,
            qp_status: QpStatus::Infeasible,
            cbf_active: true,
            certified: true,
            ..Default::default()
        };
        let numbers = held_numbers(&o);
        assert_eq!(numbers.len(), held_len());
        let back = held_from(&numbers, (-10.0, 10.0)).unwrap();
        for spec in OUTPUTS {
            assert_eq!((spec.get)(&back), (spec.get)(&o), "{}", spec.name);
        }
        assert_eq!((back.u_command, back.cbf_active), (-2.5, true));
        let mut bad = numbers.clone();
        let flag = OUTPUTS.iter().position(|s| s.is_integer()).unwrap();
        bad[flag] = 0.5;
        assert!(held_from(&bad, (-10.0, 10.0)).is_err());
        assert!(
            held_from(&numbers, (-1.0, 1.0)).is_err(),
            "u beyond the bounds"
        );
    }
}
