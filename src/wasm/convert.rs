//! JS ↔ Rust conversions shared by the exported functions.
//!
//! Input: [`strict`] / [`from_js`] read a JS value with a serde `Deserializer` over the value
//! itself ([`De`]): objects are read by all their own keys, so `deny_unknown_fields` sees every
//! key (serde-wasm-bindgen asks an object only for the fields a struct names, so a misspelt
//! option would pass), numbers must be finite, and numeric arrays, plain or typed, are copied in
//! one piece (`Float64Array` to `Vec<f64>`; a plain array after a `Number.isFinite` check of
//! every element by JS itself) instead of one JS call per element. A typed read asks for one
//! kind of value (a struct or map from an object only, a string, a bool, a number), so each
//! Rust type instantiates only the visitor paths it can take (the wasm stays small).
//!
//! Output: [`to_js`] writes plain objects and arrays with a `Serializer` ([`Ser`]) whose rule
//! for typed arrays is the Rust type: every `Vec<f64>` / `[f64]` (any length, also empty) is a
//! `Float64Array`, everything else (tuples, `[f64; N]`, vectors of other types) a plain value.

use crate::Error;
use js_sys::{Array, Float64Array, Object, Reflect};
use serde::de::{self, DeserializeOwned, Unexpected};
use serde::ser::{self, Serialize};
use std::fmt;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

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
/// `allow_default`. Otherwise as [`strict`].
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
/// at every level. Numbers must be finite: a NaN or ±Infinity (JSON has neither: `JSON.stringify`
/// writes `null`) is an error naming the field and index, also where the field is optional. An
/// error names the argument and the path inside it (`invalid \`log.v[7]\`: …`).
pub(crate) fn strict<T: DeserializeOwned>(v: JsValue, what: &str) -> Result<T, JsValue> {
    if v.is_undefined() || v.is_null() {
        return Err(shape_error(what, "is required"));
    }
    T::deserialize(De::Js(v)).map_err(|e| shape_error(&e.field(what), &e.msg))
}

// ---------------------------------------------------------------------------------------------
// JS bindings the conversion needs beyond js-sys.

#[wasm_bindgen]
extern "C" {
    /// `Number.isFinite`: true only for a number (no coercion) that is finite.
    #[wasm_bindgen(thread_local_v2, js_namespace = Number, js_name = isFinite)]
    static IS_FINITE: js_sys::Function;

    /// A JS array, for [`JsArray::every_js`].
    #[wasm_bindgen(extends = Array)]
    type JsArray;

    /// `array.every(f)` with a JS function (no Rust closure: no call back into wasm per element).
    #[wasm_bindgen(method, js_name = every)]
    fn every_js(this: &JsArray, f: &js_sys::Function) -> bool;
}

// ---------------------------------------------------------------------------------------------
// Input: a serde Deserializer over a JsValue.

/// A deserialisation error with the path (keys and indices) at which it happened.
#[derive(Debug)]
pub(crate) struct DeError {
    msg: String,
    /// Innermost segment first (pushed while the error travels outwards).
    path: Vec<Segment>,
}

#[derive(Debug)]
enum Segment {
    Key(String),
    Index(usize),
}

impl DeError {
    fn at(mut self, s: Segment) -> Self {
        self.path.push(s);
        self
    }

    /// `what` followed by the path: `log.v[7]`.
    fn field(&self, what: &str) -> String {
        let mut f = what.to_string();
        for s in self.path.iter().rev() {
            match s {
                Segment::Key(k) => {
                    f.push('.');
                    f.push_str(k);
                }
                Segment::Index(i) => f.push_str(&format!("[{i}]")),
            }
        }
        f
    }
}

impl fmt::Display for DeError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(&self.msg)
    }
}

impl std::error::Error for DeError {}

impl de::Error for DeError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        DeError {
            msg: msg.to_string(),
            path: Vec::new(),
        }
    }

    // As serde_json (which the boundary used before): a JS null or undefined is "null".
    fn invalid_type(unexp: Unexpected, exp: &dyn de::Expected) -> Self {
        match unexp {
            Unexpected::Unit => Self::custom(format_args!("invalid type: null, expected {exp}")),
            u => Self::custom(format_args!("invalid type: {u}, expected {exp}")),
        }
    }

    fn invalid_value(unexp: Unexpected, exp: &dyn de::Expected) -> Self {
        match unexp {
            Unexpected::Unit => Self::custom(format_args!("invalid value: null, expected {exp}")),
            u => Self::custom(format_args!("invalid value: {u}, expected {exp}")),
        }
    }
}

type DeResult<T> = Result<T, DeError>;

// The generic parts below are instantiated once per visitor (per Rust type read), so they stay
// thin: what does not depend on the visitor is in `#[inline(never)]` functions.

/// The error for a NaN or infinite number.
#[cold]
#[inline(never)]
fn not_finite(x: f64, exp: &dyn de::Expected) -> DeError {
    de::Error::custom(format_args!(
        "{x} is not a finite number (JSON has no {x}: it reads as null), expected {exp}"
    ))
}

/// The "invalid type" error for `v`.
#[cold]
#[inline(never)]
fn invalid(v: &JsValue, exp: &dyn de::Expected) -> DeError {
    let s;
    let unexp = if v.is_undefined() || v.is_null() {
        Unexpected::Unit
    } else if let Some(b) = v.as_bool() {
        Unexpected::Bool(b)
    } else if let Some(x) = v.as_f64() {
        unexpected_number(x)
    } else if let Some(t) = v.as_string() {
        s = t;
        Unexpected::Str(&s)
    } else if Array::is_array(v) || js_sys::ArrayBuffer::is_view(v) {
        Unexpected::Seq
    } else if v.is_object() {
        Unexpected::Map
    } else {
        s = v.js_typeof().as_string().unwrap_or_default();
        Unexpected::Other(&s)
    };
    de::Error::invalid_type(unexp, exp)
}

/// A number in an "invalid type" message, as serde_json named it: an integer or a float.
fn unexpected_number(x: f64) -> Unexpected<'static> {
    if x.fract() == 0.0 && x.abs() <= MAX_SAFE {
        if x >= 0.0 {
            Unexpected::Unsigned(x as u64)
        } else {
            Unexpected::Signed(x as i64)
        }
    } else {
        Unexpected::Float(x)
    }
}

/// Largest integer a JS number holds exactly (`Number.MAX_SAFE_INTEGER`).
const MAX_SAFE: f64 = 9_007_199_254_740_991.0;

/// A finite number as serde sees it: a safe integer is an integer (as serde_json read it),
/// anything else a float.
enum Number {
    U(u64),
    I(i64),
    F(f64),
}

#[inline(never)]
fn number(x: f64, exp: &dyn de::Expected) -> DeResult<Number> {
    if !x.is_finite() {
        Err(not_finite(x, exp))
    } else if x.fract() == 0.0 && x.abs() <= MAX_SAFE {
        Ok(if x >= 0.0 {
            Number::U(x as u64)
        } else {
            Number::I(x as i64)
        })
    } else {
        Ok(Number::F(x))
    }
}

fn visit_number<'de, V: de::Visitor<'de>>(x: f64, visitor: V) -> DeResult<V::Value> {
    match number(x, &visitor)? {
        Number::U(u) => visitor.visit_u64(u),
        Number::I(i) => visitor.visit_i64(i),
        Number::F(f) => visitor.visit_f64(f),
    }
}

/// What a JS value is, for `deserialize_any`.
enum Kind {
    Null,
    Number(f64),
    Bool(bool),
    Str(String),
    /// A plain or typed array.
    Seq,
    Map,
    Other,
}

#[inline(never)]
fn kind(v: &JsValue) -> Kind {
    if v.is_undefined() || v.is_null() {
        Kind::Null
    } else if let Some(x) = v.as_f64() {
        Kind::Number(x)
    } else if let Some(b) = v.as_bool() {
        Kind::Bool(b)
    } else if let Some(s) = v.as_string() {
        Kind::Str(s)
    } else if Array::is_array(v) || js_sys::ArrayBuffer::is_view(v) {
        Kind::Seq
    } else if v.is_object() {
        Kind::Map
    } else {
        Kind::Other
    }
}

/// The numbers of a typed array or of a plain array of finite numbers, copied in one piece;
/// `None` for anything else (then read element by element, which names a bad element).
#[inline(never)]
fn numbers(v: &JsValue) -> Option<DeResult<Vec<f64>>> {
    if let Some(a) = v.dyn_ref::<Float64Array>() {
        return Some(Ok(a.to_vec()));
    }
    if js_sys::ArrayBuffer::is_view(v) {
        // BigInt arrays do not convert to numbers (the constructor would throw) and a DataView
        // is no array of numbers.
        if v.has_type::<js_sys::BigInt64Array>()
            || v.has_type::<js_sys::BigUint64Array>()
            || v.has_type::<js_sys::DataView>()
        {
            let name = Reflect::get(v, &"constructor".into())
                .ok()
                .and_then(|c| Reflect::get(&c, &"name".into()).ok())
                .and_then(|n| n.as_string())
                .unwrap_or_else(|| "typed array".into());
            return Some(Err(de::Error::custom(format_args!(
                "invalid type: {name}, expected numbers (an array, Float64Array, Float32Array or an integer typed array)"
            ))));
        }
        return Some(Ok(Float64Array::new(v).to_vec()));
    }
    let array = v.dyn_ref::<Array>()?;
    if array.length() == 0 || !IS_FINITE.with(|f| array.unchecked_ref::<JsArray>().every_js(f)) {
        return None;
    }
    let values = Float64Array::new(array).to_vec();
    // `every` skips holes, which the copy reads as NaN.
    values.iter().all(|x| x.is_finite()).then_some(Ok(values))
}

/// The elements of a sequence: numbers copied out of JS, or the values of a plain array read
/// one at a time.
enum Seq {
    Numbers(std::vec::IntoIter<f64>, usize),
    Values(Array, u32, u32),
}

impl Seq {
    /// The sequence of `v` (a plain or typed array), or the error for anything else.
    #[inline(never)]
    fn of(v: JsValue, exp: &dyn de::Expected) -> DeResult<Seq> {
        if let Some(values) = numbers(&v) {
            return Ok(Seq::Numbers(values?.into_iter(), 0));
        }
        match v.dyn_into::<Array>() {
            Ok(array) => {
                let len = array.length();
                Ok(Seq::Values(array, len, 0))
            }
            Err(v) => Err(invalid(&v, exp)),
        }
    }

    /// The next element and its index.
    #[inline(never)]
    fn next(&mut self) -> Option<(De, usize)> {
        match self {
            Seq::Numbers(values, i) => {
                let x = values.next()?;
                *i += 1;
                Some((De::Num(x), *i - 1))
            }
            Seq::Values(array, len, i) => {
                if *i >= *len {
                    return None;
                }
                *i += 1;
                Some((De::Js(array.get(*i - 1)), *i as usize - 1))
            }
        }
    }
}

impl<'de> de::SeqAccess<'de> for Seq {
    type Error = DeError;

    fn next_element_seed<S: de::DeserializeSeed<'de>>(
        &mut self,
        seed: S,
    ) -> DeResult<Option<S::Value>> {
        // The numbers inline (the hot loop of a long series), the JS values through `next`.
        let (d, i) = match self {
            Seq::Numbers(values, i) => match values.next() {
                Some(x) => {
                    *i += 1;
                    (De::Num(x), *i - 1)
                }
                None => return Ok(None),
            },
            Seq::Values(..) => match self.next() {
                Some(next) => next,
                None => return Ok(None),
            },
        };
        seed.deserialize(d)
            .map(Some)
            .map_err(|e| e.at(Segment::Index(i)))
    }

    fn size_hint(&self) -> Option<usize> {
        Some(match self {
            Seq::Numbers(values, _) => values.len(),
            Seq::Values(_, len, i) => (*len - *i) as usize,
        })
    }
}

/// The own enumerable string keys of a JS object and their values.
struct JsMap {
    object: JsValue,
    keys: Array,
    len: u32,
    index: u32,
    /// The key whose value comes next.
    key: Option<(String, JsValue)>,
}

impl JsMap {
    #[inline(never)]
    fn new(object: JsValue) -> JsMap {
        let keys = Object::keys(object.unchecked_ref::<Object>());
        let len = keys.length();
        JsMap {
            object,
            keys,
            len,
            index: 0,
            key: None,
        }
    }

    /// The next key (kept for its value).
    #[inline(never)]
    fn next_key(&mut self) -> Option<&str> {
        if self.index >= self.len {
            return None;
        }
        let key_js = self.keys.get(self.index);
        self.index += 1;
        let key = key_js.as_string().unwrap_or_default();
        self.key = Some((key, key_js));
        self.key.as_ref().map(|(k, _)| k.as_str())
    }

    /// The value of the last key, and the key.
    #[inline(never)]
    fn value(&mut self) -> DeResult<(De, String)> {
        let (key, key_js) = self
            .key
            .take()
            .ok_or_else(|| <DeError as de::Error>::custom("a value without its key"))?;
        match Reflect::get(&self.object, &key_js) {
            Ok(v) => Ok((De::Js(v), key)),
            Err(e) => Err(<DeError as de::Error>::custom(format_args!(
                "reading the field threw {e:?}"
            ))
            .at(Segment::Key(key))),
        }
    }
}

impl<'de> de::MapAccess<'de> for JsMap {
    type Error = DeError;

    fn next_key_seed<K: de::DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> DeResult<Option<K::Value>> {
        match self.next_key() {
            None => Ok(None),
            Some(key) => seed
                .deserialize(de::value::StrDeserializer::<DeError>::new(key))
                .map(Some),
        }
    }

    fn next_value_seed<V: de::DeserializeSeed<'de>>(&mut self, seed: V) -> DeResult<V::Value> {
        let (d, key) = self.value()?;
        seed.deserialize(d).map_err(|e| e.at(Segment::Key(key)))
    }

    fn size_hint(&self) -> Option<usize> {
        Some((self.len - self.index) as usize)
    }
}

/// An enum read from a string (a unit variant) or from an object with one key (the variant and
/// its content), as serde_json reads enums.
struct JsEnum {
    variant: String,
    content: Option<JsValue>,
}

impl JsEnum {
    #[inline(never)]
    fn of(v: &JsValue) -> DeResult<JsEnum> {
        if let Some(variant) = v.as_string() {
            return Ok(JsEnum {
                variant,
                content: None,
            });
        }
        if let Kind::Map = kind(v) {
            let keys = Object::keys(v.unchecked_ref::<Object>());
            if keys.length() != 1 {
                return Err(de::Error::invalid_value(
                    Unexpected::Map,
                    &"map with a single key",
                ));
            }
            let key = keys.get(0);
            let content = Reflect::get(v, &key).unwrap_or(JsValue::UNDEFINED);
            return Ok(JsEnum {
                variant: key.as_string().unwrap_or_default(),
                content: Some(content),
            });
        }
        Err(invalid(v, &"string or map"))
    }
}

impl<'de> de::EnumAccess<'de> for JsEnum {
    type Error = DeError;
    type Variant = JsEnum;

    fn variant_seed<S: de::DeserializeSeed<'de>>(self, seed: S) -> DeResult<(S::Value, JsEnum)> {
        let v = seed.deserialize(de::value::StrDeserializer::<DeError>::new(&self.variant))?;
        Ok((v, self))
    }
}

impl JsEnum {
    /// The content of a variant that needs one, and the variant's name.
    #[inline(never)]
    fn content(self, exp: &dyn de::Expected) -> DeResult<(De, String)> {
        match self.content {
            Some(c) => Ok((De::Js(c), self.variant)),
            None => Err(de::Error::invalid_type(Unexpected::UnitVariant, exp)),
        }
    }
}

impl<'de> de::VariantAccess<'de> for JsEnum {
    type Error = DeError;

    fn unit_variant(self) -> DeResult<()> {
        match self.content {
            None => Ok(()),
            Some(c) => de::Deserialize::deserialize(De::Js(c))
                .map_err(|e: DeError| e.at(Segment::Key(self.variant))),
        }
    }

    fn newtype_variant_seed<S: de::DeserializeSeed<'de>>(self, seed: S) -> DeResult<S::Value> {
        let (d, key) = self.content(&"newtype variant")?;
        seed.deserialize(d).map_err(|e| e.at(Segment::Key(key)))
    }

    fn tuple_variant<V: de::Visitor<'de>>(self, _len: usize, visitor: V) -> DeResult<V::Value> {
        let (d, key) = self.content(&"tuple variant")?;
        de::Deserializer::deserialize_seq(d, visitor).map_err(|e| e.at(Segment::Key(key)))
    }

    fn struct_variant<V: de::Visitor<'de>>(
        self,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> DeResult<V::Value> {
        let (d, key) = self.content(&"struct variant")?;
        de::Deserializer::deserialize_map(d, visitor).map_err(|e| e.at(Segment::Key(key)))
    }
}

/// A serde `Deserializer` over one JS value, or over one number of a numeric array already
/// copied out of JS (see the module docs).
enum De {
    Js(JsValue),
    Num(f64),
}

impl De {
    /// The "invalid type" error for this value.
    #[cold]
    #[inline(never)]
    fn invalid(&self, exp: &dyn de::Expected) -> DeError {
        match self {
            De::Js(v) => invalid(v, exp),
            De::Num(x) => de::Error::invalid_type(unexpected_number(*x), exp),
        }
    }

    /// The string this value is, or the value back.
    #[inline(never)]
    fn string(self) -> Result<String, De> {
        match &self {
            De::Js(v) => v.as_string().ok_or(self),
            De::Num(_) => Err(self),
        }
    }

    /// The number this value is (finite or not: the visit checks), or the value back.
    #[inline(never)]
    fn number(self) -> Result<f64, De> {
        match &self {
            De::Js(v) => v.as_f64().ok_or(self),
            De::Num(x) => Ok(*x),
        }
    }

    fn is_nullish(&self) -> bool {
        match self {
            De::Js(v) => v.is_undefined() || v.is_null(),
            De::Num(_) => false,
        }
    }

    fn seq<'de, V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        match self {
            De::Js(v) => {
                let seq = Seq::of(v, &visitor)?;
                visitor.visit_seq(seq)
            }
            De::Num(x) => Err(de::Error::invalid_type(unexpected_number(x), &visitor)),
        }
    }

    fn any<'de, V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        let v = match self {
            De::Js(v) => v,
            De::Num(x) => return visit_number(x, visitor),
        };
        match kind(&v) {
            Kind::Null => visitor.visit_unit(),
            Kind::Number(x) => visit_number(x, visitor),
            Kind::Bool(b) => visitor.visit_bool(b),
            Kind::Str(s) => visitor.visit_string(s),
            Kind::Seq => {
                let seq = Seq::of(v, &visitor)?;
                visitor.visit_seq(seq)
            }
            Kind::Map => visitor.visit_map(JsMap::new(v)),
            Kind::Other => Err(invalid(&v, &visitor)),
        }
    }
}

impl<'de> de::Deserializer<'de> for De {
    type Error = DeError;

    fn deserialize_any<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        self.any(visitor)
    }

    fn deserialize_f64<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        let x = match &self {
            De::Num(x) => Some(*x),
            De::Js(v) => v.as_f64(),
        };
        match x {
            Some(x) if x.is_finite() => visitor.visit_f64(x),
            Some(x) => Err(not_finite(x, &visitor)),
            None => match self {
                De::Js(v) => Err(invalid(&v, &visitor)),
                De::Num(_) => unreachable!(),
            },
        }
    }

    fn deserialize_f32<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        self.deserialize_f64(visitor)
    }

    fn deserialize_option<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        if self.is_nullish() {
            visitor.visit_none()
        } else {
            visitor.visit_some(self)
        }
    }

    fn deserialize_unit<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        match self {
            De::Js(v) if v.is_undefined() || v.is_null() => visitor.visit_unit(),
            De::Js(v) => Err(invalid(&v, &visitor)),
            De::Num(x) => Err(de::Error::invalid_type(unexpected_number(x), &visitor)),
        }
    }

    fn deserialize_unit_struct<V: de::Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> DeResult<V::Value> {
        self.deserialize_unit(visitor)
    }

    fn deserialize_newtype_struct<V: de::Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> DeResult<V::Value> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_seq<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        self.seq(visitor)
    }

    fn deserialize_tuple<V: de::Visitor<'de>>(self, _len: usize, visitor: V) -> DeResult<V::Value> {
        self.seq(visitor)
    }

    fn deserialize_tuple_struct<V: de::Visitor<'de>>(
        self,
        _name: &'static str,
        _len: usize,
        visitor: V,
    ) -> DeResult<V::Value> {
        self.seq(visitor)
    }

    fn deserialize_enum<V: de::Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> DeResult<V::Value> {
        match self {
            De::Js(v) => visitor.visit_enum(JsEnum::of(&v)?),
            De::Num(x) => Err(de::Error::invalid_type(
                unexpected_number(x),
                &"string or map",
            )),
        }
    }

    fn deserialize_ignored_any<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        // Accepted unread (as the drawing fields of an imported route).
        visitor.visit_unit()
    }

    // Typed reads ask for one kind of value only (fewer visitor paths per Rust type: a struct is
    // read from an object, not also from an array in field order as serde_json allowed).
    fn deserialize_map<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        match self {
            De::Js(v) if matches!(kind(&v), Kind::Map) => visitor.visit_map(JsMap::new(v)),
            d => Err(d.invalid(&visitor)),
        }
    }

    fn deserialize_struct<V: de::Visitor<'de>>(
        self,
        _name: &'static str,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> DeResult<V::Value> {
        self.deserialize_map(visitor)
    }

    fn deserialize_string<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        match self.string() {
            Ok(s) => visitor.visit_string(s),
            Err(d) => Err(d.invalid(&visitor)),
        }
    }

    fn deserialize_str<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        self.deserialize_string(visitor)
    }

    fn deserialize_identifier<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        self.deserialize_string(visitor)
    }

    fn deserialize_bool<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        match &self {
            De::Js(v) => match v.as_bool() {
                Some(b) => visitor.visit_bool(b),
                None => Err(self.invalid(&visitor)),
            },
            De::Num(_) => Err(self.invalid(&visitor)),
        }
    }

    fn deserialize_u64<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        match self.number() {
            Ok(x) => visit_number(x, visitor),
            Err(d) => Err(d.invalid(&visitor)),
        }
    }

    fn deserialize_u32<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        self.deserialize_u64(visitor)
    }

    fn deserialize_u16<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        self.deserialize_u64(visitor)
    }

    fn deserialize_u8<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        self.deserialize_u64(visitor)
    }

    fn deserialize_i64<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        self.deserialize_u64(visitor)
    }

    fn deserialize_i32<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        self.deserialize_u64(visitor)
    }

    fn deserialize_i16<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        self.deserialize_u64(visitor)
    }

    fn deserialize_i8<V: de::Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        self.deserialize_u64(visitor)
    }

    serde::forward_to_deserialize_any! {
        i128 u128 char bytes byte_buf
    }
}

// ---------------------------------------------------------------------------------------------
// Output: a serde Serializer to JS values.

/// Writes `T` as a plain JS object (maps as objects, `None` and `()` as `null` as the `.d.ts`
/// types say, NaN kept as NaN), every `Vec<f64>` / `[f64]` as a `Float64Array` whatever its
/// length, and every other sequence, tuple or fixed-size array as a plain `Array`.
pub(crate) fn to_js<T: Serialize>(v: &T) -> Result<JsValue, JsValue> {
    v.serialize(Ser {
        series: is_series::<T>(),
    })
    .map_err(|e| js_error(Error::option("result", e.0)))
}

/// Is `T` (behind references) a vector or slice of `f64`: a series that becomes a
/// `Float64Array`? Decided on the static type, so that an empty series is a `Float64Array` too.
fn is_series<T: ?Sized>() -> bool {
    series_name(std::any::type_name::<T>())
}

/// Whether a type name is a series: compared whole, without trimming, so that once inlined
/// into each [`is_series`] (where the name is a constant) the comparison folds to a constant
/// and no type name is kept in the binary (about 1.2 KB of the gzipped wasm as one shared
/// function).
#[inline(always)]
fn series_name(name: &str) -> bool {
    matches!(
        name,
        "alloc::vec::Vec<f64>"
            | "&alloc::vec::Vec<f64>"
            | "&&alloc::vec::Vec<f64>"
            | "[f64]"
            | "&[f64]"
            | "&&[f64]"
            | "alloc::boxed::Box<[f64]>"
            | "&alloc::boxed::Box<[f64]>"
    )
}

#[derive(Debug)]
pub(crate) struct SerError(String);

impl fmt::Display for SerError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SerError {}

impl ser::Error for SerError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        SerError(msg.to_string())
    }
}

type SerResult = Result<JsValue, SerError>;

/// A serde `Serializer` to JS values (see [`to_js`]); `series` says that the value's static type
/// is a series ([`is_series`]).
#[derive(Clone, Copy)]
struct Ser {
    series: bool,
}

/// The serializer for a value of static type `T`.
fn ser_for<T: ?Sized>() -> Ser {
    Ser {
        series: is_series::<T>(),
    }
}

fn set(object: &Object, key: &JsValue, value: &JsValue) -> Result<(), SerError> {
    Reflect::set(object, key, value)
        .map(|_| ())
        .map_err(|e| SerError(format!("setting a field threw {e:?}")))
}

/// `{ variant: value }`.
fn tagged(variant: &str, value: &JsValue) -> SerResult {
    let o = Object::new();
    set(&o, &JsValue::from_str(variant), value)?;
    Ok(o.into())
}

/// The integer methods of [`Ser`]: every integer becomes a JS number (an f64; integers beyond
/// 2⁵³ round, as in `JSON.parse`).
macro_rules! numbers_as_f64 {
    ($($name:ident: $ty:ty),* $(,)?) => {
        $(fn $name(self, v: $ty) -> SerResult {
            Ok(JsValue::from_f64(v as f64))
        })*
    };
}

impl ser::Serializer for Ser {
    type Ok = JsValue;
    type Error = SerError;
    type SerializeSeq = SeqSer;
    type SerializeTuple = ArraySer;
    type SerializeTupleStruct = ArraySer;
    type SerializeTupleVariant = VariantSer<ArraySer>;
    type SerializeMap = MapSer;
    type SerializeStruct = MapSer;
    type SerializeStructVariant = VariantSer<MapSer>;

    fn serialize_bool(self, v: bool) -> SerResult {
        Ok(JsValue::from_bool(v))
    }
    numbers_as_f64!(serialize_i8: i8, serialize_i16: i16, serialize_i32: i32, serialize_i64: i64, serialize_u8: u8, serialize_u16: u16, serialize_u32: u32, serialize_u64: u64);
    fn serialize_f32(self, v: f32) -> SerResult {
        Ok(JsValue::from_f64(v.into()))
    }
    fn serialize_f64(self, v: f64) -> SerResult {
        Ok(JsValue::from_f64(v))
    }
    fn serialize_char(self, v: char) -> SerResult {
        Ok(JsValue::from_str(v.encode_utf8(&mut [0; 4])))
    }
    fn serialize_str(self, v: &str) -> SerResult {
        Ok(JsValue::from_str(v))
    }
    fn serialize_bytes(self, v: &[u8]) -> SerResult {
        Ok(js_sys::Uint8Array::from(v).into())
    }
    fn serialize_none(self) -> SerResult {
        Ok(JsValue::NULL)
    }
    fn serialize_some<T: ?Sized + Serialize>(self, value: &T) -> SerResult {
        value.serialize(ser_for::<T>())
    }
    fn serialize_unit(self) -> SerResult {
        Ok(JsValue::NULL)
    }
    fn serialize_unit_struct(self, _name: &'static str) -> SerResult {
        Ok(JsValue::NULL)
    }
    fn serialize_unit_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
    ) -> SerResult {
        Ok(JsValue::from_str(variant))
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _name: &'static str,
        value: &T,
    ) -> SerResult {
        value.serialize(ser_for::<T>())
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        value: &T,
    ) -> SerResult {
        tagged(variant, &value.serialize(ser_for::<T>())?)
    }
    fn serialize_seq(self, len: Option<usize>) -> Result<SeqSer, SerError> {
        Ok(if self.series {
            SeqSer::Numbers(Vec::with_capacity(len.unwrap_or(0)))
        } else {
            SeqSer::Values(ArraySer(Array::new()))
        })
    }
    fn serialize_tuple(self, _len: usize) -> Result<ArraySer, SerError> {
        Ok(ArraySer(Array::new()))
    }
    fn serialize_tuple_struct(
        self,
        _name: &'static str,
        _len: usize,
    ) -> Result<ArraySer, SerError> {
        Ok(ArraySer(Array::new()))
    }
    fn serialize_tuple_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        _len: usize,
    ) -> Result<VariantSer<ArraySer>, SerError> {
        Ok(VariantSer {
            variant,
            inner: ArraySer(Array::new()),
        })
    }
    fn serialize_map(self, _len: Option<usize>) -> Result<MapSer, SerError> {
        Ok(MapSer::new())
    }
    fn serialize_struct(self, _name: &'static str, _len: usize) -> Result<MapSer, SerError> {
        Ok(MapSer::new())
    }
    fn serialize_struct_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        _len: usize,
    ) -> Result<VariantSer<MapSer>, SerError> {
        Ok(VariantSer {
            variant,
            inner: MapSer::new(),
        })
    }
}

/// A plain JS array being filled.
struct ArraySer(Array);

impl ArraySer {
    fn push<T: ?Sized + Serialize>(&mut self, value: &T) -> Result<(), SerError> {
        self.0.push(&value.serialize(ser_for::<T>())?);
        Ok(())
    }
}

impl ser::SerializeTuple for ArraySer {
    type Ok = JsValue;
    type Error = SerError;
    fn serialize_element<T: ?Sized + Serialize>(&mut self, value: &T) -> Result<(), SerError> {
        self.push(value)
    }
    fn end(self) -> SerResult {
        Ok(self.0.into())
    }
}

impl ser::SerializeTupleStruct for ArraySer {
    type Ok = JsValue;
    type Error = SerError;
    fn serialize_field<T: ?Sized + Serialize>(&mut self, value: &T) -> Result<(), SerError> {
        self.push(value)
    }
    fn end(self) -> SerResult {
        Ok(self.0.into())
    }
}

/// A sequence: numbers collected in wasm memory for a series, else a plain array.
enum SeqSer {
    Numbers(Vec<f64>),
    Values(ArraySer),
}

impl ser::SerializeSeq for SeqSer {
    type Ok = JsValue;
    type Error = SerError;
    fn serialize_element<T: ?Sized + Serialize>(&mut self, value: &T) -> Result<(), SerError> {
        match self {
            SeqSer::Numbers(xs) => {
                xs.push(value.serialize(NumberSer)?);
                Ok(())
            }
            SeqSer::Values(a) => a.push(value),
        }
    }
    fn end(self) -> SerResult {
        Ok(match self {
            SeqSer::Numbers(xs) => Float64Array::from(&xs[..]).into(),
            SeqSer::Values(a) => a.0.into(),
        })
    }
}

/// A JS object being filled (structs and maps).
struct MapSer {
    object: Object,
    key: Option<JsValue>,
}

impl MapSer {
    fn new() -> Self {
        MapSer {
            object: Object::new(),
            key: None,
        }
    }
}

impl ser::SerializeMap for MapSer {
    type Ok = JsValue;
    type Error = SerError;
    fn serialize_key<T: ?Sized + Serialize>(&mut self, key: &T) -> Result<(), SerError> {
        self.key = Some(key.serialize(ser_for::<T>())?);
        Ok(())
    }
    fn serialize_value<T: ?Sized + Serialize>(&mut self, value: &T) -> Result<(), SerError> {
        let key = self
            .key
            .take()
            .ok_or_else(|| SerError("a map value without its key".into()))?;
        set(&self.object, &key, &value.serialize(ser_for::<T>())?)
    }
    fn end(self) -> SerResult {
        Ok(self.object.into())
    }
}

impl ser::SerializeStruct for MapSer {
    type Ok = JsValue;
    type Error = SerError;
    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), SerError> {
        set(
            &self.object,
            &JsValue::from_str(key),
            &value.serialize(ser_for::<T>())?,
        )
    }
    fn end(self) -> SerResult {
        Ok(self.object.into())
    }
}

/// `{ variant: … }` around a tuple or struct variant's content.
struct VariantSer<S> {
    variant: &'static str,
    inner: S,
}

impl ser::SerializeTupleVariant for VariantSer<ArraySer> {
    type Ok = JsValue;
    type Error = SerError;
    fn serialize_field<T: ?Sized + Serialize>(&mut self, value: &T) -> Result<(), SerError> {
        self.inner.push(value)
    }
    fn end(self) -> SerResult {
        tagged(self.variant, &self.inner.0.into())
    }
}

impl ser::SerializeStructVariant for VariantSer<MapSer> {
    type Ok = JsValue;
    type Error = SerError;
    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), SerError> {
        ser::SerializeStruct::serialize_field(&mut self.inner, key, value)
    }
    fn end(self) -> SerResult {
        tagged(self.variant, &self.inner.object.into())
    }
}

/// The element serializer of a series: takes the `f64` as it is (anything else is an error, which
/// a `Vec<f64>` never gives).
struct NumberSer;

fn not_a_number<T>() -> Result<T, SerError> {
    Err(SerError("a series element that is not an f64".into()))
}

/// The scalar methods of [`NumberSer`] other than `serialize_f64`/`serialize_f32`: errors.
macro_rules! reject_scalars {
    ($($name:ident: $ty:ty),* $(,)?) => {
        $(fn $name(self, _: $ty) -> Result<f64, SerError> {
            not_a_number()
        })*
    };
}

impl ser::Serializer for NumberSer {
    type Ok = f64;
    type Error = SerError;
    type SerializeSeq = ser::Impossible<f64, SerError>;
    type SerializeTuple = ser::Impossible<f64, SerError>;
    type SerializeTupleStruct = ser::Impossible<f64, SerError>;
    type SerializeTupleVariant = ser::Impossible<f64, SerError>;
    type SerializeMap = ser::Impossible<f64, SerError>;
    type SerializeStruct = ser::Impossible<f64, SerError>;
    type SerializeStructVariant = ser::Impossible<f64, SerError>;

    fn serialize_f64(self, v: f64) -> Result<f64, SerError> {
        Ok(v)
    }
    fn serialize_f32(self, v: f32) -> Result<f64, SerError> {
        Ok(v.into())
    }
    reject_scalars!(serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32, serialize_i64: i64, serialize_u8: u8, serialize_u16: u16, serialize_u32: u32, serialize_u64: u64, serialize_char: char, serialize_str: &str, serialize_bytes: &[u8]);
    fn serialize_none(self) -> Result<f64, SerError> {
        not_a_number()
    }
    fn serialize_some<T: ?Sized + Serialize>(self, _: &T) -> Result<f64, SerError> {
        not_a_number()
    }
    fn serialize_unit(self) -> Result<f64, SerError> {
        not_a_number()
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<f64, SerError> {
        not_a_number()
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
    ) -> Result<f64, SerError> {
        not_a_number()
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: &T,
    ) -> Result<f64, SerError> {
        not_a_number()
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<f64, SerError> {
        not_a_number()
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, SerError> {
        not_a_number()
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, SerError> {
        not_a_number()
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, SerError> {
        not_a_number()
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, SerError> {
        not_a_number()
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, SerError> {
        not_a_number()
    }
    fn serialize_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStruct, SerError> {
        not_a_number()
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, SerError> {
        not_a_number()
    }
}
