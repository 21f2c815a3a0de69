//! The live corrector: one frame at a time, the past only.

use alloc::vec;
use alloc::vec::Vec;

use glam::{DVec3, Quat, Vec3};

use super::joint::{WindowEstimate, WindowStats};
use super::offline::interpolate;
use super::track::{Noise, Smoothing, Track};
use super::{
    CalibratedAt, HeadingError, HeadingInput, HeadingOptions, Plan, Rating, SETTLE_WINDOWS,
    SensorHeading, Windows, informative, raw_estimate, refit_centres, settling_floor_deg,
    window_estimate,
};
use crate::body::skeleton::Rig;
use crate::calib::Calibration;
use crate::math::sqrt_f64;

/// The live corrector: sans-IO, one frame at a time, no allocation per
/// frame.
///
/// # Example
///
/// ```
/// use mimu_calib::{CalibrationOptions, Method, Quat, sim::{HeadingDrift, Session, SessionConfig, SEGMENT_NAMES}};
/// use mimu_calib::heading::{HeadingCorrector, HeadingOptions};
/// use mimu_calib::skeleton::Skeleton;
///
/// let session = Session::generate(&SessionConfig { movement_s: 30.0, ..SessionConfig::default() });
/// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
/// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
/// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
/// let drift = HeadingDrift { seed: 2, max_rate_deg_s: 0.4, random_walk_deg_sqrt_s: 0.0, max_offset_deg: 0.0 };
/// let drifted = session.drifted(&drift);
/// let mut corrector = HeadingCorrector::new(&calibration, &rig, HeadingOptions::default())?;
/// let mut out = vec![Quat::IDENTITY; session.n_sensors];
/// for k in 0..session.n_frames() {
///     let frame = &drifted.readings[k * 10..(k + 1) * 10];
///     corrector.correct(k as f64 / 100.0, frame, &session.specific_force(k), &mut out)?;
/// }
/// let shank = &corrector.headings()[7];
/// let truth = drifted.delta_deg[(session.n_frames() - 1) * 10 + 7] - drifted.delta_deg[(session.n_frames() - 1) * 10];
/// assert!((shank.delta_deg - truth).abs() < 1.0, "{} against {truth}", shank.delta_deg);
/// # Ok::<(), mimu_calib::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct HeadingCorrector {
    plan: Plan,
    options: HeadingOptions,
    noise: Noise,
    windows: Windows,
    closed: Vec<WindowStats>,
    /// Per joint, the last `centre_windows` windows, a ring.
    history: Vec<WindowStats>,
    history_len: usize,
    history_head: usize,
    centres: Vec<(DVec3, DVec3)>,
    tracks: Vec<Track>,
    /// Per joint: the last window's excitation, and the last informative
    /// window's middle.
    excitation: Vec<f64>,
    informed_s: Vec<Option<f64>>,
    chain: Vec<Option<(f64, f64)>>,
    /// Per joint: how many windows have informed it.
    informed: Vec<u32>,
    /// Per joint: its relative heading at the calibration, once settled.
    mount: Vec<Option<f64>>,
    /// Scratch for settling `mount`: the past windows' estimates and
    /// their smoothing, allocated once.
    scratch: Vec<WindowEstimate>,
    smoothing: Smoothing,
    headings: Vec<SensorHeading>,
    first_s: Option<f64>,
}

impl HeadingCorrector {
    /// A corrector for `calibration`'s sensors on `rig` (the skeleton bound
    /// to it: which sensor is on which segment). Allocates;
    /// [`correct`](HeadingCorrector::correct) does not.
    ///
    /// # Errors
    ///
    /// [`HeadingError::BadOption`] for an option out of range;
    /// [`HeadingError::RigMismatch`] if the rig names a sensor the
    /// calibration lacks.
    ///
    /// # Example
    ///
    /// See [`HeadingCorrector`].
    pub fn new(
        calibration: &Calibration,
        rig: &Rig,
        options: HeadingOptions,
    ) -> Result<Self, HeadingError> {
        options.check()?;
        let plan = Plan::new(calibration, rig)?;
        let n_joints = plan.joints.len();
        let headings = (0..plan.n_sensors)
            .map(|s| SensorHeading {
                rating: if s == plan.reference {
                    Rating::Reference
                } else if plan.via[s].is_none() {
                    Rating::NoJoint
                } else {
                    Rating::Unknown
                },
                uncertainty_deg: if s == plan.reference {
                    0.0
                } else {
                    f32::INFINITY
                },
                ..SensorHeading::LEFT_ALONE
            })
            .collect();
        Ok(Self {
            windows: Windows::new(&plan, &options),
            closed: vec![WindowStats::default(); n_joints],
            history: vec![WindowStats::default(); n_joints * options.centre_windows],
            history_len: 0,
            history_head: 0,
            centres: plan.trusted_priors(),
            tracks: vec![Track::UNKNOWN; n_joints],
            excitation: vec![0.0; n_joints],
            informed_s: vec![None; n_joints],
            informed: vec![0; n_joints],
            chain: vec![None; plan.n_sensors],
            mount: vec![None; n_joints],
            scratch: Vec::with_capacity(options.centre_windows),
            smoothing: Smoothing::with_capacity(options.centre_windows),
            headings,
            first_s: None,
            noise: options.noise(),
            options,
            plan,
        })
    }

    /// One frame: `frame` (every sensor's `glob_from_sensor`, the frame
    /// [`Calibration::apply`] takes) and `acc` (every sensor's specific
    /// force in its own frame, any unit of acceleration but the same for
    /// all: m/s² for the options' thresholds) at time `t_s`; writes the
    /// frame with every sensor's heading error taken out, (H.4), to `out`.
    /// Times must increase; a step back or a gap restarts the smoothing
    /// (the estimates hold).
    ///
    /// # Errors
    ///
    /// [`HeadingError::WrongLength`] unless `frame`, `acc` and `out` have
    /// one entry per sensor; [`HeadingError::BadSample`] for a reading that
    /// is not a unit quaternion; [`HeadingError::NotFinite`] for a time or
    /// acceleration that is not finite. On error nothing changes.
    ///
    /// # Example
    ///
    /// See [`HeadingCorrector`].
    pub fn correct(
        &mut self,
        t_s: f64,
        frame: &[Quat],
        acc: &[Vec3],
        out: &mut [Quat],
    ) -> Result<(), HeadingError> {
        self.correct_frame(t_s, frame, acc, None, out)
    }

    /// As [`HeadingCorrector::correct`], with every sensor's gyroscope
    /// rate too (rad/s, in its frame, sensor order): the orientations'
    /// second derivative in (H.1) is then the rates' first, one
    /// difference rather than two (module docs).
    ///
    /// # Errors
    ///
    /// As [`HeadingCorrector::correct`]; [`HeadingError::WrongLength`] or
    /// [`HeadingError::NotFinite`] for rates not one finite vector per
    /// sensor ([`HeadingInput::Rates`]).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, Quat, Vec3, sim::{Session, SessionConfig, SEGMENT_NAMES}};
    /// use mimu_calib::heading::{HeadingCorrector, HeadingError, HeadingInput, HeadingOptions};
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    /// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
    /// let mut corrector = HeadingCorrector::new(&calibration, &rig, HeadingOptions::default())?;
    /// let mut out = vec![Quat::IDENTITY; 10];
    /// let (frame, acc) = (session.frame(0), session.specific_force(0));
    /// corrector.correct_with_rates(0.0, frame, &acc, &[Vec3::ZERO; 10], &mut out)?;
    /// let e = corrector.correct_with_rates(0.01, frame, &acc, &[Vec3::ZERO; 9], &mut out).unwrap_err();
    /// assert!(matches!(e, HeadingError::WrongLength { what: HeadingInput::Rates, .. }));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn correct_with_rates(
        &mut self,
        t_s: f64,
        frame: &[Quat],
        acc: &[Vec3],
        gyr_rad_s: &[Vec3],
        out: &mut [Quat],
    ) -> Result<(), HeadingError> {
        self.plan.check_rates(0, gyr_rad_s)?;
        self.correct_frame(t_s, frame, acc, Some(gyr_rad_s), out)
    }

    /// [`HeadingCorrector::correct`], with the rates where there are some.
    fn correct_frame(
        &mut self,
        t_s: f64,
        frame: &[Quat],
        acc: &[Vec3],
        gyr: Option<&[Vec3]>,
        out: &mut [Quat],
    ) -> Result<(), HeadingError> {
        self.plan.check_frame(0, t_s, frame, acc)?;
        self.check_output(out)?;
        self.first_s.get_or_insert(t_s);
        if self
            .windows
            .push(&self.plan, t_s, frame, acc, gyr, &mut self.closed)
        {
            self.close_window();
        }
        self.write(t_s, frame, out);
        Ok(())
    }

    /// A frame without accelerations (a sensor that did not send one):
    /// written to `out` with the heading errors estimated so far taken out,
    /// (H.4), carried to `t_s` at their drift rates; nothing is learnt
    /// from it. The next frame with accelerations restarts the smoothing
    /// if this one left a gap in them.
    ///
    /// # Errors
    ///
    /// [`HeadingError::WrongLength`] unless `frame` and `out` have one
    /// entry per sensor; [`HeadingError::BadSample`] for a reading that is
    /// not a unit quaternion; [`HeadingError::NotFinite`] for a time that
    /// is not finite. On error nothing changes.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, Quat, sim::{Session, SessionConfig, SEGMENT_NAMES}};
    /// use mimu_calib::heading::{HeadingCorrector, HeadingOptions, Rating};
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let session = Session::generate(&SessionConfig { movement_s: 1.0, ..SessionConfig::default() });
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    /// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
    /// let mut corrector = HeadingCorrector::new(&calibration, &rig, HeadingOptions::default())?;
    /// let mut out = vec![Quat::IDENTITY; session.n_sensors];
    /// // nothing estimated yet: the frame passes unchanged
    /// corrector.correct_held(0.0, session.frame(0), &mut out)?;
    /// assert_eq!(out, session.frame(0));
    /// assert_eq!(corrector.headings()[7].rating, Rating::Unknown);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn correct_held(
        &mut self,
        t_s: f64,
        frame: &[Quat],
        out: &mut [Quat],
    ) -> Result<(), HeadingError> {
        self.plan.check_readings(0, t_s, frame)?;
        self.check_output(out)?;
        self.first_s.get_or_insert(t_s);
        self.write(t_s, frame, out);
        Ok(())
    }

    fn check_output(&self, out: &[Quat]) -> Result<(), HeadingError> {
        if out.len() == self.plan.n_sensors {
            Ok(())
        } else {
            Err(HeadingError::WrongLength {
                what: HeadingInput::Output,
                expected: self.plan.n_sensors,
                got: out.len(),
            })
        }
    }

    /// `frame` with the estimates at `t_s` taken out, into `out`; every
    /// sensor's estimate and rating brought to `t_s`.
    fn write(&mut self, t_s: f64, frame: &[Quat], out: &mut [Quat]) {
        let (tracks, noise) = (&self.tracks, &self.noise);
        self.plan.chain(
            |j| {
                let x = &tracks[j];
                (x.updates > 0).then(|| (x.at(t_s), x.var_at(t_s, noise)))
            },
            &mut self.chain,
        );
        let calibrated_s = self.calibrated_s();
        // each sensor's heading at the calibration: once the joints on the
        // way have settled it; until then the present one
        let at_n = |s: usize, now: f64| self.mount_of(s).unwrap_or(now);
        // (H.5): the body's world then
        let body_n = match calibrated_s {
            None => 0.0,
            Some(_) => self
                .plan
                .body_heading(|k| self.chain[k].map_or(0.0, |(d, _)| at_n(k, d))),
        };
        for s in 0..self.plan.n_sensors {
            let Some((delta, var)) = self.chain[s] else {
                out[s] = frame[s];
                continue;
            };
            let (then, mounting) = match calibrated_s {
                None => (0.0, 0.0),
                Some(_) => {
                    let then = self.mount_of(s).unwrap_or(delta);
                    (then, self.plan.mounting_share(s, then, body_n))
                }
            };
            out[s] = self.plan.corrected(s, frame[s], delta - body_n, mounting);
            let (informed, settled) = self.settled(s);
            let h = &mut self.headings[s];
            #[allow(clippy::cast_possible_truncation)]
            {
                h.delta_deg = delta.to_degrees() as f32;
                h.uncertainty_deg = sqrt_f64(var.max(0.0)).to_degrees() as f32;
                h.mounting_deg = mounting.to_degrees() as f32;
                h.calibration_deg = then.to_degrees() as f32;
            }
            if let Some((j, _, _)) = self.plan.via[s] {
                #[allow(clippy::cast_possible_truncation)]
                {
                    h.excitation_m_s2 = self.excitation[j] as f32;
                }
                h.rating = match self.informed_s[j] {
                    Some(ti) if t_s - ti <= 5.0 => Rating::Tracking,
                    Some(_) => Rating::Holding,
                    None => Rating::Unknown,
                };
                // after a calibration: the model's own error, which no
                // variance shows, added (in quadrature) as the windows so
                // far allow; settling until every joint on the way has
                // settled its share
                if calibrated_s.is_some() && h.rating != Rating::Unknown {
                    let model = settling_floor_deg(informed.min(SETTLE_WINDOWS));
                    h.uncertainty_deg =
                        crate::math::sqrt(h.uncertainty_deg * h.uncertainty_deg + model * model);
                    if !settled {
                        h.rating = Rating::Settling;
                    }
                }
            }
        }
    }

    /// Every sensor's estimate after the last frame, in sensor order.
    ///
    /// # Example
    ///
    /// See [`HeadingCorrector`].
    #[must_use]
    pub fn headings(&self) -> &[SensorHeading] {
        &self.headings
    }

    /// When the calibration's readings were (`None`: other readings).
    fn calibrated_s(&self) -> Option<f64> {
        match self.options.calibrated_at {
            CalibratedAt::Start => self.first_s,
            CalibratedAt::Time(t) => Some(t),
            CalibratedAt::Elsewhere => None,
        }
    }

    /// The joints between sensor `s` and the reference: the fewest
    /// informative windows among them, and whether one has not yet
    /// settled its share.
    fn settled(&self, mut s: usize) -> (u32, bool) {
        let (mut fewest, mut settled) = (u32::MAX, true);
        while let Some((j, _, from)) = self.plan.via[s] {
            fewest = fewest.min(self.informed[j]);
            settled &= self.mount[j].is_some();
            s = from;
        }
        (fewest, settled)
    }

    /// Sensor `s`'s heading at the calibration, once every joint between
    /// it and the reference has settled its share.
    fn mount_of(&self, mut s: usize) -> Option<f64> {
        let mut sum = 0.0;
        while let Some((j, sign, from)) = self.plan.via[s] {
            sum += sign * self.mount[j]?;
            s = from;
        }
        Some(sum)
    }

    /// Joint `j`'s relative heading at `calibrated_s`: its past windows
    /// estimated again at the centres fitted since, smoothed both ways,
    /// and carried back to the calibration.
    fn settle(&mut self, j: usize, calibrated_s: f64, correlated: f64) {
        let cap = self.options.centre_windows;
        let len = self.history_len;
        let oldest = if len < cap { 0 } else { self.history_head };
        self.scratch.clear();
        for i in 0..len {
            let w = &self.history[j * cap + (oldest + i) % cap];
            if let Some(e) = window_estimate(w, self.centres[j], correlated, &self.options) {
                self.scratch.push(e);
            }
        }
        self.smoothing.smooth(&self.scratch, &self.noise);
        self.mount[j] = interpolate(&self.smoothing.out, calibrated_s, &self.noise).map(|x| x.0);
    }

    fn close_window(&mut self) {
        let cap = self.options.centre_windows;
        let n_joints = self.plan.joints.len();
        let slot = self.history_head;
        for j in 0..n_joints {
            self.history[j * cap + slot] = self.closed[j];
        }
        self.history_head = (slot + 1) % cap;
        self.history_len = (self.history_len + 1).min(cap);
        let correlated = self.windows.smoother.kernel().correlated_samples();
        for j in 0..n_joints {
            let ring = &self.history[j * cap..j * cap + self.history_len];
            self.centres[j] = refit_centres(
                ring.iter(),
                self.centres[j],
                self.plan.joints[j].prior,
                correlated,
                &self.options,
                2,
            );
            let raw = raw_estimate(&self.closed[j], self.centres[j], correlated);
            self.excitation[j] = raw.map_or(0.0, |e| e.excitation_m_s2);
            if let Some(e) = raw.and_then(|e| informative(e, &self.options)) {
                self.tracks[j].update(&e, &self.noise);
                self.informed_s[j] = Some(e.t_s);
                self.informed[j] += 1;
            }
            if let Some(tc) = self.calibrated_s()
                && self.mount[j].is_none()
                && self.informed[j] >= SETTLE_WINDOWS
            {
                self.settle(j, tc, correlated);
            }
        }
    }
}
