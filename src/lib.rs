//! pivot: plans, simulates and shows fuel-optimal rotations of spacecraft formations, after two
//! papers by R. W. Beard, T. W. McLain and F. Y. Hadaegh:
//!
//! - **JGCD**: "Fuel Optimization for Constrained Rotation of Spacecraft Formations", Journal of
//!   Guidance, Control, and Dynamics 23(2), 2000 (3-D, fixed rotation point);
//! - **ACC**: "Fuel Equalized Retargeting for Separated Spacecraft Interferometry", Proceedings of
//!   the American Control Conference, 1998 (planar, fixed and dynamic rotation point).
//!
//! Equation numbers in the code are the papers'; the misprints corrected and the modelling
//! choices made are listed in `docs/errata.md`, cited as "docs/errata.md, item N".

pub mod cli;
pub mod figure;
pub mod format;
pub mod limits;
pub mod render;
pub mod render_job;
pub mod report;
pub mod scene;
pub mod sim;
pub mod viewer;
