//! One controller sample at a state on the barrier, repeated, for instruction counts:
//! `scripts/bench --instructions` runs
//! `valgrind --tool=callgrind --toggle-collect='*measured*' on_barrier MODEL CONFIG MODE COUNT`
//! and divides the collected instructions by COUNT.
//!
//! MODEL: acc | servo. CONFIG: defaults | T_s=0.1 | paper (ACC only). MODE: scc |
//! dobscc-sampled. The closed loop first runs to a sample where the hold certificate is active
//! (h near 0, the input on the certificate's boundary), then that sample is evaluated COUNT
//! times (warm-started, as the controller would, without committing).

use std::hint::black_box;

use dobscc::controller::Mode;
use dobscc::nalgebra::{Vector2, vector};
use dobscc::plants::acc::AccVehicle;
use dobscc::plants::acc::{AccController, AccControllerParams, AccVehicleParams};
use dobscc::plants::servo::ServoControllerParams;
use dobscc::sim::rk4_step;

/// The measured region (callgrind collects inside this function only).
#[inline(never)]
fn measured(count: usize, mut sample: impl FnMut() -> bool) -> usize {
    (0..count).filter(|_| sample()).count()
}

fn mode_index(mode: &str) -> f64 {
    match mode {
        "scc" => 0.0,
        "dobscc-sampled" => 2.0,
        other => panic!("unknown mode {other} (scc, dobscc-sampled)"),
    }
}

fn acc(config: &str, mode: &str, count: usize) {
    let mut p = match config {
        "paper" => AccControllerParams::paper(),
        "defaults" => AccControllerParams::default(),
        "T_s=0.1" => AccControllerParams {
            t_s: 0.1,
            ..AccControllerParams::default()
        },
        other => panic!("unknown configuration {other}"),
    };
    // The state is reached under mode 2 (certificate active); the mode measured is set after.
    let mut plant = AccVehicle::new(AccVehicleParams {
        barrier: p.barrier,
        a_lead_max: p.a_lead_max,
        ..AccVehicleParams::default()
    });
    let reach = p.build().expect("controller");
    p.mode = mode_index(mode);
    let mut c = reach;
    let mut t = 0.0;
    loop {
        let v_l = plant.lead_speed(t);
        let out = c.step(t, plant.x[1], plant.x[2], v_l).expect("sample");
        plant.advance(t, p.t_s, out.u).expect("plant");
        t += p.t_s;
        if t > 8.0 && out.cbf_active {
            break;
        }
        assert!(t < 60.0, "no active sample found");
    }
    let (v, z, v_l) = (plant.x[1], plant.x[2], plant.lead_speed(t));
    let mode = p.mode();
    let set_mode = |c: &mut AccController| match c {
        AccController::Harmonic(c) => c.config.mode = mode,
        AccController::BiasHarmonic(c) => c.config.mode = mode,
        AccController::BoundedRate(c) => c.config.mode = mode,
    };
    set_mode(&mut c);
    let active = measured(count, || {
        black_box(c.evaluate(black_box(t), v, z, v_l))
            .map(|(o, _)| o.cbf_active)
            .unwrap_or(false)
    });
    println!("acc {config} {mode:?}: {active} of {count} evaluations with the certificate active");
}

fn servo(mode: &str, count: usize) {
    let p = ServoControllerParams::default();
    let mut c = p.build_with(p.model()).expect("servo controller");
    let (j, b, omega) = (0.01, 0.1, 2.0 * std::f64::consts::PI);
    let d = |t: f64| 0.5 * (omega * t).cos();
    let mut x = Vector2::new(0.0, 0.0);
    let mut t = 0.0;
    loop {
        let out = c.step(t, &x, &0.0).expect("servo sample");
        let rhs = |t: f64, x: &Vector2<f64>| vector![x[1], (out.u - b * x[1] + d(t)) / j];
        x = rk4_step(rhs, t, &x, p.t_s);
        t += p.t_s;
        if t > 1.0 && out.cbf_active {
            break;
        }
        assert!(t < 10.0, "no active servo sample found");
    }
    c.config.mode = if mode_index(mode) == 0.0 {
        Mode::Scc
    } else {
        Mode::DobsccSampled
    };
    let active = measured(count, || {
        black_box(c.evaluate(black_box(t), &x, &0.0))
            .map(|(o, _)| o.cbf_active)
            .unwrap_or(false)
    });
    println!("servo {mode}: {active} of {count} evaluations with the certificate active");
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [model, config, mode, count] = args.as_slice() else {
        eprintln!("usage: on_barrier acc|servo defaults|T_s=0.1|paper scc|dobscc-sampled COUNT");
        std::process::exit(2);
    };
    let count: usize = count.parse().expect("COUNT is a number");
    match model.as_str() {
        "acc" => acc(config, mode, count),
        "servo" => servo(mode, count),
        other => panic!("unknown model {other} (acc, servo)"),
    }
}
