//! `mimu live --protocol slimevr`: SlimeVR trackers as they are. The
//! trackers file names which IMU is on which segment; `--discover` finds
//! the MACs; `--simulate` runs ten simulated SlimeVR trackers on loopback.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use mimu_calib::Vec3;
use mimu_calib::live::host::Host;
use mimu_calib::live::sim::{TrackerSim, spawn_simulated_tracker};
use mimu_calib::live::slimevr::{ImuId, Mac, SlimeOptions, imu_type_name, read_trackers};

use super::args::{LiveArgs, WireProtocol};
use super::run::{run_live, serve_web, simulated_person};
use crate::Failure;
use mimu_calib::pipeline::Heading;

/// The flags that belong to one protocol only, refused with the other.
pub fn check_usage(args: &LiveArgs, slimevr: bool) -> Result<(), Failure> {
    let usage = |s: &str| Err(Failure::Usage(s.into()));
    if !slimevr {
        if args.trackers.is_some() {
            return usage(
                "--trackers is for --protocol slimevr (the crate's boards take --boards)",
            );
        }
        if args.discover.is_some() {
            return usage("--discover is for --protocol slimevr");
        }
        if args.heading == Some(Heading::Joints) {
            return usage(
                "--heading joints needs the IMUs' accelerations: SlimeVR trackers send them \
                 (--protocol slimevr); the crate's own boards (wire format 2) send none",
            );
        }
        return Ok(());
    }
    if args.key.is_some() {
        return usage(
            "--key is for --protocol mimu: SlimeVR's protocol has no authentication (see the README's security paragraph)",
        );
    }
    if args.boards.is_some() {
        return usage("--boards is for --protocol mimu: SlimeVR trackers take --trackers FILE");
    }
    if let Some(s) = args.discover
        && !(s.is_finite() && s > 0.0)
    {
        return usage("--discover takes a number of seconds above 0");
    }
    if args.discover.is_some() && (args.simulate.is_some() || args.trackers.is_some()) {
        return usage(
            "--discover lists the trackers on the network: without --simulate or --trackers",
        );
    }
    if args.simulate.is_some() && args.trackers.is_some() {
        return usage("--trackers is for real trackers: the simulator has its own ten");
    }
    if args.simulate.is_none() && args.discover.is_none() && args.trackers.is_none() {
        return usage(
            "--protocol slimevr needs --trackers FILE (mac,sensor_id,segment lines): find the MACs with --discover SECONDS",
        );
    }
    Ok(())
}

/// The simulated trackers' MACs: locally administered, one per segment.
fn sim_mac(i: usize) -> Mac {
    Mac([
        0x02,
        0x5e,
        0x00,
        0x00,
        0x00,
        u8::try_from(i).unwrap_or(u8::MAX),
    ])
}

/// The IMUs in the order of `names`, from the trackers file.
fn imus(args: &LiveArgs, names: &[String]) -> Result<Vec<ImuId>, Failure> {
    let Some(path) = args.trackers.as_deref() else {
        return Ok((0..names.len())
            .map(|i| ImuId {
                mac: sim_mac(i),
                sensor: 0,
            })
            .collect());
    };
    let text = std::fs::read_to_string(path).map_err(crate::io_at(path))?;
    let lines = read_trackers(&text).map_err(|e| match e {
        mimu_calib::formats::FileError::BadCsvLine { line, reason } => {
            Failure::Input(format!("{} line {line}: {reason}", path.display()))
        }
        other => Failure::Input(format!("{}: {other}", path.display())),
    })?;
    let mut out: Vec<Option<ImuId>> = vec![None; names.len()];
    for (imu, segment) in &lines {
        let Some(i) = names.iter().position(|n| n == segment) else {
            return Err(Failure::Input(format!(
                "{}: IMU {imu} is on {segment:?}, which is no segment of the ten-link model ({})",
                path.display(),
                names.join(", ")
            )));
        };
        out[i] = Some(*imu);
    }
    let missing: Vec<&str> = names
        .iter()
        .zip(&out)
        .filter(|(_, i)| i.is_none())
        .map(|(n, _)| n.as_str())
        .collect();
    if !missing.is_empty() {
        return Err(Failure::Input(format!(
            "{}: no IMU on {}",
            path.display(),
            missing.join(", ")
        )));
    }
    Ok(out.into_iter().flatten().collect())
}

/// The live system over SlimeVR trackers (real, or ten simulated ones).
pub fn exec(
    args: &LiveArgs,
    addr: &str,
    names: Vec<String>,
    stop: &Arc<AtomicBool>,
) -> Result<(), Failure> {
    debug_assert_eq!(args.protocol, WireProtocol::Slimevr);
    let imus = imus(args, &names)?;
    let mut host = Host::bind_slimevr(addr, &imus, SlimeOptions::default())?;
    println!(
        "listening on {} for SlimeVR trackers {} (Ctrl-C to stop)",
        host.local_addr()?,
        imus.iter()
            .zip(&names)
            .map(|(imu, n)| format!("{imu} ({n})"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if !host.local_addr()?.ip().is_loopback() {
        println!(
            "note: SlimeVR's protocol has no authentication: anyone on this network can pose as a listed tracker"
        );
    }
    let web = serve_web(args, stop)?;
    let mut trackers = Vec::new();
    let mut person = None;
    if args.simulate.is_some() {
        // 6-axis trackers (asked, or through the joints): each boots in a
        // heading of its own, up to 180 deg from the others, and drifts
        // (from -0.4 to 0.4 deg/s), as SlimeVR's default runs
        let joints = match args.simulate_axes.as_deref() {
            Some(axes) => axes == "6",
            None => args.heading == Some(Heading::Joints),
        };
        let drift: Vec<(f32, f32)> = if joints {
            (0..names.len())
                .map(|i| {
                    let x = i as f32 / (names.len() - 1).max(1) as f32;
                    (0.4 - 0.8 * x, sim_boot_heading_deg(i))
                })
                .collect()
        } else {
            Vec::new()
        };
        let p = Arc::new(simulated_person().drifting(&drift));
        for i in 0..names.len() {
            let sim = TrackerSim {
                mac: sim_mac(i),
                imus: vec![(0, i)],
                reboot_after_s: None,
                zup: true,
                magnetometer: !joints,
                accelerations: true,
            };
            trackers.push(
                spawn_simulated_tracker(
                    sim,
                    Arc::clone(&p),
                    host.local_addr()?,
                    host.epoch(),
                    Duration::ZERO,
                    Arc::clone(stop),
                )
                .map_err(|e| Failure::Input(e.to_string()))?,
            );
        }
        person = Some(p);
        println!(
            "{} simulated SlimeVR trackers started (bundles at 100 Hz, z-up{})",
            names.len(),
            if joints {
                ", 6-axis, headings drifting by up to 0.4 deg/s"
            } else {
                ", 9-axis"
            }
        );
    }
    // SlimeVR trackers report in their IMUs' z-up world (the simulated ones too)
    let result = run_live(args, &mut host, Vec3::Z, web, person, names, stop);
    for t in trackers {
        let _ = t.join();
    }
    result
}

/// `--discover SECONDS`: answers every tracker for that long, then prints
/// one line per IMU heard, as a trackers file with `?` for the segment.
pub fn discover(addr: &str, seconds: f64, stop: &Arc<AtomicBool>) -> Result<(), Failure> {
    let mut host = Host::discover_slimevr(addr, SlimeOptions::default())?;
    eprintln!(
        "listening on {} for {seconds} s: every SlimeVR tracker that asks is answered",
        host.local_addr()?
    );
    let end = Instant::now() + Duration::from_secs_f64(seconds);
    while Instant::now() < end && !stop.load(Ordering::SeqCst) {
        host.poll_until((Instant::now() + Duration::from_millis(20)).min(end))?;
    }
    let mut heard = host.receiver().heard();
    heard.sort_by_key(|h| h.imu);
    println!("mac,sensor_id,segment");
    for h in &heard {
        let axes = match h.magnetometer {
            Some(true) => "9-axis",
            Some(false) => "6-axis",
            None => "axes not said",
        };
        println!(
            "{},{},?  # {}, firmware {}, {:.0} packets/s, {axes}{}",
            h.imu.mac,
            h.imu.sensor,
            h.imu_type.map_or("IMU type not said", imu_type_name),
            if h.firmware.is_empty() {
                "?"
            } else {
                &h.firmware
            },
            h.rotations_per_s,
            h.source.map_or(String::new(), |s| format!(", at {s}")),
        );
    }
    eprintln!(
        "{} IMU{} heard: write each one's segment in place of `?` and give the file to --trackers",
        heard.len(),
        if heard.len() == 1 { "" } else { "s" }
    );
    Ok(())
}

/// Simulated 6-axis tracker `i`'s heading at boot, degrees: the pelvis's
/// 0, the others spread to 180 either way (the same every run).
pub fn sim_boot_heading_deg(i: usize) -> f32 {
    if i == 0 {
        0.0
    } else {
        #[allow(clippy::cast_precision_loss)]
        let x = i as f32;
        180.0 * (2.3 * x).sin()
    }
}
