//! With the `serde` feature, the public data types round-trip through JSON.
#![cfg(feature = "serde")]

use crate::common::{ARMS, calibrate_paper};
use mimu_calib::CalibError;
use mimu_calib::formats::FileError;
use mimu_calib::sim::{Session, SessionConfig};
use mimu_calib::{Error, Fault, PaperCalibration, PaperOptions, Phase, Side};

#[test]
fn paper_calibration_round_trips_through_json_unchanged() {
    let session = Session::generate(&SessionConfig {
        noise_deg: 0.2,
        ..SessionConfig::default()
    });
    let cal = calibrate_paper(&session, ARMS[0].0, ARMS[0].1, None).expect("calibrates");
    let json = serde_json::to_string(&cal).expect("serialises");
    let back: PaperCalibration = serde_json::from_str(&json).expect("deserialises");
    assert_eq!(back, cal);
}

#[test]
fn errors_options_and_enums_round_trip_through_json_unchanged() {
    let e = CalibError::BadReading {
        sensor: 3,
        name: Some("r_forearm".into()),
        phase: Phase::TPose,
        frame: 7,
        fault: Fault::NotUnit { norm: 1.5 },
    };
    let back: CalibError =
        serde_json::from_str(&serde_json::to_string(&e).expect("ser")).expect("de");
    assert_eq!(back, e);
    // the umbrella too, each part's error inside it
    let e = Error::Calib(e);
    let back: Error = serde_json::from_str(&serde_json::to_string(&e).expect("ser")).expect("de");
    assert_eq!(back, e);
    // an io::Error keeps its kind and text (its source stays behind)
    let io = Error::File(FileError::from(std::io::Error::new(
        std::io::ErrorKind::PermissionDenied,
        "no entry",
    )));
    let back: Error = serde_json::from_str(&serde_json::to_string(&io).expect("ser")).expect("de");
    assert_eq!(back, io);
    assert!(matches!(
        back,
        Error::File(FileError::Io {
            kind: std::io::ErrorKind::PermissionDenied,
            ..
        })
    ));
    assert_eq!(back.to_string(), "input/output failed: no entry");
    let o = PaperOptions {
        min_arm_rotation_deg: 70.0,
        ..PaperOptions::default()
    };
    let back: PaperOptions =
        serde_json::from_str(&serde_json::to_string(&o).expect("ser")).expect("de");
    assert_eq!(back, o);
    let back: Side = serde_json::from_str("\"Left\"").expect("de");
    assert_eq!(back, Side::Left);
}

#[test]
fn simulated_session_round_trips_through_json_unchanged() {
    let s = Session::generate(&SessionConfig {
        npose_s: 0.1,
        raise_s: 0.1,
        tpose_s: 0.1,
        movement_s: 0.1,
        ..SessionConfig::default()
    });
    let back: Session = serde_json::from_str(&serde_json::to_string(&s).expect("ser")).expect("de");
    assert_eq!(back, s);
}
