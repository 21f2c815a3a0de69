//! Sensors each in a heading of their own (issue 29): simulated walks whose
//! sensors' worlds are turned by their own offsets (up to 180 deg) from the
//! start and drift after, with imperfect knees, toes out and noise. The
//! functional method's hinge axes against the truth, and the joint angles
//! of every method combined with the heading through the joints.

use mimu_calib::formats::angles::AngleTable;
use mimu_calib::heading::{CalibratedAt, HeadingOptions, correct_frames_with_rates};
use mimu_calib::joints::TenLinkAngles;
use mimu_calib::sim::{
    HeadingDrift, L_SHANK, L_THIGH, N_SEGMENTS, PELVIS, R_SHANK, R_THIGH, SEGMENT_NAMES, Session,
    SessionConfig,
};
use mimu_calib::skeleton::{Rig, Skeleton};
use mimu_calib::{
    CalibError, Calibration, CalibrationOptions, Hinge, Method, MountingHeading, QualityError,
    Quat, SensorHeadings, Vec3, Warning,
};

use crate::common;

type Frames = Vec<(f64, Vec<Quat>)>;

/// A walk as people walk it: a minute with turns, 3-DoF hips, knees that
/// ab/adduct and rotate 2 to 4 deg with the gait (out of step with their
/// flexion: no fixed axis), toes out 2 to 6 deg, noise.
pub(super) fn walk(seed: u64) -> Session {
    #[allow(clippy::cast_precision_loss)]
    let jitter = (seed % 7) as f32 / 6.0; // 0 to 1, per seed
    Session::generate(&SessionConfig {
        seed,
        noise_deg: 0.3,
        npose_s: 3.0,
        movement_s: 60.0,
        right_arm_swing_deg: 6.0,
        left_arm_swing_deg: 2.0,
        raise_tilt_deg: 8.0,
        trunk_turn_deg: 5.0,
        walk_turn_deg: 60.0,
        knee_laxity_deg: 2.0 + 2.0 * jitter,
        hip_adduction_deg: 6.0,
        hip_rotation_deg: 8.0,
        toe_out_deg: 2.0 + 4.0 * jitter,
        ..SessionConfig::default()
    })
}

/// The 6-axis drift: own offsets uniform to 180 deg, rates to 0.4 deg/s
/// and a random walk.
pub(super) fn own_headings(seed: u64) -> HeadingDrift {
    HeadingDrift {
        seed: seed ^ 0x6A,
        max_rate_deg_s: 0.4,
        random_walk_deg_sqrt_s: 0.05,
        max_offset_deg: 180.0,
    }
}

/// `session` with its readings turned by `drift`.
pub(super) fn drifted(session: &Session, drift: &HeadingDrift) -> Session {
    let mut s = session.clone();
    s.readings = session.drifted(drift).readings;
    s
}

/// The functional calibration of `s`: both knees (and elbows, when asked)
/// the hinges, its walk the motion.
pub(super) fn functional(s: &Session, elbows: bool) -> Result<Calibration, mimu_calib::Error> {
    let mut cal = s.calibrator(CalibrationOptions::default())?;
    cal.add_hinge("r_thigh", "r_shank", Hinge::Knee)?;
    cal.add_hinge("l_thigh", "l_shank", Hinge::Knee)?;
    if elbows {
        cal.add_hinge("r_upper_arm", "r_forearm", Hinge::Elbow)?;
        cal.add_hinge("l_upper_arm", "l_forearm", Hinge::Elbow)?;
    }
    for f in s.frames(s.phases.movement.clone()) {
        cal.push_motion(f)?;
    }
    Ok(cal.finish(Method::Functional)?)
}

/// The knee axis's true direction in a sensor's frame: the segment's
/// left (knee flexion turns the shank about it).
fn true_knee_axis(s: &Session, sensor: usize) -> Vec3 {
    -(s.truth.seg_from_sensor[sensor].conjugate() * Vec3::Z)
}

/// The angles (degrees, signed: a reversed axis is 180) between the
/// calibration's knee axes and the truth, thighs and shanks.
fn knee_axis_errors(s: &Session, c: &Calibration) -> Vec<f64> {
    let mut out = Vec::new();
    for h in &c.report().hinges {
        if h.hinge != Hinge::Knee {
            continue;
        }
        let p = SEGMENT_NAMES
            .iter()
            .position(|n| *n == h.parent)
            .expect("a leg");
        let q = SEGMENT_NAMES
            .iter()
            .position(|n| *n == h.child)
            .expect("a leg");
        out.push(common::vec_angle_deg(
            h.axis_in_parent,
            true_knee_axis(s, p),
        ));
        out.push(common::vec_angle_deg(h.axis_in_child, true_knee_axis(s, q)));
    }
    out
}

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        clippy::cast_precision_loss
    )]
    let k = ((v.len() - 1) as f64 * p).round() as usize;
    v[k]
}

pub(super) fn rig(calibration: &Calibration) -> Rig {
    let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    Skeleton::paper_ten_link()
        .bind(calibration, &pairs)
        .expect("the ten-link sensors")
}

pub(super) fn frames_of(session: &Session) -> Frames {
    let rate = f64::from(session.config.rate_hz);
    session
        .readings
        .chunks_exact(N_SEGMENTS)
        .enumerate()
        .map(|(k, f)| (k as f64 / rate, f.to_vec()))
        .collect()
}

/// The true joint angles of `session` (its true mountings and body frame
/// on its undrifted readings).
pub(super) fn true_angles(session: &Session) -> AngleTable {
    let t = &session.truth;
    let sensors: Vec<_> = SEGMENT_NAMES
        .iter()
        .enumerate()
        .map(|(i, n)| {
            (
                *n,
                Session::role(i),
                t.seg_from_body_n[i],
                t.seg_from_sensor[i],
            )
        })
        .collect();
    let truth = Calibration::from_offsets(
        session.config.up_glob.normalize(),
        t.glob_from_body_n,
        "pelvis",
        &sensors,
    )
    .expect("the truth");
    AngleTable::of_frames::<TenLinkAngles>(&truth, &rig(&truth), &frames_of(session))
        .expect("valid frames")
}

/// The joint angles of `readings` (a drifted session) by `calibration`,
/// with the heading through the joints, calibrated at the N-pose's middle.
pub(super) fn corrected_angles(readings: &Session, calibration: &Calibration) -> AngleTable {
    corrected_angles_with_rates(readings, calibration, &[])
}

/// As [`corrected_angles`], with every frame's gyroscope rates (none:
/// the orientations' second difference).
pub(super) fn corrected_angles_with_rates(
    readings: &Session,
    calibration: &Calibration,
    gyr: &[Vec<Vec3>],
) -> AngleTable {
    let rig = rig(calibration);
    let rate = f64::from(readings.config.rate_hz);
    let n = &readings.phases.npose;
    #[allow(clippy::cast_precision_loss)]
    let t_n = 0.5 * (n.start + n.end) as f64 / rate;
    let options = HeadingOptions {
        calibrated_at: CalibratedAt::Time(t_n),
        ..HeadingOptions::default()
    };
    let acc: Vec<Vec<Vec3>> = (0..readings.n_frames())
        .map(|k| readings.specific_force(k))
        .collect();
    let corrected =
        correct_frames_with_rates(calibration, &rig, &options, &frames_of(readings), &acc, gyr)
            .expect("valid frames");
    AngleTable::of_frames::<TenLinkAngles>(calibration, &rig, &corrected.frames)
        .expect("valid frames")
}

/// A column's values from `from_s` on.
pub(super) fn column(t: &AngleTable, name: &str, from_s: f64) -> Vec<f64> {
    let c = t
        .columns
        .iter()
        .position(|c| c == name)
        .expect("a column of the angle set");
    t.rows
        .iter()
        .filter(|(s, _)| *s >= from_s)
        .map(|(_, v)| f64::from(v[c]))
        .collect()
}

pub(super) fn rms(a: &[f64], b: &[f64]) -> f64 {
    let s: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| {
            let d = x - y;
            let d = d - 360.0 * (d / 360.0).round();
            d * d
        })
        .sum();
    (s / a.len().max(1) as f64).sqrt()
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    sab / (saa * sbb).sqrt()
}

/// The figures of one session's angles against the truth: per column of
/// `flexion` the correlation, per column of `rms_columns` the RMS, from
/// 10 s into the walk (the corrector has settled).
pub(super) struct AngleFigures {
    pub(super) correlations: Vec<(String, f64)>,
    pub(super) rms: Vec<(String, f64)>,
}

const FLEXION: [&str; 4] = [
    "r_knee_flexion_deg",
    "l_knee_flexion_deg",
    "r_elbow_flexion_deg",
    "l_elbow_flexion_deg",
];

pub(super) const BALL: [&str; 8] = [
    "r_shoulder_elevation_deg",
    "l_shoulder_elevation_deg",
    "r_hip_flexion_deg",
    "l_hip_flexion_deg",
    "r_hip_abduction_deg",
    "l_hip_abduction_deg",
    "r_hip_internal_rotation_deg",
    "l_hip_internal_rotation_deg",
];

pub(super) fn figures(truth: &AngleTable, got: &AngleTable, from_s: f64) -> AngleFigures {
    AngleFigures {
        correlations: FLEXION
            .iter()
            .map(|c| {
                (
                    (*c).to_string(),
                    correlation(&column(got, c, from_s), &column(truth, c, from_s)),
                )
            })
            .collect(),
        rms: BALL
            .iter()
            .chain(&FLEXION)
            .map(|c| {
                (
                    (*c).to_string(),
                    rms(&column(got, c, from_s), &column(truth, c, from_s)),
                )
            })
            .collect(),
    }
}

/// The time 10 s into the walk.
pub(super) fn settled_s(s: &Session) -> f64 {
    f64::from(s.phases.movement.start as f32 / s.config.rate_hz) + 10.0
}

/// Over 20 sessions whose every sensor has its own heading (offsets to
/// 180 deg, drift 0.4 deg/s and a random walk), the functional method's
/// knee axes are within 2.0 deg median and 4.0 deg at the 95th percentile
/// of the truth in the sensors' frames, none reversed, and every one of
/// these calibrations says its sensors have their own headings and that
/// its hinge sensors' mountings are their own.
#[test]
fn own_headings_knee_axes_within_2_deg_median_and_4_at_p95_over_20_sessions() {
    let mut errors = Vec::new();
    for seed in 0..20 {
        let s = walk(seed);
        let d = drifted(&s, &own_headings(seed));
        let c = functional(&d, false).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert_eq!(c.sensor_headings(), SensorHeadings::Own, "seed {seed}");
        for i in [R_THIGH, R_SHANK, L_THIGH, L_SHANK] {
            assert_eq!(c.sensors()[i].heading, MountingHeading::Own);
        }
        assert_eq!(c.sensors()[PELVIS].heading, MountingHeading::Body);
        let e = knee_axis_errors(&s, &c);
        assert!(e.iter().all(|x| *x < 10.0), "seed {seed}: {e:?}");
        errors.extend(e);
    }
    let (median, p95) = (percentile(&mut errors, 0.5), percentile(&mut errors, 0.95));
    eprintln!(
        "own headings: knee axes (thighs and shanks, {} axes) median {median:.2} deg, 95th percentile {p95:.2}",
        errors.len()
    );
    assert!(median <= 2.0 && p95 <= 4.0, "{median:.2}, {p95:.2}");
}

/// A calibration of `s` by the N/T or static methods.
fn calibrate(s: &Session, method: Method) -> Result<Calibration, mimu_calib::Error> {
    Ok(s.calibrator(CalibrationOptions::default())?
        .finish(method)?)
}

/// Any method, any headings, the same right angles (issue 29, item 4):
/// over sessions whose every sensor has its own heading from power-on
/// (to 180 deg) and drifts, each of Static, Functional and (where the arms
/// happen to agree) Robust, combined with the heading through the joints,
/// gives knee flexion that correlates r >= 0.98 with the truth and hip
/// angles within 3 deg RMS of it. Each mounting's share of its sensor's
/// heading is what the calibration says it holds: the true mounting for
/// the functional method's hinge sensors, the difference to the body's
/// world (the arms', the knees', the pelvis's) for the rest.
#[test]
fn every_method_with_the_heading_through_the_joints_gives_the_true_angles_under_own_headings() {
    let mut robust_accepted = 0;
    for seed in 0..4 {
        let s = walk(seed);
        let d = drifted(&s, &own_headings(seed));
        let truth = true_angles(&s);
        let forward_in_reference = s.truth.seg_from_sensor[PELVIS].conjugate() * Vec3::X;
        let mut calibrations = vec![
            ("functional", functional(&d, false).expect("calibrates")),
            (
                "static",
                calibrate(
                    &d,
                    Method::Static {
                        forward_in_reference,
                    },
                )
                .expect("calibrates"),
            ),
        ];
        match calibrate(&d, Method::Robust) {
            Ok(c) => {
                robust_accepted += 1;
                calibrations.push(("robust", c));
            }
            // refused, saying why: the arms' worlds differ
            Err(mimu_calib::Error::Calib(
                CalibError::Quality(QualityError::HeadingsDiffer { .. })
                | CalibError::Quality(QualityError::ArmsDisagree { .. }),
            )) => {}
            Err(e) => panic!("seed {seed}: robust: {e}"),
        }
        for (name, c) in &calibrations {
            let got = corrected_angles(&d, c);
            let f = figures(&truth, &got, settled_s(&s));
            for (column, r) in &f.correlations {
                assert!(*r >= 0.98, "seed {seed}, {name}: {column} r = {r:.3}");
            }
            // the static and N/T methods take the thighs' heading from the
            // body's, so the toes' turning out in the N-pose is in their
            // hip rotation; the functional method measures it
            let toe_out = if *name == "functional" {
                0.0
            } else {
                f64::from(s.config.toe_out_deg)
            };
            for (column, rms) in &f.rms[..BALL.len()] {
                let max = if column.contains("hip_internal_rotation") {
                    3.0 + toe_out
                } else {
                    3.0
                };
                assert!(
                    *rms <= max,
                    "seed {seed}, {name}: {column} {rms:.2} deg RMS"
                );
            }
            eprintln!(
                "seed {seed}, {name}: flexion r (knees, elbows) {:.4?}, hips and shoulders RMS max {:.2} deg",
                f.correlations.iter().map(|x| x.1).collect::<Vec<_>>(),
                f.rms[..BALL.len()].iter().map(|x| x.1).fold(0.0, f64::max)
            );
        }
    }
    eprintln!("robust accepted {robust_accepted} of 4");
}

/// A real recording with every sensor's world turned about z by
/// `turn(sensor, t_s)` degrees (called in time order, sensor by sensor):
/// the functional calibration of the turned copy says its sensors do not
/// share a heading, and with the heading through the joints its knee and
/// hip flexion are compared with the untouched recording's, calibrated the
/// same way (from 5 s: the corrector settled). Each column's RMS
/// difference, degrees.
#[cfg(feature = "xml")]
fn turned_flexion_rms(
    recording: &mimu_calib::formats::recording::Recording,
    mut turn: impl FnMut(usize, f64) -> f32,
) -> Vec<(&'static str, f64)> {
    use mimu_calib::formats::recording::{CalibrateSpec, Recording};
    use mimu_calib::joints::LowerBodyAngles;
    use mimu_calib::skeleton::rig_for;

    let t0 = recording.frames[0].0;
    let mut spec = CalibrateSpec::new(Method::Functional);
    spec.source = Some("recording".into());
    let angles = |c: &Calibration, r: &Recording| {
        let (rig, _) = rig_for(c).expect("the worn segments");
        let matched = r.matched_to(c).expect("the same sensors");
        AngleTable::of_frames::<LowerBodyAngles>(c, &rig, &matched.frames).expect("valid frames")
    };
    let untouched = recording.calibrate(&spec).expect("calibrates").calibration;
    let reference = angles(&untouched, recording);
    let mut turned = recording.clone();
    for (t, frame) in &mut turned.frames {
        for (i, q) in frame.iter_mut().enumerate() {
            *q = (Quat::from_rotation_z(turn(i, *t - t0).to_radians()) * *q).normalize();
        }
    }
    let own = turned.calibrate(&spec).expect("calibrates").calibration;
    assert_eq!(
        own.sensor_headings(),
        SensorHeadings::Own,
        "{}",
        own.report()
    );
    let (rig, _) = rig_for(&own).expect("the worn segments");
    let options = HeadingOptions {
        calibrated_at: CalibratedAt::for_source(&own, Some("recording")),
        ..HeadingOptions::default()
    };
    let (corrected, _) = turned
        .matched_to(&own)
        .expect("the same sensors")
        .heading_corrected(&own, &rig, &options)
        .expect("corrects");
    let got = angles(&own, &corrected);
    [
        "r_knee_flexion_deg",
        "l_knee_flexion_deg",
        "r_hip_flexion_deg",
        "l_hip_flexion_deg",
    ]
    .into_iter()
    .map(|c| {
        (
            c,
            rms(&column(&got, c, t0 + 5.0), &column(&reference, c, t0 + 5.0)),
        )
    })
    .collect()
}

/// A real walk nobody here made (OpenSense's Xsens MTw trial: eight 9-axis
/// sensors sharing one heading, 25 s) with every sensor's world turned by
/// a heading of its own (to 180 deg) from the start and drifting at up to
/// 0.4 deg/s with a random walk: the functional calibration measures that
/// the sensors do not share a heading, and with the heading through the
/// joints its knee and hip flexion are within 2 deg RMS of the untouched
/// trial's ([`turned_flexion_rms`]).
#[cfg(feature = "xml")]
#[test]
fn the_opensense_walk_turned_sensor_by_sensor_keeps_knee_and_hip_flexion_within_2_deg() {
    use mimu_calib::formats::open::{OpenOptions, open};

    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/opensense_walk");
    let recording = open(
        &dir.join("IMUData"),
        &OpenOptions::with_mappings(dir.join("myIMUMappings.xml")),
    )
    .expect("the trial reads");
    for seed in 0..3u64 {
        // every sensor's world: an offset, a rate and a random walk
        let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut uniform = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            #[allow(clippy::cast_precision_loss)]
            let u = (state >> 40) as f32 / (1u64 << 24) as f32;
            2.0 * u - 1.0
        };
        let n = recording.sensors.len();
        let offsets: Vec<f32> = (0..n).map(|_| 180.0 * uniform()).collect();
        let rates: Vec<f32> = (0..n).map(|_| 0.4 * uniform()).collect();
        let mut walk = vec![0.0f32; n];
        let figures = turned_flexion_rms(&recording, |i, t| {
            walk[i] += 0.05 * 0.1 * 3.0f32.sqrt() * uniform();
            #[allow(clippy::cast_possible_truncation)]
            let delta = offsets[i] + rates[i] * t as f32 + walk[i];
            delta
        });
        for (c, e) in &figures {
            assert!(
                *e <= 2.0,
                "seed {seed}: {c} {e:.2} deg RMS from the untouched trial"
            );
        }
        eprintln!("OpenSense walk turned (seed {seed}): {figures:.2?}");
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 4, ..proptest::prelude::ProptestConfig::default() })]

    /// (H.5), the identity item 4 asks for: for any heading of every
    /// sensor's world (constant, each its own, to 180 deg either way), a
    /// calibration from those readings combined with the heading through
    /// the joints gives the same angles as the truth, whatever share of
    /// the headings the calibration's mountings hold: Static (the
    /// pelvis's world), Robust where its arms agree (the arms' worlds,
    /// the share lost before (H.5): hips and knees 26 to 44 deg off) and
    /// Functional (true mountings on the legs, the knees' worlds for the
    /// rest). Within 5 deg RMS: the identity's failure is 20 deg and more.
    #[test]
    fn any_sensors_headings_any_method_corrected_angles_equal_the_truths(
        seed in 100u64..10_000,
        offsets in proptest::collection::vec(-180.0f32..180.0, N_SEGMENTS),
    ) {
        let s = Session::generate(&SessionConfig {
            seed,
            noise_deg: 0.2,
            npose_s: 3.0,
            movement_s: 30.0,
            walk_turn_deg: 60.0,
            hip_adduction_deg: 6.0,
            hip_rotation_deg: 8.0,
            // the two arms within 20 deg of each other: Robust accepts
            ..SessionConfig::default()
        });
        let up = s.config.up_glob.normalize();
        let mut d = s.clone();
        let mut offsets = offsets;
        offsets[mimu_calib::sim::R_UPPER_ARM] = offsets[mimu_calib::sim::L_UPPER_ARM] + 20.0 * (offsets[0] / 180.0);
        for (k, q) in d.readings.iter_mut().enumerate() {
            *q = (Quat::from_axis_angle(up, offsets[k % N_SEGMENTS].to_radians()) * *q).normalize();
        }
        let truth = true_angles(&s);
        let forward_in_reference = s.truth.seg_from_sensor[PELVIS].conjugate() * Vec3::X;
        for (name, c) in [
            ("static", calibrate(&d, Method::Static { forward_in_reference }).expect("calibrates")),
            ("robust", calibrate(&d, Method::Robust).expect("the arms agree within 20 deg")),
            ("functional", functional(&d, false).expect("calibrates")),
        ] {
            let f = figures(&truth, &corrected_angles(&d, &c), settled_s(&s));
            // a share lost shows as 20 deg and more; 5 leaves room for the
            // functional method's axes on a 30 s walk (1 to 3 deg of hip
            // rotation)
            for (column, rms) in f.rms.iter().filter(|(c, _)| !c.contains("elbow")) {
                proptest::prop_assert!(*rms <= 5.0, "{name}: {column} {rms:.2} deg RMS");
            }
        }
    }
}

/// Forearms that pronate and supinate 40 deg while the elbows flex (a
/// forearm sensor turns with pronation: not on a hinge), the sensors
/// sharing a heading or each in its own: an elbow is fitted with two axes
/// (J.6), or, where that does not hold, left out and named in the report
/// (`Warning::HingeLeftOut`), its sensors taking the body's heading; none
/// is accepted with an axis more than 10 deg off, some are fitted, and
/// with the heading through the joints the elbows' flexion correlates
/// r >= 0.98 with the truth.
#[test]
fn pronating_forearms_are_left_out_named_or_fitted_right_never_wrong() {
    let (mut left_out, mut fitted) = (0, [0usize; 2]);
    for (seed, own) in (0..2).flat_map(|s| [(s, false), (s, true)]) {
        let mut config = walk(seed).config;
        config.forearm_pronation_deg = 40.0;
        let s = Session::generate(&config);
        let d = if own {
            drifted(&s, &own_headings(seed))
        } else {
            s.clone()
        };
        let c = functional(&d, true).expect("the knees calibrate");
        fitted[usize::from(own)] += c
            .report()
            .hinges
            .iter()
            .filter(|h| h.hinge == Hinge::Elbow)
            .count();
        for h in c.report().hinges.iter().filter(|h| h.hinge == Hinge::Elbow) {
            let p = SEGMENT_NAMES
                .iter()
                .position(|n| *n == h.parent)
                .expect("an arm");
            // elbow flexion turns the forearm about the upper arm's right
            let truth = s.truth.seg_from_sensor[p].conjugate() * Vec3::Z;
            let e = common::vec_angle_deg(h.axis_in_parent, truth);
            assert!(e < 10.0, "seed {seed}: {} axis {e:.1} deg off", h.parent);
        }
        let named: Vec<&str> = c
            .report()
            .warnings
            .iter()
            .filter_map(|w| match w {
                Warning::HingeLeftOut { parent, .. } => Some(parent.as_str()),
                _ => None,
            })
            .collect();
        assert_eq!(
            named.len()
                + c.report()
                    .hinges
                    .iter()
                    .filter(|h| h.hinge == Hinge::Elbow)
                    .count(),
            2,
            "seed {seed}: each elbow fitted or named"
        );
        left_out += named.len();
        let f = figures(&true_angles(&s), &corrected_angles(&d, &c), settled_s(&s));
        for (column, r) in &f.correlations {
            assert!(*r >= 0.98, "seed {seed}: {column} r = {r:.3}");
        }
    }
    eprintln!(
        "pronating forearms: of 8 elbows {left_out} left out; fitted {} sharing a heading, {} in own headings",
        fitted[0], fitted[1]
    );
    assert!(fitted[0] >= 2, "{fitted:?}");
}

/// x-io's lower-body log (seven x-IMU3s, 9-axis, 18.6 s: the calibration
/// pose, then deep knee bends) with every sensor's world turned by a
/// heading of its own and drifting: the functional calibration says the
/// sensors do not share a heading, and with the heading through the joints
/// its knee and hip flexion are within 2 deg RMS of the untouched log's
/// ([`turned_flexion_rms`]).
#[cfg(feature = "xml")]
#[test]
fn the_ximu3_log_turned_sensor_by_sensor_keeps_knee_and_hip_flexion_within_2_deg() {
    use mimu_calib::formats::open::{OpenOptions, open};

    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/ximu3/lower_body_acc.csv");
    let recording = open(&path, &OpenOptions::default()).expect("the log reads");
    assert!(
        !recording.acc.is_empty(),
        "the log carries the accelerometers"
    );
    #[allow(clippy::cast_precision_loss, clippy::cast_possible_truncation)]
    let figures = turned_flexion_rms(&recording, |i, t| {
        -170.0 + 53.0 * i as f32 + (0.4 - 0.13 * i as f32) * t as f32
    });
    for (c, e) in &figures {
        assert!(*e <= 2.0, "{c} {e:.2} deg RMS from the untouched log");
    }
    eprintln!("x-io log turned: {figures:.2?}");
}
