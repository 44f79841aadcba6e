//! Regression tests for the crashes and violations the fuzz targets (`tests/fuzz/`) found,
//! each the target's input written out as a plain call.

use ecodrive::data::Route;
use ecodrive::model::{Efficiency, InputKind, Model, Term};
use ecodrive::plan::{self, Limits};

/// Largest |a| / accelMax − 1 over the segments, from the plan's node speeds.
fn accel_excess(p: &plan::Plan, l: &Limits) -> f64 {
    let w = p.node_speed.as_ref().expect("node speeds");
    (0..w.len() - 1)
        .map(|k| {
            let a = (w[k + 1] * w[k + 1] - w[k] * w[k]) / (2.0 * (p.x[k + 1] - p.x[k]));
            a.abs() / l.accel_max - 1.0
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Fuzz target `plan`: the minimum-time passes stopped after 200 passes while still moving
/// (a braking power floor interacting with the acceleration limit), and the "greatest
/// feasible profile" broke the acceleration limit by 3.6e-4 (EV split power model, regen
/// power floor −966 W) and 3.9e-5 (truck, −5.2 kW) relative, reported `optimal`. The EV
/// case settles after 1 456 passes; the truck case (2 000 segments) needs 1 874, beyond the
/// 1 000 its budget of 2·10⁶ segment visits allows, and is a typed error.
#[test]
fn minimum_time_profile_keeps_the_acceleration_limit_when_power_limits_make_the_passes_creep() {
    let ev = Model {
        terms: vec![
            Term::UPosOverV,
            Term::UNegOverV,
            Term::One,
            Term::V,
            Term::V2,
            Term::InvV,
            Term::Alpha,
        ],
        theta: vec![
            0.0005,
            0.0006944444444444445,
            -0.1,
            -0.002,
            -0.00025,
            -0.16666666666666666,
            -9.81,
        ],
        input: InputKind::Power,
        efficiency: Efficiency {
            drive: 1.0,
            regen: 1.0,
        },
        input_lag: Some(10.0),
        losses: None,
    };
    let ev_route = Route {
        x: vec![
            0.0,
            16.416478415593655,
            18.900618026869132,
            3815.58066580355,
            4068.8974697658805,
            4400.049940749047,
        ],
        speed_limit: vec![82.91496306939993; 6],
        slope: vec![
            0.0,
            0.3,
            -0.0491749,
            -0.0024108999999999992,
            -0.023520799999999998,
            0.009414900000000004,
        ],
        start_speed: 0.0,
        end_speed: 0.0,
        stops: vec![],
        signals: vec![],
        time_windows: vec![],
    };
    let ev_limits = Limits {
        accel_max: 0.22053897166785286,
        input_min: Some(-47212.34383561508),
        input_max: Some(47212.34383561508),
        power_min: Some(-965.9063028763469),
        power_max: Some(350029.7840020501),
    };
    let truck = Model {
        terms: vec![Term::U, Term::One, Term::V2, Term::Alpha],
        theta: vec![0.00025, -0.05886, -8.062500000000001e-5, -9.81],
        input: InputKind::Torque { radius: 0.1 },
        efficiency: Efficiency {
            drive: 1.1,
            regen: 0.9,
        },
        input_lag: Some(1e-9),
        losses: None,
    };
    let truck_route = Route {
        x: vec![
            0.0,
            4278.898650926232,
            4282.153898320993,
            7460.813336042958,
            7799.270725202668,
            8215.426571378486,
            14606.296815226608,
        ],
        speed_limit: vec![
            61.374511365303476,
            2.3035552414601064,
            20.352870797244563,
            0.3169770829807945,
            0.2073409792654773,
            2.885436035662271,
            2.2061695092207554,
        ],
        slope: vec![
            -0.025414199999999998,
            0.0,
            -0.0436818,
            0.0,
            0.0,
            -0.008946100000000002,
            0.0,
        ],
        start_speed: 0.0,
        end_speed: 0.0,
        stops: vec![],
        signals: vec![],
        time_windows: vec![],
    };
    let truck_limits = Limits {
        accel_max: 0.054531569812602154,
        input_min: None,
        input_max: None,
        power_min: Some(-5225.5258442341255),
        power_max: Some(9145448.321463376),
    };
    for (name, route, model, limits, spacing, settles) in [
        ("EV", &ev_route, &ev, &ev_limits, 18.61221240007639, true),
        (
            "truck",
            &truck_route,
            &truck,
            &truck_limits,
            7.303148407613304,
            false,
        ),
    ] {
        let r = plan::minimum_time(route, model, limits, spacing);
        assert_eq!(r.is_ok(), settles, "{name}: {:?}", r.as_ref().err());
        match r {
            Ok(mt) => {
                let excess = accel_excess(&mt.plan, limits);
                assert!(
                    excess <= 1e-9,
                    "{name}: |a| above accelMax by {excess:e} relative"
                );
            }
            // Not settling within the passes is a typed error, never an infeasible profile.
            Err(e) => assert_eq!(e.code(), "INVALID_ROUTE", "{name}: {e}"),
        }
    }
}

/// Fuzz target `fit`: a log whose power column falls as the mechanical power rises (here the
/// battery power with the wrong sign) gave θ7 < 0 and θ8 < 0, and `fit` returned a model that
/// fails its own check ("efficiencies must be positive"), so every planner call rejected it.
/// Now each such side keeps its default efficiency with a note.
#[test]
fn a_power_column_of_the_wrong_sign_keeps_the_default_efficiency() {
    use ecodrive::estimate::{self, FitSpec};
    use ecodrive::sim::{generate_log, LogGenOptions, TruthPlant};
    let mut log = generate_log(
        &TruthPlant::truck(),
        &LogGenOptions {
            cycle: "us06".into(),
            duration: 120.0,
            ..LogGenOptions::default()
        },
    )
    .expect("log");
    for p in log.power.as_mut().expect("a power column") {
        *p = -*p;
    }
    let r = estimate::fit(&log, &FitSpec::default()).expect("fit");
    r.model
        .validate()
        .expect("the fitted model passes its own check");
    let eff = r
        .efficiency
        .expect("the efficiency is fitted from the power column");
    assert_eq!(
        (eff.drive, eff.regen),
        (Efficiency::default().drive, Efficiency::default().regen)
    );
    assert!(eff.drive_stderr.is_none() && eff.regen_stderr.is_none());
    let note = eff.note.expect("a note");
    assert!(
        note.contains("not positive") && note.contains("currentSign"),
        "{note}"
    );
}

/// Fuzz target `log`: a finite input cell times `inputScale` overflowed to infinity
/// (3e21 × 1e300), and `parseLog` returned a log with u = inf; so did a kW column near the
/// largest double and a V·I product. Each is now `NON_FINITE` naming the row and column.
#[test]
fn values_that_overflow_in_their_conversion_are_non_finite_errors() {
    use ecodrive::data::{Log, LogColumns, LogOptions};
    let text = "t,v,u\n0,1,4\n3,3,3333333333333333333333\n";
    let o = LogOptions {
        input_scale: Some(1e300),
        ..LogOptions::default()
    };
    match Log::parse(text, &o) {
        Err(ecodrive::Error::NonFinite { row, column }) => {
            assert_eq!((row, column.as_str()), (2, "u"))
        }
        other => panic!("{other:?}"),
    }
    let kw = "t,v,u,power_kW\n0,1,4,1\n1,2,4,1e306\n2,2,4,1\n";
    let e = Log::parse(kw, &LogOptions::default()).unwrap_err();
    assert_eq!(e.code(), "NON_FINITE", "{e}");
    let vi = "t,v,u,voltage,current\n0,1,4,1e200,-1e200\n1,2,4,350,-10\n2,2,4,350,-10\n";
    let o = LogOptions {
        power_from_voltage_current: true,
        columns: LogColumns::default(),
        ..LogOptions::default()
    };
    let e = Log::parse(vi, &o).unwrap_err();
    assert_eq!(e.code(), "NON_FINITE", "{e}");
}
