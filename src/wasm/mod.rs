//! JavaScript bindings (compiled only for `wasm32`): thin conversions between JS values and
//! core types, no maths.
//!
//! * Inputs are plain JS objects read by a serde `Deserializer` over the JS value
//!   (`convert.rs`: camelCase names, unknown fields rejected at every level, numbers finite).
//!   Series may be arrays or typed arrays; both are copied into wasm in one piece.
//! * Outputs are plain objects; every `Vec<f64>` becomes a `Float64Array` (by its type, any
//!   length), tuples and other vectors plain arrays.
//! * Bad input throws a JS `Error` whose `code` is [`crate::Error::code`] and whose message names
//!   the row, column, field or limit. Solver outcomes are data (`status`), never exceptions.
//! * A panic hook reports any panic on the console (a panic would abort the instance; the core
//!   is written and fuzzed so that none happens).

mod api;
mod convert;
mod types;

pub use api::*;
