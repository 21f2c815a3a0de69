//! One file per calibration method, each owning its `finish` and its
//! `INFO` (name, description, whether it needs the arms). To add a method,
//! two files: a file here; and here, its [`Method`] variant and its lines
//! in `NAMES`, `Method::info`, `from_name` and `finish_by_method!` (the
//! compiler names each). The report, the saved format, the `mimu`
//! program's `--method` values and the guided session follow. The
//! calibrator's `finish` expands `finish_by_method!`, so that this file,
//! which the report (held by the calibration) imports for `Method`,
//! imports neither the calibrator nor the calibration.

use glam::Vec3;

use crate::calib::error::{CalibError, SetupError};

mod functional;
mod paper;
mod robust;
mod r#static;

/// How to turn a calibration session into a [`Calibration`](crate::Calibration).
///
/// Each method is one file under `src/calib/method/`, which owns its
/// `finish`, its [name](Method::name) and its
/// [description](Method::description); the report, the saved format, the
/// `mimu` program's `--method` values ([`Method::NAMES`]) and the guided
/// session's choice (its options' `method`) follow from them. A new one is
/// its file and its lines here, in `src/calib/method/mod.rs`. More may
/// come: match with a wildcard arm.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Method {
    /// Exactly the paper: the first N-pose frame, the first T-pose frame,
    /// the first [`Role::Arm`](crate::Role::Arm) sensor added, through
    /// [`paper_calibration`](crate::paper_calibration). For comparison.
    Paper,
    /// The recommended method (the default): every still window averaged
    /// with outliers dropped and its stillness checked; the reference
    /// sensor's turn removed from the arms' rotation; each arm's axis fitted
    /// to the whole raise and T-pose; both arms combined.
    #[default]
    Robust,
    /// No T-pose: the body's forward direction is a known axis of the
    /// reference sensor (unit, in the sensor's frame), taken from its mean
    /// N-pose orientation and projected onto the horizontal. What OpenSim's
    /// IMU Placer (`base_heading_axis`) and x-io's IMU-Mocap do.
    Static {
        /// The reference sensor's axis that points forward, e.g. `Vec3::Z`
        /// for a pelvis sensor whose +z points forward.
        forward_in_reference: Vec3,
    },
    /// No T-pose and no forward axis: the N-pose gives every sensor's up,
    /// the motion after it (walking, or any flexing of the knees and
    /// elbows: [`Calibrator::push_motion`](crate::Calibrator::push_motion))
    /// each hinge's axis ([`Calibrator::add_hinge`](crate::Calibrator::add_hinge)),
    /// which is its two segments' mediolateral axis; the body's heading is
    /// the knees' mean axis (the elbows' without knees), and sensors with no
    /// hinge take it, as [`Method::Static`] gives its own.
    Functional,
    /// Not a way to finish a session: the method of a calibration whose
    /// offsets were given ([`Calibration::from_offsets`](crate::Calibration::from_offsets), or a saved file
    /// without a report), so that its report says nothing was measured.
    /// [`Calibrator::finish`](crate::Calibrator::finish) refuses it.
    Imported,
}

/// What each method file declares of itself.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MethodInfo {
    /// Its name, as `mimu calibrate --method` takes it.
    pub(crate) name: &'static str,
    /// What the report calls it.
    pub(crate) description: &'static str,
    /// Whether it needs the arms' N-to-T motion (arm sensors and a T-pose).
    pub(crate) uses_arms: bool,
}

/// Of [`Method::Imported`], which no session finishes with.
const IMPORTED: MethodInfo = MethodInfo {
    name: "imported",
    description: "imported (offsets given, nothing measured)",
    uses_arms: false,
};

impl Method {
    /// The methods a session can be finished with, by
    /// [name](Method::name): what `mimu calibrate --method` offers.
    pub const NAMES: [&'static str; 4] = [
        r#static::INFO.name,
        robust::INFO.name,
        paper::INFO.name,
        functional::INFO.name,
    ];

    /// What its file declares: the one `match` over the methods that
    /// their name, description and needs read.
    fn info(&self) -> &'static MethodInfo {
        match self {
            Self::Paper => &paper::INFO,
            Self::Robust => &robust::INFO,
            Self::Static { .. } => &r#static::INFO,
            Self::Functional => &functional::INFO,
            Self::Imported => &IMPORTED,
        }
    }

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
        self.info().name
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
        self.info().description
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
        self.info().uses_arms
    }

    /// The method called `name` (one of [`Method::NAMES`], any case);
    /// `forward_in_reference` is the reference sensor's forward axis, which
    /// [`Method::Static`] needs and the others do not use.
    ///
    /// # Errors
    ///
    /// [`SetupError::UnknownName`] for a name that is not a method's;
    /// [`SetupError::NoForwardAxis`] for `static` without a forward axis.
    ///
    /// # Example
    ///
    /// See [`Method::name`].
    pub fn from_name(name: &str, forward_in_reference: Option<Vec3>) -> Result<Self, CalibError> {
        let name = name.trim().to_ascii_lowercase();
        match name.as_str() {
            n if n == paper::INFO.name => Ok(Self::Paper),
            n if n == functional::INFO.name => Ok(Self::Functional),
            n if n == robust::INFO.name => Ok(Self::Robust),
            n if n == r#static::INFO.name => Ok(Self::Static {
                forward_in_reference: forward_in_reference
                    .ok_or(CalibError::Setup(SetupError::NoForwardAxis))?,
            }),
            _ => Err(CalibError::Setup(SetupError::UnknownName {
                name,
                known: alloc::format!("methods are {}", Self::NAMES.join(", ")),
            })),
        }
    }
}

/// Each method's `finish` (in its own file) by [`Method`]:
/// `finish_by_method!(calibrator, method, &start)`, expanded in
/// [`Calibrator::finish`](crate::Calibrator::finish), where the types it
/// names are in scope. A new method adds its line here.
macro_rules! finish_by_method {
    ($calibrator:expr, $method:expr, $start:expr) => {
        match $method {
            Method::Paper => $calibrator.finish_paper($start),
            Method::Robust => $calibrator.finish_robust($start),
            Method::Static { .. } => $calibrator.finish_static($start),
            Method::Functional => $calibrator.finish_functional($start),
            Method::Imported => Err(CalibError::Setup(SetupError::ImportedMethod)),
        }
    };
}
pub(crate) use finish_by_method;
