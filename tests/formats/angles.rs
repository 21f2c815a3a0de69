//! Joint angles out: a simulated session's ten-link angles written as CSV
//! and as an OpenSim `.mot`, read back by a small parser written from the
//! format's layout (test-only): the header counts agree, the columns are
//! named, and every value comes back bit for bit.

use mimu_calib::formats::FileError;
use mimu_calib::formats::angles::{AngleRow, AngleTable};
use mimu_calib::joints::{LowerBodyAngles, TenLinkAngles};
use mimu_calib::sim::{SEGMENT_NAMES, Session, SessionConfig};
use mimu_calib::skeleton::Skeleton;
use mimu_calib::{CalibrationOptions, Method, Vec3};

fn table() -> AngleTable {
    let session = Session::generate(&SessionConfig {
        movement_s: 1.0,
        ..SessionConfig::default()
    });
    let cal = session
        .calibrator(CalibrationOptions::default())
        .expect("valid")
        .finish(Method::Robust)
        .expect("calibrates");
    let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    let rig = Skeleton::paper_ten_link()
        .bind(&cal, &pairs)
        .expect("binds");
    let (mut pose, mut body) = (cal.new_pose(), rig.new_skeleton_pose());
    let mut t = AngleTable::of::<TenLinkAngles>();
    for k in session.phases.movement.clone() {
        cal.apply(session.frame(k), &mut pose).expect("valid");
        rig.solve(&pose, Vec3::ZERO, &mut body).expect("same rig");
        let a = TenLinkAngles::from_pose(rig.skeleton(), &body).expect("ten-link names");
        t.push(f64::from(k as u32) / 100.0, &a)
            .expect("finite, in order");
    }
    t
}

/// The `.mot` layout: a name, `key=value` lines up to `endheader`, a
/// tab-separated line of column names, then rows.
type Mot = (Vec<(String, String)>, Vec<String>, Vec<Vec<f64>>);

fn parse_mot(text: &str) -> Mot {
    let mut lines = text.lines();
    let _name = lines.next().expect("a name");
    let mut header = Vec::new();
    for line in lines.by_ref() {
        if line == "endheader" {
            break;
        }
        let (k, v) = line.split_once('=').expect("key=value");
        header.push((k.to_string(), v.to_string()));
    }
    let columns = lines
        .next()
        .expect("columns")
        .split('\t')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| {
            l.split('\t')
                .map(|v| v.parse().expect("a number"))
                .collect()
        })
        .collect();
    (header, columns, rows)
}

#[test]
fn ten_link_angles_round_trip_through_mot_and_csv() {
    let t = table();
    assert_eq!(t.columns.len(), 27);
    assert!(t.rows.len() >= 100);
    let mut mot = String::new();
    t.write_mot(&mut mot, "walking")
        .expect("a String takes all");
    let (header, columns, rows) = parse_mot(&mot);
    let get = |k: &str| header.iter().find(|(h, _)| h == k).map(|(_, v)| v.as_str());
    assert_eq!(get("version"), Some("1"));
    assert_eq!(get("nRows"), Some(t.rows.len().to_string().as_str()));
    assert_eq!(get("nColumns"), Some("28"));
    assert_eq!(get("inDegrees"), Some("yes"));
    assert_eq!(columns[0], "time");
    assert_eq!(
        columns[1..4],
        [
            "lumbar_flexion",
            "lumbar_abduction",
            "lumbar_internal_rotation"
        ]
    );
    assert!(columns.contains(&"r_knee_flexion".to_string()));
    assert_eq!(rows.len(), t.rows.len());
    for (row, (time, values)) in rows.iter().zip(&t.rows) {
        assert_eq!(row[0].to_bits(), time.to_bits());
        for (got, want) in row[1..].iter().zip(values) {
            assert_eq!(
                (*got as f32).to_bits(),
                want.to_bits(),
                "every value bit for bit"
            );
        }
    }
    let mut csv = String::new();
    t.write_csv(&mut csv).expect("a String takes all");
    let mut lines = csv.lines();
    assert_eq!(lines.next().expect("header").split(',').count(), 28);
    assert_eq!(lines.count(), t.rows.len());
}

#[test]
fn a_bad_row_is_refused_saying_where() {
    let mut t = AngleTable::of::<LowerBodyAngles>();
    assert_eq!(t.columns.len(), 18);
    assert!(
        LowerBodyAngles::columns()
            .iter()
            .all(|c| c.ends_with("_deg"))
    );
    t.push_row(0.0, vec![0.0; 18]).expect("valid");
    assert!(matches!(
        t.push_row(0.0, vec![0.0; 18]),
        Err(FileError::BadCsvLine { line: 3, .. })
    ));
    assert!(matches!(
        t.push_row(1.0, vec![0.0; 17]),
        Err(FileError::WrongLength {
            expected: 18,
            got: 17
        })
    ));
    let mut nan = vec![0.0; 18];
    nan[5] = f32::NAN;
    match t.push_row(1.0, nan) {
        Err(FileError::BadCsvLine { reason, .. }) => {
            assert!(reason.contains("r_knee_internal_rotation_deg"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(t.rows.len(), 1, "a refused row is not kept");
}

/// The angle set (issue 21, items 4 and 5) with the default options gives
/// the typed sets' columns and values (to float rounding: the set's table
/// is batched), with each shoulder's lock flag
/// added; it is 1 exactly where the typed shoulder says gimbal lock.
#[test]
fn the_default_angle_set_is_the_typed_sets_with_a_lock_flag_per_shoulder() {
    use mimu_calib::formats::angles::{AngleOptions, AngleSet};
    let session = Session::generate(&SessionConfig {
        movement_s: 2.0,
        ..SessionConfig::default()
    });
    let cal = session
        .calibrator(CalibrationOptions::default())
        .expect("valid")
        .finish(Method::Robust)
        .expect("calibrates");
    let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    let frames: Vec<(f64, Vec<_>)> = (0..session.n_frames())
        .step_by(7)
        .map(|k| (k as f64 / 100.0, session.frame(k).to_vec()))
        .collect();
    for skeleton in [
        Skeleton::paper_ten_link(),
        Skeleton::full_body_for_height(1.75).expect("a skeleton"),
    ] {
        let rig = skeleton.bind(&cal, &pairs).expect("binds");
        let set = AngleSet::new(rig.skeleton(), AngleOptions::default());
        let ours = AngleTable::of_frames_in(&set, &cal, &rig, &frames).expect("angles");
        let typed = if skeleton.segments().len() == 10 {
            AngleTable::of_frames::<TenLinkAngles>(&cal, &rig, &frames).expect("angles")
        } else {
            // the full body: the lower body's angles are among the set's
            AngleTable::of_frames::<LowerBodyAngles>(&cal, &rig, &frames).expect("angles")
        };
        for (i, c) in typed.columns.iter().enumerate() {
            let j = ours
                .columns
                .iter()
                .position(|o| o == c)
                .expect("the same column");
            // the set's table comes through the batch (Pipeline::push_batch),
            // the typed rows frame by frame: equal to float rounding
            for (a, b) in ours.rows.iter().zip(&typed.rows) {
                let d = (a.1[j] - b.1[i]).rem_euclid(360.0);
                assert!(d.min(360.0 - d) < 1e-3, "{c}: {} vs {}", a.1[j], b.1[i]);
            }
        }
        for side in ["r", "l"] {
            let Some(lock) = ours
                .columns
                .iter()
                .position(|c| *c == format!("{side}_shoulder_near_lock"))
            else {
                continue;
            };
            let elevation = ours
                .columns
                .iter()
                .position(|c| *c == format!("{side}_shoulder_elevation_deg"))
                .expect("ISB");
            let locked = ours.rows.iter().filter(|r| r.1[lock] > 0.5).count();
            assert!(locked > 0 && locked < ours.rows.len(), "{side}: {locked}");
            for r in &ours.rows {
                let e = r.1[elevation];
                assert_eq!(r.1[lock] > 0.5, !(5.0..=175.0).contains(&e), "{side}: {e}");
            }
        }
    }
}

/// With X-Z-Y shoulders and the anatomical pronation zero, the columns say
/// so, the shoulders are never locked in a session whose arms hang, raise
/// sideways and swing (X-Z-Y locks only straight forward), and the
/// pronation is the N-pose's plus 90.
#[test]
fn xzy_shoulders_and_anatomical_pronation_are_named_and_hold_through_a_session() {
    use mimu_calib::formats::angles::{AngleOptions, AngleSet};
    use mimu_calib::joints::{PronationZero, ShoulderSequence};
    let session = Session::generate(&SessionConfig::default());
    let cal = session
        .calibrator(CalibrationOptions::default())
        .expect("valid")
        .finish(Method::Robust)
        .expect("calibrates");
    let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    let rig = Skeleton::paper_ten_link()
        .bind(&cal, &pairs)
        .expect("binds");
    let frames: Vec<(f64, Vec<_>)> = (0..session.n_frames())
        .map(|k| (k as f64 / 100.0, session.frame(k).to_vec()))
        .collect();
    let options = AngleOptions {
        shoulder: ShoulderSequence::Xzy,
        pronation_zero: PronationZero::Anatomical,
    };
    let xzy =
        AngleTable::of_frames_in(&AngleSet::new(rig.skeleton(), options), &cal, &rig, &frames)
            .expect("angles");
    let isb = AngleTable::of_frames_in(
        &AngleSet::new(rig.skeleton(), AngleOptions::default()),
        &cal,
        &rig,
        &frames,
    )
    .expect("angles");
    let col = |t: &AngleTable, name: &str| {
        t.columns
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("{name}: {:?}", t.columns))
    };
    for side in ["r", "l"] {
        let lock = col(&xzy, &format!("{side}_shoulder_near_lock"));
        let flexion = col(&xzy, &format!("{side}_shoulder_xzy_flexion_deg"));
        let abduction = col(&xzy, &format!("{side}_shoulder_xzy_abduction_deg"));
        let isb_lock = col(&isb, &format!("{side}_shoulder_near_lock"));
        assert!(
            xzy.rows.iter().all(|r| r.1[lock] < 0.5),
            "{side}: X-Z-Y locked somewhere"
        );
        assert!(
            isb.rows.iter().any(|r| r.1[isb_lock] > 0.5),
            "{side}: ISB never locked"
        );
        // the largest step between frames: no jump
        let step = |c: usize| {
            xzy.rows
                .windows(2)
                .map(|w| (w[1].1[c] - w[0].1[c]).abs())
                .fold(0.0f32, f32::max)
        };
        for c in [flexion, abduction, flexion + 2] {
            assert!(step(c) < 10.0, "{}: {}", xzy.columns[c], step(c));
        }
        // the T-pose raises the arms about 90 deg sideways
        let tpose = session.phases.tpose.start + 10;
        assert!(
            (xzy.rows[tpose].1[abduction] - 90.0).abs() < 8.0,
            "{side}: {}",
            xzy.rows[tpose].1[abduction]
        );
        let pro = col(&xzy, &format!("{side}_elbow_pronation_anatomical_deg"));
        let npose_pro = col(&isb, &format!("{side}_elbow_internal_rotation_deg"));
        for (a, b) in xzy.rows.iter().zip(&isb.rows) {
            let d = (a.1[pro] - b.1[npose_pro] - 90.0 + 540.0) % 360.0 - 180.0;
            assert!(d.abs() < 1e-3, "{side}: {} vs {}", a.1[pro], b.1[npose_pro]);
        }
    }
}
