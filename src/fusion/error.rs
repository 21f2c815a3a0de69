//! What the fusion refuses.

use alloc::string::String;
use core::fmt;

/// What [`Fusion`](super::Fusion) and [`fuse`](super::fuse) refuse: each
/// names the sensor, and the time where there is one.
///
/// # Example
///
/// ```
/// use mimu_calib::glam::DVec3;
/// use mimu_calib::fusion::{Fusion, FusionError, FusionOptions};
///
/// let mut f = Fusion::new("r_shank", 100.0, &FusionOptions::default())?;
/// f.update(1.0, DVec3::ZERO, DVec3::Z, None)?;
/// let e = f.update(0.5, DVec3::ZERO, DVec3::Z, None).unwrap_err();
/// assert!(matches!(e, FusionError::TimeBack { .. }));
/// assert_eq!(e.to_string(), "sensor \"r_shank\" at 0.500000 s: the time goes back (the last sample was at 1.000000 s)");
/// # Ok::<(), FusionError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum FusionError {
    /// A sample's value or time is not finite (NaN, infinite).
    NotFinite {
        /// The sensor.
        sensor: String,
        /// The sample's time, seconds (NaN where the time is what is bad).
        t_s: f64,
        /// What is not finite: `time`, `gyroscope`, `accelerometer`,
        /// `magnetometer`.
        what: &'static str,
    },
    /// A sample's time is before the one before it.
    TimeBack {
        /// The sensor.
        sensor: String,
        /// The sample's time, seconds.
        t_s: f64,
        /// The time of the sample before it, seconds.
        last_s: f64,
    },
    /// A rate that is not finite and positive.
    BadRate {
        /// The sensor.
        sensor: String,
        /// The rate given or found, Hz.
        rate_hz: f64,
    },
    /// An option that is not finite and positive.
    BadOption {
        /// The option's name.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// No samples to fuse.
    NoSamples {
        /// The sensor.
        sensor: String,
    },
}

impl fmt::Display for FusionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotFinite { sensor, t_s, what } if *what == "time" => {
                write!(
                    f,
                    "sensor {sensor:?}: a sample's time is not finite ({t_s})"
                )
            }
            Self::NotFinite { sensor, t_s, what } => write!(
                f,
                "sensor {sensor:?} at {t_s:.6} s: the {what}'s sample is not finite"
            ),
            Self::TimeBack {
                sensor,
                t_s,
                last_s,
            } => write!(
                f,
                "sensor {sensor:?} at {t_s:.6} s: the time goes back (the last sample was at {last_s:.6} s)"
            ),
            Self::BadRate { sensor, rate_hz } => write!(
                f,
                "sensor {sensor:?}: a sample rate of {rate_hz} Hz (it must be finite and above 0)"
            ),
            Self::BadOption { name, value } => {
                write!(f, "option {name} is {value}: it must be finite and above 0")
            }
            Self::NoSamples { sensor } => write!(f, "sensor {sensor:?} has no samples to fuse"),
        }
    }
}

impl core::error::Error for FusionError {}
