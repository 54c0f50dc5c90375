//! Exact solution of the two-variable QP (17)/(29).
//!
//! delta appears only in the CLF constraint, so for fixed u its optimum is
//! `delta(u) = max(0, clf_a u - clf_b)`, and the QP reduces to minimising the convex, piecewise
//! quadratic `H (u - u_ref)^2 + mu max(0, clf_a u - clf_b)^2` over the interval left by the CBF
//! constraint and Omega. The unconstrained minimiser is u_ref when it satisfies the CLF constraint,
//! else `(H u_ref + mu clf_a clf_b) / (H + mu clf_a^2)`; clamping it to the interval is optimal
//! because the function is convex in one variable.

use super::{CbfClfQp, QpSolution, QpSolver, QpStatus};

#[derive(Clone, Copy, Debug, Default)]
pub struct ExactSolver;

impl QpSolver for ExactSolver {
    fn solve(&mut self, qp: &CbfClfQp) -> QpSolution {
        solve_exact(qp)
    }
}

pub fn solve_exact(qp: &CbfClfQp) -> QpSolution {
    let Some((lo, hi)) = qp.feasible_interval() else {
        return QpSolution {
            u: f64::NAN,
            delta: f64::NAN,
            status: QpStatus::Infeasible,
            cbf_active: false,
        };
    };
    let free = if qp.clf_a * qp.u_ref - qp.clf_b <= 0.0 {
        qp.u_ref
    } else {
        (qp.h_weight * qp.u_ref + qp.mu * qp.clf_a * qp.clf_b)
            / (qp.h_weight + qp.mu * qp.clf_a * qp.clf_a)
    };
    let u = free.clamp(lo, hi);
    let cbf_active = qp.cbf_a != 0.0 && u != free && (u == qp.cbf_b / qp.cbf_a);
    QpSolution {
        u,
        delta: qp.slack_for(u),
        status: QpStatus::Solved,
        cbf_active,
    }
}
