//! How a job tells its progress: the command line draws bars, Python and tests pass
//! [`Quiet`].

/// What a job is doing, so that a front end can show each stage in its own way.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Planning a scene's rotations (one step per rotation).
    Planning,
    /// Flying a plan in closed loop (one step per rotation).
    Simulating,
    /// A campaign's retargets (no known length); the text names the strategy, if one.
    Campaign(String),
    /// A Monte Carlo job's runs.
    Runs,
    /// Rendering frames.
    Rendering,
}

/// A job's progress, as it goes. Every method is called from the job's threads.
pub trait Progress: Sync {
    /// A stage begins, of `len` steps where known.
    fn begin(&self, stage: Stage, len: Option<u64>);
    /// `n` more steps are done.
    fn advance(&self, n: u64);
    /// The stage now has `len` steps (a comparison adds runs).
    fn set_len(&self, _len: u64) {}
    /// `pos` steps are done (a stage that counts its own steps).
    fn set_position(&self, _pos: u64) {}
    /// A line about the stage's speed (frames per second).
    fn message(&self, _text: String) {}
    /// The stage is over.
    fn end(&self);
}

/// No progress shown.
pub struct Quiet;

impl Progress for Quiet {
    fn begin(&self, _: Stage, _: Option<u64>) {}
    fn advance(&self, _: u64) {}
    fn end(&self) {}
}
