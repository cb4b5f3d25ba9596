//! pivot: plans, simulates and shows fuel-optimal rotations of spacecraft formations, after
//! Beard, McLain and Hadaegh (JGCD, and ACC 1998).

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
