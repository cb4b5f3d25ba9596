//! Choices spelled by one word per variant, and the error of a word that is none of them.

#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("is \"{given}\"; allowed: {}", quoted(allowed))]
pub struct UnknownName {
    pub given: String,
    /// Every spelling of the choice, in order.
    pub allowed: &'static [&'static str],
}

/// `"a", "b", "c"`: the spellings as a scene file writes them.
pub fn quoted(words: &[&str]) -> String {
    words
        .iter()
        .map(|w| format!("\"{w}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A choice spelled by one word per variant: what a scene file, a flag or a keyword argument
/// accepts, in order (the command line lists them as its possible values).
pub trait Named: Copy + std::str::FromStr<Err = UnknownName> + Send + Sync + 'static {
    const NAMES: &'static [&'static str];
}

/// One spelling per variant, shared by the scene file, the command line, JSON and `Display`:
/// `as_str` is the only place a variant's name is written.
macro_rules! named_choice {
    ($ty:ident { $($variant:ident => $name:literal),+ $(,)? }) => {
        impl $ty {
            /// Every variant, in the order the spellings are listed.
            pub const ALL: &'static [$ty] = &[$($ty::$variant),+];
            /// Every spelling, in the order of [`Self::ALL`].
            pub const NAMES: &'static [&'static str] = &[$($name),+];

            /// The one spelling of this choice (scene files, flags, JSON, labels).
            pub fn as_str(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),+
                }
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.pad(self.as_str())
            }
        }

        impl std::str::FromStr for $ty {
            type Err = UnknownName;

            fn from_str(s: &str) -> Result<Self, UnknownName> {
                Self::ALL
                    .iter()
                    .copied()
                    .find(|v| v.as_str() == s)
                    .ok_or_else(|| UnknownName {
                        given: s.to_string(),
                        allowed: Self::NAMES,
                    })
            }
        }

        impl $crate::sim::named::Named for $ty {
            const NAMES: &'static [&'static str] = &[$($name),+];
        }

        impl serde::Serialize for $ty {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.as_str())
            }
        }

        impl<'de> serde::Deserialize<'de> for $ty {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let word = <std::borrow::Cow<'de, str>>::deserialize(d)?;
                word.parse().map_err(serde::de::Error::custom)
            }
        }
    };
}
pub(crate) use named_choice;
