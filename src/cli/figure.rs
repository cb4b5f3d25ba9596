//! `pivot figure ...`: the papers' figures as PNG images.

use super::error::CliError;
use super::stdout::emit;

pub use crate::figure::FigureArgs;

pub fn run(args: &FigureArgs) -> Result<(), CliError> {
    let text = crate::figure::run(args)?;
    emit(&text)
}
