//! A battery pack with Arrhenius self-heating, as a user of dobscc writes it (the second
//! example of docs/own-model.md): non-polynomial, slow, with a bounded-rate disturbance.
//!
//! Plant: `C T' = -k (T - T_amb - d) + q0 exp(-E / T) + u`: heat capacity C, loss k to the
//! ambient T_amb, self-heating of side reactions with activation temperature E (Arrhenius,
//! `exp` of `1/T`), a heater/cooler `|u| <= u_max` and the ambient's departure d from T_amb
//! (weather, sun): any waveform with `|d| <= d_max` and `|d'| <= dd_max`, the bounded-rate
//! class. Its time constant C/k is about half an hour, so a sample per second is natural.
//! Safety: `T <= T_max` (`h = T_max - T`); tracking `V = (T - T_ref)^2` with T_ref above the
//! limit (the temperature where the pack charges fastest), so the barrier must hold the pack
//! at T_max.
//!
//! The parameter struct is the model: [`BatteryParams`] implements [`Equations`] itself, so
//! each parameter is declared once, in its `params!` row, and `model()` is `Derived(*p)`.

use dobscc::contract::{Dobscc, Plant};
use dobscc::dual::Scalar;
use dobscc::model::ObserverGain;
use dobscc::model::derived::{Derived, Equations, OperatingRegion};
use dobscc::nalgebra::{SMatrix, SVector};
use dobscc::params::{InputSpec, Refusal, Row};
use dobscc::setup::{OutputUnits, SetupInfo};
use dobscc::simulated::{Simulated, SimulatedPlant, StateOutput};
use dobscc::tuning::DisturbanceModel;
use dobscc_fmu_generic::{controller::ControllerFmu, plant::PlantFmu};

/// 1. The units of u, d, h and V; the others derive from them (`dobscc::units!`).
pub const UNITS: OutputUnits =
    dobscc::units! { u: "W", d: "K", h: "K", V: "K2", error_weight: "1/K" };

/// Rows the controller and the pack share: its physics.
const C: Row = Row::new(
    "C",
    "J/K",
    "Heat capacity of the pack",
    60_000.0,
    [1e-3, 1e12],
);
const K: Row = Row::new(
    "k",
    "W/K",
    "Heat loss coefficient to the ambient",
    30.0,
    [1e-6, 1e9],
);
const T_AMB: Row = Row::new(
    "T_amb",
    "K",
    "Nominal ambient temperature",
    298.15,
    [1.0, 1e4],
);
const Q0: Row = Row::new(
    "q0",
    "W",
    "Arrhenius prefactor of the self-heating q0 exp(-E/T)",
    7.8e9,
    [0.0, 1e20],
);
const E_ACT: Row = Row::new(
    "E",
    "K",
    "Activation temperature of the self-heating (activation energy over R)",
    6000.0,
    [0.0, 1e6],
);
/// A row a refusal names (through the row: its name is spelled once).
const U_MAX: Row = Row::new(
    "u_max",
    "W",
    "Heater/cooler limit |u| <= u_max",
    1500.0,
    [0.0, 1e12],
)
.above_min();

dobscc::params! {
    /// 2. The controller's parameters, which are the model.
    pub struct BatteryParams in BATTERY_PARAMS, units UNITS {
        @sampling { mode: 2.0, T_s: 1.0 }
        c = C;
        k = K;
        t_amb = T_AMB;
        q0 = Q0;
        e_act = E_ACT;
        u_max = U_MAX;
        /// Temperature limit: safe set T <= T_max
        t_max "T_max": "K" = 318.15, [1.0, 1e4];
        /// Temperature reference (may lie above T_max)
        t_ref "T_ref": "K" = 323.15, [1.0, 1e4], tunable;
        /// Lowest temperature the pack operates at (the operating region's lower end)
        t_low "T_low": "K" = 250.0, [1.0, 1e4];
        @qp { beta_c: 0.05, sigma: 0.01, beta_e: 0.1, beta: 1.0, mu: 4.0, H: 4e-7, omega: 0.01 }
        /// Observer gain, first coefficient of r(x)
        l_1 "l_1": "1/s" = 0.4, [-1e9, 1e9];
        /// Observer gain, second coefficient of r(x)
        l_2 "l_2": "1/s2" = 0.0399, [-1e9, 1e9];
        @class { xi_err0_max: 10.0, d_max: 10.0, dd_max: 0.005 }
    }
}

impl BatteryParams {
    /// The self-heating q0 exp(-E/T) over any scalar.
    fn self_heating<S: Scalar>(&self, t: S) -> S {
        t.recip().scale(-self.e_act).exp().scale(self.q0)
    }
}

/// 3. The equations (1), h and V, on the parameters themselves.
impl Equations<1> for BatteryParams {
    fn f<S: Scalar>(&self, x: &[S; 1], _w: S) -> [S; 1] {
        let loss = (x[0] - S::constant(self.t_amb)).scale(-self.k);
        [(loss + self.self_heating(x[0])).div_const(self.c)]
    }
    fn g1<S: Scalar>(&self, _x: &[S; 1]) -> [S; 1] {
        [S::constant(1.0 / self.c)]
    }
    /// d, the ambient's departure, enters through the loss: k d / C.
    fn g2<S: Scalar>(&self, _x: &[S; 1]) -> [S; 1] {
        [S::constant(self.k / self.c)]
    }
    fn h<S: Scalar>(&self, x: &[S; 1], _w: S) -> S {
        S::constant(self.t_max) - x[0]
    }
    fn clf<S: Scalar>(&self, x: &[S; 1], _w: S) -> S {
        (x[0] - S::constant(self.t_ref)).square()
    }
    /// The heat flow that holds the temperature against loss and self-heating.
    fn u_ref(&self, x: &[f64; 1], _w: f64) -> f64 {
        self.k * (x[0] - self.t_amb) - self.self_heating(x[0])
    }
    fn input_set(&self) -> (f64, f64) {
        (-self.u_max, self.u_max)
    }
    /// Full cooling lowers T fastest.
    fn safest_input(&self) -> Option<f64> {
        Some(-self.u_max)
    }
    /// From T_low to the limit: every hold of T_s from there must have finite bounds.
    fn state_ranges(&self) -> Option<OperatingRegion<1>> {
        Some(OperatingRegion::states([(self.t_low, self.t_max)]))
    }
}

/// 4. The observer gain r(x) = [l_1 C/k T; l_2 C/k T], so s g2 = [l_1; l_2].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BatteryGain {
    pub l_1: f64,
    pub l_2: f64,
    /// C / k: 1 / g2.
    pub lag: f64,
}

impl ObserverGain<1, 2> for BatteryGain {
    fn r(&self, x: &SVector<f64, 1>) -> SVector<f64, 2> {
        SVector::from([self.l_1 * self.lag * x[0], self.l_2 * self.lag * x[0]])
    }
    fn s(&self, _x: &SVector<f64, 1>) -> SMatrix<f64, 2, 1> {
        SMatrix::<f64, 2, 1>::new(self.l_1 * self.lag, self.l_2 * self.lag)
    }
}

static INPUTS: [InputSpec; 1] = [InputSpec::new(
    "T",
    "K",
    "Measured pack temperature",
    298.15,
    [1.0, 1e4],
)];

/// 5. The plant contract.
pub struct Battery;

pub type BatterySetup = Dobscc<Battery, 1>;

impl Plant<1> for Battery {
    const INFO: SetupInfo = SetupInfo::new(
        "BatteryController",
        "DOBSCC temperature limiter of a self-heating battery pack (second worked example)",
        (1000.0, 1.0),
    );
    type Params = BatteryParams;
    type Model = Derived<BatteryParams>;
    type Gain = BatteryGain;

    const INPUTS: &'static [InputSpec] = &INPUTS;
    fn model(p: &BatteryParams) -> Derived<BatteryParams> {
        Derived(*p)
    }
    fn gain(p: &BatteryParams) -> BatteryGain {
        BatteryGain {
            l_1: p.l_1,
            l_2: p.l_2,
            lag: p.c / p.k,
        }
    }
    /// Any ambient waveform within d_max and dd_max.
    fn disturbance_model(_p: &BatteryParams) -> DisturbanceModel {
        DisturbanceModel::BoundedRate
    }
    /// Full cooling must beat the warmest ambient and the self-heating at the limit.
    fn check(p: &BatteryParams) -> Result<(), Refusal> {
        let at_limit = p.k * (p.t_max - p.t_amb - p.d_max) - p.self_heating(p.t_max);
        if p.u_max + at_limit <= 0.0 {
            return Err(Refusal::new(
                &U_MAX,
                format!(
                    "u_max = {} W cannot hold T_max = {} K against the warmest ambient (T_amb + d_max = {} K) and the self-heating there ({:.1} W)",
                    p.u_max,
                    p.t_max,
                    p.t_amb + p.d_max,
                    p.self_heating(p.t_max)
                ),
            ));
        }
        Ok(())
    }
}

dobscc::params! {
    /// 6. The pack to test against: its physics, start and ambient.
    pub struct PackParams in PACK_PARAMS, units UNITS {
        c = C;
        k = K;
        t_amb = T_AMB;
        q0 = Q0;
        e_act = E_ACT;
        /// Initial temperature
        t0 "T0": "K" = 298.15, [1.0, 1e4];
        @wave { dist_amp: 8.0, dist_freq: 9.0e-5, max_substep: 0.05 }
    }
}

pub struct Pack;

pub type PackPlant = Simulated<Pack, 1>;

impl SimulatedPlant<1> for Pack {
    const INFO: SetupInfo = SetupInfo::new(
        "BatteryPack",
        "Battery pack C T' = -k (T - T_amb - d) + q0 exp(-E/T) + u with a slowly moving ambient (second worked example)",
        (1000.0, 1.0),
    );
    const INPUT: InputSpec = InputSpec::new(
        "u",
        "W",
        "Heat flow applied to the pack",
        0.0,
        [-1e12, 1e12],
    );
    const STATES: [StateOutput; 1] = [StateOutput::new("T", "K", "Pack temperature")];
    const PEAK: (usize, StateOutput) = (
        0,
        StateOutput::new(
            "T_peak",
            "K",
            "Highest temperature over the last step (RK4 sub-step points)",
        ),
    );
    const DISTURBANCE: StateOutput =
        StateOutput::new("d", "K", "True departure of the ambient from T_amb");
    type Params = PackParams;
    type Equations = BatteryParams;

    /// The pack's physics with the controller's limits at their defaults.
    fn equations(p: &PackParams) -> BatteryParams {
        BatteryParams {
            c: p.c,
            k: p.k,
            t_amb: p.t_amb,
            q0: p.q0,
            e_act: p.e_act,
            ..BatteryParams::default()
        }
    }
    fn initial_state(p: &PackParams) -> [f64; 1] {
        [p.t0]
    }
}

// 7. One line per FMI version: both as FMUs of this library (FMI 2.0 and FMI 3.0).
fmi2::export_models!(ControllerFmu<BatterySetup>, PlantFmu<PackPlant>);
fmi3::export_models!(ControllerFmu<BatterySetup>, PlantFmu<PackPlant>);
