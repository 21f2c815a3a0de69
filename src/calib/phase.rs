//! The words of a calibration session: the person's [`Side`]s and the
//! session's [`Phase`]s. It uses nothing else of the crate, so that every
//! layer (the formulas, the errors, the body, the live session) can name
//! them.

/// Which side of the body an arm (or any limb) is on.
///
/// # Example
///
/// ```
/// use mimu_calib::{Side, Vec3, formulas::forward_from_axis};
///
/// // Raising the right arm sideways turns it about the body's -x.
/// assert_eq!(forward_from_axis(-Vec3::X, Side::Right), Vec3::X);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Side {
    /// The person's left.
    Left,
    /// The person's right.
    Right,
}

/// A phase of a calibration session.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Phase {
    /// Standing still, legs together, arms along the body, palms facing the
    /// thighs.
    NPose,
    /// The motion from N-pose to T-pose: arms raised sideways.
    Raise,
    /// Standing still, arms straight out sideways, thumbs forward.
    TPose,
}

impl core::fmt::Display for Phase {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::NPose => "N-pose",
            Self::Raise => "raise",
            Self::TPose => "T-pose",
        })
    }
}
