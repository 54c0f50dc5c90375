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

use crate::contract::{Dobscc, DobsccController, Plant};
use crate::controller::{ConfigError, Controller};
use crate::dual::Scalar;
use crate::interval::Interval;
use crate::model::{ControlAffine, HoldSegment, ObserverGain};
use crate::params::{InputSpec, Refusal, Row};
use crate::setup::{ControllerSetup, OutputUnits, SetupInfo};
use crate::simulated::{Simulated, SimulatedPlant, StateOutput};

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
    /// A bound on |omega'| over a hold of `duration` from |omega_0| <= `speed` under a torque
    /// |u + d| <= `torque`: `|omega'| <= (torque + b |omega|) / J` with |omega| bounded
    /// either by `speed + duration |omega'|max` (a fixed point while b duration < J) or, the
    /// joint being a stable first-order lag in omega, by `max(speed, torque / b)` at every
    /// time. The smaller of the two.
    fn accel_reach(&self, speed: f64, torque: f64, duration: f64) -> f64 {
        let slack = self.j - self.b * duration;
        let short = if slack > 0.0 {
            (torque + self.b * speed) / slack
        } else {
            f64::INFINITY
        };
        let settled = if self.b > 0.0 {
            (torque + self.b * speed.max(torque / self.b)) / self.j
        } else {
            f64::INFINITY
        };
        short.min(settled)
    }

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
        crate::model::derived::Equations::h(self, &xs, Interval::point(0.0)).lo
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
        let reach = self.accel_reach(start.mag(), torque.mag(), duration);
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
        _u: Option<f64>,
        period: f64,
        d_max: f64,
        dd_max: f64,
    ) -> ServoState {
        let accel = self.accel_reach(x[1].abs(), self.u_max + d_max, period);
        let jerk = (self.b * accel + dd_max) / self.j;
        vector![jerk, self.b * jerk / self.j]
    }
}

/// The joint as bare equations: [`crate::model::derived::Derived`] derives every bound from them.
impl crate::model::derived::Equations<2> for ServoModel {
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
    /// Within a turn of the limit, at speeds the joint reaches from rest against the declared
    /// load in a second.
    fn state_ranges(&self) -> Option<crate::model::derived::OperatingRegion<2>> {
        let speed = (self.u_max + self.d_max) / self.j;
        let theta = (self.theta_max - std::f64::consts::TAU, self.theta_max);
        Some(crate::model::derived::OperatingRegion::states([
            theta,
            (-speed, speed),
        ]))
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

/// Units of the servo: a torque in and out, angles in rad.
pub const SERVO_UNITS: OutputUnits = OutputUnits {
    input: "N.m",
    disturbance: "N.m",
    barrier: "rad",
    barrier_rate: "rad/s",
    clf: "rad2/s2",
    clf_rate: "rad2/s3",
    disturbance_rate: "N.m/s",
    error_weight: "rad/(N.m)2",
    slack_penalty: "s6/rad4",
    input_weight: "1/(N.m)2",
};

/// The rows the controller's and the plant's tables share.
const J: Row = Row::new("J", "kg.m2", "Joint inertia", 0.01, [1e-6, 1e3]);
const B: Row = Row::new("b", "N.m.s/rad", "Viscous friction", 0.1, [0.0, 1e3]);

crate::params! {
    /// Every tuning value of the servo controller: J = 0.01 kg m^2, b = 0.1 N m s/rad,
    /// |u| <= 2 N m, d = 0.5 cos(4 pi t) N m declared, theta_max = 1 rad, theta_ref = 1.5 rad,
    /// T_s = 1 ms.
    pub struct ServoControllerParams in SERVO_CONTROLLER_PARAMS, units SERVO_UNITS {
        @sampling { mode: 2.0, T_s: 0.001 }
        j = J;
        b = B;
        /// Torque limit |u| <= u_max
        u_max "u_max": "N.m" = 2.0, [0.0, 1e4], above_min;
        /// Position limit: safe set theta <= theta_max
        theta_max "theta_max": "rad" = 1.0, [-1e3, 1e3];
        /// Position reference of the CLF (may lie beyond theta_max: the barrier stops the joint)
        theta_ref "theta_ref": "rad" = 1.5, [-1e3, 1e3], tunable;
        /// CLF gain: V = (theta_dot + k (theta - theta_ref))^2
        k "k": "1/s" = 5.0, [0.0, 1e4], above_min, tunable;
        /// Reaction time in h = theta_max - theta - t_h w - w^2 / (2 a_e), w = max(theta_dot, 0)
        t_h "t_h": "s" = 0.02, [0.0, 10.0];
        @qp {
            beta_c: 20.0, sigma: 10.0, beta_e: 20.0, beta: 1.0, mu: 1e-4, H: 1.0,
            omega: 4.0 * std::f64::consts::PI,
        }
        /// Observer gain: r(x) = [l_1 J theta_dot; l_2 J theta_dot]
        l_1 "l_1": "1/s" = 40.0, [-1e9, 1e9];
        /// Observer gain: second coefficient of r(x)
        l_2 "l_2": "1/s2" = 400.0, [-1e9, 1e9];
        @class { xi_err0_max: 0.5, d_max: 0.5, dd_max: 4.0 * std::f64::consts::PI * 0.5 }
    }
}

/// The servo's measurements.
pub static SERVO_INPUTS: [InputSpec; 2] = [
    InputSpec::new("theta", "rad", "Measured joint angle", 0.0, [-1e4, 1e4]),
    InputSpec::new(
        "theta_dot",
        "rad/s",
        "Measured joint speed",
        0.0,
        [-1e5, 1e5],
    ),
];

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

    pub fn build(&self) -> Result<ServoController, ConfigError> {
        ServoSetup::build(self)
    }

    /// The controller of these parameters over another model of the same joint, e.g.
    /// `Derived(p.model())` for the bounds derived from the equations instead of the hand ones.
    pub fn build_with<M: ControlAffine<2>>(
        &self,
        model: M,
    ) -> Result<Controller<M, ServoObserverGain, 2, 2, 2>, ConfigError> {
        ServoSetup::harmonic_over(self, model)
    }
}

/// The servo joint as a plant of the contract.
pub struct Servo;

/// The servo controller for every front end (the `DobsccServo` FMU, the CLI, the C API).
pub type ServoSetup = Dobscc<Servo, 2>;

/// The servo controller.
pub type ServoController = DobsccController<Servo, 2>;

impl Plant<2> for Servo {
    const INFO: SetupInfo =
        // 1000 steps of T_s (fmpy doubles its output interval above 1000 points).
        SetupInfo::new(
            "DobsccServo",
            "Disturbance-observer-based safety-critical position-limited servo controller (CBF-CLF QP, nonlinear disturbance observer, sampled-data certificate)",
            (1.0, 0.001),
        );
    type Params = ServoControllerParams;
    type Model = ServoModel;
    type Gain = ServoObserverGain;

    const INPUTS: &'static [InputSpec] = &SERVO_INPUTS;
    fn model(p: &ServoControllerParams) -> ServoModel {
        p.model()
    }
    fn gain(p: &ServoControllerParams) -> ServoObserverGain {
        ServoObserverGain {
            l_1: p.l_1,
            l_2: p.l_2,
            j: p.j,
        }
    }
    /// s g2 = [l_1, l_2].
    fn injection(p: &ServoControllerParams) -> SVector<f64, 2> {
        vector![p.l_1, p.l_2]
    }
    fn check(p: &ServoControllerParams) -> Result<(), Refusal> {
        if !(p.u_max > p.d_max) {
            return Err(Refusal::new(
                &crate::params::shared::D_MAX,
                format!(
                    "the torque limit u_max = {} N.m cannot dominate the declared disturbance d_max = {} N.m: the joint cannot be stopped",
                    p.u_max, p.d_max
                ),
            ));
        }
        Ok(())
    }
}

crate::params! {
    /// Every parameter of the servo plant: J = 0.01 kg m^2, b = 0.1 N m s/rad, at rest at 0,
    /// d = 0.5 cos(2 pi 2 t) N m.
    pub struct ServoPlantParams in SERVO_PLANT_PARAMS, units SERVO_UNITS {
        j = J;
        b = B;
        /// Initial angle
        theta0 "theta0": "rad" = 0.0, [-1e3, 1e3];
        /// Initial speed
        theta_dot0 "theta_dot0": "rad/s" = 0.0, [-1e4, 1e4];
        @wave { dist_amp: 0.5, dist_freq: 2.0, max_substep: 1e-4 }
    }
}

/// The servo joint integrated with RK4 sub-steps.
pub struct ServoJoint;

/// The servo plant for every front end (the `ServoPlant` FMU).
pub type ServoPlant = Simulated<ServoJoint, 2>;

/// Largest |u| the servo plant accepts (N m).
pub const SERVO_U_LIMIT: f64 = 1e6;

impl SimulatedPlant<2> for ServoJoint {
    const INFO: SetupInfo = SetupInfo::new(
        "ServoPlant",
        "Servo joint J theta'' = u - b theta' + d(t) with a harmonic disturbance torque, integrated with RK4 sub-steps",
        (5.0, 0.001),
    );
    const INPUT: InputSpec = InputSpec::new(
        "u",
        "N.m",
        "Torque applied to the joint",
        0.0,
        [-SERVO_U_LIMIT, SERVO_U_LIMIT],
    );
    const STATES: [StateOutput; 2] = [
        StateOutput::new("theta", "rad", "Joint angle"),
        StateOutput::new("theta_dot", "rad/s", "Joint speed"),
    ];
    const PEAK: (usize, StateOutput) = (
        0,
        StateOutput::new(
            "theta_peak",
            "rad",
            "Largest angle over the last communication step (RK4 sub-step points)",
        ),
    );
    const DISTURBANCE: StateOutput = StateOutput::new("d", "N.m", "True disturbance torque");
    type Params = ServoPlantParams;
    type Equations = ServoModel;

    fn equations(p: &ServoPlantParams) -> ServoModel {
        ServoModel {
            j: p.j,
            b: p.b,
            ..ServoModel::default()
        }
    }
    fn initial_state(p: &ServoPlantParams) -> [f64; 2] {
        [p.theta0, p.theta_dot0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hold_bound_is_below_h_dot_on_sampled_trajectories() {
        let m = ServoModel::default();
        let mut rng = crate::model::check::Rng::new(5);
        let mut rand = move || rng.unit();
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
