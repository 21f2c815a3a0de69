//! The body: skeletons and their presets ([`skeleton`]), joint angles by
//! ISB's conventions ([`joints`]), and the world frames sensors report in
//! ([`world`]), and the body's error, [`SkeletonError`](skeleton::SkeletonError)
//! (file `error`; the world's own is [`WorldError`](world::WorldError)). It uses the math and the calibration's [`Calibration`](crate::Calibration)
//! (a skeleton binds to one); nothing of the live system or the formats.

pub(crate) mod error;
pub mod heading;
pub mod joints;
pub(crate) mod rig_for;
pub mod skeleton;
pub mod world;
