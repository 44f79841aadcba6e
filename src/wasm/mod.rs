//! JavaScript bindings (compiled only for `wasm32`): thin conversions between JS values and
//! core types, no maths.
//!
//! * Inputs are plain JS objects read with `serde-wasm-bindgen` (camelCase names; option
//!   structs reject unknown fields). Long series may be arrays or `Float64Array`s.
//! * Outputs are plain objects; numeric arrays of 8 or more elements become `Float64Array`s.
//! * Bad input throws a JS `Error` whose `code` is [`crate::Error::code`] and whose message names
//!   the row, column, field or limit. Solver outcomes are data (`status`), never exceptions.
//! * A panic hook reports any panic on the console (a panic would abort the instance; the core
//!   is written and fuzzed so that none happens).

mod api;
mod convert;
mod types;

pub use api::*;
