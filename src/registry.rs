//! Every registered model, for the front ends that pick one by name (`dobscc simulate|params|sweep
//! --model NAME`, the C API, the FMU library). A model is registered by one line in
//! [`crate::plants`]' `for_each_model!`; [`MODELS`] and the FMU crate both read that list.

use core::marker::PhantomData;

use crate::params::{ParamSpec, find, set_by_name};
use crate::setup::{ControllerSetup, PlantSetup, SetupInfo};
use crate::sim::{PairResult, simulate_pair};

/// What a run of the native closed loop is asked for (the CLI's `simulate` and a sweep row).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunRequest {
    /// Start from the published configuration of the paper instead of the defaults (models
    /// that have one).
    pub paper: bool,
    /// `mode` (0, 1, 2), applied before `sets`.
    pub mode: Option<f64>,
    /// `NAME=VALUE` assignments: a controller or plant parameter (both when both have the
    /// name), `ctrl.NAME` or `plant.NAME` (`veh.NAME`) for one only.
    pub sets: Vec<(String, f64)>,
    /// Length of the run (s); the model's default when absent.
    pub t_end: Option<f64>,
    /// Whether the report carries the CSV of every sample (formatting it costs more than the
    /// run).
    pub csv: bool,
}

/// What a run shows, in the forms the front ends write.
#[derive(Clone, Debug, PartialEq)]
pub struct RunReport {
    /// One line for a terminal.
    pub line: String,
    /// The summary as one JSON object.
    pub json: String,
    /// One row per sample, when the request asked for it.
    pub csv: Option<String>,
    /// The cells of [`SWEEP_COLUMNS`] (empty where the model does not report the figure).
    pub sweep_cells: Vec<String>,
}

/// Result columns of a sweep row (after its scenario cells and a status and error column).
pub const SWEEP_COLUMNS: [&str; 12] = [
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
];

/// One registered model: a controller and the plant it is tested against.
pub trait Model: Sync {
    /// The name front ends select it by (`--model NAME`, the C API's model name).
    fn name(&self) -> &'static str;
    fn controller(&self) -> &'static SetupInfo;
    fn plant(&self) -> &'static SetupInfo;
    /// Every parameter as `(scope, name, unit, default, description)`; scope is `ctrl` or
    /// `plant`.
    fn parameters(&self) -> Vec<ParameterRow>;
    /// Whether `name` (bare or scoped) is a parameter of this model.
    fn has_parameter(&self, name: &str) -> bool {
        let (scope, bare) = split_scope(name);
        self.parameters()
            .iter()
            .any(|p| p.name == bare && scope.is_none_or(|s| s == p.scope))
    }
    /// Length of a run when the request gives none (s).
    fn default_t_end(&self) -> f64;
    /// The native closed loop.
    fn run(&self, request: &RunRequest) -> Result<RunReport, String>;
}

/// A parameter as `dobscc params` lists it.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterRow {
    pub scope: &'static str,
    pub name: &'static str,
    pub unit: &'static str,
    pub default: f64,
    pub description: &'static str,
}

/// `ctrl.NAME` -> (Some("ctrl"), NAME); `plant.NAME` and `veh.NAME` -> (Some("plant"), NAME).
pub fn split_scope(name: &str) -> (Option<&'static str>, &str) {
    match name.split_once('.') {
        Some(("ctrl", n)) => (Some("ctrl"), n),
        Some(("plant" | "veh", n)) => (Some("plant"), n),
        _ => (None, name),
    }
}

/// The rows of a table with their defaults.
pub fn rows_of<S: Default>(scope: &'static str, table: &[ParamSpec<S>]) -> Vec<ParameterRow> {
    let defaults = S::default();
    table
        .iter()
        .map(|p| ParameterRow {
            scope,
            name: p.name,
            unit: p.unit,
            default: (p.get)(&defaults),
            description: p.description,
        })
        .collect()
}

/// Sets `name = value` in the controller or plant parameters (both when both have the name).
/// An unknown name is refused with the closest names of the table(s) it was looked up in.
pub fn assign<C, P>(
    tables: (&[ParamSpec<C>], &[ParamSpec<P>]),
    (ctrl, plant): (&mut C, &mut P),
    name: &str,
    value: f64,
) -> Result<(), String> {
    let (ctrl_table, plant_table) = tables;
    let (scope, bare) = split_scope(name);
    let in_ctrl = scope != Some("plant") && find(ctrl_table, bare).is_some();
    let in_plant = scope != Some("ctrl") && find(plant_table, bare).is_some();
    if !in_ctrl && !in_plant {
        let mut names: Vec<&str> = Vec::new();
        if scope != Some("plant") {
            names.extend(ctrl_table.iter().map(|p| p.name));
        }
        if scope != Some("ctrl") {
            names.extend(plant_table.iter().map(|p| p.name));
        }
        return Err(unknown_parameter(name, bare, names));
    }
    if in_ctrl {
        set_by_name(ctrl_table, ctrl, bare, value)?;
    }
    if in_plant {
        set_by_name(plant_table, plant, bare, value)?;
    }
    Ok(())
}

/// "unknown parameter" with the names closest to `bare`, then every name (once each).
fn unknown_parameter(name: &str, bare: &str, mut names: Vec<&str>) -> String {
    let mut seen = Vec::new();
    names.retain(|n| {
        let first = !seen.contains(n);
        seen.push(*n);
        first
    });
    let close: Vec<&str> = names
        .iter()
        .copied()
        .filter(|n| strsim::levenshtein(n, bare) <= 2 || strsim::jaro_winkler(n, bare) > 0.85)
        .collect();
    let hint = if close.is_empty() {
        String::new()
    } else {
        format!(" (did you mean {}?)", close.join(", "))
    };
    format!(
        "unknown parameter '{name}'{hint}; parameters: {}",
        names.join(", ")
    )
}

/// A controller setup and its plant as a registered model, run through the generic closed loop.
pub struct Pair<S, P> {
    pub name: &'static str,
    /// Length of a run when the request gives none (s).
    pub t_end: f64,
    setup: PhantomData<fn() -> (S, P)>,
}

impl<S, P> Pair<S, P> {
    pub const fn new(name: &'static str, t_end: f64) -> Self {
        Self {
            name,
            t_end,
            setup: PhantomData,
        }
    }
}

impl<S: ControllerSetup, P: PlantSetup> Pair<S, P> {
    /// The parameters of a request.
    pub fn configure(&self, r: &RunRequest) -> Result<(S::Params, P::Params), String> {
        if r.paper {
            return Err(format!(
                "--paper: model {} has no published configuration to start from",
                self.name
            ));
        }
        let (mut ctrl, mut plant) = (S::Params::default(), P::Params::default());
        if let Some(mode) = r.mode {
            set_by_name(S::params(), &mut ctrl, "mode", mode)?;
        }
        for (name, value) in &r.sets {
            assign(
                (S::params(), P::params()),
                (&mut ctrl, &mut plant),
                name,
                *value,
            )?;
        }
        Ok((ctrl, plant))
    }

    fn report(
        &self,
        result: &PairResult,
        ctrl: &S::Params,
        r: &RunRequest,
        t_end: f64,
    ) -> RunReport {
        let period = S::period(ctrl);
        let mode = S::mode(ctrl).name();
        let outputs = P::outputs();
        let ranges: Vec<String> = outputs
            .iter()
            .zip(result.plant_min.iter().zip(&result.plant_max))
            .map(|(o, (lo, hi))| format!("{} in [{lo:.6}, {hi:.6}] {}", o.name, o.unit))
            .collect();
        let line = format!(
            "model {}, mode {mode} T_s {period} s: {}; min h at the samples {:.6}, {} infeasible QP steps ({})",
            self.name,
            ranges.join(", "),
            result.min_h_samples,
            result.fallbacks,
            if result.certified {
                "certified from the first sample"
            } else {
                "NOT certified"
            }
        );
        let num = |v: f64| {
            if v.is_finite() {
                format!("{v}")
            } else {
                String::new()
            }
        };
        let mut sweep_cells = vec![String::new(); SWEEP_COLUMNS.len()];
        let mut put = |column: &str, text: String| {
            let i = SWEEP_COLUMNS.iter().position(|c| *c == column);
            sweep_cells[i.expect("a sweep column")] = text;
        };
        // Figures a plant reports by name: h between samples, speed, gap.
        let output = |name: &str| outputs.iter().position(|o| o.name == name);
        let min_h = output("h_min").map_or(result.min_h_samples, |i| result.plant_min[i]);
        put("min_h", num(min_h));
        if let Some(i) = output("v") {
            put("final_v", num(result.plant_final[i]));
        }
        if let Some(i) = output("z") {
            put("final_z", num(result.plant_final[i]));
        }
        if let Some(i) = output("z_min").or(output("z")) {
            put("min_z", num(result.plant_min[i]));
        }
        put("qp_infeasible_steps", result.fallbacks.to_string());
        put("e_bound_violations", result.e_bound_violations.to_string());
        put("certified", (result.certified as u8).to_string());
        put("max_abs_e_after_2s", num(result.max_abs_e_after_2s));
        put("h0", num(result.h0));
        RunReport {
            line,
            json: result.json::<P>(self.name, mode, period, t_end),
            csv: r.csv.then(|| result.csv()),
            sweep_cells,
        }
    }
}

impl<S: ControllerSetup, P: PlantSetup> Model for Pair<S, P> {
    fn name(&self) -> &'static str {
        self.name
    }
    fn controller(&self) -> &'static SetupInfo {
        S::info()
    }
    fn plant(&self) -> &'static SetupInfo {
        P::INFO
    }
    fn parameters(&self) -> Vec<ParameterRow> {
        let mut rows = rows_of("ctrl", S::params());
        rows.extend(rows_of("plant", P::params()));
        rows
    }
    fn default_t_end(&self) -> f64 {
        self.t_end
    }
    fn run(&self, r: &RunRequest) -> Result<RunReport, String> {
        let (ctrl, plant) = self.configure(r)?;
        let t_end = r.t_end.unwrap_or(self.t_end);
        let result = simulate_pair::<S, P>(&ctrl, &plant, t_end)?;
        Ok(self.report(&result, &ctrl, r, t_end))
    }
}

macro_rules! registry_entries {
    ($($name:literal: $setup:ty, $plant:ty, $t_end:expr $(=> $entry:expr)?;)+) => {
        /// Every registered model, in registration order.
        pub static MODELS: &[&dyn Model] = &[$(registry_entries!(@entry $name, $setup, $plant, $t_end $(, $entry)?)),+];
    };
    (@entry $name:literal, $setup:ty, $plant:ty, $t_end:expr) => {
        &Pair::<$setup, $plant>::new($name, $t_end)
    };
    (@entry $name:literal, $setup:ty, $plant:ty, $t_end:expr, $entry:expr) => {
        &$entry
    };
}

crate::for_each_model!(registry_entries);

/// The registered model called `name`.
pub fn model(name: &str) -> Result<&'static dyn Model, String> {
    MODELS
        .iter()
        .copied()
        .find(|m| m.name() == name)
        .ok_or_else(|| format!("unknown model '{name}' ({})", names().join(", ")))
}

/// The model front ends use when none is named: the first registered.
pub fn default_model() -> &'static dyn Model {
    MODELS[0]
}

/// The names of every registered model.
pub fn names() -> Vec<&'static str> {
    MODELS.iter().map(|m| m.name()).collect()
}
