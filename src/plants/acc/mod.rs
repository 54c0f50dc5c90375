//! Adaptive cruise control, the paper's Section V: the model (30) with its hand-derived hold
//! bounds ([`model`]), its parameters and plant contract ([`params`]), and the vehicle it is
//! tested against with its native closed loop ([`vehicle`]).

pub mod entry;
pub mod model;
pub mod params;
pub mod response;
pub mod vehicle;

pub use entry::AccEntry;
pub use model::*;
pub use params::*;
pub use vehicle::*;
