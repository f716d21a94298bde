//! A frame of one calibrated camera as a reference camera at the same place would have taken it:
//! every reference pixel's ray (the reference's own distortion undone) is projected through the
//! source camera's calibration and sampled there, bilinearly; rays the source did not see are
//! black. The networks were trained on the reference camera's pixels (the mark's (Cx, Cy)), so a
//! model trained with one calibrated camera works with another.

use graspflow_robot::camera::Calibration;
use nalgebra::Point2;

#[derive(Clone, Debug)]
pub struct Remap {
    source: Calibration,
    reference: Calibration,
    /// Per reference pixel, row-major: where it samples the source frame.
    samples: Vec<Option<(f32, f32)>>,
}

impl Remap {
    pub fn new(source: Calibration, reference: Calibration) -> Self {
        let (w, h) = (source.width as f32, source.height as f32);
        let samples = (0..reference.height)
            .flat_map(|v| (0..reference.width).map(move |u| (u, v)))
            .map(|(u, v)| {
                let (x, y) = reference.undistort(Point2::new(f64::from(u), f64::from(v)));
                let at = source.distort(x, y);
                let (su, sv) = (at.x as f32, at.y as f32);
                (su >= 0.0 && sv >= 0.0 && su <= w - 1.0 && sv <= h - 1.0).then_some((su, sv))
            })
            .collect();
        Self { source, reference, samples }
    }

    pub fn reference(&self) -> &Calibration {
        &self.reference
    }

    /// `rgb` (row-major `rgb8` at the source's size) as the reference camera sees it.
    pub fn apply(&self, rgb: &[u8]) -> Vec<u8> {
        let width = self.source.width as usize;
        let mut out = vec![0u8; self.samples.len() * 3];
        for (pixel, sample) in out.chunks_exact_mut(3).zip(&self.samples) {
            if let Some((su, sv)) = sample {
                bilinear(rgb, width, *su, *sv, pixel);
            }
        }
        out
    }
}

fn bilinear(rgb: &[u8], width: usize, su: f32, sv: f32, pixel: &mut [u8]) {
    let (u0, v0) = (su.floor() as usize, sv.floor() as usize);
    let (fu, fv) = (su - u0 as f32, sv - v0 as f32);
    let at = |u: usize, v: usize, c: usize| f32::from(rgb.get((v * width + u) * 3 + c).copied().unwrap_or(0));
    for (c, value) in pixel.iter_mut().enumerate() {
        let top = at(u0, v0, c) * (1.0 - fu) + at(u0 + 1, v0, c) * fu;
        let bottom = at(u0, v0 + 1, c) * (1.0 - fu) + at(u0 + 1, v0 + 1, c) * fu;
        *value = (top * (1.0 - fv) + bottom * fv).round() as u8;
    }
}
