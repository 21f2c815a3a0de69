//! OpenSim orientation tables: a file OpenSim itself wrote reads with the
//! same orientations as the CSV converted from it independently, writes
//! back to a file that reads the same, and every malformed line is named.

#![cfg(feature = "csv")]

use mimu_calib::formats::FileError;
use mimu_calib::formats::sto::{read_sto, write_sto};

const OPENSIM: &str =
    include_str!("../data/opensense/MT_012005D6_009-quaternions_calibration_trial_Facing_negX.sto");

#[test]
fn a_table_opensim_wrote_reads_and_writes_back_the_same() {
    let (header, r) = read_sto(OPENSIM.as_bytes()).expect("OpenSim's own file");
    assert_eq!(header.data_rate_hz, Some(100.0));
    assert!(
        header
            .entries
            .iter()
            .any(|(k, v)| k == "DataType" && v == "Quaternion")
    );
    assert_eq!(r.sensors.len(), 8);
    assert_eq!(r.sensors[1], "pelvis_imu");
    assert_eq!(r.frames.len(), 401);
    assert_eq!(r.torn_line, None);
    assert!((r.frames[0].0 - 678.0).abs() < 1e-9 && (r.frames[400].0 - 682.0).abs() < 1e-6);
    // the first pelvis sample, as the data set's CSV (converted on its own) has it
    let q = r.frames[0].1[1];
    let csv: [f64; 4] = [0.514_826_685, 0.457_408_878, -0.656_556_047, 0.307_676_389];
    for (got, want) in [q.w, q.x, q.y, q.z].iter().zip(csv) {
        assert!((f64::from(*got) - want).abs() < 1e-7, "{got} vs {want}");
    }
    assert!(
        r.frames
            .iter()
            .all(|(_, f)| f.iter().all(|q| (q.length() - 1.0).abs() < 1e-5))
    );
    let mut text = String::new();
    write_sto(&mut text, &r, 100.0).expect("valid");
    let (again_header, again) = read_sto(text.as_bytes()).expect("our own file");
    assert_eq!(again, r);
    assert_eq!(again_header.data_rate_hz, Some(100.0));
}

#[test]
fn every_malformed_line_of_a_table_is_named() {
    let head = "\nDataRate=100\nDataType=Quaternion\nendheader\ntime\ta\tb\n";
    for (text, line, what) in [
        (String::from("time\ta\n0\t1,0,0,0\n"), 2, "endheader"),
        (head.replace("Quaternion", "Vec3"), 3, "DataType Vec3"),
        (head.replace("time\t", "t\t"), 5, "time"),
        (format!("{head}0\t1,0,0,0\n"), 6, "cells"),
        (format!("{head}0\t1,0,0,0\t1,0,0\n"), 6, "is not w,x,y,z"),
        (format!("{head}0\t1,0,0,0\t1,0,0,x\n"), 6, "is not w,x,y,z"),
        (
            format!("{head}0\t1,0,0,0\t1,0,0,0\n0\t1,0,0,0\t1,0,0,0\n"),
            7,
            "does not increase",
        ),
    ] {
        match read_sto(text.as_bytes()) {
            Err(FileError::BadCsvLine { line: l, reason }) => {
                assert_eq!(l, line, "{what}: {reason}");
                assert!(reason.contains(what), "{what}: {reason}");
            }
            other => panic!("{what}: {other:?}"),
        }
    }
    // a torn last row is dropped and named
    let (_, r) = read_sto(format!("{head}0\t1,0,0,0\t1,0,0,0\n0.01\t1,0,0,0\t1,0,0").as_bytes())
        .expect("reads");
    assert_eq!((r.frames.len(), r.torn_line), (1, Some(7)));
}
