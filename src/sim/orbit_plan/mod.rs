//! Planning a rotation in orbit (JGCD assumption 1 relaxed): each spacecraft's planned motion
//! is the rigid rotation of the bang-off-bang profile in the plan frame, and its planned thrust
//! `M (a_planned - a_natural)` pays for the relative gravity of the environment as well. The
//! pulse fraction, t_f,min, the fuel (by quadrature) and J follow from that thrust; holding the
//! formation still costs fuel too, before and after the rotation.

mod boundary;
mod holding;
mod planner;
mod quadrature;
mod rotation;
mod timing;

pub use holding::{DAY, Held, HoldingShortfall};
pub use planner::{dwell_fuel, in_orbit, least_tf_min_in_orbit, optimise_in_orbit, orbit_rotation};
pub use rotation::OrbitRotation;
pub use timing::{Near, OrbitTiming, TimingError};
