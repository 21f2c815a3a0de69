//! The page's state, as JSON: what the library's live application shows,
//! in the keys the page's script reads (`web/index.html`).

use mimu_calib::joints::ShoulderSequence;
use mimu_calib::live::app::{LiveAngles, LiveApp};
use mimu_calib::live::sim::SimPerson;
use mimu_calib::pipeline::Pipeline;

use crate::web::Web;

/// With --simulate: the simulated person's true angles at the time of the
/// application's last frame, beside its own on the page (`"truth"`), for
/// a person who compares and for the tests.
pub struct Truth<'a> {
    person: &'a SimPerson,
    pipeline: Pipeline,
    frame: Vec<mimu_calib::Quat>,
}

impl<'a> Truth<'a> {
    /// The truth of `person`: its session's true mountings and body frame,
    /// on its undrifted orientations.
    pub fn new(person: &'a SimPerson) -> Option<Self> {
        let s = person.session();
        let t = &s.truth;
        let names = mimu_calib::sim::SEGMENT_NAMES;
        let sensors: Vec<_> = names
            .iter()
            .enumerate()
            .map(|(i, n)| {
                (
                    *n,
                    mimu_calib::sim::Session::role(i),
                    t.seg_from_body_n[i],
                    t.seg_from_sensor[i],
                )
            })
            .collect();
        let truth = mimu_calib::Calibration::from_offsets(
            s.config.up_glob.normalize(),
            t.glob_from_body_n,
            "pelvis",
            &sensors,
        )
        .ok()?;
        Some(Self {
            person,
            pipeline: Pipeline::for_calibration(truth).ok()?,
            frame: vec![mimu_calib::Quat::IDENTITY; names.len()],
        })
    }

    /// The true angles at host time `t_s`.
    fn angles_at(&mut self, t_s: f64, shoulder: ShoulderSequence) -> Option<LiveAngles> {
        for (i, q) in self.frame.iter_mut().enumerate() {
            *q = self.person.true_orientation(i, t_s * 1e6);
        }
        self.pipeline.push(t_s, &self.frame).ok()?;
        Some(LiveAngles::of(&self.pipeline, shoulder))
    }
}

/// Publishes the application's state at host time `t_s`, as `version`
/// (with the truth beside its angles, simulating).
pub fn publish(app: &LiveApp, web: &Web, version: u64, t_s: f64, truth: Option<&mut Truth<'_>>) {
    let boards: Vec<serde_json::Value> = app
        .boards_view()
        .map(|(name, state, status, heading)| {
            serde_json::json!({
                "name": name,
                "state": state.to_string(),
                "rate_hz": status.map_or(0.0, |s| s.rate_hz),
                "lost": status.map_or(0, |s| s.counters.lost),
                "received": status.map_or(0, |s| s.counters.received),
                "heading_deg": heading.map(|h| h.delta_deg),
                "heading_rating": heading.map(|h| h.rating.name()),
                "heading_uncertainty_deg": heading
                    .map(|h| h.uncertainty_deg)
                    .filter(|u| u.is_finite()),
            })
        })
        .collect();
    let skeleton = app.body().map(|(skeleton, body)| {
        let segments = skeleton.segments();
        serde_json::json!({
            "names": segments.iter().map(|s| s.name.clone()).collect::<Vec<_>>(),
            "parents": segments.iter().map(|s| s.parent.map_or(-1, |p| p as i64)).collect::<Vec<_>>(),
            "joints_m": body.joint_m.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
            "ends_m": body.end_m.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
        })
    });
    let shown = app.angles();
    // the truth at the time of the frame the angles are of
    let truth = match (truth, &shown, app.pipeline().and_then(Pipeline::t_s)) {
        (Some(truth), Some(a), Some(t)) => truth.angles_at(t, a.shoulder).as_ref().map(angles),
        _ => None,
    };
    let (active, file, duration_s) = app.recording();
    let (prompt, countdown, still) = app.prompt();
    let (report, redo) = app.report();
    let json = serde_json::json!({
        "version": version,
        "t_s": t_s,
        "boards": boards,
        "all_live": app.all_live(),
        "stage": app.stage(),
        "method": app.method(),
        "hinges": app
            .hinges()
            .iter()
            .map(|h| (h.joint(), serde_json::json!(h.percent.round())))
            .collect::<serde_json::Map<String, serde_json::Value>>(),
        "next": app.next(),
        "prompt": prompt,
        "countdown": countdown,
        "still": still,
        "messages": app.messages().collect::<Vec<_>>(),
        "report": report,
        "redo": redo,
        "skeleton": skeleton,
        "angles": shown.as_ref().map(angles),
        "frame_t_s": app.pipeline().and_then(Pipeline::t_s),
        "truth": truth,
        "recording": {"active": active, "file": file, "duration_s": duration_s},
        "heading": app.heading().name(),
        "heading_status": app.heading_status(),
    })
    .to_string();
    if let Ok(mut shared) = web.shared.lock() {
        shared.json = json;
        shared.version = version;
    }
}

/// The page's angles: the plot's series, the shoulders' sequence and lock
/// flags, and the shoulders in that sequence when it is not ISB's.
fn angles(a: &LiveAngles) -> serde_json::Value {
    let sequence = match a.shoulder {
        ShoulderSequence::Isb => "isb",
        ShoulderSequence::Xzy => "xzy",
        ShoulderSequence::Zxy => "zxy",
    };
    let mut angles = serde_json::json!({
        "r_hip_flexion": a.hip_flexion_deg[0],
        "l_hip_flexion": a.hip_flexion_deg[1],
        "r_knee_flexion": a.knee_flexion_deg[0],
        "l_knee_flexion": a.knee_flexion_deg[1],
        "r_shoulder_elevation": a.shoulder_elevation_deg[0],
        "l_shoulder_elevation": a.shoulder_elevation_deg[1],
        "r_elbow_flexion": a.elbow_flexion_deg[0],
        "l_elbow_flexion": a.elbow_flexion_deg[1],
        "shoulder_sequence": sequence,
        "r_shoulder_near_lock": a.shoulder_near_lock[0],
        "l_shoulder_near_lock": a.shoulder_near_lock[1],
    });
    if let (Some([r, l]), Some(map)) = (a.shoulders, angles.as_object_mut()) {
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
