//! Native benchmarks (`make bench`): prints one JSON object with timings.

mod plan;

fn main() {
    let out = serde_json::json!({ "plan": plan::run() });
    println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
}
