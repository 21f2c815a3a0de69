//! `mimu live`: the paper's live system. Boards on UDP (or ten simulated
//! ones), the guided calibration, live joint angles, recording; in the
//! terminal, and with `--web` on a web page with the paper's N-pose,
//! T-pose and Record buttons.

use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use mimu_calib::SensorHeadings;
use mimu_calib::formats::recording::{PhaseMark, Recorder};
use mimu_calib::heading::{CalibratedAt, HeadingOptions, Rating};
use mimu_calib::live::host::{Host, Protocol, read_key_file};
use mimu_calib::live::receiver::{BoardState, ReceiverOptions};
use mimu_calib::live::session::{GuidedSession, Restart, SessionEvent, SessionOptions};
use mimu_calib::live::sim::{BoardSim, SimPerson, spawn_simulated_board};
use mimu_calib::pipeline::Pipeline;
use mimu_calib::sim::{Session, SessionConfig};
use mimu_calib::skeleton::Skeleton;
use mimu_calib::{Phase, Role, Vec3};

use crate::Failure;
use crate::calibrated::{Heading, Shoulder};
use crate::web::{Action, Web};

/// What `mimu live` takes.
#[derive(clap::Args)]
pub struct LiveArgs {
    /// Ten simulated boards on loopback, worn by a simulated person who
    /// does what the prompts say (no hardware).
    #[arg(long)]
    pub simulate: Option<usize>,
    /// The address to listen on for boards (real boards on the network
    /// need 0.0.0.0).
    #[arg(long, default_value = "127.0.0.1")]
    bind: String,
    /// The UDP port for boards (default: the paper's 5555; SlimeVR's 6969
    /// with --protocol slimevr).
    #[arg(long)]
    port: Option<u16>,
    /// Record to FILE (and the phases to FILE.phases.csv) as frames
    /// arrive: from the start, or with --web from the Record button.
    #[arg(long)]
    record: Option<PathBuf>,
    /// Authenticate every packet with the pre-shared key in FILE (at least
    /// 16 raw bytes).
    #[arg(long)]
    pub key: Option<PathBuf>,
    /// Serve the live page at ADDR (such as 127.0.0.1:8080; port 0 picks a
    /// free one): the body in 3D, the boards, the buttons, the angles.
    #[arg(long)]
    web: Option<String>,
    /// Which board is on which segment: a CSV file of `id,segment` lines
    /// (a header line and `#` comments allowed), one board on each of the
    /// ten-link model's segments (pelvis, thorax, r_upper_arm, r_forearm,
    /// l_upper_arm, l_forearm, r_thigh, r_shank, l_thigh, l_shank).
    /// Default: boards 0 to 9 on those segments, in that order (the
    /// simulator's ten with --simulate).
    #[arg(long)]
    pub boards: Option<PathBuf>,
    /// What the boards speak: the crate's own wire format (`mimu`), or
    /// SlimeVR's tracker protocol (`slimevr`: SlimeVR trackers as they
    /// are, on SlimeVR's port 6969 unless --port says).
    #[arg(long, value_enum, default_value = "mimu")]
    pub protocol: WireProtocol,
    /// With --protocol slimevr: which tracker IMU is on which segment, a
    /// CSV file of `mac,sensor_id,segment` lines (such as
    /// `aa:bb:cc:00:00:01,0,pelvis`; a header line and `#` comments
    /// allowed), one IMU on each of the ten-link model's segments. Only
    /// these trackers are answered.
    #[arg(long)]
    pub trackers: Option<PathBuf>,
    /// With --protocol slimevr: answer every tracker for SECONDS, then
    /// print one line per IMU heard (MAC, sensor id, IMU type, firmware,
    /// packets/s, 6- or 9-axis), as a --trackers file with `?` for the
    /// segment, and exit.
    #[arg(long, value_name = "SECONDS")]
    pub discover: Option<f64>,
    /// The sensors' headings: as-is, or through the joints (6-axis
    /// trackers, each with a heading of its own that drifts: estimated
    /// from the joint centres' accelerations and taken out, live). Needs
    /// the IMUs' accelerations: SlimeVR trackers only (the crate's own
    /// boards send none). With --simulate, the simulated trackers run
    /// 6-axis, each heading drifting by up to 0.4 deg/s. [default: joints
    /// where trackers report 6-axis orientations or the calibration says
    /// its sensors each have their own heading (said when calibrated),
    /// else as-is]
    #[arg(long, value_enum)]
    pub heading: Option<Heading>,
    /// The shoulders' sequence for the angles shown: isb (elevation; its
    /// plane and rotation lock with the arm hanging), xzy (flexion and
    /// abduction, defined with the arm hanging) or zxy (OpenSim's).
    #[arg(long, value_enum, default_value_t = Shoulder::Isb)]
    pub shoulder: Shoulder,
}

/// What the boards speak.
#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
pub enum WireProtocol {
    /// The crate's own wire format (version 2, optional key).
    Mimu,
    /// SlimeVR's tracker protocol.
    Slimevr,
}

/// The ten-link model's segments, in its order: every board is on one.
pub fn ten_link_names() -> Result<Vec<String>, Failure> {
    Ok(Skeleton::paper_ten_link_for_height(1.75)?
        .segments()
        .iter()
        .map(|g| g.name.clone())
        .collect())
}

/// The boards' ids in the order of `names`: from `--boards`, else 0 to 9.
fn board_ids(args: &LiveArgs, names: &[String]) -> Result<Vec<u16>, Failure> {
    let Some(path) = args.boards.as_deref().filter(|_| args.simulate.is_none()) else {
        return (0..names.len())
            .map(|i| u16::try_from(i).map_err(fail))
            .collect();
    };
    let text = std::fs::read_to_string(path).map_err(crate::io_at(path))?;
    let mut ids: Vec<Option<u16>> = vec![None; names.len()];
    let bad =
        |k: usize, why: String| Failure::Input(format!("{} line {}: {why}", path.display(), k + 1));
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty()
            || line.starts_with('#')
            || (k == 0 && line.eq_ignore_ascii_case("id,segment"))
        {
            continue;
        }
        let Some((id, segment)) = line.split_once(',') else {
            return Err(bad(k, "not `id,segment`".into()));
        };
        let id: u16 = id
            .trim()
            .parse()
            .map_err(|_| bad(k, format!("{:?} is not a board id (0 to 65535)", id.trim())))?;
        let Some(i) = names.iter().position(|n| n == segment.trim()) else {
            return Err(bad(
                k,
                format!(
                    "no segment {:?}; there are {}",
                    segment.trim(),
                    names.join(", ")
                ),
            ));
        };
        if ids.contains(&Some(id)) {
            return Err(bad(k, format!("board {id} is on two segments")));
        }
        if ids[i].replace(id).is_some() {
            return Err(bad(k, format!("{} has two boards", names[i])));
        }
    }
    let missing: Vec<&str> = names
        .iter()
        .zip(&ids)
        .filter(|(_, id)| id.is_none())
        .map(|(n, _)| n.as_str())
        .collect();
    if !missing.is_empty() {
        return Err(Failure::Input(format!(
            "{}: no board on {}",
            path.display(),
            missing.join(", ")
        )));
    }
    Ok(ids.into_iter().flatten().collect())
}

fn fail(e: impl std::fmt::Display) -> Failure {
    Failure::Input(e.to_string())
}

pub fn exec(args: &LiveArgs) -> Result<(), Failure> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    // Every Ctrl-C only sets the flag: the loop ends, the recording closes.
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst)).map_err(fail)?;
    let names = ten_link_names()?;
    let slimevr = args.protocol == WireProtocol::Slimevr;
    if let Some(n) = args.simulate
        && n != names.len()
    {
        return Err(Failure::Usage(format!(
            "--simulate takes {}: the ten-link model's boards",
            names.len()
        )));
    }
    if args.simulate.is_some() && args.boards.is_some() {
        return Err(Failure::Usage(
            "--boards is for real boards: the simulator has its own ten".into(),
        ));
    }
    crate::slimevr::check_usage(args, slimevr)?;
    let port = args.port.unwrap_or(if slimevr {
        mimu_calib::live::slimevr::packet::PORT
    } else {
        5555
    });
    let addr = if args.simulate.is_some() {
        "127.0.0.1:0".to_string()
    } else {
        format!("{}:{port}", args.bind)
    };
    // Every usage error before anything is bound or started.
    let address = |text: &str, flag: &str| {
        use std::net::ToSocketAddrs;
        match text.to_socket_addrs().map(|mut a| a.next()) {
            Ok(Some(_)) => Ok(()),
            _ => Err(Failure::Usage(format!(
                "--{flag} takes an address such as 127.0.0.1:8080, not {text:?}"
            ))),
        }
    };
    address(&addr, "bind")?;
    if let Some(web) = &args.web {
        address(web, "web")?;
    }
    if slimevr {
        if let Some(seconds) = args.discover {
            return crate::slimevr::discover(&addr, seconds, &stop);
        }
        return crate::slimevr::exec(args, &addr, names, &stop);
    }
    let key = match &args.key {
        Some(path) => Some(read_key_file(path)?),
        None => None,
    };
    let ids = board_ids(args, &names)?;
    let options = ReceiverOptions {
        key: key.clone(),
        ..ReceiverOptions::default()
    };
    let mut host = Host::bind(&addr, &ids, options)?;
    println!(
        "listening on {} for boards {} (Ctrl-C to stop)",
        host.local_addr()?,
        ids.iter()
            .zip(&names)
            .map(|(id, n)| format!("{id} ({n})"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let web = serve_web(args, &stop)?;
    let mut boards = Vec::new();
    let mut person = None;
    if args.simulate.is_some() {
        let p = Arc::new(simulated_person());
        for i in 0..names.len() {
            let sim = BoardSim {
                offset_s: 100.0 * (i as f64 + 1.0),
                drift_ppm: 20.0 - 5.0 * i as f64,
                jitter_ms: 1.0,
                lose_every: 97,
                key: key.clone(),
            };
            boards.push(
                spawn_simulated_board(
                    u16::try_from(i).map_err(fail)?,
                    Arc::clone(&p),
                    sim,
                    host.local_addr()?,
                    host.epoch(),
                    Duration::ZERO,
                    Arc::clone(&stop),
                )
                .map_err(fail)?,
            );
        }
        person = Some(p);
        println!(
            "{} simulated boards started (own clocks, drift, jitter, 1% loss)",
            names.len()
        );
    }
    // The simulator's world is y-up; the BNO055's is z-up.
    let up_glob = if args.simulate.is_some() {
        Vec3::Y
    } else {
        Vec3::Z
    };
    let result = run_live(args, &mut host, up_glob, web, person, names, &stop);
    for b in boards {
        let _ = b.join();
    }
    result
}

/// What the calibration cannot know when its sensors do not share a
/// heading (6-axis IMUs), said after the report; `None` when they do, or
/// when the protocol does not say (the crate's own boards: the paper's
/// BNO055s in 9-axis NDOF mode).
fn heading_note<R: Protocol>(
    host: &Host<R>,
    names: &[String],
    protocol: WireProtocol,
    heading: Heading,
) -> Option<String> {
    let said: Vec<Option<bool>> = (0..names.len()).map(|i| host.heading_shared(i)).collect();
    let pick = |want: Option<bool>| -> Vec<&str> {
        names
            .iter()
            .zip(&said)
            .filter(|(_, s)| **s == want)
            .map(|(n, _)| n.as_str())
            .collect()
    };
    let (six, unknown) = (pick(Some(false)), pick(None));
    let mut note = String::new();
    if !six.is_empty() {
        note.push_str(&format!(
            "\nheading not shared: {} report 6-axis orientations, each in a heading of its own: \
             their segments' headings are right at the N-pose and drift after it (SlimeVR \
             assumes 0.15-0.40 deg/s, 9-24 deg a minute), and so do the joint angles about the \
             vertical; {}\n",
            six.join(", "),
            if heading == Heading::Joints {
                "--heading joints is on: each one's heading error is estimated through the \
                 joints and taken out once the person moves (the status shows each)"
            } else {
                "run with --heading joints to take that out through the joints (the \
                 trackers' accelerations needed), or put the trackers in 9-axis mode (see the \
                 README's SlimeVR section)"
            }
        ));
    }
    if protocol == WireProtocol::Slimevr && !unknown.is_empty() {
        note.push_str(&format!(
            "\nheading: {} did not say whether they fuse a magnetometer (older firmware): if \
             they run 6-axis, their headings are their own and drift after the N-pose\n",
            unknown.join(", ")
        ));
    }
    (!note.is_empty()).then_some(note)
}

/// The person the simulated boards or trackers are worn by: does what
/// the prompts say.
pub fn simulated_person() -> SimPerson {
    SimPerson::reactive(Session::generate(&SessionConfig {
        seed: 42,
        noise_deg: 0.3,
        movement_s: 60.0,
        right_arm_swing_deg: 4.0,
        left_arm_swing_deg: 3.0,
        ..SessionConfig::default()
    }))
}

/// The live page, if asked for.
pub fn serve_web(args: &LiveArgs, stop: &Arc<AtomicBool>) -> Result<Option<Web>, Failure> {
    match &args.web {
        Some(addr) => {
            let web = crate::web::serve(addr, Arc::clone(stop))?;
            println!("web page: http://{}/", web.addr);
            Ok(Some(web))
        }
        None => Ok(None),
    }
}

/// The live system over `host` until Ctrl-C: the session, the page, the
/// recording (closed however it ends); then the simulated boards stop.
pub fn run_live<R: Protocol>(
    args: &LiveArgs,
    host: &mut Host<R>,
    up_glob: Vec3,
    web: Option<Web>,
    person: Option<Arc<SimPerson>>,
    names: Vec<String>,
    stop: &Arc<AtomicBool>,
) -> Result<(), Failure> {
    let mut live = Live::new(up_glob, args, web, person, names)?;
    let result = live.run(host, stop);
    let closed = live.close_recording(host);
    stop.store(true, Ordering::SeqCst);
    result.and(closed)
}

/// A recording being made.
struct Recording {
    recorder: Recorder,
    path: PathBuf,
    start_s: f64,
}

/// The live system's state: the session, the calibration once made, the
/// recording, and what the page shows.
struct Live {
    up_glob: Vec3,
    /// Every board's segment, in the receiver's order.
    names: Vec<String>,
    web: Option<Web>,
    person: Option<Arc<SimPerson>>,
    record_path: Option<PathBuf>,
    session: GuidedSession,
    /// The calibration's frame pipeline (with the heading through the
    /// joints if asked), once calibrated.
    calibrated: Option<Pipeline>,
    recording: Option<Recording>,
    last_recording: Option<(PathBuf, f64)>,
    states: Vec<BoardState>,
    prompt: Option<String>,
    countdown: Option<u32>,
    still: Option<bool>,
    messages: VecDeque<String>,
    report: Option<String>,
    redo: Vec<String>,
    /// The shoulders' sequence shown.
    shoulder: Shoulder,
    /// The pose the session waits for (manual mode).
    ready_for: Option<Phase>,
    /// What the boards speak.
    protocol: WireProtocol,
    version: u64,
    /// What becomes of the headings, and the corrector once calibrated
    /// (through the joints): as asked, else decided at the calibration.
    heading_asked: Option<Heading>,
    heading: Heading,
    /// The newest frame's specific forces, for the corrector.
    acc: Vec<Vec3>,
    /// Per sensor: whether its last value in a frame came without an
    /// acceleration.
    no_acc: Vec<bool>,
}

fn new_session(up_glob: Vec3, manual: bool, names: &[String]) -> Result<GuidedSession, Failure> {
    let sensors: Vec<(&str, Role)> = names
        .iter()
        .map(|n| (n.as_str(), Role::for_segment(n, true)))
        .collect();
    let options = SessionOptions {
        manual,
        ..SessionOptions::default()
    };
    Ok(GuidedSession::new(up_glob, &sensors, options)?)
}

fn secs<R: Protocol>(host: &Host<R>) -> f64 {
    host.now_us() as f64 / 1e6
}

fn phase_key(p: Phase) -> &'static str {
    match p {
        Phase::NPose => "npose",
        Phase::Raise => "raise",
        Phase::TPose => "tpose",
    }
}

impl Live {
    fn new(
        up_glob: Vec3,
        args: &LiveArgs,
        web: Option<Web>,
        person: Option<Arc<SimPerson>>,
        names: Vec<String>,
    ) -> Result<Self, Failure> {
        let manual = web.is_some();
        Ok(Self {
            up_glob,
            session: new_session(up_glob, manual, &names)?,
            web,
            person,
            record_path: args.record.clone(),
            calibrated: None,
            recording: None,
            last_recording: None,
            states: vec![BoardState::Silent; names.len()],
            names,
            prompt: None,
            countdown: None,
            still: None,
            messages: VecDeque::new(),
            report: None,
            redo: Vec::new(),
            shoulder: args.shoulder,
            ready_for: None,
            protocol: args.protocol,
            version: 0,
            heading_asked: args.heading,
            heading: args.heading.unwrap_or_default(),
            acc: Vec::new(),
            no_acc: Vec::new(),
        })
    }

    fn say(&mut self, text: String) {
        println!("{text}");
        self.messages.push_back(text);
        while self.messages.len() > 8 {
            self.messages.pop_front();
        }
    }

    fn run<R: Protocol>(&mut self, host: &mut Host<R>, stop: &AtomicBool) -> Result<(), Failure> {
        if self.web.is_none()
            && let Some(path) = self.record_path.clone()
        {
            self.start_recording(host, &path)?;
        }
        let mut shown = Instant::now();
        let mut published = Instant::now();
        let mut frame = host.new_frame();
        while !stop.load(Ordering::SeqCst) {
            host.poll_until(Instant::now() + Duration::from_millis(10))?;
            while host.next_frame(&mut frame) {
                let t_s = frame.t_s();
                if let Some(r) = self.recording.as_mut() {
                    r.recorder
                        .frame(t_s, &frame.glob_from_sensor, &frame.present)?;
                }
                if self.calibrated.is_none() {
                    self.session
                        .frame(t_s, &frame.glob_from_sensor, frame.is_complete());
                } else if frame.is_complete() {
                    self.take_frame(t_s, &frame)?;
                }
            }
            self.states = (0..self.names.len())
                .map(|i| host.status(i).map_or(BoardState::Silent, |s| s.state))
                .collect();
            if self.calibrated.is_none() {
                self.session.boards(secs(host), &self.states);
            }
            self.events(host)?;
            self.actions(host)?;
            let due_show = self.web.is_none() && shown.elapsed() > Duration::from_millis(100);
            let due_publish = published.elapsed() > Duration::from_millis(50);
            if due_show && self.calibrated.as_ref().is_some_and(|p| p.frames() > 0) {
                shown = Instant::now();
                self.show_angles();
            }
            if due_publish {
                published = Instant::now();
                self.publish(host);
            }
        }
        println!();
        Ok(())
    }

    /// The newest complete frame through the pipeline, its headings
    /// corrected through the joints if asked: learnt from where every IMU
    /// sent its acceleration, else corrected by the estimates so far.
    fn take_frame(
        &mut self,
        t_s: f64,
        frame: &mimu_calib::live::receiver::Frame,
    ) -> Result<(), Failure> {
        let Some(pipeline) = self.calibrated.as_mut() else {
            return Ok(());
        };
        let n = frame.glob_from_sensor.len();
        self.acc.resize(n, Vec3::ZERO);
        self.no_acc.resize(n, false);
        for (i, a) in frame.acc_sensor.iter().enumerate().take(n) {
            self.no_acc[i] = a.is_none();
            self.acc[i] = a.unwrap_or(Vec3::ZERO);
        }
        if frame.acc_sensor.len() == n && !self.no_acc.iter().any(|x| *x) {
            pipeline.push_with_acc(t_s, &frame.glob_from_sensor, &self.acc)
        } else {
            pipeline.push(t_s, &frame.glob_from_sensor)
        }
        .map_err(Failure::from)
    }

    /// The headings through the joints in a line: how many sensors are
    /// tracked, the largest correction, and those without accelerations.
    fn heading_status(&self) -> Option<String> {
        let h = self.calibrated.as_ref()?.headings()?;
        let corrected = h
            .iter()
            .filter(|x| !matches!(x.rating, Rating::Reference | Rating::NoJoint))
            .count();
        let tracking = h.iter().filter(|x| x.rating == Rating::Tracking).count();
        let worst = h.iter().map(|x| x.delta_deg.abs()).fold(0.0f32, f32::max);
        let missing: Vec<&str> = self
            .names
            .iter()
            .zip(&self.no_acc)
            .filter(|(_, m)| **m)
            .map(|(n, _)| n.as_str())
            .collect();
        let mut line = format!("heading {tracking}/{corrected} tracking, up to {worst:.1} deg");
        if !missing.is_empty() {
            line.push_str(&format!(", no accelerations from {}", missing.join(", ")));
        }
        Some(line)
    }

    fn events<R: Protocol>(&mut self, host: &Host<R>) -> Result<(), Failure> {
        while let Some(event) = self.session.poll_event() {
            match event {
                SessionEvent::WaitingForBoards { not_live } => {
                    let names: Vec<String> = not_live
                        .iter()
                        .map(|(i, s)| format!("{} {s}", self.names[*i]))
                        .collect();
                    let n = self.names.len();
                    self.say(format!(
                        "waiting for the boards: {}/{n} live; {}",
                        n - not_live.len(),
                        names.join(", ")
                    ));
                }
                SessionEvent::BoardsReady => {
                    let n = self.names.len();
                    self.say(format!("all {n} boards live and synchronised"));
                }
                SessionEvent::Ready { next } => {
                    self.ready_for = Some(next);
                    self.prompt = None;
                    self.countdown = None;
                    self.say(format!("ready: press {next}"));
                }
                SessionEvent::Prompt {
                    phase,
                    text,
                    seconds,
                } => {
                    self.prompt = Some(text.to_string());
                    self.ready_for = None;
                    self.still = None;
                    self.say(format!(">> {text} ({seconds:.1} s)"));
                    if let Some(p) = &self.person {
                        p.hear(phase, host.now_us() as f64);
                    }
                }
                SessionEvent::Countdown { phase, left_s } => {
                    self.countdown = Some(left_s);
                    if self.web.is_none() {
                        println!("   {phase}: {left_s} s left");
                    }
                }
                SessionEvent::Still { .. } => self.still = Some(true),
                SessionEvent::Restarted { phase, reason } => {
                    self.still = Some(false);
                    let text = match reason {
                        Restart::Moved { sensor, rms_deg } => format!(
                            "{sensor} moved ({rms_deg:.1} degrees RMS): the {phase} starts again, keep still"
                        ),
                        Restart::BoardNotLive { board, state } => format!(
                            "board {} is {state}: waiting for it, then the N-pose again",
                            self.names[board]
                        ),
                    };
                    self.say(text);
                }
                SessionEvent::PhaseDone {
                    phase,
                    start_s,
                    end_s,
                } => {
                    if let Some(r) = self.recording.as_mut() {
                        r.recorder.mark(PhaseMark {
                            phase: Some(phase),
                            start_s,
                            end_s,
                        })?;
                    }
                    self.say(format!("{phase} recorded"));
                }
                SessionEvent::Calibrated(cal) => {
                    // not asked: through the joints where the sensors do
                    // not share a heading, by the trackers' word or the
                    // calibration's
                    let six_axis =
                        (0..self.names.len()).any(|i| host.heading_shared(i) == Some(false));
                    self.heading = self.heading_asked.unwrap_or_else(|| {
                        // the accelerations come from SlimeVR's trackers only
                        let own = six_axis || cal.sensor_headings() == SensorHeadings::Own;
                        if own && self.protocol == WireProtocol::Slimevr {
                            println!(
                                "note: the sensors each have their own heading (6-axis): taking \
                                 them through the joints (--heading joints); --heading as-is \
                                 keeps them"
                            );
                            Heading::Joints
                        } else {
                            Heading::AsIs
                        }
                    });
                    let mut report = cal.report().to_string();
                    if let Some(note) = heading_note(host, &self.names, self.protocol, self.heading)
                    {
                        report.push_str(&note);
                    }
                    println!("\n{report}");
                    self.report = Some(report);
                    self.redo.clear();
                    self.prompt = None;
                    self.countdown = None;
                    let pairs: Vec<(&str, &str)> = self
                        .names
                        .iter()
                        .map(|n| (n.as_str(), n.as_str()))
                        .collect();
                    let rig = Skeleton::paper_ten_link().bind(&cal, &pairs)?;
                    // the calibration's readings were just before the
                    // first frame the pipeline takes
                    let pipeline = Pipeline::new(*cal, rig);
                    self.calibrated = Some(match self.heading {
                        Heading::AsIs => pipeline,
                        Heading::Joints => pipeline.with_heading(HeadingOptions {
                            calibrated_at: CalibratedAt::Start,
                            ..HeadingOptions::default()
                        })?,
                    });
                    self.say("calibrated: move freely".to_string());
                    if let Some(p) = &self.person {
                        p.move_freely(host.now_us() as f64);
                    }
                }
                SessionEvent::Failed { error, redo } => {
                    self.redo = redo.iter().map(ToString::to_string).collect();
                    self.report = Some(format!("calibration failed: {error}"));
                    self.prompt = None;
                    self.countdown = None;
                    self.say(format!(
                        "calibration failed: {error}; redo: {}",
                        self.redo.join(", ")
                    ));
                }
            }
        }
        Ok(())
    }

    fn actions<R: Protocol>(&mut self, host: &Host<R>) -> Result<(), Failure> {
        let Some(web) = &self.web else {
            return Ok(());
        };
        let pending: Vec<_> = web.actions.try_iter().collect();
        for (action, answer) in pending {
            let result = self.act(action, host);
            if let Err(e) = &result {
                self.say(format!("refused: {e}"));
            }
            let _ = answer.send(result);
        }
        Ok(())
    }

    fn act<R: Protocol>(&mut self, action: Action, host: &Host<R>) -> Result<String, String> {
        match action {
            Action::NPose => {
                if self.session.is_finished() {
                    // a new calibration from the start
                    self.session = new_session(self.up_glob, true, &self.names)
                        .map_err(|e| format!("{e:?}"))?;
                    self.calibrated = None;
                    self.report = None;
                    self.session.boards(secs(host), &self.states);
                    while self.session.poll_event().is_some() {}
                }
                self.session.start_npose().map_err(|e| e.to_string())?;
                Ok("N-pose started".into())
            }
            Action::TPose => {
                if self.calibrated.is_some() {
                    return Err("already calibrated: press N-pose to calibrate again".into());
                }
                self.session.start_tpose().map_err(|e| e.to_string())?;
                Ok("raise the arms into the T-pose".into())
            }
            Action::RecordStart => {
                if self.recording.is_some() {
                    return Err("already recording: press Stop first".into());
                }
                let path = self.record_path.clone().unwrap_or_else(|| {
                    let stamp = std::time::SystemTime::now()
                        .duration_since(std::time::UNIX_EPOCH)
                        .map_or(0, |d| d.as_secs());
                    PathBuf::from(format!("mimu-recording-{stamp}.csv"))
                });
                self.start_recording(host, &path)
                    .map_err(|e| format!("{e:?}"))?;
                Ok(format!("recording to {}", path.display()))
            }
            Action::RecordStop => {
                if self.recording.is_none() {
                    return Err("not recording: press Record first".into());
                }
                self.close_recording(host).map_err(|e| format!("{e:?}"))?;
                match &self.last_recording {
                    Some((path, d)) => Ok(format!("recorded {d:.1} s to {}", path.display())),
                    None => Err("not recording: press Record first".into()),
                }
            }
        }
    }

    fn start_recording<R: Protocol>(
        &mut self,
        host: &Host<R>,
        path: &std::path::Path,
    ) -> Result<(), Failure> {
        let names: Vec<&str> = self.names.iter().map(String::as_str).collect();
        let recorder = Recorder::create(path, &names)
            .map_err(|e| Failure::Input(format!("{}: {e}", path.display())))?;
        self.recording = Some(Recording {
            recorder,
            path: path.to_path_buf(),
            start_s: secs(host),
        });
        self.say(format!("recording to {}", path.display()));
        Ok(())
    }

    fn close_recording<R: Protocol>(&mut self, host: &Host<R>) -> Result<(), Failure> {
        let Some(mut r) = self.recording.take() else {
            return Ok(());
        };
        let end_s = secs(host);
        r.recorder.mark(PhaseMark {
            phase: None,
            start_s: r.start_s,
            end_s,
        })?;
        r.recorder.finish()?;
        let duration = end_s - r.start_s;
        self.say(format!(
            "recording complete: {} ({duration:.1} s) and its .phases.csv",
            r.path.display()
        ));
        self.last_recording = Some((r.path, duration));
        Ok(())
    }

    fn show_angles(&self) {
        use std::io::Write;
        let Some(pipeline) = &self.calibrated else {
            return;
        };
        print!(
            "\r  {}   ",
            crate::live_angles::terminal_line(pipeline, self.shoulder)
        );
        if let Some(line) = self.heading_status() {
            print!("| {line}   ");
        }
        let _ = std::io::stdout().flush();
    }

    /// The page's state, as JSON.
    fn publish<R: Protocol>(&mut self, host: &Host<R>) {
        let Some(web) = &self.web else { return };
        let heading = self.calibrated.as_ref().and_then(Pipeline::headings);
        let boards: Vec<serde_json::Value> = (0..self.names.len())
            .map(|i| {
                let s = host.status(i);
                serde_json::json!({
                    "name": self.names[i],
                    "state": self.states[i].to_string(),
                    "rate_hz": s.as_ref().map_or(0.0, |s| s.rate_hz),
                    "lost": s.as_ref().map_or(0, |s| s.counters.lost),
                    "received": s.as_ref().map_or(0, |s| s.counters.received),
                    "heading_deg": heading.and_then(|h| h.get(i)).map(|h| h.delta_deg),
                    "heading_rating": heading.and_then(|h| h.get(i)).map(|h| h.rating.name()),
                    "heading_uncertainty_deg": heading
                        .and_then(|h| h.get(i))
                        .map(|h| h.uncertainty_deg)
                        .filter(|u| u.is_finite()),
                })
            })
            .collect();
        let stage = if self.calibrated.is_some() {
            "calibrated"
        } else if self.session.is_finished() {
            "failed"
        } else {
            self.session.phase().map_or("waiting", phase_key)
        };
        let skeleton = self.calibrated.as_ref().map(|pipeline| {
            let (segments, body) = (pipeline.skeleton().segments(), pipeline.body());
            serde_json::json!({
                "names": segments.iter().map(|s| s.name.clone()).collect::<Vec<_>>(),
                "parents": segments.iter().map(|s| s.parent.map_or(-1, |p| p as i64)).collect::<Vec<_>>(),
                "joints_m": body.joint_m.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
                "ends_m": body.end_m.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
            })
        });
        let angles = self
            .calibrated
            .as_ref()
            .filter(|p| p.frames() > 0)
            .map(|p| crate::live_angles::page_json(p, self.shoulder));
        let recording = match (&self.recording, &self.last_recording) {
            (Some(r), _) => serde_json::json!({
                "active": true,
                "file": r.path.display().to_string(),
                "duration_s": secs(host) - r.start_s,
            }),
            (None, Some((path, d))) => serde_json::json!({
                "active": false,
                "file": path.display().to_string(),
                "duration_s": d,
            }),
            (None, None) => serde_json::json!({"active": false, "file": null, "duration_s": 0.0}),
        };
        let next = if self.calibrated.is_some() || self.session.is_finished() {
            Some("npose")
        } else {
            self.ready_for.map(phase_key)
        };
        self.version += 1;
        let json = serde_json::json!({
            "version": self.version,
            "t_s": secs(host),
            "boards": boards,
            "all_live": self.states.iter().all(|s| *s == BoardState::Live),
            "stage": stage,
            "next": next,
            "prompt": self.prompt,
            "countdown": self.countdown,
            "still": self.still,
            "messages": self.messages,
            "report": self.report,
            "redo": self.redo,
            "skeleton": skeleton,
            "angles": angles,
            "recording": recording,
            "heading": match self.heading {
                Heading::AsIs => "as-is",
                Heading::Joints => "joints",
            },
            "heading_status": self.heading_status(),
        })
        .to_string();
        if let Ok(mut shared) = web.shared.lock() {
            shared.json = json;
            shared.version = self.version;
        }
    }
}
