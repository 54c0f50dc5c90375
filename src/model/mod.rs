//! Control-affine systems (1): `x' = f(x) + g1(x) u + g2(x) d`, with a barrier `h` (2) and a CLF `V`.
//!
//! A model is declared once; the Lie derivatives used by every controller follow from it. A second
//! plant is a second file implementing [`ControlAffine`] and [`ObserverGain`].

pub mod acc;

use nalgebra::{SMatrix, SVector};

/// Lie derivatives of `h` and `V` at one state (Section III).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LieDerivatives {
    pub h: f64,
    pub lf_h: f64,
    pub lg1_h: f64,
    pub lg2_h: f64,
    pub v: f64,
    pub lf_v: f64,
    pub lg1_v: f64,
}

/// Bounds over the set R(x_k, T) reachable in one sampling period (Theorem 2, (20)).
///
/// `lip_h` is the Lipschitz constant of `h` itself; the controller multiplies it by `beta_c` to get
/// the paper's `l3`. `pi` is the paper's Pi(x_k) over the coordinates that h, V and the Lie
/// derivatives depend on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReachableBounds {
    /// Pi(x_k) (20): sup of |f + g1 u + g2 d| over R(x_k, T), U and D.
    pub pi: f64,
    /// l1: Lipschitz constant of `Lf h` on R(x_k, T).
    pub l1: f64,
    /// l2: Lipschitz constant of `Lg1 h` on R(x_k, T).
    pub l2: f64,
    /// Lipschitz constant of `h` on R(x_k, T) (l3 = beta_c * lip_h).
    pub lip_h: f64,
    /// l4: Lipschitz constant of `Lg1 h k_d d = -Lg2 h d` on R(x_k, T) for |d| <= d_max.
    pub l4: f64,
}

/// A control-affine system (1) with scalar input and scalar disturbance, a safe set (2) and a CLF.
///
/// `Exo` carries measured exogenous signals the model needs besides the state (for the ACC, the lead
/// vehicle's speed).
pub trait ControlAffine<const N: usize> {
    type Exo: Copy + core::fmt::Debug;

    fn f(&self, x: &SVector<f64, N>, w: &Self::Exo) -> SVector<f64, N>;
    fn g1(&self, x: &SVector<f64, N>) -> SVector<f64, N>;
    fn g2(&self, x: &SVector<f64, N>) -> SVector<f64, N>;
    /// Barrier function h (2).
    fn h(&self, x: &SVector<f64, N>, w: &Self::Exo) -> f64;
    fn grad_h(&self, x: &SVector<f64, N>, w: &Self::Exo) -> SVector<f64, N>;
    /// Control Lyapunov function V (16).
    fn clf(&self, x: &SVector<f64, N>, w: &Self::Exo) -> f64;
    fn grad_clf(&self, x: &SVector<f64, N>, w: &Self::Exo) -> SVector<f64, N>;
    /// Reference input u_ref of the QP (17).
    fn u_ref(&self, x: &SVector<f64, N>, w: &Self::Exo) -> f64;
    /// Applied-input set Omega_0 = [u_min, u_max].
    fn input_bounds(&self) -> (f64, f64);
    /// Compensation gain of (10), with g1 k_d = -g2.
    fn k_d(&self, x: &SVector<f64, N>) -> f64;
    /// Lipschitz and reachable-set bounds of Theorem 2 for a hold of `period` seconds from `x`,
    /// any applied input in `input_bounds()` and any |d| <= `d_max`.
    fn reachable_bounds(
        &self,
        x: &SVector<f64, N>,
        w: &Self::Exo,
        period: f64,
        d_max: f64,
    ) -> ReachableBounds;

    /// Componentwise bound on |d^2/dt^2 (f(x(t)) + g1(x(t)) u)| along a hold from `x` with u
    /// constant, |d| <= d_max, |d'| <= dd_max: the curvature that limits the observer's quadrature.
    fn drift_curvature_bound(
        &self,
        x: &SVector<f64, N>,
        w: &Self::Exo,
        period: f64,
        d_max: f64,
        dd_max: f64,
    ) -> SVector<f64, N>;

    /// Lie derivatives of h and V along f, g1, g2.
    fn lie(&self, x: &SVector<f64, N>, w: &Self::Exo) -> LieDerivatives {
        let dh = self.grad_h(x, w);
        let dv = self.grad_clf(x, w);
        let (f, g1, g2) = (self.f(x, w), self.g1(x), self.g2(x));
        LieDerivatives {
            h: self.h(x, w),
            lf_h: dh.dot(&f),
            lg1_h: dh.dot(&g1),
            lg2_h: dh.dot(&g2),
            v: self.clf(x, w),
            lf_v: dv.dot(&f),
            lg1_v: dv.dot(&g1),
        }
    }
}

/// The observer gain function r(x) of (8) and its Jacobian s(x) = dr/dx.
pub trait ObserverGain<const N: usize, const Q: usize> {
    fn r(&self, x: &SVector<f64, N>) -> SVector<f64, Q>;
    fn s(&self, x: &SVector<f64, N>) -> SMatrix<f64, Q, N>;
}

/// Largest |a + b t + c t^2| over t in [lo, hi].
pub fn max_abs_quadratic(a: f64, b: f64, c: f64, lo: f64, hi: f64) -> f64 {
    let p = |t: f64| (a + b * t + c * t * t).abs();
    let mut m = p(lo).max(p(hi));
    if c != 0.0 {
        let t = -b / (2.0 * c);
        if t > lo && t < hi {
            m = m.max(p(t));
        }
    }
    m
}
