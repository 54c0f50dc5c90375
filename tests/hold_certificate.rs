//! The hold certificate psi against sampled worst-case holds, for every model: from random
//! starts (the standstill and the barrier's zero included), with extreme and random inputs,
//! the disturbance at either end of its interval or moving inside it, the exogenous signal at
//! its extreme rates, holds of 0.01 to 0.1 s after a latency pre-segment or none,
//! `h'(t) + beta_c h(t) >= psi(u)` at every sub-step. A certificate that covers only part of the
//! hold, or forgets that h falls during it, fails here.

use dobscc::controller::Estimate;
use dobscc::interval::Interval;
use dobscc::model::ControlAffine;
use dobscc::model::check::{HoldDraw, Rng, sample_certificate};
use dobscc::model::derived::Derived;
use dobscc::nalgebra::{SVector, vector};
use dobscc::plants::acc::AccControllerParams;
use dobscc::plants::acc::{AccModel, Barrier};
use dobscc::plants::servo::ServoModel;

fn acc_models() -> Vec<(AccModel, f64)> {
    let d = AccControllerParams::default();
    let p = AccControllerParams::paper();
    vec![
        (d.model(), d.disturbance_bound()),
        (p.model(), p.disturbance_bound()),
    ]
}

/// The ACC plant (30) with the brakes holding a stopped car.
fn acc_plant(m: AccModel) -> impl Fn(&SVector<f64, 3>, f64, f64, f64) -> SVector<f64, 3> {
    move |x, u, d, v_l| {
        let v = x[1].max(0.0);
        let mut a = (u + m.g * d - m.drag(v)) / m.m;
        if x[1] <= 0.0 && a < 0.0 {
            a = 0.0;
        }
        vector![v, a, v_l - v]
    }
}

fn acc_draw(
    m: AccModel,
    d_max: f64,
    window: f64,
    latency: bool,
) -> impl FnMut(&mut Rng) -> HoldDraw<3> {
    let (u_min, u_max) = m.input_bounds();
    move |rng| {
        let v = match rng.unit() {
            p if p < 0.2 => 0.0,
            p if p < 0.35 => rng.range(0.0, 0.5),
            _ => rng.range(0.0, 35.0),
        };
        let v_l = if rng.unit() < 0.2 {
            0.0
        } else {
            rng.range(0.0, 35.0)
        };
        let z0 = 50.0;
        // A gap with h in [0, 5] m (the barrier's zero and a little above).
        let h_at = |z: f64| m.h(&vector![0.0, v, z], &v_l);
        let z = (z0 - h_at(z0) + rng.range(0.0, 5.0)).max(0.0);
        let u = match rng.unit() {
            p if p < 0.25 => u_min,
            p if p < 0.5 => u_max,
            _ => rng.range(u_min, u_max),
        };
        let centre = rng.range(-d_max, d_max);
        let half = rng.range(0.0, 0.2 * d_max);
        let d_window =
            Interval::new(centre - half, centre + half).clip(Interval::new(-d_max, d_max));
        let decided = latency.then(|| {
            let a = rng.range(u_min, u_max);
            let b = if rng.unit() < 0.5 {
                a
            } else {
                rng.range(a, u_max)
            };
            (a, b)
        });
        HoldDraw {
            x: vector![0.0, v, z],
            w: v_l,
            u,
            decided,
            pre: window,
            d_window,
        }
    }
}

#[test]
fn acc_certificate_is_below_every_sampled_hold() {
    for (k, (m, d_max)) in acc_models().into_iter().enumerate() {
        for window in [0.01, 0.05, 0.1] {
            for latency in [false, true] {
                let r = sample_certificate(
                    &m,
                    5.0,
                    window,
                    2.0 * std::f64::consts::PI * d_max,
                    (600, 17 + k as u64),
                    acc_draw(m, d_max, window, latency),
                    acc_plant(m),
                );
                let what = format!("{:?} T {window} latency {latency}", m.barrier);
                assert!(r.holds > 500, "{what}: {} holds", r.holds);
                assert_eq!(r.violations, 0, "{what}: {r:?}");
                // The sampled worst cases come close: the bound is tight enough that a
                // certificate over part of the hold would show (see the module docs).
                println!("{what}: min slack {}", r.min_slack);
                assert!(r.min_slack < 0.5, "{what}: loose, {r:?}");
            }
        }
    }
    let _ = Barrier::Paper;
}

fn servo_draw(m: ServoModel) -> impl FnMut(&mut Rng) -> HoldDraw<2> {
    move |rng| {
        let omega = rng.range(-5.0, 20.0);
        let h_at = |theta: f64| ControlAffine::h(&m, &vector![theta, omega], &0.0);
        let theta = -h_at(0.0) + rng.range(0.0, 0.5);
        let u = match rng.unit() {
            p if p < 0.25 => -m.u_max,
            p if p < 0.5 => m.u_max,
            _ => rng.range(-m.u_max, m.u_max),
        };
        let centre = rng.range(-m.d_max, m.d_max);
        let half = rng.range(0.0, 0.2 * m.d_max);
        HoldDraw {
            x: vector![theta, omega],
            w: 0.0,
            u,
            decided: None,
            pre: 0.0,
            d_window: Interval::new(centre - half, centre + half)
                .clip(Interval::new(-m.d_max, m.d_max)),
        }
    }
}

#[test]
fn servo_certificate_is_below_every_sampled_hold_with_hand_and_derived_bounds() {
    let m = ServoModel::default();
    let plant = move |x: &SVector<f64, 2>, u: f64, d: f64, _w: f64| {
        vector![x[1], (u + d - m.b * x[1]) / m.j]
    };
    for window in [0.001, 0.005, 0.01] {
        let dd = 4.0 * std::f64::consts::PI * m.d_max;
        let hand = sample_certificate(&m, 20.0, window, dd, (600, 5), servo_draw(m), plant);
        assert!(hand.holds > 500);
        assert_eq!(hand.violations, 0, "hand bounds, T {window}: {hand:?}");
        assert!(
            hand.min_slack < 0.5,
            "hand bounds loose at T {window}: {hand:?}"
        );
        let derived = Derived(m);
        let r = sample_certificate(&derived, 20.0, window, dd, (600, 6), servo_draw(m), plant);
        assert!(r.holds > 500);
        assert_eq!(r.violations, 0, "derived bounds, T {window}: {r:?}");
    }
}

/// The ACC controller's own certificate with a latency (`Controller::hold_certificate`, the
/// decided command set through a restored history): from random starts near the barrier's
/// zero, the decided command over the first hold, then the candidate, with the disturbance
/// leaving the estimate's envelope at the class's rate from its edge, the lead at its extreme
/// rates. h stays above h_cert over the decided hold, and `h' + beta_c h >= psi(u)` holds at
/// every sub-step of the window: a controller that forgets how far d moves while the decided
/// command acts, or the decided hold itself, fails here.
#[test]
fn the_acc_controllers_certificate_with_a_latency_is_below_every_sampled_hold() {
    use dobscc::contract::DobsccController;
    use dobscc::plants::acc::AccSetup;
    use dobscc::setup::ControllerSetup;
    let (mut checked, mut violations) = (0, Vec::new());
    for (k, t_s) in [0.01, 0.05, 0.1].into_iter().enumerate() {
        let p = AccControllerParams {
            t_s,
            latency_steps: 1.0,
            ..AccControllerParams::default()
        };
        let mut c = AccSetup::build(&p).expect("controller");
        let DobsccController::BiasHarmonic(c) = &mut c else {
            panic!("the default class is bias plus harmonic");
        };
        let m = c.model;
        let (beta_c, dd_max, d_max) = (p.beta_c, c.config.dd_max, c.config.d_max);
        let hold = t_s * (1.0 + dobscc::controller::HOLD_TOLERANCE);
        let mut rng = Rng::new(70 + k as u64);
        let mut draw = acc_draw(m, d_max, hold, true);
        for i in 0..400 {
            let hd = draw(&mut rng);
            let decided = hd.decided.map_or(hd.u, |(lo, hi)| rng.range(lo, hi));
            // The estimate and its envelope at the sample; d starts at the envelope's edge and
            // leaves it at the class's rate (or stays inside, moving at it).
            let e_bound = rng.range(0.0, 0.2 * d_max);
            let d_hat = rng.range(-d_max + e_bound, d_max - e_bound);
            let sign = if rng.unit() < 0.5 { 1.0 } else { -1.0 };
            let (d0, rate) = match i % 3 {
                0 => (d_hat + sign * e_bound, sign * dd_max),
                1 => (d_hat - sign * e_bound, sign * dd_max),
                _ => (
                    d_hat + rng.range(-e_bound, e_bound),
                    rng.range(-dd_max, dd_max),
                ),
            };
            let d = |t: f64| (d0 + rate * t).clamp(-d_max, d_max);
            let mut snap = c.snapshot();
            snap.count = 100;
            snap.last = Some((1.0 - t_s, hd.x, hd.w, decided));
            snap.trust.exo_since = 0.0;
            snap.commands[(snap.count - 1) % snap.commands.len()] = decided;
            c.restore(&snap).expect("a valid history");
            let h = m.h_lower(&hd.x, &hd.w);
            let estimate = Estimate::bounded(d_hat, e_bound);
            let cert = c.hold_certificate(&m, (1.0, &hd.x, &hd.w), h, 0.0, &estimate, None);
            let psi = cert.psi(hd.u);
            if !(psi.is_finite() && cert.h_start.is_finite()) {
                continue;
            }
            checked += 1;
            let rho = m.exo_rate_bound();
            let w_rate = [-rho, rho, rng.range(-rho, rho)][i % 3];
            let w = |t: f64| (hd.w + w_rate * t).max(0.0);
            let plant = acc_plant(m);
            let n = 400;
            let hs = 2.0 * hold / n as f64;
            let mut x = hd.x;
            for s in 0..=n {
                let t = s as f64 * hs;
                let in_window = s >= n / 2;
                let u = if in_window { hd.u } else { decided };
                let hv = m.h(&x, &w(t));
                if !in_window && hv < cert.h_start - 1e-7 * (1.0 + hv.abs()) {
                    violations.push(format!(
                        "{i} T {t_s}: h {hv} below h_cert {} at {t}",
                        cert.h_start
                    ));
                }
                if in_window {
                    let xdot = plant(&x, u, d(t), w(t));
                    let eps = 1e-6 * (1.0 + w(t).abs());
                    let dh_dw = (m.h(&x, &(w(t) + eps)) - m.h(&x, &(w(t) - eps))) / (2.0 * eps);
                    let w_dot = if hd.w + w_rate * t > 0.0 { w_rate } else { 0.0 };
                    let value = m.grad_h(&x, &w(t)).dot(&xdot) + dh_dw * w_dot + beta_c * hv;
                    if value < psi - 1e-7 * (1.0 + value.abs() + psi.abs()) {
                        violations.push(format!(
                            "{i} T {t_s}: h' + beta_c h = {value} below psi {psi} at {t}"
                        ));
                    }
                }
                if s < n {
                    x = dobscc::sim::rk4_step(|t, x| plant(x, u, d(t), w(t)), t, &x, hs);
                }
            }
        }
    }
    assert!(checked > 1000, "{checked} holds");
    assert!(
        violations.is_empty(),
        "{} violations: {:?}",
        violations.len(),
        &violations[..violations.len().min(4)]
    );
}
