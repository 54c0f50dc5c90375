//! The sampled-data CBF constraint (21) as a certificate over the whole hold.
//!
//! The paper's (21) asks `Lf h(x_k) + Lg1 h(x_k) u_bar >= -beta_c h(x_k) + phi(x_k, T)` with a
//! margin phi made of Lipschitz constants over the reachable set. This module bounds the same
//! quantity directly, for the input actually chosen. Over the hold `t in [t_k, t_k + T]` the
//! applied input `u_k = u_bar + k_d d_hat_k` is constant, and with `g1 k_d = -g2`
//! `g1 u_k + g2 d(t) = g1 u_bar + g2 (d(t) - d_hat_k)`, where
//! `|d(t) - d_hat_k| <= e_bar_k + dd_max T` (the certified observer envelope at the sample plus the
//! disturbance moving under the held compensation, the term Theorem 2's proof drops), and
//! |d| <= d_max. Let `I(u_bar)` be the model's lower bound on h' over the hold (interval
//! arithmetic over the reachable box, the lead moving at up to its rate bound). Then
//! `h(t) >= h_k + T min(I, 0)` and
//!
//!   `h'(t) + beta_c h(t) >= I(u_bar) + beta_c (h_k + T min(I(u_bar), 0)) =: psi(u_bar)`.
//!
//! `psi(u_bar) >= 0` gives `h(t) >= h_k exp(-beta_c (t - t_k))` on the whole hold: safety between
//! samples needs only h(x_0) >= 0 and a feasible QP at every sample (the linear form: the
//! estimation error enters through the envelope, not through Young's inequality and h_e, so no
//! precondition on h_e(x_0, 0) is needed). With a latency of L samples the command applies over
//! `[t_k + L T, t_k + (L + 1) T]`: the box first sweeps L T under the inputs already decided.
//!
//! `psi` is evaluated per candidate input; the QP's feasible set `{psi >= 0}` is found by
//! regula falsi from a certified point ([`feasible_input`]), so the QP stays a clamp of its
//! unconstrained optimum and every returned input is checked, not assumed.

use crate::interval::{Interval, add_down, mul_down};
use crate::model::ControlAffine;
use nalgebra::SVector;

/// The hold certificate psi of one sample.
pub struct HoldCertificate<'a, M: ControlAffine<N>, const N: usize> {
    pub model: &'a M,
    /// Where the window can start: the sample's state, swept over the inputs already decided.
    pub window_start: M::Region,
    /// Lower bound on h at the start of the window.
    pub h_start: f64,
    pub beta_c: f64,
    /// Length of the hold the chosen input is applied over.
    pub window: f64,
    /// k_d d_hat_k, added to u_bar to give the applied input.
    pub compensation: f64,
    /// Where d lies during the window.
    pub d_window: Interval,
}

impl<'a, M: ControlAffine<N>, const N: usize> HoldCertificate<'a, M, N> {
    /// The certificate of the window that starts at the sample `(x, w)` with `h <= h(x)` (a
    /// rounded-down value, [`ControlAffine::h_lower`]).
    pub fn new(
        model: &'a M,
        (x, w): (&SVector<f64, N>, &M::Exo),
        h: f64,
        beta_c: f64,
        window: f64,
        compensation: f64,
        d_window: Interval,
    ) -> Self {
        Self {
            model,
            window_start: model.region_at(x, w),
            h_start: h,
            beta_c,
            window,
            compensation,
            d_window,
        }
    }

    /// The window starts only after `duration` under inputs already decided (in `u`, with the
    /// disturbance in `d`): swept once, whatever input the search then tries.
    pub fn after_decided(self, duration: f64, u: Interval, d: Interval) -> Self {
        let seg = self.model.hold_segment(&self.window_start, duration, u, d);
        Self {
            window_start: seg.reached,
            h_start: h_after(self.h_start, duration, seg.hdot_min),
            ..self
        }
    }

    /// psi(u_bar): a lower bound on `h' + beta_c h` over the window (module docs).
    pub fn psi(&self, u_bar: f64) -> f64 {
        let u = Interval::point(u_bar + self.compensation);
        let seg = self
            .model
            .hold_segment(&self.window_start, self.window, u, self.d_window);
        let h_low = h_after(self.h_start, self.window, seg.hdot_min);
        let psi = add_down(seg.hdot_min, mul_down(self.beta_c, h_low));
        if psi.is_nan() { f64::NEG_INFINITY } else { psi }
    }
}

/// A lower bound on h after `duration` from `h0` with `h' >= hdot_min`: `h0 + duration
/// min(hdot_min, 0)`, rounded down.
fn h_after(h0: f64, duration: f64, hdot_min: f64) -> f64 {
    add_down(h0, mul_down(duration, hdot_min.min(0.0)))
}

/// Where the search ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Search {
    /// `preferred` itself satisfies the certificate.
    Preferred,
    /// The certified input nearest to `preferred` found by regula falsi.
    Boundary(f64),
    /// No input in `[lo, hi]` satisfies it: the input with the largest psi found.
    Infeasible(f64),
}

/// The input of `[lo, hi]` nearest to `preferred` with `psi >= 0` (module docs). For psi
/// unimodal (as for the ACC) this is the exact optimum of the QP restricted to the certified
/// interval; in every case the returned input satisfies `psi >= 0` unless `Infeasible`.
pub fn feasible_input(psi: impl Fn(f64) -> f64, preferred: f64, lo: f64, hi: f64) -> Search {
    if psi(preferred) >= 0.0 {
        return Search::Preferred;
    }
    let anchor = if psi(lo) >= 0.0 {
        lo
    } else if psi(hi) >= 0.0 {
        hi
    } else {
        // Golden-section search for the largest psi.
        let r = 0.5 * (5f64.sqrt() - 1.0);
        let (mut a, mut b) = (lo, hi);
        let mut c = b - r * (b - a);
        let mut d = a + r * (b - a);
        let (mut fc, mut fd) = (psi(c), psi(d));
        for _ in 0..80 {
            if fc >= 0.0 || fd >= 0.0 || b - a <= 1e-12 * (hi - lo).max(1e-300) {
                break;
            }
            if fc > fd {
                b = d;
                d = c;
                fd = fc;
                c = b - r * (b - a);
                fc = psi(c);
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + r * (b - a);
                fd = psi(d);
            }
        }
        let best = [c, d, lo, hi]
            .into_iter()
            .fold((lo, f64::NEG_INFINITY), |(u, p), x| {
                let px = psi(x);
                if px > p { (x, px) } else { (u, p) }
            })
            .0;
        if psi(best) < 0.0 {
            return Search::Infeasible(best);
        }
        best
    };
    // Illinois regula falsi between the uncertified preferred input and the certified anchor
    // (psi is close to linear in u, so a few evaluations suffice); the certified end is kept.
    let (mut bad, mut f_bad) = (preferred, psi(preferred));
    let (mut good, mut f_good) = (anchor, psi(anchor));
    let mut kept_good_side = 0i8;
    for _ in 0..200 {
        if (good - bad).abs() <= 1e-10 * good.abs().max(1.0) {
            break;
        }
        let mut x = good - f_good * (good - bad) / (f_good - f_bad);
        if !(x > bad.min(good) && x < bad.max(good)) {
            x = 0.5 * (bad + good);
        }
        let fx = psi(x);
        if fx >= 0.0 {
            (good, f_good) = (x, fx);
            if kept_good_side == 1 {
                f_bad *= 0.5;
            }
            kept_good_side = 1;
        } else {
            (bad, f_bad) = (x, fx);
            if kept_good_side == -1 {
                f_good *= 0.5;
            }
            kept_good_side = -1;
        }
    }
    Search::Boundary(good)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn search_returns_a_certified_input_nearest_the_preferred_one() {
        let psi = |u: f64| 3.0 - u;
        assert_eq!(feasible_input(psi, 1.0, -5.0, 5.0), Search::Preferred);
        let Search::Boundary(u) = feasible_input(psi, 4.0, -5.0, 5.0) else {
            panic!()
        };
        assert!(psi(u) >= 0.0 && (u - 3.0).abs() < 1e-9);
        // A concave psi with its feasible set inside the interval.
        let psi = |u: f64| 1.0 - (u - 2.0) * (u - 2.0);
        let Search::Boundary(u) = feasible_input(psi, -4.0, -5.0, 5.0) else {
            panic!()
        };
        assert!(psi(u) >= 0.0 && (u - 1.0).abs() < 1e-9, "{u}");
        let psi = |u: f64| -1.0 - (u - 2.0) * (u - 2.0);
        let Search::Infeasible(u) = feasible_input(psi, -4.0, -5.0, 5.0) else {
            panic!()
        };
        assert!((u - 2.0).abs() < 1e-6);
    }
}
