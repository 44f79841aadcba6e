//! A header + columns table read from CSV (the `csv` crate) or JSON (`serde_json`), before any
//! unit is applied. Cells stay text until a column is asked for as numbers, so the error can
//! name the row, the column and the offending text.

use super::options::Format;
use crate::{Error, Result};
use serde_json::Value;

/// One cell: a JSON number, or text (CSV cells, JSON strings, `null`, booleans).
#[derive(Debug, Clone)]
pub(crate) enum Cell {
    Num(f64),
    Text(String),
}

/// Columns by header; columns may differ in length (checked when a column is used).
#[derive(Debug, Clone, Default)]
pub(crate) struct Table {
    pub headers: Vec<String>,
    pub columns: Vec<Vec<Cell>>,
    /// Scalar members of a JSON object (e.g. `startSpeed`, `input`).
    pub scalars: Vec<(String, Value)>,
    /// The CSV field separator (`None` for JSON).
    pub delimiter: Option<u8>,
    /// Text cells use a decimal comma (`3,5` = 3.5): detected for `;`- or tab-separated CSV
    /// (see [`looks_like_decimal_comma`]), or set by the reader's option.
    pub decimal_comma: bool,
}

impl Table {
    /// Reads `text` with the requested format (`Auto`: JSON when it starts with `{` or `[`).
    pub fn read(text: &str, format: Format, what: &str) -> Result<Table> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        if text.trim().is_empty() {
            return Err(Error::Empty { what: what.into() });
        }
        match format {
            Format::Csv => Table::from_csv(text, what),
            Format::Json => Table::from_json(text, what),
            Format::Auto => {
                if is_json(text) {
                    Table::from_json(text, what)
                } else {
                    Table::from_csv(text, what)
                }
            }
        }
    }

    /// CSV with a header line; `,` unless the header has none and has `;` or a tab.
    /// Fields are trimmed, lines starting with `#` are comments, a row with a different field
    /// count than the header is a `Format` error naming its line.
    pub fn from_csv(text: &str, what: &str) -> Result<Table> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let first = text
            .lines()
            .find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
            .ok_or_else(|| Error::Empty { what: what.into() })?;
        let delimiter = if first.contains(',') {
            b','
        } else if first.contains(';') {
            b';'
        } else if first.contains('\t') {
            b'\t'
        } else {
            b','
        };
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(false)
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .delimiter(delimiter)
            .from_reader(text.as_bytes());
        let fmt_err = |e: csv::Error| Error::Format {
            what: what.into(),
            message: csv_message(&e),
        };
        let headers: Vec<String> = rdr
            .headers()
            .map_err(fmt_err)?
            .iter()
            .map(str::to_string)
            .collect();
        let mut columns: Vec<Vec<Cell>> = vec![Vec::new(); headers.len()];
        for rec in rdr.records() {
            let rec = rec.map_err(fmt_err)?;
            for (c, field) in columns.iter_mut().zip(rec.iter()) {
                c.push(Cell::Text(field.to_string()));
            }
        }
        if columns.first().is_none_or(Vec::is_empty) {
            return Err(Error::Empty { what: what.into() });
        }
        let decimal_comma = delimiter != b',' && looks_like_decimal_comma(&columns);
        Ok(Table {
            headers,
            columns,
            scalars: Vec::new(),
            delimiter: Some(delimiter),
            decimal_comma,
        })
    }

    /// JSON: an object whose array members are columns (other members are kept as scalars),
    /// or an array of row objects (headers in order of first appearance; a missing member is an
    /// empty cell).
    pub fn from_json(text: &str, what: &str) -> Result<Table> {
        let value: Value = serde_json::from_str(text).map_err(|e| Error::Format {
            what: what.into(),
            message: format!("JSON: {e}"),
        })?;
        Table::from_json_value(&value, what)
    }

    /// [`Table::from_json`] on a parsed value.
    pub fn from_json_value(value: &Value, what: &str) -> Result<Table> {
        let mut t = Table::default();
        match value {
            Value::Object(map) => {
                for (k, v) in map {
                    match v {
                        Value::Array(a) => {
                            t.headers.push(k.clone());
                            t.columns.push(a.iter().map(json_cell).collect());
                        }
                        other => t.scalars.push((k.clone(), other.clone())),
                    }
                }
            }
            Value::Array(rows) => {
                for (i, row) in rows.iter().enumerate() {
                    let Value::Object(map) = row else {
                        return Err(Error::Format {
                            what: what.into(),
                            message: format!(
                                "JSON array element {} is not an object of named values",
                                i + 1
                            ),
                        });
                    };
                    for (k, v) in map {
                        let c = match t.headers.iter().position(|h| h == k) {
                            Some(c) => c,
                            None => {
                                t.headers.push(k.clone());
                                t.columns.push(vec![Cell::Text(String::new()); i]);
                                t.columns.len() - 1
                            }
                        };
                        if let Some(col) = t.columns.get_mut(c) {
                            col.push(json_cell(v));
                        }
                    }
                    for col in t.columns.iter_mut() {
                        if col.len() < i + 1 {
                            col.push(Cell::Text(String::new()));
                        }
                    }
                }
            }
            _ => {
                return Err(Error::Format {
                    what: what.into(),
                    message: "JSON must be an object of arrays or an array of row objects".into(),
                })
            }
        }
        if t.columns.iter().all(Vec::is_empty) {
            return Err(Error::Empty { what: what.into() });
        }
        Ok(t)
    }

    /// Header names, comma separated (for `MissingColumn`).
    pub fn available(&self) -> String {
        self.headers.join(", ")
    }

    /// Finds a column: the explicit name (must exist, exact then case-insensitive), else the
    /// first candidate present (exact, then case-insensitive). `role` names the option.
    pub fn find(&self, explicit: Option<&str>, candidates: &[&str]) -> Result<Option<usize>> {
        if let Some(name) = explicit {
            return match self.position(name) {
                Some(i) => Ok(Some(i)),
                None => Err(Error::MissingColumn {
                    column: name.into(),
                    available: self.available(),
                }),
            };
        }
        for c in candidates {
            if let Some(i) = self.headers.iter().position(|h| h == c) {
                return Ok(Some(i));
            }
        }
        for c in candidates {
            if let Some(i) = self.headers.iter().position(|h| h.eq_ignore_ascii_case(c)) {
                return Ok(Some(i));
            }
        }
        Ok(None)
    }

    /// Like [`Table::find`] but a required column: `MissingColumn` names `role`'s first candidate.
    pub fn require(&self, explicit: Option<&str>, candidates: &[&str]) -> Result<usize> {
        self.find(explicit, candidates)?
            .ok_or_else(|| Error::MissingColumn {
                column: explicit
                    .map(str::to_string)
                    .unwrap_or_else(|| candidates.join(" | ")),
                available: self.available(),
            })
    }

    fn position(&self, name: &str) -> Option<usize> {
        self.headers.iter().position(|h| h == name).or_else(|| {
            self.headers
                .iter()
                .position(|h| h.eq_ignore_ascii_case(name))
        })
    }

    /// Header of column `c`.
    pub fn header(&self, c: usize) -> &str {
        self.headers.get(c).map_or("", String::as_str)
    }

    /// Number of cells of column `c`.
    pub fn len_of(&self, c: usize) -> usize {
        self.columns.get(c).map_or(0, Vec::len)
    }

    /// Column `c` as `n` finite numbers: `NonNumeric` (text, empty, `null`) or `NonFinite`
    /// (`nan`, `inf`, overflow such as `1e400`) naming the 1-based row; a column of another
    /// length is a `Format` error.
    pub fn numbers(&self, c: usize, n: usize, what: &str) -> Result<Vec<f64>> {
        let column = self.header(c).to_string();
        let cells = self.columns.get(c).map_or(&[][..], Vec::as_slice);
        if cells.len() != n {
            return Err(Error::Format {
                what: what.into(),
                message: format!(
                    "column `{column}` has {} values but the time/position column has {n}",
                    cells.len()
                ),
            });
        }
        cells
            .iter()
            .enumerate()
            .map(|(i, cell)| {
                let x = match cell {
                    Cell::Num(x) => *x,
                    Cell::Text(s) if self.decimal_comma && s.contains(',') => {
                        parse_number(&s.replace(',', ".")).ok_or_else(|| Error::NonNumeric {
                            row: i + 1,
                            column: column.clone(),
                            value: s.clone(),
                        })?
                    }
                    Cell::Text(s) => parse_number(s).ok_or_else(|| Error::NonNumeric {
                        row: i + 1,
                        column: column.clone(),
                        value: s.clone(),
                    })?,
                };
                if x.is_finite() {
                    Ok(x)
                } else {
                    Err(Error::NonFinite {
                        row: i + 1,
                        column: column.clone(),
                    })
                }
            })
            .collect()
    }

    /// A scalar JSON member by name.
    pub fn scalar(&self, name: &str) -> Option<&Value> {
        self.scalars.iter().find(|(k, _)| k == name).map(|(_, v)| v)
    }
}

/// Rows looked at by [`looks_like_decimal_comma`].
const DECIMAL_COMMA_ROWS: usize = 50;

/// Whether the cells of the first [`DECIMAL_COMMA_ROWS`] rows write decimals with a comma
/// (`-12,5`, the European spreadsheet export): at least one cell is digits, one comma, digits,
/// and no cell has a decimal point. Only asked for CSV separated by `;` or a tab, where a
/// comma cannot be the separator.
pub(crate) fn looks_like_decimal_comma(columns: &[Vec<Cell>]) -> bool {
    let mut comma = false;
    for col in columns {
        for cell in col.iter().take(DECIMAL_COMMA_ROWS) {
            let Cell::Text(s) = cell else { continue };
            let body = s.strip_prefix('-').unwrap_or(s);
            if body.contains('.') && body.bytes().all(|b| b.is_ascii_digit() || b == b'.') {
                return false;
            }
            if let Some((a, b)) = body.split_once(',') {
                let digits = |x: &str| !x.is_empty() && x.bytes().all(|c| c.is_ascii_digit());
                comma |= digits(a) && digits(b);
            }
        }
    }
    comma
}

/// Whether the text looks like JSON (first non-blank character `{` or `[`).
pub(crate) fn is_json(text: &str) -> bool {
    matches!(text.trim_start().chars().next(), Some('{') | Some('['))
}

/// Parses a number cell; `None` for text that is not a number (empty included).
fn parse_number(s: &str) -> Option<f64> {
    let s = s.trim();
    if s.is_empty() {
        return None;
    }
    s.parse::<f64>().ok()
}

fn json_cell(v: &Value) -> Cell {
    match v {
        Value::Number(n) => n
            .as_f64()
            .map_or_else(|| Cell::Text(n.to_string()), Cell::Num),
        Value::String(s) => Cell::Text(s.clone()),
        other => Cell::Text(other.to_string()),
    }
}

fn csv_message(e: &csv::Error) -> String {
    match e.kind() {
        csv::ErrorKind::UnequalLengths {
            pos,
            expected_len,
            len,
        } => {
            let line = pos.as_ref().map_or(0, csv::Position::line);
            format!("line {line}: {len} fields but the header has {expected_len}")
        }
        _ => e.to_string(),
    }
}
