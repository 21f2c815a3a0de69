//! The guided session against a simulated person who does what the prompts
//! say (the simulator's N-pose, raise and T-pose, played as asked): it
//! waits for the boards, restarts a pose when the person moves or a board
//! drops, fails with what to redo when the person never keeps still, and
//! otherwise recovers the simulator's truth.

#![allow(clippy::needless_range_loop)] // sensor i of several parallel slices

use crate::common;

use mimu_calib::live::receiver::BoardState;
use mimu_calib::live::session::{GuidedSession, Restart, SessionEvent, SessionOptions};
use mimu_calib::sim::{
    HeadingDrift, L_SHANK, L_THIGH, N_SEGMENTS, R_SHANK, R_THIGH, SEGMENT_NAMES, Session,
    SessionConfig,
};
use mimu_calib::{CalibError, HingeProgress, Method, QualityError, SensorHeadings};
use mimu_calib::{Phase, Quat};

/// A simulated person who follows the prompts.
struct Person {
    session: Session,
    /// What they are doing, and the frame index into it.
    doing: Phase,
    k: usize,
}

impl Person {
    fn new() -> Self {
        let session = Session::generate(&SessionConfig {
            seed: 11,
            noise_deg: 0.3,
            ..SessionConfig::default()
        });
        Self {
            session,
            doing: Phase::NPose,
            k: 0,
        }
    }

    fn hear(&mut self, event: &SessionEvent) {
        if let SessionEvent::Prompt { phase, .. } = event {
            if *phase != Phase::TPose {
                // the raise flows into the T-pose by itself
                self.doing = *phase;
                self.k = 0;
            } else if self.doing != Phase::Raise {
                self.doing = Phase::TPose;
            }
        }
    }

    fn next_frame(&mut self) -> Vec<Quat> {
        let p = &self.session.phases;
        let index = match self.doing {
            Phase::NPose => p.npose.start + self.k % p.npose.len(),
            Phase::Motion => p.movement.start + self.k % p.movement.len(),
            Phase::Raise if self.k < p.raise.len() => p.raise.start + self.k,
            Phase::Raise | Phase::TPose => {
                let j = self.k.saturating_sub(if self.doing == Phase::Raise {
                    p.raise.len()
                } else {
                    0
                });
                p.tpose.start + j % p.tpose.len()
            }
        };
        self.k += 1;
        self.session.frame(index).to_vec()
    }
}

fn sensors() -> Vec<(&'static str, mimu_calib::Role)> {
    SEGMENT_NAMES
        .iter()
        .enumerate()
        .map(|(i, n)| (*n, Session::role(i)))
        .collect()
}

/// Runs the session at 100 Hz until it ends or `seconds` pass; `states`
/// gives the boards' states at a time, `disturb` may change a frame.
fn run(
    seconds: f64,
    states: impl Fn(f64) -> Vec<BoardState>,
    disturb: impl FnMut(f64, Phase, &mut Vec<Quat>),
) -> (Vec<SessionEvent>, GuidedSession, Person) {
    run_with(
        Person::new(),
        SessionOptions::default(),
        seconds,
        states,
        disturb,
    )
}

/// As [`run`], with `person` and `options`.
fn run_with(
    mut person: Person,
    options: SessionOptions,
    seconds: f64,
    states: impl Fn(f64) -> Vec<BoardState>,
    mut disturb: impl FnMut(f64, Phase, &mut Vec<Quat>),
) -> (Vec<SessionEvent>, GuidedSession, Person) {
    let mut s = GuidedSession::new(person.session.config.up_glob, &sensors(), options)
        .expect("ten sensors");
    let mut events = Vec::new();
    let mut k = 0u32;
    while !s.is_finished() && f64::from(k) / 100.0 < seconds {
        let t = f64::from(k) / 100.0;
        s.boards(t, &states(t));
        let mut frame = person.next_frame();
        disturb(t, person.doing, &mut frame);
        s.frame(t, &frame, true);
        while let Some(e) = s.poll_event() {
            person.hear(&e);
            events.push(e);
        }
        k += 1;
    }
    (events, s, person)
}

fn all_live(_: f64) -> Vec<BoardState> {
    vec![BoardState::Live; N_SEGMENTS]
}

fn check_truth(s: &GuidedSession, person: &Person) {
    common::assert_near_truth(&person.session, s.calibration().expect("calibrated"), 0.5);
}

fn prompts(events: &[SessionEvent]) -> Vec<Phase> {
    events
        .iter()
        .filter_map(|e| match e {
            SessionEvent::Prompt { phase, .. } => Some(*phase),
            _ => None,
        })
        .collect()
}

#[test]
fn a_person_who_follows_the_prompts_is_calibrated_to_the_truth() {
    let (events, s, person) = run(30.0, all_live, |_, _, _| {});
    assert!(
        matches!(events.last(), Some(SessionEvent::Calibrated(_))),
        "{:?}",
        events.last()
    );
    assert_eq!(prompts(&events), [Phase::NPose, Phase::Raise, Phase::TPose]);
    let done: Vec<Phase> = events
        .iter()
        .filter_map(|e| match e {
            SessionEvent::PhaseDone { phase, .. } => Some(*phase),
            _ => None,
        })
        .collect();
    assert_eq!(done, [Phase::NPose, Phase::Raise, Phase::TPose]);
    assert!(events.iter().any(|e| matches!(
        e,
        SessionEvent::Countdown {
            phase: Phase::NPose,
            left_s: 3
        }
    )));
    assert!(events.iter().any(|e| matches!(
        e,
        SessionEvent::Still {
            phase: Phase::TPose
        }
    )));
    assert!(
        !events
            .iter()
            .any(|e| matches!(e, SessionEvent::Restarted { .. }))
    );
    check_truth(&s, &person);
}

#[test]
fn no_prompt_before_every_board_is_live() {
    // the probe: "3.0 s left | 0/10 sensors live" before any board was up
    let states = |t: f64| {
        let mut s = vec![BoardState::Live; N_SEGMENTS];
        if t < 2.0 {
            s[4] = BoardState::Unsynced;
        }
        if t < 1.0 {
            s[7] = BoardState::Silent;
        }
        s
    };
    let (events, s, person) = run(30.0, states, |_, _, _| {});
    let first_prompt = events
        .iter()
        .position(|e| matches!(e, SessionEvent::Prompt { .. }))
        .expect("a prompt");
    let waiting: Vec<&SessionEvent> = events[..first_prompt]
        .iter()
        .filter(|e| matches!(e, SessionEvent::WaitingForBoards { .. }))
        .collect();
    assert_eq!(
        waiting,
        [
            &SessionEvent::WaitingForBoards {
                not_live: vec![(4, BoardState::Unsynced), (7, BoardState::Silent)]
            },
            &SessionEvent::WaitingForBoards {
                not_live: vec![(4, BoardState::Unsynced)]
            },
        ]
    );
    assert_eq!(events[first_prompt - 1], SessionEvent::BoardsReady);
    check_truth(&s, &person);
    // with no boards at all, it waits and says so, and never prompts
    let (events, s, _) = run(5.0, |_| vec![BoardState::Silent; N_SEGMENTS], |_, _, _| {});
    assert_eq!(events.len(), 1);
    assert!(
        matches!(&events[0], SessionEvent::WaitingForBoards { not_live } if not_live.len() == N_SEGMENTS)
    );
    assert!(!s.is_finished());
}

#[test]
fn a_person_who_moves_during_the_n_pose_is_told_and_the_pose_starts_again() {
    // the right thigh turns 15 degrees out for a second, 2 s into the
    // session (a brief bump would be dropped as outliers, as the
    // calibrator's rule does)
    let (events, s, person) = run(40.0, all_live, |t, doing, frame| {
        if doing == Phase::NPose && (2.0..3.0).contains(&t) {
            frame[R_THIGH] *= Quat::from_rotation_x(15f32.to_radians());
        }
    });
    let restarts: Vec<&SessionEvent> = events
        .iter()
        .filter(|e| matches!(e, SessionEvent::Restarted { .. }))
        .collect();
    assert_eq!(restarts.len(), 1, "{restarts:?}");
    assert!(matches!(
        restarts[0],
        SessionEvent::Restarted { phase: Phase::NPose, reason: Restart::Moved { sensor, .. } } if sensor == "r_thigh"
    ));
    assert_eq!(
        prompts(&events),
        [Phase::NPose, Phase::NPose, Phase::Raise, Phase::TPose]
    );
    check_truth(&s, &person);
}

#[test]
fn a_board_that_drops_during_the_t_pose_sends_the_session_back_to_waiting() {
    // the T-pose is held from 7 s to 10 s (1 s to settle into each pose,
    // 3 s of N-pose, 2 s of raise): the right upper arm's board goes stale
    // from 8 s to 9 s
    let (events, s, person) = run(
        60.0,
        |t| {
            let mut s = vec![BoardState::Live; N_SEGMENTS];
            if (8.0..9.0).contains(&t) {
                s[2] = BoardState::Stale;
            }
            s
        },
        |_, _, _| {},
    );
    assert!(events.iter().any(|e| matches!(
        e,
        SessionEvent::Restarted {
            reason: Restart::BoardNotLive {
                board: 2,
                state: BoardState::Stale
            },
            ..
        }
    )));
    assert_eq!(
        prompts(&events),
        [
            Phase::NPose,
            Phase::Raise,
            Phase::TPose,
            Phase::NPose,
            Phase::Raise,
            Phase::TPose
        ]
    );
    check_truth(&s, &person);
}

#[test]
fn a_person_who_never_keeps_still_fails_with_the_pose_to_redo() {
    let (events, s, _) = run(60.0, all_live, |t, _, frame| {
        // a slow 20-degree sway of the pelvis, always
        let sway = (20f32.to_radians()) * (t as f32 * 2.0).sin();
        frame[0] *= Quat::from_rotation_z(sway);
    });
    assert!(s.is_finished() && s.calibration().is_none());
    match events.last() {
        Some(SessionEvent::Failed {
            error:
                CalibError::Quality(QualityError::NotStill {
                    phase: Phase::NPose,
                    ..
                }),
            redo,
        }) => {
            assert_eq!(redo, &[Phase::NPose]);
        }
        other => panic!("{other:?}"),
    }
    let restarts = events
        .iter()
        .filter(|e| matches!(e, SessionEvent::Restarted { .. }))
        .count();
    assert_eq!(restarts, 3);
}

#[test]
fn the_phase_windows_replayed_offline_calibrate_to_the_same() {
    use mimu_calib::formats::recording::{PhaseMark, Recording};
    let mut person = Person::new();
    let mut s = GuidedSession::new(
        person.session.config.up_glob,
        &sensors(),
        SessionOptions::default(),
    )
    .expect("ten sensors");
    let mut rec = Recording {
        sensors: SEGMENT_NAMES.iter().map(|n| (*n).to_string()).collect(),
        ..Recording::default()
    };
    for k in 0..3000u32 {
        let t = f64::from(k) / 100.0;
        s.boards(t, &all_live(t));
        let frame = person.next_frame();
        s.frame(t, &frame, true);
        rec.frames.push((t, frame));
        while let Some(e) = s.poll_event() {
            person.hear(&e);
            if let SessionEvent::PhaseDone {
                phase,
                start_s,
                end_s,
            } = e
            {
                rec.phases.push(PhaseMark {
                    phase: Some(phase),
                    start_s,
                    end_s,
                });
            }
        }
        if s.is_finished() {
            break;
        }
    }
    let live = s.calibration().expect("calibrated");
    let mut offline =
        mimu_calib::Calibrator::new(person.session.config.up_glob, Default::default());
    for (name, role) in sensors() {
        offline.add_sensor(name, role).expect("distinct");
    }
    rec.replay_into(&mut offline).expect("valid frames");
    let offline = offline.finish(Method::Robust).expect("calibrates");
    assert_eq!(offline.sensors(), live.sensors());
    assert_eq!(offline.glob_from_body_n(), live.glob_from_body_n());
}

/// Manual mode, the paper's buttons: the session waits for the N-pose to
/// be started, refuses a T-pose before it and any pose while boards are
/// missing or another pose is recorded, each with its own error, and then
/// calibrates to the truth.
#[test]
fn manual_mode_waits_for_each_pose_and_refuses_wrong_presses() {
    use mimu_calib::live::LiveError;
    let mut person = Person::new();
    let options = SessionOptions {
        manual: true,
        ..SessionOptions::default()
    };
    let mut s = GuidedSession::new(person.session.config.up_glob, &sensors(), options)
        .expect("ten sensors");
    let mut states = vec![BoardState::Live; N_SEGMENTS];
    states[3] = BoardState::Unsynced;
    s.boards(0.0, &states);
    match s.start_npose() {
        Err(LiveError::BoardsNotLive { not_live }) => {
            assert_eq!(not_live, [format!("{} (unsynced)", SEGMENT_NAMES[3])]);
        }
        other => panic!("{other:?}"),
    }
    let mut events = Vec::new();
    let mut k = 0u32;
    let mut step =
        |s: &mut GuidedSession, person: &mut Person, events: &mut Vec<SessionEvent>, n: u32| {
            for _ in 0..n {
                let t = f64::from(k) / 100.0;
                s.boards(t, &[BoardState::Live; N_SEGMENTS]);
                s.frame(t, &person.next_frame(), true);
                while let Some(e) = s.poll_event() {
                    person.hear(&e);
                    events.push(e);
                }
                k += 1;
            }
        };
    // boards live: nothing happens until the N-pose is started
    step(&mut s, &mut person, &mut events, 300);
    assert!(prompts(&events).is_empty());
    assert!(events.contains(&SessionEvent::Ready { next: Phase::NPose }));
    assert_eq!(s.start_tpose(), Err(LiveError::NPoseFirst));
    s.start_npose().expect("boards live");
    step(&mut s, &mut person, &mut events, 50);
    assert_eq!(
        s.start_npose(),
        Err(LiveError::PoseInProgress {
            phase: Phase::NPose
        })
    );
    // the N-pose is held, then the session waits again
    step(&mut s, &mut person, &mut events, 600);
    assert_eq!(
        events.last(),
        Some(&SessionEvent::Ready { next: Phase::TPose })
    );
    assert_eq!(prompts(&events), [Phase::NPose]);
    s.start_tpose().expect("after the N-pose");
    step(&mut s, &mut person, &mut events, 1500);
    assert!(s.is_finished(), "{:?}", events.last());
    assert_eq!(prompts(&events), [Phase::NPose, Phase::Raise, Phase::TPose]);
    check_truth(&s, &person);
    assert_eq!(s.start_npose(), Err(LiveError::SessionEnded));
}

/// A board that is briefly not live (0.3 s, under the 0.5 s grace) during
/// the T-pose hold does not throw the pose away: the session calibrates to
/// the truth with one prompt per pose, the blip's frames left out.
#[test]
fn a_brief_blip_of_a_board_does_not_restart_the_pose() {
    let (events, s, person) = run(
        60.0,
        |t| {
            let mut s = vec![BoardState::Live; N_SEGMENTS];
            if (8.0..8.3).contains(&t) {
                s[2] = BoardState::Unsynced;
            }
            s
        },
        |_, _, _| {},
    );
    assert!(
        !events
            .iter()
            .any(|e| matches!(e, SessionEvent::Restarted { .. })),
        "{events:?}"
    );
    assert_eq!(prompts(&events), [Phase::NPose, Phase::Raise, Phase::TPose]);
    check_truth(&s, &person);
}

/// Issue 16, item 15: the terminal announced a 3.0 s T-pose, then counted
/// down from "4 s left" (`end - t` at a pose's first frame is its length
/// plus a rounding error, and was rounded up). Over many start times, no
/// countdown exceeds the length its prompt announced, and each pose's
/// first countdown is that length.
#[test]
fn no_countdown_exceeds_the_seconds_its_prompt_announced() {
    for offset_ms in 0..40u32 {
        let mut person = Person::new();
        let mut s = GuidedSession::new(
            person.session.config.up_glob,
            &sensors(),
            SessionOptions::default(),
        )
        .expect("ten sensors");
        let mut announced: Option<f64> = None;
        let mut first = true;
        let mut k = 0u32;
        while !s.is_finished() && k < 3000 {
            let t = 1.0 + f64::from(offset_ms) * 0.0137 + f64::from(k) / 100.0;
            s.boards(t, &all_live(t));
            let frame = person.next_frame();
            s.frame(t, &frame, true);
            while let Some(e) = s.poll_event() {
                match &e {
                    SessionEvent::Prompt { seconds, .. } => {
                        announced = Some(*seconds);
                        first = true;
                    }
                    SessionEvent::Countdown { phase, left_s } => {
                        let said = announced.expect("a prompt first");
                        assert!(
                            f64::from(*left_s) <= said.ceil(),
                            "offset {offset_ms}: {phase} announced {said} s, then {left_s} s left"
                        );
                        if first {
                            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
                            let whole = said.ceil() as u32;
                            assert_eq!(*left_s, whole, "offset {offset_ms}");
                            first = false;
                        }
                    }
                    _ => {}
                }
                person.hear(&e);
            }
            k += 1;
        }
        assert!(s.calibration().is_some(), "offset {offset_ms}: calibrated");
    }
}

/// A person who walks when asked, wearing 6-axis sensors: every one in a
/// heading of its own (to 180 deg) that drifts (0.4 deg/s and a random
/// walk). The readings the session gets are the drifted ones; the truth
/// is the undrifted session's.
fn six_axis_walker(seed: u64) -> Person {
    let session = Session::generate(&SessionConfig {
        seed,
        noise_deg: 0.3,
        movement_s: 40.0,
        walk_turn_deg: 30.0,
        hip_adduction_deg: 4.0,
        hip_rotation_deg: 5.0,
        knee_laxity_deg: 2.0,
        ..SessionConfig::default()
    });
    let mut drifted = session.clone();
    drifted.readings = session
        .drifted(&HeadingDrift {
            seed: seed ^ 0x51,
            max_rate_deg_s: 0.4,
            random_walk_deg_sqrt_s: 0.05,
            max_offset_deg: 180.0,
        })
        .readings;
    Person {
        session: drifted,
        doing: Phase::NPose,
        k: 0,
    }
}

fn functional_options() -> SessionOptions {
    SessionOptions {
        method: Method::Functional,
        ..SessionOptions::default()
    }
}

/// The hinges' progress events, in order.
fn progress(events: &[SessionEvent]) -> Vec<Vec<HingeProgress>> {
    events
        .iter()
        .filter_map(|e| match e {
            SessionEvent::Motion { hinges } => Some(hinges.clone()),
            _ => None,
        })
        .collect()
}

/// Issue 31, item 1: the functional flow. 6-axis sensors, each in its own
/// heading: the N-pose, then the motion (no raise, no T-pose) while every
/// hinge's bar rises from 0 to 100 % (the fit's own measures, so a bar
/// below 100 is a fit not yet accepted); it ends by itself once every
/// knee's and elbow's fit is accepted, well within the limit, and the
/// hinge sensors' mountings are the truth's (their own headings).
#[test]
fn six_axis_sensors_calibrate_from_the_n_pose_and_a_walk_while_the_hinges_bars_fill() {
    for seed in [3, 8] {
        let person = six_axis_walker(seed);
        let (events, s, person) =
            run_with(person, functional_options(), 60.0, all_live, |_, _, _| {});
        assert!(
            matches!(events.last(), Some(SessionEvent::Calibrated(_))),
            "seed {seed}: {:?}",
            events.last()
        );
        assert_eq!(
            prompts(&events),
            [Phase::NPose, Phase::Motion],
            "seed {seed}"
        );
        let done: Vec<(Phase, f64, f64)> = events
            .iter()
            .filter_map(|e| match e {
                SessionEvent::PhaseDone {
                    phase,
                    start_s,
                    end_s,
                } => Some((*phase, *start_s, *end_s)),
                _ => None,
            })
            .collect();
        assert_eq!(done.len(), 2, "seed {seed}: {done:?}");
        let (phase, start, end) = done[1];
        assert_eq!(phase, Phase::Motion);
        let walked = end - start;
        assert!(walked < 25.0, "seed {seed}: the motion took {walked:.1} s");
        let bars = progress(&events);
        let names: Vec<String> = bars[0].iter().map(HingeProgress::joint).collect();
        assert_eq!(names, ["r_knee", "l_knee", "r_elbow", "l_elbow"]);
        // every bar ends at 100; 100 only when accepted
        eprintln!(
            "seed {seed}: first bars {:?}",
            bars[0].iter().map(|h| h.percent).collect::<Vec<_>>()
        );
        for k in 0..4 {
            assert!(bars.last().expect("bars")[k].is_ready(), "seed {seed}");
            for b in &bars {
                assert_eq!(b[k].percent >= 100.0, b[k].is_ready(), "{:?}", b[k]);
                assert!((0.0..=100.0).contains(&b[k].percent));
            }
        }
        // some bar shows a share between none and all
        assert!(
            bars.iter()
                .flatten()
                .any(|h| h.percent > 0.0 && h.percent < 100.0),
            "seed {seed}: no bar between 0 and 100"
        );
        let cal = s.calibration().expect("calibrated");
        assert_eq!(cal.sensor_headings(), SensorHeadings::Own, "seed {seed}");
        for i in [R_THIGH, R_SHANK, L_THIGH, L_SHANK] {
            let e = common::angle_deg(
                cal.sensors()[i].seg_from_sensor,
                person.session.truth.seg_from_sensor[i],
            );
            assert!(e < 3.0, "seed {seed}: {} {e:.2} deg", SEGMENT_NAMES[i]);
        }
        eprintln!(
            "seed {seed}: calibrated after {walked:.1} s of motion, {} checks",
            bars.len()
        );
    }
}

/// A person who keeps standing when asked to walk: the motion runs to its
/// limit and fails with the refusal of the first knee, named, and the
/// motion to redo.
#[test]
fn a_person_who_does_not_walk_fails_at_the_limit_naming_the_knee() {
    let mut person = six_axis_walker(5);
    // the "walk" is the N-pose again
    let p = person.session.phases.clone();
    let n = person.session.n_sensors;
    for k in p.movement.clone() {
        let j = p.npose.start + (k - p.movement.start) % p.npose.len();
        for i in 0..n {
            person.session.readings[k * n + i] = person.session.readings[j * n + i];
        }
    }
    let options = SessionOptions {
        motion_max_s: 8.0,
        ..functional_options()
    };
    let (events, _, _) = run_with(person, options, 30.0, all_live, |_, _, _| {});
    match events.last() {
        Some(SessionEvent::Failed { error, redo }) => {
            let text = error.to_string();
            assert!(
                text.contains("r_thigh") && text.contains("r_shank"),
                "{text}"
            );
            assert_eq!(redo, &[Phase::Motion]);
            match error {
                CalibError::Quality(q) => assert!(q.redo().motion, "{q:?}"),
                other => panic!("{other:?}"),
            }
        }
        other => panic!("{other:?}"),
    }
    let bars = progress(&events);
    assert!(bars.iter().flatten().all(|h| h.percent < 100.0));
}

/// The N/T method with the functional fallback on 6-axis sensors: the
/// T-pose shows the arms' headings differ, and the session goes on with
/// the motion (the N-pose kept) and calibrates, rather than blaming the
/// pose.
#[test]
fn the_robust_method_falls_back_to_the_motion_when_the_arms_headings_differ() {
    // seed 3's arms differ by more than a pose explains
    let person = six_axis_walker(3);
    let options = SessionOptions {
        functional_fallback: true,
        ..SessionOptions::default()
    };
    let (events, s, _) = run_with(person, options, 80.0, all_live, |_, _, _| {});
    let changed = events.iter().find_map(|e| match e {
        SessionEvent::MethodChanged { method, reason } => Some((*method, reason.clone())),
        _ => None,
    });
    let (method, reason) = changed.expect("the method changed");
    assert_eq!(method, Method::Functional);
    assert!(
        matches!(
            reason,
            CalibError::Quality(
                QualityError::HeadingsDiffer { .. } | QualityError::ArmsDisagree { .. }
            )
        ),
        "{reason:?}"
    );
    assert_eq!(
        prompts(&events),
        [Phase::NPose, Phase::Raise, Phase::TPose, Phase::Motion]
    );
    assert!(
        matches!(events.last(), Some(SessionEvent::Calibrated(_))),
        "{:?}",
        events.last()
    );
    assert_eq!(s.method(), Method::Functional);
}
