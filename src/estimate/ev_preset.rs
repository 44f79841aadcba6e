//! The electric-vehicle structure preset (battery-power logs): split drive/regen battery power, auxiliary
//! power and road load, with physical bounds, and the physical quantities it implies.
//!
//! Physics. With battery power u [W] (discharge positive), wheel power P_w, equivalent mass
//! m_eq [kg] (mass plus rotating inertia), road load A + B v + C v² [N], grade force m g α and
//! auxiliary power P_aux [W] drawn from the battery:
//!
//! ```text
//! u = P_aux + P_w / η_d        (traction)          P_w = (m_eq v̇ + A + B v + C v² + m g α) v
//! u = P_aux + η_r P_w          (regeneration)
//! ```
//!
//! The paper's form v̇ = θ u/v (section 7.2, case B) cannot express two efficiencies or the
//! auxiliaries. The preset uses the linear-in-θ forward model
//!
//! ```text
//! v̇ = θ⁺ u⁺/v + θ⁻ u⁻/v + θ_aux/v + θ_1 + θ_v v + θ_v2 v² + θ_α α,    u± = max/min(u, 0)
//! θ⁺ = η_d/m_eq,  θ⁻ = 1/(η_r m_eq),  θ_aux = −η_d P_aux/m_eq,
//! θ_1 = −A/m_eq,  θ_v = −B/m_eq,  θ_v2 = −C/m_eq,  θ_α = −g m/m_eq
//! ```
//!
//! **Regime split.** The split is on the sign of the battery power u, not of the wheel power:
//! that keeps the model linear in θ (so the equation-error start and the PEM of
//! [`super::pem`] apply unchanged) and the inverse unique. The price: when 0 < u < P_aux
//! (light braking with the auxiliaries on) the small negative wheel power η_d (u − P_aux) is
//! booked at the drive efficiency, and while regenerating the auxiliary draw is counted as
//! η_d η_r P_aux instead of P_aux (≈ 20 % of a few hundred watts, only while braking). Both
//! errors are bounded by P_aux and vanish with it. Below 1 m/s u/v and 1/v are evaluated at
//! 1 m/s (see [`crate::model::POWER_INPUT_MIN_SPEED`]) and those samples are excluded from the
//! fit, as for `u/v`.
//!
//! **Bounds** (passed through [`FitSpec::bounds`], defaults in [`EvPresetOptions`]): m_eq in
//! [massMin, massMax], η_d in [driveEfficiencyMin, 1], η_r in [regenEfficiencyMin, 1],
//! 0 ≤ P_aux ≤ auxPowerMax, rollingMin ≤ A/(m_eq g) ≤ rollingMax, 0 ≤ B ≤ linearMax,
//! dragMin ≤ C ≤ dragMax.
//! Each becomes a box on one θ using the extreme mass (e.g. θ⁺ ∈ [η_min/m_max, 1/m_min]), so
//! the box is a little wider than the physical set. θ_α is fixed at `gradeCoefficient`
//! (−g: coarse elevation cannot identify it, and a dyno log has no slope); it is appended to
//! a model fitted on a flat log so that the model predicts the grade power of a hilly trip.
//!
//! **Grade check** (`fitGrade`). On a log with a slope, θ_α can instead be fitted within
//! [gradeCoefficient, 0]; `physics.gradeShare` = θ_α/gradeCoefficient then says how much of
//! the elevation column's grade force the speed data support: about m/m_eq ≈ 0.95–1 when the
//! elevation is right, near 0 when it is noise or drift that the car's motion does not show
//! (the upper bound 1 means "at least the whole grade"). It checks the elevation; a model to
//! predict with keeps the physical value (the default).
//!
//! **Auxiliary power.** Speed data identify P_aux poorly (its 1/v effect trades off against
//! rolling resistance), but at standstill the battery feeds only the auxiliaries, so by
//! default P_aux is the median measured battery power at standstill
//! ([`standstill_aux_power`]). The preset then fits the wheel-side input u − P_aux without the
//! `1/v` term (so the drive/regen split falls on the sign of the wheel power, as in the
//! physics) and books θ_aux = −θ⁺ P_aux in the returned model. Without standstill samples
//! (e.g. a highway dyno cycle) θ_aux is fitted within its bounds.
//!
//! **Objective.** The PEM fit minimises the simulated-speed error, which weights the slow drift
//! of v̂ and not the power that energy prediction needs. With `objective: "power"` (default)
//! the PEM estimate is the start of a second, bounded least-squares fit of the measured
//! battery power itself ([`super::ev_power_fit`]), in the same bounds, with P_aux held at the
//! standstill value (free within [0, auxPowerMax] when there is none). `report` stays the PEM
//! fit (its fit %, covariance and status); `model` and `physics` are the refined ones, and
//! `powerFit` says how the refinement ended.
//!
//! **Drive-train losses.** The power fit also identifies two terms the linear forward model
//! cannot carry ([`crate::model::PowerLosses`], in `model.losses`): the speed v_r ∈ [0, regenFadeMax] below
//! which regeneration is blended out (braking power there goes to the friction brakes) and the
//! ohmic loss κ R² ∈ [0, ohmicMax·R²] of motor and inverter, quadratic in the wheel force.
//! On the MOTIVES logs the constant-efficiency model books regeneration at 0.5–3 m/s that the
//! battery never sees (the measured recovered share there is about 0.1) and underestimates the
//! power of hard low-speed accelerations; with both terms the diagonal energy errors fall from
//! 1–8 % to below 1 % (README, **real**). They act on energy predictions
//! ([`super::energy::battery_power_for_motion`]) and on the validation's speed simulation,
//! which inverts the same battery-power model for the acceleration (`simulate` module docs),
//! so that speed fit % and energy are judged on one model; the PEM fit (`report`) is the
//! linear forward model.
//!
//! **Implied quantities** ([`EvPhysics`]): speed data determine m_eq/η_d = 1/θ⁺ and
//! η_r m_eq = 1/θ⁻ but not m_eq and the efficiencies separately (only the product
//! η_d η_r = θ⁺/θ⁻). With a known `mass` (equivalent mass) m_eq = mass; otherwise the report
//! assumes η_d = η_r, giving m_eq = 1/√(θ⁺θ⁻) and η = √(θ⁺/θ⁻). `assumption` says which.

use super::ev_power_fit::{refine_power, PowerFit, PowerFitSetup};
use super::fit::fit;
use super::progress::Progress;
use super::report::FitReport;
use super::spec::{Bound, FitSpec, FixedParam};
use crate::data::Log;
use crate::model::{Efficiency, InputKind, Model, Term};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Standard gravity [m/s²].
pub const G: f64 = 9.81;

/// What the EV preset's final parameters minimise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum EvObjective {
    /// The simulated-speed error (PEM) only.
    Speed,
    /// PEM, then the battery-power equation error from the PEM estimate within the same
    /// bounds ([`super::ev_power_fit`]); the energy predictions use this model. The default.
    #[default]
    Power,
}

/// Options of the EV preset.
///
/// Defaults: `massMin` 800 kg, `massMax` 4000 kg, `driveEfficiencyMin` 0.5,
/// `regenEfficiencyMin` 0.3, `auxPowerMax` 5000 W, `rollingMin` 0.005 and `rollingMax` 0.03
/// (c_r; any road tyre is above 0.005), `linearMax` 50 N/(m/s), `dragMin` 0.2 and `dragMax`
/// 1.5 N/(m/s)² (½ρ c_d A_f; 0.2 is c_d A_f = 0.33 m² at ρ = 1.2, below any passenger car,
/// so a low-speed log that cannot see aerodynamic drag still extrapolates to a motorway), `linearTerm` true, `gradeCoefficient`
/// −9.81 m/s², `fitGrade` false, `mass` none (symmetric-efficiency assumption for the report), `maxIterations`
/// 100, `auxPower` none (estimated at standstill), `standstillSpeed` 0.1 m/s,
/// `minStandstillSamples` 5, `objective` power, `regenFadeMax` 10 m/s, `ohmicMax`
/// 5000 W/(m/s²)², `derivativeWindow` none (chosen from the log, see [`fit_ev`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct EvPresetOptions {
    /// Least equivalent mass [kg] (> 0).
    pub mass_min: f64,
    /// Largest equivalent mass [kg] (≥ massMin).
    pub mass_max: f64,
    /// Least drive efficiency η_d, in (0, 1].
    pub drive_efficiency_min: f64,
    /// Least regeneration efficiency η_r, in (0, 1].
    pub regen_efficiency_min: f64,
    /// Largest auxiliary power [W] (≥ 0).
    pub aux_power_max: f64,
    /// Least rolling-resistance coefficient c_r = A/(m_eq g) (≥ 0).
    pub rolling_min: f64,
    /// Largest rolling-resistance coefficient c_r = A/(m_eq g) (≥ rollingMin).
    pub rolling_max: f64,
    /// Largest linear road-load coefficient B [N/(m/s)] (≥ 0).
    pub linear_max: f64,
    /// Least aerodynamic coefficient C = ½ρ c_d A_f [N/(m/s)²] (≥ 0).
    pub drag_min: f64,
    /// Largest aerodynamic coefficient C = ½ρ c_d A_f [N/(m/s)²] (≥ dragMin).
    pub drag_max: f64,
    /// Include the linear road-load term B v.
    pub linear_term: bool,
    /// Fixed θ_α = −g m/m_eq [m/s²] (< 0).
    pub grade_coefficient: f64,
    /// Fit θ_α within [gradeCoefficient, 0] on a log with a slope (the grade check of the
    /// module docs, reported as `physics.gradeShare`) instead of fixing it.
    pub fit_grade: bool,
    /// Known equivalent mass [kg] for the implied efficiencies; `None`: assume η_d = η_r.
    pub mass: Option<f64>,
    /// Levenberg–Marquardt iteration limit.
    pub max_iterations: usize,
    /// Known auxiliary power [W]; `None`: the median measured battery power at standstill.
    pub aux_power: Option<f64>,
    /// Speed [m/s] below which a sample counts as standstill for the auxiliary power.
    pub standstill_speed: f64,
    /// Fewest standstill samples with measured power for the standstill estimate of P_aux;
    /// with fewer, θ_aux is fitted from the speed data within its bounds.
    pub min_standstill_samples: usize,
    /// `power` (default) or `speed`.
    pub objective: EvObjective,
    /// Largest regeneration blend-out speed v_r [m/s] of the power fit (≥ 0; 0: every braking
    /// power is regenerated). 10 m/s (36 km/h) is above the blend-out speed of any road car.
    pub regen_fade_max: f64,
    /// Largest ohmic-loss coefficient κ [W/(m/s²)²] of the power fit (≥ 0; 0: none). 5000 is
    /// a 5 kW loss at a wheel force of m_eq·1 m/s², several times any traction motor's.
    pub ohmic_max: f64,
    /// Half-width [s] of the v̇ window of the power fit and of the energy predictions made with
    /// the fit (> 0); `None`: chosen from the log (see [`fit_ev`]).
    pub derivative_window: Option<f64>,
}

impl Default for EvPresetOptions {
    fn default() -> Self {
        EvPresetOptions {
            mass_min: 800.0,
            mass_max: 4000.0,
            drive_efficiency_min: 0.5,
            regen_efficiency_min: 0.3,
            aux_power_max: 5000.0,
            rolling_min: 0.005,
            rolling_max: 0.03,
            linear_max: 50.0,
            drag_min: 0.2,
            drag_max: 1.5,
            linear_term: true,
            grade_coefficient: -G,
            fit_grade: false,
            mass: None,
            max_iterations: 100,
            aux_power: None,
            standstill_speed: 0.1,
            min_standstill_samples: 5,
            objective: EvObjective::Power,
            regen_fade_max: 10.0,
            ohmic_max: 5000.0,
            derivative_window: None,
        }
    }
}

impl EvPresetOptions {
    /// Checks the options: masses > 0 with massMin ≤ massMax, efficiencies in (0, 1], the
    /// maxima ≥ 0, gradeCoefficient < 0, mass > 0 when given, maxIterations ≥ 1,
    /// derivativeWindow > 0 when given ([`Error::InvalidOption`] naming the field).
    pub fn check(&self) -> Result<()> {
        let pos = |name: &str, x: f64| -> Result<()> {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(Error::option(name, format!("must be > 0, got {x}")))
            }
        };
        pos("massMin", self.mass_min)?;
        pos("massMax", self.mass_max)?;
        if self.mass_max < self.mass_min {
            return Err(Error::option(
                "massMax",
                format!(
                    "must be ≥ massMin ({}), got {}",
                    self.mass_min, self.mass_max
                ),
            ));
        }
        for (name, x) in [
            ("driveEfficiencyMin", self.drive_efficiency_min),
            ("regenEfficiencyMin", self.regen_efficiency_min),
        ] {
            if !(x.is_finite() && x > 0.0 && x <= 1.0) {
                return Err(Error::option(name, format!("must be in (0, 1], got {x}")));
            }
        }
        for (name, x) in [
            ("auxPowerMax", self.aux_power_max),
            ("rollingMin", self.rolling_min),
            ("rollingMax", self.rolling_max),
            ("linearMax", self.linear_max),
            ("dragMin", self.drag_min),
            ("dragMax", self.drag_max),
            ("regenFadeMax", self.regen_fade_max),
            ("ohmicMax", self.ohmic_max),
        ] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(Error::option(name, format!("must be ≥ 0, got {x}")));
            }
        }
        if self.rolling_max < self.rolling_min {
            return Err(Error::option(
                "rollingMax",
                format!(
                    "must be ≥ rollingMin ({}), got {}",
                    self.rolling_min, self.rolling_max
                ),
            ));
        }
        if self.drag_max < self.drag_min {
            return Err(Error::option(
                "dragMax",
                format!(
                    "must be ≥ dragMin ({}), got {}",
                    self.drag_min, self.drag_max
                ),
            ));
        }
        if !(self.grade_coefficient.is_finite() && self.grade_coefficient < 0.0) {
            return Err(Error::option(
                "gradeCoefficient",
                format!("must be < 0 m/s², got {}", self.grade_coefficient),
            ));
        }
        if let Some(m) = self.mass {
            pos("mass", m)?;
        }
        if let Some(p) = self.aux_power {
            if !(p.is_finite() && (0.0..=self.aux_power_max).contains(&p)) {
                return Err(Error::option(
                    "auxPower",
                    format!(
                        "must be in [0, auxPowerMax = {}] W, got {p}",
                        self.aux_power_max
                    ),
                ));
            }
        }
        if !(self.standstill_speed.is_finite() && self.standstill_speed > 0.0) {
            return Err(Error::option(
                "standstillSpeed",
                format!("must be > 0 m/s, got {}", self.standstill_speed),
            ));
        }
        if self.max_iterations == 0 {
            return Err(Error::option("maxIterations", "must be ≥ 1"));
        }
        if let Some(w) = self.derivative_window {
            if !(w.is_finite() && w > 0.0) {
                return Err(Error::option(
                    "derivativeWindow",
                    format!("must be > 0 s, got {w}"),
                ));
            }
        }
        Ok(())
    }
}

/// The preset's terms for a log: `u+/v`, `u-/v`, `1/v`, `1`, `v` (if `linearTerm`), `v2`, and
/// `alpha` when the log has a slope.
pub fn ev_terms(log: &Log, opts: &EvPresetOptions) -> Vec<Term> {
    let mut t = vec![Term::UPosOverV, Term::UNegOverV, Term::InvV, Term::One];
    if opts.linear_term {
        t.push(Term::V);
    }
    t.push(Term::V2);
    if log.alpha.is_some() {
        t.push(Term::Alpha);
    }
    t
}

/// The [`FitSpec`] of the preset for `log`: terms, bounds (see the module docs), θ_α fixed,
/// no efficiency fit (the efficiencies are inside θ⁺, θ⁻).
///
/// Errors: invalid options ([`Error::InvalidOption`]); a log whose input is not power
/// ([`Error::InvalidOption`] on `input`).
pub fn ev_fit_spec(log: &Log, opts: &EvPresetOptions) -> Result<FitSpec> {
    opts.check()?;
    if log.input != InputKind::Power {
        return Err(Error::option(
            "input",
            "the EV preset needs a log whose input u is battery power [W] (inputKind power)",
        ));
    }
    let (m0, m1) = (opts.mass_min, opts.mass_max);
    let b = |term: Term, min: f64, max: f64| Bound { term, min, max };
    let mut bounds = vec![
        b(Term::UPosOverV, opts.drive_efficiency_min / m1, 1.0 / m0),
        b(
            Term::UNegOverV,
            1.0 / m1,
            1.0 / (opts.regen_efficiency_min * m0),
        ),
        b(Term::InvV, -opts.aux_power_max / m0, 0.0),
        b(Term::One, -opts.rolling_max * G, -opts.rolling_min * G),
        b(Term::V2, -opts.drag_max / m0, -opts.drag_min / m1),
    ];
    if opts.linear_term {
        bounds.push(b(Term::V, -opts.linear_max / m0, 0.0));
    }
    let fixed = match (log.alpha.is_some(), opts.fit_grade) {
        (true, false) => vec![FixedParam {
            term: Term::Alpha,
            value: opts.grade_coefficient,
        }],
        (true, true) => {
            bounds.push(b(Term::Alpha, opts.grade_coefficient, 0.0));
            vec![]
        }
        (false, _) => vec![],
    };
    Ok(FitSpec {
        terms: Some(ev_terms(log, opts)),
        fixed,
        bounds,
        fit_efficiency: Some(false),
        max_iterations: opts.max_iterations,
        input_lag: super::spec::InputLag::Off,
        ..FitSpec::default()
    })
}

/// Physical quantities implied by a fitted EV-preset model (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct EvPhysics {
    /// Equivalent mass m_eq [kg] (given, or 1/√(θ⁺θ⁻) under η_d = η_r).
    pub equivalent_mass: f64,
    /// m_eq/η_d = 1/θ⁺ [kg], identified without assumptions.
    pub mass_over_drive_efficiency: f64,
    /// η_r m_eq = 1/θ⁻ [kg], identified without assumptions.
    pub mass_times_regen_efficiency: f64,
    /// η_d η_r = θ⁺/θ⁻, the round-trip efficiency, identified without assumptions.
    pub round_trip_efficiency: f64,
    /// η_d.
    pub drive_efficiency: f64,
    /// η_r.
    pub regen_efficiency: f64,
    /// Road load A = −θ_1 m_eq [N].
    pub road_load_a: f64,
    /// Road load B = −θ_v m_eq [N/(m/s)] (0 without the term).
    pub road_load_b: f64,
    /// Road load C = −θ_v2 m_eq [N/(m/s)²].
    pub road_load_c: f64,
    /// Rolling-resistance coefficient A/(m_eq g).
    pub rolling_coefficient: f64,
    /// Auxiliary power P_aux = −θ_aux/θ⁺ [W], identified without assumptions.
    pub aux_power: f64,
    /// Regeneration blend-out speed v_r [m/s] ([`crate::model::PowerLosses`]; 0 without), identified
    /// without assumptions.
    pub regen_fade_speed: f64,
    /// Ohmic loss κ [W/(m/s²)²] ([`crate::model::PowerLosses`]; 0 without): the battery power lost at an
    /// acceleration budget of 1 m/s², identified without assumptions.
    pub ohmic_loss: f64,
    /// κ/m_eq² [W/N²]: the ohmic loss per squared wheel force (depends on m_eq).
    pub ohmic_coefficient: f64,
    /// How m_eq and the efficiencies were separated.
    pub assumption: String,
    /// θ_α/gradeCoefficient when θ_α was fitted (`fitGrade` on a log with a slope): the share
    /// of the elevation's grade force the speed data support; `None` when θ_α was fixed.
    pub grade_share: Option<f64>,
}

impl EvPhysics {
    /// Implied quantities of a split-power model, with an optional known equivalent mass [kg].
    ///
    /// Errors: [`Error::InvalidModel`] when the model has no split power input; a non-positive
    /// or non-finite `mass` ([`Error::InvalidOption`]).
    pub fn from_model(model: &Model, mass: Option<f64>) -> Result<EvPhysics> {
        if !model.is_split_power() {
            return Err(Error::InvalidModel {
                message: "implied EV quantities need the split power input `u+/v`, `u-/v`".into(),
            });
        }
        model.validate()?;
        let (p, n) = model.split_coefficients();
        let c = |t: Term| model.coefficient(t).unwrap_or(0.0);
        let losses = model.losses.unwrap_or_default();
        let (m_eq, assumption) = match mass {
            Some(m) if m.is_finite() && m > 0.0 => (m, format!("equivalent mass given: {m} kg")),
            Some(m) => return Err(Error::option("mass", format!("must be > 0 kg, got {m}"))),
            None => (
                1.0 / (p * n).sqrt(),
                "drive and regen efficiency assumed equal (speed data identify only their \
                 product); m_eq = 1/√(θ⁺θ⁻)"
                    .to_string(),
            ),
        };
        Ok(EvPhysics {
            equivalent_mass: m_eq,
            mass_over_drive_efficiency: 1.0 / p,
            mass_times_regen_efficiency: 1.0 / n,
            round_trip_efficiency: p / n,
            drive_efficiency: p * m_eq,
            regen_efficiency: 1.0 / (n * m_eq),
            road_load_a: -c(Term::One) * m_eq,
            road_load_b: -c(Term::V) * m_eq,
            road_load_c: -c(Term::V2) * m_eq,
            rolling_coefficient: -c(Term::One) / G,
            aux_power: -c(Term::InvV) / p,
            regen_fade_speed: losses.regen_fade_speed,
            ohmic_loss: losses.ohmic,
            ohmic_coefficient: losses.ohmic / (m_eq * m_eq),
            assumption,
            grade_share: None,
        })
    }
}

/// The auxiliary power [W] and how it was found: `auxPower` when given; else the median
/// measured battery power over standstill samples (v < `standstillSpeed`), when there are at
/// least `minStandstillSamples` of them, clipped to [0, auxPowerMax]; else `None`.
pub fn standstill_aux_power(log: &Log, opts: &EvPresetOptions) -> Option<(f64, String)> {
    if let Some(p) = opts.aux_power {
        return Some((p, "given".into()));
    }
    let power = log.power.as_ref()?;
    let mut at_rest: Vec<f64> = (0..log.len().min(power.len()))
        .filter(|&k| log.v[k] < opts.standstill_speed && power[k].is_finite())
        .map(|k| power[k])
        .collect();
    if at_rest.len() < opts.min_standstill_samples.max(1) {
        return None;
    }
    at_rest.sort_by(f64::total_cmp);
    let med = at_rest[at_rest.len() / 2];
    Some((
        med.clamp(0.0, opts.aux_power_max),
        format!(
            "median battery power over {} standstill samples (v < {} m/s)",
            at_rest.len(),
            opts.standstill_speed
        ),
    ))
}

/// An EV-preset fit: the report, the model to predict with, and the implied quantities.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct EvFit {
    /// The fit report of [`fit`] with the preset's spec.
    pub report: FitReport,
    /// The model to predict with: `report.model` with ideal efficiency (u already is battery
    /// power, so `Model::battery_power` = u) and, for a flat log, the fixed grade term
    /// θ_α = `gradeCoefficient` appended.
    pub model: Model,
    /// Implied physical quantities.
    pub physics: EvPhysics,
    /// How P_aux was found: `"given"`, the standstill median, or fitted from speed data.
    pub aux_power_source: String,
    /// The power-domain refinement, when `objective` is `power`.
    pub power_fit: Option<PowerFit>,
    /// Half-width [s] of the v̇ window the model was fitted with; energy predictions with this
    /// model should differentiate speed the same way ([`super::cross_validate`] does).
    pub derivative_window: f64,
    /// The windows tried by the power fit and the power RMS of each, `[window s, RMS W]`.
    pub derivative_window_search: Vec<[f64; 2]>,
}

/// Fits the EV preset to a battery-power log (see the module docs).
///
/// The power fit differentiates speed over ±`derivativeWindow`; when it is not given it is
/// fitted once for each window (k + ½)·Δt, k = 1…4 (Δt the median sampling interval), and the
/// fit with the least power RMS on this log is kept (`derivativeWindow`, `derivativeWindowSearch` say which and why). Only the
/// training log is used for the choice.
///
/// Errors: an invalid log ([`super::validate_log`], checked before anything reads it), those
/// of [`ev_fit_spec`] and of [`fit`] (empty or invalid log, too few moving
/// samples, constant input or speed, singular Jacobian). The log's warnings are in
/// `report.warnings`.
pub fn fit_ev(log: &Log, opts: &EvPresetOptions) -> Result<EvFit> {
    fit_ev_with_progress(log, opts, None)
}

/// [`fit_ev`], telling `progress(done, total)` as it advances ([`super::progress`]): one step
/// for the speed fit, one per derivative window of the power fit, the last when the result is
/// ready. The result is the same as [`fit_ev`]'s.
pub fn fit_ev_with_progress(
    log: &Log,
    opts: &EvPresetOptions,
    progress: Option<&mut dyn FnMut(usize, usize)>,
) -> Result<EvFit> {
    let mut progress = Progress::new(progress);
    super::validate_log(log)?;
    let mut spec = ev_fit_spec(log, opts)?;
    let refine = opts.objective == EvObjective::Power && log.power.is_some();
    let windows = match opts.derivative_window {
        Some(w) => vec![w],
        None => candidate_windows(&log.t),
    };
    progress.plan(2 + if refine { windows.len() } else { 0 });
    let aux = standstill_aux_power(log, opts);
    let aux_fixed = aux.is_some();
    let (report, mut model, source) = match aux {
        Some((p_aux, source)) => {
            // Known P_aux: fit the wheel-side power u − P_aux (the split then falls on the sign
            // of the wheel power), then book the auxiliaries as θ_aux = −θ⁺ P_aux.
            let mut shifted = log.clone();
            for u in shifted.u.iter_mut() {
                *u -= p_aux;
            }
            if let Some(t) = spec.terms.as_mut() {
                t.retain(|&t| t != Term::InvV);
            }
            spec.bounds.retain(|b| b.term != Term::InvV);
            let report = fit(&shifted, &spec)?;
            let mut model = report.model.clone();
            let thp = model.coefficient(Term::UPosOverV).unwrap_or(0.0);
            model.terms.insert(2, Term::InvV);
            model.theta.insert(2, -thp * p_aux);
            (report, model, format!("{source}: {p_aux:.0} W"))
        }
        None => {
            let report = fit(log, &spec)?;
            let model = report.model.clone();
            (
                report,
                model,
                "fitted from the speed data (no standstill power)".into(),
            )
        }
    };
    progress.step();
    let mut window = opts.derivative_window.unwrap_or(spec.derivative_window);
    let mut search = Vec::new();
    let power_fit = if refine {
        let (p, _) = model.split_coefficients();
        let p_aux = -model.coefficient(Term::InvV).unwrap_or(0.0) / p;
        let p_aux = p_aux.clamp(0.0, opts.aux_power_max);
        let aux_max = if aux_fixed { p_aux } else { opts.aux_power_max };
        let mut best: Option<(Model, PowerFit)> = None;
        for w in windows {
            let setup = PowerFitSetup {
                aux_power: p_aux,
                aux_max,
                bounds: &spec.bounds,
                derivative_window: w,
                max_iterations: opts.max_iterations,
                regen_fade_max: opts.regen_fade_max,
                ohmic_max: opts.ohmic_max,
            };
            let (refined, _, summary) = refine_power(&model, log, &setup)?;
            search.push([w, summary.rmse]);
            progress.step();
            if best.as_ref().is_none_or(|(_, b)| summary.rmse < b.rmse) {
                best = Some((refined, summary));
            }
        }
        best.map(|(refined, summary)| {
            model = refined;
            window = summary.derivative_window;
            summary
        })
    } else {
        None
    };
    model.efficiency = Efficiency::IDEAL;
    if !model.terms.contains(&Term::Alpha) {
        model.terms.push(Term::Alpha);
        model.theta.push(opts.grade_coefficient);
    }
    model.validate()?;
    let mut physics = EvPhysics::from_model(&model, opts.mass)?;
    if opts.fit_grade && log.alpha.is_some() {
        physics.grade_share = model
            .coefficient(Term::Alpha)
            .map(|a| a / opts.grade_coefficient);
    }
    progress.finish();
    Ok(EvFit {
        report,
        model,
        physics,
        aux_power_source: source,
        power_fit,
        derivative_window: window,
        derivative_window_search: search,
    })
}

/// The v̇ windows the power fit tries when `derivativeWindow` is not given: (k + ½) Δt,
/// k = 1…4, with Δt the median sampling interval (the 3- to 9-point stencils of the local
/// quadratic of [`super::energy::smoothed_derivative`]; the ½ keeps jittered neighbours in).
/// The measured battery power is used unsmoothed, so the window that explains it best is the
/// one whose v̇ has the power's bandwidth; it is picked by the power RMS on the training log.
fn candidate_windows(t: &[f64]) -> Vec<f64> {
    let mut dt: Vec<f64> = t
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| d.is_finite() && *d > 0.0)
        .collect();
    if dt.is_empty() {
        return vec![1.0];
    }
    dt.sort_by(f64::total_cmp);
    let h = dt[dt.len() / 2];
    (1..=4).map(|k| (k as f64 + 0.5) * h).collect()
}
