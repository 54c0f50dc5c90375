//! The sampled-data margin phi(x_k, T) of (21), with every term derived for the implementation.
//!
//! Over a hold `t in [t_k, t_k + T)` with `u_k = u_bar_k + k_d d_hat_k` and `|x - x_k| <= T Pi` (20),
//! `h'(x) = Lf h(x) + Lg1 h(x) u_k + Lg2 h(x) d(t)` differs from
//! `Lf h(x_k) + Lg1 h(x_k) u_bar_k + Lg2 h(x_k) (e_k + d(t) - d_k)` by at most
//! `(l1 + l2 u_max + l4) Pi T` (Theorem 2, with `g1 k_d = -g2`), and `-beta_c h(x_k)` exceeds
//! `-beta_c h(x)` by at most `l3 Pi T`. Two terms complete the paper's phi:
//! - `l5 T`, the change of the error envelope over the hold (25), with the decaying bound
//!   `e_bar(t) = kappa eps0 exp(-beta_e t)` in place of the constant e_max:
//!   `beta (beta_e - beta_c / 2) e_bar_k^2 (1 - exp(-2 beta_e T))`;
//! - `|Lg2 h(x_k)| e_floor`: the sampled observer's error is `e_k = C F^k e_xi(0)` (decaying, taken
//!   through Young's inequality as in Theorem 1) plus the response to its quadrature error
//!   (bounded by e_floor, taken linearly);
//! - the term Theorem 2's proof drops: the compensation `k_d d_hat_k` is held while d moves, leaving
//!   `Lg2 h(x_k) (d(t) - d_k)`, bounded by `|Lg2 h(x_k)| dd_max T`.
//!
//! With `h_e = h - beta e_bar^2 / 2` and Young's inequality on `Lg2 h(x_k) e_k` (|e_k| <= e_bar_k),
//! constraint (21) with this phi gives `h_e' >= -beta_c h_e` on the whole hold, hence h >= h_e >= 0
//! between samples once `h_e(x_0, 0) > 0`.

use crate::model::ReachableBounds;

/// The terms of phi(x_k, T), each in units of h' (m/s for the ACC).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MarginTerms {
    /// `(l1 + l2 u_max + l3 + l4) Pi T`.
    pub lipschitz: f64,
    /// `l5 T`: decay of the error envelope over the hold.
    pub error_decay: f64,
    /// `|Lg2 h(x_k)| dd_max T`: the disturbance moving under the held compensation.
    pub held_disturbance: f64,
    /// `|Lg2 h(x_k)| e_floor`: the non-decaying part of the error bound (observer quadrature).
    pub observer_floor: f64,
}

impl MarginTerms {
    pub fn total(&self) -> f64 {
        self.lipschitz + self.error_decay + self.held_disturbance + self.observer_floor
    }
}

/// Inputs of phi besides the reachable-set bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarginInputs {
    pub period: f64,
    pub u_abs_max: f64,
    pub beta_c: f64,
    pub beta: f64,
    /// Decay rate of the error envelope (beta_e).
    pub beta_e: f64,
    /// Decaying part of the error bound at the sample, kappa eps0 exp(-beta_e t_k).
    pub e_decaying: f64,
    /// Non-decaying part of the error bound (observer quadrature floor).
    pub e_floor: f64,
    /// Lg2 h(x_k).
    pub lg2_h: f64,
    /// Bound on |d'|.
    pub dd_max: f64,
}

/// phi(x_k, T) of (21), term by term.
pub fn sampled_margin(b: &ReachableBounds, p: &MarginInputs) -> MarginTerms {
    let l3 = p.beta_c * b.lip_h;
    MarginTerms {
        lipschitz: (b.l1 + b.l2 * p.u_abs_max + l3 + b.l4) * b.pi * p.period,
        error_decay: p.beta
            * (p.beta_e - 0.5 * p.beta_c)
            * p.e_decaying
            * p.e_decaying
            * (1.0 - (-2.0 * p.beta_e * p.period).exp()),
        held_disturbance: p.lg2_h.abs() * p.dd_max * p.period,
        observer_floor: p.lg2_h.abs() * p.e_floor,
    }
}
