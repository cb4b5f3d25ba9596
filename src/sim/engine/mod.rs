//! Time integration shared by the dynamic rotation point (ACC section 4) and the closed-loop
//! simulation: classical RK4 on fixed steps, each phase of the bang-off-bang profile divided into
//! whole steps so that no step straddles a switch of phi''.
//!
//! [`integration`]: RK4, the fuel norms, samples and gains; [`hooks`]: what a Monte Carlo run
//! adds (truth, dynamics, noise); [`pulses`]: thrusters that are on or off; `run`: one rotation
//! flown.

mod body;
pub mod hooks;
pub mod integration;
pub mod pulses;
mod run;

pub(crate) use body::{Body, allocated};
pub use hooks::{Dynamics, Hooks, NoNoise, NoiseSource, Truth};
pub use integration::{
    DryEvent, FuelNorm, Integration, PdGains, PointMotion, Sample, SampleSpacecraft,
    centre_of_unavailable_fuel, phase_grid, rigid_reference, rk4_step, thrust_norm,
};
pub use pulses::PulseTally;
pub(crate) use run::layout;
pub use run::{RotationOutcome, RotationRun};
