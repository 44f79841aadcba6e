//! A planner using the model and the data: downward, allowed.
use crate::data::Route;
use crate::model::Model;
/// A doc comment naming [`crate::sim::simulate`] is not an import.
pub struct Grid;
#[cfg(test)]
mod tests {
    use crate::presets::case_a_route;
}
