//! Adaptive cruise control through a powertrain: `x = [p, v, z, F]`,
//! `m_true v' = F - F_r(v) + g d(t)`, `z' = v_l - v`, `F' = (sat(u(t - D)) - F) / tau` with the
//! lag tau anywhere in `[tau_min, tau_max]`, the true mass anywhere in `[m_min, m_max]`, the
//! actuator saturating at `-c_d m_true g` and `c_a m_true g`, and the dead time D a whole number
//! of samples (the controller's window starts after the commands in flight).
//!
//! Two barriers (docs/margin.md, "Actuator lag"):
//! - the promise, the braking-distance barrier of the ACC,
//!   `h = z - d_0 - T_h v - v^2 / (2 b_e) + v_l^2 / (2 a_lead_max)`, `b_e = c_d g - g d_max / m_min`
//!   (the braking deceleration guaranteed for the worst mass and disturbance);
//! - the set the certificate keeps, `h_lag = z - d_0 - T_h psi(v + tau_max a+) - D(v, s) +
//!   v_l^2 / (2 a_lead_max)` with the stopping distance (tau = tau_max)
//!   `D = (v + tau s+)^2 / (2 b_e) - tau^2 (s+ - G(s+ E))`, `E = exp(-v / (b_e tau))`,
//!   `G(x) = x - x^2 / (2 b_e)` up to b_e and `b_e / 2` above. Here `a = v'` is the
//!   acceleration now (the measured force and the observer's estimate of d give it) and `s = a +
//!   b_e + phi(u)` how far it is above the deceleration `-b_e` full braking settles at. `u =
//!   Delta - (g d - F_r(v)) / m_true` is the room the disturbance has left to push (`Delta = g
//!   d_max / m_min`), and `phi(u) = u - u^2 / (2 R)` up to `R = tau (F_r' accel_max + g dd_max)
//!   / m_min`, `R / 2` above. Under full braking `v' + tau s' <= -b_e` and `tau s' <= -s +
//!   phi`: the rate of d can only use up the room it has, and phi pays for it where the room is
//!   small. `s E` bounds what is left of s when the car stops (a stop from v takes at least `v /
//!   b_e`), and `G(s E)` is the exact distance's credit for it. Then `D' <= -v` and `h_lag' >=
//!   0`. `D >= v^2 / (2 b_e)`, so `h_lag <= h` and `h_lag >= 0` keeps the promise. At cruise (a
//!   = 0, d far from d_max, E ~ 0) `D = v^2 / (2 b_e) + v tau (1 + R / (2 b_e)) - tau^2 b_e / 2`:
//!   the lag costs the distance driven in it and `v tau R / (2 b_e)`. The relative degree 2 (u
//!   reaches h only through F) is absorbed in the construction: h_lag sees F through a and s.
//!
//! The observer estimates the disturbance the nominal mass m sees, `d~ = d + (m - m_true) a /
//! g` (so `a = (F - F_r + g d~) / m` exactly, whatever the true mass); the part of its change
//! that comes from the mass error is bounded from the measured force change
//! ([`ControlAffine::lumped_change_bound`]).

use nalgebra::{Vector4, vector};

use crate::elementary;
use crate::interval::{Interval, add_down, add_up, mul_down, mul_up};
use crate::model::{ControlAffine, DecidedHold, HoldSegment, h_after, hold_by_hold};
use crate::plants::acc::response::{Approach, Response, new_lead};

pub type AccLagState = Vector4<f64>;

/// Indices into the state `[p, v, z, F]`.
pub const P: usize = 0;
pub const V: usize = 1;
pub const Z: usize = 2;
pub const F: usize = 3;

/// Below this speed (m/s) at either end of a hold the car may have been held at standstill.
pub const STANDSTILL_SPEED: f64 = 0.05;

/// The vehicle and its powertrain as the controller knows them: nominal values and the
/// intervals the certificate covers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccLagModel {
    /// Nominal mass (the observer's).
    pub m: f64,
    pub m_min: f64,
    pub m_max: f64,
    pub g: f64,
    pub f0: f64,
    pub f1: f64,
    pub f2: f64,
    pub c_a: f64,
    pub c_d: f64,
    pub t_h: f64,
    /// Below this speed the time headway fades ([`faded_headway`]); 0: `T_h v` throughout.
    pub v_fade: f64,
    pub v_d: f64,
    /// Speed gain of the reference force u_ref = F_r(v) - m k_v (v - v_d).
    pub k_v: f64,
    pub d_standstill: f64,
    pub a_lead_max: f64,
    pub tau_min: f64,
    pub tau_max: f64,
    /// Quadratic drag inside the lag: `F' = (sat(u(t - D)) - F) / tau - f2_lag v^2`.
    pub f2_lag: f64,
    /// Bound on the whole true disturbance |d| (kg).
    pub d_max: f64,
    /// Bound on its rate |d'| (kg/s).
    pub dd_max: f64,
    /// b_e of the promise.
    pub b_e: f64,
    /// `b_e - R`, R the rate reserve of the certificate's set: under full braking `v + tau_max a`
    /// falls at least at b_q (it must be > 0).
    pub b_q: f64,
    /// Largest |a| the rate reserve accounts for (the drag's share of R).
    pub accel_max: f64,
    /// The response outside the safe set ([`crate::plants::acc::response`]).
    pub response: Response,
    /// The dead time D (s): with tau_max, how long a command takes to act.
    pub dead_time: f64,
}

impl AccLagModel {
    /// Rolling and aerodynamic resistance `F_r = f0 + f1 v + f2 v^2`.
    pub fn drag(&self, v: f64) -> f64 {
        self.f0 + self.f1 * v + self.f2 * v * v
    }

    /// The headway speed `psi(r)` over a box of speeds `r >= 0` ([`faded_headway`], increasing).
    fn headway(&self, r: Interval) -> Interval {
        if self.v_fade == 0.0 {
            return r;
        }
        let at = |x: f64| {
            let x = Interval::point(x.max(0.0));
            if x.lo < self.v_fade {
                x.square().div_pos(self.v_fade)
            } else {
                x
            }
        };
        Interval::new(at(r.lo).lo, at(r.hi).hi)
    }

    /// `psi'(r)` over a box of speeds: `2 r / v_fade` below v_fade, 1 above (both at v_fade).
    fn headway_slope(&self, r: Interval) -> Interval {
        if self.v_fade == 0.0 {
            return Interval::point(1.0);
        }
        let below = |x: f64| Interval::point(x.max(0.0)).div_pos(0.5 * self.v_fade);
        if r.hi < self.v_fade {
            Interval::new(below(r.lo).lo, below(r.hi).hi)
        } else if r.lo >= self.v_fade {
            Interval::point(1.0)
        } else {
            Interval::new(below(r.lo).lo.min(1.0), 2.0)
        }
    }

    /// `psi'(r) r'`: the rate itself where the headway does not fade.
    fn faded(&self, rate: Interval, slope: Interval) -> Interval {
        if self.v_fade == 0.0 {
            rate
        } else {
            rate * slope
        }
    }

    /// `[1 / m_max, 1 / m_min]`.
    fn inverse_mass(&self) -> Interval {
        Interval::point(1.0) / Interval::new(self.m_min, self.m_max)
    }

    /// The force the powertrain can deliver: `[-c_d m_max g, c_a m_max g]`.
    fn force_range(&self) -> Interval {
        Interval::new(
            -self.c_d * self.m_max * self.g,
            self.c_a * self.m_max * self.g,
        )
    }

    /// Where the delivered force can be, with the lag's drag `offset` (`tau f2_lag v^2`) moving
    /// its target below the brakes' saturation.
    fn force_envelope(&self, offset: Interval) -> Interval {
        let r = self.force_range();
        Interval::new(r.lo - offset.hi.max(0.0), r.hi)
    }

    /// What a command in `u` becomes after the saturation `[-c_d m_true g, c_a m_true g]`, for
    /// any true mass.
    fn saturated(&self, u: Interval) -> Interval {
        let (lo_d, hi_d) = (
            -self.c_d * self.m_max * self.g,
            -self.c_d * self.m_min * self.g,
        );
        let (lo_a, hi_a) = (
            self.c_a * self.m_min * self.g,
            self.c_a * self.m_max * self.g,
        );
        Interval::new(u.lo.clamp(lo_d, lo_a), u.hi.clamp(hi_d, hi_a))
    }

    /// h_lag' at one state of the class the hold bound covers, at the start of a hold under
    /// the command `u`: the car moving at the sample's `v` and `F`, the true mass the nominal
    /// one, `d = d_hat` constant, the lead braking at a_lead_max, the lag at either end of its
    /// interval (the smaller of the two). Every hold bound from the sample's box is at most
    /// this, so `psi(u) <= this + beta_c h_start`: a cheap proof that an input is not
    /// certified ([`ControlAffine::hold_rate_above`]). `None` where the car may stand, a is 0
    /// (the reaction term's kink) or u is full braking (its bound is then raised to 0).
    pub fn h_lag_rate_at(&self, x: &AccLagState, d_hat: f64, u: f64) -> Option<f64> {
        let (v, f) = (x[V], x[F]);
        let m = self.m;
        let a = (f - self.drag(v) + self.g * d_hat) / m;
        let full_braking = u <= -self.c_d * self.m_max * self.g;
        let in_class = self.m_min <= m && m <= self.m_max && d_hat.abs() <= self.d_max;
        if !(v > STANDSTILL_SPEED && a != 0.0 && a.is_finite() && in_class) || full_braking {
            return None;
        }
        let (b, tau_x) = (self.b_e, self.tau_max);
        // The set's functions at this one point (enclosures a few ulps wide: their midpoints,
        // within the margin added below).
        let mid = |x: Interval| 0.5 * (x.lo + x.hi);
        let point = Interval::point;
        let sat = u.clamp(-self.c_d * m * self.g, self.c_a * m * self.g);
        let slope = mid(self.drag_slope(point(v)));
        // d' = 0: the rate of (g d - F_r) / m is -F_r' v' / m.
        let delta_rate = -slope * a / m;
        let share = mid(self.drift_share(self.push_room(point(a), point(f / m))));
        let s = mid(self.settling_at(a, f / m));
        let s_plus = s.max(0.0);
        let e = mid(self.settle_fraction(point(v)));
        let kept = mid(self.credit_slope(point(s_plus * e))) * e;
        let lever = (v + tau_x * s_plus - tau_x * b * (1.0 - kept)).max(0.0);
        let shift = (tau_x * (b - kept * (b + s_plus))).clamp(0.0, tau_x * b);
        let r = v + tau_x * a.max(0.0);
        let psi_slope = self.headway_slope(Interval::point(r)).hi;
        let at = |tau: f64| {
            let force_rate = (sat - f) / tau - self.f2_lag * v * v;
            let accel_rate = (force_rate - slope * a) / m;
            let s_rate = force_rate / m + share * delta_rate;
            let reaction = if a > 0.0 { a + tau_x * accel_rate } else { a };
            let stopping = if s > 0.0 { a + tau_x * s_rate } else { a };
            let distance = (lever * stopping + shift * a) / b;
            let terms = [v, self.t_h * psi_slope * reaction, distance];
            let magnitude: f64 = terms.iter().map(|t| t.abs()).sum::<f64>()
                + (tau_x * accel_rate).abs()
                + (tau_x * s_rate).abs();
            // h' = -v - T_h psi' (v' + tau_max a' [a > 0]) - D', rounded up generously.
            -(terms.iter().sum::<f64>()) + 1e-9 * (1.0 + magnitude)
        };
        let lags = [self.tau_min, self.tau_max];
        let rate = lags
            .iter()
            .filter(|&&tau| tau > 0.0)
            .map(|&tau| at(tau))
            .fold(f64::INFINITY, f64::min);
        rate.is_finite().then_some(rate)
    }

    /// Whether no true mass saturates a command in `u` (`sat(u) = u` for every mass).
    #[inline]
    fn saturates_none(&self, u: Interval) -> bool {
        -self.c_d * self.m_min * self.g <= u.lo && u.hi <= self.c_a * self.m_min * self.g
    }

    /// `(sat(u) - F_0) / m_true` over the true masses (sat depends on the mass): the extremes lie
    /// at the ends of [m_min, m_max] or where a saturation limit crosses u, since the quotient is
    /// monotone in m between those.
    fn pull_over_masses(&self, u: Interval, force: Interval) -> Interval {
        let at = |m: f64| {
            let (lo, hi) = (-self.c_d * m * self.g, self.c_a * m * self.g);
            (Interval::new(u.lo.clamp(lo, hi), u.hi.clamp(lo, hi)) - force).div_pos(m)
        };
        let mut out = at(self.m_min).hull(at(self.m_max));
        for end in [u.lo, u.hi] {
            for m in [-end / (self.c_d * self.g), end / (self.c_a * self.g)] {
                if m > self.m_min && m < self.m_max {
                    out = out.hull(at(m));
                }
            }
        }
        out
    }

    /// `tau f2_lag v^2` over the lags and the speeds: how far the lag's own drag moves its target.
    fn lag_drag(&self, v: Interval) -> Interval {
        if self.f2_lag == 0.0 {
            return Interval::point(0.0);
        }
        v.square().scale(self.f2_lag) * Interval::new(self.tau_min, self.tau_max)
    }

    /// Accelerations possible from the force and the speed alone, `(F - F_r(v) + g d) /
    /// m_true` with |d| <= d_max.
    fn physical_accel(&self, v: Interval, force: Interval, inv_m: Interval) -> Interval {
        let drag = v.max_with(0.0).quadratic(self.f0, self.f1, self.f2);
        let dist = Interval::new(-self.d_max, self.d_max).scale(self.g);
        (force - drag + dist) * inv_m
    }

    pub(super) fn hold_shared(
        &self,
        start: &AccLagRegion,
        duration: f64,
        d: Interval,
        d_rate: Interval,
    ) -> HoldShared {
        let lead = self.a_lead_max;
        let class_rate = Interval::new(-self.dd_max, self.dd_max);
        let rate = if self.uses_rate_forecast() {
            d_rate.clip(class_rate)
        } else {
            class_rate
        };
        HoldShared {
            dist_rate: rate.scale(self.g),
            inv_m: self.inverse_mass(),
            reach: if self.tau_min > 0.0 {
                (-(-duration / self.tau_min).exp_m1() * (1.0 + 1e-12)).min(1.0)
            } else {
                1.0
            },
            a_bound: self.accel_bound(start.v.hi.max(0.0), duration),
            // With an exactly known mass the observer's d is the true one.
            d_true: if self.m_min == self.m_max {
                d.clip(Interval::new(-self.d_max, self.d_max))
            } else {
                Interval::new(-self.d_max, self.d_max)
            },
            v_l: start
                .v_l
                .sweep(Interval::new(-lead, lead), duration)
                .max_with(0.0),
        }
    }

    /// A bound on |v'| over a hold of `period` from speed `v`: a fixed point of `a >= (|F|max +
    /// g d_max + F_r(|v| + a T)) / m_min`.
    pub fn accel_bound(&self, v: f64, period: f64) -> f64 {
        let force = self.force_range().mag();
        let bound = |a: f64| {
            let s = v.abs() + a * period;
            (force + self.g * self.d_max + self.drag(s)) / self.m_min
        };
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

    /// `R = tau_max rho = b_e - b_q`: how far the disturbance's rate and the drag's slope can
    /// move the settled deceleration over one lag, `rho >= |(g d' - F_r'(v) v') / m_true|`.
    fn rate_reserve(&self) -> f64 {
        self.b_e - self.b_q
    }

    /// `Delta = c_d g - b_e = g d_max / m_min`, the largest `(g d - F_r(v)) / m_true`.
    fn push_max(&self) -> f64 {
        self.c_d * self.g - self.b_e
    }

    /// `phi(u) = u - u^2 / (2 R)` for u in [0, R], `R / 2` above, 0 below, over a box of u
    /// (nondecreasing): the share of the rate reserve the set keeps when `(g d - F_r) / m_true`
    /// is u below its largest. `phi' = (1 - u / R)+` lets the disturbance's rate use up the
    /// reserve only where d has room to grow.
    fn reserve_used(&self, u: Interval) -> Interval {
        let r = self.rate_reserve();
        if !(r > 0.0) {
            return Interval::point(0.0);
        }
        let at = |x: f64| {
            if x <= 0.0 {
                Interval::point(0.0)
            } else if x >= r {
                Interval::point(0.5 * r)
            } else {
                let x = Interval::point(x);
                x - x.square().div_pos(2.0 * r)
            }
        };
        Interval::new(at(u.lo).lo, at(u.hi).hi)
    }

    /// `1 - phi'(u) = min(u / R, 1)+` over a box of u: the share of the drift that moves s.
    fn drift_share(&self, u: Interval) -> Interval {
        let r = self.rate_reserve();
        if !(r > 0.0) {
            return Interval::point(1.0);
        }
        let share = u.max_with(0.0).div_pos(r);
        Interval::new(share.lo.min(1.0), share.hi.min(1.0))
    }

    /// `u = Delta - a + F / m_true` over a box, with `w = F / m_true`.
    fn push_room(&self, a: Interval, w: Interval) -> Interval {
        Interval::point(self.push_max()) - a + w
    }

    /// The settling deceleration's excess `s = a + b_e + phi(u)` over a box of `a` and `w = F /
    /// m_true`: nondecreasing in a (`phi' <= 1`) and in w, so its ends are at the box's corners.
    /// Under full braking `tau_max s' <= -s` (docs/margin.md, "Actuator lag").
    fn settling(&self, a: Interval, w: Interval) -> Interval {
        Interval::new(
            self.settling_at(a.lo, w.lo).lo,
            self.settling_at(a.hi, w.hi).hi,
        )
    }

    /// s at one point `(a, w)`, enclosed.
    fn settling_at(&self, a: f64, w: f64) -> Interval {
        let (a, w) = (Interval::point(a), Interval::point(w));
        a + self.b_e + self.reserve_used(self.push_room(a, w))
    }

    /// `E = exp(-v / (b_e tau_max))` over a box of speeds (decreasing): at most the fraction of
    /// s left when the car stops (a stop from v takes at least `v / b_e`, and s decays at
    /// least at `1 / tau_max` relative to that clock).
    fn settle_fraction(&self, v: Interval) -> Interval {
        let k = self.b_e * self.tau_max;
        let at = |x: f64| elementary::exp(Interval::point(-x.max(0.0)).div_pos(k));
        if v.lo == v.hi {
            return at(v.lo);
        }
        Interval::new(at(v.hi).lo, at(v.lo).hi)
    }

    /// `G(x) = x - x^2 / (2 b_e)` up to b_e, `b_e / 2` above, over a box of `x >= 0`
    /// (nondecreasing).
    fn credit(&self, x: Interval) -> Interval {
        let b = self.b_e;
        let at = |x: f64| {
            if x >= b {
                Interval::point(0.5 * b)
            } else {
                let x = Interval::point(x.max(0.0));
                x - x.square().div_pos(2.0 * b)
            }
        };
        Interval::new(at(x.lo).lo, at(x.hi).hi)
    }

    /// `G'(x) = (1 - x / b_e)+` over a box of `x >= 0` (nonincreasing).
    fn credit_slope(&self, x: Interval) -> Interval {
        let slope = Interval::point(1.0) - x.max_with(0.0).div_pos(self.b_e);
        Interval::new(slope.lo.max(0.0), slope.hi.max(0.0))
    }

    /// The stopping distance the set keeps, `D = (v + tau s+)^2 / (2 b_e) - tau^2 s+ + tau^2
    /// G(s+ E)` (tau = tau_max, [`AccLagModel::settle_fraction`], [`AccLagModel::credit`]):
    /// `v^2 / (2 b_e) + v tau s / b_e - tau^2 (s - s E) (1 - (s + s E) / (2 b_e))` while s <=
    /// b_e. Nondecreasing in v and in s, so its largest value over a box is at (v.hi, s.hi).
    fn stopping_distance(&self, v: f64, s: f64) -> Interval {
        let tau = self.tau_max;
        let (v, s) = (Interval::point(v.max(0.0)), Interval::point(s.max(0.0)));
        let q = v + s.scale(tau);
        let left = self.credit(s * self.settle_fraction(v));
        q.square().div_pos(2.0 * self.b_e) - (s - left).scale(tau).scale(tau)
    }

    /// The certificate's barrier over a box of the speed, the gap, the acceleration `a`, `w = F
    /// / m_true` and the lead's speed: `h_lag` decreases with v (v >= 0), with a and with w, so
    /// its lower end is at the fast end and the corner of the largest a and w.
    fn lag_barrier(
        &self,
        v: Interval,
        z: Interval,
        a: Interval,
        w: Interval,
        v_l: Interval,
    ) -> Interval {
        let tau = self.tau_max;
        let v = v.max_with(0.0);
        let a_up = Interval::point(a.hi);
        let reaction = self
            .headway(v + a_up.max_with(0.0).scale(tau))
            .scale(self.t_h);
        let s = self.settling_at(a.hi, w.hi).hi;
        z - Interval::point(self.d_standstill) - reaction - self.stopping_distance(v.hi, s)
            + v_l.square().div_pos(2.0 * self.a_lead_max)
    }

    /// Whether a hold under `u` is full braking for every true mass (`sat(u) = -c_d m_true g`)
    /// over a box inside the domain R is designed for (speeds up to [`DESIGN_SPEED`],
    /// |a| <= accel_max). There h_lag' >= 0 at every state, whatever the lag, the mass, the
    /// disturbance and the lead within their class (docs/margin.md, "Full braking keeps
    /// h_lag"): with `a = (F - F_r + g d) / m_true`, `tau_max a' <= -(a + b_e) - u + tau_max
    /// delta'` (`delta = (g d - F_r) / m_true`, `tau_max |delta'| <= R`), so `v' + tau_max s' <=
    /// -b_e` and `tau_max s' <= -s + phi(u)`; each branch of D then gives `D' <= -v`, and the
    /// reaction term only falls.
    ///
    /// [`DESIGN_SPEED`]: super::params::DESIGN_SPEED
    fn brakes_fully(&self, u: Interval, speeds: Interval, accel: Interval) -> bool {
        u.hi <= -self.c_d * self.m_max * self.g
            && speeds.hi <= super::params::DESIGN_SPEED
            && accel.mag() <= self.accel_max
    }

    /// The car may have stopped during the hold from `x0` to `x1` if either sample is slow or
    /// the strongest deceleration could have brought it to rest between them.
    fn may_have_stopped(&self, x0: &AccLagState, x1: &AccLagState, dt: f64) -> bool {
        let decel =
            (self.drag(x0[V].max(0.0)) + self.c_d * self.m_max * self.g + self.g * self.d_max)
                / self.m_min;
        x0[V].min(x1[V]) <= STANDSTILL_SPEED || x0[V] - decel * dt <= STANDSTILL_SPEED
    }

    /// The promise h over a box.
    fn promise(&self, v: Interval, z: Interval, v_l: Interval) -> Interval {
        z - Interval::point(self.d_standstill)
            - self.headway(v).scale(self.t_h)
            - v.square().div_pos(2.0 * self.b_e)
            + v_l.square().div_pos(2.0 * self.a_lead_max)
    }
}

/// The headway speed psi(v) of the time gap `T_h psi(v)`: `v` from v_fade up and `v^2 / v_fade`
/// below (continuous, increasing, `psi <= v`; `psi' = 2 v / v_fade` below v_fade, so 0 at rest);
/// `v` itself with `v_fade = 0`. With `T_h v` the last approach to a stopped lead follows `v' =
/// -v / (T_h + v / b)` on the barrier's boundary and never ends; with the fade the headway's
/// share of the braking distance is `T_h v^2 / v_fade` near rest and the car stops in finite
/// time. Above v_fade the promise is unchanged.
pub fn faded_headway(v: f64, v_fade: f64) -> f64 {
    let v = v.max(0.0);
    if v < v_fade { v * v / v_fade } else { v }
}

/// What a hold's bound shares across the inputs the certificate's search tries.
#[derive(Clone, Copy, Debug)]
pub(super) struct HoldShared {
    /// `g d'` over the hold.
    dist_rate: Interval,
    inv_m: Interval,
    /// 1 - exp(-T / tau_min), rounded up: the largest fraction of the way F moves.
    reach: f64,
    /// A bound on |v'| over the hold.
    a_bound: f64,
    /// The true disturbance over the hold.
    d_true: Interval,
    v_l: Interval,
}

/// The reachable box of what h_lag' depends on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccLagRegion {
    pub v: Interval,
    /// Delivered force F.
    pub force: Interval,
    /// `a = (F - F_r(v) + g d) / m_true`, the acceleration while the car moves (the one its
    /// forces would give when it is held at standstill).
    pub accel: Interval,
    pub v_l: Interval,
}

impl ControlAffine<4> for AccLagModel {
    /// The lead vehicle's speed v_l (m/s).
    type Exo = f64;

    /// The nominal model (the observer reads only the v row; F's row uses the lag's midpoint).
    fn f(&self, x: &AccLagState, v_l: &f64) -> AccLagState {
        let tau = 0.5 * (self.tau_min + self.tau_max);
        vector![
            x[V],
            (x[F] - self.drag(x[V])) / self.m,
            v_l - x[V],
            -x[F] / tau
        ]
    }
    fn g1(&self, _x: &AccLagState) -> AccLagState {
        vector![0.0, 0.0, 0.0, 2.0 / (self.tau_min + self.tau_max)]
    }
    fn g2(&self, _x: &AccLagState) -> AccLagState {
        vector![0.0, self.g / self.m, 0.0, 0.0]
    }
    /// The promise, the braking-distance barrier.
    fn h(&self, x: &AccLagState, v_l: &f64) -> f64 {
        x[Z] - self.d_standstill
            - self.t_h * faded_headway(x[V], self.v_fade)
            - x[V] * x[V] / (2.0 * self.b_e)
            + v_l * v_l / (2.0 * self.a_lead_max)
    }
    fn h_lower(&self, x: &AccLagState, v_l: &f64) -> f64 {
        self.promise(
            Interval::point(x[V]),
            Interval::point(x[Z]),
            Interval::point(*v_l),
        )
        .lo
    }
    /// The certificate's set h_lag at the sample, with the acceleration from the measured force
    /// and `d~` in `d_now`.
    fn h_lower_given(&self, x: &AccLagState, v_l: &f64, d_now: Interval) -> f64 {
        let r = self.region_given(x, v_l, d_now);
        let w = r.force * self.inverse_mass();
        self.lag_barrier(r.v, Interval::point(x[Z]), r.accel, w, r.v_l)
            .lo
    }
    fn grad_h(&self, x: &AccLagState, _v_l: &f64) -> AccLagState {
        let slope = self.headway_slope(Interval::point(x[V])).hi;
        vector![0.0, -(self.t_h * slope + x[V] / self.b_e), 1.0, 0.0]
    }
    fn clf(&self, x: &AccLagState, _v_l: &f64) -> f64 {
        (x[V] - self.v_d).powi(2)
    }
    fn grad_clf(&self, x: &AccLagState, _v_l: &f64) -> AccLagState {
        vector![0.0, 2.0 * (x[V] - self.v_d), 0.0, 0.0]
    }
    /// The force that settles the speed at v_d with the rate k_v: u reaches V only through the
    /// lag, so the QP's CLF row does not move u and the reference does the tracking.
    fn u_ref(&self, x: &AccLagState, _v_l: &f64) -> f64 {
        self.drag(x[V].max(0.0)) - self.m * self.k_v * (x[V] - self.v_d)
    }
    /// Commands up to the saturation of the heaviest car: the actuator clips them to the true
    /// mass's.
    fn input_bounds(&self) -> (f64, f64) {
        let r = self.force_range();
        (r.lo, r.hi)
    }
    /// g1 k_d = -g2 has no solution here (d enters v', u enters F'); the compensation cancels
    /// d at steady state, and the certificate bounds the hold with d and u apart.
    fn k_d(&self, _x: &AccLagState) -> f64 {
        -self.g
    }
    fn safest_input(&self, _x: &AccLagState, _v_l: &f64) -> Option<f64> {
        Some(self.input_bounds().0)
    }
    fn exo_rate_bound(&self) -> f64 {
        self.a_lead_max
    }

    type Region = AccLagRegion;

    /// Without the observer: the acceleration from the force and the class alone.
    fn region_at(&self, x: &AccLagState, v_l: &f64) -> AccLagRegion {
        let (v, force) = (Interval::point(x[V]), Interval::point(x[F]));
        AccLagRegion {
            v,
            force,
            accel: self.physical_accel(v, force, self.inverse_mass()),
            v_l: Interval::point(*v_l),
        }
    }

    /// `a = (F - F_r(v) + g d~) / m` with the nominal mass, exact for any true mass while the
    /// car moves, clipped to what the force allows. At standstill the brakes may hold the car:
    /// v' = 0, d~ = d, and the force-given a is `(F - F_r + g d) / m_true` for a true mass
    /// anywhere in [m_min, m_max] (which also holds a car starting, `m_true a / m_true`).
    fn region_given(&self, x: &AccLagState, v_l: &f64, d_now: Interval) -> AccLagRegion {
        let mut r = self.region_at(x, v_l);
        let drag = r.v.max_with(0.0).quadratic(self.f0, self.f1, self.f2);
        let net = r.force - drag + d_now.scale(self.g);
        let observed = if x[V] > 0.0 {
            net.div_pos(self.m)
        } else {
            net * self.inverse_mass()
        };
        r.accel = observed.clip(r.accel);
        r
    }

    /// The delivered force must lie within the saturation of the heaviest car (below it by at
    /// most the lag's drag at the design speed).
    fn check_state(&self, x: &AccLagState, _v_l: &f64) -> Result<(), String> {
        let fastest = Interval::point(super::params::DESIGN_SPEED);
        let r = self.force_envelope(self.lag_drag(fastest));
        let tol = 1e-9 * r.mag();
        if x[F] < r.lo - tol || x[F] > r.hi + tol {
            return Err(format!(
                "measured F = {} N is outside the powertrain's saturation [-c_d m_max g, c_a m_max g] = [{}, {}] N",
                x[F], r.lo, r.hi
            ));
        }
        Ok(())
    }

    fn resting_input(&self, x: &AccLagState) -> Option<f64> {
        Some(x[F])
    }

    /// h_lag' over the box reachable in the segment (module docs): `h_lag' >= -v - T_h psi'(r)
    /// (v' + tau a' [a > 0]) - D'`, the lead's terms being >= 0 for any lead within its rate
    /// bound, `b_e D' = (v + tau (s - b_e)+) (v' + tau s' [s > 0]) + tau min(s+, b_e) v'`, with
    /// `tau a' = (tau_max / tau) (sat(u) - F) / m_true - tau_max (F_r'(v) v' - g d') / m_true`
    /// and `tau s' = tau a' - phi'(u) (the drift's part of it)`. The force moves monotonically
    /// from F_0 towards sat(u), by at most the fraction `1 - exp(-T / tau_min)` of the way.
    fn hold_segment(
        &self,
        start: &AccLagRegion,
        duration: f64,
        u: Interval,
        d: Interval,
    ) -> HoldSegment<AccLagRegion> {
        self.hold_segment_given(start, duration, u, d, Interval::ENTIRE)
    }

    fn hold_segments<'a>(
        &'a self,
        start: &'a AccLagRegion,
        duration: f64,
        d: Interval,
    ) -> impl Fn(Interval) -> HoldSegment<AccLagRegion> + 'a {
        self.hold_segments_given(start, duration, d, Interval::ENTIRE)
    }

    /// The drift of a' is `g d' / m_true`: within the class's `|d'| <= dd_max`, and within the
    /// observer's forecast of d' where the mass is known exactly (a harmonic class).
    fn hold_segment_given(
        &self,
        start: &AccLagRegion,
        duration: f64,
        u: Interval,
        d: Interval,
        d_rate: Interval,
    ) -> HoldSegment<AccLagRegion> {
        self.segment(
            start,
            duration,
            u,
            &self.hold_shared(start, duration, d, d_rate),
        )
    }

    /// [`BOUNDARY_TOLERANCE`]: psi jumps where the box of a first reaches above 0 (the
    /// reaction term's a+), and the search halves its bracket there.
    fn boundary_tolerance(&self) -> Option<f64> {
        Some(BOUNDARY_TOLERANCE)
    }

    /// [`AccLagModel::h_lag_rate_at`].
    fn hold_rate_above(&self, x: &AccLagState, _v_l: &f64, d_hat: f64, u: f64) -> Option<f64> {
        self.h_lag_rate_at(x, d_hat, u)
    }

    /// The commands in flight followed through the lag ([`AccLagModel::in_flight`]).
    fn decided_holds(
        &self,
        start: &AccLagRegion,
        h_start: f64,
        holds: &[DecidedHold],
        d: Interval,
    ) -> (AccLagRegion, f64) {
        self.in_flight(start, h_start, holds, d)
    }

    /// With an exactly known mass the observer's lumped d~ is d, and its forecast of d' holds
    /// for the true one.
    fn uses_rate_forecast(&self) -> bool {
        self.m_min == self.m_max
    }

    /// What does not depend on the input (the masses, the lag's reach, the speed bound, the
    /// lead, the disturbance's rate) once per window.
    fn hold_segments_given<'a>(
        &'a self,
        start: &'a AccLagRegion,
        duration: f64,
        d: Interval,
        d_rate: Interval,
    ) -> impl Fn(Interval) -> HoldSegment<AccLagRegion> + 'a {
        let shared = self.hold_shared(start, duration, d, d_rate);
        move |u| self.segment(start, duration, u, &shared)
    }

    /// A gap <= 0 is a collision or a bad measurement, whatever the lead term of h says.
    fn collided(&self, x: &AccLagState, _v_l: &f64) -> bool {
        !(x[Z] > 0.0)
    }

    /// The promise without its headway term (and h_lag without its reaction term).
    fn collision_barrier(&self) -> Option<Self> {
        Some(Self { t_h: 0.0, ..*self })
    }

    /// The response of [`crate::plants::acc::response`] as the force that settles at its
    /// acceleration, `m a + F_r(v) - g d_hat`, reacting after a sample, the slowest lag and
    /// the dead time.
    fn proper_response(
        &self,
        x: &AccLagState,
        v_l: &f64,
        last: Option<(&f64, f64)>,
        d_hat: f64,
        period: f64,
    ) -> Option<Interval> {
        let v = x[V].max(0.0);
        let approach = Approach {
            v,
            v_l: *v_l,
            free_gap: x[Z] - self.d_standstill,
            dh_dv: -(self.t_h * self.headway_slope(Interval::point(v)).hi + v / self.b_e),
            reaction: period + self.tau_max + self.dead_time,
            lead_braking: crate::plants::acc::response::lead_braking(*v_l, last),
        };
        let force = |a: f64| self.m * a + self.drag(v) - self.g * d_hat;
        Some(self.response.inputs(&approach, force, self.input_bounds()))
    }

    fn exo_changed(
        &self,
        (x0, v_l0): (&AccLagState, &f64),
        (x1, v_l1): (&AccLagState, &f64),
        dt: f64,
    ) -> bool {
        let accel = self.accel_bound(x0[V].abs().max(x1[V].abs()), dt);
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

    fn input_response_text(&self) -> &'static str {
        "the delivered force F moved faster or slower than a lag in [tau_min, tau_max] after the dead time allows (the powertrain's response is outside its class)"
    }

    fn disturbance_class_text(&self) -> &'static str {
        "the measured disturbance integral is inconsistent with the disturbance class (d_max, dd_max) and the mass interval [m_min, m_max]"
    }

    /// The lead's speed changes by at most a_lead_max dt between samples and is never negative.
    fn exo_consistent(&self, v_l0: &f64, v_l1: &f64, dt: f64) -> bool {
        crate::plants::acc::lead_consistent(self.a_lead_max, *v_l0, *v_l1, dt)
    }

    /// The delivered force moves from F_0 towards sat(u) by the fraction `1 - exp(-dt / tau)` of
    /// the way for a lag tau in [tau_min, tau_max]: a measured F_1 outside that range (beyond
    /// rounding) shows a powertrain outside the class (a slower or faster lag, a longer dead
    /// time, a saturation of a mass outside [m_min, m_max]).
    fn input_response_consistent(
        &self,
        (x0, _): (&AccLagState, &f64),
        (x1, _): (&AccLagState, &f64),
        applied: Option<f64>,
        dt: f64,
    ) -> bool {
        let Some(u) = applied else { return true };
        let fraction = |tau: f64| {
            if tau > 0.0 {
                -(-dt / tau).exp_m1()
            } else {
                1.0
            }
        };
        let reach = Interval::new(fraction(self.tau_max), fraction(self.tau_min));
        let a = self.accel_bound(x0[V].max(x1[V]).max(0.0), dt);
        let speeds = Interval::new(x0[V].min(x1[V]), x0[V].max(x1[V]))
            .sweep(Interval::new(-a, a), dt)
            .max_with(0.0);
        let target = if self.f2_lag == 0.0 {
            self.saturated(Interval::point(u))
        } else {
            self.saturated(Interval::point(u)) - self.lag_drag(speeds)
        };
        let moved = (target - Interval::point(x0[F])) * reach;
        let expected = moved + x0[F];
        let tol = 1e-6 * (x0[F].abs() + u.abs()) + 1e-3;
        expected.lo - tol <= x1[F] && x1[F] <= expected.hi + tol
    }

    /// The car moved throughout the hold ([`AccLagModel::may_have_stopped`]).
    fn follows_model(
        &self,
        (x0, _): (&AccLagState, &f64),
        (x1, _): (&AccLagState, &f64),
        _u: f64,
        dt: f64,
    ) -> bool {
        !self.may_have_stopped(x0, x1, dt)
    }

    /// `d~ = d + (m - m_true) a / g` changes over the hold by `|m - m_true| |delta a| / g` beyond
    /// d itself, with `|delta a| <= (|delta F| + F_r' A dt + g dd_max dt) / m_true`: the force
    /// moves monotonically between the samples (the command is constant over a hold), so its
    /// change is the measured one.
    fn lumped_change_bound(
        &self,
        (x0, _): (&AccLagState, &f64),
        (x1, _): (&AccLagState, &f64),
        dt: f64,
    ) -> f64 {
        let spread = (self.m - self.m_min).max(self.m_max - self.m);
        // Held at standstill the whole hold (both samples stopped, and a force that cannot move
        // the car even with the strongest disturbance at both, so along the monotone path in
        // between): a = 0 throughout, and d~ = d.
        let held = |x: &AccLagState| x[V] <= 0.0 && x[F] + self.g * self.d_max < self.f0;
        if spread == 0.0 || (held(x0) && held(x1)) {
            return 0.0;
        }
        // The largest |m - m_true| / m_true is at an end of [m_min, m_max].
        let ratio = ((self.m - self.m_min) / self.m_min).max((self.m_max - self.m) / self.m_max);
        // d~ - d = (m - m_true) v' / g, with v' = a_f = (F - F_r(v) + g d) / m_true while the car
        // moves or starts and 0 while the brakes hold it. a_f changes by at most (|delta F| +
        // F_r' A dt + g dd_max dt) / m_true over the hold or any part of it (the force moves
        // monotonically), which bounds the change of v' in every case but one: v' jumps from
        // a_f to 0 when the brakes take a moving car. Starting is continuous (a_f crosses 0).
        let a = self.accel_bound(x0[V].max(x1[V]).max(0.0), dt);
        let speed = x0[V].abs().max(x1[V].abs()) + a * dt;
        let drag_slope = self.f1 + 2.0 * self.f2 * speed;
        let change = (x1[F] - x0[F]).abs() + drag_slope * a * dt + self.g * self.dd_max * dt;
        // Moving at the start and perhaps held at the end: the jump, |m_true a_f| <= |F_0 -
        // F_r(v_0)| + g d_max (once per stop, not per hold at rest).
        let stop = if x0[V] > 0.0 && x1[V] <= 0.0 {
            (x0[F] - self.drag(x0[V])).abs() + self.g * self.d_max
        } else {
            0.0
        };
        ratio * (change + stop) / self.g * (1.0 + 1e-9)
    }

    /// Along a hold the observer reads `f_v = (F - F_r(v)) / m`:
    /// `f_v'' = (F'' - F_r'' v'^2 - F_r' v'') / m`, `|F'| <= |sat(u) - F| / tau_min + f2_lag
    /// v^2`, `|F''| <= |F'| / tau_min + 2 f2_lag v |v'|`. F moves from F_0 towards its target
    /// `sat(u) - tau f2_lag v^2`, so `|sat(u) - F| <= |sat(u) - F_0| + tau_max f2_lag v^2` over
    /// the hold (the whole force range for an unknown u).
    fn drift_curvature_bound(
        &self,
        x: &AccLagState,
        _v_l: &f64,
        u: Option<f64>,
        period: f64,
        _d_max: f64,
        dd_max: f64,
    ) -> AccLagState {
        let a = self.accel_bound(x[V], period);
        let speed = x[V].abs() + a * period;
        let tau = self.tau_min.max(1e-6);
        let lag_drag = self.f2_lag * speed * speed;
        let pull = match u {
            Some(u) => {
                (self.saturated(Interval::point(u)) - Interval::point(x[F])).mag()
                    + self.tau_max * lag_drag
            }
            None => self.force_range().width() + self.tau_max * lag_drag,
        };
        let (f_rate, f_curv) = (
            pull / tau + lag_drag,
            pull / (tau * tau) + lag_drag / tau + 2.0 * self.f2_lag * speed * a,
        );
        let drag_slope = self.f1 + 2.0 * self.f2 * speed;
        let jerk = (f_rate + drag_slope * a + self.g * dd_max) / self.m_min;
        let curv = (f_curv + 2.0 * self.f2 * a * a + drag_slope * jerk) / self.m;
        vector![f64::INFINITY, curv, f64::INFINITY, f64::INFINITY]
    }
}

impl AccLagModel {
    /// [`ControlAffine::hold_segment`] with what the inputs share computed.
    pub(super) fn segment(
        &self,
        start: &AccLagRegion,
        duration: f64,
        u: Interval,
        shared: &HoldShared,
    ) -> HoldSegment<AccLagRegion> {
        let (reach, inv_m) = (shared.reach, shared.inv_m);
        let a_bound = shared.a_bound;
        let crude = start
            .v
            .sweep(Interval::new(-a_bound, a_bound), duration)
            .max_with(0.0);
        // The lag's own drag moves its target: F tends to sat(u) - tau f2_lag v^2.
        let offset = self.lag_drag(crude);
        // x + offset, exact without the lag's drag.
        let shifted = |x: Interval| if self.f2_lag == 0.0 { x } else { x + offset };
        let target = if self.f2_lag == 0.0 {
            self.saturated(u)
        } else {
            self.saturated(u) - offset
        };
        let moved = (target - start.force) * Interval::new(0.0, reach);
        // F stays between F_0 and its target: inside the saturation, or below it by the lag's
        // drag.
        let force = (start.force + moved).clip(self.force_envelope(offset));
        // (sat(u) - F_0) / m_true, with the mass that saturates and the one that divides tied.
        let pull_0 = self.pull_over_masses(u, shifted(start.force));
        let dist_rate = shared.dist_rate;
        let slope = |v: Interval| self.drag_slope(v);
        // Speeds first from the physical accelerations, then the observed one carried along:
        // `a(t) = a_0 + (F(t) - F_0) / m_true + int (g d' - F_r' v') / m_true`.
        let physical = self.physical_accel(crude, force, inv_m);
        let drift = (dist_rate - slope(crude) * speed_rate(crude, physical)) * inv_m;
        let accel = (start.accel
            + pull_0 * Interval::new(0.0, reach)
            + drift * Interval::new(0.0, duration))
        .clip(physical);
        let v = start
            .v
            .sweep(speed_rate(crude, accel), duration)
            .max_with(0.0)
            .clip(crude);
        // Under a constant command sat(u) - F(t) lies between (1 - reach) and 1 times sat(u) -
        // F_0: F moves towards the target, by at most the fraction `reach` of the way. (With
        // the lag's drag the target moves, and a command that varies within u moves it too:
        // the box of F instead.)
        let pull_base = if self.f2_lag == 0.0 && u.lo == u.hi {
            pull_0 * Interval::new(1.0 - reach, 1.0)
        } else {
            self.pull_over_masses(u, shifted(force))
        };
        let hdot_min = self.h_lag_rate(
            &HoldBox {
                v,
                force,
                accel,
                crude,
                offset,
                pull: pull_base,
                split: true,
            },
            u,
            shared,
        );
        HoldSegment {
            hdot_min,
            reached: AccLagRegion {
                v,
                force,
                accel,
                v_l: shared.v_l,
            },
        }
    }

    /// `F_r'(v) = f1 + 2 f2 v` over a box of speeds (v >= 0).
    #[inline]
    fn drag_slope(&self, v: Interval) -> Interval {
        Interval::new(self.f1, self.f1) + v.max_with(0.0).scale(2.0 * self.f2)
    }

    /// A lower bound on h_lag' over a hold whose states lie in `b`, under a command in `u` (it
    /// may vary within u over the hold) and what the hold shares ([`HoldShared`]): the
    /// derivative of [`ControlAffine::hold_segment`]'s docs, bounded over the box.
    #[inline(always)]
    fn h_lag_rate(&self, b: &HoldBox, u: Interval, shared: &HoldShared) -> f64 {
        let HoldBox {
            v,
            force,
            accel,
            crude,
            offset,
            pull: pull_base,
            split,
        } = *b;
        let (inv_m, dist_rate) = (shared.inv_m, shared.dist_rate);
        let slope = |v: Interval| self.drag_slope(v);
        let shifted = |x: Interval| if self.f2_lag == 0.0 { x } else { x + offset };
        let v_rate = speed_rate(v, accel);
        let lag_ratio = Interval::new(
            1.0,
            if self.tau_min > 0.0 {
                self.tau_max / self.tau_min * (1.0 + 1e-15)
            } else {
                f64::INFINITY
            },
        );
        let pull = pull_base * lag_ratio;
        let drift = ((dist_rate - slope(v) * v_rate) * inv_m).scale(self.tau_max);
        let tau_rate = pull + drift;
        // The same v' + tau_max a' with a's dependence on F kept: while the car moves,
        // `v' + tau_max a' = (sat(u) - F_r + g d) / m_true + (tau_max / tau - 1) (sat(u) - F) /
        // m_true + drift`. With an exactly known mass the observer's d is the true one.
        let d_true = shared.d_true;
        let drag = v.quadratic(self.f0, self.f1, self.f2);
        let direct = if v.lo > 0.0 {
            self.pull_over_masses(u, shifted(drag - d_true.scale(self.g)))
                + pull_base * (lag_ratio + -1.0)
                + drift
        } else {
            Interval::ENTIRE
        };
        // tau_max s' = pull + (1 - phi'(u)) drift: phi follows the drift's share of u's change.
        let w = force * inv_m;
        let u_room = self.push_room(accel, w);
        let share = self.drift_share(u_room);
        let s_rate = pull + drift * share;
        let s_direct = direct - drift * (Interval::point(1.0) - share);
        // d/dt of a quantity `v + tau_max y` where y > 0 (a for the reaction term, s for the
        // stopping distance), with y > 0 only where a > above_from and y <= 0 only where
        // a <= below_to: v' below, v' + tau_max y' above; the two parts of the box are bounded
        // apart (v' is largest where a is).
        let gated =
            |accel: Interval, above_from: f64, below_to: f64, rate: Interval, direct: Interval| {
                let below = (accel.lo <= below_to)
                    .then(|| speed_rate(v, Interval::new(accel.lo, accel.hi.min(below_to))));
                let above = (accel.hi > above_from).then(|| {
                    (speed_rate(v, Interval::new(accel.lo.max(above_from), accel.hi)) + rate)
                        .clip(direct)
                });
                match (below, above) {
                    (Some(x), Some(y)) => x.hull(y),
                    (Some(x), None) | (None, Some(x)) => x,
                    (None, None) => Interval::point(f64::NAN),
                }
            };
        let reaction_rate = gated(accel, 0.0, 0.0, tau_rate, direct);
        // s > 0 where a > -b_e - phi(u), s <= 0 where a <= -b_e - phi(u).
        let used = self.reserve_used(u_room);
        let (above_from, below_to) = (add_down(-self.b_e, -used.hi), add_up(-self.b_e, -used.lo));
        // b_e D' = L (v' + tau s' [s > 0]) + M v', L = v + tau s+ - tau b_e (1 - G' E), M =
        // tau (b_e - G' E (b_e + s+)), with G' = G'(s+ E) and E' = -E v' / (b_e tau).
        // L = tau b_e f(y, sigma), y = v / (b_e tau), sigma = s / b_e, f = y + sigma - 1 + E -
        // sigma E^2 >= 0, nondecreasing in y and in sigma: its ends are at the box's corners.
        // M = tau (b_e - G' E (b_e + s+)) lies in [0, tau b_e] (`G' E (1 + sigma) <= 1`).
        // L and v' + tau s' both grow with a: the box of a is cut in parts, each bounded apart.
        let (tau, b) = (self.tau_max, self.b_e);
        // E at the two ends of the box's speeds (E decreases with v).
        let (e_slow, e_fast) = (
            self.settle_fraction(Interval::point(v.lo)),
            self.settle_fraction(Interval::point(v.hi)),
        );
        let e = Interval::new(e_fast.lo, e_slow.hi);
        let lever_at = |v: f64, e: Interval, s: f64| {
            let (v, s) = (Interval::point(v.max(0.0)), Interval::point(s));
            let kept = self.credit_slope(s * e) * e;
            v + s.scale(tau) - (Interval::point(1.0) - kept).scale(tau).scale(b)
        };
        let distance_rate_over = |part: Interval| {
            let s = self.settling(part, w).max_with(0.0);
            let lever = Interval::new(
                lever_at(v.lo, e_slow, s.lo).lo,
                lever_at(v.hi, e_fast, s.hi).hi,
            )
            .max_with(0.0);
            let kept = self.credit_slope(s * e) * e;
            let shift = (Interval::point(b) - kept * (s + b))
                .scale(tau)
                .clip(Interval::new(0.0, mul_up(tau, b)));
            let s_gated = gated(part, above_from, below_to, s_rate, s_direct);
            (lever * s_gated + shift * speed_rate(v, part)).div_pos(b)
        };
        // Parts only where the box of a is wide enough for the dependency to cost (a wide
        // pull of the lag over a long hold); at cruise one part is tight.
        const PARTS: usize = 3;
        const WIDE: f64 = 0.25;
        let step = accel.width() / PARTS as f64;
        let distance_rate = if step.is_finite() && accel.width() > WIDE && split {
            // Consecutive parts share their ends: together they cover the box.
            let end = |k: usize| {
                if k == PARTS {
                    accel.hi
                } else {
                    accel.lo + step * k as f64
                }
            };
            (1..PARTS).fold(
                distance_rate_over(Interval::new(end(0), end(1))),
                |hull, k| hull.hull(distance_rate_over(Interval::new(end(k), end(k + 1)))),
            )
        } else {
            distance_rate_over(accel)
        };
        // d/dt T_h psi(r) = T_h psi'(r) r', r = v + tau_max a+ over the box.
        let reaction_slope = self.headway_slope(v + accel.max_with(0.0).scale(self.tau_max));
        let hdot = -(Interval::point(v.hi)
            + self.faded(reaction_rate, reaction_slope).scale(self.t_h)
            + distance_rate)
            .hi;
        let hdot = if hdot.is_nan() {
            f64::NEG_INFINITY
        } else {
            hdot
        };
        // Full braking keeps h_lag' >= 0 at every state of the class's domain
        // ([`AccLagModel::brakes_fully`]): the box's bound, loose by its width, is then replaced
        // by that pointwise one.
        if self.brakes_fully(u, crude, accel) {
            hdot.max(0.0)
        } else {
            hdot
        }
    }
}

impl AccLagModel {
    /// [`ControlAffine::decided_holds`] for the powertrain: the commands in flight are known, so
    /// the delivered force is followed hold by hold through the lag (its box at each hold's end,
    /// exact for an interval of lags and masses up to rounding: `F_1 = F_0 + r (sat(u) - F_0)`,
    /// `r = 1 - exp(-T / tau)`, is monotone in F_0 and sat(u) and linear in r), together with
    /// the pull `(sat(u) - F) / m_true` over each hold. h_lag' is bounded over
    /// [`IN_FLIGHT_BLOCKS`] blocks of consecutive holds, each over the box of its states (the
    /// whole box of a: parts of it gain at most a centimetre of gap here): the
    /// acceleration anchored at the sample, `a(t) = a_k + (F(t) - F_k) / m_true + int (g d' -
    /// F_r' v') / m_true`, the speeds swept from block to block. The region the window starts
    /// from holds the force and the acceleration at the window's start, not over the holds
    /// before it. A few holds (at most one per block) are bounded one segment each.
    pub(super) fn in_flight(
        &self,
        start: &AccLagRegion,
        h_start: f64,
        holds: &[DecidedHold],
        d: Interval,
    ) -> (AccLagRegion, f64) {
        if holds.len() <= IN_FLIGHT_BLOCKS {
            return hold_by_hold(self, start, h_start, holds, d);
        }
        let inv_m = self.inverse_mass();
        let (f_k, a_k) = (start.force, start.accel);
        let mut region = *start;
        let mut drift_before = Interval::point(0.0);
        let mut h = h_start;
        let mut reach = LagReach::default();
        let n = holds.len();
        for b in 0..IN_FLIGHT_BLOCKS {
            let block = &holds[n * b / IN_FLIGHT_BLOCKS..n * (b + 1) / IN_FLIGHT_BLOCKS];
            let duration: f64 = block.iter().map(|hold| hold.duration).sum();
            let shortest: f64 = block.iter().map(|hold| hold.shortest).sum();
            let d_rate = block
                .iter()
                .skip(1)
                .fold(block[0].d_rate, |r, hold| r.hull(hold.d_rate));
            let shared = self.hold_shared(&region, duration, d, d_rate);
            let crude = region
                .v
                .sweep(Interval::new(-shared.a_bound, shared.a_bound), duration)
                .max_with(0.0);
            let offset = self.lag_drag(crude);
            let shifted = |x: Interval| if self.f2_lag == 0.0 { x } else { x + offset };
            let envelope = self.force_envelope(offset);
            let (mut force_end, mut force) = (region.force, region.force);
            // The pull over the holds: where no mass saturates the command, `u - F` over the
            // holds divided by the masses at the end (the same hull, one division).
            let mut pull: Option<Interval> = None;
            let mut unsaturated: Option<Interval> = None;
            let mut u_all = block[0].u;
            for hold in block {
                let target = if self.f2_lag == 0.0 {
                    self.saturated(hold.u)
                } else {
                    self.saturated(hold.u) - offset
                };
                let r = reach.over(self, hold.shortest, hold.duration);
                let next = lag_step(force_end, target, r).clip(envelope);
                let over = shifted(force_end.hull(next));
                if self.saturates_none(hold.u) {
                    let gap = hold.u - over;
                    unsaturated = Some(unsaturated.map_or(gap, |g| g.hull(gap)));
                } else {
                    let p = self.pull_over_masses(hold.u, over);
                    pull = Some(pull.map_or(p, |q| q.hull(p)));
                }
                u_all = u_all.hull(hold.u);
                force = force.hull(next);
                force_end = next;
            }
            let over_masses = |gap: Interval| gap.div_pos(self.m_min).hull(gap.div_pos(self.m_max));
            let pull = match (pull, unsaturated.map(over_masses)) {
                (Some(p), Some(q)) => p.hull(q),
                (Some(p), None) | (None, Some(p)) => p,
                (None, None) => continue,
            };
            let u = u_all;
            let physical = self.physical_accel(crude, force, inv_m);
            let drift =
                (shared.dist_rate - self.drag_slope(crude) * speed_rate(crude, physical)) * inv_m;
            let accel =
                (a_k + (force - f_k) * inv_m + drift_before + drift * Interval::new(0.0, duration))
                    .clip(physical);
            let v = region
                .v
                .sweep(speed_rate(crude, accel), duration)
                .max_with(0.0)
                .clip(crude);
            let hdot = self.h_lag_rate(
                &HoldBox {
                    v,
                    force,
                    accel,
                    crude,
                    offset,
                    pull,
                    // (Parts gain at most a centimetre of gap here, at three times the cost.)
                    split: false,
                },
                u,
                &shared,
            );
            h = h_after(h, duration, hdot);
            // The block lasted between its shortest and its longest.
            drift_before = drift_before + drift * Interval::new(shortest, duration);
            region = AccLagRegion {
                v,
                force: force_end,
                accel: (a_k + (force_end - f_k) * inv_m + drift_before).clip(physical),
                v_l: shared.v_l,
            };
        }
        (region, h)
    }
}

/// The search's resolution of the certified inputs' boundary, a fraction of the input range:
/// 41 mN over the default 41 kN, far below any powertrain's resolution.
pub const BOUNDARY_TOLERANCE: f64 = 1e-6;

/// Blocks the commands in flight are bounded in ([`AccLagModel::in_flight`]).
pub const IN_FLIGHT_BLOCKS: usize = 2;

/// `r = 1 - exp(-T / tau)` over the lags and the hold lengths `[shortest, longest]`, for the
/// last lengths asked (the holds in flight all last one sample).
#[derive(Clone, Copy, Debug, Default)]
struct LagReach {
    lengths: (f64, f64),
    r: Option<Interval>,
}

impl LagReach {
    fn over(&mut self, m: &AccLagModel, shortest: f64, longest: f64) -> Interval {
        if let Some(r) = self.r.filter(|_| self.lengths == (shortest, longest)) {
            return r;
        }
        let fraction = |t: f64, tau: f64| {
            if tau > 0.0 { -(-t / tau).exp_m1() } else { 1.0 }
        };
        let r = Interval::new(
            fraction(shortest, m.tau_max) * (1.0 - 1e-12),
            (fraction(longest, m.tau_min) * (1.0 + 1e-12)).min(1.0),
        );
        *self = Self {
            lengths: (shortest, longest),
            r: Some(r),
        };
        r
    }
}

/// The delivered force after a hold from anywhere in `f` towards a target in `target` with
/// the fraction of the way in `r`: `F_1 = F_0 + r (target - F_0)` is nondecreasing in F_0 (r
/// <= 1) and in the target, and linear in r, so its ends are at the boxes' ends and r's.
fn lag_step(f: Interval, target: Interval, r: Interval) -> Interval {
    // r >= 0: the lowest `r (t - f)` takes the smallest r where t - f >= 0, the largest below.
    let way_down = add_down(target.lo, -f.lo);
    let way_up = add_up(target.hi, -f.hi);
    let lo = mul_down(way_down, if way_down >= 0.0 { r.lo } else { r.hi });
    let hi = mul_up(way_up, if way_up >= 0.0 { r.hi } else { r.lo });
    Interval::new(add_down(f.lo, lo), add_up(f.hi, hi))
}

/// v' over a box of speeds and accelerations: a, and at v = 0 also 0 (the brakes may hold the
/// car: v' = 0 with any a <= 0).
#[inline]
fn speed_rate(v: Interval, accel: Interval) -> Interval {
    if v.lo <= 0.0 {
        accel.hull(Interval::point(0.0))
    } else {
        accel
    }
}

/// The box of a hold's states that h_lag' is bounded over.
#[derive(Clone, Copy, Debug)]
struct HoldBox {
    v: Interval,
    force: Interval,
    accel: Interval,
    /// The speeds the crude acceleration bound allows (the lag's drag, full braking's domain).
    crude: Interval,
    /// The lag's drag `tau f2_lag v^2` over them.
    offset: Interval,
    /// `(sat(u) - F) / m_true` over the hold.
    pull: Interval,
    /// Whether the stopping distance's rate is bounded over three parts of a wide box of a
    /// (tighter: L and v' + tau s' both grow with a) or over the whole box.
    split: bool,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::check::Rng;
    use crate::plants::acc_lag::AccLagControllerParams;

    /// The defaults with the mass known exactly (the observer's d~ is then d).
    fn known_mass() -> AccLagControllerParams {
        AccLagControllerParams {
            m_min: 1650.0,
            m_max: 1650.0,
            ..Default::default()
        }
    }

    /// One hold of the true vehicle: its mass, lag, disturbance `d0 + rate t` (clipped to
    /// |d| <= d_max), start state, lead acceleration and command.
    struct TrueHold {
        period: f64,
        m_true: f64,
        tau: f64,
        d0: f64,
        rate: f64,
        v: f64,
        f: f64,
        z: f64,
        v_l: f64,
        lead_accel: f64,
        u: f64,
    }

    /// Integrates the hold finely: the difference quotient of h_lag along it stays above the
    /// segment's bound, and every state lies in the reached box.
    fn assert_hold_bound_along(m: &AccLagModel, hold: &TrueHold, i: usize) {
        let TrueHold {
            period,
            m_true,
            tau,
            d0,
            rate,
            mut v,
            mut f,
            mut z,
            mut v_l,
            lead_accel,
            u,
        } = *hold;
        let sat = |u: f64| u.clamp(-m.c_d * m_true * m.g, m.c_a * m_true * m.g);
        let d_at = |t: f64| (d0 + rate * t).clamp(-m.d_max, m.d_max);
        let accel = |v: f64, f: f64, d: f64| {
            let a = (f - m.drag(v.max(0.0)) + m.g * d) / m_true;
            if v <= 0.0 && a < 0.0 { 0.0 } else { a }
        };
        let a0 = (f - m.drag(v) + m.g * d0) / m_true;
        let start = AccLagRegion {
            v: Interval::point(v),
            force: Interval::point(f),
            accel: Interval::point(a0),
            v_l: Interval::point(v_l),
        };
        let d_window = Interval::around(d0, rate.abs() * period);
        let seg = m.hold_segment(&start, period, Interval::point(u), d_window);
        let h_lag = |v: f64, z: f64, f: f64, d: f64, v_l: f64| {
            let a = (f - m.drag(v.max(0.0)) + m.g * d) / m_true;
            let x = |c| Interval::point(c);
            m.lag_barrier(x(v), x(z), x(a), x(f / m_true), x(v_l)).lo
        };
        let n = 400;
        let dt = period / n as f64;
        for k in 0..n {
            let t = k as f64 * dt;
            let d = d_at(t);
            let h0 = h_lag(v, z, f, d, v_l);
            let a_star = (f - m.drag(v.max(0.0)) + m.g * d) / m_true;
            let r = &seg.reached;
            assert!(
                r.v.contains(v) && r.force.contains(f) && r.accel.contains(a_star),
                "{i}: state outside the reached box: v {v} F {f} a {a_star} in {r:?}"
            );
            let a = accel(v, f, d);
            let fr = (sat(u) - f) / tau;
            let la = if v_l <= 0.0 {
                lead_accel.max(0.0)
            } else {
                lead_accel
            };
            (v, f, z, v_l) = (
                (v + a * dt).max(0.0),
                f + fr * dt,
                z + (v_l - v) * dt,
                (v_l + la * dt).max(0.0),
            );
            let h1 = h_lag(v, z, f, d_at(t + dt), v_l);
            let slope = (h1 - h0) / dt;
            assert!(
                slope >= seg.hdot_min - 1e-2 - 1e-3 * seg.hdot_min.abs(),
                "{i}: h_lag' = {slope} below the bound {} (T {period}, v {v}, u {u})",
                seg.hdot_min
            );
        }
    }

    /// The hold bound against the true dynamics, integrated finely from random states, inputs,
    /// masses, lags, disturbance ramps and leads.
    #[test]
    fn hold_bound_is_below_h_lag_dot_on_sampled_trajectories() {
        let mut rng = Rng::new(17);
        let known_mass = known_mass();
        for p in [AccLagControllerParams::default(), known_mass] {
            let m = p.lag_model();
            let (u_lo, u_hi) = m.input_bounds();
            for i in 0..3000 {
                let m_true = rng.range(m.m_min, m.m_max);
                let sat = |u: f64| u.clamp(-m.c_d * m_true * m.g, m.c_a * m_true * m.g);
                let hold = TrueHold {
                    period: [0.01, 0.05, 0.1][i % 3],
                    m_true,
                    tau: rng.range(m.tau_min, m.tau_max),
                    d0: rng.range(-0.8, 0.8) * m.d_max,
                    rate: rng.range(-1.0, 1.0) * m.dd_max,
                    v: rng.range(0.0, 35.0),
                    f: sat(rng.range(u_lo, u_hi)),
                    z: rng.range(5.0, 120.0),
                    v_l: rng.range(0.0, 35.0),
                    lead_accel: rng.range(-1.0, 1.0) * m.a_lead_max,
                    u: rng.range(u_lo, u_hi),
                };
                assert_hold_bound_along(&m, &hold, i);
            }
        }
    }

    /// The point rate is above every psi the certificate forms from the sample's box (so a
    /// negative one proves an input uncertified): random moving states, estimates, envelopes,
    /// commands, periods, both mass classes and the lag's own drag.
    #[test]
    fn the_point_rate_is_above_psi_from_the_samples_box() {
        use crate::controller::margin::HoldCertificate;
        let mut rng = Rng::new(53);
        let known_mass = known_mass();
        let lag_drag = AccLagControllerParams {
            f2_lag: 3.0,
            m: 1900.0,
            ..Default::default()
        };
        let (mut checked, mut negative, mut tight) = (0, 0, f64::INFINITY);
        for p in [AccLagControllerParams::default(), known_mass, lag_drag] {
            let m = p.lag_model();
            let (u_lo, u_hi) = m.input_bounds();
            for i in 0..4000 {
                let period = [0.01, 0.05, 0.1][i % 3];
                let v = rng.range(0.1, 40.0);
                let f = rng.range(-m.c_d * m.m_min * m.g, m.c_a * m.m_min * m.g);
                let d_hat = rng.range(-0.95, 0.95) * m.d_max;
                let e = rng.range(0.0, 40.0);
                let u = match i % 4 {
                    0 => f + rng.range(-300.0, 300.0),
                    _ => rng.range(u_lo, u_hi),
                };
                let (x, v_l) = (
                    vector![0.0, v, rng.range(5.0, 150.0), f],
                    rng.range(0.0, 35.0),
                );
                let d_now = Interval::around(d_hat, e);
                let h = m.h_lower_given(&x, &v_l, d_now);
                let beta_c = p.beta_c;
                let mut cert = HoldCertificate::new(
                    &m,
                    (&x, &v_l),
                    h,
                    beta_c,
                    period * (1.0 + 1e-6),
                    0.0,
                    Interval::around(d_hat, e + m.dd_max * period),
                );
                cert.window_start = m.region_given(&x, &v_l, d_now);
                let Some(rate) = m.h_lag_rate_at(&x, d_hat, u) else {
                    continue;
                };
                let psi = cert.psi(u);
                let above = rate + beta_c * h;
                assert!(
                    psi <= above,
                    "{i}: psi {psi} above the point's {above} (v {v}, F {f}, d {d_hat}, u {u})"
                );
                checked += 1;
                negative += (above < 0.0) as usize;
                tight = tight.min(above - psi);
            }
        }
        // Most draws are checked, many prove the input uncertified, and some come close.
        assert!(checked > 9000 && negative > 1000, "{checked} {negative}");
        assert!(tight < 0.2, "never closer than {tight}");
        println!("{checked} checked, {negative} proved uncertified, closest {tight}");
    }

    /// Under a command equal to the delivered force (F holds still: no pull through the lag, the
    /// bound at its tightest), the car accelerating or braking gently at any speed, d constant,
    /// the lead braking at its limit.
    #[test]
    fn hold_bound_holds_under_a_command_the_force_already_delivers() {
        let mut rng = Rng::new(41);
        for (m_min, m_max) in [(1650.0, 1650.0), (1500.0, 2100.0)] {
            let p = AccLagControllerParams {
                m_min,
                m_max,
                ..Default::default()
            };
            let m = p.lag_model();
            for i in 0..3000 {
                let m_true = rng.range(m.m_min, m.m_max);
                let v = rng.range(0.5, 40.0);
                let d0 = rng.range(-0.9, 0.9) * m.d_max;
                let f = m.drag(v) - m.g * d0 + rng.range(-0.1, 0.3) * m_true * m.g;
                let f = f.clamp(-m.c_d * m_true * m.g, m.c_a * m_true * m.g);
                let hold = TrueHold {
                    period: [0.01, 0.05, 0.1][i % 3],
                    m_true,
                    tau: rng.range(m.tau_min, m.tau_max),
                    d0,
                    rate: 0.0,
                    v,
                    f,
                    z: rng.range(5.0, 120.0),
                    v_l: rng.range(0.0, 35.0),
                    lead_accel: -m.a_lead_max,
                    u: f,
                };
                assert_hold_bound_along(&m, &hold, i);
            }
        }
    }

    /// Where the disturbance nears its largest push on the lightest car, `u = Delta - (g d -
    /// F_r) / m_true` is small and only part of the drift moves s (`1 - phi'(u) = u / R`):
    /// holds there, d rising at dd_max, the lead braking at its limit (its terms in h_lag' are
    /// then 0), the force near the one that holds the speed.
    #[test]
    fn hold_bound_holds_where_the_disturbance_nears_its_largest_push() {
        let mut rng = Rng::new(29);
        for (tau_max, m_min, m_max) in [
            (0.5, 1500.0, 2100.0),
            (0.5, 1650.0, 1650.0),
            (0.3, 1650.0, 1650.0),
        ] {
            let p = AccLagControllerParams {
                tau_max,
                m_min,
                m_max,
                ..Default::default()
            };
            let m = p.lag_model();
            let (u_lo, u_hi) = m.input_bounds();
            for i in 0..3000 {
                let m_true = m.m_min;
                let v = rng.range(0.5, 35.0);
                // (g d - F_r(v)) / m_true up to a fraction of R below Delta.
                let room = rng.range(0.0, 1.2) * m.rate_reserve();
                let d0 = ((m.push_max() - room) * m_true + m.drag(v)) / m.g;
                let steady = m.drag(v) - m.g * d0;
                let f = steady + rng.range(-0.05, 0.05) * m.m_min * m.g;
                let u = match i % 4 {
                    0 => u_lo,
                    1 => steady,
                    _ => rng.range(u_lo, u_hi),
                };
                let hold = TrueHold {
                    period: [0.01, 0.05, 0.1][i % 3],
                    m_true,
                    tau: [m.tau_min, m.tau_max][i % 2],
                    d0: d0.min(m.d_max),
                    rate: m.dd_max,
                    v,
                    f: f.clamp(-m.c_d * m_true * m.g, m.c_a * m_true * m.g),
                    z: rng.range(5.0, 120.0),
                    v_l: rng.range(0.0, 35.0),
                    lead_accel: -m.a_lead_max,
                    u,
                };
                assert_hold_bound_along(&m, &hold, i);
            }
        }
    }
}
