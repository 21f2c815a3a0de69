//! The paper's live system in a terminal: sensor boards stream over UDP,
//! their clocks are synchronised, frames are assembled, the person is
//! guided through N-pose and T-pose, the quality report says what to redo,
//! and joint angles stream live until Ctrl-C; optionally everything is
//! recorded to CSV as it arrives.
//!
//! ```text
//! cargo run --release --example live -- --simulate 10            # ten simulated boards on loopback
//! cargo run --release --example live -- --simulate 10 --record session.csv
//! cargo run --release --example live                             # real boards, UDP port 5555 on loopback
//! cargo run --release --example live -- --bind 0.0.0.0 --port 5555
//! cargo run --release --example live -- --help
//! ```
//!
//! Real boards: ten, with board ids 0 to 9 in the order `pelvis`,
//! `thorax`, `r_upper_arm`, `r_forearm`, `l_upper_arm`, `l_forearm`,
//! `r_thigh`, `r_shank`, `l_thigh`, `l_shank`, speaking
//! `mimu_calib::live::wire` (version 2). Ctrl-C stops cleanly (exit 0) at
//! any moment; the recording is complete on disk, and a `kill -9` loses at
//! most its last half second.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use mimu_calib::joints::TenLinkAngles;
use mimu_calib::live::host::Host;
use mimu_calib::live::receiver::{BoardState, ReceiverOptions};
use mimu_calib::live::recording::{PhaseMark, Recorder};
use mimu_calib::live::sim::{BoardSim, spawn_simulated_board};
use mimu_calib::sim::{N_SEGMENTS, SEGMENT_NAMES, Session, SessionConfig};
use mimu_calib::skeleton::{Rig, Skeleton, SkeletonPose};
use mimu_calib::{Calibration, CalibrationOptions, Calibrator, Method, Phase, Pose, Vec3};

const HELP: &str = "\
mimu live example: the paper's live calibration system in a terminal

usage: cargo run --release --example live -- [options]

options:
  --simulate 10     ten simulated boards on loopback (no hardware needed)
  --bind ADDR       the address to listen on (default 127.0.0.1, loopback;
                    real boards on the network need 0.0.0.0)
  --port PORT       the UDP port (default 5555, the paper's)
  --record FILE     stream every frame to FILE and the phases to
                    FILE.phases.csv as they arrive
  --help            this text

Ctrl-C stops at any moment, exit status 0, with the recording complete.";

struct Args {
    simulate: Option<usize>,
    bind: String,
    port: u16,
    record: Option<String>,
}

fn args() -> Result<Option<Args>, String> {
    let mut a = Args {
        simulate: None,
        bind: "127.0.0.1".into(),
        port: 5555,
        record: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || {
            it.next()
                .ok_or(format!("{flag} needs a value (see --help)"))
        };
        match flag.as_str() {
            "--help" | "-h" => return Ok(None),
            "--simulate" => {
                a.simulate = Some(value()?.parse().map_err(|e| format!("--simulate: {e}"))?);
            }
            "--bind" => a.bind = value()?,
            "--port" => a.port = value()?.parse().map_err(|e| format!("--port: {e}"))?,
            "--record" => a.record = Some(value()?),
            other => return Err(format!("unknown argument {other} (see --help)")),
        }
    }
    Ok(Some(a))
}

/// The script: (phase, prompt, seconds), in the order the person does them.
const SCRIPT: [(Phase, &str, f64); 3] = [
    (
        Phase::NPose,
        "N-pose: stand still, arms along the body, palms on the thighs",
        3.0,
    ),
    (Phase::Raise, "raise both arms sideways to a T-pose", 1.5),
    (
        Phase::TPose,
        "T-pose: hold still, arms straight out, thumbs forward",
        3.0,
    ),
];

fn main() {
    let code = match run() {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            1
        }
    };
    std::process::exit(code);
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = match args() {
        Ok(Some(a)) => a,
        Ok(None) => {
            println!("{HELP}");
            return Ok(());
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    // Every Ctrl-C only sets the flag: the loop ends, the recording closes.
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))?;

    let addr = if args.simulate.is_some() {
        "127.0.0.1:0".to_string()
    } else {
        format!("{}:{}", args.bind, args.port)
    };
    let ids: Vec<u16> = (0..N_SEGMENTS as u16).collect();
    let mut host = Host::bind(&addr, &ids, ReceiverOptions::default())?;
    println!(
        "listening on {} for boards 0-9 (Ctrl-C to stop)",
        host.local_addr()?
    );

    let mut boards = Vec::new();
    let mut schedule = None;
    if let Some(n) = args.simulate {
        if n != N_SEGMENTS {
            return Err(
                format!("--simulate takes {N_SEGMENTS}: the ten-link model's boards").into(),
            );
        }
        let lead_in = 1.0; // the boards come up and their clocks sync first
        let session = Arc::new(Session::generate(&SessionConfig {
            seed: 42,
            noise_deg: 0.3,
            npose_s: (lead_in + SCRIPT[0].2) as f32,
            raise_s: SCRIPT[1].2 as f32,
            tpose_s: (SCRIPT[2].2 + 0.5) as f32,
            movement_s: 600.0,
            right_arm_swing_deg: 4.0,
            left_arm_swing_deg: 3.0,
            ..SessionConfig::default()
        }));
        // The simulated person keeps to its own timeline: the script follows it.
        let rate = f64::from(session.config.rate_hz);
        let p = &session.phases;
        let window = |r: &std::ops::Range<usize>, margin: f64| {
            (r.start as f64 / rate + margin, r.end as f64 / rate - margin)
        };
        schedule = Some([
            (lead_in, window(&p.npose, 0.2).1),
            window(&p.raise, 0.0),
            window(&p.tpose, 0.2),
        ]);
        for i in 0..N_SEGMENTS {
            let sim = BoardSim {
                offset_s: 100.0 * (i as f64 + 1.0),
                drift_ppm: 20.0 - 5.0 * i as f64,
                jitter_ms: 1.0,
                lose_every: 97,
            };
            boards.push(spawn_simulated_board(
                u16::try_from(i)?,
                Arc::clone(&session),
                sim,
                host.local_addr()?,
                host.epoch(),
                Duration::ZERO,
                Arc::clone(&stop),
            )?);
        }
        println!(
            "{N_SEGMENTS} simulated boards started (own clocks, drift, jitter, 1% packet loss)"
        );
    }
    let mut recorder = match &args.record {
        Some(path) => Some(Recorder::create(path, &SEGMENT_NAMES)?),
        None => None,
    };
    let up_glob = if args.simulate.is_some() {
        Vec3::Y
    } else {
        Vec3::Z
    };
    let result = guide(&mut host, &stop, recorder.as_mut(), up_glob, schedule);
    if let Some(r) = recorder {
        r.finish()?;
        if let Some(path) = &args.record {
            println!("recording complete: {path} and {path}.phases.csv");
        }
    }
    stop.store(true, Ordering::SeqCst);
    for b in boards {
        let _ = b.join();
    }
    result
}

/// One line of status: every board that is not live, by name and state.
fn status_line(host: &Host) -> (usize, String) {
    let mut live = 0;
    let mut others = Vec::new();
    for (i, name) in SEGMENT_NAMES.iter().enumerate() {
        if let Ok(s) = host.status(i) {
            if s.state == BoardState::Live {
                live += 1;
            } else {
                others.push(format!("{name} {}", s.state));
            }
        }
    }
    (live, others.join(", "))
}

/// Complete frames: their times (seconds) and samples.
type Frames = Vec<(f64, Vec<mimu_calib::Quat>)>;

/// Receives for `dt`, writing every frame to the recorder; returns the
/// complete frames.
fn pump(
    host: &mut Host,
    dt: Duration,
    recorder: &mut Option<&mut Recorder>,
) -> Result<Frames, Box<dyn std::error::Error>> {
    host.poll_until(Instant::now() + dt)?;
    let mut frame = host.new_frame();
    let mut complete = Vec::new();
    while host.next_frame(&mut frame) {
        let t_s = frame.t_us / 1e6;
        if let Some(r) = recorder.as_deref_mut() {
            r.frame(t_s, &frame.glob_from_sensor, &frame.present)?;
        }
        if frame.is_complete() {
            complete.push((t_s, frame.glob_from_sensor.clone()));
        }
    }
    Ok(complete)
}

fn guide(
    host: &mut Host,
    stop: &AtomicBool,
    mut recorder: Option<&mut Recorder>,
    up_glob: Vec3,
    schedule: Option<[(f64, f64); 3]>,
) -> Result<(), Box<dyn std::error::Error>> {
    // 1. Every board live and synced before the first prompt.
    let mut last = Instant::now();
    loop {
        if stop.load(Ordering::SeqCst) {
            return Ok(());
        }
        pump(host, Duration::from_millis(20), &mut recorder)?;
        let (live, others) = status_line(host);
        if live == N_SEGMENTS {
            println!("all {N_SEGMENTS} boards live and synchronised");
            break;
        }
        if last.elapsed() > Duration::from_secs(1) {
            last = Instant::now();
            println!("   waiting for the boards: {live}/{N_SEGMENTS} live; {others}");
        }
    }
    // 2. The script, with stillness shown from the data.
    let mut calibrator = Calibrator::new(up_glob, CalibrationOptions::default());
    for (i, name) in SEGMENT_NAMES.iter().enumerate() {
        calibrator.add_sensor(name, Session::role(i))?;
    }
    for (k, (phase, prompt, seconds)) in SCRIPT.into_iter().enumerate() {
        println!("\n>> {prompt} ({seconds:.1} s)");
        calibrator.begin(phase);
        let now_s = host.now_us() as f64 / 1e6;
        // time to get into a still pose; the raise is measured from the prompt
        let settle = if phase == Phase::Raise { 0.0 } else { 0.3 };
        let (start, end) = schedule.map_or((now_s + settle, now_s + settle + seconds), |s| s[k]);
        let mut previous: Option<Vec<mimu_calib::Quat>> = None;
        let mut moved_deg: f64 = 0.0;
        let mut last = Instant::now();
        loop {
            if stop.load(Ordering::SeqCst) {
                return Ok(());
            }
            let mut reached_end = false;
            for (t, frame) in pump(host, Duration::from_millis(10), &mut recorder)? {
                if t >= start && t < end {
                    calibrator.push(&frame)?;
                    if let Some(p) = &previous {
                        let step = p
                            .iter()
                            .zip(&frame)
                            .map(|(a, b)| f64::from(a.angle_between(*b)).to_degrees())
                            .fold(0.0, f64::max);
                        moved_deg = moved_deg.max(step);
                    }
                    previous = Some(frame);
                }
                reached_end |= t >= end;
            }
            if last.elapsed() > Duration::from_millis(1000) {
                last = Instant::now();
                let (live, others) = status_line(host);
                let left = (end - host.now_us() as f64 / 1e6).max(0.0);
                let motion = if phase == Phase::Raise {
                    "moving (as asked)".to_string()
                } else if moved_deg < 2.0 {
                    "still".to_string()
                } else {
                    format!("moving ({moved_deg:.1} degrees between frames)")
                };
                println!("   {left:4.1} s left | {live}/{N_SEGMENTS} live {others}| {motion}");
                moved_deg = 0.0;
            }
            if reached_end {
                break;
            }
        }
        if let Some(r) = recorder.as_deref_mut() {
            r.mark(PhaseMark {
                phase: Some(phase),
                start_s: start,
                end_s: end,
            })?;
        }
    }
    let cal = match calibrator.finish(Method::Robust) {
        Ok(cal) => cal,
        Err(e) => {
            println!("\ncalibration failed: {e}\nredo the N-pose and the T-pose (run again)");
            return Ok(());
        }
    };
    println!("\n{}", cal.report());
    // 3. Live joint angles until Ctrl-C.
    let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    let rig = Skeleton::paper_ten_link().bind(&cal, &pairs)?;
    let (mut pose, mut body): (Pose, SkeletonPose) = (cal.new_pose(), rig.new_skeleton_pose());
    println!("\nmove freely; Ctrl-C to stop");
    let record_start = host.now_us() as f64 / 1e6;
    while !stop.load(Ordering::SeqCst) {
        for (_, frame) in pump(host, Duration::from_millis(20), &mut recorder)? {
            show(&cal, &rig, &frame, &mut pose, &mut body)?;
        }
    }
    if let Some(r) = recorder {
        r.mark(PhaseMark {
            phase: None,
            start_s: record_start,
            end_s: host.now_us() as f64 / 1e6,
        })?;
    }
    println!();
    Ok(())
}

fn show(
    cal: &Calibration,
    rig: &Rig,
    frame: &[mimu_calib::Quat],
    pose: &mut Pose,
    body: &mut SkeletonPose,
) -> Result<(), Box<dyn std::error::Error>> {
    cal.apply(frame, pose)?;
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
    use std::io::Write;
    std::io::stdout().flush()?;
    Ok(())
}
