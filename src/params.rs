//! Parameter tables of the ACC controller and vehicle: name, unit, range and description of every
//! tuning value, with accessors. The CLI and the FMUs both read these tables, so a name means the
//! same thing everywhere.

use nalgebra::vector;

use crate::controller::{ConfigError, Controller, ControllerConfig, Mode};
use crate::model::acc::{AccModel, AccObserverGain};
use crate::observer::Exosystem;

/// The ACC controller type: model (30), observer gain r(x), 3 states, 2 exosystem states.
pub type AccController = Controller<AccModel, AccObserverGain, 3, 2>;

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
            return Err(format!("{} = {value} must be {op} {min}", self.name));
        }
        if let Some(max) = self.max
            && value > max
        {
            return Err(format!("{} = {value} must be <= {max}", self.name));
        }
        Ok(())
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

fn check_all<S>(table: &[ParamSpec<S>], s: &S) -> Result<(), String> {
    table.iter().try_for_each(|p| p.check((p.get)(s)))
}

/// Every tuning value of the ACC controller (SPEC section 4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccControllerParams {
    pub mode: f64,
    pub t_s: f64,
    pub latency_steps: f64,
    pub m: f64,
    pub g: f64,
    pub f0: f64,
    pub f1: f64,
    pub f2: f64,
    pub c_a: f64,
    pub c_d: f64,
    pub t_h: f64,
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
    pub dd_max: f64,
}

impl Default for AccControllerParams {
    /// Section V of the paper, sampled-data DOBSCC at T_s = 0.01 s.
    fn default() -> Self {
        let m = 1650.0;
        Self {
            mode: 2.0,
            t_s: 0.01,
            latency_steps: 0.0,
            m,
            g: 9.81,
            f0: 0.1,
            f1: 5.0,
            f2: 0.25,
            c_a: 1.0,
            c_d: 1.0,
            t_h: 1.8,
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
            dd_max: 400.0 * std::f64::consts::PI,
        }
    }
}

type C = AccControllerParams;
const POS: Option<f64> = Some(0.0);

/// The controller's parameter table.
pub static CONTROLLER_PARAMS: &[ParamSpec<AccControllerParams>] = &[
    ParamSpec {
        name: "mode",
        unit: "1",
        description: "Controller: 0 = SCC (nominal CBF-CLF QP), 1 = DOBSCC with the continuous constraint (13), 2 = sampled-data DOBSCC (21) with margin phi",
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
        description: "Steps between a sample and the application of its input: 0 = u applied in the step it was computed for (masters that set inputs, then read u), 1 = applied one step late (Jacobi masters such as libcosim read u after the step); the margin covers (1 + latency_steps) T_s and the observer uses the input actually applied",
        min: Some(0.0),
        max: Some(crate::controller::MAX_LATENCY as f64),
        strict_min: false,
        integer: true,
        tunable: false,
        get: |s| s.latency_steps,
        set: |s, v| s.latency_steps = v,
    },
    param!(
        C,
        "T_s",
        t_s,
        "s",
        POS,
        Some(1.0),
        true,
        false,
        "Sampling period T: the hold covered by the margin phi; a communication step longer than T_s is refused"
    ),
    param!(
        C,
        "m",
        m,
        "kg",
        POS,
        None,
        true,
        false,
        "Vehicle mass used by the controller"
    ),
    param!(
        C,
        "g",
        g,
        "m/s2",
        POS,
        None,
        true,
        false,
        "Gravitational acceleration"
    ),
    param!(
        C,
        "f0",
        f0,
        "N",
        POS,
        None,
        false,
        false,
        "Rolling resistance constant of F_r = f0 + f1 v + f2 v^2"
    ),
    param!(
        C,
        "f1",
        f1,
        "N.s/m",
        POS,
        None,
        false,
        false,
        "Linear drag coefficient of F_r"
    ),
    param!(
        C,
        "f2",
        f2,
        "N.s2/m2",
        POS,
        None,
        false,
        false,
        "Quadratic drag coefficient of F_r"
    ),
    param!(
        C,
        "c_a",
        c_a,
        "1",
        POS,
        None,
        true,
        false,
        "Maximum traction as a fraction of m g: u <= c_a m g"
    ),
    param!(
        C,
        "c_d",
        c_d,
        "1",
        POS,
        None,
        true,
        false,
        "Maximum braking as a fraction of m g: u >= -c_d m g (also in h)"
    ),
    param!(
        C,
        "T_h",
        t_h,
        "s",
        POS,
        None,
        false,
        false,
        "Lookahead (time headway) in h = z - T_h v - (v - v_l)^2/(2 c_d g)"
    ),
    param!(
        C,
        "v_d",
        v_d,
        "m/s",
        POS,
        None,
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
        None,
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
        None,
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
        None,
        true,
        false,
        "Observer error decay rate beta_e of Lemma 1 (2 beta_e > beta_c)"
    ),
    param!(
        C,
        "beta",
        beta,
        "m/kg2",
        POS,
        None,
        true,
        false,
        "Weight beta of h_e = h - beta e^2/2 (12)"
    ),
    param!(
        C,
        "mu",
        mu,
        "s6/m4",
        POS,
        None,
        true,
        true,
        "Penalty mu of the CLF slack delta in the QP (17)"
    ),
    param!(
        C,
        "H",
        h_weight,
        "1/N2",
        POS,
        None,
        true,
        true,
        "Weight H of (u_bar - u_ref)^2 in the QP (17); paper: 2/m^2"
    ),
    param!(
        C,
        "omega",
        omega,
        "rad/s",
        POS,
        None,
        true,
        false,
        "Angular frequency of the harmonic disturbance model A = [0 1; -omega^2 0], C = [1 0] (31)"
    ),
    param!(
        C,
        "l_1",
        l_1,
        "kg.s/m",
        POS,
        None,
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
        None,
        true,
        false,
        "Observer gain: second coefficient of r(x) = [l_1 v; l_2 v]"
    ),
    param!(
        C,
        "xi_hat0_1",
        xi_hat0_1,
        "kg",
        None,
        None,
        false,
        false,
        "Observer initial estimate of the disturbance dtheta(0)"
    ),
    param!(
        C,
        "xi_hat0_2",
        xi_hat0_2,
        "kg/s",
        None,
        None,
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
        None,
        false,
        false,
        "Declared bound on the initial estimation error sqrt(e_d^2 + (e_d'/omega)^2), the start of the decaying error bound"
    ),
    param!(
        C,
        "d_max",
        d_max,
        "kg",
        POS,
        None,
        false,
        false,
        "Declared disturbance bound |dtheta| <= d_max (margin term l4)"
    ),
    param!(
        C,
        "dd_max",
        dd_max,
        "kg/s",
        POS,
        None,
        false,
        false,
        "Declared disturbance rate bound |dtheta'| <= dd_max (held-compensation term of phi; omega d_max for a harmonic)"
    ),
];

impl AccControllerParams {
    pub fn mode(&self) -> Mode {
        Mode::from_index(self.mode as i64).unwrap_or(Mode::DobsccSampled)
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
        }
    }

    pub fn config(&self) -> ControllerConfig<2> {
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
            d_max: self.d_max,
            dd_max: self.dd_max,
            xi_err0_max: self.xi_err0_max,
            xi_hat0: vector![self.xi_hat0_1, self.xi_hat0_2],
        }
    }

    /// Ranges of every parameter, then the conditions that tie them together.
    pub fn validate(&self) -> Result<(), String> {
        check_all(CONTROLLER_PARAMS, self)?;
        if !(2.0 * self.beta_e > self.beta_c) {
            return Err(format!(
                "Theorem 1 needs 2 beta_e > beta_c > 0 (beta_e = {}, beta_c = {})",
                self.beta_e, self.beta_c
            ));
        }
        Ok(())
    }

    /// Builds the controller (validating first).
    pub fn build(&self) -> Result<AccController, ConfigError> {
        self.validate().map_err(ConfigError::Invalid)?;
        Controller::new(
            self.model(),
            AccObserverGain {
                l_1: self.l_1,
                l_2: self.l_2,
            },
            Exosystem::harmonic(self.omega),
            self.config(),
            &vector![0.0, 0.0, 0.0],
        )
    }
}

/// Every parameter of the ACC vehicle plant (SPEC section 4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccVehicleParams {
    pub m: f64,
    pub g: f64,
    pub f0: f64,
    pub f1: f64,
    pub f2: f64,
    pub t_h: f64,
    pub c_d: f64,
    pub p0: f64,
    pub v0: f64,
    pub z0: f64,
    pub v_l0: f64,
    pub lead_profile: f64,
    pub brake_t0: f64,
    pub brake_decel: f64,
    pub v_l_min: f64,
    pub dist_amp: f64,
    pub dist_freq: f64,
    pub dist_bias: f64,
    pub max_substep: f64,
}

impl Default for AccVehicleParams {
    /// Section V of the paper with x0 = [0, 20, 100] and dtheta = 200 cos(2 pi t).
    fn default() -> Self {
        Self {
            m: 1650.0,
            g: 9.81,
            f0: 0.1,
            f1: 5.0,
            f2: 0.25,
            t_h: 1.8,
            c_d: 1.0,
            p0: 0.0,
            v0: 20.0,
            z0: 100.0,
            v_l0: 14.0,
            lead_profile: 0.0,
            brake_t0: 5.0,
            brake_decel: 3.0,
            v_l_min: 0.0,
            dist_amp: 200.0,
            dist_freq: 1.0,
            dist_bias: 0.0,
            max_substep: 5e-4,
        }
    }
}

type Veh = AccVehicleParams;

/// The vehicle's parameter table.
pub static VEHICLE_PARAMS: &[ParamSpec<AccVehicleParams>] = &[
    param!(Veh, "m", m, "kg", POS, None, true, false, "Vehicle mass"),
    param!(
        Veh,
        "g",
        g,
        "m/s2",
        POS,
        None,
        true,
        false,
        "Gravitational acceleration"
    ),
    param!(
        Veh,
        "f0",
        f0,
        "N",
        POS,
        None,
        false,
        false,
        "Rolling resistance constant of F_r = f0 + f1 v + f2 v^2"
    ),
    param!(
        Veh,
        "f1",
        f1,
        "N.s/m",
        POS,
        None,
        false,
        false,
        "Linear drag coefficient of F_r"
    ),
    param!(
        Veh,
        "f2",
        f2,
        "N.s2/m2",
        POS,
        None,
        false,
        false,
        "Quadratic drag coefficient of F_r"
    ),
    param!(
        Veh,
        "T_h",
        t_h,
        "s",
        POS,
        None,
        false,
        false,
        "Lookahead in the safety function h reported by the plant"
    ),
    param!(
        Veh,
        "c_d",
        c_d,
        "1",
        POS,
        None,
        true,
        false,
        "Braking fraction of m g in the safety function h reported by the plant"
    ),
    param!(
        Veh,
        "p0",
        p0,
        "m",
        None,
        None,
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
        None,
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
        None,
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
        None,
        false,
        false,
        "Lead vehicle speed (constant, or before braking)"
    ),
    ParamSpec {
        name: "lead_profile",
        unit: "1",
        description: "Lead speed profile: 0 = constant v_l0, 1 = brakes at brake_decel from t = brake_t0 down to v_l_min",
        min: Some(0.0),
        max: Some(1.0),
        strict_min: false,
        integer: true,
        tunable: false,
        get: |s| s.lead_profile,
        set: |s, v| s.lead_profile = v,
    },
    param!(
        Veh,
        "brake_t0",
        brake_t0,
        "s",
        POS,
        None,
        false,
        false,
        "Time the lead vehicle starts braking (lead_profile = 1)"
    ),
    param!(
        Veh,
        "brake_decel",
        brake_decel,
        "m/s2",
        POS,
        None,
        false,
        false,
        "Lead vehicle deceleration (lead_profile = 1)"
    ),
    param!(
        Veh,
        "v_l_min",
        v_l_min,
        "m/s",
        POS,
        None,
        false,
        false,
        "Lead speed at which braking stops (lead_profile = 1)"
    ),
    param!(
        Veh,
        "dist_amp",
        dist_amp,
        "kg",
        None,
        None,
        false,
        false,
        "Amplitude of the disturbance dtheta = dist_bias + dist_amp cos(2 pi dist_freq t)"
    ),
    param!(
        Veh,
        "dist_freq",
        dist_freq,
        "Hz",
        POS,
        None,
        false,
        false,
        "Frequency of the disturbance"
    ),
    param!(
        Veh,
        "dist_bias",
        dist_bias,
        "kg",
        None,
        None,
        false,
        false,
        "Constant part of the disturbance"
    ),
    param!(
        Veh,
        "max_substep",
        max_substep,
        "s",
        POS,
        Some(0.1),
        true,
        false,
        "Largest RK4 sub-step inside a communication step (h_min is taken over sub-step points)"
    ),
];

impl AccVehicleParams {
    pub fn validate(&self) -> Result<(), String> {
        check_all(VEHICLE_PARAMS, self)
    }
}
