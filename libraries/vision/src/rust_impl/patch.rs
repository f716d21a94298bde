//! One raw component in a window of its own (its bounding box and the centroid's ring around it):
//! the 3x3 opening, the 8-connected labelling and the ring run there, so their work follows the
//! blob, not the frame.
//!
//! The opening of the whole mask is the union of the openings of its components (an eroded pixel's
//! 3x3 lies in its own component, and so does every pixel its dilation reaches), so the windows
//! give the frame-wide result exactly.

use super::runs::{find, union, Component, Run};
use crate::RING_PX;

/// A window of the frame, `x0, y0` its top-left corner in image pixels.
#[derive(Clone, Debug, Default)]
pub(super) struct Patch {
    pub x0: usize,
    pub y0: usize,
    pub width: usize,
    pub height: usize,
    mask: Vec<u8>,
    scratch: Vec<u8>,
    labels: Vec<u32>,
    parents: Vec<u32>,
}

/// One connected component of the opened mask, in image coordinates.
#[derive(Clone, Copy, Debug)]
pub(super) struct Blob {
    pub label: u32,
    pub area_px: u32,
    pub sum_x: f64,
    pub sum_y: f64,
    /// Bounding box, inclusive: (x_min, y_min, x_max, y_max).
    pub bounds: (usize, usize, usize, usize),
    /// Its first pixel in raster order (y, x), which orders blobs as a frame-wide scan would.
    pub first: (usize, usize),
}

impl Blob {
    fn new(label: u32, x: usize, y: usize) -> Self {
        Self { label, area_px: 0, sum_x: 0.0, sum_y: 0.0, bounds: (x, y, x, y), first: (y, x) }
    }
}

impl Patch {
    /// Fills the window with the runs of component `index`, `RING_PX` zero pixels around them
    /// where the image goes on.
    pub fn fill(
        &mut self,
        component: &Component,
        index: u32,
        runs: &[Run],
        of_run: &[u32],
        image: (usize, usize),
    ) {
        let (x0, y0, x1, y1) = component.bounds;
        self.x0 = x0.saturating_sub(RING_PX);
        self.y0 = y0.saturating_sub(RING_PX);
        self.width = (x1 + 1 + RING_PX).min(image.0) - self.x0;
        self.height = (y1 + 1 + RING_PX).min(image.1) - self.y0;
        self.mask.clear();
        self.mask.resize(self.width * self.height, 0);
        for run in runs.iter().zip(of_run).filter(|(_, of)| **of == index).map(|(run, _)| run) {
            let row = (run.y - self.y0) * self.width;
            self.mask[row + run.x0 - self.x0..row + run.x1 - self.x0].fill(1);
        }
    }

    /// Opens the window's mask and labels what is left.
    pub fn blobs(&mut self, out: &mut Vec<Blob>) {
        self.open_3x3();
        self.label(out);
    }

    /// Marks, in the window's mask, the pixels within `RING_PX` (in x and in y) of blob `label`:
    /// the blob and its ring. Separable, as the opening.
    pub fn mark_near(&mut self, label: u32) {
        for (flag, l) in self.mask.iter_mut().zip(&self.labels) {
            *flag = u8::from(*l == label);
        }
        let size = (self.width, self.height);
        for _ in 0..RING_PX {
            pass(&self.mask, &mut self.scratch, size, 1, |a, b| a | b);
            pass(&self.scratch, &mut self.mask, size, self.width, |a, b| a | b);
        }
    }

    /// Whether image pixel (x, y) is marked by [`Patch::mark_near`]; false outside the window.
    pub fn is_near(&self, x: usize, y: usize) -> bool {
        self.index(x, y).is_some_and(|i| self.mask[i] != 0)
    }

    /// The label of image pixel (x, y); 0 outside the window.
    pub fn label_at(&self, x: usize, y: usize) -> u32 {
        self.index(x, y).map_or(0, |i| self.labels[i])
    }

    fn index(&self, x: usize, y: usize) -> Option<usize> {
        let inside =
            (self.x0..self.x0 + self.width).contains(&x) && (self.y0..self.y0 + self.height).contains(&y);
        inside.then(|| (y - self.y0) * self.width + x - self.x0)
    }

    /// Erosion then dilation with a 3x3 square, each separable: a 3-wide pass along rows, then
    /// along columns. Outside the window counts as neither: where the window ends inside the image
    /// its edge pixels are zero either way, and where it ends at the image's edge this is OpenCV's
    /// default border, so a mark at the edge survives.
    fn open_3x3(&mut self) {
        self.scratch.clear();
        self.scratch.resize(self.mask.len(), 0);
        let size = (self.width, self.height);
        for combine in [|a: u8, b: u8| a & b, |a: u8, b: u8| a | b] {
            pass(&self.mask, &mut self.scratch, size, 1, combine);
            pass(&self.scratch, &mut self.mask, size, self.width, combine);
        }
    }

    /// Two-pass 8-connected labelling with union-find.
    fn label(&mut self, out: &mut Vec<Blob>) {
        self.labels.clear();
        self.labels.resize(self.mask.len(), 0);
        self.parents.clear();
        self.parents.push(0);
        for i in 0..self.mask.len() {
            if self.mask[i] != 0 {
                self.labels[i] = self.first_pass_label(i % self.width, i / self.width);
            }
        }
        self.resolve(out);
    }

    fn first_pass_label(&mut self, x: usize, y: usize) -> u32 {
        let (i, width) = (y * self.width + x, self.width);
        let mut neighbours = [0u32; 4];
        if x > 0 {
            neighbours[0] = self.labels[i - 1];
        }
        if y > 0 {
            neighbours[1] = self.labels[i - width];
            if x > 0 {
                neighbours[2] = self.labels[i - width - 1];
            }
            if x + 1 < width {
                neighbours[3] = self.labels[i - width + 1];
            }
        }
        let Some(smallest) = neighbours.iter().copied().filter(|l| *l != 0).min() else {
            self.parents.push(self.parents.len() as u32);
            return self.parents.len() as u32 - 1;
        };
        for other in neighbours.into_iter().filter(|l| *l != 0) {
            union(&mut self.parents, smallest, other);
        }
        smallest
    }

    /// Replaces each label by its root and sums the blobs' moments in image coordinates.
    fn resolve(&mut self, out: &mut Vec<Blob>) {
        out.clear();
        let mut slot = vec![u32::MAX; self.parents.len()];
        for i in 0..self.labels.len() {
            if self.labels[i] == 0 {
                continue;
            }
            let root = find(&mut self.parents, self.labels[i]);
            self.labels[i] = root;
            let (x, y) = (self.x0 + i % self.width, self.y0 + i / self.width);
            if slot[root as usize] == u32::MAX {
                slot[root as usize] = out.len() as u32;
                out.push(Blob::new(root, x, y));
            }
            let blob = &mut out[slot[root as usize] as usize];
            blob.area_px += 1;
            blob.sum_x += x as f64;
            blob.sum_y += y as f64;
            let (x0, y0, x1, y1) = blob.bounds;
            blob.bounds = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
        }
    }
}

/// `dst[i] = src[i - stride] op src[i] op src[i + stride]` over the window, neighbours outside it
/// left out; a row at a time so that the loops vectorise.
fn pass(src: &[u8], dst: &mut [u8], (width, height): (usize, usize), stride: usize, op: fn(u8, u8) -> u8) {
    if stride == 1 {
        for (src_row, dst_row) in src.chunks_exact(width).zip(dst.chunks_exact_mut(width)) {
            along_row(src_row, dst_row, op);
        }
    } else {
        for y in 0..height {
            let rows =
                [y.saturating_sub(1), y, (y + 1).min(height - 1)].map(|r| &src[r * width..(r + 1) * width]);
            let dst_row = &mut dst[y * width..(y + 1) * width];
            for (((out, &above), &here), &below) in dst_row.iter_mut().zip(rows[0]).zip(rows[1]).zip(rows[2])
            {
                *out = op(op(above, here), below);
            }
        }
    }
}

/// One row of the horizontal pass; the first and last pixels have one neighbour.
fn along_row(src: &[u8], dst: &mut [u8], op: fn(u8, u8) -> u8) {
    let width = src.len();
    if width == 1 {
        dst[0] = src[0];
        return;
    }
    dst[0] = op(src[0], src[1]);
    dst[width - 1] = op(src[width - 1], src[width - 2]);
    let inner = dst[1..width - 1].iter_mut().zip(&src[..width - 2]).zip(&src[1..width - 1]).zip(&src[2..]);
    for (((out, &left), &here), &right) in inner {
        *out = op(op(left, here), right);
    }
}
