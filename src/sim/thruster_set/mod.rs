//! One spacecraft's thrusters as the planner and the closed loop use them: the least-fuel
//! allocation (`thrusters`) and the faces of the set of forces they give together.
//!
//! That set is a zonotope, `{sum_j u_j d_j : 0 <= u_j <= max_j}`. Each face lies across a pair
//! of thruster directions, so its normal is one of their cross products; with the support
//! `h(a) = sum_j max_j max(0, a . d_j)` every such normal gives an inequality `a . F <= h(a)`,
//! and together they are the set exactly. A force is feasible, and a fraction of the capability
//! is used, by dot products instead of a linear programme (tested against the programme).

mod section;
mod set;

pub use section::PlaneSection;
pub use set::{Face, ThrusterSet};
