//! Tuning of the temporal SQP: penalty, trust region, acceptance tests, QP accuracy and the
//! finite differences of the local relations. Every default is documented on its field.

/// Settings of the Sℓ1QP of [`super::Problem::solve`] (see the module documentation of
/// [`super`] for where each enters). Trust radii ρ are relative to the segment speed limit
/// (|d_k| ≤ ρ v_lim,k); violations are relative to each constraint's limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SqpSettings {
    /// Penalty weight μ of the ℓ1 merit at the start. Default 10.
    pub initial_penalty: f64,
    /// Factor on μ when a QP cannot remove most of the violation. Default 10.
    pub penalty_growth: f64,
    /// μ grows only while below this. Default 10⁴.
    pub penalty_max: f64,
    /// μ grows only while the violation sum exceeds this many times `tolerance`. Default 10.
    pub penalty_violation_factor: f64,
    /// μ grows when the QP's linearised violation keeps more than this share of the current
    /// violation sum. Default 0.1.
    pub penalty_remaining_share: f64,
    /// Trust radius ρ at the start. Default 0.2.
    pub initial_trust_radius: f64,
    /// Factor on ρ after a very good step on the trust-region boundary. Default 2.
    pub trust_growth: f64,
    /// Largest ρ. Default 1.
    pub trust_radius_max: f64,
    /// Factor on ρ after a failed QP, and on the step length ‖d‖∞ (relative) after a
    /// rejected step. Default ¼.
    pub trust_shrink: f64,
    /// Below this ρ the trust region has collapsed and the SQP stops. Default 10⁻¹².
    pub trust_radius_min: f64,
    /// QP failures in a row that stop the SQP (`numericalError`). Default 3.
    pub max_qp_failures: usize,
    /// Least ratio of actual to predicted merit reduction for a step to be accepted (and
    /// below which the second-order correction is tried). Default 0.01.
    pub acceptance_ratio: f64,
    /// Ratio above which a step on the trust-region boundary enlarges ρ. Default 0.75.
    pub expansion_ratio: f64,
    /// A step longer than this share of ρ is on the trust-region boundary (and so not yet a
    /// converged, interior step). Default 0.9.
    pub boundary_fraction: f64,
    /// A step below this times `tolerance` (relative to v_lim) counts as converged.
    /// Default 10⁻².
    pub small_step: f64,
    /// Clarabel gap and feasibility tolerance of the QPs: the step needs only the accuracy of
    /// the local model (the merit test and the stop use the exact functions), and 10⁻⁶ saves
    /// interior-point iterations against Clarabel's default 10⁻⁸. Default 10⁻⁶.
    pub qp_tolerance: f64,
    /// Interior-point duals of inactive rows are tiny but never zero; below this (rows and
    /// objective are scaled to order one) a multiplier counts as zero, so that the row can be
    /// screened out of the next QP and adds nothing to its Hessian. Default 10⁻⁷.
    pub multiplier_zero: f64,
    /// Elastic slacks below this are interior-point noise, not violation. Default 10⁻¹⁰.
    pub slack_noise: f64,
    /// Screening: a row is kept in the QP when its value comes within this many times its
    /// linear reach Σ|∂g/∂v_i| ρ v_lim,i (plus `screening_margin`) of a bound. Default 2.
    pub screening_reach: f64,
    /// Screening margin, relative to the limit. Default 0.01.
    pub screening_margin: f64,
    /// Diagonal regularisation of B relative to its mean diagonal. Default 10⁻⁸.
    pub regularisation: f64,
    /// Absolute floor of that regularisation. Default 10⁻¹⁴.
    pub regularisation_floor: f64,
    /// Central-difference step relative to the speed: h = `difference_step` · max(|v|,
    /// `difference_speed_floor`). Default 10⁻⁴.
    pub difference_step: f64,
    /// Least speed [m/s] the difference step is scaled by. Default 0.1.
    pub difference_speed_floor: f64,
}

impl Default for SqpSettings {
    fn default() -> Self {
        SqpSettings {
            initial_penalty: 10.0,
            penalty_growth: 10.0,
            penalty_max: 1e4,
            penalty_violation_factor: 10.0,
            penalty_remaining_share: 0.1,
            initial_trust_radius: 0.2,
            trust_growth: 2.0,
            trust_radius_max: 1.0,
            trust_shrink: 0.25,
            trust_radius_min: 1e-12,
            max_qp_failures: 3,
            acceptance_ratio: 0.01,
            expansion_ratio: 0.75,
            boundary_fraction: 0.9,
            small_step: 1e-2,
            qp_tolerance: 1e-6,
            multiplier_zero: 1e-7,
            slack_noise: 1e-10,
            screening_reach: 2.0,
            screening_margin: 0.01,
            regularisation: 1e-8,
            regularisation_floor: 1e-14,
            difference_step: 1e-4,
            difference_speed_floor: 0.1,
        }
    }
}

impl SqpSettings {
    /// `z`, or zero when |z| < `multiplier_zero`.
    pub(crate) fn active_multiplier(&self, z: f64) -> f64 {
        if z.abs() < self.multiplier_zero {
            0.0
        } else {
            z
        }
    }
}
