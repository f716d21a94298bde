//! The simulated Pepper that stands in for the robot: the paper's scene ([`scene`]), the bottom
//! camera's rendered view of it ([`render`], with the pinhole and distortion model of [`camera`]),
//! a compliant body ([`body`]), the [`world`] that steps them and judges grasps, and the scripted
//! [`demonstrator`] that plays the person guiding the arm. Everything is seeded: one seed, one
//! sequence of bytes.
//!
//! The `pepper_sim` node program that runs this world behind the robot's topics is its own crate,
//! `nodes/world/pepper_sim/`.

pub mod body;
pub mod camera;
pub mod collection;
pub mod contact;
pub mod demonstrator;
pub mod referee;
pub mod render;
mod rng;
pub mod scene;
pub mod world;

pub use rng::Rng;
