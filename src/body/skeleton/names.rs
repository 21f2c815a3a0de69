//! Which sensor is on which segment, by the names the data sets use.

use alloc::string::{String, ToString};
use alloc::vec::Vec;

use super::SkeletonError;
use super::presets::full_body_names;

/// Sensor names that the data sets this crate reads use, with the segment
/// (of [`Skeleton::full_body_for_height`](super::Skeleton::full_body_for_height)) each is on: OpenSim/OpenSense
/// (`pelvis_imu`, `femur_r_imu`, ...), x-io's x-IMU3 IMU-Mocap (`Pelvis`,
/// `Right Upper Leg`, ...) and Xsens MVN's segment names (`Pelvis`, `T8`,
/// `Head`, `RightShoulder`, `RightUpperArm`, `RightForeArm`, `RightHand`,
/// `RightUpperLeg`, `RightLowerLeg`, `RightFoot` and Left: the seventeen
/// an MVN suit carries sensors on; its `L5`, `L3`, `T12`, `Neck` and toes
/// carry none and have no segment here). A sensor named after a segment
/// (`pelvis`, `r_thigh`, ...) is on that segment too; see
/// [`known_segment`].
pub const KNOWN_SENSOR_NAMES: [(&str, &str); 43] = [
    // OpenSim / OpenSense
    ("pelvis_imu", "pelvis"),
    ("torso_imu", "thorax"),
    ("femur_r_imu", "r_thigh"),
    ("tibia_r_imu", "r_shank"),
    ("calcn_r_imu", "r_foot"),
    ("femur_l_imu", "l_thigh"),
    ("tibia_l_imu", "l_shank"),
    ("calcn_l_imu", "l_foot"),
    ("humerus_r_imu", "r_upper_arm"),
    ("radius_r_imu", "r_forearm"),
    ("humerus_l_imu", "l_upper_arm"),
    ("radius_l_imu", "l_forearm"),
    ("head_imu", "head"),
    ("hand_r_imu", "r_hand"),
    ("hand_l_imu", "l_hand"),
    // x-io x-IMU3 IMU-Mocap
    ("Pelvis", "pelvis"),
    ("Torso", "thorax"),
    ("Right Upper Leg", "r_thigh"),
    ("Right Lower Leg", "r_shank"),
    ("Right Foot", "r_foot"),
    ("Left Upper Leg", "l_thigh"),
    ("Left Lower Leg", "l_shank"),
    ("Left Foot", "l_foot"),
    ("Right Upper Arm", "r_upper_arm"),
    ("Right Forearm", "r_forearm"),
    ("Left Upper Arm", "l_upper_arm"),
    ("Left Forearm", "l_forearm"),
    ("Head", "head"),
    // Xsens MVN segment names (Pelvis and Head as x-io's)
    ("T8", "thorax"),
    ("RightShoulder", "r_clavicle"),
    ("LeftShoulder", "l_clavicle"),
    ("RightHand", "r_hand"),
    ("LeftHand", "l_hand"),
    ("LeftForeArm", "l_forearm"),
    ("RightUpperLeg", "r_thigh"),
    ("RightLowerLeg", "r_shank"),
    ("RightFoot", "r_foot"),
    ("LeftUpperLeg", "l_thigh"),
    ("LeftLowerLeg", "l_shank"),
    ("LeftFoot", "l_foot"),
    ("RightUpperArm", "r_upper_arm"),
    ("RightForeArm", "r_forearm"),
    ("LeftUpperArm", "l_upper_arm"),
];

/// The segment a sensor called `name` is known to be on: by
/// [`KNOWN_SENSOR_NAMES`], or a segment's own name (of
/// [`Skeleton::full_body_for_height`](super::Skeleton::full_body_for_height)).
///
/// # Example
///
/// ```
/// use mimu_calib::skeleton::known_segment;
///
/// assert_eq!(known_segment("femur_r_imu"), Some("r_thigh"));    // OpenSense
/// assert_eq!(known_segment("Right Lower Leg"), Some("r_shank")); // x-io
/// assert_eq!(known_segment("l_forearm"), Some("l_forearm"));     // the crate's own
/// assert_eq!(known_segment("sensor 7"), None);
/// ```
#[must_use]
pub fn known_segment(name: &str) -> Option<&'static str> {
    KNOWN_SENSOR_NAMES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, seg)| *seg)
        .or_else(|| full_body_names().find(|seg| *seg == name))
}

/// Which sensor is on which segment (sensor name to segment name), for the
/// sensors `sensors`: from `map`, the text of a `sensor,segment` file (a
/// line each; blank lines and `#` comments allowed), else by
/// [`known_segment`]; sensors on no known segment are left out. Segments
/// are those of [`Skeleton::full_body_for_height`](super::Skeleton::full_body_for_height).
///
/// # Errors
///
/// [`SkeletonError::BadCsvLine`] naming the map's line for a line that is not
/// `sensor,segment`, a sensor the recording does not have, or a segment
/// there is not; [`SkeletonError::NoPelvisSensor`] when no sensor is on the pelvis
/// (the reference) by known names.
///
/// # Example
///
/// ```
/// use mimu_calib::skeleton::segment_map;
///
/// let sensors = ["pelvis_imu".to_string(), "femur_r_imu".into(), "box".into()];
/// let known = segment_map(&sensors, None)?;
/// assert_eq!(known["femur_r_imu"], "r_thigh");
/// assert!(!known.contains_key("box")); // on no known segment
/// let mapped = segment_map(&sensors, Some("# mine\nbox,r_shank\npelvis_imu,pelvis\n"))?;
/// assert_eq!((mapped["box"].as_str(), mapped.len()), ("r_shank", 2));
/// assert!(segment_map(&sensors, Some("box,elbow")).is_err());
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn segment_map(
    sensors: &[String],
    map: Option<&str>,
) -> Result<alloc::collections::BTreeMap<String, String>, SkeletonError> {
    let segments: Vec<&str> = full_body_names().collect();
    let mut out = alloc::collections::BTreeMap::new();
    if let Some(text) = map {
        let bad = |k: usize, reason: String| SkeletonError::BadCsvLine {
            line: k + 1,
            reason,
        };
        for (k, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let Some((sensor, segment)) = line.split_once(',') else {
                return Err(bad(k, "not `sensor,segment`".into()));
            };
            let (sensor, segment) = (sensor.trim(), segment.trim());
            if !sensors.iter().any(|s| s == sensor) {
                return Err(bad(
                    k,
                    alloc::format!(
                        "the recording has no sensor {sensor:?}; it has {}",
                        sensors.join(", ")
                    ),
                ));
            }
            if !segments.contains(&segment) {
                return Err(bad(
                    k,
                    alloc::format!("no segment {segment:?}; there are {}", segments.join(", ")),
                ));
            }
            out.insert(sensor.to_string(), segment.to_string());
        }
        return Ok(out);
    }
    for s in sensors {
        if let Some(segment) = known_segment(s) {
            out.insert(s.clone(), segment.to_string());
        }
    }
    if !out.values().any(|s| s == "pelvis") {
        return Err(SkeletonError::NoPelvisSensor {
            sensors: sensors.to_vec(),
        });
    }
    Ok(out)
}
