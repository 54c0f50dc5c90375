//! A DC motor with a speed limit, written from docs/own-model.md alone.
//!
//! Plant: `J w' = k_t i - b w + d(t)`: inertia J, torque constant k_t, viscous friction b, the
//! armature current `|i| <= i_max` as the input and a load torque d (harmonic, bounded). Safety:
//! `w <= w_max` (barrier `h = w_max - w`); tracking `V = (w - w_ref)^2` with w_ref above the
//! limit, so the barrier holds the motor at w_max.

use nalgebra::{SMatrix, SVector};

use crate::contract::{Dobscc, Plant};
use crate::dual::Scalar;
use crate::model::ObserverGain;
use crate::model::derived::{Derived, Equations, OperatingRegion};
use crate::params::{InputSpec, Refusal, Row};
use crate::setup::{OutputUnits, SetupInfo};
use crate::simulated::{Simulated, SimulatedPlant, StateOutput};

/// 1. The equations: f, g1, g2, h, V over any scalar, u_ref and the input set, on the
///    parameter struct itself (4.), so each parameter is declared once.
impl Equations<1> for DcMotorParams {
    fn f<S: Scalar>(&self, x: &[S; 1], _w: S) -> [S; 1] {
        [x[0].scale(-self.b / self.j)]
    }
    fn g1<S: Scalar>(&self, _x: &[S; 1]) -> [S; 1] {
        [S::constant(self.k_t / self.j)]
    }
    fn g2<S: Scalar>(&self, _x: &[S; 1]) -> [S; 1] {
        [S::constant(1.0 / self.j)]
    }
    fn h<S: Scalar>(&self, x: &[S; 1], _w: S) -> S {
        S::constant(self.w_max) - x[0]
    }
    fn clf<S: Scalar>(&self, x: &[S; 1], _w: S) -> S {
        (x[0] - S::constant(self.w_ref)).square()
    }
    /// The current that holds the speed against friction.
    fn u_ref(&self, x: &[f64; 1], _w: f64) -> f64 {
        self.b * x[0] / self.k_t
    }
    fn input_set(&self) -> (f64, f64) {
        (-self.i_max, self.i_max)
    }
    /// Full reverse current brakes hardest.
    fn safest_input(&self) -> Option<f64> {
        Some(-self.i_max)
    }
    /// Either direction up to the limit: every hold of T_s from there must have finite bounds.
    fn state_ranges(&self) -> Option<OperatingRegion<1>> {
        Some(OperatingRegion::states([(-self.w_max.abs(), self.w_max)]))
    }
}

/// 2. The observer gain r(x) = [l_1 J w; l_2 J w], so s g2 = [l_1; l_2].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DcMotorGain {
    pub l_1: f64,
    pub l_2: f64,
    pub j: f64,
}

impl ObserverGain<1, 2> for DcMotorGain {
    fn r(&self, x: &SVector<f64, 1>) -> SVector<f64, 2> {
        SVector::from([self.l_1 * self.j * x[0], self.l_2 * self.j * x[0]])
    }
    fn s(&self, _x: &SVector<f64, 1>) -> SMatrix<f64, 2, 1> {
        SMatrix::<f64, 2, 1>::new(self.l_1 * self.j, self.l_2 * self.j)
    }
}

/// 3. Units: u in A, d in N m, h in rad/s; the rest derives from them, but h's own `/` means the
///    rates of h and V and the weights that divide by them are written out.
pub const UNITS: OutputUnits = crate::units! {
    u: "A", d: "N.m", h: "rad/s", V: "rad2/s2",
    barrier_rate: "rad/s2",
    clf_rate: "rad2/s3",
    error_weight: "rad/(s.N2.m2)",
    slack_penalty: "s6/rad4",
    input_weight: "1/A2",
};

const J: Row = Row::new("J", "kg.m2", "Rotor inertia", 1e-4, [1e-9, 1e3]);
const B: Row = Row::new("b", "N.m.s/rad", "Viscous friction", 1e-4, [0.0, 1e3]);
const K_T: Row = Row::new("k_t", "N.m/A", "Torque constant", 0.05, [1e-6, 1e3]);

crate::params! {
    /// 4. The controller's parameters, which are the model (1.).
    pub struct DcMotorParams in DC_MOTOR_PARAMS, units UNITS {
        @sampling { mode: 2.0, T_s: 0.001 }
        j = J;
        b = B;
        k_t = K_T;
        /// Current limit |i| <= i_max
        i_max "i_max": "A" = 5.0, [0.0, 1e4], above_min;
        /// Speed limit: safe set w <= w_max
        w_max "w_max": "rad/s" = 300.0, [-1e5, 1e5];
        /// Speed reference (may lie above w_max)
        w_ref "w_ref": "rad/s" = 400.0, [-1e5, 1e5], tunable;
        @qp { beta_c: 50.0, sigma: 5.0, beta_e: 50.0, beta: 1e3, mu: 1e-6, H: 1.0, omega: 10.0 * std::f64::consts::PI }
        /// Observer gain, first coefficient of r(x)
        l_1 "l_1": "1/s" = 200.0, [-1e9, 1e9];
        /// Observer gain, second coefficient of r(x)
        l_2 "l_2": "1/s2" = 9013.0, [-1e9, 1e9];
        @class { xi_err0_max: 0.05, d_max: 0.05, dd_max: 10.0 * std::f64::consts::PI * 0.05 }
    }
}

static INPUTS: [InputSpec; 1] = [InputSpec::new(
    "w",
    "rad/s",
    "Measured motor speed",
    0.0,
    [-1e5, 1e5],
)];

/// 5. The plant contract.
pub struct DcMotor;

/// The DC motor's controller for every front end.
pub type DcMotorSetup = Dobscc<DcMotor, 1>;

impl Plant<1> for DcMotor {
    const INFO: SetupInfo = SetupInfo::new(
        "DobsccDcMotor",
        "DOBSCC speed limiter of a DC motor (the plant of docs/own-model.md)",
        (1.0, 0.001),
    );
    type Params = DcMotorParams;
    type Model = Derived<DcMotorParams>;
    type Gain = DcMotorGain;

    const INPUTS: &'static [InputSpec] = &INPUTS;
    fn model(p: &DcMotorParams) -> Derived<DcMotorParams> {
        Derived(*p)
    }
    fn gain(p: &DcMotorParams) -> DcMotorGain {
        DcMotorGain {
            l_1: p.l_1,
            l_2: p.l_2,
            j: p.j,
        }
    }
    /// The largest torque must dominate the declared load.
    fn check(p: &DcMotorParams) -> Result<(), Refusal> {
        if p.k_t * p.i_max <= p.d_max {
            return Err(Refusal::new(
                &crate::params::shared::D_MAX,
                format!(
                    "the largest torque k_t i_max = {} N.m cannot dominate the declared load d_max = {} N.m",
                    p.k_t * p.i_max,
                    p.d_max
                ),
            ));
        }
        Ok(())
    }
}

crate::params! {
    /// 6. The motor to test against.
    pub struct DcMotorPlantParams in DC_MOTOR_PLANT_PARAMS, units UNITS {
        j = J;
        b = B;
        k_t = K_T;
        /// Initial speed
        w0 "w0": "rad/s" = 0.0, [-1e5, 1e5];
        @wave { dist_amp: 0.05, dist_freq: 5.0, max_substep: 1e-4 }
    }
}

pub struct DcMotorRig;

/// The DC motor for every front end.
pub type DcMotorPlant = Simulated<DcMotorRig, 1>;

impl SimulatedPlant<1> for DcMotorRig {
    const INFO: SetupInfo = SetupInfo::new(
        "DcMotorPlant",
        "DC motor J w' = k_t i - b w + d(t) with a harmonic load torque, integrated with RK4 sub-steps",
        (1.0, 0.001),
    );
    const INPUT: InputSpec = InputSpec::new("u", "A", "Armature current", 0.0, [-1e4, 1e4]);
    const STATES: [StateOutput; 1] = [StateOutput::new("w", "rad/s", "Motor speed")];
    const PEAK: (usize, StateOutput) = (
        0,
        StateOutput::new(
            "w_peak",
            "rad/s",
            "Highest speed over the last step (RK4 sub-step points)",
        ),
    );
    const DISTURBANCE: StateOutput = StateOutput::new("d", "N.m", "True load torque");
    type Params = DcMotorPlantParams;
    type Equations = DcMotorParams;

    /// The motor's physics with the controller's limits at their defaults.
    fn equations(p: &DcMotorPlantParams) -> DcMotorParams {
        DcMotorParams {
            j: p.j,
            b: p.b,
            k_t: p.k_t,
            ..DcMotorParams::default()
        }
    }
    fn initial_state(p: &DcMotorPlantParams) -> [f64; 1] {
        [p.w0]
    }
}
