//! Parameter estimation: equation-error least squares, prediction-error method, ARX.
pub mod arx;
