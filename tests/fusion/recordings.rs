//! Recordings with raw columns (issue 33, part 2): the crate's CSV with
//! `gx,gy,gz`/`mx,my,mz`, x-IMU3's `Inertial.csv` and `Magnetometer.csv`,
//! Xsens's `Gyr_*`/`Mag_*`, each opened with its orientations as recorded
//! or from VQF; the default and what is refused.

use std::path::{Path, PathBuf};

use mimu_calib::formats::FileError;
use mimu_calib::formats::open::{OpenOptions, open};
use mimu_calib::formats::recording::{OrientationSource, Recording};
use mimu_calib::{Quat, Vec3};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

const BROAD: &str = "broad/30_disturbed_stationary_magnet_C_25s.csv";

fn with(source: OrientationSource) -> OpenOptions {
    OpenOptions::with_orientation(source)
}

/// A scratch folder of its own for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mimu_fusion_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    dir
}

/// The official VQF's quaternions of the BROAD excerpt
/// (`tools/vqf_reference.py`): 6D and 9D, per sample.
fn reference() -> (Vec<Quat>, Vec<Quat>) {
    let text = std::fs::read_to_string(data("broad/30_disturbed_stationary_magnet_C_25s_vqf.csv"))
        .expect("the reference");
    let mut six = Vec::new();
    let mut nine = Vec::new();
    for line in text.lines().skip(1) {
        let v: Vec<f32> = line
            .split(',')
            .map(|f| f.parse().expect("a number"))
            .collect();
        six.push(Quat::from_xyzw(v[1], v[2], v[3], v[0]));
        nine.push(Quat::from_xyzw(v[5], v[6], v[7], v[4]));
    }
    (six, nine)
}

fn largest_component_difference(got: &Recording, reference: &[Quat]) -> f32 {
    assert_eq!(got.frames.len(), reference.len(), "one frame per sample");
    got.frames
        .iter()
        .zip(reference)
        .map(|((_, f), r)| {
            let q = f[0];
            let r = if q.dot(*r) < 0.0 { -*r } else { *r };
            (q - r)
                .to_array()
                .iter()
                .fold(0.0f32, |m, d| m.max(d.abs()))
        })
        .fold(0.0, f32::max)
}

/// The crate's CSV of raw samples only (BROAD's 25 s) opens by default as
/// `vqf9d`, said in a note by that name; its orientations, one per input
/// sample, are the official VQF's within f32 rounding (the file's values
/// are read as f32), 9D and 6D; the raw groups are kept.
#[test]
fn a_raw_csv_opens_as_vqf9d_by_default_and_matches_the_official_filter_within_f32_rounding() {
    let (six, nine) = reference();
    let default = open(&data(BROAD), &OpenOptions::default()).expect("opens");
    assert!(
        default
            .notes
            .iter()
            .any(|n| n.starts_with("orientation: vqf9d (the default")),
        "{:?}",
        default.notes
    );
    let d9 = largest_component_difference(&default, &nine);
    assert!(d9 < 5e-7, "9D: {d9:e}");
    let six_d = open(&data(BROAD), &with(OrientationSource::Vqf6d)).expect("opens");
    let d6 = largest_component_difference(&six_d, &six);
    assert!(d6 < 5e-7, "6D: {d6:e}");
    assert_eq!(default.gyr.len(), default.frames.len());
    assert_eq!(default.mag.len(), default.frames.len());
    assert_eq!(default.acc.len(), default.frames.len());
    eprintln!("BROAD through open: 9D {d9:e}, 6D {d6:e} per component");
}

/// Written back (`w,x,y,z` then the raw groups) and read again as
/// recorded, the fused recording is the same: every orientation and raw
/// reading, one row per input sample.
#[test]
fn a_fused_recording_written_and_read_back_as_recorded_is_the_same() {
    let fused = open(&data(BROAD), &with(OrientationSource::Vqf9d)).expect("opens");
    let mut csv = Vec::new();
    fused.write_samples(&mut csv).expect("writes");
    let text = String::from_utf8(csv).expect("text");
    assert!(text.starts_with("t_s,sensor,w,x,y,z,ax,ay,az,gx,gy,gz,mx,my,mz\n"));
    let back = Recording::read_samples(text.as_bytes()).expect("reads");
    assert_eq!(back.frames, fused.frames);
    assert_eq!(
        (&back.acc, &back.gyr, &back.mag),
        (&fused.acc, &fused.gyr, &fused.mag)
    );
    // and opened with the default, it is recorded (it has orientations)
    let dir = scratch("written");
    let path = dir.join("fused.csv");
    std::fs::write(&path, &text).expect("writes");
    let opened = open(&path, &OpenOptions::default()).expect("opens");
    assert_eq!(opened.frames, fused.frames);
    assert!(
        opened
            .notes
            .iter()
            .any(|n| n.starts_with("orientation: recorded (the default")),
        "{:?}",
        opened.notes
    );
}

/// What cannot be had is refused, naming the source and why: recorded
/// orientations of raw samples only, 9D without a magnetometer, VQF on a
/// file of orientations only or an OpenSim table.
#[test]
fn an_orientation_the_file_cannot_give_is_refused_by_name() {
    let unavailable = |path: &Path, source| match open(path, &with(source)) {
        Err(FileError::InFile { error, .. }) => match *error {
            FileError::OrientationUnavailable { asked, reason } => (asked, reason),
            e => panic!("{e}"),
        },
        other => panic!("{other:?}"),
    };
    let (asked, reason) = unavailable(&data(BROAD), OrientationSource::Recorded);
    assert_eq!(asked, "recorded");
    assert!(reason.contains("vqf6d or vqf9d"), "{reason}");
    let (_, reason) = unavailable(
        &data("opensense/orientations_0_2s.csv"),
        OrientationSource::Vqf6d,
    );
    assert!(reason.contains("gyroscope"), "{reason}");
    // a raw file without a magnetometer
    let dir = scratch("no_mag");
    let path = dir.join("six.csv");
    let text = std::fs::read_to_string(data(BROAD)).expect("reads");
    let six: String = text
        .lines()
        .map(|l| l.split(',').take(8).collect::<Vec<_>>().join(",") + "\n")
        .collect();
    std::fs::write(&path, six).expect("writes");
    let (asked, reason) = unavailable(&path, OrientationSource::Vqf9d);
    assert_eq!(asked, "vqf9d");
    assert!(reason.contains("magnetometer"), "{reason}");
    let r = open(&path, &OpenOptions::default()).expect("opens as vqf6d");
    assert!(
        r.notes
            .iter()
            .any(|n| n.starts_with("orientation: vqf6d (the default"))
    );
    let sto = dir.join("a.sto");
    mimu_calib::formats::open::save(&r, &sto).expect("writes");
    let (_, reason) = unavailable(&sto, OrientationSource::Vqf9d);
    assert!(reason.contains("OpenSim table"), "{reason}");
}

/// A row of a raw file that lacks its gyroscope reading is refused by its
/// line when fused, not filled in.
#[test]
fn a_raw_row_without_its_gyroscope_is_refused_by_its_line() {
    let dir = scratch("gap");
    let path = dir.join("gap.csv");
    let text = "t_s,sensor,ax,ay,az,gx,gy,gz\n0,a,0,0,9.8,0,0,0\n0.01,a,0,0,9.8,,,\n";
    std::fs::write(&path, text).expect("writes");
    let e = open(&path, &OpenOptions::default()).expect_err("refused");
    let text = e.to_string();
    assert!(
        text.contains("line 3") && text.contains("gyroscope"),
        "{text}"
    );
}

/// Copies the x-IMU3 log's device folders, keeping only `files` of each.
fn ximu3_copy(name: &str, files: &[&str]) -> PathBuf {
    let dir = scratch(name);
    let src = data("ximu3/whole_log");
    for device in std::fs::read_dir(&src).expect("the log") {
        let device = device.expect("a folder").path();
        let to = dir.join(device.file_name().expect("named"));
        std::fs::create_dir_all(&to).expect("a folder");
        for f in files {
            std::fs::copy(device.join(f), to.join(f)).expect("copies");
        }
    }
    dir
}

/// x-IMU3's raw log: without `Quaternion.csv` it opens as `vqf9d` by
/// default (with `Magnetometer.csv`) or `vqf6d` (without), in m/s^2 and
/// rad/s; its orientations agree with x-io's own on the inclination
/// within 3 deg RMS for every device (x-io's fusion and VQF, two filters
/// on the same samples), and 9D's world is VQF's east-north-up: a quarter
/// turn about z from x-io's north-west-up (within 10 deg, standing).
#[test]
fn the_ximu3_raw_log_fuses_and_agrees_with_its_own_quaternions() {
    let recorded =
        open(&data("ximu3/whole_log"), &with(OrientationSource::Recorded)).expect("opens");
    let raw9 = ximu3_copy("raw9", &["Inertial.csv", "Magnetometer.csv"]);
    let nine = open(&raw9, &OpenOptions::default()).expect("opens");
    assert!(
        nine.notes
            .iter()
            .any(|n| n.starts_with("orientation: vqf9d (the default"))
    );
    let raw6 = ximu3_copy("raw6", &["Inertial.csv"]);
    let six = open(&raw6, &OpenOptions::default()).expect("opens");
    assert!(
        six.notes
            .iter()
            .any(|n| n.starts_with("orientation: vqf6d (the default"))
    );
    assert!(six.mag.is_empty() && !six.gyr.is_empty());
    // standing: about 9.81 m/s^2 and no turn
    assert!((nine.acc[0][0].length() - 9.81).abs() < 0.3);
    assert!(nine.gyr[0][0].length() < 0.05);
    assert_eq!(nine.sensors, recorded.sensors);
    let n = recorded.frames.len().min(nine.frames.len());
    for i in 0..recorded.sensors.len() {
        let mut tilt2 = 0.0;
        let (mut turn, mut standing) = (0.0, 0.0);
        for k in 0..n {
            assert!((recorded.frames[k].0 - nine.frames[k].0).abs() < 1e-9);
            let relative = nine.frames[k].1[i] * recorded.frames[k].1[i].inverse();
            let up = relative * Vec3::Z;
            tilt2 += f64::from(up.z.clamp(-1.0, 1.0).acos().to_degrees()).powi(2);
            // x-io's north (+x) is VQF's +y, standing (later, the feet's
            // magnetometers near the floor disagree)
            if recorded.frames[k].0 < 1.2 {
                let north = relative * Vec3::X;
                turn += f64::from(north.y.atan2(north.x).to_degrees());
                standing += 1.0;
            }
        }
        #[allow(clippy::cast_precision_loss)]
        let (tilt, turn) = ((tilt2 / n as f64).sqrt(), turn / standing);
        assert!(tilt < 3.0, "{}: {tilt:.2} deg RMS", recorded.sensors[i]);
        assert!(
            (turn - 90.0).abs() < 10.0,
            "{}: {turn:.1} deg",
            recorded.sensors[i]
        );
    }
}

/// The x-IMU3 log's calibration and knee flexion from VQF (9D as it is;
/// 6D through the own-heading path: the functional calibration says the
/// headings are the sensors' own, and the heading through the joints
/// takes them out) against those from x-io's own quaternions: knee
/// flexion within 4 deg RMS after the first 2 s.
#[test]
fn the_ximu3_log_through_vqf_gives_the_knee_flexion_of_its_own_quaternions() {
    use mimu_calib::formats::angles::AngleTable;
    use mimu_calib::formats::recording::CalibrateSpec;
    use mimu_calib::heading::{CalibratedAt, HeadingOptions};
    use mimu_calib::joints::LowerBodyAngles;
    use mimu_calib::skeleton::rig_for;
    use mimu_calib::{Method, SensorHeadings};

    let path = data("ximu3/whole_log");
    let mut spec = CalibrateSpec::new(Method::Functional);
    spec.npose = "0:1.2".parse().expect("a window");
    spec.source = Some("recording".into());
    let flexion = |r: &Recording, own: bool| {
        let c = r.calibrate(&spec).expect("calibrates").calibration;
        let (rig, _) = rig_for(&c).expect("the legs");
        let mut matched = r.matched_to(&c).expect("the same sensors");
        if own {
            assert_eq!(c.sensor_headings(), SensorHeadings::Own, "{}", c.report());
            let options = HeadingOptions {
                calibrated_at: CalibratedAt::for_source(&c, Some("recording")),
                ..HeadingOptions::default()
            };
            matched = matched
                .heading_corrected(&c, &rig, &options)
                .expect("corrects")
                .0;
        }
        let t = AngleTable::of_frames::<LowerBodyAngles>(&c, &rig, &matched.frames)
            .expect("valid frames");
        let at = |name: &str| t.columns.iter().position(|c| c == name).expect("a column");
        let (r_knee, l_knee) = (at("r_knee_flexion_deg"), at("l_knee_flexion_deg"));
        t.rows
            .iter()
            .filter(|(s, _)| *s >= 2.0)
            .map(|(_, v)| (f64::from(v[r_knee]), f64::from(v[l_knee])))
            .collect::<Vec<_>>()
    };
    let own = flexion(
        &open(&path, &with(OrientationSource::Recorded)).expect("opens"),
        false,
    );
    for (source, through_joints) in [
        (OrientationSource::Vqf9d, false),
        (OrientationSource::Vqf6d, true),
    ] {
        let got = flexion(&open(&path, &with(source)).expect("opens"), through_joints);
        let n = own.len().min(got.len());
        #[allow(clippy::cast_precision_loss)]
        let rms = |pick: fn(&(f64, f64)) -> f64| {
            ((0..n)
                .map(|k| (pick(&own[k]) - pick(&got[k])).powi(2))
                .sum::<f64>()
                / n as f64)
                .sqrt()
        };
        let (r, l) = (rms(|p| p.0), rms(|p| p.1));
        eprintln!(
            "x-IMU3 log, {source}: knee flexion RMS from x-io's own: right {r:.2}, left {l:.2} deg"
        );
        assert!(r < 4.0 && l < 4.0, "{source}: {r:.2}, {l:.2}");
    }
}

/// An Xsens export of raw samples only (`Acc_*`, `Gyr_*`, `Mag_*`, no
/// orientation columns): the simulator's still sensor lying flat fuses to
/// no tilt, 9D by default.
#[test]
fn an_xsens_export_of_raw_samples_fuses() {
    let dir = scratch("xsens");
    let mut text = String::from(
        "// Update Rate: 100.0Hz\nPacketCounter\tAcc_X\tAcc_Y\tAcc_Z\tGyr_X\tGyr_Y\tGyr_Z\tMag_X\tMag_Y\tMag_Z\n",
    );
    for k in 0..300 {
        text += &format!("{k}\t0\t0\t9.81\t0\t0\t0\t0\t0.4\t-0.8\n");
    }
    std::fs::write(dir.join("MT_01_00B42268.txt"), text).expect("writes");
    let r = open(&dir, &OpenOptions::default()).expect("opens");
    assert!(
        r.notes
            .iter()
            .any(|n| n.starts_with("orientation: vqf9d (the default")),
        "{:?}",
        r.notes
    );
    let last = r.frames.last().expect("frames").1[0];
    assert!(
        last.angle_between(Quat::IDENTITY).to_degrees() < 0.5,
        "{last}"
    );
    assert_eq!(r.gyr.len(), r.frames.len());
    // asked for recorded: refused by name
    let e = open(&dir, &with(OrientationSource::Recorded)).expect_err("refused");
    assert!(e.to_string().contains("no recorded orientations"), "{e}");
}
