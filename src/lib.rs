//! pivot: plans, simulates and shows fuel-optimal rotations of spacecraft formations, after two
//! papers:
//!
//! - **JGCD**: R. W. Beard, T. W. McLain and F. Y. Hadaegh, "Fuel Optimization for Constrained
//!   Rotation of Spacecraft Formations", Journal of Guidance, Control, and Dynamics, vol. 23,
//!   no. 2, pp. 339-346, 2000 (3-D, fixed rotation point);
//! - **ACC**: T. W. McLain, R. W. Beard and F. Y. Hadaegh, "Fuel Equalized Retargeting for
//!   Separated Spacecraft Interferometry", Proceedings of the 1998 American Control Conference,
//!   vol. 3, pp. 1580-1584, 1998 (planar, fixed and dynamic rotation point).
//!
//! Equation numbers in the code are the papers'; the misprints corrected and the modelling
//! choices made are listed in `docs/errata.md`, cited as "docs/errata.md, item N".

pub mod cli;
pub mod export;
pub mod figure;
pub mod format;
pub mod jobs;
pub mod limits;
pub mod output;
pub mod render;
pub mod report;
pub mod scene;
pub mod sim;
pub mod viewer;
