//! A thermal chamber with a temperature limit, as a user of dobscc writes it (docs/own-model.md).
//!
//! Plant: `C T' = -k (T - T_amb) + u + d(t)`: heat capacity C, loss k to the ambient T_amb, a
//! heater/cooler `|u| <= u_max` and a disturbance heat flow d (a door opening, the sun), modelled
//! as a harmonic of known frequency and bounded amplitude. Safety: `T <= T_max` (the barrier
//! `h = T_max - T`, relative degree one in u); tracking `V = (T - T_ref)^2` with T_ref above the
//! limit, so the barrier must hold the chamber at T_max.
//!
//! The model states its equations only ([`ThermalModel`] implements [`Equations`]); every bound
//! the certificate needs comes from [`Derived`].

// `!(x > y)` also refuses NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use dobscc::controller::{ConfigError, Controller, ControllerConfig, MAX_LATENCY, Mode};
use dobscc::dual::Scalar;
use dobscc::model::ObserverGain;
use dobscc::model::derived::{Derived, Equations};
use dobscc::nalgebra::{SMatrix, SVector};
use dobscc::observer::{Exosystem, MAX_BLOCKS, injection_poles};
use dobscc::params::{InputSpec, ParamSpec, check_all};
use dobscc::setup::{
    ControllerSetup, Measurement, OutputUnits, PlantOutput, PlantSetup, SetupInfo,
};
use dobscc::sim::{Wave, rk4_harmonic_hold};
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
}

/// The measured temperature is the state; there is no exogenous signal.
impl Measurement<1> for ThermalModel {
    fn split(y: &[f64]) -> (SVector<f64, 1>, f64) {
        (SVector::from([y[0]]), 0.0)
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

/// 3. The tuning values, each an FMU parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThermalParams {
    pub mode: f64,
    pub t_s: f64,
    pub latency_steps: f64,
    pub c: f64,
    pub k: f64,
    pub t_amb: f64,
    pub u_max: f64,
    pub t_max: f64,
    pub t_ref: f64,
    pub beta_c: f64,
    pub sigma: f64,
    pub beta_e: f64,
    pub mu: f64,
    pub h_weight: f64,
    pub omega: f64,
    pub l_1: f64,
    pub l_2: f64,
    pub d_max: f64,
}

impl Default for ThermalParams {
    fn default() -> Self {
        let omega = 2.0 * std::f64::consts::PI * 0.2;
        Self {
            mode: 2.0,
            t_s: 0.05,
            latency_steps: 0.0,
            c: 50.0,
            k: 5.0,
            t_amb: 293.15,
            u_max: 300.0,
            t_max: 330.0,
            t_ref: 340.0,
            beta_c: 2.0,
            sigma: 1.0,
            beta_e: 2.0,
            mu: 1e-2,
            h_weight: 1e-4,
            omega,
            l_1: 8.0,
            l_2: 20.0,
            d_max: 40.0,
        }
    }
}

type P = ThermalParams;

/// The parameter table: names, units, ranges, meanings.
pub static THERMAL_PARAMS: &[ParamSpec<ThermalParams>] = &[
    ParamSpec::real(
        "mode",
        "1",
        "0 = SCC, 1 = DOBSCC (13), 2 = sampled-data DOBSCC (21)",
        (Some(0.0), Some(2.0)),
        |p: &P| p.mode,
        |p, v| p.mode = v,
    )
    .integer(),
    ParamSpec::real(
        "latency_steps",
        "1",
        "Steps between a sample and the application of its input",
        (Some(0.0), Some(MAX_LATENCY as f64)),
        |p: &P| p.latency_steps,
        |p, v| p.latency_steps = v,
    )
    .integer(),
    ParamSpec::real(
        "T_s",
        "s",
        "Sampling period: the longest hold the certificate covers",
        (Some(0.0), Some(10.0)),
        |p: &P| p.t_s,
        |p, v| p.t_s = v,
    )
    .above_min(),
    ParamSpec::real(
        "C",
        "J/K",
        "Heat capacity",
        (Some(1e-3), Some(1e9)),
        |p: &P| p.c,
        |p, v| p.c = v,
    ),
    ParamSpec::real(
        "k",
        "W/K",
        "Loss coefficient to the ambient",
        (Some(0.0), Some(1e9)),
        |p: &P| p.k,
        |p, v| p.k = v,
    ),
    ParamSpec::real(
        "T_amb",
        "K",
        "Ambient temperature",
        (Some(0.0), Some(1e4)),
        |p: &P| p.t_amb,
        |p, v| p.t_amb = v,
    ),
    ParamSpec::real(
        "u_max",
        "W",
        "Heater/cooler limit |u| <= u_max",
        (Some(0.0), Some(1e9)),
        |p: &P| p.u_max,
        |p, v| p.u_max = v,
    )
    .above_min(),
    ParamSpec::real(
        "T_max",
        "K",
        "Temperature limit: safe set T <= T_max",
        (Some(0.0), Some(1e4)),
        |p: &P| p.t_max,
        |p, v| p.t_max = v,
    ),
    ParamSpec::real(
        "T_ref",
        "K",
        "Temperature reference (may lie above T_max)",
        (Some(0.0), Some(1e4)),
        |p: &P| p.t_ref,
        |p, v| p.t_ref = v,
    )
    .tunable(),
    ParamSpec::real(
        "beta_c",
        "1/s",
        "CBF rate; 2 beta_e > beta_c > 0",
        (Some(0.0), Some(1e6)),
        |p: &P| p.beta_c,
        |p, v| p.beta_c = v,
    )
    .above_min(),
    ParamSpec::real(
        "sigma",
        "1/s",
        "CLF rate",
        (Some(0.0), Some(1e6)),
        |p: &P| p.sigma,
        |p, v| p.sigma = v,
    )
    .above_min()
    .tunable(),
    ParamSpec::real(
        "beta_e",
        "1/s",
        "Observer error decay rate of Lemma 1 (mode 1)",
        (Some(0.0), Some(1e6)),
        |p: &P| p.beta_e,
        |p, v| p.beta_e = v,
    )
    .above_min(),
    ParamSpec::real(
        "mu",
        "s3/K4",
        "Penalty of the CLF slack",
        (Some(0.0), Some(1e12)),
        |p: &P| p.mu,
        |p, v| p.mu = v,
    )
    .above_min()
    .tunable(),
    ParamSpec::real(
        "H",
        "1/W2",
        "Weight of (u_bar - u_ref)^2",
        (Some(0.0), Some(1e12)),
        |p: &P| p.h_weight,
        |p, v| p.h_weight = v,
    )
    .above_min()
    .tunable(),
    ParamSpec::real(
        "omega",
        "rad/s",
        "Angular frequency of the harmonic disturbance model",
        (Some(0.0), Some(1e5)),
        |p: &P| p.omega,
        |p, v| p.omega = v,
    )
    .above_min(),
    ParamSpec::real(
        "l_1",
        "1/s",
        "Observer gain, first coefficient of r(x)",
        (Some(-1e9), Some(1e9)),
        |p: &P| p.l_1,
        |p, v| p.l_1 = v,
    ),
    ParamSpec::real(
        "l_2",
        "1/s2",
        "Observer gain, second coefficient of r(x)",
        (Some(-1e9), Some(1e9)),
        |p: &P| p.l_2,
        |p, v| p.l_2 = v,
    ),
    ParamSpec::real(
        "d_max",
        "W",
        "Declared amplitude bound of the disturbance heat flow",
        (Some(0.0), Some(1e9)),
        |p: &P| p.d_max,
        |p, v| p.d_max = v,
    ),
];

static INPUTS: [InputSpec; 1] = [InputSpec {
    name: "T",
    unit: "K",
    description: "Measured chamber temperature",
    start: 293.15,
    min: 0.0,
    max: 1e4,
}];

impl ThermalParams {
    pub fn model(&self) -> ThermalModel {
        ThermalModel {
            c: self.c,
            k: self.k,
            t_amb: self.t_amb,
            u_max: self.u_max,
            t_max: self.t_max,
            t_ref: self.t_ref,
        }
    }
}

/// The controller: the model with derived bounds, the gain, the harmonic exosystem.
pub type ThermalController = Controller<Derived<ThermalModel>, ThermalGain, 1, 2, 2>;

/// 4. The setup the FMU, the CLI-like loops and any C API read.
pub struct ThermalSetup;

static INFO: SetupInfo = SetupInfo {
    name: "ThermalController",
    description: "DOBSCC temperature limiter of a thermal chamber (worked example)",
    default_stop: 50.0,
    default_step: 0.05,
};

static UNITS: OutputUnits = OutputUnits {
    input: "W",
    disturbance: "W",
    barrier: "K",
    barrier_rate: "K/s",
    clf: "K2",
    clf_rate: "K2/s",
};

impl ControllerSetup for ThermalSetup {
    type Params = ThermalParams;
    type Controller = ThermalController;

    fn info() -> &'static SetupInfo {
        &INFO
    }
    fn params() -> &'static [ParamSpec<ThermalParams>] {
        THERMAL_PARAMS
    }
    fn inputs() -> &'static [InputSpec] {
        &INPUTS
    }
    fn units() -> &'static OutputUnits {
        &UNITS
    }
    fn validate(p: &ThermalParams) -> Result<(), String> {
        check_all(THERMAL_PARAMS, p)?;
        if !(2.0 * p.beta_e > p.beta_c) {
            return Err("Theorem 1 needs 2 beta_e > beta_c".into());
        }
        if !(p.u_max > p.d_max) {
            return Err(format!(
                "u_max = {} W cannot dominate the declared disturbance d_max = {} W",
                p.u_max, p.d_max
            ));
        }
        Ok(())
    }
    fn build(p: &ThermalParams) -> Result<ThermalController, ConfigError> {
        Self::validate(p).map_err(ConfigError::Invalid)?;
        let exo = Exosystem::harmonic(p.omega);
        let poles = injection_poles(&exo, &SVector::from([p.l_1, p.l_2]));
        let mut xi_err0 = [0.0; MAX_BLOCKS];
        xi_err0[0] = p.d_max;
        let config = ControllerConfig {
            mode: Mode::from_index(p.mode as i64).unwrap_or(Mode::DobsccSampled),
            period: p.t_s,
            latency_steps: p.latency_steps as usize,
            beta_c: p.beta_c,
            sigma: p.sigma,
            beta_e: p.beta_e,
            beta: 1e-3,
            mu: p.mu,
            h_weight: p.h_weight,
            d_max: p.d_max,
            dd_max: p.omega * p.d_max,
            xi_err0,
            class_radii: [p.d_max, 0.0, 0.0, 0.0],
            xi_hat0: SVector::zeros(),
        };
        let gain = ThermalGain {
            l_1: p.l_1,
            l_2: p.l_2,
            c: p.c,
        };
        Controller::new(Derived(p.model()), gain, exo, poles, config)
    }
    fn tune(c: &mut ThermalController, p: &ThermalParams) {
        c.model.0.t_ref = p.t_ref;
        c.config.sigma = p.sigma;
        c.config.mu = p.mu;
        c.config.h_weight = p.h_weight;
    }
    fn mode(p: &ThermalParams) -> Mode {
        Mode::from_index(p.mode as i64).unwrap_or(Mode::DobsccSampled)
    }
    fn period(p: &ThermalParams) -> f64 {
        p.t_s
    }
}

/// 5. A plant to test against: the chamber with its true disturbance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChamberParams {
    pub c: f64,
    pub k: f64,
    pub t_amb: f64,
    pub t0: f64,
    pub dist_amp: f64,
    pub dist_freq: f64,
    pub dist_phase: f64,
    pub max_substep: f64,
}

impl Default for ChamberParams {
    fn default() -> Self {
        Self {
            c: 50.0,
            k: 5.0,
            t_amb: 293.15,
            t0: 293.15,
            dist_amp: 40.0,
            dist_freq: 0.2,
            dist_phase: 0.0,
            max_substep: 0.005,
        }
    }
}

type Q = ChamberParams;

pub static CHAMBER_PARAMS: &[ParamSpec<ChamberParams>] = &[
    ParamSpec::real(
        "C",
        "J/K",
        "Heat capacity",
        (Some(1e-3), Some(1e9)),
        |p: &Q| p.c,
        |p, v| p.c = v,
    ),
    ParamSpec::real(
        "k",
        "W/K",
        "Loss coefficient",
        (Some(0.0), Some(1e9)),
        |p: &Q| p.k,
        |p, v| p.k = v,
    ),
    ParamSpec::real(
        "T_amb",
        "K",
        "Ambient temperature",
        (Some(0.0), Some(1e4)),
        |p: &Q| p.t_amb,
        |p, v| p.t_amb = v,
    ),
    ParamSpec::real(
        "T0",
        "K",
        "Initial temperature",
        (Some(0.0), Some(1e4)),
        |p: &Q| p.t0,
        |p, v| p.t0 = v,
    ),
    ParamSpec::real(
        "dist_amp",
        "W",
        "Amplitude of the disturbance heat flow",
        (Some(0.0), Some(1e9)),
        |p: &Q| p.dist_amp,
        |p, v| p.dist_amp = v,
    ),
    ParamSpec::real(
        "dist_freq",
        "Hz",
        "Frequency of the disturbance heat flow",
        (Some(0.0), Some(1e4)),
        |p: &Q| p.dist_freq,
        |p, v| p.dist_freq = v,
    ),
    ParamSpec::real(
        "dist_phase",
        "rad",
        "Phase of the disturbance heat flow",
        (Some(-1e3), Some(1e3)),
        |p: &Q| p.dist_phase,
        |p, v| p.dist_phase = v,
    ),
    ParamSpec::real(
        "max_substep",
        "s",
        "Largest RK4 sub-step",
        (Some(0.0), Some(1.0)),
        |p: &Q| p.max_substep,
        |p, v| p.max_substep = v,
    )
    .above_min(),
];

#[derive(Clone, Debug, PartialEq)]
pub struct Chamber {
    pub params: ChamberParams,
    pub temperature: f64,
    pub time: f64,
    /// Highest temperature at the sub-step points of the last step.
    pub peak: f64,
}

impl Chamber {
    pub fn disturbance(&self, t: f64) -> f64 {
        let p = &self.params;
        p.dist_amp * (std::f64::consts::TAU * p.dist_freq * t + p.dist_phase).cos()
    }
}

static CHAMBER_INFO: SetupInfo = SetupInfo {
    name: "ThermalPlant",
    description: "Thermal chamber C T' = -k (T - T_amb) + u + d(t) (worked example)",
    default_stop: 50.0,
    default_step: 0.05,
};

static CHAMBER_INPUT: InputSpec = InputSpec {
    name: "u",
    unit: "W",
    description: "Heat flow applied to the chamber",
    start: 0.0,
    min: -1e9,
    max: 1e9,
};

static CHAMBER_OUTPUTS: &[PlantOutput<Chamber>] = &[
    PlantOutput {
        name: "T",
        unit: "K",
        description: "Chamber temperature",
        get: |c| c.temperature,
    },
    PlantOutput {
        name: "T_peak",
        unit: "K",
        description: "Highest temperature over the last step (RK4 sub-step points)",
        get: |c| c.peak,
    },
    PlantOutput {
        name: "d",
        unit: "W",
        description: "True disturbance heat flow",
        get: |c| c.disturbance(c.time),
    },
];

impl PlantSetup for Chamber {
    type Params = ChamberParams;

    fn info() -> &'static SetupInfo {
        &CHAMBER_INFO
    }
    fn params() -> &'static [ParamSpec<ChamberParams>] {
        CHAMBER_PARAMS
    }
    fn input() -> &'static InputSpec {
        &CHAMBER_INPUT
    }
    fn outputs() -> &'static [PlantOutput<Self>] {
        CHAMBER_OUTPUTS
    }
    fn validate(p: &ChamberParams) -> Result<(), String> {
        check_all(CHAMBER_PARAMS, p)
    }
    fn start(p: &ChamberParams, t0: f64) -> Self {
        Self {
            params: *p,
            temperature: p.t0,
            time: t0,
            peak: p.t0,
        }
    }
    fn parameters(&self) -> &ChamberParams {
        &self.params
    }
    fn advance(&mut self, t: f64, dt: f64, u: f64) -> Result<(), String> {
        if !(u.is_finite() && t.is_finite() && dt.is_finite() && dt >= 0.0) {
            return Err(format!("input u = {u} or step {t} + {dt} is not finite"));
        }
        let n = (dt / self.params.max_substep).ceil().max(1.0);
        if n > 1e6 {
            return Err(format!(
                "step of {dt} s needs {n:.0} sub-steps, more than 1e6"
            ));
        }
        let p = &self.params;
        let mut peak = self.temperature;
        // RK4 with the harmonic by a rotation recurrence (no cos per stage).
        let wave = Wave {
            bias: 0.0,
            amp: p.dist_amp,
            freq: p.dist_freq,
            phase: p.dist_phase,
        };
        let rate = |_: f64, x: &SVector<f64, 1>, d: f64| {
            SVector::<f64, 1>::new((-p.k * (x[0] - p.t_amb) + u + d) / p.c)
        };
        let x = rk4_harmonic_hold(
            &SVector::<f64, 1>::new(self.temperature),
            (t, dt, n as usize),
            wave,
            rate,
            |_, x| {
                if !(x[0].is_finite() && x[0].abs() < 1e12) {
                    return Err(format!(
                        "the temperature left the numeric range under u = {u} W"
                    ));
                }
                peak = peak.max(x[0]);
                Ok(())
            },
        )?[0];
        (self.temperature, self.peak, self.time) = (x, peak, t + dt);
        Ok(())
    }
    fn true_disturbance(&self) -> f64 {
        self.disturbance(self.time)
    }
    fn after_step(&self) -> Option<String> {
        None
    }
    fn save(&self, out: &mut Vec<f64>) {
        out.extend([self.time, self.peak, self.temperature]);
    }
    fn load(&mut self, r: &[f64]) -> Result<(), String> {
        if r.len() != 3 || r.iter().any(|v| !(v.is_finite() && v.abs() < 1e12)) {
            return Err("serialized ThermalPlant state is invalid".into());
        }
        (self.time, self.peak, self.temperature) = (r[0], r[1], r[2]);
        Ok(())
    }
}

// 6. One line: both as FMUs of this library.
fmi2::export_models!(ControllerFmu<ThermalSetup>, PlantFmu<Chamber>);
