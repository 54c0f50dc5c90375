//! The certified class of the sampled-data controller: random disturbances b + a cos(omega t + psi)
//! within the declared bounds, random starts with h(x0) > 0, constant or braking leads (up to
//! a_lead_max, to a standstill), latency 0 and 1, any step sequence up to T_s. h is checked at
//! every plant sub-step, not only at the samples.

mod common;
use dobscc::model::ControlAffine;
use dobscc::plants::acc::{AccControllerParams, AccVehicleParams};
use dobscc::plants::acc::{SimResult, simulate, simulate_with_steps};

/// A small deterministic generator (the tests must not depend on a crate's stream).
struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

#[derive(Clone, Copy, Debug)]
struct Scenario {
    ctrl: AccControllerParams,
    veh: AccVehicleParams,
    constant_lead: bool,
}

/// One random in-class scenario for `base` (barrier, a_lead_max) at period `t_s` and `latency`.
fn draw(rng: &mut Rng, base: &AccControllerParams, t_s: f64, latency: f64) -> Scenario {
    let ctrl = AccControllerParams {
        t_s,
        latency_steps: latency,
        ..*base
    };
    let model = ctrl.model();
    let mut veh = AccVehicleParams {
        barrier: ctrl.barrier,
        a_lead_max: ctrl.a_lead_max,
        dist_amp: rng.uniform(-ctrl.d_max, ctrl.d_max),
        dist_phase: rng.uniform(0.0, 2.0 * std::f64::consts::PI),
        dist_bias: if ctrl.exo_bias != 0.0 {
            rng.uniform(-ctrl.d_bias_max, ctrl.d_bias_max)
        } else {
            0.0
        },
        ..AccVehicleParams::default()
    };
    veh.v0 = rng.uniform(0.0, 30.0);
    veh.v_l0 = rng.uniform(0.0, 30.0);
    // A gap with h(x0) > 0.
    let h_at = |z: f64| model.h(&dobscc::nalgebra::vector![0.0, veh.v0, z], &veh.v_l0);
    let z_zero = veh.v0 * 5.0 + 200.0 - h_at(veh.v0 * 5.0 + 200.0);
    veh.z0 = (z_zero + rng.uniform(0.01, 40.0)).max(0.1);
    let lead = rng.uniform(0.0, 1.0);
    let constant_lead = lead < 0.4;
    if !constant_lead {
        // A braking lead to a standstill, or a stop-and-go cycle, within +-a_lead_max.
        veh.lead_profile = if lead < 0.75 { 1.0 } else { 2.0 };
        veh.brake_t0 = rng.uniform(0.0, 6.0);
        veh.brake_decel = rng.uniform(0.5, ctrl.a_lead_max);
        veh.lead_accel = rng.uniform(0.5, ctrl.a_lead_max);
        veh.lead_hold = rng.uniform(0.0, 3.0);
        veh.v_l_min = if veh.lead_profile == 1.0 {
            0.0
        } else {
            rng.uniform(0.0, veh.v_l0)
        };
    }
    Scenario {
        ctrl,
        veh,
        constant_lead,
    }
}

fn check_safe(s: &Scenario, r: &SimResult, what: &str) {
    let sum = &r.summary;
    assert!(sum.min_h >= 0.0, "{what}: min h {} in {s:?}", sum.min_h);
    assert!(
        sum.min_decay_margin >= -1e-12,
        "{what}: h fell below h(t_k) exp(-beta_c (t - t_k)) in a certified hold by {} in {s:?}",
        sum.min_decay_margin
    );
    assert_eq!(
        sum.e_bound_violations, 0,
        "{what}: envelope violated in {s:?}"
    );
    assert!(sum.min_z >= 0.0, "{what}: collision in {s:?}");
    if s.ctrl.barrier != 0.0 {
        assert!(
            sum.min_z_stopped >= s.ctrl.d_standstill - 1e-9,
            "{what}: stopped gap {} below the standstill gap in {s:?}",
            sum.min_z_stopped
        );
    }
}

/// The sweep of the issue for one barrier configuration; returns (certified, eligible) counts
/// of the runs outside the "constant lead, h(x0) >= 2 m, T_s <= 0.05 s" group.
fn sweep(base: AccControllerParams, runs_per_cell: usize, seed: u64) -> (usize, usize) {
    let mut rng = Rng(seed);
    let (mut rest_cert, mut rest) = (0, 0);
    for t_s in [0.001, 0.01, 0.05, 0.1] {
        let t_end = if t_s < 0.005 { 6.0 } else { 12.0 };
        for latency in [0.0, 1.0] {
            for _ in 0..runs_per_cell {
                let s = draw(&mut rng, &base, t_s, latency);
                let r = simulate(&s.ctrl, &s.veh, t_end).expect("in-class run");
                check_safe(&s, &r, &format!("T_s = {t_s}, latency {latency}"));
                let h0 = r.summary.h0;
                if s.constant_lead && h0 >= 2.0 && t_s <= 0.05 {
                    assert!(
                        r.summary.certified && r.summary.qp_infeasible_steps == 0,
                        "not certified from the first sample: {s:?}, {:?}",
                        r.summary
                    );
                } else {
                    rest += 1;
                    rest_cert += r.summary.certified as usize;
                }
            }
        }
    }
    (rest_cert, rest)
}

/// Runs per (T_s, latency) cell: 25, or DOBSCC_SWEEP_RUNS for a longer search.
fn runs() -> usize {
    std::env::var("DOBSCC_SWEEP_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(25)
}

#[test]
fn in_class_sweep_braking_distance_barrier() {
    let (cert, n) = sweep(AccControllerParams::default(), runs(), 1);
    println!("barrier 1: {cert} of {n} other runs certified from the first sample");
}

#[test]
fn in_class_sweep_paper_barrier_with_a_lead_braking_up_to_3() {
    let (cert, n) = sweep(AccControllerParams::paper(), runs(), 2);
    println!("barrier 0: {cert} of {n} other runs certified from the first sample");
}

#[test]
fn paper_scenario_at_the_defaults_is_certified_without_fallback() {
    for t_s in [0.01, 0.05, 0.1] {
        let ctrl = AccControllerParams {
            t_s,
            ..Default::default()
        };
        let r = simulate(&ctrl, &AccVehicleParams::default(), 20.0).unwrap();
        assert!(r.summary.certified, "T_s = {t_s}");
        assert_eq!(r.summary.qp_infeasible_steps, 0, "T_s = {t_s}");
        assert!(r.summary.min_h >= 0.0);
        // The steady gap behind the 14 m/s lead: above the barrier's zero (28.5 m), not far.
        assert!(
            (31.0..35.0).contains(&r.summary.final_z),
            "T_s = {t_s}: final gap {}",
            r.summary.final_z
        );
    }
}

#[test]
fn emergency_stop_from_30_at_9_keeps_the_standstill_gap() {
    let ctrl = AccControllerParams {
        v_d: 35.0,
        ..Default::default()
    };
    let veh = AccVehicleParams::emergency_stop();
    let r = simulate(&ctrl, &veh, 25.0).unwrap();
    let s = &r.summary;
    assert!(s.min_h >= 0.0, "min h {}", s.min_h);
    assert!(s.min_z >= 2.0, "gap {}", s.min_z);
    assert!(
        s.final_z < 3.0,
        "stops close to d_standstill: {}",
        s.final_z
    );
    assert!(s.final_v < 0.2, "follower stopped: {}", s.final_v);
    assert_eq!(s.qp_infeasible_steps, 0);
    assert_eq!(s.e_bound_violations, 0);
}

#[test]
fn stop_and_go_through_standstill_keeps_the_envelope() {
    // The lead stops for 20 s and restarts, twice: the follower creeps to (near) standstill,
    // where the observer only predicts, and the envelope still bounds the error after restarts.
    let ctrl = AccControllerParams::default();
    let veh = AccVehicleParams {
        lead_profile: 2.0,
        brake_t0: 3.0,
        brake_decel: 6.0,
        lead_accel: 2.0,
        lead_hold: 20.0,
        dist_bias: 60.0,
        ..Default::default()
    };
    let r = simulate(&ctrl, &veh, 100.0).unwrap();
    let s = &r.summary;
    let near_stop = r
        .rows
        .iter()
        .filter(|row| row.v < dobscc::plants::acc::STANDSTILL_SPEED)
        .count();
    assert!(
        near_stop > 100,
        "the follower stands still ({near_stop} samples)"
    );
    assert!(s.min_h >= 0.0 && s.min_z >= 2.0, "{s:?}");
    assert_eq!(s.e_bound_violations, 0);
    assert_eq!(s.qp_infeasible_steps, 0);
    let last = r.rows.last().unwrap();
    assert!(last.v > 5.0, "the follower restarts");
}

#[test]
fn constant_road_grade_is_in_the_class() {
    for t_s in [0.001, 0.01] {
        let ctrl = AccControllerParams {
            t_s,
            ..Default::default()
        };
        let veh = AccVehicleParams {
            dist_amp: 0.0,
            dist_bias: 100.0,
            ..Default::default()
        };
        let r = simulate(&ctrl, &veh, 20.0).unwrap();
        assert!(r.summary.min_h >= 0.0);
        assert_eq!(r.summary.e_bound_violations, 0, "T_s = {t_s}");
        assert!(r.summary.certified);
    }
}

#[test]
fn envelope_holds_under_mixed_steps() {
    let ctrl = AccControllerParams {
        t_s: 0.1,
        ..Default::default()
    };
    let veh = AccVehicleParams {
        dist_bias: -70.0,
        ..Default::default()
    };
    let seq = [0.03, 0.03, 0.03, 0.1, 0.1, 0.03];
    let r = simulate_with_steps(&ctrl, &veh, 20.0, |k| seq.get(k).copied().unwrap_or(0.1)).unwrap();
    assert_eq!(r.summary.e_bound_violations, 0);
    assert!(r.summary.min_h >= 0.0);
    let mut rng = Rng(9);
    let r = simulate_with_steps(&ctrl, &veh, 20.0, |_| rng.uniform(0.03, 0.1)).unwrap();
    assert_eq!(r.summary.e_bound_violations, 0);
    assert!(r.summary.min_h >= 0.0 && r.summary.certified);
    for row in &r.rows {
        assert!(
            (row.dtheta - row.d_hat).abs() <= row.e_bound,
            "t = {}",
            row.t
        );
    }
}

#[test]
fn recovery_from_outside_the_safe_set() {
    // A cut-in leaves h(x0) = -42 m (20 m/s behind a 14 m/s lead, 10 m ahead): the proper
    // response, not full braking: the closing stopped with the margin on the constant
    // deceleration that stops it at d_standstill, h restored, certified again within 5 s of
    // its return and from then on.
    let veh = AccVehicleParams {
        z0: 10.0,
        ..Default::default()
    };
    let ctrl = AccControllerParams::default();
    let r = simulate(&ctrl, &veh, 40.0).unwrap();
    let s = &r.summary;
    assert!(s.h0 < 0.0 && !s.certified);
    let t = s.t_recovered.expect("recovers");
    assert!(t < 30.0, "recovery time {t}");
    assert!(r.rows.iter().all(|row| row.u.is_finite()));
    assert_eq!(s.qp_infeasible_steps, 0, "no fallback");
    assert!(s.min_z > ctrl.d_standstill * 0.9, "gap {}", s.min_z);
    let model = ctrl.model();
    let need = 6.0 * 6.0 / (2.0 * (10.0 - ctrl.d_standstill));
    let decel0 = -(r.rows[0].u_bar - model.drag(r.rows[0].v)) / ctrl.m;
    assert!(
        decel0 >= need && decel0 <= 1.5 * need,
        "first deceleration {decel0} m/s2 for a need of {need}"
    );
    common::assert_certified_again_once_h_is_back(&r, 5.0);
}

#[test]
fn unobservable_sampling_is_refused_naming_observability() {
    let omega = 2.0 * std::f64::consts::PI;
    for t_s in [
        0.5,
        std::f64::consts::PI / omega * 1.008,
        std::f64::consts::PI / omega * 0.992,
    ] {
        let err = AccControllerParams {
            t_s,
            ..Default::default()
        }
        .build()
        .err()
        .unwrap_or_else(|| panic!("T_s = {t_s} accepted"))
        .to_string();
        assert!(err.contains("observable"), "{err}");
    }
}

#[test]
fn configurations_without_braking_authority_are_refused() {
    let e = AccControllerParams {
        d_max: 1600.0,
        dd_max: 1600.0 * 2.0 * std::f64::consts::PI,
        ..Default::default()
    }
    .build()
    .unwrap_err()
    .to_string();
    assert!(e.contains("cannot dominate"), "{e}");
    let e = AccControllerParams {
        a_lead_max: 9.0,
        ..AccControllerParams::paper()
    }
    .build()
    .unwrap_err()
    .to_string();
    assert!(e.contains("cannot dominate"), "{e}");
}

#[test]
fn a_disturbance_outside_the_class_is_detected_online() {
    // In class: certified. Another frequency, a larger amplitude, a heavier car: the innovation
    // leaves its certified envelope and the run is no longer reported as certified.
    let ctrl = AccControllerParams::default();
    let base = AccVehicleParams::default();
    assert!(simulate(&ctrl, &base, 10.0).unwrap().summary.certified);
    for veh in [
        AccVehicleParams {
            dist_freq: 2.0,
            ..base
        },
        AccVehicleParams {
            dist_amp: 400.0,
            ..base
        },
        AccVehicleParams { m: 1800.0, ..base },
    ] {
        let r = simulate(&ctrl, &veh, 10.0).unwrap();
        assert!(!r.summary.certified, "{veh:?}");
        assert!(
            r.summary.e_bound_violations > 0,
            "the envelope was indeed violated"
        );
    }
}
