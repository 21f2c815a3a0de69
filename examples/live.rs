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

use mimu_calib::Vec3;
use mimu_calib::formats::recording::Recorder;
use mimu_calib::live::app::{LiveApp, LiveEvent, LiveOptions, RecordSink};
use mimu_calib::live::host::{Host, read_key_file};
use mimu_calib::live::receiver::ReceiverOptions;
use mimu_calib::live::sim::{SimPerson, spawn_simulated_boards};
use mimu_calib::sim::{N_SEGMENTS, SEGMENT_NAMES, Session, SessionConfig};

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
        boards = spawn_simulated_boards(&host, &p, key.as_ref(), &stop)?;
        person = Some(p);
        println!(
            "{N_SEGMENTS} simulated boards started (own clocks, drift, jitter, 1% packet loss)"
        );
    }
    // The simulator's world is y-up; the BNO055's is z-up.
    let up_glob = if args.simulate.is_some() {
        Vec3::Y
    } else {
        Vec3::Z
    };
    // The library's live application: the guided session, the pipeline,
    // the recording (streamed to a CSV file as frames arrive).
    let options = LiveOptions {
        record: args.record.clone(),
        open: Some(Box::new(|path: Option<&str>, names: &[String]| {
            let path = path.unwrap_or("live.csv").to_string();
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            let recorder: Box<dyn RecordSink> = Box::new(Recorder::create(&path, &names)?);
            Ok((path, recorder))
        })),
        ..LiveOptions::default()
    };
    let names = SEGMENT_NAMES.map(String::from).to_vec();
    let mut app = LiveApp::new(up_glob, names, options)?;
    let now_s = |host: &Host| host.now_us() as f64 / 1e6;
    app.start(now_s(&host))?;
    let (mut frame, mut shown) = (host.new_frame(), Instant::now());
    let result = loop {
        if stop.load(Ordering::SeqCst) {
            break Ok(());
        }
        let deadline = Instant::now() + Duration::from_millis(10);
        if let Err(e) = app.feed(&mut host, &mut frame, deadline) {
            break Err(e);
        }
        while let Some(event) = app.poll_event() {
            let now_us = host.now_us() as f64;
            match event {
                LiveEvent::Said(text) | LiveEvent::Printed(text) => println!("{text}"),
                LiveEvent::Prompted(phase) => person.iter().for_each(|p| p.hear(phase, now_us)),
                LiveEvent::Calibrated => person.iter().for_each(|p| p.move_freely(now_us)),
                _ => {}
            }
        }
        if shown.elapsed() > Duration::from_millis(200)
            && let Some(angles) = app.angles()
        {
            use std::io::Write;
            shown = Instant::now();
            print!("\r  {angles}   ");
            let _ = std::io::stdout().flush();
        }
    };
    println!();
    // the recording is closed however the loop ended
    let closed = app.close_recording(now_s(&host));
    while let Some(LiveEvent::Said(text)) = app.poll_event() {
        println!("{text}");
    }
    stop.store(true, Ordering::SeqCst);
    for b in boards {
        let _ = b.join();
    }
    result?;
    closed?;
    Ok(())
}
