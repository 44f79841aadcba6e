//! Parameter estimation of the gray-box model (paper section 5.1), as a MATLAB
//! `idnlgrey`/`nlgreyest` user expects it.
//!
//! * [`fit`] — the entry point: a [`crate::data::Log`] and a [`FitSpec`] in, a [`FitReport`] out.
//! * `lsq` — equation-error least squares on a smoothed numerical derivative (initial guess).
//! * `simulate` — model simulation with forward sensitivities (RK4, ZOH input, irregular
//!   sampling, optional first-order input lag).
//! * `lm` — Levenberg–Marquardt with Marquardt scaling and bounds.
//! * `pem` — the prediction-error (simulation-error) method for one structure.
//! * [`select`] — automatic structure selection: candidates compared on held-out data
//!   (blocked folds in time, `heldout`), the input lag a candidate by default.
//! * [`physics`] — each coefficient against its physical sign or range, implied equivalent
//!   mass and road load, identifiability warnings.
//! * [`efficiency`] — θ7, θ8 by linear regression of measured power (paper section 6.1).
//! * [`progress`] — `(done, total)` steps of a fit for a progress bar.
//! * [`report`] — standard errors, 95 % intervals, correlation, fit %, RMSE, AIC.
//! * [`ev_preset`] — the electric-vehicle structure (split drive/regen power, auxiliaries,
//!   road load) with physical bounds and implied quantities.
//! * [`energy`] — battery energy of a trace or a plan from the fitted power model.
//! * [`validate`] — fit on one log, validate on another: fit %, energy error, residual tests.
//! * [`crossval`] — the cross-validation table over a set of logs.

// Index loops over samples and parameters mirror the equations; keep them.
#![allow(clippy::needless_range_loop)]

pub mod crossval;
pub mod efficiency;
pub mod energy;
pub mod ev_power_fit;
pub mod ev_preset;
mod fit;
mod heldout;
mod lanes;
mod lm;
mod lsq;
pub mod pem;
pub mod physics;
mod prepare;
pub mod progress;
pub mod report;
pub mod select;
mod simulate;
mod spec;
pub mod validate;

pub use crossval::{cross_validate, CrossValidation, CrossValidationCell, NamedLog, TrainingFit};
pub use efficiency::{fit_efficiency, EfficiencyFit};
pub use energy::{log_energy, plan_energy, trace_energy, EnergyPrediction};
pub use ev_power_fit::PowerFit;
pub use ev_preset::{
    ev_fit_spec, fit_ev, fit_ev_with_progress, EvFit, EvObjective, EvPhysics, EvPresetOptions,
};
pub use fit::{fit, fit_with_progress};
pub use lm::FitStatus;
pub use physics::{ImpliedPhysics, PhysicsCheck};
pub use prepare::validate_log;
pub use report::{Candidate, DroppedTerm, FitReport, InverseCoefficient, ParamEstimate};
pub use spec::{Bound, FitSpec, FixedParam, InputLag, Method, Selection};
pub use validate::{validate, CorrelationTest, ValidationOptions, ValidationReport};
