//! A recording with the heading through the joints taken out
//! ([`Recording::heading_corrected`]).

use std::format;
use std::vec;
use std::vec::Vec;

use glam::Vec3;

use crate::body::heading::{
    HeadingError, HeadingOptions, SensorHeading, correct_frames_with_rates,
};
use crate::calib::Calibration;
use crate::error::Error;
use crate::formats::recording::Recording;
use crate::math::STANDARD_GRAVITY_M_S2;

/// What [`Recording::heading_corrected`] found, per sensor in the
/// calibration's order.
#[derive(Debug, Clone, PartialEq)]
pub struct HeadingSummary {
    /// Every sensor's estimate at the end.
    pub headings: Vec<SensorHeading>,
    /// How far each sensor's heading moved, at most, from its value at the
    /// calibration (the mounting's share), degrees: what the calibration
    /// alone would have got wrong.
    pub max_drift_deg: Vec<f32>,
}
use crate::body::skeleton::Rig;

impl Recording {
    /// The recording with every sensor's heading error taken out by the
    /// joints, offline (both ways in time,
    /// [`heading::correct_frames`](crate::heading::correct_frames)): its
    /// sensors in `calibration`'s order ([`Recording::matched_to`]), every
    /// frame corrected, the accelerations and phases kept, and a note
    /// saying what was done. Returns it with every sensor's estimate at
    /// the end and how far its heading moved.
    ///
    /// Accelerations may be in any unit: a recording whose specific force
    /// is about 1 on average (in g) is scaled to m/s² for the options'
    /// thresholds. Where the recording has its gyroscopes' rates
    /// ([`Recording::gyr`]), they give the orientations' derivatives
    /// ([`heading::correct_frames_with_rates`](crate::heading::correct_frames_with_rates)).
    ///
    /// # Errors
    ///
    /// [`FileError::SensorsMismatch`](crate::formats::FileError::SensorsMismatch)
    /// unless the recording has exactly the calibration's sensors;
    /// [`HeadingError::NoAccelerometers`] if it has no accelerations;
    /// otherwise as `correct_frames`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{HeadingDrift, Session, SessionConfig, SEGMENT_NAMES}};
    /// use mimu_calib::{formats::recording::Recording, heading::HeadingOptions, skeleton::Skeleton};
    ///
    /// let session = Session::generate(&SessionConfig { movement_s: 30.0, ..SessionConfig::default() });
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    /// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
    /// let drift = HeadingDrift { seed: 3, max_rate_deg_s: 0.4, random_walk_deg_sqrt_s: 0.0, max_offset_deg: 0.0 };
    /// let drifted = session.drifted(&drift);
    /// let recording = Recording {
    ///     sensors: SEGMENT_NAMES.iter().map(|n| n.to_string()).collect(),
    ///     frames: (0..session.n_frames()).map(|k| (k as f64 / 100.0, drifted.readings[k * 10..(k + 1) * 10].to_vec())).collect(),
    ///     acc: (0..session.n_frames()).map(|k| session.specific_force(k)).collect(),
    ///     ..Recording::default()
    /// };
    /// let (corrected, summary) = recording.heading_corrected(&calibration, &rig, &HeadingOptions::default())?;
    /// assert_eq!(corrected.frames.len(), recording.frames.len());
    /// let k = session.n_frames() - 1;
    /// let truth = drifted.delta_deg[k * 10 + 9] - drifted.delta_deg[k * 10];
    /// assert!((summary.headings[9].delta_deg - truth).abs() < 1.0);
    /// assert!(summary.max_drift_deg[9] >= truth.abs() - 1.0);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn heading_corrected(
        &self,
        calibration: &Calibration,
        rig: &Rig,
        options: &HeadingOptions,
    ) -> Result<(Recording, HeadingSummary), Error> {
        let mut matched = self.matched_to(calibration)?;
        if matched.acc.is_empty() {
            return Err(HeadingError::NoAccelerometers.into());
        }
        let scale = acc_scale_to_m_s2(&matched.acc);
        let scaled: Vec<Vec<Vec3>>;
        let acc: &[Vec<Vec3>] = if (scale - 1.0).abs() > f32::EPSILON {
            scaled = matched
                .acc
                .iter()
                .map(|f| f.iter().map(|a| *a * scale).collect())
                .collect();
            &scaled
        } else {
            &matched.acc
        };
        // the recorded gyroscopes' rates where there are some
        let corrected = correct_frames_with_rates(
            calibration,
            rig,
            options,
            &matched.frames,
            acc,
            &matched.gyr,
        )?;
        let n = corrected.headings.len();
        let mut max_drift_deg = vec![0.0_f32; n];
        for frame in corrected.delta_deg.chunks_exact(n.max(1)) {
            for ((m, d), h) in max_drift_deg.iter_mut().zip(frame).zip(&corrected.headings) {
                *m = m.max((d - h.calibration_deg).abs());
            }
        }
        let worst = max_drift_deg.iter().copied().fold(0.0_f32, f32::max);
        matched.frames = corrected.frames;
        matched.notes.push(format!(
            "heading through the joints{}: every sensor's heading taken out, relative to the reference (it moved up to {worst:.1} deg from the calibration's)",
            if matched.gyr.is_empty() { "" } else { " (with the recorded gyroscopes' rates)" }
        ));
        Ok((
            matched,
            HeadingSummary {
                headings: corrected.headings,
                max_drift_deg,
            },
        ))
    }
}

/// The factor that brings accelerations to m/s²: 1 if their mean length is
/// more than 3 (m/s² already), else standard gravity (in g).
fn acc_scale_to_m_s2(acc: &[Vec<Vec3>]) -> f32 {
    let (mut sum, mut n) = (0.0_f64, 0.0_f64);
    for frame in acc.iter().step_by(acc.len() / 1000 + 1) {
        for a in frame {
            sum += f64::from(a.length());
            n += 1.0;
        }
    }
    if n > 0.0 && sum / n < 3.0 {
        STANDARD_GRAVITY_M_S2
    } else {
        1.0
    }
}
