//! The functional method (issue 20): simulated walks with random mountings
//! and heading, the thighs' and shanks' offsets against the truth, beside
//! the Robust and Static methods on the same sessions.

use mimu_calib::rotation::angle_between_rad;
use mimu_calib::sim::{PELVIS, SEGMENT_NAMES, Session, SessionConfig};
use mimu_calib::{CalibrationOptions, Hinge, Method, QualityError, SetupError, Vec3};

const LEGS: [&str; 5] = ["pelvis", "r_thigh", "r_shank", "l_thigh", "l_shank"];

/// A session as people are (noise, arms raised a little in front, the
/// raise tilted, the trunk turning), then a minute of walking with turns
/// and 3-DoF hips; knees that are hinges, or that also ab/adduct by
/// `knee_adduction_deg` in step with their flexion.
fn session(seed: u64, knee_adduction_deg: f32) -> Session {
    Session::generate(&SessionConfig {
        seed,
        noise_deg: 0.3,
        npose_s: 3.0,
        movement_s: 60.0,
        right_arm_swing_deg: 6.0,
        left_arm_swing_deg: 2.0,
        raise_tilt_deg: 8.0,
        trunk_turn_deg: 7.0,
        walk_turn_deg: 60.0,
        knee_adduction_deg,
        hip_adduction_deg: 6.0,
        hip_rotation_deg: 8.0,
        ..SessionConfig::default()
    })
}

/// The session calibrated by the functional method, its two knees the
/// hinges and its walk the motion.
fn functional(s: &Session) -> Result<mimu_calib::Calibration, mimu_calib::Error> {
    let mut cal = s.calibrator(CalibrationOptions::default())?;
    cal.add_hinge("r_thigh", "r_shank", Hinge::Knee)?;
    cal.add_hinge("l_thigh", "l_shank", Hinge::Knee)?;
    for f in s.frames(s.phases.movement.clone()) {
        cal.push_motion(f)?;
    }
    Ok(cal.finish(Method::Functional)?)
}

/// A method's offset error of the pelvis, thighs and shanks, degrees: the
/// angle between each calibrated `seg_from_sensor` and the truth's.
fn leg_errors(s: &Session, method: Method) -> Result<Vec<f32>, mimu_calib::Error> {
    let c = if method == Method::Functional {
        functional(s)?
    } else {
        s.calibrator(CalibrationOptions::default())?
            .finish(method)?
    };
    Ok(LEGS
        .iter()
        .map(|name| {
            let i = SEGMENT_NAMES.iter().position(|n| n == name).expect("a leg");
            angle_between_rad(c.sensors()[i].seg_from_sensor, s.truth.seg_from_sensor[i])
                .to_degrees()
        })
        .collect())
}

/// The sensor axis (+-x, +-y, +-z) nearest to `v`: what a person says
/// when asked which axis of the pelvis sensor points forward.
fn nearest_axis(v: Vec3) -> Vec3 {
    let a = v.abs();
    if a.x >= a.y && a.x >= a.z {
        Vec3::X * v.x.signum()
    } else if a.y >= a.z {
        Vec3::Y * v.y.signum()
    } else {
        Vec3::Z * v.z.signum()
    }
}

fn percentile(v: &mut [f32], p: f32) -> f32 {
    v.sort_by(f32::total_cmp);
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        clippy::cast_precision_loss
    )]
    let k = ((v.len() - 1) as f32 * p).round() as usize;
    v[k]
}

/// Every method's pelvis, thigh and shank offset errors over `seeds`:
/// (name, median, 95th percentile), functional first.
fn errors_by_method(
    seeds: std::ops::Range<u64>,
    knee_adduction_deg: f32,
) -> Vec<(&'static str, f32, f32)> {
    let mut by_method: Vec<(&'static str, Vec<f32>)> = vec![
        ("functional", Vec::new()),
        ("robust", Vec::new()),
        ("static", Vec::new()),
    ];
    for seed in seeds {
        let s = session(seed, knee_adduction_deg);
        let methods = [
            Method::Functional,
            Method::Robust,
            // the pelvis sensor's axis nearest its true forward, as a
            // person would name it
            Method::Static {
                forward_in_reference: nearest_axis(
                    s.truth.seg_from_sensor[PELVIS].conjugate() * Vec3::X,
                ),
            },
        ];
        for ((_, errors), m) in by_method.iter_mut().zip(methods) {
            errors.extend(leg_errors(&s, m).expect("calibrates"));
        }
    }
    by_method
        .into_iter()
        .map(|(name, mut e)| {
            let (median, p95) = (percentile(&mut e, 0.5), percentile(&mut e, 0.95));
            eprintln!(
                "knee ab/adduction {knee_adduction_deg} deg, {name}: pelvis, thighs and shanks, {} offsets: median {median:.2} deg, 95th percentile {p95:.2}",
                e.len()
            );
            (name, median, p95)
        })
        .collect()
}

/// 40 seeded sessions with hinge knees: the functional method's pelvis,
/// thigh and shank offsets have a median error of at most 1 deg and a
/// 95th percentile of at most 3, below Robust's floor (2.0: the arms'
/// asymmetric swing) and far below Static's with a named axis (21).
#[test]
fn functional_pelvis_thighs_and_shanks_beat_the_n_t_floor_over_40_sessions() {
    let e = errors_by_method(0..40, 0.0);
    let (_, median, p95) = e[0];
    assert!(
        median <= 1.0 && p95 <= 3.0,
        "functional: {median:.2}, {p95:.2}"
    );
    assert!(median < e[1].1 && median < e[2].1, "{e:?}");
}

/// Knees that ab/adduct in step with their flexion (4 deg at full
/// flexion) turn about a fixed axis tilted from the segments' own: the
/// functional axis is that axis, so each leg's heading follows it (about
/// 5 deg off the simulator's segment frame), mirrored left and right, so
/// that the pelvis, their mean, stays right.
#[test]
fn knees_that_ab_adduct_in_step_tilt_the_functional_axis_and_not_the_pelvis() {
    let e = errors_by_method(0..10, 4.0);
    let (_, median, _) = e[0];
    assert!(median > 2.0 && median < 10.0, "{e:?}");
    for seed in 0..10 {
        let s = session(seed, 4.0);
        let pelvis = leg_errors(&s, Method::Functional).expect("calibrates")[0];
        assert!(pelvis < 0.5, "seed {seed}: the pelvis {pelvis:.2} deg off");
    }
}

/// What a person gets wrong gets a typed error naming it: no hinge, a
/// hinge that never flexed, a bad motion reading, a hinge named twice.
#[test]
fn the_functional_method_refuses_what_it_cannot_use() {
    use mimu_calib::{CalibError, Quat};
    let s = session(1, 0.0);
    let mut cal = s
        .calibrator(CalibrationOptions::default())
        .expect("a session");
    assert_eq!(
        cal.finish(Method::Functional).err(),
        Some(CalibError::Setup(SetupError::NoHinge))
    );
    cal.add_hinge("r_thigh", "r_shank", Hinge::Knee)
        .expect("named");
    assert!(matches!(
        cal.add_hinge("r_thigh", "l_shank", Hinge::Knee),
        Err(CalibError::Setup(SetupError::DuplicateSensor { .. }))
    ));
    assert!(matches!(
        cal.add_hinge("r_thigh", "r_foot", Hinge::Knee),
        Err(CalibError::Setup(SetupError::SensorNotInCalibration { .. }))
    ));
    // standing still is no motion
    for f in s.frames(s.phases.npose.clone()) {
        cal.push_motion(f).expect("valid");
    }
    match cal.finish(Method::Functional) {
        Err(e @ CalibError::Quality(QualityError::HingeNotMoved { .. })) => {
            assert!(e.to_string().contains("\"r_thigh\" -> \"r_shank\""), "{e}");
            // the motion to redo, not a pose
            let CalibError::Quality(q) = &e else {
                unreachable!()
            };
            assert!(q.redo().motion && q.redo().phases.is_empty());
        }
        other => panic!("{other:?}"),
    }
    let mut bad = s.frame(0).to_vec();
    bad[2] = Quat::from_xyzw(0.0, 0.0, 0.0, 0.0);
    assert!(matches!(
        cal.push_motion(&bad),
        Err(CalibError::BadMotionReading { sensor: 2, .. })
    ));
    assert!(matches!(
        cal.push_motion(&bad[..3]),
        Err(CalibError::WrongLength { .. })
    ));
}

/// A functional calibration saves and loads as itself.
#[test]
fn a_functional_calibration_round_trips_through_json() {
    let s = session(2, 0.0);
    let c = functional(&s).expect("calibrates");
    let text = c.to_json().expect("saves");
    let back = mimu_calib::Calibration::from_json(&text).expect("loads");
    assert_eq!(back, c);
    assert_eq!(back.report().hinges.len(), 2);
    assert!(
        back.report()
            .to_string()
            .contains("hinge r_thigh -> r_shank (knee)")
    );
}

/// A left leg whose two sensors report in a heading of their own (40 deg
/// off the others', 6-axis): the calibration measures that its sensors do
/// not share a heading (the knees' axes disagree on the body's right by
/// the 40 deg), and fits each hinge in its sensors' own worlds; told that
/// they share one, it warns that the knees disagree, by the 40 deg.
#[test]
fn knees_that_disagree_on_the_bodys_right_mean_own_headings_or_a_warning() {
    use mimu_calib::{Quat, SensorHeadings, Warning};
    let mut s = session(3, 0.0);
    let up = s.config.up_glob.normalize();
    let turn = Quat::from_axis_angle(up, 40f32.to_radians());
    let left: Vec<usize> = ["l_thigh", "l_shank"]
        .iter()
        .map(|n| SEGMENT_NAMES.iter().position(|m| m == n).expect("a leg"))
        .collect();
    let n = s.n_sensors;
    for k in 0..s.n_frames() {
        for &i in &left {
            s.readings[k * n + i] = turn * s.readings[k * n + i];
        }
    }
    let c = functional(&s).expect("calibrates");
    assert_eq!(c.sensor_headings(), SensorHeadings::Own, "{}", c.report());
    let spread = c.report().heading_spread_deg.expect("measured");
    assert!((spread - 40.0).abs() < 3.0, "{spread}");
    assert!(
        !c.report()
            .warnings
            .iter()
            .any(|w| matches!(w, Warning::HingesDisagree { .. })),
        "{}",
        c.report()
    );
    // told that they share a heading: fitted so, and warned of
    let mut cal = s
        .calibrator(CalibrationOptions {
            sensor_headings: SensorHeadings::Shared,
            ..CalibrationOptions::default()
        })
        .expect("sensors");
    cal.add_hinge("r_thigh", "r_shank", Hinge::Knee)
        .expect("names");
    cal.add_hinge("l_thigh", "l_shank", Hinge::Knee)
        .expect("names");
    for f in s.frames(s.phases.movement.clone()) {
        cal.push_motion(f).expect("frames");
    }
    let c = cal.finish(Method::Functional).expect("calibrates");
    let warned = c.report().warnings.iter().find_map(|w| match w {
        Warning::HingesDisagree { degrees } => Some(*degrees),
        _ => None,
    });
    let degrees = warned.unwrap_or_else(|| panic!("no warning: {}", c.report()));
    assert!((degrees - 40.0).abs() < 2.0, "{degrees}");
}
