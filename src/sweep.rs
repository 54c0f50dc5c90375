//! Batches of closed-loop scenarios (`dobscc sweep`): one row of a scenario table is one native
//! run of a registered model, one row of the result table is that scenario plus what the run
//! showed. Rows run in parallel and come back in input order, so the result does not depend on
//! the job count (but for the wall time of each run).

use std::time::Instant;

use rayon::prelude::*;

use crate::registry::{self, MODELS, RunRequest, SWEEP_COLUMNS};

/// Columns every scenario table may carry besides parameters (all optional).
pub const SCENARIO_COLUMNS: [&str; 4] = ["id", "model", "mode", "t_end"];

/// Result columns appended to each scenario row: status, error, [`SWEEP_COLUMNS`], wall time.
pub fn result_columns() -> Vec<&'static str> {
    let mut out = vec!["status", "error"];
    out.extend(SWEEP_COLUMNS);
    out.push("wall_time_s");
    out
}

/// One scenario: its original cells (for the output row) and the run they describe.
#[derive(Clone)]
pub struct Scenario {
    pub cells: Vec<String>,
    pub setup: Result<(&'static dyn registry::Model, RunRequest), String>,
}

/// Reads a scenario table: a header naming columns among [`SCENARIO_COLUMNS`] and parameters by
/// FMU name (`ctrl.T_s`, `plant.dist_amp` (`veh.`), or a bare name for every table that has
/// it) of any registered model. An empty cell keeps the default. A row that does not describe
/// a valid run keeps its error text.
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
        let known = SCENARIO_COLUMNS.contains(&name.as_str())
            || MODELS.iter().any(|m| m.has_parameter(name));
        if !known {
            return Err(format!(
                "scenario table: unknown column '{name}' (columns: {}, or parameters as ctrl.NAME, plant.NAME or NAME; see `dobscc params --model NAME`)",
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
) -> Result<(&'static dyn registry::Model, RunRequest), String> {
    let cell = |column: &str| {
        header
            .iter()
            .position(|h| h == column)
            .map(|i| cells[i].as_str())
            .filter(|c| !c.is_empty())
    };
    let model = match cell("model") {
        Some(name) => registry::model(name)?,
        None => registry::default_model(),
    };
    let mut request = RunRequest::default();
    for (name, cell) in header.iter().zip(cells) {
        if cell.is_empty() || name == "id" || name == "model" {
            continue;
        }
        if name == "mode" {
            request.mode = Some(match cell.as_str() {
                "scc" | "0" => 0.0,
                "dobscc" | "1" => 1.0,
                "dobscc-sampled" | "2" => 2.0,
                _ => return Err(format!("unknown mode '{cell}'")),
            });
            continue;
        }
        let value: f64 = cell
            .parse()
            .map_err(|_| format!("{name} = '{cell}' is not a number"))?;
        if name == "t_end" {
            request.t_end = Some(value);
        } else if model.has_parameter(name) {
            request.sets.push((name.clone(), value));
        } else {
            return Err(format!("model {} has no parameter '{name}'", model.name()));
        }
    }
    Ok((model, request))
}

/// The result cells of one scenario (see [`result_columns`]).
pub fn run_scenario(s: &Scenario) -> Vec<String> {
    let started = Instant::now();
    let outcome = s
        .setup
        .as_ref()
        .map_err(Clone::clone)
        .and_then(|(model, request)| model.run(request));
    let wall = format!("{:.6}", started.elapsed().as_secs_f64());
    let mut cells = match outcome {
        Ok(report) => {
            let mut cells = vec!["ok".to_string(), String::new()];
            cells.extend(report.sweep_cells);
            cells
        }
        Err(e) => {
            let mut cells = vec!["error".to_string(), e];
            cells.resize(SWEEP_COLUMNS.len() + 2, String::new());
            cells
        }
    };
    cells.push(wall);
    cells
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
    head.extend(result_columns().iter().map(|c| c.to_string()));
    w.write_record(&head).map_err(|e| e.to_string())?;
    for (s, r) in scenarios.iter().zip(results) {
        let mut row = s.cells.clone();
        row.extend(r);
        w.write_record(&row).map_err(|e| e.to_string())?;
    }
    String::from_utf8(w.into_inner().map_err(|e| e.to_string())?).map_err(|e| e.to_string())
}
