//! From the points of a GPX or GeoJSON file to a [`Route`]: joining, cleaning, distances,
//! resampling, limits and slope.
//!
//! 1. **Check** every point: latitude in [−90, 90]°, longitude in [−180, 180]°, elevation finite
//!    (else [`Error::InvalidTrack`] naming the point, its element and line or feature).
//! 2. **Join** the parts (GPX segments, GeoJSON lines) in file order. A GeoJSON line is
//!    reversed when its end, not its start, meets the previous line (map exports store each way
//!    in its own direction), with a warning; its `maxspeed:backward` then applies. A join
//!    longer than `maxGap` is an error naming the part, one above [`JOIN_TOLERANCE`] a warning.
//! 3. **Drop jumping fixes** (GPX tracks only): a fix whose legs to both neighbours exceed
//!    [`SPIKE_MIN`] and five times the distance between those neighbours is an outlier (a jump
//!    out and back); it is dropped with a warning naming it. A leg longer than `maxGap`
//!    (default [`DEFAULT_MAX_GAP`]) that is not such a spike is an error naming the point.
//! 4. **Merge** points closer than d_m to the last kept point: for GPX tracks
//!    d_m = min(`spacing`, [`MAX_MERGE`]), because GPS position noise (σ of a few metres) below
//!    the route's node spacing only adds zig-zag length (standstill jitter); for map geometry
//!    (GPX routes, GeoJSON) d_m = [`DUPLICATE_DISTANCE`]. A merged point's elevation is averaged
//!    into the kept one.
//! 5. **Distance** s_k = Σ d(p_{j−1}, p_j) along the kept points ([`super::geodesy::distance`],
//!    WGS84). Legs of a GPX track longer than [`GAP_WARNING`] are reported as gaps filled by
//!    a straight line.
//! 6. **Nodes** x = 0, h, 2h, … (h = `spacing`, default [`DEFAULT_SPACING`]) and the route's
//!    end, plus every position where the speed limit changes (a grid node closer than h/4 to
//!    one is left out); latitude, longitude and elevation are interpolated linearly in s.
//! 7. **Limits**: each part's limit applies from its first point (GeoJSON `maxspeed`); GPX has
//!    none: `constantSpeedLimit`, else [`super::DEFAULT_SPEED_LIMIT`], with a warning.
//! 8. **Slope** from the elevation at the nodes, smoothed ([`super::smoothing`]); points
//!    without elevation get it by linear interpolation (warning), a file without any is flat
//!    (warning).

use super::maxspeed::MaxSpeed;
use super::smoothing::{smoothed_slope, window_sxx};
use super::{RouteWarning, TrackSummary, WarningCode, DEFAULT_SPEED_LIMIT};
use crate::data::{Route, RouteOptions};
use crate::{Error, Result};

/// Default node spacing h [m] of an imported track (the planner's default grid spacing).
pub const DEFAULT_SPACING: f64 = 10.0;
/// Default longest leg [m] between consecutive points (`maxGap`).
pub const DEFAULT_MAX_GAP: f64 = 5000.0;
/// Largest merge distance [m] for GPS fixes.
pub const MAX_MERGE: f64 = 10.0;
/// Merge distance [m] for map geometry (points this close are the same node).
pub const DUPLICATE_DISTANCE: f64 = 0.5;
/// Joins of parts longer than this [m] are reported.
pub const JOIN_TOLERANCE: f64 = 1.0;
/// Legs of a GPX track longer than this [m] are reported as gaps.
pub const GAP_WARNING: f64 = 250.0;
/// Both legs of a dropped outlier fix exceed this [m].
pub const SPIKE_MIN: f64 = 200.0;
/// Most nodes an imported route may have (length / spacing).
pub const MAX_NODES: f64 = 2_000_000.0;

/// What kind of file the points came from (names the elements in messages).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Source {
    /// GPX `trk/trkseg/trkpt`: recorded fixes.
    GpxTrack,
    /// GPX `rte/rtept`: planned route points.
    GpxRoute,
    /// GeoJSON line coordinates.
    GeoJson,
}

impl Source {
    fn what(self) -> &'static str {
        match self {
            Source::GpxTrack => "GPX track",
            Source::GpxRoute => "GPX route",
            Source::GeoJson => "GeoJSON lines",
        }
    }
}

/// One point as read.
#[derive(Debug, Clone)]
pub(crate) struct RawPoint {
    /// Latitude [deg].
    pub lat: f64,
    /// Longitude [deg].
    pub lon: f64,
    /// Elevation [m], if given.
    pub ele: Option<f64>,
    /// 0-based index among all points of the file.
    pub index: usize,
    /// Where it is (element and line, or feature and coordinate), for messages.
    pub location: String,
}

/// The speed limit a part declares.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum PartLimit {
    /// No limit given.
    Missing,
    /// A parsed tag, with its text for messages.
    Tag(MaxSpeed, String),
}

/// A run of points (GPX segment, GeoJSON line).
#[derive(Debug, Clone)]
pub(crate) struct Part {
    /// `"trkseg 0 of trk 0"`, `"feature 3"`, … for messages.
    pub label: String,
    /// Its points in file order.
    pub points: Vec<RawPoint>,
    /// Limit in the line's direction.
    pub limit: PartLimit,
    /// Limit against the line's direction (`maxspeed:backward`), used when it is reversed.
    pub limit_backward: Option<PartLimit>,
    /// May be reversed to join its neighbours (map geometry).
    pub reversible: bool,
}

/// The built route and what the page draws.
pub(crate) struct Built {
    pub route: Route,
    pub lat: Vec<f64>,
    pub lon: Vec<f64>,
    pub elevation: Option<Vec<f64>>,
    pub summary: TrackSummary,
}

fn warn(w: &mut Vec<RouteWarning>, code: WarningCode, index: Option<usize>, message: String) {
    w.push(RouteWarning {
        code,
        index,
        message,
    });
}

fn dist(a: &RawPoint, b: &RawPoint) -> f64 {
    super::geodesy::distance(a.lat, a.lon, b.lat, b.lon)
}

fn km(d: f64) -> String {
    if d >= 1000.0 {
        format!("{:.1} km", d / 1000.0)
    } else {
        format!("{d:.0} m")
    }
}

/// Checks the route options that only imported tracks use.
pub(crate) fn check_options(o: &RouteOptions) -> Result<()> {
    crate::error::finite_nonneg("spacing", o.spacing, false)?;
    crate::error::finite_nonneg("elevationWindow", o.elevation_window, true)?;
    crate::error::finite_nonneg("maxGap", o.max_gap, false)?;
    crate::error::finite_nonneg("unlimitedSpeed", o.unlimited_speed, false)?;
    if let Some(l) = o.constant_speed_limit {
        crate::error::finite_nonneg("constantSpeedLimit", l, false)?;
    }
    Ok(())
}

/// Builds the route from the parts (see the module documentation); `warnings` collects what
/// was changed.
pub(crate) fn build(
    source: Source,
    mut parts: Vec<Part>,
    o: &RouteOptions,
    warnings: &mut Vec<RouteWarning>,
) -> Result<Built> {
    check_options(o)?;
    parts.retain(|p| !p.points.is_empty());
    let total: usize = parts.iter().map(|p| p.points.len()).sum();
    if total == 0 {
        return Err(Error::Empty {
            what: source.what().into(),
        });
    }
    if total == 1 {
        return Err(Error::TooFewRows {
            what: format!("{} ({})", source.what(), parts[0].points[0].location),
            rows: 1,
            needed: 2,
        });
    }
    for p in parts.iter().flat_map(|p| &p.points) {
        check_point(p)?;
    }
    // 2. Orientation and joins.
    let mut reversed = Vec::new();
    for i in 0..parts.len() {
        if !parts[i].reversible {
            continue;
        }
        let flip = if i == 0 {
            match parts.get(1) {
                Some(next) => {
                    let (s, e) = (
                        &parts[0].points[0],
                        parts[0].points.last().unwrap_or(&parts[0].points[0]),
                    );
                    let near = |p: &RawPoint| {
                        dist(p, &next.points[0]).min(dist(p, next.points.last().unwrap_or(p)))
                    };
                    near(s) < near(e)
                }
                None => false,
            }
        } else {
            let prev_end = parts[i - 1].points.last().cloned();
            match prev_end {
                Some(pe) => {
                    let pts = &parts[i].points;
                    dist(&pe, pts.last().unwrap_or(&pts[0])) < dist(&pe, &pts[0])
                }
                None => false,
            }
        };
        if flip && parts[i].points.len() > 1 {
            let part = &mut parts[i];
            part.points.reverse();
            if let Some(b) = part.limit_backward.take() {
                part.limit = b;
            }
            reversed.push(part.label.clone());
        }
    }
    if !reversed.is_empty() {
        warn(
            warnings,
            WarningCode::PartsReversed,
            None,
            format!(
                "{} reversed to join the previous line end to start ({}): map exports keep each way's own direction",
                plural(reversed.len(), "line"),
                list(&reversed)
            ),
        );
    }
    let mut seq: Vec<(RawPoint, usize)> = Vec::with_capacity(total);
    let mut joins = Vec::new();
    for (pi, part) in parts.iter().enumerate() {
        if let Some((last, lpi)) = seq.last() {
            let d = dist(last, &part.points[0]);
            if d > o.max_gap {
                return Err(Error::InvalidTrack {
                    index: part.points[0].index,
                    location: part.points[0].location.clone(),
                    message: format!(
                        "{} starts {} from the end of {}, more than `maxGap` = {} m; order the parts, split the file or raise `maxGap`",
                        part.label,
                        km(d),
                        parts[*lpi].label,
                        o.max_gap
                    ),
                });
            }
            if d > JOIN_TOLERANCE {
                joins.push(format!(
                    "{} starts {} from the end of {}",
                    part.label,
                    km(d),
                    parts[*lpi].label
                ));
            }
        }
        seq.extend(part.points.iter().cloned().map(|p| (p, pi)));
    }
    if !joins.is_empty() {
        warn(
            warnings,
            WarningCode::GapsFilled,
            None,
            format!(
                "{} joined by a straight line: {}",
                plural(joins.len(), "gap between parts"),
                list(&joins)
            ),
        );
    }
    // 3. Jumping fixes.
    if source == Source::GpxTrack && seq.len() >= 3 {
        let mut kept: Vec<(RawPoint, usize)> = Vec::with_capacity(seq.len());
        let mut dropped = Vec::new();
        for k in 0..seq.len() {
            if k > 0 && k + 1 < seq.len() {
                let prev = kept.last().map_or(&seq[k - 1].0, |p| &p.0);
                let (d1, d2) = (dist(prev, &seq[k].0), dist(&seq[k].0, &seq[k + 1].0));
                let d0 = dist(prev, &seq[k + 1].0);
                if d1.min(d2) > SPIKE_MIN && d1.min(d2) > 5.0 * d0 {
                    dropped.push((seq[k].0.index, seq[k].0.location.clone(), d1.min(d2)));
                    continue;
                }
            }
            kept.push(seq[k].clone());
        }
        if let Some((index, loc, d)) = dropped.first() {
            warn(
                warnings,
                WarningCode::PointsDropped,
                Some(*index),
                format!(
                    "{} dropped as jumps out of the track and back (first: point {index}, {loc}, {} off)",
                    plural(dropped.len(), "fix"),
                    km(*d)
                ),
            );
        }
        seq = kept;
    }
    for k in 1..seq.len() {
        let d = dist(&seq[k - 1].0, &seq[k].0);
        if d > o.max_gap {
            let p = &seq[k].0;
            return Err(Error::InvalidTrack {
                index: p.index,
                location: p.location.clone(),
                message: format!(
                    "jumps {} from the previous point (index {}), more than `maxGap` = {} m; split the track there or raise `maxGap`",
                    km(d),
                    seq[k - 1].0.index,
                    o.max_gap
                ),
            });
        }
    }
    // 4. Merge close points.
    let merge = if source == Source::GpxTrack {
        o.spacing.min(MAX_MERGE)
    } else {
        DUPLICATE_DISTANCE.min(o.spacing)
    };
    let mut pts: Vec<Kept> = Vec::with_capacity(seq.len());
    let mut merged = 0usize;
    let mut first_merged = None;
    let mut prev_part = usize::MAX;
    for (p, pi) in seq {
        let starts_part = pi != prev_part;
        prev_part = pi;
        if let Some(last) = pts.last_mut() {
            if dist(&last.p, &p) < merge {
                // A part's first point merged into the previous part's last one: the kept point
                // is where the new part (and its limit) begins.
                if starts_part {
                    last.part = pi;
                }
                merged += 1;
                first_merged.get_or_insert(p.index);
                if let Some(e) = p.ele {
                    last.ele_sum += e;
                    last.ele_n += 1;
                }
                continue;
            }
        }
        let (ele_sum, ele_n) = p.ele.map_or((0.0, 0), |e| (e, 1));
        pts.push(Kept {
            p,
            part: pi,
            ele_sum,
            ele_n,
        });
    }
    if merged > 0 {
        warn(
            warnings,
            WarningCode::DuplicatesMerged,
            first_merged,
            format!(
                "{} closer than {merge} m to the previous kept point merged into it (first: point {})",
                plural(merged, "point"),
                first_merged.unwrap_or(0)
            ),
        );
    }
    if pts.len() < 2 {
        return Err(Error::TooFewRows {
            what: format!(
                "{} (distinct points more than {merge} m apart)",
                source.what()
            ),
            rows: pts.len(),
            needed: 2,
        });
    }
    // 5. Distances and gaps.
    let mut s = vec![0.0; pts.len()];
    let (mut gaps, mut largest) = (0usize, (0.0f64, 0usize, String::new()));
    for k in 1..pts.len() {
        let d = dist(&pts[k - 1].p, &pts[k].p);
        s[k] = s[k - 1] + d;
        if source == Source::GpxTrack && d > GAP_WARNING {
            gaps += 1;
            if d > largest.0 {
                largest = (d, pts[k].p.index, pts[k].p.location.clone());
            }
        }
    }
    if gaps > 0 {
        warn(
            warnings,
            WarningCode::GapsFilled,
            Some(largest.1),
            format!(
                "{} longer than {GAP_WARNING} m between fixes filled by a straight line (largest {} before point {}, {})",
                plural(gaps, "gap"),
                km(largest.0),
                largest.1,
                largest.2
            ),
        );
    }
    let length = s[s.len() - 1];
    if length / o.spacing > MAX_NODES {
        return Err(Error::option(
            "spacing",
            format!(
                "{length:.0} m at {} m makes more than {MAX_NODES} nodes; raise it",
                o.spacing
            ),
        ));
    }
    // 7. Limits per part.
    let overlay_covers = o.speed_limits.first().is_some_and(|l| l.x <= 0.0);
    let part_limit = resolve_limits(source, &parts, o, overlay_covers, warnings);
    // 8. Elevation at the kept points.
    let have: usize = pts.iter().filter(|k| k.ele_n > 0).count();
    let ele: Option<Vec<f64>> = if have == 0 {
        warn(
            warnings,
            WarningCode::ElevationMissing,
            None,
            format!(
                "no elevation in the {}: the route is flat (slope 0)",
                source.what()
            ),
        );
        None
    } else {
        if have < pts.len() {
            let first = pts.iter().find(|k| k.ele_n == 0).map(|k| k.p.index);
            warn(
                warnings,
                WarningCode::ElevationFilled,
                first,
                format!(
                    "{} without elevation got it by linear interpolation along the route (first: point {})",
                    plural(pts.len() - have, "point"),
                    first.unwrap_or(0)
                ),
            );
        }
        Some(fill_elevation(&s, &pts))
    };
    // 6. Nodes.
    let mut changes: Vec<f64> = Vec::new();
    for k in 1..pts.len() {
        if part_limit[pts[k].part] != part_limit[pts[k - 1].part] {
            changes.push(s[k]);
        }
    }
    let h = o.spacing;
    let near_change = |g: f64| {
        let i = changes.partition_point(|&c| c < g);
        let d_next = changes.get(i).map_or(f64::INFINITY, |&c| c - g);
        let d_prev = if i > 0 {
            g - changes[i - 1]
        } else {
            f64::INFINITY
        };
        d_next.min(d_prev) < 0.25 * h
    };
    let mut x: Vec<f64> = Vec::with_capacity((length / h) as usize + changes.len() + 2);
    let mut k = 0usize;
    loop {
        let g = k as f64 * h;
        if g >= length {
            break;
        }
        if k == 0 || (!near_change(g) && length - g >= 0.25 * h) {
            x.push(g);
        }
        k += 1;
    }
    x.extend(changes.iter().copied().filter(|&c| c > 0.0 && c < length));
    x.sort_by(f64::total_cmp);
    x.dedup();
    x.push(length);
    // Interpolation at the nodes.
    let n = x.len();
    let (mut lat, mut lon) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut z = Vec::with_capacity(n);
    let mut limit = Vec::with_capacity(n);
    let mut j = 0usize;
    for &xi in &x {
        while j + 2 < s.len() && s[j + 1] <= xi {
            j += 1;
        }
        let (a, b) = (&pts[j].p, &pts[j + 1].p);
        let w = ((xi - s[j]) / (s[j + 1] - s[j])).clamp(0.0, 1.0);
        let (la, lo) = super::geodesy::interpolate(a.lat, a.lon, b.lat, b.lon, w);
        lat.push(la);
        lon.push(lo);
        if let Some(e) = &ele {
            z.push(e[j] + w * (e[j + 1] - e[j]));
        }
        // The limit in force from xi on: that of the kept point at or before xi (the point
        // starting at xi when a change falls exactly on it).
        let at = if (s[j + 1] - xi).abs() < 1e-9 {
            j + 1
        } else {
            j
        };
        limit.push(part_limit[pts[at].part]);
    }
    let (slope, elevation) = match ele {
        Some(_) => (smoothed_slope(&x, &z, o.elevation_window), Some(z)),
        None => (vec![0.0; n], None),
    };
    let grade: Vec<f64> = slope.iter().map(|&a| 100.0 * libm::tan(a)).collect();
    let (gmin, gmax) = grade
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &g| {
            (lo.min(g), hi.max(g))
        });
    let (mut gain, mut loss) = (0.0, 0.0);
    if let Some(z) = &elevation {
        for k in 1..n {
            let dz = z[k] - z[k - 1];
            if dz > 0.0 {
                gain += dz;
            } else {
                loss -= dz;
            }
        }
    }
    let sxx = window_sxx(&x, o.elevation_window);
    let summary = TrackSummary {
        points: total,
        points_used: pts.len(),
        spacing: h,
        elevation_window: o.elevation_window,
        grade_min_percent: gmin,
        grade_max_percent: gmax,
        grade_noise_percent_per_metre: if sxx > 0.0 {
            100.0 / sxx.sqrt()
        } else {
            f64::NAN
        },
        elevation_gain: gain,
        elevation_loss: loss,
    };
    Ok(Built {
        route: Route {
            x,
            speed_limit: limit,
            slope,
            start_speed: o.start_speed,
            end_speed: o.end_speed,
            stops: o.stops.clone(),
            signals: o.signals.clone(),
            time_windows: Vec::new(),
        },
        lat,
        lon,
        elevation,
        summary,
    })
}

struct Kept {
    p: RawPoint,
    part: usize,
    ele_sum: f64,
    ele_n: usize,
}

fn check_point(p: &RawPoint) -> Result<()> {
    let bad = |message: String| {
        Err(Error::InvalidTrack {
            index: p.index,
            location: p.location.clone(),
            message,
        })
    };
    if !(p.lat.is_finite() && (-90.0..=90.0).contains(&p.lat)) {
        return bad(format!("latitude {} is outside [−90, 90]°", p.lat));
    }
    if !(p.lon.is_finite() && (-180.0..=180.0).contains(&p.lon)) {
        return bad(format!("longitude {} is outside [−180, 180]°", p.lon));
    }
    if let Some(e) = p.ele {
        if !(e.is_finite() && (-1000.0..=10_000.0).contains(&e)) {
            return bad(format!("elevation {e} m is outside [−1000, 10 000] m"));
        }
    }
    Ok(())
}

/// Elevation at every kept point: the mean of its merged fixes, or linear interpolation in s
/// between the nearest points that have one (the nearest one beyond the ends).
fn fill_elevation(s: &[f64], pts: &[Kept]) -> Vec<f64> {
    let known: Vec<(f64, f64)> = pts
        .iter()
        .zip(s)
        .filter(|(k, _)| k.ele_n > 0)
        .map(|(k, &s)| (s, k.ele_sum / k.ele_n as f64))
        .collect();
    let mut j = 0usize;
    s.iter()
        .map(|&si| {
            while j + 1 < known.len() && known[j + 1].0 <= si {
                j += 1;
            }
            let (s0, z0) = known[j];
            match known.get(j + 1) {
                Some(&(s1, z1)) if si > s0 && s1 > s0 => z0 + (si - s0) / (s1 - s0) * (z1 - z0),
                _ => z0,
            }
        })
        .collect()
}

/// The limit [m/s] of each part, with the defaults applied and reported.
fn resolve_limits(
    source: Source,
    parts: &[Part],
    o: &RouteOptions,
    overlay_covers: bool,
    warnings: &mut Vec<RouteWarning>,
) -> Vec<f64> {
    let default = o.constant_speed_limit.unwrap_or(DEFAULT_SPEED_LIMIT);
    let default_text = match o.constant_speed_limit {
        Some(l) => format!("`constantSpeedLimit` {l} m/s"),
        None => format!(
            "the default {:.2} m/s ({} km/h)",
            DEFAULT_SPEED_LIMIT,
            (DEFAULT_SPEED_LIMIT * 3.6).round()
        ),
    };
    let (mut missing, mut unknown, mut unlimited) = (Vec::new(), Vec::new(), Vec::new());
    let out = parts
        .iter()
        .map(|p| match &p.limit {
            PartLimit::Missing => {
                missing.push(p.label.clone());
                default
            }
            PartLimit::Tag(MaxSpeed::Limit(v), _) => *v,
            PartLimit::Tag(MaxSpeed::Unlimited, _) => {
                unlimited.push(p.label.clone());
                o.unlimited_speed
            }
            PartLimit::Tag(MaxSpeed::Unknown, text) => {
                unknown.push(format!("{} (\"{text}\")", p.label));
                default
            }
        })
        .collect();
    if overlay_covers {
        return out;
    }
    if source != Source::GeoJson {
        if o.constant_speed_limit.is_none() {
            warn(
                warnings,
                WarningCode::LimitDefaulted,
                None,
                format!(
                    "a {} has no speed limits: {default_text} applies everywhere; give `speedLimits` or `constantSpeedLimit`",
                    if source == Source::GpxTrack { "GPX track" } else { "GPX route" }
                ),
            );
        }
        return out;
    }
    if !missing.is_empty() {
        warn(
            warnings,
            WarningCode::LimitDefaulted,
            None,
            format!(
                "{} without `maxspeed` got {default_text}: {}",
                plural(missing.len(), "line"),
                list(&missing)
            ),
        );
    }
    if !unknown.is_empty() {
        warn(
            warnings,
            WarningCode::LimitDefaulted,
            None,
            format!(
                "{} with a `maxspeed` that is not a speed got {default_text}: {}",
                plural(unknown.len(), "line"),
                list(&unknown)
            ),
        );
    }
    if !unlimited.is_empty() {
        warn(
            warnings,
            WarningCode::LimitDefaulted,
            None,
            format!(
                "{} with `maxspeed` = none (no legal limit) planned at `unlimitedSpeed` {:.2} m/s ({:.0} km/h): {}",
                plural(unlimited.len(), "line"),
                o.unlimited_speed,
                o.unlimited_speed * 3.6,
                list(&unlimited)
            ),
        );
    }
    out
}

fn plural(n: usize, what: &str) -> String {
    let what = if n == 1 {
        what.to_string()
    } else if let Some(stem) = what.strip_suffix('x') {
        format!("{stem}xes")
    } else if let Some((head, tail)) = what.split_once(' ') {
        format!("{head}s {tail}")
    } else {
        format!("{what}s")
    };
    format!("{n} {what}")
}

/// At most five items, then "… and N more".
fn list(items: &[String]) -> String {
    let mut s = items.iter().take(5).cloned().collect::<Vec<_>>().join("; ");
    if items.len() > 5 {
        s.push_str(&format!("; … and {} more", items.len() - 5));
    }
    s
}
