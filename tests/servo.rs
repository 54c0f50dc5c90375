//! A second plant through the same controller, observer, QP and certificate: the servo joint
//! of `src/model/servo.rs` (J = 0.01 kg m^2, b = 0.1 N m s/rad, |u| <= 2 N m,
//! d = 0.5 cos(2 pi 2 t) N m, theta_max = 1 rad, theta_ref = 1.5 rad, T_s = 0.001 s). The plant is
//! integrated here with RK4 sub-steps and theta is checked at every one of them.

use dobscc::controller::{Controller, ControllerConfig, Mode, Rates};
use dobscc::nalgebra::{Complex, Vector2, vector};
use dobscc::observer::{Exosystem, MAX_BLOCKS, injection_poles};
use dobscc::plants::servo::{ServoModel, ServoObserverGain};

const OMEGA: f64 = 4.0 * std::f64::consts::PI;

fn controller(mode: Mode) -> Controller<ServoModel, ServoObserverGain, 2, 2, 2> {
    let model = ServoModel::default();
    let gain = ServoObserverGain {
        l_1: 40.0,
        l_2: 400.0,
        j: model.j,
    };
    let exo = Exosystem::harmonic(OMEGA);
    // A - L C with L = s g2 = [l_1, l_2]: poles -20 +- 4 pi j.
    let poles: [Complex<f64>; 2] = injection_poles(&exo, &vector![gain.l_1, gain.l_2]);
    let mut xi_err0 = [0.0; MAX_BLOCKS];
    xi_err0[0] = model.d_max;
    let config = ControllerConfig {
        mode,
        period: 0.001,
        latency_steps: 0,
        delay_steps: 0,
        bounded_rate: false,
        rates: Rates {
            beta_c: 20.0,
            sigma: 10.0,
            beta_e: 20.0,
            beta: 1.0,
            mu: 1e-4,
            h_weight: 1.0,
        },
        d_max: model.d_max,
        dd_max: OMEGA * model.d_max,
        xi_err0,
        class_radii: [model.d_max, 0.0, 0.0, 0.0],
        xi_hat0: Vector2::zeros(),
    };
    Controller::new(model, gain, exo, poles, config).expect("valid servo controller")
}

struct Run {
    theta_peak: f64,
    theta_final: f64,
    max_error_after_2s: f64,
    certified: bool,
    fallbacks: usize,
}

fn run(mode: Mode) -> Run {
    let mut c = controller(mode);
    let (j, b) = (0.01, 0.1);
    let d = |t: f64| 0.5 * (OMEGA * t).cos();
    let mut x = Vector2::new(0.0, 0.0);
    let (dt, sub) = (0.001, 10);
    let mut out = Run {
        theta_peak: f64::NEG_INFINITY,
        theta_final: 0.0,
        max_error_after_2s: 0.0,
        certified: true,
        fallbacks: 0,
    };
    for k in 0..5000 {
        let t = k as f64 * dt;
        let s = c.step(t, &x, &0.0).expect("servo sample");
        if t >= 2.0 {
            out.max_error_after_2s = out.max_error_after_2s.max((d(t) - s.d_hat).abs());
        }
        out.fallbacks += (s.qp_status != dobscc::qp::QpStatus::Solved) as usize;
        let rhs = |t: f64, x: &Vector2<f64>| vector![x[1], (s.u - b * x[1] + d(t)) / j];
        let hs = dt / sub as f64;
        for i in 0..sub {
            let ti = t + i as f64 * hs;
            x = dobscc::sim::rk4_step(rhs, ti, &x, hs);
            out.theta_peak = out.theta_peak.max(x[0]);
        }
    }
    out.theta_final = x[0];
    out.certified = c.certified();
    out
}

#[test]
fn servo_stays_below_its_limit_between_samples_and_settles_near_it() {
    let r = run(Mode::DobsccSampled);
    assert!(
        r.theta_peak <= 1.0,
        "theta peaked at {} > theta_max",
        r.theta_peak
    );
    assert!(
        r.theta_final >= 0.98,
        "settles within 2% of theta_max: {}",
        r.theta_final
    );
    assert!(
        r.certified && r.fallbacks == 0,
        "certified {} fallbacks {}",
        r.certified,
        r.fallbacks
    );
    assert!(
        r.max_error_after_2s < 1e-3,
        "estimate converges: {}",
        r.max_error_after_2s
    );
    let scc = run(Mode::Scc);
    println!(
        "servo: sampled DOBSCC peak {:.5} rad, final {:.5} rad (gap {:.2}% of theta_max); SCC peak {:.5} rad ({})",
        r.theta_peak,
        r.theta_final,
        100.0 * (1.0 - r.theta_final),
        scc.theta_peak,
        if scc.theta_peak > 1.0 {
            "violates"
        } else {
            "does not violate"
        }
    );
}

/// Outside its class (the declared harmonic, the declared inertia) the servo run reports
/// itself not certified; inside it, it is certified.
#[test]
fn servo_runs_outside_the_declared_class_are_flagged() {
    use dobscc::plants::servo::{ServoControllerParams, ServoPlant, ServoPlantParams};
    use dobscc::sim::simulate_pair;
    let ctrl = ServoControllerParams::default();
    let run = |plant: ServoPlantParams| {
        simulate_pair::<dobscc::plants::servo::ServoSetup, ServoPlant>(&ctrl, &plant, 3.0)
            .expect("runs")
    };
    let nominal = run(ServoPlantParams::default());
    assert!(nominal.certified && nominal.fallbacks == 0);
    for plant in [
        ServoPlantParams {
            dist_amp: 1.0,
            ..Default::default()
        },
        ServoPlantParams {
            dist_freq: 3.0,
            ..Default::default()
        },
        ServoPlantParams {
            j: 0.012,
            ..Default::default()
        },
    ] {
        assert!(!run(plant).certified, "{plant:?} not flagged");
    }
}

/// The servo's class boundary: at rest exactly on its limit (h = 0), or moving towards it with
/// a few mrad of margin, with steps of 1e-13 s to T_s mixed in: certified from the first
/// sample, no fallback, theta never beyond theta_max at any sub-step.
#[test]
fn servo_starts_on_its_limit_and_short_steps_are_certified() {
    use dobscc::model::ControlAffine;
    let model = ServoModel::default();
    let mut rng = dobscc::model::check::Rng::new(7);
    for (omega0, h0) in [(0.0, 0.0), (0.0, 1e-9), (0.5, 1e-3), (2.0, 0.0)] {
        let mut c = controller(Mode::DobsccSampled);
        // theta with h(x0) >= h0, rounded down.
        let mut theta =
            model.theta_max - h0 - model.t_h * omega0 - omega0 * omega0 / (2.0 * model.braking());
        while model.h_lower(&vector![theta, omega0], &0.0) < h0 {
            theta = f64::from_bits(theta.to_bits() - 1); // the next float down (theta > 0)
        }
        let mut x = Vector2::new(theta, omega0);
        let mut t = 0.0;
        let d = |t: f64| 0.5 * (OMEGA * t + 1.0).cos();
        for k in 0..3000 {
            let dt = match k % 5 {
                1 => 1e-13,
                3 => 0.001 * 10f64.powf(-9.0 * rng.unit()),
                _ => 0.001,
            };
            let s = c
                .step(t, &x, &0.0)
                .unwrap_or_else(|e| panic!("omega0 {omega0} h0 {h0}, t {t}: {e}"));
            assert_eq!(
                s.qp_status,
                dobscc::qp::QpStatus::Solved,
                "omega0 {omega0} h0 {h0}: fallback at t = {t}"
            );
            assert!(
                s.certified,
                "omega0 {omega0} h0 {h0}: not certified at t = {t}"
            );
            let rhs =
                |t: f64, x: &Vector2<f64>| vector![x[1], (s.u - model.b * x[1] + d(t)) / model.j];
            let n = 20;
            for i in 0..n {
                x = dobscc::sim::rk4_step(rhs, t + dt * i as f64 / n as f64, &x, dt / n as f64);
                assert!(
                    x[0] <= model.theta_max + 1e-12,
                    "omega0 {omega0} h0 {h0}: theta {} beyond the limit",
                    x[0]
                );
            }
            t += dt;
        }
    }
}
