//! What `mimu live` takes.

use std::path::PathBuf;

use mimu_calib::joints::ShoulderSequence;
use mimu_calib::pipeline::Heading;

use crate::calibrated::named;

/// What `mimu live` takes.
#[derive(clap::Args)]
pub struct LiveArgs {
    /// Ten simulated boards on loopback, worn by a simulated person who
    /// does what the prompts say (no hardware).
    #[arg(long)]
    pub simulate: Option<usize>,
    /// With --simulate: the simulated sensors' IMUs. With --protocol
    /// slimevr, the trackers', 6-axis (no magnetometer: each boots in a
    /// heading of its own, up to 180 deg from the others, and drifts by up
    /// to 0.4 deg/s, as most SlimeVR sets) or 9-axis (one shared heading)
    /// [default: 6 with --heading joints, else 9]. With the crate's boards,
    /// they then send raw samples (wire kind 5, f32; a gyroscope bias of
    /// 0.5 deg/s), fused on the host by VQF,
    /// 9-axis with the magnetometer or 6-axis without [default: the
    /// BNO055's own orientations]
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(["6", "9"]))]
    pub simulate_axes: Option<String>,
    /// The address to listen on for boards (real boards on the network
    /// need 0.0.0.0).
    #[arg(long, default_value = "127.0.0.1")]
    pub bind: String,
    /// The UDP port for boards (default: the paper's 5555; SlimeVR's 6969
    /// with --protocol slimevr).
    #[arg(long)]
    pub port: Option<u16>,
    /// Record to FILE (and the phases to FILE.phases.csv) as frames
    /// arrive: from the start, or with --web from the Record button.
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Authenticate every packet with the pre-shared key in FILE (at least
    /// 16 raw bytes).
    #[arg(long)]
    pub key: Option<PathBuf>,
    /// Serve the live page at ADDR (such as 127.0.0.1:8080; port 0 picks a
    /// free one): the body in 3D, the boards, the buttons, the angles.
    #[arg(long)]
    pub web: Option<String>,
    /// Which board is on which segment: a CSV file of `id,segment` lines
    /// (a header line and `#` comments allowed), one board on each of the
    /// ten-link model's segments (pelvis, thorax, r_upper_arm, r_forearm,
    /// l_upper_arm, l_forearm, r_thigh, r_shank, l_thigh, l_shank).
    /// Default: boards 0 to 9 on those segments, in that order (the
    /// simulator's ten with --simulate).
    #[arg(long)]
    pub boards: Option<PathBuf>,
    /// What the boards speak: the crate's own wire format (`mimu`), or
    /// SlimeVR's tracker protocol (`slimevr`: SlimeVR trackers as they
    /// are, on SlimeVR's port 6969 unless --port says).
    #[arg(long, value_enum, default_value = "mimu")]
    pub protocol: WireProtocol,
    /// With --protocol slimevr: which tracker IMU is on which segment, a
    /// CSV file of `mac,sensor_id,segment` lines (such as
    /// `aa:bb:cc:00:00:01,0,pelvis`; a header line and `#` comments
    /// allowed), one IMU on each of the ten-link model's segments. Only
    /// these trackers are answered.
    #[arg(long)]
    pub trackers: Option<PathBuf>,
    /// With --protocol slimevr: answer every tracker for SECONDS, then
    /// print one line per IMU heard (MAC, sensor id, IMU type, firmware,
    /// packets/s, 6- or 9-axis), as a --trackers file with `?` for the
    /// segment, and exit.
    #[arg(long, value_name = "SECONDS")]
    pub discover: Option<f64>,
    /// The sensors' headings: as-is, or through the joints (6-axis
    /// trackers, each with a heading of its own that drifts: estimated
    /// from the joint centres' accelerations and taken out, live). Needs
    /// the IMUs' accelerations: SlimeVR trackers, or the crate's boards
    /// sending raw samples (its boards of orientations send none). With --simulate, the simulated trackers run
    /// 6-axis, each heading drifting by up to 0.4 deg/s. [default: joints
    /// where trackers report 6-axis orientations or the calibration says
    /// its sensors each have their own heading (said when calibrated),
    /// else as-is]
    #[arg(long, value_parser = named::<Heading>(&Heading::NAMES))]
    pub heading: Option<Heading>,
    /// The shoulders' sequence for the angles shown: isb (elevation; its
    /// plane and rotation lock with the arm hanging), xzy (flexion and
    /// abduction, defined with the arm hanging) or zxy (OpenSim's).
    #[arg(long, default_value = "isb", value_parser = named::<ShoulderSequence>(&ShoulderSequence::NAMES))]
    pub shoulder: ShoulderSequence,
    /// The calibration method: functional (the N-pose, then walk on the
    /// spot while the page's bars fill: each knee's and elbow's hinge axis
    /// gives its segments' heading; no T-pose, no shared heading needed),
    /// robust (the N-pose and the T-pose, averaged and checked), paper
    /// (the paper's, from single samples) or static (the N-pose only;
    /// --forward). [default: functional where trackers report 6-axis
    /// orientations, else robust, going on with the functional method's
    /// motion if the arms' headings then disagree; said when chosen]
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(mimu_calib::Method::NAMES))]
    pub method: Option<String>,
    /// For --method static: which axis of the pelvis's sensor points
    /// forward: +x, -x, +y, -y, +z or -z.
    #[arg(long, allow_hyphen_values = true)]
    pub forward: Option<String>,
    /// Send the pose over the VMC protocol to the marionette at HOST:PORT
    /// (VSeeFace, VMagicMirror, Warudo, Virtual Motion Capture, the engine
    /// plug-ins; the port 39539 where left out): every calibrated frame,
    /// and the calibration state before.
    #[arg(long, value_name = "HOST:PORT")]
    pub vmc: Option<String>,
}

/// What the boards speak.
#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
pub enum WireProtocol {
    /// The crate's own wire format (version 2, optional key).
    Mimu,
    /// SlimeVR's tracker protocol.
    Slimevr,
}
