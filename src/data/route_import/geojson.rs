//! GeoJSON (RFC 7946) lines, as map exports give them.
//!
//! Accepted: a `FeatureCollection`, a `Feature`, a bare `LineString` / `MultiLineString`, or a
//! `GeometryCollection`; every `LineString` and every line of a `MultiLineString` is one part,
//! in file order. Positions are `[longitude, latitude]` or `[longitude, latitude, elevation]`
//! [deg, deg, m]. Other geometries (points of stops, polygons) are ignored with a warning.
//!
//! Properties read (directly in `properties`, or in `properties.tags` as older Overpass
//! exports nest them): `maxspeed` in the OpenStreetMap syntax ([`super::maxspeed`]),
//! `maxspeed:forward` (wins in the line's direction) and `maxspeed:backward` (used when the line
//! is reversed to join its neighbours); elevation where a position has no third coordinate from
//! `ele` (or `elevation`): a number for the whole line, or an array with one value per position.
//!
//! Errors: not JSON → `Format` with line and column; not GeoJSON lines → `Format` naming the
//! feature; a position that is not 2 or 3 numbers → `InvalidTrack` naming the feature and
//! coordinate.

use super::maxspeed::maxspeed_from_json;
use super::track::{Part, PartLimit, RawPoint, Source};
use super::{RouteWarning, WarningCode};
use crate::{Error, Result};
use serde_json::{Map, Value};

const TYPES: [&str; 9] = [
    "FeatureCollection",
    "Feature",
    "LineString",
    "MultiLineString",
    "GeometryCollection",
    "Point",
    "MultiPoint",
    "Polygon",
    "MultiPolygon",
];

/// Whether a top-level `type` is a GeoJSON one.
pub(crate) fn is_geojson_type(t: &str) -> bool {
    TYPES.contains(&t)
}

/// A feature's label, geometry and properties.
type Feature = (String, Value, Option<Map<String, Value>>);

fn fmt_err(message: String) -> Error {
    Error::Format {
        what: "GeoJSON".into(),
        message,
    }
}

/// The line parts of a GeoJSON document.
pub(crate) fn parts(text: &str, warnings: &mut Vec<RouteWarning>) -> Result<(Source, Vec<Part>)> {
    let text = text.trim_start_matches('\u{feff}');
    if text.trim().is_empty() {
        return Err(Error::Empty {
            what: "GeoJSON".into(),
        });
    }
    let v: Value = serde_json::from_str(text).map_err(|e| fmt_err(format!("JSON: {e}")))?;
    let ty = v.get("type").and_then(Value::as_str).unwrap_or("");
    let features: Vec<Feature> = match ty {
        "FeatureCollection" => v
            .get("features")
            .and_then(Value::as_array)
            .ok_or_else(|| fmt_err("a FeatureCollection needs a `features` array".into()))?
            .iter()
            .enumerate()
            .map(|(i, f)| feature(i, f))
            .collect::<Result<_>>()?,
        "Feature" => vec![feature(0, &v)?],
        _ if is_geojson_type(ty) => vec![("the geometry".into(), v.clone(), None)],
        _ => {
            return Err(fmt_err(format!(
                "`type` is {:?}; GeoJSON needs one of {}",
                v.get("type").unwrap_or(&Value::Null),
                TYPES.join(", ")
            )))
        }
    };
    let mut out = Vec::new();
    let mut ignored: Vec<String> = Vec::new();
    let mut index = 0usize;
    for (label, geom, props) in &features {
        lines(
            label,
            geom,
            props.as_ref(),
            &mut out,
            &mut ignored,
            &mut index,
        )?;
    }
    if !ignored.is_empty() {
        let mut shown = ignored
            .iter()
            .take(5)
            .cloned()
            .collect::<Vec<_>>()
            .join(", ");
        if ignored.len() > 5 {
            shown.push_str(&format!(", … and {} more", ignored.len() - 5));
        }
        warnings.push(RouteWarning {
            code: WarningCode::PartsIgnored,
            index: None,
            message: format!(
                "{} geometr{} that are not lines ignored: {shown}",
                ignored.len(),
                if ignored.len() == 1 { "y" } else { "ies" }
            ),
        });
    }
    if out.is_empty() {
        return Err(fmt_err(
            "no LineString or MultiLineString with coordinates in the document".into(),
        ));
    }
    Ok((Source::GeoJson, out))
}

fn feature(i: usize, f: &Value) -> Result<Feature> {
    let label = format!("feature {i}");
    if f.get("type").and_then(Value::as_str) != Some("Feature") {
        return Err(fmt_err(format!(
            "{label} is not an object with \"type\": \"Feature\""
        )));
    }
    let props = match f.get("properties") {
        Some(Value::Object(m)) => Some(m.clone()),
        _ => None,
    };
    Ok((
        label,
        f.get("geometry").cloned().unwrap_or(Value::Null),
        props,
    ))
}

fn lines(
    label: &str,
    geom: &Value,
    props: Option<&Map<String, Value>>,
    out: &mut Vec<Part>,
    ignored: &mut Vec<String>,
    index: &mut usize,
) -> Result<()> {
    if geom.is_null() {
        ignored.push(format!("{label} (no geometry)"));
        return Ok(());
    }
    let ty = geom.get("type").and_then(Value::as_str).unwrap_or("");
    let coords = geom.get("coordinates");
    match ty {
        "LineString" => {
            let c = coords
                .and_then(Value::as_array)
                .ok_or_else(|| fmt_err(format!("{label}: a LineString needs `coordinates`")))?;
            out.push(line(label.to_string(), c, props, index)?);
        }
        "MultiLineString" => {
            let c = coords.and_then(Value::as_array).ok_or_else(|| {
                fmt_err(format!("{label}: a MultiLineString needs `coordinates`"))
            })?;
            for (li, l) in c.iter().enumerate() {
                let l = l.as_array().ok_or_else(|| {
                    fmt_err(format!(
                        "{label}, line {li}: expected an array of positions"
                    ))
                })?;
                out.push(line(format!("{label} line {li}"), l, props, index)?);
            }
        }
        "GeometryCollection" => {
            let g = geom
                .get("geometries")
                .and_then(Value::as_array)
                .ok_or_else(|| {
                    fmt_err(format!("{label}: a GeometryCollection needs `geometries`"))
                })?;
            for (gi, sub) in g.iter().enumerate() {
                lines(
                    &format!("{label} geometry {gi}"),
                    sub,
                    props,
                    out,
                    ignored,
                    index,
                )?;
            }
        }
        other => ignored.push(format!("{label} ({other})")),
    }
    Ok(())
}

fn prop<'a>(props: Option<&'a Map<String, Value>>, key: &str) -> Option<&'a Value> {
    let p = props?;
    p.get(key)
        .or_else(|| p.get("tags").and_then(|t| t.get(key)))
        .filter(|v| !v.is_null())
}

fn limit(props: Option<&Map<String, Value>>, key: &str) -> Option<PartLimit> {
    prop(props, key).map(|v| {
        let text = match v {
            Value::String(s) => s.clone(),
            other => other.to_string(),
        };
        PartLimit::Tag(maxspeed_from_json(v), text)
    })
}

fn line(
    label: String,
    coords: &[Value],
    props: Option<&Map<String, Value>>,
    index: &mut usize,
) -> Result<Part> {
    let ele_prop = prop(props, "ele").or_else(|| prop(props, "elevation"));
    let mut points = Vec::with_capacity(coords.len());
    for (ci, c) in coords.iter().enumerate() {
        let i = *index;
        *index += 1;
        let location = format!("coordinate {ci} of {label}");
        let bad = |message: String| Error::InvalidTrack {
            index: i,
            location: location.clone(),
            message,
        };
        let pos = c
            .as_array()
            .filter(|a| (2..=4).contains(&a.len()))
            .ok_or_else(|| {
                bad(format!(
                    "a position is [lon, lat] or [lon, lat, elevation], got {c}"
                ))
            })?;
        let num = |k: usize, what: &str| -> Result<f64> {
            pos[k]
                .as_f64()
                .ok_or_else(|| bad(format!("{what} {} is not a number", pos[k])))
        };
        let (lon, lat) = (num(0, "longitude")?, num(1, "latitude")?);
        let ele = match pos.get(2) {
            Some(Value::Null) | None => match ele_prop {
                Some(Value::Number(n)) => n.as_f64(),
                Some(Value::Array(a)) => a.get(ci).and_then(Value::as_f64),
                Some(Value::String(s)) => s.trim().parse().ok(),
                _ => None,
            },
            Some(_) => Some(num(2, "elevation")?),
        };
        points.push(RawPoint {
            lat,
            lon,
            ele,
            index: i,
            location,
        });
    }
    Ok(Part {
        label,
        points,
        limit: limit(props, "maxspeed:forward")
            .or_else(|| limit(props, "maxspeed"))
            .unwrap_or(PartLimit::Missing),
        limit_backward: limit(props, "maxspeed:backward"),
        reversible: true,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::route_import::maxspeed::MaxSpeed;

    #[test]
    fn features_lines_tags_and_elevation() {
        let doc = r#"{"type":"FeatureCollection","features":[
          {"type":"Feature","properties":{"maxspeed":"30 mph","ele":[1,2]},
           "geometry":{"type":"LineString","coordinates":[[11,48],[11,48.001]]}},
          {"type":"Feature","properties":{"tags":{"maxspeed":"none"}},
           "geometry":{"type":"MultiLineString","coordinates":[[[11,48.001,5],[11,48.002,6]],[[11,48.002],[11,48.003]]]}},
          {"type":"Feature","properties":{},"geometry":{"type":"Point","coordinates":[11,48]}}
        ]}"#;
        let mut w = Vec::new();
        let (_, p) = parts(doc, &mut w).unwrap();
        assert_eq!(p.len(), 3);
        assert_eq!(p[0].points[1].ele, Some(2.0));
        assert_eq!(
            p[0].limit,
            PartLimit::Tag(MaxSpeed::Limit(30.0 * 0.44704), "30 mph".into())
        );
        assert_eq!(
            p[1].limit,
            PartLimit::Tag(MaxSpeed::Unlimited, "none".into())
        );
        assert_eq!(p[1].points[0].ele, Some(5.0));
        assert_eq!(p[2].points[0].ele, None);
        assert_eq!(p[2].points[1].index, 5);
        assert_eq!(w[0].code, WarningCode::PartsIgnored);
    }

    #[test]
    fn bad_documents_are_typed_errors() {
        for (doc, code) in [
            (r#"{"type":"FeatureCollection"}"#, "FORMAT"),
            (r#"{"type":"Point","coordinates":[1,2]}"#, "FORMAT"),
            (
                r#"{"type":"LineString","coordinates":[[1,2],[3]]}"#,
                "INVALID_TRACK",
            ),
            (
                r#"{"type":"LineString","coordinates":[[1,2],["a",1]]}"#,
                "INVALID_TRACK",
            ),
            (
                r#"{"type":"LineString","coordinates":[[1,2],[3,4]"#,
                "FORMAT",
            ),
        ] {
            let e = parts(doc, &mut Vec::new()).unwrap_err();
            assert_eq!(e.code(), code, "{doc}: {e}");
        }
    }
}
