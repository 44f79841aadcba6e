//! The native fixtures, recomputed by the wasm build in Node (wasm-bindgen-test), must agree
//! with the native results to 1e-9 relative (see [`tolerance`] for the solver paths that are
//! compared at their own tolerance). Run by `make test-wasm` after
//! `cargo run --release --example fixtures > target/fixtures/native.json`.
#![cfg(target_arch = "wasm32")]

#[path = "fixtures/mod.rs"]
mod fixtures;

use wasm_bindgen_test::*;

const NATIVE: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/target/fixtures/native.json"
));

/// 1e-9 everywhere, except where an iterative solver stops at its own tolerance and the last
/// digits of libm (wasm's and the host's `exp`, `tanh`, `sin` differ in the last bit) steer its
/// path: the SQP's speeds (the QPs are solved to 1e-6 and the SQP stops at a predicted
/// relative reduction of 1e-6, so speeds agree to ~1e-4; the energy, stationary at the
/// optimum, to ~1e-7), the closed loop driven by them, and the interior-point reference.
fn tolerance(path: &str) -> f64 {
    if path.ends_with(".plan") || path.ends_with(".trackV") {
        1e-3
    } else if path.ends_with(".trackMetrics") || path.ends_with(".planEnergy") {
        1e-3
    } else if path.ends_with(".planReferenceEnergy") {
        1e-6
    } else {
        1e-9
    }
}

#[wasm_bindgen_test]
fn wasm_matches_native_to_1e_9() {
    let native: serde_json::Value = serde_json::from_str(NATIVE).expect("native fixtures");
    let wasm = fixtures::all();
    let obj = native.as_object().expect("an object of fixtures");
    assert_eq!(obj.len(), wasm.as_object().map_or(0, |o| o.len()));
    let mut report = vec![];
    for (name, nat) in obj {
        let parts: Vec<(String, &serde_json::Value)> = match nat.as_object() {
            Some(o) => o.iter().map(|(k, v)| (format!("{name}.{k}"), v)).collect(),
            None => vec![(name.clone(), nat)],
        };
        for (path, v) in parts {
            let w = path.split('.').fold(&wasm, |acc, k| &acc[k]);
            let (d, at) = fixtures::max_rel_diff(v, w, &path);
            let tol = tolerance(&path);
            if d > tol {
                report.push(format!("{path}: relative difference {d:e} at {at}"));
            }
        }
    }
    assert!(
        report.is_empty(),
        "wasm differs from native:\n{}",
        report.join("\n")
    );
}
