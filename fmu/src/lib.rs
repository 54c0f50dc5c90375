//! dobscc as FMI 2.0 co-simulation FMUs (`DobsccAcc`, `AccVehicle`, `DobsccServo`,
//! `ServoPlant`) and a native C API.
//!
//! - `fmi2` (crate `fmi2-export`): the generic FMI layer;
//! - `models` (crate `dobscc-fmu-generic`): the generic controller and plant FMUs over
//!   `dobscc`'s setups;
//! - [`capi`]: the C API of `include/dobscc.h`;
//! - `register_models!` below: every model of `dobscc::for_each_model!`.
//!
//! One shared library serves every FMU; `fmi2Instantiate` picks the model by GUID.

// `!(x > 0.0)` is how this crate rejects NaN together with out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod capi;

/// The generic FMUs (crate `dobscc-fmu-generic`).
pub use dobscc_fmu_generic as models;

/// The FMI layer, re-exported for tests and tools that drive it.
pub use fmi2;

use dobscc::plants::acc::AccPlant;
use dobscc::plants::acc::AccSetup;
use models::{controller::ControllerFmu, plant::PlantFmu};

/// The ACC controller FMU.
pub type DobsccAcc = ControllerFmu<AccSetup>;
/// The ACC vehicle FMU.
pub type AccVehicle = PlantFmu<AccPlant>;

/// Registers every model of `dobscc::for_each_model!` (one line each in `dobscc::plants`): the
/// controller setup and the plant both become FMUs (`fmi2Instantiate` picks one by GUID) and
/// the controller a C API model under its registry name.
macro_rules! register_models {
    ($($name:literal: $setup:ty, $plant:ty, $t_end:expr $(=> $entry:expr)?;)+) => {
        fmi2::export_models!($(ControllerFmu<$setup>, PlantFmu<$plant>),+);

        /// C API name and constructor of every registered controller.
        pub static CONTROLLERS: &[(&str, capi::Constructor)] =
            &[$(($name, capi::construct::<$setup>)),+];
    };
}

dobscc::for_each_model!(register_models);

/// The models this library exports.
pub fn registry() -> Vec<fmi2::ModelEntry> {
    fmi2::registry()
}
