//! Turning a drawing into a file: [`render_png`] renders a figure in memory, encodes it
//! as PNG and writes it atomically; [`draw_title`] draws a figure's title line.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use image::codecs::png::PngEncoder;
use image::{ColorType, ImageEncoder};
use plotters::prelude::*;

use super::axes::{fit_text, text_top};
use super::error::PlotError;
use super::style::{ensure_font, font, to_msg, Area, DrawResult, TITLE_PX};
use crate::atomic;

/// Renders a `size` figure with `draw` in memory, encodes it as PNG and writes it to
/// `path` atomically. Panics inside the drawing library are turned into errors.
pub(super) fn render_png<F>(path: &Path, size: (u32, u32), draw: F) -> Result<(), PlotError>
where
    F: FnOnce(&Area) -> DrawResult,
{
    ensure_font()?;
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    let rendered = catch_unwind(AssertUnwindSafe(|| -> DrawResult {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        root.fill(&WHITE).map_err(to_msg)?;
        draw(&root)?;
        root.present().map_err(to_msg)
    }));
    let render_error = |message| PlotError::Render {
        path: path.to_path_buf(),
        message,
    };
    match rendered {
        Ok(Ok(())) => {}
        Ok(Err(message)) => return Err(render_error(message)),
        Err(panic) => {
            let message = match panic.downcast_ref::<&str>() {
                Some(s) => format!("plotting library panicked: {s}"),
                None => match panic.downcast_ref::<String>() {
                    Some(s) => format!("plotting library panicked: {s}"),
                    None => "plotting library panicked".to_string(),
                },
            };
            return Err(render_error(message));
        }
    }
    // The encoder `image` uses when plotters saves a bitmap to a `.png` path.
    let mut png = Vec::new();
    PngEncoder::new(&mut png)
        .write_image(&pixels, size.0, size.1, ColorType::Rgb8)
        .map_err(|e| render_error(format!("PNG encoding failed: {e}")))?;
    atomic::write_atomically(path, &png)?;
    Ok(())
}

/// Title at the top left, shrunk or shortened to leave `reserved` pixels free on the right.
pub(super) fn draw_title(header: &Area, title: &str, reserved: i32) -> DrawResult {
    let (width, _) = header.dim_in_pixel();
    let max_w = width as i32 - 56 - reserved;
    let (text, px) = fit_text(header, title, TITLE_PX, 26.0, max_w)?;
    header
        .draw(&Text::new(
            text,
            (28, text_top(38, px)),
            font(px).color(&BLACK),
        ))
        .map_err(to_msg)
}
