//! Everything Theorem 2 needs, derived from a model's equations.
//!
//! A model states only what the paper needs ([`Equations`]): f, g1, g2, h and V written once
//! over any [`Scalar`], u_ref, the input set and the rate bound of its exogenous signal. Wrapped
//! in [`Derived`] it is a [`ControlAffine`] model whose
//! - Lie derivatives come from automatic differentiation;
//! - reachable set R(x_k, T) of a hold is a box that provably contains every trajectory: the
//!   a-priori enclosure `B = X0 + [0, T] (f(B) + g1(B) u + g2(B) d)` found by iterating until the
//!   right side lies inside B (then no solution can leave B before T);
//! - hold bound (the inf of h' over R, which the certificate (21) uses in place of the paper's
//!   Lipschitz constants l1-l4 and Pi) is h's interval gradient times the interval vector field
//!   over the box, plus the exogenous signal's rate;
//! - observer curvature bound is the second time derivative of f + g1 u bounded over the box by
//!   second-order jets.
//!
//! The bounds are sound for the model (1) with u, d and w in their declared sets, in floating
//! point (intervals round outwards). They are looser than hand-derived ones where the model has
//! structure a box does not see; a model may keep its own bounds and check them against these
//! with [`super::check`].

use nalgebra::SVector;

use super::{ControlAffine, HoldSegment};
use crate::dual::{Dual, Jet2, Scalar};
use crate::elementary::{in_equation, over_boxes, take_domain_error};
use crate::interval::Interval;

/// What the paper needs from a plant, and nothing more. `N` states, a scalar input, a scalar
/// matched or unmatched disturbance, one measured exogenous signal `w` (0 if none).
pub trait Equations<const N: usize> {
    /// Drift f(x, w) of (1).
    fn f<S: Scalar>(&self, x: &[S; N], w: S) -> [S; N];
    /// Input direction g1(x).
    fn g1<S: Scalar>(&self, x: &[S; N]) -> [S; N];
    /// Disturbance direction g2(x).
    fn g2<S: Scalar>(&self, x: &[S; N]) -> [S; N];
    /// Barrier h (2): the safe set is h >= 0.
    fn h<S: Scalar>(&self, x: &[S; N], w: S) -> S;
    /// Control Lyapunov function V.
    fn clf<S: Scalar>(&self, x: &[S; N], w: S) -> S;
    /// Reference input of the QP (17).
    fn u_ref(&self, x: &[f64; N], w: f64) -> f64;
    /// Input set [u_min, u_max].
    fn input_set(&self) -> (f64, f64);
    /// Bound on |w'| (0 when there is no exogenous signal).
    fn exo_rate(&self) -> f64 {
        0.0
    }
    /// The fallback input when no input is certified: the one that maximises the worst-case h'
    /// over a hold (e.g. full braking). `None`: the input with the largest certificate found.
    fn safest_input(&self) -> Option<f64> {
        None
    }
    /// The states the plant operates in, one `(lo, hi)` per coordinate (e.g. a concentration
    /// between 0 and the feed's, a temperature from the coolant's to the limit), and the range
    /// of the exogenous signal. When the controller is built, every hold of T_s from this box,
    /// under any input of the input set and any disturbance of the class, must have finite
    /// bounds, or T_s is refused with the longest period that has; at run time a hold from a
    /// state inside it whose own box search does not close uses the box of the whole region.
    /// `None`: no check (a hold whose bounds cannot be formed is met at run time, where it is
    /// not certified).
    fn state_ranges(&self) -> Option<OperatingRegion<N>> {
        None
    }
}

/// The states a plant operates in ([`Equations::state_ranges`]): `(lo, hi)` per coordinate,
/// and the range of the exogenous signal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OperatingRegion<const N: usize> {
    pub states: [(f64, f64); N],
    pub exo: (f64, f64),
}

impl<const N: usize> OperatingRegion<N> {
    /// A region of the states alone (a model without an exogenous signal).
    pub const fn states(states: [(f64, f64); N]) -> Self {
        Self {
            states,
            exo: (0.0, 0.0),
        }
    }
}

/// A model whose bounds are derived from its [`Equations`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Derived<E>(pub E);

/// The box a hold may reach: every state coordinate and the exogenous signal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DerivedRegion<const N: usize> {
    pub x: [Interval; N],
    pub w: Interval,
}

impl<const N: usize> DerivedRegion<N> {
    fn is_finite(&self) -> bool {
        self.w.lo.is_finite()
            && self.w.hi.is_finite()
            && self.x.iter().all(|b| b.lo.is_finite() && b.hi.is_finite())
    }
    fn unbounded() -> Self {
        Self {
            x: [Interval::unbounded(); N],
            w: Interval::unbounded(),
        }
    }
}

fn array<const N: usize>(x: &SVector<f64, N>) -> [f64; N] {
    core::array::from_fn(|i| x[i])
}

fn vector<const N: usize>(a: [f64; N]) -> SVector<f64, N> {
    SVector::from_column_slice(&a)
}

fn contains(outer: Interval, inner: Interval) -> bool {
    outer.lo <= inner.lo && inner.hi <= outer.hi
}

/// One piece of a hold: the box it stays in and the vector field over that box.
type Piece<const N: usize> = ([Interval; N], [Interval; N]);

/// The box holding every piece's box.
fn hull<const N: usize>(pieces: &[Piece<N>]) -> [Interval; N] {
    core::array::from_fn(|i| {
        pieces[1..]
            .iter()
            .fold(pieces[0].0[i], |acc, (b, _)| acc.hull(b[i]))
    })
}

/// One hold (or piece of one): the exogenous signal's box, the length, the input and the
/// disturbance.
#[derive(Clone, Copy)]
struct Hold {
    w: Interval,
    duration: f64,
    u: Interval,
    d: Interval,
}

/// Iterations of the enclosure search before a hold is declared unbounded.
const ENCLOSURE_ITERATIONS: usize = 30;

impl<E> Derived<E> {
    /// The vector field f + g1 u + g2 d over a box.
    fn field<const N: usize>(
        &self,
        x: &[Interval; N],
        w: Interval,
        u: Interval,
        d: Interval,
    ) -> [Interval; N]
    where
        E: Equations<N>,
    {
        let (f, g1, g2) = in_equation("vector field f, g1, g2", || {
            (self.0.f(x, w), self.0.g1(x), self.0.g2(x))
        });
        core::array::from_fn(|i| f[i] + g1[i] * u + g2[i] * d)
    }

    /// A box containing every state reached from `start` within `duration` (None when the
    /// search does not close: a finite escape, or a hold too long for one box).
    ///
    /// Each pass sweeps the start by the field over the trial box. A coordinate whose sweep
    /// escaped its trial interval grows to the sweep plus a tenth of what the dynamics moved it
    /// (the sweep's width beyond the start's); a coordinate whose sweep stayed inside keeps its
    /// interval. Growing every coordinate by a share of its own width instead lets a wide one
    /// (a temperature) inflate the rates of a narrow one (a concentration at steady state)
    /// faster than the narrow one can catch up. A trial box outside an equation's domain (a
    /// temperature interval reaching 0 under `1/T`) fails the pass; it is not the model's error.
    fn enclosure<const N: usize>(
        &self,
        start: &[Interval; N],
        Hold { w, duration, u, d }: Hold,
    ) -> Option<[Interval; N]>
    where
        E: Equations<N>,
    {
        let sweep = |b: &[Interval; N]| -> Option<[Interval; N]> {
            let rate = self.field(b, w, u, d);
            let swept: [Interval; N] = core::array::from_fn(|i| start[i].sweep(rate[i], duration));
            let in_domain = take_domain_error().is_none();
            (in_domain && swept.iter().all(|s| s.lo.is_finite() && s.hi.is_finite()))
                .then_some(swept)
        };
        let mut b = sweep(start)?;
        for _ in 0..ENCLOSURE_ITERATIONS {
            let next = sweep(&b)?;
            if next.iter().zip(&b).all(|(n, o)| contains(*o, *n)) {
                // X0 + [0, T] F(B) lies in B: every solution stays in B, hence in `next`.
                return Some(next);
            }
            b = core::array::from_fn(|i| {
                if contains(b[i], next[i]) {
                    return b[i];
                }
                let h = next[i].hull(b[i]);
                let moved = next[i].width() - start[i].width();
                let pad = 0.1 * moved.max(0.0) + 1e-12 * h.mag() + 1e-300;
                Interval::new(h.lo - pad, h.hi + pad)
            });
        }
        None
    }

    /// h' = dh/dx field + dh/dw w' over a box (w moving at most at its rate), with `field`
    /// the vector field f + g1 u + g2 d over that box.
    fn hdot_over<const N: usize>(
        &self,
        b: &[Interval; N],
        w: Interval,
        field: &[Interval; N],
    ) -> Interval
    where
        E: Equations<N>,
    {
        let xs: [Dual<Interval, N>; N] = core::array::from_fn(|i| Dual::variable(b[i], i));
        let wd = Dual {
            v: w,
            d: [Interval::point(0.0); N],
        };
        let grad = in_equation("barrier h", || self.0.h(&xs, wd)).d;
        let mut hdot = (0..N).fold(Interval::point(0.0), |acc, i| acc + grad[i] * field[i]);
        let rho = self.0.exo_rate();
        if rho > 0.0 {
            let along_w = self.0.h(
                &core::array::from_fn(|i| Dual::<Interval, 1>::along(b[i], Interval::point(0.0))),
                Dual::along(w, Interval::point(1.0)),
            );
            hdot = hdot + along_w.d[0] * Interval::new(-rho, rho);
        }
        hdot
    }

    /// The hold cut into equal pieces, each enclosed from where the previous one can end
    /// (`x(t + tau) in X + tau F(B)`): each piece's box with the vector field over it, or None
    /// when even 64 pieces do not close. Fewer pieces are tried first.
    ///
    /// When no count closes from `start` and `start` lies in the declared operating region,
    /// the pieces from the whole region under the whole input set: the search the build check
    /// ran, so a hold from inside the region has bounds whenever T_s was accepted.
    fn pieces<const N: usize>(&self, start: &[Interval; N], hold: Hold) -> Option<Vec<Piece<N>>>
    where
        E: Equations<N>,
    {
        if let Some(found) = self.pieces_from(start, hold) {
            return Some(found);
        }
        let (region, w) = self.region()?;
        let whole = self.hold_from(w, hold.duration, hold.d);
        let whole = Hold {
            u: whole.u.hull(hold.u),
            ..whole
        };
        let inside =
            start.iter().zip(&region).all(|(s, r)| contains(*r, *s)) && contains(whole.w, hold.w);
        inside.then(|| self.pieces_from(&region, whole)).flatten()
    }

    /// A hold of `duration` from a region whose exogenous signal starts in `w0`, under the
    /// whole input set and the disturbance `d`.
    fn hold_from<const N: usize>(&self, w0: Interval, duration: f64, d: Interval) -> Hold
    where
        E: Equations<N>,
    {
        let rho = self.0.exo_rate();
        let (u_min, u_max) = self.0.input_set();
        Hold {
            w: w0.sweep(Interval::new(-rho, rho), duration),
            duration,
            u: Interval::new(u_min, u_max),
            d,
        }
    }

    /// The declared operating region as boxes (None when undeclared or not finite).
    fn region<const N: usize>(&self) -> Option<([Interval; N], Interval)>
    where
        E: Equations<N>,
    {
        let OperatingRegion { states: x, exo: w } = self.0.state_ranges()?;
        let finite = |(lo, hi): (f64, f64)| lo.is_finite() && hi.is_finite() && lo <= hi;
        (x.iter().all(|r| finite(*r)) && finite(w)).then(|| {
            (
                core::array::from_fn(|i| Interval::new(x[i].0, x[i].1)),
                Interval::new(w.0, w.1),
            )
        })
    }

    /// [`Self::pieces`] from `start` alone.
    fn pieces_from<const N: usize>(
        &self,
        start: &[Interval; N],
        Hold { w, duration, u, d }: Hold,
    ) -> Option<Vec<Piece<N>>>
    where
        E: Equations<N>,
    {
        'count: for n in [1usize, 2, 4, 8, 16, 32, 64] {
            let tau = duration / n as f64;
            let mut from = *start;
            let mut boxes = Vec::with_capacity(n);
            for _ in 0..n {
                let piece = Hold {
                    w,
                    duration: tau,
                    u,
                    d,
                };
                let Some(b) = self.enclosure(&from, piece) else {
                    continue 'count;
                };
                let rate = self.field(&b, w, u, d);
                from = core::array::from_fn(|i| (from[i] + rate[i].scale(tau)).clip(b[i]));
                boxes.push((b, rate));
            }
            return Some(boxes);
        }
        None
    }
}

impl<E: Equations<N>, const N: usize> ControlAffine<N> for Derived<E> {
    type Exo = f64;

    fn f(&self, x: &SVector<f64, N>, w: &f64) -> SVector<f64, N> {
        vector(in_equation("drift f", || self.0.f(&array(x), *w)))
    }
    fn g1(&self, x: &SVector<f64, N>) -> SVector<f64, N> {
        vector(self.0.g1(&array(x)))
    }
    fn g2(&self, x: &SVector<f64, N>) -> SVector<f64, N> {
        vector(self.0.g2(&array(x)))
    }
    fn h(&self, x: &SVector<f64, N>, w: &f64) -> f64 {
        in_equation("barrier h", || self.0.h(&array(x), *w))
    }
    fn h_lower(&self, x: &SVector<f64, N>, w: &f64) -> f64 {
        let xs: [Interval; N] = core::array::from_fn(|i| Interval::point(x[i]));
        in_equation("barrier h", || self.0.h(&xs, Interval::point(*w))).lo
    }
    fn safest_input(&self, _x: &SVector<f64, N>, _w: &f64) -> Option<f64> {
        self.0.safest_input()
    }
    fn grad_h(&self, x: &SVector<f64, N>, w: &f64) -> SVector<f64, N> {
        let xs: [Dual<f64, N>; N] = core::array::from_fn(|i| Dual::variable(x[i], i));
        vector(in_equation("barrier h", || self.0.h(&xs, Dual::constant(*w))).d)
    }
    fn clf(&self, x: &SVector<f64, N>, w: &f64) -> f64 {
        in_equation("CLF V", || self.0.clf(&array(x), *w))
    }
    fn grad_clf(&self, x: &SVector<f64, N>, w: &f64) -> SVector<f64, N> {
        let xs: [Dual<f64, N>; N] = core::array::from_fn(|i| Dual::variable(x[i], i));
        vector(in_equation("CLF V", || self.0.clf(&xs, Dual::constant(*w))).d)
    }
    fn u_ref(&self, x: &SVector<f64, N>, w: &f64) -> f64 {
        self.0.u_ref(&array(x), *w)
    }
    fn input_bounds(&self) -> (f64, f64) {
        self.0.input_set()
    }
    /// The input that cancels the disturbance in the least-squares sense: g1 k_d = -g2 exactly
    /// when the disturbance is matched (g2 parallel to g1).
    fn k_d(&self, x: &SVector<f64, N>) -> f64 {
        let (g1, g2) = (self.g1(x), self.g2(x));
        -g1.dot(&g2) / g1.dot(&g1)
    }
    fn exo_rate_bound(&self) -> f64 {
        self.0.exo_rate()
    }
    fn take_model_error(&self) -> Option<String> {
        take_domain_error().map(|e| e.to_string())
    }

    type Region = DerivedRegion<N>;

    fn region_at(&self, x: &SVector<f64, N>, w: &f64) -> DerivedRegion<N> {
        DerivedRegion {
            x: core::array::from_fn(|i| Interval::point(x[i])),
            w: Interval::point(*w),
        }
    }

    /// inf of h' = dh/dx (f + g1 u + g2 d) + dh/dw w' over the enclosure of the segment.
    fn hold_segment(
        &self,
        start: &DerivedRegion<N>,
        duration: f64,
        u: Interval,
        d: Interval,
    ) -> HoldSegment<DerivedRegion<N>> {
        let unbounded = HoldSegment {
            hdot_min: f64::NEG_INFINITY,
            reached: DerivedRegion::unbounded(),
        };
        if !start.is_finite() || !(duration >= 0.0) {
            return unbounded;
        }
        let rho = self.0.exo_rate();
        let w = start.w.sweep(Interval::new(-rho, rho), duration);
        // A box outside an equation's domain bounds nothing (the state may leave the model
        // during the hold): the segment is unbounded, not the sample refused.
        let (found, left_domain) = over_boxes(|| {
            let boxes = self.pieces(&start.x, Hold { w, duration, u, d })?;
            let hdot_min = boxes
                .iter()
                .map(|(b, field)| self.hdot_over(b, w, field).lo)
                .fold(f64::INFINITY, f64::min);
            Some((hdot_min, hull(&boxes)))
        });
        let Some((hdot_min, reached)) = found.filter(|_| !left_domain) else {
            return unbounded;
        };
        HoldSegment {
            hdot_min: if hdot_min.is_nan() {
                f64::NEG_INFINITY
            } else {
                hdot_min
            },
            reached: DerivedRegion { x: reached, w },
        }
    }

    /// The longest period whose holds from the declared operating region (else from `start`)
    /// have finite bounds, when `period` is longer.
    fn hold_bounds_close(
        &self,
        period: f64,
        class: (f64, f64),
        (x, w): (&SVector<f64, N>, &f64),
    ) -> Result<(), f64> {
        let start = (&array(x), *w);
        if self.region_closes(period, class, start) {
            Ok(())
        } else {
            Err(self.longest_closed_period(period, class, start))
        }
    }

    /// `|d^2/dt^2 (f + g1 u)|` per component over the hold's enclosure (see
    /// [`Derived::curvature_from`]); unbounded where a box leaves an equation's domain.
    fn drift_curvature_bound(
        &self,
        x: &SVector<f64, N>,
        w: &f64,
        _u: Option<f64>,
        period: f64,
        d_max: f64,
        dd_max: f64,
    ) -> SVector<f64, N> {
        let start: [Interval; N] = core::array::from_fn(|i| Interval::point(x[i]));
        let (bound, left_domain) = over_boxes(|| {
            self.curvature_from(&start, Interval::point(*w), period, (d_max, dd_max))
        });
        if left_domain {
            SVector::repeat(f64::INFINITY)
        } else {
            bound
        }
    }
}

impl<E> Derived<E> {
    /// The states the build check covers: the declared operating region, or, when none is
    /// declared, the single state `start` (the measurements' start values).
    fn checked_region<const N: usize>(&self, start: &[f64; N], w0: f64) -> ([Interval; N], Interval)
    where
        E: Equations<N>,
    {
        self.region().unwrap_or_else(|| {
            (
                core::array::from_fn(|i| Interval::point(start[i])),
                Interval::point(w0),
            )
        })
    }

    /// Whether a hold of `period` from anywhere in the checked region (the declared operating
    /// region, else the state `start`), under any input of the input set and any disturbance
    /// within `d_max` (rate `dd_max`), has finite bounds: the hold bound (its box closes, h' is
    /// bounded over it) and the observer's curvature bound.
    pub fn region_closes<const N: usize>(
        &self,
        period: f64,
        class: (f64, f64),
        (start, w0): (&[f64; N], f64),
    ) -> bool
    where
        E: Equations<N>,
    {
        let (region, w) = self.checked_region(start, w0);
        let hold = self.hold_from::<N>(w, period, Interval::new(-class.0, class.0));
        let (closes, left_domain) = over_boxes(|| {
            let hold_bounded = self.pieces_from(&region, hold).is_some_and(|boxes| {
                boxes
                    .iter()
                    .all(|(b, field)| self.hdot_over(b, hold.w, field).lo.is_finite())
            });
            hold_bounded
                && self
                    .curvature_from(&region, w, period, class)
                    .iter()
                    .all(|c| c.is_finite())
        });
        closes && !left_domain
    }

    /// The longest period up to `period` whose holds from the checked region close
    /// ([`Self::region_closes`]), to two significant digits, rounded down (0 when none does).
    pub fn longest_closed_period<const N: usize>(
        &self,
        period: f64,
        class: (f64, f64),
        start: (&[f64; N], f64),
    ) -> f64
    where
        E: Equations<N>,
    {
        let closes = |t: f64| self.region_closes(t, class, start);
        if closes(period) {
            return period;
        }
        let (mut lo, mut hi) = (0.0, period);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if closes(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        if lo <= 0.0 {
            return 0.0;
        }
        // Two significant digits (printed as such), rounded down.
        let unit = 10f64.powf(lo.log10().floor() - 1.0);
        let mut rounded: f64 = format!("{lo:.1e}").parse().unwrap_or(0.0);
        if rounded > lo {
            rounded = format!("{:.1e}", rounded - unit).parse().unwrap_or(0.0);
        }
        if closes(rounded) { rounded } else { lo }
    }

    /// `|d^2/dt^2 (f + g1 u)|` per component over the enclosure of a hold of `period` from
    /// `start` (w in `w0` at the start): along the path, `F'' = x'^T F_xx x' + F_x x''` with
    /// `x'' = G_x x' + g2 d'` (G = f + g1 u + g2 d), each bounded by jets over the box; a
    /// component that depends on w (whose second derivative is not bounded) is unbounded.
    fn curvature_from<const N: usize>(
        &self,
        start: &[Interval; N],
        w0: Interval,
        period: f64,
        (d_max, dd_max): (f64, f64),
    ) -> SVector<f64, N>
    where
        E: Equations<N>,
    {
        let infinite = SVector::<f64, N>::repeat(f64::INFINITY);
        let rho = self.0.exo_rate();
        let hold = self.hold_from::<N>(w0, period, Interval::new(-d_max, d_max));
        let Hold { w: wb, u, d, .. } = hold;
        let Some(boxes) = self.pieces(start, hold) else {
            return infinite;
        };
        let b = hull(&boxes);
        let xdot = self.field(&b, wb, u, d);
        let wdot = Interval::new(-rho, rho);
        // x'' = G_x x' + G_w w' + g2 d'.
        let path1: [Jet2<Interval>; N] = core::array::from_fn(|i| Jet2::line(b[i], xdot[i]));
        let wpath = Jet2::line(wb, wdot);
        let (f1, g11, g21) = (
            self.0.f(&path1, wpath),
            self.0.g1(&path1),
            self.0.g2(&path1),
        );
        let held = |v: Interval| Jet2 {
            v,
            d1: Interval::point(0.0),
            d2: Interval::point(0.0),
        };
        let (uj, dj) = (held(u), held(d));
        let g2b = self.0.g2(&b);
        let xddot: [Interval; N] = core::array::from_fn(|i| {
            (f1[i] + g11[i] * uj + g21[i] * dj).d1 + g2b[i] * Interval::new(-dd_max, dd_max)
        });
        // F = f + g1 u along the path: second derivative x'^T F_xx x' + F_x x'' (+ w terms).
        let drift = |p: &[Jet2<Interval>; N], wp: Jet2<Interval>| -> [Jet2<Interval>; N] {
            let (f, g1) = (self.0.f(p, wp), self.0.g1(p));
            core::array::from_fn(|i| f[i] + g1[i] * uj)
        };
        let quadratic = drift(&path1, wpath);
        let path2: [Jet2<Interval>; N] = core::array::from_fn(|i| Jet2::line(b[i], xddot[i]));
        let linear = drift(&path2, Jet2::line(wb, Interval::point(0.0)));
        let dw = drift(
            &core::array::from_fn(|i| Jet2::line(b[i], Interval::point(0.0))),
            Jet2::line(wb, Interval::point(1.0)),
        );
        SVector::from_fn(|i, _| {
            // Intervals round outwards even around an exact 0: only more than rounding counts.
            let depends_on_w = dw[i].d1.mag() > 1e-200;
            let c = (quadratic[i].d2 + linear[i].d1).mag();
            if (depends_on_w && rho > 0.0) || !c.is_finite() {
                f64::INFINITY
            } else {
                c
            }
        })
    }
}
