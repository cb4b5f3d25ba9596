//! Orbits: the reference the scene's origin flies, the relative gravity about it, and what the
//! formation holds (docs/orbits.md).

mod environment;
mod reference;

pub use environment::{DynamicsKind, Environment, Gravitation, Gravity, Hold};
pub use reference::{
    AnomalyWindow, FrameRates, MU_EARTH, Orbit, Reference, mean_motion_of_radius,
    true_anomaly_after,
};
