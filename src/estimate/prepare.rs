//! Log validation and the sample selection the estimators work on.

use super::FitSpec;
use crate::data::Log;
use crate::model::{InputKind, Term};
use crate::{Error, Result};

/// The validated samples of a log, with the exclusion rule applied.
#[derive(Debug, Clone)]
pub(crate) struct Data {
    pub t: Vec<f64>,
    pub v: Vec<f64>,
    pub u: Vec<f64>,
    /// Slope [rad] (zeros when the log has none).
    pub alpha: Vec<f64>,
    /// Whether sample k enters the cost (and the equation-error regression).
    pub used: Vec<bool>,
    /// Runs `[start, end)` simulated each from its own v̂_0 (power form: the runs of used
    /// samples; force form: the whole log).
    pub segments: Vec<(usize, usize)>,
    pub n_used: usize,
    /// Speed below which u/v is evaluated at this speed (the model's rule) [m/s].
    pub vmin: f64,
    /// The exclusion rule in words.
    pub rule: String,
    /// Lagged input u_m at the start of each segment (empty: u_m = u there). Set by the
    /// held-out evaluation, whose runs start inside the log where the lag state is known.
    pub um0: Vec<f64>,
    /// Sample indices where a piece of a sub-log ([`Data::sub_log`]) starts (after the
    /// first): the samples before it are not its neighbours in time, so the lag state does not
    /// run on across it (u_m = u there). Empty for a whole log.
    pub breaks: Vec<usize>,
}

fn check_column(name: &str, x: &[f64], n: usize) -> Result<()> {
    if x.len() != n {
        return Err(Error::option(
            name,
            format!("has {} values but `t` has {n}", x.len()),
        ));
    }
    if let Some(k) = x.iter().position(|a| !a.is_finite()) {
        return Err(Error::NonFinite {
            row: k + 1,
            column: name.into(),
        });
    }
    Ok(())
}

/// Checks a constructed [`Log`]: equal lengths, finite values, strictly increasing time,
/// v ≥ 0, a positive torque radius. Rows in errors are 1-based.
pub fn validate_log(log: &Log) -> Result<()> {
    let n = log.t.len();
    if n == 0 {
        return Err(Error::Empty { what: "log".into() });
    }
    check_column("t", &log.t, n)?;
    check_column("v", &log.v, n)?;
    check_column("u", &log.u, n)?;
    if let Some(a) = &log.alpha {
        check_column("alpha", a, n)?;
        if let Some(k) = a.iter().position(|x| x.abs() > 0.5) {
            return Err(Error::OutOfRange {
                row: k + 1,
                column: "alpha".into(),
                value: a[k],
                min: -0.5,
                max: 0.5,
                unit: "rad".into(),
                hint: "slope must be in radians, not percent or degrees".into(),
            });
        }
    }
    if let Some(p) = &log.power {
        check_column("power", p, n)?;
    }
    for k in 1..n {
        if log.t[k] <= log.t[k - 1] {
            return Err(Error::time_not_increasing(k, &log.t));
        }
    }
    if let Some(k) = log.v.iter().position(|&v| v < 0.0) {
        return Err(Error::negative_speed(
            k + 1,
            log.v[k],
            "speed must be non-negative",
        ));
    }
    if let InputKind::Torque { radius } = log.input {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(Error::option(
                "input.radius",
                format!("torque radius must be > 0 m, got {radius}"),
            ));
        }
    }
    Ok(())
}

/// The terms the structure search starts from (or the user's list, checked).
pub(crate) fn candidate_terms(log: &Log, spec: &FitSpec) -> Result<(Vec<Term>, bool)> {
    let input = match log.input {
        InputKind::Power => Term::UOverV,
        _ => Term::U,
    };
    match &spec.terms {
        Some(ts) => {
            for (i, t) in ts.iter().enumerate() {
                if ts[..i].contains(t) {
                    return Err(Error::option("terms", format!("term `{t}` appears twice")));
                }
            }
            let inputs: Vec<&Term> = ts.iter().filter(|t| t.is_input()).collect();
            let split = ts.contains(&Term::UPosOverV) || ts.contains(&Term::UNegOverV);
            if split {
                if !(ts.contains(&Term::UPosOverV)
                    && ts.contains(&Term::UNegOverV)
                    && inputs.len() == 2)
                {
                    return Err(Error::option(
                        "terms",
                        "the split power input needs both `u+/v` and `u-/v` and no other input term",
                    ));
                }
                if log.input != InputKind::Power {
                    return Err(Error::option(
                        "terms",
                        format!(
                            "`u+/v` and `u-/v` need a power input log; use `{input}` for this log"
                        ),
                    ));
                }
            } else if inputs.len() != 1 {
                return Err(Error::option(
                    "terms",
                    format!(
                        "needs exactly one input term (`{input}` for this log), found {}",
                        inputs.len()
                    ),
                ));
            }
            if !split && *inputs[0] != input {
                return Err(Error::option(
                    "terms",
                    format!(
                        "input term `{}` does not match the log's input kind; use `{input}`",
                        inputs[0]
                    ),
                ));
            }
            if log.alpha.is_none() {
                if let Some(t) = ts.iter().find(|t| matches!(t, Term::Alpha | Term::Alpha2)) {
                    return Err(Error::option(
                        "terms",
                        format!("term `{t}` needs a slope column but the log has no `alpha`"),
                    ));
                }
            }
            Ok((ts.clone(), false))
        }
        None => {
            let mut ts = vec![input, Term::One, Term::V, Term::V2];
            if log.alpha.is_some() {
                ts.extend([Term::Alpha, Term::Alpha2]);
            }
            Ok((ts, true))
        }
    }
}

impl Data {
    /// Applies the exclusion rule. Power form: samples with v_k < `minSpeedPowerForm` are
    /// excluded and split the log into separately simulated runs. Force/torque form: samples
    /// with v_k < `minSpeedForceForm` are left out of the cost but simulated through.
    pub(crate) fn new(log: &Log, power_form: bool, spec: &FitSpec) -> Result<Data> {
        let n = log.len();
        let vmin = spec.min_speed_power_form;
        if !(vmin.is_finite() && vmin > 0.0) {
            return Err(Error::option(
                "minSpeedPowerForm",
                format!("must be > 0 m/s, got {vmin}"),
            ));
        }
        let vstop = spec.min_speed_force_form;
        if !(vstop.is_finite() && vstop >= 0.0) {
            return Err(Error::option(
                "minSpeedForceForm",
                format!("must be ≥ 0 m/s, got {vstop}"),
            ));
        }
        let (used, segments, rule) = if power_form {
            let used: Vec<bool> = log.v.iter().map(|&v| v >= vmin).collect();
            let mut segments = Vec::new();
            let mut k = 0;
            while k < n {
                if used[k] {
                    let s = k;
                    while k < n && used[k] {
                        k += 1;
                    }
                    segments.push((s, k));
                } else {
                    k += 1;
                }
            }
            let rule = format!(
                "power form: samples with measured speed below {vmin} m/s are excluded (u/v is \
                 singular at standstill); each of the {} remaining runs is simulated from its own \
                 estimated initial speed",
                segments.len()
            );
            (used, segments, rule)
        } else {
            let used: Vec<bool> = log.v.iter().map(|&v| v >= vstop).collect();
            let rule = format!(
                "force/torque form: samples with measured speed below {vstop} m/s (standstill: \
                 brake hold and the sensor's clipping at 0 are not modelled) are left out of the \
                 cost; the whole log is simulated as one run"
            );
            (used, vec![(0, n)], rule)
        };
        let n_used = used.iter().filter(|&&b| b).count();
        Ok(Data {
            t: log.t.clone(),
            v: log.v.clone(),
            u: log.u.clone(),
            alpha: log.alpha.clone().unwrap_or_else(|| vec![0.0; n]),
            used,
            segments,
            n_used,
            vmin,
            rule,
            um0: Vec::new(),
            breaks: Vec::new(),
        })
    }

    /// A sub-log for the structure selection ([`super::select`]): `pieces` contiguous pieces of
    /// the log spread evenly over it (piece j centred at (j + ½)/pieces of the used samples),
    /// together about `max_used` used samples; `None` when the log has no more than
    /// `max_used` used samples. Each piece keeps its samples' times (so the derivative
    /// window never spans two pieces) and is simulated from its own initial speed; the
    /// segments are the log's, cut to the pieces.
    pub(crate) fn sub_log(&self, max_used: usize, pieces: usize) -> Option<Data> {
        if self.n_used <= max_used || pieces == 0 {
            return None;
        }
        // Cumulative used count: piece j spans the used samples [c_j − L/2, c_j + L/2).
        let used_idx: Vec<usize> = (0..self.len()).filter(|&k| self.used[k]).collect();
        let per = max_used / pieces;
        let mut ranges: Vec<(usize, usize)> = Vec::with_capacity(pieces);
        for j in 0..pieces {
            let centre = (2 * j + 1) * used_idx.len() / (2 * pieces);
            let first = centre.saturating_sub(per / 2);
            let last = (first + per).min(used_idx.len()) - 1;
            let (a, b) = (used_idx[first], used_idx[last] + 1);
            let a = ranges.last().map_or(a, |r| a.max(r.1));
            if a < b {
                ranges.push((a, b));
            }
        }
        let mut d = Data {
            t: Vec::new(),
            v: Vec::new(),
            u: Vec::new(),
            alpha: Vec::new(),
            used: Vec::new(),
            segments: Vec::new(),
            n_used: 0,
            vmin: self.vmin,
            rule: self.rule.clone(),
            um0: Vec::new(),
            breaks: Vec::new(),
        };
        for &(a, b) in &ranges {
            let off = d.t.len();
            if off > 0 {
                d.breaks.push(off);
            }
            d.t.extend_from_slice(&self.t[a..b]);
            d.v.extend_from_slice(&self.v[a..b]);
            d.u.extend_from_slice(&self.u[a..b]);
            d.alpha.extend_from_slice(&self.alpha[a..b]);
            d.used.extend_from_slice(&self.used[a..b]);
            for &(s0, s1) in &self.segments {
                let (x, y) = (s0.max(a), s1.min(b));
                if x < y {
                    d.segments.push((off + x - a, off + y - a));
                }
            }
        }
        d.n_used = d.used.iter().filter(|&&b| b).count();
        Some(d)
    }

    /// Whether a piece of a sub-log starts in (from, to] (module docs of [`Data::breaks`]).
    pub(crate) fn break_in(&self, from: usize, to: usize) -> bool {
        self.breaks.iter().any(|&b| from < b && b <= to)
    }

    /// The first sample of the piece that holds sample `k` (0 for a whole log).
    pub(crate) fn piece_start(&self, k: usize) -> usize {
        self.breaks
            .iter()
            .copied()
            .filter(|&b| b <= k)
            .max()
            .unwrap_or(0)
    }

    pub(crate) fn len(&self) -> usize {
        self.t.len()
    }

    pub(crate) fn vmax(&self) -> f64 {
        // A comparison, not f64::max (a call in wasm); the speeds are finite.
        self.v.iter().fold(0.0, |m, &x| if x > m { x } else { m })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sub_log_is_pieces_spread_over_the_log_with_their_own_segments() {
        // Power form: runs of 300 samples above v_min separated by 20 at rest.
        let n = 32_000;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 0.1).collect();
        let v: Vec<f64> = (0..n)
            .map(|k| {
                if k % 320 < 20 {
                    0.0
                } else {
                    5.0 + (k % 7) as f64
                }
            })
            .collect();
        let log = Log {
            u: v.iter().map(|x| 1000.0 + 100.0 * x).collect(),
            t,
            v,
            alpha: None,
            power: None,
            input: InputKind::Power,
            warnings: vec![],
        };
        let d = Data::new(&log, true, &FitSpec::default()).unwrap();
        assert!(
            d.sub_log(d.n_used, 3).is_none(),
            "no sub-log of a short enough log"
        );
        let s = d.sub_log(6000, 3).unwrap();
        assert!(s.n_used <= 6000 && s.n_used >= 5900, "{}", s.n_used);
        assert_eq!(s.breaks.len(), 2);
        // Times increase and jump between pieces; the pieces come from the start, middle and end.
        assert!(s.t.windows(2).all(|w| w[1] > w[0]));
        for &b in &s.breaks {
            assert!(s.t[b] - s.t[b - 1] > 100.0, "{} {}", s.t[b - 1], s.t[b]);
        }
        assert!(s.t[0] < 0.25 * log.t[n - 1] && *s.t.last().unwrap() > 0.75 * log.t[n - 1]);
        // Each segment lies in one piece, on used samples only, and the pieces' samples are the log's.
        for &(a, b) in &s.segments {
            assert!(!s.break_in(a, b - 1), "segment ({a}, {b}) spans a break");
            assert!(s.used[a..b].iter().all(|&u| u));
        }
        for k in 0..s.len() {
            let j = log.t.iter().position(|&x| x == s.t[k]).unwrap();
            assert_eq!((s.v[k], s.u[k], s.used[k]), (log.v[j], log.u[j], d.used[j]));
        }
        assert_eq!(s.piece_start(s.breaks[1] + 5), s.breaks[1]);
        assert_eq!(s.piece_start(3), 0);
    }
}
