//! The renderer's page for a browser: the statics and samples of a timeline as data
//! ([`replay`]), and one self-contained HTML file that draws them with three.js ([`html_page`]),
//! in the CPU layer's colours, sizes and legend texts. It needs no device: the browser draws.

mod page;
mod replay;

pub use page::{html_page, html_text};
pub use replay::{Replay, replay};
