//! Your own recording, when every sensor has its own timestamps: x-io's
//! x-IMU3 lower-body log (IMU-Mocap example), first 3 s, shipped in
//! `tests/data/ximu3` in the devices' own folder layout. Resampled onto one
//! 50 Hz clock, calibrated with the static method over the standing start
//! (the pelvis sensor's -z points forward in this log; up is checked
//! against the accelerometers), bound to the lower-body skeleton, and
//! written out as hip, knee and ankle angles (CSV and OpenSim `.mot`) and a
//! BVH.
//!
//! ```text
//! cargo run --release --example ximu3            # writes into target/ximu3/
//! ```

use mimu_calib::formats::angles::AngleTable;
use mimu_calib::formats::bvh::{BvhWriter, Front};
use mimu_calib::formats::{recording::PhaseMark, ximu3::read_ximu3_dir};
use mimu_calib::joints::LowerBodyAngles;
use mimu_calib::resample::ResampleOptions;
use mimu_calib::skeleton::Skeleton;
use mimu_calib::world::World;
use mimu_calib::{CalibrationOptions, Calibrator, Method, Phase, Vec3};

/// Which sensor is on which segment (x-io's names on the crate's).
const ON: [(&str, &str); 7] = [
    ("pelvis", "pelvis"),
    ("Right Upper Leg", "r_thigh"),
    ("Right Lower Leg", "r_shank"),
    ("Right Foot", "r_foot"),
    ("Left Upper Leg", "l_thigh"),
    ("Left Lower Leg", "l_shank"),
    ("Left Foot", "l_foot"),
];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    // the devices' own folders: orientations, and accelerations for the up check
    let dir = root.join("tests/data/ximu3/logged_lower_body");
    let mut recording = read_ximu3_dir(&dir, 50.0, ResampleOptions::default())?;
    println!(
        "{} sensors, {} frames at 50 Hz",
        recording.sensors.len(),
        recording.frames.len()
    );

    // x-io's world is north-west-up. The log starts standing still for 1.3 s.
    let mut calibrator = Calibrator::in_world(World::Nwu, CalibrationOptions::default())?;
    calibrator.add_sensors(&recording.sensors, "pelvis")?; // pelvis: the reference
    recording.phases = vec![PhaseMark::of(Phase::NPose, 0.0, 1.2)];
    recording.replay_into(&mut calibrator)?; // by name; up checked against gravity
    let calibration = calibrator.finish(Method::Static {
        forward_in_reference: Vec3::NEG_Z,
    })?;
    println!("{}", calibration.report());

    let rig = Skeleton::lower_body_for_height(1.75)?.bind(&calibration, &ON)?;
    let angles = AngleTable::of_recording::<LowerBodyAngles>(&calibration, &rig, &recording)?;
    // facing +z: Blender's default import shows the subject from the front
    let mut motion = String::new();
    BvhWriter::new(rig.skeleton(), Front::PlusZ).write_recording(
        &mut motion,
        &calibration,
        &rig,
        &recording,
        Vec3::new(0.0, 0.93, 0.0),
    )?;

    let out = root.join("target/ximu3");
    std::fs::create_dir_all(&out)?;
    let (mut csv, mut mot) = (String::new(), String::new());
    angles.write_csv(&mut csv)?;
    angles.write_mot(&mut mot, "x-IMU3 lower body")?;
    std::fs::write(out.join("angles.csv"), csv)?;
    std::fs::write(out.join("angles.mot"), mot)?;
    std::fs::write(out.join("motion.bvh"), motion)?;
    for joint in [
        "r_hip_flexion_deg",
        "r_knee_flexion_deg",
        "r_ankle_dorsiflexion_deg",
    ] {
        let i = angles.columns.iter().position(|c| c == joint).unwrap_or(0);
        let (lo, hi) = angles
            .rows
            .iter()
            .map(|(_, v)| v[i])
            .fold((f32::MAX, f32::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
        println!("{joint}: {lo:.1} to {hi:.1}");
    }
    println!(
        "wrote angles.csv, angles.mot and motion.bvh into {}",
        out.display()
    );
    Ok(())
}
