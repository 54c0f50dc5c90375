//! dobscc as FMI 3.0 co-simulation FMUs: the models of `dobscc::for_each_model!` (one line
//! each in `dobscc::plants`), the controller and the plant of each, through the FMI 3.0
//! adapter `fmi3`. The models are the FMI 2.0 library's (`dobscc-fmu-generic`), so both
//! versions run the same controller code; only the C ABI and the state machine differ.
//!
//! One shared library serves every FMU; `fmi3InstantiateCoSimulation` picks the model by its
//! instantiation token.

/// The FMI 3.0 layer, re-exported for tests and tools that drive it.
pub use fmi3;

use dobscc_fmu_generic::{controller::ControllerFmu, plant::PlantFmu};

macro_rules! register_models {
    ($($name:literal: $setup:ty, $plant:ty, $t_end:expr $(=> $entry:expr)?;)+) => {
        fmi3::export_models!($(ControllerFmu<$setup>, PlantFmu<$plant>),+);
    };
}

dobscc::for_each_model!(register_models);

/// The models this library exports.
pub fn registry() -> Vec<fmi3::ModelEntry> {
    fmi3::registry()
}
