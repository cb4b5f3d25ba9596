//! The cost J of a rotation point (JGCD eq. 2 or 3), evaluated fast over the plane perpendicular
//! to the axis (docs/errata.md, item 20: moving r_R along z changes no d_l).

mod evaluation;
mod formation;
mod fuel;
mod lanes;
mod moments;
mod phi;
mod terms;
#[cfg(test)]
mod tests;

pub use formation::{PlanarFormation, plane_basis};
pub use fuel::{CostSpec, FuelModel, PulseHint};
pub use phi::phi;
pub use terms::{cost_of_burn, equalising_term_of};
