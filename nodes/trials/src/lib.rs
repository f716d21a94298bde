//! **`trials`**: runs a grasping experiment against the graph. For each trial it places the cube
//! (on the simulator, through the request), points the head so that the mark is well inside the
//! image, waits for the outcome, and at the end writes a report: trials, successes, success rate,
//! final hand errors, arm choices, and camera-frame-to-trajectory latency.
//!
//! - Publishes `grasp_request` (`graspflow_msgs/msg/GraspRequest`).
//! - Subscribes to `grasp_result` (`graspflow_msgs/msg/GraspResult`, the simulator's verdict),
//!   `status` (`graspflow_msgs/msg/ExecutionStatus`, optional: a rejected or aborted execution
//!   ends its trial as a failure) and `timing` (`graspflow_msgs/msg/TrajectoryTiming`, optional:
//!   the latencies reported).
//!
//! Placements: `random` (uniform in the reachable band of the table, x 0.225..0.275 m,
//! |y| 0.025..0.275 m, either side, the band the marked positions span) or `grid` (the 24 marked positions in turn). The arm counted as
//! correct is the one the demonstrator would use (the cube's side; either within the 3 cm middle
//! band).
//!
//! Parameters (defaults): `count` (20), `seed` (0), `placement` (`random`), `trial_timeout_secs`
//! (15), `pause_secs` (0.3), `startup_timeout_secs` (60: how long to wait for the first
//! trajectory timing before starting), `urdf` (the committed Pepper).

pub mod node;
mod setup;
mod tally;

pub use setup::{plan_trials, PlacementMode, TrialSetup};
pub use tally::{percentile, Outcome, Report, Tally};
