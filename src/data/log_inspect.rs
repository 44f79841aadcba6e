//! What a log file holds before it is read: its format, separator, headers, the column each
//! field of [`LogColumns`] resolves to with the reader's own candidates, and the reader options
//! that suit it (the page's column mapping starts from this, so the page and the library guess
//! alike).

use super::log_read::{
    ALPHA, CURRENT, ELEVATION, ENGINE_SPEED, INPUT, POWER, SPEED, TIME, VOLTAGE,
};
use super::options::{Format, LogColumns, LogOptions};
use super::table::{Cell, Table};
use crate::model::InputKind;
use crate::Result;
use serde::{Deserialize, Serialize};
use VehicleKind::Road;

/// Data rows shown in [`LogInspection::preview`].
pub const PREVIEW_ROWS: usize = 5;

/// What kind of vehicle a log describes, from its columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum VehicleKind {
    /// A battery-power log (a power column, or voltage and current): the EV preset fits it.
    Electric,
    /// A force, torque or power input log: the plain prediction-error fit.
    Road,
}

/// The result of [`inspect_log`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct LogInspection {
    /// `csv` or `json`.
    pub format: Format,
    /// The CSV separator (`","`, `";"` or `"\t"`); `None` for JSON.
    pub delimiter: Option<String>,
    /// Whether the numbers are written with a decimal comma (detected, or as the options say).
    pub decimal_comma: bool,
    /// The headers in file order.
    pub headers: Vec<String>,
    /// Data rows (the longest column).
    pub rows: usize,
    /// The first [`PREVIEW_ROWS`] rows as text, one entry per header.
    pub preview: Vec<Vec<String>>,
    /// The header each field resolves to: the options' explicit name, else the reader's first
    /// candidate present (see [`LogColumns`]); `None` where there is none.
    pub columns: LogColumns,
    /// The kind of vehicle the columns describe.
    pub kind: VehicleKind,
    /// Reader options for this file: `options` with the columns found and, for an electric
    /// log, power as the input; the battery power from voltage × current when there is no power
    /// column; the slope from the elevation when there is an elevation and no slope column.
    pub suggested: LogOptions,
    /// Each suggestion and what is missing, in words.
    pub notes: Vec<String>,
}

/// The first header that contains one of `words` and none of `not` (case-insensitive): the
/// loose guess of [`inspect_log`] where the reader's exact candidates find nothing (e.g.
/// `wheel_speed_kmh`, `eng_torque_actual_Nm`, `gps_alt_m`).
fn loose_match(headers: &[String], words: &[&str], not: &[&str]) -> Option<String> {
    headers
        .iter()
        .find(|h| {
            let h = h.to_ascii_lowercase();
            words.iter().any(|w| h.contains(w)) && !not.iter().any(|w| h.contains(w))
        })
        .cloned()
}

/// Inspects a log's text (see [`LogInspection`]). Errors: the text is empty or not CSV/JSON
/// with a header (the errors of the reader), or an explicit column of `options` is absent
/// (`MissingColumn`, listing the headers).
pub fn inspect_log(text: &str, options: &LogOptions) -> Result<LogInspection> {
    let mut table = Table::read(text, options.format, "log")?;
    if let Some(dc) = options.decimal_comma {
        table.decimal_comma = dc;
    }
    let c = &options.columns;
    let name = |explicit: &Option<String>, cands: &[&str]| -> Result<Option<String>> {
        Ok(table
            .find(explicit.as_deref(), cands)?
            .map(|i| table.header(i).to_string()))
    };
    let loose = |v: Option<String>, words: &[&str], not: &[&str]| {
        v.or_else(|| loose_match(&table.headers, words, not))
    };
    let found = LogColumns {
        time: name(&c.time, TIME)?,
        speed: loose(
            name(&c.speed, SPEED)?,
            &["speed"],
            &["eng", "rpm", "sched", "gps"],
        ),
        input: loose(name(&c.input, INPUT)?, &["torque", "force"], &["pct", "%"]),
        alpha: loose(name(&c.alpha, ALPHA)?, &["grade", "slope"], &[]),
        power: loose(
            name(&c.power, POWER)?,
            &["batt_power", "battery_power"],
            &[],
        ),
        voltage: name(&c.voltage, VOLTAGE)?,
        current: name(&c.current, CURRENT)?,
        voltage2: name(&c.voltage2, &[])?,
        current2: name(&c.current2, &[])?,
        engine_speed: name(&c.engine_speed, ENGINE_SPEED)?,
        elevation: loose(name(&c.elevation, ELEVATION)?, &["elev", "alt"], &["accel"]),
    };
    let mut notes = Vec::new();
    let mut suggested = options.clone();
    suggested.columns = found.clone();
    let v_and_i = found.voltage.is_some() && found.current.is_some();
    let kind = if found.power.is_some() || v_and_i {
        VehicleKind::Electric
    } else {
        VehicleKind::Road
    };
    if kind == VehicleKind::Electric {
        suggested.input_kind = Some(InputKind::Power);
        if found.power.is_none() {
            suggested.power_from_voltage_current = true;
            notes.push(format!(
                "battery power from `{}` × `{}` (current negative while discharging; set the \
                 current sign if yours is positive)",
                found.voltage.as_deref().unwrap_or_default(),
                found.current.as_deref().unwrap_or_default()
            ));
        } else {
            notes.push(format!(
                "battery power from `{}`: an electric vehicle, fitted with the EV preset",
                found.power.as_deref().unwrap_or_default()
            ));
        }
        if found.input.is_none() {
            suggested.columns.input = None;
            notes.push("the battery power is the input".into());
        }
    }
    if found.alpha.is_none() && found.elevation.is_some() {
        suggested.slope_from_elevation = true;
        notes.push(format!(
            "slope from the elevation `{}` (least-squares gradient over 200 m)",
            found.elevation.as_deref().unwrap_or_default()
        ));
    }
    for (field, v) in [("time", &found.time), ("speed", &found.speed)] {
        if v.is_none() {
            notes.push(format!("no {field} column found: choose one"));
        }
    }
    if kind == VehicleKind::Road && found.input.is_none() {
        notes.push("no input column (force, torque or power) found: choose one".into());
    }
    let torque = found
        .input
        .as_deref()
        .filter(|u| u.to_ascii_lowercase().contains("torque"));
    match (torque, found.engine_speed.as_deref(), kind) {
        (Some(u), Some(w), Road) if options.input_kind.is_none() => {
            suggested.power_from_torque_speed = true;
            notes.push(format!(
                "input: shaft power `{u}` × `{w}` (P = T·ω), so gear changes do not break \
                 the model"
            ));
        }
        (Some(u), _, _) if options.input_kind.is_none() => notes.push(format!(
            "`{u}` is a torque: give its effective radius R (wheel radius / overall gear \
             ratio, m) as inputKind torque; F = T/R"
        )),
        _ => {}
    }
    if table.decimal_comma {
        notes.push("numbers use a decimal comma".into());
    }
    let rows = table.columns.iter().map(Vec::len).max().unwrap_or(0);
    let preview = (0..rows.min(PREVIEW_ROWS))
        .map(|r| {
            table
                .columns
                .iter()
                .map(|col| match col.get(r) {
                    Some(Cell::Num(x)) => x.to_string(),
                    Some(Cell::Text(s)) => s.clone(),
                    None => String::new(),
                })
                .collect()
        })
        .collect();
    Ok(LogInspection {
        format: if table.delimiter.is_some() {
            Format::Csv
        } else {
            Format::Json
        },
        delimiter: table.delimiter.map(|d| (d as char).to_string()),
        decimal_comma: table.decimal_comma,
        headers: table.headers.clone(),
        rows,
        preview,
        columns: found,
        kind,
        suggested,
        notes,
    })
}
