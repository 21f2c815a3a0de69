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
    /// The motion after the N-pose for [`Method::Functional`](crate::Method::Functional):
    /// walking, or any flexing of the knees and elbows
    /// ([`Calibrator::push_motion`](crate::Calibrator::push_motion)).
    Motion,
}

impl Phase {
    /// Every phase, in a session's order (the N/T methods' three, then the
    /// functional method's motion).
    pub const ALL: [Self; 4] = [Self::NPose, Self::Raise, Self::TPose, Self::Motion];

    /// The phase's key, as a phases file and the live page name it:
    /// `npose`, `raise`, `tpose`, `motion`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::Phase;
    ///
    /// assert_eq!(Phase::NPose.key(), "npose");
    /// assert_eq!(Phase::Motion.key(), "motion");
    /// ```
    #[must_use]
    pub const fn key(self) -> &'static str {
        match self {
            Self::NPose => "npose",
            Self::Raise => "raise",
            Self::TPose => "tpose",
            Self::Motion => "motion",
        }
    }
}

impl core::fmt::Display for Phase {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::NPose => "N-pose",
            Self::Raise => "raise",
            Self::TPose => "T-pose",
            Self::Motion => "motion",
        })
    }
}
