//! The functional method: no T-pose and no forward axis, and no shared
//! heading needed. The N-pose gives every sensor's up; the motion (walking,
//! or any flexing of the knees and elbows) gives each hinge's axis in both
//! of its sensors' frames; a hinge's axis is its segments' mediolateral
//! axis, and fixes their heading, each in its own sensor's world. The
//! body's heading is the knees' (the elbows' without knees); sensors with
//! no hinge next to them take the body's, as the static method does.
//!
//! ```text
//! (j_p, j_c) = hinge axes, flexion positive:                          (F.1)
//!              (J.3), (J.5) with the two worlds' relative heading an
//!              unknown (no shared heading needed), (J.2) where the hinge
//!              sensors share one; an elbow whose forearm pronates, the
//!              flexion axis of (J.6) (in the forearm: at the N-pose)
//! z_i   = horizontal(glob_from_i_N (-j_i))  knees,  (+j_i)  elbows      (F.2)
//! psi   = mean over the knees' sensors of heading(z_i), each in its own
//!         world; right = (cos psi, sin psi) in the horizontal;
//!         forward = up x right                                         (F.3)
//! glob_from_seg_i_N = R(up, angle(z_body, z_i)) glob_from_body_N       (F.4)
//! ```
//!
//! Knee flexion turns the shank's distal end backwards, about the body's
//! left; elbow flexion turns the forearm's forwards, about the body's
//! right: (F.2)'s signs. (F.4) gives each hinge sensor its segment's
//! heading in its own world, so its `seg_from_sensor` is its true mounting
//! ([`MountingHeading::Own`](crate::MountingHeading::Own)) whatever
//! heading that world has. The others take the body's heading, which came
//! from the knees' sensors' worlds ([`Calibration::body_heading_from`]):
//! where the sensors share a heading that is the reference's too; where
//! they do not ([`SensorHeadings::Own`](crate::SensorHeadings::Own)), the
//! heading through the joints relates each world to the pelvis's, and
//! takes each mounting's share out.
//!
//! Whether the sensors share a heading is measured: the hinge sensors'
//! headings of the body's right (F.2) agree within
//! [`CalibrationOptions::max_shared_heading_deg`](crate::CalibrationOptions::max_shared_heading_deg)
//! where they do, and differ by anything up to 180 deg where each has its
//! own. With a shared heading, (J.2) fits the axes (more accurate: the
//! relative orientation is known); without, (J.3) and (J.5), whose choice
//! the motion must make clear (refused otherwise, naming the joint). A
//! knee that fails a check refuses the calibration; an elbow is left out,
//! named ([`Warning::HingeLeftOut`](crate::Warning::HingeLeftOut)), and
//! its sensors take the body's heading. The formulas (J.1)-(J.6) are in
//! `math/hinge_fit.rs`.

use alloc::string::ToString;
use alloc::vec::Vec;

use glam::{Quat, Vec3};

use crate::calib::calibrator::{Start, body_offsets};
use crate::calib::error::{CalibError, QualityError, SetupError};
use crate::calib::formulas::{body_frame_with_min, project_horizontal_with_min, sensor_offset};
use crate::calib::method::MethodInfo;
use crate::calib::options::{HeadingSource, Hinge, MountingHeading, SensorHeadings, SensorId};
use crate::calib::phase::Phase;
use crate::calib::report::{CalibrationReport, HingeProgress, HingeReport, Warning};
use crate::calib::{Calibration, Calibrator, Method};
use crate::math::hinge_fit::{HingeAxes, PairMotion, fit_own_heading, fit_two_axis};
use crate::math::{atan2, wrap_f64};

/// The method's name, its report's description, what it needs.
pub(crate) const INFO: MethodInfo = MethodInfo {
    name: "functional",
    description: "functional (N-pose up, hinge axes from the motion)",
    uses_arms: false,
};

/// The largest share of the motion a hinge may flex more than 10 deg the
/// wrong way (hyperextension, noise at the straight knee).
const MAX_BACKWARDS: f32 = 0.2;

/// The largest residual of an elbow's hinge fit that keeps it a hinge,
/// degrees: beyond, the forearm turned with pronation, and the elbow is
/// fitted with two axes (J.6).
const ELBOW_HINGE_MAX_DEG: f32 = 3.0;

/// The largest flexion an elbow reaches, degrees: a two-axis fit beyond
/// it is a wrong one.
const MAX_ELBOW_FLEXION_DEG: f32 = 150.0;

/// The samples over which (J.3) holds the two worlds' relative heading
/// constant (4 s at 100 Hz: a drift of 0.4 deg/s moves 1.6 deg in one).
const HEADING_WINDOW: usize = 400;

/// One hinge's two fits and what they give.
struct Fitted {
    parent: usize,
    child: usize,
    kind: Hinge,
    heading_free: HingeAxes,
    shared: Option<HingeAxes>,
}

/// A horizontal unit vector's heading, radians, in the basis `(e1, e2)`.
fn heading_of(v: Vec3, e1: Vec3, e2: Vec3) -> f32 {
    atan2(v.dot(e2), v.dot(e1))
}

/// (J.5): the choice among (J.3)'s or (J.6)'s optima: the least `residual^2 +
/// backwards_rms^2` (the hinge's fit and its range of motion: a knee or an
/// elbow does not bend the wrong way from the straight N-pose), with the
/// margin by which it beat the best whose axis differs by 45 deg or more
/// in either sensor (`relative_sign_margin`, 0 to 1).
fn choose_own(candidates: Vec<HingeAxes>) -> Option<HingeAxes> {
    let score =
        |a: &HingeAxes| a.residual_deg * a.residual_deg + a.backwards_rms_deg * a.backwards_rms_deg;
    let best = *candidates
        .iter()
        .filter(|a| score(a).is_finite())
        .min_by(|a, b| score(a).total_cmp(&score(b)))?;
    // another solution, not the same one's valley: 45 deg or more apart
    // (a real knee's cost is flat along one direction, and its optima
    // spread along it by 10 to 20 deg)
    let apart = |a: Vec3, b: Vec3| a.dot(b) < core::f32::consts::FRAC_1_SQRT_2;
    let runner_up = candidates
        .iter()
        .filter(|a| apart(a.in_parent, best.in_parent) || apart(a.in_child, best.in_child))
        .map(score)
        .filter(|s| s.is_finite())
        .fold(f32::INFINITY, f32::min);
    let s = score(&best);
    let margin = if runner_up.is_finite() && runner_up + s > 0.0 {
        ((runner_up - s) / (runner_up + s)).max(0.0)
    } else {
        1.0
    };
    Some(HingeAxes {
        relative_sign_margin: margin,
        ..best
    })
}

/// The checks every fitted hinge must pass, naming it: a hinge
/// (`residual_deg` at most the limit), its axes' sign clear where
/// `sign_matters` (no shared heading), and flexing one way.
fn check_hinge(
    parent: &str,
    child: &str,
    hf: &HingeAxes,
    residual_deg: f32,
    sign_matters: bool,
    o: &crate::calib::CalibrationOptions,
) -> Result<(), CalibError> {
    let (parent, child) = (parent.into(), child.into());
    if !(residual_deg <= o.max_hinge_residual_deg) {
        return Err(CalibError::Quality(QualityError::NotAHinge {
            parent,
            child,
            residual_deg,
            max_deg: o.max_hinge_residual_deg,
        }));
    }
    if sign_matters && !(hf.relative_sign_margin >= o.min_hinge_sign_margin) {
        return Err(CalibError::Quality(QualityError::HingeSignUnclear {
            parent,
            child,
            margin: hf.relative_sign_margin,
            min_margin: o.min_hinge_sign_margin,
        }));
    }
    if !(hf.flexion_sign_margin >= o.min_hinge_sign_margin) || hf.backwards_fraction > MAX_BACKWARDS
    {
        return Err(CalibError::Quality(QualityError::FlexionWrongWay {
            parent,
            child,
            backwards_percent: 100.0 * hf.backwards_fraction,
            margin: hf.flexion_sign_margin,
        }));
    }
    Ok(())
}

/// One hinge's fits (F.1): the heading-free one, (J.3) chosen by (J.5) or
/// (J.6)'s for an elbow that pronates; (J.2)'s, which needs a shared
/// heading; and the heading-free one if it passes every check, else the
/// refusal naming the hinge.
pub(crate) struct HingeFit {
    pub(crate) own: Option<HingeAxes>,
    pub(crate) shared: Option<HingeAxes>,
    pub(crate) usable: Result<HingeAxes, CalibError>,
}

impl Calibrator {
    /// (F.1) for the hinge from sensor `p` to `c` on the motion so far,
    /// with the N-pose's means `n_means`.
    pub(crate) fn fit_hinge(
        &self,
        p: usize,
        c: usize,
        kind: Hinge,
        n_means: &[Quat],
        up_glob: Vec3,
    ) -> HingeFit {
        let o = &self.options;
        let column = |i: usize| self.column(Phase::Motion, i);
        let names =
            |p: usize, c: usize| (self.sensors[p].name.clone(), self.sensors[c].name.clone());
        // a sensor's axis's angle from the vertical at the N-pose, degrees
        let from_vertical = |i: usize, axis: Vec3| -> f32 {
            let a = (n_means[i] * axis).normalize_or_zero();
            let up = up_glob.normalize();
            atan2(a.cross(up).length(), a.dot(up).abs()).to_degrees()
        };
        let (qp, qc) = (column(p), column(c));
        let motion = PairMotion::new(&qp, &qc, up_glob, n_means[p], n_means[c]);
        let not_moved = |flexion_deg: f32| {
            let (parent, child) = names(p, c);
            CalibError::Quality(QualityError::HingeNotMoved {
                parent,
                child,
                flexion_deg,
                min_deg: o.min_hinge_flexion_deg,
            })
        };
        let relative: Vec<Quat> = qp.iter().zip(&qc).map(|(a, b)| a.inverse() * *b).collect();
        let shared = motion.fit_shared(&relative);
        // (J.3): the two worlds' relative heading an unknown of its own,
        // then (J.2) on the relative orientations it gives
        let axes_of = |track: &Vec<f64>| {
            let relative: Vec<Quat> = qp
                .iter()
                .zip(&qc)
                .zip(track)
                .map(|((a, b), d)| {
                    #[allow(clippy::cast_possible_truncation)]
                    let turn = Quat::from_axis_angle(up_glob.normalize(), *d as f32);
                    a.inverse() * turn * *b
                })
                .collect();
            motion.fit_shared(&relative)
        };
        let hinge = fit_own_heading(&qp, &qc, up_glob, HEADING_WINDOW)
            .and_then(|fits| choose_own(fits.iter().filter_map(axes_of).collect()));
        // an elbow that does not fit as a hinge: two axes, flexion in
        // the upper arm and pronation along the forearm (J.6)
        let two_axis =
            kind == Hinge::Elbow && !hinge.is_some_and(|h| h.residual_deg <= ELBOW_HINGE_MAX_DEG);
        let own = if two_axis {
            fit_two_axis(&qp, &qc, up_glob, HEADING_WINDOW, (n_means[p], n_means[c]))
                .and_then(|fits| {
                    choose_own(
                        fits.into_iter()
                            .filter(|a| {
                                a.flexion_max_deg <= MAX_ELBOW_FLEXION_DEG
                                    && from_vertical(p, a.in_parent)
                                        >= o.min_hinge_axis_from_vertical_deg
                                    && from_vertical(c, a.in_child)
                                        >= o.min_hinge_axis_from_vertical_deg
                            })
                            .collect(),
                    )
                })
                .or(hinge)
        } else {
            hinge
        };
        // the shared-heading hinge fit means nothing for two axes
        let shared = if two_axis { None } else { shared };
        let usable = own.ok_or_else(|| not_moved(0.0)).and_then(|hf| {
            if !(hf.flexion_max_deg >= o.min_hinge_flexion_deg) {
                return Err(not_moved(hf.flexion_max_deg));
            }
            let (parent, child) = names(p, c);
            check_hinge(&parent, &child, &hf, hf.residual_deg, true, o)?;
            // horizontal in the N-pose, in both sensors
            for (i, axis) in [(p, hf.in_parent), (c, hf.in_child)] {
                let from_vertical = from_vertical(i, axis);
                if !(from_vertical >= o.min_hinge_axis_from_vertical_deg) {
                    return Err(CalibError::Quality(QualityError::HingeAxisNearlyVertical {
                        name: self.sensors[i].name.clone(),
                        degrees_from_vertical: from_vertical,
                        min_degrees: o.min_hinge_axis_from_vertical_deg,
                    }));
                }
            }
            Ok(hf)
        });
        HingeFit {
            own,
            shared,
            usable,
        }
    }

    /// The hinges added ([`Calibrator::add_hinge`]), in order: the
    /// parent's and the child's sensor names, and the kind.
    ///
    /// # Example
    ///
    /// See [`Calibrator::hinge_progress`].
    pub fn hinges(&self) -> impl Iterator<Item = (&str, &str, Hinge)> {
        self.hinges.iter().map(|&(p, c, kind)| {
            (
                self.sensors[p].name.as_str(),
                self.sensors[c].name.as_str(),
                kind,
            )
        })
    }

    /// How much of the motion so far ([`Calibrator::push_motion`]) hinge
    /// `k` (in the order added) has of what its fit needs: the fit (F.1)
    /// that [`finish`](Calibrator::finish) makes, on the frames so far,
    /// and its own measures against the options' limits
    /// ([`HingeProgress::percent`]). A guided session calls it every
    /// second or so while the person walks; it costs a fit (tens of
    /// milliseconds for 20 s of motion).
    ///
    /// # Errors
    ///
    /// [`SetupError::NoHinge`] for `k` past the hinges added; the
    /// N-pose's, as [`finish`](Calibrator::finish) gives them (no N-pose,
    /// a sensor that moved).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::sim::{Session, SessionConfig};
    /// use mimu_calib::{CalibrationOptions, Hinge};
    ///
    /// let session = Session::generate(&SessionConfig { movement_s: 20.0, ..SessionConfig::default() });
    /// let mut cal = session.calibrator(CalibrationOptions::default())?;
    /// cal.add_hinge("r_thigh", "r_shank", Hinge::Knee)?;
    /// let before = cal.hinge_progress(0)?;
    /// assert_eq!(before.percent, 0.0); // no motion yet
    /// for frame in session.frames(session.phases.movement.clone()) {
    ///     cal.push_motion(frame)?;
    /// }
    /// let after = cal.hinge_progress(0)?;
    /// assert!(after.is_ready() && after.percent == 100.0, "{after:?}");
    /// assert_eq!((after.joint(), cal.hinges().count()), ("r_knee".to_string(), 1));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn hinge_progress(&self, k: usize) -> Result<HingeProgress, CalibError> {
        let &(p, c, kind) = self
            .hinges
            .get(k)
            .ok_or(CalibError::Setup(SetupError::NoHinge))?;
        let up_glob = crate::math::rotation::try_unit_vec3(self.up_glob)?;
        let (n_means, _) = self.npose_means(&mut Vec::new())?;
        let HingeFit { own, usable, .. } = self.fit_hinge(p, c, kind, &n_means, up_glob);
        let o = &self.options;
        let share = |have: f32, need: f32| {
            if need > 0.0 {
                (have / need).clamp(0.0, 1.0)
            } else {
                1.0
            }
        };
        #[allow(clippy::cast_precision_loss)]
        let measured = own.map_or(0.0, |a| {
            share(a.flexion_max_deg, o.min_hinge_flexion_deg)
                .min(share(a.relative_sign_margin, o.min_hinge_sign_margin))
                .min(share(a.flexion_sign_margin, o.min_hinge_sign_margin))
                .min(share(o.max_hinge_residual_deg, a.residual_deg))
                .min(share(a.samples as f32, HEADING_WINDOW as f32))
        });
        // accepted once the fit passes every check over one whole window
        // of (J.3)'s (its relative heading is held over that many samples:
        // less, and the drift it allows is not yet seen)
        let whole_window = own.is_some_and(|a| a.samples >= HEADING_WINDOW);
        let (percent, lacking) = match usable {
            Ok(_) if whole_window => (100.0, None),
            Ok(a) => (
                (100.0 * measured).min(99.0),
                Some(CalibError::Quality(QualityError::HingeNotMoved {
                    parent: self.sensors[p].name.clone(),
                    child: self.sensors[c].name.clone(),
                    flexion_deg: a.flexion_max_deg,
                    min_deg: o.min_hinge_flexion_deg,
                })),
            ),
            Err(e) => ((100.0 * measured).min(99.0), Some(e)),
        };
        Ok(HingeProgress {
            parent: self.sensors[p].name.clone(),
            child: self.sensors[c].name.clone(),
            hinge: kind,
            percent,
            flexion_deg: own.map_or(0.0, |a| a.flexion_max_deg),
            lacking,
        })
    }

    pub(crate) fn finish_functional(&self, start: &Start) -> Result<Calibration, CalibError> {
        let (up_glob, reference) = (start.up_glob, start.reference);
        let mut warnings = Vec::new();
        let (n_means, sensor_reports) = self.npose_means(&mut warnings)?;
        if self.hinges.is_empty() {
            return Err(CalibError::Setup(SetupError::NoHinge));
        }
        let o = &self.options;
        let n = self.sensors.len();
        let names =
            |p: usize, c: usize| (self.sensors[p].name.clone(), self.sensors[c].name.clone());
        // (F.1): both fits of every hinge
        let mut fitted = Vec::with_capacity(self.hinges.len());
        let mut first_left_out: Option<CalibError> = None;
        for &(p, c, kind) in &self.hinges {
            let HingeFit {
                own,
                shared,
                usable,
            } = self.fit_hinge(p, c, kind, &n_means, up_glob);
            // a knee must fit (it gives the body's heading); an elbow that
            // does not is left out, said
            let heading_free = match (usable, kind) {
                (Ok(hf), _) => hf,
                (Err(e), Hinge::Elbow) => {
                    let (parent, child) = names(p, c);
                    first_left_out.get_or_insert_with(|| e.clone());
                    warnings.push(Warning::HingeLeftOut {
                        parent,
                        child,
                        reason: e.to_string(),
                    });
                    continue;
                }
                (Err(e), Hinge::Knee) => match own {
                    // a knee whose sign was unclear without a shared heading
                    // may still be shared; the checks below decide
                    Some(hf)
                        if matches!(
                            e,
                            CalibError::Quality(QualityError::HingeSignUnclear { .. })
                        ) =>
                    {
                        hf
                    }
                    _ => return Err(e),
                },
            };
            fitted.push(Fitted {
                parent: p,
                child: c,
                kind,
                heading_free,
                shared,
            });
        }
        // nothing left: the first hinge's refusal
        if fitted.is_empty() {
            return Err(first_left_out.unwrap_or(CalibError::Setup(SetupError::NoHinge)));
        }
        // (F.2) for a fit: each sensor's segment's right, horizontal, in its
        // own world
        let right_of = |f: &Fitted, axes: &HingeAxes| -> Result<(Vec3, Vec3), CalibError> {
            let sign = match f.kind {
                Hinge::Knee => -1.0,
                Hinge::Elbow => 1.0,
            };
            let horizontal = |i: usize, axis: Vec3| -> Result<Vec3, CalibError> {
                project_horizontal_with_min(
                    n_means[i] * (sign * axis),
                    up_glob,
                    o.min_forward_from_vertical_deg,
                )
                .map_err(|e| match e {
                    CalibError::AxisNearlyVertical {
                        degrees_from_vertical,
                        min_degrees,
                    } => CalibError::Quality(QualityError::HingeAxisNearlyVertical {
                        name: self.sensors[i].name.clone(),
                        degrees_from_vertical,
                        min_degrees,
                    }),
                    other => other,
                })
            };
            Ok((
                horizontal(f.parent, axes.in_parent)?,
                horizontal(f.child, axes.in_child)?,
            ))
        };
        // do the hinge sensors share a heading? the largest angle between
        // their rights, each in its own world, from the heading-free axes
        let mut rights = Vec::with_capacity(2 * fitted.len());
        for f in &fitted {
            let (zp, zc) = right_of(f, &f.heading_free)?;
            rights.push(zp);
            rights.push(zc);
        }
        let mut spread = 0.0f32;
        for (i, a) in rights.iter().enumerate() {
            for b in &rights[i + 1..] {
                spread = spread.max(atan2(a.cross(*b).length(), a.dot(*b)).to_degrees());
            }
        }
        let headings = match o.sensor_headings {
            SensorHeadings::Unknown if spread <= o.max_shared_heading_deg => SensorHeadings::Shared,
            SensorHeadings::Unknown => SensorHeadings::Own,
            declared => declared,
        };
        let shared = headings == SensorHeadings::Shared;
        // the checks: a hinge, signed, flexing one way
        let mut hinge_reports = Vec::with_capacity(fitted.len());
        let mut right: Vec<Option<Vec3>> = alloc::vec![None; n];
        for f in &fitted {
            let (parent, child) = names(f.parent, f.child);
            let axes = match (&f.shared, shared) {
                // (J.2), signed as (J.4) signs the heading-free fit
                (Some(s), true) => {
                    if s.in_parent.dot(f.heading_free.in_parent) < 0.0 {
                        HingeAxes {
                            in_parent: -s.in_parent,
                            in_child: -s.in_child,
                            ..*s
                        }
                    } else {
                        *s
                    }
                }
                _ => f.heading_free,
            };
            let residual_deg = if shared {
                axes.residual_deg
            } else {
                f.heading_free.residual_deg
            };
            let hf = &f.heading_free;
            check_hinge(&parent, &child, hf, residual_deg, !shared, o)?;
            let (zp, zc) = right_of(f, &axes)?;
            right[f.parent] = Some(zp);
            right[f.child] = Some(zc);
            hinge_reports.push(HingeReport {
                parent,
                child,
                hinge: f.kind,
                residual_deg,
                flexion_deg: hf.flexion_max_deg,
                samples: axes.samples,
                axis_in_parent: axes.in_parent,
                axis_in_child: axes.in_child,
            });
        }
        // with a shared heading the two sides must agree on the body's right
        if shared {
            for kind in [Hinge::Knee, Hinge::Elbow] {
                let of: Vec<Vec3> = fitted
                    .iter()
                    .filter(|f| f.kind == kind)
                    .filter_map(|f| Some((right[f.parent]? + right[f.child]?).normalize_or_zero()))
                    .collect();
                if let [a, b] = of[..] {
                    let degrees = atan2(a.cross(b).length(), a.dot(b)).to_degrees();
                    if degrees > o.warn_arm_disagreement_deg {
                        warnings.push(Warning::HingesDisagree { degrees });
                    }
                }
            }
        }
        // (F.3): the body's heading, the mean of the knees' sensors' (else
        // the elbows'), each in its own world
        let e1 = up_glob.any_orthonormal_vector();
        let e2 = up_glob.cross(e1);
        let kind = if fitted.iter().any(|f| f.kind == Hinge::Knee) {
            Hinge::Knee
        } else {
            Hinge::Elbow
        };
        let sources: Vec<usize> = fitted
            .iter()
            .filter(|f| f.kind == kind)
            .flat_map(|f| [f.parent, f.child])
            .collect();
        let first = sources
            .first()
            .and_then(|&i| right[i])
            .map_or(0.0, |z| heading_of(z, e1, e2));
        // each source's world's offset from the first's, as measured: the
        // difference of what they say of the body's right
        let offsets: Vec<f32> = sources
            .iter()
            .map(|&i| {
                right[i].map_or(0.0, |z| {
                    wrap_f64(f64::from(heading_of(z, e1, e2) - first)) as f32
                })
            })
            .collect();
        #[allow(clippy::cast_precision_loss)]
        let weight = 1.0 / sources.len().max(1) as f32;
        let psi = first + offsets.iter().sum::<f32>() * weight;
        let (sin, cos) = crate::math::sin_cos_f64(f64::from(psi));
        #[allow(clippy::cast_possible_truncation)]
        let body_right = cos as f32 * e1 + sin as f32 * e2;
        let forward_glob = up_glob.cross(body_right);
        let glob_from_body_n =
            body_frame_with_min(forward_glob, up_glob, o.min_forward_from_vertical_deg)?;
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
            headings,
            heading_spread_deg: Some(spread),
        };
        let mut cal = self.calibration(
            up_glob,
            reference,
            glob_from_body_n,
            &body_from_sensor,
            report,
        );
        for (s, z) in cal.sensors.iter_mut().zip(&right) {
            if z.is_some() {
                s.heading = MountingHeading::Own;
            }
        }
        cal.body_heading_from = sources
            .iter()
            .zip(&offsets)
            .map(|(&i, offset)| HeadingSource {
                sensor: SensorId(i),
                weight,
                offset_deg: offset.to_degrees(),
            })
            .collect();
        Ok(cal)
    }
}
