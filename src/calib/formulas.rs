//! The paper's formulas (3.1)–(3.13) and (4.1)–(4.3), one pure function each.
//!
//! Every function here implements one numbered formula of the paper (see
//! the [crate docs](crate#the-formulas) for the table), in the crate's
//! [conventions](crate#conventions): `a_from_b` maps coordinates in frame
//! `b` to frame `a`, and composition reads `a_from_c = a_from_b * b_from_c`.
//!
//! Functions that return a bare [`Quat`] take unit quaternions (check them
//! with [`try_unit_quat`](crate::rotation::try_unit_quat) first) and return
//! a canonical one (`w >= 0`); their result does not depend on the sign of
//! any input. Functions that return [`Result`] check their inputs
//! themselves.
//!
//! The whole calibration from single samples, as the paper does it, is
//! [`paper_calibration`](crate::paper_calibration).

use glam::{Mat3, Quat, Vec3};

use crate::calib::error::CalibError;
use crate::calib::phase::Side;
use crate::math;
use crate::math::rotation::Fault;
use crate::math::rotation::{canonical, check_quat, check_unit_vec3, elevation_rad};

/// The smallest rotation, in degrees, from which [`rotation_axis`] takes an
/// axis.
///
/// Below about one degree the axis of a rotation measured by a real
/// orientation sensor (noise of a few tenths of a degree per sample) points
/// anywhere. The calibration itself asks for far more; see
/// [`PaperOptions::min_arm_rotation_deg`](crate::PaperOptions::min_arm_rotation_deg).
pub const MIN_AXIS_ANGLE_DEG: f32 = 1.0;

/// The smallest angle to the vertical, in degrees, of a direction that
/// [`project_horizontal`] and [`body_frame`] accept.
///
/// A direction `delta` from vertical keeps a horizontal part of length
/// `sin(delta)`, so noise in it turns the projected heading by
/// `1 / sin(delta)` times as much: 5.8 times at 10 degrees, and without
/// bound below that.
pub const MIN_FROM_VERTICAL_DEG: f32 = 10.0;

/// `a.inverse() * b`, canonical: the one composition behind (3.8), (3.9),
/// (3.13) and (4.2).
#[inline]
fn inverse_times(a: Quat, b: Quat) -> Quat {
    canonical(a.conjugate() * b)
}

/// `a * b.inverse()`, canonical: the one composition behind (3.1), (3.11)
/// and (3.12).
#[inline]
fn times_inverse(a: Quat, b: Quat) -> Quat {
    canonical(a * b.conjugate())
}

/// Formula (3.1): the arm's rotation from N-pose to T-pose, in world
/// coordinates.
///
/// ```text
/// D = q_a(T) * q_a(N)^-1
/// ```
///
/// where:
/// - `q_a(N)` is `glob_from_arm_n`, the arm sensor's reading at N-pose;
/// - `q_a(T)` is `glob_from_arm_t`, its reading at T-pose;
/// - `D` maps the arm's N-pose world direction onto its T-pose world
///   direction: `D * (q_a(N) * v) = q_a(T) * v` for every `v` fixed in the
///   sensor.
///
/// The paper forms the same rotation in the sensor's frame,
/// `L = q_a(N)^-1 * q_a(T)`; `D = q_a(N) * L * q_a(N)^-1` is `L` carried
/// into the world, so its axis is already a world direction.
///
/// Precondition: both inputs are unit (see the [module docs](self)).
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, Vec3, formulas::arm_rotation};
/// use mimu_calib::rotation::angle_between_rad;
///
/// let n = Quat::from_rotation_y(0.3); // any mounting and heading
/// let lift = Quat::from_axis_angle(-Vec3::X, 1.5);
/// let d = arm_rotation(n, lift * n);
/// assert!(angle_between_rad(d, lift) < 1e-5);
/// ```
#[must_use]
#[inline]
pub fn arm_rotation(glob_from_arm_n: Quat, glob_from_arm_t: Quat) -> Quat {
    times_inverse(glob_from_arm_t, glob_from_arm_n)
}

/// Formula (3.2): the unit axis and the angle of a rotation, refusing an
/// angle below [`MIN_AXIS_ANGLE_DEG`].
///
/// ```text
/// D = canonical(D)                       (w >= 0)
/// theta = 2 atan2(|xyz(D)|, w(D))        in [0, pi]
/// n = xyz(D) / |xyz(D)|
/// ```
///
/// where `D` is `rotation`; returns `(n, theta)`, `theta` in radians. The
/// canonical sign makes `n` the axis about which the rotation turns by
/// less than half a turn; `rotation` and `-rotation` give the same result.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Errors
///
/// [`CalibError::Fault`] for a bad quaternion;
/// [`CalibError::InsufficientRotation`] if `theta` is below
/// [`MIN_AXIS_ANGLE_DEG`].
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, Vec3, formulas::rotation_axis};
///
/// let (axis, angle) = rotation_axis(Quat::from_axis_angle(Vec3::Z, 2.0))?;
/// assert!(axis.abs_diff_eq(Vec3::Z, 1e-6) && (angle - 2.0).abs() < 1e-6);
/// // the same rotation given the other way round: about -Z by 2 pi - 2
/// let (axis, angle) = rotation_axis(Quat::from_axis_angle(-Vec3::Z, core::f32::consts::TAU - 2.0))?;
/// assert!(axis.abs_diff_eq(Vec3::Z, 1e-5) && (angle - 2.0).abs() < 1e-3);
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn rotation_axis(rotation: Quat) -> Result<(Vec3, f32), CalibError> {
    rotation_axis_with_min(rotation, MIN_AXIS_ANGLE_DEG)
}

/// Formula (3.2) as [`rotation_axis`], with the smallest accepted angle
/// `min_angle_deg` (degrees) given by the caller.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Errors
///
/// As [`rotation_axis`], with `min_angle_deg` in place of
/// [`MIN_AXIS_ANGLE_DEG`]. A `min_angle_deg` below [`MIN_AXIS_ANGLE_DEG`]
/// is raised to it: no axis is taken from a smaller rotation. A NaN
/// threshold refuses every rotation.
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, formulas::rotation_axis_with_min};
/// use mimu_calib::CalibError;
///
/// let barely_raised = Quat::from_rotation_x(30f32.to_radians());
/// let result = rotation_axis_with_min(barely_raised, 60.0);
/// assert!(matches!(result, Err(CalibError::InsufficientRotation { min_degrees: 60.0, .. })));
/// ```
pub fn rotation_axis_with_min(
    rotation: Quat,
    min_angle_deg: f32,
) -> Result<(Vec3, f32), CalibError> {
    let rotation = check_quat(rotation)?; // canonical
    let xyz = rotation.xyz();
    let sin_half = xyz.length();
    let angle = 2.0 * math::atan2(sin_half, rotation.w);
    // `f32::max` would turn a NaN threshold into the floor; keep it NaN so
    // that the comparison below refuses.
    let min_degrees = if min_angle_deg.is_nan() {
        min_angle_deg
    } else {
        min_angle_deg.max(MIN_AXIS_ANGLE_DEG)
    };
    // Written so that a NaN threshold refuses.
    if angle.to_degrees() >= min_degrees {
        Ok((xyz / sin_half, angle))
    } else {
        Err(CalibError::InsufficientRotation {
            degrees: angle.to_degrees(),
            min_degrees,
        })
    }
}

/// Formula (3.3): the body's forward direction from the arm's rotation
/// axis, by the side of the arm.
///
/// ```text
/// f = -n    (right arm)
/// f = +n    (left arm)
/// ```
///
/// where `n` is `axis_glob`, the canonical axis of (3.2) in world
/// coordinates. Raising the right arm sideways, from hanging down to
/// pointing right, turns it about the body's backward axis; the left arm,
/// about the forward axis. The paper leaves the sign unsaid.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Side, Vec3, formulas::forward_from_axis};
///
/// assert_eq!(forward_from_axis(Vec3::X, Side::Left), Vec3::X);
/// assert_eq!(forward_from_axis(-Vec3::X, Side::Right), Vec3::X);
/// ```
#[must_use]
#[inline]
pub fn forward_from_axis(axis_glob: Vec3, side: Side) -> Vec3 {
    match side {
        Side::Right => -axis_glob,
        Side::Left => axis_glob,
    }
}

/// Formula (3.5): the unit horizontal direction of `v_glob`, refusing a
/// direction within [`MIN_FROM_VERTICAL_DEG`] of vertical.
///
/// ```text
/// x_b = normalize(f - up dot(f, up))
/// ```
///
/// where `f` is `v_glob` (any length but zero) and `up` is `up_glob`
/// (unit). The result is perpendicular to `up`.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Errors
///
/// [`CalibError::Fault`] ([`Fault::NonFinite`](crate::Fault::NonFinite)) for a non-finite input; [`CalibError::Fault`] ([`Fault::NotUnit`](crate::Fault::NotUnit)) if
/// `up_glob` is not unit; [`CalibError::Fault`] ([`Fault::ZeroVector`](crate::Fault::ZeroVector)) if `v_glob` is zero;
/// [`CalibError::AxisNearlyVertical`] if `v_glob` is within
/// [`MIN_FROM_VERTICAL_DEG`] of `up_glob` or of `-up_glob`.
///
/// # Example
///
/// ```
/// use mimu_calib::{Vec3, formulas::project_horizontal};
///
/// let x = project_horizontal(Vec3::new(2.0, 0.5, 0.0), Vec3::Y)?;
/// assert!(x.abs_diff_eq(Vec3::X, 1e-6));
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn project_horizontal(v_glob: Vec3, up_glob: Vec3) -> Result<Vec3, CalibError> {
    project_horizontal_with_min(v_glob, up_glob, MIN_FROM_VERTICAL_DEG)
}

/// Formula (3.5) as [`project_horizontal`], with the smallest accepted
/// angle to the vertical `min_from_vertical_deg` (degrees) given by the
/// caller.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Errors
///
/// As [`project_horizontal`], with `min_from_vertical_deg` in place of
/// [`MIN_FROM_VERTICAL_DEG`]. A NaN threshold refuses everything.
///
/// # Example
///
/// ```
/// use mimu_calib::{Vec3, formulas::project_horizontal_with_min};
/// use mimu_calib::CalibError;
///
/// let steep = Vec3::new(1.0, 3.0, 0.0); // 18.4 degrees from vertical
/// assert!(project_horizontal_with_min(steep, Vec3::Y, 10.0).is_ok());
/// let result = project_horizontal_with_min(steep, Vec3::Y, 20.0);
/// assert!(matches!(result, Err(CalibError::AxisNearlyVertical { .. })));
/// ```
pub fn project_horizontal_with_min(
    v_glob: Vec3,
    up_glob: Vec3,
    min_from_vertical_deg: f32,
) -> Result<Vec3, CalibError> {
    let up_glob = check_unit_vec3(up_glob)?;
    if !v_glob.is_finite() {
        return Err(CalibError::Fault(Fault::NonFinite));
    }
    // Scale first so that neither huge nor tiny vectors over- or underflow.
    let largest = v_glob.abs().max_element();
    if largest == 0.0 {
        return Err(CalibError::Fault(Fault::ZeroVector));
    }
    let v_glob = v_glob / largest;
    let degrees_from_vertical = 90.0 - elevation_rad(v_glob, up_glob).abs().to_degrees();
    // Written so that a NaN threshold refuses.
    if degrees_from_vertical >= min_from_vertical_deg {
        Ok((v_glob - up_glob * v_glob.dot(up_glob)).normalize())
    } else {
        Err(CalibError::AxisNearlyVertical {
            degrees_from_vertical,
            min_degrees: min_from_vertical_deg,
        })
    }
}

/// Formulas (3.4)–(3.7): the body frame at N-pose, `glob_from_body`, from
/// the forward direction and the world's up.
///
/// ```text
/// (3.4)  y_b = up
/// (3.5)  x_b = normalize(f - up dot(f, up))
/// (3.6)  z_b = cross(x_b, y_b)
/// (3.7)  glob_from_body = [x_b  y_b  z_b]     (columns)
/// ```
///
/// where `f` is `forward_glob` (any length but zero) and `up` is `up_glob`
/// (unit). The columns are the body's forward, up and right axes in world
/// coordinates, so `glob_from_body * Vec3::Y == up`: a pure heading
/// rotation about `up` when `up` is the world's own vertical axis.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Errors
///
/// As [`project_horizontal`].
///
/// # Example
///
/// ```
/// use mimu_calib::{Vec3, formulas::body_frame};
///
/// // BNO055 world (z up); the person faces north (+y), slightly uphill.
/// let glob_from_body = body_frame(Vec3::new(0.0, 1.0, 0.2), Vec3::Z)?;
/// assert!((glob_from_body * Vec3::X).abs_diff_eq(Vec3::Y, 1e-6)); // forward
/// assert!((glob_from_body * Vec3::Y).abs_diff_eq(Vec3::Z, 1e-6)); // up
/// assert!((glob_from_body * Vec3::Z).abs_diff_eq(Vec3::X, 1e-6)); // right: east
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn body_frame(forward_glob: Vec3, up_glob: Vec3) -> Result<Quat, CalibError> {
    body_frame_with_min(forward_glob, up_glob, MIN_FROM_VERTICAL_DEG)
}

/// Formulas (3.4)–(3.7) as [`body_frame`], with the smallest accepted
/// angle of `forward_glob` to the vertical given by the caller.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Errors
///
/// As [`project_horizontal_with_min`].
///
/// # Example
///
/// ```
/// use mimu_calib::{Vec3, formulas::body_frame_with_min};
///
/// let steep = Vec3::new(1.0, 0.0, 3.0); // 18.4 degrees from vertical (z up)
/// assert!(body_frame_with_min(steep, Vec3::Z, 25.0).is_err());
/// ```
pub fn body_frame_with_min(
    forward_glob: Vec3,
    up_glob: Vec3,
    min_from_vertical_deg: f32,
) -> Result<Quat, CalibError> {
    let x_b = project_horizontal_with_min(forward_glob, up_glob, min_from_vertical_deg)?;
    // `up_glob` passed the unit check in the projection; normalise it as it did.
    let y_b = up_glob.normalize();
    let z_b = x_b.cross(y_b);
    Ok(canonical(Quat::from_mat3(&Mat3::from_cols(x_b, y_b, z_b))))
}

/// Formulas (3.8) and (3.9): a sensor's fixed offset to the body frame.
///
/// ```text
/// body_from_i = glob_from_body(N)^-1 * q_i(N)
/// ```
///
/// where `glob_from_body(N)` is `glob_from_body` from (3.7) and `q_i(N)` is
/// `glob_from_sensor_n`, the sensor's reading at N-pose. For the reference
/// sensor `p` this is (3.8), `body_from_p`; for any other sensor, (3.9).
///
/// Precondition: both inputs are unit.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, formulas::sensor_offset};
/// use mimu_calib::rotation::angle_between_rad;
///
/// let glob_from_body = Quat::from_rotation_y(1.0);
/// let body_from_sensor = Quat::from_rotation_x(0.2);
/// let got = sensor_offset(glob_from_body, glob_from_body * body_from_sensor);
/// assert!(angle_between_rad(got, body_from_sensor) < 1e-5);
/// ```
#[must_use]
#[inline]
pub fn sensor_offset(glob_from_body: Quat, glob_from_sensor_n: Quat) -> Quat {
    inverse_times(glob_from_body, glob_from_sensor_n)
}

/// Formula (3.10): a sensor's fixed offset to its segment.
///
/// ```text
/// seg_from_i = seg_from_body(N) * body_from_i
/// ```
///
/// where `seg_from_body(N)` is `seg_from_body_n`, the orientation of the
/// body frame in the segment's frame at N-pose, from the body model
/// (identity in the paper's model, whose segment frames coincide with the
/// body frame in N-pose), and `body_from_i` is `body_from_sensor` from
/// (3.9).
///
/// Precondition: both inputs are unit.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, formulas::segment_offset};
/// use mimu_calib::rotation::angle_between_rad;
///
/// let body_from_sensor = Quat::from_rotation_x(0.2);
/// let got = segment_offset(Quat::IDENTITY, body_from_sensor);
/// assert!(angle_between_rad(got, body_from_sensor) < 1e-5);
/// ```
#[must_use]
#[inline]
pub fn segment_offset(seg_from_body_n: Quat, body_from_sensor: Quat) -> Quat {
    canonical(seg_from_body_n * body_from_sensor)
}

/// Trunk compensation (not in the paper): an arm reading with the
/// reference sensor's own rotation since N-pose removed.
///
/// ```text
/// Y  = q_p(C) * q_p(N)^-1          the trunk's rotation since N-pose, in the world
/// q' = Y^-1 * q_a(C)               the arm reading as if the trunk had not moved
/// ```
///
/// where `q_p(N)` is `glob_from_ref_n`, `q_p(C)` is `glob_from_ref`, and
/// `q_a(C)` is `glob_from_arm`, all at the same moment `C` but the first.
/// If the person turns while raising the arms, the arm's rotation of (3.1)
/// contains that turn; `arm_rotation(q_a(N), q')` does not.
///
/// Precondition: all inputs are unit.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, Vec3, formulas::{arm_rotation, trunk_compensated}};
/// use mimu_calib::rotation::angle_between_rad;
///
/// let (ref_n, arm_n) = (Quat::from_rotation_x(0.3), Quat::from_rotation_z(1.0));
/// let turn = Quat::from_rotation_y(0.4); // the whole body turned
/// let lift = Quat::from_axis_angle(-Vec3::X, 1.5); // and the arm was raised
/// let (ref_t, arm_t) = (turn * ref_n, turn * lift * arm_n);
/// let d = arm_rotation(arm_n, trunk_compensated(ref_n, ref_t, arm_t));
/// assert!(angle_between_rad(d, lift) < 1e-5);
/// ```
#[must_use]
#[inline]
pub fn trunk_compensated(glob_from_ref_n: Quat, glob_from_ref: Quat, glob_from_arm: Quat) -> Quat {
    let trunk_glob = times_inverse(glob_from_ref, glob_from_ref_n);
    inverse_times(trunk_glob, glob_from_arm)
}

/// Formula (3.11): the body frame at a later moment `C`, from the
/// reference sensor.
///
/// ```text
/// glob_from_body(C) = q_p(C) * body_from_p^-1
/// ```
///
/// where `q_p(C)` is `glob_from_ref_sensor`, the reference sensor's reading
/// at `C`, and `body_from_p` is `body_from_ref_sensor` from (3.8).
///
/// Precondition: both inputs are unit.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, formulas::body_in_global};
/// use mimu_calib::rotation::angle_between_rad;
///
/// let body_from_ref = Quat::from_rotation_x(0.4);
/// let glob_from_body = Quat::from_rotation_y(2.0); // the person turned
/// let got = body_in_global(glob_from_body * body_from_ref, body_from_ref);
/// assert!(angle_between_rad(got, glob_from_body) < 1e-5);
/// ```
#[must_use]
#[inline]
pub fn body_in_global(glob_from_ref_sensor: Quat, body_from_ref_sensor: Quat) -> Quat {
    times_inverse(glob_from_ref_sensor, body_from_ref_sensor)
}

/// Formula (3.12): a segment's orientation in the world at a later moment
/// `C`.
///
/// ```text
/// glob_from_seg_i(C) = q_i(C) * seg_from_i^-1
/// ```
///
/// where `q_i(C)` is `glob_from_sensor`, the sensor's reading at `C`, and
/// `seg_from_i` is `seg_from_sensor` from (3.10).
///
/// Precondition: both inputs are unit.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, formulas::segment_in_global};
/// use mimu_calib::rotation::angle_between_rad;
///
/// let seg_from_sensor = Quat::from_rotation_z(0.7);
/// let glob_from_seg = Quat::from_rotation_x(1.1);
/// let got = segment_in_global(glob_from_seg * seg_from_sensor, seg_from_sensor);
/// assert!(angle_between_rad(got, glob_from_seg) < 1e-5);
/// ```
#[must_use]
#[inline]
pub fn segment_in_global(glob_from_sensor: Quat, seg_from_sensor: Quat) -> Quat {
    times_inverse(glob_from_sensor, seg_from_sensor)
}

/// Formula (3.13): a segment's orientation relative to the body at a later
/// moment `C`.
///
/// ```text
/// body_from_seg_i(C) = glob_from_body(C)^-1 * glob_from_seg_i(C)
/// ```
///
/// where `glob_from_body(C)` is `glob_from_body` from (3.11) and
/// `glob_from_seg_i(C)` is `glob_from_seg` from (3.12). The same formula
/// with a parent segment in place of the body gives a joint's rotation,
/// `parent_from_child = glob_from_parent^-1 * glob_from_child`.
///
/// Precondition: both inputs are unit.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, formulas::segment_in_body};
/// use mimu_calib::rotation::angle_between_rad;
///
/// let glob_from_body = Quat::from_rotation_y(2.0);
/// let body_from_seg = Quat::from_rotation_z(0.5); // e.g. a hip flexed 0.5 rad
/// let got = segment_in_body(glob_from_body, glob_from_body * body_from_seg);
/// assert!(angle_between_rad(got, body_from_seg) < 1e-5);
/// ```
#[must_use]
#[inline]
pub fn segment_in_body(glob_from_body: Quat, glob_from_seg: Quat) -> Quat {
    inverse_times(glob_from_body, glob_from_seg)
}

/// Formulas (4.2)/(4.3): an orientation with the N-pose heading normalised
/// away, for display in the world.
///
/// ```text
/// scene_from_x(C) = glob_from_body(N)^-1 * glob_from_x(C)
/// ```
///
/// where `glob_from_body(N)` is `glob_from_body_n` from (3.7) and
/// `glob_from_x(C)` is `glob_from_x`, any orientation in the world at `C`
/// (a segment's, from (3.12), or the body's, from (3.11)). The scene frame
/// is the body frame as it was at N-pose: the figure starts facing the
/// scene's +x with its up along +y, and then moves and turns freely. (The
/// paper divides each segment by its own N-pose orientation; with
/// `seg_from_body(N) = I` that is the same.)
///
/// Precondition: both inputs are unit.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, formulas::to_scene};
/// use mimu_calib::rotation::angle_between_rad;
///
/// let glob_from_body_n = Quat::from_rotation_y(2.0); // facing somewhere
/// let turned = Quat::from_rotation_y(0.3); // then turns 0.3 rad left
/// let got = to_scene(glob_from_body_n, turned * glob_from_body_n);
/// assert!(angle_between_rad(got, Quat::from_rotation_y(0.3)) < 1e-5);
/// ```
#[must_use]
#[inline]
pub fn to_scene(glob_from_body_n: Quat, glob_from_x: Quat) -> Quat {
    inverse_times(glob_from_body_n, glob_from_x)
}

/// Formula (4.1): the change of world from BNO055's (x east, y north, z up)
/// to OpenGL's (y up, z toward the viewer), `gl_from_bno`.
///
/// ```text
///          [ 1  0  0 ]
/// v_gl  =  [ 0  0  1 ] v_bno        a rotation of -90 degrees about x:
///          [ 0 -1  0 ]              up (+z) -> +y, north (+y) -> -z
/// ```
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Vec3, formulas::opengl_from_bno055};
///
/// let gl_from_bno = opengl_from_bno055();
/// assert!((gl_from_bno * Vec3::Z).abs_diff_eq(Vec3::Y, 1e-6)); // up
/// assert!((gl_from_bno * Vec3::Y).abs_diff_eq(-Vec3::Z, 1e-6)); // north
/// assert!((gl_from_bno * Vec3::X).abs_diff_eq(Vec3::X, 1e-6)); // east
/// ```
#[must_use]
#[inline]
pub const fn opengl_from_bno055() -> Quat {
    Quat::from_xyzw(
        -core::f32::consts::FRAC_1_SQRT_2,
        0.0,
        0.0,
        core::f32::consts::FRAC_1_SQRT_2,
    )
}

/// Formula (4.1) applied to a reading: a BNO055 orientation carried into
/// the OpenGL world.
///
/// ```text
/// gl_from_sensor = gl_from_bno * bno_from_sensor
/// ```
///
/// where `gl_from_bno` is [`opengl_from_bno055`] and `bno_from_sensor` is
/// the sensor's reading in its own world. The sensor's frame is unchanged.
///
/// Precondition: `bno_from_sensor` is unit.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, Vec3, formulas::bno055_to_opengl};
///
/// // A sensor lying flat, its x axis pointing north in the BNO055 world.
/// let bno_from_sensor = Quat::from_rotation_z(core::f32::consts::FRAC_PI_2);
/// let gl_from_sensor = bno055_to_opengl(bno_from_sensor);
/// assert!((gl_from_sensor * Vec3::X).abs_diff_eq(-Vec3::Z, 1e-6)); // north in OpenGL
/// ```
#[must_use]
#[inline]
pub fn bno055_to_opengl(bno_from_sensor: Quat) -> Quat {
    canonical(opengl_from_bno055() * bno_from_sensor)
}
