//! Poses out to the programs people animate with, over the VMC protocol
//! (the [Virtual Motion Capture protocol](https://protocol.vmc.info/):
//! Open Sound Control over UDP). A [`Performer`] is sans-IO: a body pose
//! and a time in, OSC bundles (bytes) out, for the caller to send to a
//! "marionette" (VSeeFace, VMagicMirror, Warudo, Virtual Motion Capture,
//! EVMC4U for Unity, VMC4UE for Unreal, VMC4B for Blender), commonly on
//! port [`DEFAULT_PORT`].
//!
//! # What is sent
//!
//! Each frame is one bundle (split into several where it would be larger
//! than [`MAX_BUNDLE_BYTES`]) holding
//!
//! - `/VMC/Ext/Root/Pos` `"root"`: at the origin, unturned (there is no
//!   position estimate);
//! - `/VMC/Ext/Bone/Pos` for each bone of [`HUMANOID`] that the skeleton
//!   has a segment for, and the bones between them (`Chest`, the
//!   shoulders): its name (Unity's `HumanBodyBones`), its local position
//!   and its local rotation relative to its parent bone, in Unity's
//!   left-handed, y-up frame (x right, z forward), as the `localRotation`
//!   of a humanoid whose bones are all at identity in the T-pose (VRM 0.x
//!   normalised bones, which the protocol's reference receiver assumes).
//!   The arms' N-pose is then a turn of 90 degrees about the forward axis;
//! - `/VMC/Ext/T`: seconds since the first frame;
//! - `/VMC/Ext/OK` in its v2.7 form: loaded (1), the [`CalibrationState`],
//!   the calibration mode (0, normal) and the tracking state (1, good,
//!   once calibrated),
//!   so that a marionette knows when the pose is real.
//!
//! Before the calibration there is no pose: [`Performer::status`] gives
//! `/VMC/Ext/OK` and `/VMC/Ext/T` alone, once a second.
//!
//! # Frames
//!
//! The pose is the crate's [`SkeletonPose`]: each segment's
//! `scene_from_seg` ((4.2): x forward, y up, z right, heading as at the
//! N-pose; see the [conventions](crate#conventions)). Unity's frame is
//! that frame with x and z swapped (x right, z forward): a mirror, so
//! rotations are carried as [`world::convert_orientation`](crate::world::convert_orientation)
//! carries them between worlds of other handedness.
//!
//! Bone positions are the skeleton's joint offsets in the T-pose (the
//! `Hips` at the pelvis's height above the lowest point of the legs), in
//! metres.
//!
//! # Example
//!
//! ```
//! use mimu_calib::{Quat, Vec3, skeleton::Skeleton};
//! use mimu_calib::vmc::{CalibrationState, Performer};
//!
//! let skeleton = Skeleton::paper_ten_link();
//! let mut performer = Performer::new(&skeleton)?;
//! performer.set_state(CalibrationState::Calibrated);
//! // the N-pose: every segment as the body frame
//! let mut body = mimu_calib::skeleton::SkeletonPose {
//!     scene_from_seg: vec![Quat::IDENTITY; 10],
//!     parent_from_child: vec![Quat::IDENTITY; 10],
//!     joint_m: vec![Vec3::ZERO; 10],
//!     end_m: vec![Vec3::ZERO; 10],
//! };
//! let bundles = performer.frame(0.0, &body)?;
//! assert!(bundles.iter().all(|b| b.len() <= mimu_calib::vmc::MAX_BUNDLE_BYTES));
//! // the right upper arm hangs: 90 degrees from the T-pose about forward
//! let arm = performer.bone_index("RightUpperArm").unwrap();
//! let local = performer.local_rotations()[arm];
//! assert!((local.angle_between(Quat::IDENTITY).to_degrees() - 90.0).abs() < 1e-3);
//! # body.scene_from_seg[0] = Quat::IDENTITY;
//! # Ok::<(), mimu_calib::vmc::VmcError>(())
//! ```

mod bones;
mod error;

use alloc::string::String;
use alloc::vec::Vec;

use glam::{Mat3, Quat, Vec3};
use rosc::{OscBundle, OscMessage, OscPacket, OscTime, OscType};

use crate::body::skeleton::{Skeleton, SkeletonPose};
use crate::body::world::{carry_by, mirror_turn};

pub use bones::{HUMANOID, HumanoidBone};
pub use error::VmcError;

/// The port marionettes commonly listen on.
pub const DEFAULT_PORT: u16 = 39539;

/// The largest bundle sent, in bytes: the UDP payload of a 1500-byte
/// Ethernet frame (1500 less 20 for IPv4 and 8 for UDP).
pub const MAX_BUNDLE_BYTES: usize = 1472;

/// How often [`Performer::status`] gives the state without a pose,
/// seconds (the protocol asks for at least every 2 s).
pub const STATUS_EVERY_S: f64 = 1.0;

/// `unity_from_scene`: Unity's axes (x right, y up, z forward) from the
/// scene's (x forward, y up, z right). A mirror.
const UNITY_FROM_SCENE: Mat3 = Mat3::from_cols(Vec3::Z, Vec3::Y, Vec3::X);

/// The calibration state `/VMC/Ext/OK` says (protocol v2.5 and later).
///
/// # Example
///
/// ```
/// use mimu_calib::vmc::CalibrationState;
///
/// assert_eq!(CalibrationState::Calibrated as i32, 3);
/// assert_eq!(CalibrationState::for_stage("npose"), CalibrationState::Calibrating);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CalibrationState {
    /// Not calibrated, and not calibrating (a calibration failed).
    #[default]
    Uncalibrated = 0,
    /// Waiting for the calibration to start (the person to press N-pose).
    Waiting = 1,
    /// Calibrating: a pose or the motion is being recorded.
    Calibrating = 2,
    /// Calibrated: the pose is real.
    Calibrated = 3,
}

impl CalibrationState {
    /// The state for a [`LiveApp::stage`](crate::live::app::LiveApp::stage):
    /// `waiting` is [`Waiting`](Self::Waiting), `calibrated`
    /// [`Calibrated`](Self::Calibrated), `failed` and anything unknown
    /// [`Uncalibrated`](Self::Uncalibrated), a pose or the motion
    /// [`Calibrating`](Self::Calibrating).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::vmc::CalibrationState;
    ///
    /// assert_eq!(CalibrationState::for_stage("waiting"), CalibrationState::Waiting);
    /// assert_eq!(CalibrationState::for_stage("failed"), CalibrationState::Uncalibrated);
    /// ```
    #[must_use]
    pub fn for_stage(stage: &str) -> Self {
        match stage {
            "waiting" => Self::Waiting,
            "calibrated" => Self::Calibrated,
            "npose" | "raise" | "tpose" | "motion" => Self::Calibrating,
            _ => Self::Uncalibrated,
        }
    }
}

/// One bone the performer sends.
#[derive(Debug, Clone)]
struct Bone {
    name: &'static str,
    /// Its parent among the sent bones (`None` for `Hips`).
    parent: Option<usize>,
    /// The skeleton's segment it follows, if any (else it keeps its
    /// parent's orientation: local identity).
    segment: Option<usize>,
    /// `seg_from_bone`: the bone's frame (the segment's in the T-pose,
    /// identity there) seen from the segment's.
    seg_from_bone: Quat,
    /// Its local position (Unity's frame, metres).
    local_m: Vec3,
}

/// Poses to VMC bundles, sans-IO ([module docs](self)).
#[derive(Debug, Clone)]
pub struct Performer {
    bones: Vec<Bone>,
    state: CalibrationState,
    start_s: Option<f64>,
    last_status_s: Option<f64>,
    /// [`UNITY_FROM_SCENE`]'s rotation (`-M`), which carries rotations.
    unity_turn: Quat,
    /// Each bone's `scene_from_bone` and Unity local rotation, this frame.
    scene_from_bone: Vec<Quat>,
    local: Vec<Quat>,
    /// The bundles, encoded once by `rosc`; each frame writes its numbers
    /// into their bytes. The first holds the root; the last the time and
    /// the state.
    bundles: Vec<Vec<u8>>,
    /// Where each bone's rotation is: (bundle, byte).
    bone_at: Vec<(usize, usize)>,
    /// Where the time's float and the state's four integers are.
    time_at: (usize, usize),
    ok_at: (usize, usize),
    /// `/VMC/Ext/OK` and `/VMC/Ext/T` alone, and where their numbers are.
    status: Vec<u8>,
    status_ok_at: usize,
    status_time_at: usize,
}

/// A message of `addr` with `args`.
fn message(addr: &str, args: Vec<OscType>) -> OscPacket {
    OscPacket::Message(OscMessage {
        addr: String::from(addr),
        args,
    })
}

/// A transform message: `addr`, a name, a position and a rotation.
fn transform(addr: &str, name: &str, p: Vec3, q: Quat) -> OscPacket {
    let mut args = Vec::with_capacity(8);
    args.push(OscType::String(String::from(name)));
    args.extend([p.x, p.y, p.z, q.x, q.y, q.z, q.w].map(OscType::Float));
    message(addr, args)
}

/// `/VMC/Ext/OK`'s four integers (v2.7) for `state`: loaded, the
/// calibration state, the mode (normal), tracking (good once calibrated).
fn ok_args(state: CalibrationState) -> [i32; 4] {
    [
        1,
        state as i32,
        0,
        i32::from(state == CalibrationState::Calibrated),
    ]
}

/// `/VMC/Ext/OK` for `state`.
fn ok(state: CalibrationState) -> OscPacket {
    message("/VMC/Ext/OK", ok_args(state).map(OscType::Int).to_vec())
}

/// "Immediately", OSC's time tag 1.
const IMMEDIATELY: OscTime = OscTime {
    seconds: 0,
    fractional: 1,
};

impl Performer {
    /// A performer for `skeleton`'s segments, by their names (the crate's
    /// presets' names: see [`HUMANOID`]).
    ///
    /// # Errors
    ///
    /// [`VmcError::NoHips`] when the skeleton has no `pelvis` segment at
    /// its root.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{skeleton::Skeleton, vmc::Performer};
    ///
    /// let full = Performer::new(&Skeleton::full_body_for_height(1.75)?)?;
    /// assert!(full.bone_names().any(|b| b == "LeftFoot"));
    /// let ten = Performer::new(&Skeleton::paper_ten_link())?;
    /// assert!(!ten.bone_names().any(|b| b == "LeftFoot")); // no feet
    /// assert!(ten.bone_names().any(|b| b == "Chest")); // between the spine and the arms
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn new(skeleton: &Skeleton) -> Result<Self, VmcError> {
        let bones = bones::bones_for(skeleton)?;
        let n = bones.len();
        let status = OscPacket::Bundle(OscBundle {
            timetag: IMMEDIATELY,
            content: alloc::vec![ok(CalibrationState::Uncalibrated), time(0.0)],
        });
        let status = encoded(&status)?;
        let ends = element_ends(&status);
        let mut performer = Self {
            bones,
            state: CalibrationState::Uncalibrated,
            start_s: None,
            last_status_s: None,
            unity_turn: mirror_turn(UNITY_FROM_SCENE),
            scene_from_bone: alloc::vec![Quat::IDENTITY; n],
            local: alloc::vec![Quat::IDENTITY; n],
            bundles: Vec::new(),
            bone_at: Vec::with_capacity(n),
            time_at: (0, 0),
            ok_at: (0, 0),
            // each message's numbers are its last bytes
            status_ok_at: ends[0] - 16,
            status_time_at: ends[1] - 4,
            status,
        };
        performer.lay_out()?;
        Ok(performer)
    }

    /// The bundles' layout: the root, the bones, the time and the state,
    /// in as few bundles of at most [`MAX_BUNDLE_BYTES`] as they fill in
    /// order.
    fn lay_out(&mut self) -> Result<(), VmcError> {
        let mut messages = alloc::vec![transform(
            "/VMC/Ext/Root/Pos",
            "root",
            Vec3::ZERO,
            Quat::IDENTITY
        )];
        for b in &self.bones {
            messages.push(transform(
                "/VMC/Ext/Bone/Pos",
                b.name,
                b.local_m,
                Quat::IDENTITY,
            ));
        }
        messages.push(time(0.0));
        messages.push(ok(self.state));
        let n_messages = messages.len();
        // a bundle: "#bundle\0", the time tag, then each element's size
        // and bytes
        let header = 16;
        let mut bundles: Vec<Vec<OscPacket>> = Vec::new();
        let mut size = usize::MAX;
        // (bundle, element) of every message
        let mut at: Vec<(usize, usize)> = Vec::with_capacity(n_messages);
        for m in messages {
            let len = 4 + encoded(&m)?.len();
            if size.saturating_add(len) > MAX_BUNDLE_BYTES {
                bundles.push(Vec::new());
                size = header;
            }
            size += len;
            let last = bundles.len() - 1;
            at.push((last, bundles[last].len()));
            bundles[last].push(m);
        }
        self.bundles = Vec::with_capacity(bundles.len());
        let mut ends: Vec<Vec<usize>> = Vec::with_capacity(bundles.len());
        for content in bundles {
            let bytes = encoded(&OscPacket::Bundle(OscBundle {
                timetag: IMMEDIATELY,
                content,
            }))?;
            ends.push(element_ends(&bytes));
            self.bundles.push(bytes);
        }
        // each message's numbers are its last bytes: a bone's rotation its
        // last four floats, the time its one, the state its four integers
        let end = |k: usize| (at[k].0, ends[at[k].0][at[k].1]);
        self.bone_at = (1..=self.bones.len())
            .map(|k| (end(k).0, end(k).1 - 16))
            .collect();
        self.time_at = (end(n_messages - 2).0, end(n_messages - 2).1 - 4);
        self.ok_at = (end(n_messages - 1).0, end(n_messages - 1).1 - 16);
        Ok(())
    }

    /// The names of the bones sent, parents first.
    ///
    /// # Example
    ///
    /// See [`Performer::new`].
    pub fn bone_names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.bones.iter().map(|b| b.name)
    }

    /// Where bone `name` is in [`bone_names`](Self::bone_names) and
    /// [`local_rotations`](Self::local_rotations).
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    #[must_use]
    pub fn bone_index(&self, name: &str) -> Option<usize> {
        self.bones.iter().position(|b| b.name == name)
    }

    /// The segment each bone follows (by the skeleton's index), or `None`
    /// for a bone between segments (it keeps its parent's orientation).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{skeleton::Skeleton, vmc::Performer};
    ///
    /// let skeleton = Skeleton::paper_ten_link();
    /// let p = Performer::new(&skeleton)?;
    /// let map: Vec<_> = p.bone_names().zip(p.bone_segments()).collect();
    /// assert_eq!(map[0], ("Hips", skeleton.segment_index("pelvis")));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn bone_segments(&self) -> impl Iterator<Item = Option<usize>> + '_ {
        self.bones.iter().map(|b| b.segment)
    }

    /// The calibration state that `/VMC/Ext/OK` says from now on.
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    pub fn set_state(&mut self, state: CalibrationState) {
        if state != self.state {
            self.state = state;
            let (b, at) = self.ok_at;
            put_state(&mut self.bundles[b][at..], state);
            put_state(&mut self.status[self.status_ok_at..], state);
            // said at once
            self.last_status_s = None;
        }
    }

    /// The state said.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{skeleton::Skeleton, vmc::{CalibrationState, Performer}};
    ///
    /// let p = Performer::new(&Skeleton::paper_ten_link())?;
    /// assert_eq!(p.state(), CalibrationState::Uncalibrated);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn state(&self) -> CalibrationState {
        self.state
    }

    /// Seconds since the first frame or status, at `t_s`.
    fn since_start(&mut self, t_s: f64) -> f32 {
        let start = *self.start_s.get_or_insert(t_s);
        #[allow(clippy::cast_possible_truncation)]
        let t = (t_s - start) as f32;
        t
    }

    /// The bundles for one frame at `t_s` (seconds, any epoch): every bone
    /// of `body`, the root, the time and the state. Allocation-free: the
    /// frame's numbers are written into bundles encoded once.
    ///
    /// # Errors
    ///
    /// [`VmcError::WrongLength`] when `body` is not of the skeleton this
    /// performer was made for; [`VmcError::BadTime`] for a time that is
    /// not finite.
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    pub fn frame(&mut self, t_s: f64, body: &SkeletonPose) -> Result<&[Vec<u8>], VmcError> {
        if !t_s.is_finite() {
            return Err(VmcError::BadTime);
        }
        self.solve(body)?;
        let t = self.since_start(t_s);
        for (&(b, at), q) in self.bone_at.iter().zip(&self.local) {
            put_floats(&mut self.bundles[b][at..], [q.x, q.y, q.z, q.w]);
        }
        let (b, at) = self.time_at;
        put_floats(&mut self.bundles[b][at..], [t]);
        self.last_status_s = Some(t_s);
        Ok(&self.bundles)
    }

    /// The state and the time alone, at `t_s`, when no frame or status
    /// went out for [`STATUS_EVERY_S`] (or the state changed): for the
    /// time before the calibration, when there is no pose to send.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{skeleton::Skeleton, vmc::{CalibrationState, Performer}};
    ///
    /// let mut p = Performer::new(&Skeleton::paper_ten_link())?;
    /// p.set_state(CalibrationState::Waiting);
    /// assert!(p.status(10.0).is_some());
    /// assert!(p.status(10.5).is_none()); // said half a second ago
    /// assert!(p.status(11.0).is_some());
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn status(&mut self, t_s: f64) -> Option<&[u8]> {
        if !t_s.is_finite() || self.last_status_s.is_some_and(|l| t_s - l < STATUS_EVERY_S) {
            return None;
        }
        self.last_status_s = Some(t_s);
        let t = self.since_start(t_s);
        put_floats(&mut self.status[self.status_time_at..], [t]);
        Some(&self.status)
    }

    /// Each bone's local rotation (Unity's frame, the T-pose at identity)
    /// as the last [`frame`](Self::frame) sent it, in the order of
    /// [`bone_names`](Self::bone_names).
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    #[must_use]
    pub fn local_rotations(&self) -> &[Quat] {
        &self.local
    }

    /// Each bone's orientation in the scene and its local rotation.
    fn solve(&mut self, body: &SkeletonPose) -> Result<(), VmcError> {
        let n_segments = body.scene_from_seg.len();
        for (i, b) in self.bones.iter().enumerate() {
            let parent = b.parent.map_or(Quat::IDENTITY, |p| self.scene_from_bone[p]);
            let scene_from_bone = match b.segment {
                Some(s) if s < n_segments => body.scene_from_seg[s] * b.seg_from_bone,
                Some(s) => {
                    return Err(VmcError::WrongLength {
                        expected: s + 1,
                        got: n_segments,
                    });
                }
                None => parent,
            };
            self.scene_from_bone[i] = scene_from_bone;
            // local = parent^-1 * bone, carried into Unity's frame
            self.local[i] = carry_by(self.unity_turn, parent.conjugate() * scene_from_bone);
        }
        Ok(())
    }
}

/// `/VMC/Ext/T`.
fn time(t: f32) -> OscPacket {
    message("/VMC/Ext/T", alloc::vec![OscType::Float(t)])
}

/// `packet` encoded by `rosc`.
fn encoded(packet: &OscPacket) -> Result<Vec<u8>, VmcError> {
    let mut v = Vec::new();
    rosc::encoder::encode_into(packet, &mut v).map_err(|_| VmcError::Encode)?;
    Ok(v)
}

/// Where each element of an encoded bundle ends (OSC 1.0: a 16-byte
/// header, then each element's size, big-endian, and its bytes).
fn element_ends(bundle: &[u8]) -> Vec<usize> {
    let mut ends = Vec::new();
    let mut at = 16;
    while let Some(size) = bundle.get(at..at + 4) {
        let size = u32::from_be_bytes([size[0], size[1], size[2], size[3]]) as usize;
        at += 4 + size;
        ends.push(at);
    }
    ends
}

/// `values` as OSC floats (big-endian) at the start of `bytes`.
fn put_floats<const N: usize>(bytes: &mut [u8], values: [f32; N]) {
    for (chunk, v) in bytes.chunks_exact_mut(4).zip(values) {
        chunk.copy_from_slice(&v.to_be_bytes());
    }
}

/// `/VMC/Ext/OK`'s four integers for `state`, at the start of `bytes`.
fn put_state(bytes: &mut [u8], state: CalibrationState) {
    for (chunk, v) in bytes.chunks_exact_mut(4).zip(ok_args(state)) {
        chunk.copy_from_slice(&v.to_be_bytes());
    }
}
