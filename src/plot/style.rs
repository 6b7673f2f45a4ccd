//! What the figures share in look and drawing: the embedded font and its registration,
//! text sizes, grid colours, the drawing-area type and the error text of a failed
//! drawing call.

use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::register_font;

use super::error::PlotError;

/// The embedded font: a Latin/Greek/symbols subset of DejaVu Sans
/// (Bitstream Vera licence + Arev licence, see `DejaVuSans-LICENSE.txt`).
static FONT_BYTES: &[u8] = include_bytes!("../../data/fonts/DejaVuSans-subset.ttf");

pub(super) const TITLE_PX: f64 = 40.0;
pub(super) const AXIS_DESC_PX: f64 = 30.0;
pub(super) const TICK_PX: f64 = 25.0;
pub(super) const LEGEND_PX: f64 = 27.0;
pub(super) const ANNOTATION_PX: f64 = 20.0;
pub(super) const CAPTION_PX: f64 = 30.0;

pub(super) const GRID_BOLD: RGBColor = RGBColor(205, 205, 205);
pub(super) const GRID_LIGHT: RGBColor = RGBColor(242, 242, 242);

/// A whole figure or a part of it, in pixel coordinates.
pub(super) type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// What the drawing closures return: plotters' error rendered as text.
pub(super) type DrawResult = Result<(), String>;

pub(super) fn to_msg<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

pub(super) fn font(px: f64) -> TextStyle<'static> {
    TextStyle::from((FontFamily::SansSerif, px))
}

/// Registers the embedded font once per process.
pub(super) fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED
        .get_or_init(|| register_font("sans-serif", FontStyle::Normal, FONT_BYTES).is_ok());
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}
