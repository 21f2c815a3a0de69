//! The pipeline against its parts composed by hand, against the simulator's
//! truth, and on bad input.

use mimu_calib::glam::Quat;
use mimu_calib::heading::{CalibratedAt, HeadingCorrector, HeadingOptions};
use mimu_calib::joints::{elbow_angles, knee_angles};
use mimu_calib::pipeline::{AngleOptions, AngleSet, Pipeline, PipelineError};
use mimu_calib::sim::{
    HeadingDrift, L_FOREARM, L_UPPER_ARM, R_SHANK, R_THIGH, SEGMENT_NAMES, Session, SessionConfig,
};
use mimu_calib::skeleton::Skeleton;
use mimu_calib::{ApplyError, Fault, Side, Vec3};

use crate::common::robust;

fn session(seed: u64) -> Session {
    Session::generate(&SessionConfig {
        seed,
        noise_deg: 0.5,
        movement_s: 8.0,
        ..SessionConfig::default()
    })
}

/// Every frame of a session through the pipeline is, to the bit, the
/// calibration's `apply`, then the rig's `solve`, then the angle set's
/// `values`: the pipeline adds nothing and leaves nothing out.
#[test]
fn the_pipeline_is_apply_then_solve_then_the_angle_set_to_the_bit() {
    for seed in 1..=3 {
        let session = session(seed);
        let calibration = robust(&session);
        let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
        let rig = Skeleton::paper_ten_link()
            .bind(&calibration, &pairs)
            .expect("binds");
        let set = AngleSet::new(rig.skeleton(), AngleOptions::OPENSIM);
        let root_m = Vec3::new(0.1, 0.9, -0.2);
        let mut pipeline = Pipeline::new(calibration.clone(), rig.clone())
            .with_angles(AngleOptions::OPENSIM)
            .with_root_m(root_m);
        let (mut pose, mut body, mut row) =
            (calibration.new_pose(), rig.new_skeleton_pose(), Vec::new());
        for k in (0..session.n_frames()).step_by(7) {
            let frame = session.frame(k);
            pipeline
                .push(k as f64 / 100.0, frame)
                .expect("a good frame");
            calibration.apply(frame, &mut pose).expect("a good frame");
            rig.solve(&pose, root_m, &mut body).expect("its own pose");
            set.values(&body, &mut row).expect("its own body");
            assert_eq!(
                pipeline.pose().glob_from_seg_all(),
                pose.glob_from_seg_all()
            );
            assert_eq!(pipeline.body(), &body, "seed {seed}, frame {k}");
            assert_eq!(
                pipeline.angles_deg(),
                row.as_slice(),
                "seed {seed}, frame {k}"
            );
        }
        assert_eq!(pipeline.columns(), set.columns());
    }
}

/// The truth's joint rotation in the calibration's segment frames, which
/// are the body's at the N-pose: `glob_from_seg * seg_from_body(N)`.
fn true_relative(session: &Session, k: usize, parent: usize, child: usize) -> Quat {
    let glob_from_seg = session.truth.glob_from_seg(k);
    let seg_from_body_n = &session.truth.seg_from_body_n;
    (glob_from_seg[parent] * seg_from_body_n[parent]).conjugate()
        * (glob_from_seg[child] * seg_from_body_n[child])
}

/// Knee and elbow flexion out of the pipeline follow the simulator's true
/// segments through the whole movement (0.5 deg of sensor noise, robust
/// calibration): within 3 deg at every frame, 1.5 deg RMS.
#[test]
fn knee_and_elbow_flexion_out_of_the_pipeline_follow_the_true_segments() {
    for seed in [4, 5] {
        let session = session(seed);
        let mut pipeline = Pipeline::for_calibration(robust(&session)).expect("ten links");
        let knee = pipeline
            .angle_set()
            .and_then(|s| s.column("r_knee_flexion_deg"));
        let elbow = pipeline
            .angle_set()
            .and_then(|s| s.column("l_elbow_flexion_deg"));
        let (knee, elbow) = (knee.expect("a knee"), elbow.expect("an elbow"));
        let (mut sum_sq, mut n, mut worst) = (0.0_f64, 0.0_f64, 0.0_f32);
        for k in session.phases.movement.clone() {
            pipeline
                .push(k as f64 / 100.0, session.frame(k))
                .expect("good");
            let truth = [
                knee_angles(true_relative(&session, k, R_THIGH, R_SHANK), Side::Right).flexion_deg,
                elbow_angles(
                    true_relative(&session, k, L_UPPER_ARM, L_FOREARM),
                    Side::Left,
                )
                .flexion_deg,
            ];
            for (got, want) in [pipeline.angles_deg()[knee], pipeline.angles_deg()[elbow]]
                .into_iter()
                .zip(truth)
            {
                let e = got - want;
                worst = worst.max(e.abs());
                sum_sq += f64::from(e * e);
                n += 1.0;
            }
        }
        let rms = (sum_sq / n).sqrt();
        eprintln!("seed {seed}: knee and elbow flexion worst {worst:.2} deg, RMS {rms:.2} deg");
        assert!(
            worst < 3.0 && rms < 1.5,
            "seed {seed}: worst {worst} deg, RMS {rms} deg"
        );
    }
}

/// With the heading through the joints, each frame is the corrector's
/// `correct` and then the calibration's `apply`, to the bit; frames
/// without accelerations are its `correct_held`.
#[test]
fn heading_through_the_joints_in_the_pipeline_is_the_corrector_then_apply() {
    let session = Session::generate(&SessionConfig {
        seed: 6,
        movement_s: 20.0,
        ..SessionConfig::default()
    });
    let calibration = robust(&session);
    let drift = HeadingDrift {
        seed: 2,
        max_rate_deg_s: 0.4,
        random_walk_deg_sqrt_s: 0.0,
        max_offset_deg: 0.0,
    };
    let drifted = session.drifted(&drift);
    let options = HeadingOptions {
        calibrated_at: CalibratedAt::Start,
        ..HeadingOptions::default()
    };
    let mut pipeline = Pipeline::for_calibration(calibration.clone())
        .expect("ten links")
        .with_heading(options.clone())
        .expect("good options");
    let mut corrector =
        HeadingCorrector::new(&calibration, pipeline.rig(), options).expect("good options");
    let (mut pose, mut corrected) = (calibration.new_pose(), vec![Quat::IDENTITY; 10]);
    for k in session.phases.tpose.end..session.n_frames() {
        let (t_s, frame) = (k as f64 / 100.0, &drifted.readings[k * 10..(k + 1) * 10]);
        if k % 10 == 3 {
            pipeline.push(t_s, frame).expect("good");
            corrector
                .correct_held(t_s, frame, &mut corrected)
                .expect("good");
        } else {
            let acc = session.specific_force(k);
            pipeline.push_with_acc(t_s, frame, &acc).expect("good");
            corrector
                .correct(t_s, frame, &acc, &mut corrected)
                .expect("good");
        }
        calibration.apply(&corrected, &mut pose).expect("good");
        assert_eq!(
            pipeline.pose().glob_from_seg_all(),
            pose.glob_from_seg_all(),
            "frame {k}"
        );
    }
    assert_eq!(pipeline.headings(), Some(corrector.headings()));
}

/// A bad sample is refused naming the frame (counted by the pipeline) and
/// the sensor by index and name, and leaves the last frame's outputs and
/// the count as they were; the next good frame goes through.
#[test]
fn a_bad_sample_is_named_by_frame_and_sensor_and_changes_nothing() {
    let session = session(7);
    let calibration = robust(&session);
    let name = calibration.sensors()[3].name.clone();
    let mut pipeline = Pipeline::for_calibration(calibration).expect("ten links");
    for k in 0..5 {
        pipeline
            .push(k as f64 / 100.0, session.frame(k))
            .expect("good");
    }
    let (angles, body) = (pipeline.angles_deg().to_vec(), pipeline.body().clone());
    let mut bad = session.frame(5).to_vec();
    bad[3] = Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0);
    let e = pipeline.push(0.05, &bad).expect_err("a NaN");
    assert_eq!(
        e,
        PipelineError::Apply(ApplyError::BadSample {
            frame: 5,
            sensor: 3,
            name: Some(name),
            fault: Fault::NonFinite
        })
    );
    assert!(e.to_string().contains("frame 5, sensor 3"), "{e}");
    assert_eq!((pipeline.frames(), pipeline.t_s()), (5, Some(0.04)));
    assert_eq!(
        (pipeline.angles_deg(), pipeline.body()),
        (angles.as_slice(), &body)
    );
    let short = pipeline
        .push(0.05, &session.frame(5)[..9])
        .expect_err("nine sensors");
    assert!(matches!(
        short,
        PipelineError::Apply(ApplyError::WrongLength {
            expected: 10,
            got: 9
        })
    ));
    pipeline.push(0.05, session.frame(5)).expect("good again");
    assert_eq!(pipeline.frames(), 6);
}

/// Once built, a frame allocates nothing: plain, with the heading through
/// the joints, and with it held (counted on this thread).
#[test]
fn a_frame_through_the_pipeline_allocates_nothing() {
    let session = Session::generate(&SessionConfig {
        seed: 8,
        movement_s: 10.0,
        ..SessionConfig::default()
    });
    let calibration = robust(&session);
    let options = HeadingOptions {
        calibrated_at: CalibratedAt::Start,
        ..HeadingOptions::default()
    };
    let mut plain = Pipeline::for_calibration(calibration.clone()).expect("ten links");
    let mut heading = Pipeline::for_calibration(calibration)
        .expect("ten links")
        .with_heading(options)
        .expect("good options");
    let frames: Vec<(f64, &[Quat], Vec<Vec3>)> = (session.phases.tpose.end..session.n_frames())
        .map(|k| {
            (
                k as f64 / 100.0,
                session.frame(k),
                session.specific_force(k),
            )
        })
        .collect();
    // the first frame sizes the buffers that depend on the frame
    plain.push(frames[0].0, frames[0].1).expect("good");
    heading
        .push_with_acc(frames[0].0, frames[0].1, &frames[0].2)
        .expect("good");
    // the counter counts on this thread (a zero below is not vacuous)
    let one = allocation_counter::measure(|| drop(std::hint::black_box(vec![1_u8])));
    assert_eq!(one.count_total, 1);
    let info = allocation_counter::measure(|| {
        for (k, (t_s, frame, acc)) in frames.iter().enumerate().skip(1) {
            plain.push(*t_s, frame).expect("good");
            if k % 10 == 0 {
                heading.push(*t_s, frame).expect("good");
            } else {
                heading.push_with_acc(*t_s, frame, acc).expect("good");
            }
        }
    });
    assert_eq!(
        info.count_total,
        0,
        "{} allocations over {} frames",
        info.count_total,
        frames.len()
    );
    assert!(heading.headings().is_some_and(|h| h.len() == 10));
}
