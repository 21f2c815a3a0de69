//! Every reader under hostile input (issue 16): small crafted files for each
//! defect the held-out probes found, and a time-boxed mutation fuzzer per
//! reader, seeded from the real files in `tests/data`, that asserts what
//! every reader promises: no panic, work bounded by the input's size (a
//! wall-clock limit per input), and anything accepted valid by the crate's
//! rules (finite, unit quaternions, times increasing, names unique).
#![cfg(all(feature = "csv", feature = "xml", feature = "json"))]
#![allow(clippy::cast_possible_truncation, clippy::cast_precision_loss)]

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use mimu_calib::formats::FileError;
use mimu_calib::formats::recording::{Incomplete, Recording};
use mimu_calib::formats::sto::read_sto;
use mimu_calib::formats::ximu3::read_ximu3_dir;
use mimu_calib::formats::xsens::{combine, read_imu_mappings, read_xsens_txt};
use mimu_calib::resample::ResampleOptions;
use mimu_calib::{Calibration, MetaValue, Quat};

fn data(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(path)
}

/// A fresh folder under the target directory.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

fn reason(e: &impl std::fmt::Display) -> String {
    e.to_string()
}

/// What every accepted recording must be, by the crate's rules.
fn assert_valid(rec: &Recording, what: &str) {
    for (k, name) in rec.sensors.iter().enumerate() {
        assert!(!name.is_empty(), "{what}: an empty sensor name");
        assert!(
            !rec.sensors[..k].contains(name),
            "{what}: sensor {name:?} twice in {:?}",
            rec.sensors
        );
    }
    let mut previous = f64::NEG_INFINITY;
    for (t, frame) in &rec.frames {
        assert!(
            t.is_finite() && *t > previous,
            "{what}: time {t} after {previous}"
        );
        previous = *t;
        assert_eq!(frame.len(), rec.sensors.len(), "{what}: a frame's width");
        for q in frame {
            assert!(
                q.is_finite() && (q.length() - 1.0).abs() < 1e-5,
                "{what}: accepted {q:?} (norm {})",
                q.length()
            );
        }
    }
    for (group, readings) in [("acc", &rec.acc), ("gyr", &rec.gyr), ("mag", &rec.mag)] {
        assert!(readings.is_empty() || readings.len() == rec.frames.len());
        for frame in readings {
            assert_eq!(
                frame.len(),
                rec.sensors.len(),
                "{what}: a {group} frame's width"
            );
            for a in frame {
                assert!(a.is_finite(), "{what}: {group} reading {a:?}");
            }
        }
    }
}

// ---- item 4: inputs that hung ---------------------------------------------

#[test]
fn a_span_of_1e15_seconds_is_refused_at_once_not_walked() {
    let file = "t_s,sensor,w,x,y,z\n0,a,1,0,0,0\n1e15,a,1,0,0,0\n";
    let start = Instant::now();
    let e = Recording::read_samples_resampled(file.as_bytes(), 100.0, ResampleOptions::default())
        .expect_err("refused");
    assert!(
        start.elapsed() < Duration::from_secs(1),
        "{:?}",
        start.elapsed()
    );
    assert!(
        matches!(e, FileError::SpanTooLong { samples: 2, .. }),
        "{e:?}"
    );
    assert!(reason(&e).contains("absurd"), "{e}");
    // a plausible upsampling (1 Hz to 100 Hz for a minute) still reads
    let mut slow = String::from("t_s,sensor,w,x,y,z\n");
    for k in 0..60 {
        slow += &format!("{k},a,1,0,0,0\n");
    }
    let r = Recording::read_samples_resampled(
        slow.as_bytes(),
        100.0,
        ResampleOptions {
            max_gap_s: 2.0,
            ..ResampleOptions::default()
        },
    )
    .expect("reads");
    assert_eq!(r.frames.len(), 5901);
}

#[test]
fn an_ximu3_device_with_only_a_header_is_refused_naming_its_file() {
    let dir = scratch("ximu3_header_only");
    for (name, rows) in [
        ("pelvis 64F0EDBF (UDP)", "1000,1,0,0,0\n2000,1,0,0,0\n"),
        ("Left Foot 64F0EBCE (UDP)", ""),
    ] {
        let d = dir.join(name);
        std::fs::create_dir_all(&d).expect("folder");
        std::fs::write(
            d.join("Quaternion.csv"),
            format!("Timestamp (us),W,X,Y,Z\n{rows}"),
        )
        .expect("written");
    }
    let start = Instant::now();
    let e = read_ximu3_dir(&dir, 100.0, ResampleOptions::default()).expect_err("refused");
    assert!(start.elapsed() < Duration::from_secs(1));
    let text = reason(&e);
    assert!(
        text.contains("Left Foot 64F0EBCE (UDP)") && text.contains("no samples"),
        "{text}"
    );
}

// ---- item 5: quaternions the crate's rule refuses ---------------------------

#[test]
fn every_reader_refuses_the_quaternions_the_crates_rule_refuses_naming_the_line() {
    let csv = |q: &str| format!("t_s,sensor,w,x,y,z\n0,a,1,0,0,0\n0.01,a,{q}\n");
    // 1e-45 in place of 0.2536 (a real sample's x): norm 0.967
    let cases = [
        "2,0,0,0",
        "1e39,0,0,0",
        "0,0,0,0",
        "0.9558,1e-45,0.1477,0.0159",
    ];
    for q in cases {
        for e in [
            Recording::read_samples(csv(q).as_bytes()).expect_err(q),
            Recording::read_samples_resampled(csv(q).as_bytes(), 100.0, ResampleOptions::default())
                .expect_err(q),
        ] {
            assert!(
                matches!(e, FileError::BadCsvLine { line: 3, .. }),
                "{q}: {e:?}"
            );
            let text = reason(&e);
            assert!(
                text.contains("norm") || text.contains("NaN or infinite"),
                "{q}: {text}"
            );
        }
        let sto = format!("\nDataType=Quaternion\nendheader\ntime\tp\n0\t1,0,0,0\n0.01\t{q}\n");
        let e = read_sto(sto.as_bytes()).expect_err(q);
        assert!(
            matches!(e, FileError::BadCsvLine { line: 6, .. }),
            "{q}: {e:?}"
        );
        let txt = format!(
            "PacketCounter\tQuat_q0\tQuat_q1\tQuat_q2\tQuat_q3\n1\t1\t0\t0\t0\n2\t{}\n",
            q.replace(',', "\t")
        );
        let e = read_xsens_txt(txt.as_bytes()).expect_err(q);
        assert!(
            matches!(e, FileError::BadCsvLine { line: 3, .. }),
            "{q}: {e:?}"
        );
    }
    // slightly off unit (4 decimals, a BNO055's 2^-14 steps) is accepted and normalised
    let r = Recording::read_samples(csv("0.9559,0.2536,0.1477,0.0159").as_bytes()).expect("reads");
    let q = r.frames[1].1[0];
    assert!((q.length() - 1.0).abs() < 1e-6, "{q:?}");
    let (_, r) = read_sto(
        "\nDataType=Quaternion\nendheader\ntime\tp\n0\t0.9559,0.2536,0.1477,0.0159\n".as_bytes(),
    )
    .expect("reads");
    assert!((r.frames[0].1[0].length() - 1.0).abs() < 1e-6);
}

#[test]
fn a_recording_with_a_non_unit_sample_is_not_written() {
    let r = Recording {
        sensors: vec!["a".into()],
        frames: vec![(0.0, vec![Quat::from_xyzw(0.0, 0.0, 0.0, 2.0)])],
        ..Recording::default()
    };
    let e = r.write_samples(Vec::new()).expect_err("refused");
    assert!(reason(&e).contains("norm 2"), "{e}");
}

// ---- item 6: duplicate names ------------------------------------------------

#[test]
fn ximu3_devices_of_one_default_name_keep_their_serial_numbers() {
    let dir = scratch("ximu3_same_names");
    for name in [
        "x-IMU3 AAAA0001 (UDP)",
        "x-IMU3 AAAA0002 (UDP)",
        "Left Foot 64F0EBCE (UDP)",
    ] {
        let d = dir.join(name);
        std::fs::create_dir_all(&d).expect("folder");
        std::fs::write(
            d.join("Quaternion.csv"),
            "Timestamp (us),W,X,Y,Z\n1000,1,0,0,0\n11000,1,0,0,0\n21000,1,0,0,0\n",
        )
        .expect("written");
    }
    let r = read_ximu3_dir(&dir, 100.0, ResampleOptions::default()).expect("reads");
    assert_eq!(
        r.sensors,
        ["Left Foot", "x-IMU3 AAAA0001", "x-IMU3 AAAA0002"]
    );
    assert_valid(&r, "x-IMU3");
}

#[test]
fn an_sto_column_twice_is_refused_naming_both_columns() {
    let e =
        read_sto("\nDataType=Quaternion\nendheader\ntime\tp\tp\n0\t1,0,0,0\t1,0,0,0\n".as_bytes())
            .expect_err("refused");
    assert!(matches!(e, FileError::BadCsvLine { line: 4, .. }), "{e:?}");
    assert!(reason(&e).contains("columns 2 and 3 are both \"p\""), "{e}");
    let e = read_sto("\nendheader\ntime\t\n0\t1,0,0,0\n".as_bytes()).expect_err("refused");
    assert!(reason(&e).contains("no name"), "{e}");
}

#[test]
fn a_sensor_listed_twice_in_the_mappings_is_refused_and_combine_refuses_duplicates() {
    let xml = r#"<OpenSimDocument><XsensDataReaderSettings><trial_prefix>MT_</trial_prefix>
<ExperimentalSensors>
<ExperimentalSensor name="_00B42268"><name_in_model>torso_imu</name_in_model></ExperimentalSensor>
<ExperimentalSensor name="_00B42268"><name_in_model>pelvis_imu</name_in_model></ExperimentalSensor>
</ExperimentalSensors></XsensDataReaderSettings></OpenSimDocument>"#;
    let e = read_imu_mappings(xml).expect_err("refused");
    assert!(matches!(e, FileError::BadCsvLine { line: 4, .. }), "{e:?}");
    assert!(reason(&e).contains("repeats"), "{e}");
    let same_name = xml.replace(
        "_00B42268\"><name_in_model>pelvis",
        "_00B4227C\"><name_in_model>torso",
    );
    assert!(read_imu_mappings(&same_name).is_err());
    let txt = "PacketCounter\tQuat_q0\tQuat_q1\tQuat_q2\tQuat_q3\n1\t1\t0\t0\t0\n";
    let x = read_xsens_txt(txt.as_bytes()).expect("reads");
    let e = combine(&[("torso_imu", x.clone()), ("torso_imu", x)], 100.0).expect_err("refused");
    assert_eq!(
        e,
        FileError::DuplicateSensor {
            name: "torso_imu".into()
        }
    );
}

// ---- item 7: rates and counters ---------------------------------------------

#[test]
fn rates_that_are_not_positive_and_finite_are_refused() {
    for rate in ["-1", "0", "NaN", "inf"] {
        let sto = format!("\nDataRate={rate}\nDataType=Quaternion\nendheader\ntime\tp\n");
        let e = read_sto(sto.as_bytes()).expect_err(rate);
        assert!(
            matches!(e, FileError::BadCsvLine { line: 2, .. }),
            "{rate}: {e:?}"
        );
        let txt = format!(
            "// Update Rate: {rate}Hz\nPacketCounter\tQuat_q0\tQuat_q1\tQuat_q2\tQuat_q3\n1\t1\t0\t0\t0\n"
        );
        let e = read_xsens_txt(txt.as_bytes()).expect_err(rate);
        assert!(
            matches!(e, FileError::BadCsvLine { line: 1, .. }),
            "{rate}: {e:?}"
        );
    }
}

#[test]
fn xsens_counters_above_16_bits_are_refused_and_real_wraps_still_unwrap() {
    let rows = |counters: &[u64]| {
        let mut t = String::from("PacketCounter\tQuat_q0\tQuat_q1\tQuat_q2\tQuat_q3\n");
        for c in counters {
            t += &format!("{c}\t1\t0\t0\t0\n");
        }
        t
    };
    let e = read_xsens_txt(rows(&[1, 70_000, 5]).as_bytes()).expect_err("refused");
    assert!(matches!(e, FileError::BadCsvLine { line: 3, .. }), "{e:?}");
    assert!(reason(&e).contains("above 65535"), "{e}");
    let x = read_xsens_txt(rows(&[65_534, 65_535, 0, 1]).as_bytes()).expect("a wrap");
    assert_eq!(x.packet_counter, [65_534, 65_535, 65_536, 65_537]);
}

// ---- item 8: a saved value loads back equal ----------------------------------

#[test]
fn a_metadata_number_of_1e_minus_45_loads_back_equal() {
    let s = mimu_calib::sim::Session::generate(&mimu_calib::sim::SessionConfig::default());
    let mut cal = s
        .calibrator(mimu_calib::CalibrationOptions::default())
        .expect("valid")
        .finish(mimu_calib::Method::Robust)
        .expect("calibrates");
    for (k, x) in [
        1e-45,
        4.9e-324,
        0.1 + 0.2,
        1.0 / 3.0,
        1.7976931348623157e308,
    ]
    .into_iter()
    .enumerate()
    {
        cal.metadata_mut()
            .insert(format!("x{k}"), MetaValue::Number(x));
    }
    let back = Calibration::from_json(&cal.to_json().expect("saves")).expect("loads");
    assert_eq!(back.metadata(), cal.metadata());
}

// ---- item 11: a complete frame is kept --------------------------------------

#[test]
fn a_cut_inside_the_first_row_of_a_frame_keeps_the_complete_frame_before_it() {
    let mut file = String::from("t_s,sensor,w,x,y,z\n");
    for k in 0..5 {
        for s in ["a", "b"] {
            file += &format!("{},{s},1,0,0,0\n", f64::from(k) * 0.01);
        }
    }
    // every cut inside a line: the frames before the torn one are all kept
    for cut in file.find('\n').expect("a header") + 2..file.len() {
        let head = &file[..cut];
        if head.ends_with('\n') {
            continue;
        }
        let whole_rows = head.matches('\n').count() - 1;
        // In the first frame, which names the sensors, a frame cut short
        // cannot be told from a whole one: it is dropped.
        let expected = if whole_rows <= 2 { 0 } else { whole_rows / 2 };
        for mode in [Incomplete::Refuse, Incomplete::Drop] {
            let r = Recording::read_samples_with(head.as_bytes(), mode).expect("reads");
            assert_eq!(
                r.frames.len(),
                expected,
                "cut at {cut}: {head:?} ({mode:?})"
            );
            assert_eq!(r.torn_line, Some(whole_rows + 2), "cut at {cut}");
            assert_valid(&r, "cut");
        }
    }
}

// ---- the fuzzers ------------------------------------------------------------

/// Seconds per reader: a quarter of `MIMU_FUZZ_SECONDS` (CI: 20, so 5 s
/// each), 0.5 s by default.
fn fuzz_seconds() -> f64 {
    std::env::var("MIMU_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .map_or(0.5, |s| s / 4.0)
}

/// The longest one input may take, in a debug build on a busy 2-core
/// machine: work bounded by the input's size is far below it.
const PER_INPUT: Duration = Duration::from_secs(2);

struct Mutator {
    rng: u64,
}

impl Mutator {
    fn next(&mut self) -> u64 {
        self.rng ^= self.rng << 13;
        self.rng ^= self.rng >> 7;
        self.rng ^= self.rng << 17;
        self.rng
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    /// Text-aware mutations: numbers swapped for hostile ones, lines
    /// repeated, dropped or swapped, bytes flipped, cuts.
    fn mutate(&mut self, base: &[u8]) -> Vec<u8> {
        const HOSTILE: [&str; 16] = [
            "0",
            "-1",
            "1e39",
            "1e-45",
            "NaN",
            "inf",
            "-inf",
            "1e15",
            "2",
            "65536",
            "70000",
            "18446744073709551615",
            "-0",
            "0.5",
            "",
            ",",
        ];
        let mut b = base.to_vec();
        for _ in 0..1 + self.below(4) {
            if b.is_empty() {
                b.push(b'0');
            }
            match self.below(8) {
                0 => {
                    let i = self.below(b.len());
                    b[i] ^= 1 << self.below(8);
                }
                1 => {
                    // a number (a run of digits, '.', '-', 'e') replaced
                    let i = self.below(b.len());
                    let is_num = |c: u8| c.is_ascii_digit() || b".-e+".contains(&c);
                    let (mut s, mut e) = (i, i);
                    while s > 0 && is_num(b[s - 1]) {
                        s -= 1;
                    }
                    while e < b.len() && is_num(b[e]) {
                        e += 1;
                    }
                    let h = HOSTILE[self.below(HOSTILE.len())].as_bytes();
                    b.splice(s..e, h.iter().copied());
                }
                2 => {
                    let cut = self.below(b.len() + 1);
                    b.truncate(cut);
                }
                3 | 4 => {
                    // a line repeated, dropped, or moved
                    let lines: Vec<&[u8]> = b.split_inclusive(|&c| c == b'\n').collect();
                    let mut lines: Vec<Vec<u8>> = lines.into_iter().map(<[u8]>::to_vec).collect();
                    if lines.is_empty() {
                        continue;
                    }
                    let i = self.below(lines.len());
                    match self.below(3) {
                        0 => {
                            let l = lines[i].clone();
                            let j = self.below(lines.len() + 1);
                            lines.insert(j, l);
                        }
                        1 => {
                            lines.remove(i);
                        }
                        _ => {
                            let j = self.below(lines.len());
                            lines.swap(i, j);
                        }
                    }
                    b = lines.concat();
                }
                5 => {
                    let i = self.below(b.len());
                    b.insert(i, b"\t,\n\r\"0 "[self.below(7)]);
                }
                6 => {
                    let i = self.below(b.len());
                    b.remove(i);
                }
                _ => {
                    // a byte of one field copied onto another's place
                    let (i, j) = (self.below(b.len()), self.below(b.len()));
                    b[i] = b[j];
                }
            }
        }
        b
    }
}

/// Runs `reader` on mutations of `seeds` for `fuzz_seconds()`, each input
/// within [`PER_INPUT`], and returns (inputs, accepted).
fn fuzz(name: &str, seeds: &[Vec<u8>], mut reader: impl FnMut(&[u8]) -> bool) -> (u64, u64) {
    let seconds = fuzz_seconds();
    let mut m = Mutator {
        rng: 0x9e37_79b9_7f4a_7c15 ^ name.len() as u64,
    };
    let (mut cases, mut accepted) = (0u64, 0u64);
    // the seeds themselves first: the real files are accepted
    for seed in seeds {
        assert!(reader(seed), "{name}: a seed is refused");
    }
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < seconds {
        let seed = &seeds[m.below(seeds.len())];
        let input = m.mutate(seed);
        let t = Instant::now();
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| reader(&input)));
        assert!(
            outcome.is_ok(),
            "{name}: panicked on {:?}",
            String::from_utf8_lossy(&input)
        );
        let ok = outcome.unwrap_or(false);
        let took = t.elapsed();
        assert!(
            took < PER_INPUT,
            "{name}: {took:?} on {} bytes: {:?}",
            input.len(),
            String::from_utf8_lossy(&input)
        );
        cases += 1;
        accepted += u64::from(ok);
    }
    eprintln!("{name}: fuzzed {cases} inputs, {accepted} accepted, every one valid");
    (cases, accepted)
}

/// The first `n` lines of a file, as a seed small enough to fuzz fast.
fn head(path: &Path, n: usize) -> Vec<u8> {
    let text = std::fs::read_to_string(path).expect("test data");
    let mut out: String = text.split_inclusive('\n').take(n).collect();
    if !out.ends_with('\n') {
        out.push('\n');
    }
    out.into_bytes()
}

#[test]
fn fuzzed_sample_files_are_refused_or_valid() {
    let seeds = [
        head(&data("opensense/orientations_0_2s.csv"), 40),
        head(&data("ximu3/orientations_0_3s.csv"), 40),
        b"t_s,sensor,w,x,y,z,ax,ay,az\n0,a,1,0,0,0,0,0,9.8\n0,b,0,1,0,0,0,9.8,0\n0.01,a,1,0,0,0,0,0,9.8\n0.01,b,0,1,0,0,0,9.8,0\n".to_vec(),
    ];
    let (cases, accepted) = fuzz("read_samples", &seeds, |b| {
        let mut any = false;
        for mode in [Incomplete::Refuse, Incomplete::Drop] {
            if let Ok(r) = Recording::read_samples_with(b, mode) {
                assert_valid(&r, "read_samples");
                any = true;
            }
        }
        any
    });
    assert!(cases > 100 && accepted > 0, "{accepted} of {cases}");
}

#[test]
fn fuzzed_sample_files_on_own_clocks_are_refused_or_valid() {
    let seeds = [head(&data("ximu3/orientations_0_3s.csv"), 60)];
    let (cases, accepted) =
        fuzz(
            "read_samples_resampled",
            &seeds,
            |b| match Recording::read_samples_resampled(b, 100.0, ResampleOptions::default()) {
                Ok(r) => {
                    assert_valid(&r, "read_samples_resampled");
                    true
                }
                Err(_) => false,
            },
        );
    assert!(cases > 100 && accepted > 0, "{accepted} of {cases}");
}

#[test]
fn fuzzed_phase_files_are_refused_or_valid() {
    let seeds = [
        b"t_start_s,t_end_s,phase\n0,2,npose\n2,3.5,raise\n3.5,5,tpose\n5,9,recording\n".to_vec(),
    ];
    let (cases, accepted) = fuzz("read_phases", &seeds, |b| {
        let mut r = Recording::default();
        match r.read_phases(b) {
            Ok(()) => {
                for p in &r.phases {
                    assert!(p.start_s.is_finite() && p.end_s.is_finite() && p.end_s >= p.start_s);
                }
                true
            }
            Err(_) => false,
        }
    });
    assert!(cases > 100 && accepted > 0, "{accepted} of {cases}");
}

#[test]
fn fuzzed_opensim_tables_are_refused_or_valid() {
    let seeds = [head(
        &data("opensense/MT_012005D6_009-quaternions_calibration_trial_Facing_negX.sto"),
        16,
    )];
    let (cases, accepted) = fuzz("read_sto", &seeds, |b| match read_sto(b) {
        Ok((header, r)) => {
            assert_valid(&r, "read_sto");
            assert!(header.data_rate_hz.is_none_or(|h| h.is_finite() && h > 0.0));
            true
        }
        Err(_) => false,
    });
    assert!(cases > 100 && accepted > 0, "{accepted} of {cases}");
}

#[test]
fn fuzzed_xsens_exports_are_refused_or_valid_and_combine_validly() {
    let dir = data("opensense/IMUData");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("IMUData")
        .map(|e| e.expect("entry").path())
        .collect();
    files.sort();
    let mut seeds: Vec<Vec<u8>> = files.iter().take(2).map(|f| head(f, 16)).collect();
    let other = read_xsens_txt(&seeds[1][..]).expect("a real export");
    // raw samples only (issue 33): no orientation columns
    seeds.push(
        b"// Update Rate: 100.0Hz\nPacketCounter\tAcc_X\tAcc_Y\tAcc_Z\tGyr_X\tGyr_Y\tGyr_Z\tMag_X\tMag_Y\tMag_Z\n\
          1\t0\t0\t9.81\t0.01\t0\t0\t0\t0.4\t-0.8\n2\t0\t0.1\t9.8\t0\t0.02\t0\t0\t0.4\t-0.8\n"
            .to_vec(),
    );
    let (cases, accepted) = fuzz("read_xsens_txt", &seeds, |b| match read_xsens_txt(b) {
        Ok(x) => {
            assert!(x.rate_hz.is_none_or(|h| h.is_finite() && h > 0.0));
            assert!(x.packet_counter.windows(2).all(|w| w[0] < w[1]));
            for q in &x.glob_from_sensor {
                assert!(q.is_finite() && (q.length() - 1.0).abs() < 1e-5, "{q:?}");
            }
            for v in x.acc.iter().chain(&x.gyr).chain(&x.mag).flatten() {
                assert!(v.is_finite(), "{v:?}");
            }
            let raw_only = x.glob_from_sensor.is_empty() && !x.packet_counter.is_empty();
            match combine(&[("a", x), ("b", other.clone())], 100.0) {
                Ok(r) => assert_valid(&r, "combine"),
                // raw samples only: refused by name, never framed
                Err(e) => assert!(raw_only, "combine refused {e}"),
            }
            true
        }
        Err(_) => false,
    });
    assert!(cases > 100 && accepted > 0, "{accepted} of {cases}");
}

#[test]
fn fuzzed_imu_mappings_are_refused_or_valid() {
    let seeds = [std::fs::read(data("opensense/myIMUMappings.xml")).expect("xml")];
    let (cases, accepted) = fuzz("read_imu_mappings", &seeds, |b| {
        match read_imu_mappings(&String::from_utf8_lossy(b)) {
            Ok(m) => {
                for (k, (id, name)) in m.sensors.iter().enumerate() {
                    assert!(
                        !m.sensors[..k].iter().any(|(i, n)| i == id || n == name),
                        "{:?}",
                        m.sensors
                    );
                }
                true
            }
            Err(_) => false,
        }
    });
    assert!(cases > 100 && accepted > 0, "{accepted} of {cases}");
}

/// A scratch x-IMU3 log `name` of the shipped log's first two devices,
/// `files` of each cut to 30 rows; the folder and the device folders'
/// names.
fn ximu3_fuzz_folder(name: &str, files: &[&str]) -> (PathBuf, Vec<String>) {
    let mut devices: Vec<PathBuf> = std::fs::read_dir(data("ximu3/logged_lower_body"))
        .expect("log")
        .map(|e| e.expect("entry").path())
        .collect();
    devices.sort();
    let dir = scratch(name);
    let names: Vec<String> = devices
        .iter()
        .take(2)
        .map(|d| d.file_name().expect("name").to_string_lossy().into_owned())
        .collect();
    for (d, name) in devices.iter().zip(&names) {
        std::fs::create_dir_all(dir.join(name)).expect("folder");
        for f in files {
            std::fs::write(dir.join(name).join(f), head(&d.join(f), 30)).expect("written");
        }
    }
    (dir, names)
}

#[test]
fn fuzzed_ximu3_folders_are_refused_or_valid() {
    // two devices, 30 rows each; the first device's Quaternion.csv mutated
    let (dir, names) = ximu3_fuzz_folder("ximu3_fuzz", &["Quaternion.csv", "Inertial.csv"]);
    let target = dir.join(&names[0]).join("Quaternion.csv");
    let seeds = [std::fs::read(&target).expect("seed")];
    let (cases, accepted) = fuzz("read_ximu3_dir", &seeds, |b| {
        std::fs::write(&target, b).expect("written");
        match read_ximu3_dir(&dir, 100.0, ResampleOptions::default()) {
            Ok(r) => {
                assert_valid(&r, "read_ximu3_dir");
                true
            }
            Err(_) => false,
        }
    });
    assert!(cases > 50 && accepted > 0, "{accepted} of {cases}");
}

/// Raw samples (issue 33) through `open`'s fusion, fuzzed: the crate's CSV
/// of raw groups, and an x-IMU3 folder of `Inertial.csv` and
/// `Magnetometer.csv` without quaternions. What is accepted is valid, with
/// finite raw readings.
#[test]
fn fuzzed_raw_sample_files_through_vqf_are_refused_or_valid() {
    use mimu_calib::formats::open::{OpenOptions, open};
    let dir = scratch("raw_fuzz");
    let path = dir.join("raw.csv");
    let seeds = [
        head(&data("broad/30_disturbed_stationary_magnet_C_25s.csv"), 40),
        b"t_s,sensor,w,x,y,z,gx,gy,gz,mx,my,mz\n0,a,1,0,0,0,0,0,0.1,0,20,-40\n0.01,a,1,0,0,0,0,0,0.1,,,\n".to_vec(),
        b"t_s,sensor,ax,ay,az,gx,gy,gz\n0,a,0,0,9.8,0,0,0.1\n0,b,0,9.8,0,0,0,0\n0.01,a,0,0,9.8,0,0,0.1\n0.01,b,0,9.8,0,0,0,0\n".to_vec(),
    ];
    let (cases, accepted) = fuzz("open raw csv", &seeds, |b| {
        std::fs::write(&path, b).expect("written");
        match open(&path, &OpenOptions::default()) {
            Ok(r) => {
                assert_valid(&r, "open raw csv");
                true
            }
            Err(_) => false,
        }
    });
    assert!(cases > 50 && accepted > 0, "{accepted} of {cases}");
}

#[test]
fn fuzzed_raw_ximu3_folders_through_vqf_are_refused_or_valid() {
    use mimu_calib::formats::open::{OpenOptions, open};
    // two devices, 30 rows each, no quaternions; the first's Inertial.csv mutated
    let (dir, names) = ximu3_fuzz_folder("ximu3_raw_fuzz", &["Inertial.csv", "Magnetometer.csv"]);
    let target = dir.join(&names[0]).join("Inertial.csv");
    let seeds = [std::fs::read(&target).expect("seed")];
    let (cases, accepted) = fuzz("open raw x-IMU3", &seeds, |b| {
        std::fs::write(&target, b).expect("written");
        match open(&dir, &OpenOptions::default()) {
            Ok(r) => {
                assert_valid(&r, "open raw x-IMU3");
                true
            }
            Err(_) => false,
        }
    });
    assert!(cases > 50 && accepted > 0, "{accepted} of {cases}");
}

#[test]
fn fuzzed_saved_calibrations_are_refused_or_load_to_what_they_save() {
    let s = mimu_calib::sim::Session::generate(&mimu_calib::sim::SessionConfig::default());
    let cal = s
        .calibrator(mimu_calib::CalibrationOptions::default())
        .expect("valid")
        .finish(mimu_calib::Method::Robust)
        .expect("calibrates");
    let seeds = [cal.to_json().expect("saves").into_bytes()];
    let (cases, accepted) = fuzz(
        "Calibration::from_json",
        &seeds,
        |b| match Calibration::from_json(&String::from_utf8_lossy(b)) {
            Ok(c) => {
                for s in c.sensors() {
                    assert!((s.seg_from_sensor.length() - 1.0).abs() < 1e-5);
                }
                let again = Calibration::from_json(&c.to_json().expect("saves")).expect("loads");
                assert_eq!(again.metadata(), c.metadata());
                assert_eq!(again.report(), c.report());
                true
            }
            Err(_) => false,
        },
    );
    assert!(cases > 50 && accepted > 0, "{accepted} of {cases}");
}

#[test]
fn fuzzed_mvnx_files_are_refused_or_valid() {
    use mimu_calib::formats::mvnx::{read_mvnx, write_mvnx};
    use mimu_calib::sim::{Session, SessionConfig};
    let session = Session::generate(&SessionConfig {
        up_glob: mimu_calib::Vec3::Z,
        movement_s: 0.1,
        ..SessionConfig::default()
    });
    let mut mvnx = crate::common::mvnx_of_session(&session);
    mvnx.sensors.frames.truncate(3);
    mvnx.sensors.acc.truncate(3);
    mvnx.segment_orientations.frames.truncate(3);
    let mut xml = String::new();
    write_mvnx(&mut xml, &mvnx).expect("writes");
    let seeds = [xml.into_bytes()];
    let (cases, accepted) = fuzz("read_mvnx", &seeds, |b| {
        match read_mvnx(&String::from_utf8_lossy(b)) {
            Ok(m) => {
                assert_valid(&m.sensors, "read_mvnx sensors");
                assert!(m.sensors.acc.is_empty() || m.sensors.acc.len() == m.sensors.frames.len());
                assert!(m.sensors.acc.iter().flatten().all(|a| a.is_finite()));
                for (k, g) in m.segments.iter().enumerate() {
                    assert!(
                        !g.is_empty() && !m.segments[..k].contains(g),
                        "{:?}",
                        m.segments
                    );
                }
                for (_, frame) in &m.segment_orientations.frames {
                    assert_eq!(frame.len(), m.segments.len());
                    assert!(
                        frame
                            .iter()
                            .all(|q| q.is_finite() && (q.length() - 1.0).abs() < 1e-5)
                    );
                }
                for p in &m.poses {
                    assert_eq!(p.glob_from_seg.len(), m.segments.len());
                }
                assert!(m.frame_rate_hz.is_finite() && m.frame_rate_hz >= 0.0);
                true
            }
            Err(_) => false,
        }
    });
    assert!(cases > 100 && accepted > 0, "{accepted} of {cases}");
}
