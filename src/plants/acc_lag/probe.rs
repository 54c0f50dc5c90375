//! Whether the class can be certified at T_s, decided when the controller is built: the
//! manoeuvre every emergency stop of the class ends in. The follower approaches a stopped lead
//! and comes to rest behind it, through the slowest lag of the class, on the controller's own
//! equations with the nominal mass, with no disturbance and with the largest constant one of
//! the class pushing it on. This is the part of the class that a long period, a long dead time
//! or a fast barrier rate loses first: a hold of T_s, or the commands still in flight, let the
//! powertrain build up traction that the brakes must then take back through the lag. A
//! configuration under which an approach loses its certificate is refused, naming the
//! parameter whose change certifies it (beta_c, the mass interval, the dead time, else T_s).

use nalgebra::{Vector3, vector};

use super::params::{AccLag, AccLagControllerParams};
use crate::contract::DobsccController;
use crate::params::Refusal;
use crate::qp::QpStatus;
use crate::setup::SampledController;
use crate::sim::rk4_step;
use crate::tuning::DisturbanceModel;

/// The approaches: initial speed (m/s) and longest length (s).
const APPROACHES: [(f64, f64); 2] = [(25.0, 35.0), (5.0, 20.0)];
/// Largest integration sub-step of the probe's vehicle (s).
const SUBSTEP: f64 = 1e-3;
/// An approach ends once the follower has stood this long (s): creeping on towards the lead,
/// where a long hold loses the certificate, starts as soon as it stops.
const AT_REST: f64 = 5.0;
/// Samples an approach runs at most: all of it down to T_s = 10 ms, its first 4,000 samples
/// at shorter periods (building a controller stays well under a second).
const MAX_SAMPLES: usize = 4000;

/// One approach: initial speed (m/s), constant disturbance (kg) and longest length (s).
#[derive(Clone, Copy, PartialEq)]
struct Approach {
    v0: f64,
    d: f64,
    t_end: f64,
}

/// Where an approach lost its certificate: time, speed and gap.
struct Lost {
    approach: Approach,
    t: f64,
    v: f64,
    z: f64,
}

/// The approaches of `p`, the pushing disturbance first.
fn approaches(p: &AccLagControllerParams) -> impl Iterator<Item = Approach> {
    let pushing = match p.disturbance() {
        DisturbanceModel::BoundedRate => p.d_max,
        other => other.bias_max(),
    };
    [pushing, 0.0].into_iter().flat_map(|d| {
        APPROACHES
            .into_iter()
            .map(move |(v0, t_end)| Approach { v0, d, t_end })
    })
}

/// One approach from `v0` to a lead standing far enough ahead to start inside the certified
/// set; `None` when every sample is certified.
fn approach(
    p: &AccLagControllerParams,
    mut c: DobsccController<AccLag, 4>,
    a: Approach,
) -> Option<Lost> {
    let Approach { v0, d, t_end } = a;
    let (m, tau) = (p.m, p.tau_max);
    let (u_lo, u_hi) = (-p.c_d * m * p.g, p.c_a * m * p.g);
    // The resistance net of the disturbance's force g d.
    let drag = |v: f64| p.f0 + p.f1 * v + p.f2 * v * v - p.g * d;
    let delay = p.delay_steps().unwrap_or(0);
    let (mut v, mut z) = (v0, p.d_standstill + 2.0 * p.t_h * v0 + v0 * v0 / 4.0 + 10.0);
    // At rest before the first sample: the powertrain delivers the force that holds v0.
    let mut f = drag(v0);
    let mut commands = std::collections::VecDeque::from(vec![f; delay]);
    let samples = ((t_end / p.t_s).ceil() as usize).min(MAX_SAMPLES);
    let n = (p.t_s / SUBSTEP).ceil().max(1.0) as usize;
    let hs = p.t_s / n as f64;
    let mut rest = 0.0;
    for k in 0..samples {
        if rest >= AT_REST {
            break;
        }
        let t = k as f64 * p.t_s;
        let out = match c.step(t, &[v, z, 0.0, f]) {
            Ok(out) if out.certified && out.qp_status == QpStatus::Solved => out,
            _ => {
                return Some(Lost {
                    approach: a,
                    t,
                    v,
                    z,
                });
            }
        };
        commands.push_back(out.u);
        let target = commands.pop_front().unwrap_or(out.u).clamp(u_lo, u_hi);
        if tau == 0.0 {
            f = target;
        }
        // (v, z, F) under the held target; the brakes hold a stopped car.
        let rhs = |_t: f64, x: &Vector3<f64>| {
            let (v, f) = (x[0].max(0.0), x[2]);
            let mut a = (f - drag(v)) / m;
            if v <= 0.0 && a < 0.0 {
                a = 0.0;
            }
            let df = if tau > 0.0 {
                (target - f) / tau - p.f2_lag * v * v
            } else {
                0.0
            };
            vector![a, -v, df]
        };
        for _ in 0..n {
            let x = rk4_step(rhs, 0.0, &vector![v, z, f], hs);
            (v, z, f) = (x[0].max(0.0), x[1], x[2]);
        }
        rest = if v == 0.0 { rest + p.t_s } else { 0.0 };
    }
    None
}

/// The period check of [`AccLag`]: `Err` names what to change when an approach to a stopped
/// lead loses its certificate. The approaches are run again with a slower barrier rate, a
/// known mass and no dead time, in that order, to find which change certifies them.
pub fn period_check(
    p: &AccLagControllerParams,
    c: &DobsccController<AccLag, 4>,
) -> Result<(), Refusal> {
    let Some(lost) = approaches(p).find_map(|a| approach(p, c.clone(), a)) else {
        return Ok(());
    };
    let a = lost.approach;
    // The approach that lost the certificate first, then the others.
    let certifies = |q: &AccLagControllerParams| {
        DobsccController::<AccLag, 4>::new(q).is_ok_and(|c| {
            approach(q, c.clone(), a).is_none()
                && approaches(q)
                    .filter(|b| *b != a)
                    .all(|b| approach(q, c.clone(), b).is_none())
        })
    };
    let what = format!(
        "approaching a stopped lead from {} m/s through the slowest lag tau_max = {} s (mass {} kg, disturbance {} kg), the controller's own model loses its certificate at t = {:.2} s (v = {:.2} m/s, gap {:.2} m)",
        a.v0, p.tau_max, p.m, a.d, lost.t, lost.v, lost.z
    );
    let context = format!(
        "at T_s = {} s with input_delay = {} s",
        p.t_s, p.input_delay
    );
    for factor in [0.5, 0.2] {
        let slower = AccLagControllerParams {
            beta_c: p.beta_c * factor,
            ..*p
        };
        if certifies(&slower) {
            return Err(Refusal::new(
                "beta_c",
                format!(
                    "beta_c = {} 1/s lets h fall faster than the powertrain can answer {context}: {what}; it is certified with beta_c = {}: lower beta_c",
                    p.beta_c, slower.beta_c
                ),
            ));
        }
    }
    let known_mass = AccLagControllerParams {
        m_min: p.m,
        m_max: p.m,
        ..*p
    };
    if p.m_min < p.m_max && certifies(&known_mass) {
        return Err(Refusal::new(
            "m_min",
            format!(
                "m_min = {} kg, m_max = {} kg: the mass interval cannot be certified {context}: {what}; it is with a known mass: narrow [m_min, m_max]",
                p.m_min, p.m_max
            ),
        ));
    }
    let no_delay = AccLagControllerParams {
        input_delay: 0.0,
        ..*p
    };
    if p.input_delay > 0.0 && certifies(&no_delay) {
        return Err(Refusal::new(
            "input_delay",
            format!(
                "input_delay = {} s cannot be certified at T_s = {} s: {what}; it is without the dead time: shorten input_delay or lower beta_c",
                p.input_delay, p.t_s
            ),
        ));
    }
    Err(Refusal::new(
        "T_s",
        format!(
            "T_s = {} s: the class cannot be certified at this period: {what}: shorten T_s",
            p.t_s
        ),
    ))
}
