//! Colour conversion of one rgb8 pixel, on OpenCV's HSV scales (hue 0..180, the rest 0..255), so
//! the pure-Rust threshold agrees with OpenCV's.

/// Hue (OpenCV's 0..180 scale), saturation and value (0..255) of one rgb8 pixel.
pub fn hsv(r: u8, g: u8, b: u8) -> (f32, u8, u8) {
    let (max, min) = (r.max(g).max(b), r.min(g).min(b));
    let saturation = if max > 0 { (255.0 * f32::from(max - min) / f32::from(max)).round() as u8 } else { 0 };
    (hue(r, g, b), saturation, max)
}

/// The hue alone, on OpenCV's 0..180 scale.
pub(super) fn hue(r: u8, g: u8, b: u8) -> f32 {
    let (r, g, b) = (f32::from(r), f32::from(g), f32::from(b));
    let max = r.max(g).max(b);
    let delta = max - r.min(g).min(b);
    if delta == 0.0 {
        return 0.0;
    }
    let hue_deg = if max == r {
        60.0 * (g - b) / delta
    } else if max == g {
        120.0 + 60.0 * (b - r) / delta
    } else {
        240.0 + 60.0 * (r - g) / delta
    };
    let hue_deg = if hue_deg < 0.0 { hue_deg + 360.0 } else { hue_deg };
    hue_deg / 2.0
}
