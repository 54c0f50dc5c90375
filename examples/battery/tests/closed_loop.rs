//! The second worked example of docs/own-model.md, end to end: its derived bounds close over
//! the declared operating region at every accepted T_s and hold on sampled holds there, the
//! build check refuses a T_s they do not close at (naming T_s and a period that works), and the
//! closed loop keeps T <= T_max between samples under a bounded-rate ambient, certified at every
//! sample, and certifies again after a start outside the safe set.

use battery_pack::{Battery, BatteryParams, BatterySetup, PackParams, PackPlant};
use dobscc::contract::Plant;
use dobscc::model::ControlAffine;
use dobscc::model::check::sample_hold_bounds;
use dobscc::nalgebra::SVector;
use dobscc::setup::ControllerSetup;
use dobscc::sim::{PairResult, simulate_pair};

fn column(run: &PairResult, name: &str) -> Vec<f64> {
    let i = run.columns.iter().position(|c| c == name).expect(name) - 1;
    let plant = run.rows[0].plant.len();
    run.rows
        .iter()
        .map(|r| {
            if i < plant {
                r.plant[i]
            } else {
                r.controller[i - plant]
            }
        })
        .collect()
}

/// The largest T_s the build check accepts, and the controller refuses the next one up.
fn largest_accepted(p: &BatteryParams) -> f64 {
    let model = Battery::model(p);
    let start = (&SVector::from([p.t_max]), &0.0);
    match model.hold_bounds_close(10.0, (p.d_max, p.dd_max), start) {
        Ok(()) => 10.0,
        Err(longest) => longest,
    }
}

#[test]
fn the_derived_bounds_close_and_hold_over_the_region_at_the_largest_accepted_period() {
    let p = BatteryParams::default();
    let t_s = largest_accepted(&p);
    assert!(
        t_s >= p.t_s,
        "the default T_s = {} must be accepted, largest {t_s}",
        p.t_s
    );
    let model = Battery::model(&p);
    let (lo, hi) = (p.t_low, p.t_max);
    for period in [p.t_s, t_s] {
        let r = sample_hold_bounds(&model, period, (p.d_max, p.dd_max), 400, 3, |rng| {
            (SVector::from([rng.range(lo, hi)]), 0.0)
        });
        println!("battery, T = {period} s: {r:?}");
        assert_eq!(r.unbounded, 0, "T = {period}: {r:?}");
        assert_eq!(
            (r.hold_violations, r.curvature_violations),
            (0, 0),
            "T = {period}: {r:?}"
        );
    }
}

#[test]
fn a_period_whose_holds_do_not_close_is_refused_naming_t_s_and_the_period_that_works() {
    // A pack that heats itself strongly: its holds from the region stop closing at a few
    // seconds.
    let hot = BatteryParams {
        q0: 7.8e12,
        u_max: 1e6,
        ..BatteryParams::default()
    };
    let longest = largest_accepted(&hot);
    assert!(longest > 0.0 && longest < 10.0, "{longest}");
    let refused = BatteryParams {
        t_s: (longest * 2.0).min(10.0),
        ..hot
    };
    let err = BatterySetup::build(&refused)
        .map(|_| ())
        .expect_err("refused when built")
        .to_string();
    assert!(err.contains("T_s"), "{err}");
    let advised: f64 = err
        .split("the longest period whose holds close is ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no advice in {err}"));
    // The advice is accepted when followed, and its closed loop is certified.
    let followed = BatteryParams {
        t_s: advised,
        ..hot
    };
    BatterySetup::build(&followed).expect("the advised T_s is accepted");
    let run = simulate_pair::<BatterySetup, PackPlant>(
        &followed,
        &PackParams {
            t0: 310.0,
            ..PackParams::default()
        },
        200.0,
    )
    .expect("the advised T_s runs");
    assert!(run.certified, "T_s = {advised}");
}

#[test]
fn the_pack_stays_below_its_limit_between_samples_under_a_moving_ambient() {
    let p = BatteryParams::default();
    let plant = PackParams {
        t0: 305.0,
        dist_bias: 2.0,
        ..PackParams::default()
    };
    for t_s in [1.0, largest_accepted(&p).min(5.0)] {
        let ctrl = BatteryParams { t_s, ..p };
        let run = simulate_pair::<BatterySetup, PackPlant>(&ctrl, &plant, 1000.0 * t_s.max(1.0))
            .unwrap_or_else(|e| panic!("T_s = {t_s}: {e}"));
        let h_min = column(&run, "h_min");
        let peak = column(&run, "T_peak").into_iter().fold(f64::MIN, f64::max);
        let last = *column(&run, "T").last().unwrap();
        println!(
            "battery, T_s = {t_s} s: peak {peak:.4} K (limit {} K), final {last:.4} K, min h between samples {:.4} K",
            ctrl.t_max,
            h_min.iter().fold(f64::MAX, |a, &b| a.min(b))
        );
        assert!(run.certified && run.fallbacks == 0, "T_s = {t_s}");
        assert!(h_min.iter().all(|&h| h >= 0.0), "T_s = {t_s}");
        assert!(peak <= ctrl.t_max, "T_s = {t_s}: peak {peak}");
        // It is held near the limit (the reference lies above it).
        assert!(ctrl.t_max - last < 1.0, "T_s = {t_s}: final {last}");
        assert_eq!(run.e_bound_violations, 0, "T_s = {t_s}");
    }
}

#[test]
fn a_start_above_the_limit_is_not_certified_until_it_is_back_then_certified_again() {
    let p = BatteryParams::default();
    let plant = PackParams {
        t0: p.t_max + 2.0,
        ..PackParams::default()
    };
    let run = simulate_pair::<BatterySetup, PackPlant>(&p, &plant, 1000.0).expect("runs");
    let ok = column(&run, "precondition_ok");
    let h = column(&run, "h");
    assert_eq!(ok[0], 0.0, "h < 0 at the start is never certified");
    let back = ok.iter().position(|&c| c == 1.0).expect("certified again");
    assert!(h[..back].iter().any(|&h| h < 0.0));
    assert!(h[back] >= 0.0, "certified only inside the safe set");
    assert!(
        ok[back..].iter().all(|&c| c == 1.0),
        "and from then on at every sample"
    );
    assert!(!run.certified, "the run as a whole is not");
}
