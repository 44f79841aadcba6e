//! [`Route::from_segments`]: a route from a speed-limit table and an optional slope table.

use super::Route;
use crate::{Error, Result};

impl Route {
    /// Builds a route from contiguous segments `(from [m], to [m], limit [m/s])` and an optional
    /// slope table `(x [m], α [rad])`, linearly interpolated and constant beyond its ends
    /// (`None`: flat).
    ///
    /// The route points are every segment boundary plus every slope point inside the route;
    /// each point carries the limit of the segment that starts at or contains it (a limit
    /// applies from its sign on; the end point carries the last segment's limit). Start and end
    /// speeds are 0. Errors: no segments → `Empty`; a segment not starting where the previous
    /// ended (first at 0), with `to ≤ from`, or non-finite → `InvalidRoute{index}` (segment);
    /// a slope table that is not finite and strictly increasing in x → `InvalidOption{slope}`;
    /// then [`Route::validate`].
    pub fn from_segments(
        segments: &[(f64, f64, f64)],
        slope: Option<&[(f64, f64)]>,
    ) -> Result<Route> {
        if segments.is_empty() {
            return Err(Error::Empty {
                what: "route".into(),
            });
        }
        let bad = |index: usize, message: String| Err(Error::InvalidRoute { index, message });
        for (i, &(from, to, lim)) in segments.iter().enumerate() {
            if !(from.is_finite() && to.is_finite() && lim.is_finite()) {
                return bad(i, format!("segment ({from}, {to}, {lim}) is not finite"));
            }
            if i == 0 && from != 0.0 {
                return bad(0, format!("the first segment starts at {from} m, not 0"));
            }
            if i > 0 {
                let prev = segments[i - 1].1;
                if (from - prev).abs() > 1e-9 * prev.abs().max(1.0) {
                    return bad(
                        i,
                        format!("segment starts at {from} m but the previous one ends at {prev} m (gap or overlap)"),
                    );
                }
            }
            if to <= from {
                return bad(
                    i,
                    format!("segment ends at {to} m, not after its start {from} m"),
                );
            }
        }
        if let Some(s) = slope {
            for (k, &(x, a)) in s.iter().enumerate() {
                if !(x.is_finite() && a.is_finite()) || (k > 0 && x <= s[k - 1].0) {
                    return Err(Error::option(
                        "slope",
                        format!("point {k} ({x}, {a}) must be finite with x strictly increasing"),
                    ));
                }
            }
        }
        let length = segments[segments.len() - 1].1;
        let mut xs: Vec<f64> = segments.iter().map(|s| s.0).collect();
        xs.push(length);
        if let Some(s) = slope {
            xs.extend(s.iter().map(|p| p.0).filter(|&x| x > 0.0 && x < length));
        }
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        let limit = |x: f64| {
            segments
                .iter()
                .find(|s| s.0 <= x && x < s.1)
                .unwrap_or(&segments[segments.len() - 1])
                .2
        };
        let slope_at = |x: f64| match slope {
            None | Some([]) => 0.0,
            Some(s) => interpolate(s, x),
        };
        let speed_limit = xs.iter().map(|&x| limit(x)).collect();
        let slope = xs.iter().map(|&x| slope_at(x)).collect();
        let route = Route::from_rest(xs, speed_limit, slope);
        route.validate()?;
        Ok(route)
    }
}

/// Linear interpolation in a non-empty table sorted by x, constant beyond the ends.
pub(crate) fn interpolate(s: &[(f64, f64)], x: f64) -> f64 {
    let n = s.len();
    if n == 0 {
        return 0.0;
    }
    if x <= s[0].0 {
        return s[0].1;
    }
    if x >= s[n - 1].0 {
        return s[n - 1].1;
    }
    let j = s.partition_point(|p| p.0 <= x).clamp(1, n - 1) - 1;
    let w = (x - s[j].0) / (s[j + 1].0 - s[j].0);
    s[j].1 + w * (s[j + 1].1 - s[j].1)
}
