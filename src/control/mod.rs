//! Controllers: discrete algebraic Riccati equation, LQ gains, gain-scheduled PI with
//! anti-windup and model feedforward (paper sections 5.2–5.4).

pub mod dare;

pub use dare::{dare, dlqr, DareReport};
