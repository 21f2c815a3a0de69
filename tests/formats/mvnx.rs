//! Xsens MVN's MVNX export (issue 21, item 2): a file written by the tests
//! from a simulated session with MVN's names round-trips through the
//! reader; every malformed file is refused naming its line; `open` reads
//! it by its extension. (The one real MVNX file the project has is GPL:
//! it is read by hand, never copied here; see the closing notes.)

use crate::common::mvnx_of_session;
use mimu_calib::formats::FileError;
use mimu_calib::formats::mvnx::{GRAVITY_M_S2, Mvnx, read_mvnx, write_mvnx};
use mimu_calib::formats::open::{OpenOptions, open};
use mimu_calib::sim::{Session, SessionConfig};
use mimu_calib::skeleton::known_segment;
use mimu_calib::{Quat, Vec3};

/// A simulated session in MVN's z-up world, exported as MVN would.
fn simulated_mvnx(seconds: f32) -> (Session, Mvnx) {
    let session = Session::generate(&SessionConfig {
        up_glob: Vec3::Z,
        movement_s: seconds,
        rate_hz: 60.0,
        ..SessionConfig::default()
    });
    let m = mvnx_of_session(&session);
    (session, m)
}

fn quats_close(a: &[Quat], b: &[Quat], tol: f32) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.abs_diff_eq(*y, tol) || x.abs_diff_eq(-*y, tol))
}

#[test]
fn an_mvnx_written_by_the_tests_round_trips_through_the_reader() {
    let (_, m) = simulated_mvnx(3.0);
    let mut xml = String::new();
    write_mvnx(&mut xml, &m).expect("writes");
    let back = read_mvnx(&xml).expect("reads");
    assert_eq!(back.subject, m.subject);
    assert_eq!(back.configuration, m.configuration);
    assert!((back.frame_rate_hz - 60.0).abs() < 1e-12);
    assert_eq!(back.segments, m.segments);
    assert_eq!(back.sensors.sensors, m.sensors.sensors);
    assert_eq!(back.poses.len(), 2);
    for (p, q) in back.poses.iter().zip(&m.poses) {
        assert_eq!(p.kind, q.kind);
        assert!(quats_close(&p.glob_from_seg, &q.glob_from_seg, 2e-6));
    }
    assert_eq!(back.sensors.frames.len(), m.sensors.frames.len());
    for (a, b) in back.sensors.frames.iter().zip(&m.sensors.frames) {
        assert!((a.0 - b.0).abs() < 1e-9, "{} vs {}", a.0, b.0);
        assert!(quats_close(&a.1, &b.1, 2e-6));
    }
    for (a, b) in back
        .segment_orientations
        .frames
        .iter()
        .zip(&m.segment_orientations.frames)
    {
        assert!(quats_close(&a.1, &b.1, 2e-6));
    }
    // free acceleration written, specific force read back
    assert_eq!(back.sensors.acc.len(), m.sensors.acc.len());
    let worst = back
        .sensors
        .acc
        .iter()
        .flatten()
        .zip(m.sensors.acc.iter().flatten())
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-4, "{worst} m/s2");
}

#[test]
fn a_still_sensor_reads_gravity_up_from_mvns_free_acceleration() {
    // MVN's free acceleration of a still sensor is zero: its specific
    // force is gravity's reaction, up in the world
    let q = Quat::from_rotation_x(0.7);
    let xml = format!(
        r#"<mvnx version="4"><subject label="s" frameRate="60">
  <segments><segment label="Pelvis" id="1"/></segments>
  <sensors><sensor label="Pelvis"/></sensors><frames>
  <frame time="0" index="0" type="normal"><sensorOrientation>{} {} {} {}</sensorOrientation>
  <sensorFreeAcceleration>0 0 0</sensorFreeAcceleration></frame></frames></subject></mvnx>"#,
        q.w, q.x, q.y, q.z
    );
    let m = read_mvnx(&xml).expect("reads");
    let up = m.sensors.frames[0].1[0] * m.sensors.acc[0][0];
    assert!((up - Vec3::Z * GRAVITY_M_S2).length() < 1e-4, "{up}");
}

#[test]
fn mvns_names_are_known_segments() {
    for (mvn, ours) in [
        ("Pelvis", "pelvis"),
        ("T8", "thorax"),
        ("Head", "head"),
        ("RightShoulder", "r_clavicle"),
        ("LeftShoulder", "l_clavicle"),
        ("RightUpperArm", "r_upper_arm"),
        ("LeftForeArm", "l_forearm"),
        ("RightHand", "r_hand"),
        ("LeftHand", "l_hand"),
        ("RightUpperLeg", "r_thigh"),
        ("LeftLowerLeg", "l_shank"),
        ("RightFoot", "r_foot"),
    ] {
        assert_eq!(known_segment(mvn), Some(ours), "{mvn}");
    }
    // segments that carry no sensor in an MVN suit have no segment here
    for none in ["L5", "L3", "T12", "Neck", "RightToe"] {
        assert_eq!(known_segment(none), None, "{none}");
    }
}

#[test]
fn open_reads_an_mvnx_by_its_extension() {
    let (_, m) = simulated_mvnx(1.0);
    let mut xml = String::new();
    write_mvnx(&mut xml, &m).expect("writes");
    let dir = std::env::temp_dir().join(format!("mimu_mvnx_open_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let path = dir.join("walk.mvnx");
    std::fs::write(&path, &xml).expect("written");
    let r = open(&path, &OpenOptions::default()).expect("opens");
    assert_eq!(r.sensors, m.sensors.sensors);
    assert_eq!(r.frames.len(), m.sensors.frames.len());
    assert!(
        r.notes.iter().any(|n| n.contains("Xsens MVN export")),
        "{:?}",
        r.notes
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Every way a file can be wrong, refused with its line, never a panic.
#[test]
fn a_malformed_mvnx_is_refused_naming_its_line() {
    let file = |frames: &str| {
        format!(
            "<mvnx version=\"4\">\n<subject label=\"s\" frameRate=\"60\">\n\
             <segments><segment label=\"Pelvis\" id=\"1\"/></segments>\n\
             <sensors><sensor label=\"Pelvis\"/><sensor label=\"T8\"/></sensors>\n<frames>\n{frames}\n</frames></subject></mvnx>"
        )
    };
    let ok = "<frame time=\"0\" type=\"normal\"><sensorOrientation>1 0 0 0 1 0 0 0</sensorOrientation></frame>";
    assert!(read_mvnx(&file(ok)).is_ok());
    let cases: [(&str, String, &str); 10] = [
        (
            "too few values",
            ok.replace("1 0 0 0 1 0 0 0", "1 0 0 0 1 0 0"),
            "4 for each of 2",
        ),
        (
            "not a number",
            ok.replace("1 0 0 0 1", "1 0 0 0 x"),
            "not a finite number",
        ),
        (
            "not finite",
            ok.replace("1 0 0 0 1", "1 0 0 0 NaN"),
            "not a finite number",
        ),
        (
            "not a rotation",
            ok.replace("1 0 0 0 1", "1 0 0 0 5"),
            "quaternion 2",
        ),
        ("zero", ok.replace("1 0 0 0 1", "1 0 0 0 0"), "quaternion 2"),
        ("no time", ok.replace("time=\"0\" ", ""), "without a time"),
        (
            "a time that is no number",
            ok.replace("time=\"0\"", "time=\"soon\""),
            "no number",
        ),
        (
            "time going back",
            format!("{}\n{}", ok.replace("time=\"0\"", "time=\"17\""), ok),
            "not after",
        ),
        (
            "no sensor orientation",
            "<frame time=\"0\" type=\"normal\"><orientation>1 0 0 0</orientation></frame>".into(),
            "without a sensorOrientation",
        ),
        (
            "acceleration in some frames only",
            format!(
                "{}\n{}",
                ok.replace(
                    "</frame>",
                    "<sensorFreeAcceleration>0 0 0 0 0 0</sensorFreeAcceleration></frame>"
                ),
                ok.replace("time=\"0\"", "time=\"17\"")
            ),
            "some samples and not in others",
        ),
    ];
    for (what, frames, says) in cases {
        match read_mvnx(&file(&frames)) {
            Err(FileError::BadCsvLine { line, reason }) => {
                assert!(line >= 6, "{what}: line {line}");
                assert!(reason.contains(says), "{what}: {reason}");
            }
            other => panic!("{what}: {other:?}"),
        }
    }
    for (what, text) in [
        ("not XML", "<mvnx><subject></mvnx>".to_string()),
        ("no subject", "<mvnx version=\"4\"></mvnx>".into()),
        (
            "no sensors",
            file("").replace("<sensor label=\"Pelvis\"/><sensor label=\"T8\"/>", ""),
        ),
        (
            "a sensor twice",
            file(ok).replace("label=\"T8\"", "label=\"Pelvis\""),
        ),
        (
            "a sensor without a name",
            file(ok).replace("label=\"T8\"", "label=\" \""),
        ),
        (
            "a sensor after the frames",
            file(ok).replace(
                "</frames>",
                "</frames><sensors><sensor label=\"X\"/></sensors>",
            ),
        ),
        (
            "a frame before the sensors",
            file(ok).replace(
                "<subject label=\"s\" frameRate=\"60\">",
                &format!("<subject label=\"s\" frameRate=\"60\"><frames>{ok}</frames>"),
            ),
        ),
        (
            "a rate that is no rate",
            file(ok).replace("frameRate=\"60\"", "frameRate=\"-1\""),
        ),
    ] {
        assert!(
            matches!(read_mvnx(&text), Err(FileError::BadCsvLine { .. })),
            "{what}: {:?}",
            read_mvnx(&text)
        );
    }
    // the writer refuses a frame of another size
    let (_, mut m) = simulated_mvnx(0.5);
    m.sensors.frames[3].1.pop();
    assert!(matches!(
        write_mvnx(&mut String::new(), &m),
        Err(FileError::WrongLength {
            expected: 10,
            got: 9
        })
    ));
}
