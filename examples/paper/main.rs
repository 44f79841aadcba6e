//! Reproduction entry point:
//! `cargo run --release --example paper -- <fit|plan|track|robust|case-b|real>`.
//! Each subcommand prints one JSON object with the paper's figures beside ours.

mod case_b;
mod fit;
mod plan;
mod real;
mod robust;
mod track;

fn main() {
    let which = std::env::args().nth(1).unwrap_or_default();
    let out = match which.as_str() {
        "fit" => fit::run(),
        "case-b" => case_b::run(),
        "plan" => plan::run(),
        "robust" => robust::run(),
        "track" => track::run(),
        "real" => real::run(),
        _ => {
            eprintln!("unknown or not yet implemented study `{which}`; expected one of fit, plan, track, robust, case-b, real");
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
