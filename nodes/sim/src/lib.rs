//! The simulated Pepper that stands in for the robot: the paper's scene ([`scene`]), the bottom
//! camera's rendered view of it ([`render`], with the pinhole and distortion model of [`camera`]),
//! a compliant body ([`body`]), the [`world`] that steps them and judges grasps, and the scripted
//! [`demonstrator`] that plays the person guiding the arm. Everything is seeded: one seed, one
//! sequence of bytes.
//!
//! **The `pepper_sim` node** ([`node`]) runs the world in real time behind the topics the real
//! robot bridge uses:
//!
//! | port | direction | type | what |
//! |---|---|---|---|
//! | `image` | out | `sensor_msgs/msg/Image` | 320x240 rgb8 bottom-camera frames at `fps` |
//! | `joint_states` | out | `sensor_msgs/msg/JointState` | head, arms and hands at `joint_rate_hz` |
//! | `grasp_result` | out | `graspflow_msgs/msg/GraspResult` | the verdict of each trial |
//! | `scene_markers` | out | `visualization_msgs/msg/Marker` | table, cube and mark for viewers (sim only), every `markers_secs` |
//! | `joint_commands` | in | `sensor_msgs/msg/JointState` | position set-points by joint name |
//! | `head_commands` | in | `sensor_msgs/msg/JointState` | head set-points (head joints only) |
//! | `scene` | in | `graspflow_msgs/msg/SimScene` | start a trial: cube, table, arm starts (sim only) |
//!
//! Parameters (defaults): `fps` (30), `joint_rate_hz` (50), `seed` (0), `noise_std` (2, 8-bit
//! steps), `lighting_jitter` (0.1), `encoder_noise_rad` (0.001), `head_lag_secs` (0.1),
//! `cube_x_m`/`cube_y_m` (0.25, 0.075; the cube before any scene), `head_yaw_rad`/`head_pitch_rad`
//! (0, 0.2), `tool` (`naoqi_hand`), `trial_timeout_secs` (30), `markers_secs` (0.5), `urdf` (the
//! committed Pepper).

pub mod body;
pub mod camera;
pub mod demonstrator;
pub mod markers;
pub mod node;
pub mod referee;
pub mod render;
mod rng;
pub mod scene;
pub mod world;

pub use rng::Rng;
