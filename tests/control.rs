//! The controller of paper sections 5.2–5.4: LQ PI design on the DARE, gain schedule,
//! anti-windup identity, feedforward, reference handling.

use ecodrive::control::{
    design_controller, design_point, feedforward, zoh, Controller, ControllerOptions,
    ControllerStatus, PiState, Reference,
};
use ecodrive::model::{Model, Term};
use ecodrive::sim::PlantParams;
use ecodrive::Error;
use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

fn truck() -> Model {
    PlantParams::truck().true_model()
}

fn car() -> Model {
    PlantParams::car().true_model()
}

fn truck_controller() -> Controller {
    design_controller(
        &truck(),
        &ControllerOptions {
            input_min: Some(-4000.0),
            input_max: Some(4000.0),
            ..Default::default()
        },
    )
    .unwrap()
}

#[test]
fn lq_design_is_schur_stable_with_positive_gains() {
    for model in [truck(), car()] {
        let c = design_controller(&model, &ControllerOptions::default()).unwrap();
        assert_eq!(c.status, ControllerStatus::Ok, "{}", c.message);
        assert_eq!(c.points.len(), 20);
        assert!((c.points[0].speed - 0.5).abs() < 1e-12);
        assert!((c.points[19].speed - 30.0).abs() < 1e-12);
        assert!(c.max_closed_loop_radius < 1.0);
        assert!(c.max_dare_residual < 1e-10, "{}", c.max_dare_residual);
        for p in &c.points {
            assert!(p.ok && p.kp > 0.0 && p.ki > 0.0, "{p:?}");
            assert!((p.ti - p.kp / p.ki).abs() < 1e-9 * p.ti);
            // Independent check of the closed loop A − BK with nalgebra's eigenvalues.
            let a = DMatrix::from_row_slice(2, 2, &[p.phi, 0.0, 1.0, 1.0]);
            let b = DMatrix::from_row_slice(2, 1, &[p.gamma, 0.0]);
            let k = DMatrix::from_row_slice(1, 2, &[p.kp, p.ki]);
            let rho = (&a - &b * &k)
                .complex_eigenvalues()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            assert!(
                rho < 1.0 && (rho - p.closed_loop_radius).abs() < 1e-9,
                "{rho}"
            );
            // The DARE gain is optimal: perturbing K raises the LQ cost from a unit state.
            let cost = |k: &DMatrix<f64>| {
                let mut x = DMatrix::from_row_slice(2, 1, &[1.0, 0.0]);
                let mut j = 0.0;
                for _ in 0..20_000 {
                    let u = -(k * &x)[(0, 0)];
                    j += x[(0, 0)].powi(2) + c.rho_i * x[(1, 0)].powi(2) + p.rho_u * u * u;
                    x = &a * &x + &b * u;
                }
                j
            };
            let j0 = cost(&k);
            for d in [0.9, 1.1] {
                let kp = DMatrix::from_row_slice(1, 2, &[p.kp * d, p.ki]);
                let ki = DMatrix::from_row_slice(1, 2, &[p.kp, p.ki * d]);
                assert!(cost(&kp) > j0 && cost(&ki) > j0);
            }
        }
    }
}

#[test]
fn input_weight_scaling_gives_the_same_bandwidth_for_torque_and_power() {
    let t = design_controller(&truck(), &ControllerOptions::default()).unwrap();
    let c = design_controller(&car(), &ControllerOptions::default()).unwrap();
    for (pt, pc) in t.points.iter().zip(&c.points) {
        // Feedback in acceleration units K_P·b agrees within 25 % although u differs in unit and
        // size (N·m vs W) and the car's b = 1/(m v) varies with speed; the remaining difference
        // is the power input's own damping a = −F/(m v) (measured 0.218 vs 0.280 at 2 m/s,
        // 0.252 vs 0.276 at 30 m/s).
        let (kt, kc) = (pt.kp * pt.b, pc.kp * pc.b);
        assert!((kt - kc).abs() < 0.25 * kt, "v {}: {kt} vs {kc}", pt.speed);
        assert!((pt.closed_loop_radius - pc.closed_loop_radius).abs() < 0.005);
    }
    // The dominant closed-loop pole e^{−s h}: s ≈ 0.14 rad/s (time constant ≈ 7 s) with the
    // default weights (measured radius 0.9860 for the truck at 15 m/s).
    let p = &t.points[10];
    let s = -p.closed_loop_radius.ln() / t.h;
    assert!(s > 0.1 && s < 0.2, "{s}");
}

#[test]
fn interpolated_gains_are_continuous_and_close_to_the_pointwise_design() {
    let c = design_controller(&car(), &ControllerOptions::default()).unwrap();
    for p in &c.points {
        let (kp, ki) = c.gains_at(p.speed);
        assert!((kp - p.kp).abs() < 1e-9 * p.kp && (ki - p.ki).abs() < 1e-9 * p.ki);
    }
    // Lipschitz continuity: no step larger than the steepest grid segment allows.
    let slope = c
        .points
        .windows(2)
        .map(|w| (w[1].kp - w[0].kp).abs() / (w[1].speed - w[0].speed))
        .fold(0.0, f64::max);
    let dv = 1e-3;
    let mut v = 0.0;
    while v < 31.0 {
        let (a, _) = c.gains_at(v);
        let (b, _) = c.gains_at(v + dv);
        assert!(
            (b - a).abs() <= slope * dv * (1.0 + 1e-9) + 1e-12,
            "jump at {v}"
        );
        v += 0.0371;
    }
    // Constant outside the grid, and between points within 10 % of the exact design there
    // (the car's gains vary ∝ v, the strongest nonlinearity of the schedule). Below
    // POWER_INPUT_MIN_SPEED = 1 m/s the power model has a kink (b = θ/max(v, 1)) that a
    // 1.55 m/s grid does not resolve: there the first segment is off by 51 % (measured at
    // 1.28 m/s); a finer grid (`grid` option) fixes it.
    assert_eq!(c.gains_at(-5.0), c.gains_at(0.5));
    assert_eq!(c.gains_at(100.0), c.gains_at(30.0));
    for w in c.points.windows(2).skip(1) {
        let vm = 0.5 * (w[0].speed + w[1].speed);
        let exact = design_point(&car(), vm, c.h, c.rho_i, c.rho_u);
        let (kp, ki) = c.gains_at(vm);
        assert!(
            (kp - exact.kp).abs() < 0.1 * exact.kp,
            "{vm}: {kp} vs {}",
            exact.kp
        );
        assert!((ki - exact.ki).abs() < 0.1 * exact.ki, "{vm}");
    }
    // NaN speed does not give NaN gains.
    let (a, b) = c.gains_at(f64::NAN);
    assert!(a.is_finite() && b.is_finite());
}

#[test]
fn zoh_matches_the_exact_solution_and_its_limit() {
    let (a, b, h) = (-0.3, 2.0, 0.1);
    let (phi, gamma) = zoh(a, b, h);
    // Δv(h) from Δv(0) = 1, Δu = 1: e^{ah} + b(e^{ah} − 1)/a, integrated by tiny Euler steps.
    let mut x = 1.0;
    let n = 1_000_000;
    for _ in 0..n {
        x += h / n as f64 * (a * x + b);
    }
    assert!((phi + gamma - x).abs() < 1e-6, "{} vs {x}", phi + gamma);
    let (p0, g0) = zoh(0.0, b, h);
    assert_eq!(p0, 1.0);
    assert!((g0 - b * h).abs() < 1e-15);
    let (_, g1) = zoh(1e-14, b, h);
    assert!((g1 - b * h).abs() < 1e-12);
}

#[test]
fn anti_windup_form_equals_the_plain_pi_when_unsaturated() {
    // The paper's identity K_P/(1 − F_s) = F_PI, checked on the implementation: with no active
    // limit the anti-windup controller and the plain discrete PI Δu_k = K_P e_k + K_I Σ_{l<k} e_l
    // give the same Δu sequence, also with gains that change every step (scheduling).
    let c = truck_controller();
    let mut rng = ChaCha12Rng::seed_from_u64(42);
    let (mut aw, mut pi) = (PiState::default(), PiState::default());
    let mut max_diff = 0.0f64;
    let mut max_du = 0.0f64;
    for k in 0..5000 {
        let e: f64 = rng.random_range(-1.0..1.0);
        let vr = 15.0 + 10.0 * (k as f64 * 0.01).sin();
        let (kp, ki) = c.gains_at(vr);
        let ur = 1000.0 * (k as f64 * 0.003).cos();
        let a = aw.step(e, kp, ki, ur, f64::NEG_INFINITY, f64::INFINITY, true);
        let p = pi.step(e, kp, ki, ur, f64::NEG_INFINITY, f64::INFINITY, false);
        max_diff = max_diff.max((a.du - p.du).abs());
        max_du = max_du.max(a.du.abs());
    }
    assert!(max_du > 100.0);
    assert!(max_diff <= 1e-12 * max_du, "{max_diff} vs {max_du}");

    // Constant gains: both equal the textbook positional PI exactly (to rounding).
    let (kp, ki) = c.gains_at(12.0);
    let mut aw = PiState::default();
    let mut integ = 0.0;
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for _ in 0..5000 {
        let e: f64 = rng.random_range(-2.0..2.0);
        let direct = kp * e + ki * integ;
        let a = aw.step(e, kp, ki, 0.0, -1e12, 1e12, true);
        worst = worst.max((a.du - direct).abs());
        scale = scale.max(direct.abs());
        integ += e;
    }
    assert!(worst < 1e-12 * scale, "{worst} vs {scale}");
}

#[test]
fn anti_windup_state_stays_bounded_under_saturation() {
    let c = truck_controller();
    let (kp, ki) = c.gains_at(15.0);
    let (mut aw, mut pi) = (PiState::default(), PiState::default());
    for _ in 0..10_000 {
        let a = aw.step(5.0, kp, ki, 500.0, -4000.0, 4000.0, true);
        let p = pi.step(5.0, kp, ki, 500.0, -4000.0, 4000.0, false);
        assert_eq!(a.u_sat, 4000.0);
        assert_eq!(p.u_sat, 4000.0);
    }
    // F_s low-passes the applied feedback u^s − u^r = 3500: the state converges to it.
    assert!((aw.integral - 3500.0).abs() < 1.0, "{}", aw.integral);
    // The plain integral has wound up to K_I Σ e.
    assert!((pi.integral - ki * 5.0 * 10_000.0).abs() < 1e-6 * pi.integral);
    assert!(pi.integral > 100.0 * aw.integral);
}

#[test]
fn feedforward_inverts_the_model_and_respects_options() {
    let m = truck();
    let u = feedforward(&m, 15.0, 0.3, 0.02, true, f64::NEG_INFINITY, f64::INFINITY);
    assert!((m.accel(u, 15.0, 0.02) - 0.3).abs() < 1e-12);
    let flat = feedforward(&m, 15.0, 0.3, 0.0, true, f64::NEG_INFINITY, f64::INFINITY);
    let off = feedforward(&m, 15.0, 0.3, 0.02, false, f64::NEG_INFINITY, f64::INFINITY);
    assert_eq!(flat, off);
    // Uphill needs more torque: m g R α ≈ 40000·9.81·0.1·0.02 = 785 N·m.
    assert!((u - flat - 40_000.0 * 9.81 * 0.1 * 0.02).abs() < 1e-6);
    // A model without slope terms ignores α.
    let ns = Model::new(
        vec![Term::U, Term::One, Term::V2],
        m.theta[..3].to_vec(),
        m.input,
    )
    .unwrap();
    let a = feedforward(&ns, 15.0, 0.3, 0.05, true, -1e9, 1e9);
    assert_eq!(a, feedforward(&ns, 15.0, 0.3, 0.0, true, -1e9, 1e9));
    // Clamped to the input limits.
    assert_eq!(
        feedforward(&m, 15.0, 5.0, 0.0, true, -4000.0, 4000.0),
        4000.0
    );
    assert_eq!(
        feedforward(&m, 15.0, -5.0, 0.0, true, -4000.0, 4000.0),
        -4000.0
    );
}

#[test]
fn reference_sampling_and_planned_energy() {
    let t: Vec<f64> = (0..=100).map(|k| k as f64 * 0.5).collect();
    let v: Vec<f64> = t.iter().map(|&t| 10.0 + 0.1 * t).collect();
    let r = Reference::from_speed(t, v, 5.0, None).unwrap();
    // x = 5 + 10 t + 0.05 t² exactly under the trapezoid rule for a linear v.
    assert!((r.x[100] - (5.0 + 500.0 + 0.05 * 2500.0)).abs() < 1e-9);
    assert!(r.vdot.iter().all(|a| (a - 0.1).abs() < 1e-12));
    let mut cur = 0;
    let mut fresh_equal = true;
    for k in 0..400 {
        let tt = -1.0 + k as f64 * 0.13;
        let p = r.sample(tt, &mut cur);
        let mut c0 = 0;
        fresh_equal &= p == r.sample(tt, &mut c0);
        let te = tt.clamp(0.0, 50.0);
        assert!((p.v - (10.0 + 0.1 * te)).abs() < 1e-9, "{tt}");
    }
    assert!(fresh_equal);
    // Going back in time with a stale cursor still works.
    let mut cur = 90;
    assert!((r.sample(1.0, &mut cur).v - 10.1).abs() < 1e-12);
    // Planned energy at constant speed on flat road: η·F·v·T with F = m(c_r g + drag).
    let t: Vec<f64> = (0..=1000).map(|k| k as f64 * 0.1).collect();
    let r = Reference::from_speed(t, vec![20.0; 1001], 0.0, None).unwrap();
    let m = truck();
    let p = PlantParams::truck();
    let force = p.mass * p.rolling_resistance * p.gravity
        + 0.5 * p.air_density * p.drag_coefficient * p.frontal_area * 400.0;
    let expect = 1.1 * force * 20.0 * 100.0;
    assert!((r.planned_energy(&m, true) - expect).abs() < 1e-9 * expect);
}

#[test]
fn bad_design_options_name_the_field() {
    let m = truck();
    let field = |o: ControllerOptions| match design_controller(&m, &o) {
        Err(Error::InvalidOption { field, .. }) => field,
        other => panic!("expected an error, got {other:?}"),
    };
    let d = ControllerOptions::default;
    assert_eq!(field(ControllerOptions { h: 0.0, ..d() }), "h");
    assert_eq!(field(ControllerOptions { h: f64::NAN, ..d() }), "h");
    assert_eq!(field(ControllerOptions { rho_u: 0.0, ..d() }), "rhoU");
    assert_eq!(field(ControllerOptions { rho_i: -1.0, ..d() }), "rhoI");
    assert_eq!(
        field(ControllerOptions {
            grid_points: 1,
            ..d()
        }),
        "gridPoints"
    );
    assert_eq!(
        field(ControllerOptions {
            speed_max: 0.1,
            ..d()
        }),
        "speedMax"
    );
    assert_eq!(
        field(ControllerOptions {
            grid: Some(vec![1.0, 1.0]),
            ..d()
        }),
        "grid"
    );
    assert_eq!(
        field(ControllerOptions {
            input_min: Some(10.0),
            input_max: Some(5.0),
            ..d()
        }),
        "inputMax"
    );
    let mut bad = m.clone();
    bad.theta[0] = 0.0;
    assert!(matches!(
        design_controller(&bad, &d()),
        Err(Error::InvalidModel { .. })
    ));
    // Without integral weight the integral state is not detectable: rejected.
    assert_eq!(field(ControllerOptions { rho_i: 0.0, ..d() }), "rhoI");
}

#[test]
fn options_and_controller_cross_to_js_as_camel_case() {
    let o: ControllerOptions = serde_json::from_str(r#"{"rhoU": 10, "inputMax": 4000}"#).unwrap();
    assert_eq!(o.rho_u, 10.0);
    assert_eq!(o.input_max, Some(4000.0));
    assert_eq!(o.h, 0.1);
    assert!(serde_json::from_str::<ControllerOptions>(r#"{"rho_u": 10}"#).is_err());
    let c = truck_controller();
    let js = serde_json::to_string(&c).unwrap();
    assert!(js.contains("\"tiSeconds\"") && js.contains("\"closedLoopRadius\""));
    let back: Controller = serde_json::from_str(&js).unwrap();
    assert_eq!(back, c);
}

#[test]
fn lag_inversion_reaches_the_next_delivered_input_exactly() {
    use ecodrive::control::invert_input_lag;
    let (lag, dt) = (1.0, 0.1);
    for &(u0, u1) in &[(0.0, 100.0), (2000.0, 1500.0), (-300.0, -300.0)] {
        let u = invert_input_lag(u0, u1, lag, dt);
        // Exact response of T u̇_m = u − u_m under a held u.
        let um = u + (u0 - u) * (-dt / lag).exp();
        assert!((um - u1).abs() < 1e-9 * (1.0 + u1.abs()), "{um} vs {u1}");
    }
    assert_eq!(invert_input_lag(1.0, 2.0, 0.0, dt), 2.0);
    assert_eq!(invert_input_lag(1.0, 2.0, f64::NAN, dt), 2.0);
}

#[test]
fn reference_builder_rejects_bad_input_without_panicking() {
    use ecodrive::data::Route;
    let t = vec![0.0, 1.0, 2.0];
    assert!(matches!(
        Reference::from_speed(t.clone(), vec![1.0, 2.0], 0.0, None),
        Err(Error::InvalidOption { ref field, .. }) if field == "reference.v"
    ));
    assert!(matches!(
        Reference::from_speed(vec![0.0, 1.0, 1.0], vec![1.0; 3], 0.0, None),
        Err(Error::NonIncreasingTime { row: 3, .. })
    ));
    assert!(matches!(
        Reference::from_speed(t.clone(), vec![1.0, -1.0, 1.0], 0.0, None),
        Err(Error::OutOfRange { row: 2, .. })
    ));
    let ragged = Route::from_rest(vec![0.0, 10.0], vec![10.0, 10.0], vec![0.0]);
    assert!(matches!(
        Reference::from_speed(t, vec![1.0; 3], 0.0, Some(&ragged)),
        Err(Error::InvalidRoute { .. })
    ));
    let empty = Reference {
        t: vec![],
        x: vec![],
        v: vec![],
        vdot: vec![],
        alpha: vec![],
    };
    let mut c = 0;
    assert_eq!(empty.sample(1.0, &mut c).v, 0.0);
    assert_eq!(empty.planned_energy(&truck(), true), 0.0);
}
