//! The static method: the N-pose window only; the heading from the
//! reference sensor's axis that points forward (OpenSim IMU Placer's
//! method).

use alloc::vec::Vec;

use crate::calib::calibrator::{Start, body_offsets};
use crate::calib::error::{CalibError, SetupError};
use crate::calib::formulas::body_frame_with_min;
use crate::calib::method::MethodInfo;
use crate::calib::report::CalibrationReport;
use crate::calib::{Calibration, Calibrator, Method};
use crate::math::rotation::{elevation_rad, try_unit_vec3};

/// The method's name, its report's description, what it needs.
pub(crate) const INFO: MethodInfo = MethodInfo {
    name: "static",
    description: "static (heading from the reference sensor's axis)",
    uses_arms: false,
};

impl Calibrator {
    pub(crate) fn finish_static(&self, start: &Start) -> Result<Calibration, CalibError> {
        let (up_glob, reference) = (start.up_glob, start.reference);
        let Method::Static {
            forward_in_reference,
        } = start.method
        else {
            return Err(SetupError::NoForwardAxis.into());
        };
        let forward_in_reference = try_unit_vec3(forward_in_reference)?;
        let mut warnings = Vec::new();
        let (n_means, sensor_reports) = self.npose_means(&mut warnings)?;
        let forward_glob = n_means[reference] * forward_in_reference;
        let glob_from_body_n = body_frame_with_min(
            forward_glob,
            up_glob,
            self.options.min_forward_from_vertical_deg,
        )?;
        let body_from_sensor = body_offsets(glob_from_body_n, &n_means);
        let report = CalibrationReport {
            method: Method::Static {
                forward_in_reference,
            },
            sensors: sensor_reports,
            arms: Vec::new(),
            arm_disagreement_deg: None,
            trunk_turn_deg: None,
            forward_elevation_deg: elevation_rad(forward_glob, up_glob).to_degrees(),
            warnings,
            up_checked_deg: None,
            hinges: Vec::new(),
            headings: self.options.sensor_headings,
            heading_spread_deg: None,
        };
        Ok(self.calibration(
            up_glob,
            reference,
            glob_from_body_n,
            &body_from_sensor,
            report,
        ))
    }
}
