//! The joint angles `mimu live` shows: on the terminal's status line and
//! in the page's state, with the shoulders in the sequence asked for.

use mimu_calib::Side;
use mimu_calib::joints::ShoulderCardanAngles;
use mimu_calib::pipeline::Pipeline;

use crate::calibrated::Shoulder;

/// The shoulders (right, left) in `shoulder`'s sequence when it is not
/// ISB's (which the pipeline's angles have): the upper arms relative to
/// the thorax in the pipeline's last body.
fn other_shoulders(shoulder: Shoulder, pipeline: &Pipeline) -> Option<[ShoulderCardanAngles; 2]> {
    let sequence = shoulder.sequence();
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

/// The pipeline's last angle in column `name` (NaN if it has none: a
/// skeleton without that joint).
fn angle(pipeline: &Pipeline, name: &str) -> f32 {
    pipeline.angle_deg(name).unwrap_or(f32::NAN)
}

/// The terminal's line of angles.
pub fn terminal_line(pipeline: &Pipeline, shoulder: Shoulder) -> String {
    let a = |name: &str| angle(pipeline, name);
    let shoulders = match other_shoulders(shoulder, pipeline).as_ref() {
        Some([r, l]) => {
            let lock = |s: &ShoulderCardanAngles| if s.gimbal_lock { " (near lock)" } else { "" };
            format!(
                "shoulder flexion/abduction ({}) R {:6.1}/{:6.1}{} L {:6.1}/{:6.1}{}",
                if shoulder == Shoulder::Xzy {
                    "X-Z-Y"
                } else {
                    "Z-X-Y"
                },
                r.flexion_deg,
                r.abduction_deg,
                lock(r),
                l.flexion_deg,
                l.abduction_deg,
                lock(l)
            )
        }
        None => format!(
            "shoulder elevation R {:6.1} L {:6.1}",
            a("r_shoulder_elevation_deg"),
            a("l_shoulder_elevation_deg")
        ),
    };
    format!(
        "knee flexion R {:6.1} L {:6.1} | hip flexion R {:6.1} L {:6.1} | {shoulders} | elbow flexion R {:6.1} L {:6.1}",
        a("r_knee_flexion_deg"),
        a("l_knee_flexion_deg"),
        a("r_hip_flexion_deg"),
        a("l_hip_flexion_deg"),
        a("r_elbow_flexion_deg"),
        a("l_elbow_flexion_deg"),
    )
}

/// The page's angles: the plot's series, the shoulders' sequence and lock
/// flags, and the shoulders in that sequence when it is not ISB's.
pub fn page_json(pipeline: &Pipeline, shoulder: Shoulder) -> serde_json::Value {
    let a = |name: &str| angle(pipeline, name);
    let sequence = match shoulder {
        Shoulder::Isb => "isb",
        Shoulder::Xzy => "xzy",
        Shoulder::Zxy => "zxy",
    };
    let mut angles = serde_json::json!({
        "r_hip_flexion": a("r_hip_flexion_deg"),
        "l_hip_flexion": a("l_hip_flexion_deg"),
        "r_knee_flexion": a("r_knee_flexion_deg"),
        "l_knee_flexion": a("l_knee_flexion_deg"),
        "r_shoulder_elevation": a("r_shoulder_elevation_deg"),
        "l_shoulder_elevation": a("l_shoulder_elevation_deg"),
        "r_elbow_flexion": a("r_elbow_flexion_deg"),
        "l_elbow_flexion": a("l_elbow_flexion_deg"),
        "shoulder_sequence": sequence,
        "r_shoulder_near_lock": a("r_shoulder_near_lock") > 0.5,
        "l_shoulder_near_lock": a("l_shoulder_near_lock") > 0.5,
    });
    if let (Some([r, l]), Some(map)) = (other_shoulders(shoulder, pipeline), angles.as_object_mut())
    {
        for (side, s) in [("r", r), ("l", l)] {
            map.insert(format!("{side}_shoulder_flexion"), s.flexion_deg.into());
            map.insert(format!("{side}_shoulder_abduction"), s.abduction_deg.into());
            map.insert(
                format!("{side}_shoulder_internal_rotation"),
                s.internal_rotation_deg.into(),
            );
            map.insert(format!("{side}_shoulder_near_lock"), s.gimbal_lock.into());
        }
    }
    angles
}
