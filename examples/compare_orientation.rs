//! A recording's own orientations against VQF's from its raw samples, in
//! one command: how far the sensor's fusion and VQF agree, sensor by
//! sensor.
//!
//! ```text
//! cargo run --release --example compare_orientation -- tests/data/ximu3/whole_log vqf9d
//! cargo run --release --example compare_orientation -- tests/data/ximu3/whole_log vqf6d
//! ```
//!
//! The path is any recording [`open`] reads that has both (the crate's
//! CSV with `w,x,y,z` and `gx,gy,gz` columns, Xsens exports with `Quat_*`
//! and `Gyr_*`, an x-IMU3 log with `Quaternion.csv` and `Inertial.csv`);
//! the source is `vqf9d` (the default) or `vqf6d`.
//!
//! The two are in different worlds (x-io's north-west-up, VQF's
//! east-north-up; VQF 6D's heading is the sensor's own), so each frame's
//! `world_fused_from_world_recorded = q_fused * q_recorded^-1` is what is
//! compared: where both are right it is one turn about the vertical for
//! the whole recording. Its tilt is the two's disagreement on the
//! inclination; the spread of its heading (its range, after the first
//! `SETTLE_S` seconds) is their disagreement on the heading, drift
//! included.

use mimu_calib::Quat;
use mimu_calib::formats::open::{OpenOptions, open};
use mimu_calib::formats::recording::OrientationSource;

/// The seconds left out at the start, while VQF's magnetic heading
/// settles.
const SETTLE_S: f64 = 2.0;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().map_or_else(
        || std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ximu3/whole_log"),
        std::path::PathBuf::from,
    );
    let source: OrientationSource = args.next().as_deref().unwrap_or("vqf9d").parse()?;
    let recorded = open(
        &path,
        &OpenOptions::with_orientation(OrientationSource::Recorded),
    )?;
    let fused = open(&path, &OpenOptions::with_orientation(source))?;
    let order = fused.order_of(
        &recorded
            .sensors
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    )?;
    println!(
        "{}: recorded against {source}, {} frames, from {SETTLE_S} s",
        path.display(),
        recorded.frames.len()
    );
    println!(
        "{:<18} {:>12} {:>12} {:>14} {:>14}",
        "sensor", "tilt rms", "tilt max", "heading range", "heading offset"
    );
    for (i, name) in recorded.sensors.iter().enumerate() {
        let mut tilts = Vec::new();
        let mut headings = Vec::new();
        // frames of both at the same time (the same clock: each reader's
        // grid starts at the first sample)
        let mut j = 0;
        for (t, frame) in &recorded.frames {
            while j < fused.frames.len() && fused.frames[j].0 < t - 1e-6 {
                j += 1;
            }
            let Some((tf, other)) = fused.frames.get(j) else {
                break;
            };
            if (tf - t).abs() > 1e-6 || *t < recorded.frames[0].0 + SETTLE_S {
                continue;
            }
            let relative = (other[order[i]] * frame[i].inverse()).normalize();
            let (tilt, heading) = tilt_and_heading(relative);
            tilts.push(tilt);
            headings.push(heading);
        }
        if headings.is_empty() {
            println!("{name:<18} no frames at the same times");
            continue;
        }
        #[allow(clippy::cast_precision_loss)]
        let rms = (tilts.iter().map(|t| t * t).sum::<f64>() / tilts.len() as f64).sqrt();
        let max = tilts.iter().copied().fold(0.0, f64::max);
        let (lo, hi) = headings
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &h| (a.min(h), b.max(h)));
        println!(
            "{name:<18} {rms:>10.2} deg {max:>8.2} deg {:>10.2} deg {:>10.1} deg",
            hi - lo,
            headings[0]
        );
    }
    for note in &fused.notes {
        println!("note: {note}");
    }
    Ok(())
}

/// A world-to-world rotation's tilt (the angle its vertical leans,
/// degrees) and heading (its turn about the vertical, degrees, unwrapped
/// near 0 for small turns).
fn tilt_and_heading(q: Quat) -> (f64, f64) {
    let up = q * mimu_calib::Vec3::Z;
    let tilt = f64::from(up.z.clamp(-1.0, 1.0).acos()).to_degrees();
    // the swing that takes the tilt out, then the twist about z that is left
    let swing = Quat::from_rotation_arc(mimu_calib::Vec3::Z, up);
    let twist = swing.inverse() * q;
    let heading = 2.0 * f64::from(twist.z).atan2(f64::from(twist.w));
    let heading = heading.to_degrees();
    (tilt, (heading + 180.0).rem_euclid(360.0) - 180.0)
}
