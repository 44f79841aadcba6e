//! Physics checks of a fitted model and the quantities it implies (equivalent mass, road
//! load, grade share).
//!
//! For a road vehicle of equivalent mass m_eq (mass plus rotating inertia) and mass m,
//!
//! ```text
//! m_eq v̇ = F − A − B v − C v² − m g α        (small slope angle; F the traction force)
//! F = u (force), u/R (wheel torque, radius R), η P/v (power P at efficiency η)
//! ```
//!
//! so θ_u = 1/m_eq, 1/(m_eq R) or η/m_eq > 0 (the input accelerates), θ_1 = −A/m_eq < 0
//! (rolling resistance decelerates), θ_v = −B/m_eq ≤ 0, θ_v² = −C/m_eq < 0 (drag decelerates),
//! θ_α = −g m/m_eq (near −g: the grade share s = θ_α/(−g) = m/m_eq is about 0.75–1; it is
//! checked in [[`GRADE_SHARE_MIN`], [`GRADE_SHARE_MAX`]]), θ_{1/v} = −η P_loss/m_eq ≤ 0 (a
//! constant loss power), |θ_α²| ≤ [`ALPHA2_MAX`] (its physical value is c_r g/2 from
//! cos α ≈ 1 − α²/2; a larger one absorbs slope errors, not physics).
//!
//! [`check`] lists each coefficient with its rule and whether it holds; [`implied`] turns θ
//! into m_eq, the road-load coefficients A, B, C, the rolling coefficient and the grade share;
//! [`correlation_warnings`] names parameter pairs whose estimates are correlated beyond
//! [`CORRELATION_LIMIT`] (not separately identifiable from the log).
//!
//! Failure modes: none; a model without an input term or with θ_u ≤ 0 gives no implied
//! quantities (`None`), a check that fails is data (`ok: false`), not an error.

use crate::model::{InputKind, Term};
use serde::{Deserialize, Serialize};

/// Gravitational acceleration g [m/s²] of the checks.
pub const G: f64 = 9.81;
/// Least grade share θ_α/(−g) accepted as physical (m/m_eq of a truck in low gear ≈ 0.75).
pub const GRADE_SHARE_MIN: f64 = 0.6;
/// Largest grade share accepted as physical (m_eq ≥ m; 10 % for estimation error).
pub const GRADE_SHARE_MAX: f64 = 1.1;
/// Largest rolling-resistance coefficient −θ_1/g accepted as physical.
pub const ROLLING_MAX: f64 = 0.05;
/// Largest |θ_α²| accepted as physical: the term's physical value is c_r g/2 (cos α ≈ 1 − α²/2),
/// at most 0.25 for c_r ≤ 0.05.
pub const ALPHA2_MAX: f64 = 0.5;
/// |correlation| above which two parameters are reported as not separately identifiable.
pub const CORRELATION_LIMIT: f64 = 0.99;

/// The check of one coefficient.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct PhysicsCheck {
    /// The term.
    pub term: Term,
    /// Its fitted coefficient θ.
    pub value: f64,
    /// The rule in words, e.g. "< 0 (drag decelerates)".
    pub expected: String,
    /// Whether θ obeys the rule.
    pub ok: bool,
}

/// Physical quantities implied by θ (module docs), for force, torque and power inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ImpliedPhysics {
    /// m_eq [kg]: 1/θ_u (force), 1/(θ_u R) (torque); for a power input m_eq/η = 1/θ_u (the
    /// efficiency η from input power to the wheel is not identified separately).
    pub equivalent_mass: f64,
    /// What `equivalentMass` is for this input kind.
    pub mass_note: String,
    /// Road load A = −θ_1 m_eq [N].
    pub road_load_a: f64,
    /// Road load B = −θ_v m_eq [N/(m/s)] (0 without the term).
    pub road_load_b: f64,
    /// Road load C = −θ_v² m_eq [N/(m/s)²] (0 without the term).
    pub road_load_c: f64,
    /// Rolling-resistance coefficient c_r = −θ_1/g (independent of m_eq).
    pub rolling_coefficient: f64,
    /// Grade share θ_α/(−g) = m/m_eq (`None` without an `alpha` term).
    pub grade_share: Option<f64>,
    /// Power input: constant loss power P_loss = −θ_{1/v}/θ_u [W] (`None` without `1/v`).
    pub loss_power: Option<f64>,
}

fn coef(terms: &[Term], theta: &[f64], t: Term) -> Option<f64> {
    terms.iter().position(|&x| x == t).map(|i| theta[i])
}

/// The rule of one term: (expected in words, predicate); `None` for terms without one.
/// A rule: its words and its predicate.
type Rule = (String, fn(f64) -> bool);

fn rule(t: Term) -> Option<Rule> {
    Some(match t {
        Term::U | Term::UOverV | Term::UPosOverV | Term::UNegOverV => {
            ("> 0 (the input accelerates)".into(), |x| x > 0.0)
        }
        Term::One => (
            format!("in [−{ROLLING_MAX}·g, 0) (rolling resistance decelerates)"),
            |x| x < 0.0 && -x / G <= ROLLING_MAX,
        ),
        Term::V => ("≤ 0 (linear resistance decelerates)".into(), |x| x <= 0.0),
        Term::V2 => ("< 0 (aerodynamic drag decelerates)".into(), |x| x < 0.0),
        Term::Alpha => (
            format!("in [−{GRADE_SHARE_MAX}·g, −{GRADE_SHARE_MIN}·g] (the grade force, −g·m/m_eq)"),
            |x| {
                let s = -x / G;
                (GRADE_SHARE_MIN..=GRADE_SHARE_MAX).contains(&s)
            },
        ),
        Term::InvV => ("≤ 0 (a constant loss power)".into(), |x| x <= 0.0),
        Term::Alpha2 => (
            format!("|θ| ≤ {ALPHA2_MAX} (physically c_r·g/2, from cos α)"),
            |x| x.abs() <= ALPHA2_MAX,
        ),
    })
}

/// Checks every coefficient that has a physical rule (module docs).
pub fn check(terms: &[Term], theta: &[f64]) -> Vec<PhysicsCheck> {
    terms
        .iter()
        .zip(theta)
        .filter_map(|(&t, &x)| {
            rule(t).map(|(expected, ok)| PhysicsCheck {
                term: t,
                value: x,
                expected,
                ok: ok(x),
            })
        })
        .collect()
}

/// The likely cause of a violated rule, for the warning.
fn cause(t: Term, x: f64) -> &'static str {
    match t {
        Term::Alpha if -x / G < GRADE_SHARE_MIN => {
            "the slope column does not show the grade the motion feels (coarse or drifting \
             elevation, e.g. GPS altitude), or the input already contains the grade effort"
        }
        Term::Alpha => "the slope column is scaled wrong (percent or degrees read as radians?)",
        Term::U | Term::UOverV | Term::UPosOverV | Term::UNegOverV => {
            "the input does not drive the speed in this log (wrong column, or speed and input \
             not synchronised)"
        }
        Term::V2 | Term::V | Term::One | Term::InvV => {
            "decelerations the input does not explain (service brakes, clutch open, gear \
             changes) or an input that misses part of the effort (indicated torque without \
             engine friction, speed held between updates) trade off against the road load"
        }
        Term::Alpha2 => {
            "the slope column has errors the α² term absorbs (coarse or drifting elevation), or \
             effects the model lacks"
        }
    }
}

/// One warning per violated rule, naming the term, its value and the likely cause.
pub fn warnings(checks: &[PhysicsCheck]) -> Vec<String> {
    checks
        .iter()
        .filter(|c| !c.ok)
        .map(|c| {
            format!(
                "physics: θ[{}] = {:.4e} violates its physical rule {}; likely cause: {}",
                c.term,
                c.value,
                c.expected,
                cause(c.term, c.value)
            )
        })
        .collect()
}

/// Warnings for parameter pairs with |correlation| > [`CORRELATION_LIMIT`].
pub fn correlation_warnings(terms: &[Term], correlation: &[Vec<f64>]) -> Vec<String> {
    let mut out = Vec::new();
    for i in 0..terms.len() {
        for j in i + 1..terms.len() {
            let r = correlation[i][j];
            if r.abs() > CORRELATION_LIMIT {
                out.push(format!(
                    "unidentifiable: θ[{}] and θ[{}] are correlated at {r:.4}; this log cannot \
                     tell them apart (excite both, or fix one)",
                    terms[i], terms[j]
                ));
            }
        }
    }
    out
}

/// The quantities θ implies (module docs); `None` without a positive input coefficient.
pub fn implied(terms: &[Term], theta: &[f64], input: InputKind) -> Option<ImpliedPhysics> {
    let c = |t| coef(terms, theta, t);
    let thu = c(Term::U)
        .or_else(|| c(Term::UOverV))
        .or_else(|| c(Term::UPosOverV))?;
    if !(thu > 0.0 && thu.is_finite()) {
        return None;
    }
    let (m_eq, note) = match input {
        InputKind::Force => (1.0 / thu, "m_eq = 1/θ_u (force input)".to_string()),
        InputKind::Torque { radius } => (
            1.0 / (thu * radius),
            format!(
                "m_eq = 1/(θ_u R) with the log's torque radius R = {radius} m (a wrong radius \
                 scales m_eq and the road load by the same factor)"
            ),
        ),
        InputKind::Power => (
            1.0 / thu,
            "m_eq/η = 1/θ_u (power input: the efficiency η from the logged power to the wheel \
             is not separable from m_eq; the road load is in the same units)"
                .to_string(),
        ),
    };
    let z = |t| c(t).unwrap_or(0.0);
    Some(ImpliedPhysics {
        equivalent_mass: m_eq,
        mass_note: note,
        road_load_a: -z(Term::One) * m_eq,
        road_load_b: -z(Term::V) * m_eq,
        road_load_c: -z(Term::V2) * m_eq,
        rolling_coefficient: -z(Term::One) / G,
        grade_share: c(Term::Alpha).map(|a| -a / G),
        loss_power: c(Term::InvV).map(|x| -x / thu),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_truck_of_case_a_is_physical_and_implies_its_parameters() {
        let terms = [Term::U, Term::One, Term::V2, Term::Alpha];
        let theta = [2.5e-4, -0.006 * 9.81, -8.0625e-5, -9.81];
        assert!(check(&terms, &theta).iter().all(|c| c.ok));
        let p = implied(&terms, &theta, InputKind::Torque { radius: 0.1 }).unwrap();
        assert!((p.equivalent_mass - 40_000.0).abs() < 1e-6);
        assert!((p.road_load_a - 0.006 * 9.81 * 40_000.0).abs() < 1e-6);
        assert!((p.road_load_c - 3.225).abs() < 1e-9);
        assert!((p.grade_share.unwrap() - 1.0).abs() < 1e-12);
        // Positive drag and a small grade share are named, with a cause.
        let bad = [2.5e-4, -0.05, 1e-5, -2.0];
        let w = warnings(&check(&terms, &bad));
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(w[0].contains("θ[v2]") && w[0].contains("1.0000e-5"));
        assert!(w[1].contains("θ[alpha]") && w[1].contains("elevation"));
    }

    #[test]
    fn strongly_correlated_pairs_are_named() {
        let terms = [Term::U, Term::One, Term::V];
        let corr = vec![
            vec![1.0, 0.2, 0.1],
            vec![0.2, 1.0, -0.995],
            vec![0.1, -0.995, 1.0],
        ];
        let w = correlation_warnings(&terms, &corr);
        assert_eq!(w.len(), 1);
        assert!(w[0].contains("θ[1] and θ[v]"), "{}", w[0]);
    }
}
