//! A recording process killed with SIGKILL in mid-session: its files read
//! back, every frame written more than the flush interval before the kill
//! is there with its exact values, a torn last line is named and dropped,
//! and the phases marked are all there.
//!
//! The test runs itself again as the child (with `MIMU_CRASH_CHILD` set to
//! the file), which records frames in real time until it is killed.

use std::process::Command;
use std::time::{Duration, Instant};

use mimu_calib::formats::recording::{Incomplete, PhaseMark, Recorder, Recording};
use mimu_calib::{Phase, Quat};

const RATE: f64 = 100.0;

/// Frame `k`'s samples: a known value for every sensor.
fn frame(k: u32) -> [Quat; 3] {
    let a = f64::from(k) * 0.01;
    [
        Quat::from_rotation_x(a as f32),
        Quat::from_rotation_y(0.5 * a as f32),
        Quat::from_rotation_z(-(a as f32)),
    ]
}

fn child(path: &str) -> ! {
    let mut rec = Recorder::create(path, &["a", "b", "c"]).expect("files");
    let start = Instant::now();
    for k in 0u32.. {
        let due = Duration::from_secs_f64(f64::from(k) / RATE);
        if let Some(wait) = due.checked_sub(start.elapsed()) {
            std::thread::sleep(wait);
        }
        let t = f64::from(k) / RATE;
        rec.frame(t, &frame(k), &[true; 3]).expect("written");
        if k > 0 && k % 100 == 0 {
            // a phase mark every second
            rec.mark(PhaseMark {
                phase: Some(Phase::NPose),
                start_s: t - 1.0,
                end_s: t,
            })
            .expect("marked");
            println!("marked {t}");
        }
    }
    unreachable!("killed before")
}

#[test]
fn a_recording_killed_with_sigkill_loses_at_most_its_last_half_second() {
    if let Ok(path) = std::env::var("MIMU_CRASH_CHILD") {
        child(&path);
    }
    let dir = std::env::temp_dir().join(format!("mimu-crash-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("session.csv");
    let me = std::env::current_exe().expect("the test binary");
    let mut kid = Command::new(me)
        .args([
            "--exact",
            // the test's name in this binary: its module, then its function
            "crash::a_recording_killed_with_sigkill_loses_at_most_its_last_half_second",
            "--nocapture",
        ])
        .env("MIMU_CRASH_CHILD", &path)
        .stdout(std::process::Stdio::null())
        .spawn()
        .expect("the child");
    // let it record for 2.5 s, then SIGKILL (what Child::kill sends on Unix)
    let started = Instant::now();
    std::thread::sleep(Duration::from_millis(2500));
    kid.kill().expect("killed");
    let elapsed = started.elapsed().as_secs_f64();
    kid.wait().expect("reaped");

    let file = |p: &std::path::Path| std::fs::File::open(p).expect("written");
    let mut rec = Recording::read_samples_with(file(&path), Incomplete::Drop).expect("readable");
    rec.read_phases(file(&Recorder::phases_path(&path)))
        .expect("readable");
    assert_eq!(rec.sensors, ["a", "b", "c"]);
    // every frame kept is exactly as written, in order, from the first
    for (k, (t, f)) in rec.frames.iter().enumerate() {
        let k = u32::try_from(k).expect("small");
        assert!((t - f64::from(k) / RATE).abs() < 1e-9);
        assert_eq!(f.as_slice(), frame(k).as_slice(), "frame {k}");
    }
    // at most the last flush interval (0.5 s) and the process's start-up lost
    let kept_s = rec.frames.len() as f64 / RATE;
    let startup_s = 0.5; // the child's own start, before its first frame
    assert!(
        kept_s >= elapsed - startup_s - Recorder::FLUSH_S - 0.1,
        "{kept_s} s kept of {elapsed} s"
    );
    eprintln!(
        "kept {kept_s} s of {elapsed:.3} s, torn line {:?}, {} marks",
        rec.torn_line,
        rec.phases.len()
    );
    // every mark whose second had passed: one per second of frames kept
    assert!(
        rec.phases.len() + 1 >= rec.frames.len() / 100,
        "{} marks",
        rec.phases.len()
    );
    std::fs::remove_dir_all(&dir).expect("cleaned");
}
