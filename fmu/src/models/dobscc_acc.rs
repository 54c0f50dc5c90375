//! DobsccAcc: the ACC controller as an FMU. Inputs v, z, v_l at each communication point;
//! output u depends on them directly (the sample at t_k gives u_k, the zero-order hold (18)).

use dobscc::StepOutput;
use dobscc::params::{
    AccController, AccControllerParams, AccPending, CONTROLLER_INPUTS, CONTROLLER_PARAMS,
    check_measurements,
};
use dobscc::qp::QpStatus;

use super::{input, output, parameter};
use crate::fmi2::{Ctx, FmuModel, Kind, ModelInfo, Variable};

static INFO: ModelInfo = ModelInfo {
    model_name: "DobsccAcc",
    identifier: "DobsccAcc",
    description: "Disturbance-observer-based safety-critical adaptive cruise controller (CBF-CLF QP, nonlinear disturbance observer, sampled-data margin)",
    version: env!("CARGO_PKG_VERSION"),
    default_start: 0.0,
    // 1000 steps of T_s: fmpy doubles its output interval (the communication step) above 1000
    // points, and a step longer than T_s is refused, so `fmpy simulate` runs the FMU as is.
    default_stop: 10.0,
    default_step: 0.01,
};

const FEEDTHROUGH: &[&str] = &["v", "z", "v_l"];

#[derive(Clone)]
pub struct DobsccAcc {
    pub params: AccControllerParams,
    pub v: f64,
    pub z: f64,
    pub v_l: f64,
    controller: Option<AccController>,
    /// Parameters changed since the controller was built (Instantiated / Initialization Mode).
    stale: bool,
    initialized: bool,
    out: Option<StepOutput>,
    pending: Option<AccPending>,
    /// An input was set since the last step: reading outputs takes a new sample.
    inputs_fresh: bool,
    /// Outputs of the last committed sample, reported (held) until new inputs arrive.
    committed: Option<StepOutput>,
}

impl DobsccAcc {
    fn out(&self) -> StepOutput {
        self.out.unwrap_or_default()
    }

    /// Whether the run is certified up to the sample reported now.
    fn certified(&self) -> bool {
        match (&self.out, &self.controller) {
            (Some(o), _) => o.certified,
            (None, Some(c)) => c.certified(),
            (None, None) => true,
        }
    }

    fn sample(&self, time: f64) -> Result<(StepOutput, AccPending), String> {
        let c = self.controller.as_ref().ok_or("controller not built")?;
        check_measurements([self.v, self.z, self.v_l])?;
        c.evaluate(time, self.v, self.z, self.v_l)
            .map_err(|e| format!("t = {time}: {e}"))
    }

    fn build(&mut self) -> Result<&mut AccController, String> {
        if self.controller.is_none() || self.stale {
            self.controller = Some(self.params.build().map_err(|e| e.to_string())?);
            self.stale = false;
        }
        Ok(self.controller.as_mut().expect("just built"))
    }
}

/// A measurement input: setting it marks the inputs fresh, so the next read takes a new sample.
fn measured(
    name: &str,
    unit: &'static str,
    description: &str,
    start: f64,
    get: fn(&DobsccAcc) -> f64,
    field: fn(&mut DobsccAcc) -> &mut f64,
) -> Variable<DobsccAcc> {
    input(name, unit, description, start, get, move |m, x| {
        *field(m) = x;
        m.inputs_fresh = true;
    })
}

impl FmuModel for DobsccAcc {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn variables() -> Vec<Variable<Self>> {
        let d = AccControllerParams::default();
        let fields: [fn(&mut Self) -> &mut f64; 3] = [|m| &mut m.v, |m| &mut m.z, |m| &mut m.v_l];
        let getters: [fn(&Self) -> f64; 3] = [|m| m.v, |m| m.z, |m| m.v_l];
        let mut vars: Vec<Variable<Self>> = CONTROLLER_INPUTS
            .iter()
            .zip(fields.into_iter().zip(getters))
            .map(|(spec, (field, get))| {
                let mut var = measured(
                    spec.name,
                    spec.unit,
                    spec.description,
                    spec.start,
                    get,
                    field,
                );
                (var.min, var.max) = (Some(spec.min), Some(spec.max));
                var
            })
            .collect();
        vars.extend([
            output(
                "u",
                Kind::Real,
                "N",
                "Wheel force to apply over the next step: u = u_bar + k_d d_hat (10) of this sample, or of latency_steps samples ago; held when no input arrived since the last step",
                FEEDTHROUGH,
                |m: &Self| m.out().u,
            ),
            output(
                "u_bar",
                Kind::Real,
                "N",
                "Nominal input from the QP (17)/(29)",
                FEEDTHROUGH,
                |m: &Self| m.out().u_bar,
            ),
            output(
                "d_hat",
                Kind::Real,
                "kg",
                "Disturbance estimate d_hat = C xi_hat of the observer (8), units of dtheta",
                &["v"],
                |m: &Self| m.out().d_hat,
            ),
            output(
                "h",
                Kind::Real,
                "m",
                "Barrier h at the sample (the formula chosen by barrier)",
                FEEDTHROUGH,
                |m: &Self| m.out().h,
            ),
            output(
                "h_e",
                Kind::Real,
                "m",
                "h_e = h - beta e_bar^2 / 2 (12) with the certified error bound e_bar = e_bound (Theorem 1's quantity; mode 2 does not need it)",
                FEEDTHROUGH,
                |m: &Self| m.out().h_e,
            ),
            output(
                "V",
                Kind::Real,
                "m2/s2",
                "CLF V = (v - v_d)^2",
                &["v"],
                |m: &Self| m.out().clf,
            ),
            output(
                "delta",
                Kind::Real,
                "m2/s3",
                "CLF slack delta of the QP",
                FEEDTHROUGH,
                |m: &Self| m.out().delta,
            ),
            output(
                "phi",
                Kind::Real,
                "m/s",
                "Mode 2: the effective margin phi of (21) at the chosen input, Lf h + Lg1 h u_bar + beta_c h - psi; 0 otherwise",
                FEEDTHROUGH,
                |m: &Self| m.out().phi,
            ),
            output(
                "e_bound",
                Kind::Real,
                "kg",
                "Certified bound on |dtheta - d_hat| at the sample",
                &[],
                |m: &Self| m.out().e_bound,
            ),
            output(
                "qp_status",
                Kind::Integer,
                "1",
                "0 = QP solved, 1 = no certified input: fallback applied (mode 2: the input with the largest certificate, full braking for the ACC)",
                FEEDTHROUGH,
                |m: &Self| (m.out().qp_status != QpStatus::Solved) as i32 as f64,
            ),
            output(
                "precondition_ok",
                Kind::Integer,
                "1",
                "1 while the run is certified from its first sample: mode 2, h(x0) >= 0, every sample so far had a certified input (no fallback) and every measured disturbance integral was consistent with the declared class; mode 1, Theorem 1's precondition h_e(x0, 0) > 0; mode 0, always 0 (SCC makes no claim under a disturbance)",
                FEEDTHROUGH,
                |m: &Self| m.certified() as i32 as f64,
            ),
        ]);
        for spec in CONTROLLER_PARAMS {
            vars.push(parameter(
                spec,
                &d,
                |m: &Self| &m.params,
                |m| &mut m.params,
                |m| m.stale = true,
            ));
        }
        vars.push(output(
            "psi",
            Kind::Real,
            "m/s",
            "Mode 2: psi(u_bar), the certified lower bound on h' + beta_c h over the hold (>= 0 when qp_status = 0); 0 otherwise",
            FEEDTHROUGH,
            |m: &Self| m.out().psi,
        ));
        vars
    }

    fn new() -> Self {
        Self {
            params: AccControllerParams::default(),
            v: 20.0,
            z: 100.0,
            v_l: 14.0,
            controller: None,
            stale: true,
            initialized: false,
            out: None,
            pending: None,
            inputs_fresh: false,
            committed: None,
        }
    }

    fn validate(&self) -> Result<(), String> {
        self.params.validate()
    }

    fn tunables_changed(&mut self, ctx: &mut Ctx) -> Result<(), String> {
        // v_d, sigma, mu and H change the QP only; the observer and its history stay.
        let p = self.params;
        if let Some(c) = self.controller.as_mut() {
            c.tune(&p);
            ctx.event(&format!(
                "tuned: v_d = {}, sigma = {}, mu = {}, H = {}",
                p.v_d, p.sigma, p.mu, p.h_weight
            ));
        }
        self.stale = false;
        Ok(())
    }

    fn update(&mut self, time: f64, _ctx: &mut Ctx) -> Result<(), String> {
        if !self.initialized {
            self.build()?;
        }
        let c = self.controller.as_ref().ok_or("controller not built")?;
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

    fn exit_initialization(&mut self, time: f64, ctx: &mut Ctx) -> Result<(), String> {
        self.stale = true;
        self.build()?;
        for w in self.params.warnings() {
            ctx.warning(&w);
        }
        self.initialized = true;
        self.update(time, ctx)?;
        let out = self.out();
        if !out.certified && self.params.mode() != dobscc::Mode::Scc {
            ctx.warning(&format!(
                "the run is not certified from its first sample: h(x0) = {:.4} m, h_e(x0, 0) = {:.4} m, qp_status = {} (mode 2 needs h(x0) >= 0 and a certified input; mode 1 needs h_e(x0, 0) > 0: set xi_hat0_1/xi_hat0_2 and xi_err0_max to a better initial estimate, or a smaller beta)",
                out.h,
                out.h_e,
                (out.qp_status != QpStatus::Solved) as u8
            ));
        }
        Ok(())
    }

    fn do_step(&mut self, time: f64, step: f64, ctx: &mut Ctx) -> Result<(), String> {
        let t_s = self.params.t_s;
        if step > t_s * (1.0 + 1e-6) {
            return Err(format!(
                "communication step {step} s exceeds T_s = {t_s} s: the sampled-data certificate only covers holds up to T_s"
            ));
        }
        // The sample of this communication point: evaluated at the first read after the inputs
        // were set, or now (no read, or held outputs read without new inputs).
        let (out, pending) = match self.pending.take() {
            Some(p) => (self.out(), p),
            None => {
                let (o, p) = self.sample(time)?;
                self.out = Some(o);
                (o, p)
            }
        };
        if out.qp_status != QpStatus::Solved {
            ctx.warning(&format!(
                "t = {time}: no certified input, fallback u = {:.1} N applied (h = {:.4} m)",
                out.u, out.h
            ));
        }
        let controller = self.controller.as_mut().ok_or("controller not built")?;
        if out.class_violation && controller.certified() {
            ctx.warning(&format!(
                "t = {time}: the measured disturbance integral is inconsistent with the declared class (bias + harmonic of omega within d_bias_max, d_max): the run is no longer certified"
            ));
        }
        controller.commit(pending);
        self.committed = Some(out);
        self.inputs_fresh = false;
        ctx.debug(&format!(
            "t = {time}: u = {:.3} N, h = {:.4} m, psi = {:.4} m/s",
            out.u, out.h, out.psi
        ));
        Ok(())
    }

    fn save(&self, out: &mut Vec<f64>) {
        out.extend(CONTROLLER_PARAMS.iter().map(|p| (p.get)(&self.params)));
        out.extend([self.v, self.z, self.v_l, self.initialized as u8 as f64]);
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
    /// against their ranges, the controller state by `Controller::restore`, the held outputs for
    /// finiteness and bounds.
    fn load(&mut self, data: &[f64]) -> Result<(), String> {
        let n = CONTROLLER_PARAMS.len();
        if data.len() < n + 5 {
            return Err("serialized DobsccAcc state too short".into());
        }
        let mut params = AccControllerParams::default();
        for (spec, v) in CONTROLLER_PARAMS.iter().zip(&data[..n]) {
            spec.check(*v)?;
            (spec.set)(&mut params, *v);
        }
        params.validate()?;
        let rest = &data[n..];
        let flag = |v: f64, what: &str| match v {
            0.0 => Ok(false),
            1.0 => Ok(true),
            _ => Err(format!(
                "serialized DobsccAcc state: {what} flag {v} is not 0 or 1"
            )),
        };
        let mut fresh = Self::new();
        fresh.params = params;
        (fresh.v, fresh.z, fresh.v_l) = (rest[0], rest[1], rest[2]);
        for (spec, v) in CONTROLLER_INPUTS.iter().zip(&rest[..3]) {
            if !(spec.min <= *v && *v <= spec.max) {
                return Err(format!(
                    "serialized DobsccAcc state: input {} = {v} outside [{}, {}]",
                    spec.name, spec.min, spec.max
                ));
            }
        }
        fresh.initialized = flag(rest[3], "initialized")?;
        if flag(rest[4], "controller")? {
            let mut ctrl = params.build().map_err(|e| e.to_string())?;
            let body = &rest[5..];
            let held_len = HELD_LEN + 2;
            if body.len() < held_len {
                return Err("serialized DobsccAcc controller state too short".into());
            }
            let (ctrl_data, tail) = body.split_at(body.len() - held_len);
            ctrl.load(ctrl_data)?;
            let committed = flag(tail[0], "committed")?;
            fresh.inputs_fresh = flag(tail[1], "inputs")?;
            let held = held_from(&tail[2..], &params)?;
            fresh.committed = committed.then_some(held);
            fresh.controller = Some(ctrl);
            fresh.stale = false;
        } else if rest.len() != 5 {
            return Err("serialized DobsccAcc state has the wrong length".into());
        }
        *self = fresh;
        Ok(())
    }
}

/// Outputs of a held sample, as saved.
const HELD_LEN: usize = 13;

fn held_numbers(o: &StepOutput) -> [f64; HELD_LEN] {
    [
        o.u,
        o.u_command,
        o.u_bar,
        o.d_hat,
        o.h,
        o.h_e,
        o.clf,
        o.delta,
        o.phi,
        o.psi,
        o.e_bound,
        (o.qp_status != QpStatus::Solved) as u8 as f64 + 2.0 * o.cbf_active as u8 as f64,
        o.certified as u8 as f64,
    ]
}

fn held_from(h: &[f64], params: &AccControllerParams) -> Result<StepOutput, String> {
    if h.len() != HELD_LEN || h.iter().any(|v| !v.is_finite()) {
        return Err("serialized DobsccAcc held outputs are invalid".into());
    }
    let (u_min, u_max) = dobscc::model::ControlAffine::<3>::input_bounds(&params.model());
    if !(u_min <= h[0] && h[0] <= u_max && u_min <= h[1] && h[1] <= u_max) {
        return Err("serialized DobsccAcc held input outside the input bounds".into());
    }
    let flags = h[11];
    if !(flags == 0.0 || flags == 1.0 || flags == 2.0 || flags == 3.0)
        || !(h[12] == 0.0 || h[12] == 1.0)
    {
        return Err("serialized DobsccAcc held flags are invalid".into());
    }
    Ok(StepOutput {
        u: h[0],
        u_command: h[1],
        u_bar: h[2],
        d_hat: h[3],
        h: h[4],
        h_e: h[5],
        clf: h[6],
        delta: h[7],
        phi: h[8],
        psi: h[9],
        e_bound: h[10],
        qp_status: if flags as u8 & 1 != 0 {
            QpStatus::Infeasible
        } else {
            QpStatus::Solved
        },
        cbf_active: flags as u8 & 2 != 0,
        certified: h[12] != 0.0,
        ..Default::default()
    })
}
