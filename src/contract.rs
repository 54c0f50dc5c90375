//! The plant contract: what a plant states, and the controller front end the core builds from it.
//!
//! A plant implements [`Plant`]: its FMU identity, output units, parameter table (its own rows
//! and the shared groups of [`crate::params!`]), measured inputs, model (1), observer gain (8) and
//! disturbance model. [`Dobscc`] turns it into a [`ControllerSetup`] (validation, building,
//! tuning, state saving) that every front end reads: the FMUs, the CLI, the C API, the sweeps.
//! The test plant that goes with it is [`crate::simulated::SimulatedPlant`].

use core::marker::PhantomData;

use nalgebra::{Complex, SVector};

use crate::controller::{
    ConfigError, Controller, ControllerSnapshot, Mode, Pending, StepError, StepOutput,
};
use crate::model::{ControlAffine, ObserverGain};
use crate::observer::{Exosystem, injection_poles};
use crate::params::{HasUnits, InputSpec, Invalid, ParamStruct, Refusal, Table, check_all};
use crate::qp::QpSolver;
use crate::setup::{ControllerSetup, OutputUnits, SampledController, SetupInfo};
use crate::tuning::{DisturbanceModel, HasTuning};

/// What a controlled plant states; everything else comes from the core.
pub trait Plant<const N: usize>: Sized + 'static {
    /// Model name (the FMU's), description and default experiment.
    const INFO: SetupInfo;
    /// Every parameter, written with [`crate::params!`] (the shared groups included; the
    /// macro also gives the struct its table).
    type Params: HasTuning + Table + ParamStruct;
    type Model: ControlAffine<N, Exo = f64, Region: Send>
        + Clone
        + core::fmt::Debug
        + Send
        + 'static;
    type Gain: ObserverGain<N, 2> + Clone + core::fmt::Debug + Send + 'static;

    /// The measurements of one sample, in order, with their physical ranges.
    const INPUTS: &'static [InputSpec];
    /// The state x and the exogenous signal w from the measurements. The default: the first N
    /// measurements are the state, in order, and there is no exogenous signal (w = 0).
    fn split(measured: &[f64]) -> (SVector<f64, N>, f64) {
        (
            SVector::from_fn(|i, _| measured.get(i).copied().unwrap_or(f64::NAN)),
            0.0,
        )
    }
    /// Whether the measurements announce a new exogenous source at this sample (for the ACC,
    /// its `lead_changed` input). The default announces none (the model may still detect one,
    /// [`crate::model::ControlAffine::exo_changed`]).
    fn announced_change(_measured: &[f64]) -> bool {
        false
    }
    fn model(p: &Self::Params) -> Self::Model;
    fn gain(p: &Self::Params) -> Self::Gain;
    /// The observer's injection L = s(x) g2(x), constant by Lemma 1; its poles are those of
    /// A - L C. The default evaluates it at the inputs' start values.
    fn injection(p: &Self::Params) -> SVector<f64, 2> {
        let starts: Vec<f64> = Self::INPUTS.iter().map(|i| i.start).collect();
        let (x, _) = Self::split(&starts);
        Self::gain(p).s(&x) * Self::model(p).g2(&x)
    }
    fn disturbance_model(_p: &Self::Params) -> DisturbanceModel {
        DisturbanceModel::Harmonic
    }
    /// The plant's dead time in samples (see [`crate::controller::ControllerConfig::delay_steps`]).
    fn delay_steps(_p: &Self::Params) -> usize {
        0
    }
    /// The plant's own conditions between parameters (the ranges and the shared conditions are
    /// checked before).
    fn check(_p: &Self::Params) -> Result<(), Refusal> {
        Ok(())
    }
    /// Legal configurations worth a log message, beyond the shared ones.
    fn warnings(_p: &Self::Params) -> Vec<String> {
        Vec::new()
    }
    /// Whether the class can be certified at the period T_s (mode 2): the plant runs the
    /// manoeuvres that define its class with the built controller `c` on its own model, and
    /// names the parameter to change when one loses its certificate. Run once per parameter
    /// set when a controller is built ([`ControllerSetup::build`]); the default runs none.
    fn period_check(_p: &Self::Params, _c: &DobsccController<Self, N>) -> Result<(), Refusal> {
        Ok(())
    }
}

/// The verdicts of [`Plant::period_check`] by model name and parameter values: an FMU that is
/// reset or re-instantiated with the same parameters does not run the manoeuvres again.
static PERIOD_CHECKS: std::sync::Mutex<Vec<PeriodVerdict>> = std::sync::Mutex::new(Vec::new());

/// Model name, parameter values (bits), verdict.
type PeriodVerdict = (&'static str, Vec<u64>, Result<(), Refusal>);

/// Verdicts kept at most (the oldest goes first).
const PERIOD_CHECKS_KEPT: usize = 64;

fn period_check_cached<T: Plant<N>, const N: usize>(
    p: &T::Params,
    c: &DobsccController<T, N>,
) -> Result<(), Refusal> {
    let key: Vec<u64> = T::Params::table()
        .iter()
        .map(|row| (row.get)(p).to_bits())
        .collect();
    let name = T::INFO.name;
    // A poisoned lock only means another thread panicked while holding it; the list is
    // still a list of finished verdicts.
    let lookup = |list: &Vec<PeriodVerdict>| {
        list.iter()
            .find(|(n, k, _)| *n == name && *k == key)
            .map(|(_, _, v)| v.clone())
    };
    if let Some(v) = lookup(&PERIOD_CHECKS.lock().unwrap_or_else(|e| e.into_inner())) {
        return v;
    }
    let verdict = hold_bounds_check::<T, N>(p).and_then(|()| T::period_check(p, c));
    let mut list = PERIOD_CHECKS.lock().unwrap_or_else(|e| e.into_inner());
    if list.len() >= PERIOD_CHECKS_KEPT {
        drop(list.remove(0));
    }
    list.push((name, key, verdict.clone()));
    verdict
}

/// Every hold of T_s (a master's rounding included) from the model's declared operating region
/// has finite bounds, or T_s is refused with the longest period that has.
fn hold_bounds_check<T: Plant<N>, const N: usize>(p: &T::Params) -> Result<(), Refusal> {
    let tuning = p.tuning();
    let hold = tuning.t_s * (1.0 + crate::controller::HOLD_TOLERANCE);
    let starts: Vec<f64> = T::INPUTS.iter().map(|i| i.start).collect();
    let (x0, w0) = T::split(&starts);
    T::model(p)
        .hold_bounds_close(hold, (tuning.d_max, tuning.dd_max), (&x0, &w0))
        .map_err(|longest| {
            Refusal::new(
                &crate::params::shared::T_S,
                format!(
                    "a hold of T_s = {} s from the model's declared operating region (without one, from the measurements' start values) has no finite bound (the set it can reach does not close under the whole input set and the declared disturbance); the longest period whose holds close is {longest} s: lower T_s to at most that",
                    tuning.t_s
                ),
            )
        })
}

/// The controller of plant `T` with `N` states, for every front end.
pub struct Dobscc<T, const N: usize>(PhantomData<fn() -> T>);

type Model<T, const N: usize> = <T as Plant<N>>::Model;
type Gain<T, const N: usize> = <T as Plant<N>>::Gain;

/// The harmonic exosystem (31) of `p` and the continuous poles of its observer error, those
/// of A - L C with L = s g2 (9).
fn harmonic_observer<T: Plant<N>, const N: usize>(
    p: &T::Params,
) -> (Exosystem<2>, [Complex<f64>; 2]) {
    let exo = Exosystem::harmonic(p.tuning().omega);
    let poles = injection_poles(&exo, &T::injection(p));
    (exo, poles)
}

impl<T: Plant<N>, const N: usize> Dobscc<T, N> {
    /// The controller of `p` over another model of the same plant, with the harmonic
    /// disturbance model (e.g. `Derived(equations)` in place of hand-written bounds): the gain,
    /// observer and tuning of the registered controller.
    pub fn harmonic_over<M: ControlAffine<N>>(
        p: &T::Params,
        model: M,
    ) -> Result<Controller<M, T::Gain, N, 2, 2>, ConfigError> {
        Self::validate(p)?;
        let (exo, poles) = harmonic_observer::<T, N>(p);
        let config = p.tuning().config(DisturbanceModel::Harmonic);
        Controller::new(model, T::gain(p), exo, poles, config)
    }
}

/// The sampled controller of plant `T` under either disturbance model (a run-time choice of
/// the exosystem's dimension).
// One value per controller instance, stepped in place: the variants differ by a 3x3 block.
#[allow(clippy::large_enum_variant)]
pub enum DobsccController<T: Plant<N>, const N: usize> {
    Harmonic(Controller<Model<T, N>, Gain<T, N>, N, 2, 2>),
    BiasHarmonic(Controller<Model<T, N>, Gain<T, N>, N, 2, 3>),
    BoundedRate(Controller<Model<T, N>, Gain<T, N>, N, 2, 1>),
}

impl<T: Plant<N>, const N: usize> Clone for DobsccController<T, N> {
    fn clone(&self) -> Self {
        match self {
            Self::Harmonic(c) => Self::Harmonic(c.clone()),
            Self::BiasHarmonic(c) => Self::BiasHarmonic(c.clone()),
            Self::BoundedRate(c) => Self::BoundedRate(c.clone()),
        }
    }
}

impl<T: Plant<N>, const N: usize> core::fmt::Debug for DobsccController<T, N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Harmonic(c) => c.fmt(f),
            Self::BiasHarmonic(c) => c.fmt(f),
            Self::BoundedRate(c) => c.fmt(f),
        }
    }
}

/// What [`DobsccController::evaluate`] leaves to commit.
#[derive(Clone, Debug, PartialEq)]
pub enum DobsccPending<const N: usize> {
    Harmonic(Pending<N, 2, f64>),
    BiasHarmonic(Pending<N, 3, f64>),
    BoundedRate(Pending<N, 1, f64>),
}

/// `$e` for whichever variant `$self` is, with the controller bound to `$c`.
macro_rules! either {
    ($self:expr, $c:ident => $e:expr) => {
        match $self {
            DobsccController::Harmonic($c) => $e,
            DobsccController::BiasHarmonic($c) => $e,
            DobsccController::BoundedRate($c) => $e,
        }
    };
}

impl<T: Plant<N>, const N: usize> DobsccController<T, N> {
    /// Builds the controller of validated parameters: observer poles from the injection, the
    /// exosystem of the disturbance model, the shared tuning.
    pub fn new(p: &T::Params) -> Result<Self, ConfigError> {
        let tuning = p.tuning();
        let (model, gain) = (T::model(p), T::gain(p));
        let (exo, poles) = harmonic_observer::<T, N>(p);
        // The bias, or a bounded-rate disturbance, decays at the rate of the harmonic's slowest
        // pole.
        let rate = -poles[0].re.max(poles[1].re);
        let delay_steps = T::delay_steps(p);
        fn config<const Q: usize>(
            tuning: &crate::tuning::DobsccTuning,
            d: DisturbanceModel,
            delay_steps: usize,
        ) -> crate::controller::ControllerConfig<Q> {
            crate::controller::ControllerConfig {
                delay_steps,
                ..tuning.config(d)
            }
        }
        match T::disturbance_model(p) {
            d @ DisturbanceModel::Harmonic => {
                Controller::new(model, gain, exo, poles, config(&tuning, d, delay_steps))
                    .map(Self::Harmonic)
            }
            d @ DisturbanceModel::BiasHarmonic { .. } => Controller::new(
                model,
                gain,
                Exosystem::bias_harmonic(tuning.omega),
                [poles[0], poles[1], Complex::new(-rate, 0.0)],
                config(&tuning, d, delay_steps),
            )
            .map(Self::BiasHarmonic),
            d @ DisturbanceModel::BoundedRate => Controller::new(
                model,
                gain,
                Exosystem::constant(),
                [Complex::new(-rate, 0.0)],
                config(&tuning, d, delay_steps),
            )
            .map(Self::BoundedRate),
        }
    }

    /// The sample at `t` from the state and the exogenous signal with a QP solver, not yet
    /// committed.
    #[inline]
    pub fn evaluate_state_with(
        &self,
        solver: &mut impl QpSolver,
        t: f64,
        x: &SVector<f64, N>,
        w: f64,
    ) -> Result<(StepOutput, DobsccPending<N>), StepError> {
        self.evaluate_announced(solver, t, x, w, false)
    }

    /// [`Self::evaluate_state_with`] where the caller may announce a new exogenous source (a
    /// new lead) at this sample.
    #[inline]
    pub fn evaluate_announced(
        &self,
        solver: &mut impl QpSolver,
        t: f64,
        x: &SVector<f64, N>,
        w: f64,
        changed: bool,
    ) -> Result<(StepOutput, DobsccPending<N>), StepError> {
        match self {
            Self::Harmonic(c) => c
                .evaluate_announced(solver, t, x, &w, changed)
                .map(|(o, p)| (o, DobsccPending::Harmonic(p))),
            Self::BiasHarmonic(c) => c
                .evaluate_announced(solver, t, x, &w, changed)
                .map(|(o, p)| (o, DobsccPending::BiasHarmonic(p))),
            Self::BoundedRate(c) => c
                .evaluate_announced(solver, t, x, &w, changed)
                .map(|(o, p)| (o, DobsccPending::BoundedRate(p))),
        }
    }

    pub fn model(&self) -> &T::Model {
        either!(self, c => &c.model)
    }

    pub fn commit(&mut self, pending: DobsccPending<N>) {
        match (self, pending) {
            (Self::Harmonic(c), DobsccPending::Harmonic(p)) => c.commit(p),
            (Self::BiasHarmonic(c), DobsccPending::BiasHarmonic(p)) => c.commit(p),
            (Self::BoundedRate(c), DobsccPending::BoundedRate(p)) => c.commit(p),
            _ => {}
        }
    }
    /// The input applied over the next hold when no new sample is taken.
    pub fn applied_next(&self) -> f64 {
        either!(self, c => c.applied_next())
    }
    pub fn certified(&self) -> bool {
        either!(self, c => c.certified())
    }
    pub fn reset(&mut self) {
        either!(self, c => c.reset())
    }
    /// The dynamic state as numbers (for FMU state serialization).
    pub fn save(&self, out: &mut Vec<f64>) {
        either!(self, c => c.snapshot().encode(out))
    }
    /// Restores what [`Self::save`] wrote; every number is checked.
    pub fn load(&mut self, data: &[f64]) -> Result<(), String> {
        either!(self, c => {
            let s = ControllerSnapshot::decode(data)?;
            c.restore(&s).map_err(|e| e.to_string())
        })
    }

    /// Applies the tunable rows: the model is rebuilt from the parameters (a tunable row may
    /// only enter V, u_ref or the QP) and the shared QP weights are set; the observer and its
    /// history stay.
    pub fn tune(&mut self, p: &T::Params) {
        let tuning = p.tuning();
        either!(self, c => {
            c.model = T::model(p);
            tuning.tune(&mut c.config);
        })
    }
}

impl<T: Plant<N>, const N: usize> SampledController for DobsccController<T, N> {
    type Pending = DobsccPending<N>;

    fn evaluate(&self, t: f64, measured: &[f64]) -> Result<(StepOutput, Self::Pending), StepError> {
        let (x, w) = T::split(measured);
        let changed = T::announced_change(measured);
        self.evaluate_announced(&mut crate::qp::exact::ExactSolver, t, &x, w, changed)
    }
    fn commit(&mut self, pending: Self::Pending) {
        DobsccController::commit(self, pending)
    }
    fn applied_next(&self) -> f64 {
        DobsccController::applied_next(self)
    }
    fn certified(&self) -> bool {
        DobsccController::certified(self)
    }
    fn violation_text(&self, v: &crate::controller::Violations) -> String {
        let m = self.model();
        [
            (v.exo_rate, m.exo_class_text()),
            (v.input_response, m.input_response_text()),
            (v.innovation, m.disturbance_class_text()),
            (
                v.hold_unbounded,
                "the model has no finite bound on h' over a hold from this state (the set a hold can reach does not close: declare the model's operating region, or lower T_s); the safest input applied",
            ),
            (
                v.quadrature_unbounded,
                "the model's curvature bound over the last hold is not finite, so the observer's envelope no longer bounds its error (re-seeded from the class once the holds close again)",
            ),
        ]
        .iter()
        .filter(|(on, _)| *on)
        .map(|(_, text)| *text)
        .collect::<Vec<_>>()
        .join("; ")
    }
    fn input_bounds(&self) -> (f64, f64) {
        self.model().input_bounds()
    }
    fn reset(&mut self) {
        DobsccController::reset(self)
    }
    fn save(&self, out: &mut Vec<f64>) {
        DobsccController::save(self, out)
    }
    fn load(&mut self, data: &[f64]) -> Result<(), String> {
        DobsccController::load(self, data)
    }
}

impl<T: Plant<N>, const N: usize> ControllerSetup for Dobscc<T, N> {
    type Params = T::Params;
    type Controller = DobsccController<T, N>;

    fn info() -> &'static SetupInfo {
        &T::INFO
    }
    fn inputs() -> &'static [InputSpec] {
        T::INPUTS
    }
    fn units() -> &'static OutputUnits {
        &T::Params::UNITS
    }
    /// The ranges of every row, the shared conditions, then the plant's own.
    fn validate(p: &T::Params) -> Result<(), Invalid> {
        check_all(T::Params::table(), p)?;
        p.tuning()
            .check(&T::Params::UNITS, T::disturbance_model(p))?;
        Ok(T::check(p)?)
    }
    fn warnings(p: &T::Params) -> Vec<String> {
        let mut out = p.tuning().warnings(&T::Params::UNITS);
        out.extend(T::warnings(p));
        out
    }
    /// Validated, built, and (mode 2) its period checked against the plant's class.
    fn build(p: &T::Params) -> Result<Self::Controller, ConfigError> {
        Self::validate(p)?;
        let c = DobsccController::new(p)?;
        if p.tuning().mode() == Mode::DobsccSampled {
            period_check_cached::<T, N>(p, &c).map_err(Invalid::from)?;
        }
        Ok(c)
    }
    fn tune(c: &mut Self::Controller, p: &T::Params) {
        c.tune(p)
    }
    fn mode(p: &T::Params) -> Mode {
        p.tuning().mode()
    }
    fn period(p: &T::Params) -> f64 {
        p.tuning().t_s
    }
}
