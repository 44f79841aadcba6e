//! A reader using the model.
use crate::model::Model;
