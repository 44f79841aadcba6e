//! Route import (issue 21, part 1): GPX and GeoJSON on real and synthetic tracks.
//!
//! References: distances against Karney's geodesics (`geographiclib-rs`), lengths against the
//! logs' speed-integrated distance, grades against a known elevation profile under a 1 m
//! jitter, limits against the OpenStreetMap `maxspeed` forms of
//! `tests/fixtures/route_maxspeed.geojson` (synthetic, OSM-like; its `note` says what it holds).
//! The GPS of the real logs is `data/logs/*_gps.csv` (`scripts/prepare_gps.py`); the tests write
//! it out as GPX and read it back.

use ecodrive::data::route_import::{geodesy, smoothing};
use ecodrive::data::{
    ImportedRoute, LimitSign, Route, RouteFormat, RouteOptions, SpeedUnit, WarningCode,
};
use ecodrive::Error;
use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};

fn read(path: &str) -> String {
    std::fs::read_to_string(format!("{}/{path}", env!("CARGO_MANIFEST_DIR")))
        .unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Columns of a CSV file by name.
fn csv_columns(text: &str, names: &[&str]) -> Vec<Vec<f64>> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let idx: Vec<usize> = names
        .iter()
        .map(|n| header.iter().position(|h| h == n).unwrap())
        .collect();
    let mut out = vec![Vec::new(); names.len()];
    for l in lines.filter(|l| !l.trim().is_empty()) {
        let cells: Vec<&str> = l.split(',').collect();
        for (o, &i) in out.iter_mut().zip(&idx) {
            o.push(cells[i].trim().parse().unwrap());
        }
    }
    out
}

/// A GPX 1.1 document with one track; `segments` splits the points into trksegs at these indices.
fn gpx(points: &[(f64, f64, Option<f64>)], breaks: &[usize]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<gpx version=\"1.1\" creator=\"ecodrive tests\" xmlns=\"http://www.topografix.com/GPX/1/1\">\n<trk><name>t</name>\n<trkseg>\n",
    );
    for (i, &(lat, lon, ele)) in points.iter().enumerate() {
        if breaks.contains(&i) {
            s.push_str("</trkseg>\n<trkseg>\n");
        }
        match ele {
            Some(e) => s.push_str(&format!(
                "<trkpt lat=\"{lat}\" lon=\"{lon}\"><ele>{e}</ele></trkpt>\n"
            )),
            None => s.push_str(&format!("<trkpt lat=\"{lat}\" lon=\"{lon}\"/>\n")),
        }
    }
    s.push_str("</trkseg>\n</trk>\n</gpx>\n");
    s
}

fn import(text: &str) -> ImportedRoute {
    Route::import(text, &RouteOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn has(r: &ImportedRoute, code: WarningCode) -> bool {
    r.warnings.iter().any(|w| w.code == code)
}

/// Trapezoid ∫ v dt [m].
fn integral(t: &[f64], v: &[f64]) -> f64 {
    (1..t.len())
        .map(|k| 0.5 * (v[k] + v[k - 1]) * (t[k] - t[k - 1]))
        .sum()
}

/// Σ of geographiclib's geodesic distances along the points [m].
fn geodesic_length(p: &[(f64, f64, Option<f64>)]) -> f64 {
    let g = Geodesic::wgs84();
    p.windows(2)
        .map(|w| {
            let s: f64 = g.inverse(w[0].0, w[0].1, w[1].0, w[1].1);
            s
        })
        .sum()
}

#[test]
fn leg_distance_against_karney_geodesics() {
    let g = Geodesic::wgs84();
    let mut worst = (0.0f64, 0.0f64);
    let mut seed = 12345u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..20_000 {
        let lat = -75.0 + 150.0 * next();
        let lon = -180.0 + 360.0 * next();
        let azi = 360.0 * next();
        let s12 = 10f64.powf(4.0 * next()); // 1 m … 10 km
        let (lat2, lon2): (f64, f64) = g.direct(lat, lon, azi, s12);
        let d = geodesy::distance(lat, lon, lat2, lon2);
        let rel = (d - s12).abs() / s12;
        worst = (worst.0.max(rel), worst.1.max((d - s12).abs()));
    }
    println!(
        "leg distance vs geographiclib: worst relative error {:.2e}, worst absolute {:.2e} m (1 m … 10 km, |lat| ≤ 75°)",
        worst.0, worst.1
    );
    assert!(worst.0 < 2e-6, "{worst:?}");
    assert!(worst.1 < 0.02, "{worst:?}");
}

/// The GPS fixes of a shipped log as (lat, lon, ele).
fn fixes(path: &str, cols: [&str; 3]) -> Vec<(f64, f64, Option<f64>)> {
    let c = csv_columns(&read(path), &cols);
    (0..c[0].len())
        .map(|i| (c[0][i], c[1][i], Some(c[2][i])))
        .collect()
}

/// Steady-speed ratio of GPS distance to speed-integrated distance: 30-fix windows with all
/// speeds > 8 m/s, GPS distance by geographiclib (the speed signal's scale error, measured
/// where GPS position noise is negligible against the distance travelled).
fn steady_ratio(gps: &str, cols: [&str; 4], log: &str, speed_col: &str) -> f64 {
    let f = csv_columns(&read(gps), &cols);
    let l = csv_columns(&read(log), &["t_s", speed_col]);
    let (t, v): (Vec<f64>, Vec<f64>) = (l[0].clone(), l[1].iter().map(|k| k / 3.6).collect());
    let mut cum = vec![0.0];
    for k in 1..t.len() {
        cum.push(cum[k - 1] + 0.5 * (v[k] + v[k - 1]) * (t[k] - t[k - 1]));
    }
    let at = |x: &[f64], tq: f64| {
        let i = t.partition_point(|&ti| ti <= tq).clamp(1, t.len() - 1);
        let w = (tq - t[i - 1]) / (t[i] - t[i - 1]);
        x[i - 1] + w.clamp(0.0, 1.0) * (x[i] - x[i - 1])
    };
    let g = Geodesic::wgs84();
    let (mut num, mut den) = (0.0, 0.0);
    let n = f[0].len();
    let mut j = 0;
    while j + 30 < n {
        let (t0, t1) = (f[0][j], f[0][j + 30]);
        let (i0, i1) = (
            t.partition_point(|&ti| ti < t0),
            t.partition_point(|&ti| ti <= t1),
        );
        if i1 > i0 && v[i0..i1].iter().all(|&s| s > 8.0) {
            for k in j..j + 30 {
                let d: f64 = g.inverse(f[1][k], f[2][k], f[1][k + 1], f[2][k + 1]);
                num += d;
            }
            den += at(&cum, t1) - at(&cum, t0);
        }
        j += 30;
    }
    num / den
}

struct RealCase {
    name: &'static str,
    gps: &'static str,
    cols: [&'static str; 4],
    log: &'static str,
    speed: &'static str,
}

const REAL: [RealCase; 3] = [
    RealCase {
        name: "BEV urban trip 001",
        gps: "data/logs/bev_motives_road_001_urban_gps.csv",
        cols: ["t_s", "lat_deg", "lon_deg", "elevation_m"],
        log: "data/logs/bev_motives_road_001_urban_2hz.csv",
        speed: "speed_kmh",
    },
    RealCase {
        name: "BEV expressway trip 027",
        gps: "data/logs/bev_motives_road_027_expressway_gps.csv",
        cols: ["t_s", "lat_deg", "lon_deg", "elevation_m"],
        log: "data/logs/bev_motives_road_027_expressway_2hz.csv",
        speed: "speed_kmh",
    },
    RealCase {
        name: "Isuzu truck",
        gps: "data/logs/truck_isuzu_class4_road_gps.csv",
        cols: ["t_s", "gps_lat_deg", "gps_lon_deg", "gps_alt_m"],
        log: "data/logs/truck_isuzu_class4_road_5hz.csv",
        speed: "gps_speed_kmh",
    },
];

/// The real logs' GPS written as GPX: the imported length against the speed-integrated
/// distance, raw and with the speed signal's steady-speed scale removed; the grade range and
/// the elevation change.
#[test]
fn real_tracks_as_gpx_length_and_grade() {
    for c in &REAL {
        let p = fixes(c.gps, [c.cols[1], c.cols[2], c.cols[3]]);
        let r = import(&gpx(&p, &[]));
        let l = csv_columns(&read(c.log), &["t_s", c.speed]);
        let v: Vec<f64> = l[1].iter().map(|k| k / 3.6).collect();
        let s_int = integral(&l[0], &v);
        let k = steady_ratio(c.gps, c.cols, c.log, c.speed);
        let len = r.route.length();
        let raw = geodesic_length(&p);
        let t = r.track.as_ref().unwrap();
        let z = r.elevation.as_ref().unwrap();
        let climb: f64 = r
            .route
            .x
            .windows(2)
            .zip(r.route.slope.windows(2))
            .map(|(x, a)| 0.5 * (libm::tan(a[0]) + libm::tan(a[1])) * (x[1] - x[0]))
            .sum();
        let dz = z[z.len() - 1] - z[0];
        println!(
            "{}: {} fixes → {} used, {} nodes; length {len:.0} m, raw polyline {raw:.0} m, ∫v dt {s_int:.0} m: ratio {:.4}, steady-speed ratio {k:.4}, corrected {:.4}; grade {:.2} … {:.2} %, σ_g {:.2} %/m; Δz {dz:.1} m, ∫tan α dx {climb:.1} m; warnings {:?}",
            c.name,
            t.points,
            t.points_used,
            r.route.x.len(),
            len / s_int,
            len / (k * s_int),
            t.grade_min_percent,
            t.grade_max_percent,
            t.grade_noise_percent_per_metre,
            r.warnings.iter().map(|w| w.code).collect::<Vec<_>>()
        );
        // The importer only removes jitter: within 2 % below the raw polyline, never above it.
        assert!(len <= raw * 1.000_001 && len > 0.98 * raw, "{len} vs {raw}");
        // Within 1 % of the speed-integrated distance once the speed signal's scale error
        // (measured at steady speed, where GPS noise does not matter) is taken out ...
        assert!(
            (len / (k * s_int) - 1.0).abs() < 0.01,
            "{}",
            len / (k * s_int)
        );
        // ... and within 2.5 % of it as logged (the BEV's speed reads 1.6 % low).
        assert!((len / s_int - 1.0).abs() < 0.025, "{}", len / s_int);
        // Main roads around Changchun and Denver: no grade beyond ±8 %.
        assert!(t.grade_min_percent > -8.0 && t.grade_max_percent < 8.0);
        // The smoothed grade integrates to the elevation change, up to the ends' half windows.
        let end_effect = 0.5 * t.elevation_window * 0.08;
        assert!((climb - dz).abs() < 2.0 + end_effect, "{climb} vs {dz}");
        assert_eq!(r.lat.as_ref().unwrap().len(), r.route.x.len());
        assert!(r.route.x.windows(2).all(|w| w[1] - w[0] <= 10.0 + 1e-9));
    }
}

/// Truck GPS specifically: within 1 % of the GPS-speed distance as logged.
#[test]
fn truck_gpx_length_within_one_percent_of_its_speed_integral() {
    let c = &REAL[2];
    let r = import(&gpx(&fixes(c.gps, [c.cols[1], c.cols[2], c.cols[3]]), &[]));
    let l = csv_columns(&read(c.log), &["t_s", "gps_speed_kmh"]);
    let v: Vec<f64> = l[1].iter().map(|k| k / 3.6).collect();
    let ratio = r.route.length() / integral(&l[0], &v);
    assert!((ratio - 1.0).abs() < 0.01, "{ratio}");
    assert!(has(&r, WarningCode::DuplicatesMerged) && has(&r, WarningCode::LimitDefaulted));
}

/// A straight track built with geographiclib's direct problem at the truck's recorded speeds
/// (1 Hz fixes), elevation z(s) = 15 sin(2πs/2 km) m plus a uniform ±1 m jitter per fix: the
/// grade is the window's stated share of the true one, within 5 σ of the stated noise.
#[test]
fn grade_within_the_smoothings_stated_error_under_a_one_metre_jitter() {
    let l = csv_columns(
        &read("data/logs/truck_isuzu_class4_road_5hz.csv"),
        &["t_s", "gps_speed_kmh"],
    );
    let g = Geodesic::wgs84();
    let (lambda, amp) = (2000.0, 15.0);
    let kw = 2.0 * std::f64::consts::PI / lambda;
    let mut seed = 7u64;
    let mut jitter = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        2.0 * ((seed >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    };
    let (mut s, mut pts, mut pts_flat) = (0.0, Vec::new(), Vec::new());
    for k in (0..l[0].len()).step_by(5) {
        if k > 0 {
            s += l[1][k] / 3.6 * (l[0][k] - l[0][k - 5]);
        }
        let (lat, lon): (f64, f64) = g.direct(39.767, -104.989, 60.0, s);
        let j = jitter();
        pts.push((lat, lon, Some(1580.0 + amp * libm::sin(kw * s) + j)));
        pts_flat.push((lat, lon, Some(1580.0 + j)));
    }
    let r = import(&gpx(&pts, &[]));
    let t = r.track.clone().unwrap();
    let sigma_z = 1.0 / 3f64.sqrt(); // uniform ±1 m
    let sigma_g = t.grade_noise_percent_per_metre * sigma_z;
    let gain = smoothing::window_gain(t.elevation_window, lambda);
    let half = 0.5 * t.elevation_window;
    let mut worst = 0.0f64;
    for (&x, &a) in r.route.x.iter().zip(&r.route.slope) {
        if x < half || x > r.route.length() - half {
            continue;
        }
        let want = 100.0 * amp * kw * libm::cos(kw * x) * gain;
        worst = worst.max((100.0 * libm::tan(a) - want).abs());
    }
    println!(
        "sine grade ±{:.2} %, window share {gain:.4}: worst error {worst:.3} % (σ_g = {sigma_g:.3} %)",
        100.0 * amp * kw
    );
    assert!(worst < 5.0 * sigma_g + 0.05, "{worst} vs σ_g {sigma_g}");
    // Jitter alone: the smoothed grade stays within 5 σ_g (< 1 %), where the unsmoothed one
    // (central differences between 10 m nodes) shows the ±10 % that a 1 m jitter makes.
    let flat = import(&gpx(&pts_flat, &[]));
    let ft = flat.track.unwrap();
    assert!(
        ft.grade_max_percent < 5.0 * sigma_g && ft.grade_min_percent > -5.0 * sigma_g,
        "{ft:?}"
    );
    let raw = Route::import(
        &gpx(&pts_flat, &[]),
        &RouteOptions {
            elevation_window: 0.0,
            ..Default::default()
        },
    )
    .unwrap();
    let rt = raw.track.unwrap();
    println!(
        "1 m jitter: grade {:.2} … {:.2} % smoothed, {:.1} … {:.1} % without smoothing",
        ft.grade_min_percent, ft.grade_max_percent, rt.grade_min_percent, rt.grade_max_percent
    );
    assert!(rt.grade_max_percent - rt.grade_min_percent > 10.0, "{rt:?}");
}

/// Expected per way of the fixture: the limit [m/s] and whether it was defaulted.
const FIXTURE_LIMITS: [f64; 9] = [
    50.0 / 3.6,
    30.0 * 0.44704,
    130.0 / 3.6,
    50.0 / 3.6,
    50.0 / 3.6,
    30.0 / 3.6,
    50.0 / 3.6,
    80.0 / 3.6,
    20.0 / 3.6,
];

#[test]
fn geojson_fixture_every_maxspeed_form() {
    let text = read("tests/fixtures/route_maxspeed.geojson");
    let r = import(&text);
    assert_eq!(r.format, RouteFormat::Geojson);
    // Way boundaries by geographiclib along the ways' nodes in driving order.
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let g = Geodesic::wgs84();
    let mut bounds = vec![0.0];
    let mut last: Option<(f64, f64)> = None;
    for f in doc["features"].as_array().unwrap() {
        if f["geometry"]["type"] != "LineString" {
            continue;
        }
        let mut c: Vec<(f64, f64)> = f["geometry"]["coordinates"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| (p[1].as_f64().unwrap(), p[0].as_f64().unwrap()))
            .collect();
        if last.is_some_and(|l| l != c[0]) {
            c.reverse();
        }
        let len: f64 = c
            .windows(2)
            .map(|w| {
                let s: f64 = g.inverse(w[0].0, w[0].1, w[1].0, w[1].1);
                s
            })
            .sum();
        bounds.push(bounds.last().unwrap() + len);
        last = c.last().copied();
    }
    assert!(
        (r.route.length() - bounds[9]).abs() < 1e-3,
        "{} vs {}",
        r.route.length(),
        bounds[9]
    );
    for (w, &want) in FIXTURE_LIMITS.iter().enumerate() {
        let mid = 0.5 * (bounds[w] + bounds[w + 1]);
        assert!((r.route.limit_at(mid) - want).abs() < 1e-9, "way {w}");
        // Changes fall on nodes: the limit in force from just after the boundary is the next way's.
        if w > 0 && FIXTURE_LIMITS[w - 1] != want {
            assert!(
                r.route.x.iter().any(|&x| (x - bounds[w]).abs() < 1e-6),
                "no node at way {w}'s start"
            );
        }
    }
    // 1 m per 50 m everywhere (elevation from third coordinates and the `ele` property).
    for &a in &r.route.slope {
        assert!((libm::tan(a) - 0.02).abs() < 5e-4, "{}", libm::tan(a));
    }
    let msg = |code| {
        r.warnings
            .iter()
            .filter(|w| w.code == code)
            .map(|w| w.message.clone())
            .collect::<Vec<_>>()
            .join(" | ")
    };
    let defaulted = msg(WarningCode::LimitDefaulted);
    for needle in [
        "feature 5",
        "\"signals\"",
        "\"DE:urban\"",
        "none",
        "feature 3",
    ] {
        assert!(defaulted.contains(needle), "{needle} not in {defaulted}");
    }
    assert!(msg(WarningCode::PartsReversed).contains("feature 3"));
    assert!(msg(WarningCode::PartsIgnored).contains("Point"));
    assert!(!has(&r, WarningCode::ElevationMissing) && !has(&r, WarningCode::ElevationFilled));
    // constantSpeedLimit fills the gaps instead of 50 km/h, unlimitedSpeed sets `none`.
    let o = RouteOptions {
        constant_speed_limit: Some(10.0),
        unlimited_speed: 30.0,
        ..Default::default()
    };
    let r2 = Route::import(&text, &o).unwrap();
    assert_eq!(r2.route.limit_at(0.5 * (bounds[4] + bounds[5])), 10.0);
    assert_eq!(r2.route.limit_at(0.5 * (bounds[2] + bounds[3])), 30.0);
}

#[test]
fn speed_limit_table_laid_over_a_track_by_distance() {
    let text = read("tests/fixtures/route_maxspeed.geojson");
    let o = RouteOptions {
        speed_limits: vec![
            LimitSign {
                x: 0.0,
                limit: 40.0,
            },
            LimitSign {
                x: 333.3,
                limit: 60.0,
            },
            LimitSign {
                x: 1e6,
                limit: 10.0,
            },
        ],
        speed_unit: Some(SpeedUnit::KilometresPerHour),
        ..Default::default()
    };
    let r = Route::import(&text, &o).unwrap();
    assert_eq!(r.route.limit_at(100.0), 40.0 / 3.6);
    assert_eq!(r.route.limit_at(333.3), 60.0 / 3.6);
    assert_eq!(r.route.limit_at(r.route.length()), 60.0 / 3.6);
    let i = r
        .route
        .x
        .iter()
        .position(|&x| x == 333.3)
        .expect("a node at the sign");
    assert_eq!(r.lat.as_ref().unwrap().len(), r.route.x.len());
    assert_eq!(r.elevation.as_ref().unwrap().len(), r.route.x.len());
    let z = r.elevation.as_ref().unwrap();
    assert!(z[i - 1] < z[i] && z[i] < z[i + 1]);
    assert!(has(&r, WarningCode::LimitsOutsideRoute));
    // The table covers the route from 0: the file's limits are replaced, nothing is "defaulted".
    assert!(!has(&r, WarningCode::LimitDefaulted));
    // On a CSV table: the same rule, the table's nodes kept.
    let csv = "x,speed_limit_kmh,slope\n0,50,0\n400,80,0.01\n1000,60,0\n";
    let o = RouteOptions {
        speed_limits: vec![LimitSign {
            x: 500.0,
            limit: 5.0,
        }],
        ..Default::default()
    };
    let r = Route::import(csv, &o).unwrap();
    assert_eq!(r.route.x, vec![0.0, 400.0, 500.0, 1000.0]);
    assert_eq!(r.route.speed_limit[..2], [50.0 / 3.6, 80.0 / 3.6]);
    assert_eq!(r.route.speed_limit[2..], [5.0, 5.0]);
    assert!((r.route.slope[2] - 0.01 * 5.0 / 6.0).abs() < 1e-15);
    assert_eq!(Route::parse(csv, &o).unwrap(), r.route);
    // Bad signs name their index.
    for bad in [
        vec![
            LimitSign {
                x: 10.0,
                limit: 5.0,
            },
            LimitSign { x: 5.0, limit: 5.0 },
        ],
        vec![LimitSign {
            x: 0.0,
            limit: -5.0,
        }],
        vec![LimitSign {
            x: f64::NAN,
            limit: 5.0,
        }],
    ] {
        let o = RouteOptions {
            speed_limits: bad,
            ..Default::default()
        };
        let e = Route::import(csv, &o).unwrap_err();
        assert!(
            matches!(&e, Error::InvalidOption { field, .. } if field.starts_with("speedLimits[")),
            "{e}"
        );
    }
}

#[test]
fn csv_and_json_tables_are_unchanged() {
    let csv = "x,speed_limit_kmh,slope\n0,50,0\n400,80,0.01\n1000,60,0\n";
    let r = import(csv);
    assert_eq!(
        r.route,
        Route::parse(csv, &RouteOptions::default()).unwrap()
    );
    assert_eq!((r.format, r.lat, r.track), (RouteFormat::Csv, None, None));
    assert!(r.warnings.is_empty());
    let json = r#"{"segments":[{"from":0,"to":100,"limitKmh":50}]}"#;
    let r = import(json);
    assert_eq!(r.format, RouteFormat::Json);
    assert_eq!(
        r.route,
        Route::parse(json, &RouteOptions::default()).unwrap()
    );
}

/// An imported route serialises with its drawing fields and reads back as a plain Route; other
/// unknown fields are still rejected.
#[test]
fn imported_routes_read_back_as_routes() {
    let r = import(&read("tests/fixtures/route_maxspeed.geojson"));
    let v = serde_json::to_value(&r).unwrap();
    for k in [
        "x",
        "speedLimit",
        "slope",
        "lat",
        "lon",
        "elevation",
        "warnings",
        "track",
        "format",
    ] {
        assert!(v.get(k).is_some(), "{k}");
    }
    let back: Route = serde_json::from_value(v.clone()).unwrap();
    assert_eq!(back, r.route);
    let mut bad = v;
    bad["latitude"] = serde_json::json!([1.0]);
    assert!(serde_json::from_value::<Route>(bad).is_err());
}

#[test]
fn gpx_segments_routes_and_joins() {
    // Two segments of a straight north-going track, 100 m apart at the join, 1 Hz at 10 m/s.
    let step = 10.0 / 111_132.0;
    let p: Vec<(f64, f64, Option<f64>)> = (0..60)
        .map(|i| {
            let extra = if i >= 30 { 10.0 } else { 0.0 };
            (48.0 + (i as f64 + extra) * step, 11.0, Some(500.0))
        })
        .collect();
    let r = import(&gpx(&p, &[30]));
    let raw = geodesic_length(&p);
    assert!((r.route.length() - raw).abs() < 1e-3 * raw);
    assert!(r
        .warnings
        .iter()
        .any(|w| w.code == WarningCode::GapsFilled && w.message.contains("trkseg 1 of trk 0")));
    // The same points as a route (rte/rtept).
    let rte = gpx(&p, &[])
        .replace("<trk><name>t</name>\n<trkseg>", "<rte>")
        .replace("</trkseg>\n</trk>", "</rte>")
        .replace("trkpt", "rtept");
    let r2 = import(&rte);
    assert!((r2.route.length() - raw).abs() < 1e-6 * raw);
    assert!(!has(&r2, WarningCode::GapsFilled));
}

#[test]
fn bad_input_is_typed_errors_or_warnings() {
    let step = 10.0 / 111_132.0;
    let line = |n: usize| -> Vec<(f64, f64, Option<f64>)> {
        (0..n)
            .map(|i| (48.0 + i as f64 * step, 11.0, Some(500.0 + 0.1 * i as f64)))
            .collect()
    };
    let code = |text: &str| Route::import(text, &RouteOptions::default()).unwrap_err();
    // Malformed XML and JSON: FORMAT with the position.
    let e = code("<gpx><trk><trkseg><trkpt lat=\"1\" lon=\"2\"></trk></gpx>");
    assert_eq!(e.code(), "FORMAT");
    assert!(e.to_string().contains("1:"), "{e}");
    let e = code("{\"type\": \"LineString\", \"coordinates\": [[1, 2], [3, 4]]");
    assert_eq!(e.code(), "FORMAT");
    assert!(e.to_string().contains("line 1"), "{e}");
    // One point, or only duplicates.
    assert_eq!(code(&gpx(&line(1), &[])).code(), "TOO_FEW_ROWS");
    let same = vec![(48.0, 11.0, Some(1.0)); 5];
    assert_eq!(code(&gpx(&same, &[])).code(), "TOO_FEW_ROWS");
    // A 10 km jump between two fixes that stays: INVALID_TRACK naming the point and its line.
    let mut p = line(40);
    for q in p.iter_mut().skip(20) {
        q.0 += 10_000.0 / 111_132.0;
    }
    let e = code(&gpx(&p, &[]));
    match &e {
        Error::InvalidTrack {
            index, location, ..
        } => {
            assert_eq!(*index, 20);
            assert!(location.contains("line 25"), "{location}"); // 4 header lines, point i on line 5 + i
        }
        other => panic!("{other}"),
    }
    assert!(e.to_string().contains("10.0 km"), "{e}");
    // ... and with maxGap raised it is a gap filled.
    let o = RouteOptions {
        max_gap: 20_000.0,
        ..Default::default()
    };
    assert!(Route::import(&gpx(&p, &[]), &o)
        .unwrap()
        .warnings
        .iter()
        .any(|w| w.code == WarningCode::GapsFilled && w.index == Some(20)));
    // One fix jumping 10 km out and back: dropped with a warning naming it.
    let mut p = line(40);
    p[17].0 += 10_000.0 / 111_132.0;
    let r = import(&gpx(&p, &[]));
    let w = r
        .warnings
        .iter()
        .find(|w| w.code == WarningCode::PointsDropped)
        .unwrap();
    assert_eq!(w.index, Some(17));
    assert!((r.route.length() - 390.0).abs() < 1.0);
    // Missing elevation: flat with a warning; partly missing: interpolated with a warning.
    let flat: Vec<_> = line(40).into_iter().map(|(a, b, _)| (a, b, None)).collect();
    let r = import(&gpx(&flat, &[]));
    assert!(has(&r, WarningCode::ElevationMissing) && r.elevation.is_none());
    assert!(r.route.slope.iter().all(|&a| a == 0.0));
    let mut part = line(40);
    part[5].2 = None;
    let r = import(&gpx(&part, &[]));
    assert!(r
        .warnings
        .iter()
        .any(|w| w.code == WarningCode::ElevationFilled && w.index == Some(5)));
    // Coordinates out of range or not numbers.
    let mut p = line(5);
    p[3].0 = 91.0;
    assert!(matches!(
        code(&gpx(&p, &[])),
        Error::InvalidTrack { index: 3, .. }
    ));
    let e = code(&gpx(&line(5), &[]).replace("<ele>500.2</ele>", "<ele>high</ele>"));
    assert!(matches!(&e, Error::InvalidTrack { index: 2, .. }), "{e}");
    // GeoJSON without lines, with a broken position.
    assert_eq!(
        code(r#"{"type":"FeatureCollection","features":[]}"#).code(),
        "FORMAT"
    );
    let e = code(r#"{"type":"LineString","coordinates":[[11,48],[11,"x"]]}"#);
    assert!(e.to_string().contains("coordinate 1"), "{e}");
    // Bad options.
    for o in [
        RouteOptions {
            spacing: 0.0,
            ..Default::default()
        },
        RouteOptions {
            elevation_window: -1.0,
            ..Default::default()
        },
        RouteOptions {
            max_gap: f64::NAN,
            ..Default::default()
        },
        RouteOptions {
            spacing: 1e-6,
            ..Default::default()
        },
    ] {
        let e = Route::import(&gpx(&line(5), &[]), &o).unwrap_err();
        assert_eq!(e.code(), "INVALID_OPTION", "{e}");
    }
    // A GPX format forced on CSV text is a FORMAT error, not a panic.
    let o = RouteOptions {
        format: RouteFormat::Gpx,
        ..Default::default()
    };
    assert_eq!(
        Route::import("x,v\n0,1\n", &o).unwrap_err().code(),
        "FORMAT"
    );
}

#[cfg(not(target_arch = "wasm32"))]
mod props {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngSeed};

    proptest! {
        #![proptest_config(Config {
            cases: 128,
            failure_persistence: None,
            rng_seed: RngSeed::Fixed(21),
            ..Config::default()
        })]
        /// Random tracks (duplicates, jumps, missing elevation, extreme values) give a valid
        /// route whose drawing arrays match its nodes, or a typed error; never a panic.
        #[test]
        fn random_tracks_never_panic(
            steps in prop::collection::vec((-0.02f64..0.02, -0.02f64..0.02, prop::option::of(-50.0f64..3000.0), 0u8..10), 0..60),
            spacing in prop::sample::select(vec![1.0, 10.0, 37.0, 500.0]),
            window in prop::sample::select(vec![0.0, 50.0, 200.0]),
        ) {
            let (mut lat, mut lon) = (45.0, 7.0);
            let mut p = Vec::new();
            for (dlat, dlon, ele, kind) in steps {
                match kind {
                    0 => {}
                    1 => { lat += 100.0 * dlat; }
                    _ => { lat += dlat * 0.01; lon += dlon * 0.01; }
                }
                p.push((lat, lon, ele));
            }
            let o = RouteOptions { spacing, elevation_window: window, ..Default::default() };
            match Route::import(&gpx(&p, &[p.len() / 2]), &o) {
                Ok(r) => {
                    prop_assert!(r.route.validate().is_ok());
                    prop_assert_eq!(r.lat.as_ref().unwrap().len(), r.route.x.len());
                    prop_assert!(r.route.slope.iter().all(|a| a.is_finite()));
                }
                Err(e) => prop_assert!(!e.code().is_empty()),
            }
        }

        /// Random bytes as GPX or GeoJSON: an error or a route, never a panic.
        #[test]
        fn random_text_never_panics(s in "[<>a-z/=\" 0-9.\\[\\]{}:,-]{0,200}") {
            for f in [RouteFormat::Auto, RouteFormat::Gpx, RouteFormat::Geojson] {
                let _ = Route::import(&s, &RouteOptions { format: f, ..Default::default() });
            }
        }
    }
}
