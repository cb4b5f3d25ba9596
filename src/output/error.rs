//! Why an output file could not be written, naming the file.

use std::path::{Path, PathBuf};

/// Everything that can go wrong while writing images, GIFs and videos.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("output directory {path} is not writable: {source}")]
    OutDirNotWritable {
        path: PathBuf,
        source: std::io::Error,
    },

    #[error("could not write {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },

    #[error("could not encode {what}: {message}")]
    Encode { what: String, message: String },

    #[error(
        "writing MP4 needs `ffmpeg` on the PATH, and it was not found; install it \
         (`apt-get install -y ffmpeg`)"
    )]
    FfmpegMissing,

    #[error("ffmpeg failed: {0}")]
    Ffmpeg(String),
}

pub(crate) fn io_err(path: &Path, source: std::io::Error) -> OutputError {
    OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// An encoder's error: a failed write is told as one (naming `path`), anything else as encoding.
pub(crate) fn encode_err(path: &Path, e: image::ImageError) -> OutputError {
    match e {
        image::ImageError::IoError(e) => io_err(path, e),
        e => OutputError::Encode {
            what: path.display().to_string(),
            message: e.to_string(),
        },
    }
}
