//! The `mimu` program run as a person would (feature `cli`): every
//! subcommand on the shipped real-data excerpts, bad input (exit 1 with
//! the crate's message), usage errors (exit 2), `--help` everywhere, and
//! the live page's server on loopback.

#![cfg(feature = "cli")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::{Mutex, MutexGuard};

/// Held by the tests whose simulated trackers play in real time, and by
/// those that keep both cores busy (the heading over a whole walk), so
/// that the one never runs beside the other: on two cores a busy
/// neighbour made a real-time tracker late and its N-pose window moved.
pub(crate) fn one_at_a_time() -> MutexGuard<'static, ()> {
    static LOCK: Mutex<()> = Mutex::new(());
    LOCK.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

pub(crate) fn mimu(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args(args)
        .output()
        .expect("the program runs")
}

/// `mimu` with `args`, killed (and the test failed) if it is still running
/// after `seconds`: for commands that would run on if a check regressed.
pub(crate) fn mimu_within(args: &[&str], seconds: u64) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the program runs");
    let end = std::time::Instant::now() + std::time::Duration::from_secs(seconds);
    while child.try_wait().expect("waits").is_none() {
        if std::time::Instant::now() > end {
            let _ = child.kill();
            let _ = child.wait();
            unreachable!("mimu {args:?} still running after {seconds} s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

pub(crate) fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

pub(crate) fn data(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(p)
        .display()
        .to_string()
}

pub(crate) fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mimu-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

#[test]
fn every_subcommand_has_help() {
    for sub in [
        vec!["--help"],
        vec!["calibrate", "--help"],
        vec!["angles", "--help"],
        vec!["bvh", "--help"],
        vec!["convert", "--help"],
        vec!["report", "--help"],
        vec!["live", "--help"],
        vec!["vmc", "--help"],
    ] {
        let o = mimu(&sub);
        assert!(o.status.success(), "{sub:?}: {}", text(&o));
        assert!(text(&o).contains("Usage"), "{sub:?}");
    }
}

/// OpenSense's excerpt, from the crate's CSV and from the Xsens exports:
/// calibrate, report, angles (.csv and .mot), BVH, convert.
#[test]
fn the_opensense_excerpt_goes_from_recording_to_angles_and_bvh() {
    let dir = scratch("opensense");
    let cal = dir.join("cal.json");
    let cal = cal.to_str().expect("utf-8");
    let csv = data("opensense/orientations_0_2s.csv");
    let o = mimu(&[
        "calibrate",
        &csv,
        "--method",
        "static",
        "--forward",
        "+z",
        "-o",
        cal,
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("result: good"), "{}", text(&o));
    let o = mimu(&["report", cal]);
    assert!(
        o.status.success() && text(&o).contains("calibration report"),
        "{}",
        text(&o)
    );
    for out in ["angles.csv", "angles.mot"] {
        let path = dir.join(out);
        // the Xsens export folder with OpenSense's mapping file
        let o = mimu(&[
            "angles",
            cal,
            &data("opensense"),
            "-o",
            path.to_str().expect("utf-8"),
        ]);
        assert!(o.status.success(), "{}", text(&o));
        let written = std::fs::read_to_string(&path).expect("written");
        // .mot names coordinates without the unit (inDegrees=yes says it)
        assert!(written.contains("r_knee_flexion"), "{out}");
        assert!(
            written.lines().any(|l| l.starts_with("1.99")),
            "{out}: every frame"
        );
    }
    let bvh = dir.join("motion.bvh");
    let o = mimu(&["bvh", cal, &csv, "-o", bvh.to_str().expect("utf-8")]);
    assert!(o.status.success(), "{}", text(&o));
    let written = std::fs::read_to_string(&bvh).expect("written");
    assert!(written.contains("Frames: 200"));
    // only the segments worn (issue 16, item 22): no arms, no head
    let joints: Vec<&str> = written
        .lines()
        .filter_map(|l| l.trim().strip_prefix("JOINT "))
        .collect();
    assert_eq!(
        joints,
        [
            "thorax", "r_thigh", "r_shank", "r_foot", "l_thigh", "l_shank", "l_foot"
        ],
        "{written}"
    );
    let sto = dir.join("back.sto");
    let o = mimu(&["convert", &csv, sto.to_str().expect("utf-8")]);
    assert!(
        o.status.success() && text(&o).contains("8 sensors, 200 frames"),
        "{}",
        text(&o)
    );
    // the .sto reads back as the same recording
    let back = dir.join("back.csv");
    let o = mimu(&[
        "convert",
        sto.to_str().expect("utf-8"),
        back.to_str().expect("utf-8"),
    ]);
    assert!(
        o.status.success() && text(&o).contains("8 sensors, 200 frames"),
        "{}",
        text(&o)
    );
    std::fs::remove_dir_all(&dir).expect("cleaned");
}

/// The OpenSense walk with every sensor's world turned by a heading of its
/// own (6-axis, written as Xsens exports again): `mimu calibrate --method
/// functional` says the sensors each have their own heading, and `mimu
/// angles` then takes them through the joints without being told, and
/// says so; `--heading as-is` keeps them, and says nothing of it.
#[test]
fn angles_take_own_headings_through_the_joints_by_themselves() {
    let _alone = one_at_a_time();
    let dir = scratch("own-heading");
    let walk = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/opensense_walk");
    let turned = dir.join("turned");
    std::fs::create_dir_all(turned.join("IMUData")).expect("made");
    std::fs::copy(
        walk.join("myIMUMappings.xml"),
        turned.join("myIMUMappings.xml"),
    )
    .expect("copied");
    let mut files: Vec<PathBuf> = std::fs::read_dir(walk.join("IMUData"))
        .expect("the exports")
        .map(|e| e.expect("an entry").path())
        .collect();
    files.sort();
    for (i, path) in files.iter().enumerate() {
        #[allow(clippy::cast_precision_loss)]
        let turn = mimu_calib::Quat::from_rotation_z((-170.0 + 47.0 * i as f32).to_radians());
        let m = mimu_calib::Mat3::from_quat(turn);
        let text = std::fs::read_to_string(path).expect("an export");
        let mut cols: Option<Vec<usize>> = None;
        let mut out = String::new();
        for line in text.lines() {
            let mut row: Vec<String> = line.split('\t').map(str::to_string).collect();
            if line.starts_with("//") {
            } else if cols.is_none() {
                // Mat[i][j] in column-major order, as the header names them
                cols = Some(
                    (0..3)
                        .flat_map(|j| (0..3).map(move |i| (i, j)))
                        .map(|(i, j)| {
                            row.iter()
                                .position(|c| *c == format!("Mat[{}][{}]", i + 1, j + 1))
                                .expect("an orientation matrix")
                        })
                        .collect(),
                );
            } else if let Some(c) = &cols
                && let Some(v) = c
                    .iter()
                    .map(|&k| row.get(k)?.parse::<f32>().ok())
                    .collect::<Option<Vec<f32>>>()
            {
                let r = m * mimu_calib::Mat3::from_cols_slice(&v);
                for (k, x) in c.iter().zip(r.to_cols_array()) {
                    row[*k] = format!("{x:.6}");
                }
            }
            out.push_str(&row.join("\t"));
            out.push('\n');
        }
        std::fs::write(
            turned
                .join("IMUData")
                .join(path.file_name().expect("named")),
            out,
        )
        .expect("written");
    }
    let turned = turned.to_str().expect("utf-8");
    let cal = dir.join("cal.json");
    let cal = cal.to_str().expect("utf-8");
    let o = mimu(&["calibrate", turned, "--method", "functional", "-o", cal]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("sensor headings: own"), "{}", text(&o));
    let mot = dir.join("walk.mot");
    let mot = mot.to_str().expect("utf-8");
    let o = mimu(&["angles", cal, turned, "-o", mot]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("taking them through the joints"),
        "{}",
        text(&o)
    );
    let o = mimu(&["angles", cal, turned, "--heading", "as-is", "-o", mot]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        !text(&o).contains("taking them through the joints"),
        "{}",
        text(&o)
    );
    std::fs::remove_dir_all(&dir).expect("cleaned");
}

/// `--heading joints` on the OpenSense walk (its exports carry the
/// accelerometers): every sensor's estimate said; a recording without
/// accelerometers is refused, saying why.
#[test]
fn angles_and_bvh_take_the_heading_through_the_joints() {
    let _alone = one_at_a_time();
    let dir = scratch("heading");
    let (cal, walk) = crate::vmc::calibrated_walk(&dir);
    let (cal, walk) = (cal.as_str(), walk.as_str());
    let mot = dir.join("walk.mot");
    let o = mimu(&[
        "angles",
        cal,
        walk,
        "--heading",
        "joints",
        "-o",
        mot.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let said = text(&o);
    assert!(said.contains("heading through the joints"), "{said}");
    assert!(
        said.contains("pelvis_imu") && said.contains("reference"),
        "{said}"
    );
    assert!(said.contains("tracking"), "{said}");
    let bvh = dir.join("walk.bvh");
    let o = mimu(&[
        "bvh",
        cal,
        walk,
        "--heading",
        "joints",
        "-o",
        bvh.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    // the same columns as without it
    let plain = dir.join("plain.mot");
    let o = mimu(&["angles", cal, walk, "-o", plain.to_str().expect("utf-8")]);
    assert!(o.status.success(), "{}", text(&o));
    let header = |p: &PathBuf| {
        std::fs::read_to_string(p)
            .expect("written")
            .lines()
            .find(|l| l.starts_with("time"))
            .map(str::to_string)
    };
    assert_eq!(header(&mot), header(&plain));
    // no accelerometers in the CSV excerpt
    let excerpt = data("opensense/orientations_0_2s.csv");
    let o = mimu(&[
        "calibrate",
        &excerpt,
        "--method",
        "static",
        "--forward",
        "+z",
        "-o",
        cal,
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let o = mimu(&[
        "angles",
        cal,
        &excerpt,
        "--heading",
        "joints",
        "-o",
        mot.to_str().expect("utf-8"),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("needs the sensors' accelerometers"),
        "{}",
        text(&o)
    );
    std::fs::remove_dir_all(&dir).expect("cleaned");
}

/// x-IMU3's device folders: resampled, in its north-west-up world, with
/// the up checked against the accelerometers.
#[test]
fn the_ximu3_folders_calibrate_with_up_checked() {
    let dir = scratch("ximu3");
    let cal = dir.join("cal.json");
    let cal = cal.to_str().expect("utf-8");
    let log = data("ximu3/logged_lower_body");
    let o = mimu(&[
        "calibrate",
        &log,
        "--world",
        "nwu",
        "--forward",
        "-z",
        "--npose",
        "0:1.2",
        "-o",
        cal,
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("up checked against gravity"),
        "{}",
        text(&o)
    );
    let mot = dir.join("a.mot");
    let o = mimu(&["angles", cal, &log, "-o", mot.to_str().expect("utf-8")]);
    assert!(o.status.success(), "{}", text(&o));
    // a wrong up is refused, naming a sensor
    let o = mimu(&[
        "calibrate",
        &log,
        "--world",
        "yup",
        "--forward",
        "-z",
        "-o",
        cal,
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("gravity"), "{}", text(&o));
    std::fs::remove_dir_all(&dir).expect("cleaned");
}

/// Xsens exports without a mapping file are named by their device ids;
/// a `id,segment` map puts them on segments, and a mapping file given with
/// --map names them as OpenSense does.
#[test]
fn xsens_exports_are_named_by_device_id_or_by_the_mapping_given() {
    let dir = scratch("xsens");
    let imu = dir.join("IMUData");
    std::fs::create_dir_all(&imu).expect("dir");
    for e in std::fs::read_dir(data("opensense/IMUData")).expect("test data") {
        let e = e.expect("entry");
        std::fs::copy(e.path(), imu.join(e.file_name())).expect("copied");
    }
    let cal = dir.join("cal.json");
    let cal = cal.to_str().expect("utf-8");
    let imu_s = imu.to_str().expect("utf-8");
    // no mapping: device ids, and no sensor known to be on the pelvis
    let o = mimu(&["calibrate", imu_s, "--forward", "+z", "-o", cal]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("00B42268"), "{}", text(&o));
    // OpenSense's pelvis sensor is 00B42279 and its right femur 00B4227C (myIMUMappings.xml)
    let ids = dir.join("ids.csv");
    std::fs::write(&ids, "00B42279,pelvis\n00B4227C,r_thigh\n").expect("written");
    let o = mimu(&[
        "calibrate",
        imu_s,
        "--map",
        ids.to_str().expect("utf-8"),
        "--forward",
        "+z",
        "-o",
        cal,
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("up checked against gravity"),
        "{}",
        text(&o)
    );
    // the mapping file, given
    let xml = data("opensense/myIMUMappings.xml");
    let o = mimu(&[
        "calibrate",
        imu_s,
        "--map",
        &xml,
        "--forward",
        "+z",
        "-o",
        cal,
    ]);
    assert!(
        o.status.success() && text(&o).contains("pelvis_imu"),
        "{}",
        text(&o)
    );
    let mot = dir.join("a.mot");
    let o = mimu(&[
        "angles",
        cal,
        imu_s,
        "--map",
        &xml,
        "-o",
        mot.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    std::fs::remove_dir_all(&dir).expect("cleaned");
}

#[test]
fn bad_input_exits_1_and_usage_errors_exit_2() {
    let dir = scratch("bad");
    let cal = dir.join("cal.json");
    let cal_s = cal.to_str().expect("utf-8");
    let csv = data("opensense/orientations_0_2s.csv");
    // a file that is not there
    let o = mimu(&["calibrate", "no-such.csv", "--forward", "+z", "-o", cal_s]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    // a malformed recording: the crate's message, with its line
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "t_s,sensor,w,x,y,z\n0,pelvis_imu,1,0,zero,0\n").expect("written");
    let o = mimu(&[
        "calibrate",
        bad.to_str().expect("utf-8"),
        "--forward",
        "+z",
        "-o",
        cal_s,
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("line 2"), "{}", text(&o));
    // a calibration that is not one
    std::fs::write(&cal, "{\"format_version\": 2}").expect("written");
    let o = mimu(&["report", cal_s]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    // usage: a missing flag, an unknown axis, an unknown output kind
    let o = mimu(&["calibrate", &csv, "-o", cal_s]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let o = mimu(&["calibrate", &csv, "--forward", "up", "-o", cal_s]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let o = mimu(&["convert", &csv, dir.join("x.txt").to_str().expect("utf-8")]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let o = mimu(&["frobnicate"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    // robust without its windows
    let o = mimu(&["calibrate", &csv, "--method", "robust", "-o", cal_s]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    std::fs::remove_dir_all(&dir).expect("cleaned");
}

/// A minimal HTTP/1.1 exchange on loopback.
fn http(addr: &str, method: &str, path: &str) -> (u16, String) {
    use std::io::{Read, Write};
    let mut s = std::net::TcpStream::connect(addr).expect("connects");
    s.set_read_timeout(Some(std::time::Duration::from_secs(5)))
        .expect("timeout");
    write!(
        s,
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nContent-Length: 0\r\nConnection: close\r\n\r\n"
    )
    .expect("sent");
    let mut reply = String::new();
    let _ = s.read_to_string(&mut reply);
    let status = reply
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    (status, reply)
}

/// The live page's server: the page, its state, a wrong press refused
/// with a message, and Ctrl-C ending the program with status 0.
#[test]
fn the_live_page_serves_its_state_and_refuses_wrong_presses() {
    let _alone = one_at_a_time();
    use std::io::BufRead;
    let mut child = Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args(["live", "--simulate", "10", "--web", "127.0.0.1:0"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("runs");
    let stdout = child.stdout.take().expect("piped");
    let mut lines = std::io::BufReader::new(stdout).lines();
    let addr = loop {
        let line = lines.next().expect("a line").expect("text");
        if let Some(rest) = line.strip_prefix("web page: http://") {
            break rest.trim_end_matches('/').to_string();
        }
    };
    std::thread::spawn(move || for _ in lines {});
    let (status, page) = http(&addr, "GET", "/");
    assert_eq!(status, 200);
    assert!(page.contains("<canvas id=\"view\""));
    let (status, state) = http(&addr, "GET", "/state");
    assert_eq!(status, 200, "{state}");
    let (status, reply) = http(&addr, "POST", "/action/tpose");
    assert_eq!(status, 409, "{reply}");
    assert!(
        reply.contains("N-pose first") || reply.contains("not every board"),
        "{reply}"
    );
    let (status, reply) = http(&addr, "POST", "/action/stop");
    assert_eq!(status, 409, "{reply}");
    assert!(reply.contains("not recording"), "{reply}");
    let (status, _) = http(&addr, "POST", "/action/dance");
    assert_eq!(status, 404);
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let status = child.wait().expect("ends");
    assert_eq!(status.code(), Some(0));
}

/// Issue 16, items 9-13: a missing path is bad input naming it; a torn
/// CSV is said on stderr and every complete frame is kept; usage errors
/// come before anything is read or bound; every file error names its file.
#[test]
fn hostile_paths_and_files_are_named_said_and_checked_first() {
    let dir = scratch("hostile");
    let cal = dir.join("cal.json");
    let cal_s = cal.to_str().expect("utf-8");
    // 9: a missing folder: exit 1, the path and the system's words
    let o = mimu(&[
        "calibrate",
        "no-such-folder",
        "--method",
        "static",
        "--forward",
        "+z",
        "-o",
        cal_s,
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("no-such-folder: No such file or directory"),
        "{}",
        text(&o)
    );
    // 10 and 11: cut inside a row, and inside the first row of a frame
    let csv = std::fs::read(data("opensense/orientations_0_2s.csv")).expect("data");
    let whole = mimu_calib::formats::recording::Recording::read_samples(&csv[..]).expect("reads");
    let per_frame = whole.sensors.len();
    let lines: Vec<usize> = csv
        .iter()
        .enumerate()
        .filter(|(_, b)| **b == b'\n')
        .map(|(i, _)| i)
        .collect();
    // the end of the 100th frame, plus a few bytes of the next frame's first row
    let frame_end = lines[100 * per_frame];
    for (cut, frames) in [(frame_end + 5, 100), (frame_end - 5, 99)] {
        let torn = dir.join(format!("torn_{cut}.csv"));
        std::fs::write(&torn, &csv[..cut]).expect("written");
        let out = dir.join(format!("torn_{cut}.sto"));
        let o = mimu(&[
            "convert",
            torn.to_str().expect("utf-8"),
            out.to_str().expect("utf-8"),
        ]);
        assert!(o.status.success(), "{}", text(&o));
        let torn_line = csv[..cut].iter().filter(|b| **b == b'\n').count() + 1;
        assert!(
            text(&o).contains(&format!("line {torn_line} is torn")),
            "{}",
            text(&o)
        );
        assert!(
            text(&o).contains(&format!("{per_frame} sensors, {frames} frames")),
            "cut at {cut}: {}",
            text(&o)
        );
    }
    // 12: a malformed --web address is a usage error, found before binding
    let o = mimu(&["live", "--simulate", "10", "--web", "not-an-address"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(!text(&o).contains("listening"), "{}", text(&o));
    // ... and a usage error before a recording is read (this one is not there)
    let o = mimu(&[
        "convert",
        "no-such.csv",
        dir.join("x.txt").to_str().expect("utf-8"),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let o = mimu(&[
        "calibrate",
        "no-such.csv",
        "--method",
        "robust",
        "-o",
        cal_s,
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let o = mimu(&[
        "calibrate",
        "no-such.csv",
        "--forward",
        "+z",
        "--npose",
        "2:1",
        "-o",
        cal_s,
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    // 13: a reader's error names its file
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "t_s,sensor,w,x,y\n").expect("written");
    let o = mimu(&[
        "calibrate",
        bad.to_str().expect("utf-8"),
        "--forward",
        "+z",
        "-o",
        cal_s,
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains(&format!("{}: line 1: the header", bad.display())),
        "{}",
        text(&o)
    );
    let sto = dir.join("bad.sto");
    std::fs::write(&sto, "\nDataRate=-1\nendheader\n").expect("written");
    let o = mimu(&[
        "convert",
        sto.to_str().expect("utf-8"),
        dir.join("x.csv").to_str().expect("utf-8"),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains(&format!("{}: line 2", sto.display())),
        "{}",
        text(&o)
    );
    std::fs::remove_dir_all(&dir).expect("cleaned");
}

/// Issue 16, items 16-18, what a newcomer meets: the README's dependency
/// resolves today (a path or git dependency: the crate is not published),
/// the README's Features table and the crate docs name every feature of
/// Cargo.toml, and no profile names a package that `cargo install` does
/// not build (it warned "profile package spec `proptest` ... did not
/// match any packages").
#[test]
fn the_readme_and_cargo_toml_hold_what_a_newcomer_needs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).expect("README");
    let lib = std::fs::read_to_string(root.join("src/lib.rs")).expect("lib.rs");
    let cargo = std::fs::read_to_string(root.join("Cargo.toml")).expect("Cargo.toml");
    let deps: Vec<&str> = readme
        .match_indices("mimu-calib = {")
        .map(|(i, _)| &readme[i..i + readme[i..].find('}').expect("closed")])
        .collect();
    assert!(!deps.is_empty());
    for dep in deps {
        assert!(dep.contains("path =") || dep.contains("git ="), "{dep}");
    }
    // [features]: every name, in the README's table and the crate docs
    let features: Vec<&str> = cargo
        .split("[features]")
        .nth(1)
        .expect("features")
        .lines()
        .skip(1)
        .take_while(|l| !l.starts_with('['))
        .filter_map(|l| l.split_once(" = ").map(|(k, _)| k.trim()))
        .filter(|k| !k.starts_with('#') && !k.is_empty() && *k != "default")
        .collect();
    assert!(
        features.contains(&"cli") && features.len() >= 8,
        "{features:?}"
    );
    for f in &features {
        assert!(
            readme.contains(&format!("| `{f}` |")),
            "README's Features table lacks {f}"
        );
        assert!(
            lib.contains(&format!("//! - `{f}`")),
            "the crate docs lack {f}"
        );
    }
    // profiles name only "*" or packages of the normal dependency tree
    let normal = cargo
        .split("[dependencies]")
        .nth(1)
        .expect("dependencies")
        .split("[dev-dependencies]")
        .next()
        .expect("normal part");
    for line in cargo.lines().filter(|l| l.starts_with("[profile.")) {
        if let Some(name) = line.split(".package.").nth(1) {
            let name = name.trim_end_matches(']').trim_matches('"');
            assert!(
                name == "*" || normal.contains(&format!("\n{name} = ")),
                "{line}: not built by `cargo install`"
            );
        }
    }
}

/// Issue 17, part 4: `mimu live` takes its boards from `--boards FILE`
/// (`id,segment` lines), not from the simulator's names; a file that does
/// not put one board on each of the ten-link model's segments is refused,
/// naming its line or the segments without a board.
#[test]
fn live_takes_its_boards_from_a_file_and_refuses_a_wrong_one() {
    let _alone = one_at_a_time();
    use std::io::BufRead;
    let dir = scratch("boards");
    let segments = [
        "pelvis",
        "thorax",
        "r_upper_arm",
        "r_forearm",
        "l_upper_arm",
        "l_forearm",
        "r_thigh",
        "r_shank",
        "l_thigh",
        "l_shank",
    ];
    let mut file = String::from("id,segment\n# the suit\n");
    for (k, s) in segments.iter().enumerate() {
        file += &format!("{},{s}\n", 40 - k);
    }
    let good = dir.join("boards.csv");
    std::fs::write(&good, &file).expect("written");
    let mut child = Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args([
            "live",
            "--port",
            "0",
            "--boards",
            good.to_str().expect("utf-8"),
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("runs");
    let stdout = child.stdout.take().expect("piped");
    let mut lines = std::io::BufReader::new(stdout).lines();
    let line = lines
        .by_ref()
        .map(|l| l.expect("text"))
        .find(|l| l.starts_with("listening on"))
        .expect("listening");
    std::thread::spawn(move || for _ in lines {}); // its later lines
    assert!(
        line.contains("40 (pelvis), 39 (thorax)") && line.contains("31 (l_shank)"),
        "{line}"
    );
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    assert_eq!(child.wait().expect("ends").code(), Some(0));
    for (bad, says) in [
        (file.replace("34,r_thigh\n", ""), "no board on r_thigh"),
        (
            file.replace("34,r_thigh", "33,r_knee"),
            "line 9: no segment \"r_knee\"",
        ),
        (
            file.replace("34,r_thigh", "40,r_thigh"),
            "line 9: board 40 is on two segments",
        ),
        (
            file.replace("34,r_thigh", "thirty,r_thigh"),
            "line 9: \"thirty\" is not a board id",
        ),
    ] {
        let f = dir.join("bad_boards.csv");
        std::fs::write(&f, &bad).expect("written");
        let o = mimu_within(
            &[
                "live",
                "--port",
                "0",
                "--boards",
                f.to_str().expect("utf-8"),
            ],
            20,
        );
        assert_eq!(o.status.code(), Some(1), "{}", text(&o));
        assert!(text(&o).contains(says), "{says}: {}", text(&o));
    }
    let o = mimu_within(
        &[
            "live",
            "--simulate",
            "10",
            "--boards",
            good.to_str().expect("utf-8"),
        ],
        20,
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    std::fs::remove_dir_all(&dir).expect("cleaned");
}

#[test]
fn live_slimevr_discovers_trackers_takes_them_from_a_file_and_refuses_wrong_use() {
    let _alone = one_at_a_time();
    use mimu_calib::live::sim::SimTracker;
    use mimu_calib::live::slimevr::Mac;
    use std::io::BufRead;
    // usage: the flags of one protocol with the other, a missing trackers file
    for (args, says) in [
        (
            vec!["live", "--trackers", "t.csv"],
            "--trackers is for --protocol slimevr",
        ),
        (
            vec!["live", "--discover", "2"],
            "--discover is for --protocol slimevr",
        ),
        (
            vec!["live", "--protocol", "slimevr"],
            "needs --trackers FILE",
        ),
        (
            vec![
                "live",
                "--protocol",
                "slimevr",
                "--key",
                "k",
                "--trackers",
                "t.csv",
            ],
            "no authentication",
        ),
        (
            vec!["live", "--protocol", "slimevr", "--discover", "0"],
            "above 0",
        ),
    ] {
        let o = mimu_within(&args, 20);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains(says), "{args:?}: {}", text(&o));
    }
    // --discover: a simulated tracker on loopback is heard and listed as a
    // trackers line with `?` for its segment; exit 0
    let port = {
        let probe = std::net::UdpSocket::bind("127.0.0.1:0").expect("a port");
        probe.local_addr().expect("bound").port()
    };
    let server: std::net::SocketAddr = format!("127.0.0.1:{port}").parse().expect("addr");
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let tracker = {
        let stop = std::sync::Arc::clone(&stop);
        std::thread::spawn(move || {
            let socket = std::net::UdpSocket::bind("127.0.0.1:0").expect("a port");
            socket
                .set_read_timeout(Some(std::time::Duration::from_millis(5)))
                .expect("timeout");
            let mut t = SimTracker::new(Mac([0xaa, 0xbb, 0xcc, 0, 0, 1]), &[0, 1], 5, false);
            let epoch = std::time::Instant::now();
            let (mut buf, mut out) = ([0u8; 2048], [0u8; 2048]);
            let mut k = 0u32;
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                let now = epoch.elapsed().as_secs_f64() * 1e6;
                while let Some((to, len)) = t.poll(now, server, &mut out) {
                    let _ = socket.send_to(&out[..len], to);
                }
                if let Ok((n, from)) = socket.recv_from(&mut buf)
                    && let Some(len) = t.receive(&buf[..n], from, now, &mut out)
                {
                    let _ = socket.send_to(&out[..len], from);
                }
                k += 1;
                let q = |s: f32| mimu_calib::Quat::from_rotation_z(0.001 * k as f32 + s);
                t.rotations(&[(0, q(0.0)), (1, q(1.0))], |d| {
                    let _ = socket.send_to(d, server);
                });
            }
        })
    };
    let o = mimu_within(
        &[
            "live",
            "--protocol",
            "slimevr",
            "--port",
            &port.to_string(),
            "--discover",
            "1.5",
        ],
        20,
    );
    stop.store(true, std::sync::atomic::Ordering::SeqCst);
    tracker.join().expect("tracker");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.starts_with("mac,sensor_id,segment\n"), "{out}");
    assert!(
        out.contains("aa:bb:cc:00:00:01,0,?  # BNO055, firmware 0.6.3-sim"),
        "{out}"
    );
    assert!(
        out.contains("aa:bb:cc:00:00:01,1,?") && out.contains("6-axis"),
        "{out}"
    );
    // the listing is a trackers file once its segments are written in
    let filled = out
        .replacen(",?", ",pelvis", 1)
        .replacen(",?", ",thorax", 1);
    let listed = mimu_calib::live::slimevr::read_trackers(&filled).expect("a trackers file");
    assert_eq!(listed.len(), 2);

    // --trackers: the listening line names every IMU by its segment
    let dir = scratch("trackers");
    let segments = [
        "pelvis",
        "thorax",
        "r_upper_arm",
        "r_forearm",
        "l_upper_arm",
        "l_forearm",
        "r_thigh",
        "r_shank",
        "l_thigh",
        "l_shank",
    ];
    let mut file = String::from("mac,sensor_id,segment\n");
    for (k, s) in segments.iter().enumerate() {
        file += &format!("AA-BB-CC-00-00-{k:02X},0,{s}\n");
    }
    let good = dir.join("trackers.csv");
    std::fs::write(&good, &file).expect("written");
    let mut child = Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args([
            "live",
            "--protocol",
            "slimevr",
            "--port",
            "0",
            "--trackers",
            good.to_str().expect("utf-8"),
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("runs");
    let stdout = child.stdout.take().expect("piped");
    let mut lines = std::io::BufReader::new(stdout).lines();
    let line = lines
        .by_ref()
        .map(|l| l.expect("text"))
        .find(|l| l.starts_with("listening on"))
        .expect("listening");
    std::thread::spawn(move || for _ in lines {});
    assert!(
        line.contains("SlimeVR trackers aa:bb:cc:00:00:00/0 (pelvis)")
            && line.contains("aa:bb:cc:00:00:09/0 (l_shank)"),
        "{line}"
    );
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    assert_eq!(child.wait().expect("ends").code(), Some(0));
    for (bad, says) in [
        (
            file.replace("AA-BB-CC-00-00-06,0,r_thigh\n", ""),
            "no IMU on r_thigh",
        ),
        (
            file.replace("0,r_thigh", "0,r_knee"),
            "\"r_knee\", which is no segment",
        ),
        (
            file.replace("AA-BB-CC-00-00-06", "AA-BB-CC-00-00"),
            "line 8: \"AA-BB-CC-00-00\" is not a MAC address",
        ),
        (
            file.replace("AA-BB-CC-00-00-06,0", "AA-BB-CC-00-00-05,0"),
            "line 8: IMU aa:bb:cc:00:00:05/0 is given twice",
        ),
    ] {
        let f = dir.join("bad_trackers.csv");
        std::fs::write(&f, &bad).expect("written");
        let o = mimu_within(
            &[
                "live",
                "--protocol",
                "slimevr",
                "--port",
                "0",
                "--trackers",
                f.to_str().expect("utf-8"),
            ],
            20,
        );
        assert_eq!(o.status.code(), Some(1), "{says}: {}", text(&o));
        assert!(text(&o).contains(says), "{says}: {}", text(&o));
    }
}

/// Issue 18's acceptance: ten simulated SlimeVR trackers on loopback,
/// streaming bundles at 100 Hz, recorded by `mimu live --protocol slimevr
/// --trackers FILE --record rec.csv` at 100 Hz each, bit for bit as sent;
/// `mimu calibrate rec.csv --method robust --world zup` with the session's
/// windows recovers every mounting within 3 degrees.
#[test]
fn mimu_live_records_ten_slimevr_trackers_as_sent_and_the_recording_calibrates_to_the_truth() {
    let _alone = one_at_a_time();
    use mimu_calib::live::sim::{SimPerson, TrackerSim, spawn_simulated_tracker};
    use mimu_calib::live::slimevr::Mac;
    use mimu_calib::sim::{N_SEGMENTS, SEGMENT_NAMES, Session, SessionConfig};
    use std::io::BufRead;
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::time::{Duration, Instant};
    let dir = scratch("slimevr_record");
    let mac = |i: usize| Mac([0x02, 0x5e, 0, 0, 0, u8::try_from(i).expect("ten")]);
    let mut file = String::from("mac,sensor_id,segment\n");
    for (i, s) in SEGMENT_NAMES.iter().enumerate() {
        file += &format!("{},0,{s}\n", mac(i));
    }
    let trackers_file = dir.join("trackers.csv");
    std::fs::write(&trackers_file, &file).expect("written");
    let rec = dir.join("rec.csv");
    let _ = std::fs::remove_file(&rec);
    let port = {
        let probe = std::net::UdpSocket::bind("127.0.0.1:0").expect("a port");
        probe.local_addr().expect("bound").port()
    };
    let mut child = Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args([
            "live",
            "--protocol",
            "slimevr",
            "--port",
            &port.to_string(),
            "--trackers",
            trackers_file.to_str().expect("utf-8"),
            "--record",
            rec.to_str().expect("utf-8"),
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("runs");
    let stdout = child.stdout.take().expect("piped");
    let mut lines = std::io::BufReader::new(stdout).lines();
    lines
        .by_ref()
        .map(|l| l.expect("text"))
        .find(|l| l.starts_with("listening on"))
        .expect("listening");
    std::thread::spawn(move || for _ in lines {});
    let session = Session::generate(&SessionConfig {
        seed: 11,
        noise_deg: 0.3,
        npose_s: 1.5,
        raise_s: 1.2,
        tpose_s: 1.5,
        movement_s: 1.0,
        ..SessionConfig::default()
    });
    let start_after = Duration::from_millis(800);
    let epoch = Instant::now();
    let person = Arc::new(SimPerson::scripted(
        session,
        start_after.as_secs_f64() * 1e6,
    ));
    let stop = Arc::new(AtomicBool::new(false));
    let server: std::net::SocketAddr = format!("127.0.0.1:{port}").parse().expect("addr");
    let threads: Vec<_> = (0..N_SEGMENTS)
        .map(|i| {
            let sim = TrackerSim {
                mac: mac(i),
                imus: vec![(0, i)],
                reboot_after_s: None,
                zup: true,
                magnetometer: true,
                accelerations: false,
            };
            spawn_simulated_tracker(
                sim,
                Arc::clone(&person),
                server,
                epoch,
                start_after,
                Arc::clone(&stop),
            )
            .expect("a port")
        })
        .collect();
    let sent: Vec<_> = threads
        .into_iter()
        .map(|t| t.join().expect("tracker"))
        .collect();
    std::thread::sleep(Duration::from_millis(300));
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    assert_eq!(child.wait().expect("ends").code(), Some(0));
    stop.store(true, Ordering::SeqCst);

    // every recorded sample is one its tracker sent (bit for bit), each
    // once, at its arrival (issue 31: a held value is not written again),
    // each sensor's in time order, 100 a second
    let session = person.session();
    let bits = |q: mimu_calib::Quat| [q.x.to_bits(), q.y.to_bits(), q.z.to_bits(), q.w.to_bits()];
    let mut per_sensor: Vec<Vec<(f64, [u32; 4])>> = vec![Vec::new(); N_SEGMENTS];
    let rows = mimu_calib::formats::recording::SampleReader::new(
        std::fs::File::open(&rec).expect("the recording"),
    )
    .expect("its header");
    for row in rows {
        let s = row.expect("a good row");
        let i = SEGMENT_NAMES
            .iter()
            .position(|n| *n == s.sensor)
            .expect("named");
        assert!(
            sent[i]
                .iter()
                .any(|(_, q)| Some(bits(*q)) == s.glob_from_sensor.map(bits)),
            "{} at {} holds a value never sent",
            s.sensor,
            s.t_s
        );
        per_sensor[i].push((s.t_s, bits(s.glob_from_sensor.expect("an orientation"))));
    }
    for (i, samples) in per_sensor.iter().enumerate() {
        let repeats = samples.windows(2).filter(|w| w[0].1 == w[1].1).count();
        assert_eq!(repeats, 0, "{}: a value written twice", SEGMENT_NAMES[i]);
        assert!(samples.windows(2).all(|w| w[1].0 > w[0].0));
        let span = samples.last().expect("samples").0 - samples[0].0;
        let rate = (samples.len() - 1) as f64 / span;
        assert!(
            (rate - 100.0).abs() < 2.0,
            "{}: {rate} samples/s over {span} s",
            SEGMENT_NAMES[i]
        );
    }
    // the recording's clock starts at the first rotation: the session's time 0
    let t0 = per_sensor
        .iter()
        .filter_map(|s| s.first().map(|x| x.0))
        .fold(f64::INFINITY, f64::min);
    // the session's windows, on the recording's clock (its first frame is
    // the first rotation: the session's time 0)
    let p = &session.phases;
    let w = |r: &std::ops::Range<usize>| {
        format!(
            "{:.3}:{:.3}",
            t0 + r.start as f64 / 100.0 + 0.1,
            t0 + r.end as f64 / 100.0 - 0.1
        )
    };
    let cal = dir.join("cal.json");
    let o = mimu_within(
        &[
            "calibrate",
            rec.to_str().expect("utf-8"),
            "--method",
            "robust",
            "--world",
            "zup",
            "--npose",
            &w(&p.npose),
            "--raise",
            &w(&p.raise),
            "--tpose",
            &w(&p.tpose),
            "--output",
            cal.to_str().expect("utf-8"),
        ],
        60,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let cal = mimu_calib::Calibration::from_json(&std::fs::read_to_string(&cal).expect("written"))
        .expect("loads");
    let mut worst = 0.0f32;
    for s in cal.sensors() {
        let i = SEGMENT_NAMES
            .iter()
            .position(|n| *n == s.name)
            .expect("named");
        let e = s
            .seg_from_sensor
            .angle_between(session.truth.seg_from_sensor[i])
            .to_degrees();
        worst = worst.max(e);
        assert!(e < 3.0, "{}: mounting off by {e} degrees", s.name);
    }
    eprintln!("recorded each sample once at its arrival; worst mounting {worst:.2} degrees");
}

/// What [`live_walkthrough`] saw: the page's states after the
/// calibration (the last one is the end's), the angles it showed beside
/// the truth, and the files.
struct Walkthrough {
    last: serde_json::Value,
    calibrated_at_s: f64,
    first_press_s: f64,
    /// (frame time, the page's angles, the truth's), from `wait_s` after
    /// the calibration on, ten a second.
    shown: Vec<(f64, serde_json::Value, serde_json::Value)>,
    said: String,
    recording: PathBuf,
    dir: PathBuf,
}

/// `mimu live --simulate 10 --protocol slimevr --simulate-axes AXES --web
/// --record` driven through the page's own HTTP endpoints as a person
/// would: Record, then N-pose when `next` says so (T-pose when it says
/// so), never a second N-pose; the stages seen, the motion's bars; then
/// `wait_s` after the calibration the page's angles and the truth's for
/// `sample_s`; the last state `end_s` after it; Ctrl-C.
fn live_walkthrough(
    axes: &str,
    extra: &[&str],
    (wait_s, sample_s, end_s): (f64, f64, f64),
) -> Walkthrough {
    use std::io::BufRead;
    let dir = scratch(&format!("walk{axes}"));
    let recording = dir.join("walk.csv");
    let mut args = vec![
        "live",
        "--simulate",
        "10",
        "--protocol",
        "slimevr",
        "--simulate-axes",
        axes,
        "--web",
        "127.0.0.1:0",
        "--record",
        recording.to_str().expect("utf-8"),
    ];
    args.extend_from_slice(extra);
    let mut child = Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args(&args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("runs");
    let stdout = child.stdout.take().expect("piped");
    let mut lines = std::io::BufReader::new(stdout).lines();
    let addr = loop {
        let line = lines.next().expect("a line").expect("text");
        if let Some(rest) = line.strip_prefix("web page: http://") {
            break rest.trim_end_matches('/').to_string();
        }
    };
    let said = std::sync::Arc::new(Mutex::new(String::new()));
    let log = std::sync::Arc::clone(&said);
    std::thread::spawn(move || {
        for l in lines.map_while(Result::ok) {
            if let Ok(mut s) = log.lock() {
                s.push_str(&l);
                s.push('\n');
            }
        }
    });
    let state = || -> serde_json::Value {
        let (_, reply) = http(&addr, "GET", "/state");
        let body = reply.split("\r\n\r\n").nth(1).unwrap_or("{}");
        serde_json::from_str(body).unwrap_or(serde_json::Value::Null)
    };
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(90);
    let (mut npose_presses, mut tpose_pressed, mut recording_on) = (0, false, false);
    let mut first_press_s = f64::NAN;
    let mut stages: Vec<String> = Vec::new();
    let mut bars: Vec<serde_json::Value> = Vec::new();
    let calibrated_at_s = loop {
        let s = state();
        assert!(
            std::time::Instant::now() < deadline,
            "not calibrated: {s}\n{}",
            said.lock().map(|s| s.clone()).unwrap_or_default()
        );
        let stage = s["stage"].as_str().unwrap_or("").to_string();
        if !stage.is_empty() && stages.last() != Some(&stage) {
            stages.push(stage.clone());
        }
        assert_ne!(stage, "failed", "{s}");
        if s["method"] == "functional" {
            assert_ne!(s["next"], "tpose", "the functional flow has no T-pose: {s}");
        }
        if stage == "motion" {
            bars.push(s["hinges"].clone());
        }
        if !recording_on && s["all_live"] == true {
            recording_on = http(&addr, "POST", "/action/record").0 == 200;
        }
        match (stage.as_str(), s["next"].as_str()) {
            ("calibrated", _) => break s["t_s"].as_f64().expect("a time"),
            (_, Some("npose"))
                if recording_on
                    && npose_presses == 0
                    && http(&addr, "POST", "/action/npose").0 == 200 =>
            {
                npose_presses += 1;
                first_press_s = s["t_s"].as_f64().expect("a time");
            }
            (_, Some("tpose")) if !tpose_pressed => {
                tpose_pressed = http(&addr, "POST", "/action/tpose").0 == 200;
            }
            _ => {}
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    };
    let expected: &[&str] = if axes == "6" {
        &["npose", "motion", "calibrated"]
    } else {
        &["npose", "raise", "tpose", "calibrated"]
    };
    let seen: Vec<&str> = stages
        .iter()
        .map(String::as_str)
        .filter(|s| *s != "waiting")
        .collect();
    assert_eq!(seen, expected, "on the first try");
    if axes == "6" {
        // the bars: every hinge, some part-way, filled by the end
        let names: Vec<String> = bars
            .last()
            .and_then(|b| b.as_object())
            .map(|b| b.keys().cloned().collect())
            .unwrap_or_default();
        assert_eq!(
            names,
            ["l_elbow", "l_knee", "r_elbow", "r_knee"],
            "{bars:?}"
        );
    }
    let start = std::time::Instant::now();
    let mut shown = Vec::new();
    let mut last = serde_json::Value::Null;
    while start.elapsed().as_secs_f64() < end_s.max(wait_s + sample_s) {
        let s = state();
        let since = start.elapsed().as_secs_f64();
        if since >= wait_s
            && since < wait_s + sample_s
            && let (Some(t), false, false) = (
                s["frame_t_s"].as_f64(),
                s["angles"].is_null(),
                s["truth"].is_null(),
            )
        {
            shown.push((t, s["angles"].clone(), s["truth"].clone()));
        }
        last = s;
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    assert_eq!(child.wait().expect("ends").code(), Some(0));
    let said = said.lock().expect("the output").clone();
    Walkthrough {
        last,
        calibrated_at_s,
        first_press_s,
        shown,
        said,
        recording,
        dir,
    }
}

/// The RMS over `shown` of the page's `key` against the truth's, degrees.
fn rms_against_truth(shown: &[(f64, serde_json::Value, serde_json::Value)], key: &str) -> f64 {
    let e: Vec<f64> = shown
        .iter()
        .filter_map(|(_, a, t)| Some(a[key].as_f64()? - t[key].as_f64()?))
        .collect();
    assert!(e.len() >= 20, "{key}: {} values", e.len());
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
}

/// The page's angles that issue 31 holds to the truth: flexion within 3
/// deg RMS, hips and shoulders within 5.
const FLEXION_KEYS: [&str; 4] = [
    "r_knee_flexion",
    "l_knee_flexion",
    "r_elbow_flexion",
    "l_elbow_flexion",
];
const BALL_KEYS: [&str; 4] = [
    "r_hip_flexion",
    "l_hip_flexion",
    "r_shoulder_elevation",
    "l_shoulder_elevation",
];

/// Issue 31's walkthrough (and issue 19's live path): `mimu live
/// --simulate 10 --protocol slimevr --simulate-axes 6`, ten simulated
/// 6-axis trackers each booted in a heading of its own (to 180 deg) that
/// drifts from +0.4 to -0.4 deg/s, worn by a person who does what the
/// page says, driven through the page's own endpoints: Record, N-pose,
/// and the motion follows by itself (the bars, no T-pose); calibrated on
/// the first try, within 30 s of the press. 30 s later the page's knee
/// and elbow flexion are within 3 deg RMS of the truth, its hip and
/// shoulder angles within 5; a minute later every board's `heading_deg`
/// follows its true heading relative to the pelvis within 3 deg,
/// `tracking`; the recording holds each
/// sample once, with its accelerations, the phases (`npose`, `motion`)
/// and the trackers' 6-axis mode; offline, `mimu calibrate` and `mimu
/// angles --heading joints` give the page's angles within 0.5 deg RMS.
/// `--heading joints` with the crate's own boards is a usage error: they
/// send no accelerations.
#[test]
fn mimu_live_walkthrough_with_6_axis_slimevr_trackers_calibrates_functionally_and_follows_the_truth()
 {
    let _alone = one_at_a_time();
    let o = mimu_within(&["live", "--simulate", "10", "--heading", "joints"], 20);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("send none"), "{}", text(&o));

    // the angles 30 s after the calibration (issue 31), the headings a
    // minute after it (issue 19)
    // a marionette reads the pose over VMC all along (issue 32)
    let marionette = crate::vmc::Marionette::start();
    let to = marionette.addr();
    let w = live_walkthrough("6", &["--shoulder", "xzy", "--vmc", &to], (30.0, 8.0, 60.0));
    let rate = crate::vmc::check_live(&marionette.received(), &crate::vmc::TEN_LINK_BONES);
    eprintln!("6-axis walkthrough over VMC: {rate:.1} calibrated frames/s");
    let took = w.calibrated_at_s - w.first_press_s;
    assert!(took < 30.0, "calibrated {took:.1} s after the press");
    let s = &w.last;
    assert_eq!(s["method"], "functional");
    assert_eq!(s["heading"], "joints");
    let mut figures = Vec::new();
    for key in FLEXION_KEYS {
        let e = rms_against_truth(&w.shown, key);
        figures.push(format!("{key} {e:.2}"));
        assert!(e <= 3.0, "{key}: {e:.2} deg RMS from the truth");
    }
    for key in BALL_KEYS.iter().copied().chain([
        "r_shoulder_flexion",
        "l_shoulder_flexion",
        "r_shoulder_abduction",
        "l_shoulder_abduction",
    ]) {
        let e = rms_against_truth(&w.shown, key);
        figures.push(format!("{key} {e:.2}"));
        assert!(e <= 5.0, "{key}: {e:.2} deg RMS from the truth");
    }
    // every board's heading follows the truth relative to the pelvis
    let t = s["t_s"].as_f64().expect("a time");
    let boards = s["boards"].as_array().expect("boards");
    let rate = |i: usize| 0.4 - 0.8 * i as f64 / (boards.len() - 1) as f64;
    // each simulated 6-axis tracker's boot heading (the program's)
    let boot = |i: usize| {
        if i == 0 {
            0.0
        } else {
            180.0 * (2.3 * i as f64).sin()
        }
    };
    let wrapped = |d: f64| d - 360.0 * (d / 360.0).round();
    let mut worst: f64 = 0.0;
    for (i, b) in boards.iter().enumerate() {
        let delta = b["heading_deg"].as_f64().expect("an estimate");
        let truth = boot(i) - boot(0) + (rate(i) - rate(0)) * t;
        let rating = b["heading_rating"].as_str().expect("a rating");
        assert_eq!(rating, if i == 0 { "reference" } else { "tracking" }, "{b}");
        worst = worst.max(wrapped(delta - truth).abs());
        assert!(
            wrapped(delta - truth).abs() <= 3.0,
            "{}: {delta:.1} deg against {truth:.1}",
            b["name"]
        );
    }
    let status = s["heading_status"].as_str().expect("a status");
    assert!(status.starts_with("heading 9/9 tracking"), "{status}");
    // --shoulder xzy (issue 21, item 4): the page has the shoulders in
    // X-Z-Y, with their lock flags, besides ISB's elevation
    let a = &s["angles"];
    assert_eq!(a["shoulder_sequence"], "xzy", "{a}");
    for side in ["r", "l"] {
        for what in ["flexion", "abduction", "internal_rotation", "elevation"] {
            assert!(
                a[format!("{side}_shoulder_{what}")]
                    .as_f64()
                    .is_some_and(f64::is_finite),
                "{a}"
            );
        }
        assert!(a[format!("{side}_shoulder_near_lock")].is_boolean(), "{a}");
    }
    assert!(w.said.contains("--heading joints is on"), "{}", w.said);
    assert!(w.said.contains("method: functional"), "{}", w.said);

    // the recording: each sample once (per sensor, times increase and no
    // value follows itself), with accelerations; its phases and notes
    let rows = mimu_calib::formats::recording::SampleReader::new(
        std::fs::File::open(&w.recording).expect("the recording"),
    )
    .expect("its header");
    assert!(rows.has_acc());
    let mut last: std::collections::HashMap<String, (f64, [u32; 4])> = Default::default();
    let (mut n, mut with_acc) = (0usize, 0usize);
    for row in rows {
        let r = row.expect("a good row");
        let q = r.glob_from_sensor.expect("an orientation");
        let bits = [q.x.to_bits(), q.y.to_bits(), q.z.to_bits(), q.w.to_bits()];
        if let Some((t, b)) = last.get(&r.sensor) {
            assert!(r.t_s > *t, "{} goes back at {}", r.sensor, r.t_s);
            assert_ne!(*b, bits, "{} written twice at {}", r.sensor, r.t_s);
        }
        last.insert(r.sensor.clone(), (r.t_s, bits));
        n += 1;
        with_acc += usize::from(r.acc_sensor.is_some());
    }
    assert!(
        with_acc * 100 >= n * 99,
        "{with_acc} of {n} with accelerations"
    );
    let phases = std::fs::read_to_string(mimu_calib::formats::recording::Recorder::phases_path(
        &w.recording,
    ))
    .expect("the phases");
    assert!(
        phases.contains(",npose") && phases.contains(",motion"),
        "{phases}"
    );
    let notes = std::fs::read_to_string(mimu_calib::formats::recording::Recorder::notes_path(
        &w.recording,
    ))
    .expect("the notes");
    assert_eq!(notes.matches("6-axis").count(), 10, "{notes}");

    // offline: the same method and the heading through the joints give
    // the page's angles
    let cal = w.dir.join("walk.json");
    let angles = w.dir.join("walk_angles.csv");
    let rec = w.recording.to_str().expect("utf-8");
    let o = mimu_within(
        &[
            "calibrate",
            rec,
            "--method",
            "functional",
            "-o",
            cal.to_str().expect("utf-8"),
        ],
        120,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let o = mimu_within(
        &[
            "angles",
            cal.to_str().expect("utf-8"),
            rec,
            "--heading",
            "joints",
            "-o",
            angles.to_str().expect("utf-8"),
        ],
        240,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let table = std::fs::read_to_string(&angles).expect("the angles");
    let mut lines = table.lines();
    let columns: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().expect("a number")).collect())
        .collect();
    // linear between the offline frames around `t`
    let offline = |key: &str, t: f64| -> Option<f64> {
        let c = columns.iter().position(|c| *c == format!("{key}_deg"))?;
        let k = rows.partition_point(|r| r[0] < t);
        let (a, b) = (rows.get(k.checked_sub(1)?)?, rows.get(k)?);
        let f = (t - a[0]) / (b[0] - a[0]);
        Some(a[c] * (1.0 - f) + b[c] * f)
    };
    for key in FLEXION_KEYS.iter().chain(&BALL_KEYS) {
        let e: Vec<f64> = w
            .shown
            .iter()
            .filter_map(|(t, a, _)| Some(a[*key].as_f64()? - offline(key, *t)?))
            .collect();
        assert!(e.len() >= 20, "{key}: {} values", e.len());
        let rms = (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
        figures.push(format!("offline {key} {rms:.2}"));
        assert!(rms <= 0.5, "{key}: offline {rms:.2} deg RMS from the page");
    }
    eprintln!(
        "6-axis walkthrough: calibrated {took:.1} s after the press; heading worst {worst:.2} deg; {}",
        figures.join(", ")
    );
}

/// The same walkthrough with 9-axis trackers (one shared heading): the
/// robust method (N-pose, then T-pose, as before issue 31), calibrated on
/// the first try, the angles as close to the truth.
#[test]
fn mimu_live_walkthrough_with_9_axis_slimevr_trackers_takes_the_n_and_t_poses() {
    let _alone = one_at_a_time();
    let marionette = crate::vmc::Marionette::start();
    let w = live_walkthrough("9", &["--vmc", &marionette.addr()], (20.0, 6.0, 26.0));
    let rate = crate::vmc::check_live(&marionette.received(), &crate::vmc::TEN_LINK_BONES);
    eprintln!("9-axis walkthrough over VMC: {rate:.1} calibrated frames/s");
    assert_eq!(w.last["method"], "robust");
    let mut figures = Vec::new();
    for key in FLEXION_KEYS {
        let e = rms_against_truth(&w.shown, key);
        figures.push(format!("{key} {e:.2}"));
        assert!(e <= 3.0, "{key}: {e:.2} deg RMS from the truth");
    }
    for key in BALL_KEYS {
        let e = rms_against_truth(&w.shown, key);
        figures.push(format!("{key} {e:.2}"));
        assert!(e <= 5.0, "{key}: {e:.2} deg RMS from the truth");
    }
    eprintln!("9-axis walkthrough: {}", figures.join(", "));
}

/// `mimu calibrate ... --npose auto` (issue 20): the N-pose found by
/// itself, said on standard error, inside the standing start of both real
/// recordings; on a recording where a sensor never stops, the error names
/// it and says what to do.
#[test]
fn calibrate_finds_the_npose_by_itself_and_says_where() {
    let dir = scratch("npose_auto");
    let cal = dir.join("cal.json");
    let cal = cal.to_str().expect("utf-8");
    for (input, forward, world, standing_s) in [
        (data("opensense_walk"), "+z", "zup", 2.3),
        (data("ximu3/logged_lower_body"), "-z", "nwu", 1.3),
    ] {
        let o = mimu(&[
            "calibrate",
            &input,
            "--forward",
            forward,
            "--world",
            world,
            "--npose",
            "auto",
            "-o",
            cal,
        ]);
        assert!(o.status.success(), "{}", text(&o));
        let said = text(&o);
        let found = said
            .lines()
            .find_map(|l| l.strip_prefix("note: N-pose auto: "))
            .unwrap_or_else(|| panic!("no note: {said}"));
        let span = found.split_whitespace().next().expect("START:END");
        let (a, b) = span.split_once(':').expect("START:END");
        let (a, b): (f64, f64) = (a.parse().expect("a time"), b.parse().expect("a time"));
        let t0 = mimu_calib::formats::open::open(
            Path::new(&input),
            &mimu_calib::formats::open::OpenOptions::default(),
        )
        .map_or(0.0, |r| r.frames[0].0);
        assert!(
            a - t0 >= 0.0 && b - t0 <= standing_s && b - a >= 1.0,
            "{input}: {found}"
        );
    }
    // a sensor that never stops: named, with what to do
    let csv = dir.join("turning.csv");
    let mut text_csv = String::from("t_s,sensor,w,x,y,z\n");
    for k in 0..300 {
        let t = f64::from(k) * 0.01;
        let (s, c) = (0.15 * t).sin_cos();
        text_csv += &format!("{t},pelvis,1,0,0,0\n{t},thorax,{c},0,0,{s}\n");
    }
    std::fs::write(&csv, text_csv).expect("written");
    let o = mimu(&[
        "calibrate",
        csv.to_str().expect("utf-8"),
        "--forward",
        "+x",
        "--npose",
        "auto",
        "-o",
        cal,
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("\"thorax\" moved") && text(&o).contains("--npose START:END"),
        "{}",
        text(&o)
    );
}

/// `mimu calibrate WALK --method functional -o cal.json` (issue 20): a
/// person who only walks gets a calibration with no flag but the world
/// (the N-pose found by itself, no --forward, no T-pose); on OpenSense's
/// walk the knees' ab/adduction over walking is lower than the static
/// method's (a better flexion axis means less crosstalk), and knee
/// flexion is the same within a degree RMS.
#[test]
fn calibrate_functional_needs_no_flag_but_the_world_and_lowers_the_knees_crosstalk() {
    let dir = scratch("functional");
    let walk = data("opensense_walk");
    let path = |n: &str| dir.join(n).to_str().expect("utf-8").to_string();
    let o = mimu(&[
        "calibrate",
        &walk,
        "--method",
        "functional",
        "-o",
        &path("f.json"),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let said = text(&o);
    assert!(said.contains("note: N-pose auto: "), "{said}");
    assert!(
        said.contains("hinge femur_r_imu -> tibia_r_imu (knee)")
            && said.contains("hinge femur_l_imu -> tibia_l_imu (knee)"),
        "{said}"
    );
    let o = mimu(&[
        "calibrate",
        &walk,
        "--forward",
        "+z",
        "--npose",
        "auto",
        "-o",
        &path("s.json"),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    // every column's RMS over walking (from 3 s), by name
    let angles = |cal: &str, out: &str| -> std::collections::BTreeMap<String, f64> {
        let o = mimu(&["angles", &path(cal), &walk, "-o", &path(out)]);
        assert!(o.status.success(), "{}", text(&o));
        let table = std::fs::read_to_string(path(out)).expect("written");
        let (names, rows) = numeric_table(&table, ',');
        let mut sums = vec![(0.0, 0usize); names.len()];
        for v in rows {
            if v[0] < 3.0 {
                continue;
            }
            for (s, x) in sums.iter_mut().zip(&v) {
                s.0 += x * x;
                s.1 += 1;
            }
        }
        names
            .into_iter()
            .zip(sums)
            .map(|(n, (s, k))| (n, (s / k.max(1) as f64).sqrt()))
            .collect()
    };
    let (f, s) = (angles("f.json", "f.csv"), angles("s.json", "s.csv"));
    for side in ["r", "l"] {
        let ab = format!("{side}_knee_abduction_deg");
        let flex = format!("{side}_knee_flexion_deg");
        eprintln!(
            "{ab}: functional {:.2} RMS, static {:.2}; {flex}: {:.2} and {:.2}",
            f[&ab], s[&ab], f[&flex], s[&flex]
        );
        assert!(f[&ab] < s[&ab], "{ab}: {:.2} against {:.2}", f[&ab], s[&ab]);
        assert!((f[&flex] - s[&flex]).abs() < 1.0, "{flex}");
    }
    // against OpenSim's own IMU inverse kinematics of the trial (a peer's
    // answer, tools/opensim_ik.py): knee flexion within 3 deg RMS over
    // walking, correlation at least 0.9, both sides
    let ik = std::fs::read_to_string(Path::new(&walk).join("opensim_ik_knee_hip.csv"))
        .expect("the reference");
    let table = std::fs::read_to_string(path("f.csv")).expect("written");
    let (header, ours) = numeric_table(&table, ',');
    let (_, theirs) = numeric_table(&ik, ',');
    let t0 = ours[0][0];
    for (side, col) in [("r", 1), ("l", 2)] {
        let k = header
            .iter()
            .position(|h| *h == format!("{side}_knee_flexion_deg"))
            .expect("a knee column");
        // the same frames: both tables have one row per frame of the trial
        let pairs: Vec<(f64, f64)> = ours
            .iter()
            .zip(&theirs)
            .filter(|(a, _)| a[0] - t0 >= 3.0)
            .map(|(a, b)| (a[k], b[col]))
            .collect();
        let (rms, r) = rms_and_correlation(&pairs);
        eprintln!("{side} knee flexion against OpenSim's IK: {rms:.2} deg RMS, r {r:.3}");
        assert!(
            ours.len() == theirs.len() && rms <= 3.0 && r >= 0.9,
            "{side}: {rms:.2}, {r:.3}"
        );
    }
    // --motion is the functional method's
    let o = mimu(&[
        "calibrate",
        &walk,
        "--forward",
        "+z",
        "--motion",
        "3:20",
        "-o",
        &path("x.json"),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}

/// Stillness a person can set (issue 21, item 3): a recording whose thorax
/// wobbles through the first second is refused with what to try (a still
/// window found in it, a limit that accepts the spread, the sensors to
/// hold), never "record again"; each suggestion works.
#[test]
fn a_recording_that_moved_says_what_to_try_and_each_try_works() {
    let dir = scratch("still");
    let csv = dir.join("wobble.csv");
    let mut text_csv = String::from("t_s,sensor,w,x,y,z\n");
    for k in 0..300 {
        let t = f64::from(k) * 0.01;
        let a = if t < 1.0 {
            0.1 * (std::f64::consts::TAU * 2.0 * t).sin()
        } else {
            0.0
        };
        text_csv += &format!(
            "{t:.2},pelvis,1,0,0,0\n{t:.2},thorax,{},{},0,0\n",
            (a / 2.0).cos(),
            (a / 2.0).sin()
        );
    }
    std::fs::write(&csv, text_csv).expect("written");
    let csv = csv.to_str().expect("utf-8").to_string();
    let cal = dir.join("cal.json");
    let cal = cal.to_str().expect("utf-8");
    let run = |extra: &[&str]| {
        let mut args = vec!["calibrate", csv.as_str(), "--forward", "+x", "-o", cal];
        args.extend_from_slice(extra);
        mimu(&args)
    };
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let said = text(&o);
    assert!(
        said.contains("\"thorax\" moved during the N-pose (0.00:1.00 s)")
            && !said.contains("again"),
        "{said}"
    );
    for suggestion in ["--npose 0.99:2.99", "--still-limit 5", "--still pelvis"] {
        assert!(said.contains(suggestion), "{suggestion}: {said}");
    }
    for (flag, value) in [
        ("--npose", "0.99:2.99"),
        ("--still-limit", "5"),
        ("--still", "pelvis"),
    ] {
        let o = run(&[flag, value]);
        assert!(o.status.success(), "{flag} {value}: {}", text(&o));
    }
    // held or not, a moving sensor is still in the report
    let o = run(&["--still", "pelvis"]);
    assert!(text(&o).contains("thorax moved a little"), "{}", text(&o));
    // a name that is no sensor, a limit that is no limit
    let o = run(&["--still", "nobody"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("no sensor \"nobody\""), "{}", text(&o));
    let o = run(&["--still-limit", "-1"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}

/// `mimu angles ... --names opensim` (issue 21, item 1): on OpenSense's
/// walk every column but `time` is a coordinate of OpenSim's Rajagopal 2015
/// model (read from the model file); over walking, hip flexion, knee angle
/// and ankle angle are within 5 deg RMS of OpenSim's own IK with
/// correlation at least 0.9 on both sides, and hip adduction correlates
/// positively with OpenSim's.
#[test]
fn angles_named_for_opensim_are_the_models_coordinates_and_follow_its_ik() {
    let dir = scratch("names_opensim");
    let walk = data("opensense_walk");
    let path = |n: &str| dir.join(n).to_str().expect("utf-8").to_string();
    let o = mimu(&[
        "calibrate",
        &walk,
        "--forward",
        "+z",
        "--npose",
        "auto",
        "-o",
        &path("cal.json"),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let o = mimu(&[
        "angles",
        &path("cal.json"),
        &walk,
        "--names",
        "opensim",
        "-o",
        &path("a.mot"),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let model =
        std::fs::read_to_string(Path::new(&walk).join("Rajagopal_2015.osim")).expect("the model");
    let coordinates: Vec<&str> = model
        .split("<Coordinate name=\"")
        .skip(1)
        .filter_map(|s| s.split('"').next())
        .collect();
    assert!(coordinates.len() > 30, "{coordinates:?}");
    let mot = std::fs::read_to_string(path("a.mot")).expect("written");
    let body = mot.split("endheader\n").nth(1).expect("a header");
    let (header, ours) = numeric_table(body, '\t');
    assert_eq!(header[0], "time");
    for c in &header[1..] {
        assert!(
            coordinates.contains(&c.as_str()),
            "{c} is no coordinate of the model"
        );
    }
    let ik = std::fs::read_to_string(Path::new(&walk).join("opensim_ik_knee_hip.csv"))
        .expect("the reference");
    let (ik_header, theirs) = numeric_table(&ik, ',');
    assert_eq!(ours.len(), theirs.len());
    let t0 = ours[0][0];
    let compare = |name: &str| -> (f64, f64) {
        let a = header.iter().position(|h| *h == name).expect("ours");
        let b = ik_header.iter().position(|h| *h == name).expect("theirs");
        let pairs: Vec<(f64, f64)> = ours
            .iter()
            .zip(&theirs)
            .filter(|(x, _)| x[0] - t0 >= 3.0)
            .map(|(x, y)| (x[a], y[b]))
            .collect();
        rms_and_correlation(&pairs)
    };
    for side in ["r", "l"] {
        for c in ["hip_flexion", "knee_angle", "ankle_angle"] {
            let name = format!("{c}_{side}");
            let (rms, r) = compare(&name);
            eprintln!("{name}: {rms:.2} deg RMS against OpenSim's IK, r {r:.3}");
            assert!(rms <= 5.0 && r >= 0.9, "{name}: {rms:.2}, {r:.3}");
        }
        let name = format!("hip_adduction_{side}");
        let (rms, r) = compare(&name);
        eprintln!("{name}: {rms:.2} deg RMS against OpenSim's IK, r {r:.3}");
        assert!(r > 0.0, "{name}: {r:.3}");
    }
}

/// The RMS difference of `(ours, theirs)` pairs and their correlation.
fn rms_and_correlation(pairs: &[(f64, f64)]) -> (f64, f64) {
    let n = pairs.len() as f64;
    let rms = (pairs.iter().map(|(a, b)| (a - b) * (a - b)).sum::<f64>() / n).sqrt();
    let (ma, mb) = (
        pairs.iter().map(|p| p.0).sum::<f64>() / n,
        pairs.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let cov: f64 = pairs.iter().map(|(a, b)| (a - ma) * (b - mb)).sum();
    let va: f64 = pairs.iter().map(|(a, _)| (a - ma) * (a - ma)).sum();
    let vb: f64 = pairs.iter().map(|(_, b)| (b - mb) * (b - mb)).sum();
    (rms, cov / (va * vb).sqrt())
}

/// A table of numbers with a header line (CSV with `sep` ',', a `.mot`'s
/// body with '\t'): its column names and its rows.
pub(crate) fn numeric_table(text: &str, sep: char) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("a header")
        .split(sep)
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(sep).map(|x| x.parse().expect("a number")).collect())
        .collect();
    (header, rows)
}
