//! The guided calibration session: N-pose, raise, T-pose (the N/T
//! methods), or N-pose and motion (the functional method), as a state
//! machine that any UI drives (the terminal example, a browser page). It
//! is sans-IO like the receiver: it takes the boards' states and the
//! frames, with their times, and hands out [`SessionEvent`]s to show.
//!
//! ```text
//!  waiting for boards ──all live──> N-pose: prompt, settle, hold ──> raise ──> T-pose: prompt, settle, hold ──> finish
//!        ^                                 │ moved: restart the pose │               │ moved: restart the pose   │ arms' headings differ
//!        │                                 │                         │ (functional)  │                           │ (functional_fallback)
//!        │                                 │                         └──> motion: a hinge fitted every 0.5 s <────┘
//!        │                                 │                              until all accepted, or the limit ──> finish
//!        └──────── a board not live ───────┴──────────────────────────────────────────────┘ (from the N-pose)
//! ```
//!
//! - **The motion** ([`Method::Functional`]): after the N-pose, "walk on
//!   the spot, bend your knees and elbows"; every
//!   [`SessionOptions::progress_every_s`] each hinge not yet accepted is
//!   fitted on the motion so far ([`Calibrator::hinge_progress`]) and the
//!   bars are sent ([`SessionEvent::Motion`]). It ends by itself when
//!   every hinge's fit is accepted; at [`SessionOptions::motion_max_s`] it
//!   calibrates if every knee's is (an elbow left out is named in the
//!   report), else fails naming the knee that lacked motion.
//!
//! - **Boards first.** No prompt is given until every board is
//!   [live](BoardState::Live) (receiving, clock synchronised); a board
//!   that stops being live during the calibration sends the session back
//!   to waiting, and then to the N-pose.
//! - **Stillness from the data**, with the calibrator's own rule
//!   ([`Calibrator::check_still`]), every [`SessionOptions::check_every_s`]
//!   while a pose is held: a person who moves is told at once, and the pose
//!   starts again (at most [`SessionOptions::max_restarts`] times).
//! - **Windows with margins.** After each still-pose prompt, the first
//!   [`SessionOptions::settle_s`] are not used (the person gets into the
//!   pose); the raise runs from its prompt until the T-pose is held, so the
//!   axis fit sees the whole motion.
//! - **Time** is the frames' own (host seconds): the phases follow the data
//!   as it arrives, whatever the latency.
//! - **The end** is [`SessionEvent::Calibrated`] with the calibration and
//!   its quality report, or [`SessionEvent::Failed`] with the error and the
//!   phases to redo.

use alloc::boxed::Box;
use alloc::collections::VecDeque;
use alloc::string::String;
use alloc::vec::Vec;

use glam::{Quat, Vec3};

use crate::calib::error::{CalibError, QualityError};
use crate::calib::phase::Phase;
use crate::calib::report::HingeProgress;
use crate::calib::{Calibration, CalibrationOptions, Calibrator, Hinge, Method, Role};
use crate::live::LiveError;
use crate::live::receiver::BoardState;

/// What the person is asked to do in each phase.
#[must_use]
pub fn prompt_text(phase: Phase) -> &'static str {
    match phase {
        Phase::NPose => "N-pose: stand still, arms along the body, palms on the thighs",
        Phase::Raise => "raise both arms sideways to a T-pose, in one smooth motion",
        Phase::TPose => "T-pose: hold still, arms straight out, thumbs forward",
        Phase::Motion => "walk on the spot, bend your knees and elbows",
    }
}

/// The session's timing and rules, with units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SessionOptions {
    /// After a still-pose prompt, seconds not used while the person gets
    /// into the pose (default 1).
    pub settle_s: f64,
    /// How long the N-pose is held, seconds (default 3).
    pub npose_s: f64,
    /// How long the raise takes, seconds (default 2).
    pub raise_s: f64,
    /// How long the T-pose is held, seconds (default 3).
    pub tpose_s: f64,
    /// How often stillness is checked while a pose is held, seconds
    /// (default 0.5).
    pub check_every_s: f64,
    /// How many times one pose may start again before the session fails
    /// (default 3).
    pub max_restarts: u32,
    /// How long a board may be other than live while a pose is under way
    /// before the pose starts again, seconds (default 0.5). A brief blip,
    /// such as a clock bound widened by a loaded host, does not throw the
    /// pose away; its incomplete frames are simply not used.
    pub board_grace_s: f64,
    /// The calibration method (default [`Method::Robust`]). With
    /// [`Method::Functional`] the N-pose is followed by the motion
    /// ([`Phase::Motion`]), not by the raise and the T-pose.
    pub method: Method,
    /// The longest the motion may take, seconds (default 20): it ends by
    /// itself as soon as every hinge's fit is accepted, else here, with
    /// the calibration if every knee's is (an elbow that is not is left
    /// out, named in the report), or failing with the refusal of the
    /// first knee that lacked motion.
    pub motion_max_s: f64,
    /// How often a hinge's fit is made while the person moves, seconds
    /// (default 0.5): the first check fits every hinge, each later one the
    /// next not yet accepted (a [`Calibrator::hinge_progress`] costs tens
    /// of milliseconds of the live loop's time).
    pub progress_every_s: f64,
    /// With an N/T method: where the arms disagree on forward because the
    /// sensors do not share a heading ([`QualityError::HeadingsDiffer`],
    /// [`QualityError::ArmsDisagree`]), go on with the functional method's
    /// motion (the N-pose kept, [`SessionEvent::MethodChanged`]) rather
    /// than fail (default `false`).
    pub functional_fallback: bool,
    /// The calibration's thresholds (the stillness rule among them).
    pub calibration: CalibrationOptions,
    /// Whether the person (or a UI's buttons, as the paper's N-pose and
    /// T-pose buttons) starts each pose with
    /// [`GuidedSession::start_npose`] and [`GuidedSession::start_tpose`],
    /// rather than the session going on by itself (default `false`).
    pub manual: bool,
}

impl Default for SessionOptions {
    fn default() -> Self {
        Self {
            settle_s: 1.0,
            npose_s: 3.0,
            raise_s: 2.0,
            tpose_s: 3.0,
            check_every_s: 0.5,
            max_restarts: 3,
            board_grace_s: 0.5,
            method: Method::Robust,
            motion_max_s: 20.0,
            progress_every_s: 0.5,
            functional_fallback: false,
            calibration: CalibrationOptions::default(),
            manual: false,
        }
    }
}

/// Why a pose starts again.
#[derive(Debug, Clone, PartialEq)]
pub enum Restart {
    /// The person moved: a sensor's spread exceeded the stillness rule.
    Moved {
        /// The sensor's name.
        sensor: String,
        /// Its spread, degrees RMS.
        rms_deg: f32,
    },
    /// A board stopped being live.
    BoardNotLive {
        /// The board's index.
        board: usize,
        /// Its state.
        state: BoardState,
    },
}

/// What a UI shows.
#[derive(Debug, Clone, PartialEq)]
pub enum SessionEvent {
    /// Not every board is live yet: those that are not, by index and
    /// state.
    WaitingForBoards {
        /// The boards that are not live.
        not_live: Vec<(usize, BoardState)>,
    },
    /// Every board is live: the session begins.
    BoardsReady,
    /// Ask the person to do this.
    Prompt {
        /// The phase.
        phase: Phase,
        /// What to say.
        text: &'static str,
        /// How long it lasts, seconds (without the settling time).
        seconds: f64,
    },
    /// Whole seconds left of the current phase (from its length down to
    /// 1).
    Countdown {
        /// The phase.
        phase: Phase,
        /// Seconds left, rounded up.
        left_s: u32,
    },
    /// A stillness check passed.
    Still {
        /// The pose.
        phase: Phase,
    },
    /// The pose starts again, and why.
    Restarted {
        /// The pose.
        phase: Phase,
        /// Why.
        reason: Restart,
    },
    /// A phase is recorded: its window, host seconds (the frames with
    /// `start_s <= t < end_s` are the ones used; the raise ends where the
    /// T-pose hold begins). Replaying a recording's frames with these
    /// windows calibrates to the same.
    PhaseDone {
        /// The phase.
        phase: Phase,
        /// Its start, seconds.
        start_s: f64,
        /// Its end, seconds.
        end_s: f64,
    },
    /// In manual mode ([`SessionOptions::manual`]): the session waits for
    /// the person to start `next` ([`GuidedSession::start_npose`],
    /// [`GuidedSession::start_tpose`]).
    Ready {
        /// The pose to start: the N-pose once every board is live, the
        /// T-pose (with the raise before it) once the N-pose is recorded.
        next: Phase,
    },
    /// The motion's hinges, how much of what each fit needs it has seen
    /// (every [`SessionOptions::progress_every_s`] during the motion).
    Motion {
        /// Every hinge, in the order added.
        hinges: Vec<HingeProgress>,
    },
    /// The method changed ([`SessionOptions::functional_fallback`]): the
    /// motion follows.
    MethodChanged {
        /// The method now.
        method: Method,
        /// Why the one before could not calibrate.
        reason: CalibError,
    },
    /// The calibration, with its quality report.
    Calibrated(Box<Calibration>),
    /// The session failed: the error and what to redo.
    Failed {
        /// What went wrong.
        error: CalibError,
        /// The phases to record again.
        redo: Vec<Phase>,
    },
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Stage {
    Waiting,
    /// Manual mode: every board live, waiting for `start_npose`.
    Ready,
    /// Manual mode: the N-pose recorded, waiting for `start_tpose`.
    AwaitTPose,
    Settle {
        phase: Phase,
        until_s: f64,
    },
    Hold {
        phase: Phase,
        start_s: f64,
        end_s: f64,
        next_check_s: f64,
    },
    Raise {
        start_s: f64,
        end_s: f64,
    },
    Motion {
        start_s: f64,
        end_s: f64,
        next_check_s: f64,
    },
    Finished,
}

/// The guided session. See the [module docs](self).
#[derive(Debug, Clone)]
pub struct GuidedSession {
    calibrator: Calibrator,
    names: Vec<String>,
    options: SessionOptions,
    stage: Stage,
    events: VecDeque<SessionEvent>,
    restarts: [u32; 4],
    /// The method in use ([`SessionOptions::method`], or the functional
    /// one after a fallback).
    method: Method,
    /// The hinges' last progress, in the order added, and the last one
    /// fitted.
    hinges: Vec<HingeProgress>,
    next_hinge: usize,
    /// The raise is being recorded (from its prompt to the T-pose hold).
    raise_open: Option<f64>,
    last_countdown: Option<u32>,
    last_waiting: Option<Vec<(usize, BoardState)>>,
    calibration: Option<Calibration>,
    /// The time of the last call to [`GuidedSession::boards`].
    now_s: f64,
    /// Since when a board has not been live, during a pose.
    not_live_since: Option<f64>,
}

/// The phases to record again after `error`: what a [`QualityError`] says
/// ([`QualityError::redo`]: its poses, then the motion if it says so), and
/// every phase of `method`'s flow for anything else.
fn redo_for(error: &CalibError, method: Method) -> Vec<Phase> {
    match error {
        CalibError::Quality(q) if !q.redo().phases.is_empty() || q.redo().motion => {
            let redo = q.redo();
            let mut phases = redo.phases.to_vec();
            if redo.motion {
                phases.push(Phase::Motion);
            }
            phases
        }
        _ if method == Method::Functional => alloc::vec![Phase::NPose, Phase::Motion],
        _ => alloc::vec![Phase::NPose, Phase::Raise, Phase::TPose],
    }
}

const fn index(phase: Phase) -> usize {
    match phase {
        Phase::NPose => 0,
        Phase::Raise => 1,
        Phase::TPose => 2,
        Phase::Motion => 3,
    }
}

/// The ten-link model's hinges, by its segments' names: the knees, then
/// the elbows.
const TEN_LINK_HINGES: [(&str, &str, Hinge); 4] = [
    ("r_thigh", "r_shank", Hinge::Knee),
    ("l_thigh", "l_shank", Hinge::Knee),
    ("r_upper_arm", "r_forearm", Hinge::Elbow),
    ("l_upper_arm", "l_forearm", Hinge::Elbow),
];

impl GuidedSession {
    /// A session for `sensors` (name and role, in frame order) in a world
    /// whose up is `up_glob`. The ten-link model's hinges whose two
    /// segments are among `sensors` (`r_thigh` and `r_shank` for the right
    /// knee, `r_upper_arm` and `r_forearm` for the right elbow, and the
    /// left's) are the functional method's; [`GuidedSession::add_hinge`]
    /// adds others.
    ///
    /// # Errors
    ///
    /// Whatever [`Calibrator::add_sensor`] refuses (a repeated name, a
    /// second reference).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Role, Side, Vec3};
    /// use mimu_calib::live::receiver::BoardState;
    /// use mimu_calib::live::session::{GuidedSession, SessionEvent, SessionOptions};
    ///
    /// let sensors = [("pelvis", Role::Reference), ("r_upper_arm", Role::Arm(Side::Right))];
    /// let mut s = GuidedSession::new(Vec3::Z, &sensors, SessionOptions::default())?;
    /// s.boards(0.0, &[BoardState::Live, BoardState::Unsynced]);
    /// assert!(matches!(s.poll_event(), Some(SessionEvent::WaitingForBoards { .. })));
    /// s.boards(0.5, &[BoardState::Live, BoardState::Live]);
    /// assert_eq!(s.poll_event(), Some(SessionEvent::BoardsReady));
    /// assert!(matches!(s.poll_event(), Some(SessionEvent::Prompt { .. })));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn new(
        up_glob: Vec3,
        sensors: &[(&str, Role)],
        options: SessionOptions,
    ) -> Result<Self, CalibError> {
        let mut calibrator = Calibrator::new(up_glob, options.calibration);
        for (name, role) in sensors {
            calibrator.add_sensor(name, *role)?;
        }
        let has = |n: &str| sensors.iter().any(|(s, _)| *s == n);
        for (parent, child, hinge) in TEN_LINK_HINGES {
            if has(parent) && has(child) {
                calibrator.add_hinge(parent, child, hinge)?;
            }
        }
        Ok(Self {
            method: options.method,
            hinges: Vec::new(),
            next_hinge: 0,
            calibrator,
            names: sensors.iter().map(|(n, _)| String::from(*n)).collect(),
            options,
            stage: Stage::Waiting,
            events: VecDeque::new(),
            restarts: [0; 4],
            raise_open: None,
            last_countdown: None,
            last_waiting: None,
            calibration: None,
            now_s: 0.0,
            not_live_since: None,
        })
    }

    /// The next event to show, oldest first.
    pub fn poll_event(&mut self) -> Option<SessionEvent> {
        self.events.pop_front()
    }

    /// Whether the session has ended (calibrated or failed).
    #[must_use]
    pub fn is_finished(&self) -> bool {
        self.stage == Stage::Finished
    }

    /// The calibration, once made.
    #[must_use]
    pub fn calibration(&self) -> Option<&Calibration> {
        self.calibration.as_ref()
    }

    /// Adds a hinge for the functional method (the ten-link model's are
    /// added by [`GuidedSession::new`]), as [`Calibrator::add_hinge`].
    ///
    /// # Errors
    ///
    /// As [`Calibrator::add_hinge`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Hinge, Role, Vec3};
    /// use mimu_calib::live::session::{GuidedSession, SessionOptions};
    ///
    /// let sensors = [("pelvis", Role::Reference), ("thigh", Role::Segment), ("shank", Role::Segment)];
    /// let mut s = GuidedSession::new(Vec3::Z, &sensors, SessionOptions::default())?;
    /// assert_eq!(s.calibrator().hinges().count(), 0); // not the ten-link model's names
    /// s.add_hinge("thigh", "shank", Hinge::Knee)?;
    /// assert_eq!(s.calibrator().hinges().count(), 1);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn add_hinge(&mut self, parent: &str, child: &str, hinge: Hinge) -> Result<(), CalibError> {
        self.calibrator.add_hinge(parent, child, hinge)
    }

    /// The calibrator, with what it holds so far.
    ///
    /// # Example
    ///
    /// See [`GuidedSession::add_hinge`].
    #[must_use]
    pub fn calibrator(&self) -> &Calibrator {
        &self.calibrator
    }

    /// The method in use: [`SessionOptions::method`], or the functional
    /// one after a fallback ([`SessionEvent::MethodChanged`]).
    ///
    /// # Example
    ///
    /// See [`GuidedSession::set_method`].
    #[must_use]
    pub fn method(&self) -> Method {
        self.method
    }

    /// Sets the method while the N-pose is not yet recorded (an
    /// application that learns only from the boards whether they share a
    /// heading); `false`, and nothing changed, after.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Method, Role, Vec3};
    /// use mimu_calib::live::session::{GuidedSession, SessionOptions};
    ///
    /// let sensors = [("pelvis", Role::Reference)];
    /// let mut s = GuidedSession::new(Vec3::Z, &sensors, SessionOptions::default())?;
    /// assert!(s.set_method(Method::Functional));
    /// assert_eq!(s.method(), Method::Functional);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn set_method(&mut self, method: Method) -> bool {
        let before_npose = match self.stage {
            Stage::Waiting | Stage::Ready => true,
            Stage::Settle { phase, .. } | Stage::Hold { phase, .. } => phase == Phase::NPose,
            _ => false,
        };
        if before_npose {
            self.method = method;
        }
        before_npose
    }

    /// The hinges' progress at the last check of the motion, in the order
    /// added (empty before the motion).
    ///
    /// # Example
    ///
    /// See `tests/live/session.rs`.
    #[must_use]
    pub fn hinges(&self) -> &[HingeProgress] {
        &self.hinges
    }

    /// The phase being recorded, if any.
    #[must_use]
    pub fn phase(&self) -> Option<Phase> {
        match self.stage {
            Stage::Settle { phase, .. } | Stage::Hold { phase, .. } => Some(phase),
            Stage::Raise { .. } => Some(Phase::Raise),
            Stage::Motion { .. } => Some(Phase::Motion),
            Stage::Waiting | Stage::Ready | Stage::AwaitTPose | Stage::Finished => None,
        }
    }

    /// The boards' states at host time `now_s` (one per sensor, in frame
    /// order; from [`Receiver::status`](super::receiver::Receiver::status)).
    /// Call it regularly: it starts the session once every board is live,
    /// and sends it back to waiting when one is not.
    pub fn boards(&mut self, now_s: f64, states: &[BoardState]) {
        if self.stage == Stage::Finished {
            return;
        }
        self.now_s = now_s;
        let not_live: Vec<(usize, BoardState)> = states
            .iter()
            .copied()
            .enumerate()
            .filter(|&(_, s)| s != BoardState::Live && s != BoardState::SourceRefused)
            .collect();
        let all_live = not_live.is_empty() && states.len() == self.names.len();
        match self.stage {
            Stage::Waiting => {
                if all_live {
                    self.last_waiting = None;
                    self.events.push_back(SessionEvent::BoardsReady);
                    if self.options.manual {
                        self.stage = Stage::Ready;
                        self.events
                            .push_back(SessionEvent::Ready { next: Phase::NPose });
                    } else {
                        self.prompt(Phase::NPose, now_s);
                    }
                } else if self.last_waiting.as_ref() != Some(&not_live) {
                    self.events.push_back(SessionEvent::WaitingForBoards {
                        not_live: not_live.clone(),
                    });
                    self.last_waiting = Some(not_live);
                }
            }
            _ => {
                let Some(&(board, state)) = not_live.first() else {
                    self.not_live_since = None;
                    return;
                };
                let since = *self.not_live_since.get_or_insert(now_s);
                if now_s - since >= self.options.board_grace_s {
                    self.not_live_since = None;
                    let phase = self.phase().unwrap_or(Phase::NPose);
                    self.events.push_back(SessionEvent::Restarted {
                        phase,
                        reason: Restart::BoardNotLive { board, state },
                    });
                    self.stage = Stage::Waiting;
                    self.raise_open = None;
                    self.last_waiting = None;
                    self.boards(now_s, states);
                }
            }
        }
    }

    /// Manual mode: starts the N-pose (again, if it was recorded) at the
    /// time of the last [`GuidedSession::boards`].
    ///
    /// # Errors
    ///
    /// [`LiveError::BoardsNotLive`]
    /// (naming them) while a board is not live;
    /// [`LiveError::PoseInProgress`] while a pose is
    /// recorded; [`LiveError::SessionEnded`] after the end.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Phase, Role, Side, Vec3, live::LiveError};
    /// use mimu_calib::live::receiver::BoardState;
    /// use mimu_calib::live::session::{GuidedSession, SessionEvent, SessionOptions};
    ///
    /// let sensors = [("pelvis", Role::Reference), ("r_upper_arm", Role::Arm(Side::Right))];
    /// let options = SessionOptions { manual: true, ..SessionOptions::default() };
    /// let mut s = GuidedSession::new(Vec3::Z, &sensors, options)?;
    /// s.boards(0.0, &[BoardState::Live, BoardState::Unsynced]);
    /// assert!(matches!(s.start_npose(), Err(LiveError::BoardsNotLive { .. })));
    /// s.boards(0.5, &[BoardState::Live, BoardState::Live]);
    /// assert_eq!(s.start_tpose(), Err(LiveError::NPoseFirst));
    /// s.start_npose()?;
    /// assert!(s.poll_event().is_some());
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn start_npose(&mut self) -> Result<(), LiveError> {
        match self.stage {
            Stage::Ready | Stage::AwaitTPose => {
                self.prompt(Phase::NPose, self.now_s);
                Ok(())
            }
            _ => Err(self.refusal()),
        }
    }

    /// Manual mode: starts the raise into the T-pose, once the N-pose is
    /// recorded, at the time of the last [`GuidedSession::boards`].
    ///
    /// # Errors
    ///
    /// [`LiveError::NPoseFirst`] before the N-pose is
    /// recorded; then as [`GuidedSession::start_npose`].
    ///
    /// # Example
    ///
    /// See [`GuidedSession::start_npose`].
    pub fn start_tpose(&mut self) -> Result<(), LiveError> {
        match self.stage {
            Stage::AwaitTPose => {
                self.prompt(Phase::Raise, self.now_s);
                Ok(())
            }
            Stage::Ready => Err(LiveError::NPoseFirst),
            _ => Err(self.refusal()),
        }
    }

    /// Why a pose cannot start now.
    fn refusal(&self) -> LiveError {
        match self.stage {
            Stage::Finished => LiveError::SessionEnded,
            Stage::Waiting => LiveError::BoardsNotLive {
                not_live: self
                    .last_waiting
                    .iter()
                    .flatten()
                    .map(|(i, state)| alloc::format!("{} ({state})", self.names[*i]))
                    .collect(),
            },
            _ => LiveError::PoseInProgress {
                phase: self.phase().unwrap_or(Phase::NPose),
            },
        }
    }

    /// Asks for a still pose (N or T) from host time `now_s`.
    fn prompt(&mut self, phase: Phase, now_s: f64) {
        let seconds = match phase {
            Phase::NPose => self.options.npose_s,
            Phase::Raise => self.options.raise_s,
            Phase::TPose => self.options.tpose_s,
            Phase::Motion => self.options.motion_max_s,
        };
        self.events.push_back(SessionEvent::Prompt {
            phase,
            text: prompt_text(phase),
            seconds,
        });
        self.last_countdown = None;
        self.stage = match phase {
            Phase::Motion => {
                self.calibrator.begin(Phase::Motion);
                self.hinges.clear();
                Stage::Motion {
                    start_s: now_s,
                    end_s: now_s + seconds,
                    next_check_s: now_s + self.options.progress_every_s,
                }
            }
            Phase::Raise => {
                self.calibrator.begin(Phase::Raise);
                self.raise_open = Some(now_s);
                Stage::Raise {
                    start_s: now_s,
                    end_s: now_s + seconds,
                }
            }
            _ => Stage::Settle {
                phase,
                until_s: now_s + self.options.settle_s,
            },
        };
    }

    fn countdown(&mut self, phase: Phase, left_s: f64) {
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        // a microsecond of slack: `end - t` at a phase's first frame is its
        // length give or take rounding, which must not read as one second more
        let left = crate::math::ceil_f64((left_s - 1e-6).max(0.0)) as u32;
        if left > 0 && self.last_countdown != Some(left) {
            self.last_countdown = Some(left);
            self.events.push_back(SessionEvent::Countdown {
                phase,
                left_s: left,
            });
        }
    }

    /// Starts `phase` again after `reason`, or fails past the restarts
    /// allowed.
    fn restart(&mut self, phase: Phase, reason: Restart, t_s: f64, error: CalibError) {
        let k = index(phase);
        self.restarts[k] += 1;
        if self.restarts[k] > self.options.max_restarts {
            self.fail(error);
            return;
        }
        self.events
            .push_back(SessionEvent::Restarted { phase, reason });
        self.prompt(phase, t_s);
    }

    fn fail(&mut self, error: CalibError) {
        let redo = redo_for(&error, self.method);
        self.events.push_back(SessionEvent::Failed { error, redo });
        self.stage = Stage::Finished;
    }

    /// One frame at host time `t_s`: every sensor's `glob_from_sensor` in
    /// frame order, and whether every sensor is present (an incomplete
    /// frame moves the clock on but is not used).
    pub fn frame(&mut self, t_s: f64, glob_from_sensor: &[Quat], complete: bool) {
        if !t_s.is_finite() {
            return;
        }
        match self.stage {
            Stage::Waiting | Stage::Ready | Stage::AwaitTPose | Stage::Finished => {}
            Stage::Settle { phase, until_s } => {
                if t_s >= until_s {
                    let hold = if phase == Phase::NPose {
                        self.options.npose_s
                    } else {
                        self.options.tpose_s
                    };
                    if phase == Phase::TPose {
                        // the raise ran until now: the whole motion into the pose
                        if let Some(start_s) = self.raise_open.take() {
                            self.events.push_back(SessionEvent::PhaseDone {
                                phase: Phase::Raise,
                                start_s,
                                end_s: until_s,
                            });
                        }
                    }
                    self.calibrator.begin(phase);
                    self.stage = Stage::Hold {
                        phase,
                        start_s: until_s,
                        end_s: until_s + hold,
                        next_check_s: until_s + self.options.check_every_s,
                    };
                    self.frame_in_hold(t_s, glob_from_sensor, complete);
                }
            }
            Stage::Hold { .. } => self.frame_in_hold(t_s, glob_from_sensor, complete),
            Stage::Motion { .. } => self.frame_in_motion(t_s, glob_from_sensor, complete),
            Stage::Raise { end_s, .. } => {
                self.countdown(Phase::Raise, end_s - t_s);
                if t_s >= end_s {
                    self.prompt(Phase::TPose, t_s);
                }
            }
        }
        // Raise frames: from the raise prompt until the T-pose is held (the
        // window its PhaseDone gives).
        if let (Some(start), true) = (self.raise_open, complete)
            && t_s >= start
            && self.calibrator.push(glob_from_sensor).is_err()
        {
            self.raise_open = None;
        }
    }

    fn frame_in_hold(&mut self, t_s: f64, glob_from_sensor: &[Quat], complete: bool) {
        let Stage::Hold {
            phase,
            start_s,
            end_s,
            next_check_s,
        } = self.stage
        else {
            return;
        };
        if t_s >= end_s {
            match self.calibrator.check_still(phase) {
                Ok(()) => {
                    self.events.push_back(SessionEvent::PhaseDone {
                        phase,
                        start_s,
                        end_s,
                    });
                    if phase == Phase::NPose && self.method == Method::Functional {
                        // the motion follows the N-pose by itself
                        self.prompt(Phase::Motion, t_s);
                    } else if phase == Phase::NPose && self.options.manual {
                        self.stage = Stage::AwaitTPose;
                        self.events
                            .push_back(SessionEvent::Ready { next: Phase::TPose });
                    } else if phase == Phase::NPose {
                        self.prompt(Phase::Raise, t_s);
                    } else {
                        self.finish(t_s);
                    }
                }
                Err(e) => self.moved(phase, t_s, e),
            }
            return;
        }
        self.countdown(phase, end_s - t_s);
        if complete && let Err(e) = self.calibrator.push(glob_from_sensor) {
            self.fail(e);
            return;
        }
        if t_s >= next_check_s {
            match self.calibrator.check_still(phase) {
                Ok(()) => {
                    self.events.push_back(SessionEvent::Still { phase });
                    self.stage = Stage::Hold {
                        phase,
                        start_s,
                        end_s,
                        next_check_s: next_check_s + self.options.check_every_s,
                    };
                }
                Err(CalibError::Quality(QualityError::EmptyPhase { .. })) => {}
                Err(e) => self.moved(phase, t_s, e),
            }
        }
    }

    fn frame_in_motion(&mut self, t_s: f64, glob_from_sensor: &[Quat], complete: bool) {
        let Stage::Motion {
            start_s,
            end_s,
            next_check_s,
        } = self.stage
        else {
            return;
        };
        if complete && let Err(e) = self.calibrator.push_motion(glob_from_sensor) {
            self.fail(e);
            return;
        }
        let over = t_s >= end_s;
        if t_s < next_check_s && !over {
            return;
        }
        self.stage = Stage::Motion {
            start_s,
            end_s,
            next_check_s: t_s + self.options.progress_every_s,
        };
        // one fit per check (each costs tens of milliseconds, the live
        // loop's time): the first check fits every hinge, then the next
        // one not yet accepted in turn (an accepted fit stays so); at the
        // limit every knee not yet accepted once more
        let n = self.calibrator.hinges().count();
        self.hinges.truncate(n);
        let unready =
            |h: &[HingeProgress], k: usize| !h.get(k).is_some_and(HingeProgress::is_ready);
        let fit: Vec<usize> = if self.hinges.len() < n {
            (0..n).collect()
        } else if over {
            (0..n)
                .filter(|&k| unready(&self.hinges, k) && self.hinges[k].hinge == Hinge::Knee)
                .collect()
        } else {
            (1..=n)
                .map(|i| (self.next_hinge + i) % n)
                .find(|&k| unready(&self.hinges, k))
                .into_iter()
                .collect()
        };
        for k in fit {
            let progress = match self.calibrator.hinge_progress(k) {
                Ok(p) => p,
                Err(e) => {
                    self.fail(e);
                    return;
                }
            };
            match self.hinges.get_mut(k) {
                Some(h) => *h = progress,
                None => self.hinges.push(progress),
            }
            self.next_hinge = k;
        }
        self.events.push_back(SessionEvent::Motion {
            hinges: self.hinges.clone(),
        });
        let ready = |h: &HingeProgress| h.is_ready();
        let knees_ready = self
            .hinges
            .iter()
            .filter(|h| h.hinge == Hinge::Knee)
            .all(ready);
        if self.hinges.iter().all(ready) || (over && knees_ready) {
            self.events.push_back(SessionEvent::PhaseDone {
                phase: Phase::Motion,
                start_s,
                end_s: t_s,
            });
            self.finish(t_s);
        } else if over {
            // the first knee that lacked motion (else the first hinge)
            let lacking = self
                .hinges
                .iter()
                .filter(|h| !h.is_ready())
                .min_by_key(|h| h.hinge != Hinge::Knee)
                .and_then(|h| h.lacking.clone())
                .unwrap_or(CalibError::Setup(crate::calib::error::SetupError::NoHinge));
            self.fail(lacking);
        }
    }

    fn moved(&mut self, phase: Phase, t_s: f64, e: CalibError) {
        let reason = match &e {
            CalibError::Quality(QualityError::NotStill {
                sensor, rms_deg, ..
            }) => Restart::Moved {
                sensor: self.names.get(*sensor).cloned().unwrap_or_default(),
                rms_deg: *rms_deg,
            },
            _ => {
                self.fail(e);
                return;
            }
        };
        self.restart(phase, reason, t_s, e);
    }

    fn finish(&mut self, t_s: f64) {
        let fallback = self.options.functional_fallback
            && self.method.uses_arms()
            && self.calibrator.hinges().next().is_some();
        match self.calibrator.finish(self.method) {
            Err(
                e @ CalibError::Quality(
                    QualityError::HeadingsDiffer { .. } | QualityError::ArmsDisagree { .. },
                ),
            ) if fallback => {
                self.method = Method::Functional;
                self.events.push_back(SessionEvent::MethodChanged {
                    method: Method::Functional,
                    reason: e,
                });
                self.prompt(Phase::Motion, t_s);
            }
            Ok(cal) => {
                self.calibration = Some(cal.clone());
                self.events
                    .push_back(SessionEvent::Calibrated(Box::new(cal)));
                self.stage = Stage::Finished;
            }
            Err(e) => self.fail(e),
        }
    }
}
