//! The controller's model of the powertrain, either through the lag ([`AccLagModel`]) or, with
//! `tau_min = tau_max = 0`, without one: then the delivered force is the command, the state's F
//! is ignored and the model is the ACC's (30) with its braking-distance barrier, so DobsccAccLag
//! is DobsccAcc.

use nalgebra::{SVector, vector};

use super::model::{AccLagModel, AccLagRegion, AccLagState};
use crate::interval::Interval;
use crate::model::{ControlAffine, DecidedHold, HoldSegment, hold_by_hold};
use crate::plants::acc::{AccModel, AccRegion, AccState};

/// The powertrain model the controller uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PowertrainModel {
    Lag(AccLagModel),
    /// No lag: the ACC of Section V on the first three coordinates.
    Instant(AccModel),
}

/// The reachable box of either model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PowertrainRegion {
    Lag(AccLagRegion),
    Instant(AccRegion),
}

fn three(x: &AccLagState) -> AccState {
    x.fixed_rows::<3>(0).into_owned()
}

fn four(x: AccState) -> AccLagState {
    vector![x[0], x[1], x[2], 0.0]
}

/// A hold bound that no model gave (a region of the other model): no bound.
fn unbounded(start: &PowertrainRegion) -> HoldSegment<PowertrainRegion> {
    HoldSegment {
        hdot_min: f64::NEG_INFINITY,
        reached: *start,
    }
}

/// `$e` with `$m` bound to the lag model and `$x` unchanged, or `$i` with `$m` bound to the
/// ACC's model and `$x` its three coordinates.
macro_rules! on {
    ($self:expr, $m:ident => $lag:expr, $instant:expr) => {
        match $self {
            PowertrainModel::Lag($m) => $lag,
            PowertrainModel::Instant($m) => $instant,
        }
    };
}

impl ControlAffine<4> for PowertrainModel {
    type Exo = f64;

    fn f(&self, x: &AccLagState, w: &f64) -> AccLagState {
        on!(self, m => m.f(x, w), four(m.f(&three(x), w)))
    }
    fn g1(&self, x: &AccLagState) -> AccLagState {
        on!(self, m => m.g1(x), four(m.g1(&three(x))))
    }
    fn g2(&self, x: &AccLagState) -> AccLagState {
        on!(self, m => m.g2(x), four(m.g2(&three(x))))
    }
    fn h(&self, x: &AccLagState, w: &f64) -> f64 {
        on!(self, m => m.h(x, w), m.h(&three(x), w))
    }
    fn h_lower(&self, x: &AccLagState, w: &f64) -> f64 {
        on!(self, m => m.h_lower(x, w), m.h_lower(&three(x), w))
    }
    fn h_lower_given(&self, x: &AccLagState, w: &f64, d: Interval) -> f64 {
        on!(self, m => m.h_lower_given(x, w, d), m.h_lower_given(&three(x), w, d))
    }
    fn grad_h(&self, x: &AccLagState, w: &f64) -> AccLagState {
        on!(self, m => m.grad_h(x, w), four(m.grad_h(&three(x), w)))
    }
    fn clf(&self, x: &AccLagState, w: &f64) -> f64 {
        on!(self, m => m.clf(x, w), m.clf(&three(x), w))
    }
    fn grad_clf(&self, x: &AccLagState, w: &f64) -> AccLagState {
        on!(self, m => m.grad_clf(x, w), four(m.grad_clf(&three(x), w)))
    }
    fn u_ref(&self, x: &AccLagState, w: &f64) -> f64 {
        on!(self, m => m.u_ref(x, w), m.u_ref(&three(x), w))
    }
    fn input_bounds(&self) -> (f64, f64) {
        on!(self, m => m.input_bounds(), m.input_bounds())
    }
    fn k_d(&self, x: &AccLagState) -> f64 {
        on!(self, m => m.k_d(x), m.k_d(&three(x)))
    }
    fn safest_input(&self, x: &AccLagState, w: &f64) -> Option<f64> {
        on!(self, m => m.safest_input(x, w), m.safest_input(&three(x), w))
    }
    fn exo_rate_bound(&self) -> f64 {
        on!(self, m => m.exo_rate_bound(), m.exo_rate_bound())
    }

    type Region = PowertrainRegion;

    fn region_at(&self, x: &AccLagState, w: &f64) -> PowertrainRegion {
        on!(self, m => PowertrainRegion::Lag(m.region_at(x, w)),
            PowertrainRegion::Instant(m.region_at(&three(x), w)))
    }
    fn region_given(&self, x: &AccLagState, w: &f64, d: Interval) -> PowertrainRegion {
        on!(self, m => PowertrainRegion::Lag(m.region_given(x, w, d)),
            PowertrainRegion::Instant(m.region_given(&three(x), w, d)))
    }
    fn resting_input(&self, x: &AccLagState) -> Option<f64> {
        on!(self, m => m.resting_input(x), m.resting_input(&three(x)))
    }
    /// Without a lag F is ignored.
    fn check_state(&self, x: &AccLagState, w: &f64) -> Result<(), String> {
        on!(self, m => m.check_state(x, w), m.check_state(&three(x), w))
    }
    fn hold_segment(
        &self,
        start: &PowertrainRegion,
        duration: f64,
        u: Interval,
        d: Interval,
    ) -> HoldSegment<PowertrainRegion> {
        self.hold_segment_given(start, duration, u, d, Interval::ENTIRE)
    }
    fn hold_segment_given(
        &self,
        start: &PowertrainRegion,
        duration: f64,
        u: Interval,
        d: Interval,
        d_rate: Interval,
    ) -> HoldSegment<PowertrainRegion> {
        self.hold_segments_given(start, duration, d, d_rate)(u)
    }
    /// The lag's point rate; none without a lag (DobsccAccLag is then DobsccAcc).
    fn hold_rate_above(&self, x: &AccLagState, w: &f64, d_hat: f64, u: f64) -> Option<f64> {
        match self {
            Self::Lag(m) => m.hold_rate_above(x, w, d_hat, u),
            Self::Instant(_) => None,
        }
    }
    /// The lag's resolution; the ACC's without a lag (DobsccAccLag is then DobsccAcc).
    fn boundary_tolerance(&self) -> Option<f64> {
        on!(self, m => m.boundary_tolerance(), m.boundary_tolerance())
    }
    /// The lag's own bound over the commands in flight; one segment per hold without a lag.
    fn decided_holds(
        &self,
        start: &PowertrainRegion,
        h_start: f64,
        holds: &[DecidedHold],
        d: Interval,
    ) -> (PowertrainRegion, f64) {
        match (self, start) {
            (Self::Lag(m), PowertrainRegion::Lag(r)) => {
                let (r, h) = m.in_flight(r, h_start, holds, d);
                (PowertrainRegion::Lag(r), h)
            }
            _ => hold_by_hold(self, start, h_start, holds, d),
        }
    }
    fn uses_rate_forecast(&self) -> bool {
        on!(self, m => m.uses_rate_forecast(), m.uses_rate_forecast())
    }
    fn hold_segments<'a>(
        &'a self,
        start: &'a PowertrainRegion,
        duration: f64,
        d: Interval,
    ) -> impl Fn(Interval) -> HoldSegment<PowertrainRegion> + 'a {
        self.hold_segments_given(start, duration, d, Interval::ENTIRE)
    }
    /// Each model's own search-shared bound ([`ControlAffine::hold_segments_given`]).
    fn hold_segments_given<'a>(
        &'a self,
        start: &'a PowertrainRegion,
        duration: f64,
        d: Interval,
        d_rate: Interval,
    ) -> impl Fn(Interval) -> HoldSegment<PowertrainRegion> + 'a {
        let lag = match (self, start) {
            (Self::Lag(m), PowertrainRegion::Lag(r)) => {
                Some((m, r, m.hold_shared(r, duration, d, d_rate)))
            }
            _ => None,
        };
        move |u| match (lag, self, start) {
            (Some((m, r, shared)), _, _) => {
                let s = m.segment(r, duration, u, &shared);
                HoldSegment {
                    hdot_min: s.hdot_min,
                    reached: PowertrainRegion::Lag(s.reached),
                }
            }
            (None, Self::Instant(m), PowertrainRegion::Instant(r)) => {
                let s = m.hold_segment(r, duration, u, d);
                HoldSegment {
                    hdot_min: s.hdot_min,
                    reached: PowertrainRegion::Instant(s.reached),
                }
            }
            _ => unbounded(start),
        }
    }
    fn collision_barrier(&self) -> Option<Self> {
        on!(self, m => m.collision_barrier().map(Self::Lag),
            m.collision_barrier().map(Self::Instant))
    }
    fn proper_response(
        &self,
        x: &AccLagState,
        w: &f64,
        last: Option<(&f64, f64)>,
        d_hat: f64,
        period: f64,
    ) -> Option<Interval> {
        on!(self, m => m.proper_response(x, w, last, d_hat, period),
            m.proper_response(&three(x), w, last, d_hat, period))
    }
    fn exo_changed(
        &self,
        (x0, w0): (&AccLagState, &f64),
        (x1, w1): (&AccLagState, &f64),
        dt: f64,
    ) -> bool {
        on!(self, m => m.exo_changed((x0, w0), (x1, w1), dt),
            m.exo_changed((&three(x0), w0), (&three(x1), w1), dt))
    }
    fn collided(&self, x: &AccLagState, w: &f64) -> bool {
        on!(self, m => m.collided(x, w), m.collided(&three(x), w))
    }
    fn exo_class_text(&self) -> &'static str {
        on!(self, m => m.exo_class_text(), m.exo_class_text())
    }
    fn input_response_text(&self) -> &'static str {
        on!(self, m => m.input_response_text(), m.input_response_text())
    }
    fn disturbance_class_text(&self) -> &'static str {
        on!(self, m => m.disturbance_class_text(), m.disturbance_class_text())
    }
    fn exo_consistent(&self, w0: &f64, w1: &f64, dt: f64) -> bool {
        on!(self, m => m.exo_consistent(w0, w1, dt), m.exo_consistent(w0, w1, dt))
    }
    fn follows_model(
        &self,
        (x0, w0): (&AccLagState, &f64),
        (x1, w1): (&AccLagState, &f64),
        u: f64,
        dt: f64,
    ) -> bool {
        on!(self, m => m.follows_model((x0, w0), (x1, w1), u, dt),
            m.follows_model((&three(x0), w0), (&three(x1), w1), u, dt))
    }
    fn lumped_change_bound(
        &self,
        (x0, w0): (&AccLagState, &f64),
        (x1, w1): (&AccLagState, &f64),
        dt: f64,
    ) -> f64 {
        on!(self, m => m.lumped_change_bound((x0, w0), (x1, w1), dt),
            m.lumped_change_bound((&three(x0), w0), (&three(x1), w1), dt))
    }
    fn input_response_consistent(
        &self,
        (x0, w0): (&AccLagState, &f64),
        (x1, w1): (&AccLagState, &f64),
        applied: Option<f64>,
        dt: f64,
    ) -> bool {
        on!(self, m => m.input_response_consistent((x0, w0), (x1, w1), applied, dt),
            m.input_response_consistent((&three(x0), w0), (&three(x1), w1), applied, dt))
    }
    fn drift_curvature_bound(
        &self,
        x: &AccLagState,
        w: &f64,
        u: Option<f64>,
        period: f64,
        d_max: f64,
        dd_max: f64,
    ) -> SVector<f64, 4> {
        on!(self, m => m.drift_curvature_bound(x, w, u, period, d_max, dd_max),
            four(m.drift_curvature_bound(&three(x), w, u, period, d_max, dd_max)))
    }
}
