//! The saved form of a [`Calibration`] (feature `serde`), and its checks on
//! load. The layout is documented on [`Calibration`]; [`FORMAT_VERSION`] 2
//! writes quaternions as `{"w", "x", "y", "z"}` objects and vectors as
//! `{"x", "y", "z"}`, so that nobody can misread their order; version 1
//! files (`[x, y, z, w]` arrays, glam's serde) still load.

use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

use glam::{Quat, Vec3};
use serde::de::{self, MapAccess, SeqAccess, Visitor};
use serde::ser::SerializeStruct;

use crate::calib::calibration::CalibratedSensor;
use crate::calib::calibration::{check_up, checked_sensors};
use crate::calib::error::{CalibError, SavedError};
use crate::calib::options::{HeadingSource, MountingHeading, SensorId};
use crate::calib::report::CalibrationReport;
use crate::calib::{Calibration, FORMAT_VERSION, Metadata, Role};
use crate::math::rotation::{check_quat, check_unit_vec3};

/// How a value was written in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Form {
    /// Named components, version 2.
    Named,
    /// A bare array, version 1.
    Array,
}

/// A quaternion as saved: `{"w", "x", "y", "z"}`, or (version 1)
/// `[x, y, z, w]`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SavedQuat {
    q: Quat,
    form: Form,
}

/// A vector as saved: `{"x", "y", "z"}`, or (version 1) `[x, y, z]`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SavedVec3 {
    v: Vec3,
    form: Form,
}

impl From<Quat> for SavedQuat {
    fn from(q: Quat) -> Self {
        Self {
            q,
            form: Form::Named,
        }
    }
}

impl From<Vec3> for SavedVec3 {
    fn from(v: Vec3) -> Self {
        Self {
            v,
            form: Form::Named,
        }
    }
}

impl serde::Serialize for SavedQuat {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut st = s.serialize_struct("Quat", 4)?;
        st.serialize_field("w", &self.q.w)?;
        st.serialize_field("x", &self.q.x)?;
        st.serialize_field("y", &self.q.y)?;
        st.serialize_field("z", &self.q.z)?;
        st.end()
    }
}

impl serde::Serialize for SavedVec3 {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut st = s.serialize_struct("Vec3", 3)?;
        st.serialize_field("x", &self.v.x)?;
        st.serialize_field("y", &self.v.y)?;
        st.serialize_field("z", &self.v.z)?;
        st.end()
    }
}

/// Reads `names.len()` components, by name from a map (each exactly once,
/// no other) or in `array_order` from a sequence; returns them in `names`
/// order.
struct Components<const N: usize> {
    names: [&'static str; N],
    /// For a sequence: which of `names` each element is.
    array_order: [usize; N],
}

impl<'de, const N: usize> Visitor<'de> for Components<N> {
    type Value = ([f32; N], Form);

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "an object with the fields {}", self.names.join(", "))
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut got: [Option<f32>; N] = [None; N];
        while let Some(key) = map.next_key::<String>()? {
            let Some(i) = self.names.iter().position(|n| *n == key) else {
                return Err(de::Error::unknown_field(&key, &[]));
            };
            if got[i].is_some() {
                return Err(de::Error::custom(format!("duplicate field `{key}`")));
            }
            got[i] = Some(map.next_value()?);
        }
        let mut out = [0.0; N];
        for (i, v) in got.iter().enumerate() {
            out[i] = v.ok_or_else(|| de::Error::missing_field(self.names[i]))?;
        }
        Ok((out, Form::Named))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut out = [0.0; N];
        for k in 0..N {
            let v: f32 = seq
                .next_element()?
                .ok_or_else(|| de::Error::invalid_length(k, &self))?;
            out[self.array_order[k]] = v;
        }
        if seq.next_element::<f32>()?.is_some() {
            return Err(de::Error::invalid_length(N + 1, &self));
        }
        Ok((out, Form::Array))
    }
}

impl<'de> serde::Deserialize<'de> for SavedQuat {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        // version 1 arrays are glam's order, x y z w
        let ([w, x, y, z], form) = d.deserialize_any(Components {
            names: ["w", "x", "y", "z"],
            array_order: [1, 2, 3, 0],
        })?;
        Ok(Self {
            q: Quat::from_xyzw(x, y, z, w),
            form,
        })
    }
}

impl<'de> serde::Deserialize<'de> for SavedVec3 {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let ([x, y, z], form) = d.deserialize_any(Components {
            names: ["x", "y", "z"],
            array_order: [0, 1, 2],
        })?;
        Ok(Self {
            v: Vec3::new(x, y, z),
            form,
        })
    }
}

/// One sensor as saved: `body_from_sensor` is not saved, as (3.10) gives
/// it from the two rotations that are.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SavedSensor {
    name: String,
    role: Role,
    seg_from_body_n: SavedQuat,
    seg_from_sensor: SavedQuat,
    /// Whose heading the mounting holds; absent for the body's.
    #[serde(default, skip_serializing_if = "is_body")]
    mounting_heading: MountingHeading,
}

fn is_body(h: &MountingHeading) -> bool {
    *h == MountingHeading::Body
}

/// One of the sensors whose worlds the body's heading came from.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SavedWeight {
    sensor: String,
    weight: f32,
    #[serde(default, skip_serializing_if = "is_zero")]
    offset_deg: f32,
}

#[allow(clippy::trivially_copy_pass_by_ref)]
fn is_zero(x: &f32) -> bool {
    *x == 0.0
}

/// A calibration as saved.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SavedCalibration {
    format_version: u32,
    up_glob: SavedVec3,
    glob_from_body_n: SavedQuat,
    reference: String,
    sensors: Vec<SavedSensor>,
    /// Absent for the reference's world alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    body_heading_from: Option<Vec<SavedWeight>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    report: Option<CalibrationReport>,
    #[serde(default, skip_serializing_if = "Metadata::is_empty")]
    metadata: Metadata,
}

// `Calibration` is saved and loaded as the document: its serde impls, by
// way of `SavedCalibration` (what `#[serde(into, try_from)]` would write,
// kept here so that the calibration does not import its saved form).
impl serde::Serialize for Calibration {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        SavedCalibration::from(self.clone()).serialize(serializer)
    }
}

impl<'de> serde::Deserialize<'de> for Calibration {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let saved = SavedCalibration::deserialize(deserializer)?;
        Self::try_from(saved).map_err(de::Error::custom)
    }
}

impl From<Calibration> for SavedCalibration {
    fn from(c: Calibration) -> Self {
        let body_heading_from = (c.body_heading_from[..] != [HeadingSource::only(c.reference)])
            .then(|| {
                c.body_heading_from
                    .iter()
                    .map(|h| SavedWeight {
                        sensor: c.sensors[h.sensor.0].name.clone(),
                        weight: h.weight,
                        offset_deg: h.offset_deg,
                    })
                    .collect()
            });
        Self {
            format_version: FORMAT_VERSION,
            body_heading_from,
            up_glob: c.up_glob.into(),
            glob_from_body_n: c.glob_from_body_n.into(),
            reference: c.sensors[c.reference].name.clone(),
            sensors: c
                .sensors
                .into_iter()
                .map(|s| SavedSensor {
                    name: s.name,
                    role: s.role,
                    seg_from_body_n: s.seg_from_body_n.into(),
                    seg_from_sensor: s.seg_from_sensor.into(),
                    mounting_heading: s.heading,
                })
                .collect(),
            report: c.measured.then_some(c.report),
            metadata: c.metadata,
        }
    }
}

fn bad(reason: impl Into<String>) -> CalibError {
    CalibError::Saved(SavedError::Inconsistent {
        reason: reason.into(),
    })
}

fn saved_quat(what: impl Fn() -> String, q: SavedQuat, version: u32) -> Result<Quat, CalibError> {
    check_form(&what, q.form, version)?;
    check_quat(q.q).map_err(|fault| {
        CalibError::Saved(SavedError::BadValue {
            what: what(),
            fault,
        })
    })
}

/// Version 2 writes named components: a bare array there is refused, so
/// that `[1, 0, 0, 0]` written by hand cannot be read in the wrong order.
fn check_form(what: &impl Fn() -> String, form: Form, version: u32) -> Result<(), CalibError> {
    match (version, form) {
        (1, Form::Named) | (2.., Form::Array) => Err(bad(format!(
            "{}: format version {version} writes {}",
            what(),
            if version == 1 {
                "arrays [x, y, z, w]"
            } else {
                "objects {\"w\": .., \"x\": .., \"y\": .., \"z\": ..}"
            }
        ))),
        _ => Ok(()),
    }
}

impl TryFrom<SavedCalibration> for Calibration {
    type Error = CalibError;

    fn try_from(s: SavedCalibration) -> Result<Self, CalibError> {
        let version = s.format_version;
        if !(1..=FORMAT_VERSION).contains(&version) {
            return Err(CalibError::Saved(SavedError::UnsupportedFormatVersion {
                found: version,
                supported: FORMAT_VERSION,
            }));
        }
        check_form(&|| String::from("up_glob"), s.up_glob.form, version)?;
        let up_glob = check_unit_vec3(s.up_glob.v).map_err(|fault| {
            CalibError::Saved(SavedError::BadValue {
                what: "up_glob".into(),
                fault,
            })
        })?;
        let glob_from_body_n =
            saved_quat(|| "glob_from_body_n".into(), s.glob_from_body_n, version)?;
        check_up(up_glob, glob_from_body_n).map_err(SavedError::Parts)?;
        let mut sensors = Vec::with_capacity(s.sensors.len());
        let mut headings = Vec::with_capacity(s.sensors.len());
        for saved in s.sensors {
            let name = saved.name;
            let seg_from_body_n = saved_quat(
                || format!("sensor {name:?} seg_from_body_n"),
                saved.seg_from_body_n,
                version,
            )?;
            let seg_from_sensor = saved_quat(
                || format!("sensor {name:?} seg_from_sensor"),
                saved.seg_from_sensor,
                version,
            )?;
            headings.push(saved.mounting_heading);
            sensors.push((name, saved.role, seg_from_body_n, seg_from_sensor));
        }
        let (reference, mut sensors) =
            checked_sensors(&s.reference, sensors).map_err(SavedError::Parts)?;
        for (sensor, heading) in sensors.iter_mut().zip(headings) {
            sensor.heading = heading;
        }
        let body_heading_from = match s.body_heading_from {
            None => alloc::vec![HeadingSource::only(reference)],
            Some(weights) => checked_weights(&sensors, weights)?,
        };
        let report = match s.report {
            Some(report) => {
                report.check_matches(&sensors).map_err(bad)?;
                Some(report)
            }
            None if version == 1 => return Err(bad("format version 1 needs its \"report\"")),
            None => None,
        };
        let mut cal = match report {
            Some(report) => Self::new(up_glob, glob_from_body_n, reference, sensors, report),
            None => Self::imported(up_glob, glob_from_body_n, reference, sensors),
        };
        cal.metadata = s.metadata;
        cal.body_heading_from = body_heading_from;
        Ok(cal)
    }
}

/// `body_heading_from` as saved, checked: known sensors, each once, finite
/// positive weights summing to 1.
fn checked_weights(
    sensors: &[CalibratedSensor],
    weights: Vec<SavedWeight>,
) -> Result<Vec<HeadingSource>, CalibError> {
    if weights.is_empty() {
        return Err(bad("body_heading_from: no sensor"));
    }
    let mut out: Vec<HeadingSource> = Vec::with_capacity(weights.len());
    for w in weights {
        let i = sensors
            .iter()
            .position(|s| s.name == w.sensor)
            .ok_or_else(|| bad(format!("body_heading_from: no sensor {:?}", w.sensor)))?;
        if out.iter().any(|h| h.sensor.0 == i) {
            return Err(bad(format!("body_heading_from: {:?} twice", w.sensor)));
        }
        if !(w.weight.is_finite() && w.weight > 0.0 && w.weight <= 1.0) {
            return Err(bad(format!(
                "body_heading_from: {:?} has weight {}, not in 0 to 1",
                w.sensor, w.weight
            )));
        }
        if !(w.offset_deg.is_finite() && w.offset_deg.abs() <= 180.0) {
            return Err(bad(format!(
                "body_heading_from: {:?} has offset {} deg, not within a half turn",
                w.sensor, w.offset_deg
            )));
        }
        out.push(HeadingSource {
            sensor: SensorId(i),
            weight: w.weight,
            offset_deg: w.offset_deg,
        });
    }
    let sum: f32 = out.iter().map(|h| h.weight).sum();
    if !((sum - 1.0).abs() <= 1e-3) {
        return Err(bad(format!(
            "body_heading_from: weights sum to {sum}, not 1"
        )));
    }
    Ok(out)
}

#[cfg(feature = "json")]
impl Calibration {
    /// Loads a saved calibration from JSON (feature `json`): the layout
    /// documented on [`Calibration`], version 1 or 2, every part checked.
    ///
    /// # Errors
    ///
    /// [`SavedError::Syntax`] (with the line and column) for text that is
    /// not JSON of the right shape: a missing or unknown field, a wrong
    /// type; then the crate's own variants for what does not fit:
    /// [`SavedError::UnsupportedFormatVersion`], [`SavedError::BadValue`],
    /// [`SavedError::Inconsistent`], and [`SavedError::Parts`] for what
    /// [`Calibration::from_offsets`] would refuse ([`SetupError::DuplicateSensor`](crate::SetupError::DuplicateSensor),
    /// [`SetupError::DuplicateReference`](crate::SetupError::DuplicateReference), [`SetupError::NoReference`](crate::SetupError::NoReference),
    /// [`SetupError::Inconsistent`](crate::SetupError::Inconsistent)). Each is a [`CalibError::Saved`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibError, Calibration, SavedError};
    ///
    /// let text = r#"{"format_version": 2, "up_glob": {"x": 0, "y": 1, "z": 0},
    ///   "glob_from_body_n": {"w": 1, "x": 0, "y": 0, "z": 0}, "reference": "pelvis",
    ///   "sensors": [{"name": "pelvis", "role": "Reference",
    ///                "seg_from_body_n": {"w": 1, "x": 0, "y": 0, "z": 0},
    ///                "seg_from_sensor": {"w": 0.6, "x": 0.8, "y": 0, "z": 0}}],
    ///   "metadata": {"subject": "S01", "height_m": 1.75}}"#;
    /// let cal = Calibration::from_json(text)?; // written by hand: no report
    /// assert_eq!(cal.sensors()[0].seg_from_sensor.x, 0.8);
    /// let typo = text.replace("\"sensors\"", "\"sensers\"");
    /// assert!(matches!(Calibration::from_json(&typo), Err(CalibError::Saved(SavedError::Syntax { line: 3, .. }))));
    /// # Ok::<(), CalibError>(())
    /// ```
    pub fn from_json(text: &str) -> Result<Self, CalibError> {
        let saved: SavedCalibration = serde_json::from_str(text).map_err(|e| {
            let full = alloc::string::ToString::to_string(&e);
            let reason = full
                .rfind(" at line ")
                .map_or(full.as_str(), |at| &full[..at])
                .into();
            CalibError::Saved(SavedError::Syntax {
                line: e.line(),
                column: e.column(),
                reason,
            })
        })?;
        Self::try_from(saved)
    }

    /// The calibration as JSON (feature `json`), pretty-printed, in the
    /// layout of [`FORMAT_VERSION`]: what [`Calibration::from_json`] loads.
    ///
    /// # Errors
    ///
    /// [`SavedError::Inconsistent`] if the serialiser fails (it does not
    /// for a calibration of this crate).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Calibration, CalibrationOptions, Method, sim::{Session, SessionConfig}};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let cal = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let text = cal.to_json()?;
    /// assert!(text.contains("\"w\":")); // quaternions by name, w first
    /// assert_eq!(Calibration::from_json(&text)?, cal);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn to_json(&self) -> Result<String, CalibError> {
        serde_json::to_string_pretty(&SavedCalibration::from(self.clone()))
            .map_err(|e| bad(alloc::string::ToString::to_string(&e)))
    }
}
