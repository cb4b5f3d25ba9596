//! A Monte Carlo job as the scene asks for it: runs, seed, dispersions and the dynamics flown.

use crate::sim::dispersion::Dispersions;
use crate::sim::engine::Dynamics;
use crate::sim::model::{UnknownName, named_choice};

/// mu of the Earth (m^3/s^2, EGM96/WGS 84), for `orbit_radius`: n = sqrt(mu / r^3).
pub const MU_EARTH: f64 = 3.986_004_418e14;

/// The mean motion (rad/s) of a circular Earth orbit of radius `r` (m).
pub fn mean_motion_of_radius(r: f64) -> f64 {
    (MU_EARTH / (r * r * r)).sqrt()
}

/// The words of `[environment] dynamics`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DynamicsKind {
    Free,
    Hill,
}

named_choice!(DynamicsKind {
    Free => "free",
    Hill => "hill",
});

/// `[dispersions]` and `[environment]` of a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MonteCarloSpec {
    pub dispersions: Dispersions,
    pub runs: u64,
    pub seed: u64,
    pub dynamics: Dynamics,
}

/// Runs when neither the scene nor the command line says.
pub const DEFAULT_RUNS: u64 = 1000;

impl Default for MonteCarloSpec {
    fn default() -> Self {
        MonteCarloSpec {
            dispersions: Dispersions::NONE,
            runs: DEFAULT_RUNS,
            seed: 0,
            dynamics: Dynamics::Free,
        }
    }
}
