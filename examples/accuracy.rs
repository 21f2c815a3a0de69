//! Monte Carlo accuracy of the calibration methods on seeded simulated
//! sessions with realistic faults: per-sample noise, arms raised a little in
//! front of the frontal plane (each arm its own amount), a tilted raise
//! plane, and a trunk turn while raising the arms.
//!
//! ```text
//! cargo run --release --example accuracy            # 300 sessions
//! cargo run --release --example accuracy -- 1000    # or any number
//! ```
//!
//! Prints, per method, the median and 95th percentile of the heading error
//! and of the sensor-to-segment offset error, in degrees.

use mimu_calib::rotation::angle_between_rad;
use mimu_calib::sim::{PELVIS, Session, SessionConfig};
use mimu_calib::{CalibrationOptions, Method, Vec3};

/// Noise alone, or every fault of [`SessionConfig::realistic`].
fn config(seed: u64, faults: bool) -> SessionConfig {
    if faults {
        SessionConfig::realistic(seed)
    } else {
        SessionConfig {
            seed,
            up_glob: if seed.is_multiple_of(2) {
                Vec3::Y
            } else {
                Vec3::Z
            },
            noise_deg: 0.5,
            ..SessionConfig::default()
        }
    }
}

fn percentile(sorted: &[f32], p: f32) -> f32 {
    if sorted.is_empty() {
        return f32::NAN;
    }
    #[allow(
        clippy::cast_precision_loss,
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss
    )]
    let i = ((sorted.len() - 1) as f32 * p).round() as usize;
    sorted[i]
}

struct Tally {
    label: &'static str,
    heading: Vec<f32>,
    offset: Vec<f32>,
    failed: usize,
}

impl Tally {
    fn new(label: &'static str) -> Self {
        Self {
            label,
            heading: Vec::new(),
            offset: Vec::new(),
            failed: 0,
        }
    }
}

fn run(n: u64, faults: bool) -> Result<[Tally; 3], mimu_calib::Error> {
    let mut tallies = [
        Tally::new("Paper (right arm)"),
        Tally::new("Robust"),
        Tally::new("Static (pelvis axis known)"),
    ];
    for seed in 0..n {
        let session = Session::generate(&config(seed, faults));
        let truth = &session.truth;
        let calibrator = session.calibrator(CalibrationOptions::default())?;
        // The static method is given the pelvis sensor's true forward axis,
        // as if the sensor had been strapped on with a known orientation.
        let forward_in_reference = truth.seg_from_sensor[PELVIS].inverse() * Vec3::X;
        let methods = [
            Method::Paper,
            Method::Robust,
            Method::Static {
                forward_in_reference,
            },
        ];
        for (tally, method) in tallies.iter_mut().zip(methods) {
            match calibrator.finish(method) {
                Ok(cal) => {
                    tally.heading.push(
                        angle_between_rad(cal.glob_from_body_n(), truth.glob_from_body_n)
                            .to_degrees(),
                    );
                    for (s, t) in cal.sensors().iter().zip(&truth.seg_from_sensor) {
                        tally
                            .offset
                            .push(angle_between_rad(s.seg_from_sensor, *t).to_degrees());
                    }
                }
                Err(e) => {
                    if std::env::var_os("ACCURACY_VERBOSE").is_some() {
                        eprintln!("seed {seed}, {}: {e}", tally.label);
                    }
                    tally.failed += 1;
                }
            }
        }
    }
    for t in &mut tallies {
        t.heading.sort_by(f32::total_cmp);
        t.offset.sort_by(f32::total_cmp);
    }
    Ok(tallies)
}

fn print_table(tallies: &[Tally]) {
    println!("| method | heading median | heading p95 | offset median | offset p95 | failed |");
    println!("|---|---:|---:|---:|---:|---:|");
    for t in tallies {
        println!(
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {} |",
            t.label,
            percentile(&t.heading, 0.5),
            percentile(&t.heading, 0.95),
            percentile(&t.offset, 0.5),
            percentile(&t.offset, 0.95),
            t.failed
        );
    }
}

fn main() -> Result<(), mimu_calib::Error> {
    let n: u64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(300);
    println!(
        "{n} seeded simulated sessions per table, ten sensors with random mountings and heading, \
         y-up and z-up worlds,\n2 s N-pose, 1.5 s raise, 2 s T-pose at 100 Hz; errors in degrees, \
         offsets over all ten sensors of every session.\n"
    );
    println!("Noise only (0.5 deg RMS per sample):\n");
    print_table(&run(n, false)?);
    println!(
        "\nNoise, each arm raised 0-10 deg in front of the frontal plane, raise plane tilted \
         +-15 deg,\ntrunk turned +-10 deg during the raise, arms raised 80-95 deg:\n"
    );
    print_table(&run(n, true)?);
    Ok(())
}
