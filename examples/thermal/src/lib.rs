//! A thermal chamber with a temperature limit, as a user of dobscc writes it (docs/own-model.md).
//!
//! Plant: `C T' = -k (T - T_amb) + u + d(t)`: heat capacity C, loss k to the ambient T_amb, a
//! heater/cooler `|u| <= u_max` and a disturbance heat flow d (a door opening, the sun), modelled
//! as a harmonic of known frequency and bounded amplitude. Safety: `T <= T_max` (the barrier
//! `h = T_max - T`, relative degree one in u); tracking `V = (T - T_ref)^2` with T_ref above the
//! limit, so the barrier must hold the chamber at T_max.
//!
//! The model states its equations only ([`ThermalModel`] implements [`Equations`]); every bound
//! the certificate needs comes from [`Derived`], every shared row and check from the core.

use dobscc::contract::{Dobscc, Plant};
use dobscc::dual::Scalar;
use dobscc::model::ObserverGain;
use dobscc::model::derived::{Derived, Equations, OperatingRegion};
use dobscc::nalgebra::{SMatrix, SVector};
use dobscc::params::{InputSpec, Refusal, Row};
use dobscc::setup::{OutputUnits, SetupInfo};
use dobscc::simulated::{Simulated, SimulatedPlant, StateOutput};
use dobscc_fmu_generic::{controller::ControllerFmu, plant::PlantFmu};

/// 1. The equations (1), h and V: what the paper needs and nothing more.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThermalModel {
    /// Heat capacity C (J/K).
    pub c: f64,
    /// Loss coefficient k (W/K).
    pub k: f64,
    /// Ambient temperature (K).
    pub t_amb: f64,
    /// Heater/cooler limit (W).
    pub u_max: f64,
    /// Temperature limit (K).
    pub t_max: f64,
    /// Temperature reference (K).
    pub t_ref: f64,
}

impl Equations<1> for ThermalModel {
    fn f<S: Scalar>(&self, x: &[S; 1], _w: S) -> [S; 1] {
        [(x[0] - S::constant(self.t_amb)).scale(-self.k / self.c)]
    }
    fn g1<S: Scalar>(&self, _x: &[S; 1]) -> [S; 1] {
        [S::constant(1.0 / self.c)]
    }
    fn g2<S: Scalar>(&self, _x: &[S; 1]) -> [S; 1] {
        [S::constant(1.0 / self.c)]
    }
    fn h<S: Scalar>(&self, x: &[S; 1], _w: S) -> S {
        S::constant(self.t_max) - x[0]
    }
    fn clf<S: Scalar>(&self, x: &[S; 1], _w: S) -> S {
        (x[0] - S::constant(self.t_ref)).square()
    }
    /// The heat flow that holds the temperature.
    fn u_ref(&self, x: &[f64; 1], _w: f64) -> f64 {
        self.k * (x[0] - self.t_amb)
    }
    fn input_set(&self) -> (f64, f64) {
        (-self.u_max, self.u_max)
    }
    /// From the coldest the cooler can hold the chamber to the limit.
    fn state_ranges(&self) -> Option<OperatingRegion<1>> {
        let coldest = self.t_amb - self.u_max / self.k.max(1e-9);
        Some(OperatingRegion::states([(coldest.max(0.0), self.t_max)]))
    }
}

/// 2. The observer gain r(x) = [l_1 C T; l_2 C T], so s g2 = [l_1; l_2] (Lemma 1's gain).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThermalGain {
    pub l_1: f64,
    pub l_2: f64,
    pub c: f64,
}

impl ObserverGain<1, 2> for ThermalGain {
    fn r(&self, x: &SVector<f64, 1>) -> SVector<f64, 2> {
        SVector::from([self.l_1 * self.c * x[0], self.l_2 * self.c * x[0]])
    }
    fn s(&self, _x: &SVector<f64, 1>) -> SMatrix<f64, 2, 1> {
        SMatrix::<f64, 2, 1>::new(self.l_1 * self.c, self.l_2 * self.c)
    }
}

/// 3. The units of u, d, h and V, and what derives from them.
pub const UNITS: OutputUnits = OutputUnits {
    input: "W",
    disturbance: "W",
    barrier: "K",
    barrier_rate: "K/s",
    clf: "K2",
    clf_rate: "K2/s",
    disturbance_rate: "W/s",
    error_weight: "K/W2",
    slack_penalty: "s2/K4",
    input_weight: "1/W2",
};

/// Rows the controller and the chamber share.
const C: Row = Row::new("C", "J/K", "Heat capacity", 50.0, [1e-3, 1e9]);
const K: Row = Row::new(
    "k",
    "W/K",
    "Loss coefficient to the ambient",
    5.0,
    [0.0, 1e9],
);
const T_AMB: Row = Row::new("T_amb", "K", "Ambient temperature", 293.15, [0.0, 1e4]);

dobscc::params! {
    /// 4. The controller's parameters: the plant's rows and the shared groups.
    pub struct ThermalParams in THERMAL_PARAMS, units UNITS {
        @sampling { mode: 2.0, T_s: 0.05 }
        c = C;
        k = K;
        t_amb = T_AMB;
        /// Heater/cooler limit |u| <= u_max
        u_max "u_max": "W" = 300.0, [0.0, 1e9], above_min;
        /// Temperature limit: safe set T <= T_max
        t_max "T_max": "K" = 330.0, [0.0, 1e4];
        /// Temperature reference (may lie above T_max)
        t_ref "T_ref": "K" = 340.0, [0.0, 1e4], tunable;
        @qp { beta_c: 2.0, sigma: 1.0, beta_e: 2.0, beta: 1e-3, mu: 1e-2, H: 1e-4, omega: 0.4 * std::f64::consts::PI }
        /// Observer gain, first coefficient of r(x)
        l_1 "l_1": "1/s" = 8.0, [-1e9, 1e9];
        /// Observer gain, second coefficient of r(x)
        l_2 "l_2": "1/s2" = 20.0, [-1e9, 1e9];
        @class { xi_err0_max: 40.0, d_max: 40.0, dd_max: 0.4 * std::f64::consts::PI * 40.0 }
    }
}

static INPUTS: [InputSpec; 1] = [InputSpec::new(
    "T",
    "K",
    "Measured chamber temperature",
    293.15,
    [0.0, 1e4],
)];

/// 5. The plant contract: identity, tables, model, gain and what the core cannot know.
pub struct Thermal;

pub type ThermalSetup = Dobscc<Thermal, 1>;

impl Plant<1> for Thermal {
    const INFO: SetupInfo = SetupInfo::new(
        "ThermalController",
        "DOBSCC temperature limiter of a thermal chamber (worked example)",
        (50.0, 0.05),
    );
    type Params = ThermalParams;
    type Model = Derived<ThermalModel>;
    type Gain = ThermalGain;

    const INPUTS: &'static [InputSpec] = &INPUTS;
    fn model(p: &ThermalParams) -> Derived<ThermalModel> {
        Derived(ThermalModel {
            c: p.c,
            k: p.k,
            t_amb: p.t_amb,
            u_max: p.u_max,
            t_max: p.t_max,
            t_ref: p.t_ref,
        })
    }
    fn gain(p: &ThermalParams) -> ThermalGain {
        ThermalGain {
            l_1: p.l_1,
            l_2: p.l_2,
            c: p.c,
        }
    }
    fn check(p: &ThermalParams) -> Result<(), Refusal> {
        if p.u_max <= p.d_max {
            return Err(Refusal::new(
                &dobscc::params::shared::D_MAX,
                format!(
                    "u_max = {} W cannot dominate the declared disturbance d_max = {} W",
                    p.u_max, p.d_max
                ),
            ));
        }
        Ok(())
    }
}

dobscc::params! {
    /// 6. The chamber to test against: its physics, start and true disturbance.
    pub struct ChamberParams in CHAMBER_PARAMS, units UNITS {
        c = C;
        k = K;
        t_amb = T_AMB;
        /// Initial temperature
        t0 "T0": "K" = 293.15, [0.0, 1e4];
        @wave { dist_amp: 40.0, dist_freq: 0.2, max_substep: 0.005 }
    }
}

pub struct Chamber;

pub type ChamberPlant = Simulated<Chamber, 1>;

impl SimulatedPlant<1> for Chamber {
    const INFO: SetupInfo = SetupInfo::new(
        "ThermalPlant",
        "Thermal chamber C T' = -k (T - T_amb) + u + d(t) (worked example)",
        (50.0, 0.05),
    );
    const INPUT: InputSpec = InputSpec::new(
        "u",
        "W",
        "Heat flow applied to the chamber",
        0.0,
        [-1e9, 1e9],
    );
    const STATES: [StateOutput; 1] = [StateOutput::new("T", "K", "Chamber temperature")];
    const PEAK: (usize, StateOutput) = (
        0,
        StateOutput::new(
            "T_peak",
            "K",
            "Highest temperature over the last step (RK4 sub-step points)",
        ),
    );
    const DISTURBANCE: StateOutput = StateOutput::new("d", "W", "True disturbance heat flow");
    type Params = ChamberParams;
    type Equations = ThermalModel;

    fn equations(p: &ChamberParams) -> ThermalModel {
        Thermal::model(&ThermalParams {
            c: p.c,
            k: p.k,
            t_amb: p.t_amb,
            ..ThermalParams::default()
        })
        .0
    }
    fn initial_state(p: &ChamberParams) -> [f64; 1] {
        [p.t0]
    }
}

// 7. One line per FMI version: both as FMUs of this library (FMI 2.0 and FMI 3.0).
fmi2::export_models!(ControllerFmu<ThermalSetup>, PlantFmu<ChamberPlant>);
fmi3::export_models!(ControllerFmu<ThermalSetup>, PlantFmu<ChamberPlant>);
