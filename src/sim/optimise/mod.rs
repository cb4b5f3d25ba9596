//! Minimising J over the plane: Nelder-Mead (JGCD, "Optimization Procedure"), which needs no
//! gradient and passes over the cusps at the boundaries of the regions D_j, plus a coarse scan for
//! the global option (J can have several minima), and for long formations Newton steps that
//! keep J's cusp exact (`cusp_newton`).

mod brent;
mod cusp;
mod global;
mod golden;
mod polish;
mod roots;
mod simplex;
#[cfg(test)]
mod tests;

pub use brent::{brent_min, brent_min_from};
pub use cusp::{
    CUSP_COARSENING, CUSP_FIRST_RADIUS, CUSP_ITERATIONS, CUSP_MAX_PIECES, Cusp, cusp_newton,
};
pub use global::{
    CUSP_NEWTON_MIN_SPACECRAFT, SCAN_CELLS, global_minimum, global_minimum_parallel, local_minimum,
    scan_box,
};
pub use golden::least_over_half;
pub use polish::{
    POLISH_COARSENING, POLISH_CONFIRM, POLISH_REACH, POLISH_STEP, nelder_mead_coarse,
    nelder_mead_restarted,
};
pub use roots::regula_falsi;
pub use simplex::{Minimum, nelder_mead};
