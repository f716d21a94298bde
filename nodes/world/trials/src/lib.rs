//! **`trials`**: runs a grasping experiment against the graph, as a test harness on the simulator
//! side. For each trial it sets the simulated world up (`scene`: where the cube is, how high the
//! table, how far the arms' start is perturbed; ground truth only the simulator reads), asks the
//! robot to grasp (`grasp_request`: "grasp now", nothing about where), and waits for the outcome:
//! the gaze's `not_found`, an execution rejected or aborted, or the simulator's verdict when the
//! hand closed. Every failure has a reason (`not_found`, `wrong_arm`, `rejected`, `aborted`,
//! `collision`, `missed`, `timeout`). At the end it writes the report, and into the run folder a
//! per-trial JSON Lines file (`trials.jsonl`) and a top-down success map (`success_map.png`).
//!
//! - Publishes `scene` (`graspflow_msgs/msg/SimScene`) and `grasp_request`
//!   (`graspflow_msgs/msg/GraspRequest`).
//! - Subscribes to `grasp_result` (`graspflow_msgs/msg/GraspResult`), `status`
//!   (`graspflow_msgs/msg/ExecutionStatus`, optional), `timing`
//!   (`graspflow_msgs/msg/TrajectoryTiming`, optional: latencies, clamping flags) and `gaze`
//!   (`graspflow_msgs/msg/GazeStatus`, optional: search times, `not_found`; its first status tells
//!   that the graph is up), `detection` (`graspflow_msgs/msg/MarkerDetection`, optional: whether the
//!   frame before the request showed the mark at least 15 px inside the image) and `joint_commands`
//!   (`sensor_msgs/msg/JointState`, optional: the first command after the request, for "grasp now"
//!   to motion).
//!
//! Placements (`placement`): `random` (uniform in the band the marked positions span, x
//! 0.225..0.275 m, |y| 0.025..0.275 m, either side), `grid` (the 24 marked positions in turn) or
//! `extrapolate` (up to 15 mm beyond that band, where the arm's IK still reaches). The arm counted
//! as correct is the one the demonstrator would use (the cube's side; either within the 3 cm middle
//! band); a failed trial with the other arm fails as `wrong_arm`.
//!
//! Parameters (defaults): `count` (20), `seed` (0), `placement` (`random`), `start_noise_rad`
//! (0.2: each arm joint's start within this of the demonstrated start, the augmentation's range),
//! `table_height_offset_m` (0), `trial_timeout_secs` (25), `pause_secs` (0.3: after the scene,
//! before the request, and between trials), `startup_timeout_secs` (60: how long to wait for the
//! graph), `urdf` (the committed Pepper).

mod map;
pub mod node;
mod setup;
mod tally;

pub use map::{draw_success_map, MapError};
pub use node::{run, PROGRAM};
pub use setup::{plan_trials, PlacementMode, TrialSetup, EXTRAPOLATE_M, OVERLAP_BAND_M};
pub use tally::{
    arm_name, percentile, Conditions, Outcome, Report, Tally, ABORTED, COLLISION, MISSED, NOT_FOUND,
    REJECTED, TIMEOUT, WRONG_ARM,
};
