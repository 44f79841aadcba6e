//! Truth plants, integration and simulation.
//!
//! The truth plants are the paper's vehicles *as they are*, with dynamics that the fitted model
//! neglects (the truck's motor lag T_m, the exact slope force m g (sin α + c_r cos α)). They are
//! integrated with classic RK4 at a fine internal step under a zero-order-hold input.

mod closed_loop;
mod loggen;
mod plant;

pub use closed_loop::{
    simulate, Disturbance, Metrics, SimRequest, Trace, TraceStatus, DIVERGED_SPEED, MAX_STEPS,
    REST_SPEED,
};
pub use loggen::{
    case_a_slope, drive_cycle, generate_log, CustomCycle, InputNoise, LogGenOptions, SlopeProfile,
    CYCLE_NAMES,
};
pub use plant::{ModelPlant, PlantDrive, PlantParams, PlantState, TruthPlant};
