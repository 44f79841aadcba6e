//! Driving logs and routes: parsing (CSV, JSON), units, validation, resampling.
//!
//! Everything is converted to SI units on reading: time [s], speed [m/s], slope [rad],
//! input in the unit of [`crate::model::InputKind`], power [W], position [m].

mod log;
mod route;

pub use log::Log;
pub use route::Route;
