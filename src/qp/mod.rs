//! The CBF-CLF quadratic program (17)/(29) in the variables (u_bar, delta), behind one solver
//! interface: [`exact::ExactSolver`] (closed form, the default) and [`clarabel::ClarabelSolver`]
//! (interior point, for checking and for general problems).

pub mod clarabel;
pub mod exact;

/// `min H (u - u_ref)^2 + mu delta^2` subject to
/// `cbf_a u >= cbf_b` (CBF), `clf_a u - delta <= clf_b` (CLF with slack), `u_lo <= u <= u_hi` (Omega).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CbfClfQp {
    pub h_weight: f64,
    pub u_ref: f64,
    pub mu: f64,
    pub cbf_a: f64,
    pub cbf_b: f64,
    pub clf_a: f64,
    pub clf_b: f64,
    pub u_lo: f64,
    pub u_hi: f64,
}

/// Why a solve ended.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum QpStatus {
    /// Optimal point found.
    #[default]
    Solved,
    /// The CBF constraint and the input bounds cannot both hold.
    Infeasible,
    /// The numerical solver stopped without a certificate (iterations, numerical error).
    Failed,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QpSolution {
    pub u: f64,
    pub delta: f64,
    pub status: QpStatus,
    /// The CBF constraint is active at the solution.
    pub cbf_active: bool,
}

/// A solver of [`CbfClfQp`].
pub trait QpSolver {
    fn solve(&mut self, qp: &CbfClfQp) -> QpSolution;
}

impl CbfClfQp {
    /// Optimal slack for a given u: `delta = max(0, clf_a u - clf_b)`.
    pub fn slack_for(&self, u: f64) -> f64 {
        (self.clf_a * u - self.clf_b).max(0.0)
    }

    /// Objective value at (u, delta).
    pub fn objective(&self, u: f64, delta: f64) -> f64 {
        self.h_weight * (u - self.u_ref).powi(2) + self.mu * delta * delta
    }

    /// The interval of u allowed by the CBF constraint and the bounds, or None when empty.
    pub fn feasible_interval(&self) -> Option<(f64, f64)> {
        let (mut lo, mut hi) = (self.u_lo, self.u_hi);
        if self.cbf_a > 0.0 {
            lo = lo.max(self.cbf_b / self.cbf_a);
        } else if self.cbf_a < 0.0 {
            hi = hi.min(self.cbf_b / self.cbf_a);
        } else if self.cbf_b > 0.0 {
            return None;
        }
        (lo <= hi).then_some((lo, hi))
    }
}
