//! Controllers: discrete algebraic Riccati equation, LQ gains, gain-scheduled PI with
//! anti-windup and model feedforward (paper sections 5.2–5.4).

pub mod dare;
mod design;
mod feedforward;
mod options;
mod pi;
mod reference;

pub use dare::{dare, dlqr, DareReport, DareStatus};
pub use design::{
    design_controller, design_point, zoh, Controller, ControllerStatus, GainPoint, Pole,
};
pub use feedforward::{feedforward, invert_input_lag};
pub use options::ControllerOptions;
pub use pi::{PiOutput, PiState};
pub use reference::{
    Reference, ReferencePoint, DEFAULT_SMOOTHING, MAX_ACCEL, MAX_POSITION, MAX_SLOPE, MAX_SPEED,
};
