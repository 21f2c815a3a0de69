//! Small rotation helpers shared by every formula: input checks, the
//! canonical sign, and angles that stay accurate for small rotations.
//!
//! Frames follow the crate's [conventions](crate#conventions).

use glam::{Quat, Vec3};

use crate::math;

/// How far from 1 the norm of a quaternion or unit vector taken from a user
/// may be (absolute) before it is refused with [`Fault::NotUnit`].
///
/// Accepted values are normalised before use. The tolerance is wide enough
/// for every real source of slightly-off norms: BNO055 quaternions are
/// integers scaled by 2^-14, which leaves the norm up to about 2·10^-4 off
/// 1; text files with four to six decimals leave about 10^-4; a sensor
/// fusion filter running in `f32` stays within 10^-6. It is narrow enough
/// to catch what is really wrong: unscaled raw registers (norm 16384), a
/// quaternion with a lost or duplicated component, a zero quaternion, a
/// scalar read into the wrong slot of a half-written buffer.
pub const NORM_TOLERANCE: f32 = 0.01;

/// What is wrong with one quaternion or vector taken from a user.
///
/// The checks of this module return it alone; the errors of the layers
/// above carry it with where the value came from (which sensor, phase and
/// frame: [`CalibError::BadReading`](crate::CalibError::BadReading),
/// [`ApplyError::BadSample`](crate::ApplyError::BadSample)), or
/// wrap it whole as [`Error::Fault`](crate::Error::Fault).
///
/// # Example
///
/// ```
/// use mimu_calib::{Fault, Quat, rotation::try_unit_quat};
///
/// let e = try_unit_quat(Quat::from_xyzw(0.0, 0.0, 0.0, 2.0)).unwrap_err();
/// assert_eq!(e, Fault::NotUnit { norm: 2.0 });
/// assert_eq!(e.to_string(), "norm 2 is not 1 (tolerance 0.01)");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Fault {
    /// A component is NaN or infinite.
    NonFinite,
    /// The norm is further from 1 than [`NORM_TOLERANCE`].
    NotUnit {
        /// The norm that was found (computed in `f64`, so it does not overflow).
        norm: f32,
    },
    /// A vector is zero (or so short that no direction can be taken from it).
    ZeroVector,
}

impl core::fmt::Display for Fault {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NonFinite => f.write_str("a component is NaN or infinite"),
            Self::NotUnit { norm } => {
                write!(f, "norm {norm} is not 1 (tolerance {NORM_TOLERANCE})")
            }
            Self::ZeroVector => f.write_str("a vector has zero length"),
        }
    }
}

impl core::error::Error for Fault {}

impl Fault {
    /// The text of a fault met alone, not inside a reading's error: the
    /// texts the crate's errors have always had for these cases
    /// (`expected unit length, got norm 2 (tolerance 0.01)`).
    pub(crate) fn fmt_alone(self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NonFinite => {
                f.write_str("a quaternion or vector has a NaN or infinite component")
            }
            Self::NotUnit { norm } => write!(
                f,
                "expected unit length, got norm {norm} (tolerance {NORM_TOLERANCE})"
            ),
            Self::ZeroVector => f.write_str("a direction was taken from a zero-length vector"),
        }
    }
}

/// Returns `q` or `-q`, whichever has `w >= 0`: the canonical form of a
/// rotation, in which every rotation this crate returns is given.
///
/// `q` and `-q` are the same rotation. For `w == 0` (a half turn) the tie is
/// broken on the first non-zero of `x`, `y`, `z`, so that `canonical(q)` and
/// `canonical(-q)` are always equal, bit for bit.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, rotation::canonical};
///
/// let q = Quat::from_xyzw(0.0, 0.6, 0.0, -0.8);
/// assert_eq!(canonical(q), Quat::from_xyzw(0.0, -0.6, 0.0, 0.8));
/// assert_eq!(canonical(q), canonical(-q));
/// ```
#[must_use]
#[inline]
pub fn canonical(q: Quat) -> Quat {
    let flip = if q.w == 0.0 {
        if q.x != 0.0 {
            q.x < 0.0
        } else if q.y != 0.0 {
            q.y < 0.0
        } else {
            q.z < 0.0
        }
    } else {
        q.w < 0.0
    };
    if flip { -q } else { q }
}

/// The norm of a 4- or 3-vector computed in `f64`, so that huge `f32`
/// components do not overflow and tiny ones do not underflow.
fn norm_f64(components: &[f32]) -> f64 {
    let sum: f64 = components
        .iter()
        .map(|&c| f64::from(c) * f64::from(c))
        .sum();
    math::sqrt_f64(sum)
}

/// The one input rule for every quaternion and unit vector from a user:
/// finite, norm within [`NORM_TOLERANCE`] of 1. Returns the norm.
fn check_norm(components: &[f32]) -> Result<f32, Fault> {
    if !components.iter().all(|c| c.is_finite()) {
        return Err(Fault::NonFinite);
    }
    // Finite: every component is finite and f64 does not overflow.
    let norm = norm_f64(components);
    #[allow(clippy::cast_possible_truncation)]
    let norm_f32 = norm as f32;
    if (norm - 1.0).abs() > f64::from(NORM_TOLERANCE) {
        return Err(Fault::NotUnit { norm: norm_f32 });
    }
    Ok(norm_f32)
}

/// Below this distance of the norm from 1, a value counts as unit already
/// and is kept bit for bit (so that a saved calibration loads exactly as it
/// was saved); f32 rounding of a normalised value stays within 2.4e-7.
const ALREADY_UNIT: f32 = 1e-6;

/// Checks one quaternion from a user ([`check_norm`]); returns it
/// normalised and canonical.
pub(crate) fn check_quat(q: Quat) -> Result<Quat, Fault> {
    let norm = check_norm(&q.to_array())?;
    if (norm - 1.0).abs() <= ALREADY_UNIT {
        Ok(canonical(q))
    } else {
        Ok(canonical(q / norm))
    }
}

/// Checks one recorded quaternion (read from a file, or handed over in an
/// array): finite, and unit to within the crate's tolerance; returns it
/// normalised (bit for bit as it was when it is unit already), with the
/// sign it was recorded with (a recording keeps its samples' signs, so
/// that it writes back as it was read). Every reader of recordings
/// applies this one rule.
///
/// # Errors
///
/// [`Fault::NonFinite`] or [`Fault::NotUnit`].
///
/// # Example
///
/// ```
/// use mimu_calib::{Fault, Quat, rotation::check_recorded_quat};
///
/// let q = Quat::from_xyzw(0.0, 0.0, 0.0, -1.0);
/// assert_eq!(check_recorded_quat(q), Ok(q)); // sign kept
/// assert!(matches!(check_recorded_quat(Quat::from_xyzw(0.0, 0.0, 0.0, 2.0)), Err(Fault::NotUnit { .. })));
/// ```
#[cfg(feature = "std")]
#[cfg_attr(docsrs, doc(cfg(feature = "std")))]
pub fn check_recorded_quat(q: Quat) -> Result<Quat, Fault> {
    let norm = check_norm(&q.to_array())?;
    if (norm - 1.0).abs() <= ALREADY_UNIT {
        Ok(q)
    } else {
        Ok(q / norm)
    }
}

/// Checks one unit vector from a user ([`check_norm`]); returns it
/// normalised.
pub(crate) fn check_unit_vec3(v: Vec3) -> Result<Vec3, Fault> {
    let norm = check_norm(&v.to_array())?;
    if (norm - 1.0).abs() <= ALREADY_UNIT {
        Ok(v)
    } else {
        Ok(v / norm)
    }
}

/// Checks a quaternion taken from a user and returns it normalised and
/// [`canonical`].
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Errors
///
/// [`Fault::NonFinite`] if a component is NaN or infinite;
/// [`Fault::NotUnit`] if its norm is further than [`NORM_TOLERANCE`] from 1.
///
/// # Example
///
/// ```
/// use mimu_calib::{Fault, Quat, rotation::try_unit_quat};
///
/// // A BNO055 reading: raw 16-bit integers scaled by 2^-14, slightly off unit.
/// let q = Quat::from_xyzw(0.0, 0.0, 11584.0, -11586.0) / 16384.0;
/// let q = try_unit_quat(q)?;
/// assert!(q.is_normalized() && q.w >= 0.0);
///
/// // The same registers, unscaled, are refused.
/// let raw = Quat::from_xyzw(0.0, 0.0, 11584.0, -11586.0);
/// assert!(matches!(try_unit_quat(raw), Err(Fault::NotUnit { .. })));
/// # Ok::<(), Fault>(())
/// ```
pub fn try_unit_quat(q: Quat) -> Result<Quat, Fault> {
    check_quat(q)
}

/// Checks a unit vector taken from a user and returns it normalised.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Errors
///
/// [`Fault::NonFinite`] if a component is NaN or infinite;
/// [`Fault::NotUnit`] if its norm is further than [`NORM_TOLERANCE`] from 1.
///
/// # Example
///
/// ```
/// use mimu_calib::{Fault, Vec3, rotation::try_unit_vec3};
///
/// assert_eq!(try_unit_vec3(Vec3::Z)?, Vec3::Z);
/// assert!(matches!(try_unit_vec3(Vec3::ZERO), Err(Fault::NotUnit { .. })));
/// # Ok::<(), Fault>(())
/// ```
pub fn try_unit_vec3(v: Vec3) -> Result<Vec3, Fault> {
    check_unit_vec3(v)
}

/// The rotation angle of a unit quaternion, in radians, in `[0, pi]`.
///
/// ```text
/// angle = 2 atan2(|xyz|, |w|)
/// ```
///
/// Unlike `2 acos(w)`, this stays accurate to `f32` precision for small
/// angles. Independent of the sign of `q`.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, rotation::angle_rad};
///
/// let q = Quat::from_rotation_y(0.25);
/// assert!((angle_rad(q) - 0.25).abs() < 1e-6);
/// assert!((angle_rad(-q) - 0.25).abs() < 1e-6);
/// ```
#[must_use]
#[inline]
pub fn angle_rad(q: Quat) -> f32 {
    2.0 * math::atan2(q.xyz().length(), q.w.abs())
}

/// The angle of the rotation that takes `a` to `b`, in radians, in
/// `[0, pi]`: `angle_rad(a.inverse() * b)`. Symmetric in `a` and `b`,
/// independent of their signs; zero when they are the same rotation.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, rotation::angle_between_rad};
///
/// let a = Quat::from_rotation_z(0.5);
/// let b = Quat::from_rotation_z(0.75);
/// assert!((angle_between_rad(a, b) - 0.25).abs() < 1e-6);
/// assert!(angle_between_rad(a, -a) < 1e-6);
/// ```
#[must_use]
#[inline]
pub fn angle_between_rad(a: Quat, b: Quat) -> f32 {
    angle_rad(a.conjugate() * b)
}

/// The elevation of `v` above the plane perpendicular to the unit vector
/// `up`, in radians, in `[-pi/2, pi/2]` (positive towards `up`).
///
/// ```text
/// elevation = atan2(dot(v, up), |v - up dot(v, up)|)
/// ```
///
/// Zero for a zero vector. `v` need not be unit.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Vec3, rotation::elevation_rad};
///
/// let e = elevation_rad(Vec3::new(1.0, 1.0, 0.0), Vec3::Y);
/// assert!((e - core::f32::consts::FRAC_PI_4).abs() < 1e-6);
/// ```
#[must_use]
#[inline]
pub fn elevation_rad(v: Vec3, up: Vec3) -> f32 {
    let vertical = v.dot(up);
    let horizontal = (v - up * vertical).length();
    math::atan2(vertical, horizontal)
}

/// The signed angle, in radians in `[-pi, pi]`, of the twist of `q` about
/// the unit axis `axis`: the part of the rotation about that axis, when `q`
/// is split into a twist about `axis` and a swing about an axis
/// perpendicular to it. For `axis = up`, the change of heading.
///
/// ```text
/// twist = 2 atan2(dot(xyz(q), axis), w(q))      with q canonical
/// ```
///
/// Independent of the sign of `q`. Precondition: `q` and `axis` are unit.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, Vec3, rotation::twist_angle_rad};
///
/// // Turn 0.5 rad to the left about up (y), then lean 0.2 rad forward.
/// let q = Quat::from_rotation_y(0.5) * Quat::from_rotation_z(-0.2);
/// assert!((twist_angle_rad(q, Vec3::Y) - 0.5).abs() < 1e-6);
/// ```
#[must_use]
#[inline]
pub fn twist_angle_rad(q: Quat, axis: Vec3) -> f32 {
    let q = canonical(q);
    2.0 * math::atan2(q.xyz().dot(axis), q.w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::float_cmp)] // bit for bit, on purpose
    fn canonical_breaks_the_half_turn_tie_on_the_vector_part() {
        for q in [
            Quat::from_xyzw(1.0, 0.0, 0.0, 0.0),
            Quat::from_xyzw(0.0, -1.0, 0.0, 0.0),
            Quat::from_xyzw(0.0, 0.0, 0.0, -1.0),
            Quat::from_xyzw(0.0, 0.0, -1.0, 0.0),
            Quat::from_xyzw(0.0, 0.6, -0.8, -0.0),
        ] {
            assert_eq!(canonical(q).to_array(), canonical(-q).to_array());
        }
    }

    #[test]
    fn norm_f64_does_not_overflow_or_underflow() {
        let n = norm_f64(&[f32::MAX, f32::MAX]);
        assert!(n.is_finite() && n > f64::from(f32::MAX));
        let n = norm_f64(&[1e-30, 0.0]);
        assert!((n - 1e-30).abs() < 1e-36);
    }

    #[test]
    fn check_quat_normalises_within_tolerance_and_refuses_outside() {
        let q = Quat::from_xyzw(0.0, 0.0, 0.0, 1.009);
        assert_eq!(check_quat(q), Ok(Quat::IDENTITY));
        let q = Quat::from_xyzw(0.0, 0.0, 0.0, -1.011);
        assert!(matches!(check_quat(q), Err(Fault::NotUnit { .. })));
        assert_eq!(
            check_quat(Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0)),
            Err(Fault::NonFinite)
        );
    }
}
