//! Saved calibrations (feature `serde`): a JSON round trip keeps everything,
//! and a damaged file is refused with a clear error, never accepted and
//! never a panic.
#![cfg(feature = "serde")]

use mimu_calib::sim::{Session, SessionConfig};
use mimu_calib::{Calibration, CalibrationOptions, FORMAT_VERSION, Method};
use proptest::prelude::*;
use serde_json::{Value, json};

fn calibration() -> Calibration {
    let s = Session::generate(&SessionConfig {
        noise_deg: 0.3,
        trunk_turn_deg: 12.0, // a warning in the report, to round-trip too
        ..SessionConfig::default()
    });
    s.calibrator(CalibrationOptions::default())
        .expect("valid")
        .finish(Method::Robust)
        .expect("calibrates")
}

fn saved() -> Value {
    serde_json::to_value(calibration()).expect("serialises")
}

fn load(v: &Value) -> Result<Calibration, String> {
    serde_json::from_value::<Calibration>(v.clone()).map_err(|e| e.to_string())
}

#[test]
fn calibration_round_trips_through_json_unchanged() {
    let cal = calibration();
    assert!(!cal.report().warnings.is_empty());
    let text = serde_json::to_string_pretty(&cal).expect("serialises");
    let back: Calibration = serde_json::from_str(&text).expect("loads");
    assert_eq!(back.sensors().len(), cal.sensors().len());
    for (a, b) in back.sensors().iter().zip(cal.sensors()) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.seg_from_sensor, b.seg_from_sensor);
        assert!(a.body_from_sensor.angle_between(b.body_from_sensor) < 1e-3);
    }
    assert_eq!(back.glob_from_body_n(), cal.glob_from_body_n());
    assert_eq!(back.report(), cal.report());
    assert_eq!(back.reference(), cal.reference());
    // and saving it again gives the same document
    assert_eq!(
        serde_json::to_string_pretty(&back).expect("serialises"),
        text
    );
}

#[test]
fn saved_document_has_a_version_and_offsets_by_sensor_name() {
    let v = saved();
    assert_eq!(v["format_version"], json!(FORMAT_VERSION));
    assert_eq!(v["reference"], json!("pelvis"));
    assert_eq!(v["sensors"][6]["name"], json!("r_thigh"));
    assert!(v["sensors"][6]["seg_from_sensor"].is_array());
    assert!(v["up_glob"].is_array() && v["glob_from_body_n"].is_array() && v["report"].is_object());
}

#[test]
fn a_missing_field_is_refused_by_name() {
    for field in [
        "format_version",
        "up_glob",
        "glob_from_body_n",
        "reference",
        "sensors",
        "report",
    ] {
        let mut v = saved();
        v.as_object_mut().expect("object").remove(field);
        let e = load(&v).expect_err("missing field");
        assert!(
            e.contains("missing field") && e.contains(field),
            "{field}: {e}"
        );
    }
    let mut v = saved();
    v["sensors"][2]
        .as_object_mut()
        .expect("object")
        .remove("seg_from_sensor");
    assert!(load(&v).expect_err("missing").contains("seg_from_sensor"));
}

#[test]
fn another_format_version_is_refused() {
    let mut v = saved();
    v["format_version"] = json!(2);
    let e = load(&v).expect_err("version 2");
    assert!(
        e.contains("format version 2") && e.contains("version 1"),
        "{e}"
    );
}

#[test]
fn a_non_unit_or_non_finite_rotation_is_refused_naming_it() {
    let mut v = saved();
    v["sensors"][6]["seg_from_sensor"] = json!([0.0, 0.0, 0.0, 2.0]);
    let e = load(&v).expect_err("not unit");
    assert!(
        e.contains("r_thigh") && e.contains("seg_from_sensor") && e.contains("norm 2"),
        "{e}"
    );
    let mut v = saved();
    v["glob_from_body_n"] = json!([0.0, 0.0, 0.0, 0.0]);
    assert!(load(&v).expect_err("zero").contains("glob_from_body_n"));
    let mut v = saved();
    v["up_glob"] = json!([0.0, 3.0, 0.0]);
    assert!(load(&v).expect_err("up").contains("up_glob"));
    // JSON has no NaN: a string or null where a number belongs is a type error
    let mut v = saved();
    v["glob_from_body_n"] = json!([null, 0.0, 0.0, 1.0]);
    assert!(load(&v).is_err());
}

#[test]
fn duplicate_names_and_a_wrong_reference_are_refused() {
    let mut v = saved();
    v["sensors"][3]["name"] = json!("pelvis");
    assert!(load(&v).expect_err("duplicate").contains("used twice"));
    let mut v = saved();
    v["reference"] = json!("r_thigh");
    assert!(
        load(&v)
            .expect_err("not the reference")
            .contains("reference")
    );
    let mut v = saved();
    v["sensors"][0]["role"] = json!("Segment");
    assert!(load(&v).expect_err("no reference").contains("reference"));
    let mut v = saved();
    v["sensors"][1]["role"] = json!("Reference");
    assert!(
        load(&v)
            .expect_err("two references")
            .contains("second reference")
    );
}

#[test]
fn an_unknown_field_is_refused() {
    let mut v = saved();
    v["extra"] = json!(1);
    assert!(load(&v).expect_err("unknown").contains("unknown field"));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Any byte string, and any single-byte corruption of a valid file,
    /// loads or is refused: never a panic, and what loads is valid.
    #[test]
    fn no_damaged_file_makes_loading_panic(
        junk in proptest::collection::vec(any::<u8>(), 0..200),
        at in any::<proptest::sample::Index>(),
        byte in any::<u8>(),
    ) {
        let _ = serde_json::from_slice::<Calibration>(&junk);
        static VALID: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
        let mut bytes = VALID
            .get_or_init(|| serde_json::to_vec(&calibration()).expect("serialises"))
            .clone();
        let i = at.index(bytes.len());
        bytes[i] = byte;
        if let Ok(cal) = serde_json::from_slice::<Calibration>(&bytes) {
            prop_assert!(cal.glob_from_body_n().is_normalized());
            prop_assert!(cal.sensors().iter().all(|s| s.seg_from_sensor.is_normalized()));
        }
    }
}
