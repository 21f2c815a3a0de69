//! What the live application shows: the joint angles of its last frame,
//! the heading through the joints in a line, and the notes about the
//! sensors' headings. Text and numbers only; the shells lay them out.

use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;

use crate::body::heading::{Rating, SensorHeading};
use crate::body::joints::{ShoulderCardanAngles, ShoulderSequence};
use crate::calib::phase::Side;
use crate::pipeline::{Heading, Pipeline};

/// The angles the live application shows, degrees, from its last frame
/// (NaN where the skeleton lacks the joint).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiveAngles {
    /// Hip flexion, right and left.
    pub hip_flexion_deg: [f32; 2],
    /// Knee flexion, right and left.
    pub knee_flexion_deg: [f32; 2],
    /// Shoulder elevation (ISB), right and left.
    pub shoulder_elevation_deg: [f32; 2],
    /// Whether each shoulder is near its ISB gimbal lock (the arm hanging).
    pub shoulder_near_lock: [bool; 2],
    /// Elbow flexion, right and left.
    pub elbow_flexion_deg: [f32; 2],
    /// The shoulders' sequence asked for.
    pub shoulder: ShoulderSequence,
    /// The shoulders (right, left) in that sequence when it is not ISB's.
    pub shoulders: Option<[ShoulderCardanAngles; 2]>,
}

impl LiveAngles {
    /// The angles of `pipeline`'s last frame, the shoulders also in
    /// `shoulder`'s sequence: what [`LiveApp::angles`](super::LiveApp::angles)
    /// shows, for any pipeline (a simulation's truth beside it).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, joints::ShoulderSequence, live::app::LiveAngles};
    /// use mimu_calib::pipeline::Pipeline;
    /// use mimu_calib::sim::{Session, SessionConfig};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let mut pipeline = Pipeline::for_calibration(calibration)?;
    /// pipeline.push(0.0, session.frame(session.phases.npose.start))?;
    /// let a = LiveAngles::of(&pipeline, ShoulderSequence::Isb);
    /// assert!(a.knee_flexion_deg.iter().all(|k| k.abs() < 2.0)); // standing
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn of(pipeline: &Pipeline, shoulder: ShoulderSequence) -> Self {
        let a = |name: &str| pipeline.angle_deg(name).unwrap_or(f32::NAN);
        let both = |what: &str| [a(&format!("r_{what}")), a(&format!("l_{what}"))];
        let lock = both("shoulder_near_lock");
        Self {
            hip_flexion_deg: both("hip_flexion_deg"),
            knee_flexion_deg: both("knee_flexion_deg"),
            shoulder_elevation_deg: both("shoulder_elevation_deg"),
            shoulder_near_lock: [lock[0] > 0.5, lock[1] > 0.5],
            elbow_flexion_deg: both("elbow_flexion_deg"),
            shoulder,
            shoulders: other_shoulders(shoulder, pipeline),
        }
    }
}

/// The shoulders (right, left) in `sequence` when it is not ISB's (which
/// the pipeline's angles have): the upper arms relative to the thorax in
/// the pipeline's last body.
fn other_shoulders(
    sequence: ShoulderSequence,
    pipeline: &Pipeline,
) -> Option<[ShoulderCardanAngles; 2]> {
    let at = |name: &str| {
        pipeline
            .skeleton()
            .segment_index(name)
            .and_then(|i| pipeline.body().scene_from_seg.get(i).copied())
    };
    let thorax = at("thorax")?;
    Some([
        sequence.cardan(thorax.conjugate() * at("r_upper_arm")?, Side::Right)?,
        sequence.cardan(thorax.conjugate() * at("l_upper_arm")?, Side::Left)?,
    ])
}

impl core::fmt::Display for LiveAngles {
    /// The terminal's line: knee, hip, shoulder and elbow, right and left.
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let [kr, kl] = self.knee_flexion_deg;
        let [hr, hl] = self.hip_flexion_deg;
        let [er, el] = self.elbow_flexion_deg;
        write!(
            f,
            "knee flexion R {kr:6.1} L {kl:6.1} | hip flexion R {hr:6.1} L {hl:6.1} | "
        )?;
        match &self.shoulders {
            Some([r, l]) => {
                let lock =
                    |s: &ShoulderCardanAngles| if s.gimbal_lock { " (near lock)" } else { "" };
                let name = if self.shoulder == ShoulderSequence::Xzy {
                    "X-Z-Y"
                } else {
                    "Z-X-Y"
                };
                write!(
                    f,
                    "shoulder flexion/abduction ({name}) R {:6.1}/{:6.1}{} L {:6.1}/{:6.1}{}",
                    r.flexion_deg,
                    r.abduction_deg,
                    lock(r),
                    l.flexion_deg,
                    l.abduction_deg,
                    lock(l)
                )?;
            }
            None => {
                let [sr, sl] = self.shoulder_elevation_deg;
                write!(f, "shoulder elevation R {sr:6.1} L {sl:6.1}")?;
            }
        }
        write!(f, " | elbow flexion R {er:6.1} L {el:6.1}")
    }
}

/// The heading through the joints in a line: how many sensors are
/// tracked (and still settling), the largest correction, and those
/// sending no accelerations.
pub(crate) fn heading_status(
    headings: &[SensorHeading],
    names: &[String],
    no_acc: &[bool],
) -> String {
    let corrected = headings
        .iter()
        .filter(|x| !matches!(x.rating, Rating::Reference | Rating::NoJoint))
        .count();
    let tracking = headings
        .iter()
        .filter(|x| x.rating == Rating::Tracking)
        .count();
    let settling = headings
        .iter()
        .filter(|x| x.rating == Rating::Settling)
        .count();
    let worst = headings
        .iter()
        .map(|x| x.delta_deg.abs())
        .fold(0.0f32, f32::max);
    let missing: Vec<&str> = names
        .iter()
        .zip(no_acc)
        .filter(|(_, m)| **m)
        .map(|(n, _)| n.as_str())
        .collect();
    let mut line = format!("heading {tracking}/{corrected} tracking");
    if settling > 0 {
        line.push_str(&format!(", {settling} settling (keep moving)"));
    }
    line.push_str(&format!(", up to {worst:.1} deg"));
    if !missing.is_empty() {
        line.push_str(&format!(", no accelerations from {}", missing.join(", ")));
    }
    line
}

/// What the calibration cannot know when its sensors do not share a
/// heading (6-axis IMUs), said after the report; `None` when they do, or
/// when the protocol does not say and need not (`asks_heading` false: the
/// crate's own boards, the paper's BNO055s in 9-axis NDOF mode).
pub(crate) fn heading_note(
    names: &[String],
    shared: &[Option<bool>],
    asks_heading: bool,
    heading: Heading,
) -> Option<String> {
    let pick = |want: Option<bool>| -> Vec<&str> {
        names
            .iter()
            .zip(shared)
            .filter(|(_, s)| **s == want)
            .map(|(n, _)| n.as_str())
            .collect()
    };
    let (six, unknown) = (pick(Some(false)), pick(None));
    let mut note = String::new();
    if !six.is_empty() {
        note.push_str(&format!(
            "\nheading not shared: {} report 6-axis orientations, each in a heading of its own: \
             their segments' headings are right at the N-pose and drift after it (SlimeVR \
             assumes 0.15-0.40 deg/s, 9-24 deg a minute), and so do the joint angles about the \
             vertical; {}\n",
            six.join(", "),
            if heading == Heading::Joints {
                "--heading joints is on: each one's heading error is estimated through the \
                 joints and taken out once the person moves (the status shows each)"
            } else {
                "run with --heading joints to take that out through the joints (the \
                 trackers' accelerations needed), or put the trackers in 9-axis mode (see the \
                 README's SlimeVR section)"
            }
        ));
    }
    if asks_heading && !unknown.is_empty() {
        note.push_str(&format!(
            "\nheading: {} did not say whether they fuse a magnetometer (older firmware): if \
             they run 6-axis, their headings are their own and drift after the N-pose\n",
            unknown.join(", ")
        ));
    }
    (!note.is_empty()).then_some(note)
}
