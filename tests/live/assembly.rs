//! Resampling against known motion: slerp between neighbours, the gap and
//! hold policy, late samples put in their place, drops counted.

use crate::common::{angle_deg, garbage_quat};
use mimu_calib::resample::{Pushed, ResampleOptions, Resampler};
use mimu_calib::{Quat, Vec3};
use proptest::prelude::*;

/// The true motion: a steady turn about a tilted axis, 0.5 rad/s.
fn truth(t_us: f64) -> Quat {
    let axis = Vec3::new(0.3, 0.9, -0.2).normalize();
    #[allow(clippy::cast_possible_truncation)]
    let angle = (0.5 * t_us / 1e6) as f32;
    Quat::from_axis_angle(axis, angle) * Quat::from_rotation_x(0.4)
}

#[test]
fn slerp_between_neighbours_follows_the_motion_whatever_the_signs() {
    let mut r = Resampler::new(ResampleOptions::default());
    for k in 0..100 {
        let t = f64::from(k) * 10_000.0;
        let q = if k % 3 == 0 { -truth(t) } else { truth(t) };
        assert_eq!(r.push(t, q), Pushed::Accepted);
    }
    for k in 0..990 {
        let t = f64::from(k) * 1_000.0 + 123.0;
        let got = r.at(t).expect("inside the samples");
        assert!(angle_deg(got, truth(t)) < 1e-3, "{t}");
        assert!(got.w >= 0.0);
    }
}

#[test]
fn gaps_holds_and_edges_follow_the_documented_policy() {
    let o = ResampleOptions {
        max_gap_s: 0.1,
        max_hold_s: 0.05,
        capacity: 64,
    };
    let mut r = Resampler::new(o);
    assert_eq!(r.at(0.0), None); // nothing yet
    r.push(0.0, truth(0.0));
    r.push(50_000.0, truth(50_000.0));
    r.push(250_000.0, truth(250_000.0)); // a 200 ms gap
    assert_eq!(r.at(-1.0), None); // before the first
    assert!(r.at(25_000.0).is_some());
    assert_eq!(r.at(150_000.0), None); // inside the gap
    assert_eq!(r.at(290_000.0), Some(truth(250_000.0).normalize())); // held
    assert_eq!(r.at(300_001.0), None); // past the hold: no extrapolation
    // order, duplicates and garbage are dropped and counted
    assert_eq!(r.push(-100_000.0, truth(0.0)), Pushed::OutOfOrder);
    assert_eq!(r.push(250_000.0, truth(0.0)), Pushed::Duplicate);
    assert_eq!(
        r.push(300_000.0, Quat::from_xyzw(0.0, 0.0, 0.0, 3.0)),
        Pushed::Invalid
    );
    assert_eq!(r.push(f64::NAN, truth(0.0)), Pushed::Invalid);
    assert_eq!((r.out_of_order, r.duplicates, r.invalid), (1, 1, 2));
    // capacity: the oldest go first, counted
    for k in 1..200 {
        r.push(250_000.0 + f64::from(k) * 1_000.0, truth(0.0));
    }
    assert_eq!(r.at(0.0), None);
    assert_eq!((r.len(), r.overflowed), (64, 199 + 3 - 64));
}

#[test]
fn a_late_sample_is_put_in_its_place_and_the_motion_is_followed() {
    let mut r = Resampler::new(ResampleOptions::default());
    // 0, 2, 1, 3, 5, 4, ...: every pair swapped on the way
    let mut order: Vec<u32> = (0..100).collect();
    for pair in order.chunks_mut(2).skip(1) {
        pair.swap(0, 1);
    }
    let mut reordered = 0;
    for k in order {
        let t = f64::from(k) * 10_000.0;
        match r.push(t, truth(t)) {
            Pushed::Accepted => {}
            Pushed::Reordered => reordered += 1,
            other => panic!("{k}: {other:?}"),
        }
    }
    assert_eq!(reordered, 49);
    for k in 0..990 {
        let t = f64::from(k) * 1_000.0 + 500.0;
        assert!(angle_deg(r.at(t).expect("inside"), truth(t)) < 1e-3, "{t}");
    }
    r.prune_before(500_000.0);
    assert_eq!(r.oldest_us(), Some(500_000.0));
    assert_eq!(r.first_after(500_000.0), Some(510_000.0));
}

proptest! {
    /// Whatever is pushed, in whatever order, nothing panics and every value
    /// given out is a unit quaternion.
    #[test]
    fn no_sequence_of_pushes_makes_the_resampler_panic(
        pushes in proptest::collection::vec((any::<f64>(), garbage_quat()), 0..60),
        queries in proptest::collection::vec(any::<f64>(), 0..20),
    ) {
        let mut r = Resampler::new(ResampleOptions { capacity: 16, ..ResampleOptions::default() });
        for (t, q) in pushes {
            let _ = r.push(t, q);
        }
        for t in queries {
            if let Some(q) = r.at(t) {
                prop_assert!((q.length() - 1.0).abs() < 1e-4);
            }
        }
    }
}
