//! CSV recordings: a session written and read back calibrates the same;
//! the real recording in tests/data reads; every malformed line is named.

use crate::common;

use mimu_calib::ApplyError;
use mimu_calib::formats::FileError;
use mimu_calib::formats::recording::{PhaseMark, Recording};
use mimu_calib::sim::{SEGMENT_NAMES, Session, SessionConfig};
use mimu_calib::{CalibError, SetupError};
use mimu_calib::{CalibrationOptions, Calibrator, Error, Method, Phase, Quat};
use proptest::prelude::*;

fn recording_of(s: &Session) -> Recording {
    let rate = f64::from(s.config.rate_hz);
    let t = |k: usize| k as f64 / rate;
    let mark = |phase, r: &std::ops::Range<usize>| PhaseMark {
        phase,
        start_s: t(r.start),
        end_s: t(r.end),
    };
    Recording {
        sensors: SEGMENT_NAMES.iter().map(|n| (*n).to_string()).collect(),
        frames: (0..s.n_frames())
            .map(|k| (t(k), s.frame(k).to_vec()))
            .collect(),
        phases: vec![
            mark(Some(Phase::NPose), &s.phases.npose),
            mark(Some(Phase::Raise), &s.phases.raise),
            mark(Some(Phase::TPose), &s.phases.tpose),
            mark(None, &s.phases.movement),
        ],
        ..Recording::default()
    }
}

#[test]
fn a_written_session_reads_back_and_calibrates_the_same() {
    let s = Session::generate(&SessionConfig {
        noise_deg: 0.4,
        movement_s: 1.0,
        ..SessionConfig::default()
    });
    let rec = recording_of(&s);
    let (mut samples, mut phases) = (Vec::new(), Vec::new());
    rec.write_samples(&mut samples).expect("in memory");
    rec.write_phases(&mut phases).expect("in memory");
    let mut back = Recording::read_samples(samples.as_slice()).expect("valid");
    back.read_phases(phases.as_slice()).expect("valid");
    assert_eq!(back, rec); // f32 and f64 print and parse back exactly

    let direct = s
        .calibrator(CalibrationOptions::default())
        .expect("valid")
        .finish(Method::Robust)
        .expect("ok");
    let mut cal = Calibrator::new(s.config.up_glob, CalibrationOptions::default());
    for (i, name) in back.sensors.iter().enumerate() {
        cal.add_sensor(name, Session::role(i)).expect("distinct");
    }
    back.replay_into(&mut cal).expect("valid frames");
    let replayed = cal.finish(Method::Robust).expect("ok");
    assert_eq!(replayed.glob_from_body_n(), direct.glob_from_body_n());
    assert_eq!(replayed.sensors(), direct.sensors());
}

#[test]
fn the_real_opensense_recording_reads() {
    let r =
        Recording::read_samples(include_str!("../data/opensense/orientations_0_2s.csv").as_bytes())
            .expect("the shared layout");
    assert_eq!(r.sensors.len(), 8);
    assert_eq!(r.sensors[4], "pelvis_imu");
    assert_eq!(r.frames.len(), 200);
    assert!((r.frames[199].0 - 1.99).abs() < 1e-9);
    assert!(
        r.frames
            .iter()
            .all(|(_, f)| f.iter().all(|q| (q.length() - 1.0).abs() < 1e-5))
    );
}

fn line_of(e: Result<Recording, FileError>) -> (usize, String) {
    match e {
        Err(FileError::BadCsvLine { line, reason }) => (line, reason),
        other => unreachable!("expected a bad line: {other:?}"),
    }
}

#[test]
fn every_malformed_line_is_named() {
    let h = "t_s,sensor,w,x,y,z\n";
    let cases: [(String, usize, &str); 9] = [
        ("t,sensor,w,x,y,z\n0,a,1,0,0,0\n".into(), 1, "header"),
        (format!("{h}0,a,1,0,0\n"), 2, "5 fields"),
        (
            format!("{h}0,a,1,0,0,0\n0,b,1,0,zero,0\n"),
            3,
            "not a number",
        ),
        (format!("{h}0,a,1,0,0,NaN\n"), 2, "not finite"),
        (
            format!("{h}0.1,a,1,0,0,0\n0.05,a,1,0,0,0\n"),
            3,
            "goes back",
        ),
        (format!("{h}0,a,1,0,0,0\n0,a,1,0,0,0\n"), 3, "twice"),
        (
            format!("{h}0,a,1,0,0,0\n0,b,1,0,0,0\n0.1,a,1,0,0,0\n0.1,c,1,0,0,0\n"),
            5,
            "unknown sensor",
        ),
        (
            format!("{h}0,a,1,0,0,0\n0,b,1,0,0,0\n0.1,a,1,0,0,0\n0.2,a,1,0,0,0\n"),
            4,
            "lacks sensor",
        ),
        (
            format!("{h}0,a,1,0,0,0\n0,b,1,0,0,0\n0.1,b,1,0,0,0\n"),
            4,
            "lacks sensor",
        ),
    ];
    for (text, line, what) in cases {
        let (got, reason) = line_of(Recording::read_samples(text.as_bytes()));
        assert_eq!(got, line, "{what}: {reason}");
        assert!(reason.contains(what), "{what}: {reason}");
    }
    let mut r = Recording::default();
    for (text, line) in [
        ("t_start_s,t_end_s,phase\n0,1,npose\n1,2,sideways\n", 3),
        ("t_start_s,t_end_s,phase\n2,1,npose\n", 2),
        ("t_start_s,t_end_s,phase\n0,x,npose\n", 2),
        ("t_start_s,t_end_s\n", 1),
    ] {
        assert!(
            matches!(r.read_phases(text.as_bytes()), Err(FileError::BadCsvLine { line: l, .. }) if l == line),
            "{text}"
        );
    }
}

proptest! {
    /// Any bytes, or a valid file with one byte changed: read or refused,
    /// never a panic.
    #[test]
    fn no_file_makes_the_reader_panic(
        junk in proptest::collection::vec(any::<u8>(), 0..200),
        at in any::<proptest::sample::Index>(),
        byte in any::<u8>(),
    ) {
        let _ = Recording::read_samples(junk.as_slice());
        let mut valid = b"t_s,sensor,w,x,y,z\n0,a,1,0,0,0\n0,b,0,1,0,0\n0.01,a,1,0,0,0\n0.01,b,0,1,0,0\n".to_vec();
        let i = at.index(valid.len());
        valid[i] = byte;
        let _ = Recording::read_samples(valid.as_slice());
        let mut r = Recording::default();
        let _ = r.read_phases(junk.as_slice());
    }
}

/// Every cut of a written file (a crash while writing): read back, every
/// value is exactly as written (never a shortened number), frames are a
/// prefix of the written ones but for the last, and a cut inside a line
/// is named as the torn line. The probe: 71 of 5000 cuts altered the last
/// value, 21 dropped whole frames silently.
#[test]
fn every_cut_of_a_written_file_reads_a_prefix_with_no_value_altered() {
    let rec = Recording {
        sensors: vec!["a".into(), "b".into()],
        frames: (0..6)
            .map(|k| {
                let t = f64::from(k) * 0.01;
                (
                    t,
                    vec![
                        Quat::from_rotation_z(0.1 + t as f32),
                        Quat::from_rotation_x(0.7),
                    ],
                )
            })
            .collect(),
        ..Recording::default()
    };
    let mut bytes = Vec::new();
    rec.write_samples(&mut bytes).expect("in memory");
    let mut torn = 0;
    for cut in 0..=bytes.len() {
        let Ok(back) = Recording::read_samples(&bytes[..cut]) else {
            continue; // refused (a frame left incomplete, a header cut): named, not misread
        };
        assert!(back.frames.len() <= rec.frames.len());
        if back.sensors != rec.sensors {
            // cut at a line's end inside the first frame, which defines the
            // sensors: a shorter file, indistinguishable from a whole one
            assert!(
                rec.sensors.starts_with(&back.sensors) && back.frames.len() <= 1,
                "cut at {cut}"
            );
            continue;
        }
        for (got, want) in back.frames.iter().zip(&rec.frames) {
            assert_eq!(got, want, "cut at {cut}");
        }
        if cut > 19 && cut < bytes.len() && bytes[cut - 1] != b'\n' {
            assert!(back.torn_line.is_some(), "cut at {cut}");
            torn += 1;
        }
    }
    assert!(torn > 100);
}

#[test]
fn error_lines_are_file_lines_counting_blank_lines_and_quoted_newlines() {
    let text = "t_s,sensor,w,x,y,z\n0,a,1,0,0,0\n\n0,\"b\nc\",1,0,0,0\n\n0.01,a,1,0,0,x\n";
    let (line, reason) = line_of(Recording::read_samples(text.as_bytes()));
    assert_eq!(line, 7, "{reason}");
}

#[test]
fn write_samples_refuses_what_the_reader_refuses() {
    let good = || Recording {
        sensors: vec!["a".into(), "b".into()],
        frames: vec![
            (0.0, vec![Quat::IDENTITY; 2]),
            (0.01, vec![Quat::IDENTITY; 2]),
        ],
        ..Recording::default()
    };
    let mut short = good();
    short.frames[1].1.pop();
    let mut nan = good();
    nan.frames[0].1[1] = Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0);
    let mut repeated = good();
    repeated.sensors[1] = "a".into();
    let mut back_in_time = good();
    back_in_time.frames[1].0 = 0.0;
    for (what, r) in [
        ("short", short),
        ("nan", nan),
        ("repeated", repeated),
        ("back", back_in_time),
    ] {
        let mut out = Vec::new();
        assert!(
            matches!(r.write_samples(&mut out), Err(FileError::BadCsvLine { .. })),
            "{what}"
        );
        assert!(out.is_empty(), "{what}: nothing written");
    }
    let mut out = Vec::new();
    good().write_samples(&mut out).expect("valid");
    assert_eq!(
        Recording::read_samples(out.as_slice()).expect("reads"),
        good()
    );
}

#[test]
fn forty_thousand_sensor_names_read_in_linear_time() {
    // the probe: a first frame with 40 k names took 2 s (quadratic)
    let n = 40_000;
    let mut text = String::from("t_s,sensor,w,x,y,z\n");
    for k in 0..2 {
        for i in 0..n {
            text.push_str(&format!("{k},s{i},1,0,0,0\n"));
        }
    }
    let r = Recording::read_samples(text.as_bytes()).expect("valid");
    assert_eq!((r.sensors.len(), r.frames.len()), (n, 2));
}

#[test]
fn a_streamed_recording_reads_back_with_its_phases() {
    use mimu_calib::formats::recording::Recorder;
    let dir = std::env::temp_dir().join(format!("mimu-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("session.csv");
    let mut rec = Recorder::create(&path, &["a", "b"]).expect("files");
    let q = Quat::from_rotation_y(0.3);
    for k in 0..100 {
        rec.frame(f64::from(k) * 0.01, &[q, q], &[true, true])
            .expect("valid");
    }
    assert!(
        rec.frame(0.5, &[q, q], &[true, true]).is_err(),
        "time going back"
    );
    assert!(rec.frame(2.0, &[q], &[true]).is_err(), "a short frame");
    rec.mark(PhaseMark {
        phase: Some(Phase::NPose),
        start_s: 0.0,
        end_s: 1.0,
    })
    .expect("mark");
    rec.finish().expect("closed");
    let file = |p: &std::path::Path| std::fs::File::open(p).expect("written");
    let mut back = Recording::read_samples(file(&path)).expect("valid");
    back.read_phases(file(&Recorder::phases_path(&path)))
        .expect("valid");
    assert_eq!(
        (back.frames.len(), back.phases.len(), back.torn_line),
        (100, 1, None)
    );
    assert!(back.frames.iter().all(|(_, f)| f == &[q, q]));
    std::fs::remove_dir_all(&dir).expect("cleaned");
}

/// The real x-IMU3 log, each sensor on its own timestamps: resampled onto
/// one 50 Hz clock with the live path's slerp, every value lies on the arc
/// between its sensor's two raw neighbours (angle(q0, q) + angle(q, q1) =
/// angle(q0, q1)), and no frame is dropped.
#[test]
fn separate_sensor_clocks_resample_onto_one_clock_between_raw_neighbours() {
    use mimu_calib::formats::recording::SampleReader;
    use mimu_calib::resample::ResampleOptions;
    let text = std::fs::read("tests/data/ximu3/orientations_0_3s.csv").expect("test data");
    // the strict reader refuses it, naming the line
    assert!(matches!(
        Recording::read_samples(text.as_slice()),
        Err(FileError::BadCsvLine { line: 3, .. })
    ));
    let r = Recording::read_samples_resampled(text.as_slice(), 50.0, ResampleOptions::default())
        .expect("reads");
    assert_eq!(r.sensors.len(), 7);
    assert_eq!(r.dropped_frames, 0);
    assert!(r.frames.len() >= 145, "{} frames", r.frames.len());
    let mut raw: Vec<Vec<(f64, Quat)>> = vec![Vec::new(); 7];
    for row in SampleReader::new(text.as_slice()).expect("header") {
        let row = row.expect("valid row");
        let i = r
            .sensors
            .iter()
            .position(|s| *s == row.sensor)
            .expect("known");
        raw[i].push((
            row.t_s,
            row.glob_from_sensor.expect("an orientation").normalize(),
        ));
    }
    let deg = common::angle_deg; // in f64: f32's acos is too coarse for small angles
    for (t, frame) in &r.frames {
        for (i, q) in frame.iter().enumerate() {
            let k = raw[i].partition_point(|(rt, _)| rt <= t);
            let (q0, q1) = (
                raw[i][k - 1].1,
                raw[i].get(k).map_or(raw[i][k - 1].1, |s| s.1),
            );
            let excess = deg(q0, *q) + deg(*q, q1) - deg(q0, q1);
            assert!(
                excess.abs() < 0.01,
                "{} at {t}: {excess} degrees off the arc",
                r.sensors[i]
            );
        }
    }
}

/// Sensors are matched by name: a recording in another order replays to the
/// same calibration, and one with a sensor missing or extra is refused with
/// both lists.
#[test]
fn a_recording_replays_by_sensor_name_whatever_its_order() {
    let s = Session::generate(&SessionConfig::default());
    let rec = recording_of(&s);
    let calibrator = || {
        let mut cal = Calibrator::new(s.config.up_glob, CalibrationOptions::default());
        for (i, name) in SEGMENT_NAMES.iter().enumerate() {
            cal.add_sensor(name, Session::role(i)).expect("distinct");
        }
        cal
    };
    let mut straight = calibrator();
    rec.replay_into(&mut straight).expect("replays");
    // the same recording with its sensors in reverse order
    let mut reversed = rec.clone();
    reversed.sensors.reverse();
    for (_, f) in &mut reversed.frames {
        f.reverse();
    }
    let mut by_name = calibrator();
    reversed.replay_into(&mut by_name).expect("replays");
    assert_eq!(
        straight.finish(Method::Robust).expect("calibrates"),
        by_name.finish(Method::Robust).expect("calibrates")
    );
    let mut short = rec.clone();
    short.sensors[3] = "r_hand".into();
    let e = short
        .replay_into(&mut calibrator())
        .expect_err("a sensor missing");
    assert!(matches!(&e, Error::File(FileError::SensorsMismatch { .. })));
    let text = e.to_string();
    assert!(
        text.contains("missing [r_forearm]") && text.contains("extra [r_hand]"),
        "{text}"
    );
}

/// x-IMU3's own folder layout reads to the same recording as the CSV the
/// data set converted from it.
#[test]
fn the_ximu3_folder_layout_reads_as_its_converted_csv() {
    use mimu_calib::formats::ximu3::read_ximu3_dir;
    use mimu_calib::resample::ResampleOptions;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ximu3");
    let folders = read_ximu3_dir(
        &dir.join("logged_lower_body"),
        50.0,
        ResampleOptions::default(),
    )
    .expect("reads");
    let text = std::fs::read(dir.join("orientations_0_3s.csv")).expect("test data");
    let csv = Recording::read_samples_resampled(text.as_slice(), 50.0, ResampleOptions::default())
        .expect("reads");
    let order = folders
        .order_of(&csv.sensors.iter().map(String::as_str).collect::<Vec<_>>())
        .expect("the same devices");
    assert_eq!(folders.frames.len(), csv.frames.len());
    let mut worst = 0.0f64;
    for ((ta, fa), (tb, fb)) in folders.frames.iter().zip(&csv.frames) {
        assert!((ta - tb).abs() < 1e-9, "{ta} vs {tb}");
        for (i, q) in fb.iter().enumerate() {
            worst = worst.max(common::angle_deg(fa[order[i]], *q));
        }
    }
    assert!(worst < 1e-3, "{worst} degrees");
}

/// Accelerations of a session still in gravity: specific force along the
/// world's up, seen in each sensor's frame (`sensor_from_glob * up`).
fn with_gravity(rec: &Recording, up_glob: mimu_calib::Vec3) -> Recording {
    let mut rec = rec.clone();
    rec.acc = rec
        .frames
        .iter()
        .map(|(_, f)| f.iter().map(|q| q.inverse() * (9.81 * up_glob)).collect())
        .collect();
    rec
}

/// The accelerometer columns (`ax,ay,az`) write and read back exactly, and
/// a replay checks the world's up against them: the true up passes (report
/// within 1 degree), a wrong one is refused naming a sensor.
#[test]
fn accelerometer_columns_read_back_and_check_the_worlds_up() {
    use mimu_calib::Vec3;
    let s = Session::generate(&SessionConfig {
        noise_deg: 0.2,
        ..SessionConfig::default()
    });
    let rec = with_gravity(&recording_of(&s), s.config.up_glob);
    let mut text = Vec::new();
    rec.write_samples(&mut text).expect("in memory");
    let text = String::from_utf8(text).expect("text");
    assert!(text.starts_with("t_s,sensor,w,x,y,z,ax,ay,az\n"));
    let mut back = Recording::read_samples(text.as_bytes()).expect("valid");
    back.phases = rec.phases.clone();
    assert_eq!(back, rec);
    let calibrate = |up: Vec3| {
        let mut cal = Calibrator::new(up, CalibrationOptions::default());
        for (i, name) in SEGMENT_NAMES.iter().enumerate() {
            cal.add_sensor(name, Session::role(i)).expect("distinct");
        }
        back.replay_into(&mut cal)?;
        Ok::<_, Error>(cal.finish(Method::Robust)?)
    };
    let good = calibrate(s.config.up_glob).expect("the true up");
    let worst = good.report().up_checked_deg.expect("checked");
    assert!(worst < 1.0, "{worst} degrees");
    assert!(matches!(
        calibrate(Vec3::X),
        Err(Error::Calib(CalibError::Setup(
            SetupError::UpMismatch { .. }
        )))
    ));
    // a file with the columns may have a sample without its reading (six
    // fields: a SlimeVR tracker's first rotations, issue 31); frames on
    // one clock then have no accelerations, and a note says why; a row of
    // seven or eight fields is refused, named
    let ragged = "t_s,sensor,w,x,y,z,ax,ay,az\n0,a,1,0,0,0,0,0,9.8\n0.01,a,1,0,0,0\n";
    let r = Recording::read_samples(ragged.as_bytes()).expect("six fields are a sample");
    assert!(r.acc.is_empty() && r.frames.len() == 2, "{r:?}");
    assert!(
        r.notes.iter().any(|n| n.contains("accelerometer reading")),
        "{:?}",
        r.notes
    );
    let torn = "t_s,sensor,w,x,y,z,ax,ay,az\n0,a,1,0,0,0,0,0,9.8\n0.01,a,1,0,0,0,0\n";
    assert!(matches!(
        Recording::read_samples(torn.as_bytes()),
        Err(FileError::BadCsvLine { line: 3, .. })
    ));
    // and the writer refuses readings that are not one finite vector per sensor
    let mut bad = rec.clone();
    bad.acc[5][2] = Vec3::NAN;
    assert!(matches!(
        bad.write_samples(Vec::new()),
        Err(FileError::BadCsvLine { .. })
    ));
    bad.acc.pop();
    assert!(bad.write_samples(Vec::new()).is_err());
}

/// With a clock per sensor, accelerations are interpolated linearly onto
/// the frames' clock: readings linear in time come out exactly linear at
/// every frame's time.
#[test]
fn resampled_accelerations_of_a_linear_signal_are_that_signal() {
    use mimu_calib::Vec3;
    use mimu_calib::resample::ResampleOptions;
    let signal = |i: usize, t: f64| Vec3::new(t as f32, 1.0 + i as f32, 2.0 - 3.0 * t as f32);
    let mut file = String::from("t_s,sensor,w,x,y,z,ax,ay,az\n");
    for k in 0..100 {
        for (i, offset) in [0.0, 0.0037].iter().enumerate() {
            let t = f64::from(k) * 0.01 + offset;
            let a = signal(i, t);
            file += &format!("{t},s{i},1,0,0,0,{},{},{}\n", a.x, a.y, a.z);
        }
    }
    let r = Recording::read_samples_resampled(file.as_bytes(), 50.0, ResampleOptions::default())
        .expect("reads");
    assert_eq!(r.acc.len(), r.frames.len());
    assert!(r.frames.len() > 40);
    for ((t, _), acc) in r.frames.iter().zip(&r.acc) {
        for (i, a) in acc.iter().enumerate() {
            let want = signal(i, *t);
            assert!((*a - want).length() < 1e-4, "s{i} at {t}: {a} vs {want}");
        }
    }
}

/// A calibration applied to a recording matches sensors by name: the
/// same angles whatever the recording's order; a sensor missing or extra is
/// refused with both lists; a bad sample is named by name and index, and
/// by its frame in the recording.
#[test]
fn a_calibration_applies_to_a_recording_by_sensor_name() {
    use mimu_calib::formats::angles::AngleTable;
    use mimu_calib::joints::TenLinkAngles;
    use mimu_calib::skeleton::Skeleton;
    let s = Session::generate(&SessionConfig::default());
    let rec = recording_of(&s);
    let cal = s
        .calibrator(CalibrationOptions::default())
        .expect("valid")
        .finish(Method::Robust)
        .expect("calibrates");
    let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    let rig = Skeleton::paper_ten_link()
        .bind(&cal, &pairs)
        .expect("binds");
    let straight = AngleTable::of_recording::<TenLinkAngles>(&cal, &rig, &rec).expect("applies");
    let mut reversed = rec.clone();
    reversed.sensors.reverse();
    for (_, f) in &mut reversed.frames {
        f.reverse();
    }
    assert_eq!(
        AngleTable::of_recording::<TenLinkAngles>(&cal, &rig, &reversed).expect("applies"),
        straight
    );
    let mut other = rec.clone();
    other.sensors[3] = "r_hand".into();
    let e = AngleTable::of_recording::<TenLinkAngles>(&cal, &rig, &other).expect_err("mismatch");
    let text = e.to_string();
    assert!(
        text.contains("missing [r_forearm]") && text.contains("extra [r_hand]"),
        "{text}"
    );
    let mut broken = reversed.clone();
    broken.frames[7].1[0] = Quat::from_xyzw(0.0, 0.0, 0.0, 3.0); // l_forearm, reversed
    let e = AngleTable::of_recording::<TenLinkAngles>(&cal, &rig, &broken).expect_err("bad");
    let last = SEGMENT_NAMES.len() - 1;
    assert_eq!(
        e,
        Error::Apply(ApplyError::BadSample {
            frame: 7,
            sensor: last,
            name: Some(SEGMENT_NAMES[last].to_string()),
            fault: mimu_calib::Fault::NotUnit { norm: 3.0 }
        })
    );
    assert!(
        e.to_string()
            .contains(&format!("(\"{}\")", SEGMENT_NAMES[last])),
        "{e}"
    );
}

/// x-IMU3's folders bring their accelerometers (`Inertial.csv`) onto the
/// same clock, and the standing start confirms that up is z in x-io's
/// north-west-up world, while y is refused.
#[test]
fn the_ximu3_folders_bring_their_accelerometers_and_confirm_z_up() {
    use mimu_calib::formats::ximu3::read_ximu3_dir;
    use mimu_calib::resample::ResampleOptions;
    use mimu_calib::{Role, Vec3};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ximu3");
    let r = read_ximu3_dir(
        &dir.join("logged_lower_body"),
        50.0,
        ResampleOptions::default(),
    )
    .expect("reads");
    assert_eq!(r.acc.len(), r.frames.len());
    // still: about 1 g, in m/s^2
    let g = r.acc[0][0].length();
    assert!((g - 9.81).abs() < 0.5, "{g} m/s^2");
    let calibrate = |up: Vec3| {
        let mut cal = Calibrator::new(up, CalibrationOptions::default());
        for name in &r.sensors {
            let role = if name == "pelvis" {
                Role::Reference
            } else {
                Role::Segment
            };
            cal.add_sensor(name, role).expect("distinct");
        }
        let mut standing = r.clone();
        standing.phases = vec![PhaseMark {
            phase: Some(Phase::NPose),
            start_s: 0.0,
            end_s: 1.2,
        }];
        standing.replay_into(&mut cal)?;
        Ok::<_, Error>(cal.finish(Method::Static {
            forward_in_reference: -Vec3::Z,
        })?)
    };
    let good = calibrate(Vec3::Z).expect("z up");
    let worst = good.report().up_checked_deg.expect("checked");
    eprintln!("x-IMU3 standing start: worst sensor {worst} degrees from z up");
    assert!(worst < 5.0, "{worst}");
    assert!(matches!(
        calibrate(Vec3::Y),
        Err(Error::Calib(CalibError::Setup(
            SetupError::UpMismatch { .. }
        )))
    ));
}
