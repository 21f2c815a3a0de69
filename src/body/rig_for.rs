//! The skeleton a saved calibration needs, bound: what every program that
//! turns a calibrated recording into angles or an animation starts from.

use alloc::collections::BTreeMap;
use alloc::string::String;
use alloc::vec::Vec;

use crate::body::error::SkeletonError;
use crate::body::skeleton::{Rig, Skeleton, segment_map};
use crate::calib::{Calibration, MetaValue};

/// Which segment each of `calibration`'s sensors is on: its metadata's
/// `segments` (as `Recording::calibrate` and `mimu calibrate` keep them),
/// else by known names ([`segment_map`]).
///
/// # Errors
///
/// [`SkeletonError::NoPelvisSensor`] when the metadata has no map and no
/// sensor's name is known to be on the pelvis.
///
/// # Example
///
/// ```
/// use mimu_calib::{Calibration, Quat, Role, Vec3};
/// use mimu_calib::skeleton::segments_of;
///
/// let i = Quat::IDENTITY;
/// let cal = Calibration::from_offsets(Vec3::Y, i, "pelvis_imu", &[
///     ("pelvis_imu", Role::Reference, i, i), ("femur_r_imu", Role::Segment, i, i),
/// ])?;
/// assert_eq!(segments_of(&cal)?["femur_r_imu"], "r_thigh");
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn segments_of(calibration: &Calibration) -> Result<BTreeMap<String, String>, SkeletonError> {
    if let Some(MetaValue::Map(m)) = calibration.metadata().get("segments") {
        return Ok(m
            .iter()
            .filter_map(|(k, v)| match v {
                MetaValue::Text(s) => Some((k.clone(), s.clone())),
                _ => None,
            })
            .collect());
    }
    let names: Vec<String> = calibration
        .sensors()
        .iter()
        .map(|s| s.name.clone())
        .collect();
    segment_map(&names, None)
}

/// The skeleton `calibration`'s segments need, bound to it, and the
/// height it is scaled to (the metadata's `height_m`, else 1.75 m): the
/// smallest preset that has every segment a sensor is on (the lower body,
/// the ten-link model, else the full body), pruned to the segments worn
/// and those they hang from.
///
/// # Errors
///
/// As [`segments_of`]; [`SkeletonError`]s of the binding (a segment with
/// two sensors, one of no preset).
///
/// # Example
///
/// ```
/// use mimu_calib::{Calibration, Quat, Role, Vec3};
/// use mimu_calib::skeleton::rig_for;
///
/// let i = Quat::IDENTITY;
/// let cal = Calibration::from_offsets(Vec3::Y, i, "pelvis_imu", &[
///     ("pelvis_imu", Role::Reference, i, i), ("femur_r_imu", Role::Segment, i, i),
/// ])?;
/// let (rig, height) = rig_for(&cal)?;
/// let names: Vec<&str> = rig.skeleton().segments().iter().map(|s| s.name.as_str()).collect();
/// assert_eq!((names, height), (vec!["pelvis", "r_thigh"], 1.75));
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn rig_for(calibration: &Calibration) -> Result<(Rig, f32), SkeletonError> {
    let segments = segments_of(calibration)?;
    let height = match calibration.metadata().get("height_m") {
        #[allow(clippy::cast_possible_truncation)]
        Some(MetaValue::Number(h)) if h.is_finite() && *h > 0.0 => *h as f32,
        _ => 1.75,
    };
    let covers = |s: &Skeleton| segments.values().all(|v| s.segment_index(v).is_some());
    let lower = Skeleton::lower_body_for_height(height)?;
    let ten = Skeleton::paper_ten_link_for_height(height)?;
    let skeleton = if covers(&lower) {
        lower
    } else if covers(&ten) {
        ten
    } else {
        Skeleton::full_body_for_height(height)?
    };
    let pairs: Vec<(&str, &str)> = segments
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    let worn: Vec<&str> = segments.values().map(String::as_str).collect();
    let skeleton = skeleton.pruned(&worn)?;
    Ok((skeleton.bind(calibration, &pairs)?, height))
}
