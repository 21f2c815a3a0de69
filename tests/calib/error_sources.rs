//! Every error that wraps a fault or another error gives it as its
//! `source()`, through the umbrella too, while its own text stays whole
//! (a program that prints only `{e}` loses nothing).

use mimu_calib::formats::recording::{CalibrateSpec, SpecRequest};
use mimu_calib::live::LiveError;
use mimu_calib::live::wire::{Packet, PacketFault};
use mimu_calib::sim::{Session, SessionConfig};
use mimu_calib::{
    ApplyError, CalibError, Calibration, CalibrationOptions, Error, Fault, Method, Phase, Quat,
    SavedError, SetupError,
};
use serde_json::{Value, json};

fn session() -> Session {
    Session::generate(&SessionConfig::default())
}

/// `e`'s source, as a `T`, and that its text is in `e`'s.
fn source_of<T: core::error::Error + 'static>(e: &dyn core::error::Error) -> &T {
    let source = e.source().expect("a source");
    let inner = source.downcast_ref::<T>().expect("of the wrapped type");
    assert!(e.to_string().contains(&inner.to_string()), "{e} / {inner}");
    inner
}

#[test]
fn a_bad_reading_gives_its_fault_as_source_through_the_umbrella_too() {
    let mut cal = session()
        .calibrator(CalibrationOptions::default())
        .expect("valid");
    cal.begin(Phase::NPose);
    let mut frame = session().frame(0).to_vec();
    frame[3] = Quat::from_xyzw(0.0, 0.0, 0.0, 2.0);
    let e = cal.push(&frame).expect_err("not unit");
    assert!(
        matches!(e, CalibError::BadReading { sensor: 3, .. }),
        "{e:?}"
    );
    assert_eq!(*source_of::<Fault>(&e), Fault::NotUnit { norm: 2.0 }, "{e}");
    let umbrella = Error::from(e);
    assert_eq!(*source_of::<Fault>(&umbrella), Fault::NotUnit { norm: 2.0 });
}

#[test]
fn a_saved_file_gives_its_bad_value_and_its_parts_setup_error_as_source() {
    let cal = session()
        .calibrator(CalibrationOptions::default())
        .expect("valid")
        .finish(Method::Robust)
        .expect("calibrates");
    let saved: Value = serde_json::from_str(&cal.to_json().expect("saves")).expect("JSON");
    let mut v = saved.clone();
    v["glob_from_body_n"]["w"] = json!(3.0);
    let e = Calibration::from_json(&v.to_string()).expect_err("not unit");
    assert!(
        matches!(e, CalibError::Saved(SavedError::BadValue { .. })),
        "{e:?}"
    );
    assert!(matches!(source_of::<Fault>(&e), Fault::NotUnit { .. }));
    let mut v = saved;
    v["sensors"][3]["name"] = json!("pelvis");
    let e = Calibration::from_json(&v.to_string()).expect_err("two pelvises");
    assert_eq!(
        *source_of::<SetupError>(&e),
        SetupError::DuplicateSensor {
            name: "pelvis".into()
        }
    );
}

#[test]
fn the_hot_loop_the_wire_and_the_options_give_their_faults_as_source() {
    let s = session();
    let cal = s
        .calibrator(CalibrationOptions::default())
        .expect("valid")
        .finish(Method::Robust)
        .expect("calibrates");
    let mut frame = s.frame(0).to_vec();
    frame[1] = Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0);
    let e = cal.apply(&frame, &mut cal.new_pose()).expect_err("NaN");
    assert!(
        matches!(e, ApplyError::BadSample { sensor: 1, .. }),
        "{e:?}"
    );
    assert_eq!(*source_of::<Fault>(&e), Fault::NonFinite);

    let fault = Packet::decode(b"hello", None).expect_err("not ours");
    let e = LiveError::from(fault);
    assert_eq!(*source_of::<PacketFault>(&e), PacketFault::BadMagic);

    let request = SpecRequest {
        method: "robust".into(),
        world: "mars".into(),
        ..SpecRequest::default()
    };
    let e = CalibrateSpec::from_request(&request).expect_err("no such world");
    assert!(
        source_of::<mimu_calib::world::WorldError>(&e)
            .to_string()
            .contains("mars")
    );
}
