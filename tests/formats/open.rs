//! `formats::open` (issue 17): every supported layout by its path, the
//! same recording as its own reader gives, and every error naming its file.
#![cfg(all(feature = "csv", feature = "xml"))]

use std::path::{Path, PathBuf};

use mimu_calib::formats::FileError;
use mimu_calib::formats::open::{OpenOptions, open, rate_hz};
use mimu_calib::formats::recording::Recording;
use mimu_calib::formats::sto::read_sto;

fn data(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(p)
}

#[test]
fn open_reads_every_supported_layout_as_its_own_reader_does() {
    let o = OpenOptions::default();
    // the crate's CSV
    let csv = open(&data("opensense/orientations_0_2s.csv"), &o).expect("csv");
    let direct = Recording::read_samples(
        std::fs::File::open(data("opensense/orientations_0_2s.csv")).expect("file"),
    )
    .expect("reads");
    assert_eq!(
        (&csv.sensors, &csv.frames),
        (&direct.sensors, &direct.frames)
    );
    // OpenSim's .sto
    let sto_path = data("opensense/MT_012005D6_009-quaternions_calibration_trial_Facing_negX.sto");
    let sto = open(&sto_path, &o).expect("sto");
    let (_, direct) = read_sto(std::fs::File::open(&sto_path).expect("file")).expect("reads");
    assert_eq!(sto, direct);
    // Xsens exports: by the mapping file beside IMUData/, or given
    let xsens = open(&data("opensense"), &o).expect("xsens");
    let sorted = |r: &Recording| {
        let mut s = r.sensors.clone();
        s.sort();
        s
    };
    assert_eq!(sorted(&xsens), sorted(&csv));
    let given = open(
        &data("opensense/IMUData"),
        &OpenOptions::with_mappings(data("opensense/myIMUMappings.xml")),
    )
    .expect("xsens, mapping given");
    assert_eq!(given.frames, xsens.frames);
    assert!(xsens.notes.is_empty(), "{:?}", xsens.notes);
    // x-IMU3 folders, at their rate
    let x = open(&data("ximu3/logged_lower_body"), &o).expect("x-IMU3");
    assert_eq!(x.sensors.len(), 7);
    // the x-IMU3 excerpt as the crate's CSV: each sensor on its own clock
    let own = open(&data("ximu3/orientations_0_3s.csv"), &o).expect("own clocks");
    assert!(
        own.notes.iter().any(|n| n.contains("resampled at")),
        "{:?}",
        own.notes
    );
    assert_eq!(own.sensors.len(), 7);
}

#[test]
fn every_error_of_open_names_its_file() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("open_errors");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("folder");
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "t_s,sensor,w,x,y,z\n0,a,2,0,0,0\n").expect("written");
    let e = open(&bad, &OpenOptions::default()).expect_err("refused");
    assert!(matches!(&e, FileError::InFile { .. }), "{e:?}");
    assert!(
        e.to_string()
            .starts_with(&format!("{}: line 2", bad.display())),
        "{e}"
    );
    let source = std::error::Error::source(&e).expect("the reader's error");
    assert!(source.to_string().starts_with("line 2"), "{source}");
    let txt = dir.join("notes.txt");
    std::fs::write(&txt, "hello").expect("written");
    let e = open(&txt, &OpenOptions::default()).expect_err("unknown kind");
    assert!(
        e.to_string().contains("notes.txt") && e.to_string().contains(".csv, .sto"),
        "{e}"
    );
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).expect("folder");
    let e = open(&empty, &OpenOptions::default()).expect_err("no layout");
    assert!(
        e.to_string().contains("empty") && e.to_string().contains("x-IMU3"),
        "{e}"
    );
    let e = open(&dir.join("missing.csv"), &OpenOptions::default()).expect_err("missing");
    assert!(e.to_string().contains("missing.csv: No such file"), "{e}");
    // the io::Error is kept: its kind, and itself as the source, through
    // the umbrella too
    assert!(
        matches!(
            &e,
            FileError::Io {
                kind: std::io::ErrorKind::NotFound,
                ..
            }
        ),
        "{e:?}"
    );
    let io = std::error::Error::source(&e).expect("the io::Error");
    assert!(io.downcast_ref::<std::io::Error>().is_some(), "{io:?}");
    let umbrella = mimu_calib::Error::from(e.clone());
    assert_eq!(umbrella.to_string(), e.to_string());
    let io = std::error::Error::source(&umbrella).expect("the io::Error");
    assert_eq!(
        io.downcast_ref::<std::io::Error>()
            .map(std::io::Error::kind),
        Some(std::io::ErrorKind::NotFound)
    );
    let header = dir.join("header.csv");
    std::fs::write(&header, "t_s,sensor,w,x,y,z\n").expect("written");
    let e = open(&header, &OpenOptions::default()).expect_err("no frames");
    assert!(
        e.to_string().ends_with("header.csv: no complete frames"),
        "{e}"
    );
}

#[test]
fn the_rate_estimate_is_the_median_interval_and_ignores_gaps_and_repeats() {
    let mut t: Vec<f64> = (0..100).map(|k| f64::from(k) / 100.0).collect();
    t.push(5.0); // a gap
    t.push(5.0); // a repeat
    assert_eq!(rate_hz(&t), Some(100.0));
    assert_eq!(rate_hz(&[]), None);
    assert_eq!(rate_hz(&[1.0, 1.0]), None);
}
