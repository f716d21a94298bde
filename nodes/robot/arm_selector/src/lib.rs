//! **`arm_selector`**: picks the arm that grasps a detected mark, with the paper's RBF SVM on
//! {Cx, Cy, HeadPitch, HeadYaw}.
//!
//! - Subscribes to `detection` (`graspflow_msgs/msg/MarkerDetection`) and `joint_states`
//!   (`sensor_msgs/msg/JointState`, for `HeadYaw` and `HeadPitch`).
//! - Publishes `choice` (`graspflow_msgs/msg/ArmChoice`): the arm, the four features it was chosen
//!   from and the SVM's decision value, stamped with the camera frame's stamp.
//!
//! A detection is paired with the latest joint state stamped at or before the frame (never a
//! later one, so the choice does not depend on which message arrived first, and a lockstep
//! replay gives the same choices); it is skipped (logged, counted) when no mark was found, when
//! that state is more than `match_tolerance_secs` older than the frame, or when
//! the head was turning faster than `max_head_speed_rad_per_s` (the image and the head angles
//! would not describe the same view).
//!
//! Parameters (defaults): `model` (folder with `svm.json`; the committed `models/pepper-sim`),
//! `match_tolerance_secs` (0.05), `max_head_speed_rad_per_s` (0.05).

pub mod node;
mod selector;

pub use node::{run, PROGRAM};
pub use selector::{HeadTrack, Selector, SelectorConfig, Skip};
