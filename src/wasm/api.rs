//! The exported functions of the npm package `ecodrive` (see DESIGN.md, "JS API").

use super::convert::to_js;
use wasm_bindgen::prelude::*;

/// Installs the panic hook (runs once when the module is instantiated).
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

/// The crate version (`"0.1.0"`).
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// The paper's built-in cases, ready to run: plant, route, limits and the paper's numbers.
#[wasm_bindgen(unchecked_return_type = "Case[]")]
pub fn cases() -> Result<JsValue, JsValue> {
    to_js(&crate::cases::all())
}
