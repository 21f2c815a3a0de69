//! `mimu vmc` and `mimu live --vmc` (issue 32), received on loopback and
//! read with the `vmc` crate's decoder (pyke's, over `rosc`): every bone,
//! the calibration state, the time, the timing.

#![cfg(feature = "cli")]

use std::collections::BTreeSet;
use std::net::UdpSocket;
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::program::{data, mimu, mimu_within, one_at_a_time, scratch, text};

/// One datagram as a marionette reads it.
#[derive(Debug, Clone)]
pub(crate) struct Datagram {
    pub(crate) at: Instant,
    pub(crate) bones: Vec<String>,
    pub(crate) time_s: Option<f32>,
    /// `/VMC/Ext/OK`'s calibration state.
    pub(crate) state: Option<i32>,
}

/// A marionette on loopback: every datagram, decoded, with its arrival.
pub(crate) struct Marionette {
    pub(crate) port: u16,
    got: Arc<Mutex<Vec<Datagram>>>,
    stop: Arc<AtomicBool>,
}

impl Marionette {
    pub(crate) fn start() -> Self {
        let socket = UdpSocket::bind("127.0.0.1:0").expect("a port");
        socket
            .set_read_timeout(Some(Duration::from_millis(50)))
            .expect("a timeout");
        let port = socket.local_addr().expect("bound").port();
        let got = Arc::new(Mutex::new(Vec::new()));
        let stop = Arc::new(AtomicBool::new(false));
        let (g, s) = (Arc::clone(&got), Arc::clone(&stop));
        std::thread::spawn(move || {
            let mut buf = [0u8; 65536];
            while !s.load(Ordering::SeqCst) {
                let Ok(n) = socket.recv(&mut buf) else {
                    continue;
                };
                let at = Instant::now();
                let d = decode(&buf[..n], at);
                g.lock().expect("not poisoned").push(d);
            }
        });
        Self { port, got, stop }
    }

    pub(crate) fn addr(&self) -> String {
        format!("127.0.0.1:{}", self.port)
    }

    pub(crate) fn received(&self) -> Vec<Datagram> {
        self.got.lock().expect("not poisoned").clone()
    }
}

impl Drop for Marionette {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
    }
}

fn decode(bytes: &[u8], at: Instant) -> Datagram {
    assert!(bytes.len() <= 1472, "a datagram of {} bytes", bytes.len());
    let (_, packet) = rosc::decoder::decode_udp(bytes).expect("OSC");
    let mut d = Datagram {
        at,
        bones: Vec::new(),
        time_s: None,
        state: None,
    };
    for m in vmc::parse(packet).expect("VMC") {
        match m {
            vmc::Message::BoneTransform(t) => {
                let r = t.rotation;
                let n = (r.x * r.x + r.y * r.y + r.z * r.z + r.w * r.w).sqrt();
                assert!((n - 1.0).abs() < 1e-3, "{}: a rotation of norm {n}", t.bone);
                d.bones.push(t.bone);
            }
            vmc::Message::Time(t) => d.time_s = Some(t.0),
            vmc::Message::State(s) => {
                assert_eq!(s.model_state, vmc::ModelState::Loaded);
                d.state = s.calibration_state.map(|(_, c)| c as i32);
            }
            vmc::Message::RootTransform(_) => {}
            other => unreachable!("not sent: {other:?}"),
        }
    }
    d
}

/// The ten-link model's bones, and those between them.
pub(crate) const TEN_LINK_BONES: [&str; 13] = [
    "Hips",
    "Spine",
    "Chest",
    "RightShoulder",
    "RightUpperArm",
    "RightLowerArm",
    "LeftShoulder",
    "LeftUpperArm",
    "LeftLowerArm",
    "RightUpperLeg",
    "RightLowerLeg",
    "LeftUpperLeg",
    "LeftLowerLeg",
];

/// What a live session sent, checked: the states in order (waiting,
/// calibrating, calibrated), the state said at least every 2 s, every
/// bone of `bones` in every calibrated frame, and the calibrated frames'
/// rate between 30 Hz and the boards' 100 (and a little). The rate.
pub(crate) fn check_live(got: &[Datagram], bones: &[&str]) -> f64 {
    let mut states: Vec<i32> = got.iter().filter_map(|d| d.state).collect();
    states.dedup();
    let tail = states.iter().rposition(|s| *s != 3).map_or(0, |i| i + 1);
    assert_eq!(states.last(), Some(&3), "calibrated in the end: {states:?}");
    assert!(
        states[..tail].contains(&2),
        "calibrating said before: {states:?}"
    );
    let stated: Vec<Instant> = got
        .iter()
        .filter(|d| d.state.is_some())
        .map(|d| d.at)
        .collect();
    for w in stated.windows(2) {
        let gap = w[1] - w[0];
        assert!(gap < Duration::from_secs(2), "no state for {gap:?}");
    }
    // a calibrated frame's bones may span two datagrams: gather by time
    let calibrated: Vec<&Datagram> = got.iter().skip_while(|d| d.state != Some(3)).collect();
    let mut frames: Vec<(Instant, BTreeSet<String>)> = Vec::new();
    for d in &calibrated {
        if d.bones.is_empty() {
            continue;
        }
        match frames.last_mut() {
            Some((_, set)) if !d.bones.iter().any(|b| set.contains(b)) => {
                set.extend(d.bones.iter().cloned());
            }
            _ => frames.push((d.at, d.bones.iter().cloned().collect())),
        }
    }
    assert!(frames.len() > 100, "{} calibrated frames", frames.len());
    for (_, set) in &frames {
        for b in bones {
            assert!(set.contains(*b), "{b} missing from {set:?}");
        }
    }
    let span = (frames[frames.len() - 1].0 - frames[0].0).as_secs_f64();
    let rate = (frames.len() - 1) as f64 / span;
    assert!((30.0..=110.0).contains(&rate), "{rate:.1} frames/s");
    rate
}

/// `mimu live --simulate 10 --vmc`: the crate's own simulated boards,
/// prompted by the session itself; a marionette on loopback reads the
/// state, then every bone of every calibrated frame.
#[test]
fn mimu_live_sends_every_bone_of_every_calibrated_frame_and_the_state_before() {
    let _alone = one_at_a_time();
    let marionette = Marionette::start();
    let mut child = Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args(["live", "--simulate", "10", "--vmc", &marionette.addr()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("runs");
    let end = Instant::now() + Duration::from_secs(90);
    loop {
        let got = marionette.received();
        let calibrated = got.iter().filter(|d| d.state == Some(3)).count();
        if calibrated > 300 {
            break;
        }
        assert!(Instant::now() < end, "not calibrated: {:?}", got.last());
        std::thread::sleep(Duration::from_millis(100));
    }
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    assert_eq!(child.wait().expect("ends").code(), Some(0));
    let rate = check_live(&marionette.received(), &TEN_LINK_BONES);
    eprintln!("mimu live --vmc: {rate:.1} calibrated frames/s");
}

/// OpenSense's walk calibrated in `dir` (the static method, its standing
/// start): the calibration's path and the walk's.
pub(crate) fn calibrated_walk(dir: &std::path::Path) -> (String, String) {
    let cal = dir.join("cal.json").display().to_string();
    let walk = data("opensense_walk");
    let o = mimu(&[
        "calibrate",
        &walk,
        "--method",
        "static",
        "--forward",
        "+z",
        "--npose",
        "0:1",
        "-o",
        &cal,
    ]);
    assert!(o.status.success(), "{}", text(&o));
    (cal, walk)
}

/// `mimu vmc` replays OpenSense's walk in real time, at 1x and 4x (both
/// at once: they sleep between frames): every frame arrives, paced by the
/// recording's own times at the speed asked: the median frame within 5 ms
/// of its time from the first, and none more than 100 ms off (a replay
/// sent as fast as it can, or at a wrong speed, is seconds off; a busy
/// machine's scheduler makes single frames late by tens of milliseconds,
/// which is no fault of the replay's, so single frames are not held to
/// 5 ms). The worst and the median are said. Alone, as the real-time live
/// tests run.
#[test]
fn mimu_vmc_replays_the_walk_paced_by_its_recorded_times() {
    // not beside the live tests: on two busy cores a replay (or the
    // marionette's thread) woke 60 ms late in CI
    let _alone = one_at_a_time();
    let dir = scratch("vmc");
    let (cal, walk) = calibrated_walk(&dir);
    let (cal, walk) = (cal.as_str(), walk.as_str());
    let runs: Vec<(f64, Marionette, std::process::Child)> = [1.0, 4.0]
        .into_iter()
        .map(|speed| {
            let m = Marionette::start();
            let child = Command::new(env!("CARGO_BIN_EXE_mimu"))
                .args([
                    "vmc",
                    cal,
                    walk,
                    "--to",
                    &m.addr(),
                    "--speed",
                    &speed.to_string(),
                ])
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .expect("runs");
            (speed, m, child)
        })
        .collect();
    for (speed, m, child) in runs {
        let o = child.wait_with_output().expect("ends");
        assert!(o.status.success(), "{}", text(&o));
        assert!(text(&o).contains("2432 frames sent"), "{}", text(&o));
        std::thread::sleep(Duration::from_millis(100));
        let got = m.received();
        let frames: Vec<&Datagram> = got.iter().filter(|d| d.time_s.is_some()).collect();
        assert_eq!(frames.len(), 2432, "every frame, at {speed}x");
        assert!(
            frames.iter().all(|d| d.state == Some(3)),
            "calibrated from the start"
        );
        for b in [
            "Hips",
            "Spine",
            "RightUpperLeg",
            "RightLowerLeg",
            "RightFoot",
            "LeftFoot",
        ] {
            assert!(frames.iter().all(|d| d.bones.iter().any(|x| x == b)), "{b}");
        }
        let (t0, at0) = (frames[0].time_s.expect("a time"), frames[0].at);
        let mut off_ms: Vec<f64> = frames
            .iter()
            .map(|d| {
                let due = f64::from(d.time_s.expect("a time") - t0) / speed;
                ((d.at - at0).as_secs_f64() - due).abs() * 1e3
            })
            .collect();
        off_ms.sort_by(f64::total_cmp);
        let (median_ms, worst_ms) = (off_ms[off_ms.len() / 2], off_ms[off_ms.len() - 1]);
        eprintln!(
            "mimu vmc at {speed}x: median {median_ms:.2} ms, worst {worst_ms:.2} ms from the recording's time"
        );
        assert!(
            median_ms <= 5.0 && worst_ms <= 100.0,
            "{speed}x: frames {median_ms:.2} ms (median), {worst_ms:.2} ms (worst) off their times"
        );
    }
}

/// A marionette that is not there costs nothing and is said once; a host
/// that does not resolve is a usage error before anything starts; an
/// address off this machine is said to be readable by anyone there.
#[test]
fn vmc_addresses_are_checked_first_and_a_missing_marionette_is_said_once() {
    let dir = scratch("vmc_bad");
    let (cal, walk) = calibrated_walk(&dir);
    let (cal, walk) = (cal.as_str(), walk.as_str());
    for args in [
        vec![
            "live",
            "--simulate",
            "10",
            "--vmc",
            "no-such-host.invalid:39539",
        ],
        vec!["vmc", cal, walk, "--to", "no-such-host.invalid"],
        vec!["vmc", cal, walk, "--to", "127.0.0.1:1", "--speed", "0"],
    ] {
        let o = mimu_within(&args, 20);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(
            !text(&o).contains("VMC: sending"),
            "nothing started: {}",
            text(&o)
        );
    }
    // nobody on the port: a closed loopback port answers ICMP unreachable
    let closed = UdpSocket::bind("127.0.0.1:0").expect("a port");
    let port = closed.local_addr().expect("bound").port();
    drop(closed);
    let started = Instant::now();
    let to = format!("127.0.0.1:{port}");
    let o = mimu_within(&["vmc", cal, walk, "--to", &to, "--speed", "100"], 30);
    assert!(o.status.success(), "{}", text(&o));
    let said = text(&o);
    assert!(said.matches("cannot send").count() <= 1, "{said}");
    assert!(said.contains("2432 frames sent"), "{said}");
    assert!(
        started.elapsed() < Duration::from_secs(10),
        "{:?}",
        started.elapsed()
    );
    // off this machine: said on start (TEST-NET-1, nobody there)
    let o = mimu_within(
        &[
            "vmc",
            cal,
            walk,
            "--to",
            "192.0.2.1:39539",
            "--speed",
            "1000",
        ],
        30,
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("anyone on that network can read it"),
        "{}",
        text(&o)
    );
    assert!(text(&o).matches("cannot send").count() <= 1, "{}", text(&o));
}
