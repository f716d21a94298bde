//! **`gaze`**: the robot finds the cube itself. When a grasp is asked for, the head searches for
//! the red mark (a raster over the workspace, middle row first, within the head's limits and at a share
//! of its top speed), confirms it in several consecutive detections, brings it to where the
//! demonstrations saw it by visual servoing on (Cx, Cy) with head yaw and pitch, and waits until
//! the head has settled (every stamped joint reading of the last `settle_secs` on the set-point).
//! Only then does it publish the detection of that settled frame on `ready`: the selector and the
//! generator act on these alone. A mark lost while servoing starts the search again; no ready view
//! within `search_budget_secs` ends the request as `not_found`, with no arm motion. Only frames
//! taken with the head settled are looked at, so a detection is never paired with the wrong view;
//! the budget runs on the node's own clock, so a detection stream that stops still ends the search.
//!
//! The final views come from the demonstrations' distribution: the demonstrator drew its head
//! views uniformly in yaw -0.6..0.6 rad and pitch -0.3..0.5 rad, keeping those that saw the mark at
//! least 15 px inside the image; the gaze searches and servos within the same ranges and ends with
//! the mark within `tolerance_px` of the image centre, or (at the edge of the ranges) at least 15 px
//! inside the image. So every ready view lies inside the collection's support.
//!
//! - Subscribes to `request` (`graspflow_msgs/msg/GraspRequest`: grasp now), `detection`
//!   (`graspflow_msgs/msg/MarkerDetection`, every frame's) and `joint_states`
//!   (`sensor_msgs/msg/JointState`, the head's measured angles by stamp).
//! - Publishes `head_commands` (`sensor_msgs/msg/JointState`: HeadYaw and HeadPitch set-points,
//!   each checked against the head's limits and `speed_fraction` of its top speeds before it goes
//!   out), `ready` (`graspflow_msgs/msg/MarkerDetection`: the detection of the ready view) and
//!   `status` (`graspflow_msgs/msg/GazeStatus`: searching, confirming, servoing, ready, not_found,
//!   and `idle` twice a second while waiting, once the camera chain and joint states flow).
//!
//! Parameters (defaults): `target_cx_px`/`target_cy_px` (160, 120), `tolerance_px` (8),
//! `confirm_frames` (3), `lost_frames` (4), `dwell_frames` (2), `search_budget_secs` (8),
//! `settle_secs` (0.15), `settle_tolerance_rad` (0.006), `yaw_min_rad`/`yaw_max_rad` (-0.6, 0.6)
//! and `pitch_min_rad`/`pitch_max_rad` (-0.3, 0.5), checked against Pepper's head limits when the
//! pipeline is validated, `speed_fraction` (0.3, in (0, 1]), `servo_gain` (0.9),
//! `command_rate_hz` (50), `backend` (`topic`: set-points on `head_commands`; `naoqi`: also
//! `ALMotion.setAngles` with `speed_fraction` through the NAOqi sidecar), `naoqi_sidecar`
//! (`/tmp/graspflow-naoqi/sidecar.sock`), `urdf` (the committed Pepper).

mod gaze;
mod head;
pub mod node;
mod scan;

pub use gaze::{Gaze, GazeConfig, GazeOutput};
pub use head::{step_toward, HeadAngles, HeadCommandError, HeadLimits};
pub use node::{run, PROGRAM};
pub use scan::{scan_pattern, SCAN_STEP_RAD};
