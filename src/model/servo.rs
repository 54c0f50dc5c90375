//! A servo joint with a position limit: `x = [theta, omega]`, `theta' = omega`,
//! `J omega' = u - b omega + d(t)` (a matched disturbance torque), `|u| <= u_max`.
//!
//! Safe set: `theta <= theta_max` through the braking-distance barrier
//! `h = theta_max - theta - t_h w - w^2 / (2 a_e)`, `w = max(omega, 0)`, `a_e = (u_max - d_max) / J`
//! the deceleration guaranteed under the declared disturbance bound (relative degree one in u).
//! The reaction time t_h leaves full braking the slack `h' >= t_h a_e > 0` at h = 0, so the
//! certificate stays feasible at the limit despite the width of the hold's bounds.
//! Tracking: `V = (omega + k (theta - theta_ref))^2`, which drives theta to theta_ref; with
//! theta_ref beyond theta_max the barrier has to stop the joint at the limit.
//!
//! The model supplies only what the controller needs; the Lie derivatives, the hold bound, the
//! observer's quadrature bound and the certificate follow without any change elsewhere.

use nalgebra::{SMatrix, SVector, Vector2, vector};

use super::{ControlAffine, HoldSegment, ObserverGain};
use crate::controller::{ConfigError, Controller, ControllerConfig, MAX_LATENCY, Mode};
use crate::dual::Scalar;
use crate::interval::Interval;
use crate::observer::{Exosystem, MAX_BLOCKS, injection_poles};
use crate::params::{InputSpec, ParamSpec, check_all};
use crate::setup::{ControllerSetup, Measurement, OutputUnits, PlantOutput, PlantSetup, SetupInfo};
use crate::sim::{Wave, rk4_harmonic_hold};

pub type ServoState = Vector2<f64>;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoModel {
    /// Inertia J (kg m^2).
    pub j: f64,
    /// Viscous friction b (N m s/rad).
    pub b: f64,
    /// Torque limit (N m).
    pub u_max: f64,
    /// Position limit (rad).
    pub theta_max: f64,
    /// Position reference (rad).
    pub theta_ref: f64,
    /// CLF gain k (1/s).
    pub k: f64,
    /// Declared disturbance bound |d| <= d_max (N m).
    pub d_max: f64,
    /// Reaction time t_h of the barrier (s).
    pub t_h: f64,
}

impl Default for ServoModel {
    fn default() -> Self {
        Self {
            j: 0.01,
            b: 0.1,
            u_max: 2.0,
            theta_max: 1.0,
            theta_ref: 1.5,
            k: 5.0,
            d_max: 0.5,
            t_h: 0.02,
        }
    }
}

impl ServoModel {
    /// Guaranteed braking deceleration a_e (rad/s^2).
    pub fn braking(&self) -> f64 {
        (self.u_max - self.d_max) / self.j
    }
}

/// The joint has no exogenous signal; `w` is unused (0).
impl ControlAffine<2> for ServoModel {
    type Exo = f64;

    fn f(&self, x: &ServoState, _: &f64) -> ServoState {
        vector![x[1], -self.b * x[1] / self.j]
    }
    fn g1(&self, _: &ServoState) -> ServoState {
        vector![0.0, 1.0 / self.j]
    }
    fn g2(&self, _: &ServoState) -> ServoState {
        vector![0.0, 1.0 / self.j]
    }
    fn h(&self, x: &ServoState, _: &f64) -> f64 {
        let w = x[1].max(0.0);
        self.theta_max - x[0] - self.t_h * w - w * w / (2.0 * self.braking())
    }
    fn h_lower(&self, x: &ServoState, _: &f64) -> f64 {
        let xs = [Interval::point(x[0]), Interval::point(x[1])];
        super::derived::Equations::h(self, &xs, Interval::point(0.0)).lo
    }
    fn grad_h(&self, x: &ServoState, _: &f64) -> ServoState {
        let dw = if x[1] > 0.0 {
            self.t_h + x[1] / self.braking()
        } else {
            0.0
        };
        vector![-1.0, -dw]
    }
    fn clf(&self, x: &ServoState, _: &f64) -> f64 {
        (x[1] + self.k * (x[0] - self.theta_ref)).powi(2)
    }
    fn grad_clf(&self, x: &ServoState, _: &f64) -> ServoState {
        let s = 2.0 * (x[1] + self.k * (x[0] - self.theta_ref));
        vector![s * self.k, s]
    }
    /// The friction torque: the input that holds the speed.
    fn u_ref(&self, x: &ServoState, _: &f64) -> f64 {
        self.b * x[1]
    }
    fn input_bounds(&self) -> (f64, f64) {
        (-self.u_max, self.u_max)
    }
    fn k_d(&self, _: &ServoState) -> f64 {
        -1.0
    }
    /// Full braking torque: h' increases as omega' falls, wherever dh/domega != 0.
    fn safest_input(&self, _: &ServoState, _: &f64) -> Option<f64> {
        Some(-self.u_max)
    }
    fn exo_rate_bound(&self) -> f64 {
        0.0
    }

    type Region = Interval;

    fn region_at(&self, x: &ServoState, _: &f64) -> Interval {
        Interval::point(x[1])
    }

    /// `h' = -omega - (t_h + omega / a_e) omega'` where omega > 0 (else `-omega`), over the
    /// speeds reached in the segment: the slope of h in omega lies in `[0, t_h + omega_hi / a_e]`.
    fn hold_segment(
        &self,
        start: &Interval,
        duration: f64,
        u: Interval,
        d: Interval,
    ) -> HoldSegment<Interval> {
        let torque = u + d;
        let accel = |w: Interval| (torque - w.scale(self.b)).scale(1.0 / self.j);
        // |omega'| <= (|u| + |d| + b |omega|) / J and |omega| <= |omega_0| + duration |omega'|max:
        // a fixed point while b duration < J.
        let slack = self.j - self.b * duration;
        let reach = if slack > 0.0 {
            (torque.mag() + self.b * start.mag()) / slack
        } else {
            f64::INFINITY
        };
        let mut w = start.sweep(Interval::new(-reach, reach), duration);
        for _ in 0..2 {
            w = start.sweep(accel(w), duration).clip(w);
        }
        let a = accel(w);
        let positive = w.max_with(0.0);
        let mut slope = positive.scale(1.0 / self.braking()) + self.t_h;
        if w.lo <= 0.0 {
            slope = slope.hull(Interval::point(0.0));
        }
        HoldSegment {
            hdot_min: -w.hi - (slope * a).hi,
            reached: w,
        }
    }

    /// `s (f + g1 u)` picks `J omega'`-like terms: `(f_omega)'' = -b omega'' / J` with
    /// `omega'' = (-b omega' + d') / J`; `(f_theta)'' = omega''`.
    fn drift_curvature_bound(
        &self,
        x: &ServoState,
        _: &f64,
        period: f64,
        d_max: f64,
        dd_max: f64,
    ) -> ServoState {
        let slack = (self.j - self.b * period).max(1e-12);
        let accel = (self.u_max + d_max + self.b * x[1].abs()) / slack;
        let jerk = (self.b * accel + dd_max) / self.j;
        vector![jerk, self.b * jerk / self.j]
    }
}

/// The joint as bare equations: [`super::derived::Derived`] derives every bound from them.
impl super::derived::Equations<2> for ServoModel {
    fn f<S: Scalar>(&self, x: &[S; 2], _w: S) -> [S; 2] {
        [x[1], x[1].scale(-self.b / self.j)]
    }
    fn g1<S: Scalar>(&self, _x: &[S; 2]) -> [S; 2] {
        [S::constant(0.0), S::constant(1.0 / self.j)]
    }
    fn g2<S: Scalar>(&self, _x: &[S; 2]) -> [S; 2] {
        [S::constant(0.0), S::constant(1.0 / self.j)]
    }
    fn h<S: Scalar>(&self, x: &[S; 2], _w: S) -> S {
        let w = x[1].relu();
        S::constant(self.theta_max)
            - x[0]
            - w.scale(self.t_h)
            - w.square().scale(1.0 / (2.0 * self.braking()))
    }
    fn clf<S: Scalar>(&self, x: &[S; 2], _w: S) -> S {
        (x[1] + (x[0] - S::constant(self.theta_ref)).scale(self.k)).square()
    }
    fn u_ref(&self, x: &[f64; 2], _w: f64) -> f64 {
        self.b * x[1]
    }
    fn input_set(&self) -> (f64, f64) {
        (-self.u_max, self.u_max)
    }
    fn safest_input(&self) -> Option<f64> {
        Some(-self.u_max)
    }
}

/// Observer gain r(x) = [l_1 J omega; l_2 J omega], so s(x) g2 = [l_1; l_2].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoObserverGain {
    pub l_1: f64,
    pub l_2: f64,
    pub j: f64,
}

impl ObserverGain<2, 2> for ServoObserverGain {
    fn r(&self, x: &ServoState) -> SVector<f64, 2> {
        vector![self.l_1 * self.j * x[1], self.l_2 * self.j * x[1]]
    }
    fn s(&self, _: &ServoState) -> SMatrix<f64, 2, 2> {
        SMatrix::<f64, 2, 2>::new(0.0, self.l_1 * self.j, 0.0, self.l_2 * self.j)
    }
}

/// Every tuning value of the servo controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoControllerParams {
    pub mode: f64,
    pub t_s: f64,
    pub latency_steps: f64,
    pub j: f64,
    pub b: f64,
    pub u_max: f64,
    pub theta_max: f64,
    pub theta_ref: f64,
    pub k: f64,
    pub t_h: f64,
    pub beta_c: f64,
    pub sigma: f64,
    pub beta_e: f64,
    pub beta: f64,
    pub mu: f64,
    pub h_weight: f64,
    pub omega: f64,
    pub l_1: f64,
    pub l_2: f64,
    pub xi_hat0_1: f64,
    pub xi_hat0_2: f64,
    pub xi_err0_max: f64,
    pub d_max: f64,
    pub dd_max: f64,
}

impl Default for ServoControllerParams {
    /// J = 0.01 kg m^2, b = 0.1 N m s/rad, |u| <= 2 N m, d = 0.5 cos(4 pi t) N m declared,
    /// theta_max = 1 rad, theta_ref = 1.5 rad, T_s = 1 ms.
    fn default() -> Self {
        let m = ServoModel::default();
        let omega = 4.0 * std::f64::consts::PI;
        Self {
            mode: 2.0,
            t_s: 0.001,
            latency_steps: 0.0,
            j: m.j,
            b: m.b,
            u_max: m.u_max,
            theta_max: m.theta_max,
            theta_ref: m.theta_ref,
            k: m.k,
            t_h: m.t_h,
            beta_c: 20.0,
            sigma: 10.0,
            beta_e: 20.0,
            beta: 1.0,
            mu: 1e-4,
            h_weight: 1.0,
            omega,
            l_1: 40.0,
            l_2: 400.0,
            xi_hat0_1: 0.0,
            xi_hat0_2: 0.0,
            xi_err0_max: m.d_max,
            d_max: m.d_max,
            dd_max: omega * m.d_max,
        }
    }
}

/// The physics rows the servo controller and plant tables share, declared once.
macro_rules! servo_physics {
    ($s:ty, J) => {
        ParamSpec::real(
            "J",
            "kg.m2",
            "Joint inertia",
            (Some(1e-6), Some(1e3)),
            |s: &$s| s.j,
            |s, v| s.j = v,
        )
    };
    ($s:ty, b) => {
        ParamSpec::real(
            "b",
            "N.m.s/rad",
            "Viscous friction",
            (Some(0.0), Some(1e3)),
            |s: &$s| s.b,
            |s, v| s.b = v,
        )
    };
}

macro_rules! servo_param {
    ($name:literal, $field:ident, $unit:literal, $min:expr, $max:expr, $strict:expr, $tun:expr, $desc:literal) => {
        ParamSpec::<ServoControllerParams> {
            name: $name,
            unit: $unit,
            description: $desc,
            min: $min,
            max: $max,
            strict_min: $strict,
            integer: false,
            tunable: $tun,
            get: |s| s.$field,
            set: |s, v| s.$field = v,
        }
    };
}

/// The servo controller's parameter table.
pub static SERVO_CONTROLLER_PARAMS: &[ParamSpec<ServoControllerParams>] = &[
    ParamSpec {
        name: "mode",
        unit: "1",
        description: "Controller: 0 = SCC (nominal CBF-CLF QP), 1 = DOBSCC with the continuous constraint (13), 2 = sampled-data DOBSCC (21) certified over the whole hold",
        min: Some(0.0),
        max: Some(2.0),
        strict_min: false,
        integer: true,
        tunable: false,
        get: |s| s.mode,
        set: |s, v| s.mode = v,
    },
    ParamSpec {
        name: "latency_steps",
        unit: "1",
        description: "Steps between a sample and the application of its input (0: applied in the step it was computed for; 1: one step late, as Jacobi masters apply it)",
        min: Some(0.0),
        max: Some(MAX_LATENCY as f64),
        strict_min: false,
        integer: true,
        tunable: false,
        get: |s| s.latency_steps,
        set: |s, v| s.latency_steps = v,
    },
    servo_param!(
        "T_s",
        t_s,
        "s",
        Some(0.0),
        Some(1.0),
        true,
        false,
        "Sampling period T: the longest hold covered by the certificate; a longer communication step is refused"
    ),
    servo_physics!(ServoControllerParams, J),
    servo_physics!(ServoControllerParams, b),
    servo_param!(
        "u_max",
        u_max,
        "N.m",
        Some(0.0),
        Some(1e4),
        true,
        false,
        "Torque limit |u| <= u_max"
    ),
    servo_param!(
        "theta_max",
        theta_max,
        "rad",
        Some(-1e3),
        Some(1e3),
        false,
        false,
        "Position limit: safe set theta <= theta_max"
    ),
    servo_param!(
        "theta_ref",
        theta_ref,
        "rad",
        Some(-1e3),
        Some(1e3),
        false,
        true,
        "Position reference of the CLF (may lie beyond theta_max: the barrier stops the joint)"
    ),
    servo_param!(
        "k",
        k,
        "1/s",
        Some(0.0),
        Some(1e4),
        true,
        true,
        "CLF gain: V = (theta_dot + k (theta - theta_ref))^2"
    ),
    servo_param!(
        "t_h",
        t_h,
        "s",
        Some(0.0),
        Some(10.0),
        false,
        false,
        "Reaction time in h = theta_max - theta - t_h w - w^2 / (2 a_e), w = max(theta_dot, 0)"
    ),
    servo_param!(
        "beta_c",
        beta_c,
        "1/s",
        Some(0.0),
        Some(1e6),
        true,
        false,
        "CBF rate beta_c; Theorem 1 needs 2 beta_e > beta_c > 0"
    ),
    servo_param!(
        "sigma",
        sigma,
        "1/s",
        Some(0.0),
        Some(1e6),
        true,
        true,
        "CLF rate sigma"
    ),
    servo_param!(
        "beta_e",
        beta_e,
        "1/s",
        Some(0.0),
        Some(1e6),
        true,
        false,
        "Observer error decay rate beta_e of Lemma 1 (mode 1)"
    ),
    servo_param!(
        "beta",
        beta,
        "rad/(N.m)2",
        Some(0.0),
        Some(1e12),
        true,
        false,
        "Weight beta of h_e = h - beta e^2/2 (12), mode 1"
    ),
    servo_param!(
        "mu",
        mu,
        "s6/rad4",
        Some(0.0),
        Some(1e12),
        true,
        true,
        "Penalty mu of the CLF slack delta in the QP (17)"
    ),
    servo_param!(
        "H",
        h_weight,
        "1/(N.m)2",
        Some(0.0),
        Some(1e12),
        true,
        true,
        "Weight H of (u_bar - u_ref)^2 in the QP (17)"
    ),
    servo_param!(
        "omega",
        omega,
        "rad/s",
        Some(0.0),
        Some(1e5),
        true,
        false,
        "Angular frequency of the harmonic disturbance model A = [0 1; -omega^2 0], C = [1 0]"
    ),
    servo_param!(
        "l_1",
        l_1,
        "1/s",
        Some(-1e9),
        Some(1e9),
        false,
        false,
        "Observer gain: r(x) = [l_1 J theta_dot; l_2 J theta_dot]"
    ),
    servo_param!(
        "l_2",
        l_2,
        "1/s2",
        Some(-1e9),
        Some(1e9),
        false,
        false,
        "Observer gain: second coefficient of r(x)"
    ),
    servo_param!(
        "xi_hat0_1",
        xi_hat0_1,
        "N.m",
        Some(-1e6),
        Some(1e6),
        false,
        false,
        "Observer initial estimate of d(0)"
    ),
    servo_param!(
        "xi_hat0_2",
        xi_hat0_2,
        "N.m/s",
        Some(-1e9),
        Some(1e9),
        false,
        false,
        "Observer initial estimate of d'(0)"
    ),
    servo_param!(
        "xi_err0_max",
        xi_err0_max,
        "N.m",
        Some(0.0),
        Some(1e6),
        false,
        false,
        "Declared bound on the initial estimation error sqrt(e^2 + (e'/omega)^2)"
    ),
    servo_param!(
        "d_max",
        d_max,
        "N.m",
        Some(0.0),
        Some(1e6),
        false,
        false,
        "Declared bound on the amplitude of the harmonic disturbance torque"
    ),
    servo_param!(
        "dd_max",
        dd_max,
        "N.m/s",
        Some(0.0),
        Some(1e9),
        false,
        false,
        "Declared rate bound |d'| <= dd_max (at least omega d_max)"
    ),
];

/// The servo's measurements.
pub static SERVO_INPUTS: [InputSpec; 2] = [
    InputSpec {
        name: "theta",
        unit: "rad",
        description: "Measured joint angle",
        start: 0.0,
        min: -1e4,
        max: 1e4,
    },
    InputSpec {
        name: "theta_dot",
        unit: "rad/s",
        description: "Measured joint speed",
        start: 0.0,
        min: -1e5,
        max: 1e5,
    },
];

impl Measurement<2> for ServoModel {
    fn split(y: &[f64]) -> (ServoState, f64) {
        (vector![y[0], y[1]], 0.0)
    }
}

impl ServoControllerParams {
    pub fn model(&self) -> ServoModel {
        ServoModel {
            j: self.j,
            b: self.b,
            u_max: self.u_max,
            theta_max: self.theta_max,
            theta_ref: self.theta_ref,
            k: self.k,
            d_max: self.d_max,
            t_h: self.t_h,
        }
    }

    pub fn mode(&self) -> Mode {
        Mode::from_index(self.mode as i64).unwrap_or(Mode::DobsccSampled)
    }

    pub fn validate(&self) -> Result<(), String> {
        check_all(SERVO_CONTROLLER_PARAMS, self)?;
        if !(2.0 * self.beta_e > self.beta_c) {
            return Err(format!(
                "Theorem 1 needs 2 beta_e > beta_c > 0 (beta_e = {}, beta_c = {})",
                self.beta_e, self.beta_c
            ));
        }
        if !(self.u_max > self.d_max) {
            return Err(format!(
                "the torque limit u_max = {} N.m cannot dominate the declared disturbance d_max = {} N.m: the joint cannot be stopped",
                self.u_max, self.d_max
            ));
        }
        if self.mode() == Mode::DobsccSampled
            && self.dd_max < self.omega * self.d_max * (1.0 - 1e-12)
        {
            return Err(format!(
                "dd_max = {} N.m/s is below omega d_max = {:.6} N.m/s, the largest rate of a harmonic within the declared amplitude",
                self.dd_max,
                self.omega * self.d_max
            ));
        }
        Ok(())
    }

    pub fn build(&self) -> Result<ServoController, ConfigError> {
        self.build_with(self.model())
    }

    /// The controller of these parameters over another model of the same joint, e.g.
    /// `Derived(p.model())` for the bounds derived from the equations instead of the hand ones.
    pub fn build_with<M: ControlAffine<2>>(
        &self,
        model: M,
    ) -> Result<Controller<M, ServoObserverGain, 2, 2, 2>, ConfigError> {
        self.validate().map_err(ConfigError::Invalid)?;
        let gain = ServoObserverGain {
            l_1: self.l_1,
            l_2: self.l_2,
            j: self.j,
        };
        let exo = Exosystem::harmonic(self.omega);
        // A - L C with L = s g2 = [l_1, l_2].
        let poles = injection_poles(&exo, &vector![self.l_1, self.l_2]);
        let mut xi_err0 = [0.0; MAX_BLOCKS];
        xi_err0[0] = self.xi_err0_max;
        let config = ControllerConfig {
            mode: self.mode(),
            period: self.t_s,
            latency_steps: self.latency_steps as usize,
            beta_c: self.beta_c,
            sigma: self.sigma,
            beta_e: self.beta_e,
            beta: self.beta,
            mu: self.mu,
            h_weight: self.h_weight,
            d_max: self.d_max,
            dd_max: self.dd_max,
            xi_err0,
            class_radii: [self.d_max, 0.0, 0.0, 0.0],
            xi_hat0: vector![self.xi_hat0_1, self.xi_hat0_2],
        };
        Controller::new(model, gain, exo, poles, config)
    }
}

/// The servo controller.
pub type ServoController = Controller<ServoModel, ServoObserverGain, 2, 2, 2>;

/// The servo controller for the generic front ends (the `DobsccServo` FMU, the CLI, the C API).
pub struct ServoSetup;

static SERVO_INFO: SetupInfo = SetupInfo {
    name: "DobsccServo",
    description: "Disturbance-observer-based safety-critical position-limited servo controller (CBF-CLF QP, nonlinear disturbance observer, sampled-data certificate)",
    // 1000 steps of T_s (fmpy doubles its output interval above 1000 points).
    default_stop: 1.0,
    default_step: 0.001,
};

static SERVO_UNITS: OutputUnits = OutputUnits {
    input: "N.m",
    disturbance: "N.m",
    barrier: "rad",
    barrier_rate: "rad/s",
    clf: "rad2/s2",
    clf_rate: "rad2/s3",
};

impl ControllerSetup for ServoSetup {
    type Params = ServoControllerParams;
    type Controller = ServoController;

    fn info() -> &'static SetupInfo {
        &SERVO_INFO
    }
    fn params() -> &'static [ParamSpec<ServoControllerParams>] {
        SERVO_CONTROLLER_PARAMS
    }
    fn inputs() -> &'static [InputSpec] {
        &SERVO_INPUTS
    }
    fn units() -> &'static OutputUnits {
        &SERVO_UNITS
    }
    fn validate(p: &ServoControllerParams) -> Result<(), String> {
        p.validate()
    }
    fn build(p: &ServoControllerParams) -> Result<ServoController, ConfigError> {
        p.build()
    }
    fn tune(c: &mut ServoController, p: &ServoControllerParams) {
        c.model.theta_ref = p.theta_ref;
        c.model.k = p.k;
        c.config.sigma = p.sigma;
        c.config.mu = p.mu;
        c.config.h_weight = p.h_weight;
    }
    fn mode(p: &ServoControllerParams) -> Mode {
        p.mode()
    }
    fn period(p: &ServoControllerParams) -> f64 {
        p.t_s
    }
}

/// Every parameter of the servo plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoPlantParams {
    pub j: f64,
    pub b: f64,
    pub theta0: f64,
    pub theta_dot0: f64,
    pub dist_amp: f64,
    pub dist_freq: f64,
    pub dist_phase: f64,
    pub dist_bias: f64,
    pub max_substep: f64,
}

impl Default for ServoPlantParams {
    /// J = 0.01 kg m^2, b = 0.1 N m s/rad, at rest at 0, d = 0.5 cos(2 pi 2 t) N m.
    fn default() -> Self {
        Self {
            j: 0.01,
            b: 0.1,
            theta0: 0.0,
            theta_dot0: 0.0,
            dist_amp: 0.5,
            dist_freq: 2.0,
            dist_phase: 0.0,
            dist_bias: 0.0,
            max_substep: 1e-4,
        }
    }
}

macro_rules! plant_param {
    ($name:literal, $field:ident, $unit:literal, $min:expr, $max:expr, $strict:expr, $desc:literal) => {
        ParamSpec::<ServoPlantParams> {
            name: $name,
            unit: $unit,
            description: $desc,
            min: $min,
            max: $max,
            strict_min: $strict,
            integer: false,
            tunable: false,
            get: |s| s.$field,
            set: |s, v| s.$field = v,
        }
    };
}

/// The servo plant's parameter table.
pub static SERVO_PLANT_PARAMS: &[ParamSpec<ServoPlantParams>] = &[
    servo_physics!(ServoPlantParams, J),
    servo_physics!(ServoPlantParams, b),
    plant_param!(
        "theta0",
        theta0,
        "rad",
        Some(-1e3),
        Some(1e3),
        false,
        "Initial angle"
    ),
    plant_param!(
        "theta_dot0",
        theta_dot0,
        "rad/s",
        Some(-1e4),
        Some(1e4),
        false,
        "Initial speed"
    ),
    plant_param!(
        "dist_amp",
        dist_amp,
        "N.m",
        Some(0.0),
        Some(1e4),
        false,
        "Amplitude of the disturbance torque d = dist_bias + dist_amp cos(2 pi dist_freq t + dist_phase)"
    ),
    plant_param!(
        "dist_freq",
        dist_freq,
        "Hz",
        Some(0.0),
        Some(1e4),
        false,
        "Frequency of the disturbance torque"
    ),
    plant_param!(
        "dist_phase",
        dist_phase,
        "rad",
        Some(-1e3),
        Some(1e3),
        false,
        "Phase of the disturbance torque"
    ),
    plant_param!(
        "dist_bias",
        dist_bias,
        "N.m",
        Some(-1e4),
        Some(1e4),
        false,
        "Constant part of the disturbance torque"
    ),
    plant_param!(
        "max_substep",
        max_substep,
        "s",
        Some(0.0),
        Some(1.0),
        true,
        "Largest RK4 sub-step"
    ),
];

/// Largest |u| the servo plant accepts (N m).
pub const SERVO_U_LIMIT: f64 = 1e6;

/// Largest number of RK4 sub-steps in one step.
const SERVO_MAX_SUBSTEPS: f64 = 2e6;

/// The servo joint integrated with RK4 sub-steps; `theta_peak` is the largest angle at the
/// sub-step points of the last step (its start included).
#[derive(Clone, Debug, PartialEq)]
pub struct ServoPlant {
    pub params: ServoPlantParams,
    pub x: ServoState,
    pub time: f64,
    pub theta_peak: f64,
}

impl ServoPlant {
    /// The true disturbance torque at `t`.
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
}

static SERVO_PLANT_INFO: SetupInfo = SetupInfo {
    name: "ServoPlant",
    description: "Servo joint J theta'' = u - b theta' + d(t) with a harmonic disturbance torque, integrated with RK4 sub-steps",
    default_stop: 5.0,
    default_step: 0.001,
};

static SERVO_PLANT_INPUT: InputSpec = InputSpec {
    name: "u",
    unit: "N.m",
    description: "Torque applied to the joint",
    start: 0.0,
    min: -SERVO_U_LIMIT,
    max: SERVO_U_LIMIT,
};

static SERVO_PLANT_OUTPUTS: &[PlantOutput<ServoPlant>] = &[
    PlantOutput {
        name: "theta",
        unit: "rad",
        description: "Joint angle",
        get: |m| m.x[0],
    },
    PlantOutput {
        name: "theta_dot",
        unit: "rad/s",
        description: "Joint speed",
        get: |m| m.x[1],
    },
    PlantOutput {
        name: "theta_peak",
        unit: "rad",
        description: "Largest angle over the last communication step (RK4 sub-step points)",
        get: |m| m.theta_peak,
    },
    PlantOutput {
        name: "d",
        unit: "N.m",
        description: "True disturbance torque",
        get: |m| m.disturbance(m.time),
    },
];

impl PlantSetup for ServoPlant {
    type Params = ServoPlantParams;

    fn info() -> &'static SetupInfo {
        &SERVO_PLANT_INFO
    }
    fn params() -> &'static [ParamSpec<ServoPlantParams>] {
        SERVO_PLANT_PARAMS
    }
    fn input() -> &'static InputSpec {
        &SERVO_PLANT_INPUT
    }
    fn outputs() -> &'static [PlantOutput<Self>] {
        SERVO_PLANT_OUTPUTS
    }
    fn validate(p: &ServoPlantParams) -> Result<(), String> {
        check_all(SERVO_PLANT_PARAMS, p)
    }
    fn start(p: &ServoPlantParams, t0: f64) -> Self {
        Self {
            params: *p,
            x: vector![p.theta0, p.theta_dot0],
            time: t0,
            theta_peak: p.theta0,
        }
    }
    fn parameters(&self) -> &ServoPlantParams {
        &self.params
    }
    fn advance(&mut self, t: f64, dt: f64, u: f64) -> Result<(), String> {
        if !(u.is_finite() && t.is_finite() && dt.is_finite() && dt >= 0.0) {
            return Err(format!("input u = {u} or step {t} + {dt} is not finite"));
        }
        let count = (dt / self.params.max_substep).ceil().max(1.0);
        if !(count <= SERVO_MAX_SUBSTEPS) {
            return Err(format!(
                "step of {dt} s needs {count:.3e} RK4 sub-steps of at most max_substep = {} s, more than {SERVO_MAX_SUBSTEPS:.0e}",
                self.params.max_substep
            ));
        }
        let p = &self.params;
        let mut peak = self.x[0];
        let x = rk4_harmonic_hold(
            &self.x,
            (t, dt, count as usize),
            self.wave(),
            |_, x, d| vector![x[1], (u - p.b * x[1] + d) / p.j],
            |_, x| {
                if !(x.iter().all(|v| v.is_finite() && v.abs() <= 1e12)) {
                    return Err(format!(
                        "the joint state left the numeric range under u = {u} N.m"
                    ));
                }
                peak = peak.max(x[0]);
                Ok(())
            },
        )?;
        (self.x, self.theta_peak, self.time) = (x, peak, t + dt);
        Ok(())
    }
    fn true_disturbance(&self) -> f64 {
        self.disturbance(self.time)
    }
    fn after_step(&self) -> Option<String> {
        None
    }
    fn save(&self, out: &mut Vec<f64>) {
        out.extend([self.time, self.theta_peak, self.x[0], self.x[1]]);
    }
    fn load(&mut self, r: &[f64]) -> Result<(), String> {
        if r.len() != 4 || r.iter().any(|v| !(v.is_finite() && v.abs() <= 1e12)) {
            return Err(
                "serialized ServoPlant state has the wrong length or out-of-range numbers".into(),
            );
        }
        (self.time, self.theta_peak, self.x) = (r[0], r[1], vector![r[2], r[3]]);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hold_bound_is_below_h_dot_on_sampled_trajectories() {
        let m = ServoModel::default();
        let mut seed = 5u64;
        let mut rand = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for &period in &[0.001, 0.01, 0.1] {
            for _ in 0..300 {
                let x = vector![rand() * 1.2, 20.0 * rand() - 10.0];
                let u = m.u_max * (2.0 * rand() - 1.0);
                let d = Interval::new(-m.d_max * rand(), m.d_max * rand());
                let seg = m.hold_segment(&m.region_at(&x, &0.0), period, Interval::point(u), d);
                let dist = d.lo + d.width() * rand();
                let mut y = x;
                let n = 200;
                for _ in 0..=n {
                    let grad = m.grad_h(&y, &0.0);
                    let xdot = m.f(&y, &0.0) + m.g1(&y) * u + m.g2(&y) * dist;
                    let hdot = grad.dot(&xdot);
                    assert!(
                        hdot >= seg.hdot_min - 1e-9,
                        "T={period}: {hdot} < {}",
                        seg.hdot_min
                    );
                    assert!(seg.reached.contains(y[1]));
                    y += xdot * (period / n as f64);
                }
            }
        }
    }
}
