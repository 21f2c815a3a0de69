//! The functional method: no T-pose and no forward axis. The N-pose gives
//! every sensor's up; the motion (walking, or any flexing of the knees and
//! elbows) gives each hinge's axis in both of its sensors' frames (Seel,
//! Raisch and Schauer 2014, from orientations here); a hinge's axis is its
//! segments' mediolateral axis, and fixes their heading. The body's heading
//! is the mean of the knees' axes (the elbows' without knees); sensors with
//! no hinge next to them take the body's, as the static method does.
//!
//! ```text
//! R_k   = glob_from_p_k^-1 glob_from_c_k           (child in parent, sample k)
//! E_k   = R_k R_N^-1,  D_k = R_N^-1 R_k            (turns from the N-pose's)
//! j_p   = fit_axis(E_k),  j_c = fit_axis(D_k)       (F.1)  flexion positive
//! z_i   = horizontal(glob_from_i_N (-j_i))  knees,  (+j_i)  elbows      (F.2)
//! right = normalize(sum of the knees' z_i);  forward = up x right      (F.3)
//! glob_from_seg_i_N = R(up, angle(z_body, z_i)) glob_from_body_N       (F.4)
//! ```
//!
//! Knee flexion turns the shank's distal end backwards, about the body's
//! left; elbow flexion turns the forearm's forwards, about the body's
//! right: (F.2)'s signs. Each sensor's heading is taken in its own world
//! by (F.4), so trackers each with a heading of their own (6-axis) are
//! calibrated too, as long as each hinge's two sensors share one; the
//! body's heading (F.3) needs the knees' sensors to share the reference's.

use alloc::vec::Vec;

use glam::{Quat, Vec3};

use crate::axis_fit::fit_axis;
use crate::calib::calibrator::body_offsets;
use crate::calib::error::CalibError;
use crate::calib::options::Hinge;
use crate::calib::report::{CalibrationReport, HingeReport, Warning};
use crate::calib::{Calibration, Calibrator, Method};
use crate::formulas::{body_frame_with_min, project_horizontal_with_min, sensor_offset};
use crate::math::atan2;
use crate::rotation::{angle_rad, canonical};

/// The method's name, as `mimu calibrate --method` takes it.
pub(crate) const NAME: &str = "functional";

/// What the report calls it.
pub(crate) const DESCRIPTION: &str = "functional (N-pose up, hinge axes from the motion)";

/// Whether it needs the arms' N-to-T motion (arm sensors and a T-pose).
pub(crate) const USES_ARMS: bool = false;

impl Calibrator {
    pub(crate) fn finish_functional(
        &self,
        up_glob: Vec3,
        reference: usize,
    ) -> Result<Calibration, CalibError> {
        let mut warnings = Vec::new();
        let (n_means, sensor_reports) = self.npose_means(&mut warnings)?;
        if self.hinges.is_empty() {
            return Err(CalibError::NoHinge);
        }
        let n = self.sensors.len();
        let frames = self.motion.len() / n.max(1);
        let min_deg = self.options.min_hinge_flexion_deg;
        let min_vertical = self.options.min_forward_from_vertical_deg;
        // per sensor: its segment's right, horizontal, in its own world
        let mut right: Vec<Option<Vec3>> = alloc::vec![None; n];
        let mut hinge_reports = Vec::with_capacity(self.hinges.len());
        let mut knees = Vec3::ZERO;
        let mut elbows = Vec3::ZERO;
        // per hinge kind, each side's right (for the sides' agreement)
        let mut sides: Vec<(Hinge, Vec3)> = Vec::new();
        for &(p, c, kind) in &self.hinges {
            let r_n = n_means[p].inverse() * n_means[c];
            let rel = (0..frames).map(|k| {
                let f = &self.motion[k * n..(k + 1) * n];
                f[p].inverse() * f[c]
            });
            let (parent_turns, child_turns): (Vec<Quat>, Vec<Quat>) = rel
                .map(|r| (canonical(r * r_n.inverse()), canonical(r_n.inverse() * r)))
                .unzip();
            let flexion_deg = child_turns
                .iter()
                .map(|d| angle_rad(*d).to_degrees())
                .fold(0.0f32, f32::max);
            let names = || (self.sensors[p].name.clone(), self.sensors[c].name.clone());
            if !(flexion_deg >= min_deg) {
                let (parent, child) = names();
                return Err(CalibError::HingeNotMoved {
                    parent,
                    child,
                    flexion_deg,
                    min_deg,
                });
            }
            let (Some(fit_p), Some(fit_c)) = (fit_axis(parent_turns), fit_axis(child_turns)) else {
                let (parent, child) = names();
                return Err(CalibError::HingeNotMoved {
                    parent,
                    child,
                    flexion_deg: 0.0,
                    min_deg,
                });
            };
            // (F.2): the segments' right
            let sign = match kind {
                Hinge::Knee => -1.0,
                Hinge::Elbow => 1.0,
            };
            let horizontal = |i: usize, axis: Vec3| -> Result<Vec3, CalibError> {
                project_horizontal_with_min(n_means[i] * (sign * axis), up_glob, min_vertical)
                    .map_err(|e| match e {
                        CalibError::AxisNearlyVertical {
                            degrees_from_vertical,
                            min_degrees,
                        } => CalibError::HingeAxisNearlyVertical {
                            name: self.sensors[i].name.clone(),
                            degrees_from_vertical,
                            min_degrees,
                        },
                        other => other,
                    })
            };
            let (zp, zc) = (horizontal(p, fit_p.axis)?, horizontal(c, fit_c.axis)?);
            right[p] = Some(zp);
            right[c] = Some(zc);
            match kind {
                Hinge::Knee => knees += zp + zc,
                Hinge::Elbow => elbows += zp + zc,
            }
            sides.push((kind, (zp + zc).normalize_or_zero()));
            let (parent, child) = names();
            hinge_reports.push(HingeReport {
                parent,
                child,
                hinge: kind,
                residual_deg: fit_p.residual_deg.max(fit_c.residual_deg),
                flexion_deg,
                samples: fit_c.samples,
                axis_in_parent: fit_p.axis,
                axis_in_child: fit_c.axis,
            });
        }
        // the two sides of a kind should agree on the body's right
        for kind in [Hinge::Knee, Hinge::Elbow] {
            let of: Vec<Vec3> = sides.iter().filter(|s| s.0 == kind).map(|s| s.1).collect();
            if let [a, b] = of[..] {
                let degrees = atan2(a.cross(b).length(), a.dot(b)).to_degrees();
                if degrees > self.options.warn_arm_disagreement_deg {
                    warnings.push(Warning::HingesDisagree { degrees });
                }
            }
        }
        // (F.3): the body's right, from the knees (else the elbows)
        let body_right = if knees.length_squared() > 0.0 {
            knees
        } else {
            elbows
        };
        let forward_glob = up_glob.cross(body_right);
        let glob_from_body_n = body_frame_with_min(forward_glob, up_glob, min_vertical)?;
        let body_z = glob_from_body_n * Vec3::Z;
        // (F.4): each hinge sensor's own heading, the others the body's
        let mut body_from_sensor = body_offsets(glob_from_body_n, &n_means);
        for (i, z) in right.iter().enumerate() {
            if let Some(z) = z {
                let turn = atan2(body_z.cross(*z).dot(up_glob), body_z.dot(*z));
                let glob_from_seg_n = Quat::from_axis_angle(up_glob, turn) * glob_from_body_n;
                body_from_sensor[i] = sensor_offset(glob_from_seg_n, n_means[i]);
            }
        }
        let report = CalibrationReport {
            method: Method::Functional,
            sensors: sensor_reports,
            arms: Vec::new(),
            arm_disagreement_deg: None,
            trunk_turn_deg: None,
            forward_elevation_deg: 0.0,
            warnings,
            up_checked_deg: None,
            hinges: hinge_reports,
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
