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
    /// Gap and feasibility tolerance ([`DEFAULT_TOLERANCE`] unless set).
    pub tolerance: f64,
}

/// Clarabel's gap and feasibility tolerances in the product (its KKT ratio 100x looser).
pub const DEFAULT_TOLERANCE: f64 = 1e-12;

impl ClarabelSolver {
    pub fn new(input_scale: f64) -> Self {
        Self {
            input_scale,
            tolerance: DEFAULT_TOLERANCE,
        }
    }

    /// The same solver at another tolerance (e.g. a peer benchmark's common target).
    pub fn with_tolerance(self, tolerance: f64) -> Self {
        Self { tolerance, ..self }
    }
}

/// The scaled problem data: P's diagonal, q, A (4 x 2, column-major, every entry kept) and b.
struct Scaled {
    p: [f64; 2],
    q: [f64; 2],
    a: [f64; 8],
    b: [f64; 4],
}

fn scaled(qp: &CbfClfQp, s: f64) -> Scaled {
    // Objective 1/2 x'Px + q'x with x = [u/s, delta]; rows A x <= b, each normalised.
    let rows = [
        ([-qp.cbf_a * s, 0.0], -qp.cbf_b),
        ([qp.clf_a * s, -1.0], qp.clf_b),
        ([1.0, 0.0], qp.u_hi / s),
        ([-1.0, 0.0], -qp.u_lo / s),
    ];
    let mut a = [0.0; 8];
    let mut b = [0.0; 4];
    for (i, (row, rhs)) in rows.iter().enumerate() {
        if *rhs == f64::INFINITY {
            // An absent CBF row (cbf_b = -inf): 0 <= 1, never binding (a huge finite bound
            // instead breaks the interior point method's scaling).
            (a[i], a[4 + i], b[i]) = (0.0, 0.0, 1.0);
            continue;
        }
        let norm = row[0].abs().max(row[1].abs()).max(f64::MIN_POSITIVE);
        a[i] = row[0] / norm;
        a[4 + i] = row[1] / norm;
        b[i] = (rhs / norm).clamp(-1e20, 1e20);
    }
    Scaled {
        p: [2.0 * qp.h_weight * s * s, 2.0 * qp.mu],
        q: [-2.0 * qp.h_weight * s * qp.u_ref, 0.0],
        a,
        b,
    }
}

fn settings(tolerance: f64) -> clarabel::solver::DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .tol_gap_abs(tolerance)
        .tol_gap_rel(tolerance)
        .tol_feas(tolerance)
        .tol_ktratio(tolerance * 100.0)
        .presolve_enable(false)
        .build()
        .expect("valid Clarabel settings")
}

/// The dense patterns of P (diagonal) and A (all 8 entries), so that data updates never change
/// the sparsity.
fn matrices(d: &Scaled) -> (CscMatrix<f64>, CscMatrix<f64>) {
    let p = CscMatrix::new(2, 2, vec![0, 1, 2], vec![0, 1], d.p.to_vec());
    let a = CscMatrix::new(
        4,
        2,
        vec![0, 4, 8],
        vec![0, 1, 2, 3, 0, 1, 2, 3],
        d.a.to_vec(),
    );
    (p, a)
}

fn solution(solver: &DefaultSolver<f64>, s: f64) -> QpSolution {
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

impl QpSolver for ClarabelSolver {
    /// A new Clarabel problem per call (setup, factorisation, solve).
    fn solve(&mut self, qp: &CbfClfQp) -> QpSolution {
        let d = scaled(qp, self.input_scale);
        let (p, a) = matrices(&d);
        let cones = [NonnegativeConeT(4)];
        let mut solver = DefaultSolver::new(&p, &d.q, &a, &d.b, &cones, settings(self.tolerance));
        solver.solve();
        solution(&solver, self.input_scale)
    }
}

/// Clarabel set up once and updated per solve (`update_P/q/A/b`, presolve off): what a user who
/// keeps one solver per controller would run.
pub struct ClarabelPersistent {
    pub input_scale: f64,
    pub tolerance: f64,
    solver: Option<DefaultSolver<f64>>,
}

impl ClarabelPersistent {
    pub fn new(input_scale: f64) -> Self {
        Self {
            input_scale,
            tolerance: DEFAULT_TOLERANCE,
            solver: None,
        }
    }

    /// The same solver at another tolerance.
    pub fn with_tolerance(self, tolerance: f64) -> Self {
        Self { tolerance, ..self }
    }
}

impl QpSolver for ClarabelPersistent {
    fn solve(&mut self, qp: &CbfClfQp) -> QpSolution {
        let d = scaled(qp, self.input_scale);
        let updated = self.solver.as_mut().is_some_and(|solver| {
            solver.update_P(&d.p.to_vec()).is_ok()
                && solver.update_q(&d.q.to_vec()).is_ok()
                && solver.update_A(&d.a.to_vec()).is_ok()
                && solver.update_b(&d.b.to_vec()).is_ok()
        });
        if !updated {
            let (p, a) = matrices(&d);
            let cones = [NonnegativeConeT(4)];
            self.solver = Some(DefaultSolver::new(
                &p,
                &d.q,
                &a,
                &d.b,
                &cones,
                settings(self.tolerance),
            ));
        }
        let solver = self.solver.as_mut().expect("set up above");
        solver.solve();
        solution(solver, self.input_scale)
    }
}
