//! dobscc as FMI 2.0 co-simulation FMUs (`DobsccAcc`, `AccVehicle`) and a native C API.
//!
//! - `fmi2` (crate `fmi2-export`): the generic FMI layer;
//! - [`models`]: one file per FMU, its variable table and behaviour;
//! - [`capi`]: the C API of `include/dobscc.h`.
//!
//! One shared library serves both FMUs; `fmi2Instantiate` picks the model by GUID.

// `!(x > 0.0)` is how this crate rejects NaN together with out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod capi;
pub mod models;

/// The FMI layer, re-exported for tests and tools that drive it.
pub use fmi2;

use dobscc::model::servo::{ServoPlant, ServoSetup};
use dobscc::params::AccSetup;
use dobscc::sim::AccPlant;
use models::{controller::ControllerFmu, plant::PlantFmu};

/// The ACC controller FMU.
pub type DobsccAcc = ControllerFmu<AccSetup>;
/// The ACC vehicle FMU.
pub type AccVehicle = PlantFmu<AccPlant>;

fmi2::export_models!(
    DobsccAcc,
    AccVehicle,
    ControllerFmu<ServoSetup>,
    PlantFmu<ServoPlant>
);

/// The models this library exports.
pub fn registry() -> Vec<fmi2::ModelEntry> {
    fmi2::registry()
}
