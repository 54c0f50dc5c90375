//! The exact QP solver and Clarabel agree on thousands of realistic ACC instances.

use dobscc::model::ControlAffine;
use dobscc::plants::acc::AccModel;
use dobscc::qp::clarabel::{ClarabelPersistent, ClarabelSolver};
use dobscc::qp::exact::ExactSolver;
use dobscc::qp::{CbfClfQp, QpSolver, QpStatus};
use nalgebra::vector;

/// SplitMix64: a small seeded generator so the instances are reproducible.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

fn instance(rng: &mut Rng, model: &AccModel) -> CbfClfQp {
    let x = vector![0.0, rng.range(0.0, 35.0), rng.range(1.0, 120.0)];
    let v_l = rng.range(0.0, 30.0);
    let d_hat = rng.range(-300.0, 300.0);
    let lie = model.lie(&x, &v_l);
    let (beta_c, beta, beta_e, sigma) = (5.0, 1.0 / 300.0, 10.0, 5.0);
    let phi = if rng.next() < 0.5 {
        0.0
    } else {
        rng.range(0.0, 20.0)
    };
    let (u_min, u_max) = model.input_bounds();
    let comp = model.k_d(&x) * d_hat;
    CbfClfQp {
        h_weight: 2.0 / (model.m * model.m),
        u_ref: model.u_ref(&x, &v_l),
        mu: 2e-2,
        cbf_a: lie.lg1_h,
        cbf_b: -beta_c * lie.h - lie.lf_h
            + lie.lg2_h.powi(2) / (2.0 * beta * (2.0 * beta_e - beta_c))
            + phi,
        clf_a: lie.lg1_v,
        clf_b: -sigma * lie.v - lie.lf_v,
        u_lo: u_min - comp,
        u_hi: u_max - comp,
    }
}

#[test]
fn exact_and_clarabel_agree_on_5000_random_acc_instances() {
    let model = AccModel::default();
    agree_on_5000(&mut ClarabelSolver::new(model.m * model.g));
}

#[test]
fn exact_and_clarabel_set_up_once_and_updated_agree_on_5000_instances() {
    let model = AccModel::default();
    agree_on_5000(&mut ClarabelPersistent::new(model.m * model.g));
}

fn agree_on_5000(clarabel: &mut impl QpSolver) {
    let model = AccModel::default();
    let mut rng = Rng(0x5EED_0001);
    let (mut inactive, mut cbf, mut bound, mut infeasible) = (0, 0, 0, 0);
    let mut checked = 0;
    while checked < 5000 {
        let qp = instance(&mut rng, &model);
        // Skip instances within 1e-6 relative of the feasibility boundary: there the answer
        // depends on the solver's tolerance, not on its correctness.
        if let Some(edge) = (qp.cbf_a != 0.0).then(|| qp.cbf_b / qp.cbf_a) {
            let scale = qp.u_hi - qp.u_lo;
            if (edge - qp.u_lo).abs() < 1e-6 * scale || (edge - qp.u_hi).abs() < 1e-6 * scale {
                continue;
            }
        }
        checked += 1;
        let a = ExactSolver.solve(&qp);
        let b = clarabel.solve(&qp);
        match a.status {
            QpStatus::Infeasible => {
                infeasible += 1;
                assert_eq!(
                    b.status,
                    QpStatus::Infeasible,
                    "exact says infeasible, Clarabel {b:?} on {qp:?}"
                );
                continue;
            }
            _ => assert_eq!(b.status, QpStatus::Solved, "Clarabel {b:?} on {qp:?}"),
        }
        assert!(a.u.is_finite() && a.delta.is_finite());
        let scale = a.u.abs().max(qp.u_hi - qp.u_lo);
        assert!(
            (a.u - b.u).abs() <= 1e-6 * scale,
            "u: exact {} vs Clarabel {} on {qp:?}",
            a.u,
            b.u
        );
        // An interior-point solver resolves delta near 0 only to sqrt(tol_gap / mu) ~ 1e-5
        // (delta enters the objective squared); typical slacks are 10-1000 m^2/s^3, so delta is
        // compared relative to max(|delta|, 100).
        let dscale = a.delta.abs().max(100.0);
        assert!(
            (a.delta - b.delta).abs() <= 1e-6 * dscale,
            "delta: exact {} vs Clarabel {} u {} {} on {qp:?}",
            a.delta,
            b.delta,
            a.u,
            b.u
        );
        // The exact solution is feasible and no worse than Clarabel's.
        assert!(qp.cbf_a * a.u >= qp.cbf_b - 1e-9 * qp.cbf_b.abs().max(1.0));
        assert!(a.u >= qp.u_lo && a.u <= qp.u_hi);
        assert!(qp.objective(a.u, a.delta) <= qp.objective(b.u, b.delta) * (1.0 + 1e-9) + 1e-12);
        if a.u == qp.u_lo || a.u == qp.u_hi {
            bound += 1;
        } else if a.cbf_active {
            cbf += 1;
        } else {
            inactive += 1;
        }
    }
    for (name, n) in [
        ("inactive", inactive),
        ("CBF active", cbf),
        ("bound active", bound),
        ("infeasible", infeasible),
    ] {
        assert!(n >= 200, "only {n} {name} instances among 5000");
    }
}

#[test]
fn exact_solver_handles_degenerate_constraints() {
    let base = CbfClfQp {
        h_weight: 1.0,
        u_ref: 3.0,
        mu: 1.0,
        cbf_a: 0.0,
        cbf_b: -1.0,
        clf_a: 0.0,
        clf_b: 1.0,
        u_lo: -10.0,
        u_hi: 10.0,
    };
    let s = ExactSolver.solve(&base);
    assert_eq!((s.status, s.u, s.delta), (QpStatus::Solved, 3.0, 0.0));
    let s = ExactSolver.solve(&CbfClfQp { cbf_b: 1.0, ..base });
    assert_eq!(s.status, QpStatus::Infeasible, "0 * u >= 1 is infeasible");
    // CLF pulls u below u_ref: minimiser of (u - 3)^2 + (u + 1)^2 is 1.
    let s = ExactSolver.solve(&CbfClfQp {
        clf_a: 1.0,
        clf_b: -1.0,
        ..base
    });
    assert!((s.u - 1.0).abs() < 1e-15 && (s.delta - 2.0).abs() < 1e-15);
}
