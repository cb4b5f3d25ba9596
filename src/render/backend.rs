//! Which wgpu backend to render with: parsed once, at the edge (a flag, a scene field).

use std::fmt;
use std::str::FromStr;

use clap::ValueEnum;

/// The wgpu backend of the headless renderer and the window.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, ValueEnum)]
pub enum Backend {
    /// OpenGL ES through EGL (Mesa llvmpipe on a machine without GPU).
    #[value(name = "gl", alias = "gles", alias = "opengl")]
    Gl,
    /// Vulkan (Mesa lavapipe on a machine without GPU).
    #[value(name = "vulkan", alias = "vk")]
    Vulkan,
    /// Vulkan if an adapter is found, else GL.
    #[default]
    #[value(name = "auto")]
    Auto,
}

/// A backend name that is none of `gl`, `vulkan` or `auto` (nor their aliases).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown backend {0:?} (allowed: {names})", names = Backend::names())]
pub struct UnknownBackend(pub String);

impl Backend {
    /// The names of the choices, as a message lists them: "gl, vulkan, auto".
    pub fn names() -> String {
        let names: Vec<String> = Self::value_variants()
            .iter()
            .map(|b| b.to_string())
            .collect();
        names.join(", ")
    }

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

/// Parses a name or an alias of the `#[value]` attributes above (`gl`, `gles`, `opengl`,
/// `vulkan`, `vk`, `auto`), in any case.
impl FromStr for Backend {
    type Err = UnknownBackend;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        <Self as ValueEnum>::from_str(s, true).map_err(|_| UnknownBackend(s.to_string()))
    }
}

/// The name of the `#[value]` attribute above: the one spelling.
impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.to_possible_value() {
            Some(v) => f.write_str(v.get_name()),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert_eq!(Backend::names(), "gl, vulkan, auto");
        let e = "metal".parse::<Backend>().unwrap_err();
        assert_eq!(
            e.to_string(),
            r#"unknown backend "metal" (allowed: gl, vulkan, auto)"#
        );
        assert_eq!(Backend::default(), Backend::Auto);
    }
}
