//! Batches of closed-loop scenarios (`dobscc sweep`): one row of a scenario table is one native
//! run, one row of the result table is that scenario plus what the run showed. Rows run in
//! parallel and come back in input order, so the result does not depend on the job count (but
//! for the wall time of each run).

use std::time::Instant;

use rayon::prelude::*;

use crate::params::{
    AccControllerParams, AccVehicleParams, CONTROLLER_PARAMS, VEHICLE_PARAMS, find, set_by_name,
};
use crate::sim::{Summary, simulate, time_text};

/// Columns every scenario table may carry besides parameters (all optional).
pub const SCENARIO_COLUMNS: [&str; 4] = ["id", "model", "mode", "t_end"];

/// Result columns appended to each scenario row.
pub const RESULT_COLUMNS: [&str; 15] = [
    "status",
    "error",
    "min_h",
    "t_min_h",
    "final_v",
    "final_z",
    "min_z",
    "min_z_stopped",
    "qp_infeasible_steps",
    "e_bound_violations",
    "certified",
    "h0",
    "max_abs_e_after_2s",
    "t_recovered",
    "wall_time_s",
];

/// One scenario: its original cells (for the output row) and the run they describe.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub cells: Vec<String>,
    pub setup: Result<(AccControllerParams, AccVehicleParams, f64), String>,
}

/// Reads a scenario table: a header naming columns among [`SCENARIO_COLUMNS`] and parameters by
/// FMU name (`ctrl.T_s`, `veh.dist_amp`, or a bare name for every model that has it). An empty
/// cell keeps the default. A row that does not describe a valid run keeps its error text.
pub fn read_scenarios(text: &str) -> Result<(Vec<String>, Vec<Scenario>), String> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| format!("scenario table: {e}"))?
        .iter()
        .map(str::to_string)
        .collect();
    for name in &header {
        let bare = name
            .strip_prefix("ctrl.")
            .or_else(|| name.strip_prefix("veh."))
            .unwrap_or(name);
        let known = SCENARIO_COLUMNS.contains(&name.as_str())
            || (name.starts_with("veh.") || !name.starts_with("ctrl."))
                && find(VEHICLE_PARAMS, bare).is_some()
            || (name.starts_with("ctrl.") || !name.starts_with("veh."))
                && find(CONTROLLER_PARAMS, bare).is_some();
        if !known {
            return Err(format!(
                "scenario table: unknown column '{name}' (columns: {}, or parameters as ctrl.NAME, veh.NAME or NAME; see `dobscc params`)",
                SCENARIO_COLUMNS.join(", ")
            ));
        }
    }
    let mut scenarios = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(|e| format!("scenario table row {}: {e}", i + 2))?;
        let cells: Vec<String> = record.iter().map(str::to_string).collect();
        let setup = scenario_setup(&header, &cells);
        scenarios.push(Scenario { cells, setup });
    }
    Ok((header, scenarios))
}

fn scenario_setup(
    header: &[String],
    cells: &[String],
) -> Result<(AccControllerParams, AccVehicleParams, f64), String> {
    let mut ctrl = AccControllerParams::default();
    let mut veh = AccVehicleParams::default();
    let mut t_end = 20.0;
    for (name, cell) in header.iter().zip(cells) {
        if cell.is_empty() || name == "id" {
            continue;
        }
        match name.as_str() {
            "model" if cell != "acc" => {
                return Err(format!("model '{cell}' is not available (models: acc)"));
            }
            "model" => {}
            "mode" => {
                ctrl.mode = match cell.as_str() {
                    "scc" | "0" => 0.0,
                    "dobscc" | "1" => 1.0,
                    "dobscc-sampled" | "2" => 2.0,
                    _ => return Err(format!("unknown mode '{cell}'")),
                }
            }
            _ => {
                let value: f64 = cell
                    .parse()
                    .map_err(|_| format!("{name} = '{cell}' is not a number"))?;
                if name == "t_end" {
                    t_end = value;
                    continue;
                }
                let (c, v, bare) = match name.split_once('.') {
                    Some(("ctrl", n)) => (true, false, n),
                    Some(("veh", n)) => (false, true, n),
                    _ => (true, true, name.as_str()),
                };
                if c && find(CONTROLLER_PARAMS, bare).is_some() {
                    set_by_name(CONTROLLER_PARAMS, &mut ctrl, bare, value)?;
                }
                if v && find(VEHICLE_PARAMS, bare).is_some() {
                    set_by_name(VEHICLE_PARAMS, &mut veh, bare, value)?;
                }
            }
        }
    }
    Ok((ctrl, veh, t_end))
}

/// The result cells of one scenario (see [`RESULT_COLUMNS`]).
pub fn run_scenario(s: &Scenario) -> Vec<String> {
    let started = Instant::now();
    let outcome = s
        .setup
        .clone()
        .and_then(|(ctrl, veh, t_end)| simulate(&ctrl, &veh, t_end).map(|r| r.summary));
    let wall = format!("{:.6}", started.elapsed().as_secs_f64());
    match outcome {
        Ok(sum) => result_cells(&sum, wall),
        Err(e) => {
            let mut cells = vec!["error".to_string(), e];
            cells.resize(RESULT_COLUMNS.len() - 1, String::new());
            cells.push(wall);
            cells
        }
    }
}

fn result_cells(s: &Summary, wall: String) -> Vec<String> {
    let num = |v: f64| {
        if v.is_finite() {
            format!("{v}")
        } else {
            String::new()
        }
    };
    vec![
        "ok".into(),
        String::new(),
        num(s.min_h),
        time_text(s.t_min_h),
        num(s.final_v),
        num(s.final_z),
        num(s.min_z),
        num(s.min_z_stopped),
        s.qp_infeasible_steps.to_string(),
        s.e_bound_violations.to_string(),
        (s.certified as u8).to_string(),
        num(s.h0),
        num(s.max_abs_e_after_2s),
        s.t_recovered.map(time_text).unwrap_or_default(),
        wall,
    ]
}

/// Runs every scenario on `jobs` threads (0: one per core) and writes the result table.
pub fn sweep(text: &str, jobs: usize) -> Result<String, String> {
    let (header, scenarios) = read_scenarios(text)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| format!("thread pool: {e}"))?;
    let results: Vec<Vec<String>> =
        pool.install(|| scenarios.par_iter().map(run_scenario).collect());
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut head = header.clone();
    head.extend(RESULT_COLUMNS.iter().map(|c| c.to_string()));
    w.write_record(&head).map_err(|e| e.to_string())?;
    for (s, r) in scenarios.iter().zip(results) {
        let mut row = s.cells.clone();
        row.extend(r);
        w.write_record(&row).map_err(|e| e.to_string())?;
    }
    String::from_utf8(w.into_inner().map_err(|e| e.to_string())?).map_err(|e| e.to_string())
}
