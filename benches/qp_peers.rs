//! Peer benchmark, Rust side: records the QP instances (17)/(29) the controller solves, for
//! `scripts/bench_peers.py`, which times every solver on all of them through the same Python
//! harness (the Rust solvers through the C API). Two sources, 2,000 samples each:
//! - SCC (mode scc) in the paper's configuration, lead at constant speed and braking: the QP
//!   with its CBF row;
//! - the default mode (dobscc-sampled) at the product defaults, lead at constant speed and in
//!   stop-and-go: the QP whose CBF row is the hold certificate's certified interval, as found by
//!   the search (`u_bar <= boundary` when the certificate is active, no CBF row otherwise), so
//!   its optimum is the controller's u_bar.
//!
//! Also records the measurements of a default run and a paper run, replayed by the Python side
//! through the C API to time the whole controller step per call. Writes
//! `target/bench/qp_instances.csv` and `target/bench/step_states.csv`.
//! Run: `cargo bench --bench qp_peers`.

use std::fmt::Write as _;

use dobscc::plants::acc::AccVehicle;
use dobscc::plants::acc::{AccControllerParams, AccVehicleParams};
use dobscc::qp::exact::ExactSolver;
use dobscc::qp::{CbfClfQp, QpSolution, QpSolver};

/// Delegates to the exact solver and keeps the last QP it was given.
struct Recorder(Option<CbfClfQp>);
impl QpSolver for Recorder {
    fn solve(&mut self, qp: &CbfClfQp) -> QpSolution {
        self.0 = Some(*qp);
        ExactSolver.solve(qp)
    }
}

/// A recorded instance: its source, the QP and its exact optimum u_bar.
type Instance = (String, CbfClfQp, f64);

/// One closed loop of 2,000 samples; returns the instance of every sample and the measurements
/// (t, v, z, v_l).
fn run(
    source: &str,
    ctrl: AccControllerParams,
    veh: AccVehicleParams,
) -> (Vec<Instance>, Vec<[f64; 4]>) {
    let mut rec = Recorder(None);
    let mut c = ctrl.build().expect("valid controller");
    let mut plant = AccVehicle::new(veh);
    let (mut qps, mut states) = (Vec::new(), Vec::new());
    let mut t = 0.0;
    for _ in 0..2000 {
        let v_l = plant.lead_speed(t);
        let x = plant.x;
        states.push([t, x[1], x[2], v_l]);
        let (out, pending) = c
            .evaluate_with(&mut rec, t, x[1], x[2], v_l)
            .expect("sample");
        c.commit(pending);
        let mut qp = rec.0.expect("the controller solved a QP");
        if ctrl.mode == 2.0 && out.cbf_active {
            // The certified interval's end as the CBF row.
            let preferred = ExactSolver.solve(&qp).u;
            (qp.cbf_a, qp.cbf_b) = if out.u_bar < preferred {
                (-1.0, -out.u_bar)
            } else {
                (1.0, out.u_bar)
            };
        }
        let exact = ExactSolver.solve(&qp).u;
        qps.push((source.to_string(), qp, exact));
        plant.advance(t, ctrl.t_s, out.u).expect("plant");
        t += ctrl.t_s;
    }
    (qps, states)
}

fn main() {
    let paper = AccControllerParams {
        mode: 0.0,
        ..AccControllerParams::paper()
    };
    let defaults = AccControllerParams::default();
    let braking = AccVehicleParams {
        lead_profile: 1.0,
        dist_amp: 150.0,
        ..AccVehicleParams::paper()
    };
    let stop_and_go = AccVehicleParams {
        lead_profile: 2.0,
        ..AccVehicleParams::default()
    };
    let mut instances = Vec::new();
    let (a, _) = run("scc", paper, AccVehicleParams::paper());
    let (b, _) = run("scc", paper, braking);
    let (c, default_states) = run("dobscc-sampled", defaults, AccVehicleParams::default());
    let (d, _) = run("dobscc-sampled", defaults, stop_and_go);
    for part in [a, b, c, d] {
        instances.extend(part);
    }
    let paper_sampled = AccControllerParams::paper();
    let (_, paper_states) = run("paper", paper_sampled, AccVehicleParams::paper());
    std::fs::create_dir_all("target/bench").unwrap();
    let mut csv =
        String::from("source,h_weight,u_ref,mu,cbf_a,cbf_b,clf_a,clf_b,u_lo,u_hi,u_exact\n");
    for (source, qp, u) in &instances {
        writeln!(
            csv,
            "{source},{},{},{},{},{},{},{},{},{},{u}",
            qp.h_weight, qp.u_ref, qp.mu, qp.cbf_a, qp.cbf_b, qp.clf_a, qp.clf_b, qp.u_lo, qp.u_hi,
        )
        .unwrap();
    }
    std::fs::write("target/bench/qp_instances.csv", csv).unwrap();
    let mut states = String::from("run,t,v,z,v_l\n");
    for (name, run) in [("defaults", &default_states), ("paper", &paper_states)] {
        for s in run {
            writeln!(states, "{name},{},{},{},{}", s[0], s[1], s[2], s[3]).unwrap();
        }
    }
    std::fs::write("target/bench/step_states.csv", states).unwrap();
    let active = instances.iter().filter(|(_, q, _)| q.cbf_a != 0.0).count();
    println!(
        "qp_peers: {} instances ({} with a CBF row) and {} states written to target/bench",
        instances.len(),
        active,
        default_states.len() + paper_states.len()
    );
}
