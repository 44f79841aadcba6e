//! Section 4 of the paper: model-free LQ-RL against model-based LQ under neglected dynamics.
//!
//! The servo G(s) = 1/(s(1+s)(1+τs)) ([`servo`]) is controlled by a state feedback on
//! (x1, x2) only. [`lqrl`] learns the gain model-free by policy iteration on a quadratic
//! Q-function; [`model_based`] estimates (Â, B̂) by least squares and solves the Riccati
//! equation; both learn from data of the true plant ([`experiment`]). [`evaluate`] computes
//! K_r, the rise time and M_S / M_T on the true plant, and [`study`] searches Q_u for the
//! least rise time under M_S ≤ 1.7, M_T ≤ 1.3 for each τ (paper table extraTimeConst).

pub mod arx;
pub mod evaluate;
pub mod experiment;
pub mod lqrl;
pub mod model_based;
pub mod servo;
pub mod study;

pub use evaluate::{evaluate_design, sensitivity_peaks, Evaluation, SensitivityPeaks};
pub use experiment::ExperimentOptions;
pub use lqrl::{lqrl_policy_iteration, LqrlOptions, LqrlResult, LqrlStatus};
pub use model_based::{model_based_design, ModelBasedResult};
pub use servo::ServoPlant;
pub use study::{robustness_study, Study, StudyOptions, StudyRow, PAPER_TABLE};
