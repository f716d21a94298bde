//! The bottom camera's pinhole model with plumb-bob distortion (naoqi_driver's 320x240 defaults).
//! Pixel coordinates follow OpenCV: the centre of pixel (i, j) is at (i, j), measured from the
//! top-left corner.

use nalgebra::{Point2, Point3, Vector3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intrinsics {
    pub width: u32,
    pub height: u32,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    pub k1: f64,
    pub k2: f64,
    pub p1: f64,
    pub p2: f64,
}

impl Default for Intrinsics {
    fn default() -> Self {
        let c = graspflow_robot::camera::Calibration::PEPPER_BOTTOM;
        let [k1, k2, p1, p2, _] = c.distortion;
        Self { width: c.width, height: c.height, fx: c.fx, fy: c.fy, cx: c.cx, cy: c.cy, k1, k2, p1, p2 }
    }
}

impl Intrinsics {
    /// Normalised image coordinates (x/z, y/z) to distorted pixel coordinates.
    pub fn distort(&self, x: f64, y: f64) -> Point2<f64> {
        let r2 = x * x + y * y;
        let radial = 1.0 + self.k1 * r2 + self.k2 * r2 * r2;
        let xd = x * radial + 2.0 * self.p1 * x * y + self.p2 * (r2 + 2.0 * x * x);
        let yd = y * radial + self.p1 * (r2 + 2.0 * y * y) + 2.0 * self.p2 * x * y;
        Point2::new(self.fx * xd + self.cx, self.fy * yd + self.cy)
    }

    /// The inverse of [`Intrinsics::distort`], by fixed-point iteration (as OpenCV does).
    pub fn undistort(&self, pixel: Point2<f64>) -> (f64, f64) {
        let (xd, yd) = ((pixel.x - self.cx) / self.fx, (pixel.y - self.cy) / self.fy);
        let (mut x, mut y) = (xd, yd);
        for _ in 0..10 {
            let r2 = x * x + y * y;
            let radial = 1.0 + self.k1 * r2 + self.k2 * r2 * r2;
            let dx = 2.0 * self.p1 * x * y + self.p2 * (r2 + 2.0 * x * x);
            let dy = self.p1 * (r2 + 2.0 * y * y) + 2.0 * self.p2 * x * y;
            x = (xd - dx) / radial;
            y = (yd - dy) / radial;
        }
        (x, y)
    }

    /// Where a point in the optical frame (z forward) lands in the image; `None` behind the camera.
    pub fn project(&self, camera_from_point: &Point3<f64>) -> Option<Point2<f64>> {
        (camera_from_point.z > 1e-6).then(|| {
            self.distort(camera_from_point.x / camera_from_point.z, camera_from_point.y / camera_from_point.z)
        })
    }

    /// The direction (optical frame, not normalised) that a pixel position sees.
    pub fn ray(&self, pixel: Point2<f64>) -> Vector3<f64> {
        let (x, y) = self.undistort(pixel);
        Vector3::new(x, y, 1.0)
    }
}
