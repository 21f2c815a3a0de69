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
