//! A Monte Carlo job as the scene asks for it: runs, seed, dispersions and the dynamics flown.

use crate::sim::dispersion::Dispersions;
use crate::sim::engine::Dynamics;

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
