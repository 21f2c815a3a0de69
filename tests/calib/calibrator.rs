//! The calibrator against simulated truth: every method, every fault the
//! simulator can put in, every error.
#![allow(clippy::needless_range_loop)] // sensor i of several parallel slices

use crate::common::{angle_deg, garbage_quat, world_up};
use mimu_calib::Fault;
use mimu_calib::sim::{
    L_UPPER_ARM, N_SEGMENTS, PELVIS, R_THIGH, R_UPPER_ARM, SEGMENT_NAMES, Session, SessionConfig,
};
use mimu_calib::world::WorldError;
use mimu_calib::{CalibError, QualityError, SetupError};
use mimu_calib::{
    CalibrationOptions, Calibrator, Method, PaperArm, PaperOptions, Phase, Quat, Role, Side, Vec3,
    Warning, paper_calibration,
};
use proptest::prelude::*;

fn finish(session: &Session, method: Method) -> Result<mimu_calib::Calibration, CalibError> {
    session
        .calibrator(CalibrationOptions::default())
        .expect("simulated frames are valid")
        .finish(method)
}

/// Heading error and worst offset error, in degrees.
fn errors(session: &Session, cal: &mimu_calib::Calibration) -> (f64, f64) {
    let t = &session.truth;
    let heading = angle_deg(cal.glob_from_body_n(), t.glob_from_body_n);
    let offset = (0..N_SEGMENTS)
        .map(|i| angle_deg(cal.sensors()[i].seg_from_sensor, t.seg_from_sensor[i]))
        .fold(0.0, f64::max);
    (heading, offset)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn p95(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[(v.len() - 1) * 95 / 100]
}

/// Heading errors of Paper and Robust over `n` sessions made by `config`.
fn monte_carlo(n: u64, config: impl Fn(u64) -> SessionConfig) -> (Vec<f64>, Vec<f64>) {
    let mut paper = Vec::new();
    let mut robust = Vec::new();
    for seed in 0..n {
        let s = Session::generate(&config(seed));
        let c = s.calibrator(CalibrationOptions::default()).expect("valid");
        paper.push(errors(&s, &c.finish(Method::Paper).expect("paper")).0);
        robust.push(errors(&s, &c.finish(Method::Robust).expect("robust")).0);
    }
    (paper, robust)
}

fn short(seed: u64) -> SessionConfig {
    SessionConfig {
        seed,
        npose_s: 1.0,
        raise_s: 1.0,
        tpose_s: 1.0,
        movement_s: 0.0,
        ..SessionConfig::default()
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Noiseless: Robust recovers heading and every offset to 0.01° whatever
    /// the tilt, the trunk turn and a symmetric forward swing of the arms
    /// (which the two arms cancel); the report measures them.
    #[test]
    fn robust_recovers_truth_despite_tilt_trunk_turn_and_symmetric_swing(
        seed in any::<u64>(),
        up_glob in world_up(),
        tilt in -30.0f32..30.0,
        turn in -20.0f32..20.0,
        swing in 0.0f32..12.0,
        elevation in 70.0f32..110.0,
    ) {
        let s = Session::generate(&SessionConfig {
            up_glob,
            raise_tilt_deg: tilt,
            trunk_turn_deg: turn,
            right_arm_swing_deg: swing,
            left_arm_swing_deg: swing,
            arm_elevation_deg: elevation,
            ..short(seed)
        });
        let cal = finish(&s, Method::Robust).expect("calibrates");
        let (heading, offset) = errors(&s, &cal);
        prop_assert!(heading < 0.01 && offset < 0.01, "{} {}", heading, offset);
        let r = cal.report();
        prop_assert!((r.trunk_turn_deg.expect("T-pose") - turn).abs() < 0.01);
        prop_assert!((r.arm_disagreement_deg.expect("two arms") - 2.0 * swing).abs() < 0.05);
        for arm in &r.arms {
            prop_assert!((arm.rotation_deg - elevation).abs() < 0.01);
            prop_assert!(arm.fit_residual_deg.expect("raise recorded") < 0.05);
        }
    }
}

/// 60 sessions, 0.5° noise per sample, no other fault. Measured: Paper
/// heading median 0.20°, Robust median 0.015° and p95 0.05°
/// (`examples/accuracy.rs` over 300 longer sessions: 0.21°, 0.01°, 0.04°).
#[test]
fn robust_heading_under_noise_is_ten_times_better_than_papers() {
    let (paper, robust) = monte_carlo(60, |seed| SessionConfig {
        noise_deg: 0.5,
        ..short(seed)
    });
    let (pm, rm, rp) = (median(paper), median(robust.clone()), p95(robust));
    assert!(rp < 0.1, "robust p95 {rp}");
    assert!(pm > 0.1, "paper median {pm}");
    assert!(rm * 10.0 < pm, "robust median {rm} vs paper {pm}");
}

/// Both arms 8° in front of the frontal plane: each arm's estimate is off
/// by 8°, in opposite directions; Robust averages them (measured 0.00°),
/// Paper takes the right arm's (measured 8.0°).
#[test]
fn symmetric_forward_swing_cancels_in_robust_and_not_in_paper() {
    let s = Session::generate(&SessionConfig {
        right_arm_swing_deg: 8.0,
        left_arm_swing_deg: 8.0,
        ..short(3)
    });
    let (robust, _) = errors(&s, &finish(&s, Method::Robust).expect("robust"));
    let (paper, _) = errors(&s, &finish(&s, Method::Paper).expect("paper"));
    assert!(robust < 0.01, "robust {robust}");
    assert!((paper - 8.0).abs() < 0.01, "paper {paper}");
}

/// Right arm 10° forward, left arm 2°: the combined error is half the
/// difference, 4° (measured 4.00°); Paper's is the right arm's 10°.
#[test]
fn asymmetric_forward_swing_leaves_half_the_difference_in_robust() {
    let s = Session::generate(&SessionConfig {
        right_arm_swing_deg: 10.0,
        left_arm_swing_deg: 2.0,
        ..short(4)
    });
    let (robust, _) = errors(&s, &finish(&s, Method::Robust).expect("robust"));
    let (paper, _) = errors(&s, &finish(&s, Method::Paper).expect("paper"));
    assert!((robust - 4.0).abs() < 0.05, "robust {robust}");
    assert!((paper - 10.0).abs() < 0.05, "paper {paper}");
}

/// A 15° trunk turn while the arms go up: Robust removes it (measured
/// 0.00°); Paper's heading is off by degrees and its report says why.
#[test]
fn trunk_turn_is_compensated_by_robust_and_reported_by_paper() {
    let s = Session::generate(&SessionConfig {
        trunk_turn_deg: 15.0,
        ..short(5)
    });
    let robust = finish(&s, Method::Robust).expect("robust");
    let paper = finish(&s, Method::Paper).expect("paper");
    assert!(errors(&s, &robust).0 < 0.01);
    assert!(errors(&s, &paper).0 > 3.0, "paper {}", errors(&s, &paper).0);
    assert!(paper.report().warnings.iter().any(|w| matches!(
        w,
        Warning::TrunkTurned {
            compensated: false,
            ..
        }
    )));
    assert!(paper.report().to_string().contains("does not compensate"));
    assert!(robust.report().warnings.iter().any(|w| matches!(
        w,
        Warning::TrunkTurned {
            compensated: true,
            ..
        }
    )));
}

/// All faults at once (`SessionConfig::realistic`), 100 sessions: noise
/// 0.5°, swings 0–10° per arm, tilt ±15°, trunk turn ±10°, arms raised
/// 80–95°. Measured (seeds 0..100): Paper heading median 5.6°, Robust
/// median 1.8° and p95 3.7° (`examples/accuracy.rs` over 300 sessions:
/// 5.02°, 1.63°, 3.85°). Robust's error left is half the difference of the
/// two arms' forward swings, which no arm-based method can see.
#[test]
fn robust_beats_paper_on_sessions_with_every_fault() {
    let (paper, robust) = monte_carlo(100, |seed| SessionConfig {
        npose_s: 1.0,
        raise_s: 1.0,
        tpose_s: 1.0,
        movement_s: 0.0,
        ..SessionConfig::realistic(seed)
    });
    let (pm, rm, rp) = (median(paper), median(robust.clone()), p95(robust));
    assert!(rm < 2.0, "robust median {rm}");
    assert!(rp < 5.5, "robust p95 {rp}");
    assert!(pm > 3.5, "paper median {pm}");
    assert!(rm * 2.0 < pm, "robust median {rm} vs paper {pm}");
}

#[test]
fn without_a_raise_the_axis_comes_from_the_mean_t_pose_and_the_report_says_so() {
    let s = Session::generate(&SessionConfig {
        noise_deg: 0.3,
        ..short(6)
    });
    let mut c = s.calibrator(CalibrationOptions::default()).expect("valid");
    c.begin(Phase::Raise); // discards the raise
    let cal = c.finish(Method::Robust).expect("calibrates");
    assert!(errors(&s, &cal).0 < 0.1);
    assert!(cal.report().warnings.contains(&Warning::NoRaise));
    assert!(
        cal.report()
            .arms
            .iter()
            .all(|a| a.fit_residual_deg.is_none())
    );
}

#[test]
fn one_arm_is_enough_for_robust() {
    let s = Session::generate(&SessionConfig {
        trunk_turn_deg: 8.0,
        ..short(7)
    });
    let mut c = Calibrator::new(s.config.up_glob, CalibrationOptions::default());
    for (i, name) in SEGMENT_NAMES.iter().enumerate() {
        let role = if i == R_UPPER_ARM {
            Role::Segment // only the left arm counts
        } else {
            Session::role(i)
        };
        c.add_sensor(name, role).expect("distinct");
    }
    for (phase, range) in [
        (Phase::NPose, s.phases.npose.clone()),
        (Phase::Raise, s.phases.raise.clone()),
        (Phase::TPose, s.phases.tpose.clone()),
    ] {
        c.begin(phase);
        for f in s.frames(range) {
            c.push(f).expect("valid");
        }
    }
    let cal = c.finish(Method::Robust).expect("calibrates");
    assert!(errors(&s, &cal).0 < 0.01);
    assert_eq!(cal.report().arms.len(), 1);
    assert_eq!(cal.report().arm_disagreement_deg, None);
}

/// `Method::Paper` through the calibrator is exactly `paper_calibration` on
/// the first N-pose frame and the first T-pose frame of the first arm.
#[test]
fn method_paper_is_exactly_paper_calibration_on_the_first_frames() {
    let s = Session::generate(&SessionConfig {
        noise_deg: 0.5,
        ..short(8)
    });
    let cal = finish(&s, Method::Paper).expect("calibrates");
    let direct = paper_calibration(
        s.config.up_glob,
        PaperArm {
            sensor: R_UPPER_ARM,
            side: Side::Right,
            glob_from_arm_t: s.frame(s.phases.tpose.start)[R_UPPER_ARM],
        },
        s.frame(0),
        None,
        &PaperOptions::default(),
    )
    .expect("calibrates");
    assert!(angle_deg(cal.glob_from_body_n(), direct.glob_from_body_n) < 1e-4);
    for i in 0..N_SEGMENTS {
        assert!(angle_deg(cal.sensors()[i].seg_from_sensor, direct.seg_from_sensor[i]) < 1e-4);
    }
}

#[test]
fn static_method_with_the_true_pelvis_axis_recovers_the_heading() {
    let s = Session::generate(&SessionConfig {
        noise_deg: 0.5,
        up_glob: Vec3::Z,
        ..short(9)
    });
    let forward_in_reference = s.truth.seg_from_sensor[PELVIS].inverse() * Vec3::X;
    let cal = finish(
        &s,
        Method::Static {
            forward_in_reference,
        },
    )
    .expect("calibrates");
    let (heading, offset) = errors(&s, &cal);
    assert!(heading < 0.1 && offset < 0.2, "{heading} {offset}");
    assert!(cal.report().arms.is_empty());
}

// ---- stillness and outliers ----

/// Turns sensor `i`'s readings in `range` progressively, by up to `deg`
/// degrees about the world's up.
fn drift(s: &mut Session, i: usize, range: std::ops::Range<usize>, deg: f32) {
    let n = s.n_sensors;
    let len = range.len();
    for (j, k) in range.enumerate() {
        #[allow(clippy::cast_precision_loss)]
        let a = deg.to_radians() * j as f32 / len as f32;
        let q = &mut s.readings[k * n + i];
        *q = Quat::from_axis_angle(s.config.up_glob, a) * *q;
    }
}

#[test]
fn a_sensor_that_moved_during_the_n_pose_is_refused_by_name() {
    let mut s = Session::generate(&short(10));
    let range = s.phases.npose.clone();
    drift(&mut s, R_THIGH, range, 10.0);
    let err = finish(&s, Method::Robust).expect_err("moved");
    match &err {
        CalibError::Quality(QualityError::NotStill {
            sensor,
            name,
            phase,
            rms_deg,
            max_rms_deg,
        }) => {
            assert_eq!(
                (*sensor, name.as_str(), *phase),
                (R_THIGH, "r_thigh", Phase::NPose)
            );
            // a ramp of 10°: RMS about the mean 10 / sqrt(12) = 2.9°
            assert!(
                (rms_deg - 2.89).abs() < 0.1 && rms_deg > max_rms_deg,
                "{rms_deg}"
            );
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("record the N-pose again"));
    // what to redo: the N-pose alone
    let CalibError::Quality(quality) = &err else {
        unreachable!()
    };
    assert_eq!(quality.redo().phases, [Phase::NPose]);
    assert!(!quality.redo().motion);
    // Paper does not look: it takes one sample and succeeds.
    assert!(finish(&s, Method::Paper).is_ok());
}

#[test]
fn an_arm_that_moved_during_the_t_pose_is_refused() {
    let mut s = Session::generate(&short(11));
    let range = s.phases.tpose.clone();
    drift(&mut s, L_UPPER_ARM, range, 12.0);
    assert!(matches!(
        finish(&s, Method::Robust),
        Err(CalibError::Quality(QualityError::NotStill {
            sensor: L_UPPER_ARM,
            phase: Phase::TPose,
            ..
        }))
    ));
}

#[test]
fn a_little_sway_is_a_warning_not_an_error() {
    let mut s = Session::generate(&short(12));
    let range = s.phases.npose.clone();
    drift(&mut s, R_THIGH, range, 4.5); // RMS 1.3°
    let cal = finish(&s, Method::Robust).expect("calibrates");
    assert!(cal.report().warnings.iter().any(|w| matches!(
        w,
        Warning::Unsteady { name, phase: Phase::NPose, .. } if name == "r_thigh"
    )));
    assert!(cal.report().to_string().contains("r_thigh moved a little"));
}

#[test]
fn a_few_bad_samples_are_dropped_and_do_not_move_the_offset() {
    let mut s = Session::generate(&SessionConfig {
        noise_deg: 0.2,
        ..short(13)
    });
    let n = s.n_sensors;
    let bump = Quat::from_rotation_x(30f32.to_radians());
    for k in [3, 17, 40, 41, 42] {
        s.readings[k * n + R_THIGH] = bump * s.readings[k * n + R_THIGH];
    }
    let cal = finish(&s, Method::Robust).expect("calibrates");
    let stats = cal.report().sensors[R_THIGH].npose;
    assert_eq!(stats.dropped, 5);
    assert!(stats.max_deg < 1.5);
    let err = angle_deg(
        cal.sensors()[R_THIGH].seg_from_sensor,
        s.truth.seg_from_sensor[R_THIGH],
    );
    assert!(err < 0.1, "{err}");
    // 5 of 100 is below the 10% warning
    assert!(
        !cal.report()
            .warnings
            .iter()
            .any(|w| matches!(w, Warning::Outliers { .. }))
    );
}

// ---- the errors of a bad session ----

#[test]
fn arms_raised_in_front_of_the_body_disagree_beyond_the_threshold() {
    let s = Session::generate(&SessionConfig {
        right_arm_swing_deg: 20.0,
        left_arm_swing_deg: 18.0,
        ..short(14)
    });
    match finish(&s, Method::Robust) {
        Err(CalibError::Quality(QualityError::ArmsDisagree {
            degrees,
            max_degrees,
        })) => assert!((degrees - 38.0).abs() < 0.1 && (max_degrees - 30.0).abs() < 1e-6),
        other => panic!("{other:?}"),
    }
}

#[test]
fn arms_barely_raised_are_refused_by_name() {
    let s = Session::generate(&SessionConfig {
        arm_elevation_deg: 40.0,
        ..short(15)
    });
    for method in [Method::Robust, Method::Paper] {
        match finish(&s, method) {
            Err(CalibError::Quality(q @ QualityError::ArmNotRaised { .. })) => {
                let QualityError::ArmNotRaised { name, degrees, .. } = &q else {
                    unreachable!()
                };
                // the raise and the T-pose to redo, not the N-pose
                assert_eq!(q.redo().phases, [Phase::Raise, Phase::TPose]);
                assert_eq!(name, "r_upper_arm");
                assert!((degrees - 40.0).abs() < 0.1);
            }
            other => panic!("{other:?}"),
        }
    }
    // 70°: accepted, with a warning
    let s = Session::generate(&SessionConfig {
        arm_elevation_deg: 70.0,
        ..short(15)
    });
    let cal = finish(&s, Method::Robust).expect("calibrates");
    assert!(
        cal.report()
            .warnings
            .iter()
            .any(|w| matches!(w, Warning::ArmLow { .. }))
    );
}

/// Two sensors; the arm "raised" by turning it 90° about the vertical.
fn swung_about_vertical() -> Calibrator {
    let mut c = Calibrator::new(Vec3::Y, CalibrationOptions::default());
    c.add_sensor("pelvis", Role::Reference).expect("new");
    c.add_sensor("arm", Role::Arm(Side::Right)).expect("new");
    c.begin(Phase::NPose);
    c.push(&[Quat::IDENTITY; 2]).expect("valid");
    c.begin(Phase::TPose);
    c.push(&[
        Quat::IDENTITY,
        Quat::from_rotation_y(std::f32::consts::FRAC_PI_2),
    ])
    .expect("valid");
    c
}

#[test]
fn an_arm_turned_about_the_vertical_is_refused() {
    let c = swung_about_vertical();
    for method in [Method::Robust, Method::Paper] {
        assert!(
            matches!(c.finish(method), Err(CalibError::Quality(QualityError::ArmAxisNearlyVertical { ref name, .. })) if name == "arm"),
        );
    }
}

#[test]
fn session_structure_errors_are_typed() {
    let mut c = Calibrator::new(Vec3::Y, CalibrationOptions::default());
    assert_eq!(
        c.finish(Method::Robust).expect_err("empty"),
        CalibError::Setup(SetupError::NoReference)
    );
    c.add_sensor("pelvis", Role::Reference).expect("new");
    assert_eq!(
        c.add_sensor("pelvis", Role::Segment),
        Err(CalibError::Setup(SetupError::DuplicateSensor {
            name: "pelvis".into()
        }))
    );
    assert_eq!(
        c.add_sensor("waist", Role::Reference),
        Err(CalibError::Setup(SetupError::DuplicateReference {
            name: "waist".into()
        }))
    );
    assert!(matches!(
        c.add_sensor_with_npose("x", Role::Segment, Quat::from_xyzw(0.0, 0.0, 0.0, 2.0)),
        Err(CalibError::Fault(Fault::NotUnit { .. }))
    ));
    assert_eq!(
        c.push(&[Quat::IDENTITY]),
        Err(CalibError::Setup(SetupError::NoPhase))
    );
    c.begin(Phase::NPose);
    assert_eq!(
        c.finish(Method::Robust).expect_err("no frames"),
        CalibError::Quality(QualityError::EmptyPhase {
            phase: Phase::NPose
        })
    );
    assert_eq!(
        c.push(&[Quat::IDENTITY; 2]),
        Err(CalibError::WrongLength {
            expected: 1,
            got: 2
        })
    );
    c.push(&[Quat::IDENTITY]).expect("valid");
    assert_eq!(
        c.add_sensor("late", Role::Segment),
        Err(CalibError::Setup(SetupError::SensorAfterFrames {
            name: "late".into()
        }))
    );
    assert_eq!(
        c.finish(Method::Robust).expect_err("no arm"),
        CalibError::Setup(SetupError::NoArm)
    );
    assert_eq!(
        c.finish(Method::Paper).expect_err("no arm"),
        CalibError::Setup(SetupError::NoArm)
    );
    assert!(
        c.finish(Method::Static {
            forward_in_reference: Vec3::X
        })
        .is_ok()
    );
    assert!(matches!(
        c.finish(Method::Static {
            forward_in_reference: Vec3::Y
        }),
        Err(CalibError::AxisNearlyVertical { .. })
    ));
    assert!(matches!(
        c.finish(Method::Static {
            forward_in_reference: Vec3::ZERO
        }),
        Err(CalibError::Fault(Fault::NotUnit { .. }))
    ));
    let bad_up = Calibrator::new(Vec3::new(0.0, 2.0, 0.0), CalibrationOptions::default());
    assert!(matches!(
        bad_up.finish(Method::Robust),
        Err(CalibError::Fault(Fault::NotUnit { .. }))
    ));
}

#[test]
fn a_missing_t_pose_is_an_empty_phase_for_the_arm_methods() {
    let s = Session::generate(&short(16));
    let mut c = s.calibrator(CalibrationOptions::default()).expect("valid");
    c.begin(Phase::TPose);
    for m in [Method::Robust, Method::Paper] {
        assert_eq!(
            c.finish(m).expect_err("no T-pose"),
            CalibError::Quality(QualityError::EmptyPhase {
                phase: Phase::TPose
            })
        );
    }
}

#[test]
fn a_refused_frame_is_not_kept_and_the_calibrator_stays_usable() {
    let s = Session::generate(&short(17));
    let mut c = s.calibrator(CalibrationOptions::default()).expect("valid");
    let before = c.frames_in(Phase::TPose);
    let mut bad = s.frame(s.phases.tpose.start).to_vec();
    bad[4] = Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0);
    assert_eq!(
        c.push(&bad),
        Err(CalibError::BadReading {
            sensor: 4,
            name: Some("l_upper_arm".into()),
            phase: Phase::TPose,
            frame: before,
            fault: Fault::NonFinite
        })
    );
    // the error names the sensor by name as well as index (the probe:
    // "sensor 1, N-pose frame 1: norm 2 is not 1")
    let e = c.push(&bad).unwrap_err().to_string();
    assert!(
        e.starts_with("sensor 4 (\"l_upper_arm\"), T-pose frame"),
        "{e}"
    );
    assert_eq!(c.frames_in(Phase::TPose), before);
    assert!(errors(&s, &c.finish(Method::Robust).expect("still calibrates")).0 < 0.01);
}

#[test]
fn report_names_every_sensor_and_says_good_when_nothing_is_wrong() {
    let s = Session::generate(&SessionConfig {
        noise_deg: 0.3,
        ..short(18)
    });
    let cal = finish(&s, Method::Robust).expect("calibrates");
    let text = cal.report().to_string();
    for name in SEGMENT_NAMES {
        assert!(text.contains(name), "{name} missing from\n{text}");
    }
    assert!(text.contains("result: good"), "{text}");
    assert!(cal.report().is_clean());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Nothing pushed, however broken, makes the calibrator panic, and every
    /// method either calibrates or says why.
    #[test]
    fn no_frame_makes_the_calibrator_panic(
        frames in proptest::collection::vec(proptest::collection::vec(garbage_quat(), 0..4), 0..12),
        phases in proptest::collection::vec(0u8..3, 12),
    ) {
        let mut c = Calibrator::new(Vec3::Y, CalibrationOptions::default());
        c.add_sensor("pelvis", Role::Reference).expect("new");
        c.add_sensor("r", Role::Arm(Side::Right)).expect("new");
        c.add_sensor("l", Role::Arm(Side::Left)).expect("new");
        for (f, p) in frames.iter().zip(&phases) {
            c.begin([Phase::NPose, Phase::Raise, Phase::TPose][usize::from(*p)]);
            let _ = c.push(f);
        }
        for m in [Method::Robust, Method::Paper, Method::Static { forward_in_reference: Vec3::X }] {
            if let Ok(cal) = c.finish(m) {
                prop_assert!(cal.glob_from_body_n().is_finite());
                prop_assert!(cal.sensors().iter().all(|s| s.seg_from_sensor.is_normalized()));
            }
        }
    }
}

/// A world given by name calibrates as its up vector does: in a north-east-
/// down world (up is -z) a simulated session is recovered.
#[test]
fn a_named_world_calibrates_with_its_up() {
    use mimu_calib::world::World;
    let session = Session::generate(&SessionConfig {
        up_glob: -Vec3::Z,
        ..SessionConfig::default()
    });
    let mut cal =
        Calibrator::in_world(World::Ned, CalibrationOptions::default()).expect("right-handed");
    for (i, name) in SEGMENT_NAMES.iter().enumerate() {
        cal.add_sensor(name, Session::role(i)).expect("distinct");
    }
    let p = &session.phases;
    for (phase, range) in [
        (Phase::NPose, &p.npose),
        (Phase::Raise, &p.raise),
        (Phase::TPose, &p.tpose),
    ] {
        cal.begin(phase);
        for frame in session.frames(range.clone()) {
            cal.push(frame).expect("valid");
        }
    }
    let calibration = cal.finish(Method::Robust).expect("calibrates");
    assert!(
        angle_deg(
            calibration.glob_from_body_n(),
            session.truth.glob_from_body_n
        ) < 0.5
    );
    assert_eq!(calibration.up_glob(), -Vec3::Z);
    assert!(matches!(
        Calibrator::in_world(World::Unreal, CalibrationOptions::default()),
        Err(WorldError::LeftHandedWorld {
            world: World::Unreal
        })
    ));
}

/// Issue 16, item 20: the report's table lined up only for names of up to
/// 14 characters (x-io's `Right Lower Leg` has 15).
#[test]
fn the_reports_columns_line_up_for_long_sensor_names() {
    let mut cal = Calibrator::new(Vec3::Z, CalibrationOptions::default());
    cal.add_sensor("pelvis", Role::Reference).expect("added");
    cal.add_sensor("Right Lower Leg (a long one)", Role::Segment)
        .expect("added");
    cal.begin(Phase::NPose);
    for _ in 0..20 {
        cal.push(&[Quat::IDENTITY; 2]).expect("pushed");
    }
    let done = cal
        .finish(Method::Static {
            forward_in_reference: Vec3::X,
        })
        .expect("calibrates");
    let text = done.report().to_string();
    let rows: Vec<&str> = text.lines().skip(1).take(3).collect();
    let role_at: Vec<Option<usize>> = rows
        .iter()
        .zip(["role", "reference", "segment"])
        .map(|(row, role)| row.find(role))
        .collect();
    assert!(
        role_at.iter().all(|r| *r == role_at[0] && r.is_some()),
        "{text}"
    );
}

/// Issue 16, item 19: a simulated session's report said "up not checked
/// (no accelerometer data)": the simulator knows gravity.
#[test]
fn a_simulated_session_checks_up_against_its_accelerometers() {
    let s = Session::generate(&SessionConfig {
        noise_deg: 0.5,
        ..SessionConfig::default()
    });
    let cal = s
        .calibrator(CalibrationOptions::default())
        .expect("valid")
        .finish(Method::Robust)
        .expect("calibrates");
    let worst = cal.report().up_checked_deg.expect("up checked");
    assert!(worst < 1.0, "{worst}");
    assert!(
        cal.report()
            .to_string()
            .contains("up checked against gravity")
    );
}

/// The N-pose found by itself (issue 20): on a simulated session it is
/// the standing start, up to where the arms begin to rise; a sensor that
/// never stops is named with how far it moved; options out of range and a
/// recording too short are typed errors.
#[test]
fn the_npose_is_found_by_itself_and_a_sensor_that_never_stops_is_named() {
    use mimu_calib::sim::{N_SEGMENTS, SEGMENT_NAMES, Session, SessionConfig};
    use mimu_calib::{CalibError, CalibrationOptions, Quat, find_still_window};
    let session = Session::generate(&SessionConfig {
        seed: 4,
        noise_deg: 0.1,
        ..SessionConfig::default()
    });
    let rate = f64::from(session.config.rate_hz);
    let frames: Vec<(f64, Vec<Quat>)> = (0..session.n_frames())
        .map(|k| (k as f64 / rate, session.frame(k).to_vec()))
        .collect();
    let options = CalibrationOptions::default();
    let w = find_still_window(&frames, &SEGMENT_NAMES, &[], &options).expect("a still start");
    let npose_end = session.phases.npose.end as f64 / rate;
    assert_eq!(w.first, 0);
    assert!(
        w.end_s <= npose_end + 0.2 && w.end_s >= npose_end - 0.5,
        "found 0 to {:.2} s, the N-pose ends at {npose_end:.2}",
        w.end_s
    );
    assert!(w.worst_deg <= options.npose_band_deg);
    // the right forearm turns all the time: named, with how far
    let turning: Vec<(f64, Vec<Quat>)> = frames
        .iter()
        .map(|(t, f)| {
            let mut f = f.clone();
            #[allow(clippy::cast_possible_truncation)]
            let turn = Quat::from_rotation_y((0.3 * t) as f32);
            f[3] = turn * f[3];
            (*t, f)
        })
        .collect();
    match find_still_window(&turning, &SEGMENT_NAMES, &[], &options) {
        Err(e @ CalibError::Quality(QualityError::NoStillWindow { .. })) => {
            let CalibError::Quality(QualityError::NoStillWindow {
                name, moved_deg, ..
            }) = &e
            else {
                unreachable!()
            };
            assert_eq!(name, SEGMENT_NAMES[3]);
            assert!(*moved_deg > 5.0 && *moved_deg < 12.0, "{moved_deg}");
            assert!(e.to_string().contains("r_forearm"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    // left out of the check, it stops nothing
    let checked: Vec<usize> = (0..N_SEGMENTS).filter(|s| *s != 3).collect();
    let w = find_still_window(&turning, &SEGMENT_NAMES, &checked, &options).expect("still");
    assert_eq!(w.first, 0);
    // a band or length out of range, a recording too short
    for bad in [
        CalibrationOptions {
            npose_band_deg: 0.0,
            ..options
        },
        CalibrationOptions {
            npose_min_s: f32::NAN,
            ..options
        },
    ] {
        assert!(matches!(
            find_still_window(&frames, &SEGMENT_NAMES, &[], &bad),
            Err(CalibError::Setup(SetupError::BadOption { .. }))
        ));
    }
    assert!(matches!(
        find_still_window(&frames[..50], &SEGMENT_NAMES, &[], &options),
        Err(CalibError::Quality(QualityError::TooShortForStill { .. }))
    ));
    assert!(matches!(
        find_still_window(&frames, &SEGMENT_NAMES, &[12], &options),
        Err(CalibError::NoSuchSensor { sensor: 12, .. })
    ));
}

/// On both real recordings the N-pose found by itself lies inside the
/// standing start: OpenSense's walking trial (0 to 2.3 s) and x-io's
/// lower-body log (0 to 1.3 s).
#[test]
fn the_npose_found_by_itself_lies_in_the_real_recordings_standing_starts() {
    use mimu_calib::formats::open::{OpenOptions, open};
    use mimu_calib::{CalibrationOptions, find_still_window};
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let walk = data.join("opensense_walk");
    for (recording, standing_s) in [
        (
            open(
                &walk.join("IMUData"),
                &OpenOptions::with_mappings(walk.join("myIMUMappings.xml")),
            )
            .expect("the trial reads"),
            2.3,
        ),
        (
            open(
                &data.join("ximu3/logged_lower_body"),
                &OpenOptions::default(),
            )
            .expect("the log reads"),
            1.3,
        ),
    ] {
        let t0 = recording.frames[0].0;
        let w = find_still_window(
            &recording.frames,
            &recording.sensors,
            &[],
            &CalibrationOptions::default(),
        )
        .expect("a still start");
        eprintln!(
            "N-pose auto: {:.2} to {:.2} s (worst {:.2} deg)",
            w.start_s - t0,
            w.end_s - t0,
            w.worst_deg
        );
        assert!(
            w.start_s - t0 >= 0.0 && w.end_s - t0 <= standing_s && w.end_s - w.start_s >= 1.0,
            "{:.2} to {:.2} s",
            w.start_s - t0,
            w.end_s - t0
        );
    }
}

/// The world's up is checked against gravity by the sensors held still:
/// one sensor that moved through the N-pose (its accelerometer feeling
/// its own acceleration too) is a warning naming it, not a wrong world;
/// a wrong up still turns every sensor's gravity and is refused; a sensor
/// let off the stillness check is not counted at all.
#[test]
fn one_moving_sensors_accelerometer_is_a_warning_and_a_wrong_up_an_error() {
    use mimu_calib::sim::{Session, SessionConfig};
    use mimu_calib::{CalibError, CalibrationOptions, Method, Phase, Warning};
    let session = Session::generate(&SessionConfig::default());
    let calibrate = |up: Vec3, shaken: usize, still: Option<&[&str]>| {
        let mut cal = Calibrator::new(up, CalibrationOptions::default());
        for (i, name) in SEGMENT_NAMES.iter().enumerate() {
            cal.add_sensor_with_npose(name, Session::role(i), session.truth.seg_from_body_n[i])
                .expect("distinct");
        }
        if let Some(names) = still {
            cal.set_still_checked(names).expect("sensors");
        }
        cal.begin(Phase::NPose);
        for k in session.phases.npose.clone() {
            let mut acc = session.acc_sensor(k);
            // a sideways jolt of 4 m/s2 in the shaken sensor's frame
            acc[shaken] += Vec3::new(4.0, 0.0, 0.0);
            cal.push_with_acc(session.frame(k), &acc).expect("valid");
        }
        cal.finish(Method::Static {
            forward_in_reference: session.truth.seg_from_sensor[0].conjugate() * Vec3::X,
        })
    };
    let up = session.config.up_glob;
    let c = calibrate(up, 7, None).expect("the world is right");
    let warned: Vec<&Warning> = c
        .report()
        .warnings
        .iter()
        .filter(|w| matches!(w, Warning::UpOff { .. }))
        .collect();
    assert!(
        matches!(warned.as_slice(), [Warning::UpOff { name, angle_deg, .. }] if name == "r_shank" && *angle_deg > 20.0),
        "{warned:?}"
    );
    assert!(
        c.report()
            .to_string()
            .contains("r_shank: its accelerometer points")
    );
    // let off the stillness check, it is not counted
    let held: Vec<&str> = SEGMENT_NAMES
        .iter()
        .copied()
        .filter(|n| *n != "r_shank")
        .collect();
    let c = calibrate(up, 7, Some(&held)).expect("the world is right");
    assert!(
        !c.report()
            .warnings
            .iter()
            .any(|w| matches!(w, Warning::UpOff { .. }))
    );
    assert!(c.report().up_checked_deg.expect("checked") < 1.0);
    // a wrong up: every sensor's gravity is off
    let wrong = Quat::from_rotation_x(0.5) * up;
    assert!(matches!(
        calibrate(wrong, 7, None),
        Err(CalibError::Setup(SetupError::UpMismatch { angle_deg, .. })) if angle_deg > 20.0
    ));
}
