//! Shared helpers and proptest strategies for the integration tests.
#![allow(dead_code, unreachable_pub)]

use mimu_calib::glam::{DQuat, Quat, Vec3};
use mimu_calib::sim::{L_UPPER_ARM, R_UPPER_ARM, Session};
use mimu_calib::{PaperArm, PaperCalibration, PaperOptions, Side, paper_calibration};
use proptest::prelude::*;

/// The angle between two rotations in degrees, computed in f64 so that the
/// measurement itself adds no f32 rounding (2 atan2(|xyz|, |w|) of a^-1 b).
pub fn angle_deg(a: Quat, b: Quat) -> f64 {
    let a = DQuat::from_xyzw(a.x.into(), a.y.into(), a.z.into(), a.w.into()).normalize();
    let b = DQuat::from_xyzw(b.x.into(), b.y.into(), b.z.into(), b.w.into()).normalize();
    let d = a.conjugate() * b;
    (2.0 * d.xyz().length().atan2(d.w.abs())).to_degrees()
}

/// The angle between two vectors in degrees, in f64.
pub fn vec_angle_deg(a: Vec3, b: Vec3) -> f64 {
    let a = a.as_dvec3();
    let b = b.as_dvec3();
    a.cross(b).length().atan2(a.dot(b)).to_degrees()
}

/// Unit quaternions drawn uniformly over rotations, of either sign
/// (normalised 4D Gaussians).
pub fn unit_quat() -> impl Strategy<Value = Quat> {
    (
        -1.0f32..1.0,
        -1.0f32..1.0,
        -1.0f32..1.0,
        -1.0f32..1.0,
        any::<bool>(),
    )
        .prop_filter_map("too short to normalise", |(x, y, z, w, neg)| {
            let q = Quat::from_xyzw(x, y, z, w);
            let len = q.length();
            (len > 0.05 && len <= 1.0).then(|| if neg { -q / len } else { q / len })
        })
}

/// Unit vectors drawn uniformly over the sphere.
pub fn unit_vec3() -> impl Strategy<Value = Vec3> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0).prop_filter_map("too short", |(x, y, z)| {
        let v = Vec3::new(x, y, z);
        let len = v.length();
        (len > 0.05 && len <= 1.0).then(|| v / len)
    })
}

/// The world ups the crate must serve: y-up (OpenGL), z-up (BNO055), and
/// any other unit direction.
pub fn world_up() -> impl Strategy<Value = Vec3> {
    prop_oneof![Just(Vec3::Y), Just(Vec3::Z), unit_vec3()]
}

/// Any f32, from its bit pattern: NaN, infinities, subnormals, huge.
pub fn any_f32_bits() -> impl Strategy<Value = f32> {
    any::<u32>().prop_map(f32::from_bits)
}

/// Any quaternion from arbitrary bit patterns, or one of the special
/// values (zero, huge, tiny, NaN, infinite) that bit patterns rarely hit.
pub fn garbage_quat() -> impl Strategy<Value = Quat> {
    let special = prop_oneof![
        Just(0.0f32),
        Just(-0.0f32),
        Just(f32::MAX),
        Just(f32::MIN),
        Just(f32::MIN_POSITIVE),
        Just(1e-30),
        Just(f32::NAN),
        Just(f32::INFINITY),
        Just(f32::NEG_INFINITY),
        Just(1.0),
        any_f32_bits(),
    ];
    [special.clone(), special.clone(), special.clone(), special]
        .prop_map(|[x, y, z, w]| Quat::from_xyzw(x, y, z, w))
}

/// Any vector from arbitrary bit patterns and special values.
pub fn garbage_vec3() -> impl Strategy<Value = Vec3> {
    garbage_quat().prop_map(Quat::xyz)
}

/// Both arm sensors of the simulated ten-link model, with their sides.
pub const ARMS: [(usize, Side); 2] = [(R_UPPER_ARM, Side::Right), (L_UPPER_ARM, Side::Left)];

/// Runs the paper's pipeline on a simulated session: the first N-pose frame,
/// the first T-pose frame of the given arm.
pub fn calibrate_paper(
    session: &Session,
    arm_sensor: usize,
    side: Side,
    seg_from_body_n: Option<&[Quat]>,
) -> Result<PaperCalibration, mimu_calib::CalibError> {
    let arm = PaperArm {
        sensor: arm_sensor,
        side,
        glob_from_arm_t: session.frame(session.phases.tpose.start)[arm_sensor],
    };
    paper_calibration(
        session.config.up_glob,
        arm,
        session.frame(session.phases.npose.start),
        seg_from_body_n,
        &PaperOptions::default(),
    )
}

/// The session calibrated with the robust method.
pub fn robust(session: &Session) -> mimu_calib::Calibration {
    session
        .calibrator(mimu_calib::CalibrationOptions::default())
        .expect("simulated frames are valid")
        .finish(mimu_calib::Method::Robust)
        .expect("calibrates")
}

/// Every simulated sensor on the segment of its name.
pub fn all_sensors() -> Vec<(&'static str, &'static str)> {
    mimu_calib::sim::SEGMENT_NAMES
        .iter()
        .map(|n| (*n, *n))
        .collect()
}

/// The recording a live test calibrates from: the frames it received (in
/// the session's own time) with the session's phase windows, 0.1 s inside
/// each.
pub fn live_recording(
    session: &Session,
    frames: Vec<(f64, Vec<Quat>)>,
) -> mimu_calib::formats::recording::Recording {
    use mimu_calib::Phase;
    use mimu_calib::formats::recording::{PhaseMark, Recording};
    let rate = f64::from(session.config.rate_hz);
    let window = |phase, r: &std::ops::Range<usize>| PhaseMark {
        phase: Some(phase),
        start_s: r.start as f64 / rate + 0.1,
        end_s: r.end as f64 / rate - 0.1,
    };
    let p = &session.phases;
    Recording {
        sensors: mimu_calib::sim::SEGMENT_NAMES
            .iter()
            .map(|n| (*n).to_string())
            .collect(),
        frames,
        phases: vec![
            window(Phase::NPose, &p.npose),
            window(Phase::Raise, &p.raise),
            window(Phase::TPose, &p.tpose),
        ],
        ..Recording::default()
    }
}

/// A recording of the ten simulated sensors, calibrated with the robust
/// method.
pub fn calibrate_recording(
    session: &Session,
    r: &mimu_calib::formats::recording::Recording,
) -> mimu_calib::Calibration {
    let mut cal = mimu_calib::Calibrator::new(
        session.config.up_glob,
        mimu_calib::CalibrationOptions::default(),
    );
    for (i, name) in mimu_calib::sim::SEGMENT_NAMES.iter().enumerate() {
        cal.add_sensor(name, Session::role(i)).expect("distinct");
    }
    r.replay_into(&mut cal).expect("valid frames");
    cal.finish(mimu_calib::Method::Robust).expect("calibrates")
}

/// The heading and every sensor's offset are within `max_deg` of the
/// session's truth.
pub fn assert_near_truth(session: &Session, cal: &mimu_calib::Calibration, max_deg: f64) {
    let t = &session.truth;
    let heading = angle_deg(cal.glob_from_body_n(), t.glob_from_body_n);
    assert!(heading < max_deg, "heading {heading}");
    for (i, s) in cal.sensors().iter().enumerate() {
        let e = angle_deg(s.seg_from_sensor, t.seg_from_sensor[i]);
        assert!(e < max_deg, "{}: {e}", s.name);
    }
}

/// The ten-link model's segments by MVN's names, in the simulator's order.
pub const MVN_TEN_LINK: [&str; 10] = [
    "Pelvis",
    "T8",
    "RightUpperArm",
    "RightForeArm",
    "LeftUpperArm",
    "LeftForeArm",
    "RightUpperLeg",
    "RightLowerLeg",
    "LeftUpperLeg",
    "LeftLowerLeg",
];

/// A simulated session (ten-link, at its rate) as Xsens MVN would export
/// it, named by MVN's segments: the sensors' orientations and specific
/// forces, the true segment orientations, and two model poses.
pub fn mvnx_of_session(session: &Session) -> mimu_calib::formats::mvnx::Mvnx {
    use mimu_calib::formats::mvnx::{Mvnx, MvnxPose};
    use mimu_calib::formats::recording::Recording;
    let rate = f64::from(session.config.rate_hz);
    let names: Vec<String> = MVN_TEN_LINK.iter().map(ToString::to_string).collect();
    let n = session.n_frames();
    let t = |k: usize| k as f64 / rate;
    let sensors = Recording {
        sensors: names.clone(),
        frames: (0..n).map(|k| (t(k), session.frame(k).to_vec())).collect(),
        acc: (0..n).map(|k| session.specific_force(k)).collect(),
        ..Recording::default()
    };
    let segment_orientations = Recording {
        sensors: names.clone(),
        frames: (0..n)
            .map(|k| (t(k), session.truth.glob_from_seg(k).to_vec()))
            .collect(),
        ..Recording::default()
    };
    let poses = vec![
        MvnxPose {
            kind: "identity".into(),
            glob_from_seg: vec![Quat::IDENTITY; 10],
        },
        MvnxPose {
            kind: "tpose".into(),
            glob_from_seg: session
                .truth
                .glob_from_seg(session.phases.tpose.start)
                .to_vec(),
        },
    ];
    Mvnx {
        subject: "simulated <subject> & co".into(),
        configuration: "FullBody".into(),
        frame_rate_hz: rate,
        segments: names,
        poses,
        sensors,
        segment_orientations,
    }
}

/// The angle between two rotations in radians, in f64.
fn angle_rad(a: Quat, b: Quat) -> f64 {
    angle_deg(a, b).to_radians()
}

/// Whether `q` lies on the shorter arc between two rotations one after
/// the other in `values` (a slerp between them: the two angles to it add
/// up to the angle between them, within `tol_rad`), or is one of them.
/// The search starts a little before `*cursor` (frames and values both in
/// time order), then covers all; `*cursor` moves to the pair found.
pub fn on_arc_between(values: &[Quat], q: Quat, cursor: &mut usize, tol_rad: f64) -> bool {
    let on = |k: usize| {
        let (a, b) = (values[k], values[k + 1]);
        angle_rad(a, q) + angle_rad(q, b) <= angle_rad(a, b) + tol_rad
    };
    if values.len() == 1 {
        return angle_rad(values[0], q) <= tol_rad;
    }
    let pairs = values.len().saturating_sub(1);
    let start = cursor.saturating_sub(8).min(pairs);
    let found = (start..pairs.min(start + 64))
        .find(|&k| on(k))
        .or_else(|| (0..pairs).find(|&k| on(k)));
    if let Some(k) = found {
        *cursor = k;
    }
    found.is_some()
}
