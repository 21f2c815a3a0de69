//! Renders the calibrated ten-link skeleton of a simulated session in
//! N-pose and in one moving frame, front and side views, to an SVG file.
//!
//! ```text
//! cargo run --release --example picture                 # writes docs/skeleton.svg
//! cargo run --release --example picture -- out.svg
//! ```

use std::fmt::Write as _;

use mimu_calib::sim::{SEGMENT_NAMES, Session, SessionConfig};
use mimu_calib::skeleton::{Skeleton, SkeletonPose};
use mimu_calib::{CalibrationOptions, Method, Vec3};

const PANEL_W: f32 = 260.0;
const PANEL_H: f32 = 330.0;
const PX_PER_M: f32 = 135.0;

/// Projects a scene point (x forward, y up, z right) onto a panel.
#[derive(Clone, Copy)]
enum View {
    /// Looking at the person's face: their right is on the viewer's left.
    Front,
    /// Looking at the person's right side: forward is to the viewer's right.
    Side,
}

fn project(p: Vec3, view: View, origin: (f32, f32)) -> (f32, f32) {
    let h = match view {
        View::Front => -p.z,
        View::Side => p.x,
    };
    (origin.0 + h * PX_PER_M, origin.1 - p.y * PX_PER_M)
}

fn colour(name: &str) -> &'static str {
    if name.starts_with("r_") {
        "#c0392b" // right: red
    } else if name.starts_with("l_") {
        "#2471a3" // left: blue
    } else {
        "#333333"
    }
}

fn panel(
    svg: &mut String,
    skeleton: &Skeleton,
    pose: &SkeletonPose,
    view: View,
    x0: f32,
    title: &str,
) {
    let origin = (x0 + PANEL_W / 2.0, PANEL_H - 25.0);
    let _ = writeln!(
        svg,
        r##"<rect x="{x0}" y="0" width="{PANEL_W}" height="{PANEL_H}" fill="#fbfbfb" stroke="#dddddd"/>"##
    );
    let _ = writeln!(
        svg,
        r##"<text x="{}" y="18" font-family="sans-serif" font-size="13" text-anchor="middle" fill="#222">{title}</text>"##,
        x0 + PANEL_W / 2.0
    );
    let ground = project(Vec3::ZERO, view, origin).1;
    let _ = writeln!(
        svg,
        r##"<line x1="{}" y1="{ground}" x2="{}" y2="{ground}" stroke="#bbbbbb"/>"##,
        x0 + 10.0,
        x0 + PANEL_W - 10.0
    );
    // Far side first, so that the near limbs are drawn over it.
    let mut order: Vec<usize> = (0..skeleton.segments().len()).collect();
    let depth = |i: usize| match view {
        View::Front => pose.end_m[i].x, // nearer the viewer: more forward
        View::Side => pose.end_m[i].z,  // nearer the viewer: more to the right
    };
    order.sort_by(|&a, &b| depth(a).total_cmp(&depth(b)));
    for i in order {
        let name = &skeleton.segments()[i].name;
        let (x1, y1) = project(pose.joint_m[i], view, origin);
        let (x2, y2) = project(pose.end_m[i], view, origin);
        let _ = writeln!(
            svg,
            r#"<line x1="{x1:.1}" y1="{y1:.1}" x2="{x2:.1}" y2="{y2:.1}" stroke="{}" stroke-width="6" stroke-linecap="round"><title>{name}</title></line>"#,
            colour(name)
        );
        let _ = writeln!(
            svg,
            r##"<circle cx="{x1:.1}" cy="{y1:.1}" r="3.5" fill="#111"/>"##
        );
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "docs/skeleton.svg".into());
    let session = Session::generate(&SessionConfig {
        seed: 5,
        noise_deg: 0.3,
        heading_deg: Some(130.0), // any heading: the scene frame normalises it away
        movement_s: 3.0,
        ..SessionConfig::default()
    });
    let calibration = session
        .calibrator(CalibrationOptions::default())?
        .finish(Method::Robust)?;
    let skeleton = Skeleton::paper_ten_link();
    let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    let rig = skeleton.bind(&calibration, &pairs)?;
    let (mut pose, mut n_pose, mut moving) = (
        calibration.new_pose(),
        rig.new_skeleton_pose(),
        rig.new_skeleton_pose(),
    );
    let hip_height =
        (mimu_calib::skeleton::winter::THIGH + mimu_calib::skeleton::winter::SHANK) * 1.75;
    let root = Vec3::new(0.0, hip_height, 0.0);
    calibration.apply(session.frame(session.phases.npose.start), &mut pose)?;
    rig.solve(&pose, root, &mut n_pose)?;
    let k = session.phases.movement.start + 220; // mid-stride, arms down
    calibration.apply(session.frame(k), &mut pose)?;
    rig.solve(&pose, root, &mut moving)?;

    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" viewBox="0 0 {} {}">"#,
        4.0 * PANEL_W,
        PANEL_H + 22.0,
        4.0 * PANEL_W,
        PANEL_H + 22.0
    );
    panel(
        &mut svg,
        &skeleton,
        &n_pose,
        View::Front,
        0.0,
        "N-pose, front",
    );
    panel(
        &mut svg,
        &skeleton,
        &n_pose,
        View::Side,
        PANEL_W,
        "N-pose, right side",
    );
    panel(
        &mut svg,
        &skeleton,
        &moving,
        View::Front,
        2.0 * PANEL_W,
        "walking, front",
    );
    panel(
        &mut svg,
        &skeleton,
        &moving,
        View::Side,
        3.0 * PANEL_W,
        "walking, right side",
    );
    let _ = writeln!(
        svg,
        r##"<text x="8" y="{}" font-family="sans-serif" font-size="11" fill="#555">mimu-calib: the paper's ten-link model (Winter's proportions, 1.75 m), calibrated from a simulated N/T-pose session (robust method). Red: right, blue: left.</text>"##,
        PANEL_H + 15.0
    );
    svg.push_str("</svg>\n");
    if let Some(dir) = std::path::Path::new(&path).parent()
        && !dir.as_os_str().is_empty()
    {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(&path, svg)?;
    println!("wrote {path}");
    Ok(())
}
