//! Reading logs and routes: every bad input gives the right typed error naming the row/column,
//! units convert numerically, the real data copies in `data/` parse with documented options,
//! and no input makes the readers panic.

use ecodrive::data::{Log, LogColumns, LogOptions, Route, RouteColumns, RouteOptions, SlopeUnit};
use ecodrive::model::InputKind;
use ecodrive::Error;
use proptest::prelude::*;

fn opts() -> LogOptions {
    LogOptions::default()
}

fn parse(text: &str) -> Result<Log, Error> {
    Log::parse(text, &opts())
}

fn read(path: &str) -> String {
    std::fs::read_to_string(format!("{}/{path}", env!("CARGO_MANIFEST_DIR")))
        .unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Trapezoid ∫ y dt.
fn integral(t: &[f64], y: &[f64]) -> f64 {
    t.windows(2)
        .zip(y.windows(2))
        .map(|(t, y)| 0.5 * (y[0] + y[1]) * (t[1] - t[0]))
        .sum()
}

const GOOD: &str = "t,v,u\n0,0,100\n1,1,200\n2,2,150\n3,2.5,0\n";

// ---------------------------------------------------------------- bad input → typed errors

#[test]
fn empty_inputs_are_empty() {
    for text in ["", "   \n\n", "t,v,u\n", "{}", "[]"] {
        assert!(
            matches!(parse(text), Err(Error::Empty { ref what }) if what == "log"),
            "{text:?}: {:?}",
            parse(text)
        );
    }
}

#[test]
fn missing_column_lists_the_headers() {
    let e = parse("t,velocity,u\n0,1,2\n1,2,3\n").unwrap_err();
    match e {
        Error::MissingColumn { column, available } => {
            assert!(column.contains("speed"), "{column}");
            assert_eq!(available, "t, velocity, u");
        }
        e => panic!("{e:?}"),
    }
    let o = LogOptions {
        columns: LogColumns {
            speed: Some("vel".into()),
            ..Default::default()
        },
        ..opts()
    };
    let e = Log::parse(GOOD, &o).unwrap_err();
    assert!(
        matches!(e, Error::MissingColumn { ref column, .. } if column == "vel"),
        "{e:?}"
    );
}

#[test]
fn non_numeric_cell_names_row_column_and_text() {
    let e = parse("t,v,u\n0,0,1\n1,1,1\n2,abc,1\n").unwrap_err();
    assert_eq!(
        e,
        Error::NonNumeric {
            row: 3,
            column: "v".into(),
            value: "abc".into()
        }
    );
    // An empty cell is not a number either.
    let e = parse("t,v,u\n0,0,1\n1,1,\n").unwrap_err();
    assert!(
        matches!(e, Error::NonNumeric { row: 2, ref column, ref value } if column == "u" && value.is_empty()),
        "{e:?}"
    );
}

#[test]
fn nan_and_overflow_are_non_finite() {
    let e = parse("t,v,u\n0,0,1\n1,nan,1\n").unwrap_err();
    assert_eq!(
        e,
        Error::NonFinite {
            row: 2,
            column: "v".into()
        }
    );
    let e = parse("t,v,u\n0,0,1\n1,1,1\n2,1,1e400\n").unwrap_err();
    assert_eq!(
        e,
        Error::NonFinite {
            row: 3,
            column: "u".into()
        }
    );
    let e = parse("t,v,u\n0,0,1\n1,1,inf\n").unwrap_err();
    assert!(matches!(e, Error::NonFinite { row: 2, .. }), "{e:?}");
}

#[test]
fn time_going_back_is_non_increasing() {
    let e = parse("t,v,u\n0,0,1\n2,1,1\n1,1,1\n").unwrap_err();
    assert_eq!(
        e,
        Error::NonIncreasingTime {
            row: 3,
            column: "t".into(),
            value: 1.0,
            previous: 2.0
        }
    );
}

#[test]
fn repeated_time_is_duplicate_unless_merged() {
    let text = "t,v,u\n0,0,1\n1,1,10\n1,3,20\n2,2,30\n";
    let e = parse(text).unwrap_err();
    assert_eq!(
        e,
        Error::DuplicateTime {
            row: 3,
            column: "t".into(),
            value: 1.0
        }
    );
    let o = LogOptions {
        merge_duplicate_times: true,
        ..opts()
    };
    let log = Log::parse(text, &o).unwrap();
    assert_eq!(log.t, vec![0.0, 1.0, 2.0]);
    assert_eq!(log.v, vec![0.0, 2.0, 2.0]);
    assert_eq!(log.u, vec![1.0, 15.0, 30.0]);
    assert_eq!(log.warnings.len(), 1, "{:?}", log.warnings);
    assert!(log.warnings[0].contains("merged 1 rows") && log.warnings[0].contains("row 3"));
}

#[test]
fn too_few_rows() {
    let e = parse("t,v,u\n0,1,1\n").unwrap_err();
    assert_eq!(
        e,
        Error::TooFewRows {
            what: "log".into(),
            rows: 1,
            needed: 2
        }
    );
    let log = parse(GOOD).unwrap();
    log.require_rows(4).unwrap();
    assert!(matches!(
        log.require_rows(5),
        Err(Error::TooFewRows {
            rows: 4,
            needed: 5,
            ..
        })
    ));
}

#[test]
fn speed_far_below_zero_is_out_of_range() {
    let e = parse("t,v,u\n0,0,1\n1,2,1\n2,-0.7,1\n").unwrap_err();
    match e {
        Error::OutOfRange {
            row, column, value, ..
        } => {
            assert_eq!((row, column.as_str()), (3, "v"));
            assert_eq!(value, -0.7);
        }
        e => panic!("{e:?}"),
    }
}

#[test]
fn speed_above_100_mps_hints_at_kmh() {
    let e = parse("t,v,u\n0,0,1\n1,50,1\n2,120,1\n").unwrap_err();
    match e {
        Error::OutOfRange {
            row,
            column,
            hint,
            max,
            ..
        } => {
            assert_eq!((row, column.as_str(), max), (3, "v", 100.0));
            assert!(
                hint.contains("km/h") && hint.contains("speedUnit"),
                "{hint}"
            );
        }
        e => panic!("{e:?}"),
    }
    // The message tells the user what to do.
    let m = parse("t,v,u\n0,0,1\n1,120,1\n").unwrap_err().to_string();
    assert!(m.contains("row 2") && m.contains("speedUnit"), "{m}");
}

#[test]
fn small_negative_speeds_are_clipped_with_one_warning() {
    let mut text = String::from("t,v,u\n");
    for k in 0..40 {
        let v = if k % 2 == 0 {
            -0.01 * (k % 7) as f64
        } else {
            3.0
        };
        text.push_str(&format!("{k},{v},1\n"));
    }
    text.push_str("40,-0.12,1\n");
    let log = parse(&text).unwrap();
    assert!(log.v.iter().all(|&v| v >= 0.0));
    let clipped = (0..40).filter(|k| k % 2 == 0 && k % 7 != 0).count() + 1;
    assert_eq!(log.warnings.len(), 1, "{:?}", log.warnings);
    assert!(
        log.warnings[0].contains(&format!("clipped {clipped} negative speeds"))
            && log.warnings[0].contains("-0.120"),
        "{}",
        log.warnings[0]
    );
}

#[test]
fn ragged_row_is_a_format_error_naming_the_line() {
    let e = parse("t,v,u\n0,0,1\n1,1\n").unwrap_err();
    match e {
        Error::Format { what, message } => {
            assert_eq!(what, "log");
            assert!(
                message.contains("line 3") && message.contains("2 fields"),
                "{message}"
            );
        }
        e => panic!("{e:?}"),
    }
}

#[test]
fn json_column_of_wrong_length_is_a_format_error() {
    let e = parse(r#"{"t":[0,1,2],"v":[0,1],"u":[1,1,1]}"#).unwrap_err();
    assert!(
        matches!(e, Error::Format { ref message, .. } if message.contains("`v` has 2")),
        "{e:?}"
    );
    assert!(matches!(parse("{\"t\": [0,"), Err(Error::Format { .. })));
}

// ---------------------------------------------------------------- real-data checks (issue 9)

#[test]
fn all_zero_input_is_not_identifiable() {
    let e = parse("t,v,u\n0,0,0\n1,1,0\n2,2,0\n").unwrap_err();
    assert!(
        matches!(e, Error::NotIdentifiable { ref message } if message.contains("`u`") && message.contains("all zeros")),
        "{e:?}"
    );
}

#[test]
fn a_log_that_never_moves_is_an_error() {
    let e = parse("t,v,u\n0,0,1\n1,0.2,1\n2,0.4,1\n").unwrap_err();
    assert!(
        matches!(e, Error::NotIdentifiable { ref message } if message.contains("never moves")),
        "{e:?}"
    );
}

#[test]
fn all_zero_power_is_dropped_with_a_warning() {
    let log = parse("t,v,u,power\n0,0,1,0\n1,1,1,0\n2,2,1,0\n").unwrap();
    assert!(log.power.is_none());
    assert!(log
        .warnings
        .iter()
        .any(|w| w.contains("`power`") && w.contains("all zeros")));
}

#[test]
fn power_in_kw_labelled_w_is_warned() {
    let mut text = String::from("t,v,u,power_W\n");
    for k in 0..30 {
        text.push_str(&format!(
            "{k},{},100,{}\n",
            5.0 + 0.1 * k as f64,
            12.0 + (k % 5) as f64
        ));
    }
    let log = parse(&text).unwrap();
    let w: Vec<_> = log.warnings.iter().filter(|w| w.contains("kW")).collect();
    assert_eq!(w.len(), 1, "{:?}", log.warnings);
    assert!(
        w[0].contains("powerUnit") && w[0].contains("`power_W`"),
        "{}",
        w[0]
    );
    // The same numbers declared as kW are plausible and not warned about.
    let o = LogOptions {
        power_unit: Some(ecodrive::data::PowerUnit::KW),
        ..opts()
    };
    let log = Log::parse(&text, &o).unwrap();
    assert!(
        log.warnings.iter().all(|w| !w.contains("kW")),
        "{:?}",
        log.warnings
    );
    assert_eq!(log.power.as_ref().unwrap()[0], 12_000.0);
}

#[test]
fn long_time_gap_is_warned_with_its_row() {
    let log = parse("t,v,u\n0,1,1\n1,1,1\n2,1,1\n100,1,1\n101,1,1\n").unwrap();
    let w: Vec<_> = log.warnings.iter().filter(|w| w.contains("gap")).collect();
    assert_eq!(w.len(), 1, "{:?}", log.warnings);
    assert!(
        w[0].contains("98.0 s") && w[0].contains("row 4"),
        "{}",
        w[0]
    );
    // Resampling keeps the gap empty.
    let r = log.resample(1.0).unwrap();
    assert!(r.t.iter().all(|&t| t <= 2.0 || t >= 100.0), "{:?}", r.t);
}

#[test]
fn held_speed_samples_are_warned_with_the_update_rate() {
    // 20 Hz log whose speed changes 8 times per second (like the MOTIVES car logs).
    let mut text = String::from("t,v,u\n");
    for k in 0..1200 {
        let t = k as f64 * 0.05;
        let v = 5.0 + 0.01 * (t * 8.0).floor();
        text.push_str(&format!("{t},{v},1\n"));
    }
    let log = parse(&text).unwrap();
    let w: Vec<_> = log.warnings.iter().filter(|w| w.contains("held")).collect();
    assert_eq!(w.len(), 1, "{:?}", log.warnings);
    let rate: f64 = w[0]
        .split("about ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap();
    assert!((rate - 8.0).abs() < 0.2, "{}", w[0]);
    assert!(w[0].contains("20.0 Hz"), "{}", w[0]);
    // Resampling at or below the fresh rate is the advice; then no warning.
    let o = LogOptions {
        resample_hz: Some(4.0),
        ..opts()
    };
    let r = Log::parse(&text, &o).unwrap();
    assert!(
        r.warnings.iter().all(|w| !w.contains("held")),
        "{:?}",
        r.warnings
    );
    assert!((r.t[1] - r.t[0] - 0.25).abs() < 1e-12);
}

#[test]
fn trim_standstill_keeps_one_rest_sample_at_each_end() {
    let text = "t,v,u\n0,0,1\n1,0,1\n2,0,1\n3,1,1\n4,2,1\n5,0,1\n6,0,1\n";
    let o = LogOptions {
        trim_standstill: true,
        ..opts()
    };
    let log = Log::parse(text, &o).unwrap();
    assert_eq!(log.t, vec![2.0, 3.0, 4.0, 5.0]);
    assert!(log
        .warnings
        .iter()
        .any(|w| w.contains("2 leading and 1 trailing")));
}

// ---------------------------------------------------------------- units, JSON, sampling

#[test]
fn irregular_sampling_is_accepted() {
    let log = parse("t,v,u\n0,0,1\n0.1,1,1\n0.35,2,1\n0.4,2,1\n1.7,3,1\n").unwrap();
    assert_eq!(log.t, vec![0.0, 0.1, 0.35, 0.4, 1.7]);
    assert_eq!(log.v, vec![0.0, 1.0, 2.0, 2.0, 3.0]);
    assert_eq!(log.input, InputKind::Force);
    assert!(log.alpha.is_none() && log.power.is_none());
}

#[test]
fn units_from_header_suffixes() {
    let log = parse("t_ms,speed_kmh,u_kW,grade_pct,power_kW\n0,0,1,0,2\n500,36,2,5,-3\n").unwrap();
    assert_eq!(log.t, vec![0.0, 0.5]);
    assert!((log.v[1] - 10.0).abs() < 1e-12);
    assert_eq!(log.input, InputKind::Power);
    assert_eq!(log.u, vec![1000.0, 2000.0]);
    let a = log.alpha.unwrap();
    assert!((a[1] - 0.05f64.atan()).abs() < 1e-15 && (a[1] - 0.049958).abs() < 1e-6);
    assert_eq!(log.power.unwrap(), vec![2000.0, -3000.0]);
}

#[test]
fn units_from_options() {
    let o: LogOptions = serde_json::from_str(
        r#"{"timeUnit":"ms","speedUnit":"mph","slopeUnit":"deg","inputKind":{"kind":"torque","radius":0.5},
            "inputScale":2,"powerUnit":"kW","columns":{"time":"clock","speed":"spd","input":"trq","alpha":"a","power":"p"}}"#,
    )
    .unwrap();
    let log = Log::parse("clock,spd,trq,a,p\n0,0,10,0,1\n1000,10,20,3,1.5\n", &o).unwrap();
    assert_eq!(log.t, vec![0.0, 1.0]);
    assert!((log.v[1] - 4.4704).abs() < 1e-12);
    assert_eq!(log.u, vec![20.0, 40.0]);
    assert_eq!(log.input, InputKind::Torque { radius: 0.5 });
    assert!((log.alpha.unwrap()[1] - 3.0f64.to_radians()).abs() < 1e-15);
    assert_eq!(log.power.unwrap(), vec![1000.0, 1500.0]);
}

#[test]
fn torque_column_without_radius_asks_for_it() {
    let e = parse("t,v,torque_Nm\n0,0,1\n1,1,1\n").unwrap_err();
    assert!(
        matches!(e, Error::InvalidOption { ref field, .. } if field == "inputKind"),
        "{e:?}"
    );
}

#[test]
fn options_are_camel_case_strict_and_default() {
    let o: LogOptions = serde_json::from_str("{}").unwrap();
    assert_eq!(o, LogOptions::default());
    assert_eq!(o.current_sign, -1.0);
    assert_eq!(o.elevation_window, 200.0);
    assert!(serde_json::from_str::<LogOptions>(r#"{"speedUnits":"km/h"}"#).is_err());
    assert!(serde_json::from_str::<LogOptions>(r#"{"speedUnit":"furlong"}"#).is_err());
    let r: RouteOptions = serde_json::from_str(r#"{"slopeUnit":"fraction","endSpeed":1}"#).unwrap();
    assert_eq!(r.slope_unit, Some(SlopeUnit::Fraction));
    assert!(serde_json::from_str::<RouteOptions>(r#"{"columns":{"pos":"x"}}"#).is_err());
    let bad = LogOptions {
        resample_hz: Some(0.0),
        ..opts()
    };
    assert!(
        matches!(Log::parse(GOOD, &bad), Err(Error::InvalidOption { ref field, .. }) if field == "resampleHz")
    );
}

#[test]
fn json_object_of_arrays_and_array_of_rows() {
    let a = parse(r#"{"t":[0,1,2],"v":[0,1,2],"u":[5,6,7],"alpha":[0,0.01,0.02],"power":[1,2,3],"input":{"kind":"power"}}"#).unwrap();
    assert_eq!(a.input, InputKind::Power);
    assert_eq!(a.u, vec![5.0, 6.0, 7.0]);
    assert_eq!(a.alpha.as_deref(), Some(&[0.0, 0.01, 0.02][..]));
    let b = parse(r#"[{"t":0,"v":0,"u":5},{"t":1,"v":1,"u":6},{"t":2,"v":"2","u":7}]"#).unwrap();
    assert_eq!(b.v, vec![0.0, 1.0, 2.0]);
    // A missing member of a row object is an empty (non-numeric) cell at that row.
    let e = parse(r#"[{"t":0,"v":0,"u":5},{"t":1,"u":6}]"#).unwrap_err();
    assert!(
        matches!(e, Error::NonNumeric { row: 2, ref column, .. } if column == "v"),
        "{e:?}"
    );
    let e = parse(r#"{"t":[0,1],"v":[0,null],"u":[1,1]}"#).unwrap_err();
    assert!(
        matches!(e, Error::NonNumeric { row: 2, ref value, .. } if value == "null"),
        "{e:?}"
    );
    // Forced formats.
    assert!(Log::from_json(GOOD, &opts()).is_err());
    assert_eq!(Log::from_csv(GOOD, &opts()).unwrap().len(), 4);
}

#[test]
fn semicolon_csv_and_power_as_input() {
    // No input column: the power column is the input, as in the BMW i3 case.
    let log = parse("t;v;power_W\n0;0;100\n1;1;2000\n").unwrap();
    assert_eq!(log.input, InputKind::Power);
    assert_eq!(log.u, vec![100.0, 2000.0]);
    assert_eq!(log.power.as_deref(), Some(&[100.0, 2000.0][..]));
}

#[test]
fn crlf_bom_comments_and_padded_headers() {
    let log =
        parse("\u{feff}# exported by a logger\r\n t , v , u \r\n0, 0 ,1\r\n1,1.5,2\r\n").unwrap();
    assert_eq!(log.t, vec![0.0, 1.0]);
    assert_eq!(log.v, vec![0.0, 1.5]);
    assert_eq!(log.u, vec![1.0, 2.0]);
}

#[test]
fn resample_keeps_energy_and_gives_a_uniform_grid() {
    let text = read("data/logs/bev_motives_road_001_urban_2hz.csv");
    let log = Log::parse(&text, &car_options()).unwrap();
    let r = log.resample(1.0).unwrap();
    let p = log.power.as_ref().unwrap();
    let e0 = integral(&log.t, p);
    let e1 = integral(&r.t, r.power.as_ref().unwrap());
    assert!(((e1 - e0) / e0).abs() < 0.005, "{e0} {e1}");
    assert!(r.t.windows(2).all(|w| (w[1] - w[0] - 1.0).abs() < 1e-9));
    let d0 = integral(&log.t, &log.v);
    let d1 = integral(&r.t, &r.v);
    assert!(((d1 - d0) / d0).abs() < 0.005, "{d0} {d1}");
}

#[test]
fn serialized_log_and_route_read_back() {
    let log = parse("t,v,u,alpha\n0,0,1,0.01\n1,1,2,0.02\n2,2,3,0\n").unwrap();
    let back = parse(&serde_json::to_string(&log).unwrap()).unwrap();
    assert_eq!(back, log);
    let r = ecodrive::presets::case_b_route();
    let back = Route::parse(
        &serde_json::to_string(&r).unwrap(),
        &RouteOptions::default(),
    )
    .unwrap();
    assert_eq!(back, r);
}

#[test]
fn resample_rejects_malformed_hand_built_logs() {
    let mut log = parse(GOOD).unwrap();
    log.u.pop();
    assert!(
        matches!(log.resample(1.0), Err(Error::Format { ref message, .. }) if message.contains("`u`"))
    );
    let mut log = parse(GOOD).unwrap();
    log.v[2] = f64::NAN;
    assert!(matches!(
        log.resample(1.0),
        Err(Error::NonFinite { row: 3, .. })
    ));
    let mut log = parse(GOOD).unwrap();
    log.t[2] = 0.5;
    assert!(matches!(
        log.resample(1.0),
        Err(Error::NonIncreasingTime { row: 3, .. })
    ));
    let log = parse(GOOD).unwrap();
    assert!(
        matches!(log.resample(1e9), Err(Error::InvalidOption { ref field, .. }) if field == "resampleHz")
    );
    assert!(matches!(log.resample(0.01), Err(Error::TooFewRows { .. })));
}

// ---------------------------------------------------------------- real data in data/

/// MOTIVES BEV logs: speed in km/h (suffix), power from battery V·I with current negative on
/// discharge (the default sign −1), power as the input.
fn car_options() -> LogOptions {
    LogOptions {
        power_from_voltage_current: true,
        input_kind: Some(InputKind::Power),
        ..opts()
    }
}

#[test]
fn car_road_logs_give_the_trip_energy_of_batt_power() {
    for (file, kwh) in [
        ("bev_motives_road_001_urban_2hz.csv", 0.83),
        ("bev_motives_road_027_expressway_2hz.csv", 4.3),
    ] {
        let text = read(&format!("data/logs/{file}"));
        let log = Log::parse(&text, &car_options()).unwrap();
        let reference = Log::parse(
            &text,
            &LogOptions {
                columns: LogColumns {
                    power: Some("batt_power_W".into()),
                    ..Default::default()
                },
                input_kind: Some(InputKind::Power),
                ..opts()
            },
        )
        .unwrap();
        let e = integral(&log.t, log.power.as_ref().unwrap()) / 3.6e6;
        let e_ref = integral(&reference.t, reference.power.as_ref().unwrap()) / 3.6e6;
        assert!(
            ((e - e_ref) / e_ref).abs() < 0.03,
            "{file}: {e} vs {e_ref} kWh"
        );
        assert!(
            ((e_ref - kwh) / kwh).abs() < 0.1,
            "{file}: {e_ref} kWh vs documented {kwh}"
        );
        assert!(log.v.iter().copied().fold(0.0, f64::max) > 15.0);
        assert_eq!(log.u, *log.power.as_ref().unwrap());
    }
}

#[test]
fn car_dyno_logs_with_both_battery_channels() {
    for file in [
        "bev_motives_dyno_udds_2hz.csv",
        "bev_motives_dyno_hwfet_2hz.csv",
    ] {
        let text = read(&format!("data/logs/{file}"));
        let o = LogOptions {
            columns: LogColumns {
                voltage2: Some("batt_voltage2_V".into()),
                current2: Some("batt_current2_A".into()),
                ..Default::default()
            },
            ..car_options()
        };
        let log = Log::parse(&text, &o).unwrap();
        let reference = Log::parse(
            &text,
            &LogOptions {
                columns: LogColumns {
                    input: Some("batt_power_W".into()),
                    ..Default::default()
                },
                ..opts()
            },
        )
        .unwrap();
        assert_eq!(reference.input, InputKind::Power);
        let e = integral(&log.t, log.power.as_ref().unwrap());
        let e_ref = integral(&reference.t, &reference.u);
        assert!(
            ((e - e_ref) / e_ref).abs() < 0.03,
            "{file}: {e} vs {e_ref} J"
        );
    }
}

#[test]
fn car_road_log_slope_from_elevation_matches_the_climb() {
    let text = read("data/logs/bev_motives_road_027_expressway_2hz.csv");
    let o = LogOptions {
        slope_from_elevation: true,
        ..car_options()
    };
    let log = Log::parse(&text, &o).unwrap();
    let a = log.alpha.as_ref().unwrap();
    assert!(a.iter().all(|a| a.abs() < 0.1));
    // ∫ sin α ds over the trip ≈ net elevation change (225 m → 218 m in the file).
    let climb: Vec<f64> = (0..log.len()).map(|k| log.v[k] * a[k].sin()).collect();
    let dz = integral(&log.t, &climb);
    assert!((dz - (218.0 - 225.0)).abs() < 5.0, "dz = {dz}");
}

#[test]
fn truck_log_reads_with_torque_input() {
    let text = read("data/logs/truck_isuzu_class4_road_5hz.csv");
    let o = LogOptions {
        columns: LogColumns {
            speed: Some("wheel_speed_kmh".into()),
            input: Some("eng_torque_actual_Nm".into()),
            ..Default::default()
        },
        input_kind: Some(InputKind::Torque { radius: 0.1 }),
        slope_from_elevation: true,
        ..opts()
    };
    let log = Log::parse(&text, &o).unwrap();
    assert_eq!(log.len(), 2650);
    let vmax = log.v.iter().copied().fold(0.0, f64::max);
    assert!((vmax - 54.0 / 3.6).abs() < 0.5, "{vmax}");
    let dist = integral(&log.t, &log.v);
    assert!((dist - 3700.0).abs() < 200.0, "{dist}");
    assert!(log.alpha.is_some());
}

#[test]
fn bus_route_profile_reads_with_kmh_limits() {
    let r = Route::parse(
        &read("data/routes/singapore_bus185_tum_profile.csv"),
        &RouteOptions::default(),
    )
    .unwrap();
    assert!((r.length() - 15_896.0).abs() < 10.0, "{}", r.length());
    assert!(r
        .speed_limit
        .iter()
        .all(|&l| (l - 50.0 / 3.6).abs() < 1e-9 || (l - 60.0 / 3.6).abs() < 1e-9));
    assert!(r.slope.iter().all(|&a| a == 0.0));
}

#[test]
fn longhaul_grade_route_reads_as_fraction() {
    let o = RouteOptions {
        constant_speed_limit: Some(100.0 / 3.6),
        ..Default::default()
    };
    let r = Route::parse(
        &read("data/routes/us_longhaul_truck_fastsim_grade_100m.csv"),
        &o,
    )
    .unwrap();
    assert!((r.length() - 804_600.0).abs() < 100.0);
    let amax = r
        .slope
        .iter()
        .copied()
        .fold(0.0, |m: f64, a| m.max(a.abs()));
    assert!(amax > 0.015 && amax < 0.03, "{amax}");
    // Without a limit column or constantSpeedLimit the limit is missing.
    let e = Route::parse(
        &read("data/routes/us_longhaul_truck_fastsim_grade_100m.csv"),
        &RouteOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, Error::MissingColumn { .. }), "{e:?}");
    // Slope from the elevation column instead agrees with the grade column.
    let oz = RouteOptions {
        columns: RouteColumns {
            slope: None,
            elevation: Some("elevation_rel_m".into()),
            ..Default::default()
        },
        ..o
    };
    let text: String = read("data/routes/us_longhaul_truck_fastsim_grade_100m.csv")
        .replace("distance_m,grade,", "distance_m,g,");
    let rz = Route::parse(&text, &oz).unwrap();
    let mean_err: f64 = rz
        .slope
        .iter()
        .zip(&r.slope)
        .map(|(a, b)| (a - b).abs())
        .sum::<f64>()
        / r.slope.len() as f64;
    assert!(mean_err < 0.002, "{mean_err}");
}

// ---------------------------------------------------------------- routes

#[test]
fn route_from_segments_applies_a_limit_from_its_sign_on() {
    let kmh = 1.0 / 3.6;
    let segs = [
        (0.0, 250.0, 50.0 * kmh),
        (250.0, 500.0, 80.0 * kmh),
        (500.0, 750.0, 40.0 * kmh),
        (750.0, 1000.0, 50.0 * kmh),
    ];
    let r = Route::from_segments(&segs, None).unwrap();
    assert_eq!(r.x, vec![0.0, 250.0, 500.0, 750.0, 1000.0]);
    assert_eq!(r.limit_at(249.9), 50.0 * kmh);
    assert_eq!(r.limit_at(250.0), 80.0 * kmh);
    assert_eq!(r.limit_at(1000.0), 50.0 * kmh);
    assert!(r.slope.iter().all(|&a| a == 0.0));
    let s = [(0.0, 0.0), (400.0, 0.02)];
    let r = Route::from_segments(&segs, Some(&s)).unwrap();
    assert!(r.x.contains(&400.0));
    assert!((r.slope_at(200.0) - 0.01).abs() < 1e-12);
    assert!((r.slope_at(900.0) - 0.02).abs() < 1e-12);
}

#[test]
fn route_from_segments_rejects_gaps_and_offsets() {
    let e = Route::from_segments(&[(0.0, 100.0, 10.0), (120.0, 200.0, 10.0)], None).unwrap_err();
    assert!(matches!(e, Error::InvalidRoute { index: 1, .. }), "{e:?}");
    let e = Route::from_segments(&[(5.0, 100.0, 10.0)], None).unwrap_err();
    assert!(matches!(e, Error::InvalidRoute { index: 0, .. }), "{e:?}");
    let e = Route::from_segments(&[(0.0, 100.0, 10.0), (100.0, 200.0, 0.0)], None).unwrap_err();
    assert!(matches!(e, Error::InvalidRoute { index: 1, .. }), "{e:?}");
    assert!(matches!(
        Route::from_segments(&[], None),
        Err(Error::Empty { .. })
    ));
}

#[test]
fn route_json_segment_form_and_table_form() {
    let r = Route::parse(
        r#"{"segments":[{"from":0,"limitKmh":50},{"from":250,"limitKmh":80},{"from":500,"limitKmh":40},{"from":750,"limitKmh":50}],"length":1000,"slope":0.01,"endSpeed":2}"#,
        &RouteOptions::default(),
    )
    .unwrap();
    assert_eq!(r.length(), 1000.0);
    assert!((r.limit_at(500.0) - 40.0 / 3.6).abs() < 1e-12);
    assert!((r.limit_at(499.0) - 80.0 / 3.6).abs() < 1e-12);
    assert_eq!(r.end_speed, 2.0);
    assert!(r.slope.iter().all(|&a| a == 0.01));
    let r = Route::parse(
        r#"{"x":[0,100,200],"speedLimit":[10,20,20],"startSpeed":3}"#,
        &RouteOptions::default(),
    )
    .unwrap();
    assert_eq!(r.speed_limit, vec![10.0, 20.0, 20.0]);
    assert_eq!(r.slope, vec![0.0; 3]);
    assert_eq!(r.start_speed, 3.0);
    let e = Route::parse(
        r#"{"segments":[{"from":0,"limitKmh":50}]}"#,
        &RouteOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, Error::InvalidRoute { index: 0, .. }), "{e:?}");
}

#[test]
fn route_csv_units() {
    let r = Route::parse(
        "distance_m,v_max_kmh,grade_percent\n0,36,0\n100,72,5\n200,72,-2\n",
        &RouteOptions::default(),
    )
    .unwrap();
    assert_eq!(r.speed_limit, vec![10.0, 20.0, 20.0]);
    assert!((r.slope[1] - 0.05f64.atan()).abs() < 1e-15);
    assert!((r.slope[2] + 0.02f64.atan()).abs() < 1e-15);
    // Explicit slope unit: rise/run fraction.
    let o = RouteOptions {
        slope_unit: Some(SlopeUnit::Fraction),
        ..Default::default()
    };
    let r = Route::parse("x,speedLimit,slope\n0,10,0.1\n50,10,0\n", &o).unwrap();
    assert!((r.slope[0] - 0.1f64.atan()).abs() < 1e-15);
}

#[test]
fn route_validation_errors() {
    let d = RouteOptions::default();
    let e = Route::parse("x,speedLimit\n0,10\n100,10\n100,10\n", &d).unwrap_err();
    assert!(matches!(e, Error::InvalidRoute { index: 2, .. }), "{e:?}");
    let e = Route::parse("x,speedLimit\n10,10\n100,10\n", &d).unwrap_err();
    assert!(matches!(e, Error::InvalidRoute { index: 0, .. }), "{e:?}");
    let e = Route::parse("x,speedLimit\n0,10\n", &d).unwrap_err();
    assert!(matches!(e, Error::InvalidRoute { index: 0, .. }), "{e:?}");
    let e = Route::parse("x,speedLimit\n0,10\n100,-1\n", &d).unwrap_err();
    assert!(matches!(e, Error::InvalidRoute { index: 1, .. }), "{e:?}");
    // A percent grade read as radians.
    let e = Route::parse("x,speedLimit,slope\n0,10,0\n100,10,5\n", &d).unwrap_err();
    assert!(
        matches!(e, Error::OutOfRange { row: 2, ref column, ref hint, .. } if column == "slope" && hint.contains("slopeUnit")),
        "{e:?}"
    );
    let o = RouteOptions {
        start_speed: 12.0,
        ..Default::default()
    };
    let e = Route::parse("x,speedLimit\n0,10\n100,10\n", &o).unwrap_err();
    assert!(
        matches!(e, Error::OutOfRange { ref column, max, .. } if column == "startSpeed" && max == 10.0),
        "{e:?}"
    );
    let o = RouteOptions {
        end_speed: -1.0,
        ..Default::default()
    };
    let e = Route::parse("x,speedLimit\n0,10\n100,10\n", &o).unwrap_err();
    assert!(
        matches!(e, Error::OutOfRange { ref column, .. } if column == "endSpeed"),
        "{e:?}"
    );
    assert!(matches!(Route::parse("", &d), Err(Error::Empty { .. })));
    let e = Route::parse("x,speedLimit\n0,10\n1,abc\n", &d).unwrap_err();
    assert!(
        matches!(e, Error::NonNumeric { row: 2, ref column, .. } if column == "speedLimit"),
        "{e:?}"
    );
    // Missing slope is flat without a warning (routes carry no warnings at all).
    let r = Route::parse("x,speedLimit\n0,10\n100,10\n", &d).unwrap();
    assert_eq!(r.slope, vec![0.0, 0.0]);
}

#[test]
fn case_routes_validate() {
    ecodrive::presets::case_a_route().validate().unwrap();
    ecodrive::presets::case_b_route().validate().unwrap();
}

// ---------------------------------------------------------------- no panics

const HEADERS: &[&str] = &[
    "t",
    "t_s",
    "t_ms",
    "v",
    "speed_kmh",
    "v_mph",
    "u",
    "u_kW",
    "torque",
    "power_W",
    "alpha",
    "grade_pct",
    "x",
    "distance_m",
    "speedLimit",
    "speed_limit_kmh",
    "slope",
    "grade",
    "elevation_m",
    "voltage",
    "current",
    "junk",
];
const CELLS: &[&str] = &[
    "", "nan", "NaN", "inf", "-inf", "1e400", "-1e400", "-0.3", "-5", "0", "1", "2.5", "250",
    "1e-300", "abc", "\"1,5\"", "12", "3600", "-0",
];

fn cell() -> impl Strategy<Value = String> {
    prop_oneof![
        1 => prop::sample::select(CELLS).prop_map(str::to_string),
        40 => (0f64..30.0).prop_map(|x| format!("{x}")),
        1 => (-1e3f64..1e3).prop_map(|x| format!("{x}")),
    ]
}

/// Headers: a plausible log or route header plus random extras, or fully random names; the
/// first column increases with the row (like time or position) unless a special cell hits it.
fn csv_strategy() -> impl Strategy<Value = String> {
    let log_head = (
        prop::sample::select(&["t", "t_s", "t_ms"][..]),
        prop::sample::select(&["v", "speed_kmh", "v_mph"][..]),
        prop::sample::select(&["u", "power_W", "u_kW", "torque"][..]),
        prop::collection::vec(prop::sample::select(HEADERS), 0..3),
    )
        .prop_map(|(a, b, c, mut extra)| {
            let mut h = vec![a, b, c];
            h.append(&mut extra);
            h
        });
    let route_head = (
        prop::sample::select(&["x", "distance_m"][..]),
        prop::sample::select(&["speedLimit", "speed_limit_kmh"][..]),
        prop::collection::vec(prop::sample::select(HEADERS), 0..2),
    )
        .prop_map(|(a, b, mut extra)| {
            let mut h = vec![a, b];
            h.append(&mut extra);
            h
        });
    let head = prop_oneof![
        3 => log_head,
        2 => route_head,
        1 => prop::collection::vec(prop::sample::select(HEADERS), 1..6),
    ];
    (head, 0usize..40, any::<bool>(), 0.01f64..2.0).prop_flat_map(|(h, rows, ragged, step)| {
        let cols = h.len();
        (
            Just(h),
            prop::collection::vec(
                prop::collection::vec(cell(), cols..=cols + usize::from(ragged && rows % 7 == 0)),
                rows,
            ),
            Just(step),
        )
            .prop_map(|(h, rows, step)| {
                let mut s = h.join(",");
                s.push('\n');
                for (k, mut r) in rows.into_iter().enumerate() {
                    if let Some(first) = r.first_mut() {
                        if first.parse::<f64>().is_ok_and(|x| (0.0..30.0).contains(&x)) {
                            *first = format!("{}", k as f64 * step);
                        }
                    }
                    s.push_str(&r.join(","));
                    s.push('\n');
                }
                s
            })
    })
}

fn option_strategy() -> impl Strategy<Value = LogOptions> {
    (
        any::<bool>(),
        prop::bool::weighted(0.15),
        prop::bool::weighted(0.15),
        any::<bool>(),
        prop::option::of(0.01f64..50.0),
    )
        .prop_map(|(m, e, p, trim, hz)| LogOptions {
            merge_duplicate_times: m,
            slope_from_elevation: e,
            power_from_voltage_current: p,
            trim_standstill: trim,
            resample_hz: hz,
            ..LogOptions::default()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = Log::parse(&text, &LogOptions::default());
        let _ = Route::parse(&text, &RouteOptions::default());
    }

    #[test]
    fn random_numeric_csv_never_panics(text in csv_strategy(), o in option_strategy()) {
        if let Ok(log) = Log::parse(&text, &o) {
            prop_assert!(log.len() >= 2);
            prop_assert!(log.t.windows(2).all(|w| w[1] > w[0]));
            prop_assert!(log.v.iter().chain(&log.u).all(|x| x.is_finite()));
            prop_assert!(log.v.iter().all(|&v| v >= 0.0));
            let _ = log.resample(3.0);
        }
        if let Ok(r) = Route::parse(&text, &RouteOptions::default()) {
            prop_assert!(r.validate().is_ok());
        }
    }

    #[test]
    fn random_segment_routes_never_panic(segs in prop::collection::vec((-10f64..500.0, prop::option::of(-10f64..600.0), prop::option::of(-5f64..150.0)), 0..6),
                                         length in prop::option::of(0f64..2000.0),
                                         slope in prop::option::of(-1f64..1.0)) {
        let items: Vec<String> = segs.iter().map(|(f, t, l)| {
            let mut o = format!("{{\"from\":{f}");
            if let Some(t) = t { o.push_str(&format!(",\"to\":{t}")); }
            if let Some(l) = l { o.push_str(&format!(",\"limitKmh\":{l}")); }
            o.push('}');
            o
        }).collect();
        let mut text = format!("{{\"segments\":[{}]", items.join(","));
        if let Some(l) = length { text.push_str(&format!(",\"length\":{l}")); }
        if let Some(a) = slope { text.push_str(&format!(",\"slope\":{a}")); }
        text.push('}');
        if let Ok(r) = Route::parse(&text, &RouteOptions::default()) {
            prop_assert!(r.validate().is_ok());
        }
        let tuples: Vec<(f64, f64, f64)> = segs.iter().map(|(f, t, l)| (*f, t.unwrap_or(f + 100.0), l.unwrap_or(10.0))).collect();
        let _ = Route::from_segments(&tuples, None);
    }

    #[test]
    fn random_json_never_panics(t in prop::collection::vec(-10f64..100.0, 0..8),
                                v in prop::collection::vec(-1f64..120.0, 0..8),
                                rows in any::<bool>()) {
        let text = if rows {
            let items: Vec<String> = t.iter().zip(&v).map(|(t, v)| format!("{{\"t\":{t},\"v\":{v},\"u\":1}}")).collect();
            format!("[{}]", items.join(","))
        } else {
            format!("{{\"t\":{t:?},\"v\":{v:?},\"u\":{:?},\"x\":{t:?},\"speedLimit\":{v:?}}}", vec![1.0; t.len()])
        };
        let _ = Log::parse(&text, &LogOptions::default());
        let _ = Route::parse(&text, &RouteOptions::default());
    }
}

/// The inspection finds the columns of the shipped real logs (written by other tools, with
/// their own header names) and suggests options the reader then reads them with.
#[test]
fn inspect_log_guesses_the_real_logs_columns_and_options() {
    use ecodrive::data::{inspect_log, Log, LogOptions, VehicleKind};
    let read = |p: &str| std::fs::read_to_string(p).unwrap();
    let bev = read("data/logs/bev_motives_road_001_urban_2hz.csv");
    let i = inspect_log(&bev, &LogOptions::default()).unwrap();
    assert_eq!(i.kind, VehicleKind::Electric);
    assert_eq!(i.columns.power.as_deref(), Some("batt_power_W"));
    assert_eq!(i.columns.speed.as_deref(), Some("speed_kmh"));
    assert_eq!(i.columns.time.as_deref(), Some("t_s"));
    assert_eq!(i.delimiter.as_deref(), Some(","));
    assert!(i.suggested.slope_from_elevation && !i.decimal_comma);
    assert_eq!(i.preview.len(), 5);
    assert_eq!(i.preview[0].len(), i.headers.len());
    let log = Log::parse(&bev, &i.suggested).unwrap();
    assert_eq!(log.len(), i.rows);
    assert!(log.power.is_some() && log.alpha.is_some());
    // The battery power the suggestion reads is the file's column, in W.
    let col = i.headers.iter().position(|h| h == "batt_power_W").unwrap();
    let first: f64 = bev
        .lines()
        .filter(|l| !l.starts_with('#'))
        .nth(1)
        .unwrap()
        .split(',')
        .nth(col)
        .unwrap()
        .parse()
        .unwrap();
    assert!((log.power.as_ref().unwrap()[0] - first).abs() < 1e-9 * first.abs().max(1.0));

    let truck = read("data/logs/truck_isuzu_class4_road_5hz.csv");
    let i = inspect_log(&truck, &LogOptions::default()).unwrap();
    assert_eq!(i.kind, VehicleKind::Road);
    assert_eq!(i.columns.speed.as_deref(), Some("wheel_speed_kmh"));
    assert_eq!(i.columns.input.as_deref(), Some("eng_torque_actual_Nm"));
    assert_eq!(i.columns.elevation.as_deref(), Some("gps_alt_m"));
    // Torque and engine speed: the shaft power P = T·ω is the input (gear changes alter the
    // wheel torque, not the power).
    assert_eq!(i.columns.engine_speed.as_deref(), Some("eng_speed_rpm"));
    assert!(i.suggested.power_from_torque_speed);
    let log = Log::parse(&truck, &i.suggested).unwrap();
    assert_eq!(log.input, ecodrive::model::InputKind::Power);
    // Without an engine speed column a torque needs its effective radius: the reader asks.
    let no_rpm = truck.replacen("eng_speed_rpm", "rpm_unknown", 1);
    let j = inspect_log(&no_rpm, &LogOptions::default()).unwrap();
    assert!(
        j.notes.iter().any(|n| n.contains("radius")),
        "{:?}",
        j.notes
    );
    let e = Log::parse(&no_rpm, &j.suggested).unwrap_err().to_string();
    assert!(e.contains("radius"), "{e}");
    assert!(
        log.v.iter().cloned().fold(0.0, f64::max) < 40.0,
        "km/h read as m/s"
    );
}

/// A European spreadsheet export: `;`-separated with decimal commas, read to the same numbers
/// as the `,`/`.` file.
#[test]
fn a_semicolon_file_with_decimal_commas_reads_like_the_plain_one() {
    use ecodrive::data::{inspect_log, Log, LogOptions};
    let plain = "t_s,speed_kmh,force_N\n0,0.0,1500.5\n0.5,1.8,1490.25\n1,3.6,-20.75\n";
    let euro = "t_s;speed_kmh;force_N\n0;0,0;1500,5\n0,5;1,8;1490,25\n1;3,6;-20,75\n";
    let i = inspect_log(euro, &LogOptions::default()).unwrap();
    assert!(i.decimal_comma);
    assert_eq!(i.delimiter.as_deref(), Some(";"));
    let a = Log::parse(plain, &LogOptions::default()).unwrap();
    let b = Log::parse(euro, &LogOptions::default()).unwrap();
    assert_eq!(a.t, b.t);
    assert_eq!(a.v, b.v);
    assert_eq!(a.u, b.u);
    // Forced off, the comma is an error naming the row and column.
    let off = LogOptions {
        decimal_comma: Some(false),
        ..Default::default()
    };
    let e = Log::parse(euro, &off).unwrap_err().to_string();
    assert!(e.contains("speed_kmh") || e.contains("t_s"), "{e}");
}
