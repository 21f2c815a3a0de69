//! Calibrates a simulated session, then runs `apply_batch` over a large
//! simulated recording and prints the segments per second, so that the
//! speed of the run-time path can be seen without criterion.
//!
//! ```text
//! cargo run --release --example throughput            # 100 000 frames of 10 sensors
//! cargo run --release --example throughput -- 1000000
//! ```

use std::time::Instant;

use mimu_calib::sim::{Session, SessionConfig};
use mimu_calib::{CalibrationOptions, Method, Quat};

fn main() -> Result<(), mimu_calib::Error> {
    let n_frames: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(100_000);
    let session = Session::generate(&SessionConfig {
        noise_deg: 0.5,
        movement_s: 10.0,
        ..SessionConfig::default()
    });
    let calibration = session
        .calibrator(CalibrationOptions::default())?
        .finish(Method::Robust)?;
    let n = session.n_sensors;

    // A long recording: the simulated session's frames, over and over.
    let mut frames = Vec::with_capacity(n_frames * n);
    for f in 0..n_frames {
        frames.extend_from_slice(session.frame(f % session.n_frames()));
    }
    let mut body_from_seg = vec![Quat::IDENTITY; frames.len()];

    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        calibration.apply_batch(&frames, &mut body_from_seg)?;
        best = best.min(t.elapsed().as_secs_f64());
    }
    #[allow(clippy::cast_precision_loss)]
    let segments = frames.len() as f64;
    println!(
        "apply_batch: {n_frames} frames x {n} sensors = {} segments in {:.2} ms (best of 5)",
        frames.len(),
        best * 1e3
    );
    println!(
        "  {:.1} M segments/s, {:.2} ns per segment (validation, normalisation and canonical \
         sign included)",
        segments / best / 1e6,
        best / segments * 1e9
    );

    let mut pose = calibration.new_pose();
    let t = Instant::now();
    for frame in frames.chunks_exact(n) {
        calibration.apply(frame, &mut pose)?;
    }
    let dt = t.elapsed().as_secs_f64();
    println!(
        "apply, frame by frame: {:.1} M segments/s, {:.0} ns per frame of {n}",
        segments / dt / 1e6,
        dt / n_frames as f64 * 1e9
    );
    Ok(())
}
