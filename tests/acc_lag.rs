//! The ACC through a powertrain (DobsccAccLag): certified from the first sample on vehicles
//! inside its class (lag, dead time, mass, bounded-rate disturbance, lead), checked on the
//! continuous trajectory between samples, and reporting itself uncertified outside it.

mod common;
use common::{column, road_vehicle};
use dobscc::plants::acc_lag::{
    AccLagControllerParams, AccLagSetup, AccVehicleLag, AccVehicleLagParams,
};
use dobscc::setup::{ControllerSetup, PlantSetup, SampledController};
use dobscc::sim::{PairResult, simulate_pair};

/// The emergency stop of the ACC's README row: both at 30 m/s, 100 m apart, the lead braking
/// at 9 m/s^2 from t = 5 s to a standstill, the controller wanting 35 m/s.
fn emergency_stop() -> (AccLagControllerParams, AccVehicleLagParams) {
    let ctrl = AccLagControllerParams {
        v_d: 35.0,
        ..Default::default()
    };
    let veh = AccVehicleLagParams {
        z0: 100.0,
        ..AccVehicleLagParams::emergency_stop()
    };
    (ctrl, veh)
}

/// h >= 0 at every sub-step, the gap while both stand still >= d_standstill, certified at
/// every sample, and the observer's envelope around the disturbance the nominal mass sees,
/// `d~ = d + (m - m_true) v' / g` (v' = 0 while the brakes hold the car), at every sample.
fn assert_certified_and_safe(
    what: &str,
    ctrl: &AccLagControllerParams,
    veh: &AccVehicleLagParams,
    r: &PairResult,
) {
    common::assert_envelope_bounds_the_lumped_disturbance(what, ctrl, veh, r);
    let holds = common::assert_certified_holds_keep_their_decay(
        what,
        r,
        ctrl.beta_c,
        ctrl.input_delay == 0.0,
    );
    assert!(
        holds + 1 >= r.rows.len(),
        "{what}: {holds} holds certified h"
    );
    let (h_min, v, v_l, z) = (
        column(r, "h_min"),
        column(r, "v"),
        column(r, "v_l"),
        column(r, "z"),
    );
    assert!(r.certified, "{what}: not certified");
    assert_eq!(r.fallbacks, 0, "{what}: samples without a certified input");
    assert!(
        r.plant_min[h_min] >= 0.0,
        "{what}: min h {}",
        r.plant_min[h_min]
    );
    let stopped = r
        .rows
        .iter()
        .filter(|row| row.plant[v] <= 0.1 && row.plant[v_l] <= 0.0)
        .map(|row| row.plant[z])
        .fold(f64::INFINITY, f64::min);
    assert!(
        stopped >= ctrl.d_standstill,
        "{what}: stopped gap {stopped} below d_standstill"
    );
}

#[test]
fn an_emergency_stop_is_certified_over_the_lag_dead_time_mass_and_period_class() {
    let mut runs = 0;
    for t_s in [0.01, 0.05, 0.1] {
        for tau in [0.2, 0.5] {
            for delay in [0.0, 0.2] {
                for m in [1500.0, 2100.0] {
                    let (mut ctrl, mut veh) = emergency_stop();
                    ctrl.t_s = t_s;
                    ctrl.input_delay = delay;
                    (veh.tau_act, veh.input_delay, veh.m) = (tau, delay, m);
                    let what = format!("T_s {t_s}, lag {tau} s, dead time {delay} s, mass {m} kg");
                    let r = simulate_pair::<AccLagSetup, AccVehicleLag>(&ctrl, &veh, 30.0)
                        .unwrap_or_else(|e| panic!("{what}: {e}"));
                    assert_certified_and_safe(&what, &ctrl, &veh, &r);
                    // Both stopped by the end.
                    assert!(
                        r.plant_final[column(&r, "v")] <= 0.1,
                        "{what}: still moving"
                    );
                    runs += 1;
                }
            }
        }
    }
    assert_eq!(runs, 24);
}

#[test]
fn grades_gusts_and_rolling_hills_inside_the_bounded_rate_class_are_certified() {
    // 8 % either way with gusts: |d| <= 2100 * 0.08 + 100 = 268 kg <= d_max = 300 kg and
    // |d'| <= 2 pi 0.05 * 100 * 2 + hills = 63 kg/s <= dd_max = 100 kg/s.
    for t_s in [0.01, 0.05, 0.1] {
        for grade in [0.08, -0.08] {
            for m in [1500.0, 2100.0] {
                let (mut ctrl, mut veh) = emergency_stop();
                ctrl.t_s = t_s;
                (veh.grade, veh.m, veh.tau_act) = (grade, m, 0.4);
                (veh.gust_amp, veh.gust_freq_max, veh.gust_count) = (100.0, 0.05, 4.0);
                let what = format!("T_s {t_s}, grade {grade}, mass {m} kg");
                let r = simulate_pair::<AccLagSetup, AccVehicleLag>(&ctrl, &veh, 30.0)
                    .unwrap_or_else(|e| panic!("{what}: {e}"));
                assert_certified_and_safe(&what, &ctrl, &veh, &r);
            }
        }
        stop_and_go_over_hills(t_s);
    }
}

/// A 60 s stop-and-go over rolling hills (4 % over 300 m) with a 0.2 s dead time.
fn stop_and_go_over_hills(t_s: f64) {
    let ctrl = AccLagControllerParams {
        t_s,
        input_delay: 0.2,
        ..Default::default()
    };
    let veh = AccVehicleLagParams {
        v0: 14.0,
        z0: 60.0,
        lead_profile: 2.0,
        brake_t0: 5.0,
        brake_decel: 4.0,
        lead_accel: 2.0,
        lead_hold: 3.0,
        hill_amp: 0.04,
        hill_len: 300.0,
        input_delay: 0.2,
        tau_act: 0.3,
        ..Default::default()
    };
    let r = simulate_pair::<AccLagSetup, AccVehicleLag>(&ctrl, &veh, 60.0).unwrap();
    assert_certified_and_safe(
        &format!("T_s {t_s}: stop-and-go over hills"),
        &ctrl,
        &veh,
        &r,
    );
}

#[test]
fn the_connected_truck_braking_pulse_is_certified_with_half_a_second_of_dead_time() {
    // Molnar, Alan, Kiss, Ames and Orosz: both at 15 m/s, the lead's deceleration ramps to
    // 10 m/s^2 over t = 3-4 s, holds to 4.5 s and ramps back by 5.5 s; dead time 0.5 s, lag
    // 0.25 s; a known mass and beta_c 1/s here (tests/dead_time.rs runs the default tuning
    // with the mass interval).
    let (ctrl, veh) = common::connected_truck(60.0);
    let ctrl = AccLagControllerParams {
        m_min: 1650.0,
        m_max: 1650.0,
        beta_c: 1.0,
        ..ctrl
    };
    let veh = AccVehicleLagParams {
        tau_act: 0.25,
        m_min: 1650.0,
        ..veh
    };
    let r = simulate_pair::<AccLagSetup, AccVehicleLag>(&ctrl, &veh, 20.0).unwrap();
    assert_certified_and_safe("braking pulse", &ctrl, &veh, &r);
}

/// The final stop: behind the emergency stop (the lead from 30 m/s at 9 m/s^2 to rest), the
/// follower is at rest within 10 s of the lead's stop and at most d_standstill + 1.5 m behind
/// it, over the periods, lags, dead times and masses of the class. The headway fading below
/// v_fade is what ends the approach: with `T_h v` throughout it decays on the barrier's
/// boundary and the follower still moves 10 s after the lead stopped.
#[test]
fn behind_an_emergency_stop_the_follower_is_at_rest_within_ten_seconds_of_the_lead() {
    let at_rest_after = |ctrl: &AccLagControllerParams, veh: &AccVehicleLagParams| {
        let r = simulate_pair::<AccLagSetup, AccVehicleLag>(ctrl, veh, 30.0).unwrap();
        let (v, z) = (column(&r, "v"), column(&r, "z"));
        assert!(r.certified && r.uncertified == 0, "{ctrl:?} {veh:?}");
        // The first sample from which the car stands to the end of the run.
        let moving = r
            .rows
            .iter()
            .rposition(|row| row.plant[v] > 0.0)
            .expect("moved");
        let lead_stop = veh.brake_t0 + veh.v_l0 / veh.brake_decel;
        let rest = r.rows.get(moving + 1).map(|row| row.t - lead_stop);
        (rest, r.plant_final[z])
    };
    let (base_ctrl, base_veh) = emergency_stop();
    for (t_s, tau, delay, m) in [
        (0.01, 0.3, 0.0, 1650.0),
        (0.05, 0.2, 0.0, 1500.0),
        (0.01, 0.5, 0.0, 2100.0),
        (0.01, 0.3, 0.2, 2100.0),
        (0.05, 0.3, 0.2, 1500.0),
    ] {
        let ctrl = AccLagControllerParams {
            t_s,
            input_delay: delay,
            ..base_ctrl
        };
        let veh = AccVehicleLagParams {
            tau_act: tau,
            input_delay: delay,
            m,
            ..base_veh
        };
        let what = format!("T_s {t_s}, lag {tau} s, dead time {delay} s, mass {m} kg");
        let (rest, gap) = at_rest_after(&ctrl, &veh);
        let rest = rest.unwrap_or_else(|| panic!("{what}: still moving at the end"));
        println!("{what}: at rest {rest:.2} s after the lead, {gap:.2} m behind it");
        assert!(rest <= 10.0, "{what}: at rest {rest} s after the lead");
        assert!(
            gap >= ctrl.d_standstill && gap <= ctrl.d_standstill + 1.5,
            "{what}: at rest {gap} m behind"
        );
    }
    // Without the fade the last approach never ends within the run's 10 s.
    let ctrl = AccLagControllerParams {
        v_fade: 0.0,
        ..base_ctrl
    };
    let (rest, _) = at_rest_after(&ctrl, &base_veh);
    assert!(rest.is_none_or(|t| t > 10.0), "{rest:?}");
}

/// The approach to a stopped lead from `v0` (a gap `z0`), with a constant disturbance `d`
/// pushing the car on, through the vehicle plant: the number of samples without a certified
/// input, and the smallest h.
fn unchecked_approach(ctrl: &AccLagControllerParams, v0: f64, z0: f64, d: f64) -> (usize, f64) {
    let veh = AccVehicleLagParams {
        tau_act: ctrl.tau_max,
        input_delay: ctrl.input_delay,
        m: ctrl.m,
        v0,
        v_l0: 0.0,
        z0,
        dist_bias: d,
        ..Default::default()
    };
    let c = dobscc::contract::DobsccController::new(ctrl).expect("valid parameters");
    let r = dobscc::sim::simulate_built::<AccLagSetup, AccVehicleLag>(c, ctrl, &veh, 35.0)
        .expect("runs");
    (r.uncertified, r.plant_min[column(&r, "h_min")])
}

#[test]
fn every_period_dead_time_and_beta_c_is_accepted_up_to_the_design_speed() {
    // Full braking keeps h_lag at every state of the class up to DESIGN_SPEED (50 m/s), so no
    // beta_c, period or dead time loses the certificate below it: the only refusal is a window
    // that may reach beyond that speed from v_d.
    let base = AccLagControllerParams {
        v_d: 35.0,
        ..Default::default()
    };
    for t_s in [0.01, 0.05, 0.1, 0.15, 0.2, 0.5] {
        for beta_c in [0.2, 1.0, 5.0, 19.0] {
            let p = AccLagControllerParams {
                t_s,
                beta_c,
                ..base
            };
            assert!(AccLagSetup::build(&p).is_ok(), "T_s {t_s}, beta_c {beta_c}");
        }
    }
    for t_s in [1.0, 10.0] {
        let e = AccLagSetup::build(&AccLagControllerParams { t_s, ..base })
            .map(|_| ())
            .expect_err("refused")
            .to_string();
        assert!(e.starts_with("T_s") && e.contains("50 m/s"), "{e}");
        assert!(!e.contains('\n'), "one line: {e}");
    }
    // Half a second of dead time with the mass interval and the default beta_c.
    assert!(
        AccLagSetup::build(&AccLagControllerParams {
            a_lead_max: 10.0,
            input_delay: 0.5,
            ..base
        })
        .is_ok()
    );
}

#[test]
fn what_is_accepted_keeps_its_certificate_on_the_vehicle() {
    // The approach to a stopped lead from 25 m/s with 300 kg pushing the car on (the case long
    // holds used to lose): certified at every sample and h >= 0 on the vehicle plant, for the
    // periods and dead times now accepted.
    let z0 = |p: &AccLagControllerParams, v0: f64| {
        p.d_standstill + 2.0 * p.t_h * v0 + v0 * v0 / 4.0 + 10.0
    };
    for (t_s, delay) in [(0.2, 0.0), (0.5, 0.0), (0.1, 0.5), (0.01, 0.5)] {
        let p = AccLagControllerParams {
            t_s,
            input_delay: delay,
            v_d: 35.0,
            ..Default::default()
        };
        assert!(
            AccLagSetup::build(&p).is_ok(),
            "T_s {t_s}, dead time {delay} s"
        );
        let (lost, h) = unchecked_approach(&p, 25.0, z0(&p, 25.0), p.d_max);
        assert_eq!(
            lost, 0,
            "T_s {t_s}, dead time {delay} s: {lost} samples uncertified"
        );
        assert!(h >= 0.0, "T_s {t_s}, dead time {delay} s: min h {h}");
    }
}

/// A vehicle of this test's own, integrated by explicit Euler at 0.1 ms (the lag exactly) with
/// the lag, dead time and mass written out here: h >= 0 at every step.
fn own_vehicle_run(ctrl: &AccLagControllerParams, tau: f64, delay: f64, m: f64) -> (f64, bool) {
    let mut c = AccLagSetup::build(ctrl).expect("valid controller");
    let (g, dt) = (9.81, 1e-4);
    let per_sample = (ctrl.t_s / dt).round() as usize;
    let drag = |v: f64| 0.1 + 5.0 * v + 0.25 * v * v;
    let b_e = ctrl.braking_decel();
    let (mut v, mut z, mut v_l) = (30.0_f64, 100.0_f64, 30.0_f64);
    let mut force = drag(v);
    let mut pipeline = std::collections::VecDeque::new();
    let delay_ticks = (delay / dt).round() as usize;
    let mut target = force;
    let mut min_h = f64::INFINITY;
    let mut u = 0.0;
    for tick in 0..(25.0 / dt) as usize {
        let t = tick as f64 * dt;
        if tick % per_sample == 0 {
            u = c.step(t, &[v, z, v_l, force]).expect("sample").u;
        }
        pipeline.push_back(u);
        if pipeline.len() > delay_ticks {
            target = pipeline.pop_front().unwrap();
        }
        let sat = target.clamp(-m * g, m * g);
        let lead_accel = if t >= 5.0 && v_l > 0.0 { -9.0 } else { 0.0 };
        let mut accel = (force - drag(v)) / m;
        if v <= 0.0 && accel < 0.0 {
            accel = 0.0;
        }
        // The lag's exact response to a target held over the tick.
        force = sat + (force - sat) * (-dt / tau).exp();
        z += (v_l - v) * dt;
        v = (v + accel * dt).max(0.0);
        v_l = (v_l + lead_accel * dt).max(0.0);
        // The promise, its headway fading below v_fade.
        let headway = if v < ctrl.v_fade {
            v * v / ctrl.v_fade
        } else {
            v
        };
        let h = z - 2.0 - 1.8 * headway - v * v / (2.0 * b_e) + v_l * v_l / 18.0;
        min_h = min_h.min(h);
    }
    (min_h, c.certified())
}

#[test]
fn a_vehicle_integrated_independently_stays_safe_and_certified() {
    for (tau, delay, m) in [(0.2, 0.0, 1500.0), (0.5, 0.2, 2100.0), (0.35, 0.1, 1650.0)] {
        let ctrl = AccLagControllerParams {
            v_d: 35.0,
            input_delay: delay,
            ..Default::default()
        };
        let (min_h, certified) = own_vehicle_run(&ctrl, tau, delay, m);
        assert!(min_h >= 0.0, "lag {tau}, dead time {delay}: min h {min_h}");
        assert!(certified, "lag {tau}, dead time {delay}: not certified");
    }
}

#[test]
fn a_powertrain_outside_the_class_makes_the_run_uncertified() {
    for (what, tweak) in [
        ("lag above tau_max", (1.0, 0.0)),
        ("lag below tau_min", (0.1, 0.0)),
        ("dead time longer than declared", (0.3, 0.3)),
    ] {
        let (ctrl, mut veh) = emergency_stop();
        (veh.tau_act, veh.input_delay) = tweak;
        let r = simulate_pair::<AccLagSetup, AccVehicleLag>(&ctrl, &veh, 30.0).unwrap();
        assert!(!r.certified, "{what}: still certified");
    }
    // Gusts faster than dd_max: |d'| up to 2 pi 3 * 150 * 2 = 5655 kg/s.
    let (ctrl, mut veh) = emergency_stop();
    (veh.gust_amp, veh.gust_freq_max) = (150.0, 3.0);
    let r = simulate_pair::<AccLagSetup, AccVehicleLag>(&ctrl, &veh, 30.0).unwrap();
    assert!(!r.certified, "fast gusts: still certified");
}

#[test]
fn configurations_the_certificate_cannot_cover_are_refused_naming_the_parameter() {
    let base = AccLagControllerParams::default();
    let refused = |p: AccLagControllerParams, name: &str| {
        let err = p.validate().expect_err(name);
        // The typed error names a row of the table to change; its message names `name`.
        let table = <AccLagControllerParams as dobscc::params::Table>::table();
        assert!(
            dobscc::params::find(table, err.parameter()).is_some(),
            "{name}: the refusal names '{}', not a parameter",
            err.parameter()
        );
        let e = err.to_string();
        assert!(e.contains(name), "{name}: {e}");
        assert!(!e.contains('\n'), "one line: {e}");
    };
    refused(
        AccLagControllerParams {
            tau_min: 0.6,
            ..base
        },
        "tau_min",
    );
    refused(AccLagControllerParams { m: 1400.0, ..base }, "m_min");
    refused(
        AccLagControllerParams {
            input_delay: 0.015,
            ..base
        },
        "input_delay",
    );
    refused(
        AccLagControllerParams {
            input_delay: 1.0,
            ..base
        },
        "input_delay",
    );
    refused(
        AccLagControllerParams {
            tau_max: 9.0,
            ..base
        },
        "tau_max",
    );
    refused(AccLagControllerParams { mode: 1.0, ..base }, "mode");
    refused(
        AccLagControllerParams {
            d_max: 1600.0,
            xi_err0_max: 1600.0,
            ..base
        },
        "d_max",
    );
}

#[test]
fn a_measured_force_beyond_the_saturation_is_refused() {
    let mut c = AccLagSetup::build(&AccLagControllerParams::default()).unwrap();
    let e = c
        .step(0.0, &[20.0, 100.0, 14.0, 3e4])
        .unwrap_err()
        .to_string();
    assert!(e.contains("measured F") && e.contains("saturation"), "{e}");
    // A sample at a step other than T_s with a dead time.
    let p = AccLagControllerParams {
        input_delay: 0.2,
        ..Default::default()
    };
    let mut c = AccLagSetup::build(&p).unwrap();
    c.step(0.0, &[20.0, 100.0, 14.0, 200.0]).unwrap();
    let e = c
        .step(0.005, &[20.0, 100.0, 14.0, 200.0])
        .unwrap_err()
        .to_string();
    assert!(e.contains("T_s"), "{e}");
    // The bound over the commands in flight takes every hold to last T_s within the step
    // tolerance: a step just beyond it either way is refused, one inside it is taken.
    for (dt, taken) in [(0.01 * (1.0 + 2e-6), false), (0.01 * (1.0 - 2e-6), false)]
        .into_iter()
        .chain([(0.01 * (1.0 + 0.5e-6), true), (0.01 * (1.0 - 0.5e-6), true)])
    {
        let mut c = AccLagSetup::build(&p).unwrap();
        c.step(0.0, &[20.0, 100.0, 14.0, 200.0]).unwrap();
        let r = c.step(dt, &[20.0, 100.0, 14.0, 200.0]);
        assert_eq!(r.is_ok(), taken, "a step of {dt} s: {:?}", r.err());
    }
}

#[test]
fn the_vehicle_plant_saves_and_restores_its_commands_in_flight() {
    let p = AccVehicleLagParams {
        input_delay: 0.2,
        ..Default::default()
    };
    let mut a = AccVehicleLag::start(&p, 0.0);
    for k in 0..30 {
        PlantSetup::advance(&mut a, k as f64 * 0.01, 0.01, 1000.0 * (k % 7) as f64).unwrap();
    }
    let mut saved = Vec::new();
    a.save(&mut saved);
    let mut b = AccVehicleLag::start(&p, 0.0);
    b.load(&saved).unwrap();
    for k in 30..60 {
        let u = -500.0 * (k % 5) as f64;
        PlantSetup::advance(&mut a, k as f64 * 0.01, 0.01, u).unwrap();
        PlantSetup::advance(&mut b, k as f64 * 0.01, 0.01, u).unwrap();
    }
    assert_eq!(a.x, b.x);
    let mut bad = saved.clone();
    bad[8] += 1.0;
    assert!(b.load(&bad).is_err());
}

/// One in-class scenario drawn from `rng`: T_s, dead time, true lag and mass, grade, hills,
/// gusts, lead profile, speeds, and a starting gap inside the certificate's set.
fn in_class_draw(
    rng: &mut dobscc::model::check::Rng,
) -> (AccLagControllerParams, AccVehicleLagParams) {
    let t_s = [0.01, 0.05, 0.1][(rng.unit() * 3.0) as usize % 3];
    let delay = [0.0, 0.1, 0.2][(rng.unit() * 3.0) as usize % 3];
    let (v0, v_l0) = (rng.range(5.0, 30.0), rng.range(5.0, 30.0));
    let ctrl = AccLagControllerParams {
        t_s,
        input_delay: delay,
        v_d: 35.0,
        ..Default::default()
    };
    // The road's disturbance within the class: common::STEEP_ROADS.
    let veh = AccVehicleLagParams {
        v0,
        v_l0,
        z0: 20.0 + 2.5 * v0 + (v0 * v0 / 15.0 - v_l0 * v_l0 / 18.0).max(0.0) + 10.0 * delay / 0.2,
        ..road_vehicle(rng, delay, &common::STEEP_ROADS)
    };
    (ctrl, veh)
}

#[test]
fn a_seeded_sweep_of_in_class_runs_has_no_unsafe_and_no_uncertified_run() {
    let mut rng = dobscc::model::check::Rng::new(2026);
    for i in 0..40 {
        let (ctrl, veh) = in_class_draw(&mut rng);
        let what = format!("run {i}: {ctrl:?} {veh:?}");
        let r = simulate_pair::<AccLagSetup, AccVehicleLag>(&ctrl, &veh, 25.0)
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_certified_and_safe(&what, &ctrl, &veh, &r);
    }
}

/// The ACC's harmonic class with the mass known, where the hold bound takes d' from the
/// observer's forecast instead of dd_max: a 200 kg harmonic at 1 Hz of any amplitude and phase
/// on a grade within the 100 kg bias, any lag in the class, T_s and dead time drawn, leads
/// braking, stopping and going. Every run certified at every sample, h >= 0 at every sub-step,
/// the envelope and the decay of every certified hold as in the bounded-rate sweep.
#[test]
fn a_seeded_sweep_under_the_harmonic_class_with_a_known_mass_is_certified_and_safe() {
    let mut rng = dobscc::model::check::Rng::new(77);
    for i in 0..40 {
        let t_s = [0.01, 0.05, 0.1][(rng.unit() * 3.0) as usize % 3];
        let delay = [0.0, 0.1, 0.2, 0.5][(rng.unit() * 4.0) as usize % 4];
        let (v0, v_l0) = (rng.range(5.0, 30.0), rng.range(5.0, 30.0));
        let ctrl = AccLagControllerParams {
            t_s,
            input_delay: delay,
            v_d: 35.0,
            ..common::acc_class_known_mass()
        };
        let veh = AccVehicleLagParams {
            input_delay: delay,
            ..common::acc_class_vehicle(&mut rng, (v0, v_l0), 50.0 * delay)
        };
        let what = format!("run {i}: {ctrl:?} {veh:?}");
        let r = simulate_pair::<AccLagSetup, AccVehicleLag>(&ctrl, &veh, 25.0)
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_certified_and_safe(&what, &ctrl, &veh, &r);
    }
}

#[test]
fn without_a_lag_the_powertrain_controller_is_dobscc_acc() {
    use dobscc::plants::acc::{AccControllerParams, AccVehicle, AccVehicleParams};
    let acc_params = AccControllerParams::default();
    let lag_params = AccLagControllerParams {
        tau_min: 0.0,
        tau_max: 0.0,
        v_fade: 0.0,
        m_min: acc_params.m,
        m_max: acc_params.m,
        disturbance_model: 1.0,
        d_max: acc_params.d_max,
        d_bias_max: acc_params.d_bias_max,
        dd_max: acc_params.dd_max,
        xi_err0_max: acc_params.xi_err0_max,
        ..Default::default()
    };
    let mut acc = acc_params.build().unwrap();
    let mut lag = AccLagSetup::build(&lag_params).unwrap();
    let mut plant = AccVehicle::new(AccVehicleParams::emergency_stop());
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()));
    let mut t = 0.0;
    for k in 0..2500 {
        let (v, z, v_l) = (plant.x[1], plant.x[2], plant.lead_speed(t));
        let a = acc.step(t, v, z, v_l).unwrap();
        // F is ignored: a different value every sample.
        let b = lag.step(t, &[v, z, v_l, 100.0 * k as f64]).unwrap();
        for (name, x, y) in [
            ("u", a.u, b.u),
            ("u_bar", a.u_bar, b.u_bar),
            ("d_hat", a.d_hat, b.d_hat),
            ("h", a.h, b.h),
            ("h_cert", a.h_cert, b.h_cert),
            ("V", a.clf, b.clf),
            ("psi", a.psi, b.psi),
            ("e_bound", a.e_bound, b.e_bound),
        ] {
            assert!(close(x, y), "t = {t}: {name} {x} vs {y}");
        }
        assert_eq!(
            (a.qp_status, a.certified),
            (b.qp_status, b.certified),
            "t = {t}"
        );
        plant.advance(t, 0.01, b.u).unwrap();
        t += 0.01;
    }
    assert!(lag.certified());
    // Only one mass without a lag, and no lag that may be instantaneous.
    let e = AccLagControllerParams {
        m_min: 1500.0,
        ..lag_params
    }
    .validate()
    .unwrap_err();
    assert_eq!(e.parameter(), "m_min", "{e}");
    let e = AccLagControllerParams {
        tau_min: 0.0,
        ..Default::default()
    }
    .validate()
    .unwrap_err();
    assert_eq!(e.parameter(), "tau_min", "{e}");
    // The ACC's headway does not fade.
    let e = AccLagControllerParams {
        v_fade: 2.0,
        ..lag_params
    }
    .validate()
    .unwrap_err();
    assert_eq!(e.parameter(), "v_fade", "{e}");
}

/// The ARCH-COMP AINNCS adaptive cruise control benchmark's plant, integrated here (RK4 at
/// 1 ms): `x' = v, v' = g, g' = -2 g + 2 a - mu v^2` for both cars, mu = 1e-4, the lead at
/// a = -2 m/s^2 (held at rest once stopped), control period 0.1 s, the spec
/// `x_rel >= 10 + 1.4 v_ego`. Per unit mass, with `F = m g_ego` measured: a lag of 0.5 s with its
/// drag inside (`f2_lag = m mu`). Returns the smallest spec margin and whether every sample
/// was certified.
fn arch_comp_run(
    ctrl: &AccLagControllerParams,
    x_lead: f64,
    v_lead: f64,
    x_ego: f64,
    v_ego: f64,
) -> (f64, bool) {
    let mu = 1e-4;
    let mut c = AccLagSetup::build(ctrl).expect("valid controller");
    let rhs = |y: &[f64; 6], a_ego: f64| {
        let lead_stopped = y[1] <= 0.0 && y[2] <= 0.0;
        let lead = if lead_stopped {
            [0.0, 0.0, 0.0]
        } else {
            [y[1], y[2], -2.0 * y[2] + 2.0 * -2.0 - mu * y[1] * y[1]]
        };
        [
            lead[0],
            lead[1],
            lead[2],
            y[4],
            y[5],
            -2.0 * y[5] + 2.0 * a_ego - mu * y[4] * y[4],
        ]
    };
    let mut y = [x_lead, v_lead, 0.0, x_ego, v_ego, 0.0];
    let (dt, per_sample) = (1e-3, 100);
    let mut margin = f64::INFINITY;
    let mut certified = true;
    let mut a_ego = 0.0;
    for tick in 0..60_000 {
        if tick % per_sample == 0 {
            let t = tick as f64 * dt;
            let out = c
                .step(t, &[y[4], y[0] - y[3], y[1].max(0.0), ctrl.m * y[5]])
                .expect("sample");
            certified &= out.certified && out.qp_status == dobscc::qp::QpStatus::Solved;
            a_ego = out.u / ctrl.m;
        }
        let add = |a: &[f64; 6], k: &[f64; 6], h: f64| core::array::from_fn(|i| a[i] + h * k[i]);
        let k1 = rhs(&y, a_ego);
        let k2 = rhs(&add(&y, &k1, dt / 2.0), a_ego);
        let k3 = rhs(&add(&y, &k2, dt / 2.0), a_ego);
        let k4 = rhs(&add(&y, &k3, dt), a_ego);
        y = core::array::from_fn(|i| y[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        if y[1] < 0.0 {
            (y[1], y[2]) = (0.0, 0.0);
        }
        margin = margin.min((y[0] - y[3]) - (10.0 + 1.4 * y[4]));
    }
    (margin, certified)
}

#[test]
fn the_arch_comp_acc_benchmark_is_certified_over_its_initial_set_and_holds_its_spec_for_60_s() {
    let m = 1.0;
    let ctrl = AccLagControllerParams {
        t_s: 0.1,
        m,
        m_min: m,
        m_max: m,
        f0: 0.0,
        f1: 0.0,
        f2: 0.0,
        f2_lag: m * 1e-4,
        tau_min: 0.5,
        tau_max: 0.5,
        d_max: 0.0,
        dd_max: 0.0,
        xi_err0_max: 0.0,
        d_standstill: 10.0,
        // The benchmark's spec is a linear headway, 10 + 1.4 v: no fade.
        v_fade: 0.0,
        t_h: 1.4,
        v_d: 30.0,
        // The benchmark's gains scaled to a unit mass: the ACC's injection s g2.
        l_1: 3363.9 / 1650.0,
        l_2: 16819.5 / 1650.0,
        h_weight: 2.0,
        ..Default::default()
    };
    let mut runs = 0;
    for x_lead in [90.0, 110.0] {
        for v_lead in [32.0, 32.2] {
            for x_ego in [10.0, 11.0] {
                for v_ego in [30.0, 30.2] {
                    let (margin, certified) = arch_comp_run(&ctrl, x_lead, v_lead, x_ego, v_ego);
                    let what =
                        format!("x_lead {x_lead}, v_lead {v_lead}, x_ego {x_ego}, v_ego {v_ego}");
                    assert!(certified, "{what}: not certified");
                    assert!(margin >= 0.0, "{what}: spec margin {margin}");
                    runs += 1;
                }
            }
        }
    }
    let (margin, certified) = arch_comp_run(&ctrl, 100.0, 32.1, 10.5, 30.1);
    assert!(certified && margin >= 0.0, "centre: {margin}");
    assert_eq!(runs, 16);
}

/// In-class runs without a dead time under a random sequence of communication steps in
/// (0, T_s] (a master that steps irregularly): certified at every sample, the envelope around
/// the lumped disturbance, each step's decay with psi, h >= 0 at every sub-step of the vehicle.
#[test]
fn in_class_runs_under_random_step_sequences_stay_certified_and_safe() {
    let mut rng = dobscc::model::check::Rng::new(77);
    let mut runs = 0;
    while runs < 12 {
        let (mut ctrl, mut veh) = in_class_draw(&mut rng);
        if ctrl.input_delay > 0.0 {
            continue;
        }
        (ctrl.input_delay, veh.input_delay) = (0.0, 0.0);
        assert_safe_under_random_steps(runs, &ctrl, &veh, &mut rng);
        runs += 1;
    }
}

/// The same under the harmonic class with a known mass (the hold bound takes d' from the
/// observer's forecast), with a latency of one sample: the window then starts anywhere in
/// (0, T_s] after the sample, not at T_s.
#[test]
fn harmonic_runs_with_a_known_mass_under_random_steps_and_a_latency_stay_certified_and_safe() {
    let mut rng = dobscc::model::check::Rng::new(78);
    for run in 0..12 {
        let (v0, v_l0) = (rng.range(5.0, 30.0), rng.range(5.0, 30.0));
        let ctrl = AccLagControllerParams {
            t_s: [0.01, 0.05, 0.1][run % 3],
            latency_steps: (run % 2) as f64,
            v_d: 35.0,
            ..common::acc_class_known_mass()
        };
        let veh = common::acc_class_vehicle(&mut rng, (v0, v_l0), 0.0);
        assert_safe_under_random_steps(run, &ctrl, &veh, &mut rng);
    }
}

/// A 20 s run whose master steps anywhere in (0.05, 1] T_s: certified at every sample, the
/// envelope around the lumped disturbance, every step above its certificate's decay, h >= 0.
fn assert_safe_under_random_steps(
    run: usize,
    ctrl: &AccLagControllerParams,
    veh: &AccVehicleLagParams,
    rng: &mut dobscc::model::check::Rng,
) {
    let mut c = AccLagSetup::build(ctrl).expect("valid controller");
    let mut plant = AccVehicleLag::start(veh, 0.0);
    let outputs = AccVehicleLag::outputs();
    let read =
        |p: &AccVehicleLag, name: &str| (outputs.iter().find(|o| o.name == name).unwrap().get)(p);
    let (mut t, mut min_h) = (0.0, f64::INFINITY);
    while t < 20.0 {
        let measured = ["v", "z", "v_l", "F"].map(|n| read(&plant, n));
        let out = c
            .step(t, &measured)
            .unwrap_or_else(|e| panic!("run {run} at t = {t}: {e}"));
        assert!(
            out.certified && out.qp_status == dobscc::qp::QpStatus::Solved,
            "run {run}: not certified at t = {t}: {ctrl:?} {veh:?}"
        );
        // The envelope around the disturbance the nominal mass sees.
        let (v, f, d) = (measured[0], measured[3], plant.true_disturbance());
        let a = (f - (veh.f0 + veh.f1 * v + veh.f2 * v * v) + veh.g * d) / veh.m;
        let a = if v <= 0.0 && a < 0.0 { 0.0 } else { a };
        let lumped = d + (ctrl.m - veh.m) * a / veh.g;
        assert!(
            (lumped - out.d_hat).abs() <= out.e_bound * (1.0 + 1e-9) + 1e-9,
            "run {run} at t = {t}: |d~ - d_hat| above e_bound {}",
            out.e_bound
        );
        let dt = ctrl.t_s * rng.range(0.05, 1.0);
        PlantSetup::advance(&mut plant, t, dt, out.u).unwrap();
        // The hold keeps h' + beta_c h >= psi over the step that was taken (any part of the
        // window): h above f(s) = h_cert e^(-beta_c s) + psi / beta_c (1 - e^(-beta_c s)).
        let decay = (-ctrl.beta_c * dt).exp();
        let f_end = out.h_cert * decay + out.psi / ctrl.beta_c * (1.0 - decay);
        let tol = 1e-9 * (1.0 + out.h_cert.abs() + f_end.abs());
        if ctrl.latency_steps == 0.0 {
            assert!(
                read(&plant, "h") >= f_end - tol
                    && read(&plant, "h_min") >= out.h_cert.min(f_end) - tol,
                "run {run}: the step from t = {t} fell below its certificate's decay"
            );
        }
        min_h = min_h.min(read(&plant, "h_min"));
        t += dt;
    }
    assert!(min_h >= 0.0, "run {run}: min h {min_h}");
}

#[test]
fn where_no_set_can_be_kept_the_fallback_is_full_braking_of_the_heaviest_car() {
    // Outside the class: the lead brakes at 30 m/s^2 (a_lead_max = 9) 50 m ahead of a
    // follower certified at 15 m/s that may brake at only 0.5 g, with no headway (h = h_c).
    // The set kept for this lead is lost and the fallback applies: the command that saturates
    // every car of [m_min, m_max] at its full braking, -c_d m_max g, written out here.
    let ctrl = AccLagControllerParams {
        c_d: 0.5,
        t_h: 0.0,
        ..Default::default()
    };
    let veh = AccVehicleLagParams {
        c_d: 0.5,
        t_h: 0.0,
        v0: 15.0,
        v_l0: 15.0,
        z0: 50.0,
        lead_profile: 1.0,
        brake_t0: 2.0,
        brake_decel: 30.0,
        ..Default::default()
    };
    let r = simulate_pair::<AccLagSetup, AccVehicleLag>(&ctrl, &veh, 10.0).unwrap();
    common::assert_fallbacks_are(&r, -0.5 * ctrl.m_max * ctrl.g);
}

/// What the lag and the dead time cost at cruise: behind a lead at 30 m/s (the mass known,
/// tau_max 0.5 s, d = 0) the steady gap is at most the lag-free controller's plus the distance
/// driven during tau_max and the dead time plus 1.5 m. The set pays the disturbance's rate only
/// while the force is in flight; the first version of it, which paid the rate over the whole
/// stop, left 94.74 m against the 90.95 m allowed.
#[test]
fn at_cruise_the_lag_and_the_dead_time_cost_what_the_car_drives_in_them() {
    let ctrl = AccLagControllerParams {
        v_d: 35.0,
        m_min: 1650.0,
        m_max: 1650.0,
        ..Default::default()
    };
    let veh = AccVehicleLagParams {
        v0: 30.0,
        v_l0: 30.0,
        z0: 100.0,
        ..Default::default()
    };
    let steady_gap = |ctrl: &AccLagControllerParams, veh: &AccVehicleLagParams| {
        let r = simulate_pair::<AccLagSetup, AccVehicleLag>(ctrl, veh, 80.0).unwrap();
        assert!(r.certified && r.uncertified == 0, "{ctrl:?}");
        let (v, z) = (column(&r, "v"), column(&r, "z"));
        assert!(
            (r.plant_final[v] - 30.0).abs() < 0.05,
            "not at the lead's speed"
        );
        r.plant_final[z]
    };
    let lag_free = steady_gap(
        &AccLagControllerParams {
            tau_min: 0.0,
            tau_max: 0.0,
            v_fade: 0.0,
            ..ctrl
        },
        &AccVehicleLagParams {
            tau_act: 0.0,
            ..veh
        },
    );
    for delay in [0.0, 0.2] {
        let gap = steady_gap(
            &AccLagControllerParams {
                input_delay: delay,
                ..ctrl
            },
            &AccVehicleLagParams {
                input_delay: delay,
                ..veh
            },
        );
        let allowed = lag_free + 30.0 * (ctrl.tau_max + delay) + 1.5;
        assert!(
            gap <= allowed,
            "dead time {delay} s: steady gap {gap} m, allowed {allowed} m (lag-free {lag_free} m)"
        );
    }
}

/// What a known 0.3 s lag costs behind a 14 m/s lead (the mass known, from x0 = [0, 20, 100],
/// the gap at 20 s): at most the distance driven in the lag plus 1.5 m over DobsccAcc's gap in
/// its default run, under the bounded-rate class and under the ACC's own (a 200 kg harmonic at
/// 1 Hz on a bias within 100 kg, dd_max 1257 kg/s). Under the harmonic the observer forecasts
/// d' and the quadrature bound follows the force's actual pull; before both the harmonic cost
/// +7.09 m against the +5.7 m allowed.
#[test]
fn behind_a_14_m_s_lead_a_known_lag_costs_the_distance_driven_in_it_under_either_class() {
    use dobscc::plants::acc::{AccControllerParams, AccPlant, AccSetup, AccVehicleParams};
    let acc = simulate_pair::<AccSetup, AccPlant>(
        &AccControllerParams::default(),
        &AccVehicleParams::default(),
        20.0,
    )
    .unwrap();
    assert!(acc.certified && acc.uncertified == 0);
    let acc_gap = acc.plant_final[column(&acc, "z")];
    let known = AccLagControllerParams {
        m_min: 1650.0,
        m_max: 1650.0,
        tau_min: 0.3,
        tau_max: 0.3,
        ..Default::default()
    };
    let veh = AccVehicleLagParams {
        m_min: 1650.0,
        tau_act: 0.3,
        ..Default::default()
    };
    let harmonic = (
        AccLagControllerParams {
            tau_min: 0.3,
            tau_max: 0.3,
            ..common::acc_class_known_mass()
        },
        AccVehicleLagParams {
            dist_amp: 200.0,
            d_max: 300.0,
            ..veh
        },
    );
    for (name, (ctrl, veh)) in [("bounded rate", (known, veh)), ("harmonic", harmonic)] {
        let r = simulate_pair::<AccLagSetup, AccVehicleLag>(&ctrl, &veh, 20.0).unwrap();
        assert!(r.certified && r.uncertified == 0, "{name}: not certified");
        let h_min = column(&r, "h_min");
        assert!(r.plant_min[h_min] >= 0.0, "{name}: h < 0 between samples");
        let gap = r.plant_final[column(&r, "z")];
        let allowed = acc_gap + 14.0 * ctrl.tau_max + 1.5;
        assert!(
            gap <= allowed,
            "{name}: steady gap {gap} m, allowed {allowed} m (DobsccAcc {acc_gap} m)"
        );
    }
}
