//! Image, GIF and video file output: atomic PNG writes, an animated GIF (pure Rust) and an MP4
//! through `ffmpeg`, for the renderer's sequences and stills and the viewer's screenshots.
//! Signals that end a run remove its unfinished files and keep its finished ones ([`interrupt`]).

mod error;
mod files;
pub mod interrupt;
mod video;

pub use error::OutputError;
pub use files::{TempFile, check_dir_writable, write_atomic, write_png_atomic};
pub use interrupt::{
    CooperativeStop, HoldInterrupts, abandon_and_exit, cooperative_stop, hold_interrupts,
    request_stop,
};
pub use video::SinkSpec;
pub(crate) use video::Sinks;
