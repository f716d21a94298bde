//! **`trajectory_generator`**: on each arm choice, the GRU of that arm generates the remaining 20
//! points of a 21-point joint trajectory from {Cx, Cy, HeadPitch, HeadYaw, J0}, J0 being the arm's
//! measured joint state (the paper's one-to-many generator).
//!
//! - Subscribes to `choice` (`graspflow_msgs/msg/ArmChoice`) and `joint_states`
//!   (`sensor_msgs/msg/JointState`: the latest one stamped at or before the frame gives J0, so
//!   the trajectory does not depend on which message arrived first).
//! - Publishes `trajectory` (`trajectory_msgs/msg/JointTrajectory`: the arm's 6 joints, 21 points
//!   evenly spaced over `duration_secs`, the first being J0, stamped with the camera frame's stamp)
//!   and `timing` (`graspflow_msgs/msg/TrajectoryTiming`: inference time and
//!   frame-to-trajectory latency).
//!
//! The trajectory is the network's raw output: nothing is bounded or projected here, where no
//! check would see it. The node counts (in `timing`) the generated values outside the range the
//! network was trained on and the points whose elbow roll is outside NAOqi's anti-collision range
//! for their elbow yaw; the executor corrects small excursions, counts them, and refuses larger
//! ones. A choice is skipped (logged) when no joint state holding the arm's joints has arrived.
//!
//! Parameters (defaults): `model` (folder with `gru_left`/`gru_right`; the committed
//! `models/pepper-sim`), `duration_secs` (2.5).

mod generator;
pub mod node;

pub use generator::{GenerateError, Generated, Generator};
pub use node::{run, PROGRAM};
