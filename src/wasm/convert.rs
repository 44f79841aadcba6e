//! JS ↔ Rust conversions shared by the exported functions.

use crate::Error;
use js_sys::{Array, Float64Array, Object, Reflect};
use serde::{de::DeserializeOwned, Serialize};
use wasm_bindgen::prelude::*;

/// Builds the JS `Error` thrown for a core [`Error`]: `message` from `Display`, `code` stable.
pub(crate) fn js_error(e: Error) -> JsValue {
    let err = js_sys::Error::new(&e.to_string());
    let _ = Reflect::set(&err, &"code".into(), &e.code().into());
    err.into()
}

/// An `INVALID_OPTION` error for a JS value that does not have the expected shape.
pub(crate) fn shape_error(what: &str, e: impl std::fmt::Display) -> JsValue {
    js_error(Error::option(what, e.to_string()))
}

/// A text argument (a file's contents): a JS string, else an error naming `what` (wasm-bindgen's
/// own `&str` glue would write a non-string into wasm memory and trap).
pub(crate) fn text_arg(v: &JsValue, what: &str) -> Result<String, JsValue> {
    v.as_string().ok_or_else(|| {
        let kind = v.js_typeof().as_string().unwrap_or_default();
        shape_error(
            what,
            format!("must be the file's text (a string), got {kind}"),
        )
    })
}

/// Reads an options object into `T`; `undefined`/`null` gives `T::default()` when
/// `allow_default`.
///
/// Goes through `serde_json::Value` so that `deny_unknown_fields` is enforced (serde-wasm-bindgen
/// reads only the fields a struct asks for, so a misspelt option would pass silently).
pub(crate) fn from_js<T: DeserializeOwned + Default>(
    v: JsValue,
    what: &str,
    allow_default: bool,
) -> Result<T, JsValue> {
    if allow_default && (v.is_undefined() || v.is_null()) {
        return Ok(T::default());
    }
    strict(v, what)
}

/// A required value (options, logs, models, routes, plans alike), with unknown fields rejected
/// at every level (see [`from_js`]). Numbers must be finite: JSON has no NaN, so a NaN reaches
/// the core as `null` and is a type error naming the field.
pub(crate) fn strict<T: DeserializeOwned>(v: JsValue, what: &str) -> Result<T, JsValue> {
    if v.is_undefined() || v.is_null() {
        return Err(shape_error(what, "is required"));
    }
    let json: serde_json::Value =
        serde_wasm_bindgen::from_value(plain_arrays(v)).map_err(|e| shape_error(what, e))?;
    serde_json::from_value(json).map_err(|e| shape_error(what, e))
}

/// Typed arrays → plain arrays, recursively (for the JSON path of [`strict`]).
fn plain_arrays(v: JsValue) -> JsValue {
    if v.has_type::<Float64Array>() {
        return Array::from(&v).into();
    }
    if js_sys::ArrayBuffer::is_view(&v) {
        return Array::from(&v).into();
    }
    if Array::is_array(&v) {
        let arr = Array::from(&v);
        return arr.iter().map(plain_arrays).collect::<Array>().into();
    }
    if v.is_object() && !v.is_function() {
        let obj = Object::from(v.clone());
        let out = Object::new();
        for key in Object::keys(&obj).iter() {
            if let Ok(val) = Reflect::get(&obj, &key) {
                let _ = Reflect::set(&out, &key, &plain_arrays(val));
            }
        }
        return out.into();
    }
    v
}

/// Writes `T` as a plain JS object (maps as objects, `None` as `null` as the `.d.ts` types
/// say, NaN kept as NaN) and turns long numeric arrays into `Float64Array`s.
pub(crate) fn to_js<T: Serialize>(v: &T) -> Result<JsValue, JsValue> {
    let ser = serde_wasm_bindgen::Serializer::new()
        .serialize_maps_as_objects(true)
        .serialize_missing_as_null(true);
    let js = v
        .serialize(&ser)
        .map_err(|e| js_error(Error::option("result", e.to_string())))?;
    Ok(typed_arrays(js))
}

/// Minimum length of a numeric array that is returned as a `Float64Array`.
const TYPED_MIN_LEN: u32 = 8;

fn typed_arrays(v: JsValue) -> JsValue {
    if Array::is_array(&v) {
        let arr = Array::from(&v);
        let n = arr.length();
        if n >= TYPED_MIN_LEN && arr.iter().all(|x| x.as_f64().is_some()) {
            let data: Vec<f64> = arr.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect();
            return Float64Array::from(&data[..]).into();
        }
        for i in 0..n {
            arr.set(i, typed_arrays(arr.get(i)));
        }
        return arr.into();
    }
    if v.is_object() && !v.is_function() && !v.has_type::<Float64Array>() {
        let obj = Object::from(v.clone());
        for key in Object::keys(&obj).iter() {
            if let Ok(val) = Reflect::get(&obj, &key) {
                let _ = Reflect::set(&obj, &key, &typed_arrays(val));
            }
        }
    }
    v
}
