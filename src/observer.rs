//! The nonlinear disturbance observer (8) and its sampled-data implementation.
//!
//! Continuous form (8): `z' = (A - s g2 C) z + A r(x) - s (g2 C r(x) + f + g1 u)`, `xi_hat = z + r(x)`,
//! whose error obeys (9): `e_xi' = (A - s g2 C) e_xi`. In `xi_hat` coordinates (8) reads
//! `xi_hat' = A xi_hat + L (d - C xi_hat)`, `L = s g2`, and the disturbance enters only through
//! `s x' = s (f + g1 u) + L d`.
//!
//! Sampled scheme (a controller sees x only at samples). Over one hold `[t_k, t_k + T]`:
//! - the increment of r gives the integral of the disturbance exactly:
//!   `L y_k = r(x_{k+1}) - r(x_k) - int s (f + g1 u_k) dt`, `y_k = int d dt = C Gamma xi_k`,
//!   with `Gamma = int_0^T exp(A s) ds`; the drag integral is taken by the trapezoidal rule, the
//!   scheme's only approximation (local error O(T^3), a floor far below the disturbance);
//! - the exosystem (7) is propagated exactly: `xi_{k+1} = Phi xi_k`, `Phi = exp(A T)`;
//! - the correction `xi_hat_{k+1} = Phi xi_hat_k + K (y_k - C Gamma xi_hat_k)` uses the gain K that
//!   places the poles of the error map `F = Phi - K C Gamma` at `exp(lambda_i T)`, lambda_i the
//!   eigenvalues of (9). So the sampled error decays exactly at the rate (9) predicts, at every T
//!   (an Euler or sub-stepped integration of (8) with the paper's gains does not: it diverges near
//!   T = 0.1 s).
//!
//! Error bound (replaces the paper's constant e_max, SPEC section 2): at samples,
//! `|e_k| <= kappa * eps0 * exp(-beta_e t_k)`, with `eps0` a declared bound on the initial error
//! in the exosystem's invariant norm `|W e_xi(0)|` and `kappa = sup_j |C F^j W^-1| exp(beta_e j T)`.

use nalgebra::{DMatrix, RowSVector, SMatrix, SVector};

use crate::model::{ControlAffine, ObserverGain};

/// Disturbance model (7): `xi' = A xi`, `d = C xi`, and a weight W such that |W xi| is invariant
/// (or non-increasing) along (7), so that "|d| <= d_max" reads "|W xi| <= d_max".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Exosystem<const Q: usize> {
    pub a: SMatrix<f64, Q, Q>,
    pub c: RowSVector<f64, Q>,
    pub weight: SMatrix<f64, Q, Q>,
}

impl Exosystem<2> {
    /// Harmonic disturbance of angular frequency `omega`: `xi = [d, d']`, `A = [0 1; -omega^2 0]`,
    /// `C = [1 0]` (31); the invariant norm is the amplitude `sqrt(d^2 + (d'/omega)^2)`.
    pub fn harmonic(omega: f64) -> Self {
        Self {
            a: SMatrix::<f64, 2, 2>::new(0.0, 1.0, -omega * omega, 0.0),
            c: RowSVector::<f64, 2>::new(1.0, 0.0),
            weight: SMatrix::<f64, 2, 2>::new(1.0, 0.0, 0.0, 1.0 / omega),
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
        }
    }
}

/// The discrete observer for one sampling period.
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
    /// Decay rate of (9): `-max Re eig(A - L C)` (the paper's beta_e when chosen consistently).
    pub rate: f64,
    /// Transient constant of the error bound (module docs).
    pub kappa: f64,
    /// `sum_j |C F^j K|`: gain from a per-hold error in the disturbance integral to |e|.
    pub noise_gain: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ObserverError {
    NotObservable,
    NotStable(f64),
    BadPeriod(f64),
}

impl core::fmt::Display for ObserverError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NotObservable => write!(
                f,
                "the disturbance model is not observable through the integral of d over one period"
            ),
            Self::NotStable(r) => write!(
                f,
                "the observer error dynamics (9) are not exponentially stable (decay rate {r})"
            ),
            Self::BadPeriod(t) => write!(f, "sampling period {t} must be finite and > 0"),
        }
    }
}

fn to_dmatrix<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_fn(R, C, |i, j| m[(i, j)])
}

impl<const Q: usize> ObserverDesign<Q> {
    /// Designs the sampled observer for `exo`, observer injection `l = s g2`, and `period`.
    pub fn new(
        exo: &Exosystem<Q>,
        l: &SVector<f64, Q>,
        period: f64,
    ) -> Result<Self, ObserverError> {
        if !(period.is_finite() && period > 0.0) {
            return Err(ObserverError::BadPeriod(period));
        }
        let m = exo.a - l * exo.c;
        let rate = -to_dmatrix(&m)
            .complex_eigenvalues()
            .iter()
            .map(|e| e.re)
            .fold(f64::NEG_INFINITY, f64::max);
        if !(rate > 0.0) {
            return Err(ObserverError::NotStable(rate));
        }
        // Phi and Gamma from exp([[A, I], [0, 0]] T).
        let mut aug = DMatrix::<f64>::zeros(2 * Q, 2 * Q);
        aug.view_mut((0, 0), (Q, Q))
            .copy_from(&to_dmatrix(&(exo.a * period)));
        aug.view_mut((0, Q), (Q, Q)).fill_with_identity();
        aug.view_mut((0, Q), (Q, Q)).scale_mut(period);
        let e = aug.exp();
        let phi = SMatrix::<f64, Q, Q>::from_fn(|i, j| e[(i, j)]);
        let gamma = SMatrix::<f64, Q, Q>::from_fn(|i, j| e[(i, Q + j)]);
        let c_gamma = exo.c * gamma;
        // Desired characteristic polynomial: that of exp(M T) (Faddeev-LeVerrier).
        let target = to_dmatrix(&(m * period)).exp();
        let target = SMatrix::<f64, Q, Q>::from_fn(|i, j| target[(i, j)]);
        let coeffs = char_poly(&target);
        // Ackermann: K = p(Phi) O^-1 e_Q, O = [H; H Phi; ...], H = C Gamma.
        let mut obs = SMatrix::<f64, Q, Q>::zeros();
        let mut row = c_gamma;
        for i in 0..Q {
            obs.set_row(i, &row);
            row *= phi;
        }
        let obs_inv = obs.try_inverse().ok_or(ObserverError::NotObservable)?;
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
        let (kappa, noise_gain) = transient_constant(&f, &k, &exo.c, &exo.weight, rate, period);
        Ok(Self {
            period,
            phi,
            c_gamma,
            k,
            f,
            rate,
            kappa,
            noise_gain,
        })
    }
}

/// Coefficients `[c_0, ..., c_{Q-1}, 1]` of det(lambda I - E) (Faddeev-LeVerrier).
fn char_poly<const Q: usize>(e: &SMatrix<f64, Q, Q>) -> Vec<f64> {
    let mut c = vec![0.0; Q + 1];
    c[Q] = 1.0;
    let mut mk = SMatrix::<f64, Q, Q>::zeros();
    for k in 1..=Q {
        mk = e * mk + SMatrix::<f64, Q, Q>::identity() * c[Q - k + 1];
        c[Q - k] = -(e * mk).trace() / k as f64;
    }
    c
}

/// `(sup_j |C F^j W^-1| exp(rate j T), sum_j |C F^j K|)` over a horizon of at least 10 s and 1000
/// samples. For the designed F (eigenvalues of modulus exp(-rate T)) the normalised sequence is
/// bounded and almost periodic, so the horizon covers its supremum, and the sum's tail is below
/// exp(-10 rate) of its head.
fn transient_constant<const Q: usize>(
    f: &SMatrix<f64, Q, Q>,
    k: &SVector<f64, Q>,
    c: &RowSVector<f64, Q>,
    weight: &SMatrix<f64, Q, Q>,
    rate: f64,
    period: f64,
) -> (f64, f64) {
    let w_inv = weight.try_inverse().unwrap_or_else(SMatrix::identity);
    let decay = (-rate * period).exp();
    let steps = ((10.0 / period).ceil() as usize).clamp(1000, 1_000_000);
    let mut cf = *c; // C F^j
    let mut scale = 1.0; // exp(rate j T)
    let mut kappa: f64 = (c * w_inv).norm();
    let mut noise_gain = 0.0;
    for _ in 0..steps {
        noise_gain += (cf * k)[0].abs();
        cf *= f;
        scale /= decay;
        kappa = kappa.max((cf * w_inv).norm() * scale);
    }
    (kappa, noise_gain)
}

/// The sampled disturbance observer: an estimate `xi_hat_k` updated once per sample.
#[derive(Clone, Debug, PartialEq)]
pub struct DisturbanceObserver<const Q: usize> {
    pub exo: Exosystem<Q>,
    pub l: SVector<f64, Q>,
    pub design: ObserverDesign<Q>,
    pub xi_hat: SVector<f64, Q>,
}

impl<const Q: usize> DisturbanceObserver<Q> {
    pub fn new(
        exo: Exosystem<Q>,
        l: SVector<f64, Q>,
        period: f64,
        xi_hat0: SVector<f64, Q>,
    ) -> Result<Self, ObserverError> {
        Ok(Self {
            design: ObserverDesign::new(&exo, &l, period)?,
            exo,
            l,
            xi_hat: xi_hat0,
        })
    }

    /// Current disturbance estimate `d_hat = C xi_hat`.
    pub fn d_hat(&self) -> f64 {
        (self.exo.c * self.xi_hat)[0]
    }

    /// Bound on the error of [`Self::disturbance_integral`] over a hold of `dt` from `x`: the
    /// trapezoidal rule's `dt^3 / 12 |s (f + g1 u)''|`, mapped through `L^T / |L|^2`.
    pub fn quadrature_error_bound<const N: usize, M, G>(
        &self,
        model: &M,
        gain: &G,
        x: &SVector<f64, N>,
        w: &M::Exo,
        dt: f64,
        (d_max, dd_max): (f64, f64),
    ) -> f64
    where
        M: ControlAffine<N>,
        G: ObserverGain<N, Q>,
    {
        let curv = model.drift_curvature_bound(x, w, dt, d_max, dd_max);
        let s = gain.s(x);
        let weighted: f64 = (0..N).map(|i| s.column(i).norm() * curv[i]).sum();
        dt.powi(3) / 12.0 * weighted / self.l.norm()
    }

    /// Integral of d over a hold, recovered from two samples and the held input (module docs).
    pub fn disturbance_integral<const N: usize, M, G>(
        &self,
        model: &M,
        gain: &G,
        (x0, w0): (&SVector<f64, N>, &M::Exo),
        (x1, w1): (&SVector<f64, N>, &M::Exo),
        u_held: f64,
        dt: f64,
    ) -> f64
    where
        M: ControlAffine<N>,
        G: ObserverGain<N, Q>,
    {
        let drift =
            |x: &SVector<f64, N>, w: &M::Exo| gain.s(x) * (model.f(x, w) + model.g1(x) * u_held);
        let known = (drift(x0, w0) + drift(x1, w1)) * (0.5 * dt);
        let dr = gain.r(x1) - gain.r(x0);
        self.l.dot(&(dr - known)) / self.l.norm_squared()
    }

    /// Advances the estimate over one hold of `dt` seconds from sample `0` to sample `1`.
    pub fn update<const N: usize, M, G>(
        &mut self,
        model: &M,
        gain: &G,
        sample0: (&SVector<f64, N>, &M::Exo),
        sample1: (&SVector<f64, N>, &M::Exo),
        u_held: f64,
        dt: f64,
    ) -> Result<(), ObserverError>
    where
        M: ControlAffine<N>,
        G: ObserverGain<N, Q>,
    {
        if (dt - self.design.period).abs() > 1e-9 * self.design.period {
            self.design = ObserverDesign::new(&self.exo, &self.l, dt)?;
        }
        let y = self.disturbance_integral(model, gain, sample0, sample1, u_held, dt);
        let d = &self.design;
        let innovation = y - (d.c_gamma * self.xi_hat)[0];
        self.xi_hat = d.phi * self.xi_hat + d.k * innovation;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::vector;

    fn paper_l() -> SVector<f64, 2> {
        vector![3363.9, 16819.5] * (9.81 / 1650.0)
    }

    #[test]
    fn error_map_has_the_continuous_poles_at_every_period() {
        let exo = Exosystem::harmonic(2.0 * std::f64::consts::PI);
        for &t in &[0.001, 0.01, 0.05, 0.1, 0.2] {
            let d = ObserverDesign::new(&exo, &paper_l(), t).unwrap();
            assert!((d.rate - 10.0).abs() < 1e-3, "rate {}", d.rate);
            let eig = to_dmatrix(&d.f).complex_eigenvalues();
            for e in eig.iter() {
                assert!(
                    (e.norm() - (-d.rate * t).exp()).abs() < 1e-9,
                    "T={t}: |eig| {}",
                    e.norm()
                );
            }
            assert!(d.kappa >= 1.0 && d.kappa < 10.0, "kappa {}", d.kappa);
        }
    }

    #[test]
    fn sampled_error_decays_at_the_rate_of_9_and_within_the_bound() {
        // Exact exosystem trajectory fed as the disturbance integral: the error follows F^k.
        let exo = Exosystem::harmonic(2.0 * std::f64::consts::PI);
        let t = 0.01;
        let d = ObserverDesign::new(&exo, &paper_l(), t).unwrap();
        let mut xi = vector![200.0, 0.0];
        let mut xi_hat = vector![0.0, 0.0];
        let eps0 = (exo.weight * (xi - xi_hat)).norm();
        let mut errs = Vec::new();
        for k in 0..200 {
            let e = (exo.c * (xi - xi_hat))[0].abs();
            let bound = d.kappa * eps0 * (-d.rate * t * k as f64).exp();
            assert!(e <= bound * (1.0 + 1e-9), "k={k}: |e|={e} > bound {bound}");
            errs.push((xi - xi_hat).norm());
            let y = (d.c_gamma * xi)[0];
            xi_hat = d.phi * xi_hat + d.k * (y - (d.c_gamma * xi_hat)[0]);
            xi = d.phi * xi;
        }
        // Envelope rate: over 1 s (100 samples) the error vector shrinks by about exp(-10).
        let ratio = errs[150] / errs[50];
        assert!((ratio.ln() + 10.0).abs() < 1.0, "ln ratio {}", ratio.ln());
    }
}
