//! What a controlled plant hands to the generic front ends (the FMUs, the CLI, the C API): its
//! controller parameter table and measurements ([`ControllerSetup`]), and a plant to test it
//! against ([`PlantSetup`]). The outputs of every controller are declared once, in [`OUTPUTS`].
//!
//! A plant does not implement these by hand: [`crate::contract::Dobscc`] and
//! [`crate::simulated::Simulated`] do, from what the plant states.

use crate::controller::{ConfigError, Mode, StepError, StepOutput};
use crate::params::{InputSpec, ParamSpec};
use crate::qp::QpStatus;

/// Units of a controller's outputs (symbols its front ends declare, e.g. in UnitDefinitions).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OutputUnits {
    /// Input u.
    pub input: &'static str,
    /// Disturbance d (and its estimate and error bound).
    pub disturbance: &'static str,
    /// Barrier h.
    pub barrier: &'static str,
    /// h' (phi, psi).
    pub barrier_rate: &'static str,
    /// CLF V.
    pub clf: &'static str,
    /// V' (the slack delta).
    pub clf_rate: &'static str,
    /// d' (the disturbance's rate bound dd_max, the estimate's second state).
    pub disturbance_rate: &'static str,
    /// beta of h_e = h - beta e^2 / 2: barrier per disturbance squared.
    pub error_weight: &'static str,
    /// mu, the penalty of the slack: 1 / (V')^2.
    pub slack_penalty: &'static str,
    /// H, the weight of the input: 1 / u^2.
    pub input_weight: &'static str,
}

/// [`OutputUnits`] from the units of u, d, h and V: the others follow (h' = h/s, V' = V/s,
/// d' = d/s, beta = h/d^2, mu = 1/V'^2 = s2/V^2, H = 1/u^2). A derived unit is written by
/// joining text, so where a base unit has a `/` of its own (h in rad/s) the joined text has two
/// and does not parse (the packaging names it): give that field after the four, e.g.
/// `barrier_rate: "rad/s2"`.
///
/// ```
/// const UNITS: dobscc::setup::OutputUnits = dobscc::units! { u: "W", d: "K", h: "K", V: "K2" };
/// assert_eq!((UNITS.barrier_rate, UNITS.error_weight), ("K/s", "K/(K)2"));
/// const MOTOR: dobscc::setup::OutputUnits = dobscc::units! {
///     u: "A", d: "N.m", h: "rad/s", V: "rad2/s2",
///     barrier_rate: "rad/s2", clf_rate: "rad2/s3", error_weight: "rad/(s.N2.m2)",
///     slack_penalty: "s6/rad4",
/// };
/// assert_eq!(MOTOR.disturbance_rate, "N.m/s");
/// ```
#[macro_export]
macro_rules! units {
    (u: $u:literal, d: $d:literal, h: $h:literal, V: $v:literal $(, $field:ident: $unit:literal)* $(,)?) => {{
        #[allow(unused_mut)]
        let mut units = $crate::setup::OutputUnits {
            input: $u,
            disturbance: $d,
            barrier: $h,
            clf: $v,
            barrier_rate: concat!($h, "/s"),
            clf_rate: concat!($v, "/s"),
            disturbance_rate: concat!($d, "/s"),
            error_weight: concat!($h, "/(", $d, ")2"),
            slack_penalty: concat!("s2/(", $v, ")2"),
            input_weight: concat!("1/(", $u, ")2"),
        };
        $(units.$field = $unit;)*
        units
    }};
}

/// Which unit of [`OutputUnits`] an output carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    Input,
    Disturbance,
    Barrier,
    BarrierRate,
    Clf,
    ClfRate,
    /// A 0/1 flag.
    Flag,
    /// A level 0, 1 or 2 (which set a sample certifies).
    Level,
    /// A time in seconds.
    Time,
}

impl Quantity {
    pub fn unit(self, u: &OutputUnits) -> &'static str {
        match self {
            Self::Input => u.input,
            Self::Disturbance => u.disturbance,
            Self::Barrier => u.barrier,
            Self::BarrierRate => u.barrier_rate,
            Self::Clf => u.clf,
            Self::ClfRate => u.clf_rate,
            Self::Flag | Self::Level => "1",
            Self::Time => "s",
        }
    }

    /// The values an integer quantity takes (None: a real).
    pub fn integer_values(self) -> Option<core::ops::RangeInclusive<u8>> {
        match self {
            Self::Flag => Some(0..=1),
            Self::Level => Some(0..=2),
            _ => None,
        }
    }
}

/// One output of every controller: its name, meaning and where it comes from in a
/// [`StepOutput`]. The FMU variable table, the CSV columns and the C API read this table.
pub struct OutputSpec {
    pub name: &'static str,
    pub quantity: Quantity,
    pub description: &'static str,
    /// Depends directly on the measurements of the sample (else on none).
    pub feedthrough: bool,
    /// Listed after the parameters in the FMU (added later; value references stay stable).
    pub after_parameters: bool,
    pub get: fn(&StepOutput) -> f64,
    /// The inverse of `get` (a flag from 0 or 1): restores a held output.
    pub set: fn(&mut StepOutput, f64),
}

impl OutputSpec {
    /// An Integer output (a flag or a level).
    pub fn is_integer(&self) -> bool {
        self.quantity.integer_values().is_some()
    }
    /// `v` is a value this output takes (for an integer output: one of its values).
    pub fn valid(&self, v: f64) -> bool {
        match self.quantity.integer_values() {
            Some(r) => r.into_iter().any(|i| i as f64 == v),
            None => v.is_finite(),
        }
    }
}

/// Every output of a sample, in FMU order.
pub static OUTPUTS: &[OutputSpec] = &[
    OutputSpec {
        name: "u",
        quantity: Quantity::Input,
        description: "Input to apply over the next step: u = u_bar + k_d d_hat (10) of this sample, or of latency_steps samples ago; held when no input arrived since the last step",
        feedthrough: true,
        after_parameters: false,
        get: |o| o.u,
        set: |o, v| o.u = v,
    },
    OutputSpec {
        name: "u_bar",
        quantity: Quantity::Input,
        description: "Nominal input from the QP (17)/(29)",
        feedthrough: true,
        after_parameters: false,
        get: |o| o.u_bar,
        set: |o, v| o.u_bar = v,
    },
    OutputSpec {
        name: "d_hat",
        quantity: Quantity::Disturbance,
        description: "Disturbance estimate d_hat = C xi_hat of the observer (8)",
        feedthrough: true,
        after_parameters: false,
        get: |o| o.d_hat,
        set: |o, v| o.d_hat = v,
    },
    OutputSpec {
        name: "h",
        quantity: Quantity::Barrier,
        description: "Barrier h (2) at the sample",
        feedthrough: true,
        after_parameters: false,
        get: |o| o.h,
        set: |o, v| o.h = v,
    },
    OutputSpec {
        name: "h_e",
        quantity: Quantity::Barrier,
        description: "h_e = h - beta e_bar^2 / 2 (12) with the certified error bound e_bar = e_bound (Theorem 1's quantity; mode 2 does not need it)",
        feedthrough: true,
        after_parameters: false,
        get: |o| o.h_e,
        set: |o, v| o.h_e = v,
    },
    OutputSpec {
        name: "V",
        quantity: Quantity::Clf,
        description: "CLF V at the sample",
        feedthrough: true,
        after_parameters: false,
        get: |o| o.clf,
        set: |o, v| o.clf = v,
    },
    OutputSpec {
        name: "delta",
        quantity: Quantity::ClfRate,
        description: "CLF slack delta of the QP",
        feedthrough: true,
        after_parameters: false,
        get: |o| o.delta,
        set: |o, v| o.delta = v,
    },
    OutputSpec {
        name: "phi",
        quantity: Quantity::BarrierRate,
        description: "Mode 2: the effective margin phi of (21) at the chosen input, Lf h + Lg1 h u_bar + beta_c h - psi; 0 otherwise",
        feedthrough: true,
        after_parameters: false,
        get: |o| o.phi,
        set: |o, v| o.phi = v,
    },
    OutputSpec {
        name: "e_bound",
        quantity: Quantity::Disturbance,
        description: "Certified bound on |d - d_hat| at the sample",
        feedthrough: false,
        after_parameters: false,
        get: |o| o.e_bound,
        set: |o, v| o.e_bound = v,
    },
    OutputSpec {
        name: "qp_status",
        quantity: Quantity::Flag,
        description: "0 = QP solved, 1 = no certified input: fallback applied (mode 2: the input with the largest certificate)",
        feedthrough: true,
        after_parameters: false,
        get: |o| (o.qp_status != QpStatus::Solved) as u8 as f64,
        set: |o, v| {
            o.qp_status = if v != 0.0 {
                QpStatus::Infeasible
            } else {
                QpStatus::Solved
            }
        },
    },
    OutputSpec {
        name: "precondition_ok",
        quantity: Quantity::Flag,
        description: "Mode 2: 1 when this sample certifies h >= 0 until the next one (certified_set = 2): h(x_k) >= 0, a certified input, nothing measured outside the class over the last hold (a new lead is not outside it) and the observer's envelope valid (after a violation it is re-seeded from the class once the innovations were consistent for 0.5 s); mode 1, 1 while Theorem 1's precondition h_e(x0, 0) > 0 holds and nothing left the class; mode 0, always 0 (SCC makes no claim under a disturbance)",
        feedthrough: true,
        after_parameters: false,
        get: |o| o.certified as u8 as f64,
        set: |o, v| o.certified = v != 0.0,
    },
    OutputSpec {
        name: "psi",
        quantity: Quantity::BarrierRate,
        description: "Mode 2: psi(u_bar), the certified lower bound on h' + beta_c h over the hold (>= 0 when qp_status = 0); 0 otherwise",
        feedthrough: true,
        after_parameters: true,
        get: |o| o.psi,
        set: |o, v| o.psi = v,
    },
    OutputSpec {
        name: "h_cert",
        quantity: Quantity::Barrier,
        description: "Mode 2: a lower bound on the barrier the certificate keeps (h rounded down, or a tighter set of the model's that accounts for an actuator's force in flight, whose h_cert >= 0 implies h >= 0), from the sample over the commands in flight to the start of its command's window; >= 0 at every certified sample. h in modes 0 and 1",
        feedthrough: true,
        after_parameters: true,
        get: |o| o.h_cert,
        set: |o, v| o.h_cert = v,
    },
    OutputSpec {
        name: "certified_set",
        quantity: Quantity::Level,
        description: "Mode 2: which set this sample certifies until the next: 2 = the barrier h (precondition_ok = 1); 1 = the collision barrier h_c (h < 0 after a cut-in or a bad start, being restored at h_restore_rate: no collision until the next sample); 0 = none (h_c < 0 too, or the class left: the proper response or the fallback is applied). 0 in modes 0 and 1",
        feedthrough: true,
        after_parameters: true,
        get: |o| o.certified_set as u8 as f64,
        set: |o, v| {
            o.certified_set = crate::controller::CertifiedSet::from_index(v).unwrap_or_default()
        },
    },
    OutputSpec {
        name: "h_c",
        quantity: Quantity::Barrier,
        description: "The collision barrier h_c at the sample (h without its headway term; h <= h_c): the set certified while h < 0",
        feedthrough: true,
        after_parameters: true,
        get: |o| o.h_c,
        set: |o, v| o.h_c = v,
    },
    OutputSpec {
        name: "since_change",
        quantity: Quantity::Time,
        description: "Time since the exogenous source last changed (for the ACC: the last new lead, announced by lead_changed or detected from a jump), or since the first sample",
        feedthrough: true,
        after_parameters: true,
        get: |o| o.since_exo_change,
        set: |o, v| o.since_exo_change = v,
    },
];

/// A sampled controller as the front ends drive it: evaluate a sample from the measurements,
/// commit it, save and restore its history.
pub trait SampledController: Clone + Send + 'static {
    type Pending: Clone + Send + 'static;
    /// The sample at `t` from the measurements (in the order of the setup's inputs), not yet
    /// committed.
    fn evaluate(&self, t: f64, measured: &[f64]) -> Result<(StepOutput, Self::Pending), StepError>;
    fn commit(&mut self, pending: Self::Pending);
    /// The input applied over the next hold when no new sample is taken.
    fn applied_next(&self) -> f64;
    fn certified(&self) -> bool;
    /// What `v` found outside the class, named for a log message (the model's words).
    fn violation_text(&self, v: &crate::controller::Violations) -> String;
    fn input_bounds(&self) -> (f64, f64);
    fn reset(&mut self);
    /// The dynamic state as numbers.
    fn save(&self, out: &mut Vec<f64>);
    /// Restores what `save` wrote; every number is checked.
    fn load(&mut self, data: &[f64]) -> Result<(), String>;

    fn step(&mut self, t: f64, measured: &[f64]) -> Result<StepOutput, StepError> {
        let (out, pending) = self.evaluate(t, measured)?;
        self.commit(pending);
        Ok(out)
    }
}

/// Name, description and default experiment of a front end (an FMU's model name).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SetupInfo {
    pub name: &'static str,
    pub description: &'static str,
    pub default_stop: f64,
    pub default_step: f64,
}

impl SetupInfo {
    /// A model called `name`, whose default experiment runs `(stop, step)` seconds.
    pub const fn new(
        name: &'static str,
        description: &'static str,
        (default_stop, default_step): (f64, f64),
    ) -> Self {
        Self {
            name,
            description,
            default_stop,
            default_step,
        }
    }
}

/// A controller for one plant with its parameter table and measurements.
pub trait ControllerSetup: 'static {
    type Params: crate::params::ParamStruct + crate::params::Table;
    type Controller: SampledController;

    fn info() -> &'static SetupInfo;
    /// Every tuning value.
    fn params() -> &'static [ParamSpec<Self::Params>] {
        <Self::Params as crate::params::Table>::table()
    }
    /// The measurements of one sample, in order, with their physical ranges.
    fn inputs() -> &'static [InputSpec];
    fn units() -> &'static OutputUnits;
    /// The ranges of every parameter, then the conditions that tie them together.
    fn validate(p: &Self::Params) -> Result<(), crate::params::Invalid>;
    /// Legal configurations worth a log message.
    fn warnings(_p: &Self::Params) -> Vec<String> {
        Vec::new()
    }
    fn build(p: &Self::Params) -> Result<Self::Controller, ConfigError>;
    /// Applies the tunable parameters to a running controller (its history stays).
    fn tune(c: &mut Self::Controller, p: &Self::Params);
    fn mode(p: &Self::Params) -> Mode;
    /// Sampling period T_s.
    fn period(p: &Self::Params) -> f64;
}

/// Checks measurements against the setup's input ranges; the message names the input.
pub fn check_inputs(specs: &[InputSpec], values: &[f64]) -> Result<(), String> {
    if specs.len() != values.len() {
        return Err(format!(
            "{} measurements given, {} expected",
            values.len(),
            specs.len()
        ));
    }
    for (spec, v) in specs.iter().zip(values) {
        if !v.is_finite() {
            return Err(format!("measured {} = {v} is not finite", spec.name));
        }
        if !(spec.min <= *v && *v <= spec.max) {
            return Err(format!(
                "measured {} = {v} {} is outside its range [{}, {}]",
                spec.name, spec.unit, spec.min, spec.max
            ));
        }
    }
    Ok(())
}

/// A plant output: name, unit, meaning and its value now.
pub struct PlantOutput<P> {
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
    pub get: Box<dyn Fn(&P) -> f64 + Send + Sync>,
    /// Listed after the parameters in an FMU (added after a release).
    pub after_parameters: bool,
}

impl<P> PlantOutput<P> {
    pub fn new(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
        get: impl Fn(&P) -> f64 + Send + Sync + 'static,
    ) -> Self {
        Self {
            name,
            unit,
            description,
            get: Box::new(get),
            after_parameters: false,
        }
    }

    /// This output listed after the parameters ([`Self::after_parameters`]).
    pub fn after_parameters(self) -> Self {
        Self {
            after_parameters: true,
            ..self
        }
    }
}

/// A plant the controller is tested against: integrates one hold with the input held and
/// reports what happened between samples.
pub trait PlantSetup: Clone + Send + Sized + 'static {
    type Params: crate::params::ParamStruct + crate::params::Table;

    const INFO: &'static SetupInfo;
    /// Every parameter.
    fn params() -> &'static [ParamSpec<Self::Params>] {
        <Self::Params as crate::params::Table>::table()
    }
    /// The applied input, with the range the plant accepts.
    const INPUT: &'static InputSpec;
    /// Outputs after each step, in order (the measurements first).
    fn outputs() -> Vec<PlantOutput<Self>>;
    fn validate(p: &Self::Params) -> Result<(), crate::params::Invalid>;
    /// The plant at its initial state at `t0`.
    fn start(p: &Self::Params, t0: f64) -> Self;
    fn parameters(&self) -> &Self::Params;
    /// Integrates from `t` over `dt` with the input `u` held; on error the state is unchanged.
    fn advance(&mut self, t: f64, dt: f64, u: f64) -> Result<(), String>;
    /// The disturbance acting now, in the controller's units of d (for checking the estimate).
    fn true_disturbance(&self) -> f64;
    /// A note for the debug log about the last step (e.g. that it left the safe set).
    fn after_step(&self) -> Option<String>;
    /// The dynamic state as numbers.
    fn save(&self, out: &mut Vec<f64>);
    /// Restores what `save` wrote, for a plant built from the same parameters.
    fn load(&mut self, data: &[f64]) -> Result<(), String>;
}
