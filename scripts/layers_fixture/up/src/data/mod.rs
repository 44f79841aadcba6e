//! A reader taking its defaults from the presets (the second violation).
use crate::{model::Model, presets::CASE_A_SIGNS};
