//! Options for reading logs ([`LogOptions`]) and routes ([`RouteOptions`]): column mapping and units.
//!
//! Every unit option is `Option`: `None` means "detect it from the header suffix" (for example
//! `speed_kmh` → km/h, `t_ms` → ms, `power_kW` → kW, `grade_pct` → percent) and, when the header
//! says nothing, the SI unit. An explicit unit always wins over the suffix.

use super::{Signal, Stop};
use crate::model::InputKind;
use serde::{Deserialize, Serialize};

/// Unit of the time column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TimeUnit {
    /// Seconds.
    #[serde(rename = "s")]
    Seconds,
    /// Milliseconds (t [s] = t_ms / 1000).
    #[serde(rename = "ms")]
    Milliseconds,
}

impl TimeUnit {
    /// Factor to seconds.
    pub fn to_seconds(self) -> f64 {
        match self {
            TimeUnit::Seconds => 1.0,
            TimeUnit::Milliseconds => 1e-3,
        }
    }
}

/// Unit of a speed column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SpeedUnit {
    /// Metres per second.
    #[serde(rename = "m/s")]
    MetresPerSecond,
    /// Kilometres per hour (v [m/s] = v_kmh / 3.6).
    #[serde(rename = "km/h")]
    KilometresPerHour,
    /// Miles per hour (v [m/s] = 0.44704 · v_mph).
    #[serde(rename = "mph")]
    MilesPerHour,
}

impl SpeedUnit {
    /// Factor to m/s.
    pub fn to_mps(self) -> f64 {
        match self {
            SpeedUnit::MetresPerSecond => 1.0,
            SpeedUnit::KilometresPerHour => 1.0 / 3.6,
            SpeedUnit::MilesPerHour => 0.44704,
        }
    }
}

/// Unit of a slope column. Positive is uphill in every unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum SlopeUnit {
    /// Radians (the angle α itself).
    Rad,
    /// Grade in percent, 100 · rise/run: α = atan(p / 100).
    Percent,
    /// Degrees: α = p · π / 180.
    Deg,
    /// Grade as a fraction rise/run: α = atan(p).
    Fraction,
}

impl SlopeUnit {
    /// Converts a value in this unit to an angle [rad].
    pub fn to_rad(self, p: f64) -> f64 {
        match self {
            SlopeUnit::Rad => p,
            SlopeUnit::Percent => libm::atan(p / 100.0),
            SlopeUnit::Deg => p.to_radians(),
            SlopeUnit::Fraction => libm::atan(p),
        }
    }
}

/// Unit of a power column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PowerUnit {
    /// Watts.
    W,
    /// Kilowatts (P [W] = 1000 · P_kW).
    #[serde(rename = "kW")]
    KW,
}

impl PowerUnit {
    /// Factor to W.
    pub fn to_watts(self) -> f64 {
        match self {
            PowerUnit::W => 1.0,
            PowerUnit::KW => 1000.0,
        }
    }
}

/// Which reader to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Format {
    /// JSON if the first non-blank character is `{` or `[`, CSV otherwise.
    #[default]
    Auto,
    /// CSV with a header line (delimiter `,`, or `;` / tab when the header has no comma).
    Csv,
    /// JSON: an object of arrays, or an array of row objects.
    Json,
}

/// Which reader a route uses (`format` of [`RouteOptions`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum RouteFormat {
    /// Detected from the content: `<` → GPX; a JSON object whose `type` is a GeoJSON type →
    /// GeoJSON; other JSON → the JSON table or segment form; anything else → CSV.
    #[default]
    Auto,
    /// CSV table with a header line.
    Csv,
    /// JSON table or segment form.
    Json,
    /// GPX 1.1 tracks (`trk/trkseg/trkpt`) or routes (`rte/rtept`).
    Gpx,
    /// GeoJSON `LineString` / `MultiLineString` features.
    Geojson,
}

/// Header names of the log columns. `None` tries the common names listed on each field
/// (exact match first, then case-insensitive); a name given here must exist.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct LogColumns {
    /// Time. Default candidates: `t`, `t_s`, `time`, `time_s`, `t_ms`, `time_ms`.
    pub time: Option<String>,
    /// Speed. Default candidates: `v`, `v_mps`, `speed`, `speed_mps`, `v_kmh`, `speed_kmh`,
    /// `v_mph`, `speed_mph`.
    pub speed: Option<String>,
    /// Input u. Default candidates: `u`, `input`, `force`, `force_N`, `u_N`, `torque`,
    /// `torque_Nm`, `u_Nm`, `u_W`, `u_kW`; when none exists and the input is (or may be) power,
    /// the power column is used as u.
    pub input: Option<String>,
    /// Slope. Default candidates: `alpha`, `alpha_rad`, `slope`, `slope_rad`, `grade`,
    /// `grade_pct`, `grade_percent`, `slope_pct`, `slope_percent`, `slope_deg`, `alpha_deg`.
    pub alpha: Option<String>,
    /// Measured (battery) power. Default candidates: `power`, `P`, `power_W`, `power_kW`,
    /// `batt_power_W`, `batt_power_kW`, `battery_power_W`.
    pub power: Option<String>,
    /// Battery voltage [V] for `powerFromVoltageCurrent`. Default candidates: `voltage`, `V`,
    /// `voltage_V`, `batt_voltage_V`.
    pub voltage: Option<String>,
    /// Battery current [A] for `powerFromVoltageCurrent`. Default candidates: `current`, `I`,
    /// `current_A`, `batt_current_A`.
    pub current: Option<String>,
    /// Second voltage channel [V] (no default; only used when named). Its V₂·I₂ is added.
    pub voltage2: Option<String>,
    /// Second current channel [A] (no default; only used when named).
    pub current2: Option<String>,
    /// Elevation [m] for `slopeFromElevation`. Default candidates: `elevation`, `elevation_m`,
    /// `altitude`, `altitude_m`, `alt_m`, `gps_alt_m`.
    pub elevation: Option<String>,
    /// Engine (or motor) speed for `powerFromTorqueSpeed`, in rpm (rad/s when the header ends
    /// in `_rad_s`). Default candidates: `eng_speed_rpm`, `engine_speed_rpm`, `engine_speed`,
    /// `motor_speed_rpm`, `rpm`.
    pub engine_speed: Option<String>,
}

/// How to read a driving log.
///
/// Defaults (`LogOptions::default()`, also what a JS `{}` gives):
/// `columns`: all `None` (common names tried); `timeUnit`, `speedUnit`, `slopeUnit`,
/// `powerUnit`, `inputKind`, `inputScale`: `None` = detected from the header suffix, else
/// s, m/s, rad, W, force (power when the input header names power), scale 1 (1000 for `_kW`);
/// `powerFromVoltageCurrent`: false; `currentSign`: −1; `slopeFromElevation`: false;
/// `elevationWindow`: 200 m; `mergeDuplicateTimes`: false; `resampleHz`: none;
/// `trimStandstill`: false; `decimalComma`: none (detected); `format`: auto;
/// `powerFromTorqueSpeed`: false.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct LogOptions {
    /// Header names of the columns.
    pub columns: LogColumns,
    /// Unit of the time column.
    pub time_unit: Option<TimeUnit>,
    /// Unit of the speed column.
    pub speed_unit: Option<SpeedUnit>,
    /// What u is: `{kind:"force"}`, `{kind:"torque", radius}`, `{kind:"power"}`.
    pub input_kind: Option<InputKind>,
    /// Factor applied to the input column (e.g. 1000 for a kW column of power input).
    pub input_scale: Option<f64>,
    /// Unit of the slope column (`rad`, `percent`, `deg`, `fraction`).
    pub slope_unit: Option<SlopeUnit>,
    /// Unit of the power column.
    pub power_unit: Option<PowerUnit>,
    /// Compute the power column as P = currentSign · (V·I [+ V₂·I₂]) [W], battery discharge
    /// positive. With the default sign −1 this matches the MOTIVES BEV logs, whose current is
    /// negative while discharging. Replaces any `power` column.
    pub power_from_voltage_current: bool,
    /// Sign s in P = s · V · I: −1 (default) when the logger's current is negative on
    /// discharge, +1 when positive on discharge.
    pub current_sign: f64,
    /// Compute the slope from the elevation column: α_k = atan(dz/ds), dz/ds the least-squares
    /// gradient of elevation over distance s = ∫v dt within ±`elevationWindow`/2 of s_k.
    /// Real elevation is coarse (integer metres, updated every ~20 s) so a plain difference
    /// would be mostly zero with spikes.
    pub slope_from_elevation: bool,
    /// Distance window [m] of the elevation gradient (default 200 m).
    pub elevation_window: f64,
    /// Merge rows with a repeated time stamp by averaging them (with a warning) instead of
    /// failing with `DuplicateTime`.
    pub merge_duplicate_times: bool,
    /// Resample to this uniform rate [Hz] after reading (see [`crate::data::Log::resample`]).
    pub resample_hz: Option<f64>,
    /// Drop the leading and trailing standstill (v < 0.1 m/s), keeping one standstill sample
    /// next to the motion at each end.
    pub trim_standstill: bool,
    /// Text numbers use a decimal comma (`3,5`): `None` detects it for CSV separated by `;` or
    /// a tab (digits, comma, digits, and no decimal point in the first 50 rows); `true` or
    /// `false` decides.
    pub decimal_comma: Option<bool>,
    /// Reader: `auto`, `csv` or `json`.
    pub format: Format,
    /// Read the input as shaft power P = T·ω [W]: T the input column [N·m] (engine or motor
    /// torque), ω = 2π n/60 from the engine-speed column n [rpm]. The input kind is then
    /// power (`inputKind`, if given, must be power), so gear changes, which change the torque
    /// at the wheel but not the power, do not break the model. Without clutch or gearbox
    /// losses logged, P is the power into the driveline: the fitted θ_u = η/m_eq holds the
    /// driveline efficiency η.
    pub power_from_torque_speed: bool,
}

impl Default for LogOptions {
    fn default() -> Self {
        LogOptions {
            columns: LogColumns::default(),
            time_unit: None,
            speed_unit: None,
            input_kind: None,
            input_scale: None,
            slope_unit: None,
            power_unit: None,
            power_from_voltage_current: false,
            current_sign: -1.0,
            slope_from_elevation: false,
            elevation_window: 200.0,
            merge_duplicate_times: false,
            resample_hz: None,
            trim_standstill: false,
            decimal_comma: None,
            format: Format::Auto,
            power_from_torque_speed: false,
        }
    }
}

/// Header names of the route columns (`None` tries the names on each field).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct RouteColumns {
    /// Position [m]. Candidates: `x`, `x_m`, `distance`, `distance_m`, `s`, `s_m`, `position`.
    pub x: Option<String>,
    /// Speed limit. Candidates: `speedLimit`, `speed_limit`, `speed_limit_kmh`, `v_max`,
    /// `v_max_kmh`, `vmax`, `limit`, `limit_kmh`, `speed_limit_mps`.
    pub speed_limit: Option<String>,
    /// Slope. Candidates: `slope`, `alpha`, `grade`, `slope_rad`, `grade_pct`,
    /// `grade_percent`, `slope_pct`, `slope_percent`, `slope_deg`.
    pub slope: Option<String>,
    /// Elevation [m], used for the slope when there is no slope column. Candidates:
    /// `elevation`, `elevation_m`, `elevation_rel_m`, `altitude_m`.
    pub elevation: Option<String>,
}

/// How to read a route.
///
/// Defaults: `columns` all `None`; `speedUnit`: detected from the suffix (`_kmh`, `_mph`), else
/// m/s; `slopeUnit`: detected (`_pct`/`_percent` percent, `_deg` degrees, a column named
/// exactly `grade` a rise/run fraction), else rad; `startSpeed` = `endSpeed` = 0 m/s (at rest);
/// `constantSpeedLimit`: none (a limit column is required); `format`: auto; `stops`, `signals`: none.
/// Imported tracks (GPX, GeoJSON, see `crate::data::route_import`): `spacing` 10 m,
/// `elevationWindow` 200 m, `maxGap` 5000 m, `unlimitedSpeed` 130 km/h; `speedLimits`: none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct RouteOptions {
    /// Header names of the columns.
    pub columns: RouteColumns,
    /// Unit of the speed-limit column.
    pub speed_unit: Option<SpeedUnit>,
    /// Unit of the slope column.
    pub slope_unit: Option<SlopeUnit>,
    /// Speed at x = 0 [m/s].
    pub start_speed: f64,
    /// Speed at the end [m/s].
    pub end_speed: f64,
    /// Speed limit [m/s] for every point when the file has no limit column (for example a
    /// grade-only profile).
    pub constant_speed_limit: Option<f64>,
    /// Reader: `auto`, `csv`, `json`, `gpx` or `geojson`.
    pub format: RouteFormat,
    /// Stops: positions [m] or `{x, dwell, arriveAfter?, departBy?}` (see
    /// [`crate::data::Route::stops`]); a JSON document's own `stops` take precedence. Default
    /// none.
    pub stops: Vec<Stop>,
    /// Traffic signals `{x, cycle, greenStart, greenDuration}` laid over the route (see
    /// [`crate::data::Route::signals`]); a JSON document's own `signals` take precedence.
    /// Default none.
    pub signals: Vec<Signal>,
    /// Node spacing [m] of an imported track (GPX, GeoJSON); default 10 m. GPS fixes closer
    /// than min(spacing, 10 m) are merged.
    pub spacing: f64,
    /// Window [m] of the elevation smoothing of an imported track (least-squares gradient over
    /// ±window/2; 0 = central differences); default 200 m.
    pub elevation_window: f64,
    /// Longest distance [m] between consecutive points of an imported track (or between its
    /// parts) before the file is rejected as jumping; default 5000 m.
    pub max_gap: f64,
    /// Speed [m/s] planned where a GeoJSON `maxspeed` is `none`; default 130 km/h.
    pub unlimited_speed: f64,
    /// Speed-limit signs laid over the route by distance: each `{x, limit}` (limit in
    /// `speedUnit`, default m/s) applies from x [m] on; default none.
    pub speed_limits: Vec<super::route_import::LimitSign>,
}

impl Default for RouteOptions {
    fn default() -> Self {
        RouteOptions {
            columns: RouteColumns::default(),
            speed_unit: None,
            slope_unit: None,
            start_speed: 0.0,
            end_speed: 0.0,
            constant_speed_limit: None,
            format: RouteFormat::Auto,
            stops: Vec::new(),
            signals: Vec::new(),
            spacing: super::route_import::track::DEFAULT_SPACING,
            elevation_window: super::route_import::smoothing::DEFAULT_ELEVATION_WINDOW,
            max_gap: super::route_import::track::DEFAULT_MAX_GAP,
            unlimited_speed: super::route_import::DEFAULT_UNLIMITED_SPEED,
            speed_limits: Vec::new(),
        }
    }
}

/// Unit detected from a header suffix (lower-cased comparison).
pub(crate) fn speed_unit_from_header(h: &str) -> Option<SpeedUnit> {
    let l = h.to_ascii_lowercase();
    if l.ends_with("_kmh") || l.ends_with("_kph") || l.ends_with("[km/h]") {
        Some(SpeedUnit::KilometresPerHour)
    } else if l.ends_with("_mph") {
        Some(SpeedUnit::MilesPerHour)
    } else {
        None
    }
}

/// Time unit from a header suffix (`_ms` → ms).
pub(crate) fn time_unit_from_header(h: &str) -> Option<TimeUnit> {
    h.to_ascii_lowercase()
        .ends_with("_ms")
        .then_some(TimeUnit::Milliseconds)
}

/// Slope unit from a header suffix; `grade_as_fraction` makes a bare `grade` a fraction.
pub(crate) fn slope_unit_from_header(h: &str, grade_as_fraction: bool) -> Option<SlopeUnit> {
    let l = h.to_ascii_lowercase();
    if l.ends_with("_pct") || l.ends_with("_percent") || l.ends_with("_%") {
        Some(SlopeUnit::Percent)
    } else if l.ends_with("_deg") {
        Some(SlopeUnit::Deg)
    } else if l.ends_with("_rad") {
        Some(SlopeUnit::Rad)
    } else if grade_as_fraction && l == "grade" {
        Some(SlopeUnit::Fraction)
    } else {
        None
    }
}

/// Power unit from a header suffix (`_kW` → kW, `_W` → W).
pub(crate) fn power_unit_from_header(h: &str) -> Option<PowerUnit> {
    let l = h.to_ascii_lowercase();
    if l.ends_with("_kw") {
        Some(PowerUnit::KW)
    } else if l.ends_with("_w") {
        Some(PowerUnit::W)
    } else {
        None
    }
}
