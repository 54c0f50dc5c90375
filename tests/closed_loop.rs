//! The native closed loop reproduces what the paper says about its ACC example (Section V): these
//! runs use the paper's barrier (30) and harmonic disturbance model.

mod common;

use dobscc::model::ControlAffine;
use dobscc::plants::acc::{AccControllerParams, AccVehicleParams};
use dobscc::plants::acc::{SimResult, simulate};
use dobscc::qp::QpStatus;

fn run(
    mode: f64,
    t_s: f64,
    tweak: impl FnOnce(&mut AccControllerParams, &mut AccVehicleParams),
) -> SimResult {
    let mut c = AccControllerParams {
        mode,
        t_s,
        ..AccControllerParams::paper()
    };
    let mut v = AccVehicleParams::paper();
    tweak(&mut c, &mut v);
    simulate(&c, &v, 20.0).expect("simulation runs")
}

fn u_bounds() -> (f64, f64) {
    AccControllerParams::default().model().input_bounds()
}

#[test]
fn scc_leaves_the_safe_set_under_the_paper_disturbance() {
    let r = run(0.0, 0.01, |_, _| {});
    assert!(
        r.summary.min_h < -0.3 && r.summary.min_h > -0.45,
        "min h {}",
        r.summary.min_h
    );
    assert!(
        r.summary.t_min_h > 6.0,
        "first violation once the follower closes in"
    );
}

#[test]
fn sampled_dobscc_stays_safe_between_samples() {
    let (u_min, u_max) = u_bounds();
    for t_s in [0.01, 0.05, 0.1] {
        let r = run(2.0, t_s, |_, _| {});
        let s = &r.summary;
        // h_min is over every RK4 sub-step point of each hold, not only the samples.
        assert!(
            s.min_h >= 0.0,
            "T_s = {t_s}: min h between samples {}",
            s.min_h
        );
        assert!(r.rows.iter().all(|row| row.h_min >= 0.0));
        assert!(
            s.u_min >= u_min - 1e-9 && s.u_max <= u_max + 1e-9,
            "T_s = {t_s}: u out of bounds"
        );
        assert!(
            r.rows
                .iter()
                .all(|row| row.u.is_finite() && row.u_bar.is_finite() && row.phi.is_finite())
        );
        assert_eq!(
            s.e_bound_violations, 0,
            "T_s = {t_s}: observer error exceeded its certified bound"
        );
        // Every certified hold keeps h' + beta_c h >= 0 on the sub-steps.
        assert!(
            s.min_decay_margin >= -1e-12,
            "T_s = {t_s}: a certified hold fell below h_k exp(-beta_c t) by {}",
            s.min_decay_margin
        );
    }
    let r = run(2.0, 0.01, |_, _| {});
    assert!(
        (r.summary.final_v - 14.0).abs() < 0.1,
        "final v {}",
        r.summary.final_v
    );
}

#[test]
fn continuous_constraint_dips_below_zero_without_the_margin() {
    // The paper's continuous constraint (13) held by a sampler is not safe between samples.
    for (t_s, lo) in [(0.01, -0.02), (0.001, -0.002)] {
        let r = run(1.0, t_s, |_, _| {});
        assert!(
            r.summary.min_h < 0.0 && r.summary.min_h > lo,
            "T_s = {t_s}: min h {}",
            r.summary.min_h
        );
    }
}

#[test]
fn theorem1_precondition_fails_at_zero_estimate_and_holds_with_a_good_one() {
    // Mode 1, the paper as published: h(x0) = 62.17, beta e(0)^2 / 2 = 66.67.
    let r = run(1.0, 0.01, |_, _| {});
    assert!(
        (r.summary.he0_paper - (62.1651 - 66.6667)).abs() < 1e-3,
        "{}",
        r.summary.he0_paper
    );
    assert!(!r.summary.certified && r.summary.he0 < 0.0);
    let r = run(1.0, 0.01, |c, _| {
        c.xi_hat0_1 = 200.0;
        c.xi_err0_max = 10.0;
    });
    assert!(
        r.summary.certified && r.summary.he0 > 0.0,
        "h_e(x0, 0) = {}",
        r.summary.he0
    );
    assert!(r.summary.he0_paper > 62.0);
    assert_eq!(r.summary.e_bound_violations, 0);
}

#[test]
fn sampled_dobscc_needs_no_precondition_on_h_e() {
    // Mode 2's linear certificate: h(x0) >= 0 and a feasible QP suffice, with e(0) = 200.
    let r = run(2.0, 0.01, |_, _| {});
    assert!(r.summary.he0 < 0.0, "h_e(x0, 0) = {}", r.summary.he0);
    assert!(r.summary.certified);
    assert_eq!(r.summary.qp_infeasible_steps, 0);
}

#[test]
fn demo_configuration_matches_the_reference_numbers() {
    // c_a = c_d = 0.3, no disturbance, SCC, T = 0.02 s (the widely used MATLAB ACC demo configuration).
    let r = run(0.0, 0.02, |c, v| {
        c.c_a = 0.3;
        c.c_d = 0.3;
        v.c_d = 0.3;
        v.dist_amp = 0.0;
    });
    let s = &r.summary;
    let first: Vec<f64> = r
        .rows
        .iter()
        .take_while(|row| row.t < 0.2 - 1e-9)
        .map(|row| row.u)
        .collect();
    assert_eq!(first.len(), 10);
    assert!(
        first.iter().all(|u| (u - 4855.95).abs() < 1e-6),
        "u at the upper bound for 0.2 s: {first:?}"
    );
    assert!((s.final_v - 14.015).abs() < 2e-3, "final v {}", s.final_v);
    assert!((s.final_z - 25.23).abs() < 1e-2, "final z {}", s.final_z);
    assert!((s.u_min - -2627.5).abs() < 1.0, "min u {}", s.u_min);
    let t_cbf = s.t_cbf_active.expect("CBF becomes active");
    assert!((t_cbf - 5.18).abs() < 0.021, "CBF active from {t_cbf}");
    assert!(s.min_h >= 0.0 && s.min_h < 1e-3, "min h {}", s.min_h);
}

#[test]
fn infeasible_qp_applies_the_fallback_and_flags_it() {
    // The leader brakes at 12 m/s^2 from t = 2 s (beyond a_lead_max = 3) 25 m ahead while the
    // follower may brake at only 0.5 g: the collision barrier the controller keeps for this
    // lead (the paper's barrier without its lookahead) is lost too.
    let (u_min, _) = u_bounds();
    let r = run(2.0, 0.01, |c, v| {
        v.lead_profile = 1.0;
        v.brake_t0 = 2.0;
        v.brake_decel = 12.0;
        v.v_l_min = 0.0;
        v.z0 = 25.0;
        c.c_d = 0.5;
        v.c_d = 0.5;
    });
    let infeasible: Vec<_> = r
        .rows
        .iter()
        .filter(|row| row.qp_status == QpStatus::Infeasible)
        .collect();
    assert!(
        !infeasible.is_empty(),
        "the scenario must make the QP infeasible"
    );
    assert_eq!(r.summary.qp_infeasible_steps, infeasible.len());
    for row in infeasible {
        assert!(row.u.is_finite() && row.delta.is_finite());
        // Fallback: the input that maximises h' is full braking of the applied input.
        assert!(
            (row.u - u_min * 0.5).abs() < 1e-6,
            "fallback u {} at t = {}",
            row.u,
            row.t
        );
    }
}

#[test]
fn observer_error_decays_at_the_rate_of_9() {
    let r = run(2.0, 0.01, |_, _| {});
    let env = |lo: f64, hi: f64| {
        r.rows
            .iter()
            .filter(|row| row.t >= lo && row.t < hi)
            .map(|row| (row.dtheta - row.d_hat).abs())
            .fold(0.0, f64::max)
    };
    // Envelope over a 1 Hz period shrinks by exp(-beta_e * 0.5 s) = exp(-5) between windows.
    let rate = (env(0.0, 0.3) / env(0.5, 0.8)).ln() / 0.5;
    assert!((rate - 10.0).abs() < 1.5, "envelope decay rate {rate}");
    assert!(
        r.summary.max_abs_e_after_2s < 1e-3,
        "error floor {}",
        r.summary.max_abs_e_after_2s
    );
}

#[test]
fn model_mismatch_shows_in_the_estimate_and_stays_safe_here() {
    // A vehicle 9% heavier than the controller assumes: the mismatch m v' enters as a
    // disturbance the harmonic model does not contain, so the estimate no longer converges
    // to dtheta, yet min h stays >= 0 in this scenario (outside the certified class).
    let nominal = run(2.0, 0.01, |_, _| {});
    let heavy = run(2.0, 0.01, |_, v| v.m = 1800.0);
    assert_eq!(heavy.rows.len(), 2000);
    assert!(heavy.summary.min_h >= 0.0, "min h {}", heavy.summary.min_h);
    assert!(
        heavy.summary.max_abs_e_after_2s > 100.0 * nominal.summary.max_abs_e_after_2s,
        "mismatch visible in the estimation error: {} vs {}",
        heavy.summary.max_abs_e_after_2s,
        nominal.summary.max_abs_e_after_2s
    );
}

#[test]
fn min_h_between_samples_is_resolved_by_the_plant_substeps() {
    // h_min comes from RK4 sub-step points; a 25x finer grid finds the same minimum, so the
    // safety claim is about the continuous trajectory, not the grid.
    let coarse = run(2.0, 0.01, |_, _| {});
    let fine = run(2.0, 0.01, |_, v| v.max_substep = 2e-5);
    assert!(fine.summary.min_h >= 0.0);
    assert!(
        (coarse.summary.min_h - fine.summary.min_h).abs() < 1e-6,
        "{} vs {}",
        coarse.summary.min_h,
        fine.summary.min_h
    );
}

#[test]
fn latency_one_covers_an_input_applied_one_step_late() {
    // latency_steps = 1: the native loop applies each command one period late (as a Jacobi
    // master does); the margin over 2 T keeps h >= 0 between samples, up to T = 0.1 s.
    for t_s in [0.01, 0.05, 0.1] {
        let r = run(2.0, t_s, |c, _| c.latency_steps = 1.0);
        assert!(r.summary.min_h >= 0.0, "T_s = {t_s}: {}", r.summary.min_h);
        assert_eq!(r.summary.e_bound_violations, 0);
    }
}

/// The envelope's rebases in closed loop: a master that steps irregularly (every step a random
/// fraction of T_s) shapes each hold's error map differently, the product of the maps becomes
/// ill-conditioned and the envelope rebases (once in these 120 s runs; the envelope's algebra
/// through many rebases is held to the exact worst case in the observer's unit tests); the
/// paper's harmonic (Q = 2) and its bias plus harmonic (Q = 3). At every sample the envelope holds |d - d_hat|, the sample is certified and
/// h stays >= 0 at the vehicle's sub-steps.
#[test]
fn irregular_steps_rebase_the_envelope_and_it_still_holds_the_error() {
    use dobscc::contract::DobsccController;
    use dobscc::model::check::Rng;
    use dobscc::plants::acc::{AccPlant, AccSetup};
    use dobscc::setup::{ControllerSetup, PlantSetup, SampledController};
    for (k, exo_bias) in [0.0, 1.0].into_iter().enumerate() {
        let ctrl = AccControllerParams {
            exo_bias,
            d_bias_max: 50.0 * exo_bias,
            ..AccControllerParams::paper()
        };
        let veh = AccVehicleParams {
            dist_bias: 40.0 * exo_bias,
            ..AccVehicleParams::paper()
        };
        const T_END: f64 = 120.0;
        let mut c = AccSetup::build(&ctrl).expect("controller");
        let mut plant = <AccPlant as PlantSetup>::start(&veh, 0.0);
        let outputs = <AccPlant as PlantSetup>::outputs();
        let read =
            |p: &AccPlant, name: &str| (outputs.iter().find(|o| o.name == name).unwrap().get)(p);
        let mut rng = Rng::new(40 + k as u64);
        let (mut t, mut rebases, mut samples) = (0.0, 0, 0);
        let sqrt_q = |q: usize| (q as f64).sqrt();
        while t < T_END {
            let measured = ["v", "z", "v_l"].map(|n| read(&plant, n));
            let out = SampledController::step(&mut c, t, &measured)
                .unwrap_or_else(|e| panic!("at t = {t}: {e}"));
            let e = (plant.vehicle.disturbance(t) - out.d_hat).abs();
            assert!(
                e <= out.e_bound * (1.0 + 1e-9) + 1e-9,
                "bias {exo_bias}, t = {t}: |d - d_hat| = {e} above e_bound {}",
                out.e_bound
            );
            assert!(out.certified, "bias {exo_bias}: not certified at t = {t}");
            // A rebase leaves m_hat = I / sqrt(Q) exactly (as the first sample's envelope).
            rebases += (samples > 0) as usize
                * match &c {
                    DobsccController::Harmonic(c) => {
                        let m = c.snapshot().envelope.m_hat * sqrt_q(2);
                        m.is_identity(0.0) as usize
                    }
                    DobsccController::BiasHarmonic(c) => {
                        let m = c.snapshot().envelope.m_hat * sqrt_q(3);
                        m.is_identity(0.0) as usize
                    }
                    DobsccController::BoundedRate(_) => 0,
                };
            let dt = ctrl.t_s * rng.range(0.05, 1.0);
            PlantSetup::advance(&mut plant, t, dt, out.u).unwrap();
            assert!(
                read(&plant, "h_min") >= 0.0,
                "bias {exo_bias}: h < 0 after t = {t}"
            );
            t += dt;
            samples += 1;
        }
        assert!(
            rebases >= 1 && samples > 20_000,
            "bias {exo_bias}: {rebases} rebases in {samples} samples"
        );
    }
}

/// DobsccAcc's fallback, exercised: outside the class (the lead brakes at 30 m/s^2, a_lead_max
/// is 9) a follower with no headway term that may brake at only 0.5 g loses the set kept for
/// this lead. Where no input is certified the command is the model's safest input, full
/// braking `-c_d m g`, written out here.
#[test]
fn where_no_set_can_be_kept_the_fallback_is_full_braking() {
    use dobscc::plants::acc::{AccPlant, AccSetup};
    use dobscc::sim::simulate_pair;
    let ctrl = AccControllerParams {
        c_d: 0.5,
        t_h: 0.0,
        ..AccControllerParams::default()
    };
    let veh = AccVehicleParams {
        c_d: 0.5,
        t_h: 0.0,
        v0: 15.0,
        v_l0: 15.0,
        z0: 50.0,
        lead_profile: 1.0,
        brake_t0: 2.0,
        brake_decel: 30.0,
        ..AccVehicleParams::default()
    };
    let r = simulate_pair::<AccSetup, AccPlant>(&ctrl, &veh, 10.0).unwrap();
    common::assert_fallbacks_are(&r, -0.5 * ctrl.m * ctrl.g);
}
