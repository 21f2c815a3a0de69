//! Xsens MVN's names and export, and the shoulder's sequences, through the
//! program (issue 21, items 2 and 4): a simulated session written as MVNX
//! by the tests calibrates without `--map` (MVN's names are known), with a
//! stillness limit and with only the trunk and arms held still; its elbow
//! flexion follows the truth; X-Z-Y shoulders have no NaN, no jump, and no
//! lock where ISB's Y-X-Y is locked.

use std::path::Path;

use crate::common::mvnx_of_session;
use crate::program::{mimu, numeric_table, text};
use mimu_calib::formats::mvnx::write_mvnx;
use mimu_calib::joints::elbow_angles;
use mimu_calib::sim::{Mounting, Session, SessionConfig};
use mimu_calib::{Quat, Side, Vec3};

fn table(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    numeric_table(&std::fs::read_to_string(path).expect("written"), ',')
}

#[test]
fn an_mvnx_with_mvns_names_calibrates_without_a_map_and_its_elbows_follow_the_truth() {
    let dir = std::env::temp_dir().join(format!("mimu-cli-{}-mvn", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = |n: &str| dir.join(n).to_str().expect("utf-8").to_string();
    // every sensor's -z forward (as the MVN recording's pelvis sensor),
    // turned about it; MVN's z-up world; a fidgeting left hand is the
    // stillness flags' business, not this test's
    let mounting = Quat::from_rotation_y(-90f32.to_radians()) * Quat::from_rotation_z(0.5);
    let session = Session::generate(&SessionConfig {
        up_glob: Vec3::Z,
        mounting: Mounting::Fixed(mounting),
        rate_hz: 60.0,
        movement_s: 8.0,
        noise_deg: 0.3,
        ..SessionConfig::default()
    });
    let mut xml = String::new();
    write_mvnx(&mut xml, &mvnx_of_session(&session)).expect("writes");
    std::fs::write(path("s.mvnx"), xml).expect("written");
    let npose = format!("0.2:{:.2}", session.phases.npose.end as f64 / 60.0 - 0.2);
    let held = "Pelvis,T8,RightUpperArm,LeftUpperArm,RightForeArm,LeftForeArm";
    let recording = path("s.mvnx");
    for (flags, cal) in [
        (vec!["--still-limit", "5"], "a.json"),
        (vec!["--still", held], "b.json"),
    ] {
        let mut args = vec![
            "calibrate",
            &recording,
            "--method",
            "static",
            "--forward",
            "-z",
            "--npose",
            &npose,
            "-o",
        ];
        let out = path(cal);
        args.push(&out);
        args.extend(flags.iter().copied());
        let o = mimu(&args);
        assert!(o.status.success(), "{flags:?}: {}", text(&o));
        assert!(text(&o).contains("Xsens MVN export"), "{}", text(&o));
    }
    for shoulder in ["isb", "xzy"] {
        let out = path(&format!("{shoulder}.csv"));
        let o = mimu(&[
            "angles",
            &path("a.json"),
            &path("s.mvnx"),
            "--shoulder",
            shoulder,
            "-o",
            &out,
        ]);
        assert!(o.status.success(), "{}", text(&o));
    }
    let (isb_header, isb) = table(&dir.join("isb.csv"));
    let (header, rows) = table(&dir.join("xzy.csv"));
    let col = |h: &[String], name: &str| {
        h.iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("{name} in {h:?}"))
    };
    // the elbows against the truth's segments (which are the body frame at
    // N-pose, so that zero is the N-pose's)
    for (side, upper, fore) in [(Side::Right, 2, 3), (Side::Left, 4, 5)] {
        let name = if side == Side::Right { "r" } else { "l" };
        let c = col(&header, &format!("{name}_elbow_flexion_deg"));
        let n = rows.len() as f64;
        let rms = (rows
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let g = session.truth.glob_from_seg(k);
                let truth = elbow_angles(g[upper].conjugate() * g[fore], side).flexion_deg;
                (r[c] - f64::from(truth)).powi(2)
            })
            .sum::<f64>()
            / n)
            .sqrt();
        eprintln!("{name} elbow flexion: {rms:.2} deg RMS from the truth");
        assert!(rms < 2.0, "{name}: {rms}");
    }
    for name in ["r", "l"] {
        for what in ["flexion", "abduction", "internal_rotation"] {
            let c = col(&header, &format!("{name}_shoulder_xzy_{what}_deg"));
            let step = rows
                .windows(2)
                .map(|w| (w[1][c] - w[0][c]).abs())
                .fold(0.0f64, f64::max);
            assert!(rows.iter().all(|r| r[c].is_finite()));
            assert!(step < 30.0, "{name} {what}: a jump of {step}");
        }
        let lock = col(&header, &format!("{name}_shoulder_near_lock"));
        let isb_lock = col(&isb_header, &format!("{name}_shoulder_near_lock"));
        let locked = |rows: &[Vec<f64>], c: usize| rows.iter().filter(|r| r[c] > 0.5).count();
        eprintln!(
            "{name} shoulder near its lock: ISB {} frames, X-Z-Y {} of {}",
            locked(&isb, isb_lock),
            locked(&rows, lock),
            rows.len()
        );
        assert!(locked(&isb, isb_lock) > 60, "ISB locks in the N-pose");
        assert_eq!(locked(&rows, lock), 0);
    }
    // --names opensim takes no other shoulder
    let o = mimu(&[
        "angles",
        &path("a.json"),
        &path("s.mvnx"),
        "--names",
        "opensim",
        "--shoulder",
        "xzy",
        "-o",
        &path("o.mot"),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("Z-X-Y"), "{}", text(&o));
    std::fs::remove_dir_all(&dir).ok();
}
