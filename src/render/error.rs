use std::path::PathBuf;

/// Everything that can go wrong while rendering. No input makes the renderer panic.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// `details` says what each backend tried answered ("gl: no adapter; vulkan: ...").
    #[error(
        "no graphics adapter found (tried: {tried}{details}); Vulkan needs Mesa's lavapipe \
         (`apt-get install -y mesa-vulkan-drivers libvulkan1`), GL needs Mesa's EGL \
         (`apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri`)"
    )]
    NoAdapter { tried: String, details: String },

    #[error("could not open the graphics device on {adapter}: {message}")]
    Device { adapter: String, message: String },

    #[error("graphics error while rendering: {0}")]
    Gpu(String),

    #[error("invalid render options: {0}")]
    InvalidOptions(String),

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
