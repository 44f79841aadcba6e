//! Options of [`crate::plan::plan_speed`] and [`crate::plan::sweep_final_time`].

use super::Limits;
use serde::{Deserialize, Serialize};

/// What the temporal optimisation minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "camelCase")]
pub enum Objective {
    /// Battery energy Σ η_γ(u_k) P_mech(u_k, v_k) h_k (paper eq. TO).
    #[default]
    Energy,
    /// Pseudo-power energy Σ η_γ(v̇_k) v̇_k v_k h_k (paper section 6.4: u replaced by v̇;
    /// a model-free criterion, the scale θ dropped).
    PseudoPower,
}

/// Which formulation computes the plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "camelCase")]
pub enum Method {
    /// Temporal optimisation (SQP in the segment speeds, paper section 6.3).
    #[default]
    Temporal,
    /// The convex space-domain SOCP (the global reference, force/torque models only).
    Reference,
}

/// Options of [`crate::plan::plan_speed`].
///
/// Defaults: `finalTime` none (= the minimum time), `limits` [`Limits::default`],
/// `objective` `"energy"`, `method` `"temporal"`, `spacing` 10 m, `gamma` none (the rule
/// γ = 10 / u_scale, see [`crate::plan::temporal`]), `tolerance` 1e-6, `maxIterations` 100,
/// `reference` true (also solve the global reference and report the gap, force/torque models).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct PlanOptions {
    /// Final time T_f [s] (constraint Σ h_k ≤ T_f); `None` plans at the minimum time.
    pub final_time: Option<f64>,
    /// Motion limits.
    pub limits: Limits,
    /// Objective.
    pub objective: Objective,
    /// Formulation.
    pub method: Method,
    /// Grid spacing [m] (> 0); sign positions are added as nodes. Default 10.
    pub spacing: f64,
    /// Efficiency smoothing γ [1/unit of u] (> 0); default by the rule γ = 10 / u_scale.
    pub gamma: Option<f64>,
    /// Convergence tolerance (scaled KKT/step and relative constraint violation). Default 1e-6.
    pub tolerance: f64,
    /// SQP iteration limit (≥ 1). Default 100.
    pub max_iterations: usize,
    /// Also solve the global reference and report the gap (force/torque models). Default true.
    /// With the energy objective the reference is solved either way (its speeds are the SQP's
    /// warm start), so `false` leaves out the gap, not the time.
    pub reference: bool,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            final_time: None,
            limits: Limits::default(),
            objective: Objective::Energy,
            method: Method::Temporal,
            spacing: 10.0,
            gamma: None,
            tolerance: 1e-6,
            max_iterations: 100,
            reference: true,
        }
    }
}

/// Options of [`crate::plan::sweep_final_time`].
///
/// Defaults: `slowdowns` [0, 0.0256, 0.077, 0.128] (the paper's table TruckEnergy; row i is
/// solved at T_f = (1 + s_i) T_min), `limits` [`Limits::default`], `spacing` 10 m,
/// `objective` `"energy"`, `reference` true.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct SweepOptions {
    /// Relative slowdowns s_i ≥ 0.
    pub slowdowns: Vec<f64>,
    /// Motion limits.
    pub limits: Limits,
    /// Grid spacing [m].
    pub spacing: f64,
    /// Objective.
    pub objective: Objective,
    /// Solve the global reference per row and report the gap.
    pub reference: bool,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            slowdowns: crate::cases::CASE_A_SLOWDOWNS.to_vec(),
            limits: Limits::default(),
            spacing: 10.0,
            objective: Objective::Energy,
            reference: true,
        }
    }
}
