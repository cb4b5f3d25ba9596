//! The viewer's state and its egui widgets, one panel a type with its own state and a `ui`
//! method that gives [`crate::viewer::command::Command`]s:
//!
//! * [`viewer`]: the viewer, which carries out every command, and the window's layout;
//! * [`shown`]: the plan on screen and its snapshots; [`plan`]: the edited scene, its numbers
//!   and controls; [`playback`]: the time and the timeline; [`fuel`]: the fuel table and the
//!   selected spacecraft; [`output`]: saving a frame, the export, the status line;
//! * [`camera`]: the orbit camera ([`orbit`]), the layers and the mouse on the 3-D view
//!   ([`pointer`]).

mod camera;
mod fuel;
mod orbit;
mod output;
mod plan;
mod playback;
mod pointer;
mod shown;
mod viewer;

pub(crate) use plan::tf_is_output;
pub(crate) use viewer::Viewer;
