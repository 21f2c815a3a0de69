//! The least-squares axis of a motion about one fixed axis: the paper's
//! future work, item 3.
//!
//! Frames follow the crate's [conventions](crate#conventions).

use glam::{Quat, Vec3};

use crate::math;
use crate::math::eigen::principal_eigenvector;
use crate::math::rotation::canonical;

/// The axis fitted to a set of rotations, by [`fit_axis`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AxisFit {
    /// The unit axis, in the frame the rotations are expressed in, pointing
    /// the way the rotations turn (right-handed, by less than a half turn).
    pub axis: Vec3,
    /// How far the rotations' own axes stray from `axis`, in degrees: the
    /// `|xyz|^2`-weighted RMS angle (0 for a motion about one fixed axis).
    pub residual_deg: f32,
    /// How many rotations were fitted.
    pub samples: usize,
}

/// The least-squares axis of a set of rotations that all turn about (about)
/// one fixed axis.
///
/// ```text
/// v_k   = xyz(canonical(D_k))              = sin(theta_k / 2) n_k
/// M     = sum_k v_k v_k^T                  (3x3, f64)
/// axis  = principal eigenvector of M, signed so that dot(axis, sum v_k) >= 0
/// residual = asin( sqrt(1 - lambda_max / trace(M)) )
/// ```
///
/// where `D_k` are `rotations` (e.g. the arm's N-to-sample rotations of
/// (3.1), trunk-compensated). For a rotation about a fixed axis every
/// `v_k` is parallel to it, so the eigenvector minimises
/// `sum |v_k x axis|^2`: small rotations, whose axes are mostly noise,
/// weigh little. The residual is that minimum relative to `sum |v_k|^2`,
/// as an angle: how planar the motion was.
///
/// Returns `None` when there is no rotation at all (every `D_k` the
/// identity, or an empty input). Precondition: the rotations are unit.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, Vec3, axis_fit::fit_axis};
///
/// let axis = Vec3::new(0.0, 0.6, -0.8);
/// let motion = (1..=90).map(|deg| Quat::from_axis_angle(axis, (deg as f32).to_radians()));
/// let fit = fit_axis(motion).expect("the arm moved");
/// assert!(fit.axis.abs_diff_eq(axis, 1e-5));
/// assert!(fit.residual_deg < 0.01 && fit.samples == 90);
/// ```
pub fn fit_axis(rotations: impl IntoIterator<Item = Quat>) -> Option<AxisFit> {
    let mut m = [[0.0f64; 3]; 3];
    let mut sum = [0.0f64; 3];
    let mut samples = 0usize;
    for d in rotations {
        let v = canonical(d).xyz().to_array().map(f64::from);
        for i in 0..3 {
            sum[i] += v[i];
            for j in i..3 {
                m[i][j] += v[i] * v[j];
            }
        }
        samples += 1;
    }
    let (axis, lambda, trace) = principal_eigenvector(m);
    // `!(trace > 0)` also refuses NaN.
    if !(trace > 0.0) {
        return None;
    }
    let sign = if axis[0] * sum[0] + axis[1] * sum[1] + axis[2] * sum[2] < 0.0 {
        -1.0
    } else {
        1.0
    };
    #[allow(clippy::cast_possible_truncation)]
    let axis = Vec3::new(
        (sign * axis[0]) as f32,
        (sign * axis[1]) as f32,
        (sign * axis[2]) as f32,
    )
    .normalize();
    let off_axis = (1.0 - lambda / trace).clamp(0.0, 1.0);
    #[allow(clippy::cast_possible_truncation)]
    let residual = math::sqrt_f64(off_axis) as f32;
    Some(AxisFit {
        axis,
        residual_deg: math::asin(residual.min(1.0)).to_degrees(),
        samples,
    })
}
