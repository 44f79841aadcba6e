//! A fitted model as the simulated vehicle (`TruthPlant::Model`): the closed loop on the vehicle
//! the user's log describes, not on a built-in truth plant.

use ecodrive::control::{design_controller, ControllerOptions, Reference};
use ecodrive::data::{Log, Route};
use ecodrive::estimate::fit_ev;
use ecodrive::model::Model;
use ecodrive::plan::{minimum_time, plan_speed, Limits, Plan, PlanOptions, PlanStatus};
use ecodrive::presets::{self, CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX};
use ecodrive::sim::{
    simulate, ModelPlant, PlantParams, SimRequest, Trace, TraceStatus, TruthPlant,
};

/// Case A's route with its slope removed: the truck's physics (sin α, c_r cos α) and its
/// small-angle model agree exactly only on the flat.
fn flat_route() -> Route {
    let mut r = presets::case_a_route();
    r.slope.iter_mut().for_each(|a| *a = 0.0);
    r
}

/// The spatial plan at `final_time` on a `spacing` grid (the defaults otherwise).
fn plan_at(route: &Route, model: &Model, limits: Limits, final_time: f64, spacing: f64) -> Plan {
    let opts = PlanOptions {
        final_time: Some(final_time),
        limits,
        spacing,
        ..Default::default()
    };
    plan_speed(route, model, &opts).unwrap()
}

fn run(plant: TruthPlant, model: &Model, reference: &Reference, route: &Route, mf: f64) -> Trace {
    let opts = ControllerOptions {
        input_min: Some(-CASE_A_INPUT_MAX),
        input_max: Some(CASE_A_INPUT_MAX),
        ..Default::default()
    };
    let ctrl = design_controller(model, &opts).unwrap();
    let mut req = SimRequest::new(plant, model.clone(), ctrl, reference.clone());
    req.route = Some(route.clone());
    req.disturbance.mass_factor = mf;
    req.disturbance.extra_motor_lag = 0.3;
    simulate(&req).unwrap()
}

/// The truck's own model as a plant is the truck: on a flat route the two closed loops are the
/// same trajectory (the folded physics and the model's forward equation differ only in
/// rounding), with a mass factor and an extra lag applied to both by their own rules.
#[test]
fn the_trucks_model_as_plant_drives_like_the_truck() {
    let route = flat_route();
    let truck = PlantParams::truck();
    let model = truck.true_model();
    let limits = Limits::symmetric(CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX);
    let tmin = minimum_time(&route, &model, &limits, 20.0).unwrap().time;
    let plan = plan_at(&route, &model, limits, 1.05 * tmin, 20.0);
    assert_eq!(plan.status, PlanStatus::Optimal);
    let reference = Reference::from_plan(&plan, &route, &model, 0.1, None).unwrap();
    for mf in [1.0, 1.25] {
        let a = run(TruthPlant::Physical(truck), &model, &reference, &route, mf);
        let plant = TruthPlant::Model(ModelPlant {
            model: model.clone(),
            input_limits: None,
        });
        let b = run(plant, &model, &reference, &route, mf);
        assert_eq!(a.status, TraceStatus::Completed);
        assert_eq!(a.t.len(), b.t.len(), "mass factor {mf}");
        let rel = (a.metrics.energy / b.metrics.energy - 1.0).abs();
        assert!(rel < 1e-9, "mass factor {mf}: energy differs by {rel:e}");
        let dv =
            a.v.iter()
                .zip(&b.v)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max);
        assert!(dv < 1e-8, "mass factor {mf}: speeds differ by {dv:e} m/s");
        // The mass factor does change the trajectory (the test would pass for a plant that
        // ignored it otherwise).
        if mf != 1.0 {
            let c = run(TruthPlant::Physical(truck), &model, &reference, &route, 1.0);
            assert!((c.metrics.energy / a.metrics.energy - 1.0).abs() > 0.02);
        }
    }
}

/// The user's flow on a real battery-electric log: fit the EV preset on the MOTIVES expressway
/// log, plan on the real-car route, and drive the plan on the fitted vehicle. The closed loop's
/// battery energy, integrated from the model's own energy model along the simulated motion,
/// agrees with the plan's within 5 % (the page's warning threshold), the limit is kept within
/// 2 km/h and the feedback does little of the work. Without the drive-train losses in the plan's
/// energy the two differ by 17 %.
#[test]
fn a_fitted_ev_as_plant_realises_its_plan() {
    let text =
        std::fs::read_to_string("data/logs/bev_motives_road_027_expressway_2hz.csv").unwrap();
    let log = Log::parse(&text, &presets::car_log_options(false)).unwrap();
    let fit = fit_ev(&log, &presets::car_real_preset()).unwrap();
    let model = fit.model;
    let route = presets::case_real_route();
    let (pmin, pmax) = presets::CASE_REAL_POWER;
    let limits = Limits {
        accel_max: presets::CASE_B_ACCEL_MAX,
        input_min: Some(pmin),
        input_max: Some(pmax),
        power_min: Some(pmin),
        power_max: Some(pmax),
    };
    let tmin = minimum_time(&route, &model, &limits, 10.0).unwrap().time;
    let plan = plan_at(&route, &model, limits, 1.1 * tmin, 10.0);
    assert_eq!(plan.status, PlanStatus::Optimal);
    // The losses are booked after the optimisation: the lossless model plans the same speeds,
    // and its energy is the plan's less the loss energy.
    let loss = plan
        .loss_energy
        .expect("the EV preset fits drive-train losses");
    assert!(
        loss > 0.02 * plan.energy,
        "loss energy {loss} J of {} J",
        plan.energy
    );
    let mut lossless = model.clone();
    lossless.losses = None;
    let plain = plan_at(&route, &lossless, limits, 1.1 * tmin, 10.0);
    assert_eq!(plain.loss_energy, None);
    assert!((plain.energy - (plan.energy - loss)).abs() < 1e-9 * plan.energy);
    let ctrl = design_controller(
        &model,
        &ControllerOptions {
            input_min: Some(pmin),
            input_max: Some(pmax),
            ..Default::default()
        },
    )
    .unwrap();
    let reference = Reference::from_plan(&plan, &route, &model, ctrl.h, None).unwrap();
    let plant = TruthPlant::Model(ModelPlant {
        model: model.clone(),
        input_limits: Some([pmin, pmax]),
    });
    let mut req = SimRequest::new(plant, model.clone(), ctrl, reference);
    req.route = Some(route.clone());
    let tr = simulate(&req).unwrap();
    assert_eq!(tr.status, TraceStatus::Completed);
    let m = &tr.metrics;
    let err = m.energy / plan.energy - 1.0;
    assert!(
        err.abs() < 0.035,
        "realised {} J vs planned {} J",
        m.energy,
        plan.energy
    );
    assert!(
        m.max_limit_excess < 2.0 / 3.6,
        "{} m/s over",
        m.max_limit_excess
    );
    assert!(
        m.feedback_share < 0.2,
        "feedback share {}",
        m.feedback_share
    );
    assert!(
        (m.distance - route.length()).abs() < 5.0,
        "{} m",
        m.distance
    );
}

/// Bad model plants are errors naming the field, never a panic.
#[test]
fn a_bad_model_plant_is_an_error() {
    let model = PlantParams::truck().true_model();
    let reference =
        Reference::from_speed(vec![0.0, 1.0, 2.0], vec![0.0, 1.0, 1.0], 0.0, None).unwrap();
    let ctrl = design_controller(&model, &ControllerOptions::default()).unwrap();
    let plant = TruthPlant::Model(ModelPlant {
        model: model.clone(),
        input_limits: Some([10.0, -10.0]),
    });
    let e = simulate(&SimRequest::new(
        plant,
        model.clone(),
        ctrl.clone(),
        reference.clone(),
    ))
    .unwrap_err();
    assert!(e.to_string().contains("plant.inputLimits"), "{e}");
    let mut broken = model.clone();
    broken.theta[0] = f64::NAN;
    let plant = TruthPlant::Model(ModelPlant {
        model: broken,
        input_limits: None,
    });
    assert!(simulate(&SimRequest::new(plant, model, ctrl, reference)).is_err());
}

/// A plan that ends a sliver (1e-7 s) after a control step: its reference ends at the plan's
/// end without a sliver of an interval, so the smoothed v̇ stays within the plan's limits
/// (the page found `OUT_OF_RANGE reference.vdot` = −1.6e5 m/s² here).
#[test]
fn a_plan_ending_just_after_a_step_gives_a_smooth_reference() {
    let route = flat_route();
    let model = PlantParams::truck().true_model();
    let limits = Limits::symmetric(CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX);
    let tmin = minimum_time(&route, &model, &limits, 20.0).unwrap().time;
    for sliver in [0.0, 1e-7, 0.03, 0.07] {
        let tf = (1.1 * tmin / 0.1).round() * 0.1 + sliver;
        let plan = plan_at(&route, &model, limits, tf, 20.0);
        let end = plan.t[plan.t.len() - 1];
        assert!((end - tf).abs() < 1e-6, "plan ends at {end}, asked {tf}");
        let r = Reference::from_plan(&plan, &route, &model, 0.1, None).unwrap();
        assert!((r.t[r.t.len() - 1] - end).abs() < 1e-9);
        let gaps = r.t.windows(2).map(|w| w[1] - w[0]);
        assert!(
            gaps.clone().all(|g| g > 0.099 && g < 0.2),
            "sliver {sliver}"
        );
        let worst = r.vdot.iter().map(|a| a.abs()).fold(0.0, f64::max);
        // The moving average's shrinking window at the end leaves a few % over the planned
        // deceleration (9 % with a 0.17 s last interval); a sliver gave five orders of magnitude.
        assert!(
            worst <= CASE_A_ACCEL_MAX * 1.1,
            "|v̇| {worst} m/s², sliver {sliver}"
        );
    }
}
