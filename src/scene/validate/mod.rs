//! The validator: each raw table checked field by field, in file order, into the core's types;
//! the first field that fails is reported, with what is allowed. One file for each table or group
//! of tables; `checks` holds the [`Validator`] and the checks they share.

mod campaign;
mod checks;
mod dispersions;
mod export;
mod formation;
mod plan;
mod render;
mod rotations;
mod simulation;
mod spacecraft;

pub(crate) use checks::Validator;
pub use rotations::{MAX_ROTATIONS, random_rotations};
pub use spacecraft::MAX_SPACECRAFT;
