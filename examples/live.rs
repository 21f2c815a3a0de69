//! The paper's live system in a terminal: sensor boards stream over UDP,
//! their clocks are synchronised, frames are assembled, the person is
//! guided through N-pose and T-pose, the quality report says what to redo,
//! and joint angles stream live; optionally everything is recorded to CSV.
//!
//! ```text
//! cargo run --release --example live -- --simulate 10            # ten simulated boards on loopback
//! cargo run --release --example live -- --simulate 10 --record session.csv
//! cargo run --release --example live                             # real boards, UDP port 5555 on loopback
//! cargo run --release --example live -- --bind 0.0.0.0 --port 5555
//! ```
//!
//! Real boards: ten, with sensor ids 0 to 9 in the order `pelvis`,
//! `thorax`, `r_upper_arm`, `r_forearm`, `l_upper_arm`, `l_forearm`,
//! `r_thigh`, `r_shank`, `l_thigh`, `l_shank`, speaking `mimu_calib::wire`. Ctrl-C stops cleanly; the
//! recording is complete on disk.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use mimu_calib::joints::TenLinkAngles;
use mimu_calib::live::{BoardSim, Host, spawn_simulated_board};
use mimu_calib::record::{PhaseMark, Recording};
use mimu_calib::sim::{N_SEGMENTS, SEGMENT_NAMES, Session, SessionConfig};
use mimu_calib::skeleton::{Rig, Skeleton, SkeletonPose};
use mimu_calib::{Calibration, CalibrationOptions, Calibrator, Method, Phase, Pose, Quat, Vec3};

struct Args {
    simulate: Option<usize>,
    bind: String,
    port: u16,
    record: Option<String>,
}

fn args() -> Result<Args, String> {
    let mut a = Args {
        simulate: None,
        bind: "127.0.0.1".into(),
        port: 5555,
        record: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        match flag.as_str() {
            "--simulate" => {
                a.simulate = Some(value()?.parse().map_err(|e| format!("--simulate: {e}"))?);
            }
            "--bind" => a.bind = value()?,
            "--port" => a.port = value()?.parse().map_err(|e| format!("--port: {e}"))?,
            "--record" => a.record = Some(value()?),
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok(a)
}

/// The script: (phase, prompt, seconds), in the order the person does them.
const SCRIPT: [(Option<Phase>, &str, f64); 4] = [
    (
        Some(Phase::NPose),
        "N-pose: stand still, arms along the body, palms on the thighs",
        3.0,
    ),
    (
        Some(Phase::Raise),
        "raise both arms sideways to a T-pose",
        1.5,
    ),
    (
        Some(Phase::TPose),
        "T-pose: hold still, arms straight out, thumbs forward",
        3.0,
    ),
    (None, "move freely", 6.0),
];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = args()?;
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))?;

    let addr = if args.simulate.is_some() {
        "127.0.0.1:0".to_string()
    } else {
        format!("{}:{}", args.bind, args.port)
    };
    let mut host = Host::bind(&addr, N_SEGMENTS, 100.0, 0.06)?;
    println!("listening on {}", host.local_addr()?);
    let lead_in = Duration::from_secs(1); // clocks sync while the person gets ready

    if let Some(n) = args.simulate {
        if n != N_SEGMENTS {
            return Err(
                format!("--simulate takes {N_SEGMENTS}: the ten-link model's boards").into(),
            );
        }
        // The simulated person follows the script.
        let session = Arc::new(Session::generate(&SessionConfig {
            seed: 42,
            noise_deg: 0.3,
            npose_s: SCRIPT[0].2 as f32,
            raise_s: SCRIPT[1].2 as f32,
            tpose_s: SCRIPT[2].2 as f32,
            movement_s: SCRIPT[3].2 as f32,
            right_arm_swing_deg: 4.0,
            left_arm_swing_deg: 3.0,
            ..SessionConfig::default()
        }));
        for i in 0..N_SEGMENTS {
            let sim = BoardSim {
                offset_s: 100.0 * (i as f64 + 1.0),
                drift_ppm: 20.0 - 5.0 * i as f64,
                jitter_ms: 1.0,
                lose_every: 97,
            };
            spawn_simulated_board(
                u16::try_from(i)?,
                Arc::clone(&session),
                sim,
                host.local_addr()?,
                host.epoch(),
                lead_in,
            )?;
        }
        println!(
            "{N_SEGMENTS} simulated boards started (own clocks, drift, jitter, 1% packet loss)"
        );
    }

    let mut recording = Recording {
        sensors: SEGMENT_NAMES.iter().map(|n| (*n).to_string()).collect(),
        ..Recording::default()
    };
    // The simulator's world is y-up; the BNO055's is z-up.
    let up_glob = if args.simulate.is_some() {
        Vec3::Y
    } else {
        Vec3::Z
    };
    let mut calibrator = Calibrator::new(up_glob, CalibrationOptions::default());
    for (i, name) in SEGMENT_NAMES.iter().enumerate() {
        calibrator.add_sensor(name, Session::role(i))?;
    }
    let mut frame = vec![Quat::IDENTITY; N_SEGMENTS];
    let mut phase_start = lead_in.as_secs_f64();
    let mut calibration: Option<(Calibration, Rig, Pose, SkeletonPose)> = None;
    let mut last_status = Instant::now();

    'script: for (phase, prompt, seconds) in SCRIPT {
        println!("\n>> {prompt} ({seconds:.1} s)");
        let (start, end) = (phase_start, phase_start + seconds);
        recording.phases.push(PhaseMark {
            phase,
            start_s: start,
            end_s: end,
        });
        if let Some(p) = phase {
            calibrator.begin(p);
        }
        let mut previous: Option<Vec<Quat>> = None;
        loop {
            if stop.load(Ordering::SeqCst) {
                break 'script;
            }
            host.poll_until(Instant::now() + Duration::from_millis(5))?;
            while let Some(t_us) = host.next_frame(&mut frame) {
                let t = t_us / 1e6;
                recording.frames.push((t, frame.clone()));
                // 0.1 s margins: the person settles into and out of each pose
                if phase.is_some() && t > start + 0.1 && t < end - 0.1 {
                    calibrator.push(&frame)?;
                }
                if let (None, Some((cal, rig, pose, body))) = (phase, calibration.as_mut()) {
                    cal.apply(&frame, pose)?;
                    rig.solve(pose, Vec3::ZERO, body)?;
                    let a = TenLinkAngles::from_pose(rig.skeleton(), body)?;
                    print!(
                        "\r  knee flexion R {:6.1} L {:6.1} | hip flexion R {:6.1} L {:6.1} | shoulder elevation R {:6.1} L {:6.1} | trunk flexion {:5.1}   ",
                        a.r_knee.flexion_deg,
                        a.l_knee.flexion_deg,
                        a.r_hip.flexion_deg,
                        a.l_hip.flexion_deg,
                        a.r_shoulder.elevation_deg,
                        a.l_shoulder.elevation_deg,
                        a.lumbar.flexion_deg
                    );
                }
                if t >= end {
                    break;
                }
                previous = previous.or_else(|| Some(frame.clone()));
            }
            let now_s = host.now_us() / 1e6;
            if phase.is_some() && last_status.elapsed() > Duration::from_millis(1000) {
                last_status = Instant::now();
                let still = previous.as_ref().map_or(0.0, |p| {
                    p.iter()
                        .zip(&frame)
                        .map(|(a, b)| f64::from(a.angle_between(*b)).to_degrees())
                        .fold(0.0, f64::max)
                });
                let ok = (0..N_SEGMENTS)
                    .filter(|&i| host.status(i).is_ok_and(|s| s.age_s < 0.2))
                    .count();
                println!(
                    "   {:4.1} s left | {ok}/{N_SEGMENTS} sensors live | {}",
                    (end - now_s).max(0.0),
                    if still < 2.0 { "still" } else { "moving" }
                );
                previous = Some(frame.clone());
            }
            if now_s >= end + 0.1 {
                break;
            }
        }
        phase_start = end;
        if phase == Some(Phase::TPose) {
            match calibrator.finish(Method::Robust) {
                Ok(cal) => {
                    println!("\n{}", cal.report());
                    let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
                    let rig = Skeleton::paper_ten_link().bind(&cal, &pairs)?;
                    let (pose, body) = (cal.new_pose(), rig.new_skeleton_pose());
                    calibration = Some((cal, rig, pose, body));
                }
                Err(e) => {
                    println!("\ncalibration failed: {e}");
                    println!("redo the N-pose and the T-pose (run again)");
                    break 'script;
                }
            }
        }
    }
    println!();
    for (i, name) in SEGMENT_NAMES.iter().enumerate() {
        let s = host.status(i)?;
        println!(
            "  {:<12} {:5.1} Hz  received {:5}  lost {:3}  late {:3}  clock {}",
            name,
            s.rate_hz,
            s.received,
            s.lost,
            s.late,
            if s.synced { "synced" } else { "not synced" }
        );
    }
    if let Some(path) = args.record {
        recording.write_samples(std::fs::File::create(&path)?)?;
        let phases = format!("{path}.phases.csv");
        recording.write_phases(std::fs::File::create(&phases)?)?;
        println!(
            "recorded {} frames to {path} and {phases}",
            recording.frames.len()
        );
    }
    Ok(())
}
