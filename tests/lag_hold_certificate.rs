//! The powertrain model's whole hold certificate against sampled worst-case holds, as
//! tests/hold_certificate.rs does for the ACC: from random states of the class (standstill and
//! the set's edge included), a dead time of 0 to 0.5 s with its commands in flight, extreme and
//! random commands, the true lag and mass at both ends of their intervals and between, the
//! disturbance constant at an end, ramping at dd_max or a harmonic at that rate, the lead at its
//! extreme accelerations, and every hold up to `T_s (1 + 1e-6)` long. The true vehicle is
//! integrated finely and, at every sub-step:
//! - over the commands in flight, h_lag stays above the chain's bound and the state inside each
//!   hold's reached box, and where the window starts the state lies in the region the
//!   controller's own bound over them gives (`ControlAffine::decided_holds`);
//! - over the window, h_lag stays above the window's hold bound `h_start + s min(I, 0)` and above
//!   what `h' + beta_c h >= psi(u)` integrates to.
//!
//! The window's certificate and h_cert are the controller's own (`Controller::hold_certificate`,
//! its commands in flight set through a restored history); the chain's hold-by-hold bounds are
//! the proof's, built here from the model. A certificate that forgets a command in flight,
//! covers part of a hold, drops a term of the bound or rounds the wrong way fails here,
//! whatever the thresholds of the build checks.
//!
//! The same under the ACC's harmonic class with a known mass, where the bound takes d' from the
//! observer's forecast: the true bias and harmonic drawn in the class, the estimate within (and
//! in half the draws on the boundary of) an envelope of random block radii. A forecast that
//! does not move with the holds or drops its curvature fails here; its error term is held to
//! the envelope's by the forecast's own tests (src/observer.rs).

mod common;
use common::{Car, accel};
use dobscc::contract::DobsccController;
use dobscc::controller::margin::HoldCertificate;
use dobscc::controller::{Estimate, HOLD_TOLERANCE, MAX_LATENCY};
use dobscc::interval::Interval;
use dobscc::model::check::Rng;
use dobscc::model::{ControlAffine, HoldSegment};
use dobscc::observer::{ErrorEnvelope, Exosystem};
use dobscc::plants::acc_lag::{
    AccLagController, AccLagControllerParams, AccLagModel, AccLagRegion, AccLagSetup, AccLagState,
    PowertrainModel, PowertrainRegion,
};
use dobscc::setup::ControllerSetup;
use nalgebra::vector;
use std::collections::HashMap;

/// The certificate's set of the true state, written out here: `h_lag = z - d_0 - T_h psi(v +
/// tau_max a+) - D + v_l^2 / (2 a_lead_max)`, psi the headway speed that fades below v_fade,
/// the stopping distance `D = (v + tau s+)^2 / (2 b_e) - tau^2 s+ + tau^2 G(s+ exp(-v / (b_e
/// tau)))` (tau = tau_max, `G(x) = x - x^2 / (2 b_e)` up to b_e and `b_e / 2` above), with
/// `s = a + b_e + phi(u)`, `u = (c_d g - b_e) - (g d - F_r(v)) / m_true`, `phi(u) = u - u^2 /
/// (2 R)` up to `R = b_e - b_q` and `R / 2` above, and the force-given acceleration `a = (F -
/// F_r(v) + g d) / m_true` (the one the forces would give while the brakes hold a stopped car).
fn h_lag(m: &AccLagModel, m_true: f64, c: &Car, d: f64) -> f64 {
    let a = true_accel(m, m_true, c, d);
    let v = c.v.max(0.0);
    let reserve = m.b_e - m.b_q;
    let room = (m.c_d * m.g - m.b_e) - (m.g * d - m.drag(v)) / m_true;
    let phi = if room <= 0.0 {
        0.0
    } else if room >= reserve {
        0.5 * reserve
    } else {
        room - room * room / (2.0 * reserve)
    };
    let s = a + m.b_e + phi;
    let (tau, b, s) = (m.tau_max, m.b_e, s.max(0.0));
    // What the stop leaves of s, at most: G(s E), G(x) = x - x^2 / (2 b_e) up to b_e.
    let left = s * (-v / (b * tau)).exp();
    let credit = if left >= b {
        0.5 * b
    } else {
        left - left * left / (2.0 * b)
    };
    let distance = (v + tau * s).powi(2) / (2.0 * b) - tau * tau * (s - credit);
    // The headway speed fades below v_fade: psi(r) = r^2 / v_fade there, r above.
    let r = v + m.tau_max * a.max(0.0);
    let headway = if r < m.v_fade { r * r / m.v_fade } else { r };
    c.z - m.d_standstill - m.t_h * headway - distance + c.v_l * c.v_l / (2.0 * m.a_lead_max)
}

/// The force-given acceleration (the model's acceleration box must hold it, at standstill too).
fn true_accel(m: &AccLagModel, m_true: f64, c: &Car, d: f64) -> f64 {
    (c.f - m.drag(c.v.max(0.0)) + m.g * d) / m_true
}

/// `x` inside `box_` up to the true vehicle's own rounding (a few ulps: its force reaches the
/// saturation exactly, the model's box ends there).
fn holds(box_: Interval, x: f64) -> bool {
    let ulps = 1e-14 * (1.0 + x.abs());
    box_.lo - ulps <= x && x <= box_.hi + ulps
}

/// One hold drawn from the class: the vehicle, its disturbance and lead, the commands.
struct Draw {
    m_true: f64,
    tau: f64,
    car: Car,
    /// d(t) over the whole draw.
    d: Box<dyn Fn(f64) -> f64>,
    a_lead: f64,
    /// The commands in flight, oldest first, then the candidate.
    in_flight: Vec<f64>,
    u: f64,
    /// Each hold's length (in flight, then the window's).
    lengths: Vec<f64>,
    /// The commands in flight are a latency's (a Jacobi master's, up to MAX_LATENCY samples,
    /// steps of any length) rather than a dead time's.
    latency: bool,
    /// The observer's estimate and its envelope at the sample.
    d_hat: f64,
    e_bound: f64,
}

fn draw(m: &AccLagModel, period: f64, rng: &mut Rng, latency: bool) -> Draw {
    let (u_lo, u_hi) = m.input_bounds();
    let m_true = match rng.unit() {
        p if p < 0.3 => m.m_min,
        p if p < 0.6 => m.m_max,
        _ => rng.range(m.m_min, m.m_max),
    };
    let tau = match rng.unit() {
        p if p < 0.3 => m.tau_min,
        p if p < 0.6 => m.tau_max,
        _ => rng.range(m.tau_min, m.tau_max),
    };
    // The disturbance: constant at an end, a ramp at the class's rate, or a harmonic at it.
    let d_max = m.d_max;
    let (centre, sign) = (rng.range(-0.9, 0.9) * d_max, rng.unit() < 0.5);
    // Which way d moves, where it ramps: the estimate then sits at the envelope's edge that d
    // leaves through (half the ramps), so the window's growth with dd_max is what holds d.
    let mut ramp = 0.0;
    let d: Box<dyn Fn(f64) -> f64> = match rng.unit() {
        p if p < 0.25 => {
            let end = if sign { d_max } else { -d_max };
            Box::new(move |_| end)
        }
        p if p < 0.6 => {
            let rate = if sign { m.dd_max } else { -m.dd_max };
            ramp = rate.signum();
            Box::new(move |t| (centre + rate * t).clamp(-d_max, d_max))
        }
        _ => {
            let amp = rng.range(0.0, d_max - centre.abs());
            let omega = m.dd_max / amp.max(1e-9);
            let phase = rng.range(0.0, std::f64::consts::TAU);
            Box::new(move |t| centre + amp * (omega * t + phase).sin())
        }
    };
    let (sat_lo, sat_hi) = (-m.c_d * m_true * m.g, m.c_a * m_true * m.g);
    let v = match rng.unit() {
        p if p < 0.2 => 0.0,
        p if p < 0.35 => rng.range(0.0, 0.5),
        _ => rng.range(0.0, 35.0),
    };
    let f = match rng.unit() {
        p if p < 0.15 => sat_lo,
        p if p < 0.3 => sat_hi,
        _ => rng.range(sat_lo, sat_hi),
    };
    let v_l = if rng.unit() < 0.2 {
        0.0
    } else {
        rng.range(0.0, 35.0)
    };
    // A gap with h_lag in [0, 5] m: the set's edge and a little inside (h_lag is z plus a
    // function of the rest).
    let mut car = Car { v, z: 50.0, f, v_l };
    car.z = (car.z - h_lag(m, m_true, &car, d(0.0)) + rng.range(0.0, 5.0)).max(0.0);
    let a_lead = match rng.unit() {
        p if p < 0.4 => -m.a_lead_max,
        p if p < 0.6 => m.a_lead_max,
        _ => rng.range(-m.a_lead_max, m.a_lead_max),
    };
    let command = |rng: &mut Rng| match rng.unit() {
        p if p < 0.3 => u_lo,
        p if p < 0.6 => u_hi,
        _ => rng.range(u_lo, u_hi),
    };
    let delay_steps = match rng.unit() {
        _ if latency => (1 + (rng.unit() * MAX_LATENCY as f64) as usize).min(MAX_LATENCY),
        p if p < 0.3 => 0,
        _ => 1 + (rng.unit() * (0.5 / period).round()) as usize,
    };
    let in_flight: Vec<f64> = (0..delay_steps).map(|_| command(rng)).collect();
    let u = command(rng);
    let longest = period * (1.0 + HOLD_TOLERANCE);
    // Without a dead time a step may be shorter than T_s; with one the controller refuses any
    // step but T_s within HOLD_TOLERANCE (tests/acc_lag.rs), so its shortest is drawn there.
    let lengths = (0..=delay_steps)
        .map(|_| match rng.unit() {
            p if p < 0.6 => longest,
            p if p < 0.8 => period,
            _ if delay_steps == 0 || latency => rng.range(0.5, 1.0) * period,
            _ => period * (1.0 - HOLD_TOLERANCE),
        })
        .collect();
    let lumped = d(0.0) + (m.m - m_true) * accel(m, m_true, &car, d(0.0)) / m.g;
    let e_bound = rng.range(0.0, 40.0);
    Draw {
        m_true,
        tau,
        car,
        d,
        a_lead,
        in_flight,
        u,
        lengths,
        latency,
        d_hat: if ramp != 0.0 && rng.unit() < 0.5 {
            lumped - ramp * e_bound
        } else {
            lumped + rng.range(-e_bound, e_bound)
        },
        e_bound,
    }
}

/// What the draws found: holds checked, violations, the smallest slack of each bound.
#[derive(Debug, Default)]
struct Report {
    holds: usize,
    with_dead_time: usize,
    violations: Vec<String>,
    min_window_slack: f64,
    /// Windows whose forecast of d' is narrower than the class's (harmonic draws).
    narrowed: usize,
}

/// Sub-steps per hold of the true vehicle (exact lag, Euler for v and z).
const SUBSTEPS: usize = 400;

/// Gives controller `$c` the history of a sample at t = 1 s of state `$x` (100 samples taken),
/// the last commands those in flight of draw `$dr` (a macro: the controller's type depends on
/// its disturbance class).
macro_rules! with_history {
    ($c:expr, $period:expr, $x:expr, $v_l:expr, $dr:expr) => {{
        let mut snap = $c.snapshot();
        let (count, delay) = (100, $dr.in_flight.len());
        snap.last = Some((1.0 - $period, *$x, $v_l, $dr.u));
        snap.count = count;
        snap.trust.exo_since = 0.0;
        for (i, &u) in $dr.in_flight.iter().enumerate() {
            snap.commands[(count - delay + i) % snap.commands.len()] = u;
        }
        $c.restore(&snap).expect("a valid history");
    }};
}

/// The controllers of one tuning, one per period and dead time (built once each).
#[derive(Default)]
struct Controllers(HashMap<(u64, usize, bool), AccLagController>);

impl Controllers {
    /// The certificate the controller of `p` at `period` builds at a sample (t = 1 s, 100
    /// samples in) of state `x`, with the draw's commands in flight, estimate and envelope.
    fn certificate<'a>(
        &'a mut self,
        p: &AccLagControllerParams,
        period: f64,
        dr: &Draw,
        x: &AccLagState,
        v_l: f64,
    ) -> HoldCertificate<'a, PowertrainModel, 4> {
        let delay = dr.in_flight.len();
        let c = self
            .0
            .entry((period.to_bits(), delay, dr.latency))
            .or_insert_with(|| {
                let q = if dr.latency {
                    AccLagControllerParams {
                        t_s: period,
                        latency_steps: delay as f64,
                        ..*p
                    }
                } else {
                    AccLagControllerParams {
                        t_s: period,
                        input_delay: delay as f64 * period,
                        ..*p
                    }
                };
                AccLagSetup::build(&q).unwrap_or_else(|e| panic!("{q:?}: {e}"))
            });
        let DobsccController::BoundedRate(c) = c else {
            panic!("the bounded-rate class");
        };
        with_history!(c, period, x, v_l, dr);
        let c: &'a _ = c;
        let estimate = Interval::around(dr.d_hat, dr.e_bound);
        c.hold_certificate(
            &c.model,
            (1.0, x, &v_l),
            c.model.h_lower_given(x, &v_l, estimate),
            0.0,
            &Estimate::bounded(dr.d_hat, dr.e_bound),
            None,
        )
    }
}

fn check(
    p: &AccLagControllerParams,
    period: f64,
    count: usize,
    seed: u64,
    latency: bool,
) -> Report {
    let (m, beta_c) = (&p.lag_model(), p.beta_c);
    let mut controllers = Controllers::default();
    let mut rng = Rng::new(seed);
    let mut report = Report {
        min_window_slack: f64::INFINITY,
        ..Default::default()
    };
    let hold = period * (1.0 + HOLD_TOLERANCE);
    let class = Interval::new(-m.d_max, m.d_max);
    for i in 0..count {
        let dr = draw(m, period, &mut rng, latency);
        let car = dr.car;
        let x = vector![0.0, car.v, car.z, car.f];
        let estimate = Interval::around(dr.d_hat, dr.e_bound);
        let pre = hold * dr.in_flight.len() as f64;
        // The chain over the commands in flight, hold by hold, as the proof has it: from the
        // sample's box, each hold under its command with |d - d_hat| <= e_bound + dd_max t.
        let d_pre = Interval::around(dr.d_hat, dr.e_bound + m.dd_max * pre).clip(class);
        let mut chain = Vec::new();
        let (mut region, mut h_bound) = (
            m.region_given(&x, &car.v_l, estimate),
            m.h_lower_given(&x, &car.v_l, estimate),
        );
        for &u in &dr.in_flight {
            let seg = m.hold_segment(&region, hold, Interval::point(u), d_pre);
            chain.push((h_bound, seg));
            h_bound += hold * seg.hdot_min.min(0.0);
            region = seg.reached;
        }
        // The certificate the controller builds at this sample, its commands in flight set.
        let cert = controllers.certificate(p, period, &dr, &x, car.v_l);
        let psi = cert.psi(dr.u);
        let PowertrainRegion::Lag(window_start) = cert.window_start else {
            panic!("the lag model's certificate");
        };
        let window_seg = m.hold_segment(&window_start, hold, Interval::point(dr.u), cert.d_window);
        if !(psi.is_finite() && cert.h_start.is_finite() && window_seg.hdot_min.is_finite()) {
            continue;
        }
        verify(
            (m, beta_c, period, i),
            &dr,
            &chain,
            (cert.h_start, window_start, window_seg, psi),
            &mut report,
        );
        report.holds += 1;
        if !dr.in_flight.is_empty() {
            report.with_dead_time += 1;
        }
    }
    report
}

/// The ACC's harmonic class with the mass known: the hold bound takes d' from the observer's
/// forecast. The true disturbance is a bias within 100 kg plus a 1 Hz harmonic within 200 kg
/// (of any amplitude and phase); the estimate lies within a fresh envelope of random block
/// radii around it, on the envelope's boundary in half the draws (the forecast's error is then
/// the largest the envelope allows). The controller forms the estimate and its forecast itself
/// (`Controller::estimate`); the chain over the commands in flight takes each hold's d' from
/// the same forecast, as the controller's does. With a dead time the steps are T_s (the
/// controller refuses others).
fn check_harmonic(p: &AccLagControllerParams, period: f64, count: usize, seed: u64) -> Report {
    let (m, beta_c, omega) = (&p.lag_model(), p.beta_c, p.omega);
    let exo = Exosystem::bias_harmonic(omega);
    let mut controllers: HashMap<usize, AccLagController> = HashMap::new();
    let mut rng = Rng::new(seed);
    let mut report = Report {
        min_window_slack: f64::INFINITY,
        ..Default::default()
    };
    let hold = period * (1.0 + HOLD_TOLERANCE);
    let class = Interval::new(-m.d_max, m.d_max);
    for i in 0..count {
        let base = draw(m, period, &mut rng, false);
        let delay = base.in_flight.len();
        let lengths = if delay == 0 {
            base.lengths.clone()
        } else {
            (0..=delay)
                .map(|_| if rng.unit() < 0.5 { hold } else { period })
                .collect()
        };
        // The true exosystem state, then the estimate within the envelope's radii of it.
        let bias = rng.range(-p.d_bias_max, p.d_bias_max);
        let amp = if rng.unit() < 0.4 {
            p.d_max
        } else {
            rng.range(0.0, p.d_max)
        };
        let phase = rng.range(0.0, std::f64::consts::TAU);
        let xi = vector![bias, amp * phase.cos(), -omega * amp * phase.sin()];
        let radii = [rng.range(0.0, 20.0), rng.range(0.0, 60.0)];
        let on_boundary = rng.unit() < 0.5;
        let share = |rng: &mut Rng| if on_boundary { 1.0 } else { rng.unit() };
        // The error all in d' (its largest) in a third of the draws.
        let dir = match rng.unit() {
            p if p < 0.33 => {
                std::f64::consts::FRAC_PI_2 * if rng.unit() < 0.5 { -1.0 } else { 1.0 }
            }
            _ => rng.range(0.0, std::f64::consts::TAU),
        };
        let harm = radii[1] * share(&mut rng);
        let e = vector![
            radii[0] * share(&mut rng) * if rng.unit() < 0.5 { -1.0 } else { 1.0 },
            harm * dir.cos(),
            omega * harm * dir.sin()
        ];
        let xi_hat = xi - e;
        let envelope = ErrorEnvelope::<3>::new([radii[0], radii[1], 0.0, 0.0]);
        let d = move |t: f64| xi[0] + xi[1] * (omega * t).cos() + xi[2] / omega * (omega * t).sin();
        let mut car = base.car;
        car.z = (car.z - h_lag(m, base.m_true, &car, d(0.0)) + rng.range(0.0, 5.0)).max(0.0);
        let d_hat = xi_hat[0] + xi_hat[1];
        let dr = Draw {
            car,
            d: Box::new(d),
            lengths,
            d_hat,
            e_bound: envelope.bound(&exo),
            ..base
        };
        let x = vector![0.0, car.v, car.z, car.f];
        let c = controllers.entry(delay).or_insert_with(|| {
            let q = AccLagControllerParams {
                t_s: period,
                input_delay: delay as f64 * period,
                ..*p
            };
            AccLagSetup::build(&q).unwrap_or_else(|e| panic!("{q:?}: {e}"))
        });
        let DobsccController::BiasHarmonic(c) = c else {
            panic!("the bias plus harmonic class");
        };
        with_history!(c, period, &x, car.v_l, dr);
        let c: &_ = c;
        let estimate = c.estimate(d_hat, &xi_hat, &envelope);
        let forecast = estimate.rate.expect("a known mass takes the forecast");
        let mut holds = forecast.holds();
        let around = Interval::around(d_hat, dr.e_bound);
        let cert = c.hold_certificate(
            &c.model,
            (1.0, &x, &car.v_l),
            c.model.h_lower_given(&x, &car.v_l, around),
            0.0,
            &estimate,
            None,
        );
        // The chain over the commands in flight, each hold with its forecast of d'.
        let pre = hold * delay as f64;
        let d_pre = Interval::around(d_hat, dr.e_bound + m.dd_max * pre).clip(class);
        let mut chain = Vec::new();
        let (mut region, mut h_bound) = (
            m.region_given(&x, &car.v_l, around),
            m.h_lower_given(&x, &car.v_l, around),
        );
        for (j, &u) in dr.in_flight.iter().enumerate() {
            let rate = holds.next_hold(hold, period * HOLD_TOLERANCE * j as f64);
            let seg = m.hold_segment_given(&region, hold, Interval::point(u), d_pre, rate);
            chain.push((h_bound, seg));
            h_bound += hold * seg.hdot_min.min(0.0);
            region = seg.reached;
        }
        let psi = cert.psi(dr.u);
        let PowertrainRegion::Lag(window_start) = cert.window_start else {
            panic!("the lag model's certificate");
        };
        let window_seg = m.hold_segment_given(
            &window_start,
            hold,
            Interval::point(dr.u),
            cert.d_window,
            cert.d_rate,
        );
        if !(psi.is_finite() && cert.h_start.is_finite() && window_seg.hdot_min.is_finite()) {
            continue;
        }
        // The forecast narrows the class's rate (it is used, not only carried).
        if cert.d_rate.width() < 2.0 * m.dd_max {
            report.narrowed += 1;
        }
        verify(
            (m, beta_c, period, i),
            &dr,
            &chain,
            (cert.h_start, window_start, window_seg, psi),
            &mut report,
        );
        report.holds += 1;
        if delay > 0 {
            report.with_dead_time += 1;
        }
    }
    report
}

/// Integrates the true vehicle of `dr` over its commands in flight and the window and checks,
/// at every sub-step, the chain's bounds and boxes, the controller's `h_start` over the commands
/// in flight, and over the window the window's bound and what `h' + beta_c h >= psi` integrates
/// to.
fn verify(
    (m, beta_c, period, i): (&AccLagModel, f64, f64, usize),
    dr: &Draw,
    chain: &[(f64, HoldSegment<AccLagRegion>)],
    (h_start, window_start, window_seg, psi): (f64, AccLagRegion, HoldSegment<AccLagRegion>, f64),
    report: &mut Report,
) {
    let fail = |what: String| format!("{i} (T {period}): {what} | {car:?}", car = dr.car);
    let (mut car, mut t) = (dr.car, 0.0);
    // Over the commands in flight, then over the window.
    for (j, &len) in dr.lengths.iter().enumerate() {
        let u = dr.in_flight.get(j).copied().unwrap_or(dr.u);
        let (h0, seg) = chain.get(j).copied().unwrap_or((h_start, window_seg));
        let sub = len / SUBSTEPS as f64;
        let mut previous = None;
        for k in 0..=SUBSTEPS {
            let s = k as f64 * sub;
            let d = (dr.d)(t + s);
            let h = h_lag(m, dr.m_true, &car, d);
            let tol = 1e-3 * (1.0 + h.abs());
            let floor = h0 + s * seg.hdot_min.min(0.0);
            let r = &seg.reached;
            let a = true_accel(m, dr.m_true, &car, d);
            if !(holds(r.v, car.v) && holds(r.force, car.f) && holds(r.accel, a)) {
                report.violations.push(fail(format!(
                    "hold {j} at {s}: v {} F {} a {a} outside {r:?}",
                    car.v, car.f
                )));
            }
            if h < floor - tol {
                report.violations.push(fail(format!(
                    "hold {j} at {s}: h_lag {h} below its bound {floor}"
                )));
            }
            // The controller's h_cert bounds the set up to the window's start.
            if j < dr.in_flight.len() && h < h_start - tol {
                report.violations.push(fail(format!(
                    "hold {j} at {s}: h_lag {h} below the controller's h_cert {}",
                    h_start
                )));
            }
            // The controller's own bound over the commands in flight: the state where the
            // window starts lies in the region it starts from.
            let r = &window_start;
            if j == dr.in_flight.len()
                && k == 0
                && !(holds(r.v, car.v) && holds(r.force, car.f) && holds(r.accel, a))
            {
                report.violations.push(fail(format!(
                    "window start: v {} F {} a {a} outside the controller's {r:?}",
                    car.v, car.f
                )));
            }
            if j == dr.in_flight.len() {
                let decay = (-beta_c * s).exp();
                let integrated = h0 * decay + psi / beta_c * (1.0 - decay);
                if h < integrated - tol {
                    report.violations.push(fail(format!(
                        "window at {s}: h_lag {h} below h' + beta_c h >= psi = {psi}'s {integrated}"
                    )));
                }
                // h' + beta_c h - psi by the difference quotient over the sub-step.
                if let Some(h_prev) = previous {
                    let slack = (h - h_prev) / sub + beta_c * h_prev - psi;
                    report.min_window_slack = report.min_window_slack.min(slack);
                    if slack < -1e-2 - 1e-3 * psi.abs() {
                        report.violations.push(fail(format!(
                            "window at {s}: h_lag' + beta_c h_lag - psi = {slack}"
                        )));
                    }
                }
                previous = Some(h);
            }
            if k < SUBSTEPS {
                advance(m, dr, &mut car, u, d, sub);
            }
        }
        t += len;
    }
}

/// One step of `dt` of the true vehicle (the lag exactly) and the lead.
fn advance(m: &AccLagModel, dr: &Draw, c: &mut Car, u: f64, d: f64, dt: f64) {
    let sat = u.clamp(-m.c_d * dr.m_true * m.g, m.c_a * dr.m_true * m.g);
    let a = accel(m, dr.m_true, c, d);
    let a_lead = if c.v_l <= 0.0 {
        dr.a_lead.max(0.0)
    } else {
        dr.a_lead
    };
    let target = sat - dr.tau * m.f2_lag * c.v * c.v;
    c.z += (c.v_l - c.v) * dt;
    c.v = (c.v + a * dt).max(0.0);
    c.f += (target - c.f) * (-(-dt / dr.tau).exp_m1());
    c.v_l = (c.v_l + a_lead * dt).max(0.0);
}

fn models() -> Vec<(&'static str, AccLagControllerParams)> {
    let default = AccLagControllerParams::default();
    let known_mass = AccLagControllerParams {
        m: 1650.0,
        m_min: 1650.0,
        m_max: 1650.0,
        ..Default::default()
    };
    let known_lag = AccLagControllerParams {
        tau_min: 0.3,
        tau_max: 0.3,
        beta_c: 1.0,
        ..Default::default()
    };
    let lag_drag = AccLagControllerParams {
        f2_lag: 3.0,
        m: 1900.0,
        beta_c: 15.0,
        ..Default::default()
    };
    vec![
        ("default", default),
        ("known mass", known_mass),
        ("known lag", known_lag),
        ("lag drag", lag_drag),
    ]
}

#[test]
fn the_powertrain_certificate_is_below_every_sampled_hold_with_its_commands_in_flight() {
    for (k, (name, p)) in models().into_iter().enumerate() {
        for (j, period) in [0.01, 0.05, 0.1].into_iter().enumerate() {
            let r = check(&p, period, 600, 100 + 10 * k as u64 + j as u64, false);
            let what = format!("{name}, T_s {period}");
            assert!(r.holds > 500, "{what}: {} holds", r.holds);
            assert!(r.with_dead_time > 300, "{what}: {r:?}");
            assert!(
                r.violations.is_empty(),
                "{what}: {} violations, first: {:?}",
                r.violations.len(),
                &r.violations[..r.violations.len().min(5)]
            );
            // The sampled worst cases come close to the bound: a certificate over part of the
            // holds, or one loose by far, would show here.
            println!(
                "{what}: {} holds, min window slack {}",
                r.holds, r.min_window_slack
            );
            assert!(r.min_window_slack < 0.5, "{what}: loose, {r:?}");
        }
    }
}

/// The same with the commands in flight a latency's (1 to MAX_LATENCY samples, no dead time):
/// steps of any length up to T_s (1 + 1e-6), so the bound over them takes the lag's reach from
/// 0 (more than two of them are bounded together, `decided_holds`).
#[test]
fn the_powertrain_certificate_is_below_every_sampled_hold_with_a_latency() {
    for (k, (name, p)) in models().into_iter().enumerate() {
        for (j, period) in [0.01, 0.1].into_iter().enumerate() {
            let r = check(&p, period, 400, 700 + 10 * k as u64 + j as u64, true);
            let what = format!("{name}, T_s {period}, latency");
            assert!(
                r.holds > 300 && r.with_dead_time == r.holds,
                "{what}: {r:?}"
            );
            assert!(
                r.violations.is_empty(),
                "{what}: {} violations, first: {:?}",
                r.violations.len(),
                &r.violations[..r.violations.len().min(5)]
            );
        }
    }
}

#[test]
fn under_the_harmonic_class_with_a_known_mass_the_forecast_certificate_is_below_every_sampled_hold()
{
    let known = common::acc_class_known_mass();
    let known_lag = AccLagControllerParams {
        tau_min: 0.3,
        tau_max: 0.3,
        ..known
    };
    for (k, (name, p)) in [("lag interval", known), ("known lag", known_lag)]
        .into_iter()
        .enumerate()
    {
        for (j, period) in [0.01, 0.05, 0.1].into_iter().enumerate() {
            let r = check_harmonic(&p, period, 600, 300 + 10 * k as u64 + j as u64);
            let what = format!("harmonic, {name}, T_s {period}");
            assert!(r.holds > 500 && r.with_dead_time > 300, "{what}: {r:?}");
            assert!(
                r.violations.is_empty(),
                "{what}: {} violations, first: {:?}",
                r.violations.len(),
                &r.violations[..r.violations.len().min(5)]
            );
            assert!(
                r.narrowed * 2 > r.holds,
                "{what}: the forecast narrowed {}",
                r.narrowed
            );
            println!(
                "{what}: {} holds, min window slack {}",
                r.holds, r.min_window_slack
            );
            assert!(r.min_window_slack < 0.5, "{what}: loose, {r:?}");
        }
    }
}
