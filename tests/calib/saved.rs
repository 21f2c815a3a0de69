//! Saved calibrations (features `serde`, `json`): the version 2 layout
//! round-trips everything, version 1 files still load, and a damaged,
//! inconsistent or misleading file is refused with a typed error naming the
//! part, never accepted and never a panic.
#![cfg(feature = "json")]

use mimu_calib::sim::{Session, SessionConfig};
use mimu_calib::{CalibError, SavedError, SetupError};
use mimu_calib::{
    Calibration, CalibrationOptions, FORMAT_VERSION, MetaValue, Method, Quat, Role, Vec3,
};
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
    serde_json::from_str(&calibration().to_json().expect("saves")).expect("JSON")
}

fn load(v: &Value) -> Result<Calibration, CalibError> {
    Calibration::from_json(&v.to_string())
}

fn reason(e: CalibError) -> String {
    e.to_string()
}

#[test]
fn calibration_round_trips_through_json_unchanged() {
    let mut cal = calibration();
    assert!(!cal.report().warnings.is_empty());
    cal.metadata_mut()
        .insert("subject".into(), MetaValue::Text("S01".into()));
    cal.metadata_mut().insert(
        "session".into(),
        MetaValue::Map([("height_m".to_string(), MetaValue::Number(1.75))].into()),
    );
    let text = cal.to_json().expect("saves");
    let back = Calibration::from_json(&text).expect("loads");
    assert_eq!(back.sensors().len(), cal.sensors().len());
    for (a, b) in back.sensors().iter().zip(cal.sensors()) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.seg_from_sensor, b.seg_from_sensor);
        assert!(a.body_from_sensor.angle_between(b.body_from_sensor) < 1e-3);
    }
    assert_eq!(back.glob_from_body_n(), cal.glob_from_body_n());
    assert_eq!(back.report(), cal.report());
    assert_eq!(back.reference(), cal.reference());
    assert_eq!(back.metadata(), cal.metadata());
    // and saving it again gives the same document; serde's own path agrees
    assert_eq!(back.to_json().expect("saves"), text);
    let via_serde: Calibration = serde_json::from_str(&text).expect("loads");
    assert_eq!(via_serde, back);
}

#[test]
fn the_saved_document_names_every_component_w_first() {
    let v = saved();
    assert_eq!(v["format_version"], json!(FORMAT_VERSION));
    assert_eq!(FORMAT_VERSION, 2);
    assert_eq!(v["reference"], json!("pelvis"));
    assert_eq!(v["sensors"][6]["name"], json!("r_thigh"));
    let q = v["sensors"][6]["seg_from_sensor"]
        .as_object()
        .expect("an object");
    assert_eq!(q.keys().collect::<Vec<_>>(), ["w", "x", "y", "z"]);
    assert!(v["glob_from_body_n"].is_object() && v["report"].is_object());
    assert_eq!(v["up_glob"], json!({"x": 0.0, "y": 1.0, "z": 0.0}));
    assert!(v.get("metadata").is_none(), "no metadata, no key");
}

#[test]
fn a_missing_field_is_refused_by_name_and_line() {
    for field in [
        "format_version",
        "up_glob",
        "glob_from_body_n",
        "reference",
        "sensors",
    ] {
        let mut v = saved();
        v.as_object_mut().expect("object").remove(field);
        match load(&v) {
            Err(CalibError::Saved(SavedError::Syntax { reason, line, .. })) => {
                assert!(
                    reason.contains("missing field") && reason.contains(field),
                    "{field}: {reason}"
                );
                assert_eq!(line, 1);
            }
            other => panic!("{field}: {other:?}"),
        }
    }
    let mut v = saved();
    v["sensors"][2]
        .as_object_mut()
        .expect("object")
        .remove("seg_from_sensor");
    assert!(reason(load(&v).expect_err("missing")).contains("seg_from_sensor"));
    let mut v = saved();
    v["sensors"][2]["seg_from_sensor"]
        .as_object_mut()
        .expect("object")
        .remove("w");
    assert!(reason(load(&v).expect_err("missing w")).contains("missing field `w`"));
}

#[test]
fn a_hand_written_array_is_refused_in_version_2() {
    // the trap: an identity written w-first as [1, 0, 0, 0] would read as
    // 180 degrees about x in glam's [x, y, z, w]
    let mut v = saved();
    v["sensors"][0]["seg_from_body_n"] = json!([1.0, 0.0, 0.0, 0.0]);
    match load(&v) {
        Err(CalibError::Saved(SavedError::Inconsistent { reason })) => {
            assert!(
                reason.contains("pelvis") && reason.contains("\"w\""),
                "{reason}"
            );
        }
        other => panic!("{other:?}"),
    }
}

/// The document as version 1 wrote it: glam's arrays, `[x, y, z, w]`.
fn as_version_1(mut v: Value) -> Value {
    let q = |o: &Value| json!([o["x"], o["y"], o["z"], o["w"]]);
    v["format_version"] = json!(1);
    v["up_glob"] = json!([v["up_glob"]["x"], v["up_glob"]["y"], v["up_glob"]["z"]]);
    v["glob_from_body_n"] = q(&v["glob_from_body_n"]);
    for s in v["sensors"].as_array_mut().expect("sensors") {
        s["seg_from_body_n"] = q(&s["seg_from_body_n"]);
        s["seg_from_sensor"] = q(&s["seg_from_sensor"]);
    }
    v
}

#[test]
fn version_1_files_still_load_and_keep_their_rules() {
    let cal = calibration();
    let v1 = as_version_1(saved());
    assert_eq!(load(&v1).expect("version 1 loads"), cal);
    // version 1 needs its report, and writes arrays
    let mut no_report = v1.clone();
    no_report.as_object_mut().expect("object").remove("report");
    assert!(reason(load(&no_report).expect_err("report")).contains("report"));
    let mut named = v1;
    named["glob_from_body_n"] = json!({"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0});
    assert!(matches!(
        load(&named),
        Err(CalibError::Saved(SavedError::Inconsistent { .. }))
    ));
}

#[test]
fn another_format_version_is_refused() {
    let mut v = saved();
    v["format_version"] = json!(3);
    assert_eq!(
        load(&v),
        Err(CalibError::Saved(SavedError::UnsupportedFormatVersion {
            found: 3,
            supported: 2
        }))
    );
    assert!(reason(load(&v).expect_err("3")).contains("versions 1 to 2"));
}

#[test]
fn a_non_unit_or_non_finite_rotation_is_refused_naming_it() {
    let mut v = saved();
    v["sensors"][6]["seg_from_sensor"] = json!({"w": 2.0, "x": 0.0, "y": 0.0, "z": 0.0});
    let e = reason(load(&v).expect_err("not unit"));
    assert!(
        e.contains("r_thigh") && e.contains("seg_from_sensor") && e.contains("norm 2"),
        "{e}"
    );
    let mut v = saved();
    v["glob_from_body_n"] = json!({"w": 0.0, "x": 0.0, "y": 0.0, "z": 0.0});
    assert!(
        matches!(load(&v), Err(CalibError::Saved(SavedError::BadValue { what, .. })) if what == "glob_from_body_n")
    );
    let mut v = saved();
    v["up_glob"] = json!({"x": 0.0, "y": 3.0, "z": 0.0});
    assert!(reason(load(&v).expect_err("up")).contains("up_glob"));
    // JSON has no NaN: null where a number belongs is a type error, and a
    // number beyond f32 is infinite
    let mut v = saved();
    v["glob_from_body_n"]["w"] = Value::Null;
    assert!(matches!(
        load(&v),
        Err(CalibError::Saved(SavedError::Syntax { .. }))
    ));
    let mut v = saved();
    v["glob_from_body_n"]["w"] = json!(1e39);
    assert!(load(&v).is_err());
}

#[test]
fn duplicate_names_and_a_wrong_reference_are_refused_saying_which() {
    let mut v = saved();
    v["sensors"][3]["name"] = json!("pelvis");
    assert_eq!(
        load(&v),
        Err(CalibError::Saved(SavedError::Parts(
            SetupError::DuplicateSensor {
                name: "pelvis".into()
            }
        )))
    );
    // the probe: renaming the reference gave "no sensor has the reference role"
    let mut v = saved();
    v["reference"] = json!("pelvix");
    let e = reason(load(&v).expect_err("not a sensor"));
    assert!(
        e.contains("\"pelvix\"") && e.contains("not a sensor") && e.contains("r_thigh"),
        "{e}"
    );
    let mut v = saved();
    v["reference"] = json!("r_thigh");
    let e = reason(load(&v).expect_err("not the reference"));
    assert!(
        e.contains("r_thigh") && e.contains("\"pelvis\" has that role"),
        "{e}"
    );
    let mut v = saved();
    v["sensors"][0]["role"] = json!("Segment");
    v.as_object_mut().expect("object").remove("report");
    assert_eq!(
        load(&v),
        Err(CalibError::Saved(SavedError::Parts(
            SetupError::NoReference
        )))
    );
    let mut v = saved();
    v["sensors"][1]["role"] = json!("Reference");
    v.as_object_mut().expect("object").remove("report");
    assert_eq!(
        load(&v),
        Err(CalibError::Saved(SavedError::Parts(
            SetupError::DuplicateReference {
                name: "thorax".into()
            }
        )))
    );
}

#[test]
fn an_unknown_field_is_refused_and_metadata_holds_anything() {
    let mut v = saved();
    v["sensers"] = json!(1);
    assert!(reason(load(&v).expect_err("unknown")).contains("unknown field `sensers`"));
    let mut v = saved();
    v["metadata"] = json!({"subject": "S01", "height_m": 1.75, "tags": ["walk", 3.5, null, true], "site": {"lab": "A"}});
    let cal = load(&v).expect("metadata is free-form");
    assert_eq!(cal.metadata()["height_m"], MetaValue::Number(1.75));
    assert_eq!(
        cal.metadata()["tags"],
        MetaValue::List(vec![
            MetaValue::Text("walk".into()),
            MetaValue::Number(3.5),
            MetaValue::Null,
            MetaValue::Bool(true)
        ])
    );
    let again: Value = serde_json::from_str(&cal.to_json().expect("saves")).expect("JSON");
    assert_eq!(again["metadata"], v["metadata"]);
    let mut v = saved();
    v["metadata"] = json!([1, 2]);
    assert!(load(&v).is_err(), "metadata is an object");
}

#[test]
fn an_inconsistent_report_or_up_is_refused() {
    // the probe's inconsistent files, which loaded
    type Damage = Box<dyn Fn(&mut Value)>;
    let cases: Vec<(&str, Damage)> = vec![
        (
            "no sensors",
            Box::new(|v| v["report"]["sensors"] = json!([])),
        ),
        (
            "3 sensors",
            Box::new(|v| {
                let three: Vec<Value> =
                    v["report"]["sensors"].as_array().expect("list")[..3].to_vec();
                v["report"]["sensors"] = Value::Array(three);
            }),
        ),
        (
            "another name",
            Box::new(|v| v["report"]["sensors"][4]["name"] = json!("elbow")),
        ),
        (
            "infinite spread",
            Box::new(|v| v["report"]["sensors"][4]["npose"]["rms_deg"] = json!(1e39)),
        ),
        (
            "negative spread",
            Box::new(|v| v["report"]["sensors"][4]["npose"]["rms_deg"] = json!(-1.0)),
        ),
        (
            "an arm that is not one",
            Box::new(|v| v["report"]["arms"][0]["name"] = json!("thorax")),
        ),
        (
            "up opposite the body",
            Box::new(|v| v["up_glob"] = json!({"x": 0.0, "y": -1.0, "z": 0.0})),
        ),
    ];
    for (what, damage) in cases {
        let mut v = saved();
        damage(&mut v);
        // 1e39 does not fit an f32: with exact float parsing (serde_json's
        // float_roundtrip) the parser itself refuses it, naming the column
        let refused = match load(&v) {
            Err(CalibError::Saved(
                SavedError::Inconsistent { .. }
                | SavedError::Parts(SetupError::Inconsistent { .. }),
            )) => true,
            Err(CalibError::Saved(SavedError::Syntax { reason, .. })) => {
                what == "infinite spread" && reason == "number out of range"
            }
            _ => false,
        };
        assert!(refused, "{what}: {:?}", load(&v));
    }
}

#[test]
fn a_calibration_without_a_report_reads_as_given_offsets() {
    let mut v = saved();
    v.as_object_mut().expect("object").remove("report");
    let cal = load(&v).expect("the report is optional");
    assert_eq!(cal.report().method, Method::Imported);
    assert!(!cal.report().is_clean());
    assert_eq!(cal.sensors(), calibration().sensors());
    // saved again, it has no report either
    let again: Value = serde_json::from_str(&cal.to_json().expect("saves")).expect("JSON");
    assert!(again.get("report").is_none());
}

#[test]
fn offsets_from_another_tool_are_checked_and_work_like_any_calibration() {
    let measured = calibration();
    let offsets: Vec<(&str, Role, Quat, Quat)> = measured
        .sensors()
        .iter()
        .map(|s| {
            (
                s.name.as_str(),
                s.role,
                s.seg_from_body_n,
                s.seg_from_sensor,
            )
        })
        .collect();
    let imported =
        Calibration::from_offsets(Vec3::Y, measured.glob_from_body_n(), "pelvis", &offsets)
            .expect("valid offsets");
    // the same run-time results
    let session = Session::generate(&SessionConfig {
        noise_deg: 0.3,
        trunk_turn_deg: 12.0,
        ..SessionConfig::default()
    });
    let (mut a, mut b) = (measured.new_pose(), imported.new_pose());
    let frame = session.frame(session.n_frames() - 1);
    measured.apply(frame, &mut a).expect("valid");
    imported.apply(frame, &mut b).expect("valid");
    assert_eq!(a.body_from_seg_all(), b.body_from_seg_all());
    // and every check of a saved file
    let mut bad = offsets.clone();
    bad[2].3 = Quat::from_xyzw(0.0, 0.0, 0.0, 2.0);
    assert!(matches!(
        Calibration::from_offsets(Vec3::Y, measured.glob_from_body_n(), "pelvis", &bad),
        Err(CalibError::Setup(SetupError::BadOffset { what, .. })) if what.contains("r_upper_arm")
    ));
    assert!(matches!(
        Calibration::from_offsets(Vec3::Z, measured.glob_from_body_n(), "pelvis", &offsets),
        Err(CalibError::Setup(SetupError::Inconsistent { .. }))
    ));
    assert!(matches!(
        Calibration::from_offsets(Vec3::Y, measured.glob_from_body_n(), "nobody", &offsets),
        Err(CalibError::Setup(SetupError::Inconsistent { .. }))
    ));
    assert!(matches!(
        session
            .calibrator(CalibrationOptions::default())
            .expect("valid")
            .finish(Method::Imported),
        Err(CalibError::Setup(SetupError::ImportedMethod))
    ));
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
        let _ = Calibration::from_json(&String::from_utf8_lossy(&junk));
        static VALID: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
        let mut bytes = VALID
            .get_or_init(|| calibration().to_json().expect("saves").into_bytes())
            .clone();
        let i = at.index(bytes.len());
        bytes[i] = byte;
        if let Ok(cal) = Calibration::from_json(&String::from_utf8_lossy(&bytes)) {
            prop_assert!(cal.glob_from_body_n().is_normalized());
            prop_assert!(cal.sensors().iter().all(|s| s.seg_from_sensor.is_normalized()));
        }
    }
}

/// Where the body's heading came from is saved (the N/T method: both
/// arms, half each) and checked on load: a sensor that is not there, a
/// weight out of 0..1, weights that do not sum to 1, an offset beyond a
/// half turn, or a mounting heading that is neither "body" nor "own" are
/// refused, naming `body_heading_from` or the field.
#[test]
fn where_the_bodys_heading_came_from_is_saved_and_checked() {
    let v = saved();
    let from = &v["body_heading_from"];
    assert_eq!(
        from,
        &json!([{"sensor": "r_upper_arm", "weight": 0.5}, {"sensor": "l_upper_arm", "weight": 0.5}])
    );
    assert_eq!(load(&v).expect("loads"), calibration());
    let with = |f: &dyn Fn(&mut Value)| {
        let mut v = v.clone();
        f(&mut v);
        load(&v)
    };
    for (what, change) in [
        (
            "no sensor",
            &(|v: &mut Value| v["body_heading_from"][0]["sensor"] = json!("r_wing"))
                as &dyn Fn(&mut Value),
        ),
        ("weight", &|v: &mut Value| {
            v["body_heading_from"][0]["weight"] = json!(-0.5);
            v["body_heading_from"][1]["weight"] = json!(1.5);
        }),
        ("sum to", &|v: &mut Value| {
            v["body_heading_from"][0]["weight"] = json!(0.9);
        }),
        ("half turn", &|v: &mut Value| {
            v["body_heading_from"][1]["offset_deg"] = json!(270.0);
        }),
        ("no sensor", &|v: &mut Value| {
            v["body_heading_from"] = json!([]);
        }),
    ] {
        let e = with(change).expect_err(what);
        assert!(
            reason(e.clone()).contains("body_heading_from") && reason(e).contains(what),
            "{what}"
        );
    }
    let e = with(&|v: &mut Value| v["sensors"][3]["mounting_heading"] = json!("sideways"))
        .expect_err("an unknown mounting heading");
    assert!(reason(e).contains("sideways"));
}
