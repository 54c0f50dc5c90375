//! The ACC as a registered model: its native closed loop ([`simulate`]) with the paper preset,
//! the CSV of every sample and the summary of the run.

use super::params::{AccControllerParams, AccVehicleParams, CONTROLLER_PARAMS, VEHICLE_PARAMS};
use super::vehicle::{CSV_HEADER, Summary, simulate};
use crate::params::set_by_name;
use crate::registry::{Model, ParameterRow, RunReport, RunRequest, SWEEP_COLUMNS, assign, rows_of};
use crate::setup::{ControllerSetup, PlantSetup, SetupInfo};
use crate::sim::time_text;

/// The ACC's entry in the registry.
pub struct AccEntry;

impl AccEntry {
    /// The parameters of a request: the defaults (or the paper's Section V), the mode, then
    /// every assignment in order.
    pub fn configure(r: &RunRequest) -> Result<(AccControllerParams, AccVehicleParams), String> {
        let (mut ctrl, mut veh) = if r.paper {
            (AccControllerParams::paper(), AccVehicleParams::paper())
        } else {
            Default::default()
        };
        if let Some(mode) = r.mode {
            set_by_name(CONTROLLER_PARAMS, &mut ctrl, "mode", mode)?;
        }
        for (name, value) in &r.sets {
            assign(
                (CONTROLLER_PARAMS, VEHICLE_PARAMS),
                (&mut ctrl, &mut veh),
                name,
                *value,
            )?;
        }
        Ok((ctrl, veh))
    }
}

fn sweep_cells(s: &Summary) -> Vec<String> {
    let num = |v: f64| {
        if v.is_finite() {
            format!("{v}")
        } else {
            String::new()
        }
    };
    let cells = vec![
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
    ];
    debug_assert_eq!(cells.len(), SWEEP_COLUMNS.len());
    cells
}

impl Model for AccEntry {
    fn name(&self) -> &'static str {
        "acc"
    }
    fn controller(&self) -> &'static SetupInfo {
        super::AccSetup::info()
    }
    fn plant(&self) -> &'static SetupInfo {
        super::AccPlant::INFO
    }
    fn parameters(&self) -> Vec<ParameterRow> {
        let mut rows = rows_of("ctrl", CONTROLLER_PARAMS);
        rows.extend(rows_of("plant", VEHICLE_PARAMS));
        rows
    }
    fn default_t_end(&self) -> f64 {
        20.0
    }
    fn run(&self, r: &RunRequest) -> Result<RunReport, String> {
        let (ctrl, veh) = Self::configure(r)?;
        let result = simulate(&ctrl, &veh, r.t_end.unwrap_or(self.default_t_end()))?;
        let csv = r.csv.then(|| {
            let mut csv = String::with_capacity(result.rows.len() * 200);
            csv.push_str(CSV_HEADER);
            csv.push('\n');
            for row in &result.rows {
                csv.push_str(&row.csv());
                csv.push('\n');
            }
            csv
        });
        let s = &result.summary;
        let line = format!(
            "mode {} T_s {} s: min h {:.6} m at t = {:.3} s, final v {:.4} m/s, final z {:.3} m, u in [{:.1}, {:.1}] N, {} infeasible QP steps, h(x0) = {:.3} m ({})",
            s.mode,
            s.period,
            s.min_h,
            s.t_min_h,
            s.final_v,
            s.final_z,
            s.u_min,
            s.u_max,
            s.qp_infeasible_steps,
            s.h0,
            if s.certified {
                "certified from the first sample"
            } else {
                "NOT certified"
            }
        );
        Ok(RunReport {
            line,
            json: s.json(),
            csv,
            sweep_cells: sweep_cells(s),
        })
    }
}
