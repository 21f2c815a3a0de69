//! The body: skeletons, joint angles and BVH export.
//!
//! One test binary per subsystem (issue 17): each file here is a module.

#[path = "../common/mod.rs"]
mod common;

mod bvh;
mod heading;
mod joints;
mod skeleton;
