//! Which wgpu backend to render with: parsed once, at the edge (a flag, a scene field).

use std::fmt;
use std::str::FromStr;

/// The wgpu backend of the headless renderer and the window.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Backend {
    /// OpenGL ES through EGL (Mesa llvmpipe on a machine without GPU).
    #[value(alias = "gles", alias = "opengl")]
    Gl,
    /// Vulkan (Mesa lavapipe on a machine without GPU).
    #[value(alias = "vk")]
    Vulkan,
    /// Vulkan if an adapter is found, else GL.
    #[default]
    Auto,
}

/// A backend name that is none of `gl`, `vulkan` or `auto` (nor their aliases).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown backend {0:?} (allowed: gl, vulkan, auto)")]
pub struct UnknownBackend(pub String);

impl Backend {
    /// The wgpu backends to open, in the order they are tried.
    pub fn tried(self) -> &'static [Backend] {
        match self {
            Self::Gl => &[Self::Gl],
            Self::Vulkan => &[Self::Vulkan],
            Self::Auto => &[Self::Vulkan, Self::Gl],
        }
    }

    /// The wgpu backend set of this choice (both for `Auto`).
    pub fn wgpu_backends(self) -> wgpu::Backends {
        match self {
            Self::Gl => wgpu::Backends::GL,
            Self::Vulkan => wgpu::Backends::VULKAN,
            Self::Auto => wgpu::Backends::VULKAN | wgpu::Backends::GL,
        }
    }
}

/// Parses `gl` (or `gles`, `opengl`), `vulkan` (or `vk`) and `auto`, in any case.
impl FromStr for Backend {
    type Err = UnknownBackend;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "gl" | "gles" | "opengl" => Ok(Self::Gl),
            "vulkan" | "vk" => Ok(Self::Vulkan),
            "auto" => Ok(Self::Auto),
            _ => Err(UnknownBackend(s.to_string())),
        }
    }
}

impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Gl => "gl",
            Self::Vulkan => "vulkan",
            Self::Auto => "auto",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::ValueEnum;

    #[test]
    fn names_and_aliases_parse_and_print_back() {
        for b in Backend::value_variants() {
            assert_eq!(b.to_string().parse::<Backend>(), Ok(*b));
            let name = b.to_possible_value().unwrap();
            assert_eq!(name.get_name(), b.to_string());
        }
        for (s, b) in [
            ("GLES", Backend::Gl),
            ("opengl", Backend::Gl),
            ("vk", Backend::Vulkan),
            ("Auto", Backend::Auto),
        ] {
            assert_eq!(s.parse::<Backend>(), Ok(b));
            assert!(<Backend as ValueEnum>::from_str(s, true).is_ok(), "{s}");
        }
        assert!("metal".parse::<Backend>().is_err());
        assert_eq!(Backend::default(), Backend::Auto);
    }
}
