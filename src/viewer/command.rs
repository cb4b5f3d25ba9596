//! The viewer's actions as one enum: the panels' widgets, the keys and the script all produce a
//! [`Command`], and `Viewer::apply` carries each out, in one place.

use egui::Key;
use nalgebra::Vector3;

use crate::render::Layers;
use crate::sim::campaign::Strategy;
use crate::sim::model::{Cost, Model};

/// A number of a spacecraft that the panel edits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Field {
    Fuel,
    Mass,
    MaxThrust,
}

/// One action of the viewer.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Command {
    /// Go to time T (s) and pause (the script's `time T`).
    Seek(f64),
    /// Go to time T (s), playing or not (the timeline bar).
    Scrub(f64),
    Play,
    Pause,
    TogglePlay,
    StepBack,
    StepForward,
    ToStart,
    ToEnd,
    /// Playback speed (times real time).
    Speed(f64),
    Looping(bool),
    /// Back to the automatic framing of everything.
    FrameAll,
    ToggleTopView,
    Layers(Layers),
    /// Select a spacecraft by index, or none.
    Select(Option<usize>),
    /// Save the 3-D view of the next presented frame as PNG.
    SaveView,
    /// Render the whole maneuver headless.
    Export,
    /// Write the maneuver shown as one self-contained HTML replay.
    ExportHtml,
    // Edits of the scene: each asks for a re-plan.
    Mu(f64),
    /// The duration (s) of the rotation under way.
    Duration(f64),
    Cost(Cost),
    Model(Model),
    SpacecraftValue {
        index: usize,
        field: Field,
        value: f64,
    },
    /// A spacecraft's initial position (m).
    MoveSpacecraft {
        index: usize,
        to: Vector3<f64>,
    },
    /// A campaign scene: fly this strategy's campaign (one the scene lists).
    Strategy(Strategy),
}

/// The keys of the window (when no text field has the keyboard) and what each does.
pub(crate) const KEY_COMMANDS: [(Key, Command); 7] = [
    (Key::Space, Command::TogglePlay),
    (Key::ArrowLeft, Command::StepBack),
    (Key::ArrowRight, Command::StepForward),
    (Key::Home, Command::ToStart),
    (Key::End, Command::ToEnd),
    (Key::F, Command::FrameAll),
    (Key::T, Command::ToggleTopView),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_key_does_one_thing() {
        for (i, (k, _)) in KEY_COMMANDS.iter().enumerate() {
            assert!(KEY_COMMANDS[..i].iter().all(|(other, _)| other != k));
        }
    }
}
