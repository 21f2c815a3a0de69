//! Simulates a ten-sensor N-pose / T-pose session, calibrates it with the
//! paper's pipeline, and prints the body heading and every sensor's offset
//! with its error against the simulator's truth.
//!
//! ```text
//! cargo run --release --example quickstart
//! ```

use mimu_calib::rotation::angle_between_rad;
use mimu_calib::sim::{PELVIS, R_UPPER_ARM, SEGMENT_NAMES, Session, SessionConfig};
use mimu_calib::{PaperArm, PaperOptions, Quat, Side, Vec3, paper_calibration};

fn fmt_quat(q: Quat) -> String {
    format!("{:+.4} {:+.4} {:+.4} {:+.4}", q.w, q.x, q.y, q.z)
}

fn main() -> Result<(), mimu_calib::Error> {
    // A z-up world (BNO055's), a random heading and random sensor mountings,
    // 0.3 degree of noise per sample, the arms raised in a plane tilted 8
    // degrees forward.
    let config = SessionConfig {
        seed: 2024,
        up_glob: Vec3::Z,
        noise_deg: 0.3,
        raise_tilt_deg: 8.0,
        ..SessionConfig::default()
    };
    let session = Session::generate(&config);
    let truth = &session.truth;

    // The paper: the first N-pose frame, the right arm's first T-pose reading.
    let n_frame = session.frame(session.phases.npose.start);
    let arm = PaperArm {
        sensor: R_UPPER_ARM,
        side: Side::Right,
        glob_from_arm_t: session.frame(session.phases.tpose.start)[R_UPPER_ARM],
    };
    let cal = paper_calibration(config.up_glob, arm, n_frame, None, &PaperOptions::default())?;

    let forward = cal.glob_from_body_n * Vec3::X;
    let true_forward = truth.glob_from_body_n * Vec3::X;
    println!("mimu-calib quickstart: the paper's N/T-pose calibration on a simulated session");
    println!(
        "  world up {:?}, {} sensors, {} frames at {} Hz, noise {} deg",
        config.up_glob,
        session.n_sensors,
        session.n_frames(),
        config.rate_hz,
        config.noise_deg
    );
    println!(
        "  arm rotation N->T {:.1} deg; raw forward axis {:+.1} deg above horizontal",
        cal.arm_rotation_deg, cal.forward_elevation_deg
    );
    println!(
        "  body heading: forward ({:+.4}, {:+.4}, {:+.4}), truth ({:+.4}, {:+.4}, {:+.4}), error {:.3} deg",
        forward.x,
        forward.y,
        forward.z,
        true_forward.x,
        true_forward.y,
        true_forward.z,
        angle_between_rad(cal.glob_from_body_n, truth.glob_from_body_n).to_degrees()
    );
    println!();
    println!(
        "  {:<12} {:<31} {:<31} {:>9}",
        "sensor", "seg_from_sensor (w x y z)", "truth (w x y z)", "error deg"
    );
    let mut worst: f32 = 0.0;
    for (i, name) in SEGMENT_NAMES.iter().enumerate() {
        let err = angle_between_rad(cal.seg_from_sensor[i], truth.seg_from_sensor[i]).to_degrees();
        worst = worst.max(err);
        let tag = match i {
            PELVIS => " (reference)",
            R_UPPER_ARM => " (arm)",
            _ => "",
        };
        println!(
            "  {:<12} {:<31} {:<31} {:>9.3}{}",
            name,
            fmt_quat(cal.seg_from_sensor[i]),
            fmt_quat(truth.seg_from_sensor[i]),
            err,
            tag
        );
    }
    println!();
    println!(
        "  worst offset error {worst:.3} deg (single samples: the error is the per-sample noise, \
         passed through)"
    );
    Ok(())
}
