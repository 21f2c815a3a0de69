//! Calibration of wearable orientation sensors (IMU/MIMU) to the body
//! segments they are strapped to, and the formulas that turn every later
//! reading into segment orientations.
//!
//! The method is that of Podoprosvetov, Aliseychik, Orlov and Rebrik,
//! *Calibration Algorithm for MIMU Sensors Group* (Lomonosov Moscow State
//! University): the person stands in an N-pose (arms down), then a T-pose
//! (arms out sideways); the arm's rotation between the two gives the body's
//! forward axis, the world's vertical gives up, and every sensor's fixed
//! rotation to its segment follows from the N-pose readings. Every formula
//! is one pure function in [`formulas`], named after its number in the
//! paper; [`paper_calibration`] runs them all from single samples.
//! [`Calibrator`] records whole sessions and finishes them with the paper's
//! method or with what the paper lists as future work and more
//! ([`Method::Robust`]: averaged still windows, stillness checks, trunk
//! compensation, an axis fitted to the whole raise, both arms), or from a
//! known axis of the reference sensor ([`Method::Static`]), or from the
//! knees' and elbows' hinge axes in any motion after the N-pose, with no
//! T-pose and no axis to name ([`Method::Functional`]), and says in a
//! [`CalibrationReport`] what to redo.
//!
//! ```
//! use mimu_calib::{CalibrationOptions, Method};
//! use mimu_calib::sim::{Session, SessionConfig};
//!
//! // A simulated ten-sensor session with known truth (feature `sim`);
//! // `Calibrator` shows how to feed one from real sensors.
//! let session = Session::generate(&SessionConfig { noise_deg: 0.5, ..SessionConfig::default() });
//! let calibrator = session.calibrator(CalibrationOptions::default())?;
//! let calibration = calibrator.finish(Method::Robust)?;
//! println!("{}", calibration.report());
//! # Ok::<(), mimu_calib::Error>(())
//! ```
//!
//! The paper's pipeline, formula by formula:
//!
//! ```
//! use mimu_calib::{PaperArm, PaperOptions, Side, Vec3, paper_calibration};
//! use mimu_calib::formulas::{body_in_global, segment_in_body, segment_in_global};
//! use mimu_calib::sim::{Session, SessionConfig, R_UPPER_ARM, PELVIS, R_THIGH};
//!
//! let session = Session::generate(&SessionConfig::default());
//! let n_frame = session.frame(session.phases.npose.start);
//! let t_frame = session.frame(session.phases.tpose.start);
//!
//! let arm = PaperArm { sensor: R_UPPER_ARM, side: Side::Right, glob_from_arm_t: t_frame[R_UPPER_ARM] };
//! let cal = paper_calibration(Vec3::Y, arm, n_frame, None, &PaperOptions::default())?;
//!
//! // Any later frame: the thigh's orientation relative to the body, (3.11)-(3.13).
//! let frame = session.frame(session.n_frames() - 1);
//! let glob_from_body = body_in_global(frame[PELVIS], cal.body_from_sensor[PELVIS]);
//! let glob_from_thigh = segment_in_global(frame[R_THIGH], cal.seg_from_sensor[R_THIGH]);
//! let body_from_thigh = segment_in_body(glob_from_body, glob_from_thigh);
//! # let _ = body_from_thigh;
//! # Ok::<(), mimu_calib::Error>(())
//! ```
//!
//! # The pipeline, folder by folder
//!
//! Each folder's module doc says what it is for and what it may use;
//! imports run down this list.
//!
//! | folder | what |
//! |---|---|
//! | `math/` | floating point, the rotation input rule ([`rotation`]), window means ([`average`]), the axis fit ([`axis_fit`]), the eigen solver, resampling by slerp |
//! | `calib/` | the paper's [`formulas`], [`paper_calibration`], the [`Calibrator`], one file per [`Method`] (`calib/method/`), the [`CalibrationReport`], saved calibrations |
//! | `apply/` | the hot loop ([`Calibration::apply`], [`Calibration::apply_batch`]) and its [`simd`] kernels |
//! | `body/` | [`skeleton`]s, joint angles ([`joints`]), worlds ([`world`]) |
//! | `pipeline/` | one frame in, the body out ([`pipeline::Pipeline`]): heading, [`Calibration::apply`], [`Rig::solve`](skeleton::Rig::solve), the angles; what every program runs |
//! | `formats/` | files in and out ([`formats`]) |
//! | `across/` | where the parts meet: the functions that cross them (angles and BVH over frames, calibrating and correcting a recording), the only ones returning the umbrella [`Error`] |
//! | `live/` | boards on the network, clocks, the receiver, the guided session ([`live`]) |
//! | `src/bin/mimu` | the `mimu` program (feature `cli`), a shell over the library |
//!
//! **Errors, by who meets them.** Each folder's error sits beside its code,
//! and each function returns its own folder's: [`Fault`] (`math/`: one
//! value), [`CalibError`] (`calib/`), [`ApplyError`] (`apply/`, allocation-free),
//! [`SkeletonError`](skeleton::SkeletonError) and
//! [`WorldError`](world::WorldError) (`body/`),
//! [`FileError`](formats::FileError) (`formats/`, the `io::Error` kept) and
//! [`LiveError`](live::LiveError) (`live/`); the pipeline's
//! [`PipelineError`](pipeline::PipelineError) says which of its parts
//! refused. [`Error`] is their umbrella:
//! `?` turns any of them into it, with the same text and source; the
//! functions that cross folders (angles and BVH over frames, calibrating
//! and correcting a recording: `src/across/`) return it, as the guided
//! session, the live application and the simulator still do.
//!
//! # Conventions
//!
//! Stated once here; every function links to it.
//!
//! - **Frame names.** `a_from_b` is the rotation that maps a vector's
//!   coordinates in frame `b` to its coordinates in frame `a`:
//!   `v_a = a_from_b * v_b`. Equivalently, it is the orientation of frame
//!   `b` seen from frame `a`. Chains cancel visibly, like the paper's index
//!   rule `aRc = aRb · bRc`: `a_from_c = a_from_b * b_from_c`, and
//!   `b_from_a = a_from_b.inverse()`. Vectors carry their frame too:
//!   `up_glob`, `forward_glob`.
//! - **Quaternions** are Hamilton, unit, scalar `w`, acting on column
//!   vectors: glam's [`Quat`] (`f32`). `q` and `-q` are the same rotation;
//!   every rotation this crate returns is canonical (`w >= 0`, see
//!   [`rotation::canonical`]), and no result depends on the sign of an input.
//! - **Sensors report `glob_from_sensor`**, the sensor's orientation in the
//!   world, as the BNO055, Xsens, x-io and Madgwick-style filters do.
//! - **Frames**: `glob` the world; `body` the person's body frame; `sensor`
//!   a sensor; `seg` a body segment (link); `scene` the body frame as it was
//!   at N-pose, for display ((4.2)).
//! - **The body frame** is x forward, y up, z to the person's right. This is
//!   also ISB's (X anterior, Y superior, Z right), so joint angles follow ISB
//!   without relabelling.
//! - **The world** may be y-up (OpenGL) or z-up (BNO055, Xsens, x-io): every
//!   calibration takes the world's `up_glob`. (4.1) changes a BNO055 world
//!   into OpenGL's.
//! - **Units**: radians inside; degrees at the user-facing edges (options,
//!   reports), always with `_deg` in the name.
//! - **Time** is seconds (`f64`, `_s` in the name) in every file, recording,
//!   angle table, session and report, as the files' own formats have it.
//!   The one exception is the live protocol below the session
//!   ([`live::wire`], [`live::clock`], [`live::receiver`]): boards count
//!   integer microseconds, so the sans-IO receiver takes and gives
//!   microseconds (`_us` in the name) on the host's monotonic clock, and
//!   [`live::receiver::Frame::t_s`] converts at its edge.
//!
//! ```text
//!    the body frame, seen from above        raising the RIGHT arm sideways turns it
//!    (y, up, points at you)                 about -x (backward); the LEFT arm about +x
//!                                           (forward): formula (3.3)
//!              x  forward
//!              ^                                   O                 O
//!              |                                 --+--          -----+-----
//!      left  ( o )----> z  right                /  |  \              |
//!              y  up                              / \               / \
//!                                                N-pose            T-pose
//! ```
//!
//! # The formulas
//!
//! | formula | function | computes |
//! |---|---|---|
//! | (3.1) | [`formulas::arm_rotation`] | the arm's N-to-T rotation in the world, `D = q_a(T) q_a(N)^-1` |
//! | (3.2) | [`formulas::rotation_axis`] | its unit axis and angle |
//! | (3.3) | [`formulas::forward_from_axis`] | the body's forward direction, sign by arm side |
//! | (3.4), (3.5) | [`formulas::project_horizontal`] | the horizontal forward axis `x_b` |
//! | (3.4)–(3.7) | [`formulas::body_frame`] | `glob_from_body` at N-pose |
//! | (3.8), (3.9) | [`formulas::sensor_offset`] | `body_from_sensor` |
//! | (3.10) | [`formulas::segment_offset`] | `seg_from_sensor` |
//! | (3.11) | [`formulas::body_in_global`] | `glob_from_body(C)` from the reference sensor |
//! | (3.12) | [`formulas::segment_in_global`] | `glob_from_seg(C)` |
//! | (3.13) | [`formulas::segment_in_body`] | `body_from_seg(C)`, and `parent_from_child` |
//! | (4.1) | [`formulas::opengl_from_bno055`], [`formulas::bno055_to_opengl`] | BNO055 world to OpenGL world |
//! | (4.2), (4.3) | [`formulas::to_scene`] | heading-normalised orientation for display |
//! | (3.13), parent to child | [`joints`] | ISB joint angles: hip, knee, lumbar, shoulder, elbow |
//! | (4.1), generalised | [`world::convert_orientation`], [`world::World`] | any world to any other, mirrors included |
//! | (3.1)–(3.10) | [`paper_calibration`] | the paper's whole calibration from single samples |
//! | future work 1 | [`average::mean_rotation`], [`average::robust_mean`] | the mean of a still window, its spread |
//! | future work 2, 3 | [`Method::Robust`], [`axis_fit::fit_axis`] | both arms; the axis fitted to the whole motion |
//! | (trunk) | [`formulas::trunk_compensated`] | the trunk's turn removed from an arm reading |
//! | (3.11)–(3.13) | [`Calibration::apply`], [`Calibration::apply_batch`] | the run-time path, checked and allocation-free |
//!
//! # Input checks
//!
//! Every function that returns a [`Result`] checks the quaternions and unit
//! vectors it takes: a NaN or infinite component is [`Fault::NonFinite`], a
//! norm further than [`rotation::NORM_TOLERANCE`] (0.01) from 1 is
//! [`Fault::NotUnit`]; accepted values are normalised. Functions that
//! return a bare value state their preconditions and never panic, whatever
//! they are given.
//!
//! # The hot loop
//!
//! After calibration, every frame goes through (3.11)–(3.13):
//! [`Calibration::apply`] for one live frame into a reusable [`Pose`], and
//! [`Calibration::apply_batch`] for many frames at once.
//!
//! - **Checked**: every sample, with the [input rule](#input-checks) (finite,
//!   norm within 0.01 of 1), as part of the kernel; a bad one is
//!   [`ApplyError::BadSample`] naming its frame and sensor. Lengths are checked
//!   first ([`ApplyError::WrongLength`], [`ApplyError::NotWholeFrames`]).
//! - **Written on error**: `apply` leaves the pose's results as they were;
//!   `apply_batch` has written every frame before the one named, and
//!   nothing of it or after it.
//! - **Results**: normalised (accepted inputs are near-unit, not assumed
//!   unit) and canonical; equal to the pure formulas composed on the
//!   normalised inputs to within 1e-6.
//! - **Allocated**: nothing. [`Calibration::new_pose`] allocates the pose's
//!   buffers once; `apply_batch` uses well under 1 KiB of stack.
//! - **Layouts**: a frame is `&[Quat]`, `glob_from_sensor` of every sensor in
//!   the order the sensors were added; a batch is whole frames back to back
//!   (frame-major: sample `f * n + i` is sensor `i` of frame `f`), and its
//!   output has the same layout. Inside, samples are transposed to one SIMD
//!   vector per quaternion component, multiplied, checked, normalised and
//!   signed in lanes, and transposed back.
//! - **Paths**: the same generic kernel runs on every [`SimdPath`]: 16
//!   lanes of AVX-512, 8 of AVX2 + FMA (both found at run time, through
//!   pulp's safe intrinsics: the crate has no `unsafe`), 4 of SSE2 or NEON
//!   (glam's `Vec4`), or 1 (portable). [`SimdPath::detected`] picks the
//!   path once; [`Calibration::apply_on`] and
//!   [`Calibration::apply_batch_on`] force one. Every path gives the
//!   portable path's results to within rounding and exactly its errors
//!   (tested on every path the machine has).
//!
//! # Features
//!
//! - `std` (default): floating-point math from the standard library.
//! - `libm`: floating-point math from `libm`, for `no_std` targets (the
//!   crate needs `alloc`). One of `std` and `libm` must be on.
//! - `serde`: `Serialize` and `Deserialize` on every public data type.
//! - `json`: [`Calibration::from_json`] and [`Calibration::to_json`], with
//!   the crate's own errors (adds `serde_json`).
//! - `sim`: the seeded session simulator, [`sim`] (needs `std`).
//! - `csv`: recordings streamed to CSV files and read back
//!   ([`formats::recording`]'s CSV), and `formats::open` (needs `std`);
//!   `Recording` itself and the `.sto`, Xsens and x-IMU3 readers need only
//!   `std`.
//! - `auth`: authenticated wire packets (HMAC-SHA-256), [`live::wire::Key`].
//! - `xml`: OpenSense's `myIMUMappings.xml` for Xsens exports,
//!   `formats::xsens::read_imu_mappings` (needs `std`, adds quick-xml).
//! - `fusion`: orientations from raw gyroscope, accelerometer and
//!   magnetometer samples with VQF, [`fusion`] (`vqf-rs`; `no_std`).
//! - `vmc`: poses out over the VMC protocol, [`vmc`] (OSC bundles with
//!   `rosc`; `no_std`).
//! - `cli`: the `mimu` program (command line and live web page: clap,
//!   indicatif, `tiny_http`, ctrlc); the library itself does not use it.
//!
//! # The live system
//!
//! [`live`] holds the sensor boards' wire format, clock synchronisation,
//! the sans-IO receiver, the UDP host and recordings, apart from the math.
#![no_std]
#![cfg_attr(docsrs, feature(doc_cfg))]

#[cfg(not(any(feature = "std", feature = "libm")))]
compile_error!(
    "mimu-calib needs floating-point math: enable the `std` feature (the default) \
     or, for no_std targets, the `libm` feature"
);

extern crate alloc;
#[cfg(feature = "std")]
extern crate std;

mod across;
mod apply;
mod body;
mod calib;
mod error;
pub mod formats;
#[cfg(feature = "fusion")]
#[cfg_attr(docsrs, doc(cfg(feature = "fusion")))]
pub mod fusion;
pub mod live;
mod math;
pub mod pipeline;
#[cfg(feature = "sim")]
#[cfg_attr(docsrs, doc(cfg(feature = "sim")))]
pub mod sim;
#[cfg(feature = "vmc")]
#[cfg_attr(docsrs, doc(cfg(feature = "vmc")))]
pub mod vmc;

pub use apply::simd;
pub use apply::{ApplyError, Pose};
pub use body::{heading, joints, skeleton, world};
pub use calib::formulas;
pub use calib::paper::{PaperArm, PaperCalibration, PaperOptions, paper_calibration};
pub use calib::phase::{Phase, Side};
pub use calib::report::{
    ArmReport, CalibrationReport, HingeProgress, HingeReport, SensorReport, Warning,
};
pub use calib::{
    CalibError, CalibratedSensor, Calibration, CalibrationOptions, Calibrator, FORMAT_VERSION,
    HeadingSource, Hinge, MetaValue, Metadata, Method, MountingHeading, QualityError, Redo, Role,
    SavedError, SensorHeadings, SensorId, SetupError, StillWindow, find_still_window,
};
pub use error::Error;
pub use glam;
pub use glam::{Mat3, Quat, Vec3};
pub use math::names::UnknownName;
pub use math::rotation::Fault;
pub use math::{average, axis_fit, resample, rotation};
pub use simd::SimdPath;

// The README's code blocks are doc tests too.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
