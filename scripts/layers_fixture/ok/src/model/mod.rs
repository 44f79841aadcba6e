//! A model on its own.
pub struct Model;
