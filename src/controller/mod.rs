//! The three controllers behind one interface: SCC (the nominal CBF-CLF QP), DOBSCC with the
//! continuous constraint (13)/(17), and sampled-data DOBSCC (21)/(29), each applying the composite
//! input (10) `u = u_bar + k_d d_hat` held over one period (18).

pub mod margin;

use nalgebra::{Complex, SVector};

use crate::interval::Interval;
use crate::model::{ControlAffine, DecidedHold, LieDerivatives, ObserverGain};
use crate::observer::{
    DisturbanceObserver, ErrorEnvelope, Exosystem, MAX_BLOCKS, ObserverDesign, ObserverError,
    RateForecast,
};
use crate::qp::exact::ExactSolver;
use crate::qp::{CbfClfQp, QpSolver, QpStatus};
use margin::{BOUNDARY_TOL, BoundaryHint, HoldCertificate, Search, feasible_input_screened};

/// Which controller runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Traditional safety-critical control: nominal QP, no observer, no compensation.
    Scc = 0,
    /// DOBSCC with the continuous CBF constraint (13) in (17), the paper's constants as published.
    DobsccContinuous = 1,
    /// Sampled-data DOBSCC: constraint (21) certified over the whole hold ([`margin`]), discrete
    /// CLF of (29) (the default).
    DobsccSampled = 2,
}

impl Mode {
    pub fn from_index(i: i64) -> Option<Self> {
        match i {
            0 => Some(Self::Scc),
            1 => Some(Self::DobsccContinuous),
            2 => Some(Self::DobsccSampled),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Self::Scc => "scc",
            Self::DobsccContinuous => "dobscc",
            Self::DobsccSampled => "dobscc-sampled",
        }
    }
}

/// The rates and weights of the CBF (13), the CLF and the QP (17), and Theorem 1's observer
/// rate: every plant's shared tuning rows, checked here once.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rates {
    /// CBF rate beta_c (13).
    pub beta_c: f64,
    /// CLF rate sigma (17); mode 2 uses sigma_d = 1 - exp(-sigma T).
    pub sigma: f64,
    /// Observer decay rate beta_e (Lemma 1).
    pub beta_e: f64,
    /// Weight beta of h_e = h - beta V_e (12).
    pub beta: f64,
    /// Slack penalty mu (17).
    pub mu: f64,
    /// Input weight H (17).
    pub h_weight: f64,
}

impl Rates {
    /// Each finite and > 0, and Theorem 1's `2 beta_e > beta_c`; the error names the row.
    pub fn check(&self) -> Result<(), crate::params::Refusal> {
        use crate::params::{Refusal, shared};
        let positive = [
            (&shared::BETA_C, self.beta_c),
            (&shared::SIGMA, self.sigma),
            (&shared::BETA_E, self.beta_e),
            (&shared::BETA, self.beta),
            (&shared::MU, self.mu),
            (&shared::H, self.h_weight),
        ];
        for (row, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(Refusal::new(
                    row,
                    format!("{} = {value} must be finite and > 0", row.name),
                ));
            }
        }
        if !(2.0 * self.beta_e > self.beta_c) {
            return Err(Refusal::new(
                &shared::BETA_C,
                format!(
                    "Theorem 1 needs 2 beta_e > beta_c > 0 (beta_e = {}, beta_c = {})",
                    self.beta_e, self.beta_c
                ),
            ));
        }
        Ok(())
    }
}

/// Tuning of the controller (Section III-IV).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerConfig<const Q: usize> {
    pub mode: Mode,
    /// Sampling period T (s).
    pub period: f64,
    /// Samples between computing an input and its application (0: applied at once, as in (18);
    /// 1: a master that reads outputs after the step applies it one period late). The margin
    /// then covers `(1 + latency_steps) T` and the observer uses the input actually applied.
    pub latency_steps: usize,
    /// The plant's dead time in samples: a command reaches the plant's actuator this many
    /// periods after the controller outputs it. The certificate's window starts that much
    /// later, after the commands in flight; the output u is not delayed (the plant delays it).
    pub delay_steps: usize,
    /// The disturbance is only known to move at most at dd_max (class 2, bounded rate), not
    /// to follow the exosystem (7): the envelope grows by what it may have moved in each hold.
    pub bounded_rate: bool,
    /// The rates and weights of the CBF, the CLF and the QP.
    pub rates: Rates,
    /// Declared bound on the whole disturbance, |d| <= d_max (bias and harmonic together).
    pub d_max: f64,
    /// Declared rate bound |d'| <= dd_max (the disturbance moving under the held compensation).
    pub dd_max: f64,
    /// Declared bound on each block of the initial estimation error |W_b (xi(0) - xi_hat(0))_b|.
    /// It must cover the class: `xi_err0[b] >= class_radii[b] + |W_b xi_hat0_b|`.
    pub xi_err0: [f64; MAX_BLOCKS],
    /// The declared class of the disturbance per block, |W_b xi_b| <= class_radii[b] (for the
    /// bias plus harmonic: the bias bound and the amplitude bound).
    pub class_radii: [f64; MAX_BLOCKS],
    /// Observer initial estimate xi_hat(0).
    pub xi_hat0: SVector<f64, Q>,
}

/// Why a controller was not built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// A parameter outside its row or a combination the method does not cover (names the
    /// parameter to change).
    #[error(transparent)]
    Parameters(#[from] crate::params::Invalid),
    /// A configuration the controller cannot be built from (the message names what).
    #[error("{0}")]
    Invalid(String),
    #[error(transparent)]
    Observer(#[from] ObserverError),
}

/// Why a sample was refused (it is not committed).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StepError {
    #[error("measured state or exogenous input is NaN or infinite")]
    NonFiniteInput,
    /// A result was NaN or infinite (the sample is not committed).
    #[error(
        "the sample produced a non-finite {0}; measurements or parameters are beyond the model's numeric range"
    )]
    NonFiniteOutput(&'static str),
    #[error("sample time {now} does not advance past the previous sample {previous}")]
    TimeNotIncreasing { previous: f64, now: f64 },
    #[error(transparent)]
    Observer(#[from] ObserverError),
    /// A plant with a dead time is sampled at T_s exactly (its commands in flight are counted
    /// in samples).
    #[error(
        "a step of {dt} s with a dead time: the controller covers commands in flight of whole samples and must be stepped at T_s = {period} s exactly"
    )]
    DelayNeedsPeriod { dt: f64, period: f64 },
    /// The model's equations left a function's domain (e.g. the square root of a negative
    /// level over the hold): the model does not describe the plant there.
    #[error("{0}")]
    Model(String),
}

/// A sample's outputs and what committing it changes, or why it was refused.
pub type Evaluated<const N: usize, const Q: usize, W> =
    Result<(StepOutput, Pending<N, Q, W>), StepError>;

/// What the observer step of a sample gives.
struct ObserverStep<const Q: usize> {
    xi_hat: SVector<f64, Q>,
    envelope: ErrorEnvelope<Q>,
    new_design: Option<ObserverDesign<Q>>,
    violations: Violations,
}

/// What the observer knows of the disturbance at a sample: `|d - d_hat| <= e_bound`, and what
/// its exosystem forecasts of d' (`None`: only the class's `|d'| <= dd_max`).
#[derive(Clone, Copy, Debug)]
pub struct Estimate<'a, const Q: usize> {
    pub d_hat: f64,
    pub e_bound: f64,
    pub rate: Option<RateForecast<'a, Q>>,
}

impl<const Q: usize> Estimate<'_, Q> {
    /// An estimate without a forecast of d'.
    pub fn bounded(d_hat: f64, e_bound: f64) -> Self {
        Self {
            d_hat,
            e_bound,
            rate: None,
        }
    }
}

/// A sample's QP solution with its certificate, before the class checks.
struct SampleResult {
    sol: crate::qp::QpSolution,
    held: Certified,
    h_c: f64,
    e_bound: f64,
}

/// What the certificate (or no certificate) of a sample gives.
struct Certified {
    phi: f64,
    psi: f64,
    /// The certified window of this sample (when its input is certified).
    window: Option<CertifiedWindow>,
    /// Which set the chosen input certifies (before the class checks).
    set: CertifiedSet,
    /// The applied input when the fallback overrides u_bar + k_d d_hat.
    fallback_command: Option<f64>,
    hint: Option<BoundaryHint>,
    /// Mode 2: the lower bound on h from the sample over the commands already decided to the
    /// start of this sample's window (h_cert).
    h_window: f64,
}

/// What a certified sample guarantees over its window: `h(t) >= h_start exp(-beta_c (t -
/// start))` for t in `[start, start + len]`. The next sample's window starts inside it when
/// commands are in flight (latency, dead time), so that sample may start from this bound
/// instead of sweeping its own measurement over the commands in flight (which would charge the
/// worst case of the lead and the disturbance over the whole dead time again).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CertifiedWindow {
    pub start: f64,
    pub len: f64,
    pub h_start: f64,
    /// The barrier it bounds: h ([`CertifiedSet::Barrier`]) or h_c (a bound on h_c says
    /// nothing of h; one on h bounds h_c too, h <= h_c).
    pub set: CertifiedSet,
}

impl CertifiedWindow {
    /// The guaranteed lower bound on h at `t`, if t is inside the window.
    fn bound_at(&self, t: f64, beta_c: f64) -> Option<f64> {
        let tol = 1e-9 * (1.0 + t.abs());
        (self.start - tol <= t && t <= self.start + self.len + tol && self.h_start >= 0.0).then(
            || {
                let decay = (-beta_c * (t - self.start).max(0.0)).exp() * (1.0 - 1e-12);
                crate::interval::mul_down(self.h_start, decay)
            },
        )
    }
}

/// Every real output of a sample (those of [`crate::setup::OUTPUTS`]) and the observer state
/// must be finite: a sample that is not is not committed.
#[inline]
fn check_outputs<const Q: usize>(
    out: &StepOutput,
    xi_hat: &SVector<f64, Q>,
) -> Result<(), StepError> {
    for o in crate::setup::OUTPUTS.iter().filter(|o| !o.is_integer()) {
        if !(o.get)(out).is_finite() {
            return Err(StepError::NonFiniteOutput(o.name));
        }
    }
    if xi_hat.iter().any(|v| !v.is_finite()) {
        return Err(StepError::NonFiniteOutput("observer state"));
    }
    Ok(())
}

/// Relative tolerance on a communication step: holds up to `T_s (1 + HOLD_TOLERANCE)` are
/// accepted (a master's `t_{k+1} - t_k` rounds) and the certificate covers exactly that long.
pub const HOLD_TOLERANCE: f64 = 1e-6;

/// Largest supported `latency_steps`.
pub const MAX_LATENCY: usize = 4;
/// Largest supported `delay_steps`.
pub const MAX_DELAY_STEPS: usize = 64;
const RING: usize = MAX_LATENCY + MAX_DELAY_STEPS + 1;

/// Everything one sample computes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepOutput {
    /// Input applied from this sample to the next: the command of `latency_steps` samples ago
    /// (this sample's command when the latency is 0).
    pub u: f64,
    /// This sample's composite input (10), u_bar + k_d d_hat.
    pub u_command: f64,
    pub u_bar: f64,
    pub d_hat: f64,
    pub h: f64,
    /// Mode 2: a lower bound on the barrier the certificate keeps (h rounded down, or a tighter
    /// set of the model's, e.g. one that accounts for an actuator's force in flight) from the
    /// sample to the start of its command's window, over the commands in flight: the sample is
    /// in the certified set when it is >= 0. h otherwise.
    pub h_cert: f64,
    /// h_e = h - beta e_bar^2 / 2 with the decaying certified error bound e_bar (mode 1, 2); h for SCC.
    pub h_e: f64,
    pub clf: f64,
    pub delta: f64,
    /// Mode 2: what the hold certificate subtracts from the continuous constraint at the chosen
    /// input, `Lf h + Lg1 h u_bar + beta_c h - psi(u_bar)` (the effective phi of (21)); 0 otherwise.
    pub phi: f64,
    /// Mode 2: psi(u_bar), the certified lower bound on h' + beta_c h over the hold (>= 0 when
    /// solved); 0 otherwise.
    pub psi: f64,
    /// Certified bound on |d_k - d_hat_k| (online envelope).
    pub e_bound: f64,
    pub qp_status: QpStatus,
    pub cbf_active: bool,
    /// Whether the run is covered by the safety argument up to and including this sample (see
    /// [`Controller::certified`]).
    pub certified: bool,
    /// Something the last hold measured is outside the declared class (any of `violations`).
    pub class_violation: bool,
    /// What the last hold measured outside the class, each named.
    pub violations: Violations,
    /// Mode 2: which set this sample certifies over its hold: the barrier h, the collision
    /// barrier h_c (h < 0 here: a cut-in, a bad start), or none.
    pub certified_set: CertifiedSet,
    /// The collision barrier h_c at the sample (h where the model has none): h <= h_c.
    pub h_c: f64,
    /// Time since the exogenous source last changed (a new lead), or since the first sample.
    pub since_exo_change: f64,
    pub lie: LieDerivatives,
}

/// Which set a sample certifies over its hold.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CertifiedSet {
    /// Nothing: the response is not certified (h_c < 0, the class left, or no input found).
    #[default]
    None = 0,
    /// The collision barrier: h_c >= 0 until the next sample, h < 0 being restored.
    Collision = 1,
    /// The barrier h the user asked for: h >= 0 until the next sample.
    Barrier = 2,
}

impl CertifiedSet {
    pub fn from_index(i: f64) -> Option<Self> {
        [Self::None, Self::Collision, Self::Barrier]
            .into_iter()
            .find(|s| *s as u8 as f64 == i)
    }
}

/// What the last hold measured outside the declared class.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Violations {
    /// The exogenous signal moved faster than its rate bound with no change of its source
    /// (for the ACC: the lead braked or accelerated harder than a_lead_max).
    pub exo_rate: bool,
    /// The plant's response to the applied input is outside its class (for the powertrain: the
    /// force moved faster or slower than the lag interval allows).
    pub input_response: bool,
    /// The measured disturbance integral is inconsistent with the certified envelope (the
    /// disturbance, its rate or a lumped parameter error outside the class).
    pub innovation: bool,
    /// The exogenous source changed at this sample (announced, or detected from a jump):
    /// not a violation, its checks restart here.
    pub exo_changed: bool,
    /// Mode 2: the model has no finite bound on h' over a hold from this state (the set a
    /// hold can reach does not close): nothing is certified, the fallback is applied.
    pub hold_unbounded: bool,
    /// The model's curvature bound over the last hold was not finite: the observer's
    /// envelope no longer bounds its error (it is re-seeded from the class later).
    pub quadrature_unbounded: bool,
}

impl Violations {
    pub fn any(&self) -> bool {
        self.exo_rate
            || self.input_response
            || self.innovation
            || self.hold_unbounded
            || self.quadrature_unbounded
    }
    /// The observer's envelope may no longer bound the error.
    fn envelope(&self) -> bool {
        self.input_response || self.innovation || self.quadrature_unbounded
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Sample<const N: usize, W> {
    t: f64,
    x: SVector<f64, N>,
    w: W,
    /// Input applied over the hold that starts at this sample.
    u: f64,
}

/// The state a sample leaves behind; applied by [`Controller::commit`].
#[derive(Clone, Debug, PartialEq)]
pub struct Pending<const N: usize, const Q: usize, W> {
    sample: Sample<N, W>,
    xi_hat: SVector<f64, Q>,
    envelope: ErrorEnvelope<Q>,
    new_design: Option<ObserverDesign<Q>>,
    command: f64,
    certified: bool,
    hint: Option<BoundaryHint>,
    window: Option<CertifiedWindow>,
    trust: Trust,
}

/// What the certification of the next sample rests on besides its own certificate: whether
/// the observer's envelope still bounds the error, how long the innovations have been
/// consistent since it last may not have, the set kept, and when the exogenous source last
/// changed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trust {
    /// The envelope bounds the estimation error (false from a violation of the disturbance
    /// class or of the input response until the envelope is re-seeded).
    pub envelope_valid: bool,
    /// Consecutive holds with consistent innovations (since the last envelope violation).
    pub consistent_holds: usize,
    /// Time of the last change of the exogenous source (the first sample's time at first).
    pub exo_since: f64,
    /// The set the controller keeps at any cost (the one certified last, the same lead).
    pub keeping: CertifiedSet,
}

impl Trust {
    const FRESH: Self = Self {
        envelope_valid: true,
        consistent_holds: 0,
        exo_since: f64::NAN,
        keeping: CertifiedSet::None,
    };
}

/// Consistent innovations over this long (s) before an envelope that was violated is re-seeded
/// from the class (a disturbance still outside the class is seen first in most cases; the claim
/// from then on rests on the class holding from the re-seed on).
pub const RESEED_AFTER: f64 = 0.5;

/// A DOBSCC controller for model `M` with observer gain `G`.
#[derive(Clone, Debug)]
pub struct Controller<M: ControlAffine<N>, G, const N: usize, const P: usize, const Q: usize> {
    pub model: M,
    pub gain: G,
    pub config: ControllerConfig<Q>,
    observer: DisturbanceObserver<Q>,
    envelope: ErrorEnvelope<Q>,
    last: Option<Sample<N, M::Exo>>,
    /// Commands of the last samples (ring indexed by sample count) and how many were committed.
    commands: [f64; RING],
    count: usize,
    certified: bool,
    /// Where the last certificate search found its boundary (the next one starts there).
    hint: Option<BoundaryHint>,
    /// The last sample's certified window.
    window: Option<CertifiedWindow>,
    trust: Trust,
}

impl<M, G, const N: usize, const P: usize, const Q: usize> Controller<M, G, N, P, Q>
where
    M: ControlAffine<N>,
    G: ObserverGain<N, P>,
{
    /// Validates the configuration and designs the observer for the continuous error poles
    /// `poles` (those of (9) for the paper's harmonic), placed at `exp(pole T)` per hold.
    pub fn new(
        model: M,
        gain: G,
        exo: Exosystem<Q>,
        poles: [Complex<f64>; Q],
        config: ControllerConfig<Q>,
    ) -> Result<Self, ConfigError> {
        let c = &config;
        let bad = |s: String| Err(ConfigError::Invalid(s));
        use crate::params::shared;
        if !(c.period.is_finite() && c.period > 0.0) {
            return bad(format!(
                "{} = {} must be finite and > 0",
                shared::T_S.name,
                c.period
            ));
        }
        c.rates.check().map_err(crate::params::Invalid::from)?;
        for (row, value) in [(&shared::D_MAX, c.d_max), (&shared::DD_MAX, c.dd_max)] {
            if !(value.is_finite() && value >= 0.0) {
                return bad(format!("{} = {value} must be finite and >= 0", row.name));
            }
        }
        if c.latency_steps > MAX_LATENCY {
            return bad(format!(
                "latency_steps = {} must be <= {MAX_LATENCY}",
                c.latency_steps
            ));
        }
        if c.delay_steps > MAX_DELAY_STEPS {
            return bad(format!(
                "the dead time is {} samples; at most {MAX_DELAY_STEPS} are supported (raise T_s)",
                c.delay_steps
            ));
        }
        if c.xi_hat0.iter().any(|v| !v.is_finite()) {
            return bad("observer initial estimate must be finite".into());
        }
        if c.xi_err0.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
            return bad("initial error bounds must be finite and >= 0".into());
        }
        if c.mode == Mode::DobsccSampled {
            // (Mode 1 keeps the paper's premise: the initial error bound is the user's.)
            // The envelope starts from |W_b (xi(0) - xi_hat(0))_b| <= xi_err0[b], which every
            // in-class xi(0) must meet: |W_b xi_b(0)| <= class_radii[b] plus the estimate's own.
            let w_hat = exo.weight * c.xi_hat0;
            for (b, &(start, len)) in exo.blocks.iter().enumerate() {
                let need = c.class_radii[b] + w_hat.rows(start, len).norm();
                if c.xi_err0[b] < need * (1.0 - 1e-12) {
                    return bad(format!(
                        "the initial error bound of disturbance block {b} is {} but an in-class disturbance can start {need} away from the initial estimate (its class bound {} plus the estimate's own size): raise the initial error bound (xi_err0_max) or start the estimate at 0",
                        c.xi_err0[b], c.class_radii[b]
                    ));
                }
            }
        }
        let observer = DisturbanceObserver::new(exo, poles, c.period, c.xi_hat0)?;
        Ok(Self {
            model,
            gain,
            config,
            observer,
            envelope: ErrorEnvelope::new(config.xi_err0),
            last: None,
            commands: [0.0; RING],
            count: 0,
            certified: true,
            hint: None,
            window: None,
            trust: Trust::FRESH,
        })
    }

    /// kappa of the nominal design (a figure of the transient under constant steps).
    pub fn envelope_kappa(&self) -> f64 {
        self.observer.design.kappa(&self.observer.exo)
    }

    /// The certified bound on |d - d_hat| at the last committed sample (at the first, the
    /// declared initial error).
    pub fn error_bound(&self) -> f64 {
        self.envelope.bound(&self.observer.exo)
    }

    /// Mode 2: h(x_0) >= 0, every sample so far had a certified input (no fallback) and every
    /// innovation was consistent with the declared class, so h >= 0 at every instant up to the
    /// next sample for any plant in the declared class. Mode 1: the
    /// paper's Theorem 1 precondition h_e(x_0, 0) > 0 with the certified error bound. Mode 0:
    /// never (SCC makes no claim under a disturbance). True before the first sample.
    pub fn certified(&self) -> bool {
        self.certified
    }

    /// Current estimate xi_hat.
    pub fn xi_hat(&self) -> SVector<f64, Q> {
        self.observer.xi_hat
    }

    /// Back to the state before the first sample.
    pub fn reset(&mut self) {
        self.observer.xi_hat = self.config.xi_hat0;
        self.envelope = ErrorEnvelope::new(self.config.xi_err0);
        self.last = None;
        self.commands = [0.0; RING];
        self.count = 0;
        self.certified = true;
        self.hint = None;
        self.window = None;
        self.trust = Trust::FRESH;
    }

    /// The input a sample with this command applies now: the command of `latency_steps`
    /// samples ago, the first command before that many exist.
    fn applied(&self, command: f64) -> f64 {
        let lat = self.config.latency_steps;
        if lat == 0 || self.count == 0 {
            command
        } else {
            self.commands[self.count.saturating_sub(lat) % RING]
        }
    }

    /// The command the plant applies over hold j: the controller's output of hold
    /// `j - delay_steps`, which is the command of sample `j - delay_steps - latency_steps` (the
    /// first command before that many exist); `None` before the first output reaches the
    /// plant (it holds its resting input).
    fn applied_over(&self, j: usize) -> Option<f64> {
        let c = &self.config;
        (j >= c.delay_steps)
            .then(|| self.commands[(j - c.delay_steps).saturating_sub(c.latency_steps) % RING])
    }

    /// What the plant applied over hold j (after the dead time): [`Self::applied_over`], or
    /// the model's resting input before the first command arrived (`None` when it has none).
    fn plant_input_over(&self, j: usize) -> Option<f64> {
        self.applied_over(j).or_else(|| {
            self.last
                .as_ref()
                .and_then(|last| self.model.resting_input(&last.x))
        })
    }

    /// The input applied over the next hold when no new sample is taken: the already decided
    /// command for it when `latency_steps >= 1`, else the last command held.
    pub fn applied_next(&self) -> f64 {
        let lat = self.config.latency_steps.max(1);
        if self.count == 0 {
            0.0
        } else {
            self.commands[self.count.saturating_sub(lat) % RING]
        }
    }

    /// Computes the sample at time `t` with measured state `x` and exogenous input `w`, without
    /// changing the controller. Calling it again with other measurements is allowed; [`commit`]
    /// makes one result the controller's history.
    ///
    /// [`commit`]: Controller::commit
    pub fn evaluate(&self, t: f64, x: &SVector<f64, N>, w: &M::Exo) -> Evaluated<N, Q, M::Exo>
    where
        M::Exo: ExoFinite,
    {
        self.evaluate_with(&mut ExactSolver, t, x, w)
    }

    /// [`Controller::evaluate`] with another QP solver: the observer step, the nominal QP of
    /// the mode, the certificate (mode 2) or the fallback, and the output checks.
    pub fn evaluate_with(
        &self,
        solver: &mut impl QpSolver,
        t: f64,
        x: &SVector<f64, N>,
        w: &M::Exo,
    ) -> Evaluated<N, Q, M::Exo>
    where
        M::Exo: ExoFinite,
    {
        self.evaluate_announced(solver, t, x, w, false)
    }

    /// [`Controller::evaluate_with`] where the caller may announce that the exogenous source
    /// changed at this sample (for the ACC, `lead_changed`: a cut-in, a cut-out, a new lead).
    pub fn evaluate_announced(
        &self,
        solver: &mut impl QpSolver,
        t: f64,
        x: &SVector<f64, N>,
        w: &M::Exo,
        exo_changed: bool,
    ) -> Evaluated<N, Q, M::Exo>
    where
        M::Exo: ExoFinite,
    {
        if !t.is_finite() || x.iter().any(|v| !v.is_finite()) || !w.is_finite() {
            return Err(StepError::NonFiniteInput);
        }
        // A domain error left by an earlier, failed evaluation is not this sample's.
        let _ = self.model.take_model_error();
        self.model.check_state(x, w).map_err(StepError::Model)?;
        let c = &self.config;
        let observed = self.observer_step(t, x, w, exo_changed)?;
        let mut violations = observed.violations;
        let mut trust = self.trust;
        if violations.exo_changed {
            trust.exo_since = t;
        }
        if violations.envelope() {
            trust.envelope_valid = false;
            trust.consistent_holds = 0;
        } else if self.count > 0 {
            trust.consistent_holds = trust.consistent_holds.saturating_add(1);
        }
        let d_hat = (self.observer.exo.c * observed.xi_hat)[0];
        let lie = self.model.lie(x, w);
        let (u_min, u_max) = self.model.input_bounds();
        let compensation = if c.mode == Mode::Scc {
            0.0
        } else {
            self.model.k_d(x) * d_hat
        };
        let qp = self.nominal_qp(x, w, &lie, compensation);
        let solved = solver.solve(&qp);
        // A window carried from the last sample holds only while nothing left the class and
        // the exogenous source is the same.
        let carry = self
            .window
            .filter(|_| !violations.any() && !violations.exo_changed);
        let sampled = c.mode == Mode::DobsccSampled;
        let mut envelope = observed.envelope;
        // The set kept from the last sample; none after a new lead (its certificate was the
        // old lead's).
        let keeping = if violations.exo_changed {
            CertifiedSet::None
        } else {
            self.trust.keeping
        };
        let mut sample = self.sample_with(
            (t, x, w),
            (&qp, solved, &lie),
            (
                compensation,
                &self.estimate(d_hat, &observed.xi_hat, &envelope),
            ),
            carry,
            (keeping, !violations.exo_changed),
        );
        // An envelope that was violated is re-seeded from the class once the innovations have
        // been consistent for RESEED_AFTER: every in-class disturbance state lies within the
        // class radii of 0, so within those plus the estimate's own size of xi_hat. Taken at
        // the first such sample whose input it certifies.
        let reseed_due = sampled
            && !trust.envelope_valid
            && trust.consistent_holds as f64 * c.period >= RESEED_AFTER;
        if reseed_due {
            let seeded = self.class_envelope(&observed.xi_hat);
            let again = self.sample_with(
                (t, x, w),
                (&qp, solved, &lie),
                (
                    compensation,
                    &self.estimate(d_hat, &observed.xi_hat, &seeded),
                ),
                None,
                (keeping, !violations.exo_changed),
            );
            if again.held.set == CertifiedSet::Barrier {
                (sample, envelope) = (again, seeded);
                trust.envelope_valid = true;
            }
        }
        let SampleResult {
            sol,
            mut held,
            h_c,
            e_bound,
        } = sample;
        // No finite bound on h' over the hold (or over the commands in flight before its
        // window): not certified, the fallback applied; the outputs stay finite.
        if sampled && !(held.psi.is_finite() && held.h_window.is_finite()) {
            violations.hold_unbounded = true;
            held.psi = held.psi.max(f64::MIN);
            held.phi = held.phi.clamp(f64::MIN, f64::MAX);
            held.h_window = held.h_window.max(f64::MIN);
            held.set = CertifiedSet::None;
            held.window = None;
        }
        let u_command = held
            .fallback_command
            .unwrap_or_else(|| margin::applied_input(sol.u, compensation, (u_min, u_max)));
        let u = self.applied(u_command);
        let h_e = match c.mode {
            Mode::Scc => lie.h,
            _ => lie.h - 0.5 * c.rates.beta * e_bound * e_bound,
        };
        // The holds before this sample's window (the commands already decided) are in its
        // certificate: h_cert bounds the set over them from this sample's measurement.
        let set = if sampled && trust.envelope_valid && !violations.exo_rate {
            held.set
        } else {
            CertifiedSet::None
        };
        // The set kept: the one found (before the class checks: a lead outside its class is
        // still braked for); unchanged by a fallback, which tries to keep it.
        trust.keeping = if sol.status == QpStatus::Solved {
            held.set
        } else {
            keeping
        };
        let certified = if sampled {
            set == CertifiedSet::Barrier
        } else {
            !violations.any() && self.still_certified(h_e)
        };
        let out = StepOutput {
            u,
            u_command,
            u_bar: sol.u,
            d_hat,
            h: lie.h,
            h_cert: if sampled { held.h_window } else { lie.h },
            h_e,
            clf: lie.v,
            delta: sol.delta,
            phi: held.phi,
            psi: held.psi,
            e_bound,
            qp_status: sol.status,
            cbf_active: sol.cbf_active,
            certified,
            class_violation: violations.any(),
            violations,
            certified_set: set,
            h_c,
            since_exo_change: t - trust.exo_since,
            lie,
        };
        if let Some(e) = self.model.take_model_error() {
            return Err(StepError::Model(e));
        }
        check_outputs(&out, &observed.xi_hat)?;
        Ok((
            out,
            Pending {
                sample: Sample { t, x: *x, w: *w, u },
                xi_hat: observed.xi_hat,
                envelope,
                new_design: observed.new_design,
                command: u_command,
                // The run-level flag: certified at every sample so far.
                certified: certified && (self.count == 0 || self.certified),
                hint: held.hint,
                // A window's guarantee needs its own start bound and psi >= 0 in class.
                window: held.window.filter(|_| set != CertifiedSet::None),
                trust,
            },
        ))
    }

    /// The observer's estimate at a sample: d_hat, the envelope's bound on |d - d_hat| and, for
    /// a disturbance that follows the exosystem exactly (the harmonic classes), its forecast of
    /// d' for a model that uses one (a bounded-rate class has none). Public so that tests hold
    /// the certificate to what the controller forms from an estimate and an envelope.
    pub fn estimate<'a>(
        &'a self,
        d_hat: f64,
        xi_hat: &'a SVector<f64, Q>,
        envelope: &'a ErrorEnvelope<Q>,
    ) -> Estimate<'a, Q> {
        let exo = &self.observer.exo;
        Estimate {
            d_hat,
            e_bound: envelope.bound(exo),
            rate: (!self.config.bounded_rate && self.model.uses_rate_forecast()).then(|| {
                RateForecast::new(
                    exo,
                    &self.observer.design.phi,
                    xi_hat,
                    envelope,
                    &self.config.class_radii,
                )
            }),
        }
    }

    /// The envelope every in-class disturbance state meets around the estimate `xi_hat`:
    /// block b within its class radius plus |W_b xi_hat_b| (what the first sample starts from).
    fn class_envelope(&self, xi_hat: &SVector<f64, Q>) -> ErrorEnvelope<Q> {
        let exo = &self.observer.exo;
        let w_hat = exo.weight * xi_hat;
        let mut radii = [0.0; MAX_BLOCKS];
        for (b, &(start, len)) in exo.blocks.iter().enumerate() {
            radii[b] = (self.config.class_radii[b] + w_hat.rows(start, len).norm()) * (1.0 + 1e-12);
        }
        ErrorEnvelope::new(radii)
    }

    /// The QP's solution, certified in mode 2, with the observer's estimate.
    #[inline]
    fn sample_with(
        &self,
        (t, x, w): (f64, &SVector<f64, N>, &M::Exo),
        (qp, solved, lie): (&CbfClfQp, crate::qp::QpSolution, &LieDerivatives),
        (compensation, estimate): (f64, &Estimate<'_, Q>),
        carry: Option<CertifiedWindow>,
        kept: (CertifiedSet, bool),
    ) -> SampleResult {
        let c = &self.config;
        let mut sol = solved;
        let e_bound = estimate.e_bound;
        // Where the certificate starts: its barrier at x_k rounded down, given d_k in
        // d_hat +- e_bound.
        let d_now = Interval::around(estimate.d_hat, e_bound);
        let sampled = c.mode == Mode::DobsccSampled;
        let h_low = if sampled {
            self.model.h_lower_given(x, w, d_now)
        } else {
            self.model.h_lower(x, w)
        };
        // A state no barrier value makes safe (a collision) counts as outside every set.
        let collided = self.model.collided(x, w);
        let h_low = if collided {
            h_low.min(-f64::MIN_POSITIVE)
        } else {
            h_low
        };
        let collision = self.model.collision_barrier();
        let h_c = collision.as_ref().map_or(lie.h, |m| m.h(x, w));
        let mut held = Certified {
            phi: 0.0,
            psi: 0.0,
            window: None,
            fallback_command: None,
            hint: self.hint,
            set: CertifiedSet::None,
            h_window: h_low,
        };
        if sampled {
            held = self.certify(
                (t, x, w),
                qp,
                &mut sol,
                lie,
                (h_low, compensation, estimate),
                (collision.as_ref(), carry),
                (kept.0, kept.1, collided),
            );
        } else if sol.status != QpStatus::Solved {
            Self::fallback(qp, lie, &mut sol);
        }
        SampleResult {
            sol,
            held,
            h_c,
            e_bound,
        }
    }

    /// The sampled observer (8): advanced over the last hold, or only predicting when the plant
    /// may have left its model during it; with the class checks of the measurements.
    #[inline]
    fn observer_step(
        &self,
        t: f64,
        x: &SVector<f64, N>,
        w: &M::Exo,
        announced_change: bool,
    ) -> Result<ObserverStep<Q>, StepError> {
        let c = &self.config;
        let Some(last) = &self.last else {
            return Ok(ObserverStep {
                xi_hat: c.xi_hat0,
                envelope: self.envelope,
                new_design: None,
                violations: Violations {
                    exo_changed: true,
                    ..Violations::default()
                },
            });
        };
        let dt = t - last.t;
        if !(dt > 0.0) {
            return Err(StepError::TimeNotIncreasing {
                previous: last.t,
                now: t,
            });
        }
        if c.delay_steps > 0 && (dt - c.period).abs() > HOLD_TOLERANCE * c.period {
            return Err(StepError::DelayNeedsPeriod {
                dt,
                period: c.period,
            });
        }
        let (design, is_new) = self.observer.design_for(dt)?;
        let in_model = self
            .model
            .follows_model((&last.x, &last.w), (x, w), last.u, dt);
        // The input the plant applied over the last hold (the resting input, unknown here,
        // before the first command reached it).
        let applied = self.applied_over(self.count - 1);
        let sampled = c.mode == Mode::DobsccSampled;
        // A new exogenous source (a new lead) is no fault of the class: its rate check
        // restarts here.
        let exo_changed =
            announced_change || self.model.exo_changed((&last.x, &last.w), (x, w), dt);
        let mut violations = Violations {
            exo_rate: sampled && !exo_changed && !self.model.exo_consistent(&last.w, w, dt),
            input_response: sampled
                && !self
                    .model
                    .input_response_consistent((&last.x, &last.w), (x, w), applied, dt),
            innovation: false,
            exo_changed,
            ..Violations::default()
        };
        let (y, f, k, q) = if in_model && !design.predicts_only {
            let measured = DisturbanceObserver::<Q>::disturbance_integral(
                &self.model,
                &self.gain,
                (&last.x, &last.w),
                (x, w),
                last.u,
                dt,
            );
            let q = DisturbanceObserver::<Q>::quadrature_error_bound(
                &self.model,
                &self.gain,
                (&last.x, &last.w, self.plant_input_over(self.count - 1)),
                dt,
                (c.d_max, c.dd_max),
            ) + measured.rounding;
            // No finite bound on the quadrature (the hold's box did not close): the estimate
            // still takes the measurement, the envelope only what it can bound.
            violations.quadrature_unbounded = !q.is_finite();
            let q = if q.is_finite() { q } else { 0.0 };
            // Beyond (7): a bounded-rate disturbance moves by at most dd_max dt over the hold
            // and its integral departs from dt d_k by at most dd_max dt^2 / 2; a lumped
            // parameter error by what the model bounds from the measurements.
            let (moved, integral) = self.unmodelled_change((&last.x, &last.w), (x, w), dt);
            let q = q + integral;
            let innovation = measured.y - (design.c_gamma * self.observer.xi_hat)[0];
            violations.innovation = !violations.quadrature_unbounded
                && !self
                    .envelope
                    .innovation_consistent(&self.observer.exo, &design, innovation, q);
            (Some(measured.y), design.f, design.k, (q, moved))
        } else {
            let (moved, _) = self.unmodelled_change((&last.x, &last.w), (x, w), dt);
            (None, design.phi, SVector::zeros(), (0.0, moved))
        };
        let envelope = self.envelope.advanced(&self.observer.exo, &f, &k, q)?;
        Ok(ObserverStep {
            xi_hat: self.observer.advanced(&design, y),
            envelope,
            new_design: is_new.then_some(design),
            violations,
        })
    }

    /// How far the disturbance may move beyond the exosystem (7) over a hold of `dt`: its
    /// change, and the departure of its integral from `dt` times its value at the start.
    fn unmodelled_change(
        &self,
        sample0: (&SVector<f64, N>, &M::Exo),
        sample1: (&SVector<f64, N>, &M::Exo),
        dt: f64,
    ) -> (f64, f64) {
        let c = &self.config;
        let rate = if c.bounded_rate { c.dd_max } else { 0.0 };
        let lumped = self.model.lumped_change_bound(sample0, sample1, dt);
        (rate * dt + lumped, rate * dt * dt / 2.0 + lumped * dt)
    }

    /// The CBF-CLF QP (17) of the mode: the CBF of (13) (mode 1) or the nominal one (mode 0);
    /// mode 2 certifies the hold instead and takes the discrete CLF of (29). Omega is shifted
    /// so that u = u_bar + k_d d_hat stays in [u_min, u_max] (Remark 6).
    #[inline]
    fn nominal_qp(
        &self,
        x: &SVector<f64, N>,
        w: &M::Exo,
        lie: &LieDerivatives,
        compensation: f64,
    ) -> CbfClfQp {
        let c = &self.config;
        let (u_min, u_max) = self.model.input_bounds();
        let mut cbf_b = -c.rates.beta_c * lie.h - lie.lf_h;
        let mut cbf_a = lie.lg1_h;
        let mut sigma = c.rates.sigma;
        match c.mode {
            Mode::Scc => {}
            Mode::DobsccContinuous => {
                cbf_b += lie.lg2_h.powi(2)
                    / (2.0 * c.rates.beta * (2.0 * c.rates.beta_e - c.rates.beta_c));
            }
            Mode::DobsccSampled => {
                (cbf_a, cbf_b) = (0.0, f64::NEG_INFINITY);
                // Discrete CLF of (29), V(x_{k+1}) - V(x_k) <= -sigma_d V(x_k) + delta, with the
                // first-order prediction V(x_{k+1}) ~ V + T (Lf V + Lg1 V u_bar) and
                // sigma_d = 1 - exp(-sigma T), slack per unit time.
                sigma = (1.0 - (-c.rates.sigma * c.period).exp()) / c.period;
            }
        }
        CbfClfQp {
            h_weight: c.rates.h_weight,
            u_ref: self.model.u_ref(x, w),
            mu: c.rates.mu,
            cbf_a,
            cbf_b,
            clf_a: lie.lg1_v,
            clf_b: -sigma * lie.v - lie.lf_v,
            u_lo: u_min - compensation,
            u_hi: u_max - compensation,
        }
    }

    /// Mode 2 (21): the QP's input if the hold certificate psi of h holds for it, else the
    /// certified input nearest to it. Where h is not certified that way (h < 0: a cut-in, a
    /// bad start; a certificate that would brake harder than the proper response right after
    /// a new lead; or no input certifies h) and the model has a collision barrier h_c >= h:
    /// the model's proper response (nearest the QP's input), certifying h or h_c where it does.
    /// A set the controller keeps (certified at the last sample, the same lead) is kept at
    /// any cost: the input nearest the response that certifies h_c. A set it does not keep is
    /// taken up only where the response already certifies it: the follower never brakes harder
    /// than the response to acquire one. Else the fallback: the model's safest input, or the
    /// input with the largest certificate. `sample` is (h(x_k) rounded down, k_d d_hat, the
    /// observer's estimate); `keeping` the set kept, `same_exo` whether the exogenous source is the last
    /// sample's.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn certify(
        &self,
        (t, x, w): (f64, &SVector<f64, N>, &M::Exo),
        qp: &CbfClfQp,
        sol: &mut crate::qp::QpSolution,
        lie: &LieDerivatives,
        (h_low, compensation, estimate): (f64, f64, &Estimate<'_, Q>),
        (collision, carry): (Option<&M>, Option<CertifiedWindow>),
        (keeping, same_exo, collided): (CertifiedSet, bool, bool),
    ) -> Certified {
        let c = &self.config;
        let (u_min, u_max) = self.model.input_bounds();
        let preferred = if sol.status == QpStatus::Solved && sol.u.is_finite() {
            sol.u
        } else {
            qp.u_ref.clamp(qp.u_lo, qp.u_hi)
        };
        let (d_hat, e_bound) = (estimate.d_hat, estimate.e_bound);
        let tolerance = self.model.boundary_tolerance().unwrap_or(BOUNDARY_TOL);
        let carry_h = carry.filter(|w| w.set == CertifiedSet::Barrier);
        let h_cert = self.hold_certificate(
            &self.model,
            (t, x, w),
            h_low,
            compensation,
            estimate,
            carry_h.filter(|_| !collided),
        );
        // The set h at the window's start and over the commands in flight before it.
        let h_window = h_cert.h_start;
        // The proper response's inputs (computed only off the in-class path, where h is not
        // simply kept), nearest the QP's (its objective is convex in u_bar alone: the optimum
        // over an interval is the clamp of the optimum).
        let response = || {
            let last = self
                .last
                .as_ref()
                .filter(|_| same_exo)
                .map(|s| (&s.w, t - s.t));
            match self.model.proper_response(x, w, last, d_hat, c.period) {
                Some(r) => {
                    let lo = (r.lo - compensation).clamp(qp.u_lo, qp.u_hi);
                    (lo, (r.hi - compensation).clamp(lo, qp.u_hi))
                }
                None => (qp.u_lo, qp.u_hi),
            }
        };
        let certified = |sol: &mut crate::qp::QpSolution,
                         u: f64,
                         psi: f64,
                         phi: f64,
                         window: Option<CertifiedWindow>,
                         hint,
                         set| {
            sol.status = QpStatus::Solved;
            sol.u = u;
            sol.delta = qp.slack_for(u);
            Certified {
                phi,
                psi,
                window: window.filter(|_| psi >= 0.0),
                fallback_command: None,
                hint,
                set,
                h_window,
            }
        };
        let psi_h = h_cert.psi_fn();
        let phi_h = |u: f64, psi: f64| lie.lf_h + lie.lg1_h * u + c.rates.beta_c * lie.h - psi;
        let window_of = |cert: &HoldCertificate<'_, M, N>, set| CertifiedWindow {
            start: cert.start_time,
            len: cert.window,
            h_start: cert.h_start,
            set,
        };
        let mut best = None;
        if h_window >= 0.0 || collision.is_none() {
            // With the window at the sample (no input in flight) and d' anywhere in the class
            // (no forecast narrows it: the point's d' = 0 is one of them), the model may show
            // the QP's optimum uncertified without the hold bound.
            let at_sample = self.count > 0 && c.latency_steps == 0 && c.delay_steps == 0;
            let screen = (at_sample && estimate.rate.is_none())
                .then(|| {
                    let u = margin::applied_input(preferred, compensation, (u_min, u_max));
                    self.model.hold_rate_above(x, w, d_hat, u)
                })
                .flatten()
                .map(|rate| rate + c.rates.beta_c * h_window.max(0.0));
            let found = feasible_input_screened(
                &psi_h, preferred, qp.u_lo, qp.u_hi, self.hint, tolerance, screen,
            );
            let u = match found.search {
                Search::Preferred => Some(preferred),
                Search::Boundary(u) => {
                    sol.cbf_active = true;
                    Some(u)
                }
                Search::Infeasible(u) => {
                    best = Some((u, found.psi));
                    None
                }
            };
            // Right after a new lead, h is taken up within the response's budget: at most
            // the hardest the response spends.
            let affordable = |u: f64| {
                keeping == CertifiedSet::Barrier
                    || self.count == 0
                    || collision.is_none()
                    || u >= preferred.min(response().0)
            };
            if let Some(u) = u.filter(|&u| affordable(u)) {
                let window = Some(window_of(&h_cert, CertifiedSet::Barrier));
                // (Without a collision barrier, an input that only recovers h < 0 certifies
                // nothing.)
                let set = if h_window >= 0.0 {
                    CertifiedSet::Barrier
                } else {
                    CertifiedSet::None
                };
                return certified(
                    sol,
                    u,
                    found.psi,
                    phi_h(u, found.psi),
                    window,
                    found.hint,
                    set,
                );
            }
        }
        sol.cbf_active = true;
        if let Some(col) = collision {
            let (lo, hi) = response();
            let responding = preferred.clamp(lo, hi);
            // The input nearest the response's that certifies psi, spending at most its budget.
            let within = |psi: &dyn Fn(f64) -> f64| {
                let found = feasible_input_screened(psi, responding, lo, hi, None, tolerance, None);
                match found.search {
                    Search::Preferred => Some((responding, found.psi)),
                    Search::Boundary(u) => Some((u, found.psi)),
                    Search::Infeasible(_) => None,
                }
            };
            let response = |sol: &mut crate::qp::QpSolution, psi, phi, window, set| {
                certified(sol, responding, psi, phi, window, self.hint, set)
            };
            if h_window >= 0.0
                && let Some((u, psi)) = within(&psi_h)
            {
                let window = Some(window_of(&h_cert, CertifiedSet::Barrier));
                let phi = phi_h(u, psi);
                return certified(sol, u, psi, phi, window, self.hint, CertifiedSet::Barrier);
            }
            let d_now = Interval::around(d_hat, e_bound);
            let h_c_low = col.h_lower_given(x, w, d_now);
            let h_c_low = if collided {
                h_c_low.min(-f64::MIN_POSITIVE)
            } else {
                h_c_low
            };
            let cert = self.hold_certificate(
                col,
                (t, x, w),
                h_c_low,
                compensation,
                estimate,
                carry.filter(|_| !collided),
            );
            if cert.h_start < 0.0 && keeping == CertifiedSet::None {
                // Both sets left with a new lead: the proper response, certified nothing.
                return response(sol, f64::MIN, 0.0, None, CertifiedSet::None);
            }
            if cert.h_start >= 0.0 {
                let col_lie = col.lie(x, w);
                let phi_c = |u: f64, psi: f64| {
                    col_lie.lf_h + col_lie.lg1_h * u + c.rates.beta_c * col_lie.h - psi
                };
                let psi_c = cert.psi_fn();
                let window = Some(window_of(&cert, CertifiedSet::Collision));
                if keeping == CertifiedSet::None {
                    return match within(&psi_c) {
                        Some((u, psi)) => {
                            let phi = phi_c(u, psi);
                            certified(sol, u, psi, phi, window, self.hint, CertifiedSet::Collision)
                        }
                        None => {
                            let psi = psi_c(responding);
                            response(sol, psi, phi_c(responding, psi), None, CertifiedSet::None)
                        }
                    };
                }
                let found = feasible_input_screened(
                    &psi_c, responding, qp.u_lo, qp.u_hi, None, tolerance, None,
                );
                if let Search::Preferred | Search::Boundary(_) = found.search {
                    let u = match found.search {
                        Search::Boundary(u) => u,
                        _ => responding,
                    };
                    let phi = phi_c(u, found.psi);
                    return certified(
                        sol,
                        u,
                        found.psi,
                        phi,
                        window,
                        self.hint,
                        CertifiedSet::Collision,
                    );
                }
            }
        }
        // A set kept for this lead and nothing certified: the fallback.
        sol.status = QpStatus::Infeasible;
        let (u, psi, fallback_command) = match self.model.safest_input(x, w) {
            Some(u) => (
                u - compensation,
                psi_h(u - compensation),
                Some(u.clamp(u_min, u_max)),
            ),
            None => {
                let (u, psi) = best.unwrap_or_else(|| (preferred, psi_h(preferred)));
                (u, psi, None)
            }
        };
        sol.u = u;
        sol.delta = qp.slack_for(u);
        Certified {
            phi: phi_h(u, psi),
            psi,
            window: None,
            fallback_command,
            hint: self.hint,
            set: CertifiedSet::None,
            h_window,
        }
    }

    /// Modes 0 and 1 without a QP solution: the input in Omega that maximises h' (full braking
    /// for the ACC).
    fn fallback(qp: &CbfClfQp, lie: &LieDerivatives, sol: &mut crate::qp::QpSolution) {
        let u = if lie.lg1_h < 0.0 {
            qp.u_lo
        } else if lie.lg1_h > 0.0 {
            qp.u_hi
        } else {
            qp.u_ref.clamp(qp.u_lo, qp.u_hi)
        };
        sol.u = u;
        sol.delta = qp.slack_for(u);
        sol.cbf_active = true;
    }

    /// Modes 0 and 1: whether the run is still certified after this sample (before the class
    /// checks); mode 2 certifies per sample ([`CertifiedSet`]).
    #[inline]
    fn still_certified(&self, h_e: f64) -> bool {
        match (self.config.mode, self.count == 0) {
            (Mode::DobsccContinuous, true) => h_e > 0.0,
            (Mode::DobsccContinuous, false) => self.certified,
            // SCC ignores the disturbance: it makes no safety claim under one.
            (Mode::Scc, _) | (Mode::DobsccSampled, _) => false,
        }
    }

    /// The hold certificate of the sample (see [`margin`]): the window the command applies over,
    /// after the inputs already decided (`latency_steps`) and in flight (`delay_steps`).
    /// `model` is the controller's or its collision barrier's; `carry` the last sample's
    /// certified window of the same barrier (or of h, which bounds h_c). Public so that tests
    /// hold the certificate the controller builds, commands in flight included, to sampled
    /// worst-case holds.
    pub fn hold_certificate<'a>(
        &self,
        model: &'a M,
        (t, x, w): (f64, &SVector<f64, N>, &M::Exo),
        h: f64,
        compensation: f64,
        estimate: &Estimate<'_, Q>,
        carry: Option<CertifiedWindow>,
    ) -> HoldCertificate<'a, M, N> {
        let (d_hat, e_bound) = (estimate.d_hat, estimate.e_bound);
        let c = &self.config;
        let (lat, delay, k) = (c.latency_steps, c.delay_steps, self.count);
        let d_class = Interval::new(-c.d_max, c.d_max);
        let hold = c.period * (1.0 + HOLD_TOLERANCE);
        // This sample's command applies over holds first..first + len.
        let first = if k == 0 { delay } else { k + lat + delay };
        let len = if k == 0 { lat + 1 } else { 1 };
        let window = hold * len as f64;
        let pre = hold * (first - k) as f64;
        let d_window = Interval::around(d_hat, e_bound + c.dd_max * (pre + window)).clip(d_class);
        // The window starts from the sample's state with the estimate's d.
        let mut cert = HoldCertificate {
            model,
            window_start: model.region_given(x, w, Interval::around(d_hat, e_bound)),
            h_start: h,
            beta_c: c.rates.beta_c,
            window,
            compensation,
            d_window,
            d_rate: Interval::ENTIRE,
            start_time: 0.0,
        };
        // Over the holds before the window, |d(t) - d_hat_k| <= e_bar_k + dd_max (t - t_k)
        // too: the disturbance is as close to the estimate there as in the window (bounding it
        // by the class alone lets a car held at standstill against a large disturbance drive
        // off in the bound, and refuses every input). Each hold is swept with its own input.
        let d_pre = Interval::around(d_hat, e_bound + c.dd_max * pre).clip(d_class);
        // d' over each hold: the exosystem's forecast where there is one, the whole line (the
        // model's class) where there is none. Hold i after the sample starts within i T
        // HOLD_TOLERANCE of i T with a dead time (steps of exactly T_s); without one the steps
        // before the window (the latency's) may be anything in (0, T_s], so anywhere in [0, i T].
        let start_slack = if c.delay_steps > 0 {
            c.period * HOLD_TOLERANCE
        } else {
            c.period * (1.0 + HOLD_TOLERANCE)
        };
        let mut forecast = estimate.rate.as_ref().map(RateForecast::holds);
        let mut rate_over = |holds: usize, i: usize| match forecast.as_mut() {
            Some(f) => f.next_holds(holds, hold * holds as f64, start_slack * i as f64),
            None => Interval::ENTIRE,
        };
        if first > k {
            // With a dead time a step is refused unless it is T_s within HOLD_TOLERANCE.
            let shortest = if c.delay_steps > 0 {
                c.period * (1.0 - HOLD_TOLERANCE)
            } else {
                0.0
            };
            let mut decided = [DecidedHold {
                duration: hold,
                shortest,
                u: Interval::ENTIRE,
                d_rate: Interval::ENTIRE,
            }; MAX_LATENCY + MAX_DELAY_STEPS];
            for (i, j) in (k..first).enumerate() {
                // Before the first command reaches the plant: its resting input.
                decided[i].u = self
                    .applied_over(j)
                    .map(Interval::point)
                    .unwrap_or_else(|| match model.resting_input(x) {
                        Some(u) => Interval::point(u),
                        None => {
                            let (lo, hi) = model.input_bounds();
                            Interval::new(lo, hi)
                        }
                    });
                decided[i].d_rate = rate_over(1, i);
            }
            cert = cert.after_decided(&decided[..first - k], d_pre);
        }
        cert.d_rate = rate_over(len, first - k);
        cert.start_time = t + pre;
        // The last certified window guarantees h at this window's start when it covers it (with
        // no command in flight: at this sample).
        if k > 0
            && let Some(carried) = carry
                // (A carried bound never exceeds its window's start bound.)
                .filter(|w| w.h_start > cert.h_start)
                .and_then(|w| w.bound_at(t + pre, c.rates.beta_c))
        {
            cert.h_start = cert.h_start.max(carried);
        }
        cert
    }

    /// Makes an evaluated sample part of the controller's history.
    pub fn commit(&mut self, pending: Pending<N, Q, M::Exo>) {
        if let Some(design) = pending.new_design {
            self.observer.remember(design);
        }
        self.observer.xi_hat = pending.xi_hat;
        self.envelope = pending.envelope;
        self.commands[self.count % RING] = pending.command;
        self.count += 1;
        self.certified = pending.certified;
        self.hint = pending.hint;
        self.window = pending.window;
        self.trust = pending.trust;
        self.last = Some(pending.sample);
    }

    /// evaluate + commit.
    pub fn step(&mut self, t: f64, x: &SVector<f64, N>, w: &M::Exo) -> Result<StepOutput, StepError>
    where
        M::Exo: ExoFinite,
    {
        let (out, pending) = self.evaluate(t, x, w)?;
        self.commit(pending);
        Ok(out)
    }

    /// The serializable dynamic state.
    pub fn snapshot(&self) -> ControllerSnapshot<N, Q, M::Exo> {
        ControllerSnapshot {
            last: self.last.map(|s| (s.t, s.x, s.w, s.u)),
            xi_hat: self.observer.xi_hat,
            envelope: self.envelope,
            commands: self.commands,
            count: self.count,
            certified: self.certified,
            hint: self.hint,
            window: self.window,
            trust: self.trust,
        }
    }

    /// Restores a snapshot taken from a controller with the same configuration. The snapshot is
    /// untrusted input: every number is checked.
    pub fn restore(&mut self, s: &ControllerSnapshot<N, Q, M::Exo>) -> Result<(), ConfigError>
    where
        M::Exo: ExoFinite,
    {
        let bad = |what: &str| Err(ConfigError::Invalid(format!("controller state: {what}")));
        if let Some((t, x, w, u)) = s.last {
            if !(t.is_finite() && u.is_finite() && w.is_finite() && x.iter().all(|v| v.is_finite()))
            {
                return bad("last sample is not finite");
            }
            let (u_min, u_max) = self.model.input_bounds();
            if !(u_min <= u && u <= u_max) {
                return bad("held input outside the input bounds");
            }
        }
        if s.xi_hat.iter().any(|v| !v.is_finite()) {
            return bad("observer estimate is not finite");
        }
        if !s.envelope.is_valid() {
            return bad("error envelope is not valid");
        }
        let (u_min, u_max) = self.model.input_bounds();
        if s.commands.iter().any(|u| !(u_min <= *u && *u <= u_max)) {
            return bad("a decided command is outside the input bounds");
        }
        if (s.count == 0) != s.last.is_none() {
            return bad("sample count inconsistent with the history");
        }
        if let Some(h) = s.hint
            && ![h.u, h.slope, h.du, h.dslope].iter().all(|v| v.is_finite())
        {
            return bad("certificate search hint is not finite");
        }
        let t = &s.trust;
        if t.consistent_holds > 1 << 50 || !(t.exo_since.is_finite() || s.count == 0) {
            return bad("certification history is inconsistent");
        }
        if let Some(w) = s.window
            && !(w.start.is_finite()
                && w.len.is_finite()
                && w.len >= 0.0
                && w.h_start.is_finite()
                && w.h_start >= 0.0)
        {
            return bad("certified window is not finite");
        }
        self.last = s.last.map(|(t, x, w, u)| Sample { t, x, w, u });
        self.observer.xi_hat = s.xi_hat;
        self.envelope = s.envelope;
        self.commands = s.commands;
        self.count = s.count;
        self.certified = s.certified;
        self.hint = s.hint;
        self.window = s.window;
        self.trust = s.trust;
        Ok(())
    }
}

/// The dynamic state of a controller, for FMU state save/restore.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerSnapshot<const N: usize, const Q: usize, W> {
    pub last: Option<(f64, SVector<f64, N>, W, f64)>,
    pub xi_hat: SVector<f64, Q>,
    pub envelope: ErrorEnvelope<Q>,
    pub commands: [f64; RING],
    pub count: usize,
    pub certified: bool,
    /// Only a starting guess of the next search (any finite value is safe).
    pub hint: Option<BoundaryHint>,
    pub window: Option<CertifiedWindow>,
    pub trust: Trust,
}

impl<const N: usize, const Q: usize> ControllerSnapshot<N, Q, f64> {
    /// Numbers written by [`Self::encode`].
    pub const LEN: usize = 1 + N + 3 + Q + Q * Q + 2 + MAX_BLOCKS + RING + 1 + 1 + 4 + 5 + 4;

    /// The snapshot as a flat list of numbers (flags as 0/1).
    pub fn encode(&self, out: &mut Vec<f64>) {
        let (t, x, w, u) = self.last.unwrap_or((0.0, SVector::zeros(), 0.0, 0.0));
        out.push(self.last.is_some() as u8 as f64);
        out.extend(x.iter());
        out.extend([t, w, u]);
        out.extend(self.xi_hat.iter());
        out.extend(self.envelope.m_hat.iter());
        out.extend([self.envelope.log_scale, self.envelope.noise]);
        out.extend(self.envelope.radii);
        out.extend(self.commands);
        out.push(self.count as f64);
        out.push(self.certified as u8 as f64);
        // No hint is written as slope 0 (never a usable hint).
        let h = self.hint.unwrap_or(BoundaryHint {
            u: 0.0,
            slope: 0.0,
            du: 0.0,
            dslope: 0.0,
        });
        out.extend([h.u, h.slope, h.du, h.dslope]);
        match self.window {
            Some(w) => out.extend([1.0, w.start, w.len, w.h_start, w.set as u8 as f64]),
            None => out.extend([0.0; 5]),
        }
        let t = &self.trust;
        out.extend([
            t.envelope_valid as u8 as f64,
            t.consistent_holds as f64,
            // NaN before the first sample: written as 0 (count 0 says which).
            if t.exo_since.is_finite() {
                t.exo_since
            } else {
                0.0
            },
            t.keeping as u8 as f64,
        ]);
    }

    /// Reads what [`Self::encode`] wrote; flags must be 0 or 1 and the count a small integer.
    /// The values themselves are checked by [`Controller::restore`].
    pub fn decode(data: &[f64]) -> Result<Self, String> {
        if data.len() != Self::LEN {
            return Err(format!(
                "controller state has {} numbers, expected {}",
                data.len(),
                Self::LEN
            ));
        }
        let flag = |v: f64| -> Result<bool, String> {
            match v {
                0.0 => Ok(false),
                1.0 => Ok(true),
                _ => Err(format!("controller state flag {v} is not 0 or 1")),
            }
        };
        let mut i = 0;
        let mut take = |n: usize| {
            let s = &data[i..i + n];
            i += n;
            s
        };
        let has_last = flag(take(1)[0])?;
        let x = SVector::<f64, N>::from_column_slice(take(N));
        let twu = take(3);
        let xi_hat = SVector::<f64, Q>::from_column_slice(take(Q));
        let m_hat = nalgebra::SMatrix::<f64, Q, Q>::from_column_slice(take(Q * Q));
        let ls = take(2);
        let radii: [f64; MAX_BLOCKS] = take(MAX_BLOCKS).try_into().expect("MAX_BLOCKS numbers");
        let commands: [f64; RING] = take(RING).try_into().expect("RING numbers");
        let count = take(1)[0];
        if !((0.0..=1e15).contains(&count) && count.fract() == 0.0) {
            return Err(format!(
                "controller state sample count {count} is not a count"
            ));
        }
        let certified = flag(take(1)[0])?;
        let h = take(4);
        let hint = (h[1] != 0.0).then_some(BoundaryHint {
            u: h[0],
            slope: h[1],
            du: h[2],
            dslope: h[3],
        });
        let w = take(5);
        let window = match flag(w[0])? {
            true => Some(CertifiedWindow {
                start: w[1],
                len: w[2],
                h_start: w[3],
                set: CertifiedSet::from_index(w[4])
                    .ok_or_else(|| format!("controller state: certified set {} unknown", w[4]))?,
            }),
            false => None,
        };
        let tr = take(4);
        let counter = |v: f64| -> Result<usize, String> {
            if (0.0..=1e15).contains(&v) && v.fract() == 0.0 {
                Ok(v as usize)
            } else {
                Err(format!("controller state counter {v} is not a count"))
            }
        };
        let trust = Trust {
            envelope_valid: flag(tr[0])?,
            consistent_holds: counter(tr[1])?,
            exo_since: if count == 0.0 { f64::NAN } else { tr[2] },
            keeping: CertifiedSet::from_index(tr[3])
                .ok_or_else(|| format!("controller state: kept set {} unknown", tr[3]))?,
        };
        Ok(Self {
            last: has_last.then_some((twu[0], x, twu[1], twu[2])),
            xi_hat,
            envelope: ErrorEnvelope {
                m_hat,
                log_scale: ls[0],
                noise: ls[1],
                radii,
            },
            commands,
            count: count as usize,
            certified,
            hint,
            window,
            trust,
        })
    }
}

/// Exogenous inputs that can be checked for NaN and infinity.
pub trait ExoFinite {
    fn is_finite(&self) -> bool;
}

impl ExoFinite for f64 {
    fn is_finite(&self) -> bool {
        f64::is_finite(*self)
    }
}

#[cfg(test)]
mod tests {
    use crate::plants::acc::AccControllerParams;

    #[test]
    fn an_initial_error_bound_below_the_class_is_refused_in_mode_2() {
        let p = AccControllerParams {
            xi_err0_max: 0.0,
            ..Default::default()
        };
        let e = p.build().unwrap_err().to_string();
        assert!(
            e.contains("initial error bound") && e.contains("xi_err0_max"),
            "{e}"
        );
        // With an estimate of 50 kg the bound needs d_max + 50.
        let p = AccControllerParams {
            xi_hat0_1: 50.0,
            xi_err0_max: 200.0,
            ..Default::default()
        };
        assert!(p.build().is_err());
        let p = AccControllerParams {
            xi_hat0_1: 50.0,
            xi_err0_max: 250.0,
            ..Default::default()
        };
        assert!(p.build().is_ok());
    }
}
