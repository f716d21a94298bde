//! The bottom camera's calibration, as `sensor_msgs/CameraInfo` states it: the pinhole and
//! plumb-bob distortion that naoqi_driver ships for 320x240 (not a per-robot calibration).

use graspflow_schemas::sensor_msgs::CameraInfo;
use graspflow_schemas::std_msgs::Header;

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
