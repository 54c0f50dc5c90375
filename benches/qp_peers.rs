//! Peer benchmark, Rust side: records 10,000 QP instances (17) from the paper scenario (the
//! continuous-constraint controller and SCC, constant and braking lead), solves them with the
//! exact solver, Clarabel built per call and Clarabel set up once and updated, and times the
//! whole controller step. Writes `target/bench/qp_instances.csv` (for the Python solvers of
//! `scripts/bench_peers.py`) and `target/bench/qp_rust.json`. Run: `cargo bench --bench qp_peers`.

use std::fmt::Write as _;
use std::time::Instant;

use dobscc::params::{AccController, AccControllerParams, AccVehicleParams};
use dobscc::qp::clarabel::{ClarabelPersistent, ClarabelSolver};
use dobscc::qp::exact::ExactSolver;
use dobscc::qp::{CbfClfQp, QpSolution, QpSolver};
use dobscc::sim::AccVehicle;

/// Delegates to the exact solver and keeps every QP it is given.
struct Recorder(Vec<CbfClfQp>);
impl QpSolver for Recorder {
    fn solve(&mut self, qp: &CbfClfQp) -> QpSolution {
        self.0.push(*qp);
        ExactSolver.solve(qp)
    }
}

fn record() -> Vec<CbfClfQp> {
    let mut rec = Recorder(Vec::new());
    let runs: [(f64, f64, f64); 5] = [
        (1.0, 0.0, 200.0),
        (0.0, 0.0, 200.0),
        (1.0, 0.0, 100.0),
        (0.0, 1.0, 200.0),
        (1.0, 1.0, 150.0),
    ];
    for (mode, lead, amp) in runs {
        let ctrl = AccControllerParams {
            mode,
            ..AccControllerParams::paper()
        };
        let veh = AccVehicleParams {
            lead_profile: lead,
            dist_amp: amp,
            ..AccVehicleParams::paper()
        };
        let AccController::Harmonic(mut c) = ctrl.build().unwrap() else {
            unreachable!("the paper's model is harmonic")
        };
        let mut plant = AccVehicle::new(veh);
        let mut t = 0.0;
        for _ in 0..2000 {
            let v_l = plant.lead_speed(t);
            let x = plant.x;
            let (out, pending) = c.evaluate_with(&mut rec, t, &x, &v_l).unwrap();
            c.commit(pending);
            plant.advance(t, 0.01, out.u).unwrap();
            t += 0.01;
        }
    }
    rec.0
}

/// Mean time per solve (ns) over all instances, median of 5 passes, and the solutions.
fn time_solver(solver: &mut impl QpSolver, qps: &[CbfClfQp]) -> (f64, Vec<QpSolution>) {
    let mut means = Vec::new();
    let mut sols = Vec::new();
    for _ in 0..5 {
        sols.clear();
        let start = Instant::now();
        for qp in qps {
            sols.push(std::hint::black_box(solver.solve(std::hint::black_box(qp))));
        }
        means.push(start.elapsed().as_nanos() as f64 / qps.len() as f64);
    }
    means.sort_by(f64::total_cmp);
    (means[2], sols)
}

fn main() {
    let qps = record();
    let scale = 1650.0 * 9.81;
    let (exact_ns, exact) = time_solver(&mut ExactSolver, &qps);
    let (per_call_ns, per_call) = time_solver(&mut ClarabelSolver::new(scale), &qps);
    let (persistent_ns, persistent) = time_solver(&mut ClarabelPersistent::new(scale), &qps);
    let max_du = |sols: &[QpSolution]| {
        sols.iter()
            .zip(&exact)
            .filter(|(_, e)| e.u.is_finite())
            .map(|(s, e)| (s.u - e.u).abs())
            .fold(0.0, f64::max)
    };
    // The whole controller step (observer, envelope, certificate, QP) at the defaults, along
    // the paper trajectory.
    let mut c = AccControllerParams::default().build().unwrap();
    let mut plant = AccVehicle::new(AccVehicleParams::default());
    let mut states = Vec::new();
    let mut t = 0.0;
    for _ in 0..2000 {
        let x = plant.x;
        let v_l = plant.lead_speed(t);
        states.push((t, x[1], x[2], v_l));
        let out = c.step(t, x[1], x[2], v_l).unwrap();
        plant.advance(t, 0.01, out.u).unwrap();
        t += 0.01;
    }
    let mut step_means = Vec::new();
    for _ in 0..5 {
        let mut c = AccControllerParams::default().build().unwrap();
        let start = Instant::now();
        for &(t, v, z, v_l) in &states {
            std::hint::black_box(c.step(t, v, z, v_l).unwrap());
        }
        step_means.push(start.elapsed().as_nanos() as f64 / states.len() as f64);
    }
    step_means.sort_by(f64::total_cmp);
    std::fs::create_dir_all("target/bench").unwrap();
    let mut csv = String::from("h_weight,u_ref,mu,cbf_a,cbf_b,clf_a,clf_b,u_lo,u_hi,u_exact\n");
    for (qp, s) in qps.iter().zip(&exact) {
        writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{}",
            qp.h_weight,
            qp.u_ref,
            qp.mu,
            qp.cbf_a,
            qp.cbf_b,
            qp.clf_a,
            qp.clf_b,
            qp.u_lo,
            qp.u_hi,
            s.u
        )
        .unwrap();
    }
    std::fs::write("target/bench/qp_instances.csv", csv).unwrap();
    let json = format!(
        concat!(
            "{{\"instances\":{},\"exact_ns\":{},\"clarabel_per_call_ns\":{},\"clarabel_per_call_max_du\":{},",
            "\"clarabel_updated_ns\":{},\"clarabel_updated_max_du\":{},\"controller_step_ns\":{}}}\n"
        ),
        qps.len(),
        exact_ns,
        per_call_ns,
        max_du(&per_call),
        persistent_ns,
        max_du(&persistent),
        step_means[2]
    );
    std::fs::write("target/bench/qp_rust.json", &json).unwrap();
    print!("{json}");
}
