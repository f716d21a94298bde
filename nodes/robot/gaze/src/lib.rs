//! **`gaze`**: the robot finds the cube itself. When a grasp is asked for and the mark is already
//! in view (at least `edge_margin_px` inside the image, seen in `confirm_frames` frames in a row,
//! the head at rest), the next frame is the ready view: the head does not move. Otherwise the head
//! searches: the scan views of a raster over the workspace, middle row first, leaving out the views
//! the head's own view already covers and sweeping to the far end of the row first; every frame
//! counts, those taken while the head turns too (placed by the head angles at their stamp, carried
//! forward from the joint state before at the head's velocity). A sighting turns the head by the
//! least that brings the mark into a box around the target (the image centre, 110 x 75 px either
//! way: 35 px inside the margin), re-aimed by later sightings on the way; the ready view
//! is a frame taken with the head at rest (the readings of the last `settle_secs` close together and
//! turning slower than `settle_speed_rad_per_s`, by the measured velocities where the joint states
//! carry them) that shows the mark inside the margin. Only then does it publish that frame's
//! detection on `ready`: the selector and the generator act on these alone. A mark lost for
//! `lost_frames` starts the search again; no ready view within `search_budget_secs` ends the
//! request as `not_found`, with no arm motion. The budget runs on the node's own clock, so a
//! detection stream that stops still ends the search.
//!
//! The ready views come from the demonstrations' distribution: the demonstrator drew its head
//! views uniformly in yaw -0.6..0.6 rad and pitch -0.3..0.5 rad, keeping those that saw the mark at
//! least 15 px inside the image; the gaze searches and servos within the same ranges and accepts a
//! view with the mark at least `edge_margin_px` (15) inside the image. So every ready view lies
//! inside the collection's support (the hand errors of views taken in place and of views centred
//! on the mark are the same: `benches/README.md`, "grasp now to motion").
//!
//! - Subscribes to `request` (`graspflow_msgs/msg/GraspRequest`: grasp now), `detection`
//!   (`graspflow_msgs/msg/MarkerDetection`, every frame's) and `joint_states`
//!   (`sensor_msgs/msg/JointState`, the head's measured angles by stamp).
//! - Publishes `head_commands` (`sensor_msgs/msg/JointState`: HeadYaw and HeadPitch set-points,
//!   each checked against the head's limits and `speed_fraction` of its top speeds before it goes
//!   out), `ready` (`graspflow_msgs/msg/MarkerDetection`: the detection of the ready view) and
//!   `status` (`graspflow_msgs/msg/GazeStatus`: searching, servoing (turning to the mark, or
//!   holding on it), ready, not_found,
//!   and `idle` twice a second while waiting, once the camera chain and joint states flow).
//!
//! Parameters (defaults): `target_cx_px`/`target_cy_px` (160, 120), `tolerance_px` (unset: a
//! view at rest is ready with the mark anywhere inside the margin; set, only within this of the
//! target), `edge_margin_px` (15), `confirm_frames` (3), `lost_frames` (4), `dwell_frames` (1),
//! `search_budget_secs` (8), `settle_secs` (0.1), `settle_tolerance_rad` (0.006),
//! `settle_speed_rad_per_s` (0.05, the arm selector's bound), `yaw_min_rad`/`yaw_max_rad`
//! (-0.6, 0.6) and `pitch_min_rad`/`pitch_max_rad` (-0.3, 0.5), checked against Pepper's head limits
//! when the pipeline is validated, `speed_fraction` (0.6, in (0, 1]), `servo_gain` (0.9),
//! `hold_half_width_px`/`hold_half_height_px` (110, 75, within 0..160 and 0..120; 0 and 0 centre the mark),
//! `command_rate_hz` (50), `backend` (`topic`: set-points on `head_commands`; `naoqi`: also
//! `ALMotion.setAngles` with `speed_fraction` through the NAOqi sidecar), `naoqi_sidecar`
//! (`/tmp/graspflow-naoqi/sidecar.sock`), `urdf` (the committed Pepper).

mod gaze;
mod head;
pub mod node;
mod scan;
mod track;

pub use gaze::{Gaze, GazeConfig, GazeOutput};
pub use head::{step_toward, HeadAngles, HeadCommandError, HeadLimits};
pub use node::{run, PROGRAM};
pub use scan::{scan_from, scan_pattern, scan_rows, SCAN_STEP_RAD};
