//! The simulator's sessions as raw samples (issue 33): each sensor's
//! gyroscope (with a bias of its own and white noise), accelerometer (the
//! specific force of its motion, with noise) and magnetometer (one field,
//! with noise), made from the session's true motion, through VQF into the
//! calibration and the joint angles. 9D: the sensors share the magnetic
//! heading, and the robust method recovers the true mountings. 6D: each
//! sensor's heading is its own and drifts with its bias, and the
//! functional method with the heading through the joints gives the true
//! angles.

use mimu_calib::fusion::{FusionOptions, RawSample, fuse};
use mimu_calib::glam::DVec3;
use mimu_calib::sim::{N_SEGMENTS, SEGMENT_NAMES, Session, SessionConfig};
use mimu_calib::{CalibrationOptions, Method, Quat, SensorHeadings, Vec3};

use super::own_heading::{
    BALL, corrected_angles, corrected_angles_with_rates, drifted, figures, functional,
    own_headings, settled_s, true_angles,
};
use crate::common;

/// The own-heading tests' walk, 30 s of it (the angles are compared
/// from 10 s into it), with `up` the world's up.
fn short_walk(seed: u64, up: Vec3, noise_deg: f32) -> Session {
    let config = super::own_heading::walk(seed).config;
    Session::generate(&SessionConfig {
        up_glob: up,
        movement_s: 30.0,
        noise_deg,
        ..config
    })
}

/// A walk, z up (VQF's world is z up).
fn walk_z_up(seed: u64) -> Session {
    short_walk(seed, Vec3::Z, 0.3)
}

/// A small seeded generator of normal noise (Box-Muller on xorshift).
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        #[allow(clippy::cast_precision_loss)]
        let u = (self.0 >> 11) as f64 / (1u64 << 53) as f64;
        u.max(1e-12)
    }

    fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (core::f64::consts::TAU * b).cos()
    }

    fn vec(&mut self, sigma: f64) -> DVec3 {
        DVec3::new(self.normal(), self.normal(), self.normal()) * sigma
    }
}

/// Every sensor's raw samples of `s`'s true motion: the gyroscope the
/// rotation from each frame to the next (rad/s, sensor frame) plus a
/// constant bias of 0.5 to 1 deg/s in a direction of its own and noise of
/// 0.3 deg/s; the accelerometer the specific force plus 0.05 m/s^2 of
/// noise; the magnetometer a field of 20 north and 40 down (uT) plus 0.3
/// of noise.
fn raw_samples(s: &Session, seed: u64) -> Vec<Vec<RawSample>> {
    let mut noise = Noise(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let rate = f64::from(s.config.rate_hz);
    let field = DVec3::new(0.0, 20.0, -40.0);
    let true_q = |k: usize, i: usize| {
        (s.truth.glob_from_seg(k)[i] * s.truth.seg_from_sensor[i])
            .normalize()
            .as_dquat()
    };
    (0..N_SEGMENTS)
        .map(|i| {
            let bias = noise.vec(1.0).normalize() * (0.5 + 0.5 * noise.uniform()).to_radians();
            (0..s.n_frames())
                .map(|k| {
                    let q = true_q(k, i);
                    let turn = if k == 0 {
                        DVec3::ZERO
                    } else {
                        let d = true_q(k - 1, i).inverse() * q;
                        let d = if d.w < 0.0 { -d } else { d };
                        let (axis, angle) = d.to_axis_angle();
                        axis * angle * rate
                    };
                    #[allow(clippy::cast_precision_loss)]
                    RawSample {
                        t_s: k as f64 / rate,
                        gyr_rad_s: turn + bias + noise.vec(0.3f64.to_radians()),
                        acc_m_s2: s.specific_force(k)[i].as_dvec3() + noise.vec(0.05),
                        mag: Some(q.inverse() * field + noise.vec(0.3)),
                    }
                })
                .collect()
        })
        .collect()
}

/// `s` with its readings from VQF on `raw` (9D or 6D).
fn fused(s: &Session, raw: &[Vec<RawSample>], nine_d: bool) -> Session {
    let rate = f64::from(s.config.rate_hz);
    let per_sensor: Vec<Vec<Quat>> = raw
        .iter()
        .zip(SEGMENT_NAMES)
        .map(|(samples, name)| {
            let (out, report) = fuse(name, samples, nine_d, Some(rate), &FusionOptions::default())
                .expect("finite samples in time order");
            assert!(!report.resampled && report.gaps_s.is_empty());
            out.iter().map(|f| f.glob_from_sensor.as_quat()).collect()
        })
        .collect();
    let mut d = s.clone();
    for (i, quats) in per_sensor.iter().enumerate() {
        for (k, q) in quats.iter().enumerate() {
            d.readings[k * N_SEGMENTS + i] = *q;
        }
    }
    d
}

/// The angles of `d` (the fused readings) by `calibration`, with the
/// heading through the joints, against `s`'s truth: knee and elbow flexion
/// correlate r >= 0.98, the hips' and shoulders' angles within 3 deg RMS
/// (hip rotation: plus the toes' turning out, which a method that takes the
/// thighs' heading from the body's holds in it). The figures.
fn assert_true_angles(
    seed: u64,
    s: &Session,
    d: &Session,
    calibration: &mimu_calib::Calibration,
) -> super::own_heading::AngleFigures {
    let f = figures(
        &true_angles(s),
        &corrected_angles(d, calibration),
        settled_s(s),
    );
    for (column, r) in &f.correlations {
        assert!(*r >= 0.98, "seed {seed}: {column} r = {r:.3}");
    }
    for (column, rms) in &f.rms[..BALL.len()] {
        let max = if column.contains("hip_internal_rotation") {
            3.0 + f64::from(s.config.toe_out_deg)
        } else {
            3.0
        };
        assert!(*rms <= max, "seed {seed}: {column} {rms:.2} deg RMS");
    }
    f
}

/// 9D: raw samples with biased, noisy gyroscopes through VQF, then the
/// robust method, give every mounting within 3 deg of what the same
/// method finds on the session's own readings (and no more than 3 deg
/// further from the truth than those), over two walks: a bias of up to
/// 1 deg/s turns a heading until the filter has estimated it, and the
/// magnetometer pulls it back with a time constant of 9 s; the joint angles
/// from them are the true ones: knee and elbow flexion correlate
/// r >= 0.98, the hips' and shoulders' angles within 3 deg RMS (hip
/// rotation: plus the toes' turning out, as for recorded readings).
#[test]
fn raw_9d_samples_through_vqf_recover_the_true_mountings_and_angles() {
    for seed in 0..2 {
        let s = walk_z_up(seed);
        let d = fused(&s, &raw_samples(&s, seed), true);
        let calibration = d
            .calibrator(CalibrationOptions::default())
            .expect("valid frames")
            .finish(Method::Robust)
            .expect("calibrates");
        // the same method on the session's own (noisy, unbiased) readings
        let as_recorded = s
            .calibrator(CalibrationOptions::default())
            .expect("valid frames")
            .finish(Method::Robust)
            .expect("calibrates");
        let mut worst = (0.0f64, 0.0f64);
        for (i, (c, r)) in calibration
            .sensors()
            .iter()
            .zip(as_recorded.sensors())
            .enumerate()
        {
            let to_recorded = common::angle_deg(c.seg_from_sensor, r.seg_from_sensor);
            let to_truth = common::angle_deg(c.seg_from_sensor, s.truth.seg_from_sensor[i]);
            let recorded_to_truth =
                common::angle_deg(r.seg_from_sensor, s.truth.seg_from_sensor[i]);
            assert!(
                to_recorded < 3.0 && to_truth < recorded_to_truth + 3.0,
                "seed {seed}, {}: {to_recorded:.2} deg from the recorded readings' mounting, \
                 {to_truth:.2} from the truth (theirs {recorded_to_truth:.2})",
                c.name
            );
            worst = (worst.0.max(to_recorded), worst.1.max(to_truth));
        }
        let f = assert_true_angles(seed, &s, &d, &calibration);
        eprintln!(
            "9D seed {seed}: mountings within {:.2} deg of the recorded readings' ({:.2} of the truth); hips and shoulders RMS max {:.2} deg",
            worst.0,
            worst.1,
            f.rms[..BALL.len()].iter().map(|x| x.1).fold(0.0, f64::max)
        );
    }
}

/// 6D: the same samples without the magnetometer give each sensor a
/// heading of its own that drifts with its bias; the functional method
/// says so, and with the heading through the joints the angles are the
/// true ones (flexion r >= 0.98, hips and shoulders within 3 deg RMS).
#[test]
fn raw_6d_samples_through_vqf_and_the_heading_through_the_joints_give_the_true_angles() {
    for seed in 0..2 {
        let s = walk_z_up(seed);
        let d = fused(&s, &raw_samples(&s, seed), false);
        let calibration = functional(&d, false).expect("calibrates");
        assert_eq!(calibration.sensor_headings(), SensorHeadings::Own);
        let f = assert_true_angles(seed, &s, &d, &calibration);
        eprintln!(
            "6D seed {seed}: headings {:?}; flexion r {:.4?}; hips and shoulders RMS max {:.2} deg",
            calibration.sensor_headings(),
            f.correlations.iter().map(|x| x.1).collect::<Vec<_>>(),
            f.rms[..BALL.len()].iter().map(|x| x.1).fold(0.0, f64::max)
        );
    }
}

/// Part 3: the heading through the joints with the gyroscopes' rates (the
/// walk's true rates with a bias of up to 1 deg/s and 0.3 deg/s of noise)
/// in place of the orientations' second difference, on 6-axis readings
/// (own headings, drifting, 0.3 and 1 deg of noise): the angles stay the
/// true ones, and the worst ball joint's RMS is no more than 0.1 deg above
/// the difference's.
#[test]
fn the_heading_through_the_joints_with_recorded_rates_gives_the_true_angles() {
    for (seed, noise_deg) in [(0, 0.3), (0, 1.0)] {
        let s = short_walk(
            seed,
            super::own_heading::walk(seed).config.up_glob,
            noise_deg,
        );
        let d = drifted(&s, &own_headings(seed));
        let calibration = functional(&d, false).expect("calibrates");
        let raw = raw_samples(&s, seed);
        let gyr: Vec<Vec<Vec3>> = (0..s.n_frames())
            .map(|k| raw.iter().map(|r| r[k].gyr_rad_s.as_vec3()).collect())
            .collect();
        let truth = true_angles(&s);
        let from = settled_s(&s);
        let worst = |f: &super::own_heading::AngleFigures| {
            f.rms[..BALL.len()].iter().map(|x| x.1).fold(0.0, f64::max)
        };
        let without = figures(&truth, &corrected_angles(&d, &calibration), from);
        let with = figures(
            &truth,
            &corrected_angles_with_rates(&d, &calibration, &gyr),
            from,
        );
        for (column, r) in &with.correlations {
            assert!(*r >= 0.98, "seed {seed}: {column} r = {r:.3}");
        }
        assert!(
            worst(&with) <= worst(&without) + 0.1,
            "seed {seed}, noise {noise_deg}: {:.2} deg RMS with the rates, {:.2} without",
            worst(&with),
            worst(&without)
        );
        eprintln!(
            "rates seed {seed}, noise {noise_deg} deg: worst ball joint {:.2} deg RMS with the rates, {:.2} with the second difference",
            worst(&with),
            worst(&without)
        );
    }
}
