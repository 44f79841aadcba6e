//! Route import: GPX tracks and routes, GeoJSON lines from map exports, and a speed-limit table
//! laid over any route.
//!
//! [`Route::import`] reads every format [`Route::parse`] reads (CSV and JSON tables, unchanged)
//! plus GPX 1.1 ([`gpx`]) and GeoJSON ([`geojson`]); the format is detected from the content or
//! given as `format`. A track becomes a route by [`track`]: parts joined, jumping fixes dropped,
//! close points merged, distances on the WGS84 ellipsoid ([`geodesy`]), nodes every `spacing`
//! metres (default 10 m) plus the limit changes, the slope from the elevation smoothed over
//! `elevationWindow` metres ([`smoothing`], default 200 m). The result, an [`ImportedRoute`],
//! carries the [`Route`] with `lat`/`lon`/`elevation` per node for drawing, the
//! [`RouteWarning`]s of everything that was changed or assumed, and a [`TrackSummary`] (grade
//! range and the smoothing's noise figure).
//!
//! `speedLimits` (a table of signs `{x, limit}`, in `speedUnit`, default m/s) replaces the
//! limits from each sign's position on, on any route: the signs become nodes (slope and
//! coordinates interpolated there), signs at or beyond the end are ignored with a warning.

pub mod geodesy;
mod geojson;
mod gpx;
pub mod maxspeed;
pub mod smoothing;
pub mod track;

use super::options::{RouteFormat, RouteOptions, SpeedUnit};
use super::Route;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Speed limit [m/s] where a file gives none (GPX, GeoJSON lines without a usable `maxspeed`)
/// and `constantSpeedLimit` is not set: 50 km/h, the general urban limit in most countries.
/// Always reported by a `LIMIT_DEFAULTED` warning.
pub const DEFAULT_SPEED_LIMIT: f64 = 50.0 / 3.6;

/// Speed [m/s] planned where `maxspeed` is `none` (no legal limit), unless `unlimitedSpeed`
/// is given: 130 km/h, the German motorways' advisory speed.
pub const DEFAULT_UNLIMITED_SPEED: f64 = 130.0 / 3.6;

/// What an import changed or assumed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
pub enum WarningCode {
    /// Fixes dropped as outliers (jumps out of the track and back).
    PointsDropped,
    /// Points closer than the merge distance merged into the previous one.
    DuplicatesMerged,
    /// Gaps between fixes or parts bridged by a straight line.
    GapsFilled,
    /// A speed limit not given by the file (missing, not a speed, `none`) set by a default.
    LimitDefaulted,
    /// No elevation at all: the route is flat.
    ElevationMissing,
    /// Some points without elevation: interpolated.
    ElevationFilled,
    /// Map lines reversed to join end to start.
    PartsReversed,
    /// Parts of the file not used (GPX routes beside tracks, GeoJSON points and polygons).
    PartsIgnored,
    /// `speedLimits` signs at or beyond the route's end ignored.
    LimitsOutsideRoute,
}

/// One warning: a stable code, the 0-based input point it concerns (if one), and a message
/// naming what was done and where.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct RouteWarning {
    /// Stable code.
    pub code: WarningCode,
    /// The (first) input point concerned, 0-based among all points of the file.
    pub index: Option<usize>,
    /// What was done, with element and line or feature.
    pub message: String,
}

/// Figures of an imported track.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct TrackSummary {
    /// Points read from the file.
    pub points: usize,
    /// Points left after dropping and merging.
    pub points_used: usize,
    /// Node spacing h [m].
    pub spacing: f64,
    /// Elevation smoothing window W [m].
    pub elevation_window: f64,
    /// Least grade 100·tan α over the nodes [%].
    pub grade_min_percent: f64,
    /// Largest grade [%].
    pub grade_max_percent: f64,
    /// Grade noise σ_g [%] per metre of independent elevation noise at the nodes,
    /// 100/√S_xx of a full window ([`smoothing`]): 0.36 at the defaults.
    pub grade_noise_percent_per_metre: f64,
    /// Sum of the rises of the node elevations [m].
    pub elevation_gain: f64,
    /// Sum of the falls [m].
    pub elevation_loss: f64,
}

/// A route read by [`Route::import`], with what the page draws and what was changed.
///
/// Serialises as the route's own fields plus `format`, `lat`, `lon`, `elevation`,
/// `warnings` and `track`; [`Route`] accepts (and ignores) these when read back, so the object
/// can be passed to the planner as it is.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ImportedRoute {
    /// The route in SI units.
    #[serde(flatten)]
    pub route: Route,
    /// The format that was read (`csv`, `json`, `gpx`, `geojson`).
    pub format: RouteFormat,
    /// Latitude [deg, WGS84] at each node, when the input had coordinates.
    pub lat: Option<Vec<f64>>,
    /// Longitude [deg] at each node.
    pub lon: Option<Vec<f64>>,
    /// Elevation [m] at each node (linear between the file's points, not smoothed), when the
    /// input had coordinates and elevation.
    pub elevation: Option<Vec<f64>>,
    /// What was changed or assumed (empty for a clean table).
    pub warnings: Vec<RouteWarning>,
    /// Figures of an imported track (GPX, GeoJSON), else `None`.
    pub track: Option<TrackSummary>,
}

/// A speed-limit sign of `speedLimits`: `limit` (in `speedUnit`, default m/s) applies from `x`
/// [m] on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct LimitSign {
    /// Position [m] along the route.
    pub x: f64,
    /// Limit from `x` on, in `speedUnit` (m/s by default).
    pub limit: f64,
}

/// The format of `text`: `<` → GPX, JSON with a GeoJSON `type` → GeoJSON, other JSON → JSON,
/// else CSV.
pub(crate) fn detect(text: &str) -> RouteFormat {
    let t = text.trim_start_matches('\u{feff}').trim_start();
    if t.starts_with('<') {
        return RouteFormat::Gpx;
    }
    if t.starts_with('{') {
        if let Ok(serde_json::Value::Object(m)) = serde_json::from_str::<serde_json::Value>(t) {
            if let Some(serde_json::Value::String(ty)) = m.get("type") {
                if geojson::is_geojson_type(ty) {
                    return RouteFormat::Geojson;
                }
            }
        }
        return RouteFormat::Json;
    }
    if t.starts_with('[') {
        return RouteFormat::Json;
    }
    RouteFormat::Csv
}

impl Route {
    /// Reads a route in any format ([`RouteFormat`], detected by default) with its drawing
    /// data, warnings and track figures; see the module documentation.
    ///
    /// Errors: as [`Route::parse`] for tables; malformed XML or JSON → `Format` (with line and
    /// column); no track or lines → `Empty` or `Format`; one point → `TooFewRows`; a bad
    /// coordinate or a jump beyond `maxGap` → `InvalidTrack` naming the point; bad options →
    /// `InvalidOption`; the finished route → [`Route::validate`]'s errors.
    pub fn import(text: &str, options: &RouteOptions) -> Result<ImportedRoute> {
        let format = match options.format {
            RouteFormat::Auto => detect(text),
            f => f,
        };
        let mut warnings = Vec::new();
        let mut out = match format {
            RouteFormat::Gpx | RouteFormat::Geojson => {
                let (source, parts) = if format == RouteFormat::Gpx {
                    gpx::parts(text, &mut warnings)?
                } else {
                    geojson::parts(text, &mut warnings)?
                };
                let b = track::build(source, parts, options, &mut warnings)?;
                ImportedRoute {
                    route: b.route,
                    format,
                    lat: Some(b.lat),
                    lon: Some(b.lon),
                    elevation: b.elevation,
                    warnings,
                    track: Some(b.summary),
                }
            }
            RouteFormat::Csv | RouteFormat::Json | RouteFormat::Auto => ImportedRoute {
                route: if format == RouteFormat::Json {
                    Route::from_json(text, options)?
                } else {
                    Route::from_csv(text, options)?
                },
                format: if format == RouteFormat::Json {
                    RouteFormat::Json
                } else {
                    RouteFormat::Csv
                },
                lat: None,
                lon: None,
                elevation: None,
                warnings,
                track: None,
            },
        };
        if !options.speed_limits.is_empty() {
            let unit = options.speed_unit.unwrap_or(SpeedUnit::MetresPerSecond);
            out.lay_speed_limits(&options.speed_limits, unit)?;
        }
        out.route.validate()?;
        Ok(out)
    }
}

impl ImportedRoute {
    /// Replaces the limits from each sign on (see the module documentation): every sign
    /// position inside the route becomes a node, its slope, latitude, longitude and elevation
    /// linear between the neighbouring nodes.
    ///
    /// Errors: a sign's `x` not finite, negative or not increasing, or its limit not finite and
    /// > 0 → `InvalidOption` naming `speedLimits[i]`.
    pub fn lay_speed_limits(&mut self, signs: &[LimitSign], unit: SpeedUnit) -> Result<()> {
        let k = unit.to_mps();
        for (i, s) in signs.iter().enumerate() {
            if !(s.x.is_finite() && s.x >= 0.0) || (i > 0 && s.x <= signs[i - 1].x) {
                return Err(Error::option(
                    format!("speedLimits[{i}].x"),
                    format!(
                        "must be finite, ≥ 0 and after the previous sign's, got {}",
                        s.x
                    ),
                ));
            }
            crate::error::finite_nonneg(&format!("speedLimits[{i}].limit"), s.limit * k, false)?;
        }
        let length = self.route.length();
        let outside: Vec<usize> = (0..signs.len()).filter(|&i| signs[i].x >= length).collect();
        if let Some(&first) = outside.first() {
            self.warnings.push(RouteWarning {
                code: WarningCode::LimitsOutsideRoute,
                index: None,
                message: format!(
                    "{} of `speedLimits` at or beyond the route's end ({length:.1} m) ignored (first: speedLimits[{first}] at {} m)",
                    if outside.len() == 1 { "1 sign".to_string() } else { format!("{} signs", outside.len()) },
                    signs[first].x
                ),
            });
        }
        for s in signs.iter().filter(|s| s.x < length) {
            self.insert_node(s.x);
        }
        for (i, &xi) in self.route.x.iter().enumerate() {
            if let Some(s) = signs.iter().rev().find(|s| s.x <= xi + 1e-9) {
                self.route.speed_limit[i] = s.limit * k;
            }
        }
        Ok(())
    }

    /// Inserts a node at `p` (0 ≤ p < length) unless one is within 1 nm.
    fn insert_node(&mut self, p: f64) {
        let r = &mut self.route;
        let i = r.x.partition_point(|&v| v < p);
        if r.x.get(i).is_some_and(|&v| (v - p).abs() < 1e-9)
            || (i > 0 && (p - r.x[i - 1]).abs() < 1e-9)
            || i == 0
            || i >= r.x.len()
        {
            return;
        }
        let w = (p - r.x[i - 1]) / (r.x[i] - r.x[i - 1]);
        let slope = r.slope_at(p);
        let limit = r.speed_limit[i - 1];
        r.x.insert(i, p);
        r.slope.insert(i, slope);
        r.speed_limit.insert(i, limit);
        if let (Some(lat), Some(lon)) = (&mut self.lat, &mut self.lon) {
            let (la, lo) = geodesy::interpolate(lat[i - 1], lon[i - 1], lat[i], lon[i], w);
            lat.insert(i, la);
            lon.insert(i, lo);
        }
        if let Some(z) = &mut self.elevation {
            let e = z[i - 1] + w * (z[i] - z[i - 1]);
            z.insert(i, e);
        }
    }
}
