//! JavaScript bindings (wasm32 only): thin conversions, no maths.
