//! The native closed loop: the ACC vehicle (follower, lead speed profile, disturbance) integrated
//! with RK4 sub-steps, the controller sampling at period T and its input held in between (18).
//! The minimum of h over each period is taken over every sub-step point, so violations between
//! samples are seen.

use nalgebra::vector;

use crate::model::acc::{AccState, P, V, Z};
use crate::params::{AccControllerParams, AccVehicleParams};
use crate::qp::QpStatus;

/// The plant: x = [p, v, z] under `v' = (-F_r + u + g dtheta) / m`, `z' = v_l(t) - v`.
#[derive(Clone, Debug, PartialEq)]
pub struct AccVehicle {
    pub params: AccVehicleParams,
    pub x: AccState,
}

impl AccVehicle {
    pub fn new(params: AccVehicleParams) -> Self {
        let x = vector![params.p0, params.v0, params.z0];
        Self { params, x }
    }

    /// Lead vehicle speed at time t: constant, or braking at `brake_decel` from `brake_t0` down to
    /// `v_l_min`.
    pub fn lead_speed(&self, t: f64) -> f64 {
        let p = &self.params;
        if p.lead_profile == 1.0 && t > p.brake_t0 {
            (p.v_l0 - p.brake_decel * (t - p.brake_t0)).max(p.v_l_min.min(p.v_l0))
        } else {
            p.v_l0
        }
    }

    /// The true disturbance dtheta(t) = dist_bias + dist_amp cos(2 pi dist_freq t).
    pub fn disturbance(&self, t: f64) -> f64 {
        let p = &self.params;
        p.dist_bias + p.dist_amp * (2.0 * std::f64::consts::PI * p.dist_freq * t).cos()
    }

    /// Safety function h with the vehicle's own T_h and c_d.
    pub fn barrier(&self, x: &AccState, t: f64) -> f64 {
        let p = &self.params;
        let dv = x[V] - self.lead_speed(t);
        x[Z] - p.t_h * x[V] - dv * dv / (2.0 * p.c_d * p.g)
    }

    pub fn h(&self, t: f64) -> f64 {
        self.barrier(&self.x, t)
    }

    fn rhs(&self, t: f64, x: &AccState, u: f64) -> AccState {
        let p = &self.params;
        let drag = p.f0 + p.f1 * x[V] + p.f2 * x[V] * x[V];
        vector![
            x[V],
            (-drag + u + p.g * self.disturbance(t)) / p.m,
            self.lead_speed(t) - x[V]
        ]
    }

    /// Integrates from `t` over `dt` with the input held at `u`; returns (min h, time of min h)
    /// over the sub-step points, the start included.
    pub fn advance(&mut self, t: f64, dt: f64, u: f64) -> (f64, f64) {
        let mut best = (self.h(t), t);
        if !(dt > 0.0) {
            return best;
        }
        let n = (dt / self.params.max_substep).ceil().max(1.0) as usize;
        let hs = dt / n as f64;
        let mut x = self.x;
        for i in 0..n {
            let ti = t + hs * i as f64;
            let k1 = self.rhs(ti, &x, u);
            let k2 = self.rhs(ti + 0.5 * hs, &(x + k1 * (0.5 * hs)), u);
            let k3 = self.rhs(ti + 0.5 * hs, &(x + k2 * (0.5 * hs)), u);
            let k4 = self.rhs(ti + hs, &(x + k3 * hs), u);
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (hs / 6.0);
            let t_end = if i + 1 == n { t + dt } else { ti + hs };
            let h = self.barrier(&x, t_end);
            if h < best.0 {
                best = (h, t_end);
            }
        }
        self.x = x;
        best
    }
}

/// One sample of the closed loop; `h_min` is over the hold that starts at `t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    pub t: f64,
    pub p: f64,
    pub v: f64,
    pub z: f64,
    pub v_l: f64,
    pub u: f64,
    pub u_bar: f64,
    pub dtheta: f64,
    pub d_hat: f64,
    pub h: f64,
    pub h_min: f64,
    pub h_e: f64,
    pub clf: f64,
    pub delta: f64,
    pub phi: f64,
    pub e_bound: f64,
    pub qp_status: QpStatus,
    pub cbf_active: bool,
}

pub const CSV_HEADER: &str =
    "t,p,v,z,v_l,u,u_bar,dtheta,d_hat,h,h_min,h_e,V,delta,phi,e_bound,qp_status,cbf_active";

impl Row {
    pub fn csv(&self) -> String {
        let status = match self.qp_status {
            QpStatus::Solved => 0,
            _ => 1,
        };
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            self.t,
            self.p,
            self.v,
            self.z,
            self.v_l,
            self.u,
            self.u_bar,
            self.dtheta,
            self.d_hat,
            self.h,
            self.h_min,
            self.h_e,
            self.clf,
            self.delta,
            self.phi,
            self.e_bound,
            status,
            self.cbf_active as u8
        )
    }
}

/// What a run shows.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub mode: &'static str,
    pub period: f64,
    pub min_h: f64,
    pub t_min_h: f64,
    pub final_v: f64,
    pub final_z: f64,
    pub u_min: f64,
    pub u_max: f64,
    pub qp_infeasible_steps: usize,
    /// h_e(x0, 0) with the controller's certified error bound (Theorem 1 precondition).
    pub he0: f64,
    /// h(x0) - beta e(0)^2 / 2 with the true initial error, the paper's V_e.
    pub he0_paper: f64,
    pub precondition_holds: bool,
    pub max_abs_e_after_2s: f64,
    /// Samples where |d - d_hat| exceeded the certified bound e_bar.
    pub e_bound_violations: usize,
    /// First sample time at which the CBF constraint is active, if ever.
    pub t_cbf_active: Option<f64>,
}

impl Summary {
    pub fn json(&self) -> String {
        let num = |v: f64| {
            if v.is_finite() {
                format!("{v}")
            } else {
                "null".into()
            }
        };
        format!(
            concat!(
                "{{\"mode\":\"{}\",\"T_s\":{},\"min_h\":{},\"t_min_h\":{},\"final_v\":{},\"final_z\":{},",
                "\"u_min\":{},\"u_max\":{},\"qp_infeasible_steps\":{},\"he0\":{},\"he0_paper\":{},",
                "\"precondition_holds\":{},\"max_abs_e_after_2s\":{},\"e_bound_violations\":{},\"t_cbf_active\":{}}}"
            ),
            self.mode,
            num(self.period),
            num(self.min_h),
            num(self.t_min_h),
            num(self.final_v),
            num(self.final_z),
            num(self.u_min),
            num(self.u_max),
            self.qp_infeasible_steps,
            num(self.he0),
            num(self.he0_paper),
            self.precondition_holds,
            num(self.max_abs_e_after_2s),
            self.e_bound_violations,
            self.t_cbf_active.map_or("null".into(), num),
        )
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct SimResult {
    pub rows: Vec<Row>,
    pub summary: Summary,
}

/// Runs the closed loop for `t_end` seconds at the controller's period T_s.
pub fn simulate(
    ctrl: &AccControllerParams,
    veh: &AccVehicleParams,
    t_end: f64,
) -> Result<SimResult, String> {
    ctrl.validate()?;
    veh.validate()?;
    if !(t_end.is_finite() && t_end > 0.0) {
        return Err(format!("t_end = {t_end} must be finite and > 0"));
    }
    let mut controller = ctrl.build().map_err(|e| e.to_string())?;
    let mut plant = AccVehicle::new(*veh);
    let period = ctrl.t_s;
    let steps = (t_end / period - 1e-9).ceil().max(1.0) as usize;
    let mut rows = Vec::with_capacity(steps);
    let (mut min_h, mut t_min_h) = (f64::INFINITY, 0.0);
    let mut t = 0.0;
    for _ in 0..steps {
        // The hold is exactly T_s (shorter only at the end) and the clock advances by t + dt, as
        // an FMI master steps an FMU (which ends each step at exactly t + h).
        let dt = period.min(t_end - t);
        let v_l = plant.lead_speed(t);
        let x = plant.x;
        let out = controller
            .step(t, &vector![0.0, x[V], x[Z]], &v_l)
            .map_err(|e| e.to_string())?;
        let (h_min, t_h) = plant.advance(t, dt, out.u);
        if h_min < min_h {
            (min_h, t_min_h) = (h_min, t_h);
        }
        rows.push(Row {
            t,
            p: x[P],
            v: x[V],
            z: x[Z],
            v_l,
            u: out.u,
            u_bar: out.u_bar,
            dtheta: plant.disturbance(t),
            d_hat: out.d_hat,
            h: out.h,
            h_min,
            h_e: out.h_e,
            clf: out.clf,
            delta: out.delta,
            phi: out.phi,
            e_bound: out.e_bound,
            qp_status: out.qp_status,
            cbf_active: out.cbf_active,
        });
        t += dt;
    }
    let first = rows[0];
    let e0 = first.dtheta - first.d_hat;
    let summary = Summary {
        mode: ctrl.mode().name(),
        period,
        min_h,
        t_min_h,
        final_v: plant.x[V],
        final_z: plant.x[Z],
        u_min: rows.iter().map(|r| r.u).fold(f64::INFINITY, f64::min),
        u_max: rows.iter().map(|r| r.u).fold(f64::NEG_INFINITY, f64::max),
        qp_infeasible_steps: rows
            .iter()
            .filter(|r| r.qp_status != QpStatus::Solved)
            .count(),
        he0: first.h_e,
        he0_paper: first.h - 0.5 * ctrl.beta * e0 * e0,
        precondition_holds: first.h_e > 0.0,
        max_abs_e_after_2s: rows
            .iter()
            .filter(|r| r.t >= 2.0)
            .map(|r| (r.dtheta - r.d_hat).abs())
            .fold(0.0, f64::max),
        e_bound_violations: rows
            .iter()
            .filter(|r| (r.dtheta - r.d_hat).abs() > r.e_bound * (1.0 + 1e-9) + 1e-9)
            .count(),
        t_cbf_active: rows.iter().find(|r| r.cbf_active).map(|r| r.t),
    };
    Ok(SimResult { rows, summary })
}
