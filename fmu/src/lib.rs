//! dobscc as FMI 2.0 co-simulation FMUs (`DobsccAcc`, `AccVehicle`, `DobsccServo`,
//! `ServoPlant`) and a native C API.
//!
//! - `fmi2` (crate `fmi2-export`): the generic FMI layer;
//! - `models` (crate `dobscc-fmu-generic`): the generic controller and plant FMUs over
//!   `dobscc`'s setups;
//! - [`capi`]: the C API of `include/dobscc.h`;
//! - `register_models!` below: one line per model.
//!
//! One shared library serves every FMU; `fmi2Instantiate` picks the model by GUID.

// `!(x > 0.0)` is how this crate rejects NaN together with out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod capi;

/// The generic FMUs (crate `dobscc-fmu-generic`).
pub use dobscc_fmu_generic as models;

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

/// Registers models: each line gives the C API name, the controller setup and the plant; both
/// become FMUs (`fmi2Instantiate` picks one by GUID) and the controller a C API model.
macro_rules! register_models {
    ($($name:literal: $setup:ty, $plant:ty;)+) => {
        fmi2::export_models!($(ControllerFmu<$setup>, PlantFmu<$plant>),+);

        /// C API name and constructor of every registered controller.
        pub static CONTROLLERS: &[(&str, capi::Constructor)] =
            &[$(($name, capi::construct::<$setup>)),+];
    };
}

register_models! {
    "acc": AccSetup, AccPlant;
    "servo": ServoSetup, ServoPlant;
}

/// The models this library exports.
pub fn registry() -> Vec<fmi2::ModelEntry> {
    fmi2::registry()
}
