//! The frame-wide detector that the windowed one replaced, kept as the reference it must equal:
//! every pass over the whole frame (or the box of all red pixels), labels in a frame-sized image.

use graspflow_vision::{hsv, BlobChoice, DetectorConfig, ImageView};

const RING_PX: usize = 2;

/// What the reference finds: centroid, soft area, blob pixels and whether it is near the border.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Found {
    pub cx: f64,
    pub cy: f64,
    pub area_px: f64,
    pub blob_px: u32,
    pub near_border: bool,
}

#[derive(Default)]
pub struct DenseDetector {
    mask: Vec<u8>,
    scratch: Vec<u8>,
    labels: Vec<u32>,
    parents: Vec<u32>,
}

impl DenseDetector {
    pub fn detect(&mut self, image: &ImageView<'_>, config: &DetectorConfig) -> Option<Found> {
        let roi = threshold(image, config, &mut self.mask)?;
        open_3x3(&mut self.mask, &mut self.scratch, image.width, &roi);
        let blobs = label(&self.mask, image.width, &roi, &mut self.labels, &mut self.parents);
        let blob = choose(&blobs, config)?;
        Some(soft_centroid(image, &self.labels, blob, config))
    }
}

/// The rows and columns (inclusive) that hold every set pixel of the mask: the later passes look
/// only there, since the mark is a small part of the frame.
#[derive(Clone, Copy, Debug)]
struct Roi {
    x0: usize,
    y0: usize,
    x1: usize,
    y1: usize,
}

impl Roi {
    fn include(roi: Option<Self>, x: usize, y: usize) -> Self {
        match roi {
            None => Self { x0: x, y0: y, x1: x, y1: y },
            Some(r) => Self { x0: r.x0.min(x), y0: r.y0.min(y), x1: r.x1.max(x), y1: r.y1.max(y) },
        }
    }
}

/// Marks red pixels; integer tests on value and saturation reject most pixels before any hue.
fn is_red(config: &DetectorConfig, p: &[u8]) -> bool {
    let (max, min) = (p[0].max(p[1]).max(p[2]), p[0].min(p[1]).min(p[2]));
    if max != p[0] || max < config.value_min {
        return false;
    }
    // saturation = round(255 * delta / max) >= min  <=>  510 * delta >= (2 * min - 1) * max
    let delta = u32::from(max - min);
    if 510 * delta < (2 * u32::from(config.saturation_min)).saturating_sub(1) * u32::from(max) {
        return false;
    }
    let (hue, ..) = hsv(p[0], p[1], p[2]);
    hue <= config.hue_low_max || hue >= config.hue_high_min
}

fn threshold(image: &ImageView<'_>, config: &DetectorConfig, mask: &mut Vec<u8>) -> Option<Roi> {
    mask.clear();
    mask.resize(image.width * image.height, 0);
    let mut roi = None;
    for (i, p) in image.rgb.chunks_exact(3).enumerate() {
        if is_red(config, p) {
            mask[i] = 1;
            roi = Some(Roi::include(roi, i % image.width, i / image.width));
        }
    }
    roi
}

/// Erosion then dilation with a 3x3 square: removes specks, keeps the mark's shape. Outside the
/// image counts as neither (OpenCV's default border), so a mark at the edge survives. Each is
/// separable: a 3-wide pass along rows, then along columns; the eroded set lies inside the region
/// of interest, so its dilation does too.
fn open_3x3(mask: &mut [u8], scratch: &mut Vec<u8>, width: usize, roi: &Roi) {
    scratch.clear();
    scratch.resize(mask.len(), 0);
    let height = mask.len() / width;
    for combine in [|a: u8, b: u8| a & b, |a: u8, b: u8| a | b] {
        pass(mask, scratch, (width, height), roi, 1, combine);
        pass(scratch, mask, (width, height), roi, width, combine);
    }
}

/// `dst[i] = src[i - stride] op src[i] op src[i + stride]` over the region, neighbours outside
/// the image left out.
fn pass(
    src: &[u8],
    dst: &mut [u8],
    (width, height): (usize, usize),
    roi: &Roi,
    stride: usize,
    op: fn(u8, u8) -> u8,
) {
    for y in roi.y0..=roi.y1 {
        for x in roi.x0..=roi.x1 {
            let i = y * width + x;
            let (has_before, has_after) =
                if stride == 1 { (x > 0, x + 1 < width) } else { (y > 0, y + 1 < height) };
            let mut value = src[i];
            if has_before {
                value = op(value, src[i - stride]);
            }
            if has_after {
                value = op(value, src[i + stride]);
            }
            dst[i] = value;
        }
    }
}

/// One connected component of the mask.
#[derive(Clone, Copy, Debug)]
struct Blob {
    label: u32,
    area_px: u32,
    sum_x: f64,
    sum_y: f64,
    /// Bounding box, inclusive: (x_min, y_min, x_max, y_max).
    bounds: (usize, usize, usize, usize),
}

impl Default for Blob {
    fn default() -> Self {
        Self { label: 0, area_px: 0, sum_x: 0.0, sum_y: 0.0, bounds: (usize::MAX, usize::MAX, 0, 0) }
    }
}

/// Two-pass 8-connected labelling with union-find; returns the blobs with their sizes.
fn label(mask: &[u8], width: usize, roi: &Roi, labels: &mut Vec<u32>, parents: &mut Vec<u32>) -> Vec<Blob> {
    labels.clear();
    labels.resize(mask.len(), 0);
    parents.clear();
    parents.push(0);
    for y in roi.y0..=roi.y1 {
        for x in roi.x0..=roi.x1 {
            let i = y * width + x;
            if mask[i] != 0 {
                labels[i] = first_pass_label(labels, parents, width, x, y);
            }
        }
    }
    let mut blobs: Vec<Blob> = vec![Blob::default(); parents.len()];
    let in_roi = (roi.y0..=roi.y1).flat_map(|y| (roi.x0..=roi.x1).map(move |x| y * width + x));
    for i in in_roi {
        let label = &mut labels[i];
        if *label != 0 {
            *label = find(parents, *label);
            let blob = &mut blobs[*label as usize];
            blob.label = *label;
            blob.area_px += 1;
            let (x, y) = (i % width, i / width);
            blob.sum_x += x as f64;
            blob.sum_y += y as f64;
            let (x0, y0, x1, y1) = blob.bounds;
            blob.bounds = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
        }
    }
    blobs.retain(|b| b.area_px > 0);
    blobs
}

fn first_pass_label(labels: &[u32], parents: &mut Vec<u32>, width: usize, x: usize, y: usize) -> u32 {
    let i = y * width + x;
    let mut neighbours = [0u32; 4];
    if x > 0 {
        neighbours[0] = labels[i - 1];
    }
    if y > 0 {
        neighbours[1] = labels[i - width];
        if x > 0 {
            neighbours[2] = labels[i - width - 1];
        }
        if x + 1 < width {
            neighbours[3] = labels[i - width + 1];
        }
    }
    let Some(smallest) = neighbours.iter().copied().filter(|l| *l != 0).min() else {
        parents.push(parents.len() as u32);
        return parents.len() as u32 - 1;
    };
    for other in neighbours.into_iter().filter(|l| *l != 0) {
        union(parents, smallest, other);
    }
    smallest
}

fn find(parents: &mut [u32], mut label: u32) -> u32 {
    while parents[label as usize] != label {
        let grandparent = parents[parents[label as usize] as usize];
        parents[label as usize] = grandparent;
        label = grandparent;
    }
    label
}

fn union(parents: &mut [u32], a: u32, b: u32) {
    let (root_a, root_b) = (find(parents, a), find(parents, b));
    let (low, high) = (root_a.min(root_b), root_a.max(root_b));
    parents[high as usize] = low;
}

fn choose(blobs: &[Blob], config: &DetectorConfig) -> Option<Blob> {
    let candidates = blobs.iter().filter(|b| b.area_px >= config.min_area_px);
    match config.choice {
        BlobChoice::Largest => candidates.max_by_key(|b| b.area_px).copied(),
        BlobChoice::Lowest => candidates.max_by(|a, b| mean_y(a).total_cmp(&mean_y(b))).copied(),
    }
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
fn soft_centroid(image: &ImageView<'_>, labels: &[u32], blob: Blob, config: &DetectorConfig) -> Found {
    let (width, height) = (image.width, image.height);
    let in_blob = |x: usize, y: usize| labels[y * width + x] == blob.label;
    let near_blob = |x: usize, y: usize| {
        let (x0, x1) = (x.saturating_sub(RING_PX), (x + RING_PX).min(width - 1));
        let (y0, y1) = (y.saturating_sub(RING_PX), (y + RING_PX).min(height - 1));
        (y0..=y1).any(|yy| (x0..=x1).any(|xx| in_blob(xx, yy)))
    };
    let full = interior_redness(image, labels, &blob);
    let floor = config.soft_floor;
    let (mut weight, mut sum_x, mut sum_y) = (0.0, 0.0, 0.0);
    let (x0, y0, x1, y1) = blob.bounds;
    let (x_lo, x_hi) = (x0.saturating_sub(RING_PX), (x1 + RING_PX).min(width - 1));
    let (y_lo, y_hi) = (y0.saturating_sub(RING_PX), (y1 + RING_PX).min(height - 1));
    for y in y_lo..=y_hi {
        for x in x_lo..=x_hi {
            if !near_blob(x, y) {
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
    Found { cx: sum_x / weight, cy: sum_y / weight, area_px: weight, blob_px: blob.area_px, near_border }
}

/// The mean redness of blob pixels whose four neighbours are in the blob too.
fn interior_redness(image: &ImageView<'_>, labels: &[u32], blob: &Blob) -> f64 {
    let (width, label) = (image.width, blob.label);
    let (mut sum, mut count, mut max) = (0.0, 0u32, 0.0f64);
    let (x0, y0, x1, y1) = blob.bounds;
    for i in (y0..=y1).flat_map(|y| (x0..=x1).map(move |x| y * width + x)) {
        if labels[i] != label {
            continue;
        }
        let value = redness(&image.rgb[i * 3..i * 3 + 3]);
        max = max.max(value);
        let (x, y) = (i % width, i / width);
        let interior = x > 0 && y > 0 && x + 1 < width && y + 1 < image.height && {
            [i - 1, i + 1, i - width, i + width].iter().all(|j| labels[*j] == label)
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
