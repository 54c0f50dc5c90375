//! Parameter tables of the ACC controller and vehicle: name, unit, range and description of every
//! tuning value, with accessors. The CLI and the FMUs both read these tables, so a name means the
//! same thing everywhere.

use nalgebra::{Complex, SVector, vector};

use crate::controller::{
    ConfigError, Controller, ControllerConfig, ControllerSnapshot, Mode, Pending, StepError,
    StepOutput,
};
use crate::model::acc::{AccModel, AccObserverGain, Barrier};
use crate::observer::{Exosystem, MAX_BLOCKS, injection_poles};
use crate::qp::QpSolver;
use crate::qp::exact::ExactSolver;
use crate::setup::{ControllerSetup, OutputUnits, SampledController, SetupInfo};

/// One parameter of a parameter struct `S`.
pub struct ParamSpec<S> {
    pub name: &'static str,
    /// Unit symbol (SI), "1" when dimensionless.
    pub unit: &'static str,
    pub description: &'static str,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// The minimum itself is excluded (value must be > min).
    pub strict_min: bool,
    pub integer: bool,
    /// May change between steps of a running simulation.
    pub tunable: bool,
    pub get: fn(&S) -> f64,
    pub set: fn(&mut S, f64),
}

impl<S> ParamSpec<S> {
    /// A fixed Real parameter in `[min, max]` (either bound may be None), read and written by
    /// `get` and `set`; refine with [`Self::tunable`], [`Self::integer`], [`Self::above_min`].
    pub const fn real(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
        (min, max): (Option<f64>, Option<f64>),
        get: fn(&S) -> f64,
        set: fn(&mut S, f64),
    ) -> Self {
        Self {
            name,
            unit,
            description,
            min,
            max,
            strict_min: false,
            integer: false,
            tunable: false,
            get,
            set,
        }
    }
    /// May change between steps.
    pub const fn tunable(mut self) -> Self {
        self.tunable = true;
        self
    }
    /// Whole numbers only (an FMI Integer).
    pub const fn integer(mut self) -> Self {
        self.integer = true;
        self
    }
    /// The minimum itself is excluded.
    pub const fn above_min(mut self) -> Self {
        self.strict_min = true;
        self
    }

    /// Checks `value` against the range; the message names the parameter.
    pub fn check(&self, value: f64) -> Result<(), String> {
        if !value.is_finite() {
            return Err(format!("{} = {value} is not finite", self.name));
        }
        if self.integer && value.fract() != 0.0 {
            return Err(format!("{} = {value} must be an integer", self.name));
        }
        if let Some(min) = self.min
            && (value < min || (self.strict_min && value == min))
        {
            let op = if self.strict_min { ">" } else { ">=" };
            return Err(format!(
                "{} = {value} must be {op} {min}{}",
                self.name,
                self.range_text()
            ));
        }
        if let Some(max) = self.max
            && value > max
        {
            return Err(format!(
                "{} = {value} must be <= {max}{}",
                self.name,
                self.range_text()
            ));
        }
        Ok(())
    }

    /// " (valid: lo <= NAME <= hi)" with the bounds as numbers, or "" when unbounded.
    pub fn range_text(&self) -> String {
        let lo = self
            .min
            .map(|m| format!("{m} {} ", if self.strict_min { "<" } else { "<=" }));
        let hi = self.max.map(|m| format!(" <= {m}"));
        if lo.is_none() && hi.is_none() {
            return String::new();
        }
        format!(
            " (valid: {}{}{})",
            lo.unwrap_or_default(),
            self.name,
            hi.unwrap_or_default()
        )
    }
}

macro_rules! param {
    ($s:ty, $name:literal, $field:ident, $unit:literal, $min:expr, $max:expr, $strict:expr, $tun:expr, $desc:literal) => {
        ParamSpec::<$s> {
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

/// Looks a parameter up by name.
pub fn find<'a, S>(table: &'a [ParamSpec<S>], name: &str) -> Option<&'a ParamSpec<S>> {
    table.iter().find(|p| p.name == name)
}

/// Sets a parameter by name after checking its range.
pub fn set_by_name<S>(
    table: &[ParamSpec<S>],
    s: &mut S,
    name: &str,
    value: f64,
) -> Result<(), String> {
    let spec = find(table, name).ok_or_else(|| format!("unknown parameter '{name}'"))?;
    spec.check(value)?;
    (spec.set)(s, value);
    Ok(())
}

/// Checks every parameter of `s` against its row of `table`.
pub fn check_all<S>(table: &[ParamSpec<S>], s: &S) -> Result<(), String> {
    table.iter().try_for_each(|p| p.check((p.get)(s)))
}
macro_rules! int_param {
    ($s:ty, $name:literal, $field:ident, $min:expr, $max:expr, $tun:expr, $desc:literal) => {
        ParamSpec::<$s> {
            name: $name,
            unit: "1",
            description: $desc,
            min: Some($min),
            max: Some($max),
            strict_min: false,
            integer: true,
            tunable: $tun,
            get: |s| s.$field,
            set: |s, v| s.$field = v,
        }
    };
}

/// The physics rows the ACC controller and vehicle tables share, declared once:
/// `acc_physics!(Table, name)` is the row of `name` for either parameter struct.
macro_rules! acc_physics {
    ($s:ty, m) => {
        param!($s, "m", m, "kg", Some(1.0), Some(1e6), false, false, "Vehicle mass")
    };
    ($s:ty, g) => {
        param!($s, "g", g, "m/s2", Some(0.1), Some(100.0), false, false, "Gravitational acceleration")
    };
    ($s:ty, f0) => {
        param!($s, "f0", f0, "N", POS, Some(1e5), false, false, "Rolling resistance constant of F_r = f0 + f1 v + f2 v^2")
    };
    ($s:ty, f1) => {
        param!($s, "f1", f1, "N.s/m", POS, Some(1e4), false, false, "Linear drag coefficient of F_r")
    };
    ($s:ty, f2) => {
        param!($s, "f2", f2, "N.s2/m2", POS, Some(1e3), false, false, "Quadratic drag coefficient of F_r")
    };
    ($s:ty, c_d) => {
        param!($s, "c_d", c_d, "1", Some(1e-3), Some(10.0), false, false, "Maximum braking as a fraction of m g: u >= -c_d m g (also in h)")
    };
    ($s:ty, T_h) => {
        param!($s, "T_h", t_h, "s", POS, Some(100.0), false, false, "Lookahead (time headway) T_h in h")
    };
    ($s:ty, d_max) => {
        param!($s, "d_max", d_max, "kg", POS, Some(1e6), false, false, "Declared bound on the amplitude of the harmonic disturbance (also in b_e)")
    };
    ($s:ty, barrier) => {
        int_param!($s, "barrier", barrier, 0.0, 1.0, false, "Safe set: 0 = the paper's h = z - T_h v - (v - v_l)^2/(2 c_d g) (30); 1 = braking distance h = z - d_standstill - T_h v - v^2/(2 b_e) + v_l^2/(2 a_lead_max), b_e = c_d g - g (d_max + d_bias_max)/m")
    };
    ($s:ty, d_standstill) => {
        param!($s, "d_standstill", d_standstill, "m", POS, Some(1e3), false, false, "Gap kept at standstill (braking-distance barrier)")
    };
    ($s:ty, a_lead_max) => {
        param!($s, "a_lead_max", a_lead_max, "m/s2", Some(1e-3), Some(100.0), false, false, "Strongest braking (and acceleration) of the lead vehicle, |v_l'| <= a_lead_max, to a standstill: in the braking-distance barrier, and as the rate bound of v_l in mode 2")
    };
    ($s:ty, d_bias_max) => {
        param!($s, "d_bias_max", d_bias_max, "kg", POS, Some(1e6), false, false, "Declared bound on the constant part of the disturbance (road grade, mass or drag error); also in b_e")
    };
}

/// Every tuning value of the ACC controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccControllerParams {
    pub mode: f64,
    pub t_s: f64,
    pub latency_steps: f64,
    pub barrier: f64,
    pub exo_bias: f64,
    pub m: f64,
    pub g: f64,
    pub f0: f64,
    pub f1: f64,
    pub f2: f64,
    pub c_a: f64,
    pub c_d: f64,
    pub t_h: f64,
    pub d_standstill: f64,
    pub a_lead_max: f64,
    pub v_d: f64,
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
    pub d_bias_max: f64,
    pub dd_max: f64,
}

impl Default for AccControllerParams {
    /// Section V of the paper, sampled-data DOBSCC at T_s = 0.01 s, with the braking-distance
    /// barrier (lead braking at up to 9 m/s^2) and a bias of up to 100 kg in the disturbance model.
    fn default() -> Self {
        let m = 1650.0;
        Self {
            mode: 2.0,
            t_s: 0.01,
            latency_steps: 0.0,
            barrier: 1.0,
            exo_bias: 1.0,
            m,
            g: 9.81,
            f0: 0.1,
            f1: 5.0,
            f2: 0.25,
            c_a: 1.0,
            c_d: 1.0,
            t_h: 1.8,
            d_standstill: 2.0,
            a_lead_max: 9.0,
            v_d: 24.0,
            beta_c: 5.0,
            sigma: 5.0,
            beta_e: 10.0,
            beta: 1.0 / 300.0,
            mu: 2e-2,
            h_weight: 2.0 / (m * m),
            omega: 2.0 * std::f64::consts::PI,
            l_1: 3363.9,
            l_2: 16819.5,
            xi_hat0_1: 0.0,
            xi_hat0_2: 0.0,
            xi_err0_max: 200.0,
            d_max: 200.0,
            d_bias_max: 100.0,
            dd_max: 400.0 * std::f64::consts::PI,
        }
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
}

type C = AccControllerParams;
const POS: Option<f64> = Some(0.0);

/// The controller's parameter table.
pub static CONTROLLER_PARAMS: &[ParamSpec<AccControllerParams>] = &[
    int_param!(
        C,
        "mode",
        mode,
        0.0,
        2.0,
        false,
        "Controller: 0 = SCC (nominal CBF-CLF QP), 1 = DOBSCC with the continuous constraint (13) as published, 2 = sampled-data DOBSCC (21) certified over the whole hold"
    ),
    int_param!(
        C,
        "latency_steps",
        latency_steps,
        0.0,
        crate::controller::MAX_LATENCY as f64,
        false,
        "Steps between a sample and the application of its input: 0 = u applied in the step it was computed for (masters that set inputs, then read u), 1 = applied one step late (Jacobi masters such as libcosim read u after the step); the certificate covers the inputs already decided and the observer uses the input actually applied"
    ),
    param!(
        C,
        "T_s",
        t_s,
        "s",
        Some(1e-5),
        Some(1.0),
        false,
        false,
        "Sampling period T: the longest hold covered by the certificate; a communication step longer than T_s is refused"
    ),
    acc_physics!(C, m),
    acc_physics!(C, g),
    acc_physics!(C, f0),
    acc_physics!(C, f1),
    acc_physics!(C, f2),
    param!(
        C,
        "c_a",
        c_a,
        "1",
        Some(1e-3),
        Some(10.0),
        false,
        false,
        "Maximum traction as a fraction of m g: u <= c_a m g"
    ),
    acc_physics!(C, c_d),
    acc_physics!(C, T_h),
    param!(
        C,
        "v_d",
        v_d,
        "m/s",
        POS,
        Some(200.0),
        false,
        true,
        "Desired speed of the CLF V = (v - v_d)^2"
    ),
    param!(
        C,
        "beta_c",
        beta_c,
        "1/s",
        POS,
        Some(1e4),
        true,
        false,
        "CBF rate beta_c; Theorem 1 needs 2 beta_e > beta_c > 0"
    ),
    param!(
        C,
        "sigma",
        sigma,
        "1/s",
        POS,
        Some(1e4),
        true,
        true,
        "CLF rate sigma (mode 2: sigma_d = 1 - exp(-sigma T_s))"
    ),
    param!(
        C,
        "beta_e",
        beta_e,
        "1/s",
        POS,
        Some(1e4),
        true,
        false,
        "Observer error decay rate beta_e of Lemma 1 used by mode 1 (2 beta_e > beta_c)"
    ),
    param!(
        C,
        "beta",
        beta,
        "m/kg2",
        POS,
        Some(1e6),
        true,
        false,
        "Weight beta of h_e = h - beta e^2/2 (12), used by mode 1"
    ),
    param!(
        C,
        "mu",
        mu,
        "s6/m4",
        Some(1e-12),
        Some(1e12),
        false,
        true,
        "Penalty mu of the CLF slack delta in the QP (17)"
    ),
    param!(
        C,
        "H",
        h_weight,
        "1/N2",
        Some(1e-20),
        Some(1e6),
        false,
        true,
        "Weight H of (u_bar - u_ref)^2 in the QP (17); paper: 2/m^2"
    ),
    param!(
        C,
        "omega",
        omega,
        "rad/s",
        Some(1e-3),
        Some(1e4),
        false,
        false,
        "Angular frequency of the harmonic disturbance model A = [0 1; -omega^2 0], C = [1 0] (31)"
    ),
    param!(
        C,
        "l_1",
        l_1,
        "kg.s/m",
        POS,
        Some(1e9),
        true,
        false,
        "Observer gain: first coefficient of r(x) = [l_1 v; l_2 v]"
    ),
    param!(
        C,
        "l_2",
        l_2,
        "kg/m",
        POS,
        Some(1e9),
        true,
        false,
        "Observer gain: second coefficient of r(x) = [l_1 v; l_2 v]"
    ),
    param!(
        C,
        "xi_hat0_1",
        xi_hat0_1,
        "kg",
        Some(-1e6),
        Some(1e6),
        false,
        false,
        "Observer initial estimate of the harmonic part of dtheta(0)"
    ),
    param!(
        C,
        "xi_hat0_2",
        xi_hat0_2,
        "kg/s",
        Some(-1e9),
        Some(1e9),
        false,
        false,
        "Observer initial estimate of the disturbance rate dtheta'(0)"
    ),
    param!(
        C,
        "xi_err0_max",
        xi_err0_max,
        "kg",
        POS,
        Some(1e6),
        false,
        false,
        "Declared bound on the initial error of the harmonic estimate, sqrt(e^2 + (e'/omega)^2) (the bias estimate starts at 0, its error within d_bias_max)"
    ),
    acc_physics!(C, d_max),
    param!(
        C,
        "dd_max",
        dd_max,
        "kg/s",
        POS,
        Some(1e9),
        false,
        false,
        "Declared disturbance rate bound |dtheta'| <= dd_max (at least omega d_max for the harmonic class)"
    ),
    acc_physics!(C, barrier),
    int_param!(
        C,
        "exo_bias",
        exo_bias,
        0.0,
        1.0,
        false,
        "Disturbance model: 0 = harmonic of frequency omega (31); 1 = constant bias plus that harmonic, |bias| <= d_bias_max"
    ),
    acc_physics!(C, d_standstill),
    acc_physics!(C, a_lead_max),
    acc_physics!(C, d_bias_max),
];

/// A measured input of the controller, with its physically meaningful range.
pub struct InputSpec {
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
    pub start: f64,
    pub min: f64,
    pub max: f64,
}

/// The controller's measurements (speed, gap, lead speed), in this order.
pub static CONTROLLER_INPUTS: [InputSpec; 3] = [
    InputSpec {
        name: "v",
        unit: "m/s",
        description: "Measured follower speed",
        start: 20.0,
        min: -50.0,
        max: 150.0,
    },
    InputSpec {
        name: "z",
        unit: "m",
        description: "Measured gap to the lead vehicle",
        start: 100.0,
        min: -1e4,
        max: 1e6,
    },
    InputSpec {
        name: "v_l",
        unit: "m/s",
        description: "Measured lead vehicle speed",
        start: 14.0,
        min: -50.0,
        max: 150.0,
    },
];

/// Checks a measurement (v, z, v_l) against [`CONTROLLER_INPUTS`].
pub fn check_measurements(values: [f64; 3]) -> Result<(), String> {
    crate::setup::check_inputs(&CONTROLLER_INPUTS, &values)
}

/// The ACC controller with either disturbance model: harmonic (31) or bias plus harmonic.
// One value per controller instance, stepped in place: the variants differ by a 3x3 block.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum AccController {
    Harmonic(Controller<AccModel, AccObserverGain, 3, 2, 2>),
    BiasHarmonic(Controller<AccModel, AccObserverGain, 3, 2, 3>),
}

/// What [`AccController::evaluate`] leaves to commit.
#[derive(Clone, Debug, PartialEq)]
pub enum AccPending {
    Harmonic(Pending<3, 2, f64>),
    BiasHarmonic(Pending<3, 3, f64>),
}

macro_rules! both {
    ($self:expr, $c:ident => $e:expr) => {
        match $self {
            AccController::Harmonic($c) => $e,
            AccController::BiasHarmonic($c) => $e,
        }
    };
}

impl AccController {
    /// The sample at `t` from the measured speed, gap and lead speed, not yet committed.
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
    pub fn evaluate_with(
        &self,
        solver: &mut impl QpSolver,
        t: f64,
        v: f64,
        z: f64,
        v_l: f64,
    ) -> Result<(StepOutput, AccPending), StepError> {
        let x = vector![0.0, v, z];
        match self {
            Self::Harmonic(c) => c
                .evaluate_with(solver, t, &x, &v_l)
                .map(|(o, p)| (o, AccPending::Harmonic(p))),
            Self::BiasHarmonic(c) => c
                .evaluate_with(solver, t, &x, &v_l)
                .map(|(o, p)| (o, AccPending::BiasHarmonic(p))),
        }
    }

    pub fn commit(&mut self, pending: AccPending) {
        match (self, pending) {
            (Self::Harmonic(c), AccPending::Harmonic(p)) => c.commit(p),
            (Self::BiasHarmonic(c), AccPending::BiasHarmonic(p)) => c.commit(p),
            _ => {}
        }
    }

    pub fn step(&mut self, t: f64, v: f64, z: f64, v_l: f64) -> Result<StepOutput, StepError> {
        let (out, pending) = self.evaluate(t, v, z, v_l)?;
        self.commit(pending);
        Ok(out)
    }

    pub fn model(&self) -> &AccModel {
        both!(self, c => &c.model)
    }
    pub fn model_mut(&mut self) -> &mut AccModel {
        both!(self, c => &mut c.model)
    }
    /// Updates the QP tunables (v_d, sigma, mu, H); the observer and its history stay.
    pub fn tune(&mut self, p: &AccControllerParams) {
        both!(self, c => {
            c.model.v_d = p.v_d;
            c.config.sigma = p.sigma;
            c.config.mu = p.mu;
            c.config.h_weight = p.h_weight;
        })
    }
    pub fn applied_next(&self) -> f64 {
        both!(self, c => c.applied_next())
    }
    pub fn certified(&self) -> bool {
        both!(self, c => c.certified())
    }
    pub fn reset(&mut self) {
        both!(self, c => c.reset())
    }

    /// The dynamic state as numbers (for FMU state serialization).
    pub fn save(&self, out: &mut Vec<f64>) {
        both!(self, c => c.snapshot().encode(out))
    }

    /// Restores what [`Self::save`] wrote; every number is checked.
    pub fn load(&mut self, data: &[f64]) -> Result<(), String> {
        match self {
            Self::Harmonic(c) => {
                let s = ControllerSnapshot::decode(data)?;
                c.restore(&s).map_err(|e| e.to_string())
            }
            Self::BiasHarmonic(c) => {
                let s = ControllerSnapshot::decode(data)?;
                c.restore(&s).map_err(|e| e.to_string())
            }
        }
    }
}

impl AccControllerParams {
    pub fn mode(&self) -> Mode {
        Mode::from_index(self.mode as i64).unwrap_or(Mode::DobsccSampled)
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
        self.d_max
            + if self.exo_bias != 0.0 {
                self.d_bias_max
            } else {
                0.0
            }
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
        }
    }

    pub fn config<const Q: usize>(&self, xi_hat0: SVector<f64, Q>) -> ControllerConfig<Q> {
        let mut xi_err0 = [0.0; MAX_BLOCKS];
        let mut class_radii = [0.0; MAX_BLOCKS];
        if Q == 3 {
            xi_err0[0] = self.d_bias_max;
            xi_err0[1] = self.xi_err0_max;
            class_radii[..2].copy_from_slice(&[self.d_bias_max, self.d_max]);
        } else {
            xi_err0[0] = self.xi_err0_max;
            class_radii[0] = self.d_max;
        }
        ControllerConfig {
            mode: self.mode(),
            period: self.t_s,
            latency_steps: self.latency_steps as usize,
            beta_c: self.beta_c,
            sigma: self.sigma,
            beta_e: self.beta_e,
            beta: self.beta,
            mu: self.mu,
            h_weight: self.h_weight,
            d_max: self.disturbance_bound(),
            dd_max: self.dd_max,
            xi_err0,
            class_radii,
            xi_hat0,
        }
    }

    /// Ranges of every parameter, then the conditions that tie them together: configurations the
    /// safety argument cannot cover are refused with the reason.
    pub fn validate(&self) -> Result<(), String> {
        check_all(CONTROLLER_PARAMS, self)?;
        if !(2.0 * self.beta_e > self.beta_c) {
            return Err(format!(
                "Theorem 1 needs 2 beta_e > beta_c > 0 (beta_e = {}, beta_c = {})",
                self.beta_e, self.beta_c
            ));
        }
        let g_d = self.g * (self.d_max + self.d_bias_max) / self.m;
        let authority = self.c_d * self.g;
        if self.barrier() == Barrier::BrakingDistance && !(self.braking_decel() > 0.0) {
            return Err(format!(
                "barrier = 1: the braking authority c_d g = {authority:.4} m/s2 cannot dominate the declared disturbance g (d_max + d_bias_max) / m = {g_d:.4} m/s2 (b_e = {:.4} m/s2 <= 0)",
                self.braking_decel()
            ));
        }
        if self.mode() == Mode::DobsccSampled {
            if self.barrier() == Barrier::Paper && !(g_d + self.a_lead_max < authority) {
                return Err(format!(
                    "barrier = 0: the braking authority c_d g = {authority:.4} m/s2 cannot dominate the declared disturbance g (d_max + d_bias_max) / m = {g_d:.4} m/s2 plus the lead's braking a_lead_max = {} m/s2",
                    self.a_lead_max
                ));
            }
            if self.dd_max < self.omega * self.d_max * (1.0 - 1e-12) {
                return Err(format!(
                    "dd_max = {} kg/s is below omega d_max = {:.6} kg/s, the largest rate of a harmonic within the declared amplitude",
                    self.dd_max,
                    self.omega * self.d_max
                ));
            }
        }
        Ok(())
    }

    /// Legal configurations whose margin will be large, as messages for the log.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        let per_period = 2.0 * std::f64::consts::PI / (self.omega * self.t_s);
        if per_period < 8.0 {
            out.push(format!(
                "T_s = {} s gives {per_period:.1} samples per disturbance period: the held compensation leaves dd_max T_s = {:.1} kg of disturbance uncompensated per hold, a large margin",
                self.t_s,
                self.dd_max * self.t_s
            ));
        }
        if self.mode() == Mode::DobsccSampled && self.xi_err0_max > 2.0 * self.d_max {
            out.push(format!(
                "xi_err0_max = {} kg exceeds twice d_max: the initial error bound makes the first samples conservative",
                self.xi_err0_max
            ));
        }
        out
    }

    /// The continuous poles of the observer error (9): those of the harmonic injection
    /// `L = [l_1, l_2] g / m`, plus (bias model) a real pole at their decay rate.
    pub fn harmonic_poles(&self) -> [Complex<f64>; 2] {
        let l = vector![self.l_1, self.l_2] * (self.g / self.m);
        injection_poles(&Exosystem::harmonic(self.omega), &l)
    }

    /// Builds the controller (validating first).
    pub fn build(&self) -> Result<AccController, ConfigError> {
        self.validate().map_err(ConfigError::Invalid)?;
        let gain = AccObserverGain {
            l_1: self.l_1,
            l_2: self.l_2,
        };
        let poles = self.harmonic_poles();
        if self.exo_bias == 0.0 {
            Controller::new(
                self.model(),
                gain,
                Exosystem::harmonic(self.omega),
                poles,
                self.config(vector![self.xi_hat0_1, self.xi_hat0_2]),
            )
            .map(AccController::Harmonic)
        } else {
            let rate = -poles[0].re.max(poles[1].re);
            Controller::new(
                self.model(),
                gain,
                Exosystem::bias_harmonic(self.omega),
                [poles[0], poles[1], Complex::new(-rate, 0.0)],
                self.config(vector![0.0, self.xi_hat0_1, self.xi_hat0_2]),
            )
            .map(AccController::BiasHarmonic)
        }
    }
}

/// Every parameter of the ACC vehicle plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccVehicleParams {
    pub m: f64,
    pub g: f64,
    pub f0: f64,
    pub f1: f64,
    pub f2: f64,
    pub barrier: f64,
    pub t_h: f64,
    pub c_d: f64,
    pub d_standstill: f64,
    pub a_lead_max: f64,
    pub d_max: f64,
    pub d_bias_max: f64,
    pub p0: f64,
    pub v0: f64,
    pub z0: f64,
    pub v_l0: f64,
    pub lead_profile: f64,
    pub brake_t0: f64,
    pub brake_decel: f64,
    pub v_l_min: f64,
    pub lead_accel: f64,
    pub lead_hold: f64,
    pub dist_amp: f64,
    pub dist_freq: f64,
    pub dist_phase: f64,
    pub dist_bias: f64,
    pub max_substep: f64,
}

impl Default for AccVehicleParams {
    /// Section V of the paper with x0 = [0, 20, 100] and dtheta = 200 cos(2 pi t); h reported
    /// with the braking-distance barrier (the controller's default).
    fn default() -> Self {
        Self {
            m: 1650.0,
            g: 9.81,
            f0: 0.1,
            f1: 5.0,
            f2: 0.25,
            barrier: 1.0,
            t_h: 1.8,
            c_d: 1.0,
            d_standstill: 2.0,
            a_lead_max: 9.0,
            d_max: 200.0,
            d_bias_max: 100.0,
            p0: 0.0,
            v0: 20.0,
            z0: 100.0,
            v_l0: 14.0,
            lead_profile: 0.0,
            brake_t0: 5.0,
            brake_decel: 3.0,
            v_l_min: 0.0,
            lead_accel: 1.5,
            lead_hold: 2.0,
            dist_amp: 200.0,
            dist_freq: 1.0,
            dist_phase: 0.0,
            dist_bias: 0.0,
            max_substep: 5e-4,
        }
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
}

type Veh = AccVehicleParams;

/// The vehicle's parameter table.
pub static VEHICLE_PARAMS: &[ParamSpec<AccVehicleParams>] = &[
    acc_physics!(Veh, m),
    acc_physics!(Veh, g),
    acc_physics!(Veh, f0),
    acc_physics!(Veh, f1),
    acc_physics!(Veh, f2),
    acc_physics!(Veh, T_h),
    acc_physics!(Veh, c_d),
    param!(
        Veh,
        "p0",
        p0,
        "m",
        Some(-1e9),
        Some(1e9),
        false,
        false,
        "Initial position of the follower"
    ),
    param!(
        Veh,
        "v0",
        v0,
        "m/s",
        POS,
        Some(150.0),
        false,
        false,
        "Initial speed of the follower"
    ),
    param!(
        Veh,
        "z0",
        z0,
        "m",
        POS,
        Some(1e5),
        false,
        false,
        "Initial gap to the lead vehicle"
    ),
    param!(
        Veh,
        "v_l0",
        v_l0,
        "m/s",
        POS,
        Some(150.0),
        false,
        false,
        "Lead vehicle speed (constant, or before braking)"
    ),
    int_param!(
        Veh,
        "lead_profile",
        lead_profile,
        0.0,
        2.0,
        false,
        "Lead speed profile: 0 = constant v_l0; 1 = brakes at brake_decel from t = brake_t0 down to v_l_min and stays (an emergency stop with v_l_min = 0); 2 = stop-and-go from brake_t0: brake at brake_decel to v_l_min, hold lead_hold, accelerate at lead_accel to v_l0, hold lead_hold, repeat"
    ),
    param!(
        Veh,
        "brake_t0",
        brake_t0,
        "s",
        POS,
        Some(1e6),
        false,
        false,
        "Time the lead vehicle starts braking (lead_profile 1, 2)"
    ),
    param!(
        Veh,
        "brake_decel",
        brake_decel,
        "m/s2",
        Some(1e-3),
        Some(100.0),
        false,
        false,
        "Lead vehicle deceleration (lead_profile 1, 2)"
    ),
    param!(
        Veh,
        "v_l_min",
        v_l_min,
        "m/s",
        POS,
        Some(150.0),
        false,
        false,
        "Lead speed at which braking stops (lead_profile 1, 2)"
    ),
    param!(
        Veh,
        "dist_amp",
        dist_amp,
        "kg",
        Some(-1e6),
        Some(1e6),
        false,
        false,
        "Amplitude of the disturbance dtheta = dist_bias + dist_amp cos(2 pi dist_freq t + dist_phase)"
    ),
    param!(
        Veh,
        "dist_freq",
        dist_freq,
        "Hz",
        POS,
        Some(1e3),
        false,
        false,
        "Frequency of the disturbance"
    ),
    param!(
        Veh,
        "dist_bias",
        dist_bias,
        "kg",
        Some(-1e6),
        Some(1e6),
        false,
        false,
        "Constant part of the disturbance"
    ),
    param!(
        Veh,
        "max_substep",
        max_substep,
        "s",
        Some(1e-6),
        Some(0.1),
        false,
        false,
        "Largest RK4 sub-step inside a communication step (h_min is taken over sub-step points)"
    ),
    acc_physics!(Veh, barrier),
    acc_physics!(Veh, d_standstill),
    acc_physics!(Veh, a_lead_max),
    acc_physics!(Veh, d_max),
    acc_physics!(Veh, d_bias_max),
    param!(
        Veh,
        "lead_accel",
        lead_accel,
        "m/s2",
        Some(1e-3),
        Some(100.0),
        false,
        false,
        "Lead vehicle acceleration back to v_l0 (lead_profile 2)"
    ),
    param!(
        Veh,
        "lead_hold",
        lead_hold,
        "s",
        POS,
        Some(1e6),
        false,
        false,
        "Time the lead holds its low and its high speed (lead_profile 2)"
    ),
    param!(
        Veh,
        "dist_phase",
        dist_phase,
        "rad",
        Some(-1e3),
        Some(1e3),
        false,
        false,
        "Phase of the disturbance"
    ),
];

impl AccVehicleParams {
    pub fn validate(&self) -> Result<(), String> {
        check_all(VEHICLE_PARAMS, self)?;
        if self.barrier != 0.0 && !(self.braking_decel() > 0.0) {
            return Err(format!(
                "barrier = 1: b_e = c_d g - g (d_max + d_bias_max) / m = {:.4} m/s2 must be > 0",
                self.braking_decel()
            ));
        }
        Ok(())
    }

    /// b_e of the braking-distance barrier.
    pub fn braking_decel(&self) -> f64 {
        self.c_d * self.g - self.g * (self.d_max + self.d_bias_max) / self.m
    }
}

/// The ACC controller for the generic front ends (the `DobsccAcc` FMU, the C API).
pub struct AccSetup;

static ACC_INFO: SetupInfo = SetupInfo {
    name: "DobsccAcc",
    description: "Disturbance-observer-based safety-critical adaptive cruise controller (CBF-CLF QP, nonlinear disturbance observer, sampled-data margin)",
    // 1000 steps of T_s: fmpy doubles its output interval (the communication step) above 1000
    // points, and a step longer than T_s is refused, so `fmpy simulate` runs the FMU as is.
    default_stop: 10.0,
    default_step: 0.01,
};

static ACC_UNITS: OutputUnits = OutputUnits {
    input: "N",
    disturbance: "kg",
    barrier: "m",
    barrier_rate: "m/s",
    clf: "m2/s2",
    clf_rate: "m2/s3",
};

impl SampledController for AccController {
    type Pending = AccPending;

    fn evaluate(&self, t: f64, y: &[f64]) -> Result<(StepOutput, AccPending), StepError> {
        AccController::evaluate(self, t, y[0], y[1], y[2])
    }
    fn commit(&mut self, pending: AccPending) {
        AccController::commit(self, pending)
    }
    fn applied_next(&self) -> f64 {
        AccController::applied_next(self)
    }
    fn certified(&self) -> bool {
        AccController::certified(self)
    }
    fn input_bounds(&self) -> (f64, f64) {
        crate::model::ControlAffine::<3>::input_bounds(self.model())
    }
    fn reset(&mut self) {
        AccController::reset(self)
    }
    fn save(&self, out: &mut Vec<f64>) {
        AccController::save(self, out)
    }
    fn load(&mut self, data: &[f64]) -> Result<(), String> {
        AccController::load(self, data)
    }
}

impl ControllerSetup for AccSetup {
    type Params = AccControllerParams;
    type Controller = AccController;

    fn info() -> &'static SetupInfo {
        &ACC_INFO
    }
    fn params() -> &'static [ParamSpec<AccControllerParams>] {
        CONTROLLER_PARAMS
    }
    fn inputs() -> &'static [InputSpec] {
        &CONTROLLER_INPUTS
    }
    fn units() -> &'static OutputUnits {
        &ACC_UNITS
    }
    fn validate(p: &AccControllerParams) -> Result<(), String> {
        p.validate()
    }
    fn warnings(p: &AccControllerParams) -> Vec<String> {
        p.warnings()
    }
    fn build(p: &AccControllerParams) -> Result<AccController, ConfigError> {
        p.build()
    }
    fn tune(c: &mut AccController, p: &AccControllerParams) {
        c.tune(p)
    }
    fn mode(p: &AccControllerParams) -> Mode {
        p.mode()
    }
    fn period(p: &AccControllerParams) -> f64 {
        p.t_s
    }
}
