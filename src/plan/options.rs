//! Options of [`crate::plan::plan_speed`] and [`crate::plan::sweep_final_time`].

use super::spatial::IpmSettings;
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
    /// The spatial formulation (node kinetic energies, exact kinetic energy and efficiency
    /// step) by the structured interior-point method of [`crate::plan::spatial`].
    #[default]
    Spatial,
    /// Temporal optimisation (SQP in the segment speeds, paper section 6.3), for reproducing
    /// the paper.
    Temporal,
    /// The spatial formulation as a conic program on Clarabel (force/torque models only; no
    /// power limits): the certificate of the spatial solver.
    Reference,
}

/// Options of [`crate::plan::plan_speed`].
///
/// Defaults: `finalTime` none (= the minimum time), `limits` [`Limits::default`],
/// `objective` `"energy"`, `method` `"spatial"`, `spacing` 10 m, `gamma` none (the rule
/// γ = 10 / u_scale, see [`crate::plan::temporal`]), `tolerance` 1e-6, `maxIterations` 100,
/// `reference` false, `ipm` [`IpmSettings::default`], `warmStart` none, `maxSignalPlans` 64,
/// `payload` and `vehicleMass` none.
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
    /// Temporal method: efficiency smoothing γ [1/unit of u] (> 0); default by the rule
    /// γ = 10 / u_scale.
    pub gamma: Option<f64>,
    /// Temporal method: convergence tolerance (scaled KKT/step and relative constraint
    /// violation).
    pub tolerance: f64,
    /// Temporal method: SQP iteration limit (≥ 1).
    pub max_iterations: usize,
    /// Also solve the Clarabel reference and report the gap (force/torque models). For the
    /// spatial method it is the same problem (a certificate: gap ≈ 0 when convex) or its
    /// convex relaxation (power limits, a `v` term: a lower bound). For the temporal method
    /// with the energy objective the reference is solved either way (its speeds are the SQP's
    /// warm start), so `false` leaves out the gap, not the time.
    pub reference: bool,
    /// Spatial method: interior-point settings.
    pub ipm: IpmSettings,
    /// Spatial method: node speeds [m/s] to start from, N + 1 values on this grid (a previous
    /// plan's `nodeSpeed`, e.g. for a new final time or a changed limit); ignored when the
    /// count differs.
    pub warm_start: Option<Vec<f64>>,
    /// Routes with signals: the most interior-point solves the choice of greens may take
    /// (≥ 1; see [`crate::plan::traffic`]). Default 64.
    pub max_signal_plans: usize,
    /// Payload [kg] on top of the vehicle the model describes (negative: unloaded): the plan is
    /// made for [`crate::model::Model::with_payload`] and reports it. Default none.
    pub payload: Option<f64>,
    /// The vehicle's mass [kg] for `payload` (default: the mass the model implies).
    pub vehicle_mass: Option<f64>,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            final_time: None,
            limits: Limits::default(),
            objective: Objective::Energy,
            method: Method::Spatial,
            spacing: 10.0,
            gamma: None,
            tolerance: 1e-6,
            max_iterations: 100,
            reference: false,
            ipm: IpmSettings::default(),
            warm_start: None,
            max_signal_plans: 64,
            payload: None,
            vehicle_mass: None,
        }
    }
}

/// The default slowdowns of a sweep: [0, 0.0256, 0.077, 0.128], the paper's table TruckEnergy.
pub const DEFAULT_SLOWDOWNS: [f64; 4] = [0.0, 0.0256, 0.077, 0.128];

/// Options of [`crate::plan::sweep_final_time`].
///
/// Defaults: `slowdowns` [`DEFAULT_SLOWDOWNS`] (row i is solved at T_f = (1 + s_i) T_min), `limits` [`Limits::default`], `spacing` 10 m,
/// `objective` `"energy"`, `reference` false, `method` `"spatial"` (each row warm-started
/// from the previous one).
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
    /// Solve the Clarabel reference per row and report the gap.
    pub reference: bool,
    /// Formulation.
    pub method: Method,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            slowdowns: DEFAULT_SLOWDOWNS.to_vec(),
            limits: Limits::default(),
            spacing: 10.0,
            objective: Objective::Energy,
            reference: false,
            method: Method::Spatial,
        }
    }
}
