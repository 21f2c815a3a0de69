//! The saved form of a [`Calibration`] (feature `serde`), and its checks on
//! load.

use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;

use glam::{Quat, Vec3};

use crate::calibrate::{CalibratedSensor, Calibration, FORMAT_VERSION, Role};
use crate::error::Error;
use crate::report::CalibrationReport;
use crate::rotation::{canonical, check_quat, check_unit_vec3};

/// One sensor as saved: `body_from_sensor` is not saved, as (3.10) gives
/// it from the two rotations that are.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SavedSensor {
    name: String,
    role: Role,
    seg_from_body_n: Quat,
    seg_from_sensor: Quat,
}

/// A calibration as saved. Every field is required.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SavedCalibration {
    format_version: u32,
    up_glob: Vec3,
    glob_from_body_n: Quat,
    reference: String,
    sensors: Vec<SavedSensor>,
    report: CalibrationReport,
}

impl From<Calibration> for SavedCalibration {
    fn from(c: Calibration) -> Self {
        Self {
            format_version: FORMAT_VERSION,
            up_glob: c.up_glob,
            glob_from_body_n: c.glob_from_body_n,
            reference: c.sensors[c.reference].name.clone(),
            sensors: c
                .sensors
                .into_iter()
                .map(|s| SavedSensor {
                    name: s.name,
                    role: s.role,
                    seg_from_body_n: s.seg_from_body_n,
                    seg_from_sensor: s.seg_from_sensor,
                })
                .collect(),
            report: c.report,
        }
    }
}

fn saved_quat(what: impl FnOnce() -> String, q: Quat) -> Result<Quat, Error> {
    check_quat(q).map_err(|fault| Error::BadSavedValue {
        what: what(),
        fault,
    })
}

impl TryFrom<SavedCalibration> for Calibration {
    type Error = Error;

    fn try_from(s: SavedCalibration) -> Result<Self, Error> {
        if s.format_version != FORMAT_VERSION {
            return Err(Error::UnsupportedFormatVersion {
                found: s.format_version,
                supported: FORMAT_VERSION,
            });
        }
        let up_glob = check_unit_vec3(s.up_glob).map_err(|fault| Error::BadSavedValue {
            what: "up_glob".into(),
            fault,
        })?;
        let glob_from_body_n = saved_quat(|| "glob_from_body_n".into(), s.glob_from_body_n)?;
        let mut sensors: Vec<CalibratedSensor> = Vec::with_capacity(s.sensors.len());
        let mut reference = None;
        for saved in s.sensors {
            if sensors.iter().any(|c| c.name == saved.name) {
                return Err(Error::DuplicateSensor { name: saved.name });
            }
            if saved.role == Role::Reference {
                if reference.is_some() {
                    return Err(Error::DuplicateReference { name: saved.name });
                }
                reference = Some(sensors.len());
            }
            let name = saved.name;
            let seg_from_body_n = saved_quat(
                || format!("sensor {name:?} seg_from_body_n"),
                saved.seg_from_body_n,
            )?;
            let seg_from_sensor = saved_quat(
                || format!("sensor {name:?} seg_from_sensor"),
                saved.seg_from_sensor,
            )?;
            // (3.10) solved for body_from_sensor.
            let body_from_sensor = canonical(seg_from_body_n.conjugate() * seg_from_sensor);
            sensors.push(CalibratedSensor {
                name,
                role: saved.role,
                seg_from_body_n,
                body_from_sensor,
                seg_from_sensor,
            });
        }
        let reference = match reference {
            Some(r) if sensors[r].name == s.reference => r,
            _ => return Err(Error::NoReference),
        };
        Ok(Self::new(
            up_glob,
            glob_from_body_n,
            reference,
            sensors,
            s.report,
        ))
    }
}
