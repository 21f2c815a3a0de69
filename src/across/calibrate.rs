//! A recording calibrated in one call, as `mimu calibrate` does it: the
//! sensors put on their segments (known names, or a map), the phase
//! windows taken from the caller, the recording's own marks, or found
//! (the N-pose), the hinges for the functional method, and the
//! calibration's metadata (segments, height, N-pose window, source), so
//! that every program (the command line, the Python package) calibrates
//! a recording the same way.

use std::collections::BTreeMap;
use std::format;
use std::string::{String, ToString};
use std::vec::Vec;

use glam::Vec3;

use crate::body::world::{World, WorldError};
use crate::calib::error::{QualityError, SetupError};
use crate::calib::phase::Phase;
use crate::calib::{
    CalibError, Calibration, CalibrationOptions, Calibrator, Hinge, MetaValue, Method, Role,
};
use crate::error::Error;
use crate::formats::recording::{PhaseMark, Recording};

/// The world a recording's orientations are in, as far as a calibration
/// needs it: its up axis, or a named [`World`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WorldUp {
    /// Only the up axis (`zup`: `Vec3::Z`, `yup`: `Vec3::Y`).
    Up(Vec3),
    /// A named world ([`Calibrator::in_world`]).
    Named(World),
}

impl core::str::FromStr for WorldUp {
    type Err = WorldError;

    /// `zup`, `yup`, or a [`World`]'s name (`enu`, `nwu`, ...), any case.
    ///
    /// # Errors
    ///
    /// [`WorldError::UnknownName`](crate::world::WorldError::UnknownName)
    /// naming them all.
    fn from_str(text: &str) -> Result<Self, WorldError> {
        match text.trim().to_ascii_lowercase().as_str() {
            "zup" => Ok(Self::Up(Vec3::Z)),
            "yup" => Ok(Self::Up(Vec3::Y)),
            _ => match text.parse::<World>() {
                Ok(w) => Ok(Self::Named(w)),
                Err(WorldError::UnknownName { name, .. }) => Err(WorldError::UnknownName {
                    name,
                    known: format!(
                        "worlds are {}, zup or yup",
                        World::ALL.map(World::name).join(", ")
                    ),
                }),
                Err(e) => Err(e),
            },
        }
    }
}

/// Where a calibration's N-pose is in a recording.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum NPoseWindow {
    /// The recording's own N-pose mark, else its first second.
    #[default]
    Recorded,
    /// Found by itself ([`find_still_window`](crate::find_still_window)).
    Auto,
    /// `[start, end)`, seconds.
    Given(f64, f64),
}

impl core::str::FromStr for NPoseWindow {
    type Err = CalibError;

    /// `auto`, or `START:END` in seconds.
    ///
    /// # Errors
    ///
    /// [`SetupError::BadOption`] for anything else.
    fn from_str(text: &str) -> Result<Self, CalibError> {
        if text.trim().eq_ignore_ascii_case("auto") {
            return Ok(Self::Auto);
        }
        let (a, b) = parse_window(text, "npose")?;
        Ok(Self::Given(a, b))
    }
}

/// `START:END` seconds, `END` after `START`, both finite.
///
/// # Errors
///
/// [`SetupError::BadOption`] naming `what`.
///
/// # Example
///
/// ```
/// use mimu_calib::formats::recording::parse_window;
///
/// assert_eq!(parse_window("0.4:0.63", "npose")?, (0.4, 0.63));
/// assert!(parse_window("2:1", "npose").is_err());
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn parse_window(text: &str, what: &str) -> Result<(f64, f64), CalibError> {
    let bad = || {
        CalibError::Setup(SetupError::BadOption {
            name: what.to_string(),
            must: format!("START:END in seconds, END after START, not {text:?}"),
        })
    };
    let (a, b) = text.split_once(':').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if !(a.is_finite() && b.is_finite() && b > a) {
        return Err(bad());
    }
    Ok((a, b))
}

/// How to calibrate a recording ([`Recording::calibrate`]): what the flags
/// of `mimu calibrate` say, as a value.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct CalibrateSpec {
    /// The method.
    pub method: Method,
    /// The recording's world (default z up).
    pub world: WorldUp,
    /// The N-pose window (default the recording's mark, else the first
    /// second; found by itself for [`Method::Functional`] unless given).
    pub npose: NPoseWindow,
    /// The raise window (robust, paper), else the recording's mark.
    pub raise: Option<(f64, f64)>,
    /// The T-pose window (robust, paper), else the recording's mark.
    pub tpose: Option<(f64, f64)>,
    /// The motion window (functional; default the recording's `motion`
    /// phase, else all after the N-pose): the frames with `start < t <=
    /// end`, as a guided session's motion has them.
    pub motion: Option<(f64, f64)>,
    /// The calibrator's options (the stillness limit among them).
    pub options: CalibrationOptions,
    /// The sensors held to the stillness limit (empty: every one).
    pub still: Vec<String>,
    /// Which sensor is on which segment, else by known names
    /// ([`segment_map`](crate::skeleton::segment_map)).
    pub segments: Option<BTreeMap<String, String>>,
    /// The subject's height, metres, kept in the metadata.
    pub height_m: f32,
    /// Where the recording came from, kept in the metadata (`source`).
    pub source: Option<String>,
}

impl CalibrateSpec {
    /// `method` with every other choice at its default: z up, the
    /// recording's N-pose (found by itself for the functional method),
    /// known sensor names, 1.75 m.
    ///
    /// # Example
    ///
    /// See [`Recording::calibrate`].
    #[must_use]
    pub fn new(method: Method) -> Self {
        Self {
            method,
            world: WorldUp::Up(Vec3::Z),
            npose: if method == Method::Functional {
                NPoseWindow::Auto
            } else {
                NPoseWindow::Recorded
            },
            raise: None,
            tpose: None,
            motion: None,
            options: CalibrationOptions::default(),
            still: Vec::new(),
            segments: None,
            height_m: 1.75,
            source: None,
        }
    }
}

/// A calibration asked for as a shell takes it, before it is checked
/// ([`CalibrateSpec::from_request`]): the method by name, the windows,
/// the stillness limit and the height as given. `mimu calibrate` and the
/// Python package's `calibrate` fill one each and check it the same way.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecRequest {
    /// The method's name ([`Method::NAMES`]).
    pub method: String,
    /// The reference sensor's forward axis (the static method needs it).
    pub forward: Option<Vec3>,
    /// The world's up, by name (`zup`, `yup`, a world's name).
    pub world: String,
    /// The N-pose window, if given.
    pub npose: Option<NPoseWindow>,
    /// The raise window, if given.
    pub raise: Option<(f64, f64)>,
    /// The T-pose window, if given.
    pub tpose: Option<(f64, f64)>,
    /// The motion window, if given (the functional method's).
    pub motion: Option<(f64, f64)>,
    /// The stillness limit, degrees RMS, if given.
    pub still_limit_deg: Option<f32>,
    /// The sensors held to it (empty: every one).
    pub still: Vec<String>,
    /// The subject's height, metres.
    pub height_m: f32,
}

impl Default for SpecRequest {
    fn default() -> Self {
        Self {
            method: String::from("static"),
            forward: None,
            world: String::from("zup"),
            npose: None,
            raise: None,
            tpose: None,
            motion: None,
            still_limit_deg: None,
            still: Vec::new(),
            height_m: 1.75,
        }
    }
}

/// What [`CalibrateSpec::from_request`] refuses, by the option at fault
/// ([`SpecError::option`]); [`SpecError::text`] says it in a shell's
/// spelling of its options.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SpecError {
    /// No method of that name.
    UnknownMethod {
        /// The name given.
        name: String,
    },
    /// The static method without a forward axis.
    NeedsForward,
    /// A motion window for a method other than the functional one.
    MotionNotFunctional,
    /// A stillness limit that is not degrees above 0.
    StillLimit {
        /// The value given.
        got: f32,
    },
    /// A height that is not metres above 0.
    Height {
        /// The value given.
        got: f32,
    },
    /// No world of that name.
    World {
        /// Why: the world's own error (also the [`source`](core::error::Error::source)).
        error: WorldError,
    },
}

impl SpecError {
    /// The option at fault: `method`, `forward`, `motion`, `still_limit`,
    /// `height` or `world`.
    ///
    /// # Example
    ///
    /// See [`CalibrateSpec::from_request`].
    #[must_use]
    pub fn option(&self) -> &'static str {
        match self {
            Self::UnknownMethod { .. } => "method",
            Self::NeedsForward => "forward",
            Self::MotionNotFunctional => "motion",
            Self::StillLimit { .. } => "still_limit",
            Self::Height { .. } => "height",
            Self::World { .. } => "world",
        }
    }

    /// The refusal in words, each option named by `spell` (`--still-limit`
    /// on a command line, `still_limit` in Python).
    ///
    /// # Example
    ///
    /// See [`CalibrateSpec::from_request`].
    #[must_use]
    pub fn text(&self, spell: impl Fn(&str) -> String) -> String {
        match self {
            Self::UnknownMethod { name } => format!(
                "{} takes {}, not {name:?}",
                spell("method"),
                Method::NAMES.join(", ")
            ),
            Self::NeedsForward => format!(
                "{} static needs {}: the reference sensor's axis that points forward (+x, -z, ...)",
                spell("method"),
                spell("forward")
            ),
            Self::MotionNotFunctional => {
                format!("{} is for {} functional", spell("motion"), spell("method"))
            }
            Self::StillLimit { got } => {
                format!("{} takes degrees above 0, not {got}", spell("still_limit"))
            }
            Self::Height { got } => format!("{} takes metres above 0, not {got}", spell("height")),
            Self::World { error } => format!("{}: {error}", spell("world")),
        }
    }
}

impl core::fmt::Display for SpecError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.text(|o| String::from(o)))
    }
}

impl std::error::Error for SpecError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::World { error } => Some(error),
            _ => None,
        }
    }
}

impl CalibrateSpec {
    /// The spec `request` asks for, every option checked: the method by
    /// name (the static one with its forward axis), a motion window only
    /// for the functional method, a stillness limit and a height above 0,
    /// a known world. The stillness limit also lowers the warning's to it.
    ///
    /// # Errors
    ///
    /// [`SpecError`], naming the option at fault.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::recording::{CalibrateSpec, SpecError, SpecRequest};
    ///
    /// let asked = SpecRequest { method: "robust".into(), motion: Some((2.0, 9.0)), ..SpecRequest::default() };
    /// let e = CalibrateSpec::from_request(&asked).unwrap_err();
    /// assert_eq!((e.option(), e.clone()), ("motion", SpecError::MotionNotFunctional));
    /// assert_eq!(e.text(|o| format!("--{}", o.replace('_', "-"))), "--motion is for --method functional");
    /// let spec = CalibrateSpec::from_request(&SpecRequest { method: "functional".into(), ..asked })?;
    /// assert_eq!(spec.motion, Some((2.0, 9.0)));
    /// # Ok::<(), SpecError>(())
    /// ```
    pub fn from_request(request: &SpecRequest) -> Result<Self, SpecError> {
        let method = Method::from_name(&request.method, request.forward).map_err(|e| match e {
            CalibError::Setup(SetupError::NoForwardAxis) => SpecError::NeedsForward,
            _ => SpecError::UnknownMethod {
                name: request.method.trim().to_ascii_lowercase(),
            },
        })?;
        let mut spec = Self::new(method);
        spec.world = request
            .world
            .parse::<WorldUp>()
            .map_err(|error| SpecError::World { error })?;
        if request.motion.is_some() && method != Method::Functional {
            return Err(SpecError::MotionNotFunctional);
        }
        if let Some(limit) = request.still_limit_deg {
            if !(limit.is_finite() && limit > 0.0) {
                return Err(SpecError::StillLimit { got: limit });
            }
            spec.options.max_still_rms_deg = limit;
            spec.options.warn_still_rms_deg = spec.options.warn_still_rms_deg.min(limit);
        }
        let height = request.height_m;
        if !(height.is_finite() && height > 0.0) {
            return Err(SpecError::Height { got: height });
        }
        if let Some(w) = request.npose {
            spec.npose = w;
        }
        spec.raise = request.raise;
        spec.tpose = request.tpose;
        spec.motion = request.motion;
        spec.still.clone_from(&request.still);
        spec.height_m = height;
        Ok(spec)
    }
}

/// A calibrated recording: the calibration, which sensor is on which
/// segment, the windows used, and what a person should be told.
#[derive(Debug, Clone)]
pub struct Calibrated {
    /// The calibration (its report, its metadata: `segments`, `height_m`,
    /// `npose_start_s`, `npose_end_s`, `source`).
    pub calibration: Calibration,
    /// Sensor name to segment name.
    pub segments: BTreeMap<String, String>,
    /// The phase windows the calibration used.
    pub phases: Vec<PhaseMark>,
    /// What was chosen without being asked (the N-pose found, or taken as
    /// the first second), a line each.
    pub notes: Vec<String>,
}

/// The knees and elbows whose both segments are sensed, by sensor name:
/// (parent, child, which).
fn hinges(segments: &BTreeMap<String, String>) -> Vec<(String, String, Hinge)> {
    let sensor_on = |segment: &str| {
        segments
            .iter()
            .find(|(_, s)| s.as_str() == segment)
            .map(|(name, _)| name.clone())
    };
    [
        ("r_thigh", "r_shank", Hinge::Knee),
        ("l_thigh", "l_shank", Hinge::Knee),
        ("r_upper_arm", "r_forearm", Hinge::Elbow),
        ("l_upper_arm", "l_forearm", Hinge::Elbow),
    ]
    .into_iter()
    .filter_map(|(p, c, h)| Some((sensor_on(p)?, sensor_on(c)?, h)))
    .collect()
}

impl Recording {
    /// Calibrates this recording by `spec`, as `mimu calibrate` does:
    /// every sensor on its segment (the spec's map, else known names; the
    /// pelvis sensor the reference, the upper arms' the arms for the
    /// methods that use them), the windows (the spec's, else the
    /// recording's marks; the N-pose found by itself with
    /// [`NPoseWindow::Auto`], else the first second), the hinges of the
    /// functional method from the segments, then
    /// [`Calibrator::finish`], with the metadata that `angles`, `bvh` and
    /// `--heading joints` read.
    ///
    /// # Errors
    ///
    /// [`SkeletonError::NoPelvisSensor`](crate::skeleton::SkeletonError::NoPelvisSensor)
    /// when no sensor is known to be on the pelvis;
    /// [`QualityError::EmptyPhase`] for a window the method needs that was
    /// neither given nor marked, or that holds no frames (the functional
    /// method's motion included, as the N-pose's phase); whatever
    /// [`find_still_window`](crate::find_still_window),
    /// [`Calibrator::set_still_checked`], the replay and
    /// [`Calibrator::finish`] refuse.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::recording::{CalibrateSpec, Recording};
    /// use mimu_calib::sim::{Session, SessionConfig, SEGMENT_NAMES};
    /// use mimu_calib::{Method, Vec3};
    ///
    /// let s = Session::generate(&SessionConfig { up_glob: Vec3::Z, ..SessionConfig::default() });
    /// let recording = Recording {
    ///     sensors: SEGMENT_NAMES.iter().map(|n| n.to_string()).collect(),
    ///     frames: (0..s.n_frames()).map(|k| (k as f64 / 100.0, s.frame(k).to_vec())).collect(),
    ///     ..Recording::default()
    /// };
    /// let forward = s.truth.seg_from_sensor[0].conjugate() * Vec3::X;
    /// let mut spec = CalibrateSpec::new(Method::Static { forward_in_reference: forward });
    /// spec.npose = "0:1".parse()?;
    /// let done = recording.calibrate(&spec)?;
    /// assert_eq!(done.segments["r_shank"], "r_shank");
    /// assert!(done.calibration.report().is_clean());
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn calibrate(&self, spec: &CalibrateSpec) -> Result<Calibrated, Error> {
        let segments = match &spec.segments {
            Some(m) => m.clone(),
            None => crate::body::skeleton::segment_map(&self.sensors, None)?,
        };
        let mut calibrator = match spec.world {
            WorldUp::Up(up) => Calibrator::new(up, spec.options),
            WorldUp::Named(w) => Calibrator::in_world(w, spec.options)?,
        };
        let arms = spec.method.uses_arms();
        for name in &self.sensors {
            let role = segments
                .get(name)
                .map_or(Role::Segment, |segment| Role::for_segment(segment, arms));
            calibrator.add_sensor(name, role)?;
        }
        let still: Vec<&str> = spec
            .still
            .iter()
            .map(|s| s.trim())
            .filter(|s| !s.is_empty())
            .collect();
        calibrator.set_still_checked(&still)?;
        let mut notes = Vec::new();
        let phases = self.calibration_windows(spec, &mut notes)?;
        self.replay_windows_into(&phases, &mut calibrator)?;
        if spec.method == Method::Functional {
            for (parent, child, hinge) in hinges(&segments) {
                calibrator.add_hinge(&parent, &child, hinge)?;
            }
            let after = phases
                .iter()
                .find(|m| m.phase == Some(Phase::NPose))
                .map_or(f64::NEG_INFINITY, |m| m.end_s);
            // given, else the recording's (a guided session's `motion`),
            // else all after the N-pose
            let marked = self
                .phases
                .iter()
                .find(|m| m.phase == Some(Phase::Motion))
                .map(|m| (m.start_s, m.end_s));
            let (a, b) = spec.motion.or(marked).unwrap_or((after, f64::INFINITY));
            let order = self.order_of(&calibrator.sensor_names().collect::<Vec<_>>())?;
            let mut frame = Vec::with_capacity(order.len());
            let mut pushed = 0usize;
            for (t, recorded) in &self.frames {
                if *t > a && *t <= b {
                    frame.clear();
                    frame.extend(order.iter().map(|&i| recorded[i]));
                    calibrator.push_motion(&frame)?;
                    pushed += 1;
                }
            }
            if pushed == 0 {
                return Err(CalibError::Setup(SetupError::BadOption {
                    name: "motion".into(),
                    must: format!("a window with frames in it; {a:.2} to {b:.2} s has none"),
                })
                .into());
            }
        }
        let mut calibration = calibrator.finish(spec.method)?;
        let meta = calibration.metadata_mut();
        meta.insert(
            "segments".into(),
            MetaValue::Map(
                segments
                    .iter()
                    .map(|(k, v)| (k.clone(), MetaValue::Text(v.clone())))
                    .collect(),
            ),
        );
        meta.insert(
            "height_m".into(),
            MetaValue::Number(f64::from(spec.height_m)),
        );
        if let Some(npose) = phases.iter().find(|m| m.phase == Some(Phase::NPose)) {
            meta.insert("npose_start_s".into(), MetaValue::Number(npose.start_s));
            meta.insert("npose_end_s".into(), MetaValue::Number(npose.end_s));
        }
        if let Some(source) = &spec.source {
            meta.insert("source".into(), MetaValue::Text(source.clone()));
        }
        Ok(Calibrated {
            calibration,
            segments,
            phases,
            notes,
        })
    }

    /// The phase windows [`Recording::calibrate`] takes for `spec`: given,
    /// else marked; the N-pose found by itself or the first second, with a
    /// note saying so in `notes`.
    ///
    /// # Errors
    ///
    /// [`QualityError::EmptyPhase`] for a raise or T-pose window the method
    /// needs and neither `spec` nor the recording has; whatever
    /// [`find_still_window`](crate::find_still_window) refuses.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::recording::{CalibrateSpec, Recording};
    /// use mimu_calib::{Method, Phase, Quat, Vec3};
    ///
    /// let r = Recording {
    ///     sensors: vec!["pelvis".into()],
    ///     frames: (0..300).map(|k| (f64::from(k) * 0.01, vec![Quat::IDENTITY])).collect(),
    ///     ..Recording::default()
    /// };
    /// let mut notes = Vec::new();
    /// let w = r.calibration_windows(&CalibrateSpec::new(Method::Functional), &mut notes)?;
    /// assert_eq!((w[0].phase, w[0].start_s), (Some(Phase::NPose), 0.0));
    /// assert!(notes[0].starts_with("N-pose auto"));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn calibration_windows(
        &self,
        spec: &CalibrateSpec,
        notes: &mut Vec<String>,
    ) -> Result<Vec<PhaseMark>, Error> {
        let recorded = |phase: Phase| self.phases.iter().find(|m| m.phase == Some(phase));
        let mut out = Vec::new();
        let npose = match spec.npose {
            NPoseWindow::Given(a, b) => PhaseMark::of(Phase::NPose, a, b),
            NPoseWindow::Auto => {
                let found = crate::calib::find_still_window(
                    &self.frames,
                    &self.sensors,
                    &[],
                    &spec.options,
                )?;
                notes.push(format!(
                    "N-pose auto: {:.2}:{:.2} s (every sensor within {} deg of its mean)",
                    found.start_s, found.end_s, spec.options.npose_band_deg
                ));
                PhaseMark::of(Phase::NPose, found.start_s, found.end_s)
            }
            NPoseWindow::Recorded => match recorded(Phase::NPose) {
                Some(mark) => *mark,
                None => {
                    let t0 = self.frames.first().map_or(0.0, |f| f.0);
                    notes.push(format!(
                        "the N-pose window is the first second ({t0:.2} to {:.2} s); give the N-pose window (--npose START:END) to change it",
                        t0 + 1.0
                    ));
                    PhaseMark::of(Phase::NPose, t0, t0 + 1.0)
                }
            },
        };
        out.push(npose);
        for (phase, given) in [(Phase::Raise, spec.raise), (Phase::TPose, spec.tpose)] {
            match (given, recorded(phase)) {
                (Some((a, b)), _) => out.push(PhaseMark::of(phase, a, b)),
                (None, Some(mark)) => out.push(*mark),
                (None, None) if spec.method.uses_arms() => {
                    return Err(CalibError::Quality(QualityError::EmptyPhase { phase }).into());
                }
                (None, None) => {}
            }
        }
        Ok(out)
    }
}
