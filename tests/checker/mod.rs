//! The independent checker of spatial plans (issue 17), shared by `tests/plan.rs` (where the
//! spatial must-show tests live) and `tests/stops.rs`.
//!
//! From the node positions x_j and node speeds w_j alone, with the route, the model's
//! coefficients and the limits, it recomputes what a spatial plan claims, by the formulation's
//! own definitions, without any planner code (it uses only [`Model::coefficient`],
//! [`Route::slope_at`] and [`Route::min_limit_on`]):
//!
//! ```text
//! τ_k = 2Δx_k/(w_k + w_{k+1}),  t_0 = 0, t_{k+1} = t_k + τ_k
//! a_k = (w_{k+1}² − w_k²)/(2Δx_k)                     (constant on the segment)
//! r_k = θ_1 + θ_v (w_k+w_{k+1})/2 + θ_v2 (w_k²+w_{k+1}²)/2 + θ_α α_k + θ_α2 α_k² + θ_aux τ_k/Δx_k
//! α_k = route slope at the segment midpoint
//! force/torque input: u_k = (a_k − r_k)/θ_u, W_k = c_P Δx_k u_k   (c_P = 1, or 1/R)
//! power input u/v:    W_k = Δx_k (a_k − r_k)/θ_P,  u_k = W_k/τ_k  (the mean power)
//! split u+/v, u-/v:   W_k = Δx_k (a_k − r_k)/θ^±,  u_k = W_k/τ_k
//! energy = Σ_k max(θ7 W_k, θ8 W_k)
//! ```
//!
//! and every limit, each *relative* to the limit's own scale: node speeds against the lower
//! limit in force on the two adjacent segments (with constant acceleration the speed is
//! monotone on a segment, so the node speeds bound the whole continuous profile), |a_k| ≤
//! v̇_lim, the input u_k in its window (scale max(|u_min|, |u_max|)), the mean mechanical power
//! W_k/τ_k in the power window (the quantity the formulation limits), Σ τ ≤ T_f, the start and
//! end speeds, rest at every stop, and every time window at the time its position is passed.
//! Drive-train losses (`model.losses`) are not part of any planner's objective and are not
//! checked here.
#![allow(dead_code)] // each test file uses a part

use ecodrive::data::Route;
use ecodrive::model::{InputKind, Model, Term};
use ecodrive::plan::{Limits, Plan};

/// The recomputation of one spatial plan.
#[derive(Debug, Clone)]
pub struct Check {
    /// Segment durations τ_k [s].
    pub tau: Vec<f64>,
    /// Node times [s].
    pub t: Vec<f64>,
    /// Segment accelerations a_k [m/s²].
    pub a: Vec<f64>,
    /// Segment inputs (unit of the model input).
    pub u: Vec<f64>,
    /// Wheel (input) work W_k [J].
    pub work: Vec<f64>,
    /// Battery energy Σ max(θ7 W, θ8 W) [J].
    pub energy: f64,
    /// Gross battery energy Σ |max(θ7 W, θ8 W)| [J] (the scale of a solver's tolerance).
    pub gross: f64,
    /// Largest relative violation of any limit (0 when every limit holds).
    pub worst: f64,
    /// What the largest violation is.
    pub worst_what: String,
}

impl Check {
    fn note(&mut self, v: f64, what: impl FnOnce() -> String) {
        if v > self.worst {
            self.worst = v;
            self.worst_what = what();
        }
    }
}

/// Segment physics of the spatial formulation for a model (coefficients read one by one).
#[derive(Debug, Clone, Copy)]
pub struct Segments {
    one: f64,
    v: f64,
    v2: f64,
    alpha: f64,
    alpha2: f64,
    aux: f64,
    /// Input coefficient θ_u (θ_P, or θ⁺) for traction, and θ⁻ for regeneration.
    plus: f64,
    minus: f64,
    /// 1/R for a torque, 1 for a force; `None` for a power input (u is the mean power).
    cp: Option<f64>,
    drive: f64,
    regen: f64,
}

/// One segment's recomputed quantities.
#[derive(Debug, Clone, Copy)]
pub struct Seg {
    /// Duration [s].
    pub tau: f64,
    /// Acceleration [m/s²].
    pub a: f64,
    /// Input.
    pub u: f64,
    /// Input work [J].
    pub work: f64,
    /// Mean mechanical power W/τ [W].
    pub power: f64,
    /// Battery energy [J].
    pub energy: f64,
}

impl Segments {
    /// The coefficients of `model` (θ of absent terms 0).
    pub fn of(model: &Model) -> Segments {
        let th = |t: Term| model.coefficient(t).unwrap_or(0.0);
        let (plus, minus, cp) = if let Some(p) = model.coefficient(Term::UPosOverV) {
            (p, th(Term::UNegOverV), None)
        } else if let Some(p) = model.coefficient(Term::UOverV) {
            (p, p, None)
        } else {
            let u = th(Term::U);
            let cp = match model.input {
                InputKind::Force => Some(1.0),
                InputKind::Torque { radius } => Some(1.0 / radius),
                InputKind::Power => None,
            };
            (u, u, cp)
        };
        Segments {
            one: th(Term::One),
            v: th(Term::V),
            v2: th(Term::V2),
            alpha: th(Term::Alpha),
            alpha2: th(Term::Alpha2),
            aux: th(Term::InvV),
            plus,
            minus,
            cp,
            drive: model.efficiency.drive,
            regen: model.efficiency.regen,
        }
    }

    /// Segment of length `dx`, slope `al`, from node speed `w0` to `w1`.
    #[inline]
    pub fn seg(&self, dx: f64, al: f64, w0: f64, w1: f64) -> Seg {
        let tau = 2.0 * dx / (w0 + w1);
        let a = (w1 * w1 - w0 * w0) / (2.0 * dx);
        let r = self.one
            + self.v * 0.5 * (w0 + w1)
            + self.v2 * 0.5 * (w0 * w0 + w1 * w1)
            + self.alpha * al
            + self.alpha2 * al * al
            + self.aux * tau / dx;
        let per_mass = dx * (a - r);
        let (u, work) = match self.cp {
            Some(cp) => {
                let u = (a - r) / self.plus;
                (u, cp * dx * u)
            }
            None => {
                let th = if per_mass >= 0.0 {
                    self.plus
                } else {
                    self.minus
                };
                let w = per_mass / th;
                (w / tau, w)
            }
        };
        let energy = (self.drive * work).max(self.regen * work);
        Seg {
            tau,
            a,
            u,
            work,
            power: work / tau,
            energy,
        }
    }
}

/// Largest relative violation of `val` against [lo, hi] with scale `s`.
fn outside(val: f64, lo: Option<f64>, hi: Option<f64>, s: f64) -> f64 {
    let mut w: f64 = 0.0;
    if let Some(h) = hi {
        w = w.max((val - h) / s);
    }
    if let Some(l) = lo {
        w = w.max((l - val) / s);
    }
    w
}

/// Scale of a limit window: max(|lo|, |hi|) (1 when neither is set).
fn scale(lo: Option<f64>, hi: Option<f64>) -> f64 {
    let s = lo.unwrap_or(0.0).abs().max(hi.unwrap_or(0.0).abs());
    if s > 0.0 {
        s
    } else {
        1.0
    }
}

/// Node index of position `p` in `x` (within 1 mm), if it is a node.
pub fn node_of(x: &[f64], p: f64) -> Option<usize> {
    x.iter().position(|&xj| (xj - p).abs() < 1e-3)
}

/// Checks node speeds `w` at positions `x` against the route, model, limits and T_f.
pub fn check(route: &Route, model: &Model, l: &Limits, tf: f64, x: &[f64], w: &[f64]) -> Check {
    let n = x.len() - 1;
    assert_eq!(w.len(), n + 1, "one speed per node");
    assert!(w.iter().all(|v| v.is_finite()), "non-finite node speed");
    let sp = Segments::of(model);
    let mut c = Check {
        tau: Vec::with_capacity(n),
        t: vec![0.0],
        a: Vec::with_capacity(n),
        u: Vec::with_capacity(n),
        work: Vec::with_capacity(n),
        energy: 0.0,
        gross: 0.0,
        worst: 0.0,
        worst_what: String::new(),
    };
    let vmax = route.speed_limit.iter().copied().fold(0.0, f64::max);
    let (us, ps) = (
        scale(l.input_min, l.input_max),
        scale(l.power_min, l.power_max),
    );
    for k in 0..n {
        let dx = x[k + 1] - x[k];
        assert!(dx > 0.0, "positions must increase");
        assert!(w[k] + w[k + 1] > 0.0, "segment {k} at rest at both ends");
        let al = route.slope_at(0.5 * (x[k] + x[k + 1]));
        let s = sp.seg(dx, al, w[k], w[k + 1]);
        c.tau.push(s.tau);
        c.t.push(c.t[k] + s.tau);
        c.a.push(s.a);
        c.u.push(s.u);
        c.work.push(s.work);
        c.energy += s.energy;
        c.gross += s.energy.abs();
        let acc = s.a.abs() / l.accel_max - 1.0;
        c.note(acc, || format!("segment {k}: |a| = {} m/s²", s.a.abs()));
        let du = outside(s.u, l.input_min, l.input_max, us);
        c.note(du, || format!("segment {k}: input {}", s.u));
        let dp = outside(s.power, l.power_min, l.power_max, ps);
        c.note(dp, || format!("segment {k}: mean power {} W", s.power));
    }
    for j in 0..=n {
        let before = (j > 0).then(|| route.min_limit_on(x[j - 1], x[j]));
        let after = (j < n).then(|| route.min_limit_on(x[j], x[j + 1]));
        let lim = before
            .into_iter()
            .chain(after)
            .fold(f64::INFINITY, f64::min);
        c.note(w[j] / lim - 1.0, || {
            format!("node {j} (x = {} m): speed {} > limit {lim}", x[j], w[j])
        });
        c.note(-w[j] / vmax, || {
            format!("node {j}: negative speed {}", w[j])
        });
    }
    let ends = [(0, route.start_speed), (n, route.end_speed)];
    for (j, v) in ends {
        c.note((w[j] - v).abs() / vmax, || {
            format!("node {j}: speed {} instead of the route's {v}", w[j])
        });
    }
    for s in route.stops.iter().map(|s| s.x) {
        match node_of(x, s) {
            Some(j) => c.note(w[j].abs() / vmax, || {
                format!("stop at {s} m: speed {}", w[j])
            }),
            None => c.note(f64::INFINITY, || format!("stop at {s} m is not a node")),
        }
    }
    let total = c.t[n];
    c.note(total / tf - 1.0, || format!("Σ τ = {total} s > T_f {tf} s"));
    for (i, win) in route.time_windows.iter().enumerate() {
        let Some(j) = node_of(x, win.x) else {
            c.note(f64::INFINITY, || {
                format!("window {i} at {} m is not a node", win.x)
            });
            continue;
        };
        let tj = c.t[j];
        if let Some(e) = win.earliest {
            c.note((e - tj) / tf, || {
                format!("window {i}: passed at {tj} s < {e} s")
            });
        }
        if let Some(lt) = win.latest {
            c.note((tj - lt) / tf, || {
                format!("window {i}: passed at {tj} s > {lt} s")
            });
        }
    }
    c
}

/// Checks a spatial plan: the recomputation of its node speeds, and that the plan's own
/// numbers (times, accelerations, inputs, mean speeds, energy) are the recomputed ones. Returns
/// the recomputation; panics with the first disagreement.
pub fn check_plan(route: &Route, model: &Model, l: &Limits, p: &Plan) -> Check {
    let w = p
        .node_speed
        .as_ref()
        .expect("a spatial plan has node speeds");
    let c = check(route, model, l, p.final_time, &p.x, w);
    let n = p.x.len() - 1;
    assert_eq!(p.t.len(), n + 1);
    let tf = p.final_time;
    let dt = (0..=n).map(|j| (p.t[j] - c.t[j]).abs()).fold(0.0, f64::max);
    assert!(dt <= 1e-9 * tf, "node times differ by {dt} s");
    let us = c.u.iter().map(|u| u.abs()).fold(1e-12, f64::max);
    for k in 0..n {
        let v = (p.x[k + 1] - p.x[k]) / c.tau[k];
        assert!(
            (p.v[k] - v).abs() <= 1e-9 * v,
            "segment {k}: v {} vs {v}",
            p.v[k]
        );
        assert!(
            (p.vdot[k] - c.a[k]).abs() <= 1e-9 * l.accel_max,
            "segment {k}: vdot {} vs {}",
            p.vdot[k],
            c.a[k]
        );
        assert!(
            (p.u[k] - c.u[k]).abs() <= 1e-9 * us,
            "segment {k}: u {} vs {}",
            p.u[k],
            c.u[k]
        );
    }
    let es = c.work.iter().map(|w| w.abs()).sum::<f64>().max(1.0);
    assert!(
        (p.energy - c.energy).abs() <= 1e-9 * es,
        "energy {} vs recomputed {}",
        p.energy,
        c.energy
    );
    c
}
