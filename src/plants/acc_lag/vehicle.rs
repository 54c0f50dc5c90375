//! The vehicle DobsccAccLag is tested against: the follower through a first-order powertrain
//! lag with a dead time, its true mass, a road grade with rolling hills, gusts and the lead
//! profiles of the ACC's vehicle, integrated with RK4 sub-steps.

use nalgebra::{Vector4, vector};

use super::model::{F, P, V, Z};
use super::params::rows;
use crate::params::{InputSpec, Invalid, Refusal};
use crate::plants::acc::{CutIn, LeadProfile, outside_safe_set, rows as acc};
use crate::setup::{PlantOutput, PlantSetup, SetupInfo};
use crate::sim::rk4_step;

/// The ACC vehicle's rows this vehicle says more of.
const V0: crate::params::Row = acc::V0.described(
    "Initial speed of the follower (the powertrain starts delivering the force that holds it)",
);
const LEAD_HOLD: crate::params::Row = acc::LEAD_HOLD.described(
    "Time the lead holds its low and its high speed (lead_profile 2), or its deceleration (3)",
);
const DIST_AMP: crate::params::Row = acc::DIST_AMP.with_default(0.0).described(
    "Amplitude of the harmonic disturbance dist_bias + dist_amp cos(2 pi dist_freq t + dist_phase) (force g d)",
);

crate::params! {
    /// Every parameter of the vehicle with a powertrain. The defaults: the ACC's vehicle
    /// (1650 kg, x0 = [0, 20, 100], lead at 14 m/s) with a 0.3 s lag and no disturbance. `m`
    /// is the true mass of the vehicle.
    pub struct AccVehicleLagParams in ACC_VEHICLE_LAG_PARAMS {
        m, g, f0, f1, f2 = acc::{M, G, F0, F1, F2};
        c_a, c_d = rows::{C_A, C_D};
        /// Time constant of the powertrain: F' = (sat(u(t - D)) - F) / tau_act (0: F follows at once)
        tau_act "tau_act": "s" = 0.3, [0.0, 10.0];
        input_delay = rows::INPUT_DELAY;
        p0 = acc::P0;
        v0 = V0;
        z0, v_l0 = acc::{Z0, V_L0};
        /// Lead speed profile: 0 = constant v_l0; 1 = brakes at brake_decel from brake_t0 down to v_l_min; 2 = stop-and-go from brake_t0 (brake to v_l_min, hold lead_hold, accelerate at lead_accel to v_l0, hold lead_hold, repeat); 3 = a braking pulse from brake_t0: the deceleration ramps to brake_decel over brake_ramp, holds lead_hold, ramps back over brake_ramp (speed floored at v_l_min)
        lead_profile "lead_profile": "1" = 0.0, [0.0, 3.0], integer;
        brake_t0, brake_decel, v_l_min = acc::{BRAKE_T0, BRAKE_DECEL, V_L_MIN};
        lead_accel = acc::LEAD_ACCEL;
        lead_hold = LEAD_HOLD;
        /// Time over which the lead's deceleration ramps in and out (lead_profile 3)
        brake_ramp "brake_ramp": "s" = 1.0, [1e-3, 1e3];
        /// Road grade (rise over run; > 0 uphill): the force -m g grade
        grade "grade": "1" = 0.0, [-0.5, 0.5];
        /// Amplitude of rolling hills: grade + hill_amp sin(2 pi p / hill_len)
        hill_amp "hill_amp": "1" = 0.0, [-0.5, 0.5];
        /// Wavelength of the rolling hills
        hill_len "hill_len": "m" = 200.0, [1.0, 1e6];
        dist_amp = DIST_AMP;
        dist_freq, dist_phase, dist_bias = acc::{DIST_FREQ, DIST_PHASE, DIST_BIAS};
        /// Gusts: gust_amp / sqrt(n) sum_i sin(2 pi f_i t + phi_i), n = gust_count, f_i and phi_i drawn from gust_seed (f_i uniform in (0, gust_freq_max]); |d'| <= 2 pi gust_freq_max gust_amp sqrt(n)
        gust_amp "gust_amp": "kg" = 0.0, [0.0, 1e6];
        /// Number of sines in the gusts
        gust_count "gust_count": "1" = 4.0, [1.0, 16.0], integer;
        /// Highest gust frequency
        gust_freq_max "gust_freq_max": "Hz" = 0.5, [1e-3, 100.0];
        /// Seed of the gust frequencies and phases
        gust_seed "gust_seed": "1" = 1.0, [0.0, 1e9], integer;
        /// Largest RK4 sub-step inside a communication step (h_min and z_min are taken over sub-step points)
        max_substep "max_substep": "s" = 1e-3, [1e-6, 0.1];
        t_h, d_standstill, a_lead_max = acc::{T_H, D_STANDSTILL, A_LEAD_MAX};
        d_max, m_min = rows::{D_MAX, M_MIN};
        cut_in_gap, cut_in_t, cut_in_v = acc::{CUT_IN_GAP, CUT_IN_T, CUT_IN_V};
        v_fade = rows::V_FADE;
    }
}

/// Largest number of RK4 sub-steps in one step.
pub const MAX_SUBSTEPS: f64 = 2e6;
/// Largest speed (m/s) the plant integrates.
pub const MAX_SPEED: f64 = 1e4;
/// Largest |u| the plant accepts (N).
pub const U_LIMIT: f64 = 1e8;
/// Speed (m/s) below which the follower counts as stopped.
pub const STOPPED: f64 = 0.1;

impl AccVehicleLagParams {
    /// b_e of the promise the vehicle reports: c_d g - g d_max / m_min.
    pub fn braking_decel(&self) -> f64 {
        self.c_d * self.g - self.g * self.d_max / self.m_min
    }

    pub fn validate(&self) -> Result<(), Invalid> {
        crate::params::check_all(ACC_VEHICLE_LAG_PARAMS, self)?;
        if !(self.braking_decel() > 0.0) {
            let message = format!(
                "b_e = c_d g - g d_max / m_min = {:.4} m/s2 must be > 0 (the h the vehicle reports)",
                self.braking_decel()
            );
            return Err(Refusal::new(&crate::params::shared::D_MAX, message).into());
        }
        Ok(())
    }

    /// The ACC's [`crate::plants::acc::EMERGENCY_STOP`].
    pub fn emergency_stop() -> Self {
        crate::params::with_values(Self::default(), crate::plants::acc::EMERGENCY_STOP)
            .expect("the emergency stop sets rows of the vehicle")
    }

    /// Lead speed at t (the new lead's after a cut-in).
    pub fn lead_speed(&self, t: f64) -> f64 {
        let before = LeadProfile {
            profile: self.lead_profile,
            v_l0: self.v_l0,
            v_l_min: self.v_l_min,
            brake_t0: self.brake_t0,
            brake_decel: self.brake_decel,
            accel: self.lead_accel,
            hold: self.lead_hold,
            ramp: self.brake_ramp,
        }
        .speed(t);
        self.cut_in().speed(t, before)
    }

    pub fn cut_in(&self) -> CutIn {
        CutIn {
            gap: self.cut_in_gap,
            t: self.cut_in_t,
            v: self.cut_in_v,
        }
    }

    /// The gusts' frequencies (Hz) and phases, drawn from the seed.
    fn gusts(&self) -> Vec<(f64, f64)> {
        let mut rng = crate::model::check::Rng::new(self.gust_seed as u64);
        (0..self.gust_count as usize)
            .map(|_| {
                let f = self.gust_freq_max * (1.0 - rng.unit());
                (f, rng.range(0.0, std::f64::consts::TAU))
            })
            .collect()
    }
}

/// The vehicle: x = [p, v, z, F], the commands in flight and what the last step showed.
#[derive(Clone, Debug, PartialEq)]
pub struct AccVehicleLag {
    pub params: AccVehicleLagParams,
    pub x: Vector4<f64>,
    pub time: f64,
    /// The force the powertrain held before the first command (the dead time's pipeline).
    pub resting: f64,
    /// Commands (time given, value) not yet superseded at the powertrain.
    pub in_flight: Vec<(f64, f64)>,
    gusts: Vec<(f64, f64)>,
    pub last: StepReport,
}

/// What one step showed at its sub-step points (the start included).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    pub h_min: f64,
    pub t_h_min: f64,
    pub z_min: f64,
    /// Smallest gap while both stood still (infinite if they did not).
    pub z_min_stopped: f64,
    /// A new lead cut in during the step.
    pub lead_changed: bool,
}

impl AccVehicleLag {
    pub fn new(params: AccVehicleLagParams, t0: f64) -> Self {
        let gusts = params.gusts();
        let mut vehicle = Self {
            params,
            x: vector![params.p0, params.v0, params.z0, 0.0],
            time: t0,
            resting: 0.0,
            in_flight: Vec::new(),
            gusts,
            last: StepReport {
                h_min: f64::INFINITY,
                t_h_min: t0,
                z_min: params.z0,
                z_min_stopped: f64::INFINITY,
                lead_changed: false,
            },
        };
        // At rest: the force that holds v0 against the drag and the disturbance.
        let v = params.v0;
        let hold = params.f0 + params.f1 * v + params.f2 * v * v
            - params.g * vehicle.disturbance(t0, params.p0);
        vehicle.resting = vehicle.saturate(hold);
        vehicle.x[F] = vehicle.resting;
        vehicle.last.h_min = vehicle.h();
        vehicle
    }

    fn saturate(&self, u: f64) -> f64 {
        let p = &self.params;
        u.clamp(-p.c_d * p.m * p.g, p.c_a * p.m * p.g)
    }

    /// The true disturbance d (kg, force g d) at time t and position p: the grade's and the
    /// hills' share of the weight, the harmonic, the bias and the gusts.
    pub fn disturbance(&self, t: f64, position: f64) -> f64 {
        let p = &self.params;
        let tau = std::f64::consts::TAU;
        // (A term of amplitude 0 is skipped: the sines are most of the plant's cost.)
        let hills = if p.hill_amp != 0.0 {
            p.hill_amp * (tau * position / p.hill_len).sin()
        } else {
            0.0
        };
        let gusts: f64 = if p.gust_amp != 0.0 {
            self.gusts
                .iter()
                .map(|(f, phi)| (tau * f * t + phi).sin())
                .sum::<f64>()
                * p.gust_amp
                / (self.gusts.len().max(1) as f64).sqrt()
        } else {
            0.0
        };
        let harmonic = if p.dist_amp != 0.0 {
            p.dist_amp * (tau * p.dist_freq * t + p.dist_phase).cos()
        } else {
            0.0
        };
        -p.m * (p.grade + hills) + p.dist_bias + harmonic + gusts
    }

    /// The promise h = z - d_0 - T_h v - v^2 / (2 b_e) + v_l^2 / (2 a_lead_max).
    fn barrier(&self, x: &Vector4<f64>, v_l: f64) -> f64 {
        let p = &self.params;
        x[Z] - p.d_standstill
            - p.t_h * super::model::faded_headway(x[V], p.v_fade)
            - x[V] * x[V] / (2.0 * p.braking_decel())
            + v_l * v_l / (2.0 * p.a_lead_max)
    }

    pub fn h(&self) -> f64 {
        self.barrier(&self.x, self.params.lead_speed(self.time))
    }

    /// The target of the powertrain at time s: the latest command given at least D before s.
    fn target_at(&self, s: f64) -> f64 {
        let delay = self.params.input_delay;
        let tol = 1e-9 * (1.0 + s.abs());
        self.in_flight
            .iter()
            .rev()
            .find(|(t, _)| t + delay <= s + tol)
            .map_or(self.resting, |(_, u)| self.saturate(*u))
    }

    /// Integrates from `t` over `dt` with the command `u` given at `t`; on error the state is
    /// unchanged.
    pub fn advance(&mut self, t: f64, dt: f64, u: f64) -> Result<(), String> {
        if !(u.is_finite() && t.is_finite() && dt.is_finite()) {
            return Err(format!("input u = {u} or step {t} + {dt} is not finite"));
        }
        let p = self.params;
        let count = (dt / p.max_substep).ceil().max(1.0);
        if !(count <= MAX_SUBSTEPS) {
            return Err(format!(
                "step of {dt} s needs {count:.3e} RK4 sub-steps of at most max_substep = {} s, more than {MAX_SUBSTEPS:.0e}",
                p.max_substep
            ));
        }
        let mut next = self.clone();
        next.in_flight.push((t, u));
        // Commands superseded before now - D are no longer needed (keep the one in force).
        let horizon = t - p.input_delay;
        let tol = 1e-9 * (1.0 + t.abs());
        while next.in_flight.len() > 1 && next.in_flight[1].0 <= horizon + tol {
            next.in_flight.remove(0);
        }
        let v_l0 = p.lead_speed(t);
        let mut report = StepReport {
            h_min: next.barrier(&next.x, v_l0),
            t_h_min: t,
            z_min: next.x[Z],
            z_min_stopped: if next.x[V] <= STOPPED && v_l0 <= 0.0 {
                next.x[Z]
            } else {
                f64::INFINITY
            },
            lead_changed: false,
        };
        // A cut-in inside the step: the old lead's profile up to it, then the gap jumps.
        let cut = p.cut_in().within(t, dt);
        let before = AccVehicleLagParams {
            cut_in_gap: 0.0,
            ..p
        };
        // Sub-step boundaries: every switch of the target inside the step, then uniform pieces.
        let mut cuts = vec![t];
        for (tc, _) in &next.in_flight {
            let s = tc + p.input_delay;
            if s > t + tol && s < t + dt - tol {
                cuts.push(s);
            }
        }
        cuts.extend(cut);
        cuts.push(t + dt);
        cuts.sort_by(f64::total_cmp);
        let mut x = next.x;
        for w in cuts.windows(2) {
            let (a, b) = (w[0], w[1]);
            if cut == Some(a) {
                x[Z] = p.cut_in_gap;
                report.lead_changed = true;
            }
            let p = if cut.is_some_and(|tc| b <= tc) {
                before
            } else {
                p
            };
            let target = next.target_at(0.5 * (a + b));
            let n = ((b - a) / p.max_substep).ceil().max(1.0) as usize;
            let hstep = (b - a) / n as f64;
            // The lag's exact response to the target held from a: F(s) = target + (F_a -
            // target) exp(-(s - a) / tau_act); the rest by RK4 with F(s) known.
            let f_a = x[F];
            let force = |s: f64| {
                if p.tau_act > 0.0 {
                    target + (f_a - target) * (-(s - a) / p.tau_act).exp()
                } else {
                    target
                }
            };
            let rhs = |s: f64, y: &Vector4<f64>| {
                let v = y[V].max(0.0);
                let drag = p.f0 + p.f1 * v + p.f2 * v * v;
                let mut accel = (force(s) - drag + p.g * next.disturbance(s, y[P])) / p.m;
                if y[V] <= 0.0 && accel < 0.0 {
                    accel = 0.0;
                }
                vector![v, accel, p.lead_speed(s) - v, 0.0]
            };
            for i in 0..n {
                let s = a + i as f64 * hstep;
                x = rk4_step(rhs, s, &x, hstep);
                x[F] = force(s + hstep);
                x[V] = x[V].max(0.0);
                if !(x.iter().all(|c| c.is_finite()) && x[V] <= MAX_SPEED) {
                    return Err(format!(
                        "the vehicle state left the numeric range (v = {}) under u = {u} N",
                        x[V]
                    ));
                }
                let s_end = s + hstep;
                let v_l = p.lead_speed(s_end);
                let h = next.barrier(&x, v_l);
                if h < report.h_min {
                    (report.h_min, report.t_h_min) = (h, s_end);
                }
                report.z_min = report.z_min.min(x[Z]);
                if x[V] <= STOPPED && v_l <= 0.0 {
                    report.z_min_stopped = report.z_min_stopped.min(x[Z]);
                }
            }
        }
        if cut == Some(t + dt) {
            x[Z] = p.cut_in_gap;
            report.lead_changed = true;
            let h = next.barrier(&x, p.lead_speed(t + dt));
            if h < report.h_min {
                (report.h_min, report.t_h_min) = (h, t + dt);
            }
            report.z_min = report.z_min.min(x[Z]);
        }
        next.x = x;
        next.time = t + dt;
        next.last = report;
        *self = next;
        Ok(())
    }
}

static INFO: SetupInfo = SetupInfo::new(
    "AccVehicleLag",
    "Follower vehicle with a first-order powertrain lag, a dead time, its true mass, road grade with rolling hills, gusts and a lead vehicle, integrated with RK4 sub-steps",
    (20.0, 0.01),
);

static INPUT: InputSpec = InputSpec::new(
    "u",
    "N",
    "Commanded wheel force (the powertrain delivers it after input_delay through the lag tau_act, saturated at -c_d m g and c_a m g)",
    0.0,
    [-U_LIMIT, U_LIMIT],
);

impl PlantSetup for AccVehicleLag {
    type Params = AccVehicleLagParams;

    const INFO: &'static SetupInfo = &INFO;
    const INPUT: &'static InputSpec = &INPUT;
    fn outputs() -> Vec<PlantOutput<Self>> {
        vec![
            PlantOutput::new("p", "m", "Follower position", |m: &Self| m.x[P]),
            PlantOutput::new("v", "m/s", "Follower speed", |m: &Self| m.x[V]),
            PlantOutput::new("z", "m", "Gap to the lead vehicle", |m: &Self| m.x[Z]),
            PlantOutput::new("v_l", "m/s", "Lead vehicle speed", |m: &Self| {
                m.params.lead_speed(m.time)
            }),
            PlantOutput::new("F", "N", "Force the powertrain delivers now", |m: &Self| {
                m.x[F]
            }),
            PlantOutput::new(
                "dtheta",
                "kg",
                "True disturbance d (force g d on the follower: grade, hills, harmonic, bias, gusts)",
                |m: &Self| m.disturbance(m.time, m.x[P]),
            ),
            PlantOutput::new(
                "h",
                "m",
                "The promise h = z - d_standstill - T_h v - v^2/(2 b_e) + v_l^2/(2 a_lead_max), b_e = c_d g - g d_max / m_min",
                |m: &Self| m.h(),
            ),
            PlantOutput::new(
                "h_min",
                "m",
                "Minimum of h over the last communication step (RK4 sub-step points)",
                |m: &Self| m.last.h_min,
            ),
            PlantOutput::new(
                "z_min",
                "m",
                "Smallest gap over the last communication step (RK4 sub-step points)",
                |m: &Self| m.last.z_min,
            ),
            PlantOutput::new(
                "lead_changed",
                "1",
                "1 when a new lead cut in during the last communication step (cut_in_gap), else 0",
                |m: &Self| m.last.lead_changed as u8 as f64,
            )
            .after_parameters(),
        ]
    }
    fn validate(p: &AccVehicleLagParams) -> Result<(), Invalid> {
        p.validate()
    }
    fn start(p: &AccVehicleLagParams, t0: f64) -> Self {
        Self::new(*p, t0)
    }
    fn parameters(&self) -> &AccVehicleLagParams {
        &self.params
    }
    fn advance(&mut self, t: f64, dt: f64, u: f64) -> Result<(), String> {
        AccVehicleLag::advance(self, t, dt, u)
    }
    fn true_disturbance(&self) -> f64 {
        self.disturbance(self.time, self.x[P])
    }
    fn after_step(&self) -> Option<String> {
        outside_safe_set(self.last.h_min, self.last.t_h_min)
    }
    /// [time, h_min, z_min, p, v, z, F, resting, n, (t_i, u_i) * n, lead_changed].
    fn save(&self, out: &mut Vec<f64>) {
        out.extend([self.time, self.last.h_min, self.last.z_min]);
        out.extend(self.x.iter());
        out.push(self.resting);
        out.push(self.in_flight.len() as f64);
        for (t, u) in &self.in_flight {
            out.extend([*t, *u]);
        }
        out.push(self.last.lead_changed as u8 as f64);
    }
    fn load(&mut self, r: &[f64]) -> Result<(), String> {
        let bad = |what: &str| Err(format!("serialized AccVehicleLag state: {what}"));
        if r.len() < 10 || r.iter().any(|v| !v.is_finite()) {
            return bad("too short or not finite");
        }
        let n = r[8];
        if !(n >= 0.0 && n.fract() == 0.0 && r.len() == 10 + 2 * n as usize) {
            return bad("the commands in flight do not match their count");
        }
        if !(0.0..=MAX_SPEED).contains(&r[4]) || r[3].abs() > 1e12 || r[5].abs() > 1e12 {
            return bad("vehicle state out of range");
        }
        let p = &self.params;
        let limit = p.c_a.max(p.c_d) * p.m * p.g * (1.0 + 1e-9);
        if r[6].abs() > limit || r[7].abs() > limit {
            return bad("force beyond the saturation");
        }
        let flag = r[r.len() - 1];
        if !(flag == 0.0 || flag == 1.0) {
            return bad("lead_changed is not 0 or 1");
        }
        let lead_changed = flag == 1.0;
        let flight: Vec<(f64, f64)> = r[9..r.len() - 1].chunks(2).map(|c| (c[0], c[1])).collect();
        if flight.iter().any(|(_, u)| u.abs() > U_LIMIT) {
            return bad("a command in flight beyond the input range");
        }
        self.time = r[0];
        self.last = StepReport {
            h_min: r[1],
            t_h_min: r[0],
            z_min: r[2],
            z_min_stopped: f64::INFINITY,
            lead_changed,
        };
        self.x = vector![r[3], r[4], r[5], r[6]];
        self.resting = r[7];
        self.in_flight = flight;
        Ok(())
    }
}
