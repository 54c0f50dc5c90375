//! The nonlinear disturbance observer (8), its sampled-data implementation and its certified
//! error envelope.
//!
//! Continuous form (8): `z' = (A - s g2 C) z + A r(x) - s (g2 C r(x) + f + g1 u)`, `xi_hat = z + r(x)`,
//! whose error obeys (9): `e_xi' = (A - s g2 C) e_xi`. In `xi_hat` coordinates (8) reads
//! `xi_hat' = A xi_hat + L (d - C xi_hat)`, `L = s g2`, and the disturbance enters only through
//! `s x' = s (f + g1 u) + L d`.
//!
//! Sampled scheme (a controller sees x only at samples). Over one hold `[t_k, t_k + dt]`:
//! - the increment of r gives the integral of the disturbance:
//!   `L y_k = r(x_{k+1}) - r(x_k) - int s (f + g1 u_k) dt`, `y_k = int d dt = C Gamma xi_k`,
//!   with `Gamma = int_0^dt exp(A s) ds`; the drift integral is taken by the trapezoidal rule, the
//!   scheme's only approximation (local error O(dt^3), bounded by [`quadrature_error_bound`]);
//! - the exosystem (7) is propagated exactly: `xi_{k+1} = Phi xi_k`, `Phi = exp(A dt)`;
//! - the correction `xi_hat_{k+1} = Phi xi_hat_k + K (y_k - C Gamma xi_hat_k)` uses the gain K that
//!   places the poles of the error map `F = Phi - K C Gamma` at `exp(lambda_i dt)`, lambda_i the
//!   continuous poles (those of (9) for the harmonic). The sampled error then decays at the rate
//!   (9) predicts at every dt (an Euler or sub-stepped integration of (8) with the paper's gains
//!   diverges near T = 0.1 s).
//! - when the plant left its model during the hold (the ACC held at standstill by its brakes), y_k
//!   is not the integral of d; the hold is a pure prediction `xi_hat_{k+1} = Phi xi_hat_k` (K = 0).
//!
//! Error envelope ([`ErrorEnvelope`]), valid for any sequence of steps and of predictions: the
//! error obeys `e_{k+1} = F_k e_k - K_k n_k` with |n_k| <= q_k, so
//! `|C e_k| <= sum_b |(C M_k W^-1)_b| r_b + sum_j |C M_k M_{j+1}^-1 K_j| q_j`, `M_k = F_{k-1}..F_0`,
//! r_b the declared bound on block b of the initial error. M_k is tracked online, renormalised.
//!
//! [`quadrature_error_bound`]: DisturbanceObserver::quadrature_error_bound

use nalgebra::{Complex, DMatrix, RowSVector, SMatrix, SVector};

use crate::interval::Interval;
use crate::model::{ControlAffine, ObserverGain};

/// Largest number of independently bounded blocks of an exosystem state.
pub const MAX_BLOCKS: usize = 4;

/// Disturbance model (7): `xi' = A xi`, `d = C xi`, and a weight W such that |W_b xi_b| is
/// invariant along (7) on each block b (bias, harmonic, ...), so that a declared class
/// "|b| <= d_bias_max, amplitude <= d_max" reads "|W_b xi_b| <= r_b".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Exosystem<const Q: usize> {
    pub a: SMatrix<f64, Q, Q>,
    pub c: RowSVector<f64, Q>,
    pub weight: SMatrix<f64, Q, Q>,
    /// W^-1, kept with W: the envelope applies it at every sample.
    pub weight_inv: SMatrix<f64, Q, Q>,
    /// (first coordinate, length) of every block.
    pub blocks: &'static [(usize, usize)],
}

impl Exosystem<2> {
    /// Harmonic disturbance of angular frequency `omega`: `xi = [d, d']`, `A = [0 1; -omega^2 0]`,
    /// `C = [1 0]` (31); the invariant norm is the amplitude `sqrt(d^2 + (d'/omega)^2)`.
    pub fn harmonic(omega: f64) -> Self {
        Self {
            a: SMatrix::<f64, 2, 2>::new(0.0, 1.0, -omega * omega, 0.0),
            c: RowSVector::<f64, 2>::new(1.0, 0.0),
            weight: SMatrix::<f64, 2, 2>::new(1.0, 0.0, 0.0, 1.0 / omega),
            weight_inv: SMatrix::<f64, 2, 2>::new(1.0, 0.0, 0.0, omega),
            blocks: &[(0, 2)],
        }
    }
}

impl Exosystem<3> {
    /// Bias plus harmonic: `xi = [b, a, a']`, `d = b + a`, `b' = 0`, `a'' = -omega^2 a`. Two blocks:
    /// |b| and the amplitude of a.
    pub fn bias_harmonic(omega: f64) -> Self {
        #[rustfmt::skip]
        let a = SMatrix::<f64, 3, 3>::new(
            0.0, 0.0, 0.0,
            0.0, 0.0, 1.0,
            0.0, -omega * omega, 0.0,
        );
        Self {
            a,
            c: RowSVector::<f64, 3>::new(1.0, 1.0, 0.0),
            weight: SMatrix::<f64, 3, 3>::from_diagonal(&SVector::<f64, 3>::new(
                1.0,
                1.0,
                1.0 / omega,
            )),
            weight_inv: SMatrix::<f64, 3, 3>::from_diagonal(&SVector::<f64, 3>::new(
                1.0, 1.0, omega,
            )),
            blocks: &[(0, 1), (1, 2)],
        }
    }
}

impl Exosystem<1> {
    /// Constant disturbance.
    pub fn constant() -> Self {
        Self {
            a: SMatrix::<f64, 1, 1>::zeros(),
            c: RowSVector::<f64, 1>::new(1.0),
            weight: SMatrix::<f64, 1, 1>::identity(),
            weight_inv: SMatrix::<f64, 1, 1>::identity(),
            blocks: &[(0, 1)],
        }
    }
}

/// The discrete observer for one hold length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObserverDesign<const Q: usize> {
    pub period: f64,
    /// `exp(A T)`.
    pub phi: SMatrix<f64, Q, Q>,
    /// `C Gamma`, the map from xi_k to the integral of d over the period.
    pub c_gamma: RowSVector<f64, Q>,
    /// Correction gain.
    pub k: SVector<f64, Q>,
    /// Error transition `F = Phi - K C Gamma`.
    pub f: SMatrix<f64, Q, Q>,
    /// Decay rate of the error: `-max Re lambda_i`.
    pub rate: f64,
    /// No correction (K = 0, F = Phi): a hold too short for the samples to observe the
    /// disturbance model ([`ObserverDesign::prediction`]).
    pub predicts_only: bool,
}

/// Why the observer cannot be designed or advanced.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ObserverError {
    #[error("the disturbance model is not observable from the samples: {0}")]
    NotObservable(String),
    #[error("the observer error dynamics (9) are not exponentially stable (decay rate {0})")]
    NotStable(f64),
    #[error("sampling period {0} must be finite and > 0")]
    BadPeriod(f64),
    #[error("observer design failed: {0}")]
    Numerical(String),
}

fn to_dmatrix<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_fn(R, C, |i, j| m[(i, j)])
}

/// Relative distance below which two sampled modes count as aliased: 1% of the spacing.
pub const ALIAS_TOLERANCE: f64 = 0.01;

impl<const Q: usize> ObserverDesign<Q> {
    /// Designs the sampled observer for `exo`, continuous poles `poles` (Q of them, closed under
    /// conjugation, negative real parts) and hold length `period`.
    pub fn new(
        exo: &Exosystem<Q>,
        poles: &[Complex<f64>; Q],
        period: f64,
    ) -> Result<Self, ObserverError> {
        if !(period.is_finite() && period > 0.0) {
            return Err(ObserverError::BadPeriod(period));
        }
        let rate = -poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
        if !(rate > 0.0) {
            return Err(ObserverError::NotStable(rate));
        }
        check_sampled_observability(exo, period)?;
        let (phi, c_gamma) = exosystem_flow(exo, period);
        let coeffs = poly_from_roots(poles, period);
        // Ackermann: K = p(Phi) O^-1 e_Q, O = [H; H Phi; ...], H = C Gamma.
        let mut obs = SMatrix::<f64, Q, Q>::zeros();
        let mut row = c_gamma;
        for i in 0..Q {
            obs.set_row(i, &row);
            row *= phi;
        }
        let sv = to_dmatrix(&obs).singular_values();
        let (smax, smin) = (sv.max(), sv.min());
        if !(smin > 1e-10 * smax) {
            return Err(ObserverError::NotObservable(format!(
                "observability matrix of (Phi, C Gamma) at T = {period} s has condition number {:.3e}",
                smax / smin
            )));
        }
        let obs_inv = obs
            .try_inverse()
            .ok_or_else(|| ObserverError::NotObservable("singular observability matrix".into()))?;
        let mut p_phi = SMatrix::<f64, Q, Q>::zeros();
        let mut power = SMatrix::<f64, Q, Q>::identity();
        for c in coeffs.iter() {
            p_phi += power * *c;
            power *= phi;
        }
        let mut e_q = SVector::<f64, Q>::zeros();
        e_q[Q - 1] = 1.0;
        let k = p_phi * obs_inv * e_q;
        let f = phi - k * c_gamma;
        if f.iter().chain(k.iter()).any(|v| !v.is_finite()) {
            return Err(ObserverError::Numerical(format!(
                "non-finite gain at T = {period} s"
            )));
        }
        Ok(Self {
            period,
            phi,
            c_gamma,
            k,
            f,
            rate,
            predicts_only: false,
        })
    }

    /// The prediction-only map for a hold of `period`: `xi_hat_{k+1} = Phi xi_hat_k`, exact for
    /// the exosystem (7), so the envelope stays valid (it moves by F = Phi and gains no noise).
    /// Used for holds whose samples cannot observe the disturbance model (a step of 1e-13 s
    /// carries no information on a harmonic; an aliased step none on its frequency).
    pub fn prediction(exo: &Exosystem<Q>, period: f64) -> Result<Self, ObserverError> {
        if !(period.is_finite() && period > 0.0) {
            return Err(ObserverError::BadPeriod(period));
        }
        let (phi, c_gamma) = exosystem_flow(exo, period);
        if phi.iter().any(|v| !v.is_finite()) {
            return Err(ObserverError::Numerical(format!(
                "non-finite exosystem flow at T = {period} s"
            )));
        }
        Ok(Self {
            period,
            phi,
            c_gamma,
            k: SVector::zeros(),
            f: phi,
            rate: 0.0,
            predicts_only: true,
        })
    }

    /// `kappa = sup_j |C F^j W^-1| exp(rate j T)` over a horizon of at least 10 s and 1000 samples:
    /// the transient constant of the envelope under constant steps (a design figure; the
    /// certified envelope is tracked online). The sequence `C F^j exp(rate j T)` is propagated
    /// directly, so it neither underflows nor overflows: F exp(rate T) has eigenvalues on the
    /// unit circle.
    pub fn kappa(&self, exo: &Exosystem<Q>) -> f64 {
        let w_inv = exo.weight_inv;
        let growth = (self.rate * self.period).exp();
        let normalised = self.f * growth;
        let steps = ((10.0 / self.period).ceil() as usize).clamp(1000, 1_000_000);
        let mut row = exo.c * w_inv; // C F^j W^-1 exp(rate j T), with W^-1 applied on the right
        let w = exo.weight;
        let mut kappa = row.norm();
        for _ in 0..steps {
            // C F^{j+1} W^-1 = (C F^j W^-1) (W F W^-1)
            row *= w * normalised * w_inv;
            kappa = kappa.max(row.norm());
        }
        kappa
    }
}

/// `Phi = exp(A T)` and `C Gamma`, `Gamma = int_0^T exp(A s) ds`, from
/// `exp([[A, I], [0, 0]] T)`.
fn exosystem_flow<const Q: usize>(
    exo: &Exosystem<Q>,
    period: f64,
) -> (SMatrix<f64, Q, Q>, RowSVector<f64, Q>) {
    let mut aug = DMatrix::<f64>::zeros(2 * Q, 2 * Q);
    aug.view_mut((0, 0), (Q, Q))
        .copy_from(&to_dmatrix(&(exo.a * period)));
    aug.view_mut((0, Q), (Q, Q)).fill_with_identity();
    aug.view_mut((0, Q), (Q, Q)).scale_mut(period);
    let e = aug.exp();
    let phi = SMatrix::<f64, Q, Q>::from_fn(|i, j| e[(i, j)]);
    let gamma = SMatrix::<f64, Q, Q>::from_fn(|i, j| e[(i, Q + j)]);
    (phi, exo.c * gamma)
}

/// Refuses hold lengths at which two modes of the exosystem alias (their sampled images
/// `exp(lambda T)` coincide: for a harmonic of frequency omega, omega T a multiple of pi) or a mode
/// integrates to zero over the hold (omega T a multiple of 2 pi), within [`ALIAS_TOLERANCE`].
fn check_sampled_observability<const Q: usize>(
    exo: &Exosystem<Q>,
    period: f64,
) -> Result<(), ObserverError> {
    let eig = to_dmatrix(&exo.a).complex_eigenvalues();
    for i in 0..Q {
        for j in 0..Q {
            let d_im = (eig[i].im - eig[j].im).abs();
            let d_re = (eig[i].re - eig[j].re).abs();
            if d_im == 0.0 || d_re > 1e-9 * d_im {
                continue;
            }
            let turns = d_im * period / (2.0 * core::f64::consts::PI);
            let k = turns.round();
            if k >= 1.0 && (turns - k).abs() < ALIAS_TOLERANCE * k.max(1.0) {
                return Err(ObserverError::NotObservable(format!(
                    "modes at {:.4} and {:.4} rad/s alias at T = {period} s (frequency difference x T = {:.4} x 2 pi, within {}% of a multiple of 2 pi; for a harmonic of frequency omega: omega T near a multiple of pi)",
                    eig[i].im,
                    eig[j].im,
                    turns,
                    ALIAS_TOLERANCE * 100.0
                )));
            }
        }
    }
    Ok(())
}

/// Real coefficients `[c_0, ..., c_{Q-1}, 1]` of prod_i (z - exp(lambda_i T)).
fn poly_from_roots<const Q: usize>(poles: &[Complex<f64>; Q], period: f64) -> Vec<f64> {
    let mut c = vec![Complex::new(1.0, 0.0)];
    for p in poles {
        let root = (p * period).exp();
        let mut next = vec![Complex::new(0.0, 0.0); c.len() + 1];
        for (i, ci) in c.iter().enumerate() {
            next[i + 1] += ci;
            next[i] -= ci * root;
        }
        c = next;
    }
    c.iter().map(|z| z.re).collect()
}

/// Continuous poles of (9) for an exosystem and an injection `l`: the eigenvalues of `A - l C`.
pub fn injection_poles<const Q: usize>(
    exo: &Exosystem<Q>,
    l: &SVector<f64, Q>,
) -> [Complex<f64>; Q] {
    let eig = to_dmatrix(&(exo.a - l * exo.c)).complex_eigenvalues();
    core::array::from_fn(|i| eig[i])
}

/// What [`DisturbanceObserver::disturbance_integral`] recovers from two samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredIntegral {
    /// The integral of d over the hold.
    pub y: f64,
    /// Bound on its floating-point rounding (part of the hold's noise bound q).
    pub rounding: f64,
}

/// Designs for hold lengths other than the nominal one, kept so that a master with variable
/// steps pays the design (a matrix exponential, microseconds) once per distinct step.
pub const DESIGN_CACHE: usize = 8;

/// The sampled disturbance observer: an estimate `xi_hat_k` updated once per sample.
#[derive(Clone, Debug, PartialEq)]
pub struct DisturbanceObserver<const Q: usize> {
    pub exo: Exosystem<Q>,
    pub poles: [Complex<f64>; Q],
    /// Design for the nominal hold T_s.
    pub design: ObserverDesign<Q>,
    /// Designs for other hold lengths, most recent first.
    cache: [Option<ObserverDesign<Q>>; DESIGN_CACHE],
    pub xi_hat: SVector<f64, Q>,
}

impl<const Q: usize> DisturbanceObserver<Q> {
    pub fn new(
        exo: Exosystem<Q>,
        poles: [Complex<f64>; Q],
        period: f64,
        xi_hat0: SVector<f64, Q>,
    ) -> Result<Self, ObserverError> {
        Ok(Self {
            design: ObserverDesign::new(&exo, &poles, period)?,
            exo,
            poles,
            cache: [None; DESIGN_CACHE],
            xi_hat: xi_hat0,
        })
    }

    /// Current disturbance estimate `d_hat = C xi_hat`.
    pub fn d_hat(&self) -> f64 {
        (self.exo.c * self.xi_hat)[0]
    }

    /// The design for a hold of `dt`: the nominal one, a cached one, or a new one (returned as
    /// `(design, true)` when it should be cached by [`Self::remember`]). A hold whose samples
    /// cannot observe the disturbance model (much shorter than the nominal one, or aliased)
    /// gets the prediction-only map: such a step carries no usable information, and skipping
    /// its correction keeps the estimate and its envelope exact.
    pub fn design_for(&self, dt: f64) -> Result<(ObserverDesign<Q>, bool), ObserverError> {
        let same = |p: f64| (dt - p).abs() <= 1e-12 * p;
        if same(self.design.period) {
            return Ok((self.design, false));
        }
        if let Some(d) = self.cache.iter().flatten().find(|d| same(d.period)) {
            return Ok((*d, false));
        }
        match ObserverDesign::new(&self.exo, &self.poles, dt) {
            Ok(d) => Ok((d, true)),
            Err(ObserverError::NotObservable(_)) => {
                Ok((ObserverDesign::prediction(&self.exo, dt)?, true))
            }
            Err(e) => Err(e),
        }
    }

    /// Keeps a design made by [`Self::design_for`].
    pub fn remember(&mut self, design: ObserverDesign<Q>) {
        self.cache.rotate_right(1);
        self.cache[0] = Some(design);
    }

    /// Bound on the error of [`Self::disturbance_integral`] over a hold of `dt` from `x`: the
    /// trapezoidal rule's `dt^3 / 12 |s (f + g1 u)''|`, mapped through `L^T / |L|^2` (the
    /// floating-point rounding of the integral comes with it, [`MeasuredIntegral::rounding`]).
    pub fn quadrature_error_bound<const N: usize, const P: usize, M, G>(
        model: &M,
        gain: &G,
        (x, w, u): (&SVector<f64, N>, &M::Exo, Option<f64>),
        dt: f64,
        (d_max, dd_max): (f64, f64),
    ) -> f64
    where
        M: ControlAffine<N>,
        G: ObserverGain<N, P>,
    {
        let curv = model.drift_curvature_bound(x, w, u, dt, d_max, dd_max);
        let s = gain.s(x);
        let l = s * model.g2(x);
        // A coordinate the gain does not read adds nothing, even where its curvature is unbounded.
        let weighted: f64 = (0..N)
            .map(|i| match s.column(i).norm() {
                0.0 => 0.0,
                k => k * curv[i],
            })
            .sum();
        dt.powi(3) / 12.0 * weighted / l.norm()
    }

    /// Integral of d over a hold, recovered from two samples and the held input (module docs),
    /// with a bound on its floating-point rounding. `r(x1) - r(x0)` cancels two large numbers
    /// (for the ACC, l_1 v with v of tens of m/s) into a small one, so the rounding is relative
    /// to |r|, not to the result. Each of the few operations per component rounds by at most
    /// one unit in the last place of its operands' magnitude; with the rounding of the measured
    /// states themselves (half an ulp each, read through s) and the projection, 16 units of
    /// roundoff on every magnitude involved cover it.
    pub fn disturbance_integral<const N: usize, const P: usize, M, G>(
        model: &M,
        gain: &G,
        (x0, w0): (&SVector<f64, N>, &M::Exo),
        (x1, w1): (&SVector<f64, N>, &M::Exo),
        u_held: f64,
        dt: f64,
    ) -> MeasuredIntegral
    where
        M: ControlAffine<N>,
        G: ObserverGain<N, P>,
    {
        // s (f + g1 u) at a sample, and the magnitude its rounding is relative to.
        let at = |x: &SVector<f64, N>, w: &M::Exo| {
            let (s, f, g1u, r) = (gain.s(x), model.f(x, w), model.g1(x) * u_held, gain.r(x));
            let magnitude = r.abs() + s.abs() * ((f.abs() + g1u.abs()) * dt + x.abs());
            (s * (f + g1u), r, magnitude)
        };
        let ((drift0, r0, mag0), (drift1, r1, mag1)) = (at(x0, w0), at(x1, w1));
        let known = (drift0 + drift1) * (0.5 * dt);
        let l = gain.s(x0) * model.g2(x0);
        MeasuredIntegral {
            y: l.dot(&(r1 - r0 - known)) / l.norm_squared(),
            rounding: 16.0 * f64::EPSILON * (mag0 + mag1).norm() / l.norm(),
        }
    }

    /// The estimate after a hold with design `d`: corrected with the measured integral `y`, or
    /// predicted only (`y = None`).
    pub fn advanced(&self, d: &ObserverDesign<Q>, y: Option<f64>) -> SVector<f64, Q> {
        match y {
            Some(y) => {
                let innovation = y - (d.c_gamma * self.xi_hat)[0];
                d.phi * self.xi_hat + d.k * innovation
            }
            None => d.phi * self.xi_hat,
        }
    }
}

/// The certified bound on |d - d_hat| at the samples, tracked online (module docs): the error is
/// in `{M xi + nu : |W_b xi_b| <= radii_b, nu a sum of quadrature responses}` with
/// `M = m_hat exp(log_scale)`, |m_hat| = 1, and `noise` the renormalised bound on nu.
///
/// When m_hat becomes ill-conditioned (variable steps shape the error maps differently, so the
/// product's directions decay at different rates), the set is rebased: its block radii in the
/// current coordinates become the new `radii` and M restarts at the identity. Constant steps
/// never rebase (the product stays as well-conditioned as the eigenvectors of F).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorEnvelope<const Q: usize> {
    pub m_hat: SMatrix<f64, Q, Q>,
    pub log_scale: f64,
    pub noise: f64,
    pub radii: [f64; MAX_BLOCKS],
}

/// Largest |m_hat^-1| (Frobenius, |m_hat| = 1) before the envelope is rebased.
pub const REBASE_CONDITION: f64 = 1e7;

impl<const Q: usize> ErrorEnvelope<Q> {
    /// The envelope at the first sample: `radii[b]` bounds block b of `W (xi(0) - xi_hat(0))`.
    pub fn new(radii: [f64; MAX_BLOCKS]) -> Self {
        let norm = (Q as f64).sqrt();
        Self {
            m_hat: SMatrix::identity() / norm,
            log_scale: norm.ln(),
            noise: 0.0,
            radii,
        }
    }

    /// After one hold with error transition `f`, gain `k` and quadrature bound `q` (K = 0, q = 0
    /// for a prediction-only hold), and `process`, a bound on what the true exosystem state moved
    /// beyond (7) during the hold (a bounded-rate disturbance: `|xi_{k+1} - Phi xi_k| <= dd_max
    /// dt`; 0 for a disturbance that follows (7)): `e_{k+1} = F e_k - K n_k + w_k`, `|w_k| <= process`.
    pub fn advanced(
        &self,
        exo: &Exosystem<Q>,
        f: &SMatrix<f64, Q, Q>,
        k: &SVector<f64, Q>,
        (q, process): (f64, f64),
    ) -> Result<Self, ObserverError> {
        let p = f * self.m_hat;
        let n = p.norm();
        if !(n.is_finite() && n > 0.0) {
            return Err(ObserverError::Numerical(
                "error transition degenerated".into(),
            ));
        }
        let moved = Self {
            m_hat: p / n,
            log_scale: self.log_scale + n.ln(),
            noise: self.noise * n,
            radii: self.radii,
        };
        // The hold's noise K n + w, |n| <= q, |w| <= process, in the coordinates of m_hat:
        // |m_hat^-1 K| q + |m_hat^-1| process.
        let mut out = match moved.m_hat.try_inverse() {
            Some(inv) if inv.norm() <= REBASE_CONDITION => Self {
                noise: moved.noise + (inv * k).norm() * q + inv.norm() * process,
                ..moved
            },
            _ => {
                let base = moved.rebased(exo);
                // After a rebase m_hat = I / sqrt(Q), so m_hat^-1 = sqrt(Q) I.
                Self {
                    noise: (Q as f64).sqrt() * (k.norm() * q + process),
                    ..base
                }
            }
        };
        if out.log_scale < -700.0 {
            // Below e^-700 the decaying part no longer matters next to the floor.
            out = Self {
                noise: out.noise,
                ..out.rebased(exo)
            };
        }
        if out.is_valid() {
            Ok(out)
        } else if !q.is_finite() {
            Err(ObserverError::Numerical(format!(
                "the error envelope is not finite after this hold: the bound q = {q} on the observer's quadrature error is not, because the model's curvature bound |(f + g1 u)''| over the hold is not finite (the derived box of a hold this long does not close, or a component depends on the exogenous signal): shorten T_s, or give the model hand-written bounds"
            )))
        } else {
            Err(ObserverError::Numerical(format!(
                "the error envelope is not finite after this hold (quadrature error bound q = {q}, gain |K| = {}): the observer's poles or T_s put the error beyond the numeric range",
                k.norm()
            )))
        }
    }

    /// The same set bounded by block radii in the current coordinates, with M = I, noise = 0.
    fn rebased(&self, exo: &Exosystem<Q>) -> Self {
        let w = exo.weight;
        let w_inv = exo.weight_inv;
        let wm = w * self.m_hat;
        let wmw = wm * w_inv;
        let scale = self.log_scale.exp();
        let mut radii = [0.0; MAX_BLOCKS];
        for (b, &(rs, rl)) in exo.blocks.iter().enumerate() {
            let from_initial: f64 = exo
                .blocks
                .iter()
                .zip(&self.radii)
                .map(|(&(cs, cl), r)| wmw.view((rs, cs), (rl, cl)).norm() * r)
                .sum();
            let from_noise = wm.rows(rs, rl).norm() * self.noise;
            radii[b] = (from_initial * scale + from_noise) * (1.0 + 1e-12);
        }
        Self::new(radii)
    }

    /// `|d - d_hat| <=` this.
    pub fn bound(&self, exo: &Exosystem<Q>) -> f64 {
        self.bound_row(exo, &exo.c)
    }

    /// `|row e_xi| <=` this, for any linear functional of the error (`C` gives |d - d_hat|,
    /// `C Gamma` the innovation's part due to the error).
    pub fn bound_row(&self, exo: &Exosystem<Q>, row: &RowSVector<f64, Q>) -> f64 {
        let cm = row * self.m_hat;
        let cmw = cm * exo.weight_inv;
        let decaying: f64 = exo
            .blocks
            .iter()
            .zip(&self.radii)
            .map(|(&(start, len), r)| cmw.columns(start, len).norm() * r)
            .sum::<f64>()
            * self.log_scale.exp();
        let floor = cm.norm() * self.noise;
        // Rounding of the tracked products: a relative 1e-9 and an absolute 1e-12.
        (decaying + floor) * (1.0 + 1e-9) + 1e-12
    }

    /// Whether a measured innovation `y - C Gamma xi_hat` is consistent with the declared class:
    /// in class it is `C Gamma e + n` with |n| <= q, bounded by this envelope. An inconsistent
    /// innovation proves the disturbance (or the plant) left the declared class.
    pub fn innovation_consistent(
        &self,
        exo: &Exosystem<Q>,
        design: &ObserverDesign<Q>,
        innovation: f64,
        q: f64,
    ) -> bool {
        let bound = self.bound_row(exo, &design.c_gamma) + q;
        innovation.abs() <= bound * (1.0 + 1e-6) + 1e-9 * design.period
    }

    /// Bounds on the blocks of the error, `|W_b (xi - xi_hat)_b| <= radii[b]` (the set this
    /// envelope describes, bounded per block as a rebase would).
    pub fn block_radii(&self, exo: &Exosystem<Q>) -> [f64; MAX_BLOCKS] {
        self.rebased(exo).radii
    }

    /// Every number finite and in range (a deserialized envelope is checked with this).
    pub fn is_valid(&self) -> bool {
        self.m_hat.iter().all(|v| v.is_finite())
            && self.log_scale.is_finite()
            && self.log_scale.abs() <= 1e4
            && self.noise.is_finite()
            && self.noise >= 0.0
            && self.radii.iter().all(|r| r.is_finite() && *r >= 0.0)
            && (self.m_hat.norm() - 1.0).abs() < 1e-6
    }
}

/// What the exosystem (7) forecasts of the disturbance's rate `d'` over the holds after a
/// sample, for a disturbance that follows (7) exactly (the harmonic classes):
/// `d'(t) = C A exp(A t) xi_k`. Its estimate is `C A exp(A t) xi_hat_k`, its error `C A exp(A t)
/// e_k` a linear functional of the error at the sample, bounded by the envelope
/// ([`ErrorEnvelope::bound_row`]); over a hold of length l from t, d' moves by at most
/// `l sup |C A^2 xi|`, with `|C A^2 xi| <= sum_b |(C A^2 W^-1)_b| |W_b xi_b|` and `|W_b xi_b|`
/// (kept along (7)) within the class radius and within `|W_b xi_hat_b| + r_b`, r_b the
/// envelope's block radii.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateForecast<'a, const Q: usize> {
    exo: &'a Exosystem<Q>,
    envelope: &'a ErrorEnvelope<Q>,
    /// `C A`.
    rate_row: RowSVector<f64, Q>,
    /// The estimate at the sample.
    xi_hat: &'a SVector<f64, Q>,
    /// `exp(A T)`, one nominal hold.
    step: &'a SMatrix<f64, Q, Q>,
    /// A bound on `|d''|`.
    curvature: f64,
}

impl<'a, const Q: usize> RateForecast<'a, Q> {
    /// The forecast from the estimate `xi_hat` at a sample, its envelope, the class radii of
    /// the blocks and `step = exp(A T)` for the nominal hold T.
    pub fn new(
        exo: &'a Exosystem<Q>,
        step: &'a SMatrix<f64, Q, Q>,
        xi_hat: &'a SVector<f64, Q>,
        envelope: &'a ErrorEnvelope<Q>,
        class_radii: &[f64; MAX_BLOCKS],
    ) -> Self {
        let row = exo.c * exo.a;
        let curv_w = row * exo.a * exo.weight_inv;
        let radii = envelope.block_radii(exo);
        let w_hat = exo.weight * xi_hat;
        let curvature: f64 = exo
            .blocks
            .iter()
            .enumerate()
            .map(|(b, &(start, len))| {
                let size = class_radii[b].min(w_hat.rows(start, len).norm() + radii[b]);
                curv_w.columns(start, len).norm() * size
            })
            .sum();
        Self {
            exo,
            envelope,
            rate_row: row,
            xi_hat,
            step,
            // Rounding of the products (a relative 1e-9, as the envelope's own bounds).
            curvature: curvature * (1.0 + 1e-9),
        }
    }

    /// The holds after the sample, one after another ([`RateHolds::next_hold`]).
    pub fn holds(&self) -> RateHolds<'_, 'a, Q> {
        RateHolds {
            forecast: self,
            row: self.rate_row,
        }
    }
}

/// A walk through the holds of a [`RateForecast`]: `C A exp(A t)` at the nominal start t of
/// the next hold.
pub struct RateHolds<'f, 'a, const Q: usize> {
    forecast: &'f RateForecast<'a, Q>,
    row: RowSVector<f64, Q>,
}

impl<const Q: usize> RateHolds<'_, '_, Q> {
    /// d' over the next hold, which starts within `slack` seconds of its nominal start and
    /// lasts at most `duration`: `C A exp(A t) xi_hat +- (the envelope's bound on C A exp(A t)
    /// e + curvature (duration + slack))`; the walk then moves on by one nominal hold.
    pub fn next_hold(&mut self, duration: f64, slack: f64) -> Interval {
        self.next_holds(1, duration, slack)
    }

    /// d' over the next `count` nominal holds taken as one segment of at most `duration`
    /// (starting within `slack` of its nominal start): the forecast at the segment's start,
    /// its error, and the curvature over the whole segment; the walk then moves on by `count`
    /// holds.
    pub fn next_holds(&mut self, count: usize, duration: f64, slack: f64) -> Interval {
        let f = self.forecast;
        let center = (self.row * f.xi_hat)[0];
        let error = f.envelope.bound_row(f.exo, &self.row);
        // The rounding of exp(A T) and of the row carried over the holds: a relative 1e-9 of
        // |row| |xi_hat|.
        let rounding = 1e-9 * self.row.norm() * f.xi_hat.norm() + 1e-12;
        let spread = (error + f.curvature * (duration + slack) + rounding) * (1.0 + 1e-12);
        for _ in 0..count {
            self.row *= *f.step;
        }
        Interval::new(center - spread, center + spread)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::vector;

    fn paper_l() -> SVector<f64, 2> {
        vector![3363.9, 16819.5] * (9.81 / 1650.0)
    }

    fn paper_poles() -> [Complex<f64>; 2] {
        injection_poles(
            &Exosystem::harmonic(2.0 * core::f64::consts::PI),
            &paper_l(),
        )
    }

    #[test]
    fn error_map_has_the_continuous_poles_at_every_period() {
        let exo = Exosystem::harmonic(2.0 * core::f64::consts::PI);
        for &t in &[0.001, 0.01, 0.05, 0.1, 0.2] {
            let d = ObserverDesign::new(&exo, &paper_poles(), t).unwrap();
            assert!((d.rate - 10.0).abs() < 1e-3, "rate {}", d.rate);
            let eig = to_dmatrix(&d.f).complex_eigenvalues();
            for e in eig.iter() {
                assert!(
                    (e.norm() - (-d.rate * t).exp()).abs() < 1e-9,
                    "T={t}: |eig| {}",
                    e.norm()
                );
            }
            let kappa = d.kappa(&exo);
            assert!((1.0..10.0).contains(&kappa), "kappa {kappa}");
        }
    }

    /// sup_j |C F^j W^-1| exp(rate j T) from the eigendecomposition F = V D V^-1: with D scaled
    /// by exp(rate T) its entries have modulus 1, so nothing under- or overflows.
    fn kappa_reference(d: &ObserverDesign<2>, exo: &Exosystem<2>) -> f64 {
        let f = d.f;
        let (tr, det) = (f.trace(), f.determinant());
        let disc = Complex::new(tr * tr / 4.0 - det, 0.0).sqrt();
        let mu = [
            Complex::new(tr / 2.0, 0.0) + disc,
            Complex::new(tr / 2.0, 0.0) - disc,
        ];
        let scale = (d.rate * d.period).exp();
        // Eigenvectors [f12, mu - f11].
        let v = |m: Complex<f64>| [Complex::new(f[(0, 1)], 0.0), m - f[(0, 0)]];
        let (v0, v1) = (v(mu[0]), v(mu[1]));
        let det_v = v0[0] * v1[1] - v1[0] * v0[1];
        let w_inv = exo.weight.try_inverse().unwrap();
        let steps = ((10.0 / d.period).ceil() as usize).clamp(1000, 1_000_000);
        let mut kappa: f64 = 0.0;
        for j in 0..=steps {
            let p = [
                (mu[0] * scale).powu(j as u32),
                (mu[1] * scale).powu(j as u32),
            ];
            // F^j = V diag(p) V^-1, V = [v0 v1], V^-1 = [v1[1] -v1[0]; -v0[1] v0[0]] / det_v.
            let inv = [
                [v1[1] / det_v, -v1[0] / det_v],
                [-v0[1] / det_v, v0[0] / det_v],
            ];
            let vm = [[v0[0], v1[0]], [v0[1], v1[1]]];
            let mut row = [Complex::new(0.0, 0.0); 2];
            for (c, r) in row.iter_mut().enumerate() {
                // (C F^j)_c with C = [1 0]: sum_k vm[0][k] p[k] inv[k][c].
                *r = vm[0][0] * p[0] * inv[0][c] + vm[0][1] * p[1] * inv[1][c];
            }
            let cw = [
                row[0].re * w_inv[(0, 0)] + row[1].re * w_inv[(1, 0)],
                row[0].re * w_inv[(0, 1)] + row[1].re * w_inv[(1, 1)],
            ];
            kappa = kappa.max(cw[0].hypot(cw[1]));
        }
        kappa
    }

    #[test]
    fn kappa_matches_a_renormalised_reference() {
        let exo = Exosystem::harmonic(2.0 * core::f64::consts::PI);
        for t in [0.01, 0.04, 0.05, 0.06, 0.1, 0.15] {
            let d = ObserverDesign::new(&exo, &paper_poles(), t).unwrap();
            let (k, r) = (d.kappa(&exo), kappa_reference(&d, &exo));
            assert!(
                (k - r).abs() <= 1e-9 * r,
                "T = {t}: kappa {k} vs reference {r}"
            );
        }
    }

    #[test]
    fn bias_harmonic_design_places_three_poles() {
        let omega = 2.0 * core::f64::consts::PI;
        let exo = Exosystem::bias_harmonic(omega);
        let h = paper_poles();
        let poles = [h[0], h[1], Complex::new(h[0].re, 0.0)];
        for &t in &[0.001, 0.01, 0.1] {
            let d = ObserverDesign::new(&exo, &poles, t).unwrap();
            for e in to_dmatrix(&d.f).complex_eigenvalues().iter() {
                assert!((e.norm() - (-d.rate * t).exp()).abs() < 1e-7, "T={t}: {e}");
            }
        }
    }

    #[test]
    fn each_exosystem_keeps_the_inverse_of_its_weight() {
        let omega = 3.0;
        let h = Exosystem::harmonic(omega);
        let b = Exosystem::bias_harmonic(omega);
        let c = Exosystem::constant();
        assert!((h.weight * h.weight_inv - SMatrix::<f64, 2, 2>::identity()).norm() < 1e-15);
        assert!((b.weight * b.weight_inv - SMatrix::<f64, 3, 3>::identity()).norm() < 1e-15);
        assert!((c.weight * c.weight_inv - SMatrix::<f64, 1, 1>::identity()).norm() < 1e-15);
    }

    #[test]
    fn aliased_sampling_is_refused() {
        let omega = 2.0 * core::f64::consts::PI;
        let exo = Exosystem::harmonic(omega);
        for t in [0.5, 0.5 * 1.009, 0.5 * 0.991, 1.0] {
            let e = ObserverDesign::new(&exo, &paper_poles(), t).unwrap_err();
            assert!(e.to_string().contains("not observable"), "{e}");
        }
        assert!(ObserverDesign::new(&exo, &paper_poles(), 0.5 * 1.02).is_ok());
    }

    /// The forecast of d' against the true rate of a bias plus harmonic, at points inside
    /// every hold of the next 60, after the observer ran on measured integrals carrying
    /// quadrature noise within q (so that the envelope's noise floor, not only its decaying
    /// part, is in the forecast's error). The forecast must also be useful: over the first hold
    /// it is at most a quarter of the class's `[-dd_max, dd_max]` in most runs.
    #[test]
    fn the_rate_forecast_bounds_the_true_rate_over_every_hold_ahead() {
        let omega = 2.0 * core::f64::consts::PI;
        let exo = Exosystem::bias_harmonic(omega);
        let h = paper_poles();
        let poles = [h[0], h[1], Complex::new(h[0].re, 0.0)];
        let period = 0.01;
        let obs0 = DisturbanceObserver::new(exo, poles, period, SVector::zeros()).unwrap();
        let d = obs0.design;
        let class = [100.0, 200.0, 0.0, 0.0];
        let dd_max = omega * class[1];
        let mut seed = 11u64;
        let mut uniform = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut checked, mut narrow) = (0, 0);
        for run in 0..40 {
            let (amp, phase) = (class[1] * uniform(), std::f64::consts::TAU * uniform());
            let bias = class[0] * (2.0 * uniform() - 1.0);
            let mut xi = vector![bias, amp * phase.cos(), -omega * amp * phase.sin()];
            let mut obs = obs0.clone();
            let mut env = ErrorEnvelope::<3>::new(class);
            // Up to 0.01 kg of d per hold of 0.01 s.
            let q = 1e-4 * uniform();
            let steps = 50 + (uniform() * 400.0) as usize;
            for _ in 0..steps {
                let noise = q * (2.0 * uniform() - 1.0);
                obs.xi_hat = obs.advanced(&d, Some((d.c_gamma * xi)[0] + noise));
                env = env.advanced(&exo, &d.f, &d.k, (q, 0.0)).unwrap();
                xi = d.phi * xi;
            }
            let forecast = RateForecast::new(&exo, &d.phi, &obs.xi_hat, &env, &class);
            let mut holds = forecast.holds();
            let hold = period * (1.0 + 1e-6);
            for i in 0..60 {
                let slack = period * 1e-6 * i as f64;
                let rate = holds.next_hold(hold, slack);
                if i == 0 && rate.width() < 0.25 * (2.0 * dd_max) {
                    narrow += 1;
                }
                for k in 0..=8 {
                    let t = i as f64 * period + k as f64 / 8.0 * hold;
                    let (c, s) = ((omega * t).cos(), (omega * t).sin());
                    let true_rate = -omega * xi[1] * s + xi[2] * c;
                    assert!(
                        rate.contains(true_rate),
                        "run {run}, hold {i}, t {t}: d' = {true_rate} outside {rate:?}"
                    );
                    checked += 1;
                }
            }
        }
        assert!(
            checked > 20_000 && narrow >= 30,
            "{checked} points, {narrow} narrow"
        );
    }

    /// At the largest error the envelope allows in the rate's direction (the harmonic block's
    /// error `(0, +-omega r)`, on the boundary of `|W_b e_b| <= r_b`) the forecast of the first
    /// hold still holds the true rate, and at the sample itself reaches no further than that
    /// rate: its error term is the envelope's, not a multiple of it.
    #[test]
    fn the_rate_forecast_is_tight_at_the_largest_error_the_envelope_allows() {
        let omega = 2.0 * core::f64::consts::PI;
        let exo = Exosystem::bias_harmonic(omega);
        let period = 0.01;
        let (step, _) = exosystem_flow(&exo, period);
        let class = [100.0, 200.0, 0.0, 0.0];
        for (r_bias, r_harm) in [(5.0, 3.0), (50.0, 40.0), (0.0, 0.5)] {
            let env = ErrorEnvelope::<3>::new([r_bias, r_harm, 0.0, 0.0]);
            for sign in [-1.0, 1.0] {
                let xi_hat = vector![20.0, 60.0, -400.0];
                let xi = xi_hat + vector![0.0, 0.0, sign * omega * r_harm];
                let forecast = RateForecast::new(&exo, &step, &xi_hat, &env, &class);
                // At the sample itself (a hold of length 0) the bound is the error alone.
                let at_sample = forecast.holds().next_hold(0.0, 0.0);
                let true_rate = xi[2];
                assert!(
                    at_sample.contains(true_rate),
                    "{true_rate} outside {at_sample:?}"
                );
                let beyond = if sign > 0.0 {
                    at_sample.hi - true_rate
                } else {
                    true_rate - at_sample.lo
                };
                assert!(
                    beyond <= 1e-6 * omega * r_harm + 1e-6,
                    "r = {r_harm}: the bound reaches {beyond} beyond the worst rate"
                );
                // Over the hold the true rate stays inside.
                let over_hold = forecast.holds().next_hold(period, 0.0);
                for k in 0..=8 {
                    let t = k as f64 / 8.0 * period;
                    let (c, s) = ((omega * t).cos(), (omega * t).sin());
                    let rate = -omega * xi[1] * s + xi[2] * c;
                    assert!(
                        over_hold.contains(rate),
                        "t {t}: {rate} outside {over_hold:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn envelope_bounds_the_error_under_mixed_steps_and_predictions() {
        // Exact disturbance integrals, steps in [0.3, 1] T, every fifth hold prediction-only.
        let omega = 2.0 * core::f64::consts::PI;
        let exo = Exosystem::bias_harmonic(omega);
        let h = paper_poles();
        let poles = [h[0], h[1], Complex::new(h[0].re, 0.0)];
        let mut obs = DisturbanceObserver::new(exo, poles, 0.1, SVector::zeros()).unwrap();
        let mut xi = vector![80.0, 150.0, -300.0];
        let mut env = ErrorEnvelope::<3>::new([100.0, 200.0, 0.0, 0.0]);
        let mut seed = 7u64;
        for k in 0..400 {
            let e = (exo.c * (xi - obs.xi_hat))[0].abs();
            let b = env.bound(&exo);
            assert!(e <= b, "k={k}: |e| = {e} > bound {b}");
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let dt = 0.1 * (0.3 + 0.7 * ((seed >> 11) as f64 / (1u64 << 53) as f64));
            let (d, new) = obs.design_for(dt).unwrap();
            if new {
                obs.remember(d);
            }
            let predict = k % 5 == 4;
            let y = (!predict).then(|| (d.c_gamma * xi)[0]);
            obs.xi_hat = obs.advanced(&d, y);
            env = if predict {
                env.advanced(&exo, &d.phi, &SVector::zeros(), (0.0, 0.0))
                    .unwrap()
            } else {
                env.advanced(&exo, &d.f, &d.k, (0.0, 0.0)).unwrap()
            };
            xi = d.phi * xi;
        }
        assert!(
            env.bound(&exo) < 1e-3,
            "the envelope decays: {}",
            env.bound(&exo)
        );
    }

    #[test]
    fn envelope_carries_each_holds_quadrature_noise() {
        // Zero initial error, every measured integral off by +q: the error settles at a nonzero
        // level that only the per-hold noise term of the envelope bounds.
        let omega = 2.0 * core::f64::consts::PI;
        let exo = Exosystem::bias_harmonic(omega);
        let h = paper_poles();
        let poles = [h[0], h[1], Complex::new(h[0].re, 0.0)];
        let mut xi = vector![50.0, 100.0, 0.0];
        let mut obs = DisturbanceObserver::new(exo, poles, 0.01, xi).unwrap();
        let mut env = ErrorEnvelope::<3>::new([0.0; MAX_BLOCKS]);
        let q = 1e-3;
        let d = obs.design;
        let mut worst: f64 = 0.0;
        for k in 0..500 {
            let y = (d.c_gamma * xi)[0] + q;
            obs.xi_hat = obs.advanced(&d, Some(y));
            env = env.advanced(&exo, &d.f, &d.k, (q, 0.0)).unwrap();
            xi = d.phi * xi;
            let e = (exo.c * (xi - obs.xi_hat))[0].abs();
            worst = worst.max(e);
            assert!(
                e <= env.bound(&exo),
                "k = {k}: |e| = {e} > {}",
                env.bound(&exo)
            );
        }
        assert!(worst > 1e-3, "the noise moves the estimate: {worst}");
    }

    #[test]
    fn a_rebase_keeps_the_noise_of_its_hold() {
        // |C e| after one hold with zero initial error, K = e1, |n| <= 1 is exactly |n| <= 1;
        // the hold's map forces a rebase (m_hat becomes ill-conditioned).
        let exo = Exosystem::harmonic(1.0);
        let env = ErrorEnvelope::<2>::new([0.0; MAX_BLOCKS]);
        let f = SMatrix::<f64, 2, 2>::new(1.0, 0.0, 0.0, 1e-9);
        let k = vector![1.0, 0.0];
        let next = env.advanced(&exo, &f, &k, (1.0, 0.0)).unwrap();
        assert!(
            (next.m_hat * (Q2_SQRT)).is_identity(1e-12),
            "rebased: {:?}",
            next.m_hat
        );
        assert!(
            next.bound(&exo) >= 1.0,
            "bound {} < sup |C e| = 1",
            next.bound(&exo)
        );
        assert!(next.bound(&exo) < 1.0 + 1e-6);
    }

    const Q2_SQRT: f64 = core::f64::consts::SQRT_2;

    /// The envelope against the exact worst case of the error recursion `e_{k+1} = F_k e_k -
    /// K_k n_k + w_k`, `|n_k| <= q_k`, `|w_k| <= p_k`, from `|W_b e_0,b| <= r_b`:
    /// `sup |C e_N| = sum_b |(C Phi_N0 W^-1)_b| r_b + sum_k (|C Phi_N,k+1 K_k| q_k + |C
    /// Phi_N,k+1| p_k)`, over random maps (some nearly singular, so that the envelope rebases,
    /// as variable steps make it), gains and noise, for Q = 2 and 3. The bound must be above the
    /// supremum at every step: a rebase that drops part of its set or of its hold's noise (the
    /// sqrt(Q) of `m_hat^-1 = sqrt(Q) I`) falls below it where K lines up with C.
    fn envelope_bounds_the_worst_case<const Q: usize>(exo: Exosystem<Q>, seed: u64) -> usize {
        let mut rng = crate::model::check::Rng::new(seed);
        let mut rebases = 0;
        for _ in 0..40 {
            let radii: [f64; MAX_BLOCKS] = core::array::from_fn(|_| {
                if rng.unit() < 0.3 {
                    0.0
                } else {
                    rng.range(0.0, 10.0)
                }
            });
            let mut env = ErrorEnvelope::<Q>::new(radii);
            // Phi_N,k+1 applied to each hold's noise directions, and Phi_N0 W^-1.
            let mut initial = exo.weight_inv;
            let mut noise: Vec<(SVector<f64, Q>, f64, f64)> = Vec::new();
            let mut maps: Vec<SMatrix<f64, Q, Q>> = Vec::new();
            for step in 0..60 {
                let mut f = SMatrix::<f64, Q, Q>::from_fn(|_, _| rng.range(-1.0, 1.0));
                if rng.unit() < 0.2 {
                    // Nearly singular along a random direction.
                    let dir = SVector::<f64, Q>::from_fn(|_, _| rng.range(-1.0, 1.0)).normalize();
                    f -= (f * dir) * dir.transpose() * (1.0 - 1e-9);
                }
                let k = if rng.unit() < 0.3 {
                    exo.c.transpose() * rng.range(-2.0, 2.0)
                } else {
                    SVector::<f64, Q>::from_fn(|_, _| rng.range(-1.0, 1.0))
                };
                let (q, p) = (
                    rng.range(0.0, 1.0),
                    if rng.unit() < 0.5 {
                        0.0
                    } else {
                        rng.range(0.0, 0.5)
                    },
                );
                let before = env;
                env = env.advanced(&exo, &f, &k, (q, p)).unwrap();
                rebases += (env.m_hat != (f * before.m_hat) / (f * before.m_hat).norm()) as usize;
                initial = f * initial;
                for m in &mut maps {
                    *m = f * *m;
                }
                maps.push(SMatrix::identity());
                noise.push((k, q, p));
                let c = exo.c;
                let from_initial: f64 = exo
                    .blocks
                    .iter()
                    .zip(&radii)
                    .map(|(&(start, len), r)| (c * initial).columns(start, len).norm() * r)
                    .sum();
                let from_noise: f64 = maps
                    .iter()
                    .zip(&noise)
                    .map(|(m, (k, q, p))| (c * m * k)[0].abs() * q + (c * m).norm() * p)
                    .sum();
                let sup = from_initial + from_noise;
                let bound = env.bound(&exo);
                assert!(
                    bound >= sup * (1.0 - 1e-9),
                    "step {step}: bound {bound} below the worst case {sup}"
                );
            }
        }
        rebases
    }

    #[test]
    fn the_envelope_bounds_the_worst_case_error_through_its_rebases() {
        let omega = 2.0 * core::f64::consts::PI;
        let rebases = envelope_bounds_the_worst_case(Exosystem::harmonic(omega), 3)
            + envelope_bounds_the_worst_case(Exosystem::bias_harmonic(omega), 4);
        assert!(rebases > 50, "{rebases} rebases");
    }

    #[test]
    fn a_step_too_short_to_observe_the_model_only_predicts() {
        let exo = Exosystem::bias_harmonic(2.0 * core::f64::consts::PI);
        let h = paper_poles();
        let poles = [h[0], h[1], Complex::new(h[0].re, 0.0)];
        let obs = DisturbanceObserver::new(exo, poles, 0.01, SVector::zeros()).unwrap();
        for dt in [1e-13, 1e-9, 1e-6] {
            let (d, _) = obs.design_for(dt).unwrap();
            assert!(d.predicts_only, "dt = {dt}");
            assert_eq!(d.k, SVector::<f64, 3>::zeros());
            assert!((d.phi - SMatrix::<f64, 3, 3>::identity()).norm() < 1e-4);
        }
        let (d, _) = obs.design_for(0.005).unwrap();
        assert!(!d.predicts_only);
    }
}
