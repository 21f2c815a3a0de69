//! `Names::OpenSim` checked against OpenSim's Rajagopal 2015 model file
//! itself, coordinate by coordinate (issue 21, item 1): for each
//! coordinate a column is mapped to, the model's own joint axis is read
//! from `Rajagopal_2015.osim`, the child segment is turned 10 degrees about
//! it (every other segment as in N-pose, which is the model's default
//! pose: OpenSim's body frames, x forward, y up, z right, are the crate's
//! body frame), and the renamed, re-signed column must read +10.

use glam::{EulerRot, Quat, Vec3};
use mimu_calib::formats::angles::{
    AngleOptions, AngleSet, AngleTable, Names, OPENSIM_COORDINATES, OPENSIM_RANGES_DEG,
};
use mimu_calib::skeleton::{Skeleton, SkeletonPose};

const MODEL: &str = include_str!("../data/opensense_walk/Rajagopal_2015.osim");

/// The text between `start` and the next `end` after it.
fn between<'a>(text: &'a str, start: &str, end: &str) -> Option<&'a str> {
    let from = text.find(start)? + start.len();
    let to = text[from..].find(end)? + from;
    Some(&text[from..to])
}

fn numbers(text: &str) -> Vec<f32> {
    text.split_whitespace()
        .map(|x| x.parse().expect("a number"))
        .collect()
}

/// The joint that has coordinate `name`: its axis for that coordinate, in
/// its parent's frame (which is the parent body's at the default pose,
/// every joint's parent offset frame here being either unturned or turned
/// as its child's), scaled by the slope of the joint's linear function of
/// the coordinate (`None` for a joint whose axes are other functions of
/// it), and the coordinate's range in degrees.
fn model_axis(name: &str) -> (Option<Vec3>, [f32; 2]) {
    let coordinate = between(
        MODEL,
        &format!("<Coordinate name=\"{name}\">"),
        "</Coordinate>",
    )
    .expect("the coordinate");
    let range = numbers(between(coordinate, "<range>", "</range>").expect("a range"));
    let range = [range[0].to_degrees(), range[1].to_degrees()];
    // the joint block that holds it
    let at = MODEL
        .find(&format!("<Coordinate name=\"{name}\">"))
        .expect("there");
    let open = MODEL[..at].rfind("Joint name=\"").expect("in a joint");
    let kind_start = MODEL[..open].rfind('<').expect("a tag") + 1;
    let kind = &MODEL[kind_start..open + "Joint".len()];
    let block = between(&MODEL[kind_start - 1..], ">", &format!("</{kind}>")).expect("closed");
    let parent_orientation = {
        let frame = between(block, "<PhysicalOffsetFrame", "</PhysicalOffsetFrame>")
            .expect("a parent offset frame");
        let o = numbers(between(frame, "<orientation>", "</orientation>").expect("turned"));
        // OpenSim's body-fixed X-Y-Z
        Quat::from_euler(EulerRot::XYZ, o[0], o[1], o[2])
    };
    let axis = if kind == "CustomJoint" {
        if parent_orientation != Quat::IDENTITY {
            // the walker knee: its axes turn with its angle
            return (None, range);
        }
        let transform = block
            .split("<TransformAxis name=\"rotation")
            .skip(1)
            .find(|t| between(t, "<coordinates>", "</coordinates>").map(str::trim) == Some(name))
            .and_then(|t| t.split("</TransformAxis>").next())
            .expect("a rotation about the coordinate");
        let a = numbers(between(transform, "<axis>", "</axis>").expect("an axis"));
        // the turn is `slope * coordinate` (a LinearFunction)
        let Some(slope) = between(transform, "<LinearFunction", "</LinearFunction>")
            .and_then(|f| between(f, "<coefficients>", "</coefficients>"))
            .map(|c| numbers(c)[0])
        else {
            return (None, range);
        };
        Vec3::new(a[0], a[1], a[2]) * slope
    } else {
        assert_eq!(kind, "PinJoint", "{name}");
        parent_orientation * Vec3::Z
    };
    let axis = Some(axis);
    (axis, range)
}

/// The child segment that `coordinate` turns.
fn child_of(coordinate: &str) -> String {
    let side = if coordinate.ends_with("_l") { "l" } else { "r" };
    let joint = coordinate.trim_end_matches("_r").trim_end_matches("_l");
    let segment = match joint {
        "lumbar_extension" | "lumbar_bending" | "lumbar_rotation" => return "thorax".into(),
        "hip_flexion" | "hip_adduction" | "hip_rotation" => "thigh",
        "knee_angle" => "shank",
        "ankle_angle" => "foot",
        "arm_flex" | "arm_add" | "arm_rot" => "upper_arm",
        "elbow_flex" | "pro_sup" => "forearm",
        other => unreachable!("no segment for {other}"),
    };
    format!("{side}_{segment}")
}

/// The OpenSim-named row with `child` turned by `child_turn` relative to
/// its parent (everything else in N-pose, the elbows' pronation zero
/// aside).
fn opensim_row(skeleton: &Skeleton, child: &str, child_turn: Quat) -> (Vec<String>, Vec<f32>) {
    let n = skeleton.segments().len();
    let mut scene_from_seg = vec![Quat::IDENTITY; n];
    let c = skeleton.segment_index(child).expect("a segment");
    scene_from_seg[c] = child_turn;
    // what hangs from the child turns with it
    for (i, g) in skeleton.segments().iter().enumerate() {
        if let Some(p) = g.parent
            && scene_from_seg[p] != Quat::IDENTITY
            && i != c
        {
            scene_from_seg[i] = scene_from_seg[p];
        }
    }
    let pose = SkeletonPose {
        scene_from_seg,
        parent_from_child: vec![Quat::IDENTITY; n],
        joint_m: vec![Vec3::ZERO; n],
        end_m: vec![Vec3::ZERO; n],
    };
    let set = AngleSet::new(skeleton, AngleOptions::OPENSIM);
    let mut row = Vec::new();
    set.values(&pose, &mut row).expect("of the skeleton");
    let mut table = AngleTable {
        columns: set.columns().to_vec(),
        rows: vec![],
    };
    table.push_row(0.0, row).expect("finite");
    let named = table.named(Names::OpenSim);
    (named.columns, named.rows[0].1.clone())
}

#[test]
fn every_opensim_coordinate_reads_plus_10_for_10_degrees_about_the_models_own_axis() {
    let skeleton = Skeleton::full_body_for_height(1.75).expect("a skeleton");
    let (columns, at_npose) = opensim_row(&skeleton, "pelvis", Quat::IDENTITY);
    // every mapped coordinate is in the full body's table, and in the model
    for (_, coordinate, _) in OPENSIM_COORDINATES {
        assert!(
            columns.iter().any(|c| c == coordinate),
            "{coordinate} not written"
        );
        assert!(MODEL.contains(&format!("<Coordinate name=\"{coordinate}\">")));
    }
    for (k, coordinate) in columns.iter().enumerate() {
        let (axis, range) = model_axis(coordinate);
        let child = child_of(coordinate);
        let turn = match axis {
            Some(axis) => Quat::from_axis_angle(axis.normalize(), 10f32.to_radians()),
            None => {
                // the walker knee turns about axes that are functions of
                // its angle: its sign is its range's, flexion only (the
                // shank swinging back, about -z)
                assert!(coordinate.starts_with("knee_angle"), "{coordinate}");
                assert!(
                    range[0] >= 0.0 && range[1] >= 90.0,
                    "{coordinate}: {range:?}"
                );
                Quat::from_rotation_z(-10f32.to_radians())
            }
        };
        let (names, row) = opensim_row(&skeleton, &child, turn);
        assert_eq!(names, columns);
        let moved = row[k] - at_npose[k];
        eprintln!("{coordinate}: axis {axis:?}, {moved:.2} for 10 deg");
        assert!(
            (moved - 10.0).abs() < 1.0,
            "{coordinate}: {moved} for +10 deg about {axis:?}"
        );
    }
}

#[test]
fn the_opensim_pronation_zero_is_palms_forward_and_within_the_models_range_at_npose() {
    // at N-pose (palms on the thighs) the forearm is pronated 90 degrees
    // from the anatomical position, the model's zero: pro_sup = 90, the
    // end of its 0..90 range; everything else 0
    let skeleton = Skeleton::full_body_for_height(1.75).expect("a skeleton");
    let (columns, row) = opensim_row(&skeleton, "pelvis", Quat::IDENTITY);
    for (c, v) in columns.iter().zip(&row) {
        let (_, range) = model_axis(c);
        let expected = if c.starts_with("pro_sup") { 90.0 } else { 0.0 };
        assert!((v - expected).abs() < 1e-3, "{c}: {v}");
        assert!(
            *v >= range[0] - 1e-3 && *v <= range[1] + 1e-3,
            "{c}: {v} outside {range:?}"
        );
    }
}

#[test]
fn the_opensim_ranges_are_the_model_files() {
    let mut written: Vec<&str> = OPENSIM_COORDINATES.iter().map(|c| c.1).collect();
    written.sort_unstable();
    let mut ranged: Vec<&str> = OPENSIM_RANGES_DEG.iter().map(|c| c.0).collect();
    ranged.sort_unstable();
    assert_eq!(written, ranged, "a range for every coordinate written");
    for (name, lo, hi) in OPENSIM_RANGES_DEG {
        let (_, range) = model_axis(name);
        assert!(
            (range[0] - lo).abs() < 1e-3 && (range[1] - hi).abs() < 1e-3,
            "{name}: {range:?} in the model, ({lo}, {hi}) here"
        );
        let coordinate = between(
            MODEL,
            &format!("<Coordinate name=\"{name}\">"),
            "</Coordinate>",
        )
        .expect("there");
        assert_eq!(
            between(coordinate, "<clamped>", "</clamped>"),
            Some("true"),
            "{name}"
        );
    }
}
