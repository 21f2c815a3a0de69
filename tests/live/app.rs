//! The live application (`live::app`), sans-IO: a simulated person's
//! readings as the receiver's frames, the application's prompts heard by
//! the person, and the buttons, all on a clock the test keeps. No socket,
//! no thread: every run is the same.

use std::cell::RefCell;
use std::rc::Rc;

use mimu_calib::Vec3;
use mimu_calib::formats::FileError;
use mimu_calib::formats::recording::PhaseMark;
use mimu_calib::live::app::{Action, LiveApp, LiveEvent, LiveOptions, RecordSink};
use mimu_calib::live::receiver::{BoardState, Frame};
use mimu_calib::live::sim::SimPerson;
use mimu_calib::sim::{SEGMENT_NAMES, Session, SessionConfig};
use mimu_calib::{Phase, Quat};

/// What a recording received: frames (time, samples present) and marks.
#[derive(Default)]
struct Tape {
    frames: Vec<(f64, usize)>,
    marks: Vec<PhaseMark>,
    finished: bool,
}

struct Sink(Rc<RefCell<Tape>>);

impl RecordSink for Sink {
    fn frame(&mut self, t_s: f64, _: &[Quat], present: &[bool]) -> Result<(), FileError> {
        let n = present.iter().filter(|p| **p).count();
        self.0.borrow_mut().frames.push((t_s, n));
        Ok(())
    }
    fn mark(&mut self, mark: PhaseMark) -> Result<(), FileError> {
        self.0.borrow_mut().marks.push(mark);
        Ok(())
    }
    fn finish(self: Box<Self>) -> Result<(), FileError> {
        self.0.borrow_mut().finished = true;
        Ok(())
    }
}

struct Run {
    app: LiveApp,
    person: SimPerson,
    said: Vec<String>,
    t_s: f64,
    frame: Frame,
}

impl Run {
    fn new(manual: bool, tape: &Rc<RefCell<Tape>>) -> Self {
        let tape = Rc::clone(tape);
        let options = LiveOptions {
            manual,
            record: Some("session.csv".into()),
            open: Some(Box::new(move |asked: Option<&str>, _: &[String]| {
                let path = asked.unwrap_or("default.csv").to_string();
                Ok((
                    path,
                    Box::new(Sink(Rc::clone(&tape))) as Box<dyn RecordSink>,
                ))
            })),
            ..LiveOptions::default()
        };
        let names = SEGMENT_NAMES.map(String::from).to_vec();
        let session = Session::generate(&SessionConfig {
            seed: 9,
            noise_deg: 0.3,
            movement_s: 30.0,
            ..SessionConfig::default()
        });
        Self {
            app: LiveApp::new(Vec3::Y, names, options).expect("ten names"),
            person: SimPerson::reactive(session),
            said: Vec::new(),
            t_s: 0.0,
            frame: Frame::new(10),
        }
    }

    /// `seconds` of 100 Hz frames, every board live, every 40th frame
    /// missing one board.
    fn run(&mut self, seconds: f64) {
        let end = self.t_s + seconds;
        while self.t_s < end {
            self.t_s += 0.01;
            let k = (self.t_s * 100.0).round() as usize;
            self.frame.t_us = self.t_s * 1e6;
            for i in 0..10 {
                self.frame.glob_from_sensor[i] = self.person.orientation(i, self.t_s * 1e6);
                self.frame.present[i] = !(k.is_multiple_of(40) && i == 3);
            }
            self.app.frame(self.t_s, &self.frame).expect("good frames");
            self.app.boards(self.t_s, &[(BoardState::Live, None); 10]);
            self.drain();
        }
    }

    /// As [`Run::run`], every frame complete, the boards saying they are
    /// 6-axis.
    fn run_six_axis(&mut self, seconds: f64) {
        let end = self.t_s + seconds;
        while self.t_s < end {
            self.t_s += 0.01;
            self.frame.t_us = self.t_s * 1e6;
            for i in 0..10 {
                self.frame.glob_from_sensor[i] = self.person.orientation(i, self.t_s * 1e6);
                self.frame.present[i] = true;
            }
            self.app.frame(self.t_s, &self.frame).expect("good frames");
            self.app
                .boards(self.t_s, &[(BoardState::Live, Some(false)); 10]);
            self.drain();
        }
    }

    fn drain(&mut self) {
        while let Some(event) = self.app.poll_event() {
            match event {
                LiveEvent::Said(text) => self.said.push(text),
                LiveEvent::Prompted(phase) => self.person.hear(phase, self.t_s * 1e6),
                LiveEvent::Calibrated => self.person.move_freely(self.t_s * 1e6),
                _ => {}
            }
        }
    }
}

/// Without buttons, the session prompts by itself: the recording starts
/// with the application, the person is led through the N-pose, the
/// raise and the T-pose, the calibration is made, the angles follow, and
/// closing the recording marks its whole span.
#[test]
fn the_timed_session_calibrates_records_every_frame_and_marks_its_phases() {
    let tape = Rc::new(RefCell::new(Tape::default()));
    let mut run = Run::new(false, &tape);
    run.app.start(0.0).expect("the recording opens");
    assert_eq!(run.app.recording(), (true, Some("session.csv"), 0.0));
    run.run(40.0);
    assert_eq!(run.app.stage(), "calibrated", "said: {:#?}", run.said);
    let angles = run.app.angles().expect("frames after the calibration");
    assert!(angles.knee_flexion_deg.iter().all(|a| a.is_finite()));
    let report = run.app.report().0.expect("a report");
    assert!(report.contains("calibration report"), "{report}");
    run.app.close_recording(run.t_s).expect("closes");
    run.drain();
    let tape = tape.borrow();
    assert!(tape.finished);
    assert_eq!(tape.frames.len(), 4000, "every frame, complete or not");
    assert!(tape.frames.iter().any(|(_, n)| *n == 9));
    let phases: Vec<Option<Phase>> = tape.marks.iter().map(|m| m.phase).collect();
    assert_eq!(
        phases,
        [
            Some(Phase::NPose),
            Some(Phase::Raise),
            Some(Phase::TPose),
            None
        ]
    );
    let whole = tape.marks[3];
    assert!(whole.start_s == 0.0 && (whole.end_s - run.t_s).abs() < 1e-9);
    assert!(
        run.said
            .iter()
            .any(|s| s.starts_with("recording complete: session.csv"))
    );
    // the page's log keeps the last eight lines
    assert_eq!(run.app.messages().count(), 8);
}

/// With buttons, nothing starts by itself; each button is refused with a
/// reason where it makes no sense (said too), and works where it does.
#[test]
fn buttons_are_refused_with_a_reason_until_they_make_sense() {
    let tape = Rc::new(RefCell::new(Tape::default()));
    let mut run = Run::new(true, &tape);
    run.app.start(0.0).expect("nothing to open");
    assert_eq!(
        run.app.recording(),
        (false, None, 0.0),
        "manual: Record starts it"
    );
    let e = run
        .app
        .act(Action::RecordStop, 0.0)
        .expect_err("not recording");
    assert!(e.contains("not recording"), "{e}");
    run.drain();
    assert!(run.said.iter().any(|s| s == &format!("refused: {e}")));
    run.run(1.0);
    assert_eq!(run.app.next(), Some("npose"));
    let e = run
        .app
        .act(Action::TPose, run.t_s)
        .expect_err("N-pose first");
    assert!(e.contains("N-pose first"), "{e}");
    let ok = run.app.act(Action::RecordStart, run.t_s).expect("records");
    assert_eq!(ok, "recording to session.csv");
    let e = run
        .app
        .act(Action::RecordStart, run.t_s)
        .expect_err("twice");
    assert!(e.contains("already recording"), "{e}");
    run.app.act(Action::NPose, run.t_s).expect("boards live");
    run.drain();
    assert_eq!(run.app.stage(), "npose");
    run.run(6.0);
    assert_eq!(run.app.next(), Some("tpose"), "said: {:#?}", run.said);
    run.app
        .act(Action::TPose, run.t_s)
        .expect("after the N-pose");
    run.drain();
    run.run(10.0);
    assert_eq!(run.app.stage(), "calibrated", "said: {:#?}", run.said);
    let e = run.app.act(Action::TPose, run.t_s).expect_err("calibrated");
    assert!(e.contains("already calibrated"), "{e}");
    let done = run.app.act(Action::RecordStop, run.t_s).expect("stops");
    assert!(
        done.starts_with("recorded ") && done.ends_with(" s to session.csv"),
        "{done}"
    );
    assert!(tape.borrow().finished);
    // N-pose again: a new calibration from the start
    run.app.act(Action::NPose, run.t_s).expect("again");
    assert_eq!(run.app.stage(), "npose");
    assert!(run.app.pipeline().is_none());
}

/// Issue 31, item 1, in the application: boards that say they are 6-axis
/// (each heading its own, to 180 deg) choose the functional method, said;
/// the N-pose button starts the N-pose, the motion follows by itself
/// (`stage` "motion", the hinges' bars from 0 to 100, `next` never
/// "tpose"), and the calibration ends it; the recording's phases are the
/// N-pose and the motion.
#[test]
fn six_axis_boards_take_the_functional_flow_n_pose_then_motion() {
    let tape = Rc::new(RefCell::new(Tape::default()));
    let mut run = Run::new(true, &tape);
    let offsets: Vec<(f32, f32)> = (0..10)
        .map(|i| {
            (
                0.002 * (i as f32 - 5.0),
                (37.0 * i as f32).to_radians() - 3.0,
            )
        })
        .collect();
    run.person = SimPerson::reactive(run.person.session().clone()).drifting(&offsets);
    run.app.start(0.0).expect("starts");
    run.app.boards(0.0, &[(BoardState::Live, Some(false)); 10]);
    run.drain();
    assert_eq!(run.app.method(), "functional");
    assert!(run.app.act(Action::RecordStart, 0.0).is_ok());
    run.app
        .act(Action::NPose, 0.0)
        .expect("the boards are live");
    run.drain();
    assert!(
        run.said
            .iter()
            .any(|s| s.starts_with("method: functional (the trackers report 6-axis")),
        "{:#?}",
        run.said
    );
    let (mut stages, mut bars) = (Vec::new(), Vec::new());
    while run.app.stage() != "calibrated" && run.t_s < 40.0 {
        run.run_six_axis(0.5);
        let stage = run.app.stage();
        if stages.last() != Some(&stage) {
            stages.push(stage);
        }
        assert_ne!(run.app.next(), Some("tpose"));
        if stage == "motion" {
            bars.push(
                run.app
                    .hinges()
                    .iter()
                    .map(|h| (h.joint(), h.percent))
                    .collect::<Vec<_>>(),
            );
        }
    }
    assert_eq!(stages, ["npose", "motion", "calibrated"], "{:#?}", run.said);
    assert!(run.t_s < 20.0, "calibrated at {}", run.t_s);
    assert!(bars.iter().flatten().any(|(_, p)| *p < 100.0), "{bars:?}");
    let report = run.app.report().0.expect("a report");
    assert!(report.contains("functional"), "{report}");
    run.app.close_recording(run.t_s).expect("closes");
    let phases: Vec<Option<Phase>> = tape.borrow().marks.iter().map(|m| m.phase).collect();
    assert_eq!(phases, [Some(Phase::NPose), Some(Phase::Motion), None]);
}
