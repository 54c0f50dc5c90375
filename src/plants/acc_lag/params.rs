//! The parameters of the ACC through a powertrain (controller and vehicle), its measurements
//! and its plant contract.

use nalgebra::{SVector, vector};

use super::instant::PowertrainModel;
use super::model::AccLagModel;
use crate::contract::{Dobscc, DobsccController, Plant};
use crate::controller::Mode;
use crate::params::{InputSpec, Refusal, Row};
use crate::plants::acc::{ACC_UNITS, inputs as acc_inputs, rows as acc};
use crate::plants::acc::{AccControllerParams, AccModel, AccObserverGain, Barrier};
use crate::setup::SetupInfo;
use crate::tuning::{DisturbanceModel, HasTuning};

/// The rows the controller's and the vehicle's tables share (beside the ACC's physics rows).
pub mod rows {
    use super::Row;

    /// A force limit as a fraction of the true weight m g (tyre friction), 1 by default.
    const fn of_weight(name: &'static str, description: &'static str) -> Row {
        Row::new(name, "1", description, 1.0, [1e-3, 10.0])
    }

    pub const C_A: Row = of_weight(
        "c_a",
        "Largest traction force as a fraction of m g: the powertrain saturates at c_a m g (true mass)",
    );
    pub const C_D: Row = of_weight(
        "c_d",
        "Largest braking force as a fraction of m g: the brakes saturate at -c_d m g (true mass)",
    );
    pub const INPUT_DELAY: Row = Row::new(
        "input_delay",
        "s",
        "Dead time D between a command and the powertrain acting on it (a whole number of T_s for the controller)",
        0.0,
        [0.0, 2.0],
    );
    pub const M_MIN: Row = Row::new(
        "m_min",
        "kg",
        "Lightest mass the certificate covers (b_e uses it)",
        1500.0,
        [1.0, 1e6],
    );
    pub const D_MAX: Row = super::acc::D_MAX.with_default(300.0);
    pub const TAU_MIN: Row = Row::new(
        "tau_min",
        "s",
        "Shortest powertrain lag the certificate covers (tau_min = tau_max = 0: no lag, the ACC's model)",
        0.2,
        [0.0, 10.0],
    );
    pub const TAU_MAX: Row = Row::new(
        "tau_max",
        "s",
        "Longest powertrain lag the certificate covers",
        0.5,
        [0.0, 10.0],
    );
    pub const V_FADE: Row = Row::new(
        "v_fade",
        "m/s",
        "Speed below which the time headway of h fades: T_h psi(v) with psi(v) = v^2 / v_fade below v_fade and v above, so that a car comes to rest in finite time behind a stopped lead (0: T_h v at every speed, whose last approach never ends); with a lag only",
        10.0,
        [0.0, 50.0],
    )
    .after_inputs();
}

crate::params! {
    /// Every tuning value of the ACC controller through a powertrain. The defaults: the ACC of
    /// Section V with a powertrain lag anywhere in [0.2, 0.5] s, a mass anywhere in
    /// [1500, 2100] kg and a disturbance of any waveform with |d| <= 300 kg, |d'| <= 100 kg/s.
    /// `m` is the nominal mass, the observer's, inside [m_min, m_max].
    pub struct AccLagControllerParams in ACC_LAG_CONTROLLER_PARAMS, units ACC_UNITS {
        @sampling { mode: 2.0, T_s: 0.01 }
        m, g, f0, f1, f2 = acc::{M, G, F0, F1, F2};
        c_a, c_d = rows::{C_A, C_D};
        t_h = acc::T_H;
        /// Desired speed of the CLF V = (v - v_d)^2
        v_d "v_d": "m/s" = 24.0, [0.0, 200.0], tunable;
        /// Speed gain of the reference force u_ref = F_r(v) - m k_v (v - v_d)
        k_v "k_v": "1/s" = 1.0, [0.0, 100.0], tunable;
        @qp {
            beta_c: 5.0, sigma: 5.0, beta_e: 10.0, beta: 1.0 / 300.0, mu: 2e-2,
            H: 2.0 / (1650.0 * 1650.0), omega: 2.0 * std::f64::consts::PI,
        }
        l_1, l_2 = acc::{L_1, L_2};
        @class { xi_err0_max: 300.0, d_max: 300.0, dd_max: 100.0 }
        /// Disturbance model: 0 = harmonic of frequency omega (31); 1 = constant bias plus that harmonic, |bias| <= d_bias_max; 2 = bounded rate: any waveform with |d| <= d_max, |d'| <= dd_max
        disturbance_model "disturbance_model": "1" = 2.0, [0.0, 2.0], integer;
        /// Declared bound on the constant part of the disturbance (disturbance_model 1); also in b_e
        d_bias_max "d_bias_max": "kg" = 0.0, [0.0, 1e6];
        d_standstill, a_lead_max = acc::{D_STANDSTILL, A_LEAD_MAX};
        tau_min, tau_max = rows::{TAU_MIN, TAU_MAX};
        /// Quadratic drag inside the powertrain's lag: F' = (sat(u(t - D)) - F) / tau - f2_lag v^2 (the ARCH-COMP ACC benchmark's vehicle, per unit mass, has m mu = 1e-4)
        f2_lag "f2_lag": "N.s/m2" = 0.0, [0.0, 1e4];
        input_delay, m_min = rows::{INPUT_DELAY, M_MIN};
        /// Heaviest mass the certificate covers
        m_max "m_max": "kg" = 2100.0, [1.0, 1e6];
        h_restore_rate, a_comfort = acc::{H_RESTORE_RATE, A_COMFORT};
        v_fade = rows::V_FADE;
    }
}

/// The controller's measurements (speed, gap, lead speed, delivered force), in this order.
pub static ACC_LAG_INPUTS: [InputSpec; 5] = [
    acc_inputs::V,
    acc_inputs::Z,
    acc_inputs::V_L,
    InputSpec::new(
        "F",
        "N",
        "Force the powertrain delivers now (wheel torque over wheel radius); within the saturation [-c_d m_max g, c_a m_max g]",
        0.0,
        [-1e7, 1e7],
    ),
    acc_inputs::LEAD_CHANGED,
];

/// The ACC through a powertrain as a plant of the contract.
pub struct AccLag;

/// The controller for every front end (the `DobsccAccLag` FMU, the CLI, the C API).
pub type AccLagSetup = Dobscc<AccLag, 4>;

/// The controller with its disturbance model.
pub type AccLagController = DobsccController<AccLag, 4>;

impl AccLagControllerParams {
    pub fn disturbance(&self) -> DisturbanceModel {
        match self.disturbance_model as i64 {
            0 => DisturbanceModel::Harmonic,
            1 => DisturbanceModel::BiasHarmonic {
                bias_max: self.d_bias_max,
            },
            _ => DisturbanceModel::BoundedRate,
        }
    }

    /// The bound on the whole |d|: d_max, plus the bias bound for model 1.
    pub fn disturbance_bound(&self) -> f64 {
        self.d_max + self.disturbance().bias_max()
    }

    /// b_e = c_d g - g |d|max / m_min: the braking deceleration guaranteed for the lightest car
    /// (its brakes saturate lowest) under the strongest disturbance.
    pub fn braking_decel(&self) -> f64 {
        self.c_d * self.g - self.g * self.disturbance_bound() / self.m_min
    }

    /// The dead time in samples, when it is a whole number of them.
    pub fn delay_steps(&self) -> Option<usize> {
        let n = self.input_delay / self.t_s;
        let k = n.round();
        ((n - k).abs() <= 1e-6 * n.max(1.0)).then_some(k as usize)
    }

    /// The controller's model: through the lag, or the ACC's (30) when tau_max = 0.
    pub fn model(&self) -> PowertrainModel {
        if self.tau_max == 0.0 {
            // The ACC's model from the rows both tables share, with the braking-distance
            // barrier and this class's b_e.
            let acc: AccControllerParams = crate::params::shared_rows(self);
            PowertrainModel::Instant(AccModel {
                barrier: Barrier::BrakingDistance,
                b_e: self.braking_decel(),
                ..acc.model()
            })
        } else {
            PowertrainModel::Lag(self.lag_model())
        }
    }

    /// The model through the lag.
    pub fn lag_model(&self) -> AccLagModel {
        let b_e = self.braking_decel();
        let accel_max = (self.c_d.max(self.c_a) * self.m_max * self.g
            + self.g * self.disturbance_bound()
            + self.f0
            + self.f1 * DESIGN_SPEED
            + self.f2 * DESIGN_SPEED * DESIGN_SPEED)
            / self.m_min;
        let drag_slope = self.f1 + 2.0 * self.f2 * DESIGN_SPEED;
        let b_q = b_e - self.tau_max * (drag_slope * accel_max + self.g * self.dd_max) / self.m_min;
        AccLagModel {
            m: self.m,
            m_min: self.m_min,
            m_max: self.m_max,
            g: self.g,
            f0: self.f0,
            f1: self.f1,
            f2: self.f2,
            c_a: self.c_a,
            c_d: self.c_d,
            t_h: self.t_h,
            v_fade: self.v_fade,
            v_d: self.v_d,
            k_v: self.k_v,
            d_standstill: self.d_standstill,
            a_lead_max: self.a_lead_max,
            tau_min: self.tau_min,
            tau_max: self.tau_max,
            f2_lag: self.f2_lag,
            d_max: self.disturbance_bound(),
            dd_max: self.dd_max,
            b_e,
            b_q,
            accel_max,
            response: crate::plants::acc::response::Response {
                rate: self.h_restore_rate,
                a_comfort: self.a_comfort,
            },
            dead_time: self.input_delay,
        }
    }

    pub fn build(&self) -> Result<AccLagController, crate::controller::ConfigError> {
        <AccLagSetup as crate::setup::ControllerSetup>::build(self)
    }

    pub fn validate(&self) -> Result<(), crate::params::Invalid> {
        <AccLagSetup as crate::setup::ControllerSetup>::validate(self)
    }
}

/// The speed up to which b_q accounts for the drag's slope (m/s): the certificate stays sound
/// above it (every hold is bounded by interval arithmetic), full braking may then no longer
/// keep h_lag' >= 0 on the boundary.
pub const DESIGN_SPEED: f64 = 50.0;

impl Plant<4> for AccLag {
    const INFO: SetupInfo = SetupInfo::new(
        "DobsccAccLag",
        "Disturbance-observer-based safety-critical adaptive cruise controller for a vehicle with a powertrain lag, a dead time, an uncertain mass and a disturbance of bounded rate (certified from the first sample)",
        (10.0, 0.01),
    );
    type Params = AccLagControllerParams;
    type Model = PowertrainModel;
    type Gain = AccObserverGain;

    const INPUTS: &'static [InputSpec] = &ACC_LAG_INPUTS;
    fn split(y: &[f64]) -> (SVector<f64, 4>, f64) {
        (vector![0.0, y[0], y[1], y[3]], y[2])
    }
    fn announced_change(y: &[f64]) -> bool {
        y.get(4).is_some_and(|v| acc_inputs::lead_changed(*v))
    }
    fn model(p: &AccLagControllerParams) -> PowertrainModel {
        p.model()
    }
    fn gain(p: &AccLagControllerParams) -> AccObserverGain {
        let (l_1, l_2) = (p.l_1, p.l_2);
        AccObserverGain { l_1, l_2 }
    }
    fn disturbance_model(p: &AccLagControllerParams) -> DisturbanceModel {
        p.disturbance()
    }
    fn delay_steps(p: &AccLagControllerParams) -> usize {
        p.delay_steps().unwrap_or(0)
    }
    /// Configurations the certificate cannot cover, refused with the parameter that makes them.
    fn check(p: &AccLagControllerParams) -> Result<(), Refusal> {
        if p.tuning().mode() != Mode::DobsccSampled {
            return Err(Refusal::new(
                &crate::params::shared::MODE,
                format!(
                    "mode = {}: the powertrain model is certified in mode 2 only (u reaches h through the lag: the continuous constraint of modes 0 and 1 has no input in it)",
                    p.mode
                ),
            ));
        }
        if p.tau_min > p.tau_max {
            return Err(Refusal::new(
                &rows::TAU_MIN,
                format!(
                    "tau_min = {} s is above tau_max = {} s",
                    p.tau_min, p.tau_max
                ),
            ));
        }
        if !(p.m_min <= p.m && p.m <= p.m_max) {
            return Err(Refusal::new(
                &acc::M,
                format!(
                    "the nominal mass m = {} kg is outside [m_min, m_max] = [{}, {}] kg",
                    p.m, p.m_min, p.m_max
                ),
            ));
        }
        match p.delay_steps() {
            None => {
                return Err(Refusal::new(
                    &rows::INPUT_DELAY,
                    format!(
                        "input_delay = {} s is not a whole number of T_s = {} s (the controller covers a dead time of whole samples: choose T_s that divides it)",
                        p.input_delay, p.t_s
                    ),
                ));
            }
            Some(n) if n > crate::controller::MAX_DELAY_STEPS => {
                return Err(Refusal::new(
                    &rows::INPUT_DELAY,
                    format!(
                        "input_delay = {} s is {n} samples of T_s = {} s; at most {} are supported (raise T_s)",
                        p.input_delay,
                        p.t_s,
                        crate::controller::MAX_DELAY_STEPS
                    ),
                ));
            }
            Some(_) => {}
        }
        let b_e = p.braking_decel();
        if !(b_e > 0.0) {
            return Err(Refusal::new(
                &rows::D_MAX,
                format!(
                    "d_max = {} kg: the braking authority c_d g = {:.4} m/s2 cannot dominate the declared disturbance g d_max / m_min (b_e = {b_e:.4} m/s2 <= 0)",
                    p.disturbance_bound(),
                    p.c_d * p.g
                ),
            ));
        }
        if p.tau_max == 0.0 && p.v_fade != 0.0 {
            return Err(Refusal::new(
                &rows::V_FADE,
                format!(
                    "v_fade = {} m/s with tau_max = 0: without a lag the model is the ACC's, whose headway T_h v does not fade (set v_fade = 0)",
                    p.v_fade
                ),
            ));
        }
        if p.tau_max == 0.0 {
            // The ACC's model: one mass.
            if !(p.m_min == p.m && p.m == p.m_max) {
                return Err(Refusal::new(
                    &rows::M_MIN,
                    format!(
                        "tau_max = 0: a powertrain without a lag is the ACC's model, which knows one mass; set m_min = m_max = m (now [{}, {}] kg, m = {} kg)",
                        p.m_min, p.m_max, p.m
                    ),
                ));
            }
            return Ok(());
        }
        if p.tau_min == 0.0 {
            return Err(Refusal::new(
                &rows::TAU_MIN,
                format!(
                    "tau_min = 0 with tau_max = {} s: a lag that may be instantaneous leaves the force's rate unbounded; set tau_min > 0, or tau_min = tau_max = 0 for a powertrain without a lag",
                    p.tau_max
                ),
            ));
        }
        let model = p.lag_model();
        let b_q = model.b_q;
        if !(b_q > 0.0) {
            return Err(Refusal::new(
                &rows::TAU_MAX,
                format!(
                    "tau_max = {} s: over the lag the disturbance's rate dd_max = {} kg/s and the drag use up the whole braking deceleration b_e = {b_e:.4} m/s2 (b_q = {b_q:.4} m/s2 <= 0): lower tau_max or dd_max",
                    p.tau_max, p.dd_max
                ),
            ));
        }
        // Full braking keeps h_lag up at speeds up to DESIGN_SPEED (b_q's drag slope): a
        // window that starts from v_d, after the commands in flight, must stay below it. (The
        // only condition on the period and the dead time: every beta_c > 0 certifies.)
        let horizon = p.t_s + p.input_delay;
        let reach = p.v_d + model.accel_bound(p.v_d, horizon) * horizon;
        if !(reach <= DESIGN_SPEED) {
            return Err(Refusal::new(
                &crate::params::shared::T_S,
                format!(
                    "T_s = {} s with input_delay = {} s: from v_d = {} m/s a window may reach {reach:.1} m/s, beyond the {DESIGN_SPEED} m/s up to which full braking is certified to keep h_lag (b_q uses the drag's slope there): shorten T_s or input_delay, or lower v_d",
                    p.t_s, p.input_delay, p.v_d
                ),
            ));
        }
        Ok(())
    }
}
