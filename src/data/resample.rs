//! Resampling a log onto a uniform time grid with anti-alias filtering.
//!
//! The paper's estimation (section 5.1) assumes samples at t_k = kh; this produces them.
//!
//! Each channel y (v, u, α, P) is taken as the piecewise-linear interpolant ŷ(t) of its
//! samples. The resampled value at grid time τ_k = t_0 + k/f is the mean of ŷ over the centred
//! window [τ_k − T/2, τ_k + T/2], T = 1/f (clipped to the data segment):
//!
//! ```text
//! y_k = (1/|W_k|) ∫_{W_k} ŷ(t) dt,   W_k = [τ_k − T/2, τ_k + T/2] ∩ [segment start, segment end]
//! ```
//!
//! That is a zero-phase moving-average (boxcar) low-pass of width T followed by sampling at
//! τ_k, exact for irregular sampling (the integral of the interpolant is computed in closed
//! form). Its magnitude response |sin(π F T)/(π F T)| is −3 dB at 0.443 f (0.89 × the new
//! Nyquist f/2) and has its first null at f, so content at and above the new sampling rate is
//! removed before decimation. Windows tile the time axis, so the energy ∫P dt is kept.
//! When f is higher than the original rate the window is shorter than the sample spacing and
//! the result approaches plain linear interpolation.
//!
//! Gaps longer than [`super::log_checks::MAX_GAP`] split the log into segments: no grid point is
//! placed inside a gap and no window reaches across one.
//!
//! Failure modes: f not finite or ≤ 0, or more than [`MAX_RESAMPLED_ROWS`] output samples →
//! `InvalidOption{field: "resampleHz"}`; fewer than 2 output samples → `TooFewRows`; a log whose
//! arrays differ in length or whose time is not strictly increasing → `Format` /
//! `NonIncreasingTime`.

use super::log_checks::MAX_GAP;
use super::Log;
use crate::{Error, Result};

/// Most samples [`Log::resample`] will produce.
pub const MAX_RESAMPLED_ROWS: usize = 10_000_000;

impl Log {
    /// Resamples to `hz` [Hz] on the grid t_0 + k/hz after a zero-phase boxcar anti-alias
    /// filter of width 1/hz (see the module documentation for the maths and failure modes).
    pub fn resample(&self, hz: f64) -> Result<Log> {
        if !(hz.is_finite() && hz > 0.0) {
            return Err(Error::option(
                "resampleHz",
                format!("must be a positive rate in Hz, got {hz}"),
            ));
        }
        self.check_shape()?;
        let n = self.len();
        if n < 2 {
            return Err(Error::TooFewRows {
                what: "log".into(),
                rows: n,
                needed: 2,
            });
        }
        let t0 = self.t[0];
        let span = self.t[n - 1] - t0;
        let rows = span * hz + 1.0;
        if !rows.is_finite() || rows > MAX_RESAMPLED_ROWS as f64 {
            return Err(Error::option(
                "resampleHz",
                format!(
                    "{hz} Hz over {span:.1} s would give {rows:.0} samples (at most {MAX_RESAMPLED_ROWS})"
                ),
            ));
        }
        let period = 1.0 / hz;
        // Segments split at long gaps: [a, b] inclusive sample indices.
        let mut segments = Vec::new();
        let mut a = 0usize;
        for k in 1..n {
            if self.t[k] - self.t[k - 1] > MAX_GAP {
                segments.push((a, k - 1));
                a = k;
            }
        }
        segments.push((a, n - 1));

        let mut grid: Vec<(f64, usize)> = Vec::new(); // (τ, segment)
        for (si, &(a, b)) in segments.iter().enumerate() {
            let (ta, tb) = (self.t[a], self.t[b]);
            let k0 = ((ta - t0) * hz - 1e-9).ceil().max(0.0) as usize;
            let mut k = k0;
            loop {
                let tau = t0 + k as f64 * period;
                if tau > tb + 1e-9 * period {
                    break;
                }
                grid.push((tau.min(tb), si));
                k += 1;
            }
        }
        if grid.len() < 2 {
            return Err(Error::TooFewRows {
                what: "resampled log".into(),
                rows: grid.len(),
                needed: 2,
            });
        }

        let filt = |y: &[f64]| -> Vec<f64> {
            let cum = cumulative(&self.t, y);
            grid.iter()
                .map(|&(tau, si)| {
                    let (a, b) = segments[si];
                    let lo = (tau - period / 2.0).max(self.t[a]);
                    let hi = (tau + period / 2.0).min(self.t[b]);
                    if hi - lo <= 0.0 {
                        return interp(&self.t, y, tau);
                    }
                    (integral_to(&self.t, y, &cum, hi) - integral_to(&self.t, y, &cum, lo))
                        / (hi - lo)
                })
                .collect()
        };
        let mut warnings = self.warnings.clone();
        warnings.push(format!(
            "resampled from {n} to {} samples at {hz} Hz (zero-phase boxcar anti-alias filter of width {period} s)",
            grid.len()
        ));
        Ok(Log {
            t: grid.iter().map(|g| g.0).collect(),
            v: filt(&self.v).into_iter().map(|v| v.max(0.0)).collect(),
            u: filt(&self.u),
            alpha: self.alpha.as_deref().map(filt),
            power: self.power.as_deref().map(filt),
            input: self.input,
            warnings,
        })
    }

    /// Equal array lengths and strictly increasing finite time (for logs built by hand).
    pub(crate) fn check_shape(&self) -> Result<()> {
        let n = self.t.len();
        let mut lens = vec![("v", self.v.len()), ("u", self.u.len())];
        if let Some(a) = &self.alpha {
            lens.push(("alpha", a.len()));
        }
        if let Some(p) = &self.power {
            lens.push(("power", p.len()));
        }
        for (name, len) in lens {
            if len != n {
                return Err(Error::Format {
                    what: "log".into(),
                    message: format!("`{name}` has {len} samples but `t` has {n}"),
                });
            }
        }
        for k in 0..n {
            let bad = [Some(self.t[k]), Some(self.v[k]), Some(self.u[k])]
                .into_iter()
                .chain([
                    self.alpha.as_ref().map(|a| a[k]),
                    self.power.as_ref().map(|p| p[k]),
                ])
                .flatten()
                .any(|x| !x.is_finite());
            if bad {
                return Err(Error::NonFinite {
                    row: k + 1,
                    column: "t, v, u, alpha or power".into(),
                });
            }
            if k > 0 && self.t[k] <= self.t[k - 1] {
                return Err(Error::time_not_increasing(k, &self.t));
            }
        }
        Ok(())
    }
}

/// Cumulative trapezoid integral C_k = ∫_{t_0}^{t_k} ŷ dt.
fn cumulative(t: &[f64], y: &[f64]) -> Vec<f64> {
    let mut c = vec![0.0; t.len()];
    for k in 1..t.len() {
        c[k] = c[k - 1] + 0.5 * (y[k - 1] + y[k]) * (t[k] - t[k - 1]);
    }
    c
}

/// ∫_{t_0}^{x} ŷ dt for x within [t_0, t_last].
fn integral_to(t: &[f64], y: &[f64], cum: &[f64], x: f64) -> f64 {
    let j = t.partition_point(|&ti| ti <= x).clamp(1, t.len() - 1) - 1;
    let yx = interp(t, y, x);
    cum[j] + 0.5 * (y[j] + yx) * (x - t[j])
}

/// Linear interpolation ŷ(x), constant beyond the ends.
fn interp(t: &[f64], y: &[f64], x: f64) -> f64 {
    let n = t.len();
    if x <= t[0] {
        return y[0];
    }
    if x >= t[n - 1] {
        return y[n - 1];
    }
    let j = t.partition_point(|&ti| ti <= x).clamp(1, n - 1) - 1;
    let w = (x - t[j]) / (t[j + 1] - t[j]);
    y[j] + w * (y[j + 1] - y[j])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::InputKind;

    fn log(t: Vec<f64>, v: Vec<f64>) -> Log {
        Log {
            u: v.clone(),
            t,
            v,
            alpha: None,
            power: None,
            input: InputKind::Force,
            warnings: vec![],
        }
    }

    #[test]
    fn linear_signal_is_reproduced_and_grid_is_uniform() {
        // Irregular sampling of v = 2 + 0.5 t: the window mean of a line is the line.
        let t: Vec<f64> = (0..200)
            .map(|k| k as f64 * 0.1 + 0.03 * (k % 3) as f64)
            .collect();
        let v: Vec<f64> = t.iter().map(|t| 2.0 + 0.5 * t).collect();
        let r = log(t.clone(), v).resample(2.0).unwrap();
        for (k, (&tk, &vk)) in r.t.iter().zip(&r.v).enumerate() {
            assert!((tk - k as f64 * 0.5).abs() < 1e-12);
            if tk > 0.3 && tk < t[199] - 0.3 {
                assert!((vk - (2.0 + 0.5 * tk)).abs() < 1e-9, "{tk} {vk}");
            }
        }
    }

    #[test]
    fn removes_a_tone_at_the_new_rate_and_keeps_the_mean() {
        // 20 Hz samples of 5 + sin(2π·2 t): a 2 Hz tone falls on the first null of a 0.5 s boxcar.
        let t: Vec<f64> = (0..2000).map(|k| k as f64 * 0.05).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|t| 5.0 + libm::sin(2.0 * std::f64::consts::PI * 2.0 * t))
            .collect();
        let r = log(t, v).resample(2.0).unwrap();
        for &x in &r.v[1..r.v.len() - 1] {
            assert!((x - 5.0).abs() < 0.01, "{x}");
        }
    }

    #[test]
    fn does_not_bridge_a_long_gap() {
        let mut t: Vec<f64> = (0..=10).map(f64::from).collect();
        t.extend((0..=10).map(|k| 100.0 + f64::from(k)));
        let v = vec![1.0; t.len()];
        let r = log(t, v).resample(1.0).unwrap();
        assert_eq!(r.len(), 22);
        assert!(r.t.iter().all(|&x| x <= 10.0 || x >= 100.0));
    }
}
