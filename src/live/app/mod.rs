//! The paper's live application, sans-IO: boards' or trackers' frames and
//! states in, the guided calibration, the frame pipeline and the
//! recording's control inside, and what a person is shown out (states,
//! prompts, messages, the report, angles, headings). `mimu live` is this
//! with sockets, a terminal and a web page around it; a game engine's
//! plugin or a clinic's server can be the same with its own.
//!
//! The shell feeds it, in its loop:
//!
//! - [`LiveApp::boards`] with every board's status (and, where the
//!   protocol says, whether it shares the world's heading);
//! - [`LiveApp::frame`] with every frame the receiver assembles;
//! - [`LiveApp::act`] with the person's buttons (N-pose, T-pose, record);
//!
//! and drains [`LiveApp::poll_event`] (lines to print, prompts a simulated
//! person hears) and reads the view ([`LiveApp::stage`], [`LiveApp::angles`],
//! [`LiveApp::boards_view`], ...). Recordings go through a [`RecordSink`]
//! that the shell opens (a file, for `mimu live`); frames reach it as they
//! arrive.
//!
//! # Example
//!
//! The whole live system on simulated boards, without a socket: see
//! `examples/live_app.rs` (40 lines); in short:
//!
//! ```
//! use mimu_calib::live::app::{Action, LiveApp, LiveOptions};
//! use mimu_calib::live::receiver::{BoardState, Frame};
//! use mimu_calib::Vec3;
//!
//! let names: Vec<String> = ["pelvis", "thorax"].iter().map(|s| s.to_string()).collect();
//! let mut app = LiveApp::new(Vec3::Y, names, LiveOptions { manual: true, ..LiveOptions::default() })?;
//! app.boards(0.0, &[(BoardState::Live, None), (BoardState::Live, None)]);
//! app.act(Action::NPose, 0.0).expect("the boards are live");
//! while let Some(event) = app.poll_event() {
//!     println!("{event:?}");
//! }
//! assert_eq!(app.stage(), "npose");
//! # Ok::<(), mimu_calib::Error>(())
//! ```

mod error;
mod options;
mod record;
mod view;
#[cfg(feature = "vmc")]
mod vmc;

pub use crate::pipeline::Heading;
pub use error::AppError;
pub use options::LiveOptions;
use record::Recording;
pub use record::{OpenRecording, RecordSink};
pub use view::LiveAngles;

use alloc::collections::VecDeque;
use alloc::format;
use alloc::string::{String, ToString};
use alloc::vec;
use alloc::vec::Vec;

use glam::{Quat, Vec3};

use crate::body::heading::{CalibratedAt, HeadingOptions, SensorHeading};
use crate::body::skeleton::{Skeleton, SkeletonPose};
use crate::calib::phase::Phase;
use crate::calib::report::HingeProgress;
use crate::calib::{Method, Role, SensorHeadings};

use crate::formats::recording::PhaseMark;
use crate::live::receiver::{BoardState, BoardStatus, Frame};
use crate::live::session::{GuidedSession, Restart, SessionEvent, SessionOptions};
use crate::pipeline::Pipeline;

/// A person's button.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Start the N-pose (again, after a calibration or a failure: a new
    /// calibration from the start).
    NPose,
    /// Raise the arms into the T-pose.
    TPose,
    /// Start recording.
    RecordStart,
    /// Stop recording.
    RecordStop,
}

/// What the application says to its shell.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum LiveEvent {
    /// A line for the person, also kept in [`LiveApp::messages`].
    Said(String),
    /// A line for the terminal only (a countdown, the report, a note).
    Printed(String),
    /// The session prompts `phase` (a simulated person hears it).
    Prompted(Phase),
    /// Calibrated: the person may move freely.
    Calibrated,
}

/// The live application's state ([module docs](self)).
pub struct LiveApp {
    up_glob: Vec3,
    names: Vec<String>,
    options: LiveOptions,
    session: GuidedSession,
    pipeline: Option<Pipeline>,
    recording: Option<Recording>,
    last_recording: Option<(String, f64)>,
    states: Vec<BoardState>,
    shared: Vec<Option<bool>>,
    statuses: Vec<Option<BoardStatus>>,
    now_s: f64,
    prompt: Option<String>,
    countdown: Option<u32>,
    still: Option<bool>,
    messages: VecDeque<String>,
    report: Option<String>,
    redo: Vec<String>,
    ready_for: Option<Phase>,
    heading: Heading,
    /// The frames since the N-pose's prompt (complete ones, with their
    /// accelerations where every sensor sent one): the heading through
    /// the joints takes them first, so that it knows each joint's
    /// heading from the first frame after the calibration.
    since_npose: Vec<(f64, Vec<Quat>, Option<Vec<Vec3>>)>,
    /// The method said last, and the hinges' last progress.
    said_method: Option<Method>,
    hinges: Vec<HingeProgress>,
    acc: Vec<Vec3>,
    no_acc: Vec<bool>,
    /// The frame's rates, where every sensor sent one (raw boards).
    gyr: Vec<Vec3>,
    /// The last complete frame had every sensor's acceleration.
    frames_acc: bool,
    events: VecDeque<LiveEvent>,
    #[cfg(feature = "vmc")]
    vmc: Option<vmc::VmcOut>,
}

impl core::fmt::Debug for LiveApp {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("LiveApp")
            .field("names", &self.names)
            .field("stage", &self.stage())
            .field("recording", &self.recording.as_ref().map(|r| &r.path))
            .finish_non_exhaustive()
    }
}

/// How many of the last messages the view keeps.
const MESSAGES: usize = 8;

/// The most frames kept from the N-pose on for the heading through the
/// joints (two minutes at 100 Hz).
const MAX_KEPT: usize = 12_000;

fn new_session(
    up_glob: Vec3,
    manual: bool,
    names: &[String],
    method: Option<Method>,
) -> Result<GuidedSession, AppError> {
    let sensors: Vec<(&str, Role)> = names
        .iter()
        .map(|n| (n.as_str(), Role::for_segment(n, true)))
        .collect();
    let options = SessionOptions {
        manual,
        method: method.unwrap_or(Method::Robust),
        functional_fallback: method.is_none(),
        ..SessionOptions::default()
    };
    Ok(GuidedSession::new(up_glob, &sensors, options)?)
}

impl LiveApp {
    /// The application for sensors on the ten-link model's segments
    /// `names` (in the receiver's order), in a world whose up is
    /// `up_glob`.
    ///
    /// # Errors
    ///
    /// As [`GuidedSession::new`]: a name twice, a bad up.
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    pub fn new(up_glob: Vec3, names: Vec<String>, options: LiveOptions) -> Result<Self, AppError> {
        let n = names.len();
        Ok(Self {
            up_glob,
            session: new_session(up_glob, options.manual, &names, options.method)?,
            pipeline: None,
            recording: None,
            last_recording: None,
            states: vec![BoardState::Silent; n],
            shared: vec![None; n],
            statuses: vec![None; n],
            now_s: 0.0,
            prompt: None,
            countdown: None,
            still: None,
            messages: VecDeque::new(),
            report: None,
            redo: Vec::new(),
            ready_for: None,
            heading: options.heading.unwrap_or_default(),
            said_method: None,
            since_npose: Vec::new(),
            hinges: Vec::new(),
            acc: Vec::new(),
            no_acc: Vec::new(),
            gyr: Vec::new(),
            frames_acc: false,
            events: VecDeque::new(),
            #[cfg(feature = "vmc")]
            vmc: None,
            names,
            options,
        })
    }

    /// Starts it at `now_s`: the recording asked for begins here unless
    /// the person presses Record ([`LiveOptions::manual`]).
    ///
    /// # Errors
    ///
    /// The recording's, if it cannot be opened.
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    pub fn start(&mut self, now_s: f64) -> Result<(), AppError> {
        self.now_s = now_s;
        if !self.options.manual && self.options.record.is_some() {
            self.start_recording(now_s)?;
        }
        Ok(())
    }

    fn say(&mut self, text: String) {
        self.messages.push_back(text.clone());
        while self.messages.len() > MESSAGES {
            self.messages.pop_front();
        }
        self.events.push_back(LiveEvent::Said(text));
    }

    /// Every board's state at `now_s`, in the receiver's order: its
    /// status (`None` if silent) and whether it shares the world's heading
    /// where its protocol says.
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    pub fn boards(&mut self, now_s: f64, boards: &[(BoardState, Option<bool>)]) {
        self.now_s = now_s;
        for (i, (state, shared)) in boards.iter().enumerate().take(self.names.len()) {
            self.states[i] = *state;
            self.shared[i] = *shared;
        }
        // the modes are learnt here: noted in the recording once known
        self.note_modes();
        if self.pipeline.is_none() {
            self.choose_method();
            self.session.boards(now_s, &self.states);
        }
        self.drain_session();
        #[cfg(feature = "vmc")]
        {
            let stage = self.stage();
            if let Some(v) = self.vmc.as_mut() {
                v.idle(now_s, stage);
            }
        }
    }

    /// Sends the pose over the VMC protocol from now on
    /// ([`crate::vmc`]): every calibrated frame's body as one frame's
    /// bundles, and the calibration state once a second before; the shell
    /// sends what [`drain_vmc`](Self::drain_vmc) gives.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::app::{LiveApp, LiveOptions};
    /// use mimu_calib::live::receiver::BoardState;
    ///
    /// let names: Vec<String> = ["pelvis", "thorax"].iter().map(|s| s.to_string()).collect();
    /// let mut app = LiveApp::new(mimu_calib::Vec3::Y, names, LiveOptions::default())?;
    /// app.enable_vmc();
    /// app.boards(0.0, &[(BoardState::Live, None), (BoardState::Live, None)]);
    /// let mut sent = Vec::new();
    /// app.drain_vmc(|bundle| sent.push(bundle.to_vec()));
    /// assert_eq!(sent.len(), 1, "the state, before the calibration");
    /// assert!(sent[0].starts_with(b"#bundle\0"));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[cfg(feature = "vmc")]
    #[cfg_attr(docsrs, doc(cfg(feature = "vmc")))]
    pub fn enable_vmc(&mut self) {
        let skeleton = self
            .pipeline
            .as_ref()
            .map_or_else(Skeleton::paper_ten_link, |p| p.skeleton().clone());
        // the ten-link model and the pipeline's skeleton have a pelvis
        self.vmc = vmc::VmcOut::new(&skeleton).ok();
    }

    /// Every VMC bundle made since the last call, to `send` (one datagram
    /// each, oldest first), if VMC is on ([`enable_vmc`](Self::enable_vmc));
    /// the oldest are dropped when more than a quarter of a second waits.
    ///
    /// # Example
    ///
    /// See [`enable_vmc`](Self::enable_vmc).
    #[cfg(feature = "vmc")]
    #[cfg_attr(docsrs, doc(cfg(feature = "vmc")))]
    pub fn drain_vmc(&mut self, send: impl FnMut(&[u8])) {
        if let Some(v) = self.vmc.as_mut() {
            v.drain(send);
        }
    }

    /// How many VMC bundles were dropped because none were taken in time.
    ///
    /// # Example
    ///
    /// ```
    /// # use mimu_calib::live::app::{LiveApp, LiveOptions};
    /// # let mut app = LiveApp::new(mimu_calib::Vec3::Y, vec!["pelvis".into()], LiveOptions::default())?;
    /// app.enable_vmc();
    /// assert_eq!(app.vmc_dropped(), 0);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[cfg(feature = "vmc")]
    #[cfg_attr(docsrs, doc(cfg(feature = "vmc")))]
    #[must_use]
    pub fn vmc_dropped(&self) -> u64 {
        self.vmc.as_ref().map_or(0, vmc::VmcOut::dropped)
    }

    /// Not asked: the functional method when a board says it is 6-axis,
    /// else the robust one (with the functional fallback), while the
    /// N-pose is not yet recorded.
    fn choose_method(&mut self) {
        if self.options.method.is_some() {
            return;
        }
        let method = if self.shared.contains(&Some(false)) {
            Method::Functional
        } else {
            Method::Robust
        };
        if method != self.session.method() {
            self.session.set_method(method);
        }
    }

    /// Says the method in use, once per choice.
    fn say_method(&mut self) {
        let method = self.session.method();
        if self.said_method == Some(method) {
            return;
        }
        self.said_method = Some(method);
        let why = match (method, self.options.method.is_some()) {
            (_, true) => "as asked",
            (Method::Functional, false) => {
                "the trackers report 6-axis orientations, each in a heading of its own: \
                 N-pose, then walk on the spot; no T-pose"
            }
            _ => "N-pose, then T-pose; the functional method if the arms' headings disagree",
        };
        self.say(format!("method: {} ({why})", method.name()));
    }

    /// Every board's full status, for the view ([`LiveApp::boards_view`]);
    /// the states are taken as [`LiveApp::boards`] takes them.
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    pub fn statuses(&mut self, now_s: f64, statuses: &[(Option<BoardStatus>, Option<bool>)]) {
        let boards: Vec<(BoardState, Option<bool>)> = statuses
            .iter()
            .map(|(s, h)| (s.as_ref().map_or(BoardState::Silent, |s| s.state), *h))
            .collect();
        for (i, (s, _)) in statuses.iter().enumerate().take(self.names.len()) {
            self.statuses[i].clone_from(s);
        }
        self.boards(now_s, &boards);
    }

    /// One frame from the receiver, at `t_s`: recorded if a recording is
    /// on; into the calibration until it is made, then through the
    /// pipeline (complete frames only), with the accelerations where every
    /// sensor sent one, and the angular rates too where every sensor sent
    /// those (raw boards: [`Pipeline::push_with_rates`](crate::pipeline::Pipeline::push_with_rates)).
    ///
    /// # Errors
    ///
    /// The recording's or the pipeline's.
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    pub fn frame(&mut self, t_s: f64, frame: &Frame) -> Result<(), AppError> {
        if let Some(r) = self.recording.as_mut() {
            r.frame(t_s, frame)?;
        }
        let complete = frame.is_complete();
        if complete {
            self.frames_acc = frame.acc_sensor.iter().all(Option::is_some);
        }
        let Some(pipeline) = self.pipeline.as_mut() else {
            if complete && self.session.phase().is_some() && self.since_npose.len() < MAX_KEPT {
                let acc: Option<Vec<Vec3>> = frame.acc_sensor.iter().copied().collect();
                self.since_npose
                    .push((t_s, frame.glob_from_sensor.clone(), acc));
            }
            self.session.frame(t_s, &frame.glob_from_sensor, complete);
            self.drain_session();
            return Ok(());
        };
        if !complete {
            return Ok(());
        }
        let n = frame.glob_from_sensor.len();
        self.acc.resize(n, Vec3::ZERO);
        self.no_acc.resize(n, false);
        for (i, a) in frame.acc_sensor.iter().enumerate().take(n) {
            self.no_acc[i] = a.is_none();
            self.acc[i] = a.unwrap_or(Vec3::ZERO);
        }
        if frame.acc_sensor.len() == n && !self.no_acc.iter().any(|x| *x) {
            self.gyr.clear();
            self.gyr
                .extend(frame.gyr_sensor.iter().take(n).map_while(|g| *g));
            if self.gyr.len() == n {
                // raw boards' rates: derivatives without differencing
                pipeline.push_with_rates(t_s, &frame.glob_from_sensor, &self.acc, &self.gyr)?;
            } else {
                pipeline.push_with_acc(t_s, &frame.glob_from_sensor, &self.acc)?;
            }
        } else {
            pipeline.push(t_s, &frame.glob_from_sensor)?;
        }
        #[cfg(feature = "vmc")]
        if let Some(v) = self.vmc.as_mut() {
            v.frame(t_s, pipeline.skeleton(), pipeline.body());
        }
        Ok(())
    }

    /// One turn of a live loop over `host`: waits for packets until
    /// `deadline` ([`Host::poll_until`](crate::live::host::Host::poll_until)),
    /// then takes every frame assembled meanwhile (through `frame`, a
    /// buffer of [`Host::new_frame`](crate::live::host::Host::new_frame))
    /// and every board's status and heading.
    ///
    /// # Errors
    ///
    /// The socket's ([`LiveError::Io`](crate::live::LiveError::Io)); as
    /// [`LiveApp::frame`].
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    pub fn feed<R: crate::live::host::Protocol>(
        &mut self,
        host: &mut crate::live::host::Host<R>,
        frame: &mut Frame,
        deadline: std::time::Instant,
    ) -> Result<(), AppError> {
        host.poll_until(deadline)?;
        while host.next_frame(frame) {
            self.frame(frame.t_s(), frame)?;
        }
        let boards: Vec<_> = (0..self.names.len())
            .map(|i| (host.status(i).ok(), host.heading_shared(i)))
            .collect();
        #[allow(clippy::cast_precision_loss)]
        self.statuses(host.now_us() as f64 / 1e6, &boards);
        Ok(())
    }

    /// The person's button, at `now_s`: what it did, or why it was
    /// refused (also said).
    ///
    /// # Errors
    ///
    /// The refusal, in words for the person.
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    pub fn act(&mut self, action: Action, now_s: f64) -> Result<String, String> {
        self.now_s = now_s;
        let result = self.act_inner(action, now_s);
        if let Err(e) = &result {
            self.say(format!("refused: {e}"));
        }
        self.drain_session();
        result
    }

    fn act_inner(&mut self, action: Action, now_s: f64) -> Result<String, String> {
        match action {
            Action::NPose => {
                if self.session.is_finished() {
                    // a new calibration from the start
                    self.session =
                        new_session(self.up_glob, true, &self.names, self.options.method)
                            .map_err(|e| e.to_string())?;
                    self.pipeline = None;
                    self.report = None;
                    self.hinges.clear();
                    self.choose_method();
                    self.session.boards(now_s, &self.states);
                    while self.session.poll_event().is_some() {}
                }
                self.session.start_npose().map_err(|e| e.to_string())?;
                Ok("N-pose started".into())
            }
            Action::TPose => {
                if self.pipeline.is_some() {
                    return Err("already calibrated: press N-pose to calibrate again".into());
                }
                self.session.start_tpose().map_err(|e| e.to_string())?;
                Ok("raise the arms into the T-pose".into())
            }
            Action::RecordStart => {
                if self.recording.is_some() {
                    return Err("already recording: press Stop first".into());
                }
                self.start_recording(now_s).map_err(|e| e.to_string())?;
                let path = self.recording.as_ref().map_or("", |r| r.path.as_str());
                Ok(format!("recording to {path}"))
            }
            Action::RecordStop => {
                if self.recording.is_none() {
                    return Err("not recording: press Record first".into());
                }
                self.close_recording(now_s).map_err(|e| e.to_string())?;
                match &self.last_recording {
                    Some((path, d)) => Ok(format!("recorded {d:.1} s to {path}")),
                    None => Err("not recording: press Record first".into()),
                }
            }
        }
    }

    fn start_recording(&mut self, now_s: f64) -> Result<(), AppError> {
        let Some(open) = self.options.open.as_mut() else {
            return Err(crate::live::LiveError::NoRecording.into());
        };
        let r = Recording::open(open, self.options.record.as_deref(), &self.names, now_s)?;
        self.say(format!("recording to {}", r.path));
        self.recording = Some(r);
        self.note_modes();
        Ok(())
    }

    /// Notes in the recording each sensor's 6- or 9-axis mode, once its
    /// tracker has said it (and again if it changes).
    fn note_modes(&mut self) {
        if let Some(r) = self.recording.as_mut()
            && let Err(e) = r.note_modes(&self.names, &self.shared)
        {
            self.events
                .push_back(LiveEvent::Printed(format!("recording: {e}")));
        }
    }

    /// Closes the recording, if one is on, at `now_s`: its whole span
    /// marked, everything written. A shell calls it when it stops, however
    /// it stops.
    ///
    /// # Errors
    ///
    /// The sink's.
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    pub fn close_recording(&mut self, now_s: f64) -> Result<(), AppError> {
        let Some(r) = self.recording.take() else {
            return Ok(());
        };
        let (path, duration) = r.close(now_s)?;
        self.say(format!(
            "recording complete: {path} ({duration:.1} s) and its .phases.csv"
        ));
        self.last_recording = Some((path, duration));
        Ok(())
    }

    /// The next thing to say or do, oldest first.
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    pub fn poll_event(&mut self) -> Option<LiveEvent> {
        self.events.pop_front()
    }

    fn drain_session(&mut self) {
        while let Some(event) = self.session.poll_event() {
            if let Err(e) = self.on_session(event) {
                self.say(format!("recording: {e}"));
            }
        }
    }

    fn on_session(&mut self, event: SessionEvent) -> Result<(), AppError> {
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
                if phase == Phase::NPose {
                    self.say_method();
                    // a new N-pose: the frames before it are not its
                    self.since_npose.clear();
                }
                self.prompt = Some(text.to_string());
                self.ready_for = None;
                self.still = None;
                // the pose before's countdown is not this one's
                self.countdown = None;
                self.say(format!(">> {text} ({seconds:.1} s)"));
                self.events.push_back(LiveEvent::Prompted(phase));
            }
            SessionEvent::Countdown { phase, left_s } => {
                self.countdown = Some(left_s);
                if !self.options.manual {
                    self.events
                        .push_back(LiveEvent::Printed(format!("   {phase}: {left_s} s left")));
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
                    r.sink.mark(PhaseMark {
                        phase: Some(phase),
                        start_s,
                        end_s,
                    })?;
                }
                self.say(format!("{phase} recorded"));
            }
            SessionEvent::Motion { hinges } => {
                let line: Vec<String> = hinges
                    .iter()
                    .map(|h| format!("{} {:.0} %", h.joint(), h.percent))
                    .collect();
                self.events.push_back(LiveEvent::Printed(format!(
                    "   motion: {}",
                    line.join(", ")
                )));
                self.hinges = hinges;
            }
            SessionEvent::MethodChanged { method, reason } => {
                self.said_method = Some(method);
                self.say(format!(
                    "method: {} ({reason}: the sensors do not share a heading; the N-pose is \
                     kept, walk on the spot instead of the T-pose)",
                    method.name()
                ));
            }
            SessionEvent::Calibrated(cal) => self.calibrated(*cal)?,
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
        Ok(())
    }

    fn calibrated(&mut self, cal: crate::calib::Calibration) -> Result<(), AppError> {
        // not asked: through the joints where the sensors do not share a
        // heading, by the trackers' word or the calibration's, and where
        // they send the accelerations it needs
        let six_axis = self.shared.contains(&Some(false));
        let own = six_axis || cal.sensor_headings() == SensorHeadings::Own;
        // as the options say, or as the frames show (raw boards)
        let accelerations = self.options.accelerations || self.frames_acc;
        self.heading = match self.options.heading {
            Some(h) => h,
            None if own && accelerations => {
                self.events.push_back(LiveEvent::Printed(
                    "note: the sensors each have their own heading (6-axis): taking them \
                     through the joints (--heading joints); --heading as-is keeps them"
                        .into(),
                ));
                Heading::Joints
            }
            None => Heading::AsIs,
        };
        let mut report = cal.report().to_string();
        if let Some(note) =
            view::heading_note(&self.names, &self.shared, accelerations, self.heading)
        {
            report.push_str(&note);
        }
        self.events
            .push_back(LiveEvent::Printed(format!("\n{report}")));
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
        // the calibration's readings were just before the first frame the
        // pipeline takes
        let pipeline = Pipeline::new(cal, rig);
        let mut pipeline = match self.heading {
            Heading::AsIs => pipeline,
            Heading::Joints => pipeline.with_heading(HeadingOptions {
                calibrated_at: CalibratedAt::Start,
                ..HeadingOptions::default()
            })?,
        };
        // the heading through the joints from the N-pose on: the frames
        // of the calibration first (its motion moved the joints), so that
        // the first live frame has every joint's heading it showed
        let kept = core::mem::take(&mut self.since_npose);
        if self.heading == Heading::Joints {
            for (t, q, acc) in &kept {
                match acc {
                    Some(acc) => pipeline.push_with_acc(*t, q, acc)?,
                    None => pipeline.push(*t, q)?,
                }
            }
        }
        self.pipeline = Some(pipeline);
        self.say("calibrated: move freely".to_string());
        self.events.push_back(LiveEvent::Calibrated);
        Ok(())
    }

    /// Where the session is: `waiting`, `npose`, `raise`, `tpose`,
    /// `motion`, `calibrated` or `failed`.
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    #[must_use]
    pub fn stage(&self) -> &'static str {
        if self.pipeline.is_some() {
            "calibrated"
        } else if self.session.is_finished() {
            "failed"
        } else {
            self.session.phase().map_or("waiting", Phase::key)
        }
    }

    /// The calibration method in use (as asked, or as chosen: see
    /// [`LiveOptions::method`]): `paper`, `robust`, `static` or
    /// `functional`.
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    #[must_use]
    pub fn method(&self) -> &'static str {
        self.session.method().name()
    }

    /// The motion's hinges and how much of what each fit needs it has
    /// seen (the page's bars), from the last check; empty before the
    /// motion.
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    #[must_use]
    pub fn hinges(&self) -> &[HingeProgress] {
        &self.hinges
    }

    /// The button the person should press next (`npose`, `tpose`), if
    /// the session waits for one.
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    #[must_use]
    pub fn next(&self) -> Option<&'static str> {
        if self.pipeline.is_some() || self.session.is_finished() {
            Some("npose")
        } else {
            self.ready_for.map(Phase::key)
        }
    }

    /// The prompt shown, the countdown's seconds left, and whether the
    /// person holds still (when a still pose is checked).
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    #[must_use]
    pub fn prompt(&self) -> (Option<&str>, Option<u32>, Option<bool>) {
        (self.prompt.as_deref(), self.countdown, self.still)
    }

    /// The last eight lines said, oldest first.
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    pub fn messages(&self) -> impl Iterator<Item = &str> {
        self.messages.iter().map(String::as_str)
    }

    /// The calibration's report (with the headings' note), or why it
    /// failed, and the poses to redo.
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    #[must_use]
    pub fn report(&self) -> (Option<&str>, &[String]) {
        (self.report.as_deref(), &self.redo)
    }

    /// The boards' names, in the receiver's order.
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    #[must_use]
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Every board: its state, its last full status (if the shell gave it,
    /// [`LiveApp::statuses`]) and its heading through the joints (once
    /// calibrated with it).
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    pub fn boards_view(
        &self,
    ) -> impl Iterator<
        Item = (
            &str,
            BoardState,
            Option<&BoardStatus>,
            Option<&SensorHeading>,
        ),
    > {
        let headings = self.pipeline.as_ref().and_then(Pipeline::headings);
        self.names.iter().enumerate().map(move |(i, n)| {
            (
                n.as_str(),
                self.states[i],
                self.statuses[i].as_ref(),
                headings.and_then(|h| h.get(i)),
            )
        })
    }

    /// Whether every board is live.
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    #[must_use]
    pub fn all_live(&self) -> bool {
        self.states.iter().all(|s| *s == BoardState::Live)
    }

    /// The pipeline, once calibrated: the body and its angles.
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    #[must_use]
    pub fn pipeline(&self) -> Option<&Pipeline> {
        self.pipeline.as_ref()
    }

    /// The skeleton and its last body, once calibrated.
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    #[must_use]
    pub fn body(&self) -> Option<(&Skeleton, &SkeletonPose)> {
        self.pipeline.as_ref().map(|p| (p.skeleton(), p.body()))
    }

    /// The angles shown, once a frame went through the pipeline.
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    #[must_use]
    pub fn angles(&self) -> Option<LiveAngles> {
        let p = self.pipeline.as_ref().filter(|p| p.frames() > 0)?;
        Some(LiveAngles::of(p, self.options.shoulder))
    }

    /// The heading: as asked, or as decided at the calibration.
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    #[must_use]
    pub fn heading(&self) -> Heading {
        self.heading
    }

    /// The heading through the joints in a line (tracked sensors, the
    /// largest correction, those without accelerations), once calibrated
    /// with it.
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    #[must_use]
    pub fn heading_status(&self) -> Option<String> {
        let h = self.pipeline.as_ref()?.headings()?;
        Some(view::heading_status(h, &self.names, &self.no_acc))
    }

    /// The recording: the path of the one on (and since when, seconds),
    /// else of the last one (and how long it was).
    ///
    /// # Example
    ///
    /// See `examples/live_app.rs`.
    #[must_use]
    pub fn recording(&self) -> (bool, Option<&str>, f64) {
        match (&self.recording, &self.last_recording) {
            (Some(r), _) => (true, Some(r.path.as_str()), self.now_s - r.start_s),
            (None, Some((path, d))) => (false, Some(path.as_str()), *d),
            (None, None) => (false, None, 0.0),
        }
    }
}
