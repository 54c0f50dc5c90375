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
//! `psi` is evaluated per candidate input; the boundary of the QP's feasible set `{psi >= 0}` is
//! found by a safeguarded secant warm-started from the previous sample's boundary
//! ([`feasible_input`]), so the QP stays a clamp of its unconstrained optimum and every returned
//! input is checked, not assumed.

use crate::interval::{Interval, add_down, mul_down};
use crate::model::{ControlAffine, DecidedHold, h_after};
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
    /// Where d' lies during the window, as the observer forecasts it
    /// ([`ControlAffine::hold_segment_given`]; the whole line without a forecast).
    pub d_rate: Interval,
    /// When the window starts (s): the sample's time plus the holds before it.
    pub start_time: f64,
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
            d_rate: Interval::ENTIRE,
            start_time: 0.0,
        }
    }

    /// The window starts only after `holds` under inputs already decided (with the
    /// disturbance in `d`): bounded once ([`ControlAffine::decided_holds`]), whatever input the
    /// search then tries.
    pub fn after_decided(self, holds: &[DecidedHold], d: Interval) -> Self {
        let (window_start, h_start) =
            self.model
                .decided_holds(&self.window_start, self.h_start, holds, d);
        Self {
            window_start,
            h_start,
            ..self
        }
    }

    /// psi(u_bar): a lower bound on `h' + beta_c h` over the window (module docs).
    pub fn psi(&self, u_bar: f64) -> f64 {
        self.psi_fn()(u_bar)
    }

    /// psi as a function of u_bar, with what does not depend on the input computed once
    /// ([`ControlAffine::hold_segments`]): the search's many evaluations share it.
    pub fn psi_fn(&self) -> impl Fn(f64) -> f64 + '_ {
        let segments = self.model.hold_segments_given(
            &self.window_start,
            self.window,
            self.d_window,
            self.d_rate,
        );
        let inputs = InputSet::new(self.model.input_bounds());
        move |u_bar: f64| {
            let applied = inputs.applied(u_bar, self.compensation);
            let seg = segments(Interval::point(applied));
            let h_low = h_after(self.h_start, self.window, seg.hdot_min);
            let psi = add_down(seg.hdot_min, mul_down(self.beta_c, h_low));
            if psi.is_nan() { f64::NEG_INFINITY } else { psi }
        }
    }
}

/// The input the plant gets for `u_bar`: `u_bar + k_d d_hat` in the input set, and an end of
/// the set itself within four ulps of it. At the bottom of the search `(u_min - k_d d_hat) +
/// k_d d_hat` may round just above u_min; the certificate's bound for the saturated input (full
/// braking, exact for every true mass) would not recognise it, nor would the plant's
/// saturation.
pub fn applied_input(u_bar: f64, compensation: f64, bounds: (f64, f64)) -> f64 {
    InputSet::new(bounds).applied(u_bar, compensation)
}

/// The input set with the thresholds within four ulps of its ends, formed once for the
/// search's many evaluations ([`applied_input`]).
#[derive(Clone, Copy, Debug)]
struct InputSet {
    u_min: f64,
    u_max: f64,
    /// Up to here an input is u_min, from here on u_max.
    to_min: f64,
    to_max: f64,
}

impl InputSet {
    fn new((u_min, u_max): (f64, f64)) -> Self {
        let ulps = 4.0 * f64::EPSILON;
        Self {
            u_min,
            u_max,
            to_min: u_min + ulps * u_min.abs(),
            to_max: u_max - ulps * u_max.abs(),
        }
    }

    fn applied(&self, u_bar: f64, compensation: f64) -> f64 {
        let u = u_bar + compensation;
        if u <= self.to_min {
            self.u_min
        } else if u >= self.to_max {
            self.u_max
        } else {
            u
        }
    }
}

/// Where the search ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Search {
    /// `preferred` itself satisfies the certificate.
    Preferred,
    /// The certified input nearest to `preferred`, found by a safeguarded secant.
    Boundary(f64),
    /// No input in `[lo, hi]` satisfies it: the input with the largest psi found.
    Infeasible(f64),
}

/// Where the last search found the boundary of the certified inputs and psi's slope there: the
/// next sample's search starts from it (psi moves little from one sample to the next). Only a
/// starting guess: every input the search returns is verified.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryHint {
    pub u: f64,
    /// d psi / d u_bar near `u` (finite, not 0).
    pub slope: f64,
    /// How much `u` and `slope` moved since the sample before (0 when that sample had no
    /// boundary): the next boundary is predicted by extrapolating both.
    pub du: f64,
    pub dslope: f64,
}

impl BoundaryHint {
    fn usable(&self, lo: f64, hi: f64) -> bool {
        [self.u, self.slope, self.du, self.dslope]
            .iter()
            .all(|v| v.is_finite())
            && lo <= self.u
            && self.u <= hi
            && self.slope != 0.0
    }

    /// The predicted boundary and slope of the next sample: the trend extrapolated, when it
    /// keeps the prediction inside `[lo, hi]` and the slope's sign.
    fn predicted(&self, lo: f64, hi: f64) -> (f64, f64) {
        let (u, s) = (self.u + self.du, self.slope + self.dslope);
        if lo <= u && u <= hi && s.signum() == self.slope.signum() {
            (u, s)
        } else {
            (self.u, self.slope)
        }
    }

    /// This hint without its trend (the sample after it found no boundary).
    fn stale(self) -> Self {
        Self {
            du: 0.0,
            dslope: 0.0,
            ..self
        }
    }
}

/// What [`feasible_input`] found: the input, psi at it (already evaluated: never recomputed), and
/// the hint for the next sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Found {
    pub search: Search,
    pub psi: f64,
    pub hint: Option<BoundaryHint>,
    /// How many times psi was evaluated.
    pub evaluations: u32,
}

/// A boundary input is within `BOUNDARY_TOL (hi - lo)` of the root of psi (by the bracket, or by
/// the local slope), on its certified side: 0.45 mN over the ACC's 18 kN input range.
pub const BOUNDARY_TOL: f64 = 2.5e-11;

/// Warm-start steps (probe, Newton, secants) before the search falls back to the ends of the
/// input set for a certified point.
const WARM_STEPS: usize = 6;

/// Evaluations the search may spend before it reports what it has.
const MAX_EVALUATIONS: u32 = 120;

/// psi with a count of its evaluations and the two most recent points (for secant steps).
struct Probe<F> {
    psi: F,
    evaluations: u32,
    last: (f64, f64),
    before_last: Option<(f64, f64)>,
}

impl<F: Fn(f64) -> f64> Probe<F> {
    fn eval(&mut self, x: f64) -> f64 {
        let f = (self.psi)(x);
        self.evaluations += 1;
        self.before_last = Some(self.last);
        self.last = (x, f);
        f
    }

    /// The secant slope through the two most recent points, if they differ.
    fn slope(&self) -> Option<f64> {
        let (x1, f1) = self.last;
        let (x0, f0) = self.before_last?;
        let s = (f1 - f0) / (x1 - x0);
        (s.is_finite() && s != 0.0).then_some(s)
    }
}

/// The input of `[lo, hi]` nearest to `preferred` with `psi >= 0` (module docs). For psi
/// monotone (as for the ACC) this is the exact optimum of the QP restricted to the certified
/// interval; in every case the returned input satisfies `psi >= 0` unless `Infeasible`.
///
/// One evaluation when `preferred` is certified. Otherwise secant steps from the previous
/// sample's boundary (`hint`), each aimed a quarter tolerance inside the certified side and kept
/// inside the bracket (Illinois regula falsi when a step would leave it, never bisection), until
/// the certified end of the bracket is within [`BOUNDARY_TOL`] of the root by the bracket or by
/// the local slope: about three evaluations per active sample. Without a usable hint the
/// bracket's certified end is found at `lo`, `hi` or by golden-section search.
pub fn feasible_input(
    psi: impl Fn(f64) -> f64,
    preferred: f64,
    lo: f64,
    hi: f64,
    hint: Option<BoundaryHint>,
) -> Found {
    feasible_input_screened(psi, preferred, lo, hi, hint, BOUNDARY_TOL, None)
}

/// [`feasible_input`] with the boundary found to within `tolerance (hi - lo)` instead of
/// [`BOUNDARY_TOL`] ([`crate::model::ControlAffine::boundary_tolerance`]), given `screen`, an
/// upper bound on `psi(preferred)` known without
/// evaluating it ([`crate::model::ControlAffine::hold_rate_above`]): when it is negative,
/// preferred is known uncertified and is not evaluated (its bound stands in for its psi in the
/// bracket, which only makes the secant's stopping test more careful). Every input returned as
/// certified is still evaluated.
pub fn feasible_input_screened(
    psi: impl Fn(f64) -> f64,
    preferred: f64,
    lo: f64,
    hi: f64,
    hint: Option<BoundaryHint>,
    tolerance: f64,
    screen: Option<f64>,
) -> Found {
    let mut probe = Probe {
        psi,
        evaluations: 0,
        last: (preferred, f64::NAN),
        before_last: None,
    };
    let screened = screen.filter(|&s| s < 0.0);
    let f_pref = match screened {
        Some(s) => {
            probe.last = (preferred, s);
            s
        }
        None => probe.eval(preferred),
    };
    probe.before_last = None;
    let found = |search, psi, hint, probe: &Probe<_>| Found {
        search,
        psi,
        hint,
        evaluations: probe.evaluations,
    };
    if f_pref >= 0.0 {
        return found(
            Search::Preferred,
            f_pref,
            hint.map(BoundaryHint::stale),
            &probe,
        );
    }
    let tol = tolerance * (hi - lo).max(preferred.abs()).max(f64::MIN_POSITIVE);
    // The bracket: an uncertified end (`bad`, between preferred and `good`, nearest `good`) and
    // the certified end nearest to preferred found so far.
    let mut bad = (preferred, f_pref);
    let mut good: Option<(f64, f64)> = None;
    let between = |a: f64, x: f64, b: f64| (a < x && x < b) || (b < x && x < a);

    // Warm start: the predicted boundary, a Newton step with the predicted slope, then secant
    // steps towards the root, each aimed just inside the certified side, while they converge.
    if let Some(h) = hint.filter(|h| h.usable(lo, hi) && h.u != preferred) {
        let (mut x, predicted_slope) = h.predicted(lo, hi);
        let mut last_step = f64::INFINITY;
        for step in 0..WARM_STEPS {
            let f = probe.eval(x);
            if f >= 0.0 {
                good = Some((x, f));
                break;
            }
            if between(preferred, bad.0, x) || bad.0 == preferred {
                bad = (x, f);
            }
            if step + 1 == WARM_STEPS {
                break;
            }
            let slope = if step == 0 {
                Some(predicted_slope)
            } else {
                probe.slope()
            };
            let Some(s) = slope else { break };
            let next = x - f / s + s.signum() * 0.5 * tol;
            // Stop at a step that leaves the input set or grows (no convergence).
            if !(next.is_finite() && lo <= next && next <= hi && (next - x).abs() <= last_step) {
                break;
            }
            last_step = 2.0 * (next - x).abs();
            x = next;
        }
        // A bad point beyond the certified one does not bound the bracket.
        if let Some(g) = good
            && !between(preferred, bad.0, g.0)
        {
            bad = (preferred, f_pref);
        }
    }
    let good = match good {
        Some(g) => g,
        None => match certified_anchor(&mut probe, lo, hi) {
            Ok(g) => {
                if !between(preferred, bad.0, g.0) {
                    bad = (preferred, f_pref);
                }
                g
            }
            Err(best) => {
                // (A screened preferred has only its bound: evaluated here.)
                let psi = if best == probe.last.0 && !(screened.is_some() && best == preferred) {
                    probe.last.1
                } else {
                    probe.eval(best)
                };
                return found(Search::Infeasible(best), psi, hint, &probe);
            }
        },
    };

    // Secant steps inside the bracket [bad, good], Illinois-safeguarded.
    let (mut bad, mut good) = (bad, good);
    let (mut weight_bad, mut weight_good) = (1.0, 1.0);
    let mut same_side = 0i32;
    let mut local_slope = probe.slope().unwrap_or((good.1 - bad.1) / (good.0 - bad.0));
    while probe.evaluations < MAX_EVALUATIONS {
        if (good.0 - bad.0).abs() <= tol {
            break;
        }
        if probe.last.0 == good.0
            && let Some(s) = probe.slope()
        {
            local_slope = s;
            if good.1 <= tol * s.abs() {
                break;
            }
        }
        let inward = (good.0 - bad.0).signum();
        let secant = probe
            .slope()
            .map(|s| probe.last.0 - probe.last.1 / s + inward * 0.5 * tol);
        let x = match secant {
            Some(x) if between(bad.0, x, good.0) => x,
            _ => {
                // Illinois regula falsi on the bracket.
                let (fb, fg) = (bad.1 * weight_bad, good.1 * weight_good);
                let x = good.0 - fg * (good.0 - bad.0) / (fg - fb);
                if between(bad.0, x, good.0) {
                    x
                } else if fb.is_finite() {
                    // The bracket is below the floating-point resolution of its secant.
                    break;
                } else {
                    // psi = -inf (outside the model's numeric range) gives no secant: halve.
                    0.5 * (bad.0 + good.0)
                }
            }
        };
        let f = probe.eval(x);
        if f >= 0.0 {
            good = (x, f);
            weight_good = 1.0;
            same_side = if same_side > 0 { same_side + 1 } else { 1 };
            if same_side >= 2 {
                weight_bad *= 0.5;
            }
        } else {
            bad = (x, f);
            weight_bad = 1.0;
            same_side = if same_side < 0 { same_side - 1 } else { -1 };
            if same_side <= -2 {
                weight_good *= 0.5;
            }
        }
    }
    let slope = if probe.last.0 == good.0 {
        probe.slope().unwrap_or(local_slope)
    } else {
        local_slope
    };
    let (du, dslope) = match hint {
        Some(h) if h.usable(lo, hi) => (good.0 - h.u, slope - h.slope),
        _ => (0.0, 0.0),
    };
    let next = BoundaryHint {
        u: good.0,
        slope,
        du,
        dslope,
    };
    let hint = Some(next)
        .filter(|h| h.usable(lo, hi))
        .or(hint.map(BoundaryHint::stale));
    found(Search::Boundary(good.0), good.1, hint, &probe)
}

/// A certified input at `lo`, at `hi` or found by golden-section search for the largest psi;
/// `Err` with the input of the largest psi when there is none.
fn certified_anchor<F: Fn(f64) -> f64>(
    probe: &mut Probe<F>,
    lo: f64,
    hi: f64,
) -> Result<(f64, f64), f64> {
    let f_lo = probe.eval(lo);
    if f_lo >= 0.0 {
        return Ok((lo, f_lo));
    }
    let f_hi = probe.eval(hi);
    if f_hi >= 0.0 {
        return Ok((hi, f_hi));
    }
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (lo, hi);
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let (mut fc, mut fd) = (probe.eval(c), probe.eval(d));
    for _ in 0..80 {
        if fc >= 0.0 {
            return Ok((c, fc));
        }
        if fd >= 0.0 {
            return Ok((d, fd));
        }
        if b - a <= 1e-12 * (hi - lo).max(1e-300) {
            break;
        }
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = probe.eval(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = probe.eval(d);
        }
    }
    let best = [(c, fc), (d, fd), (lo, f_lo), (hi, f_hi)]
        .into_iter()
        .filter(|p| !p.1.is_nan())
        .fold(
            (lo, f64::NEG_INFINITY),
            |best, p| if p.1 > best.1 { p } else { best },
        );
    Err(best.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The search's lower end `u_min - k_d d_hat` plus the compensation is the saturated input
    /// itself for every compensation (it rounded 1.8e-12 N above full braking at k_d d_hat =
    /// 847.22 N, and a certified set was lost there); inputs inside the set are unchanged.
    #[test]
    fn the_ends_of_the_search_apply_the_ends_of_the_input_set() {
        let bounds = (-16186.5, 16186.5);
        let mut rounded_inward = 0;
        for i in 0..20_000 {
            let comp = -3000.0 + 0.3 * i as f64 + 1e-3 * (i as f64).sin();
            let (lo, hi) = (bounds.0 - comp, bounds.1 - comp);
            if lo + comp != bounds.0 || hi + comp != bounds.1 {
                rounded_inward += 1;
            }
            assert_eq!(applied_input(lo, comp, bounds), bounds.0, "comp {comp}");
            assert_eq!(applied_input(hi, comp, bounds), bounds.1, "comp {comp}");
            let inside = 0.5 * (lo + hi);
            assert_eq!(applied_input(inside, comp, bounds), inside + comp);
        }
        assert!(
            rounded_inward > 100,
            "the rounding this guards against: {rounded_inward}"
        );
    }

    #[test]
    fn search_returns_a_certified_input_nearest_the_preferred_one() {
        let psi = |u: f64| 3.0 - u;
        assert_eq!(
            feasible_input(psi, 1.0, -5.0, 5.0, None).search,
            Search::Preferred
        );
        let Search::Boundary(u) = feasible_input(psi, 4.0, -5.0, 5.0, None).search else {
            panic!()
        };
        assert!(psi(u) >= 0.0 && (u - 3.0).abs() < 1e-9);
        // A concave psi with its feasible set inside the interval.
        let psi = |u: f64| 1.0 - (u - 2.0) * (u - 2.0);
        let Search::Boundary(u) = feasible_input(psi, -4.0, -5.0, 5.0, None).search else {
            panic!()
        };
        assert!(psi(u) >= 0.0 && (u - 1.0).abs() < 1e-9, "{u}");
        let psi = |u: f64| -1.0 - (u - 2.0) * (u - 2.0);
        let Search::Infeasible(u) = feasible_input(psi, -4.0, -5.0, 5.0, None).search else {
            panic!()
        };
        assert!((u - 2.0).abs() < 1e-6);
    }

    /// A named psi and its root.
    type Family = (&'static str, Box<dyn Fn(f64) -> f64>, f64);

    /// psi families with a known root r (psi decreasing through r): linear, curved, kinked.
    fn families() -> Vec<Family> {
        vec![
            ("linear", Box::new(|u: f64| -0.0028 * (u - 1234.5)), 1234.5),
            (
                "curved",
                Box::new(|u: f64| -0.003 * (u + 800.0) - 2e-8 * (u + 800.0).powi(2)),
                -800.0,
            ),
            (
                "kinked",
                Box::new(|u: f64| {
                    let d = u - 300.0;
                    if d < 0.0 { -0.001 * d } else { -0.004 * d }
                }),
                300.0,
            ),
            ("steep", Box::new(|u: f64| 1e3 * (-5000.0 - u)), -5000.0),
        ]
    }

    const LO: f64 = -12000.0;
    const HI: f64 = 6000.0;

    fn assert_boundary(found: &Found, psi: &dyn Fn(f64) -> f64, root: f64, what: &str) -> f64 {
        let Search::Boundary(u) = found.search else {
            panic!("{what}: {:?}", found.search)
        };
        let tol = BOUNDARY_TOL * (HI - LO);
        assert!(
            psi(u) >= 0.0 && found.psi == psi(u),
            "{what}: {u} not certified"
        );
        assert!(
            u <= root && root - u <= tol,
            "{what}: {u} is {} from the root",
            root - u
        );
        u
    }

    #[test]
    fn cold_search_reaches_the_root_without_bisection() {
        for (name, psi, root) in families() {
            let found = feasible_input(&psi, 5900.0, LO, HI, None);
            assert_boundary(&found, &psi, root, name);
            // Bisection from an 18 kN bracket to the tolerance takes ~40 evaluations.
            assert!(
                found.evaluations <= 12,
                "{name}: {} evaluations",
                found.evaluations
            );
            assert!(found.hint.is_some(), "{name}: no hint left");
        }
    }

    #[test]
    fn warm_search_needs_about_three_evaluations() {
        for (name, psi, root) in families() {
            let cold = feasible_input(&psi, 5900.0, LO, HI, None);
            let warm = feasible_input(&psi, 5900.0, LO, HI, cold.hint);
            assert_boundary(&warm, &psi, root, name);
            assert!(
                warm.evaluations <= 3,
                "{name}: {} evaluations",
                warm.evaluations
            );
        }
    }

    /// A valid screen (an upper bound on psi at the preferred input, below 0): the preferred
    /// input is never evaluated, and the search reaches the same tolerance, warm or cold (the
    /// bound in the secant may cost a step: the stopping test only gets more careful); an input
    /// the search reports as infeasible has its own psi, not the screen's bound.
    #[test]
    fn a_screened_preferred_input_is_not_evaluated() {
        use core::cell::Cell;
        for (name, psi, root) in families() {
            let cold = feasible_input(&psi, 5900.0, LO, HI, None);
            // Any bound at or above psi(5900) and below 0.
            let screen = Some(0.3 * psi(5900.0));
            for hint in [None, cold.hint] {
                let at_preferred = Cell::new(0);
                let counted = |u: f64| {
                    at_preferred.set(at_preferred.get() + (u == 5900.0) as u32);
                    psi(u)
                };
                let found =
                    feasible_input_screened(counted, 5900.0, LO, HI, hint, BOUNDARY_TOL, screen);
                assert_boundary(&found, &psi, root, name);
                assert_eq!(at_preferred.get(), 0, "{name}: preferred evaluated");
            }
        }
        // Nothing certified and the preferred input the best found: its psi is evaluated.
        let psi = |u: f64| -1.0 - 1e-6 * u * u;
        let found = feasible_input_screened(psi, 0.0, -5.0, 5.0, None, BOUNDARY_TOL, Some(-0.5));
        let Search::Infeasible(u) = found.search else {
            panic!("{:?}", found.search)
        };
        assert_eq!(found.psi, psi(u), "{found:?}");
        // A screen at or above 0 proves nothing: preferred is evaluated (and certified here).
        let psi = |u: f64| 1.0 - u;
        let found = feasible_input_screened(psi, 0.5, -5.0, 5.0, None, BOUNDARY_TOL, Some(0.0));
        assert_eq!((found.search, found.evaluations), (Search::Preferred, 1));
    }

    #[test]
    fn any_hint_is_only_a_guess() {
        let bad_hints = [
            BoundaryHint {
                u: LO,
                slope: 1.0,
                du: 0.0,
                dslope: 0.0,
            },
            BoundaryHint {
                u: 5000.0,
                slope: -1e-12,
                du: -3e4,
                dslope: 1.0,
            },
            BoundaryHint {
                u: 0.0,
                slope: f64::MAX,
                du: f64::MAX,
                dslope: -f64::MAX,
            },
            BoundaryHint {
                u: HI,
                slope: -1e9,
                du: 1e-300,
                dslope: 0.0,
            },
            BoundaryHint {
                u: 2.0 * HI,
                slope: -0.003,
                du: 0.0,
                dslope: 0.0,
            },
        ];
        for (name, psi, root) in families() {
            for h in bad_hints {
                let found = feasible_input(&psi, 5900.0, LO, HI, Some(h));
                assert_boundary(&found, &psi, root, &format!("{name} {h:?}"));
                assert!(
                    found.evaluations <= 20,
                    "{name} {h:?}: {}",
                    found.evaluations
                );
            }
        }
    }

    #[test]
    fn an_infinite_psi_is_bracketed_not_trusted() {
        // psi = -inf above 100 (outside the model's range), certified below 40.
        let psi = |u: f64| {
            if u > 100.0 {
                f64::NEG_INFINITY
            } else {
                40.0 - u
            }
        };
        let found = feasible_input(psi, 5000.0, LO, HI, None);
        let Search::Boundary(u) = found.search else {
            panic!("{:?}", found.search)
        };
        assert!(psi(u) >= 0.0 && 40.0 - u <= BOUNDARY_TOL * (HI - LO), "{u}");
    }
}
