//! Where a recording's orientations come from: as recorded (the sensor's
//! own fusion), or from its raw gyroscope and accelerometer (and
//! magnetometer) samples through VQF ([`OrientationSource`]); the one
//! rule for the default, and the one path from a sensor's raw samples to
//! its orientations that every reader takes.

use std::format;
use std::string::String;
#[cfg(feature = "fusion")]
use std::vec::Vec;

use glam::Vec3;

use crate::formats::FileError;

/// Where the orientations of a recording come from (`mimu`'s
/// `--orientation`, the Python package's `read(..., orientation=)`).
///
/// # Example
///
/// ```
/// use mimu_calib::formats::recording::OrientationSource;
///
/// assert_eq!("vqf9d".parse::<OrientationSource>(), Ok(OrientationSource::Vqf9d));
/// assert_eq!(OrientationSource::Vqf6d.key(), "vqf6d");
/// // the default: recorded where there is one, else 9D with a magnetometer
/// assert_eq!(OrientationSource::default_for(false, true, true), Some(OrientationSource::Vqf9d));
/// assert_eq!(OrientationSource::default_for(true, true, true), Some(OrientationSource::Recorded));
/// assert!("madgwick".parse::<OrientationSource>().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum OrientationSource {
    /// The recording's own orientations (`w,x,y,z`, Xsens's quaternions,
    /// x-IMU3's `Quaternion.csv`): the sensor's fusion, in the world it
    /// reports.
    Recorded,
    /// VQF from the gyroscope and accelerometer (feature `fusion`): z up,
    /// each sensor's heading its own and drifting (the "own heading" that
    /// the functional calibration and the heading through the joints
    /// handle).
    Vqf6d,
    /// VQF with the magnetometer too (feature `fusion`): one magnetic
    /// heading, `glob_from_sensor` in east-north-up
    /// ([`World::Enu`](crate::world::World::Enu), `--world enu`).
    Vqf9d,
}

impl OrientationSource {
    /// Every source, in the order of [`OrientationSource::NAMES`].
    pub const ALL: [Self; 3] = [Self::Recorded, Self::Vqf6d, Self::Vqf9d];

    /// Their names, as [`OrientationSource::key`] gives them.
    pub const NAMES: [&'static str; 3] = ["recorded", "vqf6d", "vqf9d"];

    /// Its name: `recorded`, `vqf6d`, `vqf9d`.
    ///
    /// # Example
    ///
    /// See [`OrientationSource`].
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Self::Recorded => "recorded",
            Self::Vqf6d => "vqf6d",
            Self::Vqf9d => "vqf9d",
        }
    }

    /// The default for a recording that has (or lacks) orientations, a
    /// gyroscope with an accelerometer, and a magnetometer: recorded where
    /// there is one, else `vqf9d` with a magnetometer, else `vqf6d`;
    /// `None` for a recording with neither orientations nor a gyroscope
    /// and accelerometer.
    ///
    /// # Example
    ///
    /// See [`OrientationSource`].
    #[must_use]
    pub fn default_for(orientation: bool, gyr_and_acc: bool, mag: bool) -> Option<Self> {
        match (orientation, gyr_and_acc, mag) {
            (true, _, _) => Some(Self::Recorded),
            (false, true, true) => Some(Self::Vqf9d),
            (false, true, false) => Some(Self::Vqf6d),
            (false, false, _) => None,
        }
    }

    /// Whether it fuses raw samples.
    #[must_use]
    pub fn fuses(self) -> bool {
        self != Self::Recorded
    }

    /// The world its orientations are in, as a phrase for a note.
    pub(crate) fn world(self) -> &'static str {
        match self {
            Self::Recorded => "the sensors' own",
            Self::Vqf6d => "z up, each sensor's heading its own and drifting",
            Self::Vqf9d => "z up, x east, y north: --world enu",
        }
    }
}

impl core::fmt::Display for OrientationSource {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.key())
    }
}

impl core::str::FromStr for OrientationSource {
    type Err = crate::math::names::UnknownName;

    /// `recorded`, `vqf6d` or `vqf9d`.
    ///
    /// # Errors
    ///
    /// [`UnknownName`](crate::UnknownName) naming them.
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let table = Self::ALL.map(|s| (s.key(), s));
        crate::math::names::parse(text, "orientation", &Self::NAMES, &table)
    }
}

/// Where a reader takes the orientations from: the source asked for
/// (else the default), and the filter's options.
#[derive(Debug, Clone, Default)]
pub(crate) struct Orienting {
    /// The source asked for; `None` for the default.
    pub(crate) asked: Option<OrientationSource>,
    /// The filter's options.
    #[cfg(feature = "fusion")]
    pub(crate) fusion: crate::fusion::FusionOptions,
}

/// What a recording holds, for the choice of its orientations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct Holds {
    /// Orientations.
    pub(crate) orientation: bool,
    /// A gyroscope and an accelerometer.
    pub(crate) gyr_and_acc: bool,
    /// A magnetometer.
    pub(crate) mag: bool,
}

/// The orientation source for a recording that `holds` what it does:
/// `asked`, or the default ([`OrientationSource::default_for`]), with
/// the note that says the default where there was a choice to make (raw
/// samples in the file).
///
/// # Errors
///
/// [`FileError::OrientationUnavailable`] for a source the recording
/// cannot give (recorded without orientations, VQF without a gyroscope
/// and accelerometer, 9D without a magnetometer, VQF in a build without
/// the feature `fusion`).
pub(crate) fn choose(
    asked: Option<OrientationSource>,
    holds: Holds,
) -> Result<(OrientationSource, Option<String>), FileError> {
    let unavailable = |source: OrientationSource, reason: &str| {
        Err(FileError::OrientationUnavailable {
            asked: source.key().into(),
            reason: reason.into(),
        })
    };
    let Some(source) = asked.or(OrientationSource::default_for(
        holds.orientation,
        holds.gyr_and_acc,
        holds.mag,
    )) else {
        return unavailable(
            OrientationSource::Recorded,
            "the recording has neither orientations (w,x,y,z) nor a gyroscope and an \
             accelerometer (gx,gy,gz and ax,ay,az) to fuse",
        );
    };
    match source {
        OrientationSource::Recorded if !holds.orientation => {
            return unavailable(
                source,
                "the recording has no orientations (w,x,y,z), only raw samples: read it with \
                 the orientation vqf6d or vqf9d",
            );
        }
        OrientationSource::Vqf6d | OrientationSource::Vqf9d if !holds.gyr_and_acc => {
            return unavailable(
                source,
                "the recording has no gyroscope and accelerometer samples (gx,gy,gz and \
                 ax,ay,az) to fuse",
            );
        }
        OrientationSource::Vqf9d if !holds.mag => {
            return unavailable(
                source,
                "the recording has no magnetometer samples (mx,my,mz): vqf6d fuses the \
                 gyroscope and accelerometer alone",
            );
        }
        _ => {}
    }
    if source.fuses() && !cfg!(feature = "fusion") {
        return unavailable(
            source,
            "this build has no fusion (the crate's feature `fusion` is off)",
        );
    }
    let raw = holds.gyr_and_acc || holds.mag;
    let note = (asked.is_none() && raw).then(|| {
        let why = match source {
            OrientationSource::Recorded => {
                "the recording has its own; vqf6d or vqf9d fuses its raw samples instead"
            }
            OrientationSource::Vqf9d => "the recording has raw samples only, with a magnetometer",
            OrientationSource::Vqf6d => {
                "the recording has raw samples only, without a magnetometer"
            }
        };
        format!("orientation: {source} (the default: {why})")
    });
    Ok((source, note))
}

/// One sensor's raw samples on their way to the filter: time, gyroscope,
/// accelerometer, magnetometer (each where the sample has it).
pub(crate) type RawRow = (f64, Option<Vec3>, Option<Vec3>, Option<Vec3>);

/// A sensor's orientations from its raw samples `rows` (time order),
/// one per row, by `source` (a fusing one), with a sentence on what the
/// filter did (its rate, resampling, gaps). `locate(k)` names row `k` in
/// an error (a file's line).
///
/// # Errors
///
/// [`FileError::BadCsvLine`] (from `locate`) for a row without a
/// gyroscope or accelerometer sample; [`FileError::Fusion`] for what the
/// filter refuses (a time that goes back, ...).
#[cfg(feature = "fusion")]
pub(crate) fn fuse_rows(
    sensor: &str,
    rows: &[RawRow],
    source: OrientationSource,
    options: &crate::fusion::FusionOptions,
    locate: impl Fn(usize, &str) -> FileError,
) -> Result<(Vec<glam::Quat>, String), FileError> {
    use crate::fusion::{RawSample, fuse};
    let mut samples = Vec::with_capacity(rows.len());
    for (k, &(t_s, gyr, acc, mag)) in rows.iter().enumerate() {
        let (Some(gyr), Some(acc)) = (gyr, acc) else {
            return Err(locate(
                k,
                &format!(
                    "the sample of {sensor:?} at {t_s} lacks its gyroscope or accelerometer \
                     reading, which {source} needs"
                ),
            ));
        };
        samples.push(RawSample {
            t_s,
            gyr_rad_s: gyr.as_dvec3(),
            acc_m_s2: acc.as_dvec3(),
            mag: mag.map(Vec3::as_dvec3),
        });
    }
    let nine_d = source == OrientationSource::Vqf9d;
    let (fused, report) = fuse(sensor, &samples, nine_d, None, options)?;
    let mut said = format!("{sensor} at {:.1} Hz", report.rate_hz);
    if report.resampled {
        said += ", resampled onto it";
    }
    if !report.gaps_s.is_empty() {
        let gaps: Vec<String> = report
            .gaps_s
            .iter()
            .map(|(a, b)| format!("{a:.2}-{b:.2} s"))
            .collect();
        said += &format!(", the orientation held across gaps at {}", gaps.join(", "));
    }
    Ok((
        fused.iter().map(|f| f.glob_from_sensor.as_quat()).collect(),
        said,
    ))
}

/// The note of a fused recording: the source, its world, and each
/// sensor's sentence from [`fuse_rows`].
pub(crate) fn fused_note(source: OrientationSource, sensors: &[String]) -> String {
    format!(
        "orientations from VQF ({source}; {}): {}",
        source.world(),
        sensors.join("; ")
    )
}
