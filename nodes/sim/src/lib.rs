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
//! | `grasp_result` | out | `graspflow_msgs/msg/GraspResult` | after each trial's motion settles |
//! | `joint_commands` | in | `sensor_msgs/msg/JointState` | position set-points by joint name |
//! | `grasp_request` | in | `graspflow_msgs/msg/GraspRequest` | start a trial: cube, head, arms reset |
//!
//! Parameters (defaults): `fps` (30), `joint_rate_hz` (50), `seed` (0), `noise_std` (2, 8-bit
//! steps), `lighting_jitter` (0.1), `cube_x_m`/`cube_y_m` (0.25, 0.075; the cube before any
//! request), `head_yaw_rad`/`head_pitch_rad` (0, 0.2), `tool` (`naoqi_hand`), `settle_secs` (0.3:
//! how long an arm must rest after moving before a trial is judged), `trial_timeout_secs` (10),
//! `start_scatter_rad` (0.1: how far each arm joint's start of a trial varies from the
//! demonstrated initial state), `urdf` (the committed Pepper).

pub mod body;
pub mod camera;
pub mod demonstrator;
pub mod node;
pub mod referee;
pub mod render;
mod rng;
pub mod scene;
pub mod world;

pub use rng::Rng;
