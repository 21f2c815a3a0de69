//! The N-pose found by itself: the first window in which every checked
//! sensor stays within a band of its own mean ([`find_still_window`]).
//!
//! A spread rule (RMS to the mean) is not enough: on real recordings it
//! runs on into the small movements after a standing start. A band on
//! every sample stops where any sensor first leaves it.

use alloc::vec::Vec;

use glam::{DQuat, DVec4, Quat};

use super::error::{CalibError, QualityError, SetupError};
use super::options::CalibrationOptions;
use crate::math::{atan2_f64, sqrt_f64};

/// A window in which the checked sensors stood still
/// ([`find_still_window`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StillWindow {
    /// Its first frame's time, seconds.
    pub start_s: f64,
    /// Its last frame's time, seconds.
    pub end_s: f64,
    /// Its first frame's index.
    pub first: usize,
    /// One past its last frame's index.
    pub end: usize,
    /// The largest angle of any checked sample to its sensor's mean over
    /// the window, degrees.
    pub worst_deg: f32,
}

/// The first still window of `frames` (`(t_s, glob_from_sensor per
/// sensor)`, times increasing): the first window of at least
/// [`CalibrationOptions::npose_min_s`] in which every sample of every
/// sensor in `checked` (indices into each frame; every sensor if empty)
/// lies within [`CalibrationOptions::npose_band_deg`] of that sensor's
/// mean over the window, taken on for as long as it stays so. `names`
/// (one per sensor) name the sensor that moved in the error.
///
/// # Errors
///
/// [`QualityError::NoStillWindow`] if no window is still: it names the
/// window closest to still, the sensor that moved most in it, and by how
/// much; [`QualityError::TooShortForStill`] for a recording shorter than
/// the window. [`CalibError::Fault`] for a checked sample that is not a
/// unit quaternion; [`CalibError::WrongLength`] for a frame not one per
/// name; [`CalibError::NoSuchSensor`] for a checked index past them;
/// [`SetupError::BadOption`] for a band or length that is not positive.
///
/// # Example
///
/// ```
/// use mimu_calib::{CalibrationOptions, Quat, find_still_window};
///
/// // 1.5 s still, then the second sensor turns
/// let frames: Vec<(f64, Vec<Quat>)> = (0..300)
///     .map(|k| {
///         let t = k as f64 * 0.01;
///         let turn = if t < 1.5 { 0.0 } else { (t - 1.5) as f32 };
///         (t, vec![Quat::IDENTITY, Quat::from_rotation_z(turn)])
///     })
///     .collect();
/// let w = find_still_window(&frames, &["pelvis", "thorax"], &[], &CalibrationOptions::default())?;
/// assert_eq!(w.start_s, 0.0);
/// // on until the turn leaves the 1 deg band around the window's mean
/// assert!(w.end_s > 1.5 && w.end_s < 1.55, "{}", w.end_s);
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn find_still_window(
    frames: &[(f64, Vec<Quat>)],
    names: &[impl AsRef<str>],
    checked: &[usize],
    options: &CalibrationOptions,
) -> Result<StillWindow, CalibError> {
    let bad = |name: &str, must: &str| {
        CalibError::Setup(SetupError::BadOption {
            name: name.into(),
            must: must.into(),
        })
    };
    if !(options.npose_band_deg.is_finite() && options.npose_band_deg > 0.0) {
        return Err(bad("npose_band_deg", "positive and finite"));
    }
    if !(options.npose_min_s.is_finite() && options.npose_min_s > 0.0) {
        return Err(bad("npose_min_s", "positive and finite"));
    }
    let n_sensors = names.len();
    let all: Vec<usize> = (0..n_sensors).collect();
    let checked = if checked.is_empty() {
        &all[..]
    } else {
        checked
    };
    for (_, frame) in frames {
        if frame.len() != n_sensors {
            return Err(CalibError::WrongLength {
                expected: n_sensors,
                got: frame.len(),
            });
        }
        for &s in checked {
            let q = *frame.get(s).ok_or(CalibError::NoSuchSensor {
                sensor: s,
                n_sensors,
            })?;
            crate::math::rotation::check_quat(q).map_err(CalibError::Fault)?;
        }
    }
    let band = f64::from(options.npose_band_deg).to_radians();
    let min_s = f64::from(options.npose_min_s);
    // the window closest to still: (its worst angle, first, end, sensor)
    let mut best: Option<(f64, usize, usize, usize)> = None;
    let mut j = 0;
    for i in 0..frames.len() {
        // the shortest window from frame i that lasts min_s
        j = j.max(i);
        while j < frames.len() && frames[j].0 - frames[i].0 < min_s {
            j += 1;
        }
        if j >= frames.len() {
            break;
        }
        let limit = best.map_or(f64::INFINITY, |b| b.0.max(band));
        let (worst, sensor) = spread(&frames[i..=j], checked, limit);
        if worst <= band {
            // on for as long as it stays still
            let mut end = j + 1;
            let mut worst_kept = worst;
            while end < frames.len() {
                let (w, _) = spread(&frames[i..=end], checked, band);
                if w > band {
                    break;
                }
                worst_kept = w;
                end += 1;
            }
            #[allow(clippy::cast_possible_truncation)]
            return Ok(StillWindow {
                start_s: frames[i].0,
                end_s: frames[end - 1].0,
                first: i,
                end,
                worst_deg: worst_kept.to_degrees() as f32,
            });
        }
        if best.is_none_or(|b| worst < b.0) {
            best = Some((worst, i, j + 1, sensor));
        }
    }
    #[allow(clippy::cast_possible_truncation)]
    Err(match best {
        Some((worst, first, end, sensor)) => CalibError::Quality(QualityError::NoStillWindow {
            name: names[sensor].as_ref().into(),
            moved_deg: worst.to_degrees() as f32,
            start_s: frames[first].0,
            end_s: frames[end - 1].0,
            band_deg: options.npose_band_deg,
            min_s: options.npose_min_s,
        }),
        None => CalibError::Quality(QualityError::TooShortForStill {
            duration_s: frames.last().map_or(0.0, |f| f.0) - frames.first().map_or(0.0, |f| f.0),
            min_s: options.npose_min_s,
        }),
    })
}

/// The largest angle of a checked sample to its sensor's mean over
/// `window`, radians, and that sensor; stops early once past `limit`.
fn spread(window: &[(f64, Vec<Quat>)], checked: &[usize], limit: f64) -> (f64, usize) {
    let mut worst = (0.0, checked.first().copied().unwrap_or(0));
    for &s in checked {
        // the chordal mean, every sample on the first one's side
        let first = DVec4::from(window[0].1[s].as_dquat());
        let sum: DVec4 = window
            .iter()
            .map(|(_, f)| {
                let q = DVec4::from(f[s].as_dquat());
                if q.dot(first) < 0.0 { -q } else { q }
            })
            .sum();
        let mean_inv = DQuat::from_vec4(sum.normalize()).inverse();
        for (_, f) in window {
            let d = mean_inv * f[s].as_dquat();
            let v = sqrt_f64(d.x * d.x + d.y * d.y + d.z * d.z);
            let angle = 2.0 * atan2_f64(v, d.w.abs());
            if angle > worst.0 {
                worst = (angle, s);
                if angle > limit {
                    return worst;
                }
            }
        }
    }
    worst
}
