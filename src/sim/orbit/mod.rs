//! Orbits: the reference the scene's origin flies, the relative gravity about it, and what the
//! formation holds (docs/orbits.md).

mod environment;
mod reference;

pub use environment::{DynamicsKind, Environment, Gravity, Hold};
pub use reference::{FrameRates, MU_EARTH, Orbit, mean_motion_of_radius, true_anomaly_after};
