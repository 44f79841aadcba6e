//! Writes the page's built-in example data (`www/examples/`): a truck log generated from the
//! case A truth plant (motor lag 1 s, σ_v = 0.05 m/s, σ_u = 1 %, 10 Hz, US06 cycle, case A
//! slope) and the case A route. Run: `cargo run --release --example export_case`.
use ecodrive::{presets, sim};
use std::fmt::Write;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let plant = sim::TruthPlant::truck();
    let opts = sim::LogGenOptions {
        cycle: "us06".into(),
        duration: 300.0,
        seed: 7,
        ..Default::default()
    };
    let log = sim::generate_log(&plant, &opts)?;
    let mut csv = String::from("t_s,v_mps,torque_Nm,alpha_rad,power_W\n");
    for k in 0..log.len() {
        writeln!(
            csv,
            "{:.2},{:.4},{:.2},{:.6},{:.1}",
            log.t[k],
            log.v[k],
            log.u[k],
            log.alpha_at(k),
            log.power.as_ref().map_or(0.0, |p| p[k])
        )?;
    }
    std::fs::create_dir_all("www/examples")?;
    std::fs::write("www/examples/truck_log.csv", csv)?;
    let r = presets::case_a_route();
    let mut csv = String::from("x_m,speed_limit_kmh,slope_rad\n");
    for i in 0..r.x.len() {
        writeln!(
            csv,
            "{},{:.4},{:.6}",
            r.x[i],
            r.speed_limit[i] * 3.6,
            r.slope[i]
        )?;
    }
    std::fs::write("www/examples/truck_route.csv", csv)?;
    eprintln!(
        "wrote www/examples/truck_log.csv ({} rows) and truck_route.csv",
        log.len()
    );
    Ok(())
}
