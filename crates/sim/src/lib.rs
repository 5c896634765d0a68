//! The simulated grasping cell: a parallel-jaw gripper with GelSlim-like pads (from URDF), a bin
//! on two load cells, a depth camera and the paper's object library, run in rapier3d; grasp
//! episodes labelled by the paper's Eq. 1; MCAP logs.

pub mod calibration;
pub mod camera;
pub mod cell;
pub mod collect;
pub mod config;
pub mod depth_image;
pub mod episode;
mod error;
pub mod gap;
pub mod grasp;
pub mod gripper;
mod inertia;
pub mod label;
pub mod limits;
pub mod log;
pub mod mesh;
pub mod objects;
pub mod options;
pub mod package;
pub mod pad_contact;
pub mod procedural;
pub mod record;
pub mod shake;
mod soft_pads;

pub use error::SimError;
