//! The ACC's parameters (controller and vehicle), its measurements and its plant contract.

use nalgebra::{SVector, vector};

use super::model::{AccModel, AccObserverGain, Barrier};
use crate::contract::{Dobscc, DobsccController, DobsccPending, Plant};
use crate::controller::{Mode, StepError, StepOutput};
use crate::params::{InputSpec, Invalid, Refusal, Row};
use crate::qp::QpSolver;
use crate::qp::exact::ExactSolver;
use crate::setup::{OutputUnits, SetupInfo};
use crate::tuning::{DisturbanceModel, HasTuning};

/// The rows the controller's and the vehicle's tables share.
pub mod rows {
    use super::Row;

    pub const M: Row = Row::new("m", "kg", "Vehicle mass", 1650.0, [1.0, 1e6]);
    pub const G: Row = Row::new(
        "g",
        "m/s2",
        "Gravitational acceleration",
        9.81,
        [0.1, 100.0],
    );
    pub const F0: Row = Row::new(
        "f0",
        "N",
        "Rolling resistance constant of F_r = f0 + f1 v + f2 v^2",
        0.1,
        [0.0, 1e5],
    );
    pub const F1: Row = Row::new(
        "f1",
        "N.s/m",
        "Linear drag coefficient of F_r",
        5.0,
        [0.0, 1e4],
    );
    pub const F2: Row = Row::new(
        "f2",
        "N.s2/m2",
        "Quadratic drag coefficient of F_r",
        0.25,
        [0.0, 1e3],
    );
    pub const C_D: Row = Row::new(
        "c_d",
        "1",
        "Maximum braking as a fraction of m g: u >= -c_d m g (also in h)",
        1.0,
        [1e-3, 10.0],
    );
    pub const T_H: Row = Row::new(
        "T_h",
        "s",
        "Lookahead (time headway) T_h in h",
        1.8,
        [0.0, 100.0],
    );
    pub const BARRIER: Row = Row::new(
        "barrier",
        "1",
        "Safe set: 0 = the paper's h = z - T_h v - (v - v_l)^2/(2 c_d g) (30); 1 = braking distance h = z - d_standstill - T_h v - v^2/(2 b_e) + v_l^2/(2 a_lead_max), b_e = c_d g - g (d_max + d_bias_max)/m",
        1.0,
        [0.0, 1.0],
    )
    .integer();
    pub const D_STANDSTILL: Row = Row::new(
        "d_standstill",
        "m",
        "Gap kept at standstill (braking-distance barrier)",
        2.0,
        [0.0, 1e3],
    );
    pub const A_LEAD_MAX: Row = Row::new(
        "a_lead_max",
        "m/s2",
        "Strongest braking (and acceleration) of the lead vehicle, |v_l'| <= a_lead_max, to a standstill: in the braking-distance barrier, and as the rate bound of v_l in mode 2",
        9.0,
        [1e-3, 100.0],
    );
    pub const D_MAX: Row = crate::params::shared::D_MAX
        .with_unit("kg")
        .with_default(200.0);
    pub const P0: Row = Row::new(
        "p0",
        "m",
        "Initial position of the follower",
        0.0,
        [-1e9, 1e9],
    );
    pub const Z0: Row = Row::new(
        "z0",
        "m",
        "Initial gap to the lead vehicle",
        100.0,
        [0.0, 1e5],
    );
    pub const V_L0: Row = Row::new(
        "v_l0",
        "m/s",
        "Lead vehicle speed (constant, or before braking)",
        14.0,
        [0.0, 150.0],
    );
    pub const LEAD_ACCEL: Row = Row::new(
        "lead_accel",
        "m/s2",
        "Lead vehicle acceleration back to v_l0 (lead_profile 2)",
        1.5,
        [1e-3, 100.0],
    );
    pub const V0: Row = Row::new(
        "v0",
        "m/s",
        "Initial speed of the follower",
        20.0,
        [0.0, 150.0],
    );
    pub const BRAKE_T0: Row = Row::new(
        "brake_t0",
        "s",
        "Time the lead vehicle starts braking (lead_profile >= 1)",
        5.0,
        [0.0, 1e6],
    );
    pub const BRAKE_DECEL: Row = Row::new(
        "brake_decel",
        "m/s2",
        "Lead vehicle deceleration (lead_profile >= 1)",
        3.0,
        [1e-3, 100.0],
    );
    pub const V_L_MIN: Row = Row::new(
        "v_l_min",
        "m/s",
        "Lead speed at which braking stops (lead_profile >= 1)",
        0.0,
        [0.0, 150.0],
    );
    pub const LEAD_HOLD: Row = Row::new(
        "lead_hold",
        "s",
        "Time the lead holds its low and its high speed (lead_profile 2)",
        2.0,
        [0.0, 1e6],
    );
    pub const DIST_AMP: Row = Row::new(
        "dist_amp",
        "kg",
        "Amplitude of the disturbance dtheta = dist_bias + dist_amp cos(2 pi dist_freq t + dist_phase)",
        200.0,
        [-1e6, 1e6],
    );
    pub const DIST_FREQ: Row = Row::new(
        "dist_freq",
        "Hz",
        "Frequency of the harmonic disturbance",
        1.0,
        [0.0, 1e3],
    );
    pub const DIST_PHASE: Row = Row::new(
        "dist_phase",
        "rad",
        "Phase of the harmonic disturbance",
        0.0,
        [-1e3, 1e3],
    );
    pub const DIST_BIAS: Row = Row::new(
        "dist_bias",
        "kg",
        "Constant part of the disturbance (e.g. a drag or mass error)",
        0.0,
        [-1e6, 1e6],
    );
    pub const L_1: Row = Row::new(
        "l_1",
        "kg.s/m",
        "Observer gain: first coefficient of r(x) = [l_1 v; l_2 v]",
        3363.9,
        [0.0, 1e9],
    )
    .above_min();
    pub const L_2: Row = Row::new(
        "l_2",
        "kg/m",
        "Observer gain: second coefficient of r(x) = [l_1 v; l_2 v]",
        16819.5,
        [0.0, 1e9],
    )
    .above_min();
    pub const CUT_IN_GAP: Row = Row::new(
        "cut_in_gap",
        "m",
        "A car cutting in: at t = cut_in_t the lead is replaced by a car cut_in_gap ahead of the follower, driving on at cut_in_v (the plant's output lead_changed is 1 after that step); 0 = no cut-in",
        0.0,
        [0.0, 1e5],
    );
    pub const CUT_IN_T: Row = Row::new(
        "cut_in_t",
        "s",
        "Time of the cut-in (cut_in_gap > 0)",
        5.0,
        [0.0, 1e6],
    );
    pub const CUT_IN_V: Row = Row::new(
        "cut_in_v",
        "m/s",
        "Speed of the car that cuts in, held from then on (cut_in_gap > 0)",
        14.0,
        [0.0, 150.0],
    );
    pub const H_RESTORE_RATE: Row = Row::new(
        "h_restore_rate",
        "m/s",
        "Outside the safe set (h < 0: a cut-in, a bad start): the rate h is restored at, h' >= h_restore_rate with the lead at its present speed, while that takes at most a_comfort",
        2.0,
        [0.0, 100.0],
    )
    .after_outputs();
    pub const A_COMFORT: Row = Row::new(
        "a_comfort",
        "m/s2",
        "Outside the safe set (h < 0, or right after a new lead): the largest deceleration spent on restoring h, or on taking up the certificate of h or h_c, beyond what stopping the closing on the lead needs (a certificate already held may need more)",
        2.5,
        [0.0, 100.0],
    )
    .after_outputs();
    pub const D_BIAS_MAX: Row = Row::new(
        "d_bias_max",
        "kg",
        "Declared bound on the constant part of the disturbance (road grade, mass or drag error); also in b_e",
        100.0,
        [0.0, 1e6],
    );
}

/// Units of the ACC: u in N, the disturbance dtheta in kg (the force g dtheta), h in m.
pub const ACC_UNITS: OutputUnits = OutputUnits {
    input: "N",
    disturbance: "kg",
    barrier: "m",
    barrier_rate: "m/s",
    clf: "m2/s2",
    clf_rate: "m2/s3",
    disturbance_rate: "kg/s",
    error_weight: "m/kg2",
    slack_penalty: "s6/m4",
    input_weight: "1/N2",
};

crate::params! {
    /// Every tuning value of the ACC controller. The defaults: Section V of the paper,
    /// sampled-data DOBSCC at T_s = 0.01 s, with the braking-distance barrier (lead braking at up
    /// to 9 m/s^2) and a bias of up to 100 kg in the disturbance model.
    pub struct AccControllerParams in CONTROLLER_PARAMS, units ACC_UNITS {
        @sampling { mode: 2.0, T_s: 0.01 }
        m, g, f0, f1, f2 = rows::{M, G, F0, F1, F2};
        /// Maximum traction as a fraction of m g: u <= c_a m g
        c_a "c_a": "1" = 1.0, [1e-3, 10.0];
        c_d, t_h = rows::{C_D, T_H};
        /// Desired speed of the CLF V = (v - v_d)^2
        v_d "v_d": "m/s" = 24.0, [0.0, 200.0], tunable;
        @qp {
            beta_c: 5.0, sigma: 5.0, beta_e: 10.0, beta: 1.0 / 300.0, mu: 2e-2,
            H: 2.0 / (1650.0 * 1650.0), omega: 2.0 * std::f64::consts::PI,
        }
        l_1, l_2 = rows::{L_1, L_2};
        @class { xi_err0_max: 200.0, d_max: 200.0, dd_max: 400.0 * std::f64::consts::PI }
        barrier = rows::BARRIER;
        /// Disturbance model: 0 = harmonic of frequency omega (31); 1 = constant bias plus that harmonic, |bias| <= d_bias_max
        exo_bias "exo_bias": "1" = 1.0, [0.0, 1.0], integer;
        d_standstill, a_lead_max, d_bias_max = rows::{D_STANDSTILL, A_LEAD_MAX, D_BIAS_MAX};
        h_restore_rate, a_comfort = rows::{H_RESTORE_RATE, A_COMFORT};
    }
}

impl AccControllerParams {
    /// The paper's Section V as published: its barrier (30), the harmonic disturbance model, a
    /// lead at constant speed (a_lead_max only enters mode 2).
    pub fn paper() -> Self {
        Self {
            barrier: 0.0,
            exo_bias: 0.0,
            a_lead_max: 3.0,
            ..Self::default()
        }
    }

    pub fn mode(&self) -> Mode {
        self.tuning().mode()
    }

    pub fn barrier(&self) -> Barrier {
        if self.barrier == 0.0 {
            Barrier::Paper
        } else {
            Barrier::BrakingDistance
        }
    }

    /// b_e = c_d g - g (d_max + d_bias_max) / m, the braking deceleration guaranteed under the
    /// declared disturbance.
    pub fn braking_decel(&self) -> f64 {
        self.c_d * self.g - self.g * (self.d_max + self.d_bias_max) / self.m
    }

    /// The declared bound on the whole disturbance |dtheta|.
    pub fn disturbance_bound(&self) -> f64 {
        self.d_max + Acc::disturbance_model(self).bias_max()
    }

    pub fn model(&self) -> AccModel {
        AccModel {
            m: self.m,
            g: self.g,
            f0: self.f0,
            f1: self.f1,
            f2: self.f2,
            c_a: self.c_a,
            c_d: self.c_d,
            t_h: self.t_h,
            v_d: self.v_d,
            barrier: self.barrier(),
            d_standstill: self.d_standstill,
            a_lead_max: self.a_lead_max,
            b_e: self.braking_decel(),
            response: self.response(),
        }
    }

    /// The follower's response outside the safe set.
    pub fn response(&self) -> super::response::Response {
        super::response::Response {
            rate: self.h_restore_rate,
            a_comfort: self.a_comfort,
        }
    }

    /// Builds the controller (validating first).
    pub fn build(&self) -> Result<AccController, crate::controller::ConfigError> {
        <AccSetup as crate::setup::ControllerSetup>::build(self)
    }

    /// Ranges of every parameter, then the conditions that tie them together.
    pub fn validate(&self) -> Result<(), Invalid> {
        <AccSetup as crate::setup::ControllerSetup>::validate(self)
    }
}

/// The measurements the ACC's controllers share.
pub mod inputs {
    use crate::params::InputSpec;

    pub const V: InputSpec =
        InputSpec::new("v", "m/s", "Measured follower speed", 20.0, [-50.0, 150.0]);
    pub const Z: InputSpec = InputSpec::new(
        "z",
        "m",
        "Measured gap to the lead vehicle",
        100.0,
        [-1e4, 1e6],
    );
    pub const V_L: InputSpec = InputSpec::new(
        "v_l",
        "m/s",
        "Measured lead vehicle speed",
        14.0,
        [-50.0, 150.0],
    );
    pub const LEAD_CHANGED: InputSpec = InputSpec::new(
        "lead_changed",
        "1",
        "1 at a sample where the lead vehicle is a new one (a cut-in, a cut-out, a lane change, the lead leaving the road, the first lead appearing), else 0: the lead's checks restart there instead of counting the jump against its class (a jump in the gap or the lead's speed beyond what one lead can do is detected without it)",
        0.0,
        [0.0, 1.0],
    )
    .after_parameters();

    /// `lead_changed` set (at or above 1/2).
    pub fn lead_changed(value: f64) -> bool {
        value >= 0.5
    }
}

/// The controller's measurements (speed, gap, lead speed, lead changed), in this order.
pub static CONTROLLER_INPUTS: [InputSpec; 4] =
    [inputs::V, inputs::Z, inputs::V_L, inputs::LEAD_CHANGED];

/// Adaptive cruise control as a plant of the contract.
pub struct Acc;

/// The ACC controller for every front end (the `DobsccAcc` FMU, the CLI, the C API).
pub type AccSetup = Dobscc<Acc, 3>;

/// The ACC controller with either disturbance model: harmonic (31) or bias plus harmonic.
pub type AccController = DobsccController<Acc, 3>;

/// What [`AccController::evaluate`] leaves to commit.
pub type AccPending = DobsccPending<3>;

impl Plant<3> for Acc {
    const INFO: SetupInfo =
        // 1000 steps of T_s: fmpy doubles its output interval (the communication step) above
        // 1000 points, and a step longer than T_s is refused, so `fmpy simulate` runs the FMU.
        SetupInfo::new(
            "DobsccAcc",
            "Disturbance-observer-based safety-critical adaptive cruise controller (CBF-CLF QP, nonlinear disturbance observer, sampled-data margin)",
            (10.0, 0.01),
        );
    type Params = AccControllerParams;
    type Model = AccModel;
    type Gain = AccObserverGain;

    const INPUTS: &'static [InputSpec] = &CONTROLLER_INPUTS;
    fn split(y: &[f64]) -> (SVector<f64, 3>, f64) {
        (vector![0.0, y[0], y[1]], y[2])
    }
    fn announced_change(y: &[f64]) -> bool {
        y.get(3).is_some_and(|v| inputs::lead_changed(*v))
    }
    fn model(p: &AccControllerParams) -> AccModel {
        p.model()
    }
    fn gain(p: &AccControllerParams) -> AccObserverGain {
        let (l_1, l_2) = (p.l_1, p.l_2);
        AccObserverGain { l_1, l_2 }
    }
    fn disturbance_model(p: &AccControllerParams) -> DisturbanceModel {
        if p.exo_bias == 0.0 {
            DisturbanceModel::Harmonic
        } else {
            DisturbanceModel::BiasHarmonic {
                bias_max: p.d_bias_max,
            }
        }
    }
    /// Configurations the safety argument cannot cover are refused with the reason.
    fn check(p: &AccControllerParams) -> Result<(), Refusal> {
        let g_d = p.g * (p.d_max + p.d_bias_max) / p.m;
        let authority = p.c_d * p.g;
        if p.barrier() == Barrier::BrakingDistance && !(p.braking_decel() > 0.0) {
            return Err(Refusal::new(
                &rows::D_MAX,
                format!(
                    "barrier = 1: the braking authority c_d g = {authority:.4} m/s2 cannot dominate the declared disturbance g (d_max + d_bias_max) / m = {g_d:.4} m/s2 (b_e = {:.4} m/s2 <= 0)",
                    p.braking_decel()
                ),
            ));
        }
        if p.mode() == Mode::DobsccSampled
            && p.barrier() == Barrier::Paper
            && !(g_d + p.a_lead_max < authority)
        {
            return Err(Refusal::new(
                &rows::D_MAX,
                format!(
                    "barrier = 0: the braking authority c_d g = {authority:.4} m/s2 cannot dominate the declared disturbance g (d_max + d_bias_max) / m = {g_d:.4} m/s2 plus the lead's braking a_lead_max = {} m/s2",
                    p.a_lead_max
                ),
            ));
        }
        Ok(())
    }
}

impl AccController {
    /// The sample at `t` from the measured speed, gap and lead speed, not yet committed.
    #[inline]
    pub fn evaluate(
        &self,
        t: f64,
        v: f64,
        z: f64,
        v_l: f64,
    ) -> Result<(StepOutput, AccPending), StepError> {
        self.evaluate_with(&mut ExactSolver, t, v, z, v_l)
    }

    /// [`AccController::evaluate`] with another QP solver.
    #[inline]
    pub fn evaluate_with(
        &self,
        solver: &mut impl QpSolver,
        t: f64,
        v: f64,
        z: f64,
        v_l: f64,
    ) -> Result<(StepOutput, AccPending), StepError> {
        self.evaluate_state_with(solver, t, &vector![0.0, v, z], v_l)
    }

    pub fn step(&mut self, t: f64, v: f64, z: f64, v_l: f64) -> Result<StepOutput, StepError> {
        let (out, pending) = self.evaluate(t, v, z, v_l)?;
        self.commit(pending);
        Ok(out)
    }
}

/// The emergency stop of both ACC vehicles: both cars at 30 m/s, 90 m apart, the lead braking
/// at 9 m/s^2 from t = 5 s to a standstill.
pub const EMERGENCY_STOP: &[(&str, f64)] = &[
    ("v0", 30.0),
    ("v_l0", 30.0),
    ("z0", 90.0),
    ("lead_profile", 1.0),
    ("brake_t0", 5.0),
    ("brake_decel", 9.0),
    ("v_l_min", 0.0),
];

crate::params! {
    /// Every parameter of the ACC vehicle plant. The defaults: Section V of the paper with
    /// x0 = [0, 20, 100] and dtheta = 200 cos(2 pi t); h reported with the braking-distance
    /// barrier (the controller's default).
    pub struct AccVehicleParams in VEHICLE_PARAMS {
        m, g, f0, f1, f2, t_h, c_d, p0, v0 = rows::{M, G, F0, F1, F2, T_H, C_D, P0, V0};
        z0, v_l0 = rows::{Z0, V_L0};
        /// Lead speed profile: 0 = constant v_l0; 1 = brakes at brake_decel from t = brake_t0 down to v_l_min and stays (an emergency stop with v_l_min = 0); 2 = stop-and-go from brake_t0: brake at brake_decel to v_l_min, hold lead_hold, accelerate at lead_accel to v_l0, hold lead_hold, repeat
        lead_profile "lead_profile": "1" = 0.0, [0.0, 2.0], integer;
        brake_t0, brake_decel, v_l_min = rows::{BRAKE_T0, BRAKE_DECEL, V_L_MIN};
        dist_amp, dist_freq, dist_bias = rows::{DIST_AMP, DIST_FREQ, DIST_BIAS};
        /// Largest RK4 sub-step inside a communication step (h_min is taken over sub-step points)
        max_substep "max_substep": "s" = 5e-4, [1e-6, 0.1];
        barrier, d_standstill, a_lead_max = rows::{BARRIER, D_STANDSTILL, A_LEAD_MAX};
        d_max, d_bias_max = rows::{D_MAX, D_BIAS_MAX};
        lead_accel, lead_hold, dist_phase = rows::{LEAD_ACCEL, LEAD_HOLD, DIST_PHASE};
        cut_in_gap, cut_in_t, cut_in_v = rows::{CUT_IN_GAP, CUT_IN_T, CUT_IN_V};
    }
}

impl AccVehicleParams {
    /// The paper's plant, reporting the paper's h (30).
    pub fn paper() -> Self {
        Self {
            barrier: 0.0,
            ..Self::default()
        }
    }

    /// [`EMERGENCY_STOP`] (with the controller at v_d = 35 m/s, the README's row).
    pub fn emergency_stop() -> Self {
        crate::params::with_values(Self::default(), EMERGENCY_STOP)
            .expect("the emergency stop sets rows of the vehicle")
    }

    pub fn validate(&self) -> Result<(), Invalid> {
        crate::params::check_all(VEHICLE_PARAMS, self)?;
        if self.barrier != 0.0 && !(self.braking_decel() > 0.0) {
            let message = format!(
                "barrier = 1: b_e = c_d g - g (d_max + d_bias_max) / m = {:.4} m/s2 must be > 0",
                self.braking_decel()
            );
            return Err(Refusal::new(&rows::D_MAX, message).into());
        }
        Ok(())
    }

    /// b_e of the braking-distance barrier.
    pub fn braking_decel(&self) -> f64 {
        self.c_d * self.g - self.g * (self.d_max + self.d_bias_max) / self.m
    }
}
