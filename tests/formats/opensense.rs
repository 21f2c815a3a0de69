//! The real OpenSense recording (Xsens MTw, OpenSim's example data; see
//! `tests/data/opensense/README.md`): the static method and the window
//! means against what OpenSim's IMU Placer, scipy and qmt computed.

use crate::common::angle_deg;
use mimu_calib::average::{OutlierRule, mean_rotation, robust_mean};
use mimu_calib::{CalibrationOptions, Calibrator, Method, Phase, Quat, Role, Vec3};
use serde_json::Value;

const CSV: &str = include_str!("../data/opensense/orientations_0_2s.csv");
const PLACER: &str = include_str!("../data/opensense/opensense_imuplacer_main_trial.json");
const MEANS: &str = include_str!("../data/opensense/static_window_mean_0_2s.json");
const QMT: &str = include_str!("../data/opensense/qmt_heading_frame_from_pelvis_z.json");

/// Sensor names in file order, and frames of `glob_from_sensor` (Xsens
/// world, z up).
fn recording() -> (Vec<String>, Vec<Vec<Quat>>) {
    let mut names: Vec<String> = Vec::new();
    let mut frames: Vec<Vec<Quat>> = Vec::new();
    let mut last_t = f64::NAN;
    for line in CSV.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let t: f64 = f[0].parse().expect("time");
        let v: Vec<f32> = f[2..6].iter().map(|x| x.parse().expect("number")).collect();
        #[allow(clippy::float_cmp)] // the same text parsed twice
        if t != last_t {
            frames.push(Vec::new());
            last_t = t;
        }
        if frames.len() == 1 {
            names.push(f[1].to_string());
        }
        frames
            .last_mut()
            .expect("a frame")
            .push(Quat::from_xyzw(v[1], v[2], v[3], v[0]));
    }
    (names, frames)
}

fn json_quat(v: &Value) -> Quat {
    let a: Vec<f32> = v
        .as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number") as f32)
        .collect();
    Quat::from_xyzw(a[1], a[2], a[3], a[0])
}

fn calibrator(names: &[String], frames: &[Vec<Quat>]) -> Calibrator {
    let mut cal = Calibrator::new(Vec3::Z, CalibrationOptions::default());
    for name in names {
        let role = if name == "pelvis_imu" {
            Role::Reference
        } else {
            Role::Segment
        };
        cal.add_sensor(name, role).expect("distinct names");
    }
    cal.begin(Phase::NPose);
    for f in frames {
        cal.push(f).expect("valid readings");
    }
    cal
}

const PELVIS_Z_FORWARD: Method = Method::Static {
    forward_in_reference: Vec3::Z,
};

/// The pelvis sensor's +z, projected onto the horizontal, as a heading
/// about up (Xsens z), in degrees counter-clockwise from Xsens x.
fn projected_heading_deg(glob_from_pelvis: Quat) -> f64 {
    let z = glob_from_pelvis * Vec3::Z;
    f64::from(z.y).atan2(f64::from(z.x)).to_degrees()
}

/// Row 0, as IMU Placer uses it: our offsets are OpenSim's turned about the
/// vertical by exactly the difference between the two headings.
///
/// IMU Placer's `q_body_from_imu = R_y(h_3d) * R_x(-90°) * q(row 0)`, with
/// `h_3d` = 113.307° the 3D angle between the pelvis +z and OpenSim's X.
/// Ours is the same with the projected heading `h = -(heading of the
/// projected +z)` = 114.343° (the body frame is the same anatomical frame in
/// both worlds). So `ours = R_y(h - h_3d) * opensim` for every IMU, with
/// `h - h_3d` = 1.036°: checked to 0.01°, against a 1° difference.
#[test]
fn static_method_on_row_0_equals_imu_placer_up_to_its_unprojected_heading() {
    let (names, frames) = recording();
    let cal = calibrator(&names, &frames[..1])
        .finish(PELVIS_Z_FORWARD)
        .expect("calibrates");
    let placer: Value = serde_json::from_str(PLACER).expect("json");
    let h_3d = placer["heading_correction_about_opensim_y_deg"]
        .as_f64()
        .expect("number");
    let pelvis = names
        .iter()
        .position(|n| n == "pelvis_imu")
        .expect("pelvis");
    let h = -projected_heading_deg(frames[0][pelvis]);
    let delta = h - h_3d;
    assert!((delta - 1.036).abs() < 0.01, "heading difference {delta}");
    #[allow(clippy::cast_possible_truncation)]
    let turn = Quat::from_rotation_y((delta as f32).to_radians());
    for (i, name) in names.iter().enumerate() {
        let opensim = json_quat(&placer["imus"][name.as_str()]["q_body_from_imu"]);
        let ours = cal.body_from_sensor(cal.sensor_id(name).expect("named"));
        let err = angle_deg(ours, turn * opensim);
        assert!(
            err < 0.01,
            "{name}: {err} degrees (raw difference {})",
            angle_deg(ours, opensim)
        );
        assert_eq!(cal.sensors()[i].name, *name);
    }
}

/// The 2 s mean, as the static method uses it: each offset is within the
/// heading difference (1.04°) plus how far that sensor's row 0 lies from
/// its mean (scipy's `max_dev_from_mean_deg`, up to 0.53°) of IMU Placer's,
/// plus 0.05° for the rounding of the file.
#[test]
fn static_method_on_the_still_window_is_within_heading_and_row_0_spread_of_imu_placer() {
    let (names, frames) = recording();
    let cal = calibrator(&names, &frames)
        .finish(PELVIS_Z_FORWARD)
        .expect("calibrates");
    let placer: Value = serde_json::from_str(PLACER).expect("json");
    let means: Value = serde_json::from_str(MEANS).expect("json");
    for name in &names {
        let opensim = json_quat(&placer["imus"][name.as_str()]["q_body_from_imu"]);
        let ours = cal.body_from_sensor(cal.sensor_id(name).expect("named"));
        let spread = means["sensors"][name.as_str()]["max_dev_from_mean_deg"]
            .as_f64()
            .expect("number");
        let err = angle_deg(ours, opensim);
        assert!(
            err < 1.04 + spread + 0.05,
            "{name}: {err} degrees (row-0 spread {spread})"
        );
    }
    assert!(cal.report().is_clean(), "{}", cal.report());
}

/// The heading frame from the mean pelvis +z equals qmt's
/// `quatFrom2Axes(x = forward, z = up)` turned from qmt's z-up convention to
/// the body frame's y-up one: `glob_from_body = q_qmt * R_x(90°)`.
#[test]
fn static_heading_from_the_mean_pelvis_axis_equals_qmt_heading_frame() {
    let (names, frames) = recording();
    let cal = calibrator(&names, &frames)
        .finish(PELVIS_Z_FORWARD)
        .expect("calibrates");
    let qmt: Value = serde_json::from_str(QMT).expect("json");
    let q_qmt = json_quat(&qmt["q_world_from_bodyheading"]);
    let expected = q_qmt * Quat::from_rotation_x(std::f32::consts::FRAC_PI_2);
    let err = angle_deg(cal.glob_from_body_n(), expected);
    assert!(err < 0.005, "{err} degrees");
    // and the forward direction's tilt is what qmt reports (-16.3°)
    let tilt = qmt["forward_tilt_from_horizontal_deg"]
        .as_f64()
        .expect("number");
    assert!((f64::from(cal.report().forward_elevation_deg) - tilt).abs() < 0.01);
}

/// Markley's mean equals scipy's `Rotation.mean` and qmt's `averageQuat` on
/// every sensor's 2 s window (to 0.001°: f32 input, f64 accumulation), and
/// the robust mean is within 0.02° of it (it may drop the window's
/// farthest samples); the spread agrees with scipy's where nothing was
/// dropped.
#[test]
fn window_means_equal_scipy_and_qmt_means_of_the_real_recording() {
    let (names, frames) = recording();
    let means: Value = serde_json::from_str(MEANS).expect("json");
    for (i, name) in names.iter().enumerate() {
        let samples: Vec<Quat> = frames.iter().map(|f| f[i]).collect();
        let reference = &means["sensors"][name.as_str()];
        assert_eq!(reference["n"].as_u64(), Some(200));
        let ours = mean_rotation(&samples).expect("not empty");
        for key in ["scipy_Rotation_mean", "qmt_averageQuat"] {
            let err = angle_deg(ours, json_quat(&reference[key]));
            assert!(err < 0.001, "{name} vs {key}: {err} degrees");
        }
        let (robust, stats) = robust_mean(&samples, &OutlierRule::default()).expect("not empty");
        assert!(angle_deg(robust, ours) < 0.02, "{name}");
        if stats.dropped == 0 {
            let rms = reference["rms_dev_deg"].as_f64().expect("number");
            let max = reference["max_dev_from_mean_deg"].as_f64().expect("number");
            assert!(
                (f64::from(stats.rms_deg) - rms).abs() < 0.002,
                "{name}: rms {} vs {rms}",
                stats.rms_deg
            );
            assert!(
                (f64::from(stats.max_deg) - max).abs() < 0.002,
                "{name}: max {} vs {max}",
                stats.max_deg
            );
        }
    }
}
