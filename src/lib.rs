//! signbot: a simulated humanoid that signs American Sign Language by imitation.
//!
//! Data flows one way through the stages, each a module that depends only on earlier ones:
//! [`model`] (the body from its URDF) → [`motion`] (reference clips) → [`sim`] (physics and PD
//! control) → [`imitation`] (the paper's reward, the learning environment, controllers and
//! evaluation) → [`policy`] (trained ONNX policies and their contract) and [`train`] (PPO
//! that makes them) → [`perform`] (the closed loop that plays signs) → [`ros`] (the ROS 2 node) and [`record`] (rosbag2
//! bags), both speaking the message types of [`interfaces`]. [`config`]
//! gathers every stage's settings from one ROS 2 parameters file, [`bench`] measures speed,
//! [`render`] draws clips as pictures and [`choice`] names the fixed choices (engine, bag
//! flavour, ...) as config files and the command line spell them; [`file`] is the one error
//! type for files that cannot be read or parsed.

#![warn(missing_docs)]

pub mod bench;
pub mod choice;
pub mod config;
pub mod file;
pub mod imitation;
pub mod interfaces;
pub mod model;
pub mod motion;
pub mod perform;
pub mod policy;
pub mod record;
pub mod render;
pub mod rng;
pub mod ros;
pub mod sim;
pub mod train;
