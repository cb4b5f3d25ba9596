//! Which wgpu backend to render with: parsed once, at the edge (a flag, a scene field).

use std::fmt;
use std::str::FromStr;

/// The wgpu backend of the headless renderer and the window.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Backend {
    /// OpenGL ES through EGL (Mesa llvmpipe on a machine without GPU).
    Gl,
    /// Vulkan (Mesa lavapipe on a machine without GPU).
    Vulkan,
    /// Vulkan if an adapter is found, else GL.
    #[default]
    Auto,
}

/// A backend name that is none of `gl`, `vulkan` or `auto` (nor their aliases).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown backend {0:?} (allowed: {names})", names = Backend::names())]
pub struct UnknownBackend(pub String);

impl Backend {
    /// Every choice, in the order of the variants.
    pub const ALL: &[Backend] = &[Self::Gl, Self::Vulkan, Self::Auto];
    /// The one spelling of each choice, in the order of [`Self::ALL`].
    pub const NAMES: &[&str] = &["gl", "vulkan", "auto"];
    /// Other spellings that parse.
    const ALIASES: &[(&str, Backend)] = &[
        ("gles", Self::Gl),
        ("opengl", Self::Gl),
        ("vk", Self::Vulkan),
    ];

    /// The one spelling of this choice.
    pub fn name(self) -> &'static str {
        match self {
            Self::Gl => Self::NAMES[0],
            Self::Vulkan => Self::NAMES[1],
            Self::Auto => Self::NAMES[2],
        }
    }

    /// The names of the choices, as a message lists them: "gl, vulkan, auto".
    pub fn names() -> String {
        Self::NAMES.join(", ")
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

/// Parses a name of [`Backend::NAMES`] or an alias (`gles`, `opengl`, `vk`), in any ASCII case.
impl FromStr for Backend {
    type Err = UnknownBackend;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let names = Self::ALL.iter().map(|&b| (b.name(), b));
        names
            .chain(Self::ALIASES.iter().copied())
            .find(|(name, _)| name.eq_ignore_ascii_case(s))
            .map(|(_, b)| b)
            .ok_or_else(|| UnknownBackend(s.to_string()))
    }
}

/// The one spelling ([`Backend::name`]).
impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_aliases_parse_and_print_back() {
        assert_eq!(Backend::ALL.len(), Backend::NAMES.len());
        for (b, name) in Backend::ALL.iter().zip(Backend::NAMES) {
            assert_eq!(b.to_string(), *name);
            assert_eq!(name.parse::<Backend>(), Ok(*b));
        }
        for (s, b) in [
            ("GLES", Backend::Gl),
            ("opengl", Backend::Gl),
            ("vk", Backend::Vulkan),
            ("VULKAN", Backend::Vulkan),
            ("Auto", Backend::Auto),
        ] {
            assert_eq!(s.parse::<Backend>(), Ok(b));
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
