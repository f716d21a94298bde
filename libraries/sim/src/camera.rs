//! The bottom camera the simulator renders with: the robot library's calibration (naoqi_driver's
//! 320x240 defaults, pinhole with plumb-bob distortion), the same numbers the camera node publishes
//! as `sensor_msgs/CameraInfo`, so a viewer projects into the image exactly as it was rendered.

pub use graspflow_robot::camera::Calibration as Intrinsics;
