//! Pixels into the graph's one format: packed rgb8 at the configured size.

/// How the source's samples are laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    Gray,
    GrayAlpha,
    Rgb,
    Rgba,
    /// OpenCV's native order.
    Bgr,
}

impl Layout {
    pub fn channels(&self) -> usize {
        match self {
            Self::Gray => 1,
            Self::GrayAlpha => 2,
            Self::Rgb | Self::Bgr => 3,
            Self::Rgba => 4,
        }
    }
}

/// A decoded frame before conversion, 8 bits per sample, rows packed.
#[derive(Clone, Debug, PartialEq)]
pub struct RawFrame {
    pub width: usize,
    pub height: usize,
    pub layout: Layout,
    pub samples: Vec<u8>,
}

#[derive(Debug, thiserror::Error, PartialEq)]
#[error("a {width}x{height} {layout:?} frame needs {needed} bytes, has {have}")]
pub struct FrameSizeError {
    pub width: usize,
    pub height: usize,
    pub layout: Layout,
    pub needed: usize,
    pub have: usize,
}

/// Converts to rgb8 and resizes (bilinear, pixel centres aligned) to `width` x `height`.
pub fn to_rgb8(frame: &RawFrame, width: usize, height: usize) -> Result<Vec<u8>, FrameSizeError> {
    let needed = frame.width * frame.height * frame.layout.channels();
    if frame.samples.len() != needed || frame.width == 0 || frame.height == 0 {
        let (w, h, layout, have) = (frame.width, frame.height, frame.layout, frame.samples.len());
        return Err(FrameSizeError { width: w, height: h, layout, needed, have });
    }
    let rgb = rgb_of(frame);
    if (frame.width, frame.height) == (width, height) {
        return Ok(rgb);
    }
    Ok(resize(&rgb, (frame.width, frame.height), (width, height)))
}

fn rgb_of(frame: &RawFrame) -> Vec<u8> {
    let channels = frame.layout.channels();
    let pixels = frame.samples.chunks_exact(channels);
    match frame.layout {
        Layout::Rgb => frame.samples.clone(),
        Layout::Rgba => pixels.flat_map(|p| [p[0], p[1], p[2]]).collect(),
        Layout::Bgr => pixels.flat_map(|p| [p[2], p[1], p[0]]).collect(),
        Layout::Gray | Layout::GrayAlpha => pixels.flat_map(|p| [p[0]; 3]).collect(),
    }
}

fn resize(rgb: &[u8], (src_w, src_h): (usize, usize), (dst_w, dst_h): (usize, usize)) -> Vec<u8> {
    let mut out = Vec::with_capacity(dst_w * dst_h * 3);
    let scale_x = src_w as f64 / dst_w as f64;
    let scale_y = src_h as f64 / dst_h as f64;
    for y in 0..dst_h {
        let (y0, y1, fy) = taps((y as f64 + 0.5) * scale_y - 0.5, src_h);
        for x in 0..dst_w {
            let (x0, x1, fx) = taps((x as f64 + 0.5) * scale_x - 0.5, src_w);
            for c in 0..3 {
                let at = |xx: usize, yy: usize| f64::from(rgb[(yy * src_w + xx) * 3 + c]);
                let top = at(x0, y0) * (1.0 - fx) + at(x1, y0) * fx;
                let bottom = at(x0, y1) * (1.0 - fx) + at(x1, y1) * fx;
                out.push((top * (1.0 - fy) + bottom * fy).round() as u8);
            }
        }
    }
    out
}

/// The two source samples around `position` and the weight of the second, clamped to the edge.
fn taps(position: f64, len: usize) -> (usize, usize, f64) {
    let clamped = position.clamp(0.0, (len - 1) as f64);
    let first = clamped.floor() as usize;
    (first, (first + 1).min(len - 1), clamped - first as f64)
}
