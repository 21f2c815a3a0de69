//! What the VMC performer refuses.

use core::fmt;

/// What a [`Performer`](super::Performer) refuses.
///
/// # Example
///
/// ```
/// use mimu_calib::skeleton::{SegmentSpec, SkeletonBuilder};
/// use mimu_calib::{Quat, Vec3, vmc::{Performer, VmcError}};
///
/// let mut b = SkeletonBuilder::new();
/// b.add(SegmentSpec { name: "trunk", parent: None, origin_m: Vec3::ZERO,
///     direction: Vec3::Y, length_m: 0.5, seg_from_body_n: Quat::IDENTITY })?;
/// assert_eq!(Performer::new(&b.build()?).unwrap_err(), VmcError::NoHips);
/// # Ok::<(), mimu_calib::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum VmcError {
    /// The skeleton's root is not a segment named `pelvis`, which the
    /// humanoid's hips follow.
    NoHips,
    /// A body of another skeleton than the performer's.
    WrongLength {
        /// The segments needed, at least.
        expected: usize,
        /// The segments the body has.
        got: usize,
    },
    /// A frame's time is not finite.
    BadTime,
    /// The OSC encoder refused a packet (not seen: every packet here is
    /// of fixed, valid parts).
    Encode,
}

impl fmt::Display for VmcError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoHips => f.write_str(
                "the skeleton's root is not a segment named \"pelvis\": the humanoid's hips follow it",
            ),
            Self::WrongLength { expected, got } => write!(
                f,
                "the body has {got} segments, the performer's skeleton at least {expected}"
            ),
            Self::BadTime => f.write_str("the frame's time is not finite"),
            Self::Encode => f.write_str("the OSC encoder refused a packet"),
        }
    }
}

impl core::error::Error for VmcError {}
