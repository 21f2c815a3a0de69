//! Simulates a ten-sensor N-pose / T-pose session, calibrates it with the
//! robust method (and, for comparison, with the paper's single-sample
//! method), and prints the quality report, the body heading and every
//! sensor's offset with its error against the simulator's truth.
//!
//! ```text
//! cargo run --release --example quickstart
//! ```

use mimu_calib::rotation::angle_between_rad;
use mimu_calib::sim::{Session, SessionConfig};
use mimu_calib::{Calibration, CalibrationOptions, Method, Quat, Vec3};

fn fmt_quat(q: Quat) -> String {
    format!("{:+.4} {:+.4} {:+.4} {:+.4}", q.w, q.x, q.y, q.z)
}

fn heading_error_deg(cal: &Calibration, session: &Session) -> f32 {
    angle_between_rad(cal.glob_from_body_n(), session.truth.glob_from_body_n).to_degrees()
}

fn main() -> Result<(), mimu_calib::Error> {
    // A z-up world (BNO055's), random heading and sensor mountings, and a
    // person as people are: 0.5 degree of noise per sample, arms raised a
    // little in front of the body (right 6, left 2 degrees), the raise
    // plane tilted 8 degrees, and the trunk turning 7 degrees meanwhile.
    let config = SessionConfig {
        seed: 2024,
        up_glob: Vec3::Z,
        noise_deg: 0.5,
        right_arm_swing_deg: 6.0,
        left_arm_swing_deg: 2.0,
        raise_tilt_deg: 8.0,
        trunk_turn_deg: 7.0,
        ..SessionConfig::default()
    };
    let session = Session::generate(&config);
    let truth = &session.truth;

    // The session's sensors, phases and frames, ready to finish (see
    // `Calibrator` for building one by hand).
    let calibrator = session.calibrator(CalibrationOptions::default())?;
    let robust = calibrator.finish(Method::Robust)?;
    let paper = calibrator.finish(Method::Paper)?;

    println!("mimu-calib quickstart: a simulated ten-sensor N-pose / T-pose session");
    println!(
        "  world up {:?}, {} sensors, {} frames at {} Hz\n",
        config.up_glob,
        session.n_sensors,
        session.n_frames(),
        config.rate_hz
    );
    println!(
        "  the person raised the right arm {} deg and the left {} deg in front of the body,\n  \
         the raise plane tilted {} deg, the trunk turning {} deg meanwhile\n",
        config.right_arm_swing_deg,
        config.left_arm_swing_deg,
        config.raise_tilt_deg,
        config.trunk_turn_deg
    );
    println!("{}\n", robust.report());

    let forward = robust.glob_from_body_n() * Vec3::X;
    let true_forward = truth.glob_from_body_n * Vec3::X;
    println!(
        "body forward (world): ({:+.4}, {:+.4}, {:+.4}), truth ({:+.4}, {:+.4}, {:+.4})",
        forward.x, forward.y, forward.z, true_forward.x, true_forward.y, true_forward.z
    );
    println!(
        "heading error: robust {:.2} deg, paper {:.2} deg\n",
        heading_error_deg(&robust, &session),
        heading_error_deg(&paper, &session)
    );
    println!(
        "  {:<12} {:<31} {:<31} {:>10} {:>10}",
        "sensor", "seg_from_sensor (w x y z)", "truth (w x y z)", "robust deg", "paper deg"
    );
    for (i, s) in robust.sensors().iter().enumerate() {
        let t = truth.seg_from_sensor[i];
        println!(
            "  {:<12} {:<31} {:<31} {:>10.2} {:>10.2}",
            s.name,
            fmt_quat(s.seg_from_sensor),
            fmt_quat(t),
            angle_between_rad(s.seg_from_sensor, t).to_degrees(),
            angle_between_rad(paper.sensors()[i].seg_from_sensor, t).to_degrees(),
        );
    }
    println!(
        "\nThe robust error left is half the difference of the two arms' forward swings \
         printed above ((6 - 2) / 2 = 2 deg):\nno arm-based method can see it. The paper's \
         method also takes in the trunk's turn and the noise of single samples."
    );
    Ok(())
}
