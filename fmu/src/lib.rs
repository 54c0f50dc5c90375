//! dobscc as FMI 2.0 co-simulation FMUs (`DobsccAcc`, `AccVehicle`) and a native C API.
//!
//! - [`fmi2`]: the generic FMI layer (no cruise-control code);
//! - [`models`]: one file per FMU, its variable table and behaviour;
//! - [`capi`]: the C API of `include/dobscc.h`.
//!
//! One shared library serves both FMUs; `fmi2Instantiate` picks the model by GUID.

// `!(x > 0.0)` is how this crate rejects NaN together with out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod capi;
pub mod fmi2;
pub mod models;

use dobscc::params::AccSetup;
use dobscc::sim::AccPlant;
use models::{controller::ControllerFmu, plant::PlantFmu};

/// The ACC controller FMU.
pub type DobsccAcc = ControllerFmu<AccSetup>;
/// The ACC vehicle FMU.
pub type AccVehicle = PlantFmu<AccPlant>;

/// The models this library exports.
pub fn registry() -> [fmi2::ModelEntry; 2] {
    [fmi2::entry::<DobsccAcc>(), fmi2::entry::<AccVehicle>()]
}
