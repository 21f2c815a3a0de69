//! One file per calibration method, each owning its `finish`, its name,
//! its description and whether it needs the arms. To add a method: a file
//! here, a [`Method`] variant, and its line in each `match` below (the
//! compiler names every one); the report, the saved format, the `mimu`
//! program's `--method` values and the guided session follow.

use glam::Vec3;

use crate::calib::error::CalibError;
use crate::calib::options::Method;

mod functional;
mod paper;
mod robust;
mod r#static;

/// Of [`Method::Imported`], which no session finishes with.
const IMPORTED: &str = "imported (offsets given, nothing measured)";

impl Method {
    /// The methods a session can be finished with, by
    /// [name](Method::name): what `mimu calibrate --method` offers.
    pub const NAMES: [&'static str; 4] =
        [r#static::NAME, robust::NAME, paper::NAME, functional::NAME];

    /// The method's name (`static`, `robust`, `paper`, `functional`; `imported` for
    /// [`Method::Imported`]).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Method, Vec3};
    ///
    /// assert_eq!(Method::Robust.name(), "robust");
    /// for name in Method::NAMES {
    ///     let method = Method::from_name(name, Some(Vec3::Z))?;
    ///     assert_eq!(method.name(), name);
    /// }
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::Paper => paper::NAME,
            Self::Robust => robust::NAME,
            Self::Static { .. } => r#static::NAME,
            Self::Functional => functional::NAME,
            Self::Imported => "imported",
        }
    }

    /// What the [report](crate::CalibrationReport) calls it.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::Method;
    ///
    /// assert!(Method::Paper.description().starts_with("paper"));
    /// ```
    #[must_use]
    pub fn description(&self) -> &'static str {
        match self {
            Self::Paper => paper::DESCRIPTION,
            Self::Robust => robust::DESCRIPTION,
            Self::Static { .. } => r#static::DESCRIPTION,
            Self::Functional => functional::DESCRIPTION,
            Self::Imported => IMPORTED,
        }
    }

    /// Whether it needs the arms' N-to-T motion: sensors with
    /// [`Role::Arm`](crate::Role::Arm) and a T-pose.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Method, Vec3};
    ///
    /// assert!(Method::Robust.uses_arms());
    /// assert!(!Method::Static { forward_in_reference: Vec3::Z }.uses_arms());
    /// ```
    #[must_use]
    pub fn uses_arms(&self) -> bool {
        match self {
            Self::Paper => paper::USES_ARMS,
            Self::Robust => robust::USES_ARMS,
            Self::Static { .. } => r#static::USES_ARMS,
            Self::Functional => functional::USES_ARMS,
            Self::Imported => false,
        }
    }

    /// The method called `name` (one of [`Method::NAMES`], any case);
    /// `forward_in_reference` is the reference sensor's forward axis, which
    /// [`Method::Static`] needs and the others do not use.
    ///
    /// # Errors
    ///
    /// [`CalibError::UnknownName`] for a name that is not a method's;
    /// [`CalibError::NoForwardAxis`] for `static` without a forward axis.
    ///
    /// # Example
    ///
    /// See [`Method::name`].
    pub fn from_name(name: &str, forward_in_reference: Option<Vec3>) -> Result<Self, CalibError> {
        let name = name.trim().to_ascii_lowercase();
        match name.as_str() {
            paper::NAME => Ok(Self::Paper),
            functional::NAME => Ok(Self::Functional),
            robust::NAME => Ok(Self::Robust),
            r#static::NAME => Ok(Self::Static {
                forward_in_reference: forward_in_reference.ok_or(CalibError::NoForwardAxis)?,
            }),
            _ => Err(CalibError::UnknownName {
                name,
                known: alloc::format!("methods are {}", Self::NAMES.join(", ")),
            }),
        }
    }
}
