//! The powertrain certificate with commands in flight (DobsccAccLag): full braking keeps the
//! certificate's set from every state of the class (the property every certified sample's
//! successor rests on), the first sample's set accounts for the commands in flight, a stop
//! inside a hold stays inside the envelope's lumped change, and half a second of dead time is
//! certified with the mass interval at the default tuning.

mod common;
use common::{Car, accel, column, controller_column, road_vehicle};
use dobscc::interval::Interval;
use dobscc::model::ControlAffine;
use dobscc::model::check::Rng;
use dobscc::plants::acc_lag::{
    AccLagControllerParams, AccLagModel, AccLagSetup, AccVehicleLag, AccVehicleLagParams,
};
use dobscc::sim::simulate_pair;
use nalgebra::vector;

/// h_lag of the true state: the certificate's barrier with the nominal mass's lumped
/// disturbance `d~ = d + (m - m_true) v' / g` known exactly (held at standstill v' = 0, d~ = d).
fn h_lag(m: &AccLagModel, m_true: f64, c: &Car, d: f64) -> f64 {
    let lumped = d + (m.m - m_true) * accel(m, m_true, c, d) / m.g;
    m.h_lower_given(
        &vector![0.0, c.v, c.z, c.f],
        &c.v_l,
        Interval::point(lumped),
    )
}

/// One Euler step of `dt` of the true vehicle and the lead.
fn advance(
    m: &AccLagModel,
    (m_true, tau): (f64, f64),
    c: &mut Car,
    u: f64,
    d: f64,
    a_lead: f64,
    dt: f64,
) {
    let sat = u.clamp(-m.c_d * m_true * m.g, m.c_a * m_true * m.g);
    let a = accel(m, m_true, c, d);
    let a_lead = if c.v_l <= 0.0 {
        a_lead.max(0.0)
    } else {
        a_lead
    };
    c.z += (c.v_l - c.v) * dt;
    c.v = (c.v + a * dt).max(0.0);
    c.f += (sat - c.f) * (-(-dt / tau).exp_m1());
    c.v_l = (c.v_l + a_lead * dt).max(0.0);
}

/// From random states of the class (speed, force, lag, mass, disturbance and its rate, lead
/// and its acceleration), the model's safest input never lets h_lag fall: the pointwise fact
/// the certificate uses for every full-braking hold, and what makes the set it keeps
/// controlled invariant (a certified sample's successor always has a certified input).
#[test]
fn full_braking_keeps_the_certificates_set_from_every_state_of_the_class() {
    let mut rng = Rng::new(32);
    for p in [
        AccLagControllerParams::default(),
        AccLagControllerParams {
            m_min: 1650.0,
            m_max: 1650.0,
            m: 1650.0,
            ..Default::default()
        },
    ] {
        let m = p.lag_model();
        let (u_lo, u_hi) = m.input_bounds();
        for i in 0..400 {
            let (m_true, tau) = (rng.range(m.m_min, m.m_max), rng.range(m.tau_min, m.tau_max));
            let (d0, rate) = (
                rng.range(-0.9, 0.9) * m.d_max,
                rng.range(-1.0, 1.0) * m.dd_max,
            );
            let sat_lo = -m.c_d * m_true * m.g;
            let mut car = Car {
                v: rng.range(0.0, 45.0),
                z: rng.range(0.0, 150.0),
                f: rng.range(u_lo, u_hi).clamp(sat_lo, m.c_a * m_true * m.g),
                v_l: rng.range(0.0, 40.0),
            };
            let a_lead = rng.range(-1.0, 1.0) * m.a_lead_max;
            let x = vector![0.0, car.v, car.z, car.f];
            let u = m.safest_input(&x, &car.v_l).expect("a safest input");
            let dt = 1e-4;
            let mut d = d0;
            let h0 = h_lag(&m, m_true, &car, d);
            let mut low = h0;
            for _ in 0..20_000 {
                advance(&m, (m_true, tau), &mut car, u, d, a_lead, dt);
                // The disturbance keeps its rate inside the class.
                d = (d + rate * dt).clamp(-m.d_max, m.d_max);
                low = low.min(h_lag(&m, m_true, &car, d));
            }
            assert!(
                low >= h0 - 1e-3 * (1.0 + h0.abs()),
                "{i}: under the safest input h_lag fell from {h0} to {low} (m_true {m_true}, tau {tau}, d {d0} + {rate} t)"
            );
        }
    }
}

/// Holds that end in a stop, with the nominal mass off the true one: the lumped disturbance
/// d~ jumps with v' when the brakes take the car, and its change stays within what the
/// envelope adds for the hold (the model's lumped change plus the disturbance's own rate).
#[test]
fn a_stop_inside_a_hold_stays_inside_the_envelopes_lumped_change() {
    let mut rng = Rng::new(7);
    let p = AccLagControllerParams {
        m: 2100.0,
        ..Default::default()
    };
    let m = p.lag_model();
    let mut stops = 0;
    for i in 0..300 {
        let t_s = [0.01, 0.05, 0.1][i % 3];
        let m_true = rng.range(m.m_min, m.m_max);
        let tau = rng.range(m.tau_min, m.tau_max);
        let d = rng.range(-0.9, 0.9) * m.d_max;
        let f = -m.c_d * m_true * m.g * rng.range(0.2, 1.0);
        let mut car = Car {
            v: rng.range(0.0, 0.8),
            z: 20.0,
            f,
            v_l: 0.0,
        };
        let lumped = |c: &Car| d + (m.m - m_true) * accel(&m, m_true, c, d) / m.g;
        let x0 = vector![0.0, car.v, car.z, car.f];
        let before = lumped(&car);
        let n = 2000;
        for _ in 0..n {
            advance(&m, (m_true, tau), &mut car, f, d, 0.0, t_s / n as f64);
        }
        stops += (car.v == 0.0) as usize;
        let x1 = vector![0.0, car.v, car.z, car.f];
        let bound = m.lumped_change_bound((&x0, &0.0), (&x1, &0.0), t_s);
        let change = (lumped(&car) - before).abs();
        assert!(
            change <= bound + 1e-6,
            "{i}: d~ moved {change} kg over a hold of {t_s} s ending at v = {}, bound {bound}",
            car.v
        );
    }
    assert!(stops > 100, "only {stops} holds ended stopped");
}

/// Holds in which the brakes take the car and the rising force starts it again (a braking force
/// relaxing towards traction), both samples moving: the observer must not read such a hold as
/// one that followed the model (v' was 0 for part of it), so the model reports that the car
/// may have stopped in every hold whose true trajectory touched v = 0.
#[test]
fn a_hold_in_which_the_car_stops_and_starts_again_is_not_read_as_following_the_model() {
    let mut rng = Rng::new(8);
    let m = AccLagControllerParams::default().lag_model();
    let (mut restarts, mut checked) = (0, 0);
    for i in 0..3000 {
        let t_s = [0.05, 0.1, 0.2, 0.3][i % 4];
        let (m_true, tau) = (rng.range(m.m_min, m.m_max), m.tau_min);
        let d = rng.range(-0.9, 0.9) * m.d_max;
        let mut car = Car {
            v: rng.range(0.0, 1.5),
            z: 20.0,
            f: -m.c_d * m_true * m.g * rng.range(0.2, 1.0),
            v_l: 0.0,
        };
        let u = m.c_a * m_true * m.g * rng.range(0.2, 1.0);
        let x0 = vector![0.0, car.v, car.z, car.f];
        let (n, mut touched) = (2000, false);
        for _ in 0..n {
            advance(&m, (m_true, tau), &mut car, u, d, 0.0, t_s / n as f64);
            touched |= car.v == 0.0;
        }
        let x1 = vector![0.0, car.v, car.z, car.f];
        if touched {
            checked += 1;
            restarts += (x0[1] > 0.05 && car.v > 0.05) as usize;
            assert!(
                !m.follows_model((&x0, &0.0), (&x1, &0.0), u, t_s),
                "{i}: the car stood during the hold (v {} -> {}), read as following the model",
                x0[1],
                car.v
            );
        }
    }
    assert!(
        checked > 300 && restarts > 50,
        "{checked} holds touched standstill, {restarts} of them moving at both ends"
    );
}

/// The connected truck's run over 25 s: certified at every sample with no fallback, h >= 0
/// between the samples, the envelope around the lumped disturbance and each hold's decay.
fn certified_truck_run(
    what: &str,
    ctrl: &AccLagControllerParams,
    veh: &AccVehicleLagParams,
) -> dobscc::sim::PairResult {
    let r = simulate_pair::<AccLagSetup, AccVehicleLag>(ctrl, veh, 25.0)
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(
        r.certified && r.uncertified == 0,
        "{what}: {} uncertified",
        r.uncertified
    );
    assert_eq!(r.fallbacks, 0, "{what}");
    assert!(r.plant_min[column(&r, "h_min")] >= 0.0, "{what}: h < 0");
    common::assert_envelope_bounds_the_lumped_disturbance(what, ctrl, veh, &r);
    common::assert_certified_holds_keep_their_decay(what, &r, ctrl.beta_c, ctrl.input_delay == 0.0);
    r
}

/// Molnar, Alan, Kiss, Ames and Orosz's connected truck at the default tuning (beta_c 5/s, the
/// mass interval [1500, 2100] kg, a lag anywhere in [0.2, 0.5] s): both at 15 m/s, 60 or 75 m
/// apart, the lead's deceleration ramping to 10 m/s^2 and back, half a second of dead time.
/// Accepted, certified at every sample, h >= 0 between the samples, at rest behind the lead.
#[test]
fn half_a_second_of_dead_time_is_certified_with_the_mass_interval_at_the_default_tuning() {
    for t_s in [0.01, 0.05] {
        for tau in [0.2, 0.3] {
            for (z0, m_true) in [(60.0, 1500.0), (75.0, 2100.0)] {
                let (ctrl, veh) = common::connected_truck(z0);
                let ctrl = AccLagControllerParams { t_s, ..ctrl };
                let veh = AccVehicleLagParams {
                    m: m_true,
                    tau_act: tau,
                    ..veh
                };
                let what = format!("T_s {t_s}, lag {tau} s, gap {z0} m, mass {m_true} kg");
                let r = certified_truck_run(&what, &ctrl, &veh);
                let (v, z) = (column(&r, "v"), column(&r, "z"));
                assert!(r.plant_final[v] <= 0.1, "{what}: still moving");
                assert!(
                    r.plant_final[z] >= ctrl.d_standstill,
                    "{what}: at rest {} m behind",
                    r.plant_final[z]
                );
            }
        }
    }
}

/// The connected truck under the ACC's class: a 200 kg harmonic at 1 Hz on a 100 kg bias bound
/// (the controller's disturbance model 1, its rate bound 2 pi 200 kg/s), the set speed 24 m/s,
/// half a second of dead time. The set pays the disturbance's rate only while the force is in
/// flight, so the start at 60 m is inside it and every sample is certified; the follower comes
/// to rest at least d_standstill behind.
#[test]
fn the_connected_truck_is_certified_under_the_harmonic_class() {
    let harmonic = |ctrl: AccLagControllerParams| AccLagControllerParams {
        v_d: 24.0,
        disturbance_model: 1.0,
        d_max: 200.0,
        d_bias_max: 100.0,
        dd_max: 2.0 * std::f64::consts::PI * 200.0,
        xi_err0_max: 200.0,
        ..ctrl
    };
    for t_s in [0.01, 0.05] {
        for tau in [0.2, 0.3] {
            for (z0, m_true) in [(60.0, 1500.0), (75.0, 2100.0), (60.0, 1650.0)] {
                let (ctrl, veh) = common::connected_truck(z0);
                let ctrl = harmonic(AccLagControllerParams { t_s, ..ctrl });
                let veh = AccVehicleLagParams {
                    m: m_true,
                    tau_act: tau,
                    dist_amp: 200.0,
                    d_max: 300.0,
                    ..veh
                };
                let what = format!("T_s {t_s}, lag {tau} s, gap {z0} m, mass {m_true} kg");
                let r = certified_truck_run(&what, &ctrl, &veh);
                // The follower comes to rest behind the stopped lead and is never closer than
                // d_standstill. (At rest the observer cannot see the harmonic, and the car may
                // start and stop again while the harmonic pushes it: see docs/claim.md.)
                let (v, z) = (column(&r, "v"), column(&r, "z"));
                assert!(
                    r.rows.iter().any(|row| row.t > 10.0 && row.plant[v] <= 0.0),
                    "{what}: never at rest"
                );
                assert!(
                    r.plant_min[z] >= ctrl.d_standstill,
                    "{what}: {} m behind",
                    r.plant_min[z]
                );
            }
        }
    }
}

/// Random in-class starts with a dead time of 1 to 10 samples and a lead braking hard from the
/// first sample (the cases that used to lose the set inside the first window): every start
/// whose h_cert is >= 0 is certified at its first sample, and every run certified there stays
/// certified at every sample with h >= 0 on the whole trajectory.
#[test]
fn every_start_in_the_set_is_certified_and_stays_certified_over_its_commands_in_flight() {
    let mut rng = Rng::new(11);
    let (mut inside, mut outside) = (0, 0);
    for i in 0..160 {
        let t_s = [0.01, 0.05][i % 2];
        let steps = [1.0, 2.0, 5.0, 10.0][(i / 2) % 4];
        let delay = steps * t_s;
        let ctrl = AccLagControllerParams {
            t_s,
            input_delay: delay,
            ..Default::default()
        };
        let v0 = rng.range(0.0, 30.0);
        let veh = AccVehicleLagParams {
            v0,
            v_l0: rng.range(0.0, 30.0),
            z0: rng.range(2.0, 8.0) + v0 * rng.range(0.5, 4.0),
            m: rng.range(ctrl.m_min, ctrl.m_max),
            tau_act: rng.range(ctrl.tau_min, ctrl.tau_max),
            input_delay: delay,
            lead_profile: 1.0,
            brake_t0: 0.0,
            brake_decel: rng.range(1.0, ctrl.a_lead_max),
            ..Default::default()
        };
        let what = format!("{i}: T_s {t_s}, dead time {delay} s, {veh:?}");
        let r = simulate_pair::<AccLagSetup, AccVehicleLag>(&ctrl, &veh, 8.0)
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        let (h_cert, ok) = (
            controller_column(&r, "h_cert"),
            controller_column(&r, "precondition_ok"),
        );
        let first = &r.rows[0].controller;
        if first[h_cert] >= 0.0 {
            inside += 1;
            assert!(
                first[ok] == 1.0,
                "{what}: h_cert {} >= 0 but not certified",
                first[h_cert]
            );
            assert!(
                r.certified && r.uncertified == 0,
                "{what}: {} uncertified samples",
                r.uncertified
            );
            assert_eq!(r.fallbacks, 0, "{what}");
            assert!(r.plant_min[column(&r, "h_min")] >= 0.0, "{what}: h < 0");
            common::assert_envelope_bounds_the_lumped_disturbance(&what, &ctrl, &veh, &r);
            common::assert_certified_holds_keep_their_decay(
                &what,
                &r,
                ctrl.beta_c,
                ctrl.input_delay == 0.0,
            );
        } else {
            outside += 1;
            assert!(
                first[ok] == 0.0,
                "{what}: certified with h_cert {}",
                first[h_cert]
            );
        }
    }
    assert!(
        inside >= 40 && outside >= 10,
        "{inside} starts inside the set, {outside} outside"
    );
}

/// A seeded search over the class: periods 0.01-0.3 s, dead times of 0-50 samples (up to
/// 0.6 s), any beta_c, the nominal and the true mass anywhere in the interval, lags, grades,
/// hills, gusts, leads braking up to 10 m/s^2 (from t = 0 too) and starts from near the set's
/// edge to well inside it. No certified sample is followed by h < 0 anywhere in its step (at
/// the vehicle's sub-steps), and every run certified at its first sample stays certified at
/// every sample without a fallback.
#[test]
fn a_seeded_search_of_the_class_finds_no_unsafe_certified_hold_and_no_lost_certificate() {
    let mut rng = Rng::new(32_000);
    let (mut started, mut certified_samples) = (0, 0);
    for i in 0..1000 {
        let t_s = [0.01, 0.02, 0.05, 0.1, 0.2, 0.3][(rng.unit() * 6.0) as usize];
        let steps: f64 = [0.0, 1.0, 2.0, 5.0, 10.0, 25.0, 50.0][(rng.unit() * 7.0) as usize];
        let delay = (steps * t_s).min((0.6 / t_s).floor() * t_s);
        let ctrl = AccLagControllerParams {
            t_s,
            input_delay: delay,
            v_d: rng.range(5.0, 35.0),
            m: rng.range(1500.0, 2100.0),
            a_lead_max: 10.0,
            beta_c: rng.range(0.3, 15.0),
            ..Default::default()
        };
        let v0 = rng.range(0.0, 32.0);
        // The road's disturbance within the class: common::HARD_LEADS.
        let veh = AccVehicleLagParams {
            a_lead_max: 10.0,
            v0,
            v_l0: rng.range(0.0, 32.0),
            z0: rng.range(0.5, 5.0) + v0 * rng.range(0.3, 4.0),
            ..road_vehicle(&mut rng, delay, &common::HARD_LEADS)
        };
        let what = format!("{i}: {ctrl:?} {veh:?}");
        let r = simulate_pair::<AccLagSetup, AccVehicleLag>(&ctrl, &veh, 20.0)
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        let (ok, h_min) = (
            controller_column(&r, "precondition_ok"),
            column(&r, "h_min"),
        );
        for (j, row) in r.rows.iter().enumerate() {
            if row.controller[ok] == 1.0 {
                certified_samples += 1;
                // The step after sample j ends at row j + 1 (its h_min is the step's).
                let h_step = r
                    .rows
                    .get(j + 1)
                    .map_or(r.plant_final[h_min], |n| n.plant[h_min]);
                assert!(
                    h_step >= 0.0,
                    "{what}: certified at t = {}, then h {h_step}",
                    row.t
                );
            }
        }
        common::assert_envelope_bounds_the_lumped_disturbance(&what, &ctrl, &veh, &r);
        common::assert_certified_holds_keep_their_decay(
            &what,
            &r,
            ctrl.beta_c,
            ctrl.input_delay == 0.0,
        );
        if r.rows[0].controller[ok] == 1.0 {
            started += 1;
            assert!(
                r.uncertified == 0 && r.fallbacks == 0,
                "{what}: certified at the first sample, then {} uncertified samples and {} fallbacks",
                r.uncertified,
                r.fallbacks
            );
        }
    }
    assert!(
        started >= 150 && certified_samples >= 300_000,
        "{started} runs certified from the first sample, {certified_samples} certified samples"
    );
}

/// Standing behind a stopped lead with the nominal mass off the true one: the stop's jump of
/// d~ enters the envelope once, and while the car stands (the observer cannot see d there) the
/// envelope grows as the class lets d move, about dd_max, not by a jump per hold.
#[test]
fn at_rest_the_envelope_grows_at_the_classs_rate_not_by_a_jump_per_hold() {
    for m_true in [1510.0, 2090.0] {
        let ctrl = AccLagControllerParams {
            m: if m_true < 1800.0 { 2100.0 } else { 1500.0 },
            v_d: 35.0,
            ..Default::default()
        };
        let veh = AccVehicleLagParams {
            m: m_true,
            z0: 100.0,
            ..AccVehicleLagParams::emergency_stop()
        };
        let r = simulate_pair::<AccLagSetup, AccVehicleLag>(&ctrl, &veh, 40.0).unwrap();
        let (v, e_bound) = (column(&r, "v"), controller_column(&r, "e_bound"));
        let at_rest: Vec<_> = r.rows.iter().filter(|row| row.plant[v] <= 0.0).collect();
        let (first, last) = (at_rest[0], at_rest[at_rest.len() - 1]);
        let duration = last.t - first.t;
        assert!(
            duration >= 5.0,
            "mass {m_true}: at rest for {duration} s only"
        );
        let growth = (last.controller[e_bound] - first.controller[e_bound]) / duration;
        assert!(
            growth <= 2.0 * ctrl.dd_max,
            "mass {m_true}: at rest the envelope grew by {growth} kg/s"
        );
        assert!(r.certified, "mass {m_true}: not certified");
    }
}
