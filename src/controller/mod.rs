//! The three controllers behind one interface: SCC (the nominal CBF-CLF QP), DOBSCC with the
//! continuous constraint (13)/(17), and sampled-data DOBSCC (21)/(29), each applying the composite
//! input (10) `u = u_bar + k_d d_hat` held over one period (18).

pub mod margin;

use nalgebra::SVector;

use crate::model::{ControlAffine, LieDerivatives, ObserverGain};
use crate::observer::{DisturbanceObserver, Exosystem, ObserverError};
use crate::qp::exact::ExactSolver;
use crate::qp::{CbfClfQp, QpSolver, QpStatus};
use margin::{MarginInputs, MarginTerms, sampled_margin};

/// Which controller runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Traditional safety-critical control: nominal QP, no observer, no compensation.
    Scc = 0,
    /// DOBSCC with the continuous CBF constraint (13) in (17), the paper's constants as published.
    DobsccContinuous = 1,
    /// Sampled-data DOBSCC: constraint (21) with the margin phi, discrete CLF of (29) (the default).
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
    /// Declared disturbance bound |d| <= d_max (l4 of (21)).
    pub d_max: f64,
    /// Declared rate bound |d'| <= dd_max (held-compensation term of the margin).
    pub dd_max: f64,
    /// Declared bound on the initial estimation error |W (xi(0) - xi_hat(0))|.
    pub xi_err0_max: f64,
    /// Observer initial estimate xi_hat(0).
    pub xi_hat0: SVector<f64, Q>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ConfigError {
    Invalid(String),
    Observer(ObserverError),
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Invalid(s) => f.write_str(s),
            Self::Observer(e) => write!(f, "{e}"),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    NonFiniteInput,
    TimeNotIncreasing { previous: f64, now: f64 },
    Observer(ObserverError),
}

impl core::fmt::Display for StepError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NonFiniteInput => {
                f.write_str("measured state or exogenous input is NaN or infinite")
            }
            Self::TimeNotIncreasing { previous, now } => {
                write!(
                    f,
                    "sample time {now} does not advance past the previous sample {previous}"
                )
            }
            Self::Observer(e) => write!(f, "{e}"),
        }
    }
}

/// Largest supported `latency_steps`.
pub const MAX_LATENCY: usize = 4;
const RING: usize = MAX_LATENCY + 1;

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
    /// h_e = h - beta e_bar^2 / 2 with the decaying certified error bound e_bar (mode 1, 2); h for SCC.
    pub h_e: f64,
    pub clf: f64,
    pub delta: f64,
    /// phi(x_k, T) (mode 2; 0 otherwise).
    pub phi: f64,
    pub margin: MarginTerms,
    /// Certified bound on |d_k - d_hat_k| (decaying part plus quadrature floor).
    pub e_bound: f64,
    pub qp_status: QpStatus,
    pub cbf_active: bool,
    pub lie: LieDerivatives,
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
    observer: Option<DisturbanceObserver<Q>>,
    quad_max: f64,
    command: f64,
}

/// A DOBSCC controller for model `M` with observer gain `G`.
#[derive(Clone, Debug)]
pub struct Controller<M: ControlAffine<N>, G, const N: usize, const Q: usize> {
    pub model: M,
    pub gain: G,
    pub config: ControllerConfig<Q>,
    observer: DisturbanceObserver<Q>,
    t0: Option<f64>,
    last: Option<Sample<N, M::Exo>>,
    /// Largest quadrature error bound of the holds so far.
    quad_max: f64,
    /// Commands of the last samples (ring indexed by sample count) and how many were committed.
    commands: [f64; RING],
    count: usize,
}

impl<M, G, const N: usize, const Q: usize> Controller<M, G, N, Q>
where
    M: ControlAffine<N>,
    G: ObserverGain<N, Q>,
{
    /// Validates the configuration and designs the observer. `x_design` fixes the observer
    /// injection `L = s(x) g2(x)` (constant for the ACC).
    pub fn new(
        model: M,
        gain: G,
        exo: Exosystem<Q>,
        config: ControllerConfig<Q>,
        x_design: &SVector<f64, N>,
    ) -> Result<Self, ConfigError> {
        let c = &config;
        let bad = |s: String| Err(ConfigError::Invalid(s));
        let positive = [
            ("T_s", c.period),
            ("beta_c", c.beta_c),
            ("sigma", c.sigma),
            ("beta_e", c.beta_e),
            ("beta", c.beta),
            ("mu", c.mu),
            ("H", c.h_weight),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return bad(format!("{name} = {value} must be finite and > 0"));
            }
        }
        for (name, value) in [
            ("d_max", c.d_max),
            ("dd_max", c.dd_max),
            ("xi_err0_max", c.xi_err0_max),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return bad(format!("{name} = {value} must be finite and >= 0"));
            }
        }
        if c.latency_steps > MAX_LATENCY {
            return bad(format!(
                "latency_steps = {} must be <= {MAX_LATENCY}",
                c.latency_steps
            ));
        }
        if !(2.0 * c.beta_e > c.beta_c) {
            return bad(format!(
                "Theorem 1 needs 2 beta_e > beta_c > 0, got beta_e = {}, beta_c = {}",
                c.beta_e, c.beta_c
            ));
        }
        if c.xi_hat0.iter().any(|v| !v.is_finite()) {
            return bad("observer initial estimate must be finite".into());
        }
        let l = gain.s(x_design) * model.g2(x_design);
        let observer =
            DisturbanceObserver::new(exo, l, c.period, c.xi_hat0).map_err(ConfigError::Observer)?;
        Ok(Self {
            model,
            gain,
            config,
            observer,
            t0: None,
            last: None,
            quad_max: 0.0,
            commands: [0.0; RING],
            count: 0,
        })
    }

    /// The certified decay rate used for the error envelope: min(beta_e, rate of (9)).
    pub fn envelope_rate(&self) -> f64 {
        self.config.beta_e.min(self.observer.design.rate)
    }

    /// kappa of the error bound (observer module docs).
    pub fn envelope_kappa(&self) -> f64 {
        self.observer.design.kappa
    }

    /// Decaying part of the certified bound on |d(t_k) - d_hat_k|, `elapsed` s after the first sample.
    pub fn error_bound_decaying(&self, elapsed: f64) -> f64 {
        self.observer.design.kappa
            * self.config.xi_err0_max
            * (-self.envelope_rate() * elapsed.max(0.0)).exp()
    }

    /// Current estimate xi_hat.
    pub fn xi_hat(&self) -> SVector<f64, Q> {
        self.observer.xi_hat
    }

    /// Back to the state before the first sample.
    pub fn reset(&mut self) {
        self.observer.xi_hat = self.config.xi_hat0;
        self.t0 = None;
        self.last = None;
        self.quad_max = 0.0;
        self.commands = [0.0; RING];
        self.count = 0;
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
    pub fn evaluate(
        &self,
        t: f64,
        x: &SVector<f64, N>,
        w: &M::Exo,
    ) -> Result<(StepOutput, Pending<N, Q, M::Exo>), StepError>
    where
        M::Exo: ExoFinite,
    {
        self.evaluate_with(&mut ExactSolver, t, x, w)
    }

    /// [`Controller::evaluate`] with another QP solver.
    pub fn evaluate_with(
        &self,
        solver: &mut impl QpSolver,
        t: f64,
        x: &SVector<f64, N>,
        w: &M::Exo,
    ) -> Result<(StepOutput, Pending<N, Q, M::Exo>), StepError>
    where
        M::Exo: ExoFinite,
    {
        if !t.is_finite() || x.iter().any(|v| !v.is_finite()) || !w.is_finite() {
            return Err(StepError::NonFiniteInput);
        }
        let c = &self.config;
        // Observer (8), sampled: advance over the last hold.
        let mut redesigned = None;
        let xi_hat = match &self.last {
            None => c.xi_hat0,
            Some(last) => {
                let dt = t - last.t;
                if !(dt > 0.0) {
                    return Err(StepError::TimeNotIncreasing {
                        previous: last.t,
                        now: t,
                    });
                }
                let mut obs = self.observer.clone();
                obs.update(
                    &self.model,
                    &self.gain,
                    (&last.x, &last.w),
                    (x, w),
                    last.u,
                    dt,
                )
                .map_err(StepError::Observer)?;
                let xi = obs.xi_hat;
                if obs.design != self.observer.design {
                    redesigned = Some(obs);
                }
                xi
            }
        };
        let d_hat = (self.observer.exo.c * xi_hat)[0];
        let elapsed = t - self.t0.unwrap_or(t);
        let e_decaying = self.error_bound_decaying(elapsed);
        let e_floor = self.observer.design.noise_gain * self.quad_max;
        let e_bound = e_decaying + e_floor;
        // The input computed now is applied from t + L T to t + (L + 1) T.
        let horizon = c.period * (1 + c.latency_steps) as f64;
        let quad = self.observer.quadrature_error_bound(
            &self.model,
            &self.gain,
            x,
            w,
            c.period,
            (c.d_max, c.dd_max),
        );
        let lie = self.model.lie(x, w);
        let k_d = self.model.k_d(x);
        let (u_min, u_max) = self.model.input_bounds();
        let compensation = if c.mode == Mode::Scc {
            0.0
        } else {
            k_d * d_hat
        };

        // CBF right-hand side: (13), (21) or the nominal one.
        let gamma = self.envelope_rate();
        let mut cbf_b = -c.beta_c * lie.h - lie.lf_h;
        let mut margin = MarginTerms::default();
        let mut sigma = c.sigma;
        match c.mode {
            Mode::Scc => {}
            Mode::DobsccContinuous => {
                cbf_b += lie.lg2_h.powi(2) / (2.0 * c.beta * (2.0 * c.beta_e - c.beta_c));
            }
            Mode::DobsccSampled => {
                cbf_b += lie.lg2_h.powi(2) / (2.0 * c.beta * (2.0 * gamma - c.beta_c));
                let bounds = self.model.reachable_bounds(x, w, horizon, c.d_max);
                margin = sampled_margin(
                    &bounds,
                    &MarginInputs {
                        period: horizon,
                        u_abs_max: u_min.abs().max(u_max.abs()),
                        beta_c: c.beta_c,
                        beta: c.beta,
                        beta_e: gamma,
                        e_decaying,
                        e_floor,
                        lg2_h: lie.lg2_h,
                        dd_max: c.dd_max,
                    },
                );
                cbf_b += margin.total();
                // Discrete CLF of (29), V(x_{k+1}) - V(x_k) <= -sigma_d V(x_k) + delta, with the
                // first-order prediction V(x_{k+1}) ~ V + T (Lf V + Lg1 V u_bar) and
                // sigma_d = 1 - exp(-sigma T), slack per unit time.
                sigma = (1.0 - (-c.sigma * c.period).exp()) / c.period;
            }
        }
        // Remark 6: Omega shifted so that u = u_bar + k_d d_hat stays in [u_min, u_max].
        let qp = CbfClfQp {
            h_weight: c.h_weight,
            u_ref: self.model.u_ref(x, w),
            mu: c.mu,
            cbf_a: lie.lg1_h,
            cbf_b,
            clf_a: lie.lg1_v,
            clf_b: -sigma * lie.v - lie.lf_v,
            u_lo: u_min - compensation,
            u_hi: u_max - compensation,
        };
        let mut sol = solver.solve(&qp);
        if sol.status != QpStatus::Solved {
            // Fallback: the input in Omega that maximises h' (full braking for the ACC).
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
        let u_command = (sol.u + compensation).clamp(u_min, u_max);
        let u = self.applied(u_command);
        let h_e = match c.mode {
            Mode::Scc => lie.h,
            _ => lie.h - 0.5 * c.beta * e_decaying * e_decaying,
        };
        let out = StepOutput {
            u,
            u_command,
            u_bar: sol.u,
            d_hat,
            h: lie.h,
            h_e,
            clf: lie.v,
            delta: sol.delta,
            phi: margin.total(),
            margin,
            e_bound,
            qp_status: sol.status,
            cbf_active: sol.cbf_active,
            lie,
        };
        Ok((
            out,
            Pending {
                sample: Sample { t, x: *x, w: *w, u },
                xi_hat,
                observer: redesigned,
                quad_max: self.quad_max.max(quad),
                command: u_command,
            },
        ))
    }

    /// Makes an evaluated sample part of the controller's history.
    pub fn commit(&mut self, pending: Pending<N, Q, M::Exo>) {
        if let Some(obs) = pending.observer {
            self.observer = obs;
        }
        self.observer.xi_hat = pending.xi_hat;
        self.quad_max = pending.quad_max;
        self.commands[self.count % RING] = pending.command;
        self.count += 1;
        self.t0.get_or_insert(pending.sample.t);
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

    /// The serializable dynamic state: (t0, last sample (t, x, w, u), xi_hat).
    pub fn snapshot(&self) -> ControllerSnapshot<N, Q, M::Exo> {
        ControllerSnapshot {
            t0: self.t0,
            last: self.last.map(|s| (s.t, s.x, s.w, s.u)),
            xi_hat: self.observer.xi_hat,
            observer_period: self.observer.design.period,
            quad_max: self.quad_max,
            commands: self.commands,
            count: self.count,
        }
    }

    /// Restores a snapshot taken from a controller with the same configuration.
    pub fn restore(&mut self, s: &ControllerSnapshot<N, Q, M::Exo>) -> Result<(), ConfigError> {
        if (s.observer_period - self.observer.design.period).abs() > 0.0 {
            let exo = self.observer.exo;
            self.observer =
                DisturbanceObserver::new(exo, self.observer.l, s.observer_period, s.xi_hat)
                    .map_err(ConfigError::Observer)?;
        }
        self.t0 = s.t0;
        self.last = s.last.map(|(t, x, w, u)| Sample { t, x, w, u });
        self.observer.xi_hat = s.xi_hat;
        self.quad_max = s.quad_max;
        self.commands = s.commands;
        self.count = s.count;
        Ok(())
    }
}

/// The dynamic state of a controller, for FMU state save/restore.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerSnapshot<const N: usize, const Q: usize, W> {
    pub t0: Option<f64>,
    pub last: Option<(f64, SVector<f64, N>, W, f64)>,
    pub xi_hat: SVector<f64, Q>,
    pub observer_period: f64,
    pub quad_max: f64,
    pub commands: [f64; RING],
    pub count: usize,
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
