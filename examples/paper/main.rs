//! Reproduction entry point:
//! `cargo run --release --example paper -- <bus|fit|fit-family|plan|track|robust|case-b|real>`.
//! Each subcommand prints one JSON object with the paper's figures beside ours.

mod bus;
mod case_b;
mod fit;
mod fit_family;
mod plan;
mod real;
mod robust;
mod track;

fn main() {
    let which = std::env::args().nth(1).unwrap_or_default();
    let out = match which.as_str() {
        "fit" => fit::run(),
        "fit-family" => match std::env::args().nth(2) {
            // An optional list of member indices, e.g. `fit-family 0,5,9`.
            Some(list) => fit_family::study(
                &list
                    .split(',')
                    .filter_map(|x| x.trim().parse().ok())
                    .collect::<Vec<usize>>(),
            ),
            None => fit_family::run(),
        },
        "bus" => bus::run(),
        "case-b" => case_b::run(),
        "plan" => plan::run(),
        "robust" => robust::run(),
        "track" => track::run(),
        "real" => real::run(),
        "real-truck" => real::run_truck(),
        _ => {
            eprintln!("unknown or not yet implemented study `{which}`; expected one of bus, fit, fit-family, real-truck, plan, track, robust, case-b, real");
            std::process::exit(2);
        }
    };
    match serde_json::to_string_pretty(&out) {
        Ok(s) => println!("{s}"),
        Err(e) => {
            eprintln!("cannot print the result: {e}");
            std::process::exit(1);
        }
    }
}
