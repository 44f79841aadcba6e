//! GPX 1.1 (and 1.0) tracks and routes.
//!
//! Reads `gpx/trk/trkseg/trkpt` (recorded fixes; every segment of every track, in file order)
//! or, when the file has no track points, `gpx/rte/rtept` (planned route points). Each point
//! needs the attributes `lat` and `lon` [deg, WGS84]; its child `ele` [m] is optional.
//! Waypoints (`wpt`), times and extensions are not used. Element names are matched without
//! their namespace, so files without the GPX namespace are read too.
//!
//! Errors: text that is not well-formed XML → `Format` with the parser's line and column (no
//! DTDs: entity expansion is refused); a root element other than `gpx` → `Format`; a point
//! without `lat`/`lon`, or with a coordinate or `ele` that is not a number → `InvalidTrack`
//! naming the point's index, element and line; no points → `Empty`.

use super::track::{Part, PartLimit, RawPoint, Source};
use super::{RouteWarning, WarningCode};
use crate::{Error, Result};

/// The parts of a GPX document, and whether they are track fixes or route points.
pub(crate) fn parts(text: &str, warnings: &mut Vec<RouteWarning>) -> Result<(Source, Vec<Part>)> {
    let text = text.trim_start_matches('\u{feff}');
    if text.trim().is_empty() {
        return Err(Error::Empty { what: "GPX".into() });
    }
    let doc = roxmltree::Document::parse(text).map_err(|e| Error::Format {
        what: "GPX".into(),
        message: format!("XML: {e}"),
    })?;
    let root = doc.root_element();
    if root.tag_name().name() != "gpx" {
        return Err(Error::Format {
            what: "GPX".into(),
            message: format!(
                "the root element is <{}> (line {}), not <gpx>",
                root.tag_name().name(),
                doc.text_pos_at(root.range().start).row
            ),
        });
    }
    let mut index = 0usize;
    let mut tracks = Vec::new();
    for (ti, trk) in children(root, "trk").enumerate() {
        for (si, seg) in children(trk, "trkseg").enumerate() {
            let label = format!("trkseg {si} of trk {ti}");
            let points = children(seg, "trkpt")
                .map(|p| point(&doc, p, "trkpt", &mut index))
                .collect::<Result<Vec<_>>>()?;
            tracks.push(part(label, points));
        }
    }
    let mut routes = Vec::new();
    let mut route_index = index;
    for (ri, rte) in children(root, "rte").enumerate() {
        let points = children(rte, "rtept")
            .map(|p| point(&doc, p, "rtept", &mut route_index))
            .collect::<Result<Vec<_>>>()?;
        routes.push(part(format!("rte {ri}"), points));
    }
    let has = |v: &[Part]| v.iter().any(|p| !p.points.is_empty());
    if has(&tracks) {
        if has(&routes) {
            warnings.push(RouteWarning {
                code: WarningCode::PartsIgnored,
                index: None,
                message: format!(
                    "the file's {} route(s) (rte) ignored: its track (trk) is used",
                    routes.len()
                ),
            });
        }
        return Ok((Source::GpxTrack, tracks));
    }
    if has(&routes) {
        return Ok((Source::GpxRoute, routes));
    }
    Err(Error::Empty {
        what: "GPX (no trk/trkseg/trkpt or rte/rtept points)".into(),
    })
}

/// The child elements of `n` named `name` (namespace ignored).
fn children<'a, 'input: 'a>(
    n: roxmltree::Node<'a, 'input>,
    name: &'static str,
) -> impl Iterator<Item = roxmltree::Node<'a, 'input>> {
    n.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == name)
}

fn part(label: String, points: Vec<RawPoint>) -> Part {
    Part {
        label,
        points,
        limit: PartLimit::Missing,
        limit_backward: None,
        reversible: false,
    }
}

fn point(
    doc: &roxmltree::Document<'_>,
    p: roxmltree::Node<'_, '_>,
    element: &str,
    index: &mut usize,
) -> Result<RawPoint> {
    let i = *index;
    *index += 1;
    let location = format!(
        "<{element}> at line {}",
        doc.text_pos_at(p.range().start).row
    );
    let bad = |message: String| Error::InvalidTrack {
        index: i,
        location: location.clone(),
        message,
    };
    let coord = |name: &str| -> Result<f64> {
        let v = p
            .attribute(name)
            .ok_or_else(|| bad(format!("has no `{name}` attribute")))?;
        v.trim()
            .parse::<f64>()
            .map_err(|_| bad(format!("`{name}` = \"{v}\" is not a number")))
    };
    let (lat, lon) = (coord("lat")?, coord("lon")?);
    let ele = match p
        .children()
        .find(|c| c.is_element() && c.tag_name().name() == "ele")
    {
        None => None,
        Some(e) => {
            let t = e.text().unwrap_or("").trim();
            if t.is_empty() {
                None
            } else {
                Some(
                    t.parse::<f64>()
                        .map_err(|_| bad(format!("<ele> \"{t}\" is not a number")))?,
                )
            }
        }
    };
    Ok(RawPoint {
        lat,
        lon,
        ele,
        index: i,
        location,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_routes_and_namespaces() {
        let gpx = r#"<?xml version="1.0"?>
<gpx xmlns="http://www.topografix.com/GPX/1/1" version="1.1" creator="t">
  <trk><trkseg>
    <trkpt lat="48.0" lon="11.0"><ele>500</ele></trkpt>
    <trkpt lat="48.001" lon="11.0"/>
  </trkseg><trkseg>
    <trkpt lat="48.002" lon="11.0"><ele> 502.5 </ele></trkpt>
  </trkseg></trk>
  <rte><rtept lat="1" lon="2"/></rte>
</gpx>"#;
        let mut w = Vec::new();
        let (src, parts) = parts(gpx, &mut w).unwrap();
        assert_eq!(src, Source::GpxTrack);
        assert_eq!(parts.len(), 2);
        assert_eq!(parts[0].points[1].ele, None);
        assert_eq!(parts[1].points[0].ele, Some(502.5));
        assert_eq!(parts[1].points[0].index, 2);
        assert!(parts[1].points[0].location.contains("line 7"));
        assert_eq!(w[0].code, WarningCode::PartsIgnored);
    }

    #[test]
    fn bad_points_name_their_line() {
        let gpx = "<gpx>\n<rte>\n<rtept lat=\"1\" lon=\"x\"/></rte></gpx>";
        let e = parts(gpx, &mut Vec::new()).unwrap_err();
        assert!(
            matches!(&e, Error::InvalidTrack { index: 0, location, .. } if location.contains("line 3")),
            "{e}"
        );
        let e = parts("<gpx><trk>", &mut Vec::new()).unwrap_err();
        assert_eq!(e.code(), "FORMAT", "{e}");
        let e = parts("<kml/>", &mut Vec::new()).unwrap_err();
        assert_eq!(e.code(), "FORMAT", "{e}");
        let e = parts("<gpx/>", &mut Vec::new()).unwrap_err();
        assert_eq!(e.code(), "EMPTY", "{e}");
    }
}
