//! The body: skeletons and their presets ([`skeleton`]), joint angles by
//! ISB's conventions ([`joints`]), and the world frames sensors report in
//! ([`world`]). It uses the math and the calibration's [`Calibration`](crate::Calibration)
//! (a skeleton binds to one); nothing of the live system or the formats.

pub mod joints;
pub mod skeleton;
pub mod world;
