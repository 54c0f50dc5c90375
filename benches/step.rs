//! One controller step (observer update + margin + QP) with the exact solver and with Clarabel,
//! and the QP alone. Run: `cargo bench --bench step`.

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use dobscc::plants::acc::AccController;
use dobscc::plants::acc::AccControllerParams;
use dobscc::qp::clarabel::ClarabelSolver;
use dobscc::qp::exact::ExactSolver;
use dobscc::qp::{CbfClfQp, QpSolver};

fn controller_after_one_sample(p: AccControllerParams) -> AccController {
    let mut c = p.build().unwrap();
    c.step(0.0, 20.0, 100.0, 14.0).unwrap();
    c
}

/// The default closed loop run until its certificate is active (on the barrier, 8 s in): the
/// controller, warm-started from the last boundary, and the next sample's measurements.
fn controller_on_the_barrier() -> (AccController, f64, [f64; 3]) {
    use dobscc::plants::acc::AccVehicle;
    use dobscc::plants::acc::AccVehicleParams;
    let p = AccControllerParams::default();
    let mut c = p.build().unwrap();
    let mut plant = AccVehicle::new(AccVehicleParams::default());
    let mut t = 0.0;
    loop {
        let out = c
            .step(t, plant.x[1], plant.x[2], plant.lead_speed(t))
            .unwrap();
        plant.advance(t, p.t_s, out.u).unwrap();
        t += p.t_s;
        if t > 8.0 && out.cbf_active {
            return (c, t, [plant.x[1], plant.x[2], plant.lead_speed(t)]);
        }
    }
}

/// The servo joint near its limit (the certificate active), with the hand bounds and with the
/// bounds derived from its equations.
fn servo(cr: &mut Criterion) {
    use dobscc::model::derived::Derived;
    use dobscc::plants::servo::ServoControllerParams;
    let p = ServoControllerParams::default();
    let x0 = dobscc::nalgebra::vector![0.0, 0.0];
    let x = dobscc::nalgebra::vector![0.95, 1.0];
    let mut hand = p.build_with(p.model()).unwrap();
    hand.step(0.0, &x0, &0.0).unwrap();
    let mut derived = p.build_with(Derived(p.model())).unwrap();
    derived.step(0.0, &x0, &0.0).unwrap();
    cr.bench_function("servo/hand-bounds", |b| {
        b.iter(|| {
            hand.evaluate(black_box(0.001), black_box(&x), &0.0)
                .unwrap()
        })
    });
    cr.bench_function("servo/derived-bounds", |b| {
        b.iter(|| {
            derived
                .evaluate(black_box(0.001), black_box(&x), &0.0)
                .unwrap()
        })
    });
}

fn bench(cr: &mut Criterion) {
    let ctrl = controller_after_one_sample(AccControllerParams::default());
    let mut clarabel = ClarabelSolver::new(1650.0 * 9.81);
    cr.bench_function("step/exact", |b| {
        b.iter(|| {
            ctrl.evaluate(
                black_box(0.01),
                black_box(19.9),
                black_box(99.94),
                black_box(14.0),
            )
            .unwrap()
        })
    });
    // A state close behind the lead (h = 0.87 m) one sample after the start: no boundary to
    // start a search from yet (the name is 0.3's; whether the certificate binds depends on the
    // observer's state after one sample).
    cr.bench_function("step/exact-cbf-active", |b| {
        b.iter(|| {
            ctrl.evaluate(
                black_box(0.01),
                black_box(15.0),
                black_box(33.0),
                black_box(14.0),
            )
            .unwrap()
        })
    });
    // On the barrier along the default run, warm-started: the product's common case.
    let (warm, t_b, [v, z, v_l]) = controller_on_the_barrier();
    cr.bench_function("step/exact-on-the-barrier-warm", |b| {
        b.iter(|| {
            warm.evaluate(black_box(t_b), black_box(v), black_box(z), black_box(v_l))
                .unwrap()
        })
    });
    // A step shorter than T_s: the observer design for that step comes from the cache.
    let mut varied = controller_after_one_sample(AccControllerParams::default());
    varied.step(0.003, 19.98, 99.98, 14.0).unwrap();
    cr.bench_function("step/exact-short-step-cached", |b| {
        b.iter(|| {
            varied
                .evaluate(
                    black_box(0.006),
                    black_box(19.96),
                    black_box(99.96),
                    black_box(14.0),
                )
                .unwrap()
        })
    });
    if let AccController::BiasHarmonic(c) = &ctrl {
        let x = dobscc::nalgebra::vector![0.0, 19.9, 99.94];
        cr.bench_function("step/clarabel", |b| {
            b.iter(|| {
                c.evaluate_with(
                    &mut clarabel,
                    black_box(0.01),
                    black_box(&x),
                    black_box(&14.0),
                )
                .unwrap()
            })
        });
    }
    // A CBF-active instance from the paper scenario.
    let qp = CbfClfQp {
        h_weight: 2.0 / (1650.0f64 * 1650.0),
        u_ref: 200.0,
        mu: 0.02,
        cbf_a: -0.0014,
        cbf_b: 3.0,
        clf_a: -0.006,
        clf_b: -500.0,
        u_lo: -16186.5,
        u_hi: 16186.5,
    };
    cr.bench_function("qp/exact", |b| b.iter(|| ExactSolver.solve(black_box(&qp))));
    cr.bench_function("qp/clarabel", |b| b.iter(|| clarabel.solve(black_box(&qp))));
}

/// The ACC through a powertrain (DobsccAccLag) along a whole run: the measurements of its
/// default closed loop (20 s, 2,000 samples) replayed into a fresh controller; the time per
/// iteration over 2,000 is the average step.
fn acc_lag(cr: &mut Criterion) {
    use dobscc::plants::acc_lag::{AccLagControllerParams, AccLagSetup, AccVehicleLag};
    use dobscc::setup::{ControllerSetup, SampledController};
    let p = AccLagControllerParams::default();
    for (name, delay) in [
        ("acc_lag/run-2000-samples", 0.0),
        ("acc_lag/run-2000-samples-dead-time-0.2s", 0.2),
    ] {
        let p = AccLagControllerParams {
            input_delay: delay,
            ..p
        };
        let veh = dobscc::plants::acc_lag::AccVehicleLagParams {
            input_delay: delay,
            ..Default::default()
        };
        let run = dobscc::sim::simulate_pair::<AccLagSetup, AccVehicleLag>(&p, &veh, 20.0).unwrap();
        let col = |n: &str| run.columns.iter().position(|c| c == n).unwrap() - 1;
        let (v, z, v_l, f) = (col("v"), col("z"), col("v_l"), col("F"));
        let samples: Vec<(f64, [f64; 4])> = run
            .rows
            .iter()
            .map(|r| (r.t, [r.plant[v], r.plant[z], r.plant[v_l], r.plant[f]]))
            .collect();
        let fresh = AccLagSetup::build(&p).unwrap();
        cr.bench_function(name, |b| {
            b.iter(|| {
                let mut c = fresh.clone();
                for (t, m) in &samples {
                    black_box(c.step(*t, black_box(m)).unwrap());
                }
            })
        });
    }
}

criterion_group!(benches, bench, servo, acc_lag);
criterion_main!(benches);
