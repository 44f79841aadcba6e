//! The exported functions of the npm package `ecodrive` (see DESIGN.md, "JS API").

use super::convert::{from_js, from_js_required, js_error, to_js};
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

/// Reads a driving log (CSV with a header, or JSON) into SI units; see `LogOptions`.
#[wasm_bindgen(js_name = parseLog, unchecked_return_type = "Log")]
pub fn parse_log(
    text: &str,
    #[wasm_bindgen(unchecked_param_type = "LogOptions | undefined")] options: JsValue,
) -> Result<JsValue, JsValue> {
    let opts: crate::data::LogOptions = from_js(options, "options", true)?;
    to_js(&crate::data::Log::parse(text, &opts).map_err(js_error)?)
}

/// Reads a route (CSV or JSON, table or segment form) into SI units; see `RouteOptions`.
#[wasm_bindgen(js_name = parseRoute, unchecked_return_type = "Route")]
pub fn parse_route(
    text: &str,
    #[wasm_bindgen(unchecked_param_type = "RouteOptions | undefined")] options: JsValue,
) -> Result<JsValue, JsValue> {
    let opts: crate::data::RouteOptions = from_js(options, "options", true)?;
    to_js(&crate::data::Route::parse(text, &opts).map_err(js_error)?)
}

/// A log of a truth plant driving a drive cycle, with seeded noise (for demos and tests).
#[wasm_bindgen(js_name = generateLog, unchecked_return_type = "Log")]
pub fn generate_log(
    #[wasm_bindgen(unchecked_param_type = "TruthPlant")] plant: JsValue,
    #[wasm_bindgen(unchecked_param_type = "LogGenOptions | undefined")] options: JsValue,
) -> Result<JsValue, JsValue> {
    let plant: crate::sim::TruthPlant = from_js_required(plant, "plant")?;
    let opts: crate::sim::LogGenOptions = from_js(options, "options", true)?;
    to_js(&crate::sim::generate_log(&plant, &opts).map_err(js_error)?)
}

/// Fits θ (and optionally the input lag and the efficiency) by the prediction-error method.
#[wasm_bindgen(js_name = fitModel, unchecked_return_type = "FitReport")]
pub fn fit_model(
    #[wasm_bindgen(unchecked_param_type = "Log")] log: JsValue,
    #[wasm_bindgen(unchecked_param_type = "FitSpec | undefined")] spec: JsValue,
) -> Result<JsValue, JsValue> {
    let log: crate::data::Log = from_js_required(log, "log")?;
    let spec: crate::estimate::FitSpec = from_js(spec, "spec", true)?;
    to_js(&crate::estimate::fit(&log, &spec).map_err(js_error)?)
}

/// The paper's section 4 study: model-free LQ-RL against model-based LQ for each τ.
#[wasm_bindgen(js_name = robustnessStudy, unchecked_return_type = "Study")]
pub fn robustness_study(
    #[wasm_bindgen(unchecked_param_type = "StudyOptions | undefined")] options: JsValue,
) -> Result<JsValue, JsValue> {
    let opts: crate::robust::StudyOptions = from_js(options, "options", true)?;
    to_js(&crate::robust::robustness_study(&opts).map_err(js_error)?)
}

/// Gain-scheduled LQ PI design (paper section 5.3) for a fitted model.
#[wasm_bindgen(js_name = designController, unchecked_return_type = "Controller")]
pub fn design_controller(
    #[wasm_bindgen(unchecked_param_type = "Model")] model: JsValue,
    #[wasm_bindgen(unchecked_param_type = "ControllerOptions | undefined")] options: JsValue,
) -> Result<JsValue, JsValue> {
    let model: crate::model::Model = from_js_required(model, "model")?;
    let opts: crate::control::ControllerOptions = from_js(options, "options", true)?;
    to_js(&crate::control::design_controller(&model, &opts).map_err(js_error)?)
}
