//! Adaptive cruise control, Section V (30): `x = [p, v, z]`,
//! `p' = v`, `v' = (-F_r + u + g dtheta) / m`, `z' = v_l - v`, `F_r = f0 + f1 v + f2 v^2`,
//! `V = (v - v_d)^2`, `u_ref = F_r`, `-c_d m g <= u <= c_a m g`. The lead speed `v_l` is a
//! measured exogenous signal with |v_l'| <= a_lead_max, and v, v_l >= 0 (a stopped car is held
//! by its brakes, where (30) no longer describes it).
//!
//! Two safe sets:
//! - [`Barrier::Paper`], (30): `h = z - T_h v - (v - v_l)^2 / (2 c_d g)`, which assumes a lead at
//!   constant speed; here the lead's rate bound enters the hold bound through `dh/dv_l v_l'`.
//! - [`Barrier::BrakingDistance`] (the default): `h = z - d_0 - T_h v - v^2 / (2 b_e) +
//!   v_l^2 / (2 a_lead_max)`, a Responsibility-Sensitive-Safety style distance: if the lead brakes
//!   at up to a_lead_max to a standstill and the follower brakes at b_e, the guaranteed
//!   deceleration `b_e = c_d g - g (d_max + d_bias_max) / m` under the declared disturbance, the
//!   gap never falls below d_0. Its lead terms `v_l - ... + v_l v_l' / a_lead_max` sum to
//!   `v_l (1 + v_l' / a_lead_max) >= 0`, so `h' >= -v - (T_h + v / b_e) v'` whatever the lead does.

use nalgebra::{SMatrix, SVector, Vector3, vector};

use crate::dual::Scalar;
use crate::interval::{Interval, SMALLEST, add_up, around_rounded, mul_up};
use crate::model::{ControlAffine, HoldSegment, ObserverGain};

use super::response::{Approach, Response, new_lead};

pub type AccState = Vector3<f64>;

/// Indices into the ACC state `[p, v, z]`.
pub const P: usize = 0;
pub const V: usize = 1;
pub const Z: usize = 2;

/// Which safe set h the controller keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Barrier {
    /// The paper's (30).
    Paper = 0,
    /// The braking-distance barrier with a standstill gap (module docs).
    BrakingDistance = 1,
}

/// Below this speed (m/s) at either end of a hold the car may have been held at standstill.
pub const STANDSTILL_SPEED: f64 = 0.05;

/// Physical and design constants of the ACC (Section V), as the controller knows them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccModel {
    pub m: f64,
    pub g: f64,
    pub f0: f64,
    pub f1: f64,
    pub f2: f64,
    pub c_a: f64,
    pub c_d: f64,
    pub t_h: f64,
    pub v_d: f64,
    pub barrier: Barrier,
    /// Gap kept at standstill, d_0 (braking-distance barrier).
    pub d_standstill: f64,
    /// Strongest lead acceleration or braking |v_l'| (m/s2).
    pub a_lead_max: f64,
    /// Guaranteed braking deceleration b_e of the follower (braking-distance barrier).
    pub b_e: f64,
    /// The response outside the safe set ([`super::response`]).
    pub response: Response,
}

impl Default for AccModel {
    /// The paper's Section V numbers, with its barrier (30) and a lead at constant speed.
    fn default() -> Self {
        Self {
            m: 1650.0,
            g: 9.81,
            f0: 0.1,
            f1: 5.0,
            f2: 0.25,
            c_a: 1.0,
            c_d: 1.0,
            t_h: 1.8,
            v_d: 24.0,
            barrier: Barrier::Paper,
            d_standstill: 2.0,
            a_lead_max: 0.0,
            b_e: 9.81,
            response: Response {
                rate: 1.0,
                a_comfort: 2.0,
            },
        }
    }
}

impl AccModel {
    /// Rolling and aerodynamic resistance `F_r = f0 + f1 v + f2 v^2` (30).
    pub fn drag(&self, v: f64) -> f64 {
        self.f0 + self.f1 * v + self.f2 * v * v
    }

    /// dh/dv.
    fn dh_dv(&self, v: f64, v_l: f64) -> f64 {
        match self.barrier {
            Barrier::Paper => -(self.t_h + (v - v_l) / (self.c_d * self.g)),
            Barrier::BrakingDistance => -(self.t_h + v / self.b_e),
        }
    }

    /// Speeds reached over `duration` from `v0` with input in `u` and disturbance in `d`, and the
    /// accelerations of (30) over them. Where the box reaches v = 0 the car may also stand still,
    /// held by its brakes (v = 0 and v' = 0 together: [`ControlAffine::hold_segment`] bounds that
    /// state on its own, not as a speed of the box with an acceleration of 0).
    #[inline]
    fn speed_sweep(&self, v0: Interval, duration: f64, force: Interval) -> (Interval, Interval) {
        let accel = |v: Interval| {
            (force - v.max_with(0.0).quadratic(self.f0, self.f1, self.f2)).div_pos(self.m)
        };
        // F_r >= f0 for v >= 0 bounds the acceleration from above, so this box holds every speed.
        let a_up = (Interval::point(force.hi) - Interval::point(self.f0)).div_pos(self.m);
        let mut v = v0
            .max_with(0.0)
            .sweep(Interval::new(0.0, a_up.hi), duration)
            .hull(Interval::point(0.0));
        for _ in 0..2 {
            v = v0.sweep(accel(v), duration).max_with(0.0).clip(v);
        }
        (v, accel(v))
    }

    /// [`Self::speed_sweep`] for a drag that grows with the speed (f0, f1, f2 >= 0, m >= 1, as the
    /// parameter ranges require), where each endpoint is one expression: the acceleration
    /// `(F - F_r(x)) / m` at the speed end that bounds it, the sweep `v0 + T a`. Each is
    /// evaluated in plain floating point and enclosed by its a-priori rounding bound
    /// ([`around_rounded`]) instead of a directed rounding per operation: the same boxes to a few
    /// ulps, at a fraction of the cost (the certificate's inner loop).
    #[inline]
    fn speed_sweep_monotone(
        &self,
        v0: Interval,
        duration: f64,
        force: Interval,
    ) -> (Interval, Interval) {
        let (f0, f1, f2, m) = (self.f0, self.f1, self.f2, self.m);
        // (F - (f0 + f1 x + f2 x^2)) / m at x >= 0: 6 operations on |F| + F_r(x); the three
        // products and the quotient may underflow (by 2^-1075 each, then divided by m >= 1).
        let accel = |force: f64, x: f64| {
            let (linear, square) = (f1 * x, f2 * (x * x));
            let drag = f0 + linear + square;
            around_rounded(
                (force - drag) / m,
                6,
                (force.abs() + drag) / m,
                4.0 * SMALLEST,
            )
        };
        // F_r increases with v >= 0: the box's fast end brakes most, its slow end least.
        let accel_over = |v: Interval| {
            Interval::new(
                accel(force.lo, v.hi.max(0.0)).lo,
                accel(force.hi, v.lo.max(0.0)).hi,
            )
        };
        // v0 + T rate at one end: 2 operations on |v0| + T |rate|; an exact 0 stays 0.
        let swept = |v: f64, rate: f64| {
            let under = if rate != 0.0 { SMALLEST } else { 0.0 };
            around_rounded(
                v + duration * rate,
                2,
                v.abs() + duration * rate.abs(),
                under,
            )
        };
        let sweep = |rate: Interval| {
            Interval::new(
                swept(v0.lo, rate.lo.min(0.0)).lo,
                swept(v0.hi, rate.hi.max(0.0)).hi,
            )
        };
        // F_r >= f0 for v >= 0 bounds the acceleration from above, so this box holds every speed.
        let a_up = accel(force.hi, 0.0).hi.max(0.0);
        let mut v = Interval::new(0.0, swept(v0.hi.max(0.0), a_up).hi.max(0.0));
        for _ in 0..2 {
            v = sweep(accel_over(v)).max_with(0.0).clip(v);
        }
        (v, accel_over(v))
    }

    /// The braking-distance barrier's bound `-(v + (t_h + v / b_e) v')max` (t_h >= 0, so the slope
    /// is >= 0 on v >= 0 and the maximum is at `v'max` with the slope's end chosen by its sign),
    /// as one expression of 4 operations enclosed by its a-priori rounding bound; exactly 0 at
    /// standstill.
    #[inline]
    fn braking_distance_hdot(&self, v: Interval, a: Interval) -> f64 {
        let w = if a.hi >= 0.0 { v.hi } else { v.lo };
        let slope = self.t_h + w / self.b_e;
        let under = if w != 0.0 {
            SMALLEST * (1.0 + a.hi.abs())
        } else {
            0.0
        } + if a.hi != 0.0 { SMALLEST } else { 0.0 };
        -around_rounded(
            v.hi + slope * a.hi,
            4,
            v.hi.abs() + slope * a.hi.abs(),
            under,
        )
        .hi
    }

    /// Upper bound `a` on |v'| over one hold of `period`, found as a fixed point of
    /// `a >= (|u|max + g d_max + |F_r|max(|v_k| + a T)) / m`: once `a` satisfies it, |v - v_k| <= a T
    /// on the whole period, so the bound is self-consistent.
    pub fn accel_bound(&self, v: f64, period: f64, d_max: f64) -> f64 {
        let (u_min, u_max) = self.input_bounds();
        let u_abs = u_min.abs().max(u_max.abs());
        let drag_max =
            |speed: f64| self.f0.abs() + self.f1.abs() * speed + self.f2.abs() * speed * speed;
        let bound = |a: f64| (u_abs + self.g * d_max + drag_max(v.abs() + a * period)) / self.m;
        let mut a = bound(0.0);
        for _ in 0..64 {
            let next = bound(a);
            if next <= a {
                return a;
            }
            a = next * (1.0 + 1e-9);
        }
        f64::INFINITY
    }
}

impl ControlAffine<3> for AccModel {
    /// The lead vehicle's speed v_l (m/s).
    type Exo = f64;

    fn f(&self, x: &AccState, v_l: &f64) -> AccState {
        vector![x[V], -self.drag(x[V]) / self.m, v_l - x[V]]
    }
    fn g1(&self, _x: &AccState) -> AccState {
        vector![0.0, 1.0 / self.m, 0.0]
    }
    fn g2(&self, _x: &AccState) -> AccState {
        vector![0.0, self.g / self.m, 0.0]
    }
    /// h over intervals ([`crate::model::derived::Equations::h`]): each operation rounded outwards and
    /// every constant divided by, so the bound is below the exact h of these numbers.
    fn h_lower(&self, x: &AccState, v_l: &f64) -> f64 {
        let xs = x.map(Interval::point);
        crate::model::derived::Equations::h(self, &[xs[0], xs[1], xs[2]], Interval::point(*v_l)).lo
    }
    fn h(&self, x: &AccState, v_l: &f64) -> f64 {
        match self.barrier {
            Barrier::Paper => {
                let dv = x[V] - v_l;
                x[Z] - self.t_h * x[V] - dv * dv / (2.0 * self.c_d * self.g)
            }
            Barrier::BrakingDistance => {
                x[Z] - self.d_standstill - self.t_h * x[V] - x[V] * x[V] / (2.0 * self.b_e)
                    + v_l * v_l / (2.0 * self.a_lead_max)
            }
        }
    }
    fn grad_h(&self, x: &AccState, v_l: &f64) -> AccState {
        vector![0.0, self.dh_dv(x[V], *v_l), 1.0]
    }
    fn clf(&self, x: &AccState, _v_l: &f64) -> f64 {
        (x[V] - self.v_d).powi(2)
    }
    fn grad_clf(&self, x: &AccState, _v_l: &f64) -> AccState {
        vector![0.0, 2.0 * (x[V] - self.v_d), 0.0]
    }
    fn u_ref(&self, x: &AccState, _v_l: &f64) -> f64 {
        self.drag(x[V])
    }
    fn input_bounds(&self) -> (f64, f64) {
        (-self.c_d * self.m * self.g, self.c_a * self.m * self.g)
    }
    /// g1 k_d = -g2 gives k_d = -g.
    fn k_d(&self, _x: &AccState) -> f64 {
        -self.g
    }
    /// Full braking: h' decreases with v' wherever dh/dv < 0, and standing still is safe.
    fn safest_input(&self, _x: &AccState, _v_l: &f64) -> Option<f64> {
        Some(self.input_bounds().0)
    }

    fn exo_rate_bound(&self) -> f64 {
        self.a_lead_max
    }

    type Region = AccRegion;

    fn region_at(&self, x: &AccState, v_l: &f64) -> AccRegion {
        AccRegion {
            v: Interval::point(x[V]),
            v_l: Interval::point(*v_l),
        }
    }

    /// h' over the box of speeds (v, v_l) reachable in the segment, by interval arithmetic on
    /// `h' = (v_l - v) + dh/dv v' + dh/dv_l v_l'`; p and z do not enter h'. Two states are bounded
    /// apart: moving under (30) (v in the box, v' from the forces), and, where the box reaches
    /// v = 0, held at standstill by the brakes (v = 0 and v' = 0 at once). Bounding the second as
    /// a box speed with v' = 0 would pair the largest speed with no braking, which no trajectory
    /// does.
    fn hold_segment(
        &self,
        start: &AccRegion,
        duration: f64,
        u: Interval,
        d: Interval,
    ) -> HoldSegment<AccRegion> {
        self.hold_segments(start, duration, d)(u)
    }

    /// The lead's reachable speeds and the disturbance force are the same for every input.
    fn hold_segments<'a>(
        &'a self,
        start: &'a AccRegion,
        duration: f64,
        d: Interval,
    ) -> impl Fn(Interval) -> HoldSegment<AccRegion> + 'a {
        let lead = self.exo_rate_bound();
        let v_l = start
            .v_l
            .sweep(Interval::new(-lead, lead), duration)
            .max_with(0.0);
        let disturbance_force = d.scale(self.g);
        // The single-expression bounds need a drag that grows with the speed and t_h >= 0 (the
        // parameter ranges); any other model takes the per-operation interval path.
        let monotone = self.f0 >= 0.0
            && self.f1 >= 0.0
            && self.f2 >= 0.0
            && self.m >= 1.0
            && self.t_h >= 0.0
            && self.b_e > 0.0;
        let hdot = move |v: Interval, a: Interval| match self.barrier {
            Barrier::BrakingDistance if monotone => self.braking_distance_hdot(v, a),
            Barrier::BrakingDistance => {
                // h' >= -(v + (t_h + v / b_e) v')max; the slope is >= 0 (v >= 0 in the box,
                // t_h >= 0), so the product's upper end is one product, chosen by the sign of v'.
                let slope = v.div_pos(self.b_e) + self.t_h;
                let product_hi = if slope.lo >= 0.0 {
                    mul_up(if a.hi >= 0.0 { slope.hi } else { slope.lo }, a.hi)
                } else {
                    (slope * a).hi
                };
                -add_up(v.hi, product_hi)
            }
            Barrier::Paper => {
                // dh/dv = -t_h - (v - v_l) / (c_d g), dh/dv_l = (v - v_l) / (c_d g).
                let rel = v - v_l;
                let slope = rel.div_pos(self.c_d).div_pos(self.g) + self.t_h;
                let lead_term = Interval::point(rel.mag())
                    .scale(lead)
                    .div_pos(self.c_d)
                    .div_pos(self.g);
                -(rel + slope * a + lead_term).hi
            }
        };
        move |u: Interval| {
            let force = u + disturbance_force;
            let (v, a) = if monotone {
                self.speed_sweep_monotone(start.v, duration, force)
            } else {
                self.speed_sweep(start.v, duration, force)
            };
            let mut hdot_min = hdot(v, a);
            if v.lo <= 0.0 {
                hdot_min = hdot_min.min(hdot(Interval::point(0.0), Interval::point(0.0)));
            }
            HoldSegment {
                hdot_min,
                reached: AccRegion { v, v_l },
            }
        }
    }

    /// A gap <= 0 is a collision or a bad measurement, whatever the lead term of h says.
    fn collided(&self, x: &AccState, _v_l: &f64) -> bool {
        !(x[Z] > 0.0)
    }

    /// The barrier without its headway term: (30) or the braking distance with T_h = 0.
    fn collision_barrier(&self) -> Option<Self> {
        Some(Self { t_h: 0.0, ..*self })
    }

    /// The response of [`super::response`] as a force: `m a + F_r(v) - g d_hat`.
    fn proper_response(
        &self,
        x: &AccState,
        v_l: &f64,
        last: Option<(&f64, f64)>,
        d_hat: f64,
        period: f64,
    ) -> Option<Interval> {
        let v = x[V].max(0.0);
        let standstill = match self.barrier {
            Barrier::Paper => 0.0,
            Barrier::BrakingDistance => self.d_standstill,
        };
        let approach = Approach {
            v,
            v_l: *v_l,
            free_gap: x[Z] - standstill,
            dh_dv: self.dh_dv(v, *v_l),
            reaction: period,
            lead_braking: super::response::lead_braking(*v_l, last),
        };
        let force = |a: f64| self.m * a + self.drag(v) - self.g * d_hat;
        Some(self.response.inputs(&approach, force, self.input_bounds()))
    }

    fn exo_changed(
        &self,
        (x0, v_l0): (&AccState, &f64),
        (x1, v_l1): (&AccState, &f64),
        dt: f64,
    ) -> bool {
        let accel =
            (self.c_a + 2.0 * self.c_d) * self.g + self.drag(x0[V].abs().max(x1[V].abs())) / self.m;
        new_lead(
            (x0[V], x0[Z], *v_l0),
            (x1[V], x1[Z], *v_l1),
            dt,
            (self.a_lead_max, accel),
        )
    }

    fn exo_class_text(&self) -> &'static str {
        "the lead's speed v_l changed faster than a_lead_max allows (a lead braking or accelerating harder than its class)"
    }

    /// The lead's speed may change by at most a_lead_max dt between samples, and is never negative.
    fn exo_consistent(&self, v_l0: &f64, v_l1: &f64, dt: f64) -> bool {
        lead_consistent(self.a_lead_max, *v_l0, *v_l1, dt)
    }

    /// The car may have stopped during the hold if either sample is slow, or if the strongest
    /// deceleration the hold allows (the input, drag, and the declared disturbance, whose
    /// g d_max / m is c_d g - b_e) could have brought it to rest between them.
    fn follows_model(
        &self,
        (x0, _): (&AccState, &f64),
        (x1, _): (&AccState, &f64),
        u: f64,
        dt: f64,
    ) -> bool {
        let decel = ((self.drag(x0[V].max(0.0)) - u) / self.m).max(0.0)
            + (self.c_d * self.g - self.b_e).max(0.0);
        x0[V].min(x1[V]) > STANDSTILL_SPEED && x0[V] - decel * dt > STANDSTILL_SPEED
    }

    /// Along a hold with u constant: `f_v'' = -F_r''(t) / m`, `F_r'' = F_r'(v) v'' + 2 f2 v'^2`,
    /// `v'' = (-F_r'(v) v' + g dtheta') / m`; `f_p'' = v''` and `f_z'' = -v''` (v_l held).
    fn drift_curvature_bound(
        &self,
        x: &AccState,
        _v_l: &f64,
        _u: Option<f64>,
        period: f64,
        d_max: f64,
        dd_max: f64,
    ) -> AccState {
        let a = self.accel_bound(x[V], period, d_max);
        let speed = x[V].abs() + a * period;
        let drag_slope = self.f1.abs() + 2.0 * self.f2.abs() * speed;
        let jerk = (drag_slope * a + self.g * dd_max) / self.m;
        let drag_curv = drag_slope * jerk + 2.0 * self.f2.abs() * a * a;
        vector![jerk, drag_curv / self.m, jerk]
    }
}

/// The ACC as bare equations: [`crate::model::derived::Derived`] derives every bound from them (valid
/// while the car moves: the brakes' hold at standstill is outside (1) and only the hand bounds
/// above cover it).
impl crate::model::derived::Equations<3> for AccModel {
    fn f<S: Scalar>(&self, x: &[S; 3], v_l: S) -> [S; 3] {
        let v = x[V];
        let drag = S::constant(self.f0) + v.scale(self.f1) + v.square().scale(self.f2);
        [v, -drag.scale(1.0 / self.m), v_l - v]
    }
    fn g1<S: Scalar>(&self, _x: &[S; 3]) -> [S; 3] {
        [
            S::constant(0.0),
            S::constant(1.0 / self.m),
            S::constant(0.0),
        ]
    }
    fn g2<S: Scalar>(&self, _x: &[S; 3]) -> [S; 3] {
        [
            S::constant(0.0),
            S::constant(self.g / self.m),
            S::constant(0.0),
        ]
    }
    fn h<S: Scalar>(&self, x: &[S; 3], v_l: S) -> S {
        match self.barrier {
            Barrier::Paper => {
                x[Z] - x[V].scale(self.t_h)
                    - (x[V] - v_l)
                        .square()
                        .div_const(self.c_d)
                        .div_const(self.g)
                        .div_const(2.0)
            }
            Barrier::BrakingDistance => {
                x[Z] - S::constant(self.d_standstill)
                    - x[V].scale(self.t_h)
                    - x[V].square().div_const(self.b_e).div_const(2.0)
                    + v_l.square().div_const(self.a_lead_max).div_const(2.0)
            }
        }
    }
    fn clf<S: Scalar>(&self, x: &[S; 3], _v_l: S) -> S {
        (x[V] - S::constant(self.v_d)).square()
    }
    fn u_ref(&self, x: &[f64; 3], _v_l: f64) -> f64 {
        self.drag(x[V])
    }
    fn input_set(&self) -> (f64, f64) {
        ControlAffine::<3>::input_bounds(self)
    }
    fn exo_rate(&self) -> f64 {
        self.a_lead_max
    }
}

/// Whether two lead speeds `dt` apart agree with `|v_l'| <= a_lead_max` and `v_l >= 0` (beyond
/// rounding).
pub fn lead_consistent(a_lead_max: f64, v_l0: f64, v_l1: f64, dt: f64) -> bool {
    let tol = 1e-9 * (1.0 + v_l0.abs());
    v_l1 >= -tol && (v_l1 - v_l0).abs() <= a_lead_max * dt * (1.0 + 1e-9) + tol
}

/// The reachable box of the coordinates h' depends on: follower and lead speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccRegion {
    pub v: Interval,
    pub v_l: Interval,
}

/// The paper's observer gain function r(x) = [l_1 v; l_2 v], so s(x) g2 = [l_1; l_2] g / m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccObserverGain {
    pub l_1: f64,
    pub l_2: f64,
}

impl Default for AccObserverGain {
    fn default() -> Self {
        Self {
            l_1: 3363.9,
            l_2: 16819.5,
        }
    }
}

/// For any state whose second coordinate is the speed (the ACC's `[p, v, z]`, the powertrain
/// model's `[p, v, z, F]`): the gain reads only the speed.
impl<const N: usize> ObserverGain<N, 2> for AccObserverGain {
    fn r(&self, x: &SVector<f64, N>) -> SVector<f64, 2> {
        vector![self.l_1 * x[V], self.l_2 * x[V]]
    }
    fn s(&self, _x: &SVector<f64, N>) -> SMatrix<f64, 2, N> {
        let mut s = SMatrix::<f64, 2, N>::zeros();
        (s[(0, V)], s[(1, V)]) = (self.l_1, self.l_2);
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd<F: Fn(&AccState) -> f64>(fun: F, x: &AccState, i: usize) -> f64 {
        let eps = 1e-6 * (1.0 + x[i].abs());
        let mut a = *x;
        let mut b = *x;
        a[i] += eps;
        b[i] -= eps;
        (fun(&a) - fun(&b)) / (2.0 * eps)
    }

    /// The single-expression bounds (speed sweep, braking-distance h') agree with the
    /// per-operation interval path to a few ulps in both directions, over random holds, and the
    /// standstill point stays exactly 0.
    #[test]
    fn single_expression_bounds_match_the_per_operation_path() {
        use crate::model::check::Rng;
        use crate::plants::acc::AccControllerParams;
        let m = AccControllerParams::default().model();
        let mut rng = Rng::new(11);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-13 * (1.0 + a.abs().max(b.abs()));
        for _ in 0..20000 {
            let v = rng.range(0.0, 40.0);
            let v0 = Interval::new(v, v + rng.range(0.0, 0.5));
            let f = rng.range(-20000.0, 20000.0);
            let force = Interval::new(f, f + rng.range(0.0, 3000.0));
            let t = rng.range(1e-6, 0.5);
            let (vb, ab) = m.speed_sweep(v0, t, force);
            let (vm, am) = m.speed_sweep_monotone(v0, t, force);
            for (x, y) in [
                (vb.lo, vm.lo),
                (vb.hi, vm.hi),
                (ab.lo, am.lo),
                (ab.hi, am.hi),
            ] {
                assert!(close(x, y), "{v0:?} {force:?} {t}: {x} vs {y}");
            }
            let generic = {
                let slope = vm.div_pos(m.b_e) + m.t_h;
                -(Interval::point(vm.hi) + slope * am).hi
            };
            assert!(close(m.braking_distance_hdot(vm, am), generic));
        }
        let zero = Interval::point(0.0);
        assert_eq!(m.braking_distance_hdot(zero, zero), 0.0);
        // Held at standstill by a braking force: the box stays exactly at v = 0.
        let braking = Interval::point(-0.3 * m.m * m.g);
        assert_eq!(m.speed_sweep_monotone(zero, 0.01, braking).0, zero);
    }

    /// h_lower is below h and within rounding of it, for both barriers, and exact at the
    /// standstill gap (h = 0 with v = v_l = 0).
    #[test]
    fn h_lower_is_h_rounded_down() {
        use crate::plants::acc::AccControllerParams;
        for p in [AccControllerParams::paper(), AccControllerParams::default()] {
            let m = p.model();
            let barrier = m.barrier;
            for (x, v_l) in states() {
                let (h, lo) = (m.h(&x, &v_l), m.h_lower(&x, &v_l));
                assert!(
                    lo <= h && h - lo <= 1e-12 * (1.0 + h.abs()),
                    "{barrier:?} {x:?}: {lo} {h}"
                );
            }
            let gap = match barrier {
                Barrier::Paper => 0.0,
                Barrier::BrakingDistance => m.d_standstill,
            };
            assert_eq!(m.h_lower(&vector![0.0, 0.0, gap], &0.0), 0.0, "{barrier:?}");
        }
    }

    fn states() -> Vec<(AccState, f64)> {
        let mut out = Vec::new();
        for &v in &[0.0, 5.0, 14.0, 20.0, 31.0] {
            for &z in &[3.0, 25.0, 100.0] {
                for &v_l in &[0.0, 14.0, 22.0] {
                    out.push((vector![7.0, v, z], v_l));
                }
            }
        }
        out
    }

    #[test]
    fn gradients_match_finite_differences() {
        let m = AccModel::default();
        for (x, w) in states() {
            let gh = m.grad_h(&x, &w);
            let gv = m.grad_clf(&x, &w);
            for i in 0..3 {
                assert!(
                    (gh[i] - fd(|y| m.h(y, &w), &x, i)).abs() < 1e-6,
                    "dh/dx{i} at {x:?}"
                );
                assert!(
                    (gv[i] - fd(|y| m.clf(y, &w), &x, i)).abs() < 1e-5,
                    "dV/dx{i} at {x:?}"
                );
            }
        }
    }

    #[test]
    fn lie_derivatives_are_time_derivatives_along_the_flow() {
        // Lf h + Lg1 h u + Lg2 h d equals dh/dt along x' = f + g1 u + g2 d, by finite differences in time.
        let m = AccModel::default();
        for (x, w) in states() {
            let (u, d) = (1234.0, -87.0);
            let lie = m.lie(&x, &w);
            let xdot = m.f(&x, &w) + m.g1(&x) * u + m.g2(&x) * d;
            let dt = 1e-6;
            let hdot = (m.h(&(x + xdot * dt), &w) - m.h(&(x - xdot * dt), &w)) / (2.0 * dt);
            let vdot = (m.clf(&(x + xdot * dt), &w) - m.clf(&(x - xdot * dt), &w)) / (2.0 * dt);
            assert!((lie.lf_h + lie.lg1_h * u + lie.lg2_h * d - hdot).abs() < 1e-6);
            let lg2_v = m.grad_clf(&x, &w).dot(&m.g2(&x));
            assert!((lie.lf_v + lie.lg1_v * u + lg2_v * d - vdot).abs() < 1e-5);
            assert!(
                (m.g1(&x) * m.k_d(&x) + m.g2(&x)).norm() < 1e-15,
                "g1 k_d = -g2"
            );
        }
    }

    /// The paper's model with a lead that brakes at up to 9 m/s^2, in both barriers.
    fn models() -> [AccModel; 2] {
        let base = AccModel {
            a_lead_max: 9.0,
            b_e: 9.81 - 9.81 * 300.0 / 1650.0,
            ..AccModel::default()
        };
        [
            base,
            AccModel {
                barrier: Barrier::BrakingDistance,
                ..base
            },
        ]
    }

    #[test]
    fn hold_bound_is_below_h_dot_on_sampled_trajectories() {
        // Euler-integrated trajectories with a disturbance and a lead acceleration drawn inside
        // the declared intervals; h' along them never falls below the segment's bound.
        let mut rng = crate::model::check::Rng::new(11);
        let mut rand = move || rng.unit();
        for m in models() {
            let (u_min, u_max) = m.input_bounds();
            for (x, w) in states() {
                for &period in &[0.001, 0.01, 0.1] {
                    for _ in 0..6 {
                        let u = u_min + (u_max - u_min) * rand();
                        let d = Interval::new(-300.0 + 100.0 * rand(), 100.0 + 200.0 * rand());
                        let seg =
                            m.hold_segment(&m.region_at(&x, &w), period, Interval::point(u), d);
                        let (mut v, mut v_l) = (x[V], w);
                        let n = 200;
                        let dt = period / n as f64;
                        let dist = d.lo + d.width() * rand();
                        let lead_acc = m.a_lead_max * (2.0 * rand() - 1.0);
                        for _ in 0..=n {
                            let mut acc = (-m.drag(v) + u + m.g * dist) / m.m;
                            if v <= 0.0 && acc < 0.0 {
                                acc = 0.0;
                            }
                            let la = if v_l <= 0.0 {
                                lead_acc.max(0.0)
                            } else {
                                lead_acc
                            };
                            let grad_wl = match m.barrier {
                                Barrier::Paper => (v - v_l) / (m.c_d * m.g),
                                Barrier::BrakingDistance => v_l / m.a_lead_max,
                            };
                            let hdot = (v_l - v) + m.dh_dv(v, v_l) * acc + grad_wl * la;
                            assert!(
                                hdot >= seg.hdot_min - 1e-9,
                                "{:?} T={period}: h' = {hdot} < bound {}",
                                m.barrier,
                                seg.hdot_min
                            );
                            assert!(seg.reached.v.contains(v) && seg.reached.v_l.contains(v_l));
                            v = (v + acc * dt).max(0.0);
                            v_l = (v_l + la * dt).max(0.0);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn braking_distance_barrier_is_the_declared_formula() {
        let m = models()[1];
        let x = vector![0.0, 20.0, 100.0];
        let want = 100.0 - 2.0 - 1.8 * 20.0 - 400.0 / (2.0 * m.b_e) + 196.0 / 18.0;
        assert!((m.h(&x, &14.0) - want).abs() < 1e-12);
    }
}
