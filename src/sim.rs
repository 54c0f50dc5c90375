//! The native closed loop: the ACC vehicle (follower, lead speed profile, disturbance) integrated
//! with RK4 sub-steps, the controller sampling at period T and its input held in between (18).
//! The minimum of h over each period is taken over every sub-step point, so violations between
//! samples are seen.

use nalgebra::{SVector, vector};

use crate::model::acc::{AccState, P, V, Z};
use crate::params::{AccControllerParams, AccVehicleParams, InputSpec, ParamSpec, VEHICLE_PARAMS};
use crate::qp::QpStatus;
use crate::setup::{ControllerSetup, PlantOutput, PlantSetup, SampledController, SetupInfo};

/// Largest number of RK4 sub-steps in one call of [`AccVehicle::advance`]: a step that would need
/// more is refused (bounded work per call, whatever the step and `max_substep`).
pub const MAX_SUBSTEPS: f64 = 2e6;

/// Speed (m/s) below which the follower counts as stopped in [`HoldReport::z_min_stopped`].
pub const STOPPED: f64 = 0.1;

/// Largest speed (m/s) the plant integrates; beyond it the input was beyond reason.
pub const MAX_SPEED: f64 = 1e4;

/// One classical Runge-Kutta step of `x' = rhs(t, x)` from `(t, x)` over `h`.
pub fn rk4_step<const N: usize>(
    rhs: impl Fn(f64, &SVector<f64, N>) -> SVector<f64, N>,
    t: f64,
    x: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    let k1 = rhs(t, x);
    let k2 = rhs(t + 0.5 * h, &(x + k1 * (0.5 * h)));
    let k3 = rhs(t + 0.5 * h, &(x + k2 * (0.5 * h)));
    let k4 = rhs(t + h, &(x + k3 * h));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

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

    /// Lead vehicle speed at time t (the profiles of `lead_profile`).
    pub fn lead_speed(&self, t: f64) -> f64 {
        let p = &self.params;
        let low = p.v_l_min.min(p.v_l0);
        match p.lead_profile as i64 {
            1 if t > p.brake_t0 => (p.v_l0 - p.brake_decel * (t - p.brake_t0)).max(low),
            2 if t > p.brake_t0 => {
                let drop = p.v_l0 - low;
                let (t_b, t_a) = (drop / p.brake_decel, drop / p.lead_accel);
                let cycle = t_b + t_a + 2.0 * p.lead_hold;
                let s = (t - p.brake_t0) % cycle.max(1e-9);
                if s < t_b {
                    p.v_l0 - p.brake_decel * s
                } else if s < t_b + p.lead_hold {
                    low
                } else if s < t_b + p.lead_hold + t_a {
                    low + p.lead_accel * (s - t_b - p.lead_hold)
                } else {
                    p.v_l0
                }
            }
            _ => p.v_l0,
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
    pub fn advance_decaying(
        &mut self,
        t: f64,
        dt: f64,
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

/// A harmonic disturbance `bias + amp cos(2 pi freq t + phase)` of a test plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wave {
    pub bias: f64,
    pub amp: f64,
    pub freq: f64,
    pub phase: f64,
}

impl Wave {
    pub fn at(&self, t: f64) -> f64 {
        self.bias + self.amp * (2.0 * std::f64::consts::PI * self.freq * t + self.phase).cos()
    }
}

/// A [`Wave`] along the sub-step points of one hold by a rotation recurrence (two
/// multiplications per half sub-step instead of a `cos`), re-anchored on the exact value every
/// [`Harmonic::REANCHOR`] sub-steps so the rounding never accumulates beyond ~1e-15.
struct Harmonic {
    wave: Wave,
    cos: f64,
    sin: f64,
    /// Rotation by half a sub-step.
    rot_cos: f64,
    rot_sin: f64,
}

impl Harmonic {
    const REANCHOR: usize = 32;

    fn angle(w: &Wave, t: f64) -> f64 {
        2.0 * std::f64::consts::PI * w.freq * t + w.phase
    }

    /// At `t`, for sub-steps of `hs`.
    fn new(wave: Wave, t: f64, hs: f64) -> Self {
        let (sin, cos) = Self::angle(&wave, t).sin_cos();
        let (rot_sin, rot_cos) = (std::f64::consts::PI * wave.freq * hs).sin_cos();
        Self {
            wave,
            cos,
            sin,
            rot_cos,
            rot_sin,
        }
    }

    /// Called at the start of sub-step `i` (at `t`): re-anchors every [`Self::REANCHOR`].
    fn reanchor_every(&mut self, i: usize, t: f64) {
        if i > 0 && i % Self::REANCHOR == 0 {
            (self.sin, self.cos) = Self::angle(&self.wave, t).sin_cos();
        }
    }

    /// On by half a sub-step.
    fn rotate(&mut self) {
        let (c, s) = (self.cos, self.sin);
        self.cos = c * self.rot_cos - s * self.rot_sin;
        self.sin = s * self.rot_cos + c * self.rot_sin;
    }

    fn value(&self) -> f64 {
        self.wave.bias + self.wave.amp * self.cos
    }

    /// The wave at the start, middle and end of sub-step `i` starting at `ti`.
    fn sub_step(&mut self, i: usize, ti: f64, start: f64) -> [f64; 3] {
        self.reanchor_every(i, ti);
        let start = if i % Self::REANCHOR == 0 {
            self.value()
        } else {
            start
        };
        self.rotate();
        let mid = self.value();
        self.rotate();
        [start, mid, self.value()]
    }
}

/// `n` RK4 sub-steps (as [`rk4_step`]) of `x' = rhs(t, x, d(t))` over `dt` from `t`, a plant
/// whose disturbance is the harmonic `wave` (the other time dependence through `t`); `after`
/// sees the state after each sub-step with the time it ends at (`t + dt` exactly for the last),
/// may clamp it (a brake holding a car) and may refuse it.
pub fn rk4_harmonic_hold<const N: usize>(
    x0: &SVector<f64, N>,
    (t, dt, n): (f64, f64, usize),
    wave: Wave,
    rhs: impl Fn(f64, &SVector<f64, N>, f64) -> SVector<f64, N>,
    mut after: impl FnMut(f64, &mut SVector<f64, N>) -> Result<(), String>,
) -> Result<SVector<f64, N>, String> {
    let hs = dt / n as f64;
    let mut harmonic = Harmonic::new(wave, t, hs);
    let mut d_start = harmonic.value();
    let mut x = *x0;
    for i in 0..n {
        let ti = t + hs * i as f64;
        let [d0, dm, d1] = harmonic.sub_step(i, ti, d_start);
        let k1 = rhs(ti, &x, d0);
        let k2 = rhs(ti + 0.5 * hs, &(x + k1 * (0.5 * hs)), dm);
        let k3 = rhs(ti + 0.5 * hs, &(x + k2 * (0.5 * hs)), dm);
        let k4 = rhs(ti + hs, &(x + k3 * hs), d1);
        x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (hs / 6.0);
        after(if i + 1 == n { t + dt } else { ti + hs }, &mut x)?;
        d_start = d1;
    }
    Ok(x)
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
    pub psi: f64,
    pub e_bound: f64,
    pub qp_status: QpStatus,
    pub cbf_active: bool,
    pub certified: bool,
}

/// The columns of a run, shared with `scripts/cosim.py` (the FMU loop writes the same file).
pub const CSV_HEADER: &str =
    "t,p,v,z,v_l,dtheta,u,u_bar,d_hat,h,h_min,h_e,V,delta,phi,psi,e_bound,qp_status,certified";

/// A number as JSON writes it: `null` for NaN and infinities.
fn json_number(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        "null".into()
    }
}

/// A time as written in results: rounded to the nanosecond, so that `t + T` accumulations
/// print as the communication points they are (19.88, not 19.880000000000308).
pub fn time_text(t: f64) -> String {
    format!("{}", (t * 1e9).round() / 1e9)
}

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
        let out = controller
            .step(t, x[V], x[Z], v_l)
            .map_err(|e| format!("t = {t}: {e}"))?;
        let hold = plant.advance_decaying(t, dt, out.u, ctrl.beta_c)?;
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
            psi: out.psi,
            e_bound: out.e_bound,
            qp_status: out.qp_status,
            cbf_active: out.cbf_active,
            certified: out.certified,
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

static ACC_PLANT_INPUT: InputSpec = InputSpec {
    name: "u",
    unit: "N",
    description: "Wheel force applied to the follower",
    start: 0.0,
    min: -U_LIMIT,
    max: U_LIMIT,
};

static ACC_PLANT_OUTPUTS: &[PlantOutput<AccPlant>] = &[
    PlantOutput {
        name: "p",
        unit: "m",
        description: "Follower position",
        get: |m| m.vehicle.x[P],
    },
    PlantOutput {
        name: "v",
        unit: "m/s",
        description: "Follower speed",
        get: |m| m.vehicle.x[V],
    },
    PlantOutput {
        name: "z",
        unit: "m",
        description: "Gap to the lead vehicle",
        get: |m| m.vehicle.x[Z],
    },
    PlantOutput {
        name: "v_l",
        unit: "m/s",
        description: "Lead vehicle speed",
        get: |m| m.vehicle.lead_speed(m.time),
    },
    PlantOutput {
        name: "dtheta",
        unit: "kg",
        description: "True disturbance dtheta (force g dtheta on the follower)",
        get: |m| m.vehicle.disturbance(m.time),
    },
    PlantOutput {
        name: "h",
        unit: "m",
        description: "Safety function h (formula chosen by barrier)",
        get: |m| m.vehicle.h(m.time),
    },
    PlantOutput {
        name: "h_min",
        unit: "m",
        description: "Minimum of h over the last communication step (RK4 sub-step points)",
        get: |m| m.last.h_min,
    },
];

impl PlantSetup for AccPlant {
    type Params = AccVehicleParams;

    fn info() -> &'static SetupInfo {
        &ACC_PLANT_INFO
    }
    fn params() -> &'static [ParamSpec<AccVehicleParams>] {
        VEHICLE_PARAMS
    }
    fn input() -> &'static InputSpec {
        &ACC_PLANT_INPUT
    }
    fn outputs() -> &'static [PlantOutput<Self>] {
        ACC_PLANT_OUTPUTS
    }
    fn validate(p: &AccVehicleParams) -> Result<(), String> {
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
        (self.last.h_min < 0.0).then(|| {
            format!(
                "h = {:.6} m < 0 at t = {}: outside the safe set",
                self.last.h_min, self.last.t_h_min
            )
        })
    }
    fn save(&self, out: &mut Vec<f64>) {
        let x = self.vehicle.x;
        out.extend([self.time, self.last.h_min, x[P], x[V], x[Z]]);
    }
    fn load(&mut self, r: &[f64]) -> Result<(), String> {
        if r.len() != 5 || r.iter().any(|v| !v.is_finite()) {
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
        Ok(())
    }
}

/// One sample of a generic closed loop: the time, the plant's outputs (in their table order),
/// the controller's outputs ([`crate::setup::OUTPUTS`] order) and the true disturbance.
#[derive(Clone, Debug, PartialEq)]
pub struct PairRow {
    pub t: f64,
    pub plant: Vec<f64>,
    pub controller: Vec<f64>,
    pub disturbance: f64,
}

/// What a generic closed loop shows.
#[derive(Clone, Debug, PartialEq)]
pub struct PairResult {
    /// CSV column names: t, the plant outputs, the controller outputs (prefixed `ctrl_` where a
    /// plant output has the same name), d_true.
    pub columns: Vec<String>,
    pub rows: Vec<PairRow>,
    pub certified: bool,
    pub fallbacks: usize,
    /// Smallest and largest value of each plant output over every step (after each step).
    pub plant_min: Vec<f64>,
    pub plant_max: Vec<f64>,
    /// Plant outputs at t_end (after the last step).
    pub plant_final: Vec<f64>,
    pub min_h_samples: f64,
    pub max_abs_e_after_2s: f64,
    /// Samples where |d - d_hat| exceeded the certified bound.
    pub e_bound_violations: usize,
}

impl PairResult {
    pub fn csv(&self) -> String {
        let mut out = self.columns.join(",");
        out.push('\n');
        for r in &self.rows {
            out.push_str(&time_text(r.t));
            for v in r.plant.iter().chain(&r.controller).chain([&r.disturbance]) {
                out.push_str(&format!(",{v}"));
            }
            out.push('\n');
        }
        out
    }

    /// The summary as JSON: the run's flags, then per plant output its final, min and max value.
    pub fn json<P: PlantSetup>(&self, model: &str, mode: &str, period: f64, t_end: f64) -> String {
        let num = json_number;
        let per_output = |values: &[f64]| {
            P::outputs()
                .iter()
                .zip(values)
                .map(|(o, v)| format!("\"{}\":{}", o.name, num(*v)))
                .collect::<Vec<_>>()
                .join(",")
        };
        format!(
            "{{\"model\":\"{model}\",\"mode\":\"{mode}\",\"T_s\":{},\"t_end\":{},\"certified\":{},\"qp_infeasible_steps\":{},\"min_h\":{},\"max_abs_e_after_2s\":{},\"e_bound_violations\":{},\"final\":{{{}}},\"min\":{{{}}},\"max\":{{{}}}}}",
            num(period),
            num(t_end),
            self.certified,
            self.fallbacks,
            num(self.min_h_samples),
            num(self.max_abs_e_after_2s),
            self.e_bound_violations,
            per_output(&self.plant_final),
            per_output(&self.plant_min),
            per_output(&self.plant_max),
        )
    }
}

/// The closed loop of any controller setup `S` against any plant `P` for `t_end` seconds at
/// T_s: the controller's measurements are the plant outputs of the same names.
pub fn simulate_pair<S: ControllerSetup, P: PlantSetup>(
    ctrl: &S::Params,
    plant: &P::Params,
    t_end: f64,
) -> Result<PairResult, String> {
    S::validate(ctrl)?;
    P::validate(plant)?;
    if !(t_end.is_finite() && t_end > 0.0) {
        return Err(format!("t_end = {t_end} must be finite and > 0"));
    }
    let outputs = P::outputs();
    let wiring: Vec<usize> = S::inputs()
        .iter()
        .map(|i| {
            outputs
                .iter()
                .position(|o| o.name == i.name)
                .ok_or_else(|| {
                    format!(
                        "the plant {} has no output '{}' for the controller {}",
                        P::info().name,
                        i.name,
                        S::info().name
                    )
                })
        })
        .collect::<Result<_, _>>()?;
    let mut controller = S::build(ctrl).map_err(|e| e.to_string())?;
    let mut p = P::start(plant, 0.0);
    let period = S::period(ctrl);
    let mut columns = vec!["t".to_string()];
    columns.extend(outputs.iter().map(|o| o.name.to_string()));
    columns.extend(crate::setup::OUTPUTS.iter().map(|o| {
        if outputs.iter().any(|p| p.name == o.name) {
            format!("ctrl_{}", o.name)
        } else {
            o.name.to_string()
        }
    }));
    columns.push("d_true".into());
    let read = |p: &P| outputs.iter().map(|o| (o.get)(p)).collect::<Vec<f64>>();
    let mut result = PairResult {
        columns,
        rows: Vec::new(),
        certified: true,
        fallbacks: 0,
        plant_min: read(&p),
        plant_max: read(&p),
        plant_final: Vec::new(),
        min_h_samples: f64::INFINITY,
        max_abs_e_after_2s: 0.0,
        e_bound_violations: 0,
    };
    let mut t = 0.0;
    while t < t_end - 1e-9 * period {
        let dt = period.min(t_end - t);
        let y = read(&p);
        let measured: Vec<f64> = wiring.iter().map(|&i| y[i]).collect();
        let out = controller
            .step(t, &measured)
            .map_err(|e| format!("t = {t}: {e}"))?;
        let d = p.true_disturbance();
        let e = (d - out.d_hat).abs();
        if t >= 2.0 {
            result.max_abs_e_after_2s = result.max_abs_e_after_2s.max(e);
        }
        result.e_bound_violations += (e > out.e_bound * (1.0 + 1e-9) + 1e-9) as usize;
        result.fallbacks += (out.qp_status != QpStatus::Solved) as usize;
        result.min_h_samples = result.min_h_samples.min(out.h);
        result.rows.push(PairRow {
            t,
            plant: y,
            controller: crate::setup::OUTPUTS
                .iter()
                .map(|o| (o.get)(&out))
                .collect(),
            disturbance: d,
        });
        p.advance(t, dt, out.u)?;
        for (i, v) in read(&p).into_iter().enumerate() {
            result.plant_min[i] = result.plant_min[i].min(v);
            result.plant_max[i] = result.plant_max[i].max(v);
        }
        t += dt;
    }
    result.certified = controller.certified();
    result.plant_final = read(&p);
    Ok(result)
}
