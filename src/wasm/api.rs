//! The exported functions of the npm package `ecodrive` (the README, "From JavaScript", shows them in use).

use super::convert::{from_js, js_error, strict, text_arg, to_js};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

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
    to_js(&crate::presets::all())
}

/// Reads a driving log (CSV with a header, or JSON) into SI units; see `LogOptions`.
#[wasm_bindgen(js_name = parseLog, unchecked_return_type = "Log")]
pub fn parse_log(
    #[wasm_bindgen(unchecked_param_type = "string")] text: JsValue,
    #[wasm_bindgen(unchecked_param_type = "LogOptions | undefined")] options: JsValue,
) -> Result<JsValue, JsValue> {
    let text = text_arg(&text, "text")?;
    let opts: crate::data::LogOptions = from_js(options, "options", true)?;
    to_js(&crate::data::Log::parse(&text, &opts).map_err(js_error)?)
}

/// Inspects a log file before it is read: format, separator, decimal comma, headers, a preview,
/// the header each column resolves to, the vehicle kind and suggested reader options; see
/// `LogInspection`.
#[wasm_bindgen(js_name = inspectLog, unchecked_return_type = "LogInspection")]
pub fn inspect_log(
    #[wasm_bindgen(unchecked_param_type = "string")] text: JsValue,
    #[wasm_bindgen(unchecked_param_type = "LogOptions | undefined")] options: JsValue,
) -> Result<JsValue, JsValue> {
    let text = text_arg(&text, "text")?;
    let opts: crate::data::LogOptions = from_js(options, "options", true)?;
    to_js(&crate::data::inspect_log(&text, &opts).map_err(js_error)?)
}

/// Reads a route into SI units: CSV or JSON (table or segment form), a GPX track or route, or
/// GeoJSON lines (format detected or `options.format`), with `lat`/`lon`/`elevation` per node,
/// `warnings` and the `track` figures; see `RouteOptions` and `ImportedRoute`.
#[wasm_bindgen(js_name = parseRoute, unchecked_return_type = "ImportedRoute")]
pub fn parse_route(
    #[wasm_bindgen(unchecked_param_type = "string")] text: JsValue,
    #[wasm_bindgen(unchecked_param_type = "RouteOptions | undefined")] options: JsValue,
) -> Result<JsValue, JsValue> {
    let text = text_arg(&text, "text")?;
    let opts: crate::data::RouteOptions = from_js(options, "options", true)?;
    to_js(&crate::data::Route::import(&text, &opts).map_err(js_error)?)
}

/// A log of a truth plant driving a drive cycle, with seeded noise (for demos and tests).
#[wasm_bindgen(js_name = generateLog, unchecked_return_type = "Log")]
pub fn generate_log(
    #[wasm_bindgen(unchecked_param_type = "TruthPlant")] plant: JsValue,
    #[wasm_bindgen(unchecked_param_type = "LogGenOptions | undefined")] options: JsValue,
) -> Result<JsValue, JsValue> {
    let plant: crate::sim::TruthPlant = strict(plant, "plant")?;
    let opts: crate::sim::LogGenOptions = from_js(options, "options", true)?;
    to_js(&crate::sim::generate_log(&plant, &opts).map_err(js_error)?)
}

/// A JS `(done, total) => void` as a Rust progress callback (`None` when absent or not a
/// function; what the JS function returns or throws is ignored: progress only observes).
fn progress_callback(f: Option<js_sys::Function>) -> Option<impl FnMut(usize, usize)> {
    let f = JsValue::from(f?).dyn_into::<js_sys::Function>().ok()?;
    Some(move |done: usize, total: usize| {
        let _ = f.call2(
            &JsValue::NULL,
            &(done as f64).into(),
            &(total as f64).into(),
        );
    })
}

/// Fits θ (and optionally the input lag and the efficiency) by the prediction-error method.
/// `onProgress(done, total)` is called as the fit advances (steps: candidate fits and their
/// held-out folds, then the refit of the chosen structure; `done` ends at `total`).
#[wasm_bindgen(js_name = fitModel, unchecked_return_type = "FitReport")]
pub fn fit_model(
    #[wasm_bindgen(unchecked_param_type = "Log")] log: JsValue,
    #[wasm_bindgen(unchecked_param_type = "FitSpec | undefined")] spec: JsValue,
    #[wasm_bindgen(unchecked_optional_param_type = "(done: number, total: number) => void")]
    on_progress: Option<js_sys::Function>,
) -> Result<JsValue, JsValue> {
    let log: crate::data::Log = strict(log, "log")?;
    let spec: crate::estimate::FitSpec = from_js(spec, "spec", true)?;
    let mut cb = progress_callback(on_progress);
    let cb = cb.as_mut().map(|f| f as &mut dyn FnMut(usize, usize));
    to_js(&crate::estimate::fit_with_progress(&log, &spec, cb).map_err(js_error)?)
}

/// Fits the electric-vehicle preset to a battery-power log: split drive/regen power,
/// auxiliary power and road load within physical bounds, refined on the measured power; see
/// `EvPresetOptions`. Returns the model to predict with, the PEM report and the implied physics.
/// `onProgress(done, total)` is called as the fit advances (the speed fit, then each
/// derivative window of the power fit; `done` ends at `total`).
#[wasm_bindgen(js_name = fitEv, unchecked_return_type = "EvFit")]
pub fn fit_ev(
    #[wasm_bindgen(unchecked_param_type = "Log")] log: JsValue,
    #[wasm_bindgen(unchecked_param_type = "EvPresetOptions | undefined")] options: JsValue,
    #[wasm_bindgen(unchecked_optional_param_type = "(done: number, total: number) => void")]
    on_progress: Option<js_sys::Function>,
) -> Result<JsValue, JsValue> {
    let log: crate::data::Log = strict(log, "log")?;
    let opts: crate::estimate::EvPresetOptions = from_js(options, "options", true)?;
    let mut cb = progress_callback(on_progress);
    let cb = cb.as_mut().map(|f| f as &mut dyn FnMut(usize, usize));
    to_js(&crate::estimate::fit_ev_with_progress(&log, &opts, cb).map_err(js_error)?)
}

/// Validates a model on a log: simulated-speed fit %, battery-energy prediction, residual
/// whiteness and input–residual cross-correlation with their 95 % bands.
#[wasm_bindgen(js_name = validateModel, unchecked_return_type = "ValidationReport")]
pub fn validate_model(
    #[wasm_bindgen(unchecked_param_type = "Model")] model: JsValue,
    #[wasm_bindgen(unchecked_param_type = "Log")] log: JsValue,
    #[wasm_bindgen(unchecked_param_type = "ValidationOptions | undefined")] options: JsValue,
) -> Result<JsValue, JsValue> {
    let model: crate::model::Model = strict(model, "model")?;
    let log: crate::data::Log = strict(log, "log")?;
    let opts: crate::estimate::ValidationOptions = from_js(options, "options", true)?;
    to_js(&crate::estimate::validate(&model, &log, &opts).map_err(js_error)?)
}

/// Fits the EV preset on each named log and validates it on every log: the (train, test)
/// table of fit % and energy error. Failures of single fits or tests are data in the table.
#[wasm_bindgen(js_name = crossValidate, unchecked_return_type = "CrossValidation")]
pub fn cross_validate(
    #[wasm_bindgen(unchecked_param_type = "NamedLog[]")] logs: JsValue,
    #[wasm_bindgen(unchecked_param_type = "EvPresetOptions | undefined")] preset_options: JsValue,
    #[wasm_bindgen(unchecked_param_type = "ValidationOptions | undefined")]
    validation_options: JsValue,
) -> Result<JsValue, JsValue> {
    let logs: Vec<crate::estimate::NamedLog> = strict(logs, "logs")?;
    let preset: crate::estimate::EvPresetOptions = from_js(preset_options, "presetOptions", true)?;
    let opts: crate::estimate::ValidationOptions =
        from_js(validation_options, "validationOptions", true)?;
    to_js(&crate::estimate::cross_validate(&logs, &preset, &opts).map_err(js_error)?)
}

/// Reader options of the shipped real logs (`data/logs/`): `"road"` and `"dyno"` for the
/// battery-electric car (power from voltage × current), `"truck"` for the class-4 truck.
#[wasm_bindgen(js_name = realLogOptions, unchecked_return_type = "LogOptions")]
pub fn real_log_options(
    #[wasm_bindgen(unchecked_param_type = "RealLogKind")] kind: JsValue,
) -> Result<JsValue, JsValue> {
    let kind: crate::presets::RealLog = strict(kind, "kind")?;
    to_js(&kind.options())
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
    let model: crate::model::Model = strict(model, "model")?;
    let opts: crate::control::ControllerOptions = from_js(options, "options", true)?;
    to_js(&crate::control::design_controller(&model, &opts).map_err(js_error)?)
}

/// The least final time T_min [s] for which the limits can be kept, with its plan.
#[wasm_bindgen(js_name = minimumTime, unchecked_return_type = "MinTime")]
pub fn minimum_time(
    #[wasm_bindgen(unchecked_param_type = "Route")] route: JsValue,
    #[wasm_bindgen(unchecked_param_type = "Model")] model: JsValue,
    #[wasm_bindgen(unchecked_param_type = "Limits")] limits: JsValue,
    spacing: Option<f64>,
) -> Result<JsValue, JsValue> {
    let route: crate::data::Route = strict(route, "route")?;
    let model: crate::model::Model = strict(model, "model")?;
    let limits: crate::plan::Limits = strict(limits, "limits")?;
    let spacing = spacing.unwrap_or(crate::plan::PlanOptions::default().spacing);
    to_js(&crate::plan::minimum_time(&route, &model, &limits, spacing).map_err(js_error)?)
}

/// The energy-optimal speed plan by temporal optimisation (paper section 6, eq. TO). A final
/// time below T_min is `status: "infeasible"` with `minTime`, not an exception.
#[wasm_bindgen(js_name = planSpeed, unchecked_return_type = "Plan")]
pub fn plan_speed(
    #[wasm_bindgen(unchecked_param_type = "Route")] route: JsValue,
    #[wasm_bindgen(unchecked_param_type = "Model")] model: JsValue,
    #[wasm_bindgen(unchecked_param_type = "PlanOptions")] options: JsValue,
) -> Result<JsValue, JsValue> {
    let route: crate::data::Route = strict(route, "route")?;
    let model: crate::model::Model = strict(model, "model")?;
    let opts: crate::plan::PlanOptions = strict(options, "options")?;
    to_js(&crate::plan::plan_speed(&route, &model, &opts).map_err(js_error)?)
}

/// Plans at T_f = (1 + s_i) T_min for each slowdown s_i, warm-starting each from the last.
/// `onProgress(done, total)` is called after each solve.
#[wasm_bindgen(js_name = sweepFinalTime, unchecked_return_type = "Sweep")]
pub fn sweep_final_time(
    #[wasm_bindgen(unchecked_param_type = "Route")] route: JsValue,
    #[wasm_bindgen(unchecked_param_type = "Model")] model: JsValue,
    #[wasm_bindgen(unchecked_param_type = "SweepOptions")] options: JsValue,
    #[wasm_bindgen(unchecked_param_type = "((done: number, total: number) => void) | undefined")]
    on_progress: JsValue,
) -> Result<JsValue, JsValue> {
    let route: crate::data::Route = strict(route, "route")?;
    let model: crate::model::Model = strict(model, "model")?;
    let opts: crate::plan::SweepOptions = strict(options, "options")?;
    let callback = on_progress.dyn_into::<js_sys::Function>().ok();
    let mut progress = |done: usize, total: usize| {
        if let Some(f) = &callback {
            let _ = f.call2(
                &JsValue::NULL,
                &(done as f64).into(),
                &(total as f64).into(),
            );
        }
    };
    to_js(&crate::plan::sweep_final_time(&route, &model, &opts, &mut progress).map_err(js_error)?)
}

/// Arguments of [`simulate`]: either a `plan` (resampled at the control step) or a `reference`.
#[derive(serde::Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct SimulateArgs {
    plant: crate::sim::TruthPlant,
    model: crate::model::Model,
    controller: crate::control::Controller,
    #[serde(default)]
    plan: Option<crate::plan::Plan>,
    #[serde(default)]
    reference: Option<crate::control::Reference>,
    #[serde(default)]
    route: Option<crate::data::Route>,
    #[serde(default)]
    dt: Option<f64>,
    #[serde(default)]
    substeps: Option<usize>,
    #[serde(default)]
    noise_speed: f64,
    #[serde(default)]
    seed: u64,
    #[serde(default)]
    disturbance: crate::sim::Disturbance,
    /// Window [s] of the reference smoothing applied to a `plan` (default
    /// [`crate::control::DEFAULT_SMOOTHING`]; 0 = none).
    #[serde(default)]
    smoothing: Option<f64>,
}

/// The closed loop: feedforward + gain-scheduled PI with anti-windup on a truth plant.
#[wasm_bindgen(unchecked_return_type = "Trace")]
pub fn simulate(
    #[wasm_bindgen(unchecked_param_type = "SimulateArgs")] args: JsValue,
) -> Result<JsValue, JsValue> {
    let a: SimulateArgs = strict(args, "args")?;
    let reference = match (a.plan, a.reference) {
        (Some(plan), None) => {
            let route = a.route.as_ref().ok_or_else(|| {
                js_error(crate::Error::option(
                    "route",
                    "a plan needs the route it was planned on",
                ))
            })?;
            let dt = a.dt.unwrap_or(a.controller.h);
            crate::control::Reference::from_plan(&plan, route, &a.model, dt, a.smoothing)
                .map_err(js_error)?
        }
        (None, Some(r)) => r,
        _ => {
            return Err(js_error(crate::Error::option(
                "plan",
                "give exactly one of `plan` and `reference`",
            )))
        }
    };
    let mut req = crate::sim::SimRequest::new(a.plant, a.model, a.controller, reference);
    req.route = a.route;
    req.dt = a.dt;
    if let Some(s) = a.substeps {
        req.substeps = s;
    }
    req.noise_speed = a.noise_speed;
    req.seed = a.seed;
    req.disturbance = a.disturbance;
    to_js(&crate::sim::simulate(&req).map_err(js_error)?)
}

/// A recorded trip as a route: speed-limit segments enclosing the recorded speed, the log's slope
/// along the distance driven, its stops, times and recorded battery energy; see `Trip`.
#[wasm_bindgen(js_name = tripFromLog, unchecked_return_type = "Trip")]
pub fn trip_from_log(
    #[wasm_bindgen(unchecked_param_type = "Log")] log: JsValue,
    #[wasm_bindgen(unchecked_param_type = "TripOptions | undefined")] options: JsValue,
) -> Result<JsValue, JsValue> {
    let log: crate::data::Log = strict(log, "log")?;
    let opts: crate::data::TripOptions = from_js(options, "options", true)?;
    to_js(&crate::data::trip_from_log(&log, &opts).map_err(js_error)?)
}
