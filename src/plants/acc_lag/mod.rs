//! Adaptive cruise control through a powertrain: the ACC of Section V with a first-order lag
//! between the commanded and the delivered force, a dead time, a mass known to an interval and
//! a disturbance of bounded rate ([`model`]), its parameters and contract ([`params`]), the
//! vehicle it is tested against ([`vehicle`]).

pub mod instant;
pub mod model;
pub mod params;
pub mod vehicle;

pub use instant::{PowertrainModel, PowertrainRegion};
pub use model::{AccLagModel, AccLagRegion, AccLagState};
pub use params::*;
pub use vehicle::{AccVehicleLag, AccVehicleLagParams};
