//! The QP through Clarabel, an interior-point conic solver.
//!
//! Fed raw units (newtons) Clarabel stalls on a few percent of ACC instances, so u is scaled by
//! `1 / input_scale` (m g for the ACC), every constraint row is normalised, and the tolerances are
//! tightened.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};

use super::{CbfClfQp, QpSolution, QpSolver, QpStatus};

#[derive(Clone, Copy, Debug)]
pub struct ClarabelSolver {
    /// Scale of u in the solver's variables (u = input_scale * u_scaled).
    pub input_scale: f64,
}

impl ClarabelSolver {
    pub fn new(input_scale: f64) -> Self {
        Self { input_scale }
    }
}

impl QpSolver for ClarabelSolver {
    fn solve(&mut self, qp: &CbfClfQp) -> QpSolution {
        let s = self.input_scale;
        // Objective 1/2 x'Px + q'x with x = [u/s, delta].
        let p = CscMatrix::from(&[[2.0 * qp.h_weight * s * s, 0.0], [0.0, 2.0 * qp.mu]]);
        let q = [-2.0 * qp.h_weight * s * qp.u_ref, 0.0];
        // Rows A x <= b.
        let rows = [
            ([-qp.cbf_a * s, 0.0], -qp.cbf_b),
            ([qp.clf_a * s, -1.0], qp.clf_b),
            ([1.0, 0.0], qp.u_hi / s),
            ([-1.0, 0.0], -qp.u_lo / s),
        ];
        let mut a = [[0.0; 2]; 4];
        let mut b = [0.0; 4];
        for (i, (row, rhs)) in rows.iter().enumerate() {
            let norm = row[0].abs().max(row[1].abs()).max(f64::MIN_POSITIVE);
            a[i] = [row[0] / norm, row[1] / norm];
            b[i] = rhs / norm;
        }
        let a = CscMatrix::from(&a);
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(200)
            .tol_gap_abs(1e-12)
            .tol_gap_rel(1e-12)
            .tol_feas(1e-12)
            .tol_ktratio(1e-10)
            .build()
            .expect("valid Clarabel settings");
        let cones = [NonnegativeConeT(4)];
        let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings);
        solver.solve();
        let status = match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => QpStatus::Solved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                QpStatus::Infeasible
            }
            _ => QpStatus::Failed,
        };
        if status != QpStatus::Solved {
            return QpSolution {
                u: f64::NAN,
                delta: f64::NAN,
                status,
                cbf_active: false,
            };
        }
        let u = solver.solution.x[0] * s;
        let cbf_active = solver.solution.z[0] > 1e-9;
        QpSolution {
            u,
            delta: solver.solution.x[1],
            status,
            cbf_active,
        }
    }
}
