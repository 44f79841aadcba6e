//! Driving logs and routes: parsing (CSV, JSON), units, validation, resampling.
//!
//! Everything is converted to SI units on reading: time [s], speed [m/s], slope [rad],
//! input in the unit of [`crate::model::InputKind`], power [W], position [m].
//!
//! A log supplies what the paper's prediction-error fit needs (section 5.1, "given the velocity
//! v_k, slope α_k and control input u_k for a number of discrete-time instances t_k = kh"):
//! here sampling may be irregular, and [`Log::resample`] produces the uniform t_k = kh with an
//! anti-alias filter (the paper's conclusions note the estimate's sensitivity to unmodelled
//! high-frequency content). A route supplies what temporal optimisation holds fixed at each
//! position x_k (section 6.3): the speed limit and the slope.
//!
//! * [`Log::parse`] / [`Log::from_csv`] / [`Log::from_json`] with [`LogOptions`];
//!   [`Log::resample`], [`Log::require_rows`].
//! * [`Route::parse`] / [`Route::from_csv`] / [`Route::from_json`] with [`RouteOptions`];
//!   [`Route::from_segments`], [`Route::validate`].
//! * [`Route::import`]: GPX and GeoJSON tracks as well, with `lat`/`lon` per node, warnings and
//!   the track's figures ([`ImportedRoute`], module [`route_import`]).

mod elevation;
mod log;
mod log_checks;
mod log_inspect;
mod log_read;
mod options;
mod resample;
mod route;
mod route_from_log;
pub mod route_import;
mod route_read;
mod route_segments;
mod route_validate;
mod table;
mod traffic;

pub use log::Log;
pub use log_checks::{HELD_SHARE, MAX_GAP, MIN_PLAUSIBLE_POWER, MOVING_SPEED};
pub use log_inspect::{inspect_log, LogInspection, VehicleKind, PREVIEW_ROWS};
pub use log_read::{SPEED_MAX, SPEED_MIN, STANDSTILL_SPEED};
pub use options::{
    Format, LogColumns, LogOptions, PowerUnit, RouteColumns, RouteFormat, RouteOptions, SlopeUnit,
    SpeedUnit, TimeUnit,
};
pub use resample::MAX_RESAMPLED_ROWS;
pub use route::{Route, TimeWindow};
pub use route_from_log::{trip_from_log, Trip, TripOptions, TripSegment};
pub use route_import::{ImportedRoute, LimitSign, RouteWarning, TrackSummary, WarningCode};
pub use route_validate::{MAX_SLOPE, STOP_GAP};
pub use traffic::{Signal, Stop};
