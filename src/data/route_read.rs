//! Reading a [`Route`] from CSV or JSON text.
//!
//! A route is the fixed position grid of the paper's temporal optimisation (section 6.3): limits
//! and slope depend only on position x_k and so stay constant during the optimisation.
//!
//! Table form (CSV, or JSON `{ x, speedLimit, slope?, startSpeed?, endSpeed? }`, or an array of
//! row objects): position x [m]; speed limit, piecewise constant from each point on, converted
//! by `speedUnit` (detected from `_kmh`/`_mph`, else m/s); slope converted by `slopeUnit`
//! (`rad`; `percent`: α = atan(p/100); `deg`; `fraction`: α = atan(p); detected from the
//! suffix, a bare `grade` column being a fraction). Without a slope column, an elevation column
//! z gives α_i = atan(Δz/Δx) by central differences (one-sided at the ends); without either the
//! route is flat (no warning). Without a limit column `constantSpeedLimit` is used, else
//! `MissingColumn`.
//!
//! Segment form (JSON only): `{ segments: [{from, to?, limitKmh? | limit?}], length?, slope?,
//! startSpeed?, endSpeed? }` — the page's speed-limit table; `to` defaults to the next `from`
//! (the last one to `length`), `limit` is m/s, `slope` a constant [rad] or `[[x, rad], ...]`.
//! JSON `startSpeed`/`endSpeed` [m/s] override the options. Every route is then
//! [`Route::validate`]d.

use super::options::{
    slope_unit_from_header, speed_unit_from_header, RouteOptions, SlopeUnit, SpeedUnit,
};
use super::table::Table;
use super::{Route, Signal, Stop};
use crate::{Error, Result};
use serde::Deserialize;
use serde_json::Value;

const X: &[&str] = &["x", "x_m", "distance", "distance_m", "s", "s_m", "position"];
const LIMIT: &[&str] = &[
    "speedLimit",
    "speed_limit",
    "speed_limit_kmh",
    "v_max",
    "v_max_kmh",
    "vmax",
    "limit",
    "limit_kmh",
    "speed_limit_mps",
];
const SLOPE: &[&str] = &[
    "slope",
    "alpha",
    "grade",
    "slope_rad",
    "grade_pct",
    "grade_percent",
    "slope_pct",
    "slope_percent",
    "slope_deg",
];
const ELEVATION: &[&str] = &["elevation", "elevation_m", "elevation_rel_m", "altitude_m"];

#[derive(Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct SegmentsDoc {
    segments: Vec<SegmentJs>,
    length: Option<f64>,
    slope: Option<SlopeJs>,
    start_speed: Option<f64>,
    end_speed: Option<f64>,
    stops: Option<Vec<Stop>>,
    signals: Option<Vec<Signal>>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct SegmentJs {
    from: f64,
    to: Option<f64>,
    limit_kmh: Option<f64>,
    limit: Option<f64>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum SlopeJs {
    Constant(f64),
    Points(Vec<(f64, f64)>),
}

impl Route {
    /// Reads a route from CSV or JSON, or imports a GPX or GeoJSON track
    /// (`options.format`, auto-detected by default); see the module documentation for the
    /// table forms, units and errors, and [`Route::import`] for tracks, `speedLimits` and the
    /// drawing data and warnings this function leaves out.
    pub fn parse(text: &str, options: &RouteOptions) -> Result<Route> {
        use super::options::RouteFormat;
        if !options.speed_limits.is_empty() {
            return Ok(Route::import(text, options)?.route);
        }
        match options.format {
            RouteFormat::Csv => Route::from_csv(text, options),
            RouteFormat::Json => Route::from_json(text, options),
            RouteFormat::Gpx | RouteFormat::Geojson => Ok(Route::import(text, options)?.route),
            RouteFormat::Auto => match super::route_import::detect(text) {
                RouteFormat::Csv => Route::from_csv(text, options),
                RouteFormat::Json => Route::from_json(text, options),
                _ => Ok(Route::import(text, options)?.route),
            },
        }
    }

    /// Reads a CSV route (header line, one row per point).
    pub fn from_csv(text: &str, options: &RouteOptions) -> Result<Route> {
        if text.trim().is_empty() {
            return Err(Error::Empty {
                what: "route".into(),
            });
        }
        from_table(&Table::from_csv(text, "route")?, options)
    }

    /// Reads a JSON route: the table form or the segment form.
    pub fn from_json(text: &str, options: &RouteOptions) -> Result<Route> {
        let text = text.trim_start_matches('\u{feff}');
        if text.trim().is_empty() {
            return Err(Error::Empty {
                what: "route".into(),
            });
        }
        let value: Value = serde_json::from_str(text).map_err(|e| Error::Format {
            what: "route".into(),
            message: format!("JSON: {e}"),
        })?;
        if value.get("segments").is_some() {
            let doc: SegmentsDoc = serde_json::from_value(value).map_err(|e| Error::Format {
                what: "route".into(),
                message: format!("segment form: {e}"),
            })?;
            return from_segments_doc(doc, options);
        }
        from_table(&Table::from_json_value(&value, "route")?, options)
    }
}

fn from_segments_doc(doc: SegmentsDoc, o: &RouteOptions) -> Result<Route> {
    let n = doc.segments.len();
    let mut segs = Vec::with_capacity(n);
    for (i, s) in doc.segments.iter().enumerate() {
        let to = match (s.to, doc.segments.get(i + 1), doc.length) {
            (Some(to), _, _) => to,
            (None, Some(next), _) => next.from,
            (None, None, Some(l)) => l,
            (None, None, None) => {
                return Err(Error::InvalidRoute {
                    index: i,
                    message: "the last segment has no `to`; give it or `length`".into(),
                })
            }
        };
        let limit = match (s.limit, s.limit_kmh) {
            (Some(l), None) => l,
            (None, Some(k)) => k / 3.6,
            _ => {
                return Err(Error::InvalidRoute {
                    index: i,
                    message: "give exactly one of `limit` [m/s] or `limitKmh` [km/h]".into(),
                })
            }
        };
        segs.push((s.from, to, limit));
    }
    if let (Some(l), Some(last)) = (doc.length, segs.last()) {
        if (l - last.1).abs() > 1e-9 * l.abs().max(1.0) {
            return Err(Error::InvalidRoute {
                index: n.saturating_sub(1),
                message: format!("segments end at {} m but `length` is {l} m", last.1),
            });
        }
    }
    let table = match doc.slope {
        None => None,
        Some(SlopeJs::Constant(a)) => Some(vec![(0.0, a)]),
        Some(SlopeJs::Points(p)) => Some(p),
    };
    let mut r = Route::from_segments(&segs, table.as_deref())?;
    r.start_speed = doc.start_speed.unwrap_or(o.start_speed);
    r.end_speed = doc.end_speed.unwrap_or(o.end_speed);
    r.stops = doc.stops.unwrap_or_else(|| o.stops.clone());
    r.signals = doc.signals.unwrap_or_else(|| o.signals.clone());
    r.validate()?;
    Ok(r)
}

fn from_table(table: &Table, o: &RouteOptions) -> Result<Route> {
    let c = &o.columns;
    let xi = table.require(c.x.as_deref(), X)?;
    let n = table.len_of(xi);
    if n == 0 {
        return Err(Error::Empty {
            what: "route".into(),
        });
    }
    let x = table.numbers(xi, n, "route")?;
    let speed_limit = match table.find(c.speed_limit.as_deref(), LIMIT)? {
        Some(li) => {
            let k = o
                .speed_unit
                .or_else(|| speed_unit_from_header(table.header(li)))
                .unwrap_or(SpeedUnit::MetresPerSecond)
                .to_mps();
            table
                .numbers(li, n, "route")?
                .into_iter()
                .map(|v| v * k)
                .collect()
        }
        None => match o.constant_speed_limit {
            Some(l) => vec![l; n],
            None => {
                return Err(Error::MissingColumn {
                    column: LIMIT.join(" | "),
                    available: format!("{} (or set constantSpeedLimit)", table.available()),
                })
            }
        },
    };
    let slope = match table.find(c.slope.as_deref(), SLOPE)? {
        Some(si) => {
            let unit = o
                .slope_unit
                .or_else(|| slope_unit_from_header(table.header(si), true))
                .unwrap_or(SlopeUnit::Rad);
            table
                .numbers(si, n, "route")?
                .into_iter()
                .map(|p| unit.to_rad(p))
                .collect()
        }
        None => match table.find(c.elevation.as_deref(), ELEVATION)? {
            Some(ei) => gradient(&x, &table.numbers(ei, n, "route")?),
            None => vec![0.0; n],
        },
    };
    let number = |name: &str, default: f64| -> Result<f64> {
        match table.scalar(name) {
            None => Ok(default),
            Some(v) => v
                .as_f64()
                .ok_or_else(|| Error::option(name, format!("must be a number in m/s, got {v}"))),
        }
    };
    let route = Route {
        x,
        speed_limit,
        slope,
        start_speed: number("startSpeed", o.start_speed)?,
        end_speed: number("endSpeed", o.end_speed)?,
        stops: o.stops.clone(),
        signals: o.signals.clone(),
        time_windows: Vec::new(),
    };
    route.validate()?;
    Ok(route)
}

/// α_i = atan(dz/dx) by central differences (one-sided at the ends); 0 where x does not
/// increase (validate reports that).
fn gradient(x: &[f64], z: &[f64]) -> Vec<f64> {
    let n = x.len().min(z.len());
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let dx = x[b] - x[a];
            if dx > 0.0 {
                libm::atan((z[b] - z[a]) / dx)
            } else {
                0.0
            }
        })
        .collect()
}
