//! Recordings as CSV files (feature `csv`), in the layout of the project's
//! test data: `t_s,sensor,w,x,y,z`, one row per sample (`glob_from_sensor`,
//! Hamilton, scalar first), rows in time order; and the phases of a
//! calibration session beside them, `t_start_s,t_end_s,phase`, so that a
//! session can be calibrated again offline.
//!
//! Raw samples come in groups of columns after the orientation's, any of
//! them, in this order: `ax,ay,az` (the accelerometer's specific force in
//! the sensor's frame, m/s^2; the calibration checks the world's up
//! against it, [`Calibrator::push_with_acc`](crate::Calibrator::push_with_acc)),
//! `gx,gy,gz` (the gyroscope, rad/s), `mx,my,mz` (the magnetometer, any
//! unit): `t_s,sensor,w,x,y,z,ax,ay,az,gx,gy,gz,mx,my,mz`. A file may have
//! raw groups without `w,x,y,z`; its orientations then come from VQF
//! ([`OrientationSource`], through [`formats::open`](crate::formats::open::open)).
//!
//! Two layouts are read:
//! - **shared timestamps**: every sensor has a row at each frame's `t_s`
//!   ([`Recording::read_samples`], [`Recording::read_samples_with`], with
//!   [`Incomplete`] saying what becomes of frames lacking a sensor);
//! - **a clock per sensor**: each sensor's rows have their own times
//!   ([`Recording::read_samples_resampled`] puts them onto one clock, with
//!   the live path's resampler).
//!
//! **Time** is in seconds (`t_s`), as in every file and recording of the
//! crate.
//!
//! A malformed line is an error that names the line (1-based, the header
//! being line 1): never a panic, never a row skipped in silence.

use std::collections::HashMap;
use std::string::{String, ToString};
use std::vec::Vec;

use glam::{Quat, Vec3};

use crate::calib::phase::Phase;
use crate::formats::FileError;
use crate::formats::error::bad_line as bad;
use crate::math::rotation::check_recorded_quat;

#[cfg(feature = "csv")]
mod csv_file;
mod orient;
pub use crate::across::calibrate::{
    CalibrateSpec, Calibrated, NPoseWindow, SpecError, SpecRequest, WorldUp, parse_window,
};
pub use crate::across::heading::HeadingSummary;
pub use orient::OrientationSource;
#[cfg(feature = "fusion")]
pub(crate) use orient::fuse_rows;
pub(crate) use orient::{Holds, Orienting, RawRow, choose, fused_note};
#[cfg(feature = "csv")]
mod recorder;
#[cfg(feature = "csv")]
mod rows;

#[cfg(feature = "csv")]
pub(crate) use csv_file::*;
#[cfg(feature = "csv")]
pub use recorder::Recorder;
#[cfg(feature = "csv")]
pub(crate) use rows::Layout;
#[cfg(feature = "csv")]
use rows::*;
#[cfg(feature = "csv")]
pub use rows::{Sample, SampleReader};

/// A recorded phase: `[start_s, end_s)` in the recording's time.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PhaseMark {
    /// The phase; `None` for plain recording (after calibration).
    pub phase: Option<Phase>,
    /// Its start, seconds.
    pub start_s: f64,
    /// Its end, seconds (exclusive).
    pub end_s: f64,
}

impl PhaseMark {
    /// The phase `phase` over `[start_s, end_s)`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Phase, formats::recording::PhaseMark};
    ///
    /// let standing = PhaseMark::of(Phase::NPose, 0.0, 2.0);
    /// assert_eq!(standing.phase, Some(Phase::NPose));
    /// ```
    #[must_use]
    pub fn of(phase: Phase, start_s: f64, end_s: f64) -> Self {
        Self {
            phase: Some(phase),
            start_s,
            end_s,
        }
    }
}

/// The most frames a resampling reader makes per sample it read (plus
/// 100 000): upsampling a 1 Hz log to 100 Hz, or a long pause in one, stays
/// far below it; a time off by years does not, and is refused
/// ([`FileError::SpanTooLong`]) rather than walked.
pub const MAX_FRAMES_PER_SAMPLE: f64 = 100.0;

/// A recording: samples of named sensors, frames in time order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    /// The sensors, in the order of each frame.
    pub sensors: Vec<String>,
    /// Every frame: its time in seconds and every sensor's sample.
    pub frames: Vec<(f64, Vec<Quat>)>,
    /// Every frame's accelerometer readings (specific force in each
    /// sensor's frame, any unit), in the order of `sensors`, where the
    /// recording has them: then one entry per frame; otherwise empty.
    pub acc: Vec<Vec<Vec3>>,
    /// Every frame's gyroscope readings (angular rate in each sensor's
    /// frame, rad/s), as `acc` is: one entry per frame, or empty.
    pub gyr: Vec<Vec<Vec3>>,
    /// Every frame's magnetometer readings (each sensor's frame, any
    /// unit), as `acc` is: one entry per frame, or empty.
    pub mag: Vec<Vec<Vec3>>,
    /// The phases, if any.
    pub phases: Vec<PhaseMark>,
    /// The line dropped on reading because the file ends inside it (a
    /// recording cut while it was written); `None` for a whole file.
    pub torn_line: Option<usize>,
    /// Frames dropped on reading for lacking a sensor
    /// ([`Incomplete::Drop`]).
    pub dropped_frames: usize,
    /// What reading it did that a person should know (frames dropped,
    /// resampled at a rate, sensors named by device ids), one sentence
    /// each, from [`formats::open`](crate::formats::open::open).
    pub notes: Vec<String>,
}

/// What [`Recording::read_samples_with`] does with a frame that lacks a
/// sensor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Incomplete {
    /// Refuse the file, naming the frame's last line.
    Refuse,
    /// Drop the frame, and count it.
    Drop,
}

/// The first name of `names` that an earlier one repeats: `(earlier,
/// later)` indices. In linear time: the one check of unique sensor names
/// behind [`Recording::check`] and every reader.
pub(crate) fn repeated_name<'a>(names: impl Iterator<Item = &'a str>) -> Option<(usize, usize)> {
    let mut seen: HashMap<&str, usize> = HashMap::new();
    for (k, name) in names.enumerate() {
        if let Some(&j) = seen.get(name) {
            return Some((j, k));
        }
        seen.insert(name, k);
    }
    None
}

/// What makes a frame unreadable for [`Recording::read_samples`]: a time
/// not finite or not after `previous` (then `0`), or a sample (`(i, q)`,
/// sensor `i`) that the crate's rule refuses (not finite, or not unit: then
/// `i`), with the reason. The one rule
/// behind [`Recording::check`] and [`Recorder::frame`].
#[cfg(feature = "csv")]
pub(crate) fn frame_fault(
    sensors: &[String],
    t: f64,
    previous: Option<f64>,
    samples: impl Iterator<Item = (usize, Quat)>,
) -> Option<(usize, String)> {
    if bad_time(t, previous) {
        return Some((
            0,
            std::format!("time {t} is not finite or not after the one before"),
        ));
    }
    bad_sample(samples).map(|(i, fault)| {
        (
            i,
            std::format!("the sample of {:?} at {t}: {fault}", sensors[i]),
        )
    })
}

/// Whether a frame's time `t` is unusable: not finite, or not after the
/// frame before's.
fn bad_time(t: f64, previous: Option<f64>) -> bool {
    !t.is_finite() || previous.is_some_and(|p| !(t > p))
}

/// The first sample (`(i, q)`, sensor `i`) that the crate's rule for
/// recorded samples refuses, and why.
fn bad_sample(
    mut samples: impl Iterator<Item = (usize, Quat)>,
) -> Option<(usize, crate::math::rotation::Fault)> {
    samples.find_map(|(i, q)| check_recorded_quat(q).err().map(|f| (i, f)))
}

/// The linear interpolation at `t` of `samples` (sorted by time, not
/// empty); the nearest end outside them.
pub(crate) fn lerp_at(samples: &[(f64, Vec3)], t: f64) -> Vec3 {
    let k = samples.partition_point(|s| s.0 <= t);
    match (k.checked_sub(1).map(|j| samples[j]), samples.get(k)) {
        (Some((t0, a0)), Some(&(t1, a1))) if t1 > t0 => {
            #[allow(clippy::cast_possible_truncation)]
            let u = ((t - t0) / (t1 - t0)) as f32;
            a0.lerp(a1, u)
        }
        (Some((_, a)), _) | (None, Some(&(_, a))) => a,
        (None, None) => Vec3::ZERO,
    }
}

/// What [`Recording::first_fault`] finds, by index: the rule behind
/// [`Recording::check`], for a program that names the fault in its own
/// terms.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum RecordingFault {
    /// Sensor `sensor`'s name is empty.
    EmptyName {
        /// The sensor, by index.
        sensor: usize,
    },
    /// Sensor `sensor` has the name of sensor `first`.
    RepeatedName {
        /// The sensor, by index.
        sensor: usize,
        /// The first sensor of that name.
        first: usize,
    },
    /// Frame `frame` has `got` samples, not one per sensor.
    FrameSize {
        /// The frame, by index.
        frame: usize,
        /// How many samples it has.
        got: usize,
    },
    /// Frame `frame`'s time is not finite or not after the one before.
    Time {
        /// The frame, by index.
        frame: usize,
        /// Its time, seconds.
        t_s: f64,
        /// The frame before's time, if there is one.
        previous_s: Option<f64>,
    },
    /// A sample the crate's rule refuses ([`check_recorded_quat`]).
    Sample {
        /// The frame, by index.
        frame: usize,
        /// The sensor, by index.
        sensor: usize,
        /// What is wrong with it.
        fault: crate::math::rotation::Fault,
    },
    /// Frame `frame`'s accelerations are not one finite vector per sensor
    /// (`sensor` the first that is not, or 0 for a frame of another size).
    Acc {
        /// The frame, by index.
        frame: usize,
        /// The sensor, by index.
        sensor: usize,
    },
    /// `got` frames of accelerations for another number of frames.
    AccFrames {
        /// How many frames of accelerations there are.
        got: usize,
    },
    /// As [`RecordingFault::Acc`], for the gyroscope (`group` `gyr`) or
    /// the magnetometer (`mag`).
    Raw {
        /// `gyr` or `mag`.
        group: &'static str,
        /// The frame, by index.
        frame: usize,
        /// The sensor, by index.
        sensor: usize,
    },
    /// As [`RecordingFault::AccFrames`], for the gyroscope (`gyr`) or
    /// the magnetometer (`mag`).
    RawFrames {
        /// `gyr` or `mag`.
        group: &'static str,
        /// How many frames of readings there are.
        got: usize,
    },
}

/// The readers' name for each group of raw readings: `acc`, `gyr`, `mag`.
pub(crate) const RAW_GROUPS: [&str; 3] = ["acc", "gyr", "mag"];

impl Recording {
    /// Checks that [`Recording::read_samples`] will read back what
    /// [`Recording::write_samples`] writes: distinct, non-empty sensor
    /// names; every frame with one finite sample per sensor; finite times,
    /// each later than the one before.
    ///
    /// # Errors
    ///
    /// [`FileError::BadCsvLine`] naming the line the bad value would have been
    /// written on.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, formats::{FileError, recording::Recording}};
    ///
    /// let r = Recording { sensors: vec!["a".into()], frames: vec![(0.0, vec![])], ..Recording::default() };
    /// assert!(matches!(r.check(), Err(FileError::BadCsvLine { line: 2, .. })));
    /// ```
    pub fn check(&self) -> Result<(), FileError> {
        let n = self.sensors.len().max(1);
        let line = |frame: usize, sensor: usize| 2 + frame * n + sensor;
        let Some(fault) = self.first_fault() else {
            return Ok(());
        };
        Err(match fault {
            RecordingFault::EmptyName { sensor } | RecordingFault::RepeatedName { sensor, .. } => {
                bad(
                    1,
                    format_args!(
                        "sensor name {:?} is empty or repeated",
                        self.sensors[sensor]
                    ),
                )
            }
            RecordingFault::FrameSize { frame, got } => bad(
                line(frame, 0),
                format_args!(
                    "the frame at {} has {got} samples for {} sensors",
                    self.frames[frame].0,
                    self.sensors.len()
                ),
            ),
            RecordingFault::Time { frame, t_s, .. } => bad(
                line(frame, 0),
                format_args!("time {t_s} is not finite or not after the one before"),
            ),
            RecordingFault::Sample {
                frame,
                sensor,
                fault,
            } => bad(
                line(frame, sensor),
                format_args!(
                    "the sample of {:?} at {}: {fault}",
                    self.sensors[sensor], self.frames[frame].0
                ),
            ),
            RecordingFault::Acc { frame, sensor } => bad(
                line(frame, sensor),
                format_args!(
                    "the accelerometer readings of the frame at {} are not one finite vector per sensor",
                    self.frames[frame].0
                ),
            ),
            RecordingFault::AccFrames { got } => bad(
                line(self.frames.len().min(got), 0),
                format_args!(
                    "{got} frames of accelerometer readings for {} frames",
                    self.frames.len()
                ),
            ),
            RecordingFault::Raw { group, frame, .. } => bad(
                line(frame, 0),
                format_args!(
                    "the {group} readings of the frame at {} are not one finite vector per sensor",
                    self.frames[frame].0
                ),
            ),
            RecordingFault::RawFrames { group, got } => bad(
                line(self.frames.len().min(got), 0),
                format_args!(
                    "{got} frames of {group} readings for {} frames",
                    self.frames.len()
                ),
            ),
        })
    }

    /// The first thing [`Recording::check`] refuses, by index (sensor,
    /// frame) rather than by the line of a file: what a program that made
    /// the recording from arrays names, in its own terms (the Python
    /// package names `t[5]`, `quat[5, 2]`, `names[3]`).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, formats::recording::{Recording, RecordingFault}};
    ///
    /// let frames = vec![(0.0, vec![Quat::IDENTITY]), (0.0, vec![Quat::IDENTITY])];
    /// let r = Recording { sensors: vec!["a".into()], frames, ..Recording::default() };
    /// assert_eq!(r.first_fault(), Some(RecordingFault::Time { frame: 1, t_s: 0.0, previous_s: Some(0.0) }));
    /// ```
    #[must_use]
    pub fn first_fault(&self) -> Option<RecordingFault> {
        if let Some(sensor) = self.sensors.iter().position(String::is_empty) {
            return Some(RecordingFault::EmptyName { sensor });
        }
        if let Some((first, sensor)) = repeated_name(self.sensors.iter().map(String::as_str)) {
            return Some(RecordingFault::RepeatedName { sensor, first });
        }
        let mut previous_s: Option<f64> = None;
        for (frame, (t_s, samples)) in self.frames.iter().enumerate() {
            if samples.len() != self.sensors.len() {
                return Some(RecordingFault::FrameSize {
                    frame,
                    got: samples.len(),
                });
            }
            if bad_time(*t_s, previous_s) {
                return Some(RecordingFault::Time {
                    frame,
                    t_s: *t_s,
                    previous_s,
                });
            }
            if let Some((sensor, fault)) = bad_sample(samples.iter().copied().enumerate()) {
                return Some(RecordingFault::Sample {
                    frame,
                    sensor,
                    fault,
                });
            }
            for (group, readings) in self.raw() {
                if let Some(r) = readings.get(frame)
                    && let Some(sensor) = (r.len() != samples.len())
                        .then_some(0)
                        .or_else(|| r.iter().position(|a| !a.is_finite()))
                {
                    return Some(match group {
                        "acc" => RecordingFault::Acc { frame, sensor },
                        _ => RecordingFault::Raw {
                            group,
                            frame,
                            sensor,
                        },
                    });
                }
            }
            previous_s = Some(*t_s);
        }
        self.raw().into_iter().find_map(|(group, readings)| {
            let got = readings.len();
            (got != 0 && got != self.frames.len()).then_some(match group {
                "acc" => RecordingFault::AccFrames { got },
                _ => RecordingFault::RawFrames { group, got },
            })
        })
    }

    /// The raw readings, each group by its name ([`RAW_GROUPS`]).
    pub(crate) fn raw(&self) -> [(&'static str, &Vec<Vec<Vec3>>); 3] {
        [
            (RAW_GROUPS[0], &self.acc),
            (RAW_GROUPS[1], &self.gyr),
            (RAW_GROUPS[2], &self.mag),
        ]
    }

    /// The raw readings, mutable, in the order of [`RAW_GROUPS`].
    pub(crate) fn raw_mut(&mut self) -> [&mut Vec<Vec<Vec3>>; 3] {
        [&mut self.acc, &mut self.gyr, &mut self.mag]
    }

    /// Frames at `rate_hz` from every sensor's resampler (their clock in
    /// microseconds), from the time all have begun to the time the first
    /// ends; frame times in seconds from `t0_us`. A frame in which a sensor
    /// has no value is dropped and counted. Each of `raw` (accelerometer,
    /// gyroscope, magnetometer, [`RAW_GROUPS`]) is empty, or every
    /// sensor's readings (time in microseconds, any order): each is
    /// interpolated linearly between the readings either side of the
    /// frame's time (the orientation's neighbours, so within its gap
    /// rule); a group that some sensor lacks is left out.
    ///
    /// The work is bounded by the input's size: a span that would make more
    /// than [`MAX_FRAMES_PER_SAMPLE`] frames per sample read (plus 100 000)
    /// is refused with [`FileError::SpanTooLong`](crate::formats::FileError::SpanTooLong), before any frame is made.
    pub(crate) fn resample_into_frames(
        &mut self,
        streams: &[crate::math::resample::Resampler],
        raw: &mut [Vec<Vec<(f64, Vec3)>>; 3],
        rate_hz: f64,
        t0_us: f64,
    ) -> Result<(), FileError> {
        for group in raw.iter_mut() {
            for a in group.iter_mut() {
                a.sort_by(|p, q| p.0.total_cmp(&q.0));
            }
            if group.len() != streams.len() || group.iter().any(Vec::is_empty) {
                group.clear();
            }
        }
        use crate::math::resample::Resampler;
        let start = streams
            .iter()
            .filter_map(Resampler::oldest_us)
            .fold(f64::MIN, f64::max);
        let end = streams
            .iter()
            .filter_map(Resampler::newest_us)
            .fold(f64::MAX, f64::min);
        let period_us = 1e6 / rate_hz;
        if streams.is_empty() || streams.iter().any(Resampler::is_empty) || !(end >= start) {
            return Ok(());
        }
        let samples: usize = streams.iter().map(Resampler::len).sum();
        let frames = ((end - start) / period_us).floor() + 1.0;
        #[allow(clippy::cast_precision_loss)]
        let limit = (samples as f64) * MAX_FRAMES_PER_SAMPLE + 100_000.0;
        if !(frames <= limit) {
            return Err(FileError::SpanTooLong {
                span_s: (end - start) / 1e6,
                rate_hz,
                frames,
                samples,
            });
        }
        let mut frame = alloc::vec![Quat::IDENTITY; streams.len()];
        #[allow(clippy::cast_precision_loss)]
        for k in 0u64.. {
            let t = start + k as f64 * period_us;
            if streams.is_empty() || !(t <= end) {
                break;
            }
            let mut complete = true;
            for (slot, s) in frame.iter_mut().zip(streams) {
                match s.at(t) {
                    Some(q) => *slot = q,
                    None => complete = false,
                }
            }
            if complete {
                self.frames.push(((t - t0_us) / 1e6, frame.clone()));
                for (out, group) in self.raw_mut().into_iter().zip(raw.iter()) {
                    if !group.is_empty() {
                        out.push(group.iter().map(|a| lerp_at(a, t)).collect());
                    }
                }
            } else {
                self.dropped_frames += 1;
            }
        }
        Ok(())
    }

    /// The recording's rate, Hz: its frames' count less one over its span,
    /// to a thousandth of a hertz (100 for fewer than two frames, or no
    /// span); what an OpenSim table's `DataRate` is written as.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, formats::recording::Recording};
    ///
    /// let r = Recording {
    ///     sensors: vec!["a".into()],
    ///     frames: (0..61).map(|k| (f64::from(k) / 60.0, vec![Quat::IDENTITY])).collect(),
    ///     ..Recording::default()
    /// };
    /// assert_eq!(r.mean_rate_hz(), 60.0);
    /// assert_eq!(Recording::default().mean_rate_hz(), 100.0);
    /// ```
    #[must_use]
    pub fn mean_rate_hz(&self) -> f64 {
        match (self.frames.first(), self.frames.last()) {
            #[allow(clippy::cast_precision_loss)]
            (Some(a), Some(b)) if self.frames.len() > 1 && b.0 > a.0 => {
                ((self.frames.len() - 1) as f64 / (b.0 - a.0) * 1e3).round() / 1e3
            }
            _ => 100.0,
        }
    }

    /// This recording with its sensors in `calibration`'s order, matched
    /// by name: what [`Calibration::apply`](crate::Calibration::apply)
    /// takes, frame by frame. The raw readings, phases and counts come
    /// along.
    ///
    /// # Errors
    ///
    /// [`FileError::SensorsMismatch`], with both lists, unless the recording
    /// has exactly the calibration's sensors (in any order).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Calibration, Error, Quat, Role, Vec3, formats::{FileError, recording::Recording}};
    ///
    /// let i = Quat::IDENTITY;
    /// let offsets = [("pelvis", Role::Reference, i, i), ("r_thigh", Role::Segment, i, i)];
    /// let cal = Calibration::from_offsets(Vec3::Y, i, "pelvis", &offsets)?;
    /// let a = Quat::from_rotation_x(0.5);
    /// let r = Recording { sensors: vec!["r_thigh".into(), "pelvis".into()], frames: vec![(0.0, vec![a, Quat::IDENTITY])], ..Recording::default() };
    /// assert_eq!(r.matched_to(&cal)?.frames[0].1, [Quat::IDENTITY, a]);
    /// let other = Recording { sensors: vec!["pelvis".into(), "l_thigh".into()], ..Recording::default() };
    /// assert!(matches!(other.matched_to(&cal), Err(FileError::SensorsMismatch { .. })));
    /// # Ok::<(), Error>(())
    /// ```
    pub fn matched_to(
        &self,
        calibration: &crate::calib::Calibration,
    ) -> Result<Recording, FileError> {
        let names: Vec<&str> = calibration
            .sensors()
            .iter()
            .map(|s| s.name.as_str())
            .collect();
        let order = self.order_of(&names)?;
        let pick = |v: &Vec<Quat>| order.iter().map(|&i| v[i]).collect::<Vec<_>>();
        let pick_raw = |group: &Vec<Vec<Vec3>>| -> Vec<Vec<Vec3>> {
            group
                .iter()
                .map(|a| order.iter().map(|&i| a[i]).collect())
                .collect()
        };
        Ok(Recording {
            sensors: names.iter().map(|n| (*n).to_string()).collect(),
            frames: self.frames.iter().map(|(t, f)| (*t, pick(f))).collect(),
            acc: pick_raw(&self.acc),
            gyr: pick_raw(&self.gyr),
            mag: pick_raw(&self.mag),
            phases: self.phases.clone(),
            torn_line: self.torn_line,
            dropped_frames: self.dropped_frames,
            notes: self.notes.clone(),
        })
    }

    /// Where each of `expected` is in this recording's frames.
    ///
    /// # Errors
    ///
    /// [`FileError::SensorsMismatch`] unless the recording has exactly the
    /// `expected` names (in any order).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::{FileError, recording::Recording};
    ///
    /// let r = Recording { sensors: vec!["b".into(), "a".into()], ..Recording::default() };
    /// assert_eq!(r.order_of(&["a", "b"])?, [1, 0]);
    /// assert!(matches!(r.order_of(&["a", "c"]), Err(FileError::SensorsMismatch { .. })));
    /// # Ok::<(), FileError>(())
    /// ```
    pub fn order_of(&self, expected: &[&str]) -> Result<Vec<usize>, FileError> {
        let index: HashMap<&str, usize> = self
            .sensors
            .iter()
            .enumerate()
            .map(|(i, s)| (s.as_str(), i))
            .collect();
        let mismatch = || FileError::SensorsMismatch {
            expected: expected.iter().map(|s| (*s).to_string()).collect(),
            got: self.sensors.clone(),
        };
        if expected.len() != self.sensors.len() {
            return Err(mismatch());
        }
        expected
            .iter()
            .map(|name| index.get(name).copied().ok_or_else(mismatch))
            .collect()
    }
}
