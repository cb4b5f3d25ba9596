//! The simulation core: planning (JGCD, ACC), the dynamic rotation point, closed-loop simulation
//! and the time-sampled result. Imports nothing of the renderer's stack.

pub mod campaign;
pub mod capability;
pub mod closed_loop;
pub mod cost;
pub mod dispersion;
pub mod engine;
pub mod model;
pub mod montecarlo;
pub mod named;
pub mod optimise;
pub mod orbit;
pub mod orbit_plan;
pub mod plan;
pub mod plan_timing;
pub mod planned;
pub mod polynomial;
pub mod profile;
pub mod snapshot;
pub mod thrust_plan;
pub mod thruster_set;
pub mod thrusters;
pub mod timeline;
