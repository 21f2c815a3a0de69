//! The mean of a window of orientations (Markley's eigenvector mean), with
//! outlier rejection and the spread that tells whether the window was
//! really still. The paper's future work, item 1.
//!
//! Frames follow the crate's [conventions](crate#conventions).

use alloc::vec::Vec;

use glam::Quat;

use crate::math::eigen::principal_eigenvector;
use crate::math::rotation::{angle_between_rad, canonical};

/// The mean rotation of `samples`: the eigenvector of the largest
/// eigenvalue of `M = sum(q_k q_k^T)`, accumulated in `f64`.
///
/// ```text
/// M = sum_k q_k q_k^T          (4x4, q_k as [w, x, y, z])
/// mean = canonical(principal eigenvector of M)
/// ```
///
/// This is the rotation that minimises the sum of squared chordal
/// distances to the samples (Markley, Cheng, Crassidis, Oshman, "Averaging
/// Quaternions", J. Guidance, Control, and Dynamics 30(4), 2007), the mean
/// of scipy's `Rotation.mean` and qmt's `averageQuat`. `q_k q_k^T` does not
/// change when `q_k` changes sign, so neither does the mean. Returns `None`
/// for an empty slice.
///
/// Precondition: the samples are unit (see
/// [`try_unit_quat`](crate::rotation::try_unit_quat)).
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, average::mean_rotation, rotation::angle_between_rad};
///
/// let a = Quat::from_rotation_z(0.1);
/// let b = -Quat::from_rotation_z(0.3); // the sign does not matter
/// let mean = mean_rotation(&[a, b]).expect("not empty");
/// assert!(angle_between_rad(mean, Quat::from_rotation_z(0.2)) < 1e-6);
/// ```
#[must_use]
pub fn mean_rotation(samples: &[Quat]) -> Option<Quat> {
    mean_of(samples.iter().copied())
}

fn mean_of(samples: impl Iterator<Item = Quat>) -> Option<Quat> {
    let mut m = [[0.0f64; 4]; 4];
    let mut n = 0usize;
    for q in samples {
        let v = [q.w, q.x, q.y, q.z].map(f64::from);
        for i in 0..4 {
            for j in i..4 {
                m[i][j] += v[i] * v[j];
            }
        }
        n += 1;
    }
    if n == 0 {
        return None;
    }
    let (v, _, _) = principal_eigenvector(m);
    #[allow(clippy::cast_possible_truncation)]
    let q = Quat::from_xyzw(v[1] as f32, v[2] as f32, v[3] as f32, v[0] as f32);
    Some(canonical(q.normalize()))
}

/// How the samples of a still window spread about their mean.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct WindowStats {
    /// Samples kept and averaged.
    pub used: usize,
    /// Samples dropped as outliers.
    pub dropped: usize,
    /// RMS angle of the kept samples to the mean, in degrees.
    pub rms_deg: f32,
    /// Largest angle of a kept sample to the mean, in degrees.
    pub max_deg: f32,
}

/// The outlier rule of [`robust_mean`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct OutlierRule {
    /// A sample is dropped when its angle to the first mean exceeds this
    /// many times the median angle (default 3).
    ///
    /// For isotropic sensor noise the angle of a sample to the mean follows
    /// a Maxwell distribution, whose 99.9th percentile is 2.6 times its
    /// median: at 3, clean noise loses about one sample in three thousand.
    pub median_factor: f32,
    /// ... but never when that angle is at most this, in degrees (default
    /// 0.5): a very still window does not lose samples to a tiny median.
    pub floor_deg: f32,
}

impl Default for OutlierRule {
    fn default() -> Self {
        Self {
            median_factor: 3.0,
            floor_deg: 0.5,
        }
    }
}

/// The mean of a still window after dropping outliers, with its spread.
///
/// The rule:
///
/// ```text
/// m0        = mean_rotation(all samples)
/// a_k       = angle(q_k, m0)
/// threshold = max(median_factor * median(a_k), floor_deg)
/// kept      = { q_k : a_k <= threshold }
/// mean      = mean_rotation(kept)
/// ```
///
/// At least half the samples are always kept (`median_factor >= 1`; a
/// smaller factor is raised to 1). A window in which the person moved
/// throughout keeps its spread and is caught by the caller's stillness
/// check; a window with a few bad samples (a bump, a magnetic disturbance,
/// a packet from another moment) loses them and says how many. Returns
/// `None` for an empty slice.
///
/// Precondition: the samples are unit.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::Quat;
/// use mimu_calib::average::{OutlierRule, robust_mean};
///
/// let mut window = vec![Quat::from_rotation_x(0.01); 50];
/// window[7] = Quat::from_rotation_x(1.0); // one bad sample
/// let (mean, stats) = robust_mean(&window, &OutlierRule::default()).expect("not empty");
/// assert_eq!((stats.used, stats.dropped), (49, 1));
/// assert!(stats.max_deg < 1e-3);
/// # let _ = mean;
/// ```
#[must_use]
pub fn robust_mean(samples: &[Quat], rule: &OutlierRule) -> Option<(Quat, WindowStats)> {
    let first = mean_rotation(samples)?;
    let angles: Vec<f32> = samples
        .iter()
        .map(|&q| angle_between_rad(q, first))
        .collect();
    let mut sorted = angles.clone();
    sorted.sort_unstable_by(f32::total_cmp);
    let median = sorted[sorted.len() / 2];
    let factor = if rule.median_factor >= 1.0 {
        rule.median_factor
    } else {
        1.0
    };
    let threshold = (factor * median).max(rule.floor_deg.to_radians());
    let keep = |a: f32| a <= threshold;
    let mean = mean_of(
        samples
            .iter()
            .zip(&angles)
            .filter(|(_, a)| keep(**a))
            .map(|(q, _)| *q),
    )
    .unwrap_or(first);
    let mut used = 0usize;
    let mut sum_sq = 0.0f64;
    let mut max = 0.0f32;
    for (q, a) in samples.iter().zip(&angles) {
        if keep(*a) {
            let d = angle_between_rad(*q, mean);
            used += 1;
            sum_sq += f64::from(d) * f64::from(d);
            max = max.max(d);
        }
    }
    #[allow(clippy::cast_precision_loss, clippy::cast_possible_truncation)]
    let rms = crate::math::sqrt_f64(sum_sq / used.max(1) as f64) as f32;
    Some((
        mean,
        WindowStats {
            used,
            dropped: samples.len() - used,
            rms_deg: rms.to_degrees(),
            max_deg: max.to_degrees(),
        },
    ))
}
