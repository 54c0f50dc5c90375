//! The boundary of the certified class of the ACC: starts with h(x0) at or barely above 0 at
//! standstill and at creeping speeds, steps of any length in (0, T_s] mixed into runs, latency 0
//! and 1, the extreme bias with the full amplitude, a minute stopped behind a stopped lead.
//! Every in-class run must be certified from its first sample (no fallback), keep h >= 0 at every
//! plant sub-step and keep `h(t) >= h(t_k) exp(-beta_c (t - t_k))` on every certified hold.

mod common;
use dobscc::controller::CertifiedSet;
use dobscc::model::ControlAffine;
use dobscc::model::check::Rng;
use dobscc::nalgebra::vector;
use dobscc::plants::acc::{AccControllerParams, AccVehicleParams};
use dobscc::plants::acc::{SimResult, simulate_with_steps};
use dobscc::qp::QpStatus;
use dobscc::setup::SampledController;

/// The gap z0 with h(x0) >= h0 (rounded down, as the controller evaluates it) and within a few
/// ulps of it.
fn gap_for(ctrl: &AccControllerParams, v0: f64, v_l0: f64, h0: f64) -> f64 {
    let model = ctrl.model();
    let x = |z: f64| vector![0.0, v0, z];
    let mut z = h0 + ctrl.d_standstill + ctrl.t_h * v0 + v0 * v0 / (2.0 * ctrl.braking_decel())
        - v_l0 * v_l0 / (2.0 * ctrl.a_lead_max);
    while model.h_lower(&x(z), &v_l0) < h0 {
        z = f64::from_bits(z.to_bits() + 1); // the next float up (z > 0)
    }
    z
}

fn vehicle(ctrl: &AccControllerParams, v0: f64, v_l0: f64, z0: f64) -> AccVehicleParams {
    AccVehicleParams {
        barrier: ctrl.barrier,
        a_lead_max: ctrl.a_lead_max,
        v0,
        v_l0,
        z0,
        ..AccVehicleParams::default()
    }
}

fn assert_certified_and_safe(r: &SimResult, what: &str) {
    let s = &r.summary;
    let fallback = r
        .rows
        .iter()
        .position(|row| row.qp_status != QpStatus::Solved);
    assert!(
        fallback.is_none(),
        "{what}: fallback at t = {:?} (h = {:?}, psi = {:?})",
        fallback.map(|i| r.rows[i].t),
        fallback.map(|i| r.rows[i].h),
        fallback.map(|i| r.rows[i].psi),
    );
    assert!(s.certified, "{what}: not certified: {s:?}");
    assert!(s.min_h >= 0.0, "{what}: min h {}", s.min_h);
    assert!(
        s.min_decay_margin >= -1e-12,
        "{what}: h below its certified decay by {}",
        s.min_decay_margin
    );
    assert_eq!(s.e_bound_violations, 0, "{what}: envelope violated");
    assert!(s.min_z >= 0.0, "{what}: collision");
}

#[test]
fn standstill_and_creeping_starts_on_the_boundary_are_certified() {
    for latency in [0.0, 1.0] {
        for t_s in [0.01, 0.1] {
            let ctrl = AccControllerParams {
                t_s,
                latency_steps: latency,
                ..Default::default()
            };
            for v0 in [0.0, 0.02, 0.1, 0.39] {
                for h0 in [0.0, 1e-15, 1e-9, 1e-3] {
                    // A stopped lead: the follower has to stay or stop where it is.
                    let z0 = gap_for(&ctrl, v0, 0.0, h0);
                    let veh = vehicle(&ctrl, v0, 0.0, z0);
                    let r = simulate_with_steps(&ctrl, &veh, 3.0, |_| t_s)
                        .unwrap_or_else(|e| panic!("v0 {v0} h0 {h0}: {e}"));
                    let what = format!("T_s {t_s}, latency {latency}, v0 {v0}, h0 {h0}");
                    assert_certified_and_safe(&r, &what);
                    assert!(
                        r.summary.min_z_stopped >= ctrl.d_standstill - 1e-9,
                        "{what}: stopped gap {}",
                        r.summary.min_z_stopped
                    );
                }
            }
        }
    }
}

#[test]
fn stopping_behind_a_stopped_lead_stays_certified_for_a_minute() {
    // The follower creeps or brakes to a stop 3-6 cm from the barrier's zero behind a stopped
    // lead, under the extreme bias and the full amplitude. With latency 1 the sample that decides
    // the input of the next hold sees the car creep first; a certified input (full braking at
    // least) must still exist at every sample.
    for latency in [0.0, 1.0] {
        for v0 in [0.0, 0.5, 2.0] {
            for (k, amp) in [(0, -200.0), (3, 200.0), (7, -200.0), (7, 200.0)] {
                for bias in [-100.0, 100.0] {
                    let ctrl = AccControllerParams {
                        t_s: 0.01,
                        latency_steps: latency,
                        ..Default::default()
                    };
                    let h0 = 0.03 + 0.004 * k as f64;
                    let veh = AccVehicleParams {
                        dist_bias: bias,
                        dist_amp: amp,
                        dist_phase: 0.7 * k as f64,
                        ..vehicle(&ctrl, v0, 0.0, gap_for(&ctrl, v0, 0.0, h0))
                    };
                    let r = simulate_with_steps(&ctrl, &veh, 60.0, |_| 0.01).unwrap();
                    let what =
                        format!("latency {latency}, v0 {v0}, h0 {h0}, bias {bias}, amp {amp}");
                    assert_certified_and_safe(&r, &what);
                    assert!(r.rows.last().unwrap().v < 0.05, "{what}: stopped");
                }
            }
        }
    }
}

#[test]
fn steps_of_any_length_up_to_t_s_are_covered() {
    // Steps from 1e-13 s to T_s, log-uniform, mixed with full steps, into a braking-lead run
    // with the extreme bias and the full amplitude.
    for (t_s, latency) in [(0.01, 0.0), (0.05, 1.0), (0.1, 0.0), (0.1, 1.0)] {
        for bias in [-100.0, 100.0] {
            let ctrl = AccControllerParams {
                t_s,
                latency_steps: latency,
                ..Default::default()
            };
            let veh = AccVehicleParams {
                dist_bias: bias,
                dist_amp: ctrl.d_max,
                lead_profile: 2.0,
                brake_t0: 2.0,
                brake_decel: 9.0,
                lead_accel: 3.0,
                lead_hold: 2.0,
                v_l_min: 0.0,
                ..vehicle(&ctrl, 20.0, 14.0, 60.0)
            };
            let mut rng = Rng::new(t_s.to_bits() ^ bias.to_bits());
            let r = simulate_with_steps(&ctrl, &veh, 15.0, |k| {
                if k % 3 == 1 {
                    t_s * 10f64.powf(rng.range(-11.0, 0.0))
                } else if k % 7 == 2 {
                    1e-13
                } else {
                    t_s
                }
            })
            .unwrap_or_else(|e| panic!("T_s {t_s}, bias {bias}: {e}"));
            let short = r.rows.windows(2).filter(|w| w[1].t - w[0].t < 1e-6).count();
            assert!(short > 10, "the run has short steps ({short})");
            assert_certified_and_safe(&r, &format!("T_s {t_s}, latency {latency}, bias {bias}"));
        }
    }
}

#[test]
fn a_cut_in_inside_the_collision_barrier_is_answered_without_full_braking() {
    // v = v_l = 14 m/s, 4.6 m: h(x0) = -23.9 m but h_c = +1.3 m. Certifying h_c at once would
    // take about 4 m/s^2 (the lead might brake at 9 m/s^2 right away); the proper response
    // opens the gap gently instead and takes up h_c's certificate as soon as it meets it. No
    // sample falls back, and the run is certified again once h is back.
    let ctrl = AccControllerParams::default();
    let veh = vehicle(&ctrl, 14.0, 14.0, 4.6);
    let r = simulate_with_steps(&ctrl, &veh, 40.0, |_| 0.01).unwrap();
    let first = &r.rows[0];
    assert!(
        first.h < 0.0 && first.h_c >= 0.0,
        "h {} h_c {}",
        first.h,
        first.h_c
    );
    let collision = r
        .rows
        .iter()
        .find(|row| row.certified_set == CertifiedSet::Collision)
        .expect("h_c certified");
    assert!(
        collision.t <= 3.0,
        "h_c certified only at {} s",
        collision.t
    );
    let (u_min, _) = ctrl.model().input_bounds();
    let model = ctrl.model();
    for row in &r.rows {
        assert_eq!(row.qp_status, QpStatus::Solved, "t = {}: fallback", row.t);
        let decel = -(row.u_bar - model.drag(row.v)) / ctrl.m;
        assert!(
            row.u > u_min && decel <= ctrl.a_comfort + 1e-9,
            "t = {}: {decel} m/s2",
            row.t
        );
    }
    assert!(
        r.summary.min_z >= ctrl.d_standstill,
        "gap {}",
        r.summary.min_z
    );
    assert!(
        !r.summary.certified,
        "a run that started outside h is not certified from its start"
    );
    common::assert_certified_again_once_h_is_back(&r, 5.0);
}

#[test]
fn the_fallback_is_full_braking_where_the_kept_set_cannot_be_kept() {
    // The paper's barrier without its lookahead (h = h_c = z - (v - v_l)^2 / (2 c_d g)): the
    // braking authority c_d g it assumes is more than full braking delivers against the
    // declared disturbance, so close to the boundary no input keeps it. Certified at 100 m
    // behind a stopped lead at 30 m/s; two seconds later (a master's long step: no jump a new
    // lead would make) 0.01 m inside: every input fails, the fallback brakes fully.
    let ctrl = AccControllerParams {
        t_h: 0.0,
        ..AccControllerParams::paper()
    };
    let mut c = ctrl.build().unwrap();
    let first = SampledController::step(&mut c, 0.0, &[30.0, 100.0, 0.0, 0.0]).unwrap();
    assert_eq!(first.certified_set, CertifiedSet::Barrier);
    let z = 30.0 * 30.0 / (2.0 * ctrl.c_d * ctrl.g) + 0.01;
    let out = SampledController::step(&mut c, 2.0, &[30.0, z, 0.0, 0.0]).unwrap();
    let (u_min, _) = ctrl.model().input_bounds();
    assert!(
        out.h >= 0.0 && out.qp_status == QpStatus::Infeasible,
        "{out:?}"
    );
    assert_eq!(out.u, u_min, "fallback u = {} N", out.u);
    assert_eq!(out.certified_set, CertifiedSet::None);
}

#[test]
fn a_gap_at_or_below_zero_is_never_certified() {
    // 30 m "behind" a lead 30 m/s away: h = -30 - 2 + 900 / 18 = +18 m by its formula, but
    // the cars overlap (a collision or a bad measurement). Both ACC models certify nothing.
    let ctrl = AccControllerParams::default();
    let mut c = ctrl.build().unwrap();
    for (k, z) in [-30.0, 0.0, -30.0].into_iter().enumerate() {
        let out = SampledController::step(&mut c, k as f64 * 0.01, &[0.0, z, 30.0, 0.0]).unwrap();
        assert!(out.h > 0.0 && !out.certified, "z = {z}: {out:?}");
        assert_eq!(out.certified_set, CertifiedSet::None, "z = {z}");
    }
    let lag = dobscc::plants::acc_lag::AccLagControllerParams::default();
    let mut c = lag.build().unwrap();
    let out = SampledController::step(&mut c, 0.0, &[0.0, -30.0, 30.0, 0.0, 0.0]).unwrap();
    assert!(
        !out.certified && out.certified_set == CertifiedSet::None,
        "{out:?}"
    );
    // Just ahead of the lead it is certified as before.
    let mut c = ctrl.build().unwrap();
    let out = SampledController::step(&mut c, 0.0, &[0.0, 3.0, 0.0, 0.0]).unwrap();
    assert!(out.certified, "{out:?}");
}
