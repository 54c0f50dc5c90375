//! What several test files check or draw alike (each file that needs them has `mod common;`).

#![allow(dead_code)]

use dobscc::model::check::Rng;
use dobscc::plants::acc::SimResult;
use dobscc::plants::acc_lag::{AccLagControllerParams, AccLagModel, AccVehicleLagParams};
use dobscc::sim::PairResult;

/// The true vehicle through a powertrain, integrated by the tests themselves, and its lead.
#[derive(Clone, Copy, Debug)]
pub struct Car {
    pub v: f64,
    pub z: f64,
    pub f: f64,
    pub v_l: f64,
}

/// The true vehicle's physics: `m_true v' = F - F_r(v) + g d`, held at 0 by the brakes while
/// it stands and the forces push it back.
pub fn accel(m: &AccLagModel, m_true: f64, c: &Car, d: f64) -> f64 {
    let a = (c.f - m.drag(c.v.max(0.0)) + m.g * d) / m_true;
    if c.v <= 0.0 && a < 0.0 { 0.0 } else { a }
}

/// Every fallback sample of the run (qp_status != 0; at least one) commands `full_braking`.
pub fn assert_fallbacks_are(r: &PairResult, full_braking: f64) {
    let (status, u) = (controller_column(r, "qp_status"), controller_column(r, "u"));
    let fallbacks: Vec<_> = r
        .rows
        .iter()
        .filter(|row| row.controller[status] != 0.0)
        .collect();
    assert!(
        !fallbacks.is_empty(),
        "the scenario must reach the fallback"
    );
    assert_eq!(fallbacks.len(), r.fallbacks);
    for row in fallbacks {
        assert!(
            (row.controller[u] - full_braking).abs() <= 1e-9 * full_braking.abs(),
            "fallback u {} at t = {}, full braking {full_braking}",
            row.controller[u],
            row.t
        );
    }
}

/// The index of a result column among the plant's and the controller's outputs.
pub fn column(r: &PairResult, name: &str) -> usize {
    r.columns
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name}"))
        - 1
}

/// The index of a controller output among the controller's outputs.
pub fn controller_column(r: &PairResult, name: &str) -> usize {
    column(r, name) - r.plant_min.len()
}

/// Every certified sample's hold keeps the decay its certificate proves, at the plant's
/// sub-steps. The certificate's set (h_lag for the powertrain model, h itself for the ACC) lies
/// below h, starts the hold above h_cert_k, and, where the command's window is the hold itself
/// (no dead time, no latency: `window_is_the_hold`), obeys `h' + beta_c h >= psi_k` over it:
/// so h stays above `f(s) = h_cert_k e^(-beta_c s) + psi_k / beta_c (1 - e^(-beta_c s))`,
/// monotone in s, whose least value on the hold is at an end. With commands in flight the set
/// stays above h_cert_k until the window, so above `h_cert_k e^(-beta_c T)`. Checked: the hold's
/// smallest h (`h_min`) against both ends, and h at its end against f(T) (a psi that claims more
/// than the hold does shows there). The plant's h must be the controller's at every sample (the
/// same barrier). Returns how many holds were checked.
pub fn assert_certified_holds_keep_their_decay(
    what: &str,
    r: &PairResult,
    beta_c: f64,
    window_is_the_hold: bool,
) -> usize {
    let (h_plant, h_min) = (column(r, "h"), column(r, "h_min"));
    let c = |name: &str| controller_column(r, name);
    let (h_ctrl, h_cert, ok, psi, set) = (
        c("ctrl_h"),
        c("h_cert"),
        c("precondition_ok"),
        c("psi"),
        c("certified_set"),
    );
    let mut checked = 0;
    for (row, next) in r.rows.iter().zip(&r.rows[1..]) {
        let (h, hc) = (row.plant[h_plant], row.controller[h_ctrl]);
        assert!(
            (h - hc).abs() <= 1e-6 * (1.0 + h.abs()),
            "{what}: the plant's h {h} is not the controller's {hc} at t = {}",
            row.t
        );
        // Only the holds that certify h itself (the collision barrier's are h_c's).
        if row.controller[ok] != 1.0 || row.controller[set] != 2.0 {
            continue;
        }
        let (cert, dt) = (row.controller[h_cert], next.t - row.t);
        let decay = (-beta_c * dt).exp();
        let (at_end, lowest) = if window_is_the_hold {
            let f_end = cert * decay + row.controller[psi] / beta_c * (1.0 - decay);
            (f_end, cert.min(f_end))
        } else {
            (cert * decay, cert * decay)
        };
        let tol = 1e-9 * (1.0 + cert.abs() + at_end.abs());
        assert!(
            cert >= 0.0 && next.plant[h_min] >= lowest - tol,
            "{what}: the hold from t = {} fell to h {}, below its certificate's {lowest} (h_cert {cert})",
            row.t,
            next.plant[h_min]
        );
        assert!(
            next.plant[h_plant] >= at_end - tol,
            "{what}: the hold from t = {} ended at h {}, below its certificate's {at_end} (h_cert {cert}, psi {})",
            row.t,
            next.plant[h_plant],
            row.controller[psi]
        );
        checked += 1;
    }
    checked
}

/// The observer's envelope holds the disturbance the nominal mass sees, `d~ = d + (m -
/// m_true) v' / g` (v' = 0 while the brakes hold the car), at every certified sample of a run of
/// the powertrain model.
pub fn assert_envelope_bounds_the_lumped_disturbance(
    what: &str,
    ctrl: &AccLagControllerParams,
    veh: &AccVehicleLagParams,
    r: &PairResult,
) {
    let ok = controller_column(r, "precondition_ok");
    let (v, force) = (column(r, "v"), column(r, "F"));
    let n = r.plant_min.len();
    let (d_hat, e_bound) = (column(r, "d_hat") - n, column(r, "e_bound") - n);
    for row in r.rows.iter().filter(|row| row.controller[ok] == 1.0) {
        let speed = row.plant[v];
        let drag = veh.f0 + veh.f1 * speed + veh.f2 * speed * speed;
        let a = (row.plant[force] - drag + veh.g * row.disturbance) / veh.m;
        let a = if speed <= 0.0 && a < 0.0 { 0.0 } else { a };
        let lumped = row.disturbance + (ctrl.m - veh.m) * a / veh.g;
        let e = (lumped - row.controller[d_hat]).abs();
        assert!(
            e <= row.controller[e_bound] * (1.0 + 1e-9) + 1e-9,
            "{what}: at t = {} |d~ - d_hat| = {e} above e_bound {}",
            row.t,
            row.controller[e_bound]
        );
    }
}

/// A run that starts outside h: h is back (h_cert >= 0) at some sample, the run is certified
/// again within `within` seconds of it and at every sample from then on.
pub fn assert_certified_again_once_h_is_back(r: &SimResult, within: f64) {
    let back = r
        .rows
        .iter()
        .position(|row| row.h_cert >= 0.0)
        .expect("h back");
    let again = r.rows[back..]
        .iter()
        .position(|row| row.certified)
        .expect("certified again");
    assert!(r.rows[back + again].t - r.rows[back].t <= within);
    assert!(
        r.rows[back + again..].iter().all(|row| row.certified),
        "certified from then on"
    );
}

/// How far the drawn vehicles reach inside the powertrain model's default class.
pub struct RoadDraw {
    pub tau: (f64, f64),
    pub grade: f64,
    pub gust_amp: f64,
    pub brake_t0: (f64, f64),
    pub brake_decel: (f64, f64),
}

impl RoadDraw {
    /// The lag's range, the steepest grade, the largest gust, when the lead starts braking
    /// and how hard it brakes at most (from 1 m/s^2).
    pub const fn new(
        tau: (f64, f64),
        grade: f64,
        gust_amp: f64,
        brake_t0: (f64, f64),
        brake_max: f64,
    ) -> Self {
        Self {
            tau,
            grade,
            gust_amp,
            brake_t0,
            brake_decel: (1.0, brake_max),
        }
    }
}

/// Up to 7 % grades, 80 kg gusts, a lead braking at up to 9 m/s^2 after the first second:
/// |d| <= 2100 (0.07 + 0.03) + 80 = 290 kg, |d'| <= 2100 0.03 2 pi 35 / 200 + 2 pi 0.05 80 2
/// = 69 + 50 kg/s, inside the default class (300 kg, 100 kg/s) up to 35 m/s.
pub const STEEP_ROADS: RoadDraw = RoadDraw::new((0.21, 0.49), 0.07, 80.0, (1.0, 8.0), 9.0);

/// Up to 6 % grades, 40 kg gusts, a lead braking at up to 10 m/s^2 from t = 0: |d| <= 2100
/// (0.06 + 0.03) + 40 = 229 kg, |d'| <= 2100 0.03 2 pi 32 / 200 + 2 pi 0.05 40 2 = 63 + 25
/// kg/s up to 32 m/s.
pub const HARD_LEADS: RoadDraw = RoadDraw::new((0.2, 0.5), 0.06, 40.0, (0.0, 6.0), 10.0);

/// A vehicle of the powertrain model's class drawn from `rng`: its true lag and mass, grade,
/// rolling hills, gusts and a lead profile within `d`, with the dead time `delay`.
pub fn road_vehicle(rng: &mut Rng, delay: f64, d: &RoadDraw) -> AccVehicleLagParams {
    AccVehicleLagParams {
        tau_act: rng.range(d.tau.0, d.tau.1),
        input_delay: delay,
        m: rng.range(1500.0, 2100.0),
        grade: rng.range(-d.grade, d.grade),
        hill_amp: rng.range(0.0, 0.03),
        hill_len: rng.range(200.0, 600.0),
        gust_amp: rng.range(0.0, d.gust_amp),
        gust_freq_max: 0.05,
        gust_seed: (rng.unit() * 1000.0).floor(),
        lead_profile: [1.0, 2.0, 3.0][(rng.unit() * 3.0) as usize % 3],
        brake_t0: rng.range(d.brake_t0.0, d.brake_t0.1),
        brake_decel: rng.range(d.brake_decel.0, d.brake_decel.1),
        brake_ramp: rng.range(0.2, 2.0),
        lead_accel: rng.range(0.5, 3.0),
        lead_hold: rng.range(0.5, 4.0),
        ..Default::default()
    }
}

/// Molnar, Alan, Kiss, Ames and Orosz's connected truck: both at 15 m/s, `gap` apart, the
/// lead's deceleration ramping to 10 m/s^2 over t = 3-4 s, held to 4.5 s and ramped back by
/// 5.5 s; half a second of dead time; the controller at its default tuning otherwise.
pub fn connected_truck(gap: f64) -> (AccLagControllerParams, AccVehicleLagParams) {
    let ctrl = AccLagControllerParams {
        v_d: 15.0,
        a_lead_max: 10.0,
        input_delay: 0.5,
        ..Default::default()
    };
    let veh = AccVehicleLagParams {
        v0: 15.0,
        v_l0: 15.0,
        z0: gap,
        lead_profile: 3.0,
        brake_t0: 3.0,
        brake_decel: 10.0,
        brake_ramp: 1.0,
        lead_hold: 0.5,
        a_lead_max: 10.0,
        input_delay: 0.5,
        ..Default::default()
    };
    (ctrl, veh)
}

/// The ACC's own disturbance class through a powertrain with the mass known (1650 kg): a bias
/// within 100 kg plus a 1 Hz harmonic within 200 kg, dd_max its largest rate. The hold bound
/// then takes d' from the observer's forecast.
pub fn acc_class_known_mass() -> AccLagControllerParams {
    AccLagControllerParams {
        m: 1650.0,
        m_min: 1650.0,
        m_max: 1650.0,
        disturbance_model: 1.0,
        d_max: 200.0,
        d_bias_max: 100.0,
        dd_max: 200.0 * std::f64::consts::TAU,
        xi_err0_max: 200.0,
        ..Default::default()
    }
}

/// A 1650 kg vehicle of that class from (v0, v_l0) with the starting gap of the seeded sweeps
/// (`extra` beyond it): lag, a grade within the bias, the harmonic's amplitude and phase, the
/// lead's profile drawn.
pub fn acc_class_vehicle(rng: &mut Rng, (v0, v_l0): (f64, f64), extra: f64) -> AccVehicleLagParams {
    AccVehicleLagParams {
        v0,
        v_l0,
        z0: 20.0 + 2.5 * v0 + (v0 * v0 / 15.0 - v_l0 * v_l0 / 18.0).max(0.0) + extra,
        tau_act: rng.range(0.21, 0.49),
        m_min: 1650.0,
        d_max: 300.0,
        grade: rng.range(-0.06, 0.06),
        dist_amp: rng.range(0.0, 200.0),
        dist_phase: rng.range(0.0, std::f64::consts::TAU),
        lead_profile: [1.0, 2.0, 3.0][(rng.unit() * 3.0) as usize % 3],
        brake_t0: rng.range(1.0, 8.0),
        brake_decel: rng.range(1.0, 9.0),
        brake_ramp: rng.range(0.2, 2.0),
        lead_accel: rng.range(0.5, 3.0),
        lead_hold: rng.range(0.5, 4.0),
        ..Default::default()
    }
}
