//! A figure drawn with plotters into an RGB buffer and written with [`crate::png`]. Labels use
//! the DejaVu Sans font compiled in, registered once under [`FONT_FAMILY`].

use crate::png::{write_rgb, PngError};
use plotters::coord::Shift;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

pub type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// What a plotters call on an [`Area`] fails with.
pub type DrawError = DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>;

#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    #[error("drawing {}: {cause}", path.display())]
    Draw { path: PathBuf, cause: DrawError },
    #[error(transparent)]
    Png(#[from] PngError),
}

/// The family name labels are drawn in: the compiled-in DejaVu Sans.
pub const FONT_FAMILY: &str = "sans-serif";

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = graspflow_assets::DEJAVU_SANS;
        // The bytes are a valid TrueType font compiled in, so this cannot fail at run time.
        let _ = plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, bytes);
    });
}

/// Text of `size` pixels in the compiled-in font.
pub fn text(size: u32) -> TextStyle<'static> {
    (FONT_FAMILY, size).into_font().into()
}

/// Draws a `width` x `height` figure on white with `draw` and writes it to `path` as PNG.
pub fn save_png(
    path: &Path,
    (width, height): (u32, u32),
    draw: impl FnOnce(&Area) -> Result<(), DrawError>,
) -> Result<(), FigureError> {
    register_font();
    let mut rgb = vec![255u8; width as usize * height as usize * 3];
    let drawn = {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        root.fill(&WHITE).and_then(|()| draw(&root)).and_then(|()| root.present())
    };
    drawn.map_err(|cause| FigureError::Draw { path: path.to_path_buf(), cause })?;
    Ok(write_rgb(path, width, height, &rgb)?)
}
