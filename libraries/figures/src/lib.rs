//! Figures as PNG files.
//!
//! - [`png`]: the one PNG writer (8-bit RGB), for every picture graspflow writes.
//! - [`canvas`]: a plotters drawing area over an RGB buffer, labels in the DejaVu Sans font
//!   compiled in (its licence is beside it in `graspflow-assets`), so a machine needs no font
//!   installed; what it draws is written with [`png`].
//! - [`render`]: `graspflow mcap render`, one moment of a recording as a picture.
//! - [`waterfall`]: stages as bars over their p50 and lines to their p99 (`graspflow trace -o`).
//!
//! Errors are one enum per operation, each naming the file or field; a cause is part of the
//! message and not also returned by `source()`, so the binary's `{err:#}` and a node's logged
//! `{err}` both show it once.

pub mod canvas;
pub mod png;
pub mod render;
pub mod waterfall;
