//! The native fixtures, recomputed by the wasm build in Node (wasm-bindgen-test), must agree
//! with the native results to 1e-9 relative. Run by `make test-wasm` after
//! `cargo run --release --example fixtures > target/fixtures/native.json`.
#![cfg(target_arch = "wasm32")]

#[path = "fixtures/mod.rs"]
mod fixtures;

use wasm_bindgen_test::*;

const NATIVE: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/target/fixtures/native.json"
));

#[wasm_bindgen_test]
fn wasm_matches_native_to_1e_9() {
    let native: serde_json::Value = serde_json::from_str(NATIVE).expect("native fixtures");
    let wasm = fixtures::all();
    let obj = native.as_object().expect("an object of fixtures");
    assert_eq!(obj.len(), wasm.as_object().map_or(0, |o| o.len()));
    for (name, nat) in obj {
        let (d, at) = fixtures::max_rel_diff(nat, &wasm[name], name);
        assert!(
            d <= 1e-9,
            "fixture {name}: relative difference {d:e} at {at}"
        );
    }
}
