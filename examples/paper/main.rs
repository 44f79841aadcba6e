//! Reproduction entry point: `cargo run --release --example paper -- <study>` for each study of
//! [`STUDIES`]. Each prints one JSON object with the paper's figures beside ours; `make paper`
//! writes them to `paper/results/<study>.json` (`list` prints the studies, one a line) and
//! `scripts/readme_paper.py` writes the README's tables from them.

mod bus;
mod case_b;
mod fit;
mod fit_family;
mod plan;
mod real;
mod robust;
mod track;

/// Every study, in the order `make paper` runs them.
const STUDIES: [&str; 9] = [
    "fit",
    "fit-family",
    "real-truck",
    "plan",
    "track",
    "robust",
    "case-b",
    "real",
    "bus",
];

fn main() {
    let which = std::env::args().nth(1).unwrap_or_default();
    let out = match which.as_str() {
        "list" => {
            for s in STUDIES {
                println!("{s}");
            }
            return;
        }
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
            eprintln!(
                "unknown study `{which}`; expected `list` or one of {}",
                STUDIES.join(", ")
            );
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
