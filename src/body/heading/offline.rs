//! The offline corrector: a whole recording, both ways in time.

use alloc::vec;
use alloc::vec::Vec;

use glam::{DVec3, Quat, Vec3};

use super::joint::{WindowEstimate, WindowStats};
use super::track::{Noise, Track, smooth};
use super::{
    CalibratedAt, HeadingError, HeadingInput, HeadingOptions, Plan, Rating, SensorHeading, Windows,
    raw_estimate, refit_centres, window_estimate,
};
use crate::body::skeleton::Rig;
use crate::calib::Calibration;
use crate::math::sqrt_f64;

/// A whole recording's frames with the heading through the joints taken
/// out ([`correct_frames`]), and what was estimated.
#[derive(Debug, Clone, PartialEq)]
pub struct CorrectedFrames {
    /// The frames, `(t_s, glob_from_sensor')` of (H.4), as given in time.
    pub frames: Vec<(f64, Vec<Quat>)>,
    /// Every frame's heading error per sensor, degrees, frame-major.
    pub delta_deg: Vec<f32>,
    /// Every sensor's estimate at the end, with the mounting share taken
    /// out and the rating of the whole recording.
    pub headings: Vec<SensorHeading>,
}

/// The offline corrector: a whole recording, each joint's heading smoothed
/// both ways in time (more accurate than [`HeadingCorrector`](super::HeadingCorrector), which sees
/// only the past), and the joint centres fitted to all of it. `frames` are
/// `(t_s, glob_from_sensor)` of the calibration's sensors, `acc` every
/// frame's specific forces, in sensor order.
///
/// # Errors
///
/// [`HeadingError::NoAccelerometers`] if `acc` is empty;
/// [`HeadingError::WrongLength`] if `acc` has not one entry per frame (then
/// `what` is [`HeadingInput::Accelerations`], counting frames) or a frame not one per
/// sensor; otherwise as [`HeadingCorrector::new`](super::HeadingCorrector::new) and
/// [`HeadingCorrector::correct`](super::HeadingCorrector::correct), naming the frame.
///
/// # Example
///
/// ```
/// use mimu_calib::{CalibrationOptions, Method, sim::{HeadingDrift, Session, SessionConfig, SEGMENT_NAMES}};
/// use mimu_calib::heading::{correct_frames, HeadingOptions};
/// use mimu_calib::skeleton::Skeleton;
///
/// let session = Session::generate(&SessionConfig { movement_s: 30.0, ..SessionConfig::default() });
/// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
/// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
/// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
/// let drift = HeadingDrift { seed: 2, max_rate_deg_s: 0.4, random_walk_deg_sqrt_s: 0.0, max_offset_deg: 0.0 };
/// let drifted = session.drifted(&drift);
/// let frames: Vec<_> = (0..session.n_frames())
///     .map(|k| (k as f64 / 100.0, drifted.readings[k * 10..(k + 1) * 10].to_vec()))
///     .collect();
/// let acc: Vec<_> = (0..session.n_frames()).map(|k| session.specific_force(k)).collect();
/// let corrected = correct_frames(&calibration, &rig, &HeadingOptions::default(), &frames, &acc)?;
/// let k = session.n_frames() / 2;
/// let truth = drifted.delta_deg[k * 10 + 7] - drifted.delta_deg[k * 10];
/// assert!((corrected.delta_deg[k * 10 + 7] - truth).abs() < 1.0);
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn correct_frames(
    calibration: &Calibration,
    rig: &Rig,
    options: &HeadingOptions,
    frames: &[(f64, Vec<Quat>)],
    acc: &[Vec<Vec3>],
) -> Result<CorrectedFrames, HeadingError> {
    correct_frames_with_rates(calibration, rig, options, frames, acc, &[])
}

/// As [`correct_frames`], with every frame's gyroscope rates too (rad/s,
/// each sensor's frame, sensor order; empty for none, as
/// [`correct_frames`] has it): the orientations' second derivative in
/// (H.1) is then the rates' first (one difference, not two; the
/// [module docs](super)).
///
/// # Errors
///
/// As [`correct_frames`]; [`HeadingError::WrongLength`] for rates not one
/// entry per frame ([`HeadingInput::Rates`], counting frames) or a frame's
/// not one per sensor; [`HeadingError::NotFinite`] for one that is not
/// finite.
///
/// # Example
///
/// ```
/// use mimu_calib::{CalibrationOptions, Method, Vec3, sim::{Session, SessionConfig, SEGMENT_NAMES}};
/// use mimu_calib::heading::{HeadingError, HeadingInput, HeadingOptions, correct_frames_with_rates};
/// use mimu_calib::skeleton::Skeleton;
///
/// let session = Session::generate(&SessionConfig::default());
/// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
/// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
/// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
/// let frames: Vec<_> = (0..3).map(|k| (k as f64 / 100.0, session.frame(k).to_vec())).collect();
/// let acc: Vec<_> = (0..3).map(|k| session.specific_force(k)).collect();
/// let gyr = vec![vec![Vec3::ZERO; 10]; 2]; // a frame short
/// let e = correct_frames_with_rates(&calibration, &rig, &HeadingOptions::default(), &frames, &acc, &gyr);
/// assert!(matches!(e, Err(HeadingError::WrongLength { what: HeadingInput::Rates, .. })));
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn correct_frames_with_rates(
    calibration: &Calibration,
    rig: &Rig,
    options: &HeadingOptions,
    frames: &[(f64, Vec<Quat>)],
    acc: &[Vec<Vec3>],
    gyr: &[Vec<Vec3>],
) -> Result<CorrectedFrames, HeadingError> {
    options.check()?;
    if !gyr.is_empty() && gyr.len() != frames.len() {
        return Err(HeadingError::WrongLength {
            what: HeadingInput::Rates,
            expected: frames.len(),
            got: gyr.len(),
        });
    }
    if acc.is_empty() && !frames.is_empty() {
        return Err(HeadingError::NoAccelerometers);
    }
    if acc.len() != frames.len() {
        return Err(HeadingError::WrongLength {
            what: HeadingInput::Accelerations,
            expected: frames.len(),
            got: acc.len(),
        });
    }
    let plan = Plan::new(calibration, rig)?;
    let n_joints = plan.joints.len();
    let n = plan.n_sensors;
    // every window's moments, joint by joint
    let mut windows = Windows::new(&plan, options);
    let mut closed = vec![WindowStats::default(); n_joints];
    let mut all: Vec<Vec<WindowStats>> = vec![Vec::new(); n_joints];
    for (k, ((t, frame), a)) in frames.iter().zip(acc).enumerate() {
        plan.check_frame(k, *t, frame, a)?;
        let rates = gyr.get(k).map(Vec::as_slice);
        if let Some(w) = rates {
            plan.check_rates(k, w)?;
        }
        if windows.push(&plan, *t, frame, a, rates, &mut closed) {
            for (w, c) in all.iter_mut().zip(&closed) {
                w.push(*c);
            }
        }
    }
    if windows.flush(&mut closed) {
        for (w, c) in all.iter_mut().zip(&closed) {
            w.push(*c);
        }
    }
    let correlated = windows.smoother.kernel().correlated_samples();
    let noise = options.noise();
    // per joint: centres, estimates, smoothed tracks, from first guesses
    // of the centres in each sensor's frame
    let fit = |priors: &[(DVec3, DVec3)]| -> (Vec<Vec<Track>>, Vec<f64>) {
        let mut tracks: Vec<Vec<Track>> = Vec::with_capacity(n_joints);
        let mut last_excitation = vec![0.0; n_joints];
        for (j, prior) in priors.iter().enumerate() {
            let centres = refit_centres(all[j].iter(), *prior, *prior, correlated, options, 30);
            let estimates: Vec<WindowEstimate> = all[j]
                .iter()
                .filter_map(|w| window_estimate(w, centres, correlated, options))
                .collect();
            last_excitation[j] = all[j]
                .last()
                .and_then(|w| raw_estimate(w, centres, correlated))
                .map_or(0.0, |e| e.excitation_m_s2);
            tracks.push(smooth(&estimates, &noise));
        }
        (tracks, last_excitation)
    };
    let mut chain = vec![None; n];
    // (H.5): each sensor's heading at the calibration, the body's then, and
    // each mounting's share, from tracks
    let shares_at = |tracks: &[Vec<Track>], chain: &mut Vec<Option<(f64, f64)>>| {
        let tc = match options.calibrated_at {
            CalibratedAt::Time(t) => t,
            _ => frames.first().map_or(0.0, |f| f.0),
        };
        plan.chain(|j| interpolate(&tracks[j], tc, &noise), chain);
        let at_n: Vec<f64> = chain.iter().map(|c| c.map_or(0.0, |(d, _)| d)).collect();
        let body_n = plan.body_heading(|s| at_n[s]);
        let shares: Vec<f64> = (0..n)
            .map(|s| plan.mounting_share(s, at_n[s], body_n))
            .collect();
        (body_n, shares, at_n)
    };
    let ((tracks, last_excitation), (body_n, mounting, at_n)) = match options.calibrated_at {
        CalibratedAt::Elsewhere => (fit(&plan.priors()), (0.0, vec![0.0; n], vec![0.0; n])),
        CalibratedAt::Start | CalibratedAt::Time(_) => {
            // the mountings hold shares of the headings not known yet, and
            // so do the first guesses: first from their vertical parts
            // (which no heading changes), then from the whole guesses
            // carried into each sensor's own frame by the shares found
            let (first, _) = fit(&plan.vertical_priors());
            let (_, shares, _) = shares_at(&first, &mut chain);
            let fitted = fit(&plan.priors_turned(&shares));
            let found = shares_at(&fitted.0, &mut chain);
            (fitted, found)
        }
    };
    let at = |j: usize, t: f64| -> Option<(f64, f64)> { interpolate(&tracks[j], t, &noise) };
    let mut out = Vec::with_capacity(frames.len());
    let mut delta_deg = Vec::with_capacity(frames.len() * n);
    for (t, frame) in frames {
        plan.chain(|j| at(j, *t), &mut chain);
        let corrected = frame
            .iter()
            .enumerate()
            .map(|(s, q)| match chain[s] {
                Some((d, _)) => plan.corrected(s, *q, d - body_n, mounting[s]),
                None => *q,
            })
            .collect();
        #[allow(clippy::cast_possible_truncation)]
        delta_deg.extend(
            chain
                .iter()
                .map(|c| c.map_or(0.0, |(d, _)| d.to_degrees() as f32)),
        );
        out.push((*t, corrected));
    }
    let t_end = frames.last().map_or(0.0, |f| f.0);
    plan.chain(|j| at(j, t_end), &mut chain);
    let headings = (0..n)
        .map(|s| {
            if s == plan.reference {
                return SensorHeading {
                    uncertainty_deg: 0.0,
                    rating: Rating::Reference,
                    ..SensorHeading::LEFT_ALONE
                };
            }
            let Some((j, _, _)) = plan.via[s] else {
                return SensorHeading {
                    rating: Rating::NoJoint,
                    ..SensorHeading::LEFT_ALONE
                };
            };
            match chain[s] {
                #[allow(clippy::cast_possible_truncation)]
                Some((d, v)) => SensorHeading {
                    delta_deg: d.to_degrees() as f32,
                    uncertainty_deg: sqrt_f64(v.max(0.0)).to_degrees() as f32,
                    mounting_deg: mounting[s].to_degrees() as f32,
                    calibration_deg: at_n[s].to_degrees() as f32,
                    excitation_m_s2: last_excitation[j] as f32,
                    rating: if tracks[j].iter().any(|x| t_end - x.t_s <= 5.0) {
                        Rating::Tracking
                    } else {
                        Rating::Holding
                    },
                },
                None => SensorHeading::LEFT_ALONE,
            }
        })
        .collect();
    Ok(CorrectedFrames {
        frames: out,
        delta_deg,
        headings,
    })
}

/// A smoothed track's heading and variance at `t`: linear between its
/// states, carried at the rate beyond them; `None` for an empty track.
pub(super) fn interpolate(track: &[Track], t: f64, noise: &Noise) -> Option<(f64, f64)> {
    let (first, last) = (track.first()?, track.last()?);
    if t <= first.t_s {
        return Some((first.at(t), first.var_at(t, noise)));
    }
    if t >= last.t_s {
        return Some((last.at(t), last.var_at(t, noise)));
    }
    let k = track.partition_point(|x| x.t_s <= t);
    let (a, b) = (&track[k - 1], &track[k]);
    let f = (t - a.t_s) / (b.t_s - a.t_s);
    Some((
        a.d + f * (b.d - a.d),
        a.p[0][0] + f * (b.p[0][0] - a.p[0][0]),
    ))
}
