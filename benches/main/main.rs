//! Native benchmarks (`make bench`): prints one JSON object with timings.

mod fit;

fn main() {
    let out = serde_json::json!({ "fit": fit::run() });
    println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
}
