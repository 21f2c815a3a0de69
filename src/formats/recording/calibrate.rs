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

use crate::error::Error;
use crate::formats::recording::{PhaseMark, Recording};
use crate::world::World;
use crate::{
    CalibError, Calibration, CalibrationOptions, Calibrator, Hinge, MetaValue, Method, Phase, Role,
};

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
    type Err = Error;

    /// `zup`, `yup`, or a [`World`]'s name (`enu`, `nwu`, ...), any case.
    ///
    /// # Errors
    ///
    /// [`WorldError::UnknownName`](crate::world::WorldError::UnknownName)
    /// naming them all.
    fn from_str(text: &str) -> Result<Self, Error> {
        match text.trim().to_ascii_lowercase().as_str() {
            "zup" => Ok(Self::Up(Vec3::Z)),
            "yup" => Ok(Self::Up(Vec3::Y)),
            _ => match text.parse::<World>() {
                Ok(w) => Ok(Self::Named(w)),
                Err(crate::world::WorldError::UnknownName { name, .. }) => {
                    Err(Error::World(crate::world::WorldError::UnknownName {
                        name,
                        known: format!(
                            "worlds are {}, zup or yup",
                            World::ALL.map(World::name).join(", ")
                        ),
                    }))
                }
                Err(e) => Err(e.into()),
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
    type Err = Error;

    /// `auto`, or `START:END` in seconds.
    ///
    /// # Errors
    ///
    /// [`CalibError::BadOption`] for anything else.
    fn from_str(text: &str) -> Result<Self, Error> {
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
/// [`CalibError::BadOption`] naming `what`.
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
pub fn parse_window(text: &str, what: &str) -> Result<(f64, f64), Error> {
    let bad = || {
        Error::Calib(CalibError::BadOption {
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
    /// The motion window (functional; default all after the N-pose).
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
    /// [`CalibError::EmptyPhase`] for a window the method needs that was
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
            None => crate::skeleton::segment_map(&self.sensors, None)?,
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
            let (a, b) = spec.motion.unwrap_or((after, f64::INFINITY));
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
                return Err(CalibError::BadOption {
                    name: "motion".into(),
                    must: format!("a window with frames in it; {a:.2} to {b:.2} s has none"),
                }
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
    /// [`CalibError::EmptyPhase`] for a raise or T-pose window the method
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
                let found =
                    crate::find_still_window(&self.frames, &self.sensors, &[], &spec.options)?;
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
                    return Err(CalibError::EmptyPhase { phase }.into());
                }
                (None, None) => {}
            }
        }
        Ok(out)
    }
}
