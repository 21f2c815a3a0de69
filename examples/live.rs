//! The paper's live system in a terminal, as a thin UI over the library:
//! sensor boards stream over UDP (`live::host`), their clocks are
//! synchronised and frames assembled (`live::receiver`), the person is
//! guided through N-pose, raise and T-pose (`live::session`), the quality
//! report says what to redo, and joint angles stream live until Ctrl-C;
//! optionally everything is recorded to CSV as it arrives
//! (`formats::recording`). With `--simulate 10`, a simulated person does what
//! the prompts say.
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
//! any moment, however often it is pressed; the recording is complete on
//! disk, and a `kill -9` loses at most its last half second.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use mimu_calib::formats::recording::{PhaseMark, Recorder};
use mimu_calib::joints::TenLinkAngles;
use mimu_calib::live::host::{Host, read_key_file};
use mimu_calib::live::receiver::{BoardState, ReceiverOptions};
use mimu_calib::live::session::{GuidedSession, Restart, SessionEvent, SessionOptions};
use mimu_calib::live::sim::{BoardSim, SimPerson, spawn_simulated_board};
use mimu_calib::sim::{N_SEGMENTS, SEGMENT_NAMES, Session, SessionConfig};
use mimu_calib::skeleton::{Rig, Skeleton, SkeletonPose};
use mimu_calib::{Calibration, Pose, Quat, Vec3};

const HELP: &str = "\
mimu live example: the paper's live calibration system in a terminal

usage: cargo run --release --example live -- [options]

options:
  --simulate 10     ten simulated boards on loopback, worn by a simulated
                    person who does what the prompts say (no hardware)
  --bind ADDR       the address to listen on (default 127.0.0.1, loopback;
                    real boards on the network need 0.0.0.0)
  --port PORT       the UDP port (default 5555, the paper's)
  --record FILE     stream every frame to FILE and the phases to
                    FILE.phases.csv as they arrive
  --key FILE        authenticate every packet with the pre-shared key in
                    FILE (its raw bytes, at least 16: head -c 32
                    /dev/urandom > mimu.key); the simulated boards use it
                    too
  --help            this text

Ctrl-C stops at any moment, exit status 0, with the recording complete.";

struct Args {
    simulate: Option<usize>,
    bind: String,
    port: u16,
    record: Option<String>,
    key: Option<String>,
}

fn args() -> Result<Option<Args>, String> {
    let mut a = Args {
        simulate: None,
        bind: "127.0.0.1".into(),
        port: 5555,
        record: None,
        key: None,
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
            "--key" => a.key = Some(value()?),
            other => return Err(format!("unknown argument {other} (see --help)")),
        }
    }
    Ok(Some(a))
}

fn main() {
    let args = match args() {
        Ok(Some(a)) => a,
        Ok(None) => {
            println!("{HELP}");
            return;
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    if let Err(e) = run(&args) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    // Every Ctrl-C only sets the flag: the loop ends, the recording closes.
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))?;

    let addr = if args.simulate.is_some() {
        "127.0.0.1:0".to_string()
    } else {
        format!("{}:{}", args.bind, args.port)
    };
    let key = match &args.key {
        Some(path) => Some(read_key_file(path)?),
        None => None,
    };
    let ids: Vec<u16> = (0..N_SEGMENTS as u16).collect();
    let options = ReceiverOptions {
        key: key.clone(),
        ..ReceiverOptions::default()
    };
    let mut host = Host::bind(&addr, &ids, options)?;
    if key.is_some() {
        println!(
            "every packet authenticated with the key in {}",
            args.key.as_deref().unwrap_or("")
        );
    }
    println!(
        "listening on {} for boards 0-9 (Ctrl-C to stop)",
        host.local_addr()?
    );

    let mut boards = Vec::new();
    let mut person: Option<Arc<SimPerson>> = None;
    if let Some(n) = args.simulate {
        if n != N_SEGMENTS {
            return Err(
                format!("--simulate takes {N_SEGMENTS}: the ten-link model's boards").into(),
            );
        }
        // A simulated person who does what the prompts ask.
        let p = Arc::new(SimPerson::reactive(Session::generate(&SessionConfig {
            seed: 42,
            noise_deg: 0.3,
            movement_s: 8.0,
            right_arm_swing_deg: 4.0,
            left_arm_swing_deg: 3.0,
            ..SessionConfig::default()
        })));
        for i in 0..N_SEGMENTS {
            let sim = BoardSim {
                offset_s: 100.0 * (i as f64 + 1.0),
                drift_ppm: 20.0 - 5.0 * i as f64,
                jitter_ms: 1.0,
                lose_every: 97,
                key: key.clone(),
            };
            boards.push(spawn_simulated_board(
                u16::try_from(i)?,
                Arc::clone(&p),
                sim,
                host.local_addr()?,
                host.epoch(),
                Duration::ZERO,
                Arc::clone(&stop),
            )?);
        }
        person = Some(p);
        println!(
            "{N_SEGMENTS} simulated boards started (own clocks, drift, jitter, 1% packet loss)"
        );
    }
    let mut recorder = match &args.record {
        Some(path) => Some(Recorder::create(path, &SEGMENT_NAMES)?),
        None => None,
    };
    // The simulator's world is y-up; the BNO055's is z-up.
    let up_glob = if args.simulate.is_some() {
        Vec3::Y
    } else {
        Vec3::Z
    };
    let result = guide(
        &mut host,
        &stop,
        recorder.as_mut(),
        up_glob,
        person.as_deref(),
    );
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

/// Receives for `dt`, writing every frame to the recorder and giving it
/// to `each` (time in seconds, samples, whether complete).
fn pump(
    host: &mut Host,
    dt: Duration,
    recorder: &mut Option<&mut Recorder>,
    mut each: impl FnMut(f64, &[Quat], bool) -> Result<(), Box<dyn std::error::Error>>,
) -> Result<(), Box<dyn std::error::Error>> {
    host.poll_until(Instant::now() + dt)?;
    let mut frame = host.new_frame();
    while host.next_frame(&mut frame) {
        let t_s = frame.t_s();
        if let Some(r) = recorder.as_deref_mut() {
            r.frame(t_s, &frame.glob_from_sensor, &frame.present)?;
        }
        each(t_s, &frame.glob_from_sensor, frame.is_complete())?;
    }
    Ok(())
}

/// "name state, ..." of the boards given.
fn names(boards: &[(usize, BoardState)]) -> String {
    boards
        .iter()
        .map(|(i, s)| format!("{} {s}", SEGMENT_NAMES[*i]))
        .collect::<Vec<_>>()
        .join(", ")
}

fn secs(host: &Host) -> f64 {
    host.now_us() as f64 / 1e6
}

fn guide(
    host: &mut Host,
    stop: &AtomicBool,
    mut recorder: Option<&mut Recorder>,
    up_glob: Vec3,
    person: Option<&SimPerson>,
) -> Result<(), Box<dyn std::error::Error>> {
    let sensors: Vec<(&str, _)> = SEGMENT_NAMES
        .iter()
        .enumerate()
        .map(|(i, n)| (*n, Session::role(i)))
        .collect();
    // The guided calibration is the library's session; this only shows it.
    let mut session = GuidedSession::new(up_glob, &sensors, SessionOptions::default())?;
    let mut last_wait = Instant::now();
    while !session.is_finished() {
        if stop.load(Ordering::SeqCst) {
            return Ok(());
        }
        pump(
            host,
            Duration::from_millis(10),
            &mut recorder,
            |t, frame, complete| {
                session.frame(t, frame, complete);
                Ok(())
            },
        )?;
        let states: Vec<BoardState> = (0..N_SEGMENTS)
            .map(|i| host.status(i).map_or(BoardState::Silent, |s| s.state))
            .collect();
        session.boards(secs(host), &states);
        while let Some(event) = session.poll_event() {
            match event {
                SessionEvent::WaitingForBoards { not_live } => {
                    println!(
                        "   waiting for the boards: {}/{N_SEGMENTS} live; {}",
                        N_SEGMENTS - not_live.len(),
                        names(&not_live)
                    );
                    last_wait = Instant::now();
                }
                SessionEvent::BoardsReady => {
                    println!("all {N_SEGMENTS} boards live and synchronised");
                }
                SessionEvent::Prompt {
                    phase,
                    text,
                    seconds,
                } => {
                    println!("\n>> {text} ({seconds:.1} s)");
                    if let Some(p) = person {
                        p.hear(phase, host.now_us() as f64);
                    }
                }
                SessionEvent::Countdown { phase, left_s } => {
                    println!("   {phase}: {left_s} s left");
                }
                SessionEvent::Still { .. } | SessionEvent::Ready { .. } => {}
                SessionEvent::Restarted { phase, reason } => match reason {
                    Restart::Moved { sensor, rms_deg } => println!(
                        "   {sensor} moved ({rms_deg:.1} degrees RMS): the {phase} starts again, keep still"
                    ),
                    Restart::BoardNotLive { board, state } => println!(
                        "   board {} is {state}: waiting for it, then the N-pose again",
                        SEGMENT_NAMES[board]
                    ),
                },
                SessionEvent::PhaseDone {
                    phase,
                    start_s,
                    end_s,
                } => {
                    if let Some(r) = recorder.as_deref_mut() {
                        r.mark(PhaseMark {
                            phase: Some(phase),
                            start_s,
                            end_s,
                        })?;
                    }
                }
                SessionEvent::Calibrated(cal) => println!("\n{}", cal.report()),
                SessionEvent::Failed { error, redo } => {
                    let redo: Vec<String> = redo.iter().map(ToString::to_string).collect();
                    println!(
                        "\ncalibration failed: {error}\nredo: {} (run again)",
                        redo.join(", ")
                    );
                }
            }
        }
        if !session.is_finished()
            && session.phase().is_none()
            && last_wait.elapsed() > Duration::from_secs(2)
        {
            // still waiting: say so again now and then
            let not_live: Vec<(usize, BoardState)> = states
                .iter()
                .copied()
                .enumerate()
                .filter(|(_, s)| *s != BoardState::Live)
                .collect();
            println!(
                "   waiting for the boards: {}/{N_SEGMENTS} live; {}",
                N_SEGMENTS - not_live.len(),
                names(&not_live)
            );
            last_wait = Instant::now();
        }
    }
    let Some(cal) = session.calibration().cloned() else {
        return Ok(());
    };
    // Live joint angles until Ctrl-C.
    let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    let rig = Skeleton::paper_ten_link().bind(&cal, &pairs)?;
    let (mut pose, mut body) = (cal.new_pose(), rig.new_skeleton_pose());
    println!("\nmove freely; Ctrl-C to stop");
    if let Some(p) = person {
        p.move_freely(host.now_us() as f64);
    }
    let record_start = secs(host);
    let mut shown = Instant::now();
    while !stop.load(Ordering::SeqCst) {
        pump(
            host,
            Duration::from_millis(20),
            &mut recorder,
            |_, frame, complete| {
                if complete && shown.elapsed() > Duration::from_millis(100) {
                    shown = Instant::now();
                    show(&cal, &rig, frame, &mut pose, &mut body)?;
                }
                Ok(())
            },
        )?;
    }
    if let Some(r) = recorder {
        r.mark(PhaseMark {
            phase: None,
            start_s: record_start,
            end_s: secs(host),
        })?;
    }
    println!();
    Ok(())
}

fn show(
    cal: &Calibration,
    rig: &Rig,
    frame: &[Quat],
    pose: &mut Pose,
    body: &mut SkeletonPose,
) -> Result<(), Box<dyn std::error::Error>> {
    use std::io::Write;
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
    std::io::stdout().flush()?;
    Ok(())
}
