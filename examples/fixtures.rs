//! Prints the native results of the shared fixtures (`tests/fixtures/mod.rs`) as JSON, for
//! `tests/wasm.rs` to compare against (`make test` writes them to target/fixtures/native.json).
#[path = "../tests/fixtures/mod.rs"]
mod fixtures;

fn main() {
    println!("{}", fixtures::all());
}
