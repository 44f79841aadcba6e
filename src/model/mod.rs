//! The gray-box vehicle model of the paper (section 5.1).
//!
//! The longitudinal dynamics are written as a linear-in-parameters differential equation
//! (paper eq. NLdiff, extended with the power-input regressor `u/v` of case B):
//!
//! ```text
//! v̇ = Σ_i θ_i φ_i(u, v, α),   φ_i ∈ {u, u/v, 1, v, v², α, α²}
//! ```
//!
//! with speed v [m/s], slope α [rad] (positive uphill) and input u in the unit of the log
//! (force [N], wheel torque [N·m] or battery/motor power [W], see [`InputKind`]). The inverse
//! model π (paper eq. uBalance / uref) solves this for u given (v, v̇, α).
//! Energy uses the efficiency η of paper eq. efficiency, smoothed as in eq. TO.

mod efficiency;
mod payload;
mod term;
mod vehicle;

pub use efficiency::{Efficiency, PowerLosses};
pub use payload::{mass_factor, PayloadNote};
pub use term::Term;
pub use vehicle::{InputKind, Model, POWER_INPUT_MIN_SPEED};
