//! Robot descriptions and kinematics. The robot is read from a URDF at run time
//! (`models/pepper/pepper.urdf` by default), so another robot with a URDF fits the same code.
//!
//! - [`Description`] and [`Chain`]: the joints from a root link to a tip link, and forward
//!   kinematics of a chain (`root_from_tip`).
//! - [`Pepper`]: both arms to a named [`ToolPoint`] (`torso_from_hand`), and the bottom camera
//!   (`torso_from_camera`). Frames: torso, x forward, y left, z up; metres and radians.
//! - [`anticollision`]: NAOqi's elbow limits as a function of elbow yaw.
//! - [`collision`]: every arm link as spheres, and their clearance to a box (a table, a cube).
//! - [`ik`]: position IK of a tool point within joint and anti-collision limits; [`grasp_ik`]: IK
//!   of a whole grasp pose (a wrist-frame point at a target, a wrist-frame direction pointing up).
//! - [`LinkJoint`] and [`Description::link_joints`]: the whole joint tree, for a transform tree.
//! - [`camera`]: the bottom camera's calibration; [`visuals`]: a stick figure for viewers.

pub mod anticollision;
pub mod camera;
mod chain;
pub mod collision;
pub mod grasp_ik;
pub mod ik;
mod pepper;
mod tool;
mod tree;
pub mod visuals;

pub use chain::{Chain, ChainJoint, Description, DescriptionError, Revolute};
pub use pepper::{default_urdf, Arm, ArmAngles, BodyJoint, Pepper, ARM_JOINTS};
pub use tool::{ToolPoint, UnknownToolPoint};
pub use tree::LinkJoint;
