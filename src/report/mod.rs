//! Every report pivot writes, as text, JSON and CSV: the plan ([`plan`], [`plan_json`]), the
//! closed-loop flight ([`simulation`]), a campaign ([`campaign`]), a Monte Carlo job
//! ([`montecarlo`]) and the merge of its shards ([`merge`]). Numbers, masses and vectors are
//! spelled by [`crate::format`], CSV fields by [`csv`].

pub mod campaign;
pub mod csv;
mod hardware;
pub mod merge;
pub mod montecarlo;
pub mod orbit;
pub mod plan;
pub mod plan_json;
pub mod simulation;

pub use csv::csv_field;
pub use plan::{RotationReport, SpacecraftReport, plan_text};
pub use plan_json::write_plan_json;
pub use simulation::{
    simulation_text, stream_simulation_csv, streamed_simulation_text, write_simulation_csv,
    write_simulation_json,
};
