//! Raw samples through the program (issue 33, part 2): `--orientation`
//! on the subcommands, its default said by its name, `convert` writing
//! the fused orientations with the raw groups kept, and the x-IMU3 log
//! calibrated from its raw samples, 9D and (through the own-heading path)
//! 6D.

#![cfg(feature = "cli")]

use crate::program::{data, mimu, one_at_a_time, scratch, text};

const BROAD: &str = "broad/30_disturbed_stationary_magnet_C_25s.csv";

/// `mimu convert` of raw samples only: by default `vqf9d`, said on
/// stderr by that name; `--orientation vqf6d` changes the orientations
/// but not the raw groups; `recorded` is refused (exit 1) by name; an
/// unknown source is a usage error (exit 2) listing the three.
#[test]
fn convert_fuses_raw_samples_saying_the_default_by_its_name() {
    // both cores busy (a debug build's filter): not beside a real-time test
    let _alone = one_at_a_time();
    let dir = scratch("raw_convert");
    let nine = dir.join("nine.csv");
    let o = mimu(&["convert", &data(BROAD), nine.to_str().expect("utf-8")]);
    assert!(o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("note: orientation: vqf9d (the default"),
        "{err}"
    );
    let written = std::fs::read_to_string(&nine).expect("written");
    let input = std::fs::read_to_string(data(BROAD)).expect("the excerpt");
    assert!(written.starts_with("t_s,sensor,w,x,y,z,ax,ay,az,gx,gy,gz,mx,my,mz\n"));
    assert_eq!(
        written.lines().count(),
        input.lines().count(),
        "one row per input sample"
    );
    let six = dir.join("six.csv");
    let o = mimu(&[
        "convert",
        &data(BROAD),
        six.to_str().expect("utf-8"),
        "--orientation",
        "vqf6d",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(!String::from_utf8_lossy(&o.stderr).contains("the default"));
    let six = std::fs::read_to_string(&six).expect("written");
    let raw = |t: &str| -> Vec<String> {
        t.lines()
            .map(|l| l.split(',').skip(6).collect::<Vec<_>>().join(","))
            .collect()
    };
    assert_eq!(raw(&six), raw(&written), "the raw groups are kept as read");
    assert_ne!(six, written, "6D's orientations are not 9D's");
    let o = mimu(&[
        "convert",
        &data(BROAD),
        "x.csv",
        "--orientation",
        "recorded",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("no recorded orientations"),
        "{}",
        text(&o)
    );
    let o = mimu(&[
        "convert",
        &data(BROAD),
        "x.csv",
        "--orientation",
        "madgwick",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("recorded, vqf6d, vqf9d"), "{}", text(&o));
}

/// `mimu calibrate` on x-io's log from its raw samples: `vqf9d` and
/// `vqf6d` both calibrate, the 6D one saying its sensors' headings are
/// their own (the own-heading path); `mimu angles` takes the same flag.
#[test]
fn the_ximu3_log_calibrates_from_its_raw_samples_9d_and_6d() {
    let _alone = one_at_a_time();
    let dir = scratch("raw_ximu3");
    let log = data("ximu3/whole_log");
    for source in ["vqf9d", "vqf6d"] {
        let cal = dir.join(format!("{source}.json"));
        let cal = cal.to_str().expect("utf-8");
        let o = mimu(&[
            "calibrate",
            &log,
            "--orientation",
            source,
            "--method",
            "functional",
            "--npose",
            "0:1.2",
            "-o",
            cal,
        ]);
        assert!(o.status.success(), "{source}: {}", text(&o));
        let said = text(&o);
        assert!(
            said.contains(&format!("orientations from VQF ({source}")),
            "{said}"
        );
        assert_eq!(
            said.contains("sensor headings: own (6-axis)"),
            source == "vqf6d",
            "{said}"
        );
        let mot = dir.join(format!("{source}.mot"));
        let o = mimu(&[
            "angles",
            cal,
            &log,
            "--orientation",
            source,
            "-o",
            mot.to_str().expect("utf-8"),
        ]);
        assert!(o.status.success(), "{source}: {}", text(&o));
    }
}
