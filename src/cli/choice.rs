//! Flags whose value is one of the core's named choices, parsed by the choice's own spellings
//! (so `--help` lists them as possible values).

use clap::builder::{PossibleValuesParser, TypedValueParser};

use crate::sim::model::Named;

/// The value parser of a flag that takes one of `T`'s names.
pub fn choice<T: Named>() -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(T::NAMES).try_map(|s| s.parse::<T>())
}
