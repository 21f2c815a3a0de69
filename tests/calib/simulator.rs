//! The simulator itself against geometric truth: its poses, phases, noise
//! and determinism, checked without the calibration formulas.

use crate::common::{angle_deg, vec_angle_deg};
use mimu_calib::sim::{
    L_FOREARM, L_UPPER_ARM, Mounting, N_SEGMENTS, PELVIS, R_FOREARM, R_SHANK, R_THIGH, R_UPPER_ARM,
    Session, SessionConfig,
};
use mimu_calib::{Quat, Vec3};

/// Where a segment points in the body frame at N-pose: an arm or leg hangs
/// along -y in its own frame (the segment frame is the body frame at N).
fn limb_direction_bodyn(s: &Session, k: usize, seg: usize) -> Vec3 {
    s.truth.glob_from_body_n.inverse() * (s.truth.glob_from_seg(k)[seg] * -Vec3::Y)
}

#[test]
fn phases_are_consecutive_cover_all_frames_and_have_the_configured_lengths() {
    let s = Session::generate(&SessionConfig {
        rate_hz: 50.0,
        npose_s: 1.0,
        raise_s: 2.0,
        tpose_s: 0.5,
        movement_s: 1.5,
        ..SessionConfig::default()
    });
    let p = &s.phases;
    assert_eq!(
        (
            p.npose.len(),
            p.raise.len(),
            p.tpose.len(),
            p.movement.len()
        ),
        (50, 100, 25, 75)
    );
    assert_eq!(p.npose.start, 0);
    assert_eq!(p.npose.end, p.raise.start);
    assert_eq!(p.raise.end, p.tpose.start);
    assert_eq!(p.tpose.end, p.movement.start);
    assert_eq!(p.movement.end, s.n_frames());
    assert_eq!(s.readings.len(), s.n_frames() * N_SEGMENTS);
    assert_eq!(s.truth.glob_from_seg_all.len(), s.readings.len());
}

#[test]
fn same_config_gives_the_same_session_and_another_seed_another() {
    let c = SessionConfig {
        noise_deg: 1.0,
        ..SessionConfig::default()
    };
    assert_eq!(Session::generate(&c), Session::generate(&c));
    let d = SessionConfig {
        seed: 1,
        ..c.clone()
    };
    assert_ne!(
        Session::generate(&c).readings,
        Session::generate(&d).readings
    );
}

#[test]
fn n_pose_has_limbs_hanging_down_and_t_pose_has_arms_pointing_sideways() {
    for up in [Vec3::Y, Vec3::Z] {
        let s = Session::generate(&SessionConfig {
            up_glob: up,
            seed: 9,
            ..SessionConfig::default()
        });
        let n = s.phases.npose.start;
        let t = s.phases.tpose.start;
        for seg in [R_UPPER_ARM, R_FOREARM, L_UPPER_ARM, R_THIGH, R_SHANK] {
            assert!(vec_angle_deg(limb_direction_bodyn(&s, n, seg), -Vec3::Y) < 1e-3);
        }
        // right arm to the right (+z), left arm to the left (-z), forearms along
        assert!(vec_angle_deg(limb_direction_bodyn(&s, t, R_UPPER_ARM), Vec3::Z) < 1e-3);
        assert!(vec_angle_deg(limb_direction_bodyn(&s, t, R_FOREARM), Vec3::Z) < 1e-3);
        assert!(vec_angle_deg(limb_direction_bodyn(&s, t, L_UPPER_ARM), -Vec3::Z) < 1e-3);
        assert!(vec_angle_deg(limb_direction_bodyn(&s, t, L_FOREARM), -Vec3::Z) < 1e-3);
        // the body's up is the world's up, its forward is horizontal
        let g = s.truth.glob_from_body_n;
        assert!(vec_angle_deg(g * Vec3::Y, up) < 1e-3);
        assert!((g * Vec3::X).dot(up).abs() < 1e-6);
    }
}

#[test]
fn heading_turns_the_body_about_up_from_plus_x() {
    for (up, deg) in [(Vec3::Y, 30.0f32), (Vec3::Z, -120.0)] {
        let s = Session::generate(&SessionConfig {
            up_glob: up,
            heading_deg: Some(deg),
            ..SessionConfig::default()
        });
        let expected = Quat::from_axis_angle(up, deg.to_radians()) * Vec3::X;
        assert!(vec_angle_deg(s.truth.glob_from_body_n * Vec3::X, expected) < 1e-3);
    }
}

#[test]
fn arm_swing_raises_each_arm_that_far_in_front_of_the_frontal_plane() {
    let s = Session::generate(&SessionConfig {
        right_arm_swing_deg: 10.0,
        left_arm_swing_deg: 25.0,
        ..SessionConfig::default()
    });
    let t = s.phases.tpose.start;
    let r = limb_direction_bodyn(&s, t, R_UPPER_ARM);
    let l = limb_direction_bodyn(&s, t, L_UPPER_ARM);
    assert!(
        vec_angle_deg(
            r,
            Vec3::new(10f32.to_radians().sin(), 0.0, 10f32.to_radians().cos())
        ) < 1e-3
    );
    assert!(
        vec_angle_deg(
            l,
            Vec3::new(25f32.to_radians().sin(), 0.0, -25f32.to_radians().cos())
        ) < 1e-3
    );
}

#[test]
fn trunk_turn_turns_the_pelvis_about_up_during_the_raise() {
    let s = Session::generate(&SessionConfig {
        trunk_turn_deg: 15.0,
        ..SessionConfig::default()
    });
    let n = s.truth.glob_from_seg(0)[PELVIS];
    let t = s.truth.glob_from_seg(s.phases.tpose.start)[PELVIS];
    let turn = t * n.inverse();
    assert!(angle_deg(turn, Quat::from_axis_angle(Vec3::Y, 15f32.to_radians())) < 1e-3);
}

#[test]
fn still_windows_are_still_and_movement_moves() {
    let s = Session::generate(&SessionConfig::default());
    for range in [s.phases.npose.clone(), s.phases.tpose.clone()] {
        for k in range.clone() {
            for i in 0..N_SEGMENTS {
                assert!(
                    angle_deg(
                        s.truth.glob_from_seg(k)[i],
                        s.truth.glob_from_seg(range.start)[i]
                    ) < 1e-3
                );
            }
        }
    }
    let m = &s.phases.movement;
    let moved = angle_deg(
        s.truth.glob_from_seg(m.start)[R_THIGH],
        s.truth.glob_from_seg(m.end - 1)[R_THIGH],
    )
    .max(angle_deg(
        s.truth.glob_from_seg(m.start + 100)[R_THIGH],
        s.truth.glob_from_seg(m.end - 1)[R_THIGH],
    ));
    assert!(moved > 5.0, "thigh moved {moved} degrees");
}

#[test]
fn noise_has_the_configured_rms_angle_and_readings_are_truth_times_mounting() {
    let s = Session::generate(&SessionConfig {
        noise_deg: 0.8,
        seed: 4,
        ..SessionConfig::default()
    });
    let mut sum_sq = 0.0;
    let mut count = 0.0;
    for k in 0..s.n_frames() {
        for i in 0..N_SEGMENTS {
            let ideal = s.truth.glob_from_seg(k)[i] * s.truth.seg_from_sensor[i];
            let e = angle_deg(s.frame(k)[i], ideal);
            sum_sq += e * e;
            count += 1.0;
        }
    }
    let rms = (sum_sq / count).sqrt();
    // 8500 samples: the RMS estimate is within a few percent of 0.8
    assert!((rms - 0.8).abs() < 0.05, "rms {rms}");
}

#[test]
fn readings_come_with_both_signs_and_unit_length() {
    let s = Session::generate(&SessionConfig::default());
    let neg = s.readings.iter().filter(|q| q.w < 0.0).count();
    assert!(
        neg > s.readings.len() / 4 && neg < 3 * s.readings.len() / 4,
        "{neg}"
    );
    assert!(s.readings.iter().all(|q| (q.length() - 1.0).abs() < 1e-5));
    let s = Session::generate(&SessionConfig {
        random_signs: false,
        mounting: Mounting::Aligned,
        ..SessionConfig::default()
    });
    assert!(s.readings.iter().all(|q| q.w >= 0.0));
}

// ---- the heading drift and the walk's extra degrees of freedom (issue 19) ----

use mimu_calib::sim::HeadingDrift;

#[test]
fn a_drift_of_zero_leaves_every_reading_as_it_was() {
    let s = Session::generate(&SessionConfig {
        seed: 4,
        ..SessionConfig::default()
    });
    let d = s.drifted(&HeadingDrift {
        seed: 9,
        max_rate_deg_s: 0.0,
        random_walk_deg_sqrt_s: 0.0,
        max_offset_deg: 0.0,
    });
    assert_eq!(d.readings.len(), s.readings.len());
    for (a, b) in d.readings.iter().zip(&s.readings) {
        assert!(angle_deg(*a, *b) < 1e-4);
    }
    assert!(d.delta_deg.iter().all(|x| *x == 0.0));
}

#[test]
fn each_drifted_reading_is_the_reading_turned_about_up_by_its_sensors_delta() {
    for up in [Vec3::Y, Vec3::Z] {
        let s = Session::generate(&SessionConfig {
            seed: 5,
            up_glob: up,
            movement_s: 20.0,
            ..SessionConfig::default()
        });
        let drift = HeadingDrift {
            seed: 2,
            max_rate_deg_s: 0.4,
            random_walk_deg_sqrt_s: 0.05,
            max_offset_deg: 180.0,
        };
        let d = s.drifted(&drift);
        for k in (0..s.n_frames()).step_by(97) {
            for i in 0..N_SEGMENTS {
                let j = k * N_SEGMENTS + i;
                let turn = d.readings[j] * s.readings[j].inverse();
                let want = Quat::from_axis_angle(up, d.delta_deg[j].to_radians());
                assert!(angle_deg(turn, want) < 1e-3, "frame {k} sensor {i}");
            }
        }
        // the same drift again: the same readings
        assert_eq!(s.drifted(&drift), d);
    }
}

#[test]
fn drift_rates_and_offsets_stay_within_their_bounds_and_differ_between_sensors() {
    let s = Session::generate(&SessionConfig {
        seed: 6,
        movement_s: 60.0,
        ..SessionConfig::default()
    });
    let (rate, offset) = (0.4f32, 30.0f32);
    let d = s.drifted(&HeadingDrift {
        seed: 3,
        max_rate_deg_s: rate,
        random_walk_deg_sqrt_s: 0.0,
        max_offset_deg: offset,
    });
    let last = s.n_frames() - 1;
    let seconds = last as f32 / 100.0;
    let mut rates = Vec::new();
    for i in 0..N_SEGMENTS {
        let first = d.delta_deg[i];
        let end = d.delta_deg[last * N_SEGMENTS + i];
        assert!(first.abs() <= offset, "sensor {i}: offset {first}");
        let r = (end - first) / seconds;
        assert!(r.abs() <= rate + 1e-4, "sensor {i}: rate {r}");
        rates.push(r);
    }
    let spread = rates.iter().copied().fold(f32::MIN, f32::max)
        - rates.iter().copied().fold(f32::MAX, f32::min);
    assert!(spread > 0.1, "the sensors drift apart: {rates:?}");
}

#[test]
fn near_hinge_knees_and_a_turning_walk_move_as_configured_and_are_off_by_default() {
    let base = SessionConfig {
        seed: 7,
        movement_s: 20.0,
        mounting: Mounting::Aligned,
        random_signs: false,
        ..SessionConfig::default()
    };
    // the knee's axis (z in the thigh and the shank) tilts by the ab/adduction
    let knee_tilt = |s: &Session| {
        s.phases
            .movement
            .clone()
            .map(|k| {
                let g = s.truth.glob_from_seg(k);
                let rel = g[R_THIGH].inverse() * g[R_SHANK];
                vec_angle_deg(rel * Vec3::Z, Vec3::Z)
            })
            .fold(0.0f64, f64::max)
    };
    let plain = Session::generate(&base);
    assert!(
        knee_tilt(&plain) < 1e-3,
        "a pure hinge by default: {}",
        knee_tilt(&plain)
    );
    let near = Session::generate(&SessionConfig {
        knee_adduction_deg: 5.0,
        ..base.clone()
    });
    let tilt = knee_tilt(&near);
    assert!(
        (4.0..=5.5).contains(&tilt),
        "knee ab/adduction peaks at {tilt} deg"
    );
    // the pelvis's heading swings by the walk's turns
    let heading = |s: &Session| {
        s.phases
            .movement
            .clone()
            .map(|k| {
                let fwd = s.truth.glob_from_body_n.inverse()
                    * (s.truth.glob_from_seg(k)[PELVIS] * Vec3::X);
                f64::from(fwd.z.atan2(fwd.x).to_degrees())
            })
            .fold((f64::MAX, f64::MIN), |(lo, hi), h| (lo.min(h), hi.max(h)))
    };
    let (lo, hi) = heading(&plain);
    let turning = Session::generate(&SessionConfig {
        walk_turn_deg: 60.0,
        ..base.clone()
    });
    let (tlo, thi) = heading(&turning);
    assert!(
        thi - tlo > hi - lo + 100.0,
        "turns: {tlo}..{thi} against {lo}..{hi}"
    );
}
