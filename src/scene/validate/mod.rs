//! The validator: each raw table checked field by field into the core's types, in the order
//! `Scene::from_raw` calls them (simulation, spacecraft, plan, environment, rotations or
//! campaign, render, dispersions, export); the first field that fails is reported, with what is
//! allowed. One file for each table or group of tables; `checks` holds the [`Validator`] and the
//! checks they share.

mod campaign;
mod checks;
mod dispersions;
mod environment;
mod export;
mod formation;
mod plan;
mod render;
mod rotations;
mod simulation;
mod spacecraft;
mod thrusters;

pub(crate) use checks::Validator;
pub use rotations::{MAX_ROTATIONS, random_rotations};
pub use spacecraft::MAX_SPACECRAFT;
