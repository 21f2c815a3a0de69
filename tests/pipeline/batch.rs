//! `Pipeline::push_batch` against the same frames pushed one by one.

#![allow(clippy::float_cmp)] // equal to the bit is the claim where asserted: the flags, the same path

use mimu_calib::glam::Quat;
use mimu_calib::heading::{CalibratedAt, HeadingOptions};
use mimu_calib::joints::{PronationZero, ShoulderSequence};
use mimu_calib::pipeline::{AngleOptions, Pipeline, PipelineError};
use mimu_calib::sim::{SEGMENT_NAMES, Session, SessionConfig};
use mimu_calib::skeleton::Skeleton;
use mimu_calib::{ApplyError, Calibration, Fault};

use crate::common::robust;

fn session(seed: u64) -> Session {
    Session::generate(&SessionConfig {
        seed,
        noise_deg: 0.5,
        movement_s: 6.0,
        ..SessionConfig::default()
    })
}

/// Two angles' difference in degrees, as angles (179 and -179 are 2 apart).
fn apart_deg(a: f32, b: f32) -> f32 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

/// `frames` of `session` through a batch and one by one: every column of
/// every frame within 1e-3 degree (0.05 near a shoulder's lock, flagged),
/// the flags equal, and the pipelines' last frame, body and count the same
/// to the bit.
fn batch_is_one_by_one(session: &Session, mut batch: Pipeline, mut one: Pipeline, what: &str) {
    let n = session.n_frames();
    let t_s: Vec<f64> = (0..n).map(|k| k as f64 / 100.0).collect();
    let frames: Vec<Quat> = session.frames(0..n).flatten().copied().collect();
    let columns = batch.columns().to_vec();
    let mut angles = vec![f32::NAN; n * columns.len()];
    batch
        .push_batch(&t_s, &frames, &mut angles)
        .expect("good frames");
    let mut worst = (0.0f32, String::new());
    for k in 0..n {
        one.push(t_s[k], session.frame(k)).expect("good frame");
        for (c, name) in columns.iter().enumerate() {
            let (ours, theirs) = (angles[c * n + k], one.angles_deg()[c]);
            // near a shoulder's lock (flagged) its other two angles are
            // ill-conditioned: rounding grows as 1 / cos(abduction)
            let joint = &name[..name.find("_shoulder").map_or(0, |i| i + 9)];
            let locked = columns
                .iter()
                .position(|c| !joint.is_empty() && *c == format!("{joint}_near_lock"))
                .is_some_and(|f| one.angles_deg()[f] == 1.0);
            if name.ends_with("_deg") && locked {
                assert!(
                    apart_deg(ours, theirs) < 0.05,
                    "{what}: {name} frame {k}: {ours} vs {theirs}"
                );
            } else if name.ends_with("_deg") {
                if apart_deg(ours, theirs) > worst.0 {
                    worst = (apart_deg(ours, theirs), format!("{name} frame {k}"));
                }
            } else {
                assert_eq!(ours, theirs, "{what}: {name}, frame {k}");
            }
        }
    }
    assert!(worst.0 < 1e-3, "{what}: {worst:?} degrees apart");
    assert_eq!(batch.frames(), n, "{what}");
    assert_eq!(batch.t_s(), one.t_s(), "{what}");
    assert_eq!(batch.angles_deg(), one.angles_deg(), "{what}");
    assert_eq!(batch.body(), one.body(), "{what}");
}

fn bound(calibration: &Calibration, without: &[&str]) -> Pipeline {
    let pairs: Vec<(&str, &str)> = SEGMENT_NAMES
        .iter()
        .filter(|n| !without.contains(n))
        .map(|n| (*n, *n))
        .collect();
    let rig = Skeleton::paper_ten_link()
        .bind(calibration, &pairs)
        .expect("binds");
    Pipeline::new(calibration.clone(), rig)
}

/// Every angle set (ISB, OpenSim's, the X-Z-Y shoulder), and skeletons
/// with segments that have no sensor (rigid to their parent; a root
/// without one): the batch gives what the frames pushed one by one give.
#[test]
fn a_batch_gives_every_frame_as_pushed_one_by_one_within_1e_3_degree_off_the_locks() {
    let xzy = AngleOptions {
        shoulder: ShoulderSequence::Xzy,
        pronation_zero: PronationZero::NPose,
    };
    for seed in 1..=2 {
        let session = session(seed);
        let calibration = robust(&session);
        for options in [AngleOptions::default(), AngleOptions::OPENSIM, xzy] {
            let make = || Pipeline::for_calibration(calibration.clone()).expect("ten links");
            batch_is_one_by_one(
                &session,
                make().with_angles(options),
                make().with_angles(options),
                &format!("seed {seed}, {options:?}"),
            );
        }
        for without in [&["thorax", "r_forearm"][..], &["pelvis"][..]] {
            batch_is_one_by_one(
                &session,
                bound(&calibration, without),
                bound(&calibration, without),
                &format!("seed {seed}, without {without:?}"),
            );
        }
    }
}

/// With the heading through the joints, which runs frame after frame, the
/// batch is the frames pushed one by one, to the bit.
#[test]
fn a_batch_with_the_heading_on_is_the_frames_pushed_one_by_one() {
    let session = session(4);
    let calibration = robust(&session);
    let options = HeadingOptions {
        calibrated_at: CalibratedAt::Start,
        ..HeadingOptions::default()
    };
    let make = || {
        Pipeline::for_calibration(calibration.clone())
            .expect("ten links")
            .with_heading(options.clone())
            .expect("good options")
    };
    let n = session.n_frames();
    let t_s: Vec<f64> = (0..n).map(|k| k as f64 / 100.0).collect();
    let frames: Vec<Quat> = session.frames(0..n).flatten().copied().collect();
    let mut batch = make();
    let mut angles = vec![0.0; n * batch.columns().len()];
    batch.push_batch(&t_s, &frames, &mut angles).expect("good");
    let mut one = make();
    for k in 0..n {
        one.push(t_s[k], session.frame(k)).expect("good");
        for c in 0..one.columns().len() {
            assert_eq!(angles[c * n + k], one.angles_deg()[c], "frame {k}");
        }
    }
    assert_eq!(batch.headings(), one.headings());
}

/// A bad sample in the second block: the frames before it are pushed and
/// written, it is named by the pipeline's frame count, nothing after it
/// is written; wrong sizes are refused before anything is done.
#[test]
fn a_bad_sample_in_a_batch_is_named_after_the_frames_before_it_are_pushed() {
    let session = session(5);
    let calibration = robust(&session);
    let name = calibration.sensors()[2].name.clone();
    let mut pipeline = Pipeline::for_calibration(calibration.clone()).expect("ten links");
    pipeline.push(0.0, session.frame(0)).expect("good");
    let n = 150;
    let t_s: Vec<f64> = (1..=n).map(|k| k as f64 / 100.0).collect();
    let mut frames: Vec<Quat> = session.frames(1..n + 1).flatten().copied().collect();
    let bad = 70;
    frames[bad * 10 + 2] = Quat::from_xyzw(0.0, 0.0, 0.0, 2.0);
    let width = pipeline.columns().len();
    let mut angles = vec![f32::NAN; n * width];
    let e = pipeline
        .push_batch(&t_s, &frames, &mut angles)
        .expect_err("not unit");
    assert_eq!(
        e,
        PipelineError::Apply(ApplyError::BadSample {
            frame: 1 + bad,
            sensor: 2,
            name: Some(name),
            fault: Fault::NotUnit { norm: 2.0 }
        })
    );
    assert_eq!(pipeline.frames(), 1 + bad);
    assert_eq!(pipeline.t_s(), Some(t_s[bad - 1]));
    for c in 0..width {
        assert!(angles[c * n..c * n + bad].iter().all(|v| v.is_finite()));
        assert!(angles[c * n + bad..(c + 1) * n].iter().all(|v| v.is_nan()));
    }
    // sizes
    let short = pipeline.push_batch(&t_s, &frames[..frames.len() - 1], &mut angles);
    assert!(matches!(
        short,
        Err(PipelineError::Apply(ApplyError::WrongLength { .. }))
    ));
    let narrow = pipeline.push_batch(&t_s, &frames, &mut angles[..n * width - 1]);
    assert!(matches!(
        narrow,
        Err(PipelineError::Apply(ApplyError::WrongLength { .. }))
    ));
    assert_eq!(pipeline.frames(), 1 + bad);
    // nothing at all is nothing
    pipeline.push_batch(&[], &[], &mut []).expect("no frames");
    assert_eq!(pipeline.frames(), 1 + bad);
}

/// A table filled by `push_frames` is the table `push_frame` fills frame
/// by frame, and refuses what it refuses, first fault first: a time that
/// goes back, after a good stretch.
#[test]
fn a_table_filled_in_batches_is_the_table_filled_frame_by_frame() {
    use mimu_calib::formats::angles::AngleTable;
    let session = session(6);
    let calibration = robust(&session);
    let frames: Vec<(f64, Vec<Quat>)> = (0..session.n_frames())
        .map(|k| (k as f64 / 100.0, session.frame(k).to_vec()))
        .collect();
    let make = || Pipeline::for_calibration(calibration.clone()).expect("ten links");
    let empty = |p: &Pipeline| AngleTable {
        columns: p.columns().to_vec(),
        rows: vec![],
    };
    let (mut batch, mut one) = (make(), make());
    let (mut fast, mut slow) = (empty(&batch), empty(&one));
    fast.push_frames(&mut batch, &frames).expect("good");
    for (t_s, frame) in &frames {
        slow.push_frame(&mut one, *t_s, frame).expect("good");
    }
    assert_eq!(fast.rows.len(), slow.rows.len());
    for ((ta, a), (tb, b)) in fast.rows.iter().zip(&slow.rows) {
        assert_eq!(ta, tb);
        for (x, y) in a.iter().zip(b) {
            assert!(apart_deg(*x, *y) < 0.05, "{ta}: {x} vs {y}");
        }
    }
    // time going back at frame 300, a bad sample at 400: the time is named
    let mut broken = frames.clone();
    broken[300].0 = 1.0;
    broken[400].1[2] = Quat::from_xyzw(0.0, 0.0, 0.0, 0.0);
    let (mut batch, mut one) = (make(), make());
    let (mut fast, mut slow) = (empty(&batch), empty(&one));
    let e_fast = fast
        .push_frames(&mut batch, &broken)
        .expect_err("time back");
    let e_slow = broken
        .iter()
        .try_for_each(|(t_s, frame)| slow.push_frame(&mut one, *t_s, frame))
        .expect_err("time back");
    assert_eq!(e_fast, e_slow);
    assert_eq!(fast.rows.len(), 300);
    assert_eq!(batch.frames(), one.frames());
}
