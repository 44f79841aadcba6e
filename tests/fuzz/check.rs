//! The fuzz targets' own check of a plan reported `optimal`: written here from the spatial
//! formulation's definitions (node speeds w_j, constant acceleration per segment), with its
//! own route lookups, so that it shares no code with the planner (nor with `tests/checker`).
//!
//! ```text
//! τ_k = 2Δx_k/(w_k + w_{k+1}),  t_{k+1} = t_k + τ_k,  a_k = (w_{k+1}² − w_k²)/(2Δx_k)
//! r_k = Σ_{non-input terms} θ_i φ̄_i,  φ̄: 1 → 1, v → (w_k+w_{k+1})/2, v² → (w_k²+w_{k+1}²)/2,
//!       α → α_k, α² → α_k², 1/v → τ_k/Δx_k          (α_k = route slope at the midpoint)
//! force/torque: u_k = (a_k − r_k)/θ_u, W_k = c Δx_k u_k (c = 1 or 1/R), P_k = W_k/τ_k
//! power u/v, split u±/v: W_k = Δx_k (a_k − r_k)/θ (θ⁺ or θ⁻ by the sign), u_k = P_k = W_k/τ_k
//! ```
//!
//! Every limit relative to its own scale, within `TOL`: 0 ≤ w_j ≤ the least limit in force on
//! the adjacent segments, w at the start, end and every stop, |a_k| ≤ accelMax, u_k and P_k in
//! their windows, Σ τ ≤ T_f, every time window; the plan's node times agree with Σ τ.

use ecodrive::data::Route;
use ecodrive::model::{InputKind, Model, Term};
use ecodrive::plan::{Limits, Plan};

/// Relative tolerance of every check (the interior-point method stops at a scaled residual
/// of 1e-8, or 1e-5 when it stalls: `IpmSettings::tolerance_reduced`).
pub const TOL: f64 = 2e-5;

fn slope_at(r: &Route, p: f64) -> f64 {
    let n = r.x.len();
    if p <= r.x[0] {
        return r.slope[0];
    }
    for i in 0..n - 1 {
        if p <= r.x[i + 1] {
            let w = (p - r.x[i]) / (r.x[i + 1] - r.x[i]);
            return r.slope[i] + w * (r.slope[i + 1] - r.slope[i]);
        }
    }
    r.slope[n - 1]
}

/// The least limit in force anywhere on the open interval (a, b): sign i applies on
/// [x_i, x_{i+1}) (the last from its point on).
fn limit_on(r: &Route, a: f64, b: f64) -> f64 {
    let n = r.x.len();
    let mut lim = f64::INFINITY;
    for i in 0..n {
        let start = r.x[i];
        let end = if i + 1 < n { r.x[i + 1] } else { f64::INFINITY };
        if start < b && end > a {
            lim = lim.min(r.speed_limit[i]);
        }
    }
    lim
}

fn theta(m: &Model, t: Term) -> f64 {
    m.terms
        .iter()
        .position(|&x| x == t)
        .map_or(0.0, |i| m.theta[i])
}

/// The first violated limit of an `optimal` plan, in words; `None` when all hold.
pub fn violation(route: &Route, model: &Model, l: &Limits, p: &Plan) -> Option<String> {
    let Some(w) = p.node_speed.as_ref() else {
        return Some("an optimal spatial plan without node speeds".into());
    };
    let x = &p.x;
    let n = x.len().checked_sub(1)?;
    if n == 0 || w.len() != n + 1 || p.t.len() != n + 1 {
        return Some(format!(
            "{} nodes, {} node speeds, {} times",
            x.len(),
            w.len(),
            p.t.len()
        ));
    }
    let length = *route.x.last().unwrap();
    if x[0] != 0.0 || (x[n] - length).abs() > 1e-9 * length.max(1.0) {
        return Some(format!(
            "nodes span {} … {} m, route {length} m",
            x[0], x[n]
        ));
    }
    let vmax = route.speed_limit.iter().copied().fold(0.0, f64::max);
    let tf = p.final_time;
    let split = model.terms.contains(&Term::UPosOverV);
    let power_form = split || model.terms.contains(&Term::UOverV);
    let (plus, minus) = if split {
        (theta(model, Term::UPosOverV), theta(model, Term::UNegOverV))
    } else if power_form {
        let t = theta(model, Term::UOverV);
        (t, t)
    } else {
        let t = theta(model, Term::U);
        (t, t)
    };
    let c = match model.input {
        InputKind::Force => 1.0,
        InputKind::Torque { radius } => 1.0 / radius,
        InputKind::Power => 1.0,
    };
    let scale = |lo: Option<f64>, hi: Option<f64>| {
        let s = lo.unwrap_or(0.0).abs().max(hi.unwrap_or(0.0).abs());
        if s > 0.0 {
            s
        } else {
            1.0
        }
    };
    let (us, ps) = (
        scale(l.input_min, l.input_max),
        scale(l.power_min, l.power_max),
    );
    let outside = |v: f64, lo: Option<f64>, hi: Option<f64>, s: f64| {
        let mut d: f64 = 0.0;
        if let Some(h) = hi {
            d = d.max((v - h) / s);
        }
        if let Some(lo) = lo {
            d = d.max((lo - v) / s);
        }
        d
    };
    let mut t = 0.0;
    let mut times = vec![0.0];
    for k in 0..n {
        let dx = x[k + 1] - x[k];
        if dx.is_nan() || dx <= 0.0 {
            return Some(format!("nodes {k}, {} do not increase", k + 1));
        }
        let (w0, w1) = (w[k], w[k + 1]);
        if (w0 + w1).is_nan() || w0 + w1 <= 0.0 {
            return Some(format!("segment {k} at rest at both ends"));
        }
        let tau = 2.0 * dx / (w0 + w1);
        let a = (w1 * w1 - w0 * w0) / (2.0 * dx);
        let al = slope_at(route, 0.5 * (x[k] + x[k + 1]));
        let mut r = 0.0;
        for (i, &term) in model.terms.iter().enumerate() {
            let phi = match term {
                Term::One => 1.0,
                Term::V => 0.5 * (w0 + w1),
                Term::V2 => 0.5 * (w0 * w0 + w1 * w1),
                Term::Alpha => al,
                Term::Alpha2 => al * al,
                Term::InvV => tau / dx,
                Term::U | Term::UOverV | Term::UPosOverV | Term::UNegOverV => 0.0,
            };
            r += model.theta[i] * phi;
        }
        let (u, power) = if power_form {
            let th = if a - r >= 0.0 { plus } else { minus };
            let work = dx * (a - r) / th;
            (work / tau, work / tau)
        } else {
            let u = (a - r) / plus;
            (u, c * dx * u / tau)
        };
        if a.abs() > l.accel_max * (1.0 + TOL) {
            return Some(format!(
                "segment {k} ({} … {} m): |a| = {} > accelMax {}",
                x[k],
                x[k + 1],
                a.abs(),
                l.accel_max
            ));
        }
        let du = outside(u, l.input_min, l.input_max, us);
        if du > TOL {
            return Some(format!(
                "segment {k}: input {u} outside [{:?}, {:?}] by {du:.3e} relative",
                l.input_min, l.input_max
            ));
        }
        let dp = outside(power, l.power_min, l.power_max, ps);
        if dp > TOL {
            return Some(format!(
                "segment {k}: mean power {power} W outside [{:?}, {:?}] by {dp:.3e} relative",
                l.power_min, l.power_max
            ));
        }
        t += tau;
        times.push(t);
    }
    for j in 0..=n {
        let mut lim = f64::INFINITY;
        if j > 0 {
            lim = lim.min(limit_on(route, x[j - 1], x[j]));
        }
        if j < n {
            lim = lim.min(limit_on(route, x[j], x[j + 1]));
        }
        if w[j] > lim * (1.0 + TOL) || w[j] < -TOL * vmax {
            return Some(format!(
                "node {j} (x = {} m): speed {} outside [0, {lim}]",
                x[j], w[j]
            ));
        }
    }
    for (j, v, what) in [(0, route.start_speed, "start"), (n, route.end_speed, "end")] {
        if (w[j] - v).abs() > TOL * vmax {
            return Some(format!("{what} speed {} instead of {v}", w[j]));
        }
    }
    // The node at position p: the nearest, within rounding (a grid node can lie millimetres
    // from a stop: found as a false alarm of this check).
    let node = |p: f64| {
        let j = (0..=n).min_by(|&a, &b| (x[a] - p).abs().total_cmp(&(x[b] - p).abs()))?;
        ((x[j] - p).abs() <= 1e-9 * length.max(1.0)).then_some(j)
    };
    // Plain stops only (the targets give no dwell or timetable): rest at the node.
    for s in route.stops.iter().map(|s| s.x) {
        match node(s) {
            Some(j) if w[j].abs() <= TOL * vmax => {}
            Some(j) => return Some(format!("stop at {s} m: speed {}", w[j])),
            None => return Some(format!("stop at {s} m is not a node")),
        }
    }
    if t > tf * (1.0 + TOL) {
        return Some(format!("Σ τ = {t} s > finalTime {tf} s"));
    }
    for (j, (&mine, &theirs)) in times.iter().zip(&p.t).enumerate() {
        if (mine - theirs).abs() > 1e-9 * t.max(1e-300) + 1e-12 {
            return Some(format!("node {j}: time {theirs} s, Σ τ gives {mine} s"));
        }
    }
    for (i, win) in route.time_windows.iter().enumerate() {
        let Some(j) = node(win.x) else {
            return Some(format!("time window {i} at {} m is not a node", win.x));
        };
        let tj = times[j];
        if let Some(e) = win.earliest {
            if tj < e - TOL * tf {
                return Some(format!("time window {i}: passed at {tj} s before {e} s"));
            }
        }
        if let Some(lt) = win.latest {
            if tj > lt + TOL * tf {
                return Some(format!("time window {i}: passed at {tj} s after {lt} s"));
            }
        }
    }
    None
}
