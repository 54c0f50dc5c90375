//! The worked example of docs/own-model.md, end to end: the derived bounds hold on sampled
//! holds, the closed loop keeps T <= T_max at every plant sub-step with the disturbance on, and
//! both FMUs' interfaces are complete.

use dobscc::contract::Plant;
use dobscc::model::check::sample_hold_bounds;
use dobscc::nalgebra::SVector;
use dobscc::setup::ControllerSetup;
use dobscc::sim::simulate_pair;
use thermal_chamber::{ChamberParams, ChamberPlant, Thermal, ThermalParams, ThermalSetup};

#[test]
fn derived_bounds_hold_on_sampled_holds() {
    let p = ThermalParams::default();
    let model = Thermal::model(&p);
    for (k, period) in [0.001, 0.05, 0.5].into_iter().enumerate() {
        let r = sample_hold_bounds(
            &model,
            period,
            (p.d_max, p.omega * p.d_max),
            300,
            k as u64,
            |rng| (SVector::from([rng.range(280.0, 335.0)]), 0.0),
        );
        assert_eq!(
            (r.hold_violations, r.curvature_violations),
            (0, 0),
            "T = {period}: {r:?}"
        );
    }
}

#[test]
fn the_chamber_stays_below_its_limit_and_settles_there() {
    let p = ThermalParams::default();
    let run = simulate_pair::<ThermalSetup, ChamberPlant>(&p, &ChamberParams::default(), 60.0)
        .expect("the closed loop runs");
    let peak_col = run.columns.iter().position(|c| c == "T_peak").unwrap() - 1;
    let peak = run.plant_max[peak_col];
    let last = run.plant_final[0];
    println!(
        "thermal chamber: peak {peak:.4} K (limit {} K), final {last:.4} K, max |e| after 2 s {:.4} W",
        p.t_max, run.max_abs_e_after_2s
    );
    assert!(peak <= p.t_max, "peak {peak}");
    assert!(p.t_max - last < 0.02 * (p.t_max - p.t_amb), "final {last}");
    assert!(run.certified && run.fallbacks == 0);
    assert_eq!(run.e_bound_violations, 0);
    assert!(run.max_abs_e_after_2s < 1.0, "{}", run.max_abs_e_after_2s);
}

#[test]
fn scc_without_the_observer_crosses_the_limit() {
    let p = ThermalParams {
        mode: 0.0,
        ..ThermalParams::default()
    };
    let run =
        simulate_pair::<ThermalSetup, ChamberPlant>(&p, &ChamberParams::default(), 60.0).unwrap();
    let peak_col = run.columns.iter().position(|c| c == "T_peak").unwrap() - 1;
    assert!(
        run.plant_max[peak_col] > p.t_max,
        "{}",
        run.plant_max[peak_col]
    );
}

#[test]
fn both_fmus_are_registered_with_complete_tables() {
    let names: Vec<&str> = fmi2::registry().iter().map(|e| e.identifier).collect();
    assert_eq!(names, ["ThermalController", "ThermalPlant"]);
    for e in fmi2::registry() {
        let xml = (e.model_description)();
        for v in (e.describe)() {
            assert!(!v.description.is_empty(), "{}", v.name);
            assert!(
                fmi2::units::exponents(v.unit).is_some(),
                "{}: {}",
                v.name,
                v.unit
            );
            assert!(xml.contains(&format!("name=\"{}\"", v.name)));
        }
    }
    assert_eq!(ThermalSetup::info().name, "ThermalController");
}
