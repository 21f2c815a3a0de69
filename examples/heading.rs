//! The heading through the joints, before and after: a simulated walk of
//! ten minutes whose ten sensors drift about the vertical as 6-axis
//! fusion's do (up to 0.4 deg/s each, and a random walk), its right knee's
//! ab/adduction as the drift leaves it and as `heading::correct_frames`
//! corrects it, against the walk without drift; an SVG plot of it, and the
//! errors of every joint.
//!
//! ```text
//! cargo run --release --example heading                 # writes docs/heading_knee.svg
//! cargo run --release --example heading -- out.svg
//! cargo run --release --example heading -- --knee-csv knee.csv   # for tools/qmt_heading.py
//! ```
//!
//! `--knee-csv FILE` writes, instead of the plot, the same walk in a z-up
//! world: the right thigh's and shank's drifted segment orientations and
//! angular velocities, the true relative heading and this crate's
//! estimate, for a comparison with qmt's `headingCorrection`.

use std::fmt::Write as _;

use mimu_calib::formats::angles::AngleTable;
use mimu_calib::heading::{HeadingOptions, correct_frames};
use mimu_calib::joints::TenLinkAngles;
use mimu_calib::sim::{
    DriftedReadings, HeadingDrift, N_SEGMENTS, SEGMENT_NAMES, Session, SessionConfig,
};
use mimu_calib::skeleton::{Rig, Skeleton};
use mimu_calib::{Calibration, CalibrationOptions, Method, Quat, Vec3};

const W: f32 = 900.0;
const H: f32 = 300.0;
const LEFT: f32 = 60.0;
const TOP: f32 = 20.0;
const BOTTOM: f32 = 40.0;

/// The walk both outputs use: ten minutes with turns, near-hinge knees
/// and 3-DoF hips, calibrated (Robust) before the drift, and its readings
/// drifting up to 0.4 deg/s each with a random walk.
struct Walk {
    session: Session,
    calibration: Calibration,
    rig: Rig,
    drifted: DriftedReadings,
}

fn walk(up_glob: Vec3) -> Result<Walk, Box<dyn std::error::Error>> {
    let session = Session::generate(&SessionConfig {
        seed: 1,
        up_glob,
        movement_s: 600.0,
        walk_turn_deg: 60.0,
        knee_adduction_deg: 4.0,
        hip_adduction_deg: 6.0,
        hip_rotation_deg: 8.0,
        ..SessionConfig::default()
    });
    let calibration = session
        .calibrator(CalibrationOptions::default())?
        .finish(Method::Robust)?;
    let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
    let drifted = session.drifted(&HeadingDrift {
        seed: 1,
        max_rate_deg_s: 0.4,
        random_walk_deg_sqrt_s: 0.05,
        max_offset_deg: 0.0,
    });
    Ok(Walk {
        session,
        calibration,
        rig,
        drifted,
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--knee-csv") {
        let path = args.get(1).ok_or("--knee-csv FILE")?;
        return knee_csv(path);
    }
    let out = args
        .first()
        .cloned()
        .unwrap_or_else(|| "docs/heading_knee.svg".into());
    let Walk {
        session,
        calibration,
        rig,
        drifted,
    } = walk(Vec3::Y)?;
    let frames_of = |readings: &[Quat]| -> Vec<(f64, Vec<Quat>)> {
        readings
            .chunks_exact(N_SEGMENTS)
            .enumerate()
            .map(|(k, f)| (k as f64 / 100.0, f.to_vec()))
            .collect()
    };
    let acc: Vec<_> = (0..session.n_frames())
        .map(|k| session.specific_force(k))
        .collect();
    let clean = frames_of(&session.readings);
    let raw = frames_of(&drifted.readings);
    let started = std::time::Instant::now();
    let corrected = correct_frames(&calibration, &rig, &HeadingOptions::default(), &raw, &acc)?;
    let took = started.elapsed();
    let truth = AngleTable::of_frames::<TenLinkAngles>(&calibration, &rig, &clean)?;
    let before = AngleTable::of_frames::<TenLinkAngles>(&calibration, &rig, &raw)?;
    let after = AngleTable::of_frames::<TenLinkAngles>(&calibration, &rig, &corrected.frames)?;

    println!(
        "10 min of walking, ten sensors drifting up to 0.4 deg/s; corrected offline in {:.0} ms ({:.0}x real time)",
        took.as_secs_f64() * 1e3,
        600.0 / took.as_secs_f64()
    );
    println!("RMS error over minutes 1-10, degrees (against the walk without drift):");
    println!("| angle | uncorrected | corrected |");
    println!("|---|---:|---:|");
    for (c, name) in truth.columns.iter().enumerate() {
        let rms = |table: &AngleTable| {
            let (mut s, mut n) = (0.0_f64, 0.0_f64);
            for ((t, x), (_, y)) in table.rows.iter().zip(&truth.rows) {
                if *t >= 60.0 {
                    let mut d = f64::from(x[c] - y[c]);
                    d -= 360.0 * (d / 360.0).round();
                    s += d * d;
                    n += 1.0;
                }
            }
            (s / n).sqrt()
        };
        println!(
            "| {} | {:.1} | {:.2} |",
            name.trim_end_matches("_deg"),
            rms(&before),
            rms(&after)
        );
    }

    let column = truth
        .columns
        .iter()
        .position(|c| c == "r_knee_abduction_deg")
        .ok_or("no right knee")?;
    let series = |table: &AngleTable| -> Vec<(f64, f32)> {
        table
            .rows
            .iter()
            .step_by(50)
            .map(|(t, v)| (*t, v[column]))
            .collect()
    };
    let svg = plot(&[
        (series(&before), "#c0392b", "uncorrected"),
        (series(&truth), "#7f8c8d", "without drift"),
        (series(&after), "#2471a3", "corrected through the joints"),
    ])?;
    std::fs::write(&out, svg)?;
    println!("the right knee's ab/adduction, before and after: {out}");
    Ok(())
}

/// One line of the plot: `(t_s, degrees)` points, its colour, its label.
type Line<'a> = (Vec<(f64, f32)>, &'a str, &'a str);

/// A line plot of ab/adduction (degrees) against time (seconds).
fn plot(lines: &[Line<'_>]) -> Result<String, std::fmt::Error> {
    let t_end = lines
        .iter()
        .flat_map(|l| l.0.last().map(|p| p.0))
        .fold(1.0_f64, f64::max);
    let (lo, hi) = lines
        .iter()
        .flat_map(|l| l.0.iter().map(|p| p.1))
        .fold((-5.0_f32, 5.0_f32), |(a, b), v| (a.min(v), b.max(v)));
    let (lo, hi) = ((lo / 10.0).floor() * 10.0, (hi / 10.0).ceil() * 10.0);
    #[allow(clippy::cast_possible_truncation)]
    let x = |t: f64| LEFT + (W - LEFT - 20.0) * (t / t_end) as f32;
    let y = |v: f32| TOP + (H - TOP - BOTTOM) * (hi - v) / (hi - lo);
    let mut s = String::new();
    writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">"#
    )?;
    writeln!(s, r##"<rect width="{W}" height="{H}" fill="#ffffff"/>"##)?;
    let mut v = lo;
    while v <= hi {
        writeln!(
            s,
            r##"<line x1="{LEFT}" x2="{}" y1="{y0}" y2="{y0}" stroke="#e5e5e5"/><text x="{}" y="{}" text-anchor="end">{v}</text>"##,
            W - 20.0,
            LEFT - 6.0,
            y(v) + 4.0,
            y0 = y(v)
        )?;
        v += 10.0;
    }
    for minute in 0..=10 {
        let t = f64::from(minute) * 60.0;
        if t <= t_end {
            writeln!(
                s,
                r#"<text x="{}" y="{}" text-anchor="middle">{minute}</text>"#,
                x(t),
                H - BOTTOM + 16.0
            )?;
        }
    }
    writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">minutes</text>"#,
        (LEFT + W) / 2.0,
        H - 6.0
    )?;
    writeln!(
        s,
        r#"<text x="14" y="{}" transform="rotate(-90 14 {})" text-anchor="middle">right knee ab/adduction, deg</text>"#,
        (TOP + H - BOTTOM) / 2.0,
        (TOP + H - BOTTOM) / 2.0
    )?;
    for (k, (points, colour, label)) in lines.iter().enumerate() {
        let d: Vec<String> = points
            .iter()
            .map(|(t, v)| format!("{:.1},{:.1}", x(*t), y(*v)))
            .collect();
        writeln!(
            s,
            r#"<polyline fill="none" stroke="{colour}" stroke-width="1" points="{}"/>"#,
            d.join(" ")
        )?;
        #[allow(clippy::cast_precision_loss)]
        let ly = TOP + 14.0 + 16.0 * k as f32;
        writeln!(
            s,
            r#"<line x1="{}" x2="{}" y1="{ly}" y2="{ly}" stroke="{colour}" stroke-width="2"/><text x="{}" y="{}">{label}</text>"#,
            LEFT + 10.0,
            LEFT + 30.0,
            LEFT + 36.0,
            ly + 4.0
        )?;
    }
    writeln!(s, "</svg>")?;
    Ok(s)
}

/// The right knee's data for `tools/qmt_heading.py` (see the top).
fn knee_csv(path: &str) -> Result<(), Box<dyn std::error::Error>> {
    use mimu_calib::sim::{R_SHANK, R_THIGH};
    let Walk {
        session,
        calibration,
        rig,
        drifted,
    } = walk(Vec3::Z)?;
    let frames: Vec<(f64, Vec<Quat>)> = drifted
        .readings
        .chunks_exact(N_SEGMENTS)
        .enumerate()
        .map(|(k, f)| (k as f64 / 100.0, f.to_vec()))
        .collect();
    let acc: Vec<_> = (0..session.n_frames())
        .map(|k| session.specific_force(k))
        .collect();
    let corrected = correct_frames(
        &calibration,
        &rig,
        &HeadingOptions::default(),
        &frames,
        &acc,
    )?;
    let mut pose = calibration.new_pose();
    let mut segs: Vec<[Quat; 2]> = Vec::with_capacity(frames.len());
    for (_, f) in &frames {
        calibration.apply(f, &mut pose)?;
        let all = pose.glob_from_seg_all();
        segs.push([all[R_THIGH], all[R_SHANK]]);
    }
    // angular velocity in the segment's frame, from neighbouring frames
    let gyr = |k: usize, i: usize| -> Vec3 {
        let (a, b) = (k.saturating_sub(1), (k + 1).min(segs.len() - 1));
        let d = segs[a][i].conjugate() * segs[b][i];
        let d = if d.w < 0.0 { -d } else { d };
        #[allow(clippy::cast_precision_loss)]
        let dt = (b - a) as f32 / 100.0;
        d.to_scaled_axis() / dt
    };
    let mut text = String::from(
        "t_s,thigh_w,thigh_x,thigh_y,thigh_z,shank_w,shank_x,shank_y,shank_z,gyr_thigh_x,gyr_thigh_y,gyr_thigh_z,gyr_shank_x,gyr_shank_y,gyr_shank_z,true_delta_deg,mimu_delta_deg\n",
    );
    for (k, (t, _)) in frames.iter().enumerate() {
        let [th, sh] = segs[k];
        let (gt, gs) = (gyr(k, 0), gyr(k, 1));
        let truth = drifted.delta_deg[k * N_SEGMENTS + R_SHANK]
            - drifted.delta_deg[k * N_SEGMENTS + R_THIGH];
        let ours = corrected.delta_deg[k * N_SEGMENTS + R_SHANK]
            - corrected.delta_deg[k * N_SEGMENTS + R_THIGH];
        writeln!(
            text,
            "{t:.2},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{truth},{ours}",
            th.w, th.x, th.y, th.z, sh.w, sh.x, sh.y, sh.z, gt.x, gt.y, gt.z, gs.x, gs.y, gs.z
        )?;
    }
    std::fs::write(path, text)?;
    println!(
        "{} frames of the right knee written to {path}",
        frames.len()
    );
    Ok(())
}
