//! Reading a [`Log`] from CSV or JSON text: column mapping, units, time and speed checks.
//!
//! The result is the data (t_k, v_k, u_k, α_k) of the paper's section 5.1 estimation, in SI
//! units, plus the measured power P_k for the efficiency (paper eq. efficiency).
//!
//! Pipeline (each step's failure mode in brackets):
//! 1. read the table (`Empty`, `Format` for a ragged row or bad JSON);
//! 2. find the columns (`MissingColumn` listing the headers) and read them as numbers
//!    (`NonNumeric`, `NonFinite` naming the 1-based row and the column);
//! 3. convert to SI: t [s], v [m/s], α [rad], P [W], u × `inputScale` (with
//!    `powerFromTorqueSpeed`: u = T·ω [W] from the torque and engine-speed columns);
//! 4. speed range: v < −0.5 m/s or v > 100 m/s → `OutOfRange`; v ∈ [−0.5, 0) is clipped to 0
//!    with one aggregated warning;
//! 5. time: t_k < t_{k−1} → `NonIncreasingTime`; t_k = t_{k−1} → `DuplicateTime` unless
//!    `mergeDuplicateTimes` (then the rows are averaged, with a warning);
//! 6. at least 2 rows (`TooFewRows`); slope from elevation; standstill trimming;
//! 7. identifiability checks and real-data warnings ([`super::log_checks`]);
//! 8. optional resampling ([`Log::resample`]).

use super::elevation::slope_from_elevation;
use super::log_checks::{check_identifiable, real_data_warnings};
use super::options::{
    power_unit_from_header, slope_unit_from_header, speed_unit_from_header, time_unit_from_header,
    LogOptions, PowerUnit, SlopeUnit, SpeedUnit, TimeUnit,
};
use super::table::Table;
use super::Log;
use crate::model::InputKind;
use crate::{Error, Result};

pub(super) const TIME: &[&str] = &["t", "t_s", "time", "time_s", "t_ms", "time_ms"];
pub(super) const SPEED: &[&str] = &[
    "v",
    "v_mps",
    "speed",
    "speed_mps",
    "v_kmh",
    "speed_kmh",
    "v_mph",
    "speed_mph",
];
pub(super) const INPUT: &[&str] = &[
    "u",
    "input",
    "force",
    "force_N",
    "u_N",
    "torque",
    "torque_Nm",
    "u_Nm",
    "u_W",
    "u_kW",
];
pub(super) const ALPHA: &[&str] = &[
    "alpha",
    "alpha_rad",
    "slope",
    "slope_rad",
    "grade",
    "grade_pct",
    "grade_percent",
    "slope_pct",
    "slope_percent",
    "slope_deg",
    "alpha_deg",
];
pub(super) const POWER: &[&str] = &[
    "power",
    "P",
    "power_W",
    "power_kW",
    "batt_power_W",
    "batt_power_kW",
    "battery_power_W",
];
pub(super) const VOLTAGE: &[&str] = &["voltage", "V", "voltage_V", "batt_voltage_V"];
pub(super) const CURRENT: &[&str] = &["current", "I", "current_A", "batt_current_A"];
pub(super) const ENGINE_SPEED: &[&str] = &[
    "eng_speed_rpm",
    "engine_speed_rpm",
    "engine_speed",
    "motor_speed_rpm",
    "rpm",
];
pub(super) const ELEVATION: &[&str] = &[
    "elevation",
    "elevation_m",
    "altitude",
    "altitude_m",
    "alt_m",
    "gps_alt_m",
];

/// Speeds below this [m/s] are an error; between it and 0 they are clipped to 0.
pub const SPEED_MIN: f64 = -0.5;
/// Speeds above this [m/s] (360 km/h) are an error: probably km/h read as m/s.
pub const SPEED_MAX: f64 = 100.0;
/// Standstill threshold of `trimStandstill` [m/s].
pub const STANDSTILL_SPEED: f64 = 0.1;

impl Log {
    /// Reads a log from CSV or JSON text (`options.format`, auto-detected by default) and
    /// converts it to SI units. See the module documentation for the checks and their errors.
    pub fn parse(text: &str, options: &LogOptions) -> Result<Log> {
        let mut table = Table::read(text, options.format, "log")?;
        if let Some(dc) = options.decimal_comma {
            table.decimal_comma = dc;
        }
        Log::from_table(&table, options)
    }

    /// Reads a CSV log (header line, then one row per sample), whatever `options.format` says.
    pub fn from_csv(text: &str, options: &LogOptions) -> Result<Log> {
        if text.trim().is_empty() {
            return Err(Error::Empty { what: "log".into() });
        }
        let mut table = Table::from_csv(text, "log")?;
        if let Some(dc) = options.decimal_comma {
            table.decimal_comma = dc;
        }
        Log::from_table(&table, options)
    }

    /// Reads a JSON log: `{ "t": [...], "v": [...], "u": [...], "alpha"?: [...],
    /// "power"?: [...], "input"?: {kind} }` or an array of row objects `[{ "t": 0, "v": 1,
    /// "u": 2 }, ...]`, with the same column mapping and units as CSV.
    pub fn from_json(text: &str, options: &LogOptions) -> Result<Log> {
        if text.trim().is_empty() {
            return Err(Error::Empty { what: "log".into() });
        }
        Log::from_table(&Table::from_json(text, "log")?, options)
    }

    /// `TooFewRows` when the log has fewer than `needed` samples (for the fitter: fewer rows
    /// than parameters cannot determine them).
    pub fn require_rows(&self, needed: usize) -> Result<()> {
        if self.len() < needed {
            return Err(Error::TooFewRows {
                what: "log".into(),
                rows: self.len(),
                needed,
            });
        }
        Ok(())
    }

    fn from_table(table: &Table, o: &LogOptions) -> Result<Log> {
        check_options(o)?;
        let c = &o.columns;
        let ti = table.require(c.time.as_deref(), TIME)?;
        let n = table.len_of(ti);
        if n == 0 {
            return Err(Error::Empty { what: "log".into() });
        }
        let t_head = table.header(ti).to_string();
        let t_scale = o
            .time_unit
            .or_else(|| time_unit_from_header(&t_head))
            .unwrap_or(TimeUnit::Seconds)
            .to_seconds();
        let t: Vec<f64> = scaled(table.numbers(ti, n, "log")?, t_scale);

        let vi = table.require(c.speed.as_deref(), SPEED)?;
        let v_head = table.header(vi).to_string();
        let v_scale = o
            .speed_unit
            .or_else(|| speed_unit_from_header(&v_head))
            .unwrap_or(SpeedUnit::MetresPerSecond)
            .to_mps();
        let mut v = scaled(table.numbers(vi, n, "log")?, v_scale);

        let (power, p_head) = read_power(table, o, n)?;

        let json_kind = match table.scalar("input") {
            Some(val) => Some(
                serde_json::from_value::<InputKind>(val.clone())
                    .map_err(|e| Error::option("input", e.to_string()))?,
            ),
            None => None,
        };
        let kind_opt = o.input_kind.or(json_kind);
        let (u, input, u_head) = if o.power_from_torque_speed {
            shaft_power(table, o, kind_opt, n)?
        } else {
            match table.find(c.input.as_deref(), INPUT)? {
                Some(ui) => {
                    let head = table.header(ui).to_string();
                    let kind = match kind_opt {
                        Some(k) => k,
                        None => kind_from_header(&head)?,
                    };
                    let scale = o.input_scale.unwrap_or_else(|| {
                        if power_unit_from_header(&head) == Some(PowerUnit::KW) {
                            1000.0
                        } else {
                            1.0
                        }
                    });
                    (scaled(table.numbers(ui, n, "log")?, scale), kind, head)
                }
                None => match (&power, kind_opt) {
                    (Some(p), None | Some(InputKind::Power)) => {
                        (p.clone(), InputKind::Power, p_head.clone())
                    }
                    _ => {
                        return Err(Error::MissingColumn {
                            column: INPUT.join(" | "),
                            available: table.available(),
                        })
                    }
                },
            }
        };

        let (mut alpha, elevation) = if o.slope_from_elevation {
            if c.alpha.is_some() {
                return Err(Error::option(
                    "slopeFromElevation",
                    "both `columns.alpha` and `slopeFromElevation` are set; choose one",
                ));
            }
            let ei = table.require(c.elevation.as_deref(), ELEVATION)?;
            (None, Some(table.numbers(ei, n, "log")?))
        } else {
            let a = match table.find(c.alpha.as_deref(), ALPHA)? {
                Some(ai) => {
                    let unit = o
                        .slope_unit
                        .or_else(|| slope_unit_from_header(table.header(ai), false))
                        .unwrap_or(SlopeUnit::Rad);
                    Some(
                        table
                            .numbers(ai, n, "log")?
                            .into_iter()
                            .map(|p| unit.to_rad(p))
                            .collect::<Vec<f64>>(),
                    )
                }
                None => None,
            };
            (a, None)
        };

        // A finite cell can overflow in its conversion (inputScale, kW, V·I, T·ω): as unusable
        // as a NaN cell (found by the fuzz target `log`: u = 3e21 × inputScale 1e300 = inf).
        for (head, col) in [
            (&t_head, Some(&t)),
            (&v_head, Some(&v)),
            (&u_head, Some(&u)),
        ]
        .into_iter()
        .chain([(&p_head, power.as_ref())])
        {
            if let Some(k) = col.and_then(|c| c.iter().position(|x| !x.is_finite())) {
                return Err(Error::NonFinite {
                    row: k + 1,
                    column: head.clone(),
                });
            }
        }
        let mut warnings = Vec::new();
        check_speeds(&mut v, &v_head, v_scale, &mut warnings)?;

        let mut series = Series {
            t,
            v,
            u,
            alpha: alpha.take(),
            power,
            elevation,
        };
        series.check_time(&t_head, o.merge_duplicate_times, &mut warnings)?;
        if series.t.len() < 2 {
            return Err(Error::TooFewRows {
                what: "log".into(),
                rows: series.t.len(),
                needed: 2,
            });
        }
        if let Some(z) = series.elevation.take() {
            series.alpha = Some(slope_from_elevation(
                &series.t,
                &series.v,
                &z,
                o.elevation_window,
            ));
        }
        if o.trim_standstill {
            series.trim_standstill(&mut warnings);
        }

        let mut log = Log {
            t: series.t,
            v: series.v,
            u: series.u,
            alpha: series.alpha,
            power: series.power,
            input,
            warnings,
        };
        check_identifiable(&log, &u_head)?;
        real_data_warnings(&mut log, &u_head, &p_head, o.resample_hz);
        match o.resample_hz {
            Some(hz) => log.resample(hz),
            None => Ok(log),
        }
    }
}

/// `powerFromTorqueSpeed`: u = T·2πn/60 [W] from the input (torque) and engine-speed columns.
fn shaft_power(
    table: &Table,
    o: &LogOptions,
    kind: Option<InputKind>,
    n: usize,
) -> Result<(Vec<f64>, InputKind, String)> {
    if let Some(k) = kind {
        if k != InputKind::Power {
            return Err(Error::option(
                "inputKind",
                "powerFromTorqueSpeed gives a power input; set inputKind to {kind: \"power\"} or leave it out",
            ));
        }
    }
    let ti = table.require(o.columns.input.as_deref(), INPUT)?;
    let si = table.require(o.columns.engine_speed.as_deref(), ENGINE_SPEED)?;
    let s_head = table.header(si).to_ascii_lowercase();
    let to_rad_s = if s_head.ends_with("_rad_s") || s_head.ends_with("_radps") {
        1.0
    } else {
        2.0 * std::f64::consts::PI / 60.0
    };
    let scale = o.input_scale.unwrap_or(1.0);
    let torque = table.numbers(ti, n, "log")?;
    let speed = table.numbers(si, n, "log")?;
    let p = torque
        .iter()
        .zip(&speed)
        .map(|(t, w)| scale * t * w * to_rad_s)
        .collect();
    let name = format!("{}·{}", table.header(ti), table.header(si));
    Ok((p, InputKind::Power, name))
}

/// Rejects option values that are not usable.
fn check_options(o: &LogOptions) -> Result<()> {
    if let Some(s) = o.input_scale {
        if !s.is_finite() || s == 0.0 {
            return Err(Error::option(
                "inputScale",
                format!("must be a finite non-zero factor, got {s}"),
            ));
        }
    }
    if let Some(InputKind::Torque { radius }) = o.input_kind {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(Error::option(
                "inputKind.radius",
                format!("must be a positive radius in metres, got {radius}"),
            ));
        }
    }
    if o.current_sign != 1.0 && o.current_sign != -1.0 {
        return Err(Error::option(
            "currentSign",
            format!("must be 1 or -1, got {}", o.current_sign),
        ));
    }
    if !(o.elevation_window.is_finite() && o.elevation_window > 0.0) {
        return Err(Error::option(
            "elevationWindow",
            format!(
                "must be a positive distance in metres, got {}",
                o.elevation_window
            ),
        ));
    }
    if let Some(hz) = o.resample_hz {
        if !(hz.is_finite() && hz > 0.0) {
            return Err(Error::option(
                "resampleHz",
                format!("must be a positive rate in Hz, got {hz}"),
            ));
        }
    }
    Ok(())
}

/// The power series [W] and the name it is reported under.
fn read_power(table: &Table, o: &LogOptions, n: usize) -> Result<(Option<Vec<f64>>, String)> {
    let c = &o.columns;
    if o.power_from_voltage_current {
        let vi = table.require(c.voltage.as_deref(), VOLTAGE)?;
        let ii = table.require(c.current.as_deref(), CURRENT)?;
        let volts = table.numbers(vi, n, "log")?;
        let amps = table.numbers(ii, n, "log")?;
        let mut p: Vec<f64> = volts
            .iter()
            .zip(&amps)
            .map(|(v, i)| o.current_sign * v * i)
            .collect();
        let mut name = format!("{}·{}", table.header(vi), table.header(ii));
        match (c.voltage2.as_deref(), c.current2.as_deref()) {
            (Some(v2), Some(i2)) => {
                let v2i = table.require(Some(v2), &[])?;
                let i2i = table.require(Some(i2), &[])?;
                let v2 = table.numbers(v2i, n, "log")?;
                let i2 = table.numbers(i2i, n, "log")?;
                for ((p, v), i) in p.iter_mut().zip(&v2).zip(&i2) {
                    *p += o.current_sign * v * i;
                }
                name = format!("{name} + {}·{}", table.header(v2i), table.header(i2i));
            }
            (None, None) => {}
            _ => {
                return Err(Error::option(
                    "columns.voltage2",
                    "give both `voltage2` and `current2`, or neither",
                ))
            }
        }
        return Ok((Some(p), name));
    }
    match table.find(c.power.as_deref(), POWER)? {
        Some(pi) => {
            let head = table.header(pi).to_string();
            let unit = o
                .power_unit
                .or_else(|| power_unit_from_header(&head))
                .unwrap_or(PowerUnit::W);
            Ok((
                Some(scaled(table.numbers(pi, n, "log")?, unit.to_watts())),
                head,
            ))
        }
        None => Ok((None, String::new())),
    }
}

/// Input kind from the input header: power-like names → power; torque-like names need the
/// radius (`InvalidOption`); anything else is a force.
fn kind_from_header(head: &str) -> Result<InputKind> {
    let l = head.to_ascii_lowercase();
    if l.contains("power") || l.ends_with("_w") || l.ends_with("_kw") {
        Ok(InputKind::Power)
    } else if l.contains("torque") || l.ends_with("_nm") {
        Err(Error::option(
            "inputKind",
            format!(
                "column `{head}` looks like a torque; set inputKind to {{kind: \"torque\", radius}} with the effective radius in metres"
            ),
        ))
    } else {
        Ok(InputKind::Force)
    }
}

fn scaled(mut x: Vec<f64>, k: f64) -> Vec<f64> {
    if k != 1.0 {
        x.iter_mut().for_each(|x| *x *= k);
    }
    x
}

/// Speed range check and clipping of small negative speeds (rows are 1-based).
fn check_speeds(v: &mut [f64], head: &str, scale: f64, warnings: &mut Vec<String>) -> Result<()> {
    let mut clipped = 0usize;
    let mut min = 0.0f64;
    for (k, x) in v.iter_mut().enumerate() {
        if *x < SPEED_MIN || *x > SPEED_MAX {
            let hint = if *x > SPEED_MAX && scale == 1.0 {
                "is the speed in km/h? set speedUnit".to_string()
            } else if *x > SPEED_MAX {
                "the speed is above 360 km/h; check speedUnit and the column".to_string()
            } else {
                "speeds below -0.5 m/s are not sensor noise; is the column signed or offset?"
                    .to_string()
            };
            return Err(Error::OutOfRange {
                row: k + 1,
                column: head.into(),
                value: *x,
                min: SPEED_MIN,
                max: SPEED_MAX,
                unit: "m/s".into(),
                hint,
            });
        }
        if *x < 0.0 {
            clipped += 1;
            min = min.min(*x);
            *x = 0.0;
        }
    }
    if clipped > 0 {
        warnings.push(format!(
            "clipped {clipped} negative speeds (min {min:.3} m/s) in column `{head}` to 0"
        ));
    }
    Ok(())
}

/// Column-wise samples while reading.
struct Series {
    t: Vec<f64>,
    v: Vec<f64>,
    u: Vec<f64>,
    alpha: Option<Vec<f64>>,
    power: Option<Vec<f64>>,
    elevation: Option<Vec<f64>>,
}

impl Series {
    /// Strictly increasing time, or merging of repeated time stamps by averaging.
    fn check_time(&mut self, head: &str, merge: bool, warnings: &mut Vec<String>) -> Result<()> {
        let t = &self.t;
        let mut groups: Vec<(usize, usize)> = Vec::with_capacity(t.len());
        let mut start = 0usize;
        let mut merged_rows = 0usize;
        let mut first_dup = 0usize;
        for k in 1..t.len() {
            if t[k] < t[k - 1] {
                return Err(Error::NonIncreasingTime {
                    row: k + 1,
                    column: head.into(),
                    value: t[k],
                    previous: t[k - 1],
                });
            }
            if t[k] == t[k - 1] {
                if !merge {
                    return Err(Error::DuplicateTime {
                        row: k + 1,
                        column: head.into(),
                        value: t[k],
                    });
                }
                if merged_rows == 0 {
                    first_dup = k + 1;
                }
                merged_rows += 1;
                continue;
            }
            groups.push((start, k));
            start = k;
        }
        if t.is_empty() {
            return Ok(());
        }
        groups.push((start, t.len()));
        if merged_rows == 0 {
            return Ok(());
        }
        let avg = |x: &[f64]| -> Vec<f64> {
            groups
                .iter()
                .map(|&(a, b)| x[a..b].iter().sum::<f64>() / (b - a) as f64)
                .collect()
        };
        self.t = avg(&self.t);
        self.v = avg(&self.v);
        self.u = avg(&self.u);
        self.alpha = self.alpha.as_deref().map(avg);
        self.power = self.power.as_deref().map(avg);
        self.elevation = self.elevation.as_deref().map(avg);
        warnings.push(format!(
            "merged {merged_rows} rows with a repeated time stamp (first at row {first_dup}) into the row before them by averaging"
        ));
        Ok(())
    }

    /// Drops leading/trailing standstill, keeping one standstill sample at each end.
    fn trim_standstill(&mut self, warnings: &mut Vec<String>) {
        let moving = |x: &f64| *x >= STANDSTILL_SPEED;
        let (Some(first), Some(last)) = (
            self.v.iter().position(moving),
            self.v.iter().rposition(moving),
        ) else {
            return;
        };
        let a = first.saturating_sub(1);
        let b = (last + 2).min(self.v.len());
        if b - a < 2 || (a == 0 && b == self.v.len()) {
            return;
        }
        let n = self.v.len();
        let cut = |x: &mut Vec<f64>| {
            x.truncate(b);
            x.drain(..a);
        };
        cut(&mut self.t);
        cut(&mut self.v);
        cut(&mut self.u);
        if let Some(x) = self.alpha.as_mut() {
            cut(x);
        }
        if let Some(x) = self.power.as_mut() {
            cut(x);
        }
        if let Some(x) = self.elevation.as_mut() {
            cut(x);
        }
        warnings.push(format!(
            "trimmed standstill: dropped {a} leading and {} trailing rows",
            n - b
        ));
    }
}
