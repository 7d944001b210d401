//! `pursuit-viz`: the paper's pictures from a run folder or a trajectory file, as PNG and
//! SVG: training curves (Figs. 15-16 and the capture rate) and trajectory pictures
//! (Figs. 17-22). Pure Rust (plotters) with the DejaVu Sans font embedded in the binary.

#![deny(missing_docs)]

pub mod curves;
pub mod error;
pub mod font;
pub mod html;
pub mod league;
pub mod render;
pub mod report;

pub mod series;

pub use error::{Result, VizError};
