//! A model that reaches up into the planner (the violation the check must catch).
use crate::plan::Grid;
