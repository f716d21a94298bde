//! The pure-Rust detector: HSV threshold with red wrapping around hue 0, a 3x3 opening, 8-connected
//! components, and a soft-weighted centroid over the chosen blob and a two-pixel ring around it,
//! so that edge pixels the mark only partly covers count by how red they are.
//!
//! Only the threshold looks at every pixel (branch-free, into runs of red pixels); the opening and
//! the labelling run in a window around each raw component large enough to be the mark, and the
//! centroid around the chosen blob, so the rest of the work follows the blob.

mod colour;
mod patch;
mod runs;

use crate::{BlobChoice, DetectError, Detection, DetectorConfig, ImageView, MarkerDetector, RING_PX};
pub use colour::hsv;
use patch::{Blob, Patch};
use runs::{Component, Run};

/// Detects the mark with no system libraries.
#[derive(Clone, Debug)]
pub struct RustDetector {
    config: DetectorConfig,
    rows: runs::RowScratch,
    runs: Vec<Run>,
    run_parents: Vec<u32>,
    of_run: Vec<u32>,
    components: Vec<Component>,
    blobs: Vec<Blob>,
    patch: Patch,
    best_patch: Patch,
}

impl RustDetector {
    pub fn new(config: DetectorConfig) -> Self {
        Self {
            config,
            rows: runs::RowScratch::default(),
            runs: Vec::new(),
            run_parents: Vec::new(),
            of_run: Vec::new(),
            components: Vec::new(),
            blobs: Vec::new(),
            patch: Patch::default(),
            best_patch: Patch::default(),
        }
    }

    /// The chosen blob over every component large enough to hold one, its window kept in
    /// `best_patch`. Opening only shrinks a component, so a smaller one cannot hold the mark.
    fn best_blob(&mut self, image: &ImageView<'_>) -> Option<Blob> {
        let mut best: Option<Blob> = None;
        for (index, component) in self.components.iter().enumerate() {
            if component.area_px < self.config.min_area_px {
                continue;
            }
            self.patch.fill(component, index as u32, &self.runs, &self.of_run, (image.width, image.height));
            self.patch.blobs(&mut self.blobs);
            let chosen = choose(&self.blobs, &self.config);
            if let Some(blob) =
                chosen.filter(|b| best.is_none_or(|best| later_choice(b, &best, &self.config)))
            {
                best = Some(blob);
                std::mem::swap(&mut self.patch, &mut self.best_patch);
            }
        }
        best
    }
}

impl MarkerDetector for RustDetector {
    fn detect(&mut self, image: &ImageView<'_>) -> Result<Detection, DetectError> {
        runs::threshold(image, &self.config, &mut self.rows, &mut self.runs);
        runs::components(&self.runs, &mut self.run_parents, &mut self.of_run, &mut self.components);
        let Some(blob) = self.best_blob(image) else { return Ok(Detection::none(image)) };
        Ok(soft_centroid(image, &mut self.best_patch, blob, &self.config))
    }

    fn config(&self) -> &DetectorConfig {
        &self.config
    }
}

fn choose(blobs: &[Blob], config: &DetectorConfig) -> Option<Blob> {
    let candidates = blobs.iter().filter(|b| b.area_px >= config.min_area_px);
    match config.choice {
        BlobChoice::Largest => candidates.max_by_key(|b| b.area_px).copied(),
        BlobChoice::Lowest => candidates.max_by(|a, b| mean_y(a).total_cmp(&mean_y(b))).copied(),
    }
}

/// Whether `blob` wins over `best`, chosen earlier in another window: as `choose` over every blob of
/// the frame would, where among equals the one later in raster order wins.
fn later_choice(blob: &Blob, best: &Blob, config: &DetectorConfig) -> bool {
    let order = match config.choice {
        BlobChoice::Largest => blob.area_px.cmp(&best.area_px),
        BlobChoice::Lowest => mean_y(blob).total_cmp(&mean_y(best)),
    };
    order.then(blob.first.cmp(&best.first)).is_gt()
}

fn mean_y(blob: &Blob) -> f64 {
    blob.sum_y / f64::from(blob.area_px)
}

/// How red a pixel is: red minus the larger of green and blue.
fn redness(p: &[u8]) -> f64 {
    f64::from(p[0]) - f64::from(p[1].max(p[2]))
}

/// Moments over the blob and the ring of pixels touching it, each pixel weighted by its redness
/// relative to the blob's interior (edge pixels partly covered by the mark weigh partly).
fn soft_centroid(image: &ImageView<'_>, patch: &mut Patch, blob: Blob, config: &DetectorConfig) -> Detection {
    let (width, height) = (image.width, image.height);
    let full = interior_redness(image, patch, &blob);
    patch.mark_near(blob.label);
    let floor = config.soft_floor;
    let (mut weight, mut sum_x, mut sum_y) = (0.0, 0.0, 0.0);
    let (x0, y0, x1, y1) = blob.bounds;
    let (x_lo, x_hi) = (x0.saturating_sub(RING_PX), (x1 + RING_PX).min(width - 1));
    let (y_lo, y_hi) = (y0.saturating_sub(RING_PX), (y1 + RING_PX).min(height - 1));
    for y in y_lo..=y_hi {
        for x in x_lo..=x_hi {
            if !patch.is_near(x, y) {
                continue;
            }
            let i = (y * width + x) * 3;
            let w = ((redness(&image.rgb[i..i + 3]) - floor) / (full - floor)).clamp(0.0, 1.0);
            weight += w;
            sum_x += w * x as f64;
            sum_y += w * y as f64;
        }
    }
    let near_border = x_lo == 0 || y_lo == 0 || x_hi == width - 1 || y_hi == height - 1;
    Detection::found(image, sum_x / weight, sum_y / weight, weight, blob.area_px, near_border)
}

/// The mean redness of blob pixels whose four neighbours are in the blob too.
fn interior_redness(image: &ImageView<'_>, patch: &Patch, blob: &Blob) -> f64 {
    let (width, height) = (image.width, image.height);
    let in_blob = |x: usize, y: usize| patch.label_at(x, y) == blob.label;
    let (mut sum, mut count, mut max) = (0.0, 0u32, 0.0f64);
    let (x0, y0, x1, y1) = blob.bounds;
    for (x, y) in (y0..=y1).flat_map(|y| (x0..=x1).map(move |x| (x, y))) {
        if !in_blob(x, y) {
            continue;
        }
        let i = (y * width + x) * 3;
        let value = redness(&image.rgb[i..i + 3]);
        max = max.max(value);
        let interior = x > 0 && y > 0 && x + 1 < width && y + 1 < height && {
            in_blob(x - 1, y) && in_blob(x + 1, y) && in_blob(x, y - 1) && in_blob(x, y + 1)
        };
        if interior {
            sum += value;
            count += 1;
        }
    }
    if count > 0 {
        sum / f64::from(count)
    } else {
        max
    }
}
