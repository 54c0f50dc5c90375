//! The plants dobscc ships, each a [`crate::contract::Plant`] (and a test plant): the adaptive
//! cruise control of the paper's Section V, a position-limited servo joint and a speed-limited
//! DC motor (the plant of docs/own-model.md). The core above knows none of them.

pub mod acc;
pub mod acc_lag;
pub mod dc_motor;
pub mod servo;

/// Every registered model, one line each: `"name": controller setup, plant, default run length
/// (s)` and, for a model with a closed loop of its own, `=> its registry entry`. The CLI, the
/// sweeps and the C API ([`crate::registry::MODELS`]) and the FMU library read this list.
#[macro_export]
macro_rules! for_each_model {
    ($callback:ident) => {
        $callback! {
            "acc": $crate::plants::acc::AccSetup, $crate::plants::acc::AccPlant, 20.0 => $crate::plants::acc::AccEntry;
            "servo": $crate::plants::servo::ServoSetup, $crate::plants::servo::ServoPlant, 5.0;
            "dc_motor": $crate::plants::dc_motor::DcMotorSetup, $crate::plants::dc_motor::DcMotorPlant, 1.0;
            "acc_lag": $crate::plants::acc_lag::AccLagSetup, $crate::plants::acc_lag::AccVehicleLag, 20.0;
        }
    };
}
