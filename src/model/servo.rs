//! A servo joint with a position limit: `x = [theta, omega]`, `theta' = omega`,
//! `J omega' = u - b omega + d(t)` (a matched disturbance torque), `|u| <= u_max`.
//!
//! Safe set: `theta <= theta_max` through the braking-distance barrier
//! `h = theta_max - theta - t_h w - w^2 / (2 a_e)`, `w = max(omega, 0)`, `a_e = (u_max - d_max) / J`
//! the deceleration guaranteed under the declared disturbance bound (relative degree one in u).
//! The reaction time t_h leaves full braking the slack `h' >= t_h a_e > 0` at h = 0, so the
//! certificate stays feasible at the limit despite the width of the hold's bounds.
//! Tracking: `V = (omega + k (theta - theta_ref))^2`, which drives theta to theta_ref; with
//! theta_ref beyond theta_max the barrier has to stop the joint at the limit.
//!
//! The model supplies only what the controller needs; the Lie derivatives, the hold bound, the
//! observer's quadrature bound and the certificate follow without any change elsewhere.

use nalgebra::{SMatrix, SVector, Vector2, vector};

use super::{ControlAffine, HoldSegment, ObserverGain};
use crate::interval::Interval;

pub type ServoState = Vector2<f64>;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoModel {
    /// Inertia J (kg m^2).
    pub j: f64,
    /// Viscous friction b (N m s/rad).
    pub b: f64,
    /// Torque limit (N m).
    pub u_max: f64,
    /// Position limit (rad).
    pub theta_max: f64,
    /// Position reference (rad).
    pub theta_ref: f64,
    /// CLF gain k (1/s).
    pub k: f64,
    /// Declared disturbance bound |d| <= d_max (N m).
    pub d_max: f64,
    /// Reaction time t_h of the barrier (s).
    pub t_h: f64,
}

impl Default for ServoModel {
    fn default() -> Self {
        Self {
            j: 0.01,
            b: 0.1,
            u_max: 2.0,
            theta_max: 1.0,
            theta_ref: 1.5,
            k: 5.0,
            d_max: 0.5,
            t_h: 0.02,
        }
    }
}

impl ServoModel {
    /// Guaranteed braking deceleration a_e (rad/s^2).
    pub fn braking(&self) -> f64 {
        (self.u_max - self.d_max) / self.j
    }
}

/// The joint has no exogenous signal; `w` is unused (0).
impl ControlAffine<2> for ServoModel {
    type Exo = f64;

    fn f(&self, x: &ServoState, _: &f64) -> ServoState {
        vector![x[1], -self.b * x[1] / self.j]
    }
    fn g1(&self, _: &ServoState) -> ServoState {
        vector![0.0, 1.0 / self.j]
    }
    fn g2(&self, _: &ServoState) -> ServoState {
        vector![0.0, 1.0 / self.j]
    }
    fn h(&self, x: &ServoState, _: &f64) -> f64 {
        let w = x[1].max(0.0);
        self.theta_max - x[0] - self.t_h * w - w * w / (2.0 * self.braking())
    }
    fn grad_h(&self, x: &ServoState, _: &f64) -> ServoState {
        let dw = if x[1] > 0.0 {
            self.t_h + x[1] / self.braking()
        } else {
            0.0
        };
        vector![-1.0, -dw]
    }
    fn clf(&self, x: &ServoState, _: &f64) -> f64 {
        (x[1] + self.k * (x[0] - self.theta_ref)).powi(2)
    }
    fn grad_clf(&self, x: &ServoState, _: &f64) -> ServoState {
        let s = 2.0 * (x[1] + self.k * (x[0] - self.theta_ref));
        vector![s * self.k, s]
    }
    /// The friction torque: the input that holds the speed.
    fn u_ref(&self, x: &ServoState, _: &f64) -> f64 {
        self.b * x[1]
    }
    fn input_bounds(&self) -> (f64, f64) {
        (-self.u_max, self.u_max)
    }
    fn k_d(&self, _: &ServoState) -> f64 {
        -1.0
    }
    fn exo_rate_bound(&self) -> f64 {
        0.0
    }

    type Region = Interval;

    fn region_at(&self, x: &ServoState, _: &f64) -> Interval {
        Interval::point(x[1])
    }

    /// `h' = -omega - (t_h + omega / a_e) omega'` where omega > 0 (else `-omega`), over the
    /// speeds reached in the segment: the slope of h in omega lies in `[0, t_h + omega_hi / a_e]`.
    fn hold_segment(
        &self,
        start: &Interval,
        duration: f64,
        u: Interval,
        d: Interval,
    ) -> HoldSegment<Interval> {
        let torque = u + d;
        let accel = |w: Interval| (torque - w.scale(self.b)).scale(1.0 / self.j);
        // |omega'| <= (|u| + |d| + b |omega|) / J and |omega| <= |omega_0| + duration |omega'|max:
        // a fixed point while b duration < J.
        let slack = self.j - self.b * duration;
        let reach = if slack > 0.0 {
            (torque.mag() + self.b * start.mag()) / slack
        } else {
            f64::INFINITY
        };
        let mut w = start.sweep(Interval::new(-reach, reach), duration);
        for _ in 0..2 {
            w = start.sweep(accel(w), duration).clip(w);
        }
        let a = accel(w);
        let positive = w.max_with(0.0);
        let mut slope = positive.scale(1.0 / self.braking()) + self.t_h;
        if w.lo <= 0.0 {
            slope = slope.hull(Interval::point(0.0));
        }
        HoldSegment {
            hdot_min: -w.hi - (slope * a).hi,
            reached: w,
        }
    }

    /// `s (f + g1 u)` picks `J omega'`-like terms: `(f_omega)'' = -b omega'' / J` with
    /// `omega'' = (-b omega' + d') / J`; `(f_theta)'' = omega''`.
    fn drift_curvature_bound(
        &self,
        x: &ServoState,
        _: &f64,
        period: f64,
        d_max: f64,
        dd_max: f64,
    ) -> ServoState {
        let slack = (self.j - self.b * period).max(1e-12);
        let accel = (self.u_max + d_max + self.b * x[1].abs()) / slack;
        let jerk = (self.b * accel + dd_max) / self.j;
        vector![jerk, self.b * jerk / self.j]
    }
}

/// Observer gain r(x) = [l_1 J omega; l_2 J omega], so s(x) g2 = [l_1; l_2].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoObserverGain {
    pub l_1: f64,
    pub l_2: f64,
    pub j: f64,
}

impl ObserverGain<2, 2> for ServoObserverGain {
    fn r(&self, x: &ServoState) -> SVector<f64, 2> {
        vector![self.l_1 * self.j * x[1], self.l_2 * self.j * x[1]]
    }
    fn s(&self, _: &ServoState) -> SMatrix<f64, 2, 2> {
        SMatrix::<f64, 2, 2>::new(0.0, self.l_1 * self.j, 0.0, self.l_2 * self.j)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hold_bound_is_below_h_dot_on_sampled_trajectories() {
        let m = ServoModel::default();
        let mut seed = 5u64;
        let mut rand = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for &period in &[0.001, 0.01, 0.1] {
            for _ in 0..300 {
                let x = vector![rand() * 1.2, 20.0 * rand() - 10.0];
                let u = m.u_max * (2.0 * rand() - 1.0);
                let d = Interval::new(-m.d_max * rand(), m.d_max * rand());
                let seg = m.hold_segment(&m.region_at(&x, &0.0), period, Interval::point(u), d);
                let dist = d.lo + d.width() * rand();
                let mut y = x;
                let n = 200;
                for _ in 0..=n {
                    let grad = m.grad_h(&y, &0.0);
                    let xdot = m.f(&y, &0.0) + m.g1(&y) * u + m.g2(&y) * dist;
                    let hdot = grad.dot(&xdot);
                    assert!(
                        hdot >= seg.hdot_min - 1e-9,
                        "T={period}: {hdot} < {}",
                        seg.hdot_min
                    );
                    assert!(seg.reached.contains(y[1]));
                    y += xdot * (period / n as f64);
                }
            }
        }
    }
}
