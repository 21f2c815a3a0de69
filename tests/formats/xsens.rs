//! Xsens MT Manager exports, as OpenSense's example ships them: the eight
//! text files (rotation matrices, column by column) combined by
//! OpenSense's own `myIMUMappings.xml` give, frame by frame, the
//! orientations of the data set's independently converted CSV.

#![cfg(feature = "xml")]

use crate::common;

use mimu_calib::formats::FileError;
use mimu_calib::formats::recording::Recording;
use mimu_calib::formats::xsens::{combine, read_imu_mappings, read_xsens_txt};
use mimu_calib::{CalibError, SetupError};

#[test]
fn the_opensense_text_exports_combine_to_the_converted_csv() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/opensense");
    let mappings = read_imu_mappings(
        &std::fs::read_to_string(dir.join("myIMUMappings.xml")).expect("test data"),
    )
    .expect("OpenSense's own file");
    assert_eq!(mappings.trial_prefix, "MT_012005D6_009-001");
    assert_eq!(mappings.sensors.len(), 8);
    let mut files = Vec::new();
    for (suffix, name) in &mappings.sensors {
        let path = dir.join(format!("IMUData/{}{suffix}.txt", mappings.trial_prefix));
        let x = read_xsens_txt(std::fs::File::open(&path).expect("test data"))
            .expect("an Xsens export");
        assert_eq!(x.rate_hz, Some(100.0));
        assert_eq!(x.glob_from_sensor.len(), 200);
        assert!(x.acc.iter().all(Option::is_some), "accelerations");
        files.push((name.as_str(), x));
    }
    let from_txt = combine(&files, 100.0).expect("combines");
    assert_eq!((from_txt.frames.len(), from_txt.dropped_frames), (200, 0));
    // the accelerations come along, frame by frame, in the same order
    assert_eq!(from_txt.acc.len(), 200);
    assert_eq!(from_txt.acc[17][3], files[3].1.acc[17].expect("there"));
    let csv = Recording::read_samples(
        std::fs::File::open(dir.join("orientations_0_2s.csv")).expect("test data"),
    )
    .expect("the crate's CSV");
    let order = from_txt
        .order_of(&csv.sensors.iter().map(String::as_str).collect::<Vec<_>>())
        .expect("the same sensors");
    let mut worst = 0.0f64;
    for ((t_txt, f_txt), (t_csv, f_csv)) in from_txt.frames.iter().zip(&csv.frames) {
        assert!((t_txt - t_csv).abs() < 1e-9);
        for (i, q) in f_csv.iter().enumerate() {
            worst = worst.max(common::angle_deg(f_txt[order[i]], *q));
        }
    }
    // six decimals in the matrices: a few ten-thousandths of a degree
    eprintln!("worst difference to the CSV: {worst} degrees");
    assert!(worst < 0.005, "{worst} degrees");
}

#[test]
fn malformed_exports_and_mappings_are_refused_saying_where() {
    let head = "// Update Rate: 100.0Hz\nPacketCounter\tMat[1][1]\tMat[2][1]\tMat[3][1]\tMat[1][2]\tMat[2][2]\tMat[3][2]\tMat[1][3]\tMat[2][3]\tMat[3][3]\n";
    for (text, line, what) in [
        (String::from("// nothing\n"), 1, "no column line"),
        (String::from("Counter\tQuat_q0\n"), 1, "PacketCounter"),
        (String::from("PacketCounter\tAcc_X\n"), 1, "orientation"),
        (format!("{head}1\t1\t0\t0\t0\t1\t0\t0\t0\n"), 3, "fields"),
        (
            format!("{head}1\t2\t0\t0\t0\t1\t0\t0\t0\t1\n"),
            3,
            "not a rotation",
        ),
        (
            format!("{head}1\t1\t0\t0\t0\t1\t0\t0\t0\t-1\n"),
            3,
            "not a rotation",
        ),
        (
            format!("{head}x\t1\t0\t0\t0\t1\t0\t0\t0\t1\n"),
            3,
            "PacketCounter",
        ),
        (
            format!("{head}2\t1\t0\t0\t0\t1\t0\t0\t0\t1\n1\t1\t0\t0\t0\t1\t0\t0\t0\t1\n"),
            4,
            "does not increase",
        ),
    ] {
        match read_xsens_txt(text.as_bytes()) {
            Err(FileError::BadCsvLine { line: l, reason }) => {
                assert_eq!(l, line, "{what}: {reason}");
                assert!(reason.contains(what), "{what}: {reason}");
            }
            other => panic!("{what}: {other:?}"),
        }
    }
    // the counter wraps at 65536: still increasing
    let wrap =
        format!("{head}65535\t1\t0\t0\t0\t1\t0\t0\t0\t1\n00000\t1\t0\t0\t0\t1\t0\t0\t0\t1\n");
    assert_eq!(
        read_xsens_txt(wrap.as_bytes())
            .expect("wraps")
            .packet_counter,
        [65_535, 65_536]
    );
    assert!(matches!(
        read_imu_mappings("<a><b></a>"),
        Err(FileError::BadCsvLine { line: 1, .. })
    ));
    assert!(read_imu_mappings("<ExperimentalSensor name=\"_1\"></ExperimentalSensor>").is_err());
}

/// The accelerometers check the world's up: on OpenSense's standing start,
/// z up agrees with gravity to a few degrees for every sensor, and the
/// probe's wrong up (y, for this z-up world, which gave a clean report and
/// every angle wrong) is refused, naming a sensor.
#[test]
fn the_world_up_is_checked_against_the_accelerometers() {
    use mimu_calib::{CalibrationOptions, Calibrator, Method, Phase, Role, Vec3};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/opensense");
    let mappings = read_imu_mappings(
        &std::fs::read_to_string(dir.join("myIMUMappings.xml")).expect("test data"),
    )
    .expect("OpenSense's own file");
    let files: Vec<(String, _)> = mappings
        .sensors
        .iter()
        .map(|(suffix, name)| {
            let path = dir.join(format!("IMUData/{}{suffix}.txt", mappings.trial_prefix));
            (
                name.clone(),
                read_xsens_txt(std::fs::File::open(path).expect("test data")).expect("an export"),
            )
        })
        .collect();
    let calibrate = |up: Vec3| {
        let mut cal = Calibrator::new(up, CalibrationOptions::default());
        for (name, _) in &files {
            let role = if name == "pelvis_imu" {
                Role::Reference
            } else {
                Role::Segment
            };
            cal.add_sensor(name, role).expect("distinct");
        }
        cal.begin(Phase::NPose);
        for k in 0..200 {
            let frame: Vec<_> = files.iter().map(|(_, x)| x.glob_from_sensor[k]).collect();
            let acc: Vec<_> = files
                .iter()
                .map(|(_, x)| x.acc[k].expect("accelerations"))
                .collect();
            cal.push_with_acc(&frame, &acc).expect("valid");
        }
        cal.finish(Method::Static {
            forward_in_reference: Vec3::Z,
        })
    };
    let good = calibrate(Vec3::Z).expect("z is up here");
    let worst = good.report().up_checked_deg.expect("checked");
    eprintln!("worst sensor: {worst} degrees from z up");
    assert!(worst < 5.0, "{worst} degrees");
    assert!(
        good.report()
            .to_string()
            .contains("up checked against gravity")
    );
    match calibrate(Vec3::Y) {
        Err(CalibError::Setup(SetupError::UpMismatch {
            angle_deg, name, ..
        })) => {
            assert!(angle_deg > 80.0, "{name}: {angle_deg}");
        }
        other => panic!("{other:?}"),
    }
}
