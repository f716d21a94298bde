//! **`executor`**: the only node that commands an arm. It validates every trajectory before it
//! moves anything, streams set-points while watching the measured joints, and holds the arm where
//! it is on a tolerance violation, an emergency stop, or a silent joint-state feed.
//!
//! - Subscribes to `trajectory` (`trajectory_msgs/msg/JointTrajectory`), `joint_states`
//!   (`sensor_msgs/msg/JointState`), `estop` (`std_msgs/msg/Bool`, optional: `true` engages and
//!   latches until `false`) and `grasp_request` (`graspflow_msgs/msg/GraspRequest`, optional: arms
//!   the executor for one trajectory).
//! - Publishes `joint_commands` (`sensor_msgs/msg/JointState` set-points, one per control period,
//!   the first of a trajectory as soon as it is validated: the node waits on all its inputs at
//!   once, and that first set-point is noted in the hop trace as the trajectory's frame's)
//!   and `status` (`graspflow_msgs/msg/ExecutionStatus`: rejected with its reason, executing,
//!   succeeded, or aborted with its reason).
//!
//! Validation ([`validate`]) corrects only a value within `max_correction_rad` (0.05) past a joint
//! limit or the elbow's anti-collision range, onto it, and says so in the `executing` status
//! ("corrected N values by up to X rad"); it rejects everything else: joint names that are not exactly one arm's six,
//! non-finite values, positions outside the URDF limits or NAOqi's elbow anti-collision table,
//! segments faster than the URDF velocity limit or with larger accelerations than
//! `max_acceleration_rad_per_s2`, times that do not increase, and a start farther than
//! `start_tolerance_rad` from the measured state.
//!
//! The table: with `table_top_z_m`, `table_x_m` and `table_y_m` (the table top's height and
//! extent in the torso frame, which on a real robot the user measures: see
//! `pipelines/grasp_pepper.yaml`) it also refuses, before moving, a plan that brings any link of
//! the arm, shoulder to fingertips, nearer the top than `table_margin_m` (0.003) at any moment,
//! the hand closed at the goal included, naming the link and the time ([`TableGuard`]). Without
//! them it warns at start that nothing keeps the arm off the table.
//!
//! Gating: with a `grasp_request` input wired, a request arms the executor, and it executes the
//! first trajectory computed from a frame taken at least `settle_secs` after the request (so the
//! scene the frame shows is the requested one); without it, any trajectory that arrives while idle.
//!
//! Backends: `topic` (default) streams the set-points on `joint_commands`, which the simulator
//! (or any bridge) follows; `naoqi` also hands each validated plan to the NAOqi sidecar
//! (`libraries/naoqi/naoqi/graspflow_naoqi.py`, at the unix socket `naoqi_sidecar`; it checks limits and speeds
//! again itself), which runs it with
//! `ALMotion.angleInterpolation`, and sends it every stop. The companion program
//! **`naoqi_joint_states`** (`nodes/robot/naoqi_joint_states/`) publishes the robot's measured angles from the same
//! sidecar as `joint_states`.
//!
//! Parameters (defaults): `backend` (`topic`), `naoqi_sidecar` (`/tmp/graspflow-naoqi/sidecar.sock`),
//! `control_rate_hz` (50), `path_tolerance_rad` (0.25),
//! `goal_tolerance_rad` (0.05), `goal_time_secs` (1.0), `watchdog_secs` (0.1),
//! `start_tolerance_rad` (0.1), `max_acceleration_rad_per_s2` (40), `settle_secs` (0.5),
//! `close_hand_to` (none: the hand stays), `close_secs` (0.6), `grip_secs` (0: the closed hand held
//! still before the lift), `lift_rad` (0: after closing, pitch the shoulder up this much over
//! `lift_secs`, 1.0, along a cubic from rest to rest, to lift what the hand holds),
//! `max_correction_rad` (0.05), `table_top_z_m`, `table_x_m`, `table_y_m` (`[lower, upper]`),
//! `table_margin_m` (0.003),
//! `urdf` (the committed Pepper).

mod executor;
mod limits;
pub mod node;
mod plan;
mod table;
pub mod validate;

pub use executor::{Executor, ExecutorConfig, Output};
pub use limits::{ArmLimits, JointLimit};
pub use node::{run, PROGRAM};
pub use plan::{Corrections, Plan};
pub use table::{TableGuard, TableScene, TooClose};
pub use validate::{validate, Rejection, ValidationConfig};
