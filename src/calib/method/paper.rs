//! The paper's method: single samples of the N-pose and T-pose, one arm,
//! formulas (3.1)-(3.10) as the paper gives them.

use alloc::vec::Vec;

use glam::Quat;

use crate::calib::calibrator::Start;
use crate::calib::error::CalibError;
use crate::calib::formulas::arm_rotation;
use crate::calib::method::MethodInfo;
use crate::calib::paper::{PaperArm, PaperOptions, paper_calibration};
use crate::calib::phase::Phase;
use crate::calib::report::{ArmReport, CalibrationReport, SensorReport};
use crate::calib::{Calibration, Calibrator, Method};
use crate::math::average::WindowStats;
use crate::math::rotation::twist_angle_rad;

/// The method's name, its report's description, what it needs.
pub(crate) const INFO: MethodInfo = MethodInfo {
    name: "paper",
    description: "paper (single samples, one arm)",
    uses_arms: true,
};

impl Calibrator {
    pub(crate) fn finish_paper(&self, start: &Start) -> Result<Calibration, CalibError> {
        let (up_glob, reference, (arm, side)) = (start.up_glob, start.reference, start.arms[0]);
        let o = &self.options;
        let n_frame = self.frame(Phase::NPose, 0);
        let t_frame = self.frame(Phase::TPose, 0);
        let seg_from_body_n: Vec<Quat> = self.sensors.iter().map(|s| s.seg_from_body_n).collect();
        let paper = paper_calibration(
            up_glob,
            PaperArm {
                sensor: arm,
                side,
                glob_from_arm_t: t_frame[arm],
            },
            n_frame,
            Some(&seg_from_body_n),
            &PaperOptions {
                min_arm_rotation_deg: o.min_arm_rotation_deg,
                min_axis_from_vertical_deg: o.min_forward_from_vertical_deg,
            },
        )
        .map_err(|e| self.arm_error(arm, e))?;
        let single = WindowStats {
            used: 1,
            dropped: 0,
            rms_deg: 0.0,
            max_deg: 0.0,
        };
        let mut warnings = Vec::new();
        let arm_report = ArmReport {
            name: self.sensors[arm].name.clone(),
            side,
            rotation_deg: paper.arm_rotation_deg,
            forward_elevation_deg: paper.forward_elevation_deg,
            fit_residual_deg: None,
            axis_samples: 1,
        };
        self.arm_warnings(&arm_report, &mut warnings);
        let trunk_turn_deg = twist_angle_rad(
            arm_rotation(n_frame[reference], t_frame[reference]),
            up_glob,
        )
        .to_degrees();
        self.trunk_warning(trunk_turn_deg, false, &mut warnings);
        let report = CalibrationReport {
            method: Method::Paper,
            sensors: self
                .sensors
                .iter()
                .enumerate()
                .map(|(i, s)| SensorReport {
                    name: s.name.clone(),
                    role: s.role,
                    npose: single,
                    tpose: (i == arm || i == reference).then_some(single),
                })
                .collect(),
            forward_elevation_deg: paper.forward_elevation_deg,
            arms: alloc::vec![arm_report],
            arm_disagreement_deg: None,
            trunk_turn_deg: Some(trunk_turn_deg),
            warnings,
            up_checked_deg: None,
            hinges: Vec::new(),
            headings: self.options.sensor_headings,
            heading_spread_deg: None,
        };
        let mut cal = self.calibration(
            up_glob,
            reference,
            paper.glob_from_body_n,
            &paper.body_from_sensor,
            report,
        );
        // the arm's world gave the body's heading
        cal.body_heading_from = alloc::vec![crate::calib::options::HeadingSource::only(arm)];
        Ok(cal)
    }
}
