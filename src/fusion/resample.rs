//! A sensor's raw samples at any times through the filter's fixed rate,
//! and its orientation back at each sample's time ([`fuse`]).

use alloc::string::String;
use alloc::vec::Vec;

use glam::{DQuat, DVec3};

use super::{Fusion, FusionError, FusionOptions, check_sample};
use crate::math::resample::{DEFAULT_MAX_GAP_S, mean_rate_hz};

/// One raw sample of one sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RawSample {
    /// Its time, seconds.
    pub t_s: f64,
    /// The gyroscope's angular rate, rad/s, in the sensor frame.
    pub gyr_rad_s: DVec3,
    /// The accelerometer's specific force, m/s^2 (+9.81 upward at rest).
    pub acc_m_s2: DVec3,
    /// The magnetometer's field, any unit; `None` where it has no sample
    /// at this time (a magnetometer slower than the rest).
    pub mag: Option<DVec3>,
}

/// The orientation at one input sample's time, and VQF's flags there.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Fused {
    /// `glob_from_sensor`: 9D in east-north-up, or 6D in the sensor's own
    /// heading (see the [module docs](super)).
    pub glob_from_sensor: DQuat,
    /// At rest.
    pub rest: bool,
    /// The magnetic field disturbed (the heading following the gyroscope).
    pub magnetic_disturbance: bool,
}

/// What [`fuse`] did besides fusing, to be said.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FuseReport {
    /// The filter's rate, Hz (as asked, or from the samples' mean
    /// interval, pauses left out).
    pub rate_hz: f64,
    /// Whether the samples were off the rate's grid (gaps or jitter) and
    /// were resampled onto it.
    pub resampled: bool,
    /// The gaps longer than
    /// [`DEFAULT_MAX_GAP_S`](crate::resample::DEFAULT_MAX_GAP_S) (start,
    /// end, seconds), which the filter skipped: the orientation holds
    /// across them.
    pub gaps_s: Vec<(f64, f64)>,
    /// The filter's steps.
    pub steps: usize,
}

/// Every sample checked, in order: finite, and no time before the last.
fn check(sensor: &str, samples: &[RawSample]) -> Result<(), FusionError> {
    let mut last: Option<f64> = None;
    for s in samples {
        check_sample(sensor, s.t_s, last, [s.gyr_rad_s, s.acc_m_s2], s.mag)?;
        last = Some(s.t_s);
    }
    Ok(())
}

/// A series' value at `t`, linear between the neighbours around it
/// (`at` the first index whose time is not before `t`), or `None` in a
/// gap or outside the series.
fn linear(times: &[f64], values: &[DVec3], at: usize, t: f64, max_gap_s: f64) -> Option<DVec3> {
    let t1 = *times.get(at)?;
    if t1 <= t {
        return Some(values[at]);
    }
    let t0 = times.get(at.checked_sub(1)?)?;
    if t1 - t0 > max_gap_s {
        return None;
    }
    let p = (t - t0) / (t1 - t0);
    Some(values[at - 1].lerp(values[at], p))
}

/// A sensor's raw samples through VQF: 9D where `nine_d` (the samples
/// with a magnetometer value), else 6D; at `rate_hz`, or the samples'
/// own (their mean interval, pauses left out). Samples on that rate's grid go to the
/// filter as they are; others are resampled onto it (linear between
/// neighbours, nothing across a gap over
/// [`DEFAULT_MAX_GAP_S`](crate::resample::DEFAULT_MAX_GAP_S)) and the
/// orientation is slerped back to each sample's time. One result per
/// input sample.
///
/// # Errors
///
/// As [`Fusion::update`](super::Fusion::update): a value or time not finite, a time that goes back, each
/// naming the sensor and the time; [`FusionError::NoSamples`];
/// [`FusionError::BadRate`] for a rate that is not finite and positive
/// (or none found: every sample at one time).
///
/// # Example
///
/// ```
/// use mimu_calib::glam::{DQuat, DVec3};
/// use mimu_calib::fusion::{FusionOptions, RawSample, fuse};
///
/// // two minutes at rest, with jitter in the times: resampled, and said
/// let samples: Vec<RawSample> = (0..12_000)
///     .map(|k| RawSample {
///         t_s: k as f64 * 0.01 + if k % 7 == 0 { 0.002 } else { 0.0 },
///         gyr_rad_s: DVec3::ZERO,
///         acc_m_s2: DVec3::new(0.0, 0.0, 9.81),
///         mag: Some(DVec3::new(0.0, 20.0, -40.0)),
///     })
///     .collect();
/// let (fused, report) = fuse("pelvis", &samples, true, None, &FusionOptions::default())?;
/// assert_eq!(fused.len(), samples.len());
/// assert!(report.resampled && (report.rate_hz - 100.0).abs() < 0.01);
/// let last = fused.last().unwrap();
/// assert!(last.rest);
/// assert!(last.glob_from_sensor.angle_between(DQuat::IDENTITY) < 1e-3);
/// # Ok::<(), mimu_calib::fusion::FusionError>(())
/// ```
pub fn fuse(
    sensor: &str,
    samples: &[RawSample],
    nine_d: bool,
    rate_hz: Option<f64>,
    options: &FusionOptions,
) -> Result<(Vec<Fused>, FuseReport), FusionError> {
    check(sensor, samples)?;
    let (Some(first), Some(last)) = (samples.first(), samples.last()) else {
        return Err(FusionError::NoSamples {
            sensor: String::from(sensor),
        });
    };
    let times: Vec<f64> = samples.iter().map(|s| s.t_s).collect();
    let rate_hz = rate_hz.unwrap_or_else(|| mean_rate_hz(&times).unwrap_or(f64::NAN));
    let mut filter = Fusion::new(sensor, rate_hz, options)?;
    let quat = |f: &Fusion| if nine_d { f.quat_9d() } else { f.quat_6d() };
    let dt = 1.0 / rate_hz;
    let t0 = first.t_s;
    // on the grid: to the filter as they are
    let on_grid = samples.iter().enumerate().all(|(k, s)| {
        #[allow(clippy::cast_precision_loss)]
        let due = t0 + k as f64 * dt;
        (s.t_s - due).abs() <= 1e-6 * dt
    });
    let mut report = FuseReport {
        rate_hz,
        resampled: !on_grid,
        gaps_s: Vec::new(),
        steps: 0,
    };
    let mut out = Vec::with_capacity(samples.len());
    if on_grid {
        for s in samples {
            // checked above
            filter.step(s.t_s, s.gyr_rad_s, s.acc_m_s2, s.mag.filter(|_| nine_d));
            out.push(Fused {
                glob_from_sensor: quat(&filter),
                rest: filter.rest(),
                magnetic_disturbance: filter.magnetic_disturbance(),
            });
        }
        report.steps = samples.len();
        return Ok((out, report));
    }
    let gyr: Vec<DVec3> = samples.iter().map(|s| s.gyr_rad_s).collect();
    let acc: Vec<DVec3> = samples.iter().map(|s| s.acc_m_s2).collect();
    let (mag_t, mag): (Vec<f64>, Vec<DVec3>) =
        samples.iter().filter_map(|s| Some((s.t_s, s.mag?))).unzip();
    for w in times.windows(2) {
        if w[1] - w[0] > DEFAULT_MAX_GAP_S {
            report.gaps_s.push((w[0], w[1]));
        }
    }
    // the grid's steps: (time, orientation, rest, disturbance)
    let mut grid: Vec<(f64, DQuat, bool, bool)> = Vec::new();
    let (mut at, mut mag_at) = (0usize, 0usize);
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let n_steps = ((last.t_s - t0) / dt) as usize + 1; // not negative: truncation is the floor
    for k in 0..n_steps {
        #[allow(clippy::cast_precision_loss)]
        let t = t0 + k as f64 * dt;
        while at < times.len() && times[at] < t {
            at += 1;
        }
        while mag_at < mag_t.len() && mag_t[mag_at] < t {
            mag_at += 1;
        }
        let (Some(g), Some(a)) = (
            linear(&times, &gyr, at, t, DEFAULT_MAX_GAP_S),
            linear(&times, &acc, at, t, DEFAULT_MAX_GAP_S),
        ) else {
            continue; // in a gap: skipped
        };
        let m = if nine_d {
            linear(&mag_t, &mag, mag_at, t, DEFAULT_MAX_GAP_S)
        } else {
            None
        };
        // interpolated between checked samples
        filter.step(t, g, a, m);
        grid.push((
            t,
            quat(&filter),
            filter.rest(),
            filter.magnetic_disturbance(),
        ));
    }
    report.steps = grid.len();
    // back to each sample's time: slerp between the steps around it
    let mut g = 0usize;
    for s in samples {
        while g + 1 < grid.len() && grid[g + 1].0 <= s.t_s {
            g += 1;
        }
        let Some(&(ta, qa, rest, dist)) = grid.get(g) else {
            break;
        };
        let q = match grid.get(g + 1) {
            Some(&(tb, qb, _, _)) if tb > ta && s.t_s > ta && tb - ta <= DEFAULT_MAX_GAP_S => {
                qa.slerp(qb, (s.t_s - ta) / (tb - ta))
            }
            _ => qa,
        };
        out.push(Fused {
            glob_from_sensor: q,
            rest,
            magnetic_disturbance: dist,
        });
    }
    Ok((out, report))
}
