//! The threshold as horizontal runs of red pixels, and the raw 8-connected components of those
//! runs: the only passes over the whole frame, and neither writes a frame-sized buffer.

use super::colour::hue;
use crate::{DetectorConfig, ImageView};

/// Red pixels `x0..x1` of row `y`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Run {
    pub y: usize,
    pub x0: usize,
    pub x1: usize,
}

/// A raw connected component of the thresholded pixels, before the opening.
#[derive(Clone, Copy, Debug)]
pub(super) struct Component {
    pub area_px: u32,
    /// Bounding box, inclusive: (x_min, y_min, x_max, y_max).
    pub bounds: (usize, usize, usize, usize),
}

/// Per-row buffers of the threshold, kept between frames.
#[derive(Clone, Debug, Default)]
pub(super) struct RowScratch {
    /// The first test's result at each byte offset of a row.
    flags: Vec<u8>,
    /// 1 at the offsets where a pixel starts (multiples of 3), else 0.
    pixel_starts: Vec<u8>,
}

impl RowScratch {
    fn prepare(&mut self, row_bytes: usize) {
        if self.pixel_starts.len() != row_bytes - 2 {
            self.pixel_starts = (0..row_bytes - 2).map(|i| u8::from(i % 3 == 0)).collect();
            self.flags.resize(row_bytes - 2, 0);
        }
    }
}

/// Appends the runs of red pixels of `image`, row by row, to the cleared `runs`.
pub(super) fn threshold(
    image: &ImageView<'_>,
    config: &DetectorConfig,
    scratch: &mut RowScratch,
    runs: &mut Vec<Run>,
) {
    runs.clear();
    if image.width == 0 {
        return;
    }
    let row_bytes = image.width * 3;
    scratch.prepare(row_bytes);
    let factor = saturation_floor_factor(config.saturation_min);
    for (y, row) in image.rgb.chunks_exact(row_bytes).enumerate() {
        if any_candidate(row, scratch, config.value_min, factor) {
            mark_candidates(row, scratch, config.value_min, factor);
            push_runs(y, row, &scratch.flags, config, runs);
        }
    }
}

/// `q` such that `delta >= (max * q) >> 8` follows from the saturation test
/// `510 * delta >= (2 * saturation_min - 1) * max`: a necessary condition in 8 bits.
fn saturation_floor_factor(saturation_min: u8) -> u16 {
    let factor = (2 * u32::from(saturation_min)).saturating_sub(1);
    (256 * factor / 510) as u16
}

/// The branch-free first test at byte offset `i` of a row, as if `row[i..i + 3]` were a pixel: red
/// is the largest channel, bright enough, and saturated enough by a necessary 8-bit bound. Only
/// the offsets `3 * x` are pixels (`start` is 1 there, else 0); testing the others too costs
/// little, because a contiguous pass over the bytes vectorises where a stride-3 one does not on
/// baseline x86-64.
#[inline(always)]
fn candidate(start: u8, r: u8, g: u8, b: u8, value_min: u8, factor: u16) -> u8 {
    let delta = r - r.min(g).min(b);
    let floor = ((u16::from(r) * factor) >> 8) as u8;
    u8::from((r >= g) & (r >= b) & (r >= value_min) & (delta >= floor)) & start
}

/// The row's bytes at offsets 0, 1 and 2, each as long as the flags.
fn channels(row: &[u8], n: usize) -> (&[u8], &[u8], &[u8]) {
    (&row[..n], &row[1..n + 1], &row[2..n + 2])
}

/// Whether any pixel of the row passes the first test; reads the row, writes nothing.
fn any_candidate(row: &[u8], scratch: &RowScratch, value_min: u8, factor: u16) -> bool {
    let (reds, greens, blues) = channels(row, scratch.pixel_starts.len());
    let pixels = scratch.pixel_starts.iter().zip(reds).zip(greens).zip(blues);
    pixels.fold(0, |any, (((&start, &r), &g), &b)| any | candidate(start, r, g, b, value_min, factor)) != 0
}

/// The first test's result for every offset of the row, into `scratch.flags`.
fn mark_candidates(row: &[u8], scratch: &mut RowScratch, value_min: u8, factor: u16) {
    let (reds, greens, blues) = channels(row, scratch.flags.len());
    let pixels = scratch.flags.iter_mut().zip(&scratch.pixel_starts).zip(reds).zip(greens).zip(blues);
    for ((((flag, &start), &r), &g), &b) in pixels {
        *flag = candidate(start, r, g, b, value_min, factor);
    }
}

/// The exact test, only for candidates (a small part of a frame); integer tests on value and
/// saturation before any hue.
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
    let hue = hue(p[0], p[1], p[2]);
    hue <= config.hue_low_max || hue >= config.hue_high_min
}

fn push_runs(y: usize, row: &[u8], flags: &[u8], config: &DetectorConfig, runs: &mut Vec<Run>) {
    let width = row.len() / 3;
    let mut start = None;
    for x in 0..=width {
        let red = x < width && flags[3 * x] != 0 && is_red(config, &row[x * 3..x * 3 + 3]);
        match (red, start) {
            (true, None) => start = Some(x),
            (false, Some(x0)) => {
                runs.push(Run { y, x0, x1: x });
                start = None;
            }
            _ => {}
        }
    }
}

/// Groups `runs` into 8-connected components; `of_run[i]` is the index in `out` of run i's.
pub(super) fn components(
    runs: &[Run],
    parents: &mut Vec<u32>,
    of_run: &mut Vec<u32>,
    out: &mut Vec<Component>,
) {
    parents.clear();
    parents.extend(0..runs.len() as u32);
    let mut previous = 0..0;
    let mut start = 0;
    while start < runs.len() {
        let y = runs[start].y;
        let end = start + runs[start..].iter().take_while(|run| run.y == y).count();
        if !previous.is_empty() && runs[previous.start].y + 1 == y {
            connect(runs, parents, previous, start..end);
        }
        previous = start..end;
        start = end;
    }
    collect(runs, parents, of_run, out);
}

/// Joins each run of a row to the runs of the row above that touch it, diagonals included.
fn connect(runs: &[Run], parents: &mut [u32], above: std::ops::Range<usize>, row: std::ops::Range<usize>) {
    for i in row {
        for j in above.clone() {
            if runs[i].x0 <= runs[j].x1 && runs[j].x0 <= runs[i].x1 {
                union(parents, i as u32, j as u32);
            }
        }
    }
}

fn collect(runs: &[Run], parents: &mut [u32], of_run: &mut Vec<u32>, out: &mut Vec<Component>) {
    out.clear();
    of_run.clear();
    for (i, run) in runs.iter().enumerate() {
        let root = find(parents, i as u32) as usize;
        let index = if root == i { push_component(out, run) } else { of_run[root] as usize };
        of_run.push(index as u32);
        let component = &mut out[index];
        component.area_px += (run.x1 - run.x0) as u32;
        let (x0, y0, x1, y1) = component.bounds;
        component.bounds = (x0.min(run.x0), y0.min(run.y), x1.max(run.x1 - 1), y1.max(run.y));
    }
}

/// A root comes before the runs it holds: union keeps the lower index as the root.
fn push_component(out: &mut Vec<Component>, run: &Run) -> usize {
    out.push(Component { area_px: 0, bounds: (run.x0, run.y, run.x1 - 1, run.y) });
    out.len() - 1
}

pub(super) fn find(parents: &mut [u32], mut label: u32) -> u32 {
    while parents[label as usize] != label {
        let grandparent = parents[parents[label as usize] as usize];
        parents[label as usize] = grandparent;
        label = grandparent;
    }
    label
}

pub(super) fn union(parents: &mut [u32], a: u32, b: u32) {
    let (root_a, root_b) = (find(parents, a), find(parents, b));
    let (low, high) = (root_a.min(root_b), root_a.max(root_b));
    parents[high as usize] = low;
}
