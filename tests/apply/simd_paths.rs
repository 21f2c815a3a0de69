//! Every compiled path of the hot loop (portable, SSE2 or NEON, AVX2,
//! AVX-512, as this build and CPU have them), forced one by one, gives the
//! portable path's results (to 1e-6) and exactly its errors, with exactly
//! the same entries written: on random calibrations of 1 to 37 sensors and
//! batches of 1 to 37 frames, so that every lane position and every tail
//! length of every path is hit; with `w < 0` inputs, norms at 1 +- 0.0099
//! (accepted) and 1 +- 0.0101 (refused), and NaN and infinity anywhere.

use mimu_calib::ApplyError;
use mimu_calib::{Calibration, Quat, Role, SimdPath, Vec3};
use proptest::prelude::*;

fn paths() -> Vec<SimdPath> {
    let here: Vec<SimdPath> = SimdPath::ALL
        .into_iter()
        .filter(|p| p.is_available())
        .collect();
    assert!(here.contains(&SimdPath::Portable));
    assert!(here.contains(&SimdPath::detected()));
    here
}

/// A unit quaternion from four numbers (not all zero).
fn unit(v: [f32; 4]) -> Quat {
    let q = Quat::from_xyzw(v[0], v[1], v[2], v[3]);
    if q.length_squared() < 1e-6 {
        Quat::IDENTITY
    } else {
        q.normalize()
    }
}

/// A calibration of `n` sensors with the given offsets; y up, the body
/// frame turned `heading` about it.
fn calibration(heading: f32, offsets: &[Quat], reference: usize) -> Calibration {
    let names: Vec<String> = (0..offsets.len()).map(|i| format!("s{i}")).collect();
    let sensors: Vec<(&str, Role, Quat, Quat)> = offsets
        .iter()
        .enumerate()
        .map(|(i, &o)| {
            let role = if i == reference {
                Role::Reference
            } else {
                Role::Segment
            };
            (names[i].as_str(), role, Quat::IDENTITY, o)
        })
        .collect();
    Calibration::from_offsets(
        Vec3::Y,
        Quat::from_rotation_y(heading),
        &names[reference],
        &sensors,
    )
    .expect("valid offsets")
}

fn close(a: &[Quat], b: &[Quat]) -> bool {
    a.iter().zip(b).all(|(p, q)| {
        (glam::Vec4::from(*p) - glam::Vec4::from(*q))
            .abs()
            .max_element()
            <= 1e-6
    })
}

/// What a path gives for a batch and for each of its frames: the batch's
/// result and output, and each frame's result and pose.
type Outcome = (
    Result<(), ApplyError>,
    Vec<Quat>,
    Vec<(Result<(), ApplyError>, Vec<Quat>, Vec<Quat>)>,
);

fn run(cal: &Calibration, path: SimdPath, frames: &[Quat]) -> Outcome {
    let n = cal.sensors().len();
    let sentinel = Quat::from_xyzw(0.5, 0.5, 0.5, 0.5);
    let mut out = vec![sentinel; frames.len()];
    let batch = cal.apply_batch_on(path, frames, &mut out);
    let mut per_frame = Vec::new();
    let mut pose = cal.new_pose();
    for frame in frames.chunks_exact(n) {
        let r = cal.apply_on(path, frame, &mut pose);
        per_frame.push((
            r,
            pose.body_from_seg_all().to_vec(),
            pose.glob_from_seg_all().to_vec(),
        ));
    }
    (batch, out, per_frame)
}

/// Every available path against the portable one.
fn compare(cal: &Calibration, frames: &[Quat]) -> Result<(), TestCaseError> {
    let reference = run(cal, SimdPath::Portable, frames);
    for path in paths() {
        let got = run(cal, path, frames);
        prop_assert_eq!(&got.0, &reference.0, "{} batch result", path);
        prop_assert!(close(&got.1, &reference.1), "{} batch output", path);
        // entries left unwritten are the same ones
        for (a, b) in got.1.iter().zip(&reference.1) {
            let sentinel = Quat::from_xyzw(0.5, 0.5, 0.5, 0.5);
            prop_assert_eq!(
                *a == sentinel,
                *b == sentinel,
                "{} wrote other entries",
                path
            );
        }
        for (k, (g, r)) in got.2.iter().zip(&reference.2).enumerate() {
            prop_assert_eq!(&g.0, &r.0, "{} frame {} result", path, k);
            prop_assert!(
                close(&g.1, &r.1) && close(&g.2, &r.2),
                "{} frame {} pose",
                path,
                k
            );
        }
    }
    Ok(())
}

/// A sample's norm: exactly 1, or at the edges of the tolerance (1 +-
/// 0.0099 accepted, 1 +- 0.0101 refused).
fn norm() -> impl Strategy<Value = f32> {
    prop_oneof![
        4 => Just(1.0f32),
        1 => Just(1.0099f32),
        1 => Just(0.9901f32),
        1 => Just(1.0101f32),
        1 => Just(0.9899f32),
    ]
}

/// A value that poisons a sample.
fn poison() -> impl Strategy<Value = Quat> {
    prop_oneof![
        Just(Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0)),
        Just(Quat::from_xyzw(0.0, 0.0, 0.0, f32::NAN)),
        Just(Quat::from_xyzw(0.0, f32::INFINITY, 0.0, 1.0)),
        Just(Quat::from_xyzw(0.0, 0.0, f32::NEG_INFINITY, 0.0)),
        Just(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0)),
    ]
}

/// Random batches per run: 96, or `MIMU_SIMD_CASES` (CI sets fewer under
/// qemu, where each case is some fifteen times slower).
fn cases() -> u32 {
    std::env::var("MIMU_SIMD_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|&n| n > 0)
        .unwrap_or(96)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    /// path(frames) == portable(frames), results to 1e-6 and errors exactly.
    #[test]
    fn every_path_equals_the_portable_path_on_random_batches(
        n in 1usize..=37,
        n_frames in 1usize..=37,
        reference in 0usize..37,
        heading in -3.0f32..3.0,
        offsets in prop::collection::vec(prop::array::uniform4(-1.0f32..1.0), 37),
        samples in prop::collection::vec((prop::array::uniform4(-1.0f32..1.0), norm(), any::<bool>()), 37 * 37),
        poisoned in prop::option::of((0usize..37 * 37, poison())),
    ) {
        let offsets: Vec<Quat> = offsets[..n].iter().map(|&v| unit(v)).collect();
        let cal = calibration(heading, &offsets, reference % n);
        let mut frames: Vec<Quat> = samples[..n * n_frames]
            .iter()
            .map(|&(v, norm, negate)| {
                let q = unit(v) * norm;
                if negate { -q } else { q }
            })
            .collect();
        if let Some((at, bad)) = poisoned {
            let at = at % frames.len();
            frames[at] = bad;
        }
        compare(&cal, &frames)?;
    }
}

/// NaN and infinity in every position of batches whose frames fill every
/// lane and leave every tail, for sensor counts around each path's width.
#[test]
fn a_poisoned_sample_anywhere_gives_every_path_the_same_error_and_writes() {
    for n in [1usize, 3, 4, 7, 8, 10, 16, 17] {
        let offsets: Vec<Quat> = (0..n)
            .map(|i| unit([i as f32, 1.0, -0.5, 0.25 * i as f32]))
            .collect();
        let cal = calibration(0.7, &offsets, n / 2);
        let n_frames = 19;
        let clean: Vec<Quat> = (0..n * n_frames)
            .map(|k| {
                let q = unit([(k as f32).sin(), (k as f32 * 0.3).cos(), 0.2, -0.9]);
                if k % 3 == 0 { -q } else { q }
            })
            .collect();
        for at in 0..clean.len() {
            for bad in [
                Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0),
                Quat::from_xyzw(0.0, 0.0, f32::INFINITY, 1.0),
                clean[at] * 1.0101,
            ] {
                let mut frames = clean.clone();
                frames[at] = bad;
                compare(&cal, &frames).unwrap_or_else(|e| panic!("{n} sensors, sample {at}: {e}"));
                // and the error names that sample
                let mut out = vec![Quat::IDENTITY; frames.len()];
                let e = cal.apply_batch(&frames, &mut out).expect_err("poisoned");
                assert!(
                    matches!(e, ApplyError::BadSample { frame, sensor, .. } if frame * n + sensor == at),
                    "{e}"
                );
            }
        }
    }
    eprintln!("paths compared: {:?}", paths());
}

/// A half turn (`w == 0`) takes the full canonical rule on every path.
#[test]
fn half_turns_are_canonical_on_every_path() {
    let offsets = [Quat::IDENTITY; 9];
    let cal = calibration(0.0, &offsets, 0);
    let mut frames = vec![Quat::IDENTITY; 9 * 17];
    for (k, q) in frames.iter_mut().enumerate() {
        if k % 9 != 0 {
            // half turns about axes with negative leading components
            *q = Quat::from_xyzw(-(k as f32).cos().abs().max(0.1), 0.3, -0.2, 0.0).normalize();
        }
    }
    compare(&cal, &frames).expect("agree");
    let mut out = vec![Quat::IDENTITY; frames.len()];
    for path in paths() {
        cal.apply_batch_on(path, &frames, &mut out).expect("valid");
        for q in &out {
            let lead = [q.w, q.x, q.y, q.z]
                .into_iter()
                .find(|c| *c != 0.0)
                .unwrap_or(1.0);
            assert!(lead > 0.0, "{path}: {q}");
        }
    }
}

/// A path this build or CPU lacks is refused, not run.
#[test]
fn a_missing_path_is_refused() {
    let cal = calibration(0.0, &[Quat::IDENTITY], 0);
    for path in SimdPath::ALL.into_iter().filter(|p| !p.is_available()) {
        let mut out = [Quat::IDENTITY];
        assert_eq!(
            cal.apply_batch_on(path, &[Quat::IDENTITY], &mut out),
            Err(ApplyError::PathUnavailable { path })
        );
        assert!(
            cal.apply_on(path, &[Quat::IDENTITY], &mut cal.new_pose())
                .is_err()
        );
    }
}
