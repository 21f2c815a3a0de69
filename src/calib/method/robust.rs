//! The robust method: averaged, checked windows, both arms, the trunk's
//! turn compensated, the arm axis fitted to the whole raise (the paper's
//! future work 1-3).

use alloc::vec::Vec;

use glam::Vec3;

use crate::calib::calibrator::{Start, body_offsets};
use crate::calib::error::{CalibError, QualityError};
use crate::calib::formulas::{
    arm_rotation, body_frame_with_min, forward_from_axis, project_horizontal_with_min,
    rotation_axis_with_min, trunk_compensated,
};
use crate::calib::method::MethodInfo;
use crate::calib::phase::Phase;
use crate::calib::report::{ArmReport, CalibrationReport, Warning};
use crate::calib::{Calibration, Calibrator, Method};
use crate::math;
use crate::math::axis_fit::fit_axis;
use crate::math::rotation::{elevation_rad, twist_angle_rad};

/// The method's name, its report's description, what it needs.
pub(crate) const INFO: MethodInfo = MethodInfo {
    name: "robust",
    description: "robust (averaged, both arms, trunk-compensated, axis fit)",
    uses_arms: true,
};

impl Calibrator {
    pub(crate) fn finish_robust(&self, start: &Start) -> Result<Calibration, CalibError> {
        let (up_glob, reference, arms) = (start.up_glob, start.reference, &start.arms[..]);
        let o = &self.options;
        let mut warnings = Vec::new();
        let (n_means, mut sensor_reports) = self.npose_means(&mut warnings)?;
        let ref_n = n_means[reference];
        let (ref_t, ref_t_stats) = self.still_mean(Phase::TPose, reference, &mut warnings)?;
        sensor_reports[reference].tpose = Some(ref_t_stats);
        let trunk_turn_deg = twist_angle_rad(arm_rotation(ref_n, ref_t), up_glob).to_degrees();
        self.trunk_warning(trunk_turn_deg, true, &mut warnings);

        let n_raise = self.frames_in(Phase::Raise);
        if n_raise == 0 {
            warnings.push(Warning::NoRaise);
        }
        let mut horizontals: Vec<Vec3> = Vec::with_capacity(arms.len());
        let mut forward_sum = Vec3::ZERO;
        let mut arm_reports = Vec::with_capacity(arms.len());
        for &(arm, side) in arms {
            let arm_n = n_means[arm];
            let (arm_t, arm_t_stats) = self.still_mean(Phase::TPose, arm, &mut warnings)?;
            sensor_reports[arm].tpose = Some(arm_t_stats);
            // (3.1) on the means, trunk-compensated; (3.2) checks the angle.
            let d_t = arm_rotation(arm_n, trunk_compensated(ref_n, ref_t, arm_t));
            let (axis_t, angle) = rotation_axis_with_min(d_t, o.min_arm_rotation_deg)
                .map_err(|e| self.arm_error(arm, e))?;
            // The paper's future work 3: the axis fitted to the whole motion.
            let (axis_glob, fit_residual_deg, axis_samples) = if n_raise == 0 {
                (axis_t, None, arm_t_stats.used)
            } else {
                let motion = [Phase::Raise, Phase::TPose].into_iter().flat_map(|phase| {
                    (0..self.frames_in(phase)).map(move |k| {
                        let f = self.frame(phase, k);
                        arm_rotation(arm_n, trunk_compensated(ref_n, f[reference], f[arm]))
                    })
                });
                match fit_axis(motion) {
                    Some(fit) => (fit.axis, Some(fit.residual_deg), fit.samples),
                    None => (axis_t, None, arm_t_stats.used),
                }
            };
            let forward_glob = forward_from_axis(axis_glob, side);
            let horizontal =
                project_horizontal_with_min(forward_glob, up_glob, o.min_forward_from_vertical_deg)
                    .map_err(|e| self.arm_error(arm, e))?;
            let report = ArmReport {
                name: self.sensors[arm].name.clone(),
                side,
                rotation_deg: angle.to_degrees(),
                forward_elevation_deg: elevation_rad(forward_glob, up_glob).to_degrees(),
                fit_residual_deg,
                axis_samples,
            };
            self.arm_warnings(&report, &mut warnings);
            arm_reports.push(report);
            horizontals.push(horizontal);
            forward_sum += forward_glob;
        }
        // Both arms (the paper's future work 2): the largest disagreement
        // between two, then the mean horizontal direction.
        let mut disagreement: Option<f32> = None;
        for (i, a) in horizontals.iter().enumerate() {
            for b in &horizontals[i + 1..] {
                let d = math::atan2(a.cross(*b).length(), a.dot(*b)).to_degrees();
                disagreement = Some(disagreement.map_or(d, |m| m.max(d)));
            }
        }
        if let Some(d) = disagreement {
            let max_pose_deg = 2.0 * o.max_arm_disagreement_deg;
            if d > max_pose_deg {
                return Err(CalibError::Quality(QualityError::HeadingsDiffer {
                    degrees: d,
                    max_pose_deg,
                }));
            }
            if !(d <= o.max_arm_disagreement_deg) {
                return Err(CalibError::Quality(QualityError::ArmsDisagree {
                    degrees: d,
                    max_degrees: o.max_arm_disagreement_deg,
                }));
            }
            if d > o.warn_arm_disagreement_deg {
                warnings.push(Warning::ArmsDisagree { degrees: d });
            }
        }
        let horizontal_sum: Vec3 = horizontals.iter().copied().sum();
        let glob_from_body_n =
            body_frame_with_min(horizontal_sum, up_glob, o.min_forward_from_vertical_deg)?;
        let body_from_sensor = body_offsets(glob_from_body_n, &n_means);
        let report = CalibrationReport {
            method: Method::Robust,
            sensors: sensor_reports,
            arms: arm_reports,
            arm_disagreement_deg: disagreement,
            trunk_turn_deg: Some(trunk_turn_deg),
            forward_elevation_deg: elevation_rad(forward_sum, up_glob).to_degrees(),
            warnings,
            up_checked_deg: None,
            hinges: Vec::new(),
            headings: self.options.sensor_headings,
            heading_spread_deg: None,
        };
        let mut cal = self.calibration(
            up_glob,
            reference,
            glob_from_body_n,
            &body_from_sensor,
            report,
        );
        // the arms' worlds gave the body's heading, as their mean (the sum
        // of unit horizontals bisects them); their worlds' offset is taken
        // as 0: accepted arms agree within max_arm_disagreement_deg, well
        // inside the half turn that resolves it
        #[allow(clippy::cast_precision_loss)]
        let weight = 1.0 / arms.len().max(1) as f32;
        cal.body_heading_from = arms
            .iter()
            .map(|&(arm, _)| crate::calib::HeadingSource {
                sensor: crate::calib::SensorId(arm),
                weight,
                offset_deg: 0.0,
            })
            .collect();
        Ok(cal)
    }
}
