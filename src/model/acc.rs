//! Adaptive cruise control, Section V (30): `x = [p, v, z]`,
//! `p' = v`, `v' = (-F_r + u + g dtheta) / m`, `z' = v_l - v`, `F_r = f0 + f1 v + f2 v^2`,
//! `h = z - T_h v - (v - v_l)^2 / (2 c_d g)`, `V = (v - v_d)^2`, `u_ref = F_r`,
//! `-c_d m g <= u <= c_a m g`. The lead speed `v_l` is a measured exogenous signal.

use nalgebra::{SMatrix, SVector, Vector3, vector};

use super::{ControlAffine, ObserverGain, ReachableBounds, max_abs_quadratic};

pub type AccState = Vector3<f64>;

/// Indices into the ACC state `[p, v, z]`.
pub const P: usize = 0;
pub const V: usize = 1;
pub const Z: usize = 2;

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
}

impl Default for AccModel {
    /// The paper's Section V numbers.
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
        }
    }
}

impl AccModel {
    /// Rolling and aerodynamic resistance `F_r = f0 + f1 v + f2 v^2` (30).
    pub fn drag(&self, v: f64) -> f64 {
        self.f0 + self.f1 * v + self.f2 * v * v
    }

    /// `dh/dv = -(T_h + (v - v_l) / (c_d g))`.
    fn dh_dv(&self, v: f64, v_l: f64) -> f64 {
        -(self.t_h + (v - v_l) / (self.c_d * self.g))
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
    fn h(&self, x: &AccState, v_l: &f64) -> f64 {
        let dv = x[V] - v_l;
        x[Z] - self.t_h * x[V] - dv * dv / (2.0 * self.c_d * self.g)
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

    /// Bounds of Theorem 2 on the box R = {|v - v_k| <= a T, |z - z_k| <= z'max T}, which contains
    /// every state reachable in one period. p is left out of Pi: nothing in h, V or the Lie
    /// derivatives depends on it.
    fn reachable_bounds(
        &self,
        x: &AccState,
        v_l: &f64,
        period: f64,
        d_max: f64,
    ) -> ReachableBounds {
        let a = self.accel_bound(x[V], period, d_max);
        let (v_lo, v_hi) = (x[V] - a * period, x[V] + a * period);
        let z_rate = (v_l - x[V]).abs() + a * period;
        let k = 1.0 / (self.c_d * self.g);
        let alpha = self.t_h - v_l * k;
        // d(Lf h)/dv = ((alpha f1 + k f0) + 2 (alpha f2 + k f1) v + 3 k f2 v^2) / m - 1
        let l1 = max_abs_quadratic(
            (alpha * self.f1 + k * self.f0) / self.m - 1.0,
            2.0 * (alpha * self.f2 + k * self.f1) / self.m,
            3.0 * k * self.f2 / self.m,
            v_lo,
            v_hi,
        );
        let dh_max = self
            .dh_dv(v_lo, *v_l)
            .abs()
            .max(self.dh_dv(v_hi, *v_l).abs());
        ReachableBounds {
            pi: a.hypot(z_rate),
            l1,
            // d(Lg1 h)/dv = -k / m
            l2: k / self.m,
            lip_h: dh_max.hypot(1.0),
            // d(Lg2 h)/dv = -g k / m, times |d| <= d_max
            l4: d_max * self.g * k / self.m,
        }
    }

    /// Along a hold with u constant: `f_v'' = -F_r''(t) / m`, `F_r'' = F_r'(v) v'' + 2 f2 v'^2`,
    /// `v'' = (-F_r'(v) v' + g dtheta') / m`; `f_p'' = v''` and `f_z'' = -v''` (v_l held).
    fn drift_curvature_bound(
        &self,
        x: &AccState,
        _v_l: &f64,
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

impl ObserverGain<3, 2> for AccObserverGain {
    fn r(&self, x: &AccState) -> SVector<f64, 2> {
        vector![self.l_1 * x[V], self.l_2 * x[V]]
    }
    fn s(&self, _x: &AccState) -> SMatrix<f64, 2, 3> {
        SMatrix::<f64, 2, 3>::new(0.0, self.l_1, 0.0, 0.0, self.l_2, 0.0)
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

    #[test]
    fn reachable_bounds_dominate_finite_difference_slopes() {
        // Every Lipschitz constant must dominate the slope of its function on the reachable box.
        let m = AccModel::default();
        for (x, w) in states() {
            for &period in &[0.001, 0.01, 0.1] {
                let b = m.reachable_bounds(&x, &w, period, 200.0);
                let a = m.accel_bound(x[V], period, 200.0);
                assert!(b.pi >= a, "Pi covers the acceleration");
                for j in 0..=20 {
                    let mut y = x;
                    y[V] = x[V] - a * period + 2.0 * a * period * j as f64 / 20.0;
                    let lf_h = |s: &AccState| m.lie(s, &w).lf_h;
                    let lg1_h = |s: &AccState| m.lie(s, &w).lg1_h;
                    let lg2_h = |s: &AccState| m.lie(s, &w).lg2_h;
                    assert!(
                        fd(lf_h, &y, V).abs() <= b.l1 * (1.0 + 1e-6) + 1e-9,
                        "{} > {} at {y:?} {w}",
                        fd(lf_h, &y, V),
                        b.l1
                    );
                    assert!(fd(lg1_h, &y, V).abs() <= b.l2 * (1.0 + 1e-6) + 1e-12);
                    assert!(fd(lg2_h, &y, V).abs() * 200.0 <= b.l4 * (1.0 + 1e-6) + 1e-9);
                    let grad = fd(|s| m.h(s, &w), &y, V).hypot(fd(|s| m.h(s, &w), &y, Z));
                    assert!(grad <= b.lip_h * (1.0 + 1e-6));
                }
                // |v'| over the box never exceeds the acceleration part of Pi.
                let (u_min, u_max) = m.input_bounds();
                for &(u, d) in &[(u_min, -200.0), (u_max, 200.0)] {
                    for &vv in &[x[V] - a * period, x[V] + a * period] {
                        let acc = (-m.drag(vv) + u + m.g * d) / m.m;
                        assert!(acc.abs() <= a * (1.0 + 1e-9), "accel {acc} > bound {a}");
                    }
                }
            }
        }
    }
}
