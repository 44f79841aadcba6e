//! Parameter estimation of the gray-box model (paper section 5.1), as a MATLAB
//! `idnlgrey`/`nlgreyest` user expects it.
//!
//! * [`fit`] — the entry point: a [`crate::data::Log`] and a [`FitSpec`] in, a [`FitReport`] out.
//! * `lsq` — equation-error least squares on a smoothed numerical derivative (initial guess).
//! * `simulate` — model simulation with forward sensitivities (RK4, ZOH input, irregular
//!   sampling, optional first-order input lag).
//! * `lm` — Levenberg–Marquardt with Marquardt scaling and bounds.
//! * `pem` — the prediction-error (simulation-error) method for one structure.
//! * [`select`] — automatic structure selection (backward elimination).
//! * [`efficiency`] — θ7, θ8 by linear regression of measured power (paper section 6.1).
//! * [`report`] — standard errors, 95 % intervals, correlation, fit %, RMSE, AIC.

// Index loops over samples and parameters mirror the equations; keep them.
#![allow(clippy::needless_range_loop)]

pub mod arx;
pub mod efficiency;
mod fit;
mod lm;
mod lsq;
pub mod pem;
mod prepare;
pub mod report;
pub mod select;
mod simulate;
mod spec;

pub use efficiency::{fit_efficiency, EfficiencyFit};
pub use fit::fit;
pub use lm::FitStatus;
pub use prepare::validate_log;
pub use report::{DroppedTerm, FitReport, InverseCoefficient, ParamEstimate};
pub use spec::{Bound, FitSpec, FixedParam, Method};
