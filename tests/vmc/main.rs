//! Poses out over the VMC protocol (`mimu_calib::vmc`), read back by a
//! decoder nobody here wrote: the `vmc` crate's `parse` (pyke's VMC
//! implementation), over `rosc`'s OSC decoder.
//!
//! The receiver's side is written here from the protocol, not from the
//! performer's code: Unity's humanoid hierarchy, local rotations composed
//! from the hips down, and Unity's frame (x right, y up, z forward,
//! left-handed) carried back into the crate's scene (x forward, y up, z
//! right) by swapping x and z.

#[path = "../common/mod.rs"]
mod common;

mod performer;
