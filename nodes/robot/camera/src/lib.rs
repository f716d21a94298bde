//! **`camera`**: the graph's camera. It turns a source of pictures into `sensor_msgs/msg/Image`
//! frames, `rgb8` at the configured size, stamped when taken.
//!
//! - Publishes `image` (`sensor_msgs/msg/Image`) and, when wired, `camera_info`
//!   (`sensor_msgs/msg/CameraInfo`, with each image's header: the `calibration`'s intrinsics scaled
//!   to the published size).
//! - Subscribes to `input` (`sensor_msgs/msg/Image`) only with `source: sim`: the simulator's
//!   frames pass through (converted and resized if they differ; their stamps kept).
//!
//! Sources (parameter `source`): `sim`; `folder` (`path`: a folder of PNG files, played in name
//! order at `fps`, `loop` to repeat); `naoqi` (Pepper's bottom camera as `ALVideoDevice` gives
//! it, through the NAOqi sidecar at `naoqi_sidecar`: a real Pepper, or qiBullet's world; the
//! camera's own calibration comes from the sidecar, a camera without one is an error, and each
//! frame is remapped to the `reference` camera the networks were trained with, `pepper_bottom`
//! by default, see [`reference`]); with the `opencv` feature also `video` (`path`: a video file)
//! and `device` (`device`: a V4L2 index such as `0` or a path such as `/dev/video0`).
//!
//! Parameters (defaults): `source` (`sim`), `fps` (30; folder and video pacing), `width` (320),
//! `height` (240), `loop` (false), `frame_id` (`CameraBottom_optical_frame`), `calibration`
//! (`pepper_bottom`: naoqi_driver's defaults for the bottom camera). A source that cannot
//! be opened is an error at start naming it; a file or frame that cannot be used is logged,
//! counted and skipped. A folder or video that ends ends the node (and a run whose sources all
//! ended).

pub mod convert;
pub mod folder;
pub mod node;
pub mod reference;
pub use node::{run, PROGRAM};

#[cfg(feature = "opencv")]
pub mod capture;
