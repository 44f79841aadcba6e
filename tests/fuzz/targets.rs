//! The five fuzz targets: `log` (CSV/JSON log reader and the log inspector), `route` (route
//! tables, GPX and GeoJSON import), `fit` (the default fit and the EV preset on small logs),
//! `plan` (minimum time and plans on random routes, models and limits) and `sim` (the closed
//! loop). Each turns its bytes into arguments, calls the library and returns what happened:
//! a result (every number finite, an `optimal` plan within every limit by [`super::check`])
//! or a typed `Error`. A panic is caught by the driver.
//!
//! The text targets read their options from the input's first line: a line starting with `{`
//! is the options object as JSON (what a JS caller passes), any other line picks one option
//! value per byte; the rest of the input is the text (invalid UTF-8 replaced, as a JS string
//! would be). The other targets draw everything from the bytes with `arbitrary::Unstructured`.

use super::check;
use super::driver::{hash, Outcome};
use super::finite::first_non_finite;
use arbitrary::Unstructured;
use ecodrive::control::{design_controller, ControllerOptions, Reference};
use ecodrive::data::{
    inspect_log, Format, LimitSign, Log, LogColumns, LogOptions, PowerUnit, Route, RouteColumns,
    RouteFormat, RouteOptions, Signal, SlopeUnit, SpeedUnit, Stop, TimeUnit, TimeWindow,
};
use ecodrive::estimate::{self, Bound, EvPresetOptions, FitSpec, FixedParam, InputLag, Selection};
use ecodrive::model::{Efficiency, InputKind, Model, PowerLosses, Term};
use ecodrive::plan::{self, IpmSettings, Limits, PlanOptions, PlanStatus};
use ecodrive::sim::{
    generate_log, simulate, Disturbance, LogGenOptions, ModelPlant, PlantParams, SimRequest,
    SlopeProfile, TraceStatus, TruthPlant, CYCLE_NAMES,
};

/// Splits the options line from the text.
fn split(data: &[u8]) -> (&[u8], String) {
    let cut = data.iter().position(|&b| b == b'\n').unwrap_or(data.len());
    let rest = data.get(cut + 1..).unwrap_or(&[]);
    (&data[..cut], String::from_utf8_lossy(rest).into_owned())
}

/// Option byte `i` (0 when the line is shorter), as an index into `n` choices: bytes below
/// 128 keep the first (the default), so a mutated line changes an option or two at a time.
fn pick(line: &[u8], i: usize, n: usize) -> usize {
    line.get(i)
        .map_or(0, |&b| if b < 128 { 0 } else { b as usize % n })
}

fn of<T: Clone>(line: &[u8], i: usize, xs: &[T]) -> T {
    xs[pick(line, i, xs.len())].clone()
}

fn result<T: serde::Serialize>(r: ecodrive::Result<T>, feature: u64) -> (Outcome, Option<T>) {
    match r {
        Ok(v) => {
            let o = Outcome {
                non_finite: first_non_finite(&v),
                feature: hash(b"ok") ^ feature,
                ..Outcome::default()
            };
            (o, Some(v))
        }
        // An error's feature is its code and the call (`feature >> 32`): options that only
        // reach the same error add nothing to the corpus.
        Err(e) => (Outcome::err(&e).mix(feature >> 32), None),
    }
}

/// An options line that does not deserialise (as a JS caller's misspelt option, rejected at
/// the boundary before the library is called).
fn options_rejected() -> Outcome {
    Outcome {
        error: Some("OPTIONS_JSON"),
        ..Outcome::default()
    }
    .mix(1)
}

fn log_options(line: &[u8]) -> Option<LogOptions> {
    if line.first() == Some(&b'{') {
        return serde_json::from_slice(line).ok();
    }
    let flags = pick(line, 7, 256);
    let columns = match pick(line, 11, 6) {
        0 => LogColumns::default(),
        1 => LogColumns {
            time: Some("t".into()),
            speed: Some("v".into()),
            input: Some("u".into()),
            ..LogColumns::default()
        },
        2 => LogColumns {
            time: Some("time_ms".into()),
            speed: Some("speed_kmh".into()),
            input: Some("torque_Nm".into()),
            alpha: Some("grade_pct".into()),
            ..LogColumns::default()
        },
        3 => LogColumns {
            power: Some("power_kW".into()),
            voltage: Some("V".into()),
            current: Some("I".into()),
            voltage2: Some("V2".into()),
            current2: Some("I2".into()),
            elevation: Some("elevation".into()),
            ..LogColumns::default()
        },
        4 => LogColumns {
            input: Some("torque_Nm".into()),
            engine_speed: Some("rpm".into()),
            ..LogColumns::default()
        },
        _ => LogColumns {
            time: Some("zz".into()),
            ..LogColumns::default()
        },
    };
    Some(LogOptions {
        columns,
        format: of(line, 0, &[Format::Auto, Format::Csv, Format::Json]),
        time_unit: of(
            line,
            1,
            &[None, Some(TimeUnit::Seconds), Some(TimeUnit::Milliseconds)],
        ),
        speed_unit: of(
            line,
            2,
            &[
                None,
                Some(SpeedUnit::MetresPerSecond),
                Some(SpeedUnit::KilometresPerHour),
                Some(SpeedUnit::MilesPerHour),
            ],
        ),
        input_kind: of(
            line,
            3,
            &[
                None,
                Some(InputKind::Force),
                Some(InputKind::Torque { radius: 0.1 }),
                Some(InputKind::Torque { radius: 1e-300 }),
                Some(InputKind::Power),
            ],
        ),
        input_scale: of(
            line,
            4,
            &[
                None,
                Some(1.0),
                Some(1000.0),
                Some(1e-300),
                Some(1e300),
                Some(-1.0),
                Some(0.0),
            ],
        ),
        slope_unit: of(
            line,
            5,
            &[
                None,
                Some(SlopeUnit::Rad),
                Some(SlopeUnit::Percent),
                Some(SlopeUnit::Deg),
                Some(SlopeUnit::Fraction),
            ],
        ),
        power_unit: of(line, 6, &[None, Some(PowerUnit::W), Some(PowerUnit::KW)]),
        power_from_voltage_current: flags & 1 != 0,
        slope_from_elevation: flags & 2 != 0,
        merge_duplicate_times: flags & 4 != 0,
        trim_standstill: flags & 8 != 0,
        power_from_torque_speed: flags & 16 != 0,
        current_sign: if flags & 32 != 0 { 1.0 } else { -1.0 },
        elevation_window: of(line, 8, &[200.0, 0.0, 1e-6, 1e6, 50.0, -1.0]),
        resample_hz: of(
            line,
            9,
            &[
                None,
                Some(1.0),
                Some(10.0),
                Some(100.0),
                Some(1e-3),
                Some(1e3),
                Some(0.5),
                Some(0.0),
            ],
        ),
        decimal_comma: of(line, 10, &[None, Some(true), Some(false)]),
    })
}

/// `parseLog` (and `inspectLog` on the same text and options).
pub fn log(data: &[u8]) -> Outcome {
    let (line, text) = split(data);
    let Some(opts) = log_options(line) else {
        return options_rejected();
    };
    let f = hash(&line[..line.len().min(3)]) & 0xff;
    let (mut o, log) = result(Log::parse(&text, &opts), f);
    if let Some(l) = &log {
        o = o
            .mix((l.len() as f64).log2() as u64)
            .mix(l.warnings.len().min(4) as u64)
            .mix(u64::from(l.alpha.is_some()) | u64::from(l.power.is_some()) << 1);
        let n = l.len();
        let lens = [
            l.v.len(),
            l.u.len(),
            l.alpha.as_ref().map_or(n, Vec::len),
            l.power.as_ref().map_or(n, Vec::len),
        ];
        if lens.iter().any(|&k| k != n) {
            o.violation = Some(format!("log columns of lengths {n}, {lens:?}"));
        }
        if l.t
            .windows(2)
            .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        {
            o.violation = Some("log time not strictly increasing".into());
        }
    }
    let (oi, insp) = result(inspect_log(&text, &opts), 0);
    if o.non_finite.is_none() {
        o.non_finite = oi.non_finite.map(|w| format!("inspectLog: {w}"));
    }
    o.mix(u64::from(insp.is_some()))
}

fn route_options(line: &[u8]) -> Option<RouteOptions> {
    if line.first() == Some(&b'{') {
        return serde_json::from_slice(line).ok();
    }
    let sign = |x: f64, limit: f64| LimitSign { x, limit };
    Some(RouteOptions {
        format: of(
            line,
            0,
            &[
                RouteFormat::Auto,
                RouteFormat::Csv,
                RouteFormat::Json,
                RouteFormat::Gpx,
                RouteFormat::Geojson,
            ],
        ),
        speed_unit: of(
            line,
            1,
            &[
                None,
                Some(SpeedUnit::MetresPerSecond),
                Some(SpeedUnit::KilometresPerHour),
                Some(SpeedUnit::MilesPerHour),
            ],
        ),
        slope_unit: of(
            line,
            2,
            &[
                None,
                Some(SlopeUnit::Rad),
                Some(SlopeUnit::Percent),
                Some(SlopeUnit::Deg),
                Some(SlopeUnit::Fraction),
            ],
        ),
        start_speed: of(line, 3, &[0.0, 1.0, 5.0, 1e9, -1.0]),
        end_speed: of(line, 4, &[0.0, 1.0, 5.0, 1e9, -1.0]),
        constant_speed_limit: of(
            line,
            5,
            &[None, Some(10.0), Some(1e-9), Some(1e9), Some(0.0)],
        ),
        stops: of(
            line,
            6,
            &[
                vec![],
                vec![500.0],
                vec![1e-3],
                vec![0.5, 0.5],
                vec![1e9],
                vec![10.0, 10.0005],
            ]
            .map(|v| v.into_iter().map(Stop::at).collect::<Vec<_>>()),
        ),
        spacing: of(line, 7, &[10.0, 1.0, 0.01, 1000.0, 0.0, 1e-300, 1e300]),
        elevation_window: of(line, 8, &[200.0, 0.0, 1.0, 1e5, -1.0]),
        max_gap: of(line, 9, &[5000.0, 1.0, 1e9, 0.0]),
        unlimited_speed: of(line, 10, &[36.1, 1.0, 1e-9, 1e300]),
        speed_limits: of(
            line,
            11,
            &[
                vec![],
                vec![sign(0.0, 10.0), sign(100.0, 5.0)],
                vec![sign(50.0, 1e-9)],
                vec![sign(1e9, 10.0)],
                vec![sign(0.0, 10.0), sign(1e-9, 3.0)],
            ],
        ),
        signals: Vec::new(),
        columns: match pick(line, 12, 3) {
            0 => RouteColumns::default(),
            1 => RouteColumns {
                x: Some("distance_m".into()),
                speed_limit: Some("limit_kmh".into()),
                slope: Some("grade_pct".into()),
                elevation: None,
            },
            _ => RouteColumns {
                elevation: Some("elevation".into()),
                ..RouteColumns::default()
            },
        },
    })
}

/// `parseRoute`: `Route::import` (tables, GPX, GeoJSON), then the route's own check.
pub fn route(data: &[u8]) -> Outcome {
    let (line, text) = split(data);
    let Some(opts) = route_options(line) else {
        return options_rejected();
    };
    let f = hash(&line[..line.len().min(2)]) & 0xff;
    let (mut o, r) = result(Route::import(&text, &opts), f);
    if let Some(r) = r {
        o = o
            .mix(r.format as u64)
            .mix((r.route.x.len() as f64).log2() as u64)
            .mix(r.warnings.len().min(4) as u64);
        if let Err(e) = r.route.validate() {
            o.violation = Some(format!("imported route fails its own check: {e}"));
        }
        let n = r.route.x.len();
        for (name, v) in [
            ("lat", &r.lat),
            ("lon", &r.lon),
            ("elevation", &r.elevation),
        ] {
            if let Some(v) = v {
                if v.len() != n {
                    o.violation = Some(format!("{name} has {} values for {n} nodes", v.len()));
                }
            }
        }
    }
    o
}

// ---------------------------------------------------------------------------------------------
// Structured inputs.

type U<'a, 'b> = &'b mut Unstructured<'a>;

/// log-uniform in [lo, hi].
fn logu(u: U, lo: f64, hi: f64) -> f64 {
    let f = f64::from(u.int_in_range(0u32..=1_000_000).unwrap_or(0)) / 1e6;
    lo * (hi / lo).powf(f)
}

fn unit(u: U) -> f64 {
    f64::from(u.int_in_range(0u32..=1_000_000).unwrap_or(0)) / 1e6
}

fn choose<T: Copy>(u: U, xs: &[T]) -> T {
    *u.choose(xs).unwrap_or(&xs[0])
}

/// True with probability p; false once the bytes run out (`Unstructured` then gives the
/// lower bound of every range, so exhausted inputs take the plain, non-degenerate branches).
fn coin(u: U, p: f64) -> bool {
    unit(u) > 1.0 - p
}

/// A factor for a coefficient: mostly near 1, sometimes degenerate.
fn factor(u: U) -> f64 {
    match u.int_in_range(0u8..=31).unwrap_or(31) {
        0 => 0.0,
        1 => 1e-12,
        2 => 1e-6,
        3 => 1e3,
        4 => 1e6,
        5 => -1.0,
        6..=9 => logu(u, 1e-3, 1e3),
        _ => 0.7 + 0.6 * unit(u),
    }
}

/// A model: the truck (torque), the car (power), a force model, or the EV preset's split
/// power input; coefficients perturbed, sometimes to near-degenerate values.
fn model(u: U) -> Model {
    let mut m = match u.int_in_range(0u8..=3).unwrap_or(0) {
        0 => PlantParams::truck().true_model(),
        1 => PlantParams::car().true_model(),
        2 => {
            let mut m = PlantParams::truck().true_model();
            m.input = InputKind::Force;
            let i = m.terms.iter().position(|&t| t == Term::U).unwrap();
            m.theta[i] = 1.0 / 40_000.0;
            m
        }
        _ => Model {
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
                0.9 / 1800.0,
                1.0 / (0.8 * 1800.0),
                -0.1,
                -0.002,
                -2.5e-4,
                -300.0 / 1800.0,
                -9.81,
            ],
            input: InputKind::Power,
            efficiency: Efficiency {
                drive: 1.0,
                regen: 1.0,
            },
            input_lag: None,
            losses: None,
        },
    };
    if coin(u, 0.5) {
        for th in &mut m.theta {
            if coin(u, 0.3) {
                *th *= factor(u);
            }
        }
    }
    if coin(u, 0.2) {
        m.efficiency = choose(
            u,
            &[
                Efficiency {
                    drive: 1.1,
                    regen: 0.9,
                },
                Efficiency {
                    drive: 1.0,
                    regen: 1e-3,
                },
                Efficiency {
                    drive: 2.0,
                    regen: 0.1,
                },
                Efficiency {
                    drive: 1e-9,
                    regen: 1e-9,
                },
            ],
        );
    }
    if coin(u, 0.1) {
        m.input_lag = Some(choose(u, &[0.0, 0.5, 10.0, 1e-9]));
    }
    if m.terms.contains(&Term::UPosOverV) && coin(u, 0.3) {
        m.losses = Some(PowerLosses {
            regen_fade_speed: choose(u, &[0.0, 3.0, 1e3]),
            ohmic: choose(u, &[0.0, 1e-6, 1e-3]),
        });
    }
    if let InputKind::Torque { radius } = &mut m.input {
        if coin(u, 0.1) {
            *radius = choose(u, &[1e-6, 1e3, 0.5]);
        }
    }
    m
}

/// A random route: 2–8 points, segments from 1 mm to 10 km, limits from 0.05 to 100 m/s,
/// slopes up to ±0.45 rad, start/end speeds, stops and time windows now and then.
fn route_of(u: U) -> Route {
    let n = u.int_in_range(2usize..=8).unwrap_or(2);
    let tiny = coin(u, 0.15);
    let mut x = vec![0.0];
    for _ in 1..n {
        let dx = if tiny {
            logu(u, 1e-3, 10.0)
        } else {
            logu(u, 1.0, 1e4)
        };
        x.push(x.last().unwrap() + dx);
    }
    let one_limit = coin(u, 0.3);
    let l0 = logu(u, 0.05, 100.0);
    let speed_limit: Vec<f64> = (0..n)
        .map(|_| if one_limit { l0 } else { logu(u, 0.05, 100.0) })
        .collect();
    let slope: Vec<f64> = (0..n)
        .map(|_| match u.int_in_range(0u8..=15).unwrap_or(0) {
            0..=4 => 0.0,
            5 => choose(u, &[0.449, -0.449, 0.3, -0.3]),
            _ => 0.1 * (unit(u) - 0.5),
        })
        .collect();
    let length = *x.last().unwrap();
    let first = speed_limit[0];
    let last = speed_limit[n - 1].min(speed_limit[n - 2]);
    let start_speed = if coin(u, 0.3) { first * unit(u) } else { 0.0 };
    let end_speed = if coin(u, 0.2) { last * unit(u) } else { 0.0 };
    let mut stops = Vec::new();
    if coin(u, 0.2) {
        let k = u.int_in_range(1usize..=3).unwrap_or(1);
        let mut s: Vec<f64> = (0..k)
            .map(|_| {
                if n > 2 && coin(u, 0.3) {
                    x[u.int_in_range(1..=n - 2).unwrap_or(1)]
                } else {
                    length * (0.01 + 0.98 * unit(u))
                }
            })
            .collect();
        s.sort_by(f64::total_cmp);
        s.dedup();
        stops = s.into_iter().map(Stop::at).collect();
    }
    let mut time_windows = Vec::new();
    if coin(u, 0.15) {
        // Times relative to a rough duration at the mean limit.
        let mean = speed_limit.iter().sum::<f64>() / n as f64;
        let scale = length / mean;
        for _ in 0..u.int_in_range(1usize..=2).unwrap_or(1) {
            let e = coin(u, 0.6).then(|| scale * 3.0 * unit(u));
            let l = coin(u, 0.6).then(|| scale * 3.0 * unit(u));
            time_windows.push(TimeWindow {
                x: length * (0.05 + 0.9 * unit(u)),
                earliest: e,
                latest: l,
            });
        }
        time_windows.sort_by(|a, b| a.x.total_cmp(&b.x));
    }
    Route {
        x,
        speed_limit,
        slope,
        start_speed,
        end_speed,
        stops,
        signals: Vec::new(),
        time_windows,
    }
}

fn limits_of(u: U, m: &Model) -> Limits {
    let accel_max = if coin(u, 0.2) {
        logu(u, 1e-4, 100.0)
    } else {
        logu(u, 0.1, 3.0)
    };
    // Input scale of the model: what 1 m/s² takes.
    let per = 1.0 / m.input_coefficient().abs().max(1e-300);
    let mut l = Limits {
        accel_max,
        ..Limits::default()
    };
    if coin(u, 0.6) {
        let span = |u: U| {
            if coin(u, 0.2) {
                logu(u, 1e-3, 1e3)
            } else {
                logu(u, 1.0, 30.0)
            }
        };
        let hi = per * span(u);
        let lo = if coin(u, 0.2) { -per * span(u) } else { -hi };
        l.input_min = coin(u, 0.9).then_some(lo);
        l.input_max = coin(u, 0.9).then_some(hi);
    }
    if coin(u, 0.3) {
        l.power_max = Some(logu(u, 1e2, 1e7));
        l.power_min = coin(u, 0.7).then(|| -logu(u, 1e2, 1e7));
    }
    l
}

/// Grid spacing with at most ~2 000 segments (now and then one that exceeds the 10⁷ cap, to
/// reach that error).
fn spacing_of(u: U, length: f64) -> f64 {
    let s = if coin(u, 0.3) {
        logu(u, 1e-3, 1e4)
    } else {
        logu(u, 1.0, 100.0)
    };
    if coin(u, 0.01) {
        return length / 2e7;
    }
    let s = if coin(u, 0.05) {
        s
    } else {
        s.min(length / 2.0)
    };
    s.max(length / 2000.0)
}

fn plan_outcome(
    route: &Route,
    m: &Model,
    l: &Limits,
    r: ecodrive::Result<plan::Plan>,
    what: &str,
    feature: u64,
) -> (Outcome, Option<plan::Plan>) {
    let (mut o, p) = result(r, feature);
    if let Some(p) = &p {
        o = o.mix(p.status as u64 + 10);
        if p.status == PlanStatus::Optimal {
            o.success = true;
            if let Some(v) = check::violation(route, m, l, p) {
                o.violation = Some(format!("{what}: {v}"));
            }
        }
        o.non_finite = o.non_finite.map(|w| format!("{what}: {w}"));
    }
    (o, p)
}

/// `minimumTime` and `planSpeed` on a random route, model and limits.
pub fn plan(data: &[u8]) -> Outcome {
    let mut u = Unstructured::new(data);
    let u = &mut u;
    let route = route_of(u);
    let m = model(u);
    let limits = limits_of(u, &m);
    let spacing = spacing_of(u, *route.x.last().unwrap());
    if std::env::var_os("FUZZ_DEBUG").is_some() {
        eprintln!("route {route:?}\nmodel {m:?}\nlimits {limits:?}\nspacing {spacing}");
    }
    let mode = u.int_in_range(0u8..=7).unwrap_or(0);
    let f = u64::from(mode) << 8
        | u64::from(!route.stops.is_empty()) << 4
        | u64::from(!route.time_windows.is_empty()) << 5
        | u64::from(limits.power_max.is_some()) << 6;
    let (mo, mt) = match plan::minimum_time(&route, &m, &limits, spacing) {
        Ok(mt) => {
            // The minimum time leaves the time windows out (documented).
            let open = Route {
                time_windows: vec![],
                ..route.clone()
            };
            let (o, _) = plan_outcome(&open, &m, &limits, Ok(mt.plan.clone()), "minimumTime", f);
            let non_finite = o
                .non_finite
                .clone()
                .or_else(|| (!mt.time.is_finite()).then(|| format!("minimumTime = {}", mt.time)));
            (Outcome { non_finite, ..o }, Some(mt))
        }
        Err(e) => (Outcome::err(&e).mix(f), None),
    };
    if mo.error.is_some() || mo.non_finite.is_some() || mo.violation.is_some() {
        return mo;
    }
    let tmin = mt.map_or(1.0, |m| m.time);
    let final_time = match mode {
        0 => None,
        1 => Some(tmin * (1.0 - 0.1 * unit(u))),
        2 => Some(tmin * (1.0 + 1e-9)),
        3 => Some(tmin * logu(u, 1.0 + 1e-6, 100.0)),
        4 => Some(choose(u, &[1e-9, 1e12, tmin * 1e6])),
        _ => Some(tmin * (1.0 + 0.3 * unit(u))),
    };
    let mut opts = PlanOptions {
        final_time,
        limits,
        spacing,
        ..PlanOptions::default()
    };
    if coin(u, 0.1) {
        opts.ipm = IpmSettings {
            max_iterations: u.int_in_range(1usize..=8).unwrap_or(1),
            ..IpmSettings::default()
        };
    }
    if coin(u, 0.1) {
        let k = u.int_in_range(0usize..=4000).unwrap_or(0);
        let v = logu(u, 1e-3, 100.0);
        opts.warm_start = Some(vec![v; k]);
    }
    let (o, p) = plan_outcome(
        &route,
        &m,
        &limits,
        plan::plan_speed(&route, &m, &opts),
        "planSpeed",
        f,
    );
    let mut o = o.mix(mo.feature);
    if o.error.is_none() && o.violation.is_none() && coin(u, 0.1) {
        // A warm-started re-plan at another final time, as the page's slider does.
        if let Some(p) = p.filter(|p| p.status == PlanStatus::Optimal) {
            let opts2 = PlanOptions {
                final_time: Some(p.final_time * (1.0 + 0.05 * unit(u))),
                warm_start: p.node_speed.clone(),
                ..opts
            };
            let (o2, _) = plan_outcome(
                &route,
                &m,
                &limits,
                plan::plan_speed(&route, &m, &opts2),
                "warm re-plan",
                0,
            );
            o.non_finite = o.non_finite.or(o2.non_finite);
            o.violation = o.violation.or(o2.violation);
            o = o.mix(o2.feature);
        }
    }
    o
}

/// Signals, stops with dwell and timetables on a short route (issue 21): `planSpeed` gives a
/// result or a typed error, every number finite, and an `optimal` plan crosses every signal
/// on green by the signal's definition, holds every stop for its dwell, keeps its timetable and
/// final time, and keeps its speed and acceleration limits (checked from the plan's node
/// speeds and times, not the planner's own figures).
pub fn traffic(data: &[u8]) -> Outcome {
    let mut u = Unstructured::new(data);
    let u = &mut u;
    let mut route = route_of(u);
    let length = *route.x.last().unwrap();
    let m = model(u);
    let limits = limits_of(u, &m);
    let spacing = spacing_of(u, length).max(length / 300.0);
    let mean = route.speed_limit.iter().sum::<f64>() / route.x.len() as f64;
    let scale = length / mean.max(1e-9);
    for s in route.stops.iter_mut() {
        s.dwell = if coin(u, 0.8) {
            logu(u, 1e-3, 120.0)
        } else {
            0.0
        };
        if coin(u, 0.2) {
            s.arrive_after = Some(scale * 2.0 * unit(u));
        }
        if coin(u, 0.2) {
            s.depart_by = Some(scale * 4.0 * unit(u));
        }
    }
    for _ in 0..u.int_in_range(0usize..=3).unwrap_or(0) {
        let cycle = if coin(u, 0.1) {
            choose(u, &[0.0, -1.0, 1e-9])
        } else {
            logu(u, 1.0, 300.0)
        };
        let green = if coin(u, 0.1) {
            cycle * 1.5
        } else {
            cycle * (0.05 + 0.95 * unit(u))
        };
        route.signals.push(Signal {
            x: length * (0.02 + 0.96 * unit(u)),
            cycle,
            green_start: scale * 3.0 * (unit(u) - 0.3),
            green_duration: green,
        });
    }
    route.signals.sort_by(|a, b| a.x.total_cmp(&b.x));
    let final_time = coin(u, 0.8).then(|| scale * logu(u, 0.5, 6.0));
    let opts = PlanOptions {
        final_time,
        limits,
        spacing,
        max_signal_plans: u.int_in_range(1usize..=8).unwrap_or(4),
        ..PlanOptions::default()
    };
    if std::env::var_os("FUZZ_DEBUG").is_some() {
        eprintln!("route {route:?}\nmodel {m:?}\nopts {opts:?}");
    }
    let f = u64::from(route.signals.len() as u8) << 8 | u64::from(!route.stops.is_empty()) << 4;
    let (mut o, p) = result(plan::plan_speed(&route, &m, &opts), f);
    let Some(p) = p else { return o };
    o = o.mix(p.status as u64 + 10);
    if p.status == PlanStatus::Optimal {
        o.success = true;
        o.violation = traffic_violation(&route, &limits, &p);
    }
    o
}

fn traffic_violation(route: &Route, l: &Limits, p: &plan::Plan) -> Option<String> {
    let (x, t) = (&p.x, &p.t);
    let w = p.node_speed.as_ref()?;
    let n = x.len().checked_sub(1)?;
    let length = *route.x.last().unwrap();
    let tf = p.final_time;
    let tol = 1e-5 * tf.abs().max(1.0);
    let node = |q: f64| {
        let j = (0..=n).min_by(|&a, &b| (x[a] - q).abs().total_cmp(&(x[b] - q).abs()))?;
        ((x[j] - q).abs() <= 1e-9 * length.max(1.0)).then_some(j)
    };
    let dwell = |j: usize| p.dwell.get(j).copied().unwrap_or(0.0);
    if t[n] + dwell(n) > tf + tol {
        return Some(format!("arrives at {} s after finalTime {tf} s", t[n]));
    }
    for (i, g) in route.signals.iter().enumerate() {
        let Some(j) = node(g.x) else {
            return Some(format!("signal {i} at {} m is not a node", g.x));
        };
        let cross = t[j] + dwell(j);
        let phase = (cross - g.green_start).rem_euclid(g.cycle);
        if phase > g.green_duration + tol && phase < g.cycle - tol {
            return Some(format!(
                "signal {i} at {} m crossed at {cross} s on red",
                g.x
            ));
        }
    }
    for (i, s) in route.stops.iter().enumerate() {
        let Some(j) = node(s.x) else {
            return Some(format!("stop {i} at {} m is not a node", s.x));
        };
        if w[j] > 1e-6 || dwell(j) < s.dwell - 1e-9 {
            return Some(format!(
                "stop {i}: speed {} m/s, held {} s of {}",
                w[j],
                dwell(j),
                s.dwell
            ));
        }
        if s.arrive_after.is_some_and(|a| t[j] < a - tol) {
            return Some(format!(
                "stop {i}: arrives at {} s before arriveAfter",
                t[j]
            ));
        }
        if s.depart_by.is_some_and(|d| t[j] + dwell(j) > d + tol) {
            return Some(format!(
                "stop {i}: leaves at {} s after departBy",
                t[j] + dwell(j)
            ));
        }
    }
    for k in 0..n {
        let dx = x[k + 1] - x[k];
        let a = (w[k + 1] * w[k + 1] - w[k] * w[k]) / (2.0 * dx);
        if a.abs() > l.accel_max * (1.0 + 1e-5) + 1e-9 {
            return Some(format!(
                "segment {k}: acceleration {a} m/s² beyond {}",
                l.accel_max
            ));
        }
        // the limit in force inside the segment (both its nodes obey it)
        let lim = route.limit_at(0.5 * (x[k] + x[k + 1]));
        if w[k].max(w[k + 1]) > lim * (1.0 + 1e-5) {
            return Some(format!(
                "segment {k}: speed {} over the limit {lim}",
                w[k].max(w[k + 1])
            ));
        }
        // the time between nodes is the constant-acceleration time plus the dwell at node k
        let tau = 2.0 * dx / (w[k] + w[k + 1]).max(1e-300);
        let gap = t[k + 1] - t[k] - dwell(k);
        if (gap - tau).abs() > 1e-6 * tau.max(1.0) {
            return Some(format!(
                "segment {k}: {gap} s between nodes, the speeds give {tau} s"
            ));
        }
    }
    None
}

/// A small log: a drive cycle of a (perturbed) plant, or raw random samples.
fn small_log(u: U) -> Log {
    if coin(u, 0.6) {
        let plant = if coin(u, 0.5) {
            TruthPlant::Physical(PlantParams {
                motor_lag: choose(u, &[0.0, 1.0, 0.2]),
                ..PlantParams::truck()
            })
        } else {
            TruthPlant::Physical(PlantParams::car())
        };
        let opts = LogGenOptions {
            cycle: choose(u, &CYCLE_NAMES).to_string(),
            duration: logu(u, 10.0, 100.0),
            sample_rate: choose(u, &[1.0, 2.0, 10.0, 20.0]),
            noise_speed: choose(u, &[0.0, 0.05, 0.5]),
            seed: u64::from(u.int_in_range(0u8..=255).unwrap_or(0)),
            slope: if coin(u, 0.5) {
                SlopeProfile::CaseA
            } else {
                SlopeProfile::Flat
            },
            ..LogGenOptions::default()
        };
        if let Ok(l) = generate_log(&plant, &opts) {
            return l;
        }
    }
    let n = u.int_in_range(2usize..=200).unwrap_or(2);
    let dt = logu(u, 1e-3, 10.0);
    let irregular = coin(u, 0.3);
    let mut t = Vec::with_capacity(n);
    let mut acc = 0.0;
    let vs = logu(u, 0.01, 60.0);
    let us = logu(u, 1e-3, 1e5);
    let const_v = coin(u, 0.15);
    let (mut v, mut uu) = (Vec::new(), Vec::new());
    for _ in 0..n {
        acc += if irregular {
            dt * (0.01 + 2.0 * unit(u))
        } else {
            dt
        };
        t.push(acc);
        v.push(if const_v { vs } else { vs * unit(u) });
        uu.push(us * (2.0 * unit(u) - 1.0));
    }
    let alpha = coin(u, 0.5).then(|| (0..n).map(|_| 0.1 * (unit(u) - 0.5)).collect());
    let power = coin(u, 0.3).then(|| (0..n).map(|_| us * (2.0 * unit(u) - 1.0)).collect());
    Log {
        t,
        v,
        u: uu,
        alpha,
        power,
        input: choose(
            u,
            &[
                InputKind::Force,
                InputKind::Torque { radius: 0.1 },
                InputKind::Power,
            ],
        ),
        warnings: vec![],
    }
}

fn fit_spec(u: U, log: &Log) -> FitSpec {
    let mut s = FitSpec::default();
    if coin(u, 0.3) {
        let power = log.input == InputKind::Power;
        let mut terms = vec![if power { Term::UOverV } else { Term::U }];
        for t in [Term::One, Term::V, Term::V2, Term::Alpha, Term::Alpha2] {
            if coin(u, 0.5) {
                terms.push(t);
            }
        }
        if coin(u, 0.05) {
            terms.push(choose(u, &Term::ALL));
        }
        s.terms = Some(terms);
    }
    s.input_lag = choose(u, &[InputLag::Auto, InputLag::Off, InputLag::On]);
    s.selection = choose(u, &[Selection::HeldOut, Selection::Aic]);
    if coin(u, 0.2) {
        s.folds = u.int_in_range(1usize..=11).unwrap_or(3);
    }
    s.physics_checks = coin(u, 0.8);
    if coin(u, 0.2) {
        s.method = estimate::Method::Lsq;
    }
    if coin(u, 0.2) {
        s.max_iterations = u.int_in_range(1usize..=5).unwrap_or(1);
    }
    if coin(u, 0.1) {
        s.input_lag_guess = logu(u, 1e-3, 100.0);
    }
    if coin(u, 0.1) {
        s.derivative_window = logu(u, 1e-3, 100.0);
    }
    if coin(u, 0.1) {
        s.min_speed_force_form = choose(u, &[0.0, 5.0, 100.0]);
    }
    if coin(u, 0.1) {
        s.fixed = vec![FixedParam {
            term: choose(u, &Term::ALL),
            value: choose(u, &[0.0, -0.01, 1e-4]),
        }];
    }
    if coin(u, 0.1) {
        s.bounds = vec![Bound {
            term: choose(u, &Term::ALL),
            min: choose(u, &[-1.0, 0.0, -1e-9]),
            max: choose(u, &[1.0, 0.0, 1e-9]),
        }];
    }
    s
}

/// `fitModel` (and `fitEv` on power logs) on a small log.
pub fn fit(data: &[u8]) -> Outcome {
    let mut u = Unstructured::new(data);
    let u = &mut u;
    let log = small_log(u);
    let ev = log.input == InputKind::Power && coin(u, 0.3);
    if ev {
        let mut o = EvPresetOptions::default();
        if coin(u, 0.3) {
            o.fit_grade = true;
        }
        if coin(u, 0.2) {
            o.mass = Some(logu(u, 100.0, 1e5));
        }
        if coin(u, 0.2) {
            o.linear_term = false;
        }
        let (o, _) = result(estimate::fit_ev(&log, &o), 1 << 20);
        return o;
    }
    let spec = fit_spec(u, &log);
    let f = u64::from(spec.terms.is_some())
        | (spec.input_lag as u64) << 1
        | (spec.method as u64) << 3
        | (spec.selection as u64) << 4;
    let (mut o, r) = result(estimate::fit(&log, &spec), f);
    if let Some(r) = r {
        o = o.mix(r.model.terms.len() as u64).mix(r.status as u64);
        if let Err(e) = r.model.validate() {
            o.violation = Some(format!("fitted model fails its own check: {e}"));
        }
    }
    o
}

/// `simulate`: a plan on a random route (or a random speed trace) tracked by a designed
/// controller on a (disturbed) plant.
pub fn sim(data: &[u8]) -> Outcome {
    let mut u = Unstructured::new(data);
    let u = &mut u;
    let which = u.int_in_range(0u8..=2).unwrap_or(0);
    let (plant, true_model) = match which {
        0 => (TruthPlant::truck(), PlantParams::truck().true_model()),
        1 => (TruthPlant::car(), PlantParams::car().true_model()),
        _ => {
            let m = model(u);
            let p = TruthPlant::Model(ModelPlant {
                model: m.clone(),
                input_limits: None,
            });
            (p, m)
        }
    };
    let mut m = true_model.clone();
    if coin(u, 0.3) {
        for th in &mut m.theta {
            if coin(u, 0.3) {
                *th *= factor(u);
            }
        }
    }
    let [lo, hi] = plant.input_limits();
    let ctl_opts = ControllerOptions {
        h: choose(u, &[0.1, 0.1, 0.05, 0.5, 1.0, 1e-3]),
        speed_min: choose(u, &[0.5, 0.0, 5.0]),
        speed_max: choose(u, &[30.0, 60.0, 1.0]),
        grid_points: choose(u, &[20, 2, 100]),
        input_min: coin(u, 0.8).then_some(if lo.is_finite() { lo } else { -1e4 }),
        input_max: coin(u, 0.8).then_some(if hi.is_finite() { hi } else { 1e4 }),
        anti_windup: coin(u, 0.8),
        use_slope: coin(u, 0.8),
        rho_u: choose(u, &[25.0, 1e-6, 1e6]),
        ..ControllerOptions::default()
    };
    let controller = match design_controller(&m, &ctl_opts) {
        Ok(c) => c,
        Err(e) => return Outcome::err(&e).mix(99),
    };
    let mut route = None;
    let reference = if coin(u, 0.6) {
        let mut r = route_of(u);
        // Keep it short: a closed loop costs per second simulated.
        let scale = 3000.0 / r.x.last().unwrap();
        if scale < 1.0 {
            for x in &mut r.x {
                *x *= scale;
            }
            for s in &mut r.stops {
                s.x *= scale;
            }
            r.time_windows.clear();
        }
        let limits = limits_of(u, &m);
        let spacing = (r.x.last().unwrap() / 200.0).max(10.0);
        let p = match plan::plan_speed(
            &r,
            &m,
            &PlanOptions {
                final_time: None,
                limits,
                spacing,
                ..PlanOptions::default()
            },
        ) {
            // At most 20 000 control steps: a closed loop costs per step.
            Ok(p) if p.status == PlanStatus::Optimal && p.final_time < 2e4 * controller.h => p,
            Ok(_) => return Outcome::default().mix(98),
            Err(e) => return Outcome::err(&e).mix(97),
        };
        let reference =
            Reference::from_plan(&p, &r, &m, controller.h, Some(choose(u, &[2.0, 0.0, 10.0])));
        route = Some(r);
        match reference {
            Ok(r) => r,
            Err(e) => return Outcome::err(&e).mix(96),
        }
    } else {
        let n = u.int_in_range(2usize..=60).unwrap_or(2);
        let dt = logu(u, 0.05, 10.0).min(2e4 * controller.h / n as f64);
        let vmax = logu(u, 0.1, 60.0);
        let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let v: Vec<f64> = (0..n).map(|_| vmax * unit(u)).collect();
        match Reference::from_speed(t, v, 0.0, None) {
            Ok(r) => r,
            Err(e) => return Outcome::err(&e).mix(95),
        }
    };
    let mut req = SimRequest::new(plant, m, controller, reference);
    req.route = route;
    if coin(u, 0.2) {
        req.dt = Some(choose(u, &[0.1, 0.01, 1.0, 0.0]));
    }
    if coin(u, 0.2) {
        req.substeps = choose(u, &[1, 10, 0, 1001]);
    }
    req.noise_speed = choose(u, &[0.0, 0.0, 0.05, 1.0]);
    req.seed = u64::from(u.int_in_range(0u8..=255).unwrap_or(0));
    if coin(u, 0.3) {
        req.disturbance = Disturbance {
            mass_factor: choose(u, &[0.9, 1.1, 0.1, 10.0]),
            extra_motor_lag: choose(u, &[0.0, 1.0, 10.0]),
            unknown_slope: coin(u, 0.5),
            ..Disturbance::default()
        };
    }
    let (mut o, tr) = result(simulate(&req), u64::from(which));
    if let Some(tr) = tr {
        o = o.mix(hash(
            serde_json::to_string(&tr.status)
                .unwrap_or_default()
                .trim_matches('"')
                .as_bytes(),
        ));
        o.success = tr.status == TraceStatus::Completed;
        let n = tr.t.len();
        let lens = [
            tr.x.len(),
            tr.v.len(),
            tr.u.len(),
            tr.power.len(),
            tr.energy.len(),
        ];
        if lens.iter().any(|&k| k != n) {
            o.violation = Some(format!("trace series of lengths {n}, {lens:?}"));
        }
    }
    o
}

/// (name, run, full executions, short executions, longest random input, dictionary)
pub fn all() -> Vec<super::driver::Target> {
    use super::driver::Target;
    const TEXT: &[&str] = &[
        "NaN",
        "nan",
        "inf",
        "-inf",
        "Infinity",
        "1e308",
        "1e309",
        "-1e-320",
        "-0",
        "0x10",
        ",,",
        "\"\"",
        "null",
        "true",
        "[]",
        "{}",
        "[[",
        "]]",
        ";",
        "\t",
        "1,5",
        "\n",
        "\r\n",
        "e",
        "t,v,u\n",
        "t_ms",
        "speed_kmh",
        "v_mph",
        "grade_pct",
        "slope_deg",
        "power_kW",
        "torque_Nm",
        "rpm",
        "elevation",
        "voltage",
        "current",
        "\"t\":[",
        "\"v\":",
        "{\"t\":0,\"v\":1,\"u\":2}",
        "x,speed_limit_kmh,slope\n",
        "0,50,0\n",
        "\"speedLimit\":",
        "\"stops\":[",
        "\"x\":[",
        "<trkpt lat=\"48.1\" lon=\"11.5\">",
        "</trkpt>",
        "<ele>500</ele>",
        "</trkseg><trkseg>",
        "<rtept lat=\"0\" lon=\"0\"/>",
        "<gpx>",
        "<!--",
        "&amp;",
        "<![CDATA[",
        "\"type\":\"Feature\"",
        "\"LineString\"",
        "\"MultiLineString\"",
        "\"coordinates\":[[11.5,48.1],[11.501,48.1]]",
        "[11.5,48.1,500]",
        "\"maxspeed\":\"50 mph\"",
        "\"maxspeed\":\"none\"",
        "\"maxspeed\":\"signals\"",
        "\"properties\":{}",
        "90",
        "-180",
        "180.0000001",
    ];
    vec![
        Target {
            name: "log",
            run: log,
            slow_ms: 2000.0,
            full_execs: 470_000,
            short_execs: 3_000,
            max_len: 512,
            fresh: 0.02,
            dictionary: TEXT,
        },
        Target {
            name: "route",
            run: route,
            slow_ms: 2000.0,
            full_execs: 470_000,
            short_execs: 3_000,
            max_len: 512,
            fresh: 0.02,
            dictionary: TEXT,
        },
        Target {
            name: "log_table",
            run: log_table,
            slow_ms: 2000.0,
            full_execs: 50_000,
            short_execs: 1_500,
            max_len: 1024,
            fresh: 0.2,
            dictionary: &[],
        },
        Target {
            name: "route_table",
            run: route_table,
            slow_ms: 2000.0,
            full_execs: 100_000,
            short_execs: 1_500,
            max_len: 1024,
            fresh: 0.2,
            dictionary: &[],
        },
        Target {
            name: "fit",
            run: fit,
            slow_ms: 10000.0,
            full_execs: 6_000,
            short_execs: 150,
            max_len: 256,
            fresh: 0.2,
            dictionary: &[],
        },
        Target {
            name: "plan",
            run: plan,
            slow_ms: 20000.0,
            full_execs: 50_000,
            short_execs: 1_500,
            max_len: 256,
            fresh: 0.2,
            dictionary: &[],
        },
        Target {
            name: "traffic",
            run: traffic,
            slow_ms: 30000.0,
            full_execs: 20_000,
            short_execs: 40,
            max_len: 256,
            fresh: 0.2,
            dictionary: &[],
        },
        Target {
            name: "sim",
            run: sim,
            slow_ms: 10000.0,
            full_execs: 15_000,
            short_execs: 300,
            max_len: 256,
            fresh: 0.2,
            dictionary: &[],
        },
    ]
}

// ---------------------------------------------------------------------------------------------
// Structured text: tables, GPX and GeoJSON written from the bytes, so that most inputs are
// well formed and the readers' numeric paths (units, decimal comma, repairs, checks) are
// reached; the mutation targets above cover the malformed ones.

/// A number as text: plausible, or with probability `p` a special spelling.
fn num(u: U, x: f64, comma: bool, p: f64) -> String {
    let s = if coin(u, p) {
        match u.int_in_range(0u8..=9).unwrap_or(0) {
            0 => String::new(),
            1 => "NaN".into(),
            2 => "inf".into(),
            3 => "1e400".into(),
            4 => "-0".into(),
            5 => "abc".into(),
            6 => format!("{x:e}"),
            7 => format!("{}", x * 1e6),
            8 => format!("{}", -x),
            _ => format!(" {x} "),
        }
    } else {
        format!("{}", (x * 1e4).round() / 1e4)
    };
    if comma {
        s.replace('.', ",")
    } else {
        s
    }
}

/// How often a cell or step is odd in one generated text.
fn noise(u: U) -> f64 {
    choose(u, &[0.0, 0.0, 1e-3, 0.01, 0.1])
}

fn pick_name(u: U, names: &[&'static str]) -> &'static str {
    choose(u, names)
}

/// Options for a generated text: the byte-per-option line of the mutation targets.
fn option_line(u: U, len: usize) -> Vec<u8> {
    (0..len).map(|_| u.arbitrary::<u8>().unwrap_or(0)).collect()
}

/// `parseLog` on a generated CSV or JSON log (and `inspectLog` on it).
pub fn log_table(data: &[u8]) -> Outcome {
    let mut u = Unstructured::new(data);
    let u = &mut u;
    let line = option_line(u, 12);
    let cols: Vec<(&str, u8)> = {
        let mut c = vec![
            (pick_name(u, &["t", "t_s", "time", "t_ms", "time_ms"]), 0u8),
            (
                pick_name(u, &["v", "v_mps", "speed", "speed_kmh", "v_mph"]),
                1,
            ),
            (
                pick_name(u, &["u", "force_N", "torque_Nm", "u_W", "u_kW", "input"]),
                2,
            ),
        ];
        for (names, kind) in [
            (
                &[
                    "alpha",
                    "slope",
                    "grade_pct",
                    "slope_deg",
                    "grade",
                    "alpha_rad",
                ][..],
                3u8,
            ),
            (&["power", "power_W", "power_kW", "batt_power_W"][..], 4),
            (&["voltage", "V", "batt_voltage_V"][..], 5),
            (&["current", "I", "batt_current_A"][..], 6),
            (&["elevation", "altitude_m", "elevation_m"][..], 7),
            (&["rpm", "eng_speed_rpm"][..], 8),
            (&["note", "x"][..], 9),
        ] {
            if coin(u, 0.25) {
                c.push((pick_name(u, names), kind));
            }
        }
        if coin(u, 0.05) {
            c.remove(u.int_in_range(0..=c.len() - 1).unwrap_or(0));
        }
        c
    };
    let n = u.int_in_range(0usize..=80).unwrap_or(0);
    let p = noise(u);
    let dt = choose(u, &[0.1, 1.0, 0.5, 1e-3, 0.05, 3.0]);
    let t0 = choose(u, &[0.0, 0.0, 1e9, -5.0, 3600.0]);
    let ms = |name: &str| name.ends_with("_ms");
    let mut t = t0;
    let mut v: f64 = 0.0;
    let mut z: f64 = 100.0;
    let rows: Vec<Vec<f64>> = (0..n)
        .map(|_| {
            t += if coin(u, p) {
                choose(u, &[0.0, -dt, dt * 100.0])
            } else if coin(u, 0.2) {
                dt * (0.5 + unit(u))
            } else {
                dt
            };
            v = (v + (unit(u) - 0.45) * 2.0).max(if coin(u, 0.05) { -0.5 } else { 0.0 });
            z += unit(u) - 0.5;
            cols.iter()
                .map(|&(name, kind)| match kind {
                    0 => {
                        if ms(name) {
                            t * 1000.0
                        } else {
                            t
                        }
                    }
                    1 => v,
                    2 => 2000.0 * (unit(u) - 0.3),
                    3 => 0.05 * (unit(u) - 0.5),
                    4 => 2e4 * (unit(u) - 0.3),
                    5 => 350.0 + 10.0 * unit(u),
                    6 => -50.0 * (unit(u) - 0.3),
                    7 => z.round(),
                    8 => 800.0 + 1500.0 * unit(u),
                    _ => unit(u),
                })
                .collect()
        })
        .collect();
    let form = u.int_in_range(0u8..=5).unwrap_or(0);
    let text = match form {
        0..=2 => {
            let (sep, comma) = match form {
                0 => (",", false),
                1 => (";", coin(u, 0.6)),
                _ => ("\t", coin(u, 0.3)),
            };
            let mut s = cols.iter().map(|c| c.0).collect::<Vec<_>>().join(sep);
            for r in &rows {
                s.push(if coin(u, 0.1) { '\r' } else { '\n' });
                if coin(u, 0.1) {
                    s.push('\n');
                }
                let cells: Vec<String> = r.iter().map(|&x| num(u, x, comma, p)).collect();
                s.push_str(&cells.join(sep));
            }
            if coin(u, 0.5) {
                s.push('\n');
            }
            s
        }
        3 | 4 => {
            // JSON: an object of arrays, or an array of row objects.
            let cell = |u: U, x: f64| {
                if coin(u, p) {
                    choose(u, &["null", "\"1.5\"", "1e400", "true"]).to_string()
                } else {
                    format!("{x}")
                }
            };
            if form == 3 {
                let body: Vec<String> = cols
                    .iter()
                    .enumerate()
                    .map(|(j, c)| {
                        let xs: Vec<String> = rows.iter().map(|r| cell(u, r[j])).collect();
                        format!("\"{}\":[{}]", c.0, xs.join(","))
                    })
                    .collect();
                format!("{{{}}}", body.join(","))
            } else {
                let body: Vec<String> = rows
                    .iter()
                    .map(|r| {
                        let f: Vec<String> = cols
                            .iter()
                            .zip(r)
                            .map(|(c, &x)| format!("\"{}\":{}", c.0, cell(u, x)))
                            .collect();
                        format!("{{{}}}", f.join(","))
                    })
                    .collect();
                format!("[{}]", body.join(","))
            }
        }
        _ => {
            let k = u.len();
            String::from_utf8_lossy(u.bytes(k).unwrap_or(&[])).into_owned()
        }
    };
    let mut input = line;
    input.retain(|&b| b != b'\n' && b != b'{');
    input.push(b'\n');
    input.extend_from_slice(text.as_bytes());
    if std::env::var_os("FUZZ_DEBUG").is_some() {
        eprintln!(
            "options {:?}\n{text}",
            log_options(&input[..input.len() - text.len() - 1])
        );
    }
    log(&input).mix(u64::from(form) << 40)
}

/// `parseRoute` on a generated CSV or JSON table, JSON segment form, GPX or GeoJSON text.
pub fn route_table(data: &[u8]) -> Outcome {
    let mut u = Unstructured::new(data);
    let u = &mut u;
    let line = option_line(u, 13);
    let n = u.int_in_range(0usize..=50).unwrap_or(0);
    let p = noise(u);
    let step = choose(u, &[10.0, 100.0, 1.0, 1e-3, 5000.0, 0.0]);
    let mut x: f64 = 0.0;
    let pts: Vec<(f64, f64, f64, f64)> = (0..n)
        .map(|i| {
            if i > 0 {
                x += if coin(u, p) {
                    choose(u, &[0.0, -step, step * 1e4])
                } else if coin(u, 0.2) {
                    step * (0.1 + 2.0 * unit(u))
                } else {
                    step
                };
            }
            let lim = if coin(u, p) {
                choose(u, &[0.0, 1e-3, 1e4])
            } else {
                choose(u, &[50.0, 80.0, 30.0, 130.0])
            };
            let slope = 0.03 * (unit(u) - 0.5);
            let ele = 100.0 + 20.0 * unit(u);
            (x, lim, slope, ele)
        })
        .collect();
    let form = u.int_in_range(0u8..=5).unwrap_or(0);
    let text = match form {
        0 => {
            let hx = pick_name(u, &["x", "x_m", "distance_m", "s", "position"]);
            let hl = pick_name(
                u,
                &[
                    "speed_limit_kmh",
                    "limit",
                    "v_max",
                    "speed_limit_mps",
                    "speedLimit",
                ],
            );
            let hs = pick_name(
                u,
                &[
                    "slope",
                    "grade_pct",
                    "slope_deg",
                    "grade",
                    "elevation",
                    "alpha",
                ],
            );
            let mut s = format!("{hx},{hl},{hs}");
            for &(x, l, a, e) in &pts {
                let third = if hs == "elevation" { e } else { a };
                s.push_str(&format!(
                    "\n{},{},{}",
                    num(u, x, false, p),
                    num(u, l, false, p),
                    num(u, third, false, p)
                ));
            }
            s
        }
        1 => {
            let f = |i: usize| -> Vec<String> {
                pts.iter()
                    .map(|p| [p.0, p.1 / 3.6, p.2][i].to_string())
                    .collect()
            };
            format!(
                "{{\"x\":[{}],\"speedLimit\":[{}],\"slope\":[{}]{}}}",
                f(0).join(","),
                f(1).join(","),
                f(2).join(","),
                if coin(u, 0.3) {
                    ",\"stops\":[100],\"startSpeed\":1"
                } else {
                    ""
                }
            )
        }
        2 => {
            let segs: Vec<String> = pts
                .iter()
                .map(|p| format!("{{\"from\":{},\"limitKmh\":{}}}", p.0, p.1))
                .collect();
            format!(
                "{{\"segments\":[{}],\"length\":{},\"slope\":{}}}",
                segs.join(","),
                x + choose(u, &[100.0, 0.0, -1.0]),
                if coin(u, 0.5) {
                    "0.01".to_string()
                } else {
                    "[[0,0],[500,0.02]]".to_string()
                }
            )
        }
        3 => {
            // GPX: x as metres north of 48°N 11°E, segments now and then, elevation optional.
            let deg = 1.0 / 111_132.0;
            let ele = coin(u, 0.7);
            let rte = coin(u, 0.2);
            let mut body = String::new();
            for (i, &(x, _, _, e)) in pts.iter().enumerate() {
                if !rte && i > 0 && coin(u, 0.05) {
                    body.push_str("</trkseg><trkseg>");
                }
                let lat = 48.0 + x * deg;
                let lon = 11.0 + 1e-5 * unit(u);
                let tag = if rte { "rtept" } else { "trkpt" };
                let e = if ele {
                    format!("<ele>{}</ele>", num(u, e, false, p))
                } else {
                    String::new()
                };
                body.push_str(&format!(
                    "<{tag} lat=\"{}\" lon=\"{lon}\">{e}</{tag}>\n",
                    num(u, lat, false, p)
                ));
            }
            if rte {
                format!("<gpx version=\"1.1\"><rte>{body}</rte></gpx>")
            } else {
                format!("<gpx version=\"1.1\"><trk><trkseg>{body}</trkseg></trk></gpx>")
            }
        }
        4 => {
            let deg = 1.0 / 111_132.0;
            let coords: Vec<String> = pts
                .iter()
                .map(|&(x, _, _, e)| format!("[11.0,{},{e}]", 48.0 + x * deg))
                .collect();
            let maxspeed = choose(
                u,
                &[
                    "\"50\"",
                    "\"50 mph\"",
                    "\"none\"",
                    "\"signals\"",
                    "30",
                    "\"\"",
                    "null",
                ],
            );
            let half = coords.len() / 2;
            let multi = coin(u, 0.3);
            let geometry = if multi {
                format!(
                    "{{\"type\":\"MultiLineString\",\"coordinates\":[[{}],[{}]]}}",
                    coords[..half].join(","),
                    coords[half..].join(",")
                )
            } else {
                format!(
                    "{{\"type\":\"LineString\",\"coordinates\":[{}]}}",
                    coords.join(",")
                )
            };
            format!(
                "{{\"type\":\"FeatureCollection\",\"features\":[{{\"type\":\"Feature\",\"properties\":{{\"maxspeed\":{maxspeed}}},\"geometry\":{geometry}}}]}}"
            )
        }
        _ => {
            let k = u.len();
            String::from_utf8_lossy(u.bytes(k).unwrap_or(&[])).into_owned()
        }
    };
    let mut input = line;
    input.retain(|&b| b != b'\n' && b != b'{');
    input.push(b'\n');
    input.extend_from_slice(text.as_bytes());
    if std::env::var_os("FUZZ_DEBUG").is_some() {
        eprintln!(
            "options {:?}\n{text}",
            route_options(&input[..input.len() - text.len() - 1])
        );
    }
    route(&input).mix(u64::from(form) << 40)
}
