//! The heading through the joints (issue 19): simulated walks with heading
//! drift and constant per-sensor offsets, corrected, against the angles of
//! the same walk without them.

use mimu_calib::formats::angles::AngleTable;
use mimu_calib::heading::{
    CalibratedAt, HeadingCorrector, HeadingError, HeadingInput, HeadingOptions, Rating,
    correct_frames,
};
use mimu_calib::joints::TenLinkAngles;
use mimu_calib::sim::{HeadingDrift, N_SEGMENTS, PELVIS, SEGMENT_NAMES, Session, SessionConfig};
use mimu_calib::skeleton::{Rig, Skeleton};
use mimu_calib::{Calibration, CalibrationOptions, Fault, Hinge, Method, Quat, Vec3};
use proptest::prelude::*;

use crate::common;

type Frames = Vec<(f64, Vec<Quat>)>;

/// A walk of `minutes` after the N-pose and T-pose, with turns (60 deg
/// either way), near-hinge knees (4 deg of ab/adduction) and 3-DoF hips.
fn walk(seed: u64, minutes: f32) -> Session {
    Session::generate(&SessionConfig {
        seed,
        movement_s: minutes * 60.0,
        walk_turn_deg: 60.0,
        knee_adduction_deg: 4.0,
        hip_adduction_deg: 6.0,
        hip_rotation_deg: 8.0,
        ..SessionConfig::default()
    })
}

fn rig(calibration: &Calibration) -> Rig {
    let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    Skeleton::paper_ten_link()
        .bind(calibration, &pairs)
        .expect("the ten-link sensors")
}

fn frames_of(session: &Session, readings: &[Quat]) -> Frames {
    let rate = f64::from(session.config.rate_hz);
    readings
        .chunks_exact(N_SEGMENTS)
        .enumerate()
        .map(|(k, f)| (k as f64 / rate, f.to_vec()))
        .collect()
}

fn acc_of(session: &Session) -> Vec<Vec<Vec3>> {
    (0..session.n_frames())
        .map(|k| session.specific_force(k))
        .collect()
}

fn table(calibration: &Calibration, rig: &Rig, frames: &Frames) -> AngleTable {
    AngleTable::of_frames::<TenLinkAngles>(calibration, rig, frames).expect("valid frames")
}

/// The calibration of `readings` (the session's phases) by `method`.
fn calibrate(session: &Session, readings: &[Quat], method: Method) -> Calibration {
    let mut s = session.clone();
    s.readings = readings.to_vec();
    s.calibrator(CalibrationOptions::default())
        .expect("a generated session")
        .finish(method)
        .expect("calibrates")
}

/// The Static method with the pelvis sensor's true forward axis: 6-axis
/// trackers' calibration, which takes the body's heading from the
/// reference sensor alone.
fn static_method(session: &Session) -> Method {
    Method::Static {
        forward_in_reference: session.truth.seg_from_sensor[PELVIS].conjugate() * Vec3::X,
    }
}

/// Per column, the RMS difference in degrees over the rows from `from_s`
/// (differences wrapped to one turn). A shoulder's plane of elevation and
/// rotation count only where `b`'s elevation is 20 deg or more: ISB's
/// Y-X-Y sequence locks with the arm hanging, and within 20 deg of the lock
/// it turns any change of the arm into three times as much or more of
/// either (their sum stays defined; the segments' own orientations are
/// compared apart, in [`segment_rms`]).
fn rms_by_column(a: &AngleTable, b: &AngleTable, from_s: f64) -> Vec<(String, f64)> {
    rms_by_column_near_lock(a, b, from_s, 20.0)
}

/// As [`rms_by_column`], counting the shoulders' plane and rotation where
/// `b`'s elevation is `min_elevation_deg` or more (0: everywhere).
fn rms_by_column_near_lock(
    a: &AngleTable,
    b: &AngleTable,
    from_s: f64,
    min_elevation_deg: f32,
) -> Vec<(String, f64)> {
    assert_eq!(a.columns, b.columns);
    let column = |name: &str| a.columns.iter().position(|c| c == name);
    a.columns
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let elevation = if name.contains("shoulder_plane") || name.contains("shoulder_internal")
            {
                let side = &name[..name.find("_shoulder").unwrap_or(0)];
                column(&format!("{side}_shoulder_elevation_deg"))
            } else {
                None
            };
            let (mut s, mut n) = (0.0_f64, 0.0_f64);
            for ((t, x), (_, y)) in a.rows.iter().zip(&b.rows) {
                if *t >= from_s && elevation.is_none_or(|e| y[e] >= min_elevation_deg) {
                    let mut d = f64::from(x[c] - y[c]);
                    d -= 360.0 * (d / 360.0).round();
                    s += d * d;
                    n += 1.0;
                }
            }
            (name.clone(), (s / n.max(1.0)).sqrt())
        })
        .collect()
}

/// Per sensor, the RMS angle in degrees between the segment orientations
/// that `a` and `b` give (any sequence aside).
fn segment_rms(calibration: &Calibration, a: &Frames, b: &Frames) -> Vec<f64> {
    let (mut pa, mut pb) = (calibration.new_pose(), calibration.new_pose());
    let mut sum = [0.0; N_SEGMENTS];
    for ((_, x), (_, y)) in a.iter().zip(b) {
        calibration.apply(x, &mut pa).expect("valid");
        calibration.apply(y, &mut pb).expect("valid");
        for (i, (qa, qb)) in pa
            .glob_from_seg_all()
            .iter()
            .zip(pb.glob_from_seg_all())
            .enumerate()
        {
            let d = common::angle_deg(*qa, *qb);
            sum[i] += d * d;
        }
    }
    sum.iter()
        .map(|s| (s / a.len().max(1) as f64).sqrt())
        .collect()
}

/// The limits: knee and elbow flexion, 2 deg; every hip and
/// shoulder angle, 3 deg. Returns the worst of those columns.
fn within_limits(label: &str, rms: &[(String, f64)]) -> f64 {
    let mut worst: f64 = 0.0;
    for (name, v) in rms {
        let limit = if (name.contains("knee") || name.contains("elbow")) && name.contains("flexion")
        {
            2.0
        } else if name.contains("hip") || name.contains("shoulder") {
            3.0
        } else {
            continue;
        };
        assert!(
            *v <= limit,
            "{label}: {name} off by {v:.2} deg RMS (limit {limit})"
        );
        worst = worst.max(*v);
    }
    worst
}

/// The worst RMS of the limited columns, without asserting.
fn worst_limited(rms: &[(String, f64)]) -> (String, f64) {
    rms.iter()
        .filter(|(n, _)| {
            n.contains("knee") || n.contains("elbow") || n.contains("hip") || n.contains("shoulder")
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .cloned()
        .expect("columns")
}

fn live(
    calibration: &Calibration,
    rig: &Rig,
    options: HeadingOptions,
    frames: &Frames,
    acc: &[Vec<Vec3>],
) -> Frames {
    let mut c = HeadingCorrector::new(calibration, rig, options).expect("valid options");
    let mut out = vec![Quat::IDENTITY; N_SEGMENTS];
    frames
        .iter()
        .zip(acc)
        .map(|((t, f), a)| {
            c.correct(*t, f, a, &mut out).expect("valid frame");
            (*t, out.clone())
        })
        .collect()
}

/// One simulated case: the clean walk's angles, and the drifted walk
/// with its calibration.
struct Case {
    truth: AngleTable,
    calibration: Calibration,
    rig: Rig,
    frames: Frames,
    acc: Vec<Vec<Vec3>>,
}

/// Drift of up to 0.4 deg/s and a random walk of 0.05 deg/sqrt(s) on every
/// sensor; with `offset_deg`, constant per-sensor offsets up to that from
/// the start, calibrated (Static) from the drifted readings themselves, as
/// 6-axis trackers are; without, the clean walk's calibration (Robust).
fn case(seed: u64, minutes: f32, offset_deg: f32) -> Case {
    let session = walk(seed, minutes);
    let method = if offset_deg > 0.0 {
        static_method(&session)
    } else {
        Method::Robust
    };
    let clean_calibration = calibrate(&session, &session.readings, method);
    let rig = rig(&clean_calibration);
    let truth = table(
        &clean_calibration,
        &rig,
        &frames_of(&session, &session.readings),
    );
    let drifted = session.drifted(&HeadingDrift {
        seed,
        max_rate_deg_s: 0.4,
        random_walk_deg_sqrt_s: 0.05,
        max_offset_deg: offset_deg,
    });
    let calibration = if offset_deg > 0.0 {
        calibrate(&session, &drifted.readings, method)
    } else {
        clean_calibration
    };
    Case {
        truth,
        rig,
        frames: frames_of(&session, &drifted.readings),
        acc: acc_of(&session),
        calibration,
    }
}

/// Every column's RMS difference, in degrees.
type ColumnRms = Vec<(String, f64)>;

fn offline_and_raw(case: &Case) -> (ColumnRms, ColumnRms) {
    let corrected = correct_frames(
        &case.calibration,
        &case.rig,
        &HeadingOptions::default(),
        &case.frames,
        &case.acc,
    )
    .expect("valid recording");
    (
        rms_by_column(
            &table(&case.calibration, &case.rig, &corrected.frames),
            &case.truth,
            60.0,
        ),
        rms_by_column(
            &table(&case.calibration, &case.rig, &case.frames),
            &case.truth,
            60.0,
        ),
    )
}

#[test]
fn ten_minutes_of_drift_offline_knees_and_elbows_within_2_deg_hips_and_shoulders_within_3() {
    for seed in [1, 2, 3] {
        let case = case(seed, 10.0, 0.0);
        let (corrected, raw) = offline_and_raw(&case);
        let worst = within_limits(&format!("seed {seed}, corrected"), &corrected);
        let (name, uncorrected) = worst_limited(&raw);
        eprintln!(
            "seed {seed}: drift 0.4 deg/s, minutes 1-10: worst corrected {worst:.2} deg RMS, uncorrected {name} {uncorrected:.1}"
        );
        assert!(
            uncorrected > 20.0,
            "seed {seed}: the drift alone should spoil the angles ({uncorrected:.1})"
        );
    }
}

#[test]
fn offsets_up_to_180_deg_from_the_start_offline_within_the_same_limits() {
    for seed in [1, 2, 3] {
        let case = case(seed, 10.0, 180.0);
        let (corrected, raw) = offline_and_raw(&case);
        let worst = within_limits(&format!("seed {seed}, offsets, corrected"), &corrected);
        let (name, uncorrected) = worst_limited(&raw);
        eprintln!(
            "seed {seed}: offsets to 180 deg and drift: worst corrected {worst:.2} deg RMS, uncorrected {name} {uncorrected:.1}"
        );
        assert!(uncorrected > 20.0, "seed {seed}: {uncorrected:.1}");
    }
}

#[test]
fn live_corrector_within_the_same_limits_after_its_first_minute() {
    for (seed, offset) in [(1, 0.0), (2, 180.0)] {
        let case = case(seed, 4.0, offset);
        let on = live(
            &case.calibration,
            &case.rig,
            HeadingOptions::default(),
            &case.frames,
            &case.acc,
        );
        let rms = rms_by_column_near_lock(
            &table(&case.calibration, &case.rig, &on),
            &case.truth,
            60.0,
            0.0,
        );
        let worst = within_limits(&format!("live, seed {seed}"), &rms);
        eprintln!("live, seed {seed}, offsets {offset}: worst {worst:.2} deg RMS");
    }
}

/// The worst of each seed's corrected changes, printed for the notes.
#[test]
fn a_drift_free_walk_changes_no_angle_by_more_than_half_a_degree() {
    for seed in [4, 5, 6, 7] {
        let session = walk(seed, 2.0);
        let calibration = calibrate(&session, &session.readings, Method::Robust);
        let rig = rig(&calibration);
        let frames = frames_of(&session, &session.readings);
        let acc = acc_of(&session);
        let truth = table(&calibration, &rig, &frames);
        let off = correct_frames(
            &calibration,
            &rig,
            &HeadingOptions::default(),
            &frames,
            &acc,
        )
        .expect("valid");
        let rms = rms_by_column(&table(&calibration, &rig, &off.frames), &truth, 0.0);
        let segments = segment_rms(&calibration, &off.frames, &frames);
        let (shoulder, others): (Vec<_>, Vec<_>) = rms
            .iter()
            .partition(|(n, _)| n.contains("shoulder_plane") || n.contains("shoulder_internal"));
        let worst = |v: &[&(String, f64)]| v.iter().map(|x| x.1).fold(0.0, f64::max);
        eprintln!(
            "seed {seed}, drift-free, offline: worst angle {:.2}, worst shoulder plane/rotation {:.2}, worst segment {:.2} deg RMS",
            worst(&others),
            worst(&shoulder),
            segments.iter().copied().fold(0.0, f64::max)
        );
        for (name, v) in others {
            assert!(
                *v <= 0.5,
                "seed {seed}, offline: {name} changed by {v:.2} deg RMS"
            );
        }
        // near ISB's lock the sequence itself multiplies a change
        for (name, v) in shoulder {
            assert!(
                *v <= 1.0,
                "seed {seed}, offline: {name} changed by {v:.2} deg RMS"
            );
        }
        // an upper arm inherits the spine's and the shoulder's small biases
        // (0.3 and 0.1 deg in seed 5)
        for (i, v) in segments.iter().enumerate() {
            assert!(
                *v <= 0.6,
                "seed {seed}, offline: segment {i} turned by {v:.2} deg RMS"
            );
        }
        // live, once its first minute has fitted the joint centres
        let on = live(&calibration, &rig, HeadingOptions::default(), &frames, &acc);
        for (name, v) in rms_by_column(&table(&calibration, &rig, &on), &truth, 60.0) {
            assert!(
                v <= 1.0,
                "seed {seed}, live: {name} changed by {v:.2} deg RMS"
            );
        }
    }
}

/// A short drifted walk's frames and accelerations.
fn short_walk(seed: u64) -> (Calibration, Rig, Frames, Vec<Vec<Vec3>>, Session) {
    let session = walk(seed, 1.0);
    let calibration = calibrate(&session, &session.readings, Method::Robust);
    let rig = rig(&calibration);
    let drifted = session.drifted(&HeadingDrift {
        seed,
        max_rate_deg_s: 0.4,
        random_walk_deg_sqrt_s: 0.0,
        max_offset_deg: 0.0,
    });
    let frames = frames_of(&session, &drifted.readings);
    let acc = acc_of(&session);
    (calibration, rig, frames, acc, session)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3, ..ProptestConfig::default() })]

    /// Turning the reference sensor's heading (a constant and a rate)
    /// changes every other sensor's estimate by the same amount, and so no
    /// angle: the body's heading is the reference's.
    #[test]
    fn corrected_angles_do_not_depend_on_the_reference_heading(
        seed in 10u64..1000, turn_deg in -180.0f32..180.0, rate_deg_s in -0.4f32..0.4,
    ) {
        let (calibration, rig, frames, acc, session) = short_walk(seed);
        let up = session.config.up_glob;
        let turned: Frames = frames
            .iter()
            .map(|(t, f)| {
                let mut f = f.clone();
                #[allow(clippy::cast_possible_truncation)]
                let angle = (turn_deg + rate_deg_s * *t as f32).to_radians();
                f[PELVIS] = (Quat::from_axis_angle(up, angle) * f[PELVIS]).normalize();
                (*t, f)
            })
            .collect();
        let options = HeadingOptions { calibrated_at: CalibratedAt::Elsewhere, ..HeadingOptions::default() };
        let a = correct_frames(&calibration, &rig, &options, &frames, &acc).expect("valid");
        let b = correct_frames(&calibration, &rig, &options, &turned, &acc).expect("valid");
        let rms = rms_by_column(&table(&calibration, &rig, &a.frames), &table(&calibration, &rig, &b.frames), 10.0);
        for (name, v) in rms {
            prop_assert!(v <= 0.5, "{name}: {v:.2}");
        }
    }

    /// Offline the recording read backwards gives the same estimates: the
    /// smoother looks both ways in time.
    #[test]
    fn reversing_time_offline_gives_the_same_estimate(seed in 10u64..1000) {
        let (calibration, rig, frames, acc, _) = short_walk(seed);
        // from a whole number of seconds: the windows fall on the same samples
        let t_end = frames.last().expect("frames").0.ceil();
        let back: Frames = frames.iter().rev().map(|(t, f)| (t_end - t, f.clone())).collect();
        let acc_back: Vec<Vec<Vec3>> = acc.iter().rev().cloned().collect();
        let options = HeadingOptions { calibrated_at: CalibratedAt::Elsewhere, ..HeadingOptions::default() };
        let a = correct_frames(&calibration, &rig, &options, &frames, &acc).expect("valid");
        let b = correct_frames(&calibration, &rig, &options, &back, &acc_back).expect("valid");
        let n = frames.len();
        let mut worst: f32 = 0.0;
        // from the walk's start (frame 700) on: before, no joint moved
        for k in 700..n {
            for s in 0..N_SEGMENTS {
                let d = a.delta_deg[k * N_SEGMENTS + s] - b.delta_deg[(n - 1 - k) * N_SEGMENTS + s];
                worst = worst.max(d.abs());
            }
        }
        prop_assert!(worst <= 0.5, "estimates differ by {worst:.2} deg");
    }
}

#[test]
fn standing_still_says_nothing_and_the_rating_says_so() {
    let session = walk(5, 2.0);
    let calibration = calibrate(&session, &session.readings, Method::Robust);
    let rig = rig(&calibration);
    let mut c =
        HeadingCorrector::new(&calibration, &rig, HeadingOptions::default()).expect("valid");
    let mut out = vec![Quat::IDENTITY; N_SEGMENTS];
    let frames = frames_of(&session, &session.readings);
    let acc = acc_of(&session);
    // the N-pose: still, nothing known, every reading passes unchanged
    for k in session.phases.npose.clone() {
        c.correct(frames[k].0, &frames[k].1, &acc[k], &mut out)
            .expect("valid");
        assert_eq!(out, frames[k].1);
    }
    assert_eq!(c.headings()[PELVIS].rating, Rating::Reference);
    assert!(
        c.headings()[1..]
            .iter()
            .all(|h| h.rating == Rating::Unknown && h.uncertainty_deg.is_infinite())
    );
    // the walk: every joint informed
    for k in session.phases.npose.end..session.n_frames() {
        c.correct(frames[k].0, &frames[k].1, &acc[k], &mut out)
            .expect("valid");
    }
    assert!(
        c.headings()[1..]
            .iter()
            .all(|h| h.rating == Rating::Tracking),
        "{:?}",
        c.headings()
    );
    // then standing still for 10 s: the estimates hold, and say so
    let (t_end, last) = frames.last().cloned().expect("frames");
    let still_acc = session.acc_sensor(session.n_frames() - 1);
    let before: Vec<f32> = c.headings().iter().map(|h| h.delta_deg).collect();
    let uncertainty: Vec<f32> = c.headings().iter().map(|h| h.uncertainty_deg).collect();
    for k in 1..=1000 {
        c.correct(t_end + f64::from(k) * 0.01, &last, &still_acc, &mut out)
            .expect("valid");
    }
    for (s, h) in c.headings().iter().enumerate().skip(1) {
        assert_eq!(h.rating, Rating::Holding, "sensor {s}");
        assert!(
            (h.delta_deg - before[s]).abs() < 0.5,
            "sensor {s}: {} then {}",
            before[s],
            h.delta_deg
        );
        assert!(
            h.uncertainty_deg > uncertainty[s],
            "sensor {s}: the uncertainty grows"
        );
    }
}

#[test]
fn the_live_corrector_allocates_nothing_per_frame() {
    let (calibration, rig, frames, acc, _) = short_walk(6);
    let mut c =
        HeadingCorrector::new(&calibration, &rig, HeadingOptions::default()).expect("valid");
    let mut out = vec![Quat::IDENTITY; N_SEGMENTS];
    let info = allocation_counter::measure(|| {
        for ((t, f), a) in frames.iter().zip(&acc) {
            c.correct(*t, f, a, &mut out).expect("valid");
        }
    });
    assert_eq!(info.count_total, 0, "{info:?}");
    assert!(
        c.headings()
            .iter()
            .skip(1)
            .all(|h| h.rating == Rating::Tracking)
    );
}

#[test]
fn bad_input_gets_a_typed_error_and_changes_nothing() {
    let (calibration, rig, frames, acc, _) = short_walk(7);
    let mut c =
        HeadingCorrector::new(&calibration, &rig, HeadingOptions::default()).expect("valid");
    let mut out = vec![Quat::IDENTITY; N_SEGMENTS];
    let (t, f) = &frames[0];
    assert_eq!(
        c.correct(*t, &f[..9], &acc[0], &mut out),
        Err(HeadingError::WrongLength {
            what: HeadingInput::Frame,
            expected: 10,
            got: 9
        })
    );
    assert_eq!(
        c.correct(*t, f, &acc[0][..3], &mut out),
        Err(HeadingError::WrongLength {
            what: HeadingInput::Accelerations,
            expected: 10,
            got: 3
        })
    );
    assert_eq!(
        c.correct(*t, f, &acc[0], &mut out[..2]),
        Err(HeadingError::WrongLength {
            what: HeadingInput::Output,
            expected: 10,
            got: 2
        })
    );
    let mut bad = f.clone();
    bad[3] = Quat::from_xyzw(0.0, 0.0, 0.0, 2.0);
    assert!(matches!(
        c.correct(*t, &bad, &acc[0], &mut out),
        Err(HeadingError::BadSample {
            sensor: 3,
            fault: Fault::NotUnit { .. },
            ..
        })
    ));
    bad[3] = Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0);
    assert!(matches!(
        c.correct(*t, &bad, &acc[0], &mut out),
        Err(HeadingError::BadSample { sensor: 3, .. })
    ));
    let mut bad_acc = acc[0].clone();
    bad_acc[5] = Vec3::new(f32::INFINITY, 0.0, 0.0);
    assert_eq!(
        c.correct(*t, f, &bad_acc, &mut out),
        Err(HeadingError::NotFinite {
            frame: 0,
            what: HeadingInput::Accelerations
        })
    );
    assert_eq!(
        c.correct(f64::NAN, f, &acc[0], &mut out),
        Err(HeadingError::NotFinite {
            frame: 0,
            what: HeadingInput::Time
        })
    );
    // offline: no accelerometers, or not one set per frame, or a bad frame named
    let options = HeadingOptions::default();
    assert_eq!(
        correct_frames(&calibration, &rig, &options, &frames, &[]),
        Err(HeadingError::NoAccelerometers)
    );
    assert_eq!(
        correct_frames(&calibration, &rig, &options, &frames, &acc[..5]),
        Err(HeadingError::WrongLength {
            what: HeadingInput::Accelerations,
            expected: frames.len(),
            got: 5
        })
    );
    let mut broken = frames.clone();
    broken[123].1[2] = Quat::from_xyzw(0.0, 0.0, 0.0, 0.0);
    assert!(matches!(
        correct_frames(&calibration, &rig, &options, &broken, &acc),
        Err(HeadingError::BadSample {
            frame: 123,
            sensor: 2,
            ..
        })
    ));
    // options out of range, by name
    for (options, name) in [
        (
            HeadingOptions {
                window_s: 0.0,
                ..HeadingOptions::default()
            },
            "window_s",
        ),
        (
            HeadingOptions {
                smoothing_samples: f64::NAN,
                ..HeadingOptions::default()
            },
            "smoothing_samples",
        ),
        (
            HeadingOptions {
                min_excitation_m_s2: -1.0,
                ..HeadingOptions::default()
            },
            "min_excitation_m_s2",
        ),
        (
            HeadingOptions {
                centre_windows: 1,
                ..HeadingOptions::default()
            },
            "centre_windows",
        ),
        (
            HeadingOptions {
                calibrated_at: CalibratedAt::Time(f64::INFINITY),
                ..HeadingOptions::default()
            },
            "calibrated_at",
        ),
    ] {
        match HeadingCorrector::new(&calibration, &rig, options) {
            Err(HeadingError::BadOption { name: got, .. }) => assert_eq!(got, name),
            other => panic!("{name}: {other:?}"),
        }
    }
    // a rig bound to a calibration with more sensors than this one
    let few = Calibration::from_offsets(
        calibration.up_glob(),
        calibration.glob_from_body_n(),
        "pelvis",
        &[(
            "pelvis",
            mimu_calib::Role::Reference,
            Quat::IDENTITY,
            Quat::IDENTITY,
        )],
    )
    .expect("one sensor");
    assert!(matches!(
        HeadingCorrector::new(&few, &rig, HeadingOptions::default()),
        Err(HeadingError::RigMismatch { n_sensors: 1, .. })
    ));
    let e = HeadingError::NoAccelerometers;
    assert!(e.to_string().contains("needs accelerometers"), "{e}");
}

/// The OpenSense walking trial (Xsens MTw, 9-axis, 25 s), its Static
/// calibration from the first second (OpenSim's: the pelvis sensor's +z
/// forward), lower-body angles; then every sensor's heading drifting at up
/// to 0.4 deg/s (with a random walk), corrected through the joints, against
/// the trial's own angles.
#[test]
fn the_opensense_walk_with_drift_added_keeps_knee_and_hip_flexion_within_2_deg() {
    use mimu_calib::formats::open::{OpenOptions, open};
    use mimu_calib::joints::LowerBodyAngles;
    use mimu_calib::skeleton::segment_map;
    use mimu_calib::{Calibrator, Phase, Role};

    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/opensense_walk");
    let recording = open(
        &dir.join("IMUData"),
        &OpenOptions::with_mappings(dir.join("myIMUMappings.xml")),
    )
    .expect("the trial reads");
    assert!(
        !recording.acc.is_empty(),
        "the exports carry the accelerometers"
    );
    let t0 = recording.frames[0].0;
    let mut calibrator = Calibrator::new(Vec3::Z, CalibrationOptions::default());
    for name in &recording.sensors {
        let role = if name == "pelvis_imu" {
            Role::Reference
        } else {
            Role::Segment
        };
        calibrator.add_sensor(name, role).expect("distinct names");
    }
    calibrator.begin(Phase::NPose);
    for (t, f) in &recording.frames {
        if *t < t0 + 1.0 {
            calibrator.push(f).expect("valid readings");
        }
    }
    let calibration = calibrator
        .finish(Method::Static {
            forward_in_reference: Vec3::Z,
        })
        .expect("calibrates");
    let segments = segment_map(&recording.sensors, None).expect("OpenSense's names");
    let pairs: Vec<(&str, &str)> = segments
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    let worn: Vec<&str> = segments.values().map(String::as_str).collect();
    let rig = Skeleton::full_body_for_height(1.75)
        .and_then(|s| s.pruned(&worn))
        .expect("the worn segments")
        .bind(&calibration, &pairs)
        .expect("binds");
    let angles = |frames: &Frames| {
        AngleTable::of_frames::<LowerBodyAngles>(&calibration, &rig, frames).expect("valid frames")
    };
    let matched = recording
        .matched_to(&calibration)
        .expect("the same sensors");
    let truth = angles(&matched.frames);
    // the drift: per sensor a rate in +-0.4 deg/s and a random walk
    let n = matched.sensors.len();
    let rates: Vec<f32> = (0..n)
        .map(|i| 0.4 * if i % 2 == 0 { 1.0 } else { -1.0 } * (1.0 - 0.1 * i as f32))
        .collect();
    let mut walk = vec![0.0_f32; n];
    let mut state: u64 = 19;
    let mut drifted = matched.clone();
    for (t, frame) in &mut drifted.frames {
        for (i, q) in frame.iter_mut().enumerate() {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            #[allow(clippy::cast_precision_loss)]
            let u = (state >> 40) as f32 / (1u64 << 24) as f32 - 0.5;
            walk[i] += 0.05 * 0.1 * 2.0 * u * 3.0_f32.sqrt();
            #[allow(clippy::cast_possible_truncation)]
            let delta = rates[i] * (*t - t0) as f32 + walk[i];
            *q = (Quat::from_rotation_z(delta.to_radians()) * *q).normalize();
        }
    }
    let (corrected, summary) = drifted
        .heading_corrected(&calibration, &rig, &HeadingOptions::default())
        .expect("corrects");
    let headings = &summary.headings;
    let raw = rms_by_column(&angles(&drifted.frames), &truth, 5.0);
    let fixed = rms_by_column(&angles(&corrected.frames), &truth, 5.0);
    let show = |rms: &[(String, f64)]| {
        rms.iter()
            .filter(|(c, _)| c.contains("hip") || c.contains("knee"))
            .map(|(c, v)| format!("{}={v:.2}", c.trim_end_matches("_deg")))
            .collect::<Vec<_>>()
            .join(" ")
    };
    eprintln!(
        "OpenSense walk, drift 0.4 deg/s, from 5 s: uncorrected {}",
        show(&raw)
    );
    eprintln!("OpenSense walk, corrected: {}", show(&fixed));
    eprintln!(
        "headings: {:?}",
        headings
            .iter()
            .map(|h| (h.delta_deg, h.rating))
            .collect::<Vec<_>>()
    );
    // the trial itself, corrected: what the joints say of its own headings
    let (itself, own) = matched
        .heading_corrected(&calibration, &rig, &HeadingOptions::default())
        .expect("corrects");
    let own = &own.headings;
    let consistent = rms_by_column(&angles(&corrected.frames), &angles(&itself.frames), 5.0);
    eprintln!(
        "OpenSense walk, corrected with drift against corrected without: {}",
        show(&consistent)
    );
    eprintln!(
        "the trial's own headings by the joints: {:?}",
        own.iter().map(|h| h.delta_deg).collect::<Vec<_>>()
    );
    let spread = |table: &AngleTable, column: &str| {
        let c = table
            .columns
            .iter()
            .position(|x| x == column)
            .expect("column");
        let v: Vec<f64> = table
            .rows
            .iter()
            .filter(|r| r.0 >= t0 + 5.0)
            .map(|r| f64::from(r.1[c]))
            .collect();
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len() as f64).sqrt()
    };
    // a better heading makes less of the knee's flexion look like
    // ab/adduction and rotation
    for column in [
        "r_knee_abduction_deg",
        "l_knee_abduction_deg",
        "r_knee_internal_rotation_deg",
        "l_knee_internal_rotation_deg",
    ] {
        let (before, after) = (
            spread(&truth, column),
            spread(&angles(&itself.frames), column),
        );
        eprintln!("{column} spread: trial {before:.2}, trial corrected {after:.2}");
        assert!(
            after <= before,
            "{column}: {before:.2} deg before, {after:.2} corrected"
        );
    }
    // the drift added is what the corrector takes out
    for (name, v) in &consistent {
        if name.contains("knee") || name.contains("hip") {
            assert!(
                *v <= 0.5,
                "{name}: corrected with and without drift differ by {v:.2} deg RMS"
            );
        }
    }
    for (name, v) in &fixed {
        if (name.contains("knee") || name.contains("hip")) && name.contains("flexion") {
            assert!(
                *v <= 2.0,
                "{name}: {v:.2} deg RMS from the trial without drift"
            );
        }
    }
}

/// A gap in the stream, or a time that steps back, restarts the smoothing
/// without a wrong value: the estimates hold across it and go on after.
#[test]
fn a_gap_or_a_step_back_in_time_restarts_the_smoothing_and_keeps_the_estimates() {
    let (calibration, rig, frames, acc, session) = short_walk(8);
    let drifted = session.drifted(&HeadingDrift {
        seed: 8,
        max_rate_deg_s: 0.4,
        random_walk_deg_sqrt_s: 0.0,
        max_offset_deg: 0.0,
    });
    let mut c =
        HeadingCorrector::new(&calibration, &rig, HeadingOptions::default()).expect("valid");
    let mut out = vec![Quat::IDENTITY; N_SEGMENTS];
    let n = frames.len();
    for (k, ((t, f), a)) in frames.iter().zip(&acc).enumerate() {
        // frames 3000 to 3199 lost (2 s), and frame 4000 sent again late
        if (3000..3200).contains(&k) {
            continue;
        }
        c.correct(*t, f, a, &mut out).expect("valid");
        if k == 4000 {
            c.correct(frames[3990].0, &frames[3990].1, &acc[3990], &mut out)
                .expect("valid");
        }
    }
    let k = n - 1;
    for s in 1..N_SEGMENTS {
        let truth = drifted.delta_deg[k * N_SEGMENTS + s] - drifted.delta_deg[k * N_SEGMENTS];
        let h = c.headings()[s];
        assert!(
            h.delta_deg.is_finite() && (h.delta_deg - truth).abs() < 1.5,
            "sensor {s}: {} against {truth}",
            h.delta_deg
        );
        assert_eq!(h.rating, Rating::Tracking, "sensor {s}");
    }
}

/// Nothing to correct: no frames, or sensors with no joint between them,
/// pass through unchanged and say why.
#[test]
fn an_empty_recording_or_a_sensor_without_a_joint_passes_unchanged() {
    let (calibration, _, frames, acc, _) = short_walk(9);
    // only the pelvis and a forearm are bound: no joint between sensors
    let rig = Skeleton::paper_ten_link()
        .bind(
            &calibration,
            &[("pelvis", "pelvis"), ("r_forearm", "r_forearm")],
        )
        .expect("binds");
    let options = HeadingOptions::default();
    let empty = correct_frames(&calibration, &rig, &options, &[], &[]).expect("nothing to do");
    assert!(empty.frames.is_empty() && empty.delta_deg.is_empty());
    let out =
        correct_frames(&calibration, &rig, &options, &frames[..500], &acc[..500]).expect("valid");
    assert_eq!(out.frames, frames[..500].to_vec());
    assert_eq!(out.headings[PELVIS].rating, Rating::Reference);
    assert!(
        out.headings[1..]
            .iter()
            .all(|h| h.rating == Rating::NoJoint)
    );
    let mut live = HeadingCorrector::new(&calibration, &rig, options).expect("valid");
    let mut q = vec![Quat::IDENTITY; N_SEGMENTS];
    for ((t, f), a) in frames.iter().zip(&acc).take(500) {
        live.correct(*t, f, a, &mut q).expect("valid");
        assert_eq!(&q, f);
    }
}

/// The reference need not be the skeleton's root: with the thorax as the
/// reference, the pelvis's heading is found back through the lumbar joint
/// (the other way along it) and every other sensor's relative to the
/// thorax.
#[test]
fn a_reference_off_the_root_is_followed_both_ways_along_the_joints() {
    use mimu_calib::sim::THORAX;
    use mimu_calib::{Calibrator, Phase, Role};
    let session = walk(11, 1.0);
    let drift = HeadingDrift {
        seed: 11,
        max_rate_deg_s: 0.4,
        random_walk_deg_sqrt_s: 0.0,
        max_offset_deg: 0.0,
    };
    let drifted = session.drifted(&drift);
    let mut calibrator = Calibrator::new(session.config.up_glob, CalibrationOptions::default());
    for (i, name) in SEGMENT_NAMES.iter().enumerate() {
        let role = if i == THORAX {
            Role::Reference
        } else {
            Role::Segment
        };
        calibrator
            .add_sensor_with_npose(name, role, session.truth.seg_from_body_n[i])
            .expect("distinct names");
    }
    calibrator.begin(Phase::NPose);
    for k in session.phases.npose.clone() {
        calibrator.push(session.frame(k)).expect("valid");
    }
    let calibration = calibrator
        .finish(Method::Static {
            forward_in_reference: session.truth.seg_from_sensor[THORAX].conjugate() * Vec3::X,
        })
        .expect("calibrates");
    let rig = rig(&calibration);
    let frames = frames_of(&session, &drifted.readings);
    let out = correct_frames(
        &calibration,
        &rig,
        &HeadingOptions::default(),
        &frames,
        &acc_of(&session),
    )
    .expect("valid");
    let k = frames.len() - 1;
    for s in 0..N_SEGMENTS {
        let truth =
            drifted.delta_deg[k * N_SEGMENTS + s] - drifted.delta_deg[k * N_SEGMENTS + THORAX];
        let got = out.delta_deg[k * N_SEGMENTS + s];
        assert!(
            (got - truth).abs() < 1.0,
            "sensor {s}: {got} against {truth}"
        );
    }
    assert_eq!(out.headings[THORAX].rating, Rating::Reference);
}

/// A recording cut and joined every 8 s (2 s of the walk left out each
/// time): at each joint the orientations jump. The windows around the
/// jumps are left out (a turn faster than 1500 deg/s between two samples),
/// and the live estimates stay within 1.5 deg of the drift (0.22 uncut);
/// taken in, they do not (17.6).
#[test]
fn orientations_that_jump_leave_their_windows_out() {
    let session = walk(8, 2.0);
    let calibration = calibrate(&session, &session.readings, Method::Robust);
    let rig = rig(&calibration);
    let drifted = session.drifted(&HeadingDrift {
        seed: 8,
        max_rate_deg_s: 0.4,
        random_walk_deg_sqrt_s: 0.0,
        max_offset_deg: 0.0,
    });
    let frames = frames_of(&session, &drifted.readings);
    let acc = acc_of(&session);
    // the source frame of each output frame: from the walk's start, 8 s
    // kept, then 2 s left out
    let start = session.phases.movement.start;
    let source: Vec<usize> = (0..start)
        .chain((start..session.n_frames()).filter(|k| (k - start) % 1000 < 800))
        .collect();
    let whole: Vec<usize> = (0..session.n_frames()).collect();
    let worst = |options: HeadingOptions, source: &[usize]| -> f32 {
        let mut c = HeadingCorrector::new(&calibration, &rig, options).expect("valid");
        let mut out = vec![Quat::IDENTITY; N_SEGMENTS];
        let mut worst: f32 = 0.0;
        for (i, &k) in source.iter().enumerate() {
            let t = i as f64 * 0.01;
            c.correct(t, &frames[k].1, &acc[k], &mut out)
                .expect("valid");
            if t > 60.0 {
                for (s, h) in c.headings().iter().enumerate() {
                    let truth = drifted.delta_deg[k * N_SEGMENTS + s]
                        - drifted.delta_deg[k * N_SEGMENTS + PELVIS];
                    worst = worst.max((h.delta_deg - truth).abs());
                }
            }
        }
        worst
    };
    let uncut = worst(HeadingOptions::default(), &whole);
    let gated = worst(HeadingOptions::default(), &source);
    let taken_in = worst(
        HeadingOptions {
            max_angular_rate_deg_s: 1e9,
            ..HeadingOptions::default()
        },
        &source,
    );
    eprintln!(
        "cut and joined every 8 s, live from minute 1: worst {gated:.2} deg; windows kept {taken_in:.2}; uncut {uncut:.2}"
    );
    assert!(gated <= 1.5, "{gated:.2} deg");
    assert!(taken_in > 3.0 * gated, "taken in: {taken_in:.2} deg");
}

/// A frame without accelerations is corrected by the estimates so far:
/// as the frame with them would be, and it changes no estimate.
#[test]
fn a_frame_without_accelerations_is_corrected_by_the_estimates_so_far() {
    let (calibration, rig, frames, acc, _) = short_walk(9);
    let mut c =
        HeadingCorrector::new(&calibration, &rig, HeadingOptions::default()).expect("valid");
    let mut out = vec![Quat::IDENTITY; N_SEGMENTS];
    let n = frames.len();
    for k in 0..n - 1 {
        c.correct(frames[k].0, &frames[k].1, &acc[k], &mut out)
            .expect("valid");
    }
    let (t, last) = &frames[n - 1];
    let mut held = c.clone();
    let mut out_held = vec![Quat::IDENTITY; N_SEGMENTS];
    held.correct_held(*t, last, &mut out_held).expect("valid");
    c.correct(*t, last, &acc[n - 1], &mut out).expect("valid");
    // the angle between two rotations, well conditioned near zero
    let angle = |a: Quat, b: Quat| {
        2.0 * (a.inverse() * b)
            .xyz()
            .length()
            .min(1.0)
            .asin()
            .to_degrees()
    };
    for (s, (a, b)) in out.iter().zip(&out_held).enumerate() {
        assert!(angle(*a, *b) < 0.01, "sensor {s}: {a} against {b}");
        // corrected: not the reading itself where the drift is known
        if s != PELVIS {
            assert!(angle(*b, last[s]) > 1.0, "sensor {s}");
        }
    }
    assert!(
        matches!(
            held.correct_held(*t, &last[..3], &mut out_held),
            Err(HeadingError::WrongLength { .. })
        ),
        "a short frame is refused"
    );
}

/// Issue 31, item 1: after a functional calibration on 3 s of motion (as
/// the live session makes it) of 6-axis sensors, each in a heading of its
/// own to 180 deg and drifting, the live corrector says `settling` until
/// every joint on a sensor's way has settled its share, then `tracking`;
/// and its uncertainty does not understate: no sensor's error, every 2 s
/// over 70 s, exceeds 2.5 times the uncertainty it claims (a 99 % bound;
/// the Kalman variance alone claimed 0.7 deg against 4.5 deg errors, and
/// 2 deg against 33 in the first seconds).
#[test]
fn after_a_functional_calibration_the_live_estimates_settle_and_never_claim_more_than_they_know() {
    for seed in [0u64, 4] {
        let s = Session::generate(&SessionConfig {
            seed,
            noise_deg: 0.3,
            movement_s: 75.0,
            walk_turn_deg: 30.0,
            hip_adduction_deg: 4.0,
            hip_rotation_deg: 5.0,
            knee_laxity_deg: 2.0,
            ..SessionConfig::default()
        });
        let drift = s.drifted(&HeadingDrift {
            seed: seed ^ 0x51,
            max_rate_deg_s: 0.4,
            random_walk_deg_sqrt_s: 0.05,
            max_offset_deg: 180.0,
        });
        let mut d = s.clone();
        d.readings.clone_from(&drift.readings);
        let mut cal = d
            .calibrator(CalibrationOptions::default())
            .expect("ten sensors");
        for (p, c, h) in [
            ("r_thigh", "r_shank", Hinge::Knee),
            ("l_thigh", "l_shank", Hinge::Knee),
            ("r_upper_arm", "r_forearm", Hinge::Elbow),
            ("l_upper_arm", "l_forearm", Hinge::Elbow),
        ] {
            cal.add_hinge(p, c, h).expect("ten-link names");
        }
        let (m0, m1) = (s.phases.movement.start, s.phases.movement.start + 300);
        for f in d.frames(m0..m1) {
            cal.push_motion(f).expect("valid");
        }
        let calibration = cal.finish(Method::Functional).expect("calibrates");
        let rig = rig(&calibration);
        let options = HeadingOptions {
            calibrated_at: CalibratedAt::Start,
            ..HeadingOptions::default()
        };
        let mut c = HeadingCorrector::new(&calibration, &rig, options).expect("valid");
        let mut out = vec![Quat::IDENTITY; N_SEGMENTS];
        let (mut settling, mut worst) = (0usize, 0.0f32);
        for k in m1..s.n_frames() {
            c.correct(k as f64 / 100.0, d.frame(k), &s.specific_force(k), &mut out)
                .expect("valid");
            if (k - m1) % 200 != 199 {
                continue;
            }
            let after_s = (k - m1) as f64 / 100.0;
            for (i, h) in c.headings().iter().enumerate().skip(1) {
                let truth = drift.delta_deg[k * N_SEGMENTS + i] - drift.delta_deg[k * N_SEGMENTS];
                let e = h.delta_deg - truth;
                let e = (e - 360.0 * (e / 360.0).round()).abs();
                if h.rating == Rating::Settling {
                    settling += 1;
                    assert!(after_s < 45.0, "seed {seed}: still settling at {after_s} s");
                } else if after_s > 45.0 {
                    assert_eq!(h.rating, Rating::Tracking, "seed {seed}, sensor {i}");
                }
                if h.uncertainty_deg.is_finite() {
                    let ratio = e / h.uncertainty_deg;
                    worst = worst.max(ratio);
                    assert!(
                        ratio <= 2.5,
                        "seed {seed}, sensor {i} at {after_s} s: {e:.1} deg off, claiming {:.1} ({:?})",
                        h.uncertainty_deg,
                        h.rating
                    );
                }
            }
        }
        assert!(settling > 0, "seed {seed}: never said settling");
        eprintln!("seed {seed}: worst error {worst:.2} times the uncertainty");
    }
}
