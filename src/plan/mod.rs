//! Speed planning by temporal optimisation (paper section 6).
//!
//! The temporal SQP (and its minimum time and evaluation) is not compiled into the npm
//! package: it reproduces the paper natively (`cargo run --example paper`), and leaving it out
//! keeps the package within its size budget; `method: "temporal"` in JS is an
//! `INVALID_OPTION` saying so.
//!
//! * [`Grid`]: the route discretised into N segments (fixed positions, paper section 6.3);
//! * [`plan_speed`]: by default the spatial formulation with exact kinetic energy and
//!   efficiency step, solved by a structured interior-point method ([`spatial`]); for the
//!   paper's reproduction, eq. TO by sequential quadratic programming on Clarabel
//!   ([`temporal`]);
//! * [`minimum_time`]: T_min, the least feasible final time ([`min_time`]);
//! * [`sweep_final_time`]: the paper's table of energy against final time;
//! * [`resample`]: the plan equidistant in time, for the controller;
//! * [`reference`]: the convex space-domain SOCP used as a global reference;
//! * [`evaluate()`]: an independent checker that recomputes every quantity from (x, t).

#[cfg(not(target_arch = "wasm32"))]
mod conic;
#[cfg(not(target_arch = "wasm32"))]
pub mod discretise;
#[cfg(not(target_arch = "wasm32"))]
pub mod evaluate;
pub mod grid;
pub mod limits;
mod losses;
#[cfg(not(target_arch = "wasm32"))]
pub mod min_time;
pub mod options;
mod planner;
#[cfg(not(target_arch = "wasm32"))]
pub mod reference;
pub mod resample;
pub mod spatial;
pub mod sweep;
#[cfg(not(target_arch = "wasm32"))]
pub mod temporal;
pub mod traffic;

#[cfg(not(target_arch = "wasm32"))]
pub use evaluate::{evaluate, Evaluation, Violations};
pub use grid::{validate_route, Grid};
pub use limits::Limits;
pub use options::{Method, Objective, PlanOptions, SweepOptions, DEFAULT_SLOWDOWNS};
pub use planner::{
    minimum_time, minimum_time_by, plan_speed, MinTime, Plan, PlanStatus, ReferenceGap,
};
pub use resample::{resample, TimePlan};
pub use spatial::{trajectory_energy, IpmSettings};
pub use sweep::{sweep_final_time, Sweep, SweepRow};
pub use traffic::{SignalCrossing, SignalSearch};
