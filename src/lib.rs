//! # ecodrive
//!
//! Energy-optimal speed planning for road vehicles, after the "modularized model-based RL" method
//! of *Model-Based Data-Efficient and Robust Reinforcement Learning* (sections 3–7):
//!
//! 1. [`estimate`] fits a gray-box model v̇ = Σ θ_i φ_i(u, v, α) ([`model`]) from a driving log
//!    ([`data::Log`]) by the prediction-error method;
//! 2. [`plan`] computes an energy-optimal reference speed along a route ([`data::Route`]) by
//!    temporal optimisation under speed, acceleration and input limits and a final time;
//! 3. [`control`] tracks it with model feedforward plus a gain-scheduled LQ PI controller with
//!    anti-windup, and [`sim`] runs that closed loop on a truth plant;
//! 4. [`robust`] reproduces the paper's section 4 study of model-free LQ-RL against model-based LQ.
//!
//! The numerical core knows nothing of JavaScript; the `wasm` module (compiled only for
//! `wasm32`) converts JS values to core types and back.
#![warn(missing_docs)]

pub mod control;
pub mod data;
pub mod error;
pub mod estimate;
pub mod model;
pub mod plan;
pub mod presets;
pub mod robust;
pub mod sim;
#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use error::{Error, ErrorCode, Result};
