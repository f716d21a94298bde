//! The simulated Pepper that stands in for the robot: the paper's scene ([`scene`]) and the
//! bottom camera's rendered view of it ([`render`]), with the camera's pinhole and distortion
//! model ([`camera`]). Everything is seeded: one seed, one sequence of bytes.
//!
//! Still to come here (issue 4): the compliant arm, the scripted demonstrator, and the
//! `pepper_sim` node that publishes frames and joint states.

pub mod camera;
pub mod render;
pub mod scene;
