//! DobsccAcc: the ACC controller as an FMU. Inputs v, z, v_l at each communication point;
//! output u depends on them directly (the sample at t_k gives u_k, SPEC section 3).

use dobscc::nalgebra::{Vector2, Vector3};
use dobscc::params::{AccController, AccControllerParams, CONTROLLER_PARAMS};
use dobscc::qp::QpStatus;
use dobscc::{StepOutput, controller::Pending};

use super::{input, output, parameter};
use crate::fmi2::{Ctx, FmuModel, Kind, ModelInfo, Variable};

static INFO: ModelInfo = ModelInfo {
    model_name: "DobsccAcc",
    identifier: "DobsccAcc",
    description: "Disturbance-observer-based safety-critical adaptive cruise controller (CBF-CLF QP, nonlinear disturbance observer, sampled-data margin)",
    version: env!("CARGO_PKG_VERSION"),
    default_start: 0.0,
    default_stop: 20.0,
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
    pending: Option<Pending<3, 2, f64>>,
    /// An input was set since the last step: reading outputs takes a new sample.
    inputs_fresh: bool,
    /// Outputs of the last committed sample, reported (held) until new inputs arrive.
    committed: Option<StepOutput>,
    /// h_e(x0, 0) of the first committed sample (Theorem 1 precondition).
    he0: Option<f64>,
}

impl DobsccAcc {
    fn out(&self) -> StepOutput {
        self.out.unwrap_or_default()
    }

    fn precondition(&self) -> f64 {
        self.he0.unwrap_or(self.out().h_e)
    }

    fn sample(&self, time: f64) -> Result<(StepOutput, Pending<3, 2, f64>), String> {
        let c = self.controller.as_ref().ok_or("controller not built")?;
        c.evaluate(time, &Vector3::new(0.0, self.v, self.z), &self.v_l)
            .map_err(|e| e.to_string())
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
        let mut vars = vec![
            measured(
                "v",
                "m/s",
                "Measured follower speed",
                20.0,
                |m| m.v,
                |m| &mut m.v,
            ),
            measured(
                "z",
                "m",
                "Measured gap to the lead vehicle",
                100.0,
                |m| m.z,
                |m| &mut m.z,
            ),
            measured(
                "v_l",
                "m/s",
                "Measured lead vehicle speed",
                14.0,
                |m| m.v_l,
                |m| &mut m.v_l,
            ),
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
                "Barrier h(x) = z - T_h v - (v - v_l)^2 / (2 c_d g) at the sample",
                FEEDTHROUGH,
                |m: &Self| m.out().h,
            ),
            output(
                "h_e",
                Kind::Real,
                "m",
                "h_e = h - beta e_bar^2 / 2 with the certified decaying error bound (12)",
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
                "Sampled-data margin phi(x_k, T) of (21) (mode 2; 0 otherwise)",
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
                "0 = QP solved, 1 = QP infeasible and fallback (full braking) applied",
                FEEDTHROUGH,
                |m: &Self| (m.out().qp_status != QpStatus::Solved) as i32 as f64,
            ),
            output(
                "precondition_ok",
                Kind::Integer,
                "1",
                "1 when Theorem 1's precondition h_e(x0, 0) > 0 holds at the first sample, else 0",
                FEEDTHROUGH,
                |m: &Self| (m.precondition() > 0.0) as i32 as f64,
            ),
        ];
        for spec in CONTROLLER_PARAMS {
            vars.push(parameter(
                spec,
                &d,
                |m: &Self| &m.params,
                |m| &mut m.params,
                |m| m.stale = true,
            ));
        }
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
            he0: None,
        }
    }

    fn validate(&self) -> Result<(), String> {
        self.params.validate()
    }

    fn tunables_changed(&mut self, ctx: &mut Ctx) -> Result<(), String> {
        // v_d, sigma, mu and H change the QP only; the observer and its history stay.
        let p = self.params;
        if let Some(c) = self.controller.as_mut() {
            c.model.v_d = p.v_d;
            c.config.sigma = p.sigma;
            c.config.mu = p.mu;
            c.config.h_weight = p.h_weight;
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
        self.initialized = true;
        self.update(time, ctx)?;
        let c = self.controller.as_ref().expect("built");
        let h_e = self.out().h_e;
        if self.params.mode() != dobscc::Mode::Scc && h_e <= 0.0 {
            ctx.warning(&format!(
                "Theorem 1 precondition fails: h_e(x0, 0) = {h_e:.4} m <= 0 (h = {:.4} m, certified error bound {:.2} = kappa {:.3} x xi_err0_max {}); set xi_hat0_1/xi_hat0_2 and xi_err0_max to a better initial estimate, or a smaller beta",
                self.out().h,
                self.out().e_bound,
                c.envelope_kappa(),
                self.params.xi_err0_max
            ));
        }
        Ok(())
    }

    fn do_step(&mut self, time: f64, step: f64, ctx: &mut Ctx) -> Result<(), String> {
        let t_s = self.params.t_s;
        if step > t_s * (1.0 + 1e-6) {
            return Err(format!(
                "communication step {step} s exceeds T_s = {t_s} s: the sampled-data margin phi only covers holds up to T_s"
            ));
        }
        // The sample of this communication point: evaluated at the first read after the inputs
        // were set, or now (no read, or held outputs read without new inputs).
        let (out, pending) = match self.pending.take() {
            Some(p) => (self.out(), p),
            None => self.sample(time)?,
        };
        if out.qp_status != QpStatus::Solved {
            ctx.warning(&format!(
                "t = {time}: QP infeasible, fallback u = {:.1} N applied",
                out.u
            ));
        }
        self.he0.get_or_insert(out.h_e);
        self.controller
            .as_mut()
            .ok_or("controller not built")?
            .commit(pending);
        self.committed = Some(out);
        self.inputs_fresh = false;
        ctx.debug(&format!(
            "t = {time}: u = {:.3} N, h = {:.4} m, phi = {:.4}",
            out.u, out.h, out.phi
        ));
        Ok(())
    }

    fn save(&self, out: &mut Vec<f64>) {
        out.extend(CONTROLLER_PARAMS.iter().map(|p| (p.get)(&self.params)));
        out.extend([self.v, self.z, self.v_l, self.initialized as u8 as f64]);
        out.extend([self.he0.is_some() as u8 as f64, self.he0.unwrap_or(0.0)]);
        match &self.controller {
            Some(c) if self.initialized => {
                let s = c.snapshot();
                out.extend([1.0, s.t0.is_some() as u8 as f64, s.t0.unwrap_or(0.0)]);
                let (t, x, w, u) = s
                    .last
                    .unwrap_or((0.0, Vector3::new(0.0, 0.0, 0.0), 0.0, 0.0));
                out.extend([s.last.is_some() as u8 as f64, t, x[0], x[1], x[2], w, u]);
                out.extend([s.xi_hat[0], s.xi_hat[1], s.observer_period, s.quad_max]);
                out.extend(s.commands);
                out.push(s.count as f64);
                let held = self.committed.unwrap_or(self.out());
                out.extend([
                    self.committed.is_some() as u8 as f64,
                    self.inputs_fresh as u8 as f64,
                ]);
                out.extend([
                    held.u,
                    held.u_command,
                    held.u_bar,
                    held.d_hat,
                    held.h,
                    held.h_e,
                    held.clf,
                ]);
                out.extend([
                    held.delta,
                    held.phi,
                    held.e_bound,
                    (held.qp_status != QpStatus::Solved) as u8 as f64,
                ]);
                out.push(held.cbf_active as u8 as f64);
            }
            _ => out.push(0.0),
        }
    }

    fn load(&mut self, data: &[f64]) -> Result<(), String> {
        let n = CONTROLLER_PARAMS.len();
        if data.len() < n + 7 {
            return Err("serialized DobsccAcc state too short".into());
        }
        let mut params = AccControllerParams::default();
        for (spec, v) in CONTROLLER_PARAMS.iter().zip(&data[..n]) {
            spec.check(*v)?;
            (spec.set)(&mut params, *v);
        }
        params.validate()?;
        let rest = &data[n..];
        let mut fresh = Self::new();
        fresh.params = params;
        (fresh.v, fresh.z, fresh.v_l) = (rest[0], rest[1], rest[2]);
        fresh.initialized = rest[3] != 0.0;
        fresh.he0 = (rest[4] != 0.0).then_some(rest[5]);
        if rest[6] != 0.0 {
            let c = &rest[7..];
            if c.len() != 13 + 6 + 2 + 12 {
                return Err("serialized DobsccAcc controller state has the wrong length".into());
            }
            let mut ctrl = params.build().map_err(|e| e.to_string())?;
            let snapshot = dobscc::controller::ControllerSnapshot {
                t0: (c[0] != 0.0).then_some(c[1]),
                last: (c[2] != 0.0).then_some((c[3], Vector3::new(c[4], c[5], c[6]), c[7], c[8])),
                xi_hat: Vector2::new(c[9], c[10]),
                observer_period: c[11],
                quad_max: c[12],
                commands: [c[13], c[14], c[15], c[16], c[17]],
                count: c[18] as usize,
            };
            if c.iter().any(|v| !v.is_finite()) || !(snapshot.observer_period > 0.0) || c[18] < 0.0
            {
                return Err("serialized DobsccAcc controller state holds invalid numbers".into());
            }
            let h = &c[21..];
            fresh.inputs_fresh = c[20] != 0.0;
            fresh.committed = (c[19] != 0.0).then_some(StepOutput {
                u: h[0],
                u_command: h[1],
                u_bar: h[2],
                d_hat: h[3],
                h: h[4],
                h_e: h[5],
                clf: h[6],
                delta: h[7],
                phi: h[8],
                e_bound: h[9],
                qp_status: if h[10] != 0.0 {
                    QpStatus::Infeasible
                } else {
                    QpStatus::Solved
                },
                cbf_active: h[11] != 0.0,
                ..Default::default()
            });
            ctrl.restore(&snapshot).map_err(|e| e.to_string())?;
            fresh.controller = Some(ctrl);
            fresh.stale = false;
        } else if rest.len() != 7 {
            return Err("serialized DobsccAcc state has the wrong length".into());
        }
        *self = fresh;
        Ok(())
    }
}
