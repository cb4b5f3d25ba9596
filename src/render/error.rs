use std::path::PathBuf;

/// Everything that can go wrong while rendering. No input makes the renderer panic.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no graphics adapter found (tried: {tried}).\n  For Vulkan install Mesa's lavapipe: \
         `apt-get install -y mesa-vulkan-drivers libvulkan1`.\n  For GL, Mesa's EGL is needed \
         (`apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri`).\n  Choose one with --backend gl|vulkan.{details}"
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
        "--mp4 needs `ffmpeg` on the PATH, and it was not found. Install it (`apt-get install -y ffmpeg`) \
         or leave out --mp4 (PNG frames and --gif need nothing)."
    )]
    FfmpegMissing,

    #[error("ffmpeg failed: {0}")]
    Ffmpeg(String),
}
