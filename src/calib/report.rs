//! The calibration report: what each method measured, and what a person
//! should check or do again.

use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

use crate::calib::error::CalibError;
use crate::calib::phase::{Phase, Side};
use crate::calib::{Hinge, Method, Role, SensorHeadings};
use crate::math::average::WindowStats;

/// What a calibration measured, stored inside the
/// [`Calibration`](crate::Calibration). Its `Display` is a terminal report
/// a person can act on.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CalibrationReport {
    /// The method that produced the calibration.
    pub method: Method,
    /// Per sensor, in frame order: how its still windows were averaged.
    pub sensors: Vec<SensorReport>,
    /// Per arm sensor used, in the order added.
    pub arms: Vec<ArmReport>,
    /// The largest angle between two arms' horizontal forward directions, in
    /// degrees (`None` with fewer than two arms).
    pub arm_disagreement_deg: Option<f32>,
    /// How far the reference sensor turned about up between N-pose and
    /// T-pose, in degrees, positive to the left (`None` without a T-pose).
    /// [`Method::Robust`] removes it from the arms' rotation;
    /// [`Method::Paper`] does not.
    pub trunk_turn_deg: Option<f32>,
    /// The elevation above the horizontal of the forward direction before
    /// (3.5) projected it, in degrees: for the arm methods, of the combined
    /// arm estimate; for [`Method::Static`], of the reference sensor's axis.
    pub forward_elevation_deg: f32,
    /// What to check or do again; empty when all is well.
    pub warnings: Vec<Warning>,
    /// How far the worst sensor's gravity pointed from `up_glob` during
    /// the N-pose, in degrees; `None` when no accelerometer data was given
    /// ([`Calibrator::push_with_acc`](crate::Calibrator::push_with_acc)):
    /// then the world's up was not checked.
    #[cfg_attr(feature = "serde", serde(default))]
    pub up_checked_deg: Option<f32>,
    /// Per hinge fitted ([`Method::Functional`]), in the order added; its
    /// two sensors take their heading from its axis, the others from the
    /// reference.
    #[cfg_attr(feature = "serde", serde(default))]
    pub hinges: Vec<HingeReport>,
    /// Whether the sensors share one heading: measured (the functional
    /// method: do the hinge sensors agree on the body's right?), or as the
    /// source declared ([`CalibrationOptions::sensor_headings`](crate::CalibrationOptions::sensor_headings)).
    /// With [`SensorHeadings::Own`](crate::SensorHeadings::Own) the joint
    /// angles need the heading through the joints.
    #[cfg_attr(feature = "serde", serde(default))]
    pub headings: SensorHeadings,
    /// The largest angle between the hinge sensors' N-pose headings of the
    /// body's right, each in its own world, degrees (the functional
    /// method): what [`headings`](CalibrationReport::headings) was measured by.
    #[cfg_attr(feature = "serde", serde(default))]
    pub heading_spread_deg: Option<f32>,
}

impl CalibrationReport {
    /// Whether the calibration raised no warning.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::sim::{Session, SessionConfig};
    /// use mimu_calib::{CalibrationOptions, Method};
    ///
    /// let session = Session::generate(&SessionConfig { noise_deg: 0.2, ..SessionConfig::default() });
    /// let cal = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// assert!(cal.report().is_clean(), "{}", cal.report());
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn is_clean(&self) -> bool {
        self.warnings.is_empty()
    }
}

/// How one sensor's still windows were averaged.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SensorReport {
    /// The sensor's name.
    pub name: String,
    /// Its role.
    pub role: Role,
    /// Its N-pose window.
    pub npose: WindowStats,
    /// Its T-pose window, where the method used it (the reference and the
    /// arms).
    pub tpose: Option<WindowStats>,
}

/// What one arm's N-to-T rotation gave.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ArmReport {
    /// The arm sensor's name.
    pub name: String,
    /// Its side.
    pub side: Side,
    /// The rotation angle from N-pose to T-pose, in degrees, (3.2).
    pub rotation_deg: f32,
    /// The elevation of this arm's raw forward estimate (3.3) above the
    /// horizontal, in degrees: how far the raise plane was tilted.
    pub forward_elevation_deg: f32,
    /// The RMS residual of the axis fit over the raise and the T-pose, in
    /// degrees (`None` when the axis came from the mean T-pose alone).
    pub fit_residual_deg: Option<f32>,
    /// How many samples the axis came from.
    pub axis_samples: usize,
}

/// What one hinge's axis fit gave ([`Method::Functional`]).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct HingeReport {
    /// The parent segment's sensor (thigh, upper arm).
    pub parent: String,
    /// The child segment's sensor (shank, forearm).
    pub child: String,
    /// Which hinge.
    pub hinge: Hinge,
    /// How far the motion's turns stray from the fitted axis, degrees: the
    /// larger of the two sensors' fits (0 for a perfect hinge; a knee's
    /// ab/adduction and rotation add to it).
    pub residual_deg: f32,
    /// The largest flexion from the N-pose over the motion, degrees: how
    /// well the motion excited the axis.
    pub flexion_deg: f32,
    /// How many samples the axis came from.
    pub samples: usize,
    /// The axis in the parent's sensor frame, unit, flexion positive
    /// (F.1).
    #[cfg_attr(feature = "serde", serde(default))]
    pub axis_in_parent: glam::Vec3,
    /// The axis in the child's sensor frame, unit, flexion positive.
    #[cfg_attr(feature = "serde", serde(default))]
    pub axis_in_child: glam::Vec3,
}

/// How much of the motion one hinge's fit needs it has seen
/// ([`Calibrator::hinge_progress`](crate::Calibrator::hinge_progress)):
/// what a guided session shows as a bar while the person walks.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct HingeProgress {
    /// The parent segment's sensor (thigh, upper arm).
    pub parent: String,
    /// The child segment's sensor (shank, forearm).
    pub child: String,
    /// Which hinge.
    pub hinge: Hinge,
    /// 0 to 100: the least of the fit's own measures against what
    /// [`finish`](crate::Calibrator::finish) accepts (the largest flexion
    /// against `min_hinge_flexion_deg`, the margins by which the axis's
    /// choice (J.5) and the flexion's sign (J.4) were made against
    /// `min_hinge_sign_margin`, the limit against the fit's residual) and
    /// of the samples fitted against one window of (J.3)'s (4 s at 100
    /// Hz, over which it holds the two worlds' relative heading); 100 only
    /// when the fit passes every check over at least that window, so at
    /// most 99 before.
    pub percent: f32,
    /// The largest flexion from the N-pose so far, degrees (0 before a
    /// fit).
    pub flexion_deg: f32,
    /// Why the fit is not accepted yet (`None` at 100 %): the refusal
    /// [`finish`](crate::Calibrator::finish) would give, naming the hinge.
    pub lacking: Option<CalibError>,
}

impl HingeProgress {
    /// The joint's name: `knee` or `elbow`, with the parent's side prefix
    /// (`r_`, `l_`) where its name has one: `r_knee` for `r_thigh`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Hinge, HingeProgress};
    ///
    /// let p = HingeProgress {
    ///     parent: "l_upper_arm".into(),
    ///     child: "l_forearm".into(),
    ///     hinge: Hinge::Elbow,
    ///     percent: 40.0,
    ///     flexion_deg: 12.0,
    ///     lacking: None,
    /// };
    /// assert_eq!(p.joint(), "l_elbow");
    /// ```
    #[must_use]
    pub fn joint(&self) -> String {
        let kind = match self.hinge {
            Hinge::Knee => "knee",
            Hinge::Elbow => "elbow",
        };
        let side = ["r_", "l_"]
            .into_iter()
            .find(|p| self.parent.starts_with(p))
            .unwrap_or("");
        alloc::format!("{side}{kind}")
    }

    /// Whether the fit is accepted (100 %).
    ///
    /// # Example
    ///
    /// See [`Calibrator::hinge_progress`](crate::Calibrator::hinge_progress).
    #[must_use]
    pub fn is_ready(&self) -> bool {
        self.lacking.is_none()
    }
}

/// Something a person should check or do again. The calibration was made;
/// whether it is good enough is the user's call.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Warning {
    /// A sensor moved a little during a still pose (below the error
    /// threshold, above the warning one).
    Unsteady {
        /// The sensor's name.
        name: String,
        /// The pose.
        phase: Phase,
        /// Its spread, in degrees RMS.
        rms_deg: f32,
    },
    /// Many samples of a still window were dropped as outliers.
    Outliers {
        /// The sensor's name.
        name: String,
        /// The pose.
        phase: Phase,
        /// How many were dropped.
        dropped: usize,
        /// Out of how many.
        total: usize,
    },
    /// An arm was raised less than a full T-pose.
    ArmLow {
        /// The arm sensor's name.
        name: String,
        /// Its rotation, in degrees.
        rotation_deg: f32,
    },
    /// An arm's raise plane was tilted far from the frontal plane.
    RaiseTilted {
        /// The arm sensor's name.
        name: String,
        /// The elevation of its forward estimate, in degrees.
        forward_elevation_deg: f32,
    },
    /// An arm's motion from N to T did not turn about one axis.
    RaiseNotPlanar {
        /// The arm sensor's name.
        name: String,
        /// The axis-fit residual, in degrees.
        residual_deg: f32,
    },
    /// The arms disagree on forward (below the error threshold).
    ArmsDisagree {
        /// The angle between them, in degrees.
        degrees: f32,
    },
    /// The trunk turned while the arms were raised (compensated by
    /// [`Method::Robust`]; not by [`Method::Paper`]).
    TrunkTurned {
        /// The turn about up, in degrees, positive to the left.
        degrees: f32,
        /// Whether the method removed it.
        compensated: bool,
    },
    /// The two knees' (or elbows') axes disagree on the body's right
    /// ([`Method::Functional`]): a hinge whose sensors are on other
    /// segments, or sensors that do not share a heading (6-axis).
    HingesDisagree {
        /// The angle between the two sides' horizontal axes, in degrees.
        degrees: f32,
    },
    /// An elbow the functional method could not use as a hinge (it barely
    /// flexed, it did not move as one, or its axis's sign or heading was
    /// not clear) was left out: its two sensors take the body's heading,
    /// as the static method gives every sensor, and the knees' fits stand.
    /// A forearm sensor turns with pronation, so a real elbow is a hinge
    /// only where the forearm did not pronate while it flexed.
    HingeLeftOut {
        /// The upper arm's sensor.
        parent: String,
        /// The forearm's sensor.
        child: String,
        /// Why, as the refusal would have said it.
        reason: String,
    },
    /// No raise was recorded: the arm axis came from the mean T-pose alone.
    NoRaise,
    /// One sensor's accelerometer, averaged over the N-pose, points
    /// farther from up than the limit while the others agree with it: it
    /// moved (its own acceleration on top of gravity), or its accelerometer
    /// is off.
    UpOff {
        /// The sensor's name.
        name: String,
        /// The angle between its mean specific force and up, degrees.
        angle_deg: f32,
        /// The limit, degrees.
        max_deg: f32,
    },
    /// The offsets were given, not measured ([`Method::Imported`]): nothing
    /// in this report was checked.
    Imported,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Unsteady {
                name,
                phase,
                rms_deg,
            } => write!(
                f,
                "{name} moved a little during the {phase} ({rms_deg:.2} deg RMS): stand still \
                 and record the {phase} again for a better result (or, in a recording that \
                 exists, take a stiller window)"
            ),
            Self::Outliers {
                name,
                phase,
                dropped,
                total,
            } => write!(
                f,
                "{name}: {dropped} of {total} {phase} samples were dropped as outliers: check \
                 the sensor's strap, and the magnetic surroundings"
            ),
            Self::ArmLow { name, rotation_deg } => write!(
                f,
                "{name} turned only {rotation_deg:.1} deg from N-pose to T-pose: raise the arms \
                 fully to horizontal"
            ),
            Self::RaiseTilted {
                name,
                forward_elevation_deg,
            } => write!(
                f,
                "{name} was raised in a plane tilted {forward_elevation_deg:+.1} deg: raise the \
                 arms straight out to the sides (the heading is still right; this is a check of \
                 the pose)"
            ),
            Self::RaiseNotPlanar { name, residual_deg } => write!(
                f,
                "{name} did not turn about one axis ({residual_deg:.1} deg RMS off): raise the \
                 arm in one smooth sideways motion, elbow straight"
            ),
            Self::UpOff {
                name,
                angle_deg,
                max_deg,
            } => write!(
                f,
                "{name}: its accelerometer points {angle_deg:.1} deg from up over the N-pose \
                 (at most {max_deg:.0}) while the others agree with up: it moved, or its \
                 accelerometer is off"
            ),
            Self::HingeLeftOut {
                parent,
                child,
                reason,
            } => write!(
                f,
                "the elbow {parent} -> {child} was left out of the calibration ({reason}); its \
                 sensors take the body's heading, as the static method gives them: bend the \
                 elbows without turning the palms to fit them"
            ),
            Self::HingesDisagree { degrees } => write!(
                f,
                "the two sides' hinge axes disagree on the body's right by {degrees:.1} deg: are \
                 the sensors on the segments they are named for, and do they share a heading \
                 (9-axis)?"
            ),
            Self::ArmsDisagree { degrees } => write!(
                f,
                "the arms disagree on forward by {degrees:.1} deg: raise both arms in the same \
                 plane, neither in front of the body"
            ),
            Self::TrunkTurned {
                degrees,
                compensated: true,
            } => write!(
                f,
                "the trunk turned {degrees:+.1} deg while the arms were raised (compensated): \
                 keep the hips facing forward"
            ),
            Self::TrunkTurned {
                degrees,
                compensated: false,
            } => write!(
                f,
                "the trunk turned {degrees:+.1} deg while the arms were raised, and this method \
                 does not compensate it: the heading is off by about as much; use the robust \
                 method or redo the T-pose facing forward"
            ),
            Self::Imported => f.write_str(
                "the offsets were given, not measured here: nothing about the poses was checked",
            ),
            Self::NoRaise => f.write_str(
                "no raise was recorded: the arm axis came from the T-pose alone; record the \
                 N-to-T motion as a raise phase to fit the axis to the whole motion",
            ),
        }
    }
}

fn fmt_stats(f: &mut fmt::Formatter<'_>, s: Option<&WindowStats>) -> fmt::Result {
    match s {
        Some(s) => write!(
            f,
            " {:>5}/{:<4} {:>6.2} {:>6.2}",
            s.used, s.dropped, s.rms_deg, s.max_deg
        ),
        None => write!(f, " {:>10} {:>6} {:>6}", "-", "", ""),
    }
}

impl fmt::Display for CalibrationReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let method = self.method.description();
        writeln!(f, "calibration report: {method}")?;
        // the name column is as wide as the longest name (14 at least)
        let w = self
            .sensors
            .iter()
            .map(|s| s.name.chars().count())
            .fold(14, usize::max);
        writeln!(
            f,
            "  {:<w$} {:<10} {:>10} {:>6} {:>6} {:>10} {:>6} {:>6}",
            "sensor", "role", "N used/drop", "rms", "max", "T used/drop", "rms", "max"
        )?;
        for s in &self.sensors {
            let role = match s.role {
                Role::Reference => "reference",
                Role::Arm(Side::Left) => "left arm",
                Role::Arm(Side::Right) => "right arm",
                Role::Segment => "segment",
            };
            write!(f, "  {:<w$} {:<10}", s.name, role)?;
            fmt_stats(f, Some(&s.npose))?;
            fmt_stats(f, s.tpose.as_ref())?;
            writeln!(f)?;
        }
        writeln!(f, "  (angles in degrees, to each window's mean)")?;
        for a in &self.arms {
            write!(
                f,
                "  arm {} ({}): turned {:.1} deg, forward estimate {:+.1} deg from horizontal",
                a.name,
                match a.side {
                    Side::Left => "left",
                    Side::Right => "right",
                },
                a.rotation_deg,
                a.forward_elevation_deg
            )?;
            match a.fit_residual_deg {
                Some(r) => writeln!(
                    f,
                    ", axis fit residual {r:.2} deg over {} samples",
                    a.axis_samples
                )?,
                None => writeln!(f, ", axis from {} sample(s)", a.axis_samples)?,
            }
        }
        for h in &self.hinges {
            writeln!(
                f,
                "  hinge {} -> {} ({}): axis fit residual {:.2} deg over {} samples, flexed up to \
                 {:.1} deg; both take their heading from it",
                h.parent,
                h.child,
                match h.hinge {
                    Hinge::Knee => "knee",
                    Hinge::Elbow => "elbow",
                },
                h.residual_deg,
                h.samples,
                h.flexion_deg
            )?;
        }
        if !self.hinges.is_empty() {
            let others: Vec<&str> = self
                .sensors
                .iter()
                .map(|s| s.name.as_str())
                .filter(|n| !self.hinges.iter().any(|h| h.parent == *n || h.child == *n))
                .collect();
            let from = if self.hinges.iter().any(|h| h.hinge == Hinge::Knee) {
                "the knees' mean axis"
            } else {
                "the elbows' mean axis"
            };
            writeln!(
                f,
                "  heading from the body's ({from}): {}",
                if others.is_empty() {
                    "no other sensor".into()
                } else {
                    others.join(", ")
                }
            )?;
        }
        match (self.headings, self.heading_spread_deg) {
            (SensorHeadings::Own, spread) => {
                write!(f, "  sensor headings: own (6-axis)")?;
                if let Some(d) = spread {
                    write!(
                        f,
                        ", the hinge sensors' headings of the body's right differ by up to {d:.0} deg"
                    )?;
                }
                writeln!(
                    f,
                    "; joint angles need the heading through the joints (accelerations)"
                )?;
            }
            (SensorHeadings::Shared, Some(d)) => writeln!(
                f,
                "  sensor headings: shared (the hinge sensors agree on the body's right within {d:.1} deg)"
            )?,
            (SensorHeadings::Shared, None) => writeln!(f, "  sensor headings: shared")?,
            (SensorHeadings::Unknown, _) => {}
        }
        if let Some(d) = self.arm_disagreement_deg {
            writeln!(
                f,
                "  arms disagree on forward by {d:.2} deg: the sum of their swings in front of the \
                 body, which their mean cancels (it is off by half their difference)"
            )?;
        }
        if let Some(t) = self.trunk_turn_deg {
            writeln!(
                f,
                "  trunk turned {t:+.2} deg about up between N-pose and T-pose"
            )?;
        }
        writeln!(
            f,
            "  forward direction {:+.1} deg from horizontal before projection",
            self.forward_elevation_deg
        )?;
        match self.up_checked_deg {
            Some(deg) => writeln!(
                f,
                "  up checked against gravity: within {deg:.1} deg for every sensor checked"
            )?,
            None => writeln!(
                f,
                "  up not checked (no accelerometer data): make sure up_glob is this world's up"
            )?,
        }
        if self.warnings.is_empty() {
            write!(f, "  result: good, nothing to redo")
        } else {
            write!(f, "  result: usable, but check:")?;
            for w in &self.warnings {
                write!(f, "\n  - {w}")?;
            }
            Ok(())
        }
    }
}
