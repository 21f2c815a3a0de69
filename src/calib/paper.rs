//! The paper's whole calibration from single samples: (3.1)–(3.10) in one
//! call.

use alloc::vec::Vec;

use glam::{Quat, Vec3};

use crate::calib::error::CalibError;
use crate::calib::formulas::{
    arm_rotation, body_frame_with_min, forward_from_axis, rotation_axis_with_min, segment_offset,
    sensor_offset,
};
use crate::calib::phase::{Phase, Side};
use crate::math::rotation::{check_quat, check_unit_vec3, elevation_rad};

/// Thresholds of [`paper_calibration`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PaperOptions {
    /// The smallest N-to-T rotation of the arm accepted, in degrees
    /// (default 60).
    ///
    /// The paper asks for at least 90 degrees of relative motion, but a
    /// T-pose gives about 90 (80 to 95 in practice), so a 90-degree floor
    /// would refuse half of all good T-poses. An arm raised less than 60
    /// degrees was not brought to a T-pose; the axis of such a rotation is
    /// still well defined, but the person did not do what was asked.
    pub min_arm_rotation_deg: f32,
    /// The smallest angle between the arm's rotation axis and the vertical
    /// accepted, in degrees (default
    /// [`MIN_FROM_VERTICAL_DEG`](crate::formulas::MIN_FROM_VERTICAL_DEG),
    /// 10). A nearly vertical axis means the arm was swung forward rather
    /// than raised sideways.
    pub min_axis_from_vertical_deg: f32,
}

impl Default for PaperOptions {
    fn default() -> Self {
        Self {
            min_arm_rotation_deg: 60.0,
            min_axis_from_vertical_deg: crate::calib::formulas::MIN_FROM_VERTICAL_DEG,
        }
    }
}

/// The arm sensor that [`paper_calibration`] takes the forward axis from.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PaperArm {
    /// The arm sensor's index in the N-pose frame.
    pub sensor: usize,
    /// Which arm it is on (it sets the sign of (3.3)).
    pub side: Side,
    /// The arm sensor's reading at T-pose, `q_a(T)`.
    pub glob_from_arm_t: Quat,
}

/// The result of [`paper_calibration`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PaperCalibration {
    /// The body frame at N-pose, (3.7).
    pub glob_from_body_n: Quat,
    /// Every sensor's offset to the body frame, (3.8)/(3.9), in frame order.
    pub body_from_sensor: Vec<Quat>,
    /// Every sensor's offset to its segment, (3.10), in frame order.
    pub seg_from_sensor: Vec<Quat>,
    /// The arm's N-to-T rotation angle, `theta` of (3.2), in degrees.
    pub arm_rotation_deg: f32,
    /// The elevation of the raw forward axis `f` of (3.3) above the
    /// horizontal, in degrees: how far the arm's raise plane was tilted
    /// forward or back. (3.5) removes it.
    pub forward_elevation_deg: f32,
}

/// The paper's calibration from one N-pose frame and the arm's T-pose
/// reading: formulas (3.1)–(3.10) in order.
///
/// ```text
/// (3.1)  D = q_a(T) * q_a(N)^-1
/// (3.2)  n, theta = axis and angle of canonical(D);  theta >= min
/// (3.3)  f = -n (right arm), +n (left arm)
/// (3.4)–(3.7)  glob_from_body(N) = [x_b  up  cross(x_b, up)],  x_b = horizontal(f)
/// (3.8)/(3.9)  body_from_i = glob_from_body(N)^-1 * q_i(N)
/// (3.10) seg_from_i = seg_from_body_i(N) * body_from_i
/// ```
///
/// where:
/// - `up` is `up_glob`, the world's unit up (`Vec3::Y` for a y-up world,
///   `Vec3::Z` for BNO055's);
/// - `q_a(N)` is `glob_from_sensor_n[arm.sensor]`, `q_a(T)` is
///   `arm.glob_from_arm_t`;
/// - `q_i(N)` is `glob_from_sensor_n[i]`, one reading per sensor;
/// - `seg_from_body_i(N)` is `seg_from_body_n[i]`, or the identity for
///   every sensor when `seg_from_body_n` is `None` (the paper's model, whose
///   segment frames coincide with the body frame in N-pose).
///
/// Every quaternion is checked and normalised first. The arm's N-pose
/// reading is the one in the frame; the reference (pelvis) sensor is
/// whichever of them you later use in (3.11).
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Errors
///
/// - [`CalibError::Fault`] for a bad `up_glob` or a bad
///   `seg_from_body_n` entry;
/// - [`CalibError::BadReading`] for a bad reading, naming the sensor and the
///   phase ([`Phase::NPose`] or [`Phase::TPose`], frame 0);
/// - [`CalibError::NoSuchSensor`] if `arm.sensor` is out of range;
/// - [`CalibError::WrongLength`] if `seg_from_body_n` has another length than
///   `glob_from_sensor_n`;
/// - [`CalibError::InsufficientRotation`] if the arm turned less than
///   `options.min_arm_rotation_deg`;
/// - [`CalibError::AxisNearlyVertical`] if the arm's axis is within
///   `options.min_axis_from_vertical_deg` of vertical.
///
/// # Example
///
/// ```
/// use mimu_calib::{PaperArm, PaperOptions, Quat, Side, Vec3, paper_calibration};
/// use mimu_calib::rotation::angle_between_rad;
///
/// // y-up world; the person faces -z. Two sensors: pelvis and right upper arm.
/// let glob_from_body = Quat::from_rotation_y(core::f32::consts::FRAC_PI_2);
/// let mount = [Quat::from_rotation_z(0.3), Quat::from_rotation_x(-1.2)];
/// let n_frame = [glob_from_body * mount[0], glob_from_body * mount[1]];
/// // T-pose: the right arm turns 90 degrees about the body's backward axis.
/// let raise = Quat::from_axis_angle(-Vec3::X, core::f32::consts::FRAC_PI_2);
/// let arm_t = glob_from_body * raise * mount[1];
///
/// let arm = PaperArm { sensor: 1, side: Side::Right, glob_from_arm_t: arm_t };
/// let cal = paper_calibration(Vec3::Y, arm, &n_frame, None, &PaperOptions::default())?;
/// assert!(angle_between_rad(cal.glob_from_body_n, glob_from_body) < 1e-5);
/// assert!(angle_between_rad(cal.seg_from_sensor[1], mount[1]) < 1e-5);
/// assert!((cal.arm_rotation_deg - 90.0).abs() < 1e-3);
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn paper_calibration(
    up_glob: Vec3,
    arm: PaperArm,
    glob_from_sensor_n: &[Quat],
    seg_from_body_n: Option<&[Quat]>,
    options: &PaperOptions,
) -> Result<PaperCalibration, CalibError> {
    let up_glob = check_unit_vec3(up_glob)?;
    let n_sensors = glob_from_sensor_n.len();
    if arm.sensor >= n_sensors {
        return Err(CalibError::NoSuchSensor {
            sensor: arm.sensor,
            n_sensors,
        });
    }
    if let Some(s) = seg_from_body_n
        && s.len() != n_sensors
    {
        return Err(CalibError::WrongLength {
            expected: n_sensors,
            got: s.len(),
        });
    }
    let reading = |sensor: usize, phase: Phase, q: Quat| {
        check_quat(q).map_err(|fault| CalibError::BadReading {
            sensor,
            name: None,
            phase,
            frame: 0,
            fault,
        })
    };
    let glob_from_sensor_n = glob_from_sensor_n
        .iter()
        .enumerate()
        .map(|(i, &q)| reading(i, Phase::NPose, q))
        .collect::<Result<Vec<_>, _>>()?;
    let glob_from_arm_t = reading(arm.sensor, Phase::TPose, arm.glob_from_arm_t)?;

    let d = arm_rotation(glob_from_sensor_n[arm.sensor], glob_from_arm_t);
    let (axis_glob, angle) = rotation_axis_with_min(d, options.min_arm_rotation_deg)?;
    let forward_glob = forward_from_axis(axis_glob, arm.side);
    let glob_from_body_n =
        body_frame_with_min(forward_glob, up_glob, options.min_axis_from_vertical_deg)?;

    let body_from_sensor: Vec<Quat> = glob_from_sensor_n
        .iter()
        .map(|&q| sensor_offset(glob_from_body_n, q))
        .collect();
    let seg_from_sensor = body_from_sensor
        .iter()
        .enumerate()
        .map(|(i, &body_from_i)| {
            let seg_from_body = match seg_from_body_n {
                Some(s) => check_quat(s[i])?,
                None => Quat::IDENTITY,
            };
            Ok(segment_offset(seg_from_body, body_from_i))
        })
        .collect::<Result<Vec<_>, CalibError>>()?;
    Ok(PaperCalibration {
        glob_from_body_n,
        body_from_sensor,
        seg_from_sensor,
        arm_rotation_deg: angle.to_degrees(),
        forward_elevation_deg: elevation_rad(forward_glob, up_glob).to_degrees(),
    })
}
