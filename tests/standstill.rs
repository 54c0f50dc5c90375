//! Closed-loop runs through standstill, for each ACC model, on a road whose disturbance pushes
//! the car on:
//! - standing: at rest behind a stopped lead, held by the brakes (DobsccAcc exactly
//!   d_standstill behind, h = 0, wanting to drive on against the push: only the brakes' hold
//!   keeps h; DobsccAccLag with the set point 0 on a 10 % uphill, the brakes holding it against
//!   rolling back); every hold's certificate rests on the standstill branch of the model's
//!   bound (v = 0 and v' = 0 at once);
//! - stop-and-go: behind a lead that brakes to a stop, waits and drives off, the follower's
//!   holds near rest reach v = 0 in their boxes (the branch and the car starting).
//!
//! Each run is certified at every sample, every certified hold keeps its decay on the plant's
//! sub-steps (psi included), the envelope holds the true disturbance, and the car never comes
//! closer than d_standstill.

mod common;
use common::{assert_certified_holds_keep_their_decay, column};
use dobscc::plants::acc::{AccControllerParams, AccPlant, AccSetup, AccVehicleParams};
use dobscc::plants::acc_lag::{
    AccLagControllerParams, AccLagSetup, AccVehicleLag, AccVehicleLagParams,
};
use dobscc::sim::{PairResult, simulate_pair};

/// Samples at which the car stood (v = 0), samples slow enough for a hold's box to reach
/// standstill (below 0.1 m/s), the smallest gap and the last speed.
fn standing(r: &PairResult) -> (usize, usize, f64, f64) {
    let (v, z) = (column(r, "v"), column(r, "z"));
    let speeds = r.rows.iter().map(|row| row.plant[v]);
    let stood = speeds.clone().filter(|&s| s <= 0.0).count();
    let slow = speeds.filter(|&s| s < 0.1).count();
    (stood, slow, r.plant_min[z], r.plant_final[v])
}

/// Certified at every sample with a sound certificate, and never closer than d_standstill.
fn assert_certified_and_sound(what: &str, r: &PairResult, beta_c: f64, window_is_the_hold: bool) {
    assert!(
        r.certified && r.uncertified == 0 && r.fallbacks == 0,
        "{what}: {} uncertified, {} fallbacks",
        r.uncertified,
        r.fallbacks
    );
    assert!(r.plant_min[column(r, "h_min")] >= 0.0, "{what}: h < 0");
    let holds = assert_certified_holds_keep_their_decay(what, r, beta_c, window_is_the_hold);
    assert!(holds + 1 >= r.rows.len(), "{what}: {holds} holds checked");
    let (_, _, gap, _) = standing(r);
    assert!(gap >= 2.0 - 1e-9, "{what}: {gap} m behind");
}

/// Stop-and-go: certified and sound, slow holds near rest, and off again with the lead.
fn assert_stop_and_go(what: &str, r: &PairResult, beta_c: f64, window_is_the_hold: bool) {
    assert_certified_and_sound(what, r, beta_c, window_is_the_hold);
    let (_, slow, _, final_v) = standing(r);
    assert!(slow >= 20, "{what}: {slow} samples near rest");
    assert!(
        final_v > 1.0,
        "{what}: did not drive off again ({final_v} m/s)"
    );
}

/// Standing: certified and sound, and at rest at every sample.
fn assert_stands(what: &str, r: &PairResult, beta_c: f64, window_is_the_hold: bool) {
    assert_certified_and_sound(what, r, beta_c, window_is_the_hold);
    let (stood, _, _, _) = standing(r);
    assert_eq!(stood, r.rows.len(), "{what}: moved");
}

/// The lead: 15 m/s, from t = 2 s brakes at 3 m/s^2 to a stop, stands 20 s, accelerates at
/// 1.5 m/s^2 back to 15 m/s, holds 20 s.
fn lead() -> (f64, f64, f64, f64, f64) {
    // (lead_profile, brake_t0, brake_decel, lead_accel, lead_hold)
    (2.0, 2.0, 3.0, 1.5, 20.0)
}

#[test]
fn dobscc_acc_stands_behind_a_stopped_lead_against_a_push_and_drives_off_certified() {
    let (profile, t0, decel, accel, hold) = lead();
    for (t_s, bias) in [(0.01, 150.0), (0.05, 250.0)] {
        let ctrl = AccControllerParams {
            t_s,
            v_d: 15.0,
            ..Default::default()
        };
        let veh = AccVehicleParams {
            v0: 15.0,
            v_l0: 15.0,
            z0: 40.0,
            lead_profile: profile,
            brake_t0: t0,
            brake_decel: decel,
            lead_accel: accel,
            lead_hold: hold,
            v_l_min: 0.0,
            dist_bias: bias,
            dist_amp: 30.0,
            ..Default::default()
        };
        let what = format!("DobsccAcc, T_s {t_s}, push {bias} kg");
        let r = simulate_pair::<AccSetup, AccPlant>(&ctrl, &veh, 45.0)
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(r.e_bound_violations, 0, "{what}: envelope violated");
        assert_stop_and_go(&what, &r, ctrl.beta_c, ctrl.latency_steps == 0.0);
    }
}

#[test]
fn dobscc_acc_lag_stands_behind_a_stopped_lead_against_a_push_and_drives_off_certified() {
    let (profile, t0, decel, accel, hold) = lead();
    // Downhill (a push of m_true 0.1 kg per kg), the nominal mass off the true one both ways,
    // with and without a dead time.
    for (t_s, delay, m_true) in [
        (0.01, 0.0, 1500.0),
        (0.05, 0.0, 2100.0),
        (0.01, 0.2, 2100.0),
    ] {
        let ctrl = AccLagControllerParams {
            t_s,
            input_delay: delay,
            v_d: 15.0,
            ..Default::default()
        };
        let veh = AccVehicleLagParams {
            v0: 15.0,
            v_l0: 15.0,
            // Inside the certificate's set at the first sample with the dead time's commands in
            // flight and the observer's first envelope.
            z0: 55.0,
            m: m_true,
            tau_act: 0.4,
            input_delay: delay,
            grade: -0.1,
            lead_profile: profile,
            brake_t0: t0,
            brake_decel: decel,
            lead_accel: accel,
            lead_hold: hold,
            ..Default::default()
        };
        let what = format!("DobsccAccLag, T_s {t_s}, dead time {delay} s, mass {m_true} kg");
        let r = simulate_pair::<AccLagSetup, AccVehicleLag>(&ctrl, &veh, 45.0)
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        common::assert_envelope_bounds_the_lumped_disturbance(&what, &ctrl, &veh, &r);
        assert_stop_and_go(&what, &r, ctrl.beta_c, delay == 0.0);
        // The headway fades near rest: the follower comes to a real stop behind the lead (held
        // by its brakes against the downhill push) for seconds of the lead's 20 s.
        let (stood, _, _, _) = standing(&r);
        assert!(stood as f64 * t_s >= 5.0, "{what}: {stood} samples at rest");
    }
}

#[test]
fn dobscc_acc_holds_a_car_at_rest_at_the_standstill_gap_against_a_push() {
    for (t_s, bias) in [(0.01, 150.0), (0.05, 250.0)] {
        let ctrl = AccControllerParams {
            t_s,
            v_d: 15.0,
            ..Default::default()
        };
        let veh = AccVehicleParams {
            v0: 0.0,
            v_l0: 0.0,
            z0: ctrl.d_standstill,
            lead_profile: 0.0,
            dist_bias: bias,
            dist_amp: 30.0,
            ..Default::default()
        };
        let what = format!("DobsccAcc at rest, T_s {t_s}, push {bias} kg");
        let r = simulate_pair::<AccSetup, AccPlant>(&ctrl, &veh, 20.0)
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(r.e_bound_violations, 0, "{what}: envelope violated");
        assert_stands(&what, &r, ctrl.beta_c, ctrl.latency_steps == 0.0);
    }
}

#[test]
fn dobscc_acc_lag_holds_a_car_at_rest_on_a_hill_by_its_brakes() {
    for (t_s, delay, m_true) in [
        (0.01, 0.0, 1500.0),
        (0.05, 0.0, 2100.0),
        (0.01, 0.2, 2100.0),
    ] {
        // The set point 0: the reference holds the car, 10 m behind the standstill gap (h_lag
        // keeps room for the force the lag may still deliver, and at rest the observer cannot
        // narrow the disturbance: the class's bound stands for it).
        let ctrl = AccLagControllerParams {
            t_s,
            input_delay: delay,
            v_d: 0.0,
            ..Default::default()
        };
        let veh = AccVehicleLagParams {
            v0: 0.0,
            v_l0: 0.0,
            z0: ctrl.d_standstill + 10.0,
            m: m_true,
            tau_act: 0.4,
            input_delay: delay,
            grade: 0.1,
            lead_profile: 0.0,
            ..Default::default()
        };
        let what =
            format!("DobsccAccLag at rest, T_s {t_s}, dead time {delay} s, mass {m_true} kg");
        let r = simulate_pair::<AccLagSetup, AccVehicleLag>(&ctrl, &veh, 20.0)
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        common::assert_envelope_bounds_the_lumped_disturbance(&what, &ctrl, &veh, &r);
        assert_stands(&what, &r, ctrl.beta_c, delay == 0.0);
    }
}
