//! The ACC's native closed loop: the vehicle (follower, lead speed profile, disturbance)
//! integrated with RK4 sub-steps, the controller sampling at period T and its input held in
//! between (18). The minimum of h over each period is taken over every sub-step point, so
//! violations between samples are seen.

use nalgebra::vector;

use super::model::{AccState, P, V, Z};
use super::params::{AccControllerParams, AccVehicleParams};
use crate::controller::StepOutput;
use crate::params::{InputSpec, Invalid};
use crate::qp::QpStatus;
use crate::setup::{PlantOutput, PlantSetup, SetupInfo};
use crate::sim::{Wave, json_number, rk4_harmonic_hold, time_text};

/// Largest number of RK4 sub-steps in one call of [`AccVehicle::advance`]: a step that would need
/// more is refused (bounded work per call, whatever the step and `max_substep`).
pub const MAX_SUBSTEPS: f64 = 2e6;

/// Speed (m/s) below which the follower counts as stopped in [`HoldReport::z_min_stopped`].
pub const STOPPED: f64 = 0.1;

/// Largest speed (m/s) the plant integrates; beyond it the input was beyond reason.
pub const MAX_SPEED: f64 = 1e4;

/// The plant: x = [p, v, z] under `v' = (-F_r + u + g dtheta) / m`, `z' = v_l(t) - v`, with the
/// follower held by its brakes at v = 0 while the net force pushes it backwards.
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

    /// Lead vehicle speed at time t (the profiles of `lead_profile`; the new lead's after a
    /// cut-in).
    pub fn lead_speed(&self, t: f64) -> f64 {
        let p = &self.params;
        let before = LeadProfile {
            profile: p.lead_profile,
            v_l0: p.v_l0,
            v_l_min: p.v_l_min,
            brake_t0: p.brake_t0,
            brake_decel: p.brake_decel,
            accel: p.lead_accel,
            hold: p.lead_hold,
            ramp: 0.0,
        }
        .speed(t);
        self.cut_in().speed(t, before)
    }

    pub fn cut_in(&self) -> CutIn {
        let p = &self.params;
        CutIn {
            gap: p.cut_in_gap,
            t: p.cut_in_t,
            v: p.cut_in_v,
        }
    }

    /// The true disturbance dtheta(t) = dist_bias + dist_amp cos(2 pi dist_freq t + dist_phase).
    pub fn disturbance(&self, t: f64) -> f64 {
        self.wave().at(t)
    }

    fn wave(&self) -> Wave {
        let p = &self.params;
        Wave {
            bias: p.dist_bias,
            amp: p.dist_amp,
            freq: p.dist_freq,
            phase: p.dist_phase,
        }
    }

    /// Safety function h with the vehicle's own constants (`barrier` selects the formula).
    #[inline]
    pub fn barrier(&self, x: &AccState, t: f64) -> f64 {
        self.barrier_with_lead(x, self.lead_speed(t))
    }

    /// [`Self::barrier`] with the lead's speed given.
    fn barrier_with_lead(&self, x: &AccState, v_l: f64) -> f64 {
        let p = &self.params;
        if p.barrier == 0.0 {
            let dv = x[V] - v_l;
            x[Z] - p.t_h * x[V] - dv * dv / (2.0 * p.c_d * p.g)
        } else {
            x[Z] - p.d_standstill - p.t_h * x[V] - x[V] * x[V] / (2.0 * p.braking_decel())
                + v_l * v_l / (2.0 * p.a_lead_max)
        }
    }

    pub fn h(&self, t: f64) -> f64 {
        self.barrier(&self.x, t)
    }

    /// Integrates from `t` over `dt` with the input held at `u`; returns what the hold showed
    /// over the sub-step points, the start included. Refuses (leaving the state unchanged) a
    /// step that needs more than [`MAX_SUBSTEPS`] sub-steps or leaves the numeric range.
    pub fn advance(&mut self, t: f64, dt: f64, u: f64) -> Result<HoldReport, String> {
        self.advance_decaying(t, dt, u, 0.0)
    }

    /// [`Self::advance`], also reporting `min (h(t) - h(t_k) exp(-beta_c (t - t_k)))` over the
    /// sub-step points: a certified hold (psi >= 0, h' + beta_c h >= 0 throughout) keeps it >= 0.
    /// A cut-in inside the step splits it: the gap jumps at cut_in_t (the decay margin is the
    /// one before the jump, where the old lead's certificate ended).
    pub fn advance_decaying(
        &mut self,
        t: f64,
        dt: f64,
        u: f64,
        beta_c: f64,
    ) -> Result<HoldReport, String> {
        let Some(tc) = self.cut_in().within(t, dt) else {
            return self.advance_piece((t, dt), u, beta_c);
        };
        let mut before = self.clone();
        before.params.cut_in_gap = 0.0;
        let first = before.advance_piece((t, tc - t), u, beta_c)?;
        let mut after = self.clone();
        after.x = before.x;
        after.x[Z] = self.params.cut_in_gap;
        let second = after.advance_piece((tc, t + dt - tc), u, beta_c)?;
        *self = after;
        Ok(first.then(&second))
    }

    /// One piece `(t, dt)` of a step with no cut-in inside it.
    fn advance_piece(
        &mut self,
        (t, dt): (f64, f64),
        u: f64,
        beta_c: f64,
    ) -> Result<HoldReport, String> {
        let h_k = self.h(t);
        let mut best = HoldReport {
            decay_margin: f64::INFINITY,
            h_min: self.h(t),
            t_h_min: t,
            z_min: self.x[Z],
            z_min_stopped: if self.x[V] <= 0.0 {
                self.x[Z]
            } else {
                f64::INFINITY
            },
            lead_changed: false,
        };
        if !(dt > 0.0) {
            return Ok(best);
        }
        if !u.is_finite() || !t.is_finite() || !dt.is_finite() {
            return Err(format!("input u = {u} or step {t} + {dt} is not finite"));
        }
        let count = (dt / self.params.max_substep).ceil().max(1.0);
        if !(count <= MAX_SUBSTEPS) {
            return Err(format!(
                "step of {dt} s needs {count:.3e} RK4 sub-steps of at most max_substep = {} s, more than {MAX_SUBSTEPS:.0e}",
                self.params.max_substep
            ));
        }
        let n = count as usize;
        let p = &self.params;
        // Held by the brakes at v = 0 while the net force pushes backwards: standstill is not the
        // model (30) any more.
        let rhs = |t: f64, x: &AccState, dtheta: f64| {
            let v = x[V].max(0.0);
            let drag = p.f0 + p.f1 * v + p.f2 * v * v;
            let mut accel = (-drag + u + p.g * dtheta) / p.m;
            if x[V] <= 0.0 && accel < 0.0 {
                accel = 0.0;
            }
            vector![v, accel, self.lead_speed(t) - v]
        };
        let decay_step = (-beta_c * (dt / n as f64)).exp();
        let mut decay = 1.0;
        let x = rk4_harmonic_hold(&self.x, (t, dt, n), self.wave(), rhs, |t_end, x| {
            x[V] = x[V].max(0.0);
            if !(x.iter().all(|v| v.is_finite()) && x[V] <= MAX_SPEED) {
                return Err(format!(
                    "the vehicle state left the numeric range (v = {}) under u = {u} N",
                    x[V]
                ));
            }
            let v_l = self.lead_speed(t_end);
            let h = self.barrier_with_lead(x, v_l);
            decay *= decay_step;
            best.decay_margin = best.decay_margin.min(h - h_k * decay);
            if h < best.h_min {
                (best.h_min, best.t_h_min) = (h, t_end);
            }
            best.z_min = best.z_min.min(x[Z]);
            if x[V] <= STOPPED && v_l <= 0.0 {
                best.z_min_stopped = best.z_min_stopped.min(x[Z]);
            }
            Ok(())
        })?;
        self.x = x;
        Ok(best)
    }
}

/// A car cutting in (rows `cut_in_gap`, `cut_in_t`, `cut_in_v`): at `t` the lead is replaced
/// by one `gap` ahead of the follower, driving on at `v`. `gap = 0`: none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CutIn {
    pub gap: f64,
    pub t: f64,
    pub v: f64,
}

impl CutIn {
    fn active(&self) -> bool {
        self.gap > 0.0
    }
    /// The lead's speed at `s`, `before` the old lead's.
    pub fn speed(&self, s: f64, before: f64) -> f64 {
        if self.active() && s >= self.t {
            self.v
        } else {
            before
        }
    }
    /// The cut-in's time when it falls in the step `(t, t + dt]`.
    pub fn within(&self, t: f64, dt: f64) -> Option<f64> {
        (self.active() && t < self.t && self.t <= t + dt).then_some(self.t)
    }
}

/// The debug-log note of a step whose smallest h, at `t`, left the safe set.
pub fn outside_safe_set(h_min: f64, t: f64) -> Option<String> {
    (h_min < 0.0).then(|| format!("h = {h_min:.6} m < 0 at t = {t}: outside the safe set"))
}

/// The lead vehicles' speed profiles (the `lead_profile` rows of the ACC's test vehicles).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeadProfile {
    /// 0 = constant v_l0; 1 = brakes at brake_decel from brake_t0 down to v_l_min and stays;
    /// 2 = stop-and-go from brake_t0 (brake to v_l_min, hold, accelerate at `accel` to v_l0,
    /// hold, repeat); 3 = a braking pulse from brake_t0 (the deceleration ramps to brake_decel
    /// over `ramp`, holds `hold`, ramps back over `ramp`; speed floored at v_l_min).
    pub profile: f64,
    pub v_l0: f64,
    pub v_l_min: f64,
    pub brake_t0: f64,
    pub brake_decel: f64,
    pub accel: f64,
    pub hold: f64,
    pub ramp: f64,
}

impl LeadProfile {
    /// The lead's speed at t.
    pub fn speed(&self, t: f64) -> f64 {
        let low = self.v_l_min.min(self.v_l0);
        let s = t - self.brake_t0;
        if s <= 0.0 {
            return self.v_l0;
        }
        match self.profile as i64 {
            1 => (self.v_l0 - self.brake_decel * s).max(low),
            2 => {
                let drop = self.v_l0 - low;
                let (t_b, t_a) = (drop / self.brake_decel, drop / self.accel);
                let cycle = t_b + t_a + 2.0 * self.hold;
                let s = s % cycle.max(1e-9);
                if s < t_b {
                    self.v_l0 - self.brake_decel * s
                } else if s < t_b + self.hold {
                    low
                } else if s < t_b + self.hold + t_a {
                    low + self.accel * (s - t_b - self.hold)
                } else {
                    self.v_l0
                }
            }
            3 => {
                let (d, r, h) = (self.brake_decel, self.ramp, self.hold);
                let drop = if s < r {
                    d * s * s / (2.0 * r)
                } else if s < r + h {
                    d * r / 2.0 + d * (s - r)
                } else if s < 2.0 * r + h {
                    let u = s - r - h;
                    d * r / 2.0 + d * h + d * (u - u * u / (2.0 * r))
                } else {
                    d * r + d * h
                };
                (self.v_l0 - drop).max(low)
            }
            _ => self.v_l0,
        }
    }
}

/// What one hold of the plant showed at its sub-step points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HoldReport {
    /// `min (h(t) - h(t_k) exp(-beta_c (t - t_k)))` ([`AccVehicle::advance_decaying`]).
    pub decay_margin: f64,
    pub h_min: f64,
    pub t_h_min: f64,
    /// Smallest gap.
    pub z_min: f64,
    /// Smallest gap while both cars stood still (follower below [`STOPPED`], lead at rest;
    /// infinite if they never did).
    pub z_min_stopped: f64,
    /// A new lead cut in during the hold.
    pub lead_changed: bool,
}

impl HoldReport {
    /// This piece of a hold followed by `next` (a new lead from its start): the extremes of
    /// both, the decay margin of this one.
    fn then(&self, next: &Self) -> Self {
        let (h_min, t_h_min) = if next.h_min < self.h_min {
            (next.h_min, next.t_h_min)
        } else {
            (self.h_min, self.t_h_min)
        };
        Self {
            decay_margin: self.decay_margin,
            h_min,
            t_h_min,
            z_min: self.z_min.min(next.z_min),
            z_min_stopped: self.z_min_stopped.min(next.z_min_stopped),
            lead_changed: true,
        }
    }
}

/// One sample of the closed loop: the vehicle at the sample, the controller's outputs
/// (readable as fields of the row) and `h_min`, the smallest h over the hold that starts at `t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    pub t: f64,
    pub p: f64,
    pub v: f64,
    pub z: f64,
    pub v_l: f64,
    pub dtheta: f64,
    pub h_min: f64,
    pub out: StepOutput,
}

impl core::ops::Deref for Row {
    type Target = StepOutput;
    fn deref(&self) -> &StepOutput {
        &self.out
    }
}

/// The columns of a run, shared with `scripts/cosim.py` (the FMU loop writes the same file).
pub const CSV_HEADER: &str =
    "t,p,v,z,v_l,dtheta,u,u_bar,d_hat,h,h_min,h_e,V,delta,phi,psi,e_bound,qp_status,certified";

impl Row {
    pub fn csv(&self) -> String {
        let status = match self.qp_status {
            QpStatus::Solved => 0,
            _ => 1,
        };
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            time_text(self.t),
            self.p,
            self.v,
            self.z,
            self.v_l,
            self.dtheta,
            self.u,
            self.u_bar,
            self.d_hat,
            self.h,
            self.h_min,
            self.h_e,
            self.clf,
            self.delta,
            self.phi,
            self.psi,
            self.e_bound,
            status,
            self.certified as u8
        )
    }
}

/// What a run shows.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub mode: &'static str,
    pub period: f64,
    pub t_end: f64,
    pub min_h: f64,
    /// Start of the hold in which min h occurs (a communication point, as a master reports it).
    pub t_min_h: f64,
    pub final_v: f64,
    pub final_z: f64,
    pub u_min: f64,
    pub u_max: f64,
    pub qp_infeasible_steps: usize,
    /// h(x0) at the first sample.
    pub h0: f64,
    /// h_e(x0, 0) with the controller's certified error bound (Theorem 1 precondition).
    pub he0: f64,
    /// h(x0) - beta e(0)^2 / 2 with the true initial error, the paper's V_e.
    pub he0_paper: f64,
    /// The whole run is covered by the safety argument (`Controller::certified` at the end).
    pub certified: bool,
    /// Start of the first hold from which h stays >= 0 to the end (0 when h(x0) >= 0).
    pub t_recovered: Option<f64>,
    /// Smallest gap at any sub-step point, and while both cars stood still.
    pub min_z: f64,
    pub min_z_stopped: f64,
    pub max_abs_e_after_2s: f64,
    /// Samples where |d - d_hat| exceeded the certified bound e_bar.
    pub e_bound_violations: usize,
    /// First sample time at which the CBF constraint is active, if ever.
    pub t_cbf_active: Option<f64>,
    /// Over the holds of certified samples: the smallest `h(t) - h(t_k) exp(-beta_c (t - t_k))`
    /// at the plant's sub-steps, relative to `1 + |h_k| + |z|` (>= 0 up to rounding when the
    /// certificate is sound: psi >= 0 means h' + beta_c h >= 0 over the hold).
    pub min_decay_margin: f64,
}

impl Summary {
    pub fn json(&self) -> String {
        let num = json_number;
        format!(
            concat!(
                "{{\"mode\":\"{}\",\"T_s\":{},\"t_end\":{},\"min_h\":{},\"t_min_h\":{},\"final_v\":{},\"final_z\":{},",
                "\"u_min\":{},\"u_max\":{},\"qp_infeasible_steps\":{},\"h0\":{},\"he0\":{},\"he0_paper\":{},",
                "\"certified\":{},\"t_recovered\":{},\"min_z\":{},\"min_z_stopped\":{},",
                "\"max_abs_e_after_2s\":{},\"e_bound_violations\":{},\"t_cbf_active\":{}}}"
            ),
            self.mode,
            num(self.period),
            num(self.t_end),
            num(self.min_h),
            time_text(self.t_min_h),
            num(self.final_v),
            num(self.final_z),
            num(self.u_min),
            num(self.u_max),
            self.qp_infeasible_steps,
            num(self.h0),
            num(self.he0),
            num(self.he0_paper),
            self.certified,
            self.t_recovered.map_or("null".into(), time_text),
            num(self.min_z),
            num(self.min_z_stopped),
            num(self.max_abs_e_after_2s),
            self.e_bound_violations,
            self.t_cbf_active.map_or("null".into(), time_text),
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
    let period = ctrl.t_s;
    simulate_with_steps(ctrl, veh, t_end, |_| period)
}

/// The closed loop with the communication step of sample k given by `step(k)` (at most T_s; the
/// last step ends at `t_end`), as a master with variable steps drives the FMUs.
pub fn simulate_with_steps(
    ctrl: &AccControllerParams,
    veh: &AccVehicleParams,
    t_end: f64,
    mut step: impl FnMut(usize) -> f64,
) -> Result<SimResult, String> {
    ctrl.validate()?;
    veh.validate()?;
    if !(t_end.is_finite() && t_end > 0.0) {
        return Err(format!("t_end = {t_end} must be finite and > 0"));
    }
    let mut controller = ctrl.build().map_err(|e| e.to_string())?;
    let mut plant = AccVehicle::new(*veh);
    let period = ctrl.t_s;
    let mut rows = Vec::with_capacity((t_end / period).ceil().min(1e7) as usize + 1);
    let (mut min_h, mut t_min_h) = (f64::INFINITY, 0.0);
    let (mut min_z, mut min_z_stopped) = (f64::INFINITY, f64::INFINITY);
    let mut min_decay_margin = f64::INFINITY;
    let mut t = 0.0;
    let mut k = 0;
    let mut lead_changed = false;
    while t < t_end - 1e-9 * period {
        // The hold is step(k) <= T_s (shorter at the end) and the clock advances by t + dt, as an
        // FMI master steps an FMU (which ends each step at exactly t + h).
        let dt = step(k).min(period).min(t_end - t);
        if !(dt > 0.0) {
            return Err(format!("step {k} of {dt} s must be > 0"));
        }
        k += 1;
        let v_l = plant.lead_speed(t);
        let x = plant.x;
        let measured = [x[V], x[Z], v_l, lead_changed as u8 as f64];
        let out = crate::setup::SampledController::step(&mut controller, t, &measured)
            .map_err(|e| format!("t = {t}: {e}"))?;
        let hold = plant.advance_decaying(t, dt, out.u, ctrl.beta_c)?;
        lead_changed = hold.lead_changed;
        if out.certified {
            // Relative to h's size: the plant's integration and h's evaluation round.
            let scale = 1.0 + out.h.abs() + plant.x[Z].abs();
            min_decay_margin = min_decay_margin.min(hold.decay_margin / scale);
        }
        let h_min = hold.h_min;
        if h_min < min_h {
            // Reported as the start of the hold where it occurs, as an FMU master sees it.
            (min_h, t_min_h) = (h_min, t);
        }
        min_z = min_z.min(hold.z_min);
        min_z_stopped = min_z_stopped.min(hold.z_min_stopped);
        rows.push(Row {
            t,
            p: x[P],
            v: x[V],
            z: x[Z],
            v_l,
            dtheta: plant.disturbance(t),
            h_min,
            out,
        });
        t += dt;
    }
    let first = rows[0];
    let e0 = first.dtheta - first.d_hat;
    // Recovery from a start outside the safe set: the first hold from which h stays >= 0.
    let t_recovered = if first.h >= 0.0 {
        Some(0.0)
    } else {
        rows.iter()
            .rposition(|r| r.h_min < 0.0)
            .and_then(|i| rows.get(i + 1))
            .map(|r| r.t)
    };
    let summary = Summary {
        mode: ctrl.mode().name(),
        period,
        t_end,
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
        h0: first.h,
        he0: first.h_e,
        he0_paper: first.h - 0.5 * ctrl.beta * e0 * e0,
        certified: controller.certified(),
        t_recovered,
        min_z,
        min_z_stopped,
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
        min_decay_margin,
    };
    Ok(SimResult { rows, summary })
}

/// The ACC vehicle for the generic plant front end (the `AccVehicle` FMU): the vehicle, its
/// clock and what the last step showed.
#[derive(Clone, Debug, PartialEq)]
pub struct AccPlant {
    pub vehicle: AccVehicle,
    pub time: f64,
    pub last: HoldReport,
}

/// Largest |u| the plant accepts (N): far beyond any vehicle, small enough to stay in the
/// numeric range.
pub const U_LIMIT: f64 = 1e8;

static ACC_PLANT_INFO: SetupInfo = SetupInfo {
    name: "AccVehicle",
    description: "Follower vehicle of adaptive cruise control with a lead vehicle and a road/aerodynamic disturbance, integrated with RK4 sub-steps",
    default_stop: 20.0,
    default_step: 0.01,
};

static ACC_PLANT_INPUT: InputSpec = InputSpec::new(
    "u",
    "N",
    "Wheel force applied to the follower",
    0.0,
    [-U_LIMIT, U_LIMIT],
);

fn acc_plant_outputs() -> Vec<PlantOutput<AccPlant>> {
    vec![
        PlantOutput::new("p", "m", "Follower position", |m: &AccPlant| m.vehicle.x[P]),
        PlantOutput::new("v", "m/s", "Follower speed", |m: &AccPlant| m.vehicle.x[V]),
        PlantOutput::new("z", "m", "Gap to the lead vehicle", |m: &AccPlant| {
            m.vehicle.x[Z]
        }),
        PlantOutput::new("v_l", "m/s", "Lead vehicle speed", |m: &AccPlant| {
            m.vehicle.lead_speed(m.time)
        }),
        PlantOutput::new(
            "dtheta",
            "kg",
            "True disturbance dtheta (force g dtheta on the follower)",
            |m: &AccPlant| m.vehicle.disturbance(m.time),
        ),
        PlantOutput::new(
            "h",
            "m",
            "Safety function h (formula chosen by barrier)",
            |m: &AccPlant| m.vehicle.h(m.time),
        ),
        PlantOutput::new(
            "h_min",
            "m",
            "Minimum of h over the last communication step (RK4 sub-step points)",
            |m: &AccPlant| m.last.h_min,
        ),
        PlantOutput::new(
            "lead_changed",
            "1",
            "1 when a new lead cut in during the last communication step (cut_in_gap), else 0",
            |m: &AccPlant| m.last.lead_changed as u8 as f64,
        )
        .after_parameters(),
    ]
}

impl PlantSetup for AccPlant {
    type Params = AccVehicleParams;

    const INFO: &'static SetupInfo = &ACC_PLANT_INFO;
    const INPUT: &'static InputSpec = &ACC_PLANT_INPUT;
    fn outputs() -> Vec<PlantOutput<Self>> {
        acc_plant_outputs()
    }
    fn validate(p: &AccVehicleParams) -> Result<(), Invalid> {
        p.validate()
    }
    fn start(p: &AccVehicleParams, t0: f64) -> Self {
        let vehicle = AccVehicle::new(*p);
        let h = vehicle.h(t0);
        Self {
            last: HoldReport {
                decay_margin: f64::INFINITY,
                h_min: h,
                t_h_min: t0,
                z_min: vehicle.x[Z],
                z_min_stopped: f64::INFINITY,
                lead_changed: false,
            },
            vehicle,
            time: t0,
        }
    }
    fn parameters(&self) -> &AccVehicleParams {
        &self.vehicle.params
    }
    fn advance(&mut self, t: f64, dt: f64, u: f64) -> Result<(), String> {
        self.last = self.vehicle.advance(t, dt, u)?;
        self.time = t + dt;
        Ok(())
    }
    fn true_disturbance(&self) -> f64 {
        self.vehicle.disturbance(self.time)
    }
    fn after_step(&self) -> Option<String> {
        outside_safe_set(self.last.h_min, self.last.t_h_min)
    }
    fn save(&self, out: &mut Vec<f64>) {
        let x = self.vehicle.x;
        out.extend([self.time, self.last.h_min, x[P], x[V], x[Z]]);
        out.push(self.last.lead_changed as u8 as f64);
    }
    fn load(&mut self, r: &[f64]) -> Result<(), String> {
        if r.len() != 6 || r.iter().any(|v| !v.is_finite()) || !(r[5] == 0.0 || r[5] == 1.0) {
            return Err(
                "serialized AccVehicle state has the wrong length or non-finite numbers".into(),
            );
        }
        if !(0.0..=MAX_SPEED).contains(&r[3]) || r[2].abs() > 1e12 || r[4].abs() > 1e12 {
            return Err("serialized AccVehicle state: vehicle state out of range".into());
        }
        self.time = r[0];
        self.last.h_min = r[1];
        self.last.t_h_min = r[0];
        self.vehicle.x = vector![r[2], r[3], r[4]];
        self.last.lead_changed = r[5] == 1.0;
        Ok(())
    }
}
