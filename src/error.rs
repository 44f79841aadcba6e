//! The one error type of ecodrive.
//!
//! Only *bad input* is an error. Solver outcomes (an infeasible final time, an iteration limit)
//! are data: a `status` field on the result. Every variant names what is wrong (row, column,
//! field, limit) and its message says what to do. [`Error::code`] gives a stable,
//! machine-readable code that the JS bindings put on the thrown `Error`.
//!
//! Rows are 1-based data rows (the header is row 0), as a spreadsheet user counts them.

/// `Result` with ecodrive's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

/// Everything that can be wrong with an input to ecodrive.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The input holds no data rows at all.
    #[error("{what} is empty: give a header line and at least one data row")]
    Empty {
        /// What was empty (`"log"`, `"route"`, …).
        what: String,
    },
    /// A required column is not in the header.
    #[error(
        "missing column `{column}` (header has: {available}); map it with the `columns` option"
    )]
    MissingColumn {
        /// The column that was looked for.
        column: String,
        /// The header names that were found, comma separated.
        available: String,
    },
    /// A cell could not be read as a number.
    #[error("row {row}, column `{column}`: `{value}` is not a number")]
    NonNumeric {
        /// 1-based data row.
        row: usize,
        /// Column name.
        column: String,
        /// The offending cell text.
        value: String,
    },
    /// A cell is NaN or infinite.
    #[error("row {row}, column `{column}`: value is NaN or infinite")]
    NonFinite {
        /// 1-based data row.
        row: usize,
        /// Column name.
        column: String,
    },
    /// Time does not increase from one row to the next.
    #[error("row {row}, column `{column}`: time {value} is not after the previous row's {previous}; sort the log by time")]
    NonIncreasingTime {
        /// 1-based data row.
        row: usize,
        /// Column name.
        column: String,
        /// This row's time [s].
        value: f64,
        /// The previous row's time [s].
        previous: f64,
    },
    /// Two rows carry the same time stamp.
    #[error("row {row}, column `{column}`: time {value} repeats the previous row; remove duplicated samples or set `mergeDuplicateTimes`")]
    DuplicateTime {
        /// 1-based data row.
        row: usize,
        /// Column name.
        column: String,
        /// The repeated time [s].
        value: f64,
    },
    /// Fewer rows than the task needs.
    #[error("{what} has {rows} usable rows but needs at least {needed}")]
    TooFewRows {
        /// What was too short.
        what: String,
        /// Rows present.
        rows: usize,
        /// Rows needed.
        needed: usize,
    },
    /// A value lies outside its physically meaningful range.
    #[error("row {row}, column `{column}`: {value} is outside [{min}, {max}] {unit}; check the unit option ({hint})")]
    OutOfRange {
        /// 1-based data row (0 when not from a table).
        row: usize,
        /// Column or field name.
        column: String,
        /// The value, in SI units after conversion.
        value: f64,
        /// Least allowed value.
        min: f64,
        /// Largest allowed value.
        max: f64,
        /// SI unit of the range.
        unit: String,
        /// What is probably wrong.
        hint: String,
    },
    /// A CSV or JSON document could not be read at all.
    #[error("cannot read {what}: {message}")]
    Format {
        /// What was being read.
        what: String,
        /// The reader's message, with line and position where known.
        message: String,
    },
    /// An option or field has an invalid value.
    #[error("invalid `{field}`: {message}")]
    InvalidOption {
        /// The option or field name (JS spelling, e.g. `limits.accelMax`).
        field: String,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// A model is not usable for the requested task.
    #[error("invalid model: {message}")]
    InvalidModel {
        /// What is wrong with it.
        message: String,
    },
    /// A route is not usable.
    #[error("invalid route at point {index}: {message}")]
    InvalidRoute {
        /// 0-based route point (or segment) index.
        index: usize,
        /// What is wrong.
        message: String,
    },
    /// A point of an imported track (GPX, GeoJSON) is unusable: a coordinate outside its range
    /// or not a number, or a jump between consecutive points longer than `maxGap`.
    #[error("invalid track point {index} ({location}): {message}")]
    InvalidTrack {
        /// 0-based index of the point among all points of the file, in document order.
        index: usize,
        /// Where it is: the element and its line (GPX), or the feature and coordinate (GeoJSON).
        location: String,
        /// What is wrong and what to do.
        message: String,
    },
    /// The data do not determine the requested parameters (no excitation, collinear terms).
    #[error("cannot identify the model: {message}")]
    NotIdentifiable {
        /// Why, and which terms.
        message: String,
    },
}

/// The kind of an [`Error`], serialised as its stable code (`"NON_NUMERIC"`, …): the JS
/// `Error.code`, and what a result that keeps a failure as data (a cross-validation cell)
/// carries beside the message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
pub enum ErrorCode {
    /// [`Error::Empty`].
    Empty,
    /// [`Error::MissingColumn`].
    MissingColumn,
    /// [`Error::NonNumeric`].
    NonNumeric,
    /// [`Error::NonFinite`].
    NonFinite,
    /// [`Error::NonIncreasingTime`].
    NonIncreasingTime,
    /// [`Error::DuplicateTime`].
    DuplicateTime,
    /// [`Error::TooFewRows`].
    TooFewRows,
    /// [`Error::OutOfRange`].
    OutOfRange,
    /// [`Error::Format`].
    Format,
    /// [`Error::InvalidOption`].
    InvalidOption,
    /// [`Error::InvalidModel`].
    InvalidModel,
    /// [`Error::InvalidRoute`].
    InvalidRoute,
    /// [`Error::NotIdentifiable`].
    NotIdentifiable,
    /// [`Error::InvalidTrack`].
    InvalidTrack,
}

impl ErrorCode {
    /// The code as text, as serialised.
    pub fn as_str(self) -> &'static str {
        match self {
            ErrorCode::Empty => "EMPTY",
            ErrorCode::MissingColumn => "MISSING_COLUMN",
            ErrorCode::NonNumeric => "NON_NUMERIC",
            ErrorCode::NonFinite => "NON_FINITE",
            ErrorCode::NonIncreasingTime => "NON_INCREASING_TIME",
            ErrorCode::DuplicateTime => "DUPLICATE_TIME",
            ErrorCode::TooFewRows => "TOO_FEW_ROWS",
            ErrorCode::OutOfRange => "OUT_OF_RANGE",
            ErrorCode::Format => "FORMAT",
            ErrorCode::InvalidOption => "INVALID_OPTION",
            ErrorCode::InvalidModel => "INVALID_MODEL",
            ErrorCode::InvalidRoute => "INVALID_ROUTE",
            ErrorCode::NotIdentifiable => "NOT_IDENTIFIABLE",
            ErrorCode::InvalidTrack => "INVALID_TRACK",
        }
    }
}

impl Error {
    /// The kind of the error.
    pub fn kind(&self) -> ErrorCode {
        match self {
            Error::Empty { .. } => ErrorCode::Empty,
            Error::MissingColumn { .. } => ErrorCode::MissingColumn,
            Error::NonNumeric { .. } => ErrorCode::NonNumeric,
            Error::NonFinite { .. } => ErrorCode::NonFinite,
            Error::NonIncreasingTime { .. } => ErrorCode::NonIncreasingTime,
            Error::DuplicateTime { .. } => ErrorCode::DuplicateTime,
            Error::TooFewRows { .. } => ErrorCode::TooFewRows,
            Error::OutOfRange { .. } => ErrorCode::OutOfRange,
            Error::Format { .. } => ErrorCode::Format,
            Error::InvalidOption { .. } => ErrorCode::InvalidOption,
            Error::InvalidModel { .. } => ErrorCode::InvalidModel,
            Error::InvalidRoute { .. } => ErrorCode::InvalidRoute,
            Error::NotIdentifiable { .. } => ErrorCode::NotIdentifiable,
            Error::InvalidTrack { .. } => ErrorCode::InvalidTrack,
        }
    }

    /// A stable machine-readable code for the JS `Error.code` property ([`ErrorCode`]).
    pub fn code(&self) -> &'static str {
        self.kind().as_str()
    }

    /// [`Error::OutOfRange`] for a speed below zero: `value` [m/s] at 1-based `row` of column
    /// `v`, with `hint`.
    pub(crate) fn negative_speed(row: usize, value: f64, hint: &str) -> Self {
        Error::OutOfRange {
            row,
            column: "v".into(),
            value,
            min: 0.0,
            max: f64::INFINITY,
            unit: "m/s".into(),
            hint: hint.into(),
        }
    }

    /// [`Error::NonIncreasingTime`] at index `k` > 0 of the time column `t`: t_k ≤ t_{k−1}
    /// (the row is 1-based).
    pub(crate) fn time_not_increasing(k: usize, t: &[f64]) -> Self {
        Error::NonIncreasingTime {
            row: k + 1,
            column: "t".into(),
            value: t[k],
            previous: t[k - 1],
        }
    }

    /// Shorthand for [`Error::InvalidOption`].
    pub fn option(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::InvalidOption {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// `v` finite and > 0 (≥ 0 when `allow_zero`), else an [`Error::InvalidOption`] naming
/// `field` ("must be a finite number > 0, got …").
pub(crate) fn finite_nonneg(field: &str, v: f64, allow_zero: bool) -> Result<()> {
    if !v.is_finite() || v < 0.0 || (!allow_zero && v == 0.0) {
        return Err(Error::option(
            field,
            format!(
                "must be a finite number {} 0, got {v}",
                if allow_zero { "≥" } else { ">" }
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_row_and_column() {
        let e = Error::NonNumeric {
            row: 7,
            column: "v".into(),
            value: "abc".into(),
        };
        assert_eq!(e.code(), "NON_NUMERIC");
        let m = e.to_string();
        assert!(
            m.contains("row 7") && m.contains("`v`") && m.contains("abc"),
            "{m}"
        );
    }

    #[test]
    fn codes_serialise_as_their_text() {
        let codes = [
            ErrorCode::Empty,
            ErrorCode::MissingColumn,
            ErrorCode::NonNumeric,
            ErrorCode::NonFinite,
            ErrorCode::NonIncreasingTime,
            ErrorCode::DuplicateTime,
            ErrorCode::TooFewRows,
            ErrorCode::OutOfRange,
            ErrorCode::Format,
            ErrorCode::InvalidOption,
            ErrorCode::InvalidModel,
            ErrorCode::InvalidRoute,
            ErrorCode::NotIdentifiable,
            ErrorCode::InvalidTrack,
        ];
        for c in codes {
            assert_eq!(serde_json::to_value(c).unwrap(), c.as_str());
        }
        assert_eq!(Error::option("x", "y").code(), "INVALID_OPTION");
    }
}
