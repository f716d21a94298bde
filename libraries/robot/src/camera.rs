//! The bottom camera's calibration, as `sensor_msgs/CameraInfo` states it: the pinhole and
//! plumb-bob distortion that naoqi_driver ships for 320x240 (not a per-robot calibration), and the
//! model itself (projection and its inverse), which the simulator's camera renders with. Pixel
//! coordinates follow OpenCV: the centre of pixel (i, j) is at (i, j), from the top-left corner.

use graspflow_schemas::sensor_msgs::CameraInfo;
use graspflow_schemas::std_msgs::Header;
use nalgebra::{Point2, Point3, Vector3};

/// A pinhole camera with plumb-bob distortion; pixels as OpenCV counts them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration {
    pub width: u32,
    pub height: u32,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    /// Plumb-bob coefficients k1, k2, p1, p2, k3.
    pub distortion: [f64; 5],
}

impl Default for Calibration {
    fn default() -> Self {
        Self::PEPPER_BOTTOM
    }
}

impl Calibration {
    /// Pepper's bottom (mouth) camera at 320x240 (`../shared/pepper-facts.md`).
    pub const PEPPER_BOTTOM: Calibration = Calibration {
        width: 320,
        height: 240,
        fx: 278.236,
        fy: 279.380,
        cx: 156.194,
        cy: 126.007,
        distortion: [-0.0481870, 0.0201858, 0.0030362, -0.0017224, 0.0],
    };

    /// The same camera at another resolution (the focal lengths and centre scale with it).
    pub fn scaled_to(&self, width: u32, height: u32) -> Calibration {
        let (sx, sy) = (f64::from(width) / f64::from(self.width), f64::from(height) / f64::from(self.height));
        Calibration {
            width,
            height,
            fx: self.fx * sx,
            fy: self.fy * sy,
            cx: self.cx * sx,
            cy: self.cy * sy,
            ..*self
        }
    }

    /// Normalised image coordinates (x/z, y/z) to distorted pixel coordinates.
    pub fn distort(&self, x: f64, y: f64) -> Point2<f64> {
        let [k1, k2, p1, p2, k3] = self.distortion;
        let r2 = x * x + y * y;
        let radial = 1.0 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
        let xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
        let yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
        Point2::new(self.fx * xd + self.cx, self.fy * yd + self.cy)
    }

    /// The inverse of [`Calibration::distort`], by fixed-point iteration (as OpenCV does).
    pub fn undistort(&self, pixel: Point2<f64>) -> (f64, f64) {
        let [k1, k2, p1, p2, k3] = self.distortion;
        let (xd, yd) = ((pixel.x - self.cx) / self.fx, (pixel.y - self.cy) / self.fy);
        let (mut x, mut y) = (xd, yd);
        for _ in 0..10 {
            let r2 = x * x + y * y;
            let radial = 1.0 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
            let dx = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
            let dy = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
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

    /// The calibration as a ROS 2 message with `header` (the image's header).
    pub fn camera_info(&self, header: Header) -> CameraInfo {
        let (fx, fy, cx, cy) = (self.fx, self.fy, self.cx, self.cy);
        CameraInfo {
            header,
            height: self.height,
            width: self.width,
            distortion_model: "plumb_bob".into(),
            d: self.distortion.to_vec(),
            k: [fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0],
            r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            p: [fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0],
            ..Default::default()
        }
    }
}
