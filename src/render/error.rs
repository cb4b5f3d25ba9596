use crate::output::OutputError;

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

    /// An image, GIF or video file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}
