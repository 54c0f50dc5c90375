//! dobscc: disturbance-observer-based safety-critical control.
//!
//! The control math of "Safety-Critical Control With Control Barrier Function Based on Disturbance
//! Observer": control-affine models (1), the nonlinear disturbance observer (8), the CBF-CLF quadratic
//! programs (17)/(29), the three controllers (SCC, continuous DOBSCC, sampled-data DOBSCC with the
//! margin phi of (21)) and a native closed-loop simulator. Nothing here knows about FMI or C.

// `!(x > 0.0)` is how this crate rejects NaN together with out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod contract;
pub mod controller;
pub mod dual;
pub mod elementary;
pub mod interval;
pub mod model;
pub mod observer;
pub mod params;
pub mod plants;
pub mod qp;
pub mod registry;
pub mod setup;
pub mod sim;
pub mod simulated;
pub mod sweep;
pub mod tuning;

/// The linear-algebra crate of the public API (state vectors), re-exported so users match versions.
pub use nalgebra;

pub use controller::{Controller, ControllerConfig, Mode, StepOutput};
