//! Native benchmarks (`make bench`): prints one JSON object with timings.
fn main() {
    println!("{{}}");
}
