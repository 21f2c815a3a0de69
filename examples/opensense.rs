//! Your own recording, end to end, on OpenSim's OpenSense example data
//! shipped in `tests/data/opensense` (Xsens MTw, the first 2 s: standing
//! still): read the crate's CSV, calibrate with the static method (heading
//! from the pelvis sensor's +z, as OpenSim's IMU Placer does), bind the
//! lower-body skeleton, and write hip, knee and ankle angles as CSV and
//! OpenSim `.mot`, a BVH animation and the saved calibration.
//!
//! ```text
//! cargo run --release --example opensense            # writes into target/opensense/
//! ```

use mimu_calib::formats::angles::AngleTable;
use mimu_calib::formats::bvh::{BvhWriter, Front};
use mimu_calib::formats::recording::{PhaseMark, Recording};
use mimu_calib::joints::LowerBodyAngles;
use mimu_calib::skeleton::Skeleton;
use mimu_calib::{CalibrationOptions, Calibrator, Method, Phase, Vec3};

/// Which sensor is on which segment (OpenSense's names on the crate's).
const ON: [(&str, &str); 7] = [
    ("pelvis_imu", "pelvis"),
    ("femur_r_imu", "r_thigh"),
    ("tibia_r_imu", "r_shank"),
    ("calcn_r_imu", "r_foot"),
    ("femur_l_imu", "l_thigh"),
    ("tibia_l_imu", "l_shank"),
    ("calcn_l_imu", "l_foot"),
];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let file = std::fs::File::open(root.join("tests/data/opensense/orientations_0_2s.csv"))?;
    let mut recording = Recording::read_samples(file)?;
    println!(
        "{} sensors, {} frames",
        recording.sensors.len(),
        recording.frames.len()
    );

    // Xsens's world is z up; the subject stands still: the static method.
    let mut calibrator = Calibrator::new(Vec3::Z, CalibrationOptions::default());
    calibrator.add_sensors(&recording.sensors, "pelvis_imu")?; // pelvis_imu: the reference
    recording.phases = vec![PhaseMark::of(Phase::NPose, 0.0, 2.0)];
    recording.replay_into(&mut calibrator)?; // sensors matched by name
    let calibration = calibrator.finish(Method::Static {
        forward_in_reference: Vec3::Z,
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

    let out = root.join("target/opensense");
    let out = out.as_path();
    std::fs::create_dir_all(out)?;
    let (mut csv, mut mot) = (String::new(), String::new());
    angles.write_csv(&mut csv)?;
    angles.write_mot(&mut mot, "opensense standing")?;
    std::fs::write(out.join("angles.csv"), csv)?;
    std::fs::write(out.join("angles.mot"), mot)?;
    std::fs::write(out.join("motion.bvh"), motion)?;
    std::fs::write(out.join("calibration.json"), calibration.to_json()?)?;
    let knee = angles
        .columns
        .iter()
        .position(|c| c == "r_knee_flexion_deg")
        .unwrap_or(0);
    let (lo, hi) = angles
        .rows
        .iter()
        .map(|(_, v)| v[knee])
        .fold((f32::MAX, f32::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
    println!("right knee flexion while standing: {lo:.2} to {hi:.2} degrees");
    println!(
        "wrote angles.csv, angles.mot, motion.bvh and calibration.json into {}",
        out.display()
    );
    Ok(())
}
