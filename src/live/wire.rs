//! The UDP wire format between sensor boards and the host, version 2: one
//! sensor sample per packet (an orientation, or the raw gyroscope,
//! accelerometer and magnetometer samples that the host fuses), the
//! clock-synchronisation exchange, and a board's hello at power-up. `no_std`, no allocation: boards encode with
//! it too, and C firmware can implement it from the table below (the test
//! vectors in `tests/live/wire.rs` give packets and their exact bytes).
//!
//! Every packet is little-endian: a 16-byte header, a body by kind, an
//! optional 16-byte tag, and a CRC-32C of everything before it.
//!
//! ```text
//! offset size  field
//! 0      2     magic "MC" (0x4d 0x43)
//! 2      1     version (2)
//! 3      1     kind: 1 sample, 2 sync request, 3 sync response, 4 hello,
//!              5 raw sample
//! 4      1     flags: bit 0 set = authenticated (a tag follows the body);
//!              the other bits are 0
//! 5      1     reserved, 0
//! 6      2     board id (u16)
//! 8      4     boot id (u32): random at the board's power-up, never 0
//! 12     4     sequence (u32): kinds 1 and 5, the sample's number since
//!              boot (+1 per sample, wraps); kinds 2 and 3, the request
//!              id; kind 4, the hello's number since boot
//! 16     ...   body:
//!   kind 1, sample (17 or 25 bytes)
//!   +0   8     device time of the sample, microseconds (u64)
//!   +8   1     encoding: 0 BNO055 raw (i16 x 4, 1 LSB = 2^-14), 1 f32 x 4
//!   +9   8|16  quaternion glob_from_sensor, w x y z
//!   kind 2, sync request, host -> board (8 bytes)
//!   +0   8     t1: host send time, microseconds (echoed back)
//!   kind 3, sync response, board -> host (24 bytes)
//!   +0   8     t1, as received
//!   +8   8     t2: device time on receiving the request, microseconds
//!   +16  8     t3: device time on sending this response, microseconds
//!   kind 4, hello, board -> host (10 bytes)
//!   +0   2     the board's nominal sample rate, Hz (u16)
//!   +2   8     device time, microseconds (u64)
//!   kind 5, raw sample, board -> host (21, 27, 33 or 45 bytes)
//!   +0   8     device time of the sample, microseconds (u64)
//!   +8   1     encoding, and what follows, each a vector x y z in the
//!              sensor's frame:
//!              0  BNO055 registers 0x08-0x19 as read (i16 x 9):
//!                 accelerometer (1 LSB = 0.01 m/s^2), magnetometer
//!                 (1 LSB = 1/16 uT), gyroscope (1 LSB = 1/16 deg/s)
//!              1  f32 x 9: accelerometer m/s^2, magnetometer uT,
//!                 gyroscope rad/s
//!              2  6-axis, i16 x 6: accelerometer, gyroscope (the
//!                 BNO055's scales)
//!              3  6-axis, f32 x 6: accelerometer m/s^2, gyroscope rad/s
//!   +9   12-36 the vectors
//! then   16    if authenticated: HMAC-SHA-256 of every byte before it,
//!              keyed with the pre-shared key, truncated to its first 16
//! last   4     CRC-32C (Castagnoli, as in iSCSI and ext4) of every byte
//!              before it
//! ```
//!
//! In a sync request the header's board id and boot id are the board's as
//! the host knows them (boot id 0 before the host has heard of it); a
//! board answers with its own boot id and the request's sequence.
//!
//! [`Packet::decode`] checks, in this order: the magic, the version (a
//! version 1 packet is [`PacketFault::UnsupportedVersion`] naming it), the
//! CRC (so a flipped bit is [`PacketFault::BadChecksum`], never another
//! valid packet), the kind, the flags, the size, the encoding, the boot id,
//! and the tag when there is one. The quaternion and the raw samples
//! themselves are checked where they are used.
//!
//! A board sends one sample kind per boot, kind 1 or kind 5, with one
//! sequence of numbers. Raw samples (kind 5) are fused on the host, one
//! VQF filter per board ([`receiver`](super::receiver), feature `fusion`):
//! the paper's ESP32 with its BNO055 in AMG mode, or any board without
//! fusion of its own, streams its samples as read, at a steady rate
//! stamped by its own clock. Its accelerometer reads the specific force
//! (+9.81 m/s^2 upward at rest), as every accelerometer does.
//!
//! The tag (feature `auth`) protects integrity and authenticity: without the
//! key nobody can make a packet the host accepts. With the sequence window
//! of [`receiver`](super::receiver) it also stops replays. It does not hide
//! anything: packets travel in clear.

use glam::{Quat, Vec3};

use crate::live::LiveError;

/// The wire format's version.
pub const VERSION: u8 = 2;

/// The two bytes every packet starts with.
pub const MAGIC: [u8; 2] = *b"MC";

/// The header's size, in bytes.
pub const HEADER_LEN: usize = 16;

/// The authentication tag's size, in bytes (HMAC-SHA-256, truncated).
pub const TAG_LEN: usize = 16;

/// The CRC's size, in bytes.
pub const CRC_LEN: usize = 4;

/// The largest packet, in bytes: a buffer this long takes any of them
/// (an authenticated 9-axis `f32` raw sample).
pub const MAX_PACKET: usize = HEADER_LEN + 45 + TAG_LEN + CRC_LEN;

/// The flag bit that says a tag follows the body.
const FLAG_AUTHENTICATED: u8 = 1;

const CASTAGNOLI: crc::Crc<u32, crc::Table<16>> =
    crc::Crc::<u32, crc::Table<16>>::new(&crc::CRC_32_ISCSI);

/// The CRC-32C (Castagnoli) of `bytes`, as the packet trailer carries it.
///
/// # Example
///
/// ```
/// use mimu_calib::live::wire::crc32c;
///
/// // the check value of CRC-32C (RFC 3720, appendix B.4)
/// assert_eq!(crc32c(b"123456789"), 0xe306_9283);
/// ```
#[must_use]
pub fn crc32c(bytes: &[u8]) -> u32 {
    CASTAGNOLI.checksum(bytes)
}

/// A pre-shared key: every packet carries an HMAC-SHA-256 tag made with it
/// (feature `auth`; without it no key can be made, and authenticated
/// packets are refused with [`PacketFault::KeyNeeded`]).
///
/// How a board gets its key: the same 32 random bytes are written into the
/// host's key file and into each board's firmware or flash (for example
/// the ESP32's NVS) when it is set up. The key never travels on the
/// network.
#[derive(Clone)]
pub struct Key {
    #[cfg(feature = "auth")]
    mac: hmac::Hmac<sha2::Sha256>,
    _private: (),
}

impl core::fmt::Debug for Key {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("Key(..)") // never the key itself
    }
}

impl Key {
    /// The smallest key accepted, in bytes.
    pub const MIN_LEN: usize = 16;

    /// A key from its bytes (at least [`Key::MIN_LEN`]; 32 random bytes is
    /// right).
    ///
    /// # Errors
    ///
    /// [`LiveError::WrongLength`] for a key shorter than 16 bytes.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::wire::Key;
    ///
    /// let key = Key::new(&[7u8; 32])?;
    /// assert!(Key::new(b"short").is_err());
    /// # let _ = key;
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[cfg(feature = "auth")]
    #[cfg_attr(docsrs, doc(cfg(feature = "auth")))]
    pub fn new(bytes: &[u8]) -> Result<Self, LiveError> {
        use hmac::KeyInit;
        if bytes.len() < Self::MIN_LEN {
            return Err(LiveError::WrongLength {
                expected: Self::MIN_LEN,
                got: bytes.len(),
            });
        }
        let mac = hmac::Hmac::<sha2::Sha256>::new_from_slice(bytes).map_err(|_| {
            LiveError::WrongLength {
                expected: Self::MIN_LEN,
                got: bytes.len(),
            }
        })?;
        Ok(Self { mac, _private: () })
    }

    /// The tag of `bytes`.
    #[cfg(feature = "auth")]
    fn tag(&self, bytes: &[u8]) -> [u8; TAG_LEN] {
        use hmac::Mac;
        let mut mac = self.mac.clone();
        mac.update(bytes);
        let full = mac.finalize().into_bytes();
        let mut out = [0u8; TAG_LEN];
        out.copy_from_slice(&full[..TAG_LEN]);
        out
    }

    /// Whether `tag` is the tag of `bytes`, compared in constant time.
    #[cfg(feature = "auth")]
    fn verify(&self, bytes: &[u8], tag: &[u8]) -> bool {
        use hmac::Mac;
        let mut mac = self.mac.clone();
        mac.update(bytes);
        mac.verify_truncated_left(tag).is_ok()
    }

    #[cfg(not(feature = "auth"))]
    fn tag(&self, _bytes: &[u8]) -> [u8; TAG_LEN] {
        // No key can be made without the feature.
        [0; TAG_LEN]
    }

    #[cfg(not(feature = "auth"))]
    fn verify(&self, _bytes: &[u8], _tag: &[u8]) -> bool {
        false
    }
}

/// How a sample's quaternion travels.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Payload {
    /// The BNO055's four raw registers, `[w, x, y, z]`, 1 LSB = 2^-14.
    Bno055Raw([i16; 4]),
    /// Four `f32`, `[w, x, y, z]`.
    F32([f32; 4]),
}

impl Payload {
    /// The quaternion (unchecked: see
    /// [`try_unit_quat`](crate::rotation::try_unit_quat)).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, live::wire::Payload};
    ///
    /// assert_eq!(Payload::Bno055Raw([16384, 0, 0, 0]).quat(), Quat::IDENTITY);
    /// ```
    #[must_use]
    pub fn quat(self) -> Quat {
        match self {
            Self::Bno055Raw([w, x, y, z]) => {
                let s = 1.0 / 16384.0;
                Quat::from_xyzw(
                    f32::from(x) * s,
                    f32::from(y) * s,
                    f32::from(z) * s,
                    f32::from(w) * s,
                )
            }
            Self::F32([w, x, y, z]) => Quat::from_xyzw(x, y, z, w),
        }
    }

    /// The BNO055's raw registers nearest to `q` (`w x y z`, 2^-14 steps).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, live::wire::Payload};
    ///
    /// assert_eq!(Payload::bno055_from_quat(Quat::IDENTITY), Payload::Bno055Raw([16384, 0, 0, 0]));
    /// ```
    #[must_use]
    pub fn bno055_from_quat(q: Quat) -> Self {
        #[allow(clippy::cast_possible_truncation)]
        let raw = [q.w, q.x, q.y, q.z]
            .map(|c| crate::math::round(c * 16384.0).clamp(-32768.0, 32767.0) as i16);
        Self::Bno055Raw(raw)
    }
}

/// The BNO055's scales, as its registers hold the raw samples (unit
/// selection at power-up: m/s^2, deg/s): LSB per m/s^2.
const BNO055_ACC_LSB: f32 = 100.0;
/// LSB per uT.
const BNO055_MAG_LSB: f32 = 16.0;
/// LSB per deg/s.
const BNO055_GYR_LSB: f32 = 16.0;

/// How a raw sample's vectors travel (kind 5): each `[x, y, z]` in the
/// sensor's frame, in the order of the [module docs](self)' table.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum RawPayload {
    /// Encoding 0: the BNO055's registers 0x08-0x19 as read, accelerometer
    /// (1 LSB = 0.01 m/s^2), magnetometer (1/16 uT), gyroscope (1/16
    /// deg/s): one burst read, copied as it is.
    Bno055([i16; 9]),
    /// Encoding 1: accelerometer m/s^2, magnetometer uT, gyroscope rad/s.
    F32([f32; 9]),
    /// Encoding 2, 6-axis: accelerometer and gyroscope at the BNO055's
    /// scales.
    Bno055SixAxis([i16; 6]),
    /// Encoding 3, 6-axis: accelerometer m/s^2, gyroscope rad/s.
    F32SixAxis([f32; 6]),
}

/// One raw sample in SI units, as [`RawPayload::reading`] gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RawReading {
    /// The specific force in the sensor's frame, m/s^2 (+9.81 upward at
    /// rest).
    pub acc_m_s2: Vec3,
    /// The angular rate in the sensor's frame, rad/s.
    pub gyr_rad_s: Vec3,
    /// The magnetic field in the sensor's frame, uT; `None` from a 6-axis
    /// board.
    pub mag_ut: Option<Vec3>,
}

impl RawReading {
    /// Whether every value is finite (what the receiver checks before its
    /// filter: a NaN would corrupt it for good).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::Vec3;
    /// use mimu_calib::live::wire::RawReading;
    ///
    /// let r = RawReading { acc_m_s2: Vec3::Z * 9.81, gyr_rad_s: Vec3::ZERO, mag_ut: None };
    /// assert!(r.is_finite());
    /// assert!(!RawReading { mag_ut: Some(Vec3::NAN), ..r }.is_finite());
    /// ```
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.acc_m_s2.is_finite()
            && self.gyr_rad_s.is_finite()
            && self.mag_ut.is_none_or(Vec3::is_finite)
    }
}

fn vec3(v: &[f32]) -> Vec3 {
    Vec3::new(v[0], v[1], v[2])
}

impl RawPayload {
    /// The sample in SI units (unchecked: see [`RawReading::is_finite`]).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::Vec3;
    /// use mimu_calib::live::wire::RawPayload;
    ///
    /// // 9.81 m/s^2 up z, 40 uT down z, 1 deg/s about x
    /// let r = RawPayload::Bno055([0, 0, 981, 0, 0, -640, 16, 0, 0]).reading();
    /// assert_eq!(r.acc_m_s2, Vec3::new(0.0, 0.0, 9.81));
    /// assert_eq!(r.mag_ut, Some(Vec3::new(0.0, 0.0, -40.0)));
    /// assert!((r.gyr_rad_s.x - 1f32.to_radians()).abs() < 1e-9);
    /// ```
    #[must_use]
    pub fn reading(&self) -> RawReading {
        let scaled = |v: &[i16], lsb: f32| {
            Vec3::new(f32::from(v[0]), f32::from(v[1]), f32::from(v[2])) / lsb
        };
        let deg = |v: Vec3| v * (core::f32::consts::PI / 180.0);
        match self {
            Self::Bno055(v) => RawReading {
                acc_m_s2: scaled(&v[0..3], BNO055_ACC_LSB),
                mag_ut: Some(scaled(&v[3..6], BNO055_MAG_LSB)),
                gyr_rad_s: deg(scaled(&v[6..9], BNO055_GYR_LSB)),
            },
            Self::F32(v) => RawReading {
                acc_m_s2: vec3(&v[0..3]),
                mag_ut: Some(vec3(&v[3..6])),
                gyr_rad_s: vec3(&v[6..9]),
            },
            Self::Bno055SixAxis(v) => RawReading {
                acc_m_s2: scaled(&v[0..3], BNO055_ACC_LSB),
                gyr_rad_s: deg(scaled(&v[3..6], BNO055_GYR_LSB)),
                mag_ut: None,
            },
            Self::F32SixAxis(v) => RawReading {
                acc_m_s2: vec3(&v[0..3]),
                gyr_rad_s: vec3(&v[3..6]),
                mag_ut: None,
            },
        }
    }

    /// The BNO055's registers nearest to `reading` (6-axis without a
    /// magnetometer), saturating at the registers' range (about +-327
    /// m/s^2, +-2048 deg/s, +-2048 uT): what a board in AMG mode sends.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::Vec3;
    /// use mimu_calib::live::wire::{RawPayload, RawReading};
    ///
    /// let r = RawReading { acc_m_s2: Vec3::new(0.0, 0.0, 9.81), gyr_rad_s: Vec3::ZERO, mag_ut: None };
    /// assert_eq!(RawPayload::bno055_from(&r), RawPayload::Bno055SixAxis([0, 0, 981, 0, 0, 0]));
    /// ```
    #[must_use]
    pub fn bno055_from(reading: &RawReading) -> Self {
        #[allow(clippy::cast_possible_truncation)]
        let regs = |v: Vec3, lsb: f32| {
            v.to_array()
                .map(|c| crate::math::round(c * lsb).clamp(-32768.0, 32767.0) as i16)
        };
        let acc = regs(reading.acc_m_s2, BNO055_ACC_LSB);
        let gyr = regs(
            reading.gyr_rad_s * (180.0 / core::f32::consts::PI),
            BNO055_GYR_LSB,
        );
        match reading.mag_ut {
            Some(m) => {
                let mag = regs(m, BNO055_MAG_LSB);
                Self::Bno055([
                    acc[0], acc[1], acc[2], mag[0], mag[1], mag[2], gyr[0], gyr[1], gyr[2],
                ])
            }
            None => Self::Bno055SixAxis([acc[0], acc[1], acc[2], gyr[0], gyr[1], gyr[2]]),
        }
    }

    /// `reading` as `f32` (6-axis without a magnetometer), exactly.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::Vec3;
    /// use mimu_calib::live::wire::{RawPayload, RawReading};
    ///
    /// let r = RawReading { acc_m_s2: Vec3::Z, gyr_rad_s: Vec3::X, mag_ut: Some(Vec3::Y) };
    /// assert_eq!(RawPayload::f32_from(&r).reading(), r);
    /// ```
    #[must_use]
    pub fn f32_from(reading: &RawReading) -> Self {
        let [a, g] = [reading.acc_m_s2, reading.gyr_rad_s].map(|v| v.to_array());
        match reading.mag_ut {
            Some(m) => Self::F32([a[0], a[1], a[2], m.x, m.y, m.z, g[0], g[1], g[2]]),
            None => Self::F32SixAxis([a[0], a[1], a[2], g[0], g[1], g[2]]),
        }
    }

    const fn encoding(&self) -> u8 {
        match self {
            Self::Bno055(_) => 0,
            Self::F32(_) => 1,
            Self::Bno055SixAxis(_) => 2,
            Self::F32SixAxis(_) => 3,
        }
    }

    /// The body's length with this encoding (time and encoding byte too).
    const fn body_len(encoding: u8) -> Option<usize> {
        match encoding {
            0 => Some(9 + 18),
            1 => Some(9 + 36),
            2 => Some(9 + 12),
            3 => Some(9 + 24),
            _ => None,
        }
    }
}

/// What a packet carries, by kind.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Body {
    /// Kind 1: one sensor sample, `glob_from_sensor` at a device time.
    Sample {
        /// The board's clock at the sample, microseconds.
        device_time_us: u64,
        /// The quaternion.
        payload: Payload,
    },
    /// Kind 2: the host asks a board for its clock.
    SyncRequest {
        /// t1: the host's clock when sending, microseconds.
        host_send_us: u64,
    },
    /// Kind 3: a board's answer.
    SyncResponse {
        /// t1, echoed.
        host_send_us: u64,
        /// t2: the board's clock on receiving the request, microseconds.
        device_receive_us: u64,
        /// t3: the board's clock on sending this response, microseconds.
        device_send_us: u64,
    },
    /// Kind 4: a board announces itself (at power-up, and until it is
    /// asked for its clock).
    Hello {
        /// The board's nominal sample rate, Hz.
        rate_hz: u16,
        /// The board's clock, microseconds.
        device_time_us: u64,
    },
    /// Kind 5: one raw sample (gyroscope, accelerometer, magnetometer), at
    /// a device time; the host fuses it into `glob_from_sensor`.
    RawSample {
        /// The board's clock at the sample, microseconds.
        device_time_us: u64,
        /// The vectors.
        payload: RawPayload,
    },
}

/// One packet: the header's fields and the body.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Packet {
    /// The board (sensor) id.
    pub board: u16,
    /// The board's boot id: random at power-up, never 0 from a board (0 in
    /// a request to a board whose boot id the host does not know).
    pub boot: u32,
    /// The sample's number since boot, the request id, or the hello's
    /// number (see the [module docs](self)).
    pub seq: u32,
    /// What the packet carries.
    pub body: Body,
}

/// A decoded packet, and whether it carried a valid tag.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decoded {
    /// The packet.
    pub packet: Packet,
    /// It carried a tag, and the tag is valid for the key.
    pub authenticated: bool,
}

pub use crate::live::error::PacketFault;

// The text names this format's version, so it is written here.
impl core::fmt::Display for PacketFault {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Truncated { expected, got } => write!(f, "truncated: {got} bytes of {expected}"),
            Self::Oversized { expected, got } => {
                write!(f, "oversized: {got} bytes, expected {expected}")
            }
            Self::BadMagic => f.write_str("not a mimu-calib packet (bad magic)"),
            Self::UnsupportedVersion { found } => {
                write!(
                    f,
                    "wire format version {found}, this build speaks version {VERSION}"
                )
            }
            Self::BadChecksum => f.write_str("corrupted (the CRC-32C does not match)"),
            Self::UnknownKind { kind } => write!(f, "unknown packet kind {kind}"),
            Self::UnknownFlags { flags } => write!(f, "unknown flags {flags:#04x}"),
            Self::UnknownEncoding { encoding } => {
                write!(f, "unknown sample encoding {encoding}")
            }
            Self::ZeroBootId => f.write_str("boot id 0 from a board"),
            Self::KeyNeeded => f.write_str("an authenticated packet, and no key to check it"),
            Self::BadTag => f.write_str("the authentication tag does not match the key"),
        }
    }
}

impl Body {
    const fn kind(&self) -> u8 {
        match self {
            Self::Sample { .. } => 1,
            Self::SyncRequest { .. } => 2,
            Self::SyncResponse { .. } => 3,
            Self::Hello { .. } => 4,
            Self::RawSample { .. } => 5,
        }
    }

    const fn len(&self) -> usize {
        match self {
            Self::Sample {
                payload: Payload::Bno055Raw(_),
                ..
            } => 17,
            Self::Sample {
                payload: Payload::F32(_),
                ..
            } => 25,
            Self::SyncRequest { .. } => 8,
            Self::SyncResponse { .. } => 24,
            Self::Hello { .. } => 10,
            Self::RawSample { payload, .. } => match RawPayload::body_len(payload.encoding()) {
                Some(n) => n,
                None => 0,
            },
        }
    }
}

impl Packet {
    /// The encoded size in bytes, with or without a tag.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::wire::{Body, Packet, Payload};
    ///
    /// let body = Body::Sample { device_time_us: 0, payload: Payload::Bno055Raw([16384, 0, 0, 0]) };
    /// let p = Packet { board: 3, boot: 0xdead_beef, seq: 0, body };
    /// assert_eq!(p.encoded_len(false), 37);
    /// assert_eq!(p.encoded_len(true), 53);
    /// ```
    #[must_use]
    pub const fn encoded_len(&self, authenticated: bool) -> usize {
        HEADER_LEN + self.body.len() + if authenticated { TAG_LEN } else { 0 } + CRC_LEN
    }

    /// Encodes the packet into the front of `buf`, with a tag when `key`
    /// is given; returns its length.
    ///
    /// # Errors
    ///
    /// [`LiveError::WrongLength`] if `buf` is shorter than
    /// [`encoded_len`](Packet::encoded_len) (expected that, got its length).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::wire::{Body, MAX_PACKET, Packet};
    ///
    /// let p = Packet { board: 1, boot: 42, seq: 7, body: Body::SyncRequest { host_send_us: 123 } };
    /// let mut buf = [0u8; MAX_PACKET];
    /// let n = p.encode(&mut buf, None)?;
    /// assert_eq!(Packet::decode(&buf[..n], None).map(|d| d.packet), Ok(p));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn encode(&self, buf: &mut [u8], key: Option<&Key>) -> Result<usize, LiveError> {
        let len = self.encoded_len(key.is_some());
        let Some(out) = buf.get_mut(..len) else {
            return Err(LiveError::WrongLength {
                expected: len,
                got: buf.len(),
            });
        };
        let mut w = Writer { buf: out, at: 0 };
        w.bytes(&MAGIC);
        w.bytes(&[
            VERSION,
            self.body.kind(),
            if key.is_some() { FLAG_AUTHENTICATED } else { 0 },
            0,
        ]);
        w.bytes(&self.board.to_le_bytes());
        w.bytes(&self.boot.to_le_bytes());
        w.bytes(&self.seq.to_le_bytes());
        match self.body {
            Body::Sample {
                device_time_us,
                payload,
            } => {
                w.bytes(&device_time_us.to_le_bytes());
                match payload {
                    Payload::Bno055Raw(q) => {
                        w.bytes(&[0]);
                        for c in q {
                            w.bytes(&c.to_le_bytes());
                        }
                    }
                    Payload::F32(q) => {
                        w.bytes(&[1]);
                        for c in q {
                            w.bytes(&c.to_le_bytes());
                        }
                    }
                }
            }
            Body::SyncRequest { host_send_us } => w.bytes(&host_send_us.to_le_bytes()),
            Body::SyncResponse {
                host_send_us,
                device_receive_us,
                device_send_us,
            } => {
                w.bytes(&host_send_us.to_le_bytes());
                w.bytes(&device_receive_us.to_le_bytes());
                w.bytes(&device_send_us.to_le_bytes());
            }
            Body::Hello {
                rate_hz,
                device_time_us,
            } => {
                w.bytes(&rate_hz.to_le_bytes());
                w.bytes(&device_time_us.to_le_bytes());
            }
            Body::RawSample {
                device_time_us,
                payload,
            } => {
                w.bytes(&device_time_us.to_le_bytes());
                w.bytes(&[payload.encoding()]);
                match payload {
                    RawPayload::Bno055(v) => v.iter().for_each(|c| w.bytes(&c.to_le_bytes())),
                    RawPayload::Bno055SixAxis(v) => {
                        v.iter().for_each(|c| w.bytes(&c.to_le_bytes()));
                    }
                    RawPayload::F32(v) => v.iter().for_each(|c| w.bytes(&c.to_le_bytes())),
                    RawPayload::F32SixAxis(v) => {
                        v.iter().for_each(|c| w.bytes(&c.to_le_bytes()));
                    }
                }
            }
        }
        if let Some(key) = key {
            let tag = key.tag(&w.buf[..w.at]);
            w.bytes(&tag);
        }
        let crc = crc32c(&w.buf[..w.at]);
        w.bytes(&crc.to_le_bytes());
        Ok(w.at)
    }

    /// Decodes one packet: exactly `bytes`, no more, no less. An
    /// authenticated packet is checked against `key`.
    ///
    /// # Errors
    ///
    /// [`PacketFault`], in the order of the [module docs](self). Never
    /// panics and never allocates, whatever the bytes.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::wire::{Packet, PacketFault};
    ///
    /// // a version 1 packet is refused by name
    /// assert_eq!(Packet::decode(b"MC\x01\x01", None), Err(PacketFault::UnsupportedVersion { found: 1 }));
    /// assert_eq!(Packet::decode(b"hello", None), Err(PacketFault::BadMagic));
    /// ```
    pub fn decode(bytes: &[u8], key: Option<&Key>) -> Result<Decoded, PacketFault> {
        let got = bytes.len();
        if got < 3 {
            return Err(PacketFault::Truncated {
                expected: HEADER_LEN + CRC_LEN,
                got,
            });
        }
        if bytes[..2] != MAGIC {
            return Err(PacketFault::BadMagic);
        }
        if bytes[2] != VERSION {
            return Err(PacketFault::UnsupportedVersion { found: bytes[2] });
        }
        if got < HEADER_LEN + CRC_LEN {
            return Err(PacketFault::Truncated {
                expected: HEADER_LEN + CRC_LEN,
                got,
            });
        }
        let (signed, crc) = bytes.split_at(got - CRC_LEN);
        let mut crc_bytes = [0u8; CRC_LEN];
        crc_bytes.copy_from_slice(crc);
        if crc32c(signed) != u32::from_le_bytes(crc_bytes) {
            return Err(PacketFault::BadChecksum);
        }
        let kind = bytes[3];
        let flags = bytes[4];
        if flags & !FLAG_AUTHENTICATED != 0 || bytes[5] != 0 {
            return Err(PacketFault::UnknownFlags { flags });
        }
        let authenticated = flags & FLAG_AUTHENTICATED != 0;
        let body_len = match kind {
            1 => match bytes.get(HEADER_LEN + 8) {
                Some(0) => 17,
                Some(1) => 25,
                Some(&encoding) => return Err(PacketFault::UnknownEncoding { encoding }),
                None => 17,
            },
            2 => 8,
            3 => 24,
            4 => 10,
            5 => match bytes.get(HEADER_LEN + 8) {
                Some(&encoding) => match RawPayload::body_len(encoding) {
                    Some(n) => n,
                    None => return Err(PacketFault::UnknownEncoding { encoding }),
                },
                // the shortest, for the size's fault
                None => 21,
            },
            kind => return Err(PacketFault::UnknownKind { kind }),
        };
        let expected = HEADER_LEN + body_len + if authenticated { TAG_LEN } else { 0 } + CRC_LEN;
        if got < expected {
            return Err(PacketFault::Truncated { expected, got });
        }
        if got > expected {
            return Err(PacketFault::Oversized { expected, got });
        }
        let mut r = Reader { bytes, at: 6 };
        let board = r.u16();
        let boot = r.u32();
        let seq = r.u32();
        if boot == 0 && kind != 2 {
            return Err(PacketFault::ZeroBootId);
        }
        if authenticated {
            let Some(key) = key else {
                return Err(PacketFault::KeyNeeded);
            };
            let at = HEADER_LEN + body_len;
            if !key.verify(&bytes[..at], &bytes[at..at + TAG_LEN]) {
                return Err(PacketFault::BadTag);
            }
        }
        let body = match kind {
            1 => {
                let device_time_us = r.u64();
                let payload = if r.u8() == 0 {
                    Payload::Bno055Raw([r.i16(), r.i16(), r.i16(), r.i16()])
                } else {
                    Payload::F32([r.f32(), r.f32(), r.f32(), r.f32()])
                };
                Body::Sample {
                    device_time_us,
                    payload,
                }
            }
            2 => Body::SyncRequest {
                host_send_us: r.u64(),
            },
            3 => Body::SyncResponse {
                host_send_us: r.u64(),
                device_receive_us: r.u64(),
                device_send_us: r.u64(),
            },
            4 => Body::Hello {
                rate_hz: r.u16(),
                device_time_us: r.u64(),
            },
            _ => {
                let device_time_us = r.u64();
                let payload = match r.u8() {
                    0 => RawPayload::Bno055(core::array::from_fn(|_| r.i16())),
                    1 => RawPayload::F32(core::array::from_fn(|_| r.f32())),
                    2 => RawPayload::Bno055SixAxis(core::array::from_fn(|_| r.i16())),
                    _ => RawPayload::F32SixAxis(core::array::from_fn(|_| r.f32())),
                };
                Body::RawSample {
                    device_time_us,
                    payload,
                }
            }
        };
        Ok(Decoded {
            packet: Self {
                board,
                boot,
                seq,
                body,
            },
            authenticated,
        })
    }
}

struct Writer<'a> {
    buf: &'a mut [u8],
    at: usize,
}

impl Writer<'_> {
    fn bytes(&mut self, b: &[u8]) {
        // `encode` sized the buffer first.
        if let Some(dst) = self.buf.get_mut(self.at..self.at + b.len()) {
            dst.copy_from_slice(b);
        }
        self.at += b.len();
    }
}

/// Reads little-endian fields; `decode` checked the length first, and a
/// short read yields zeros rather than a panic.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        if let Some(src) = self.bytes.get(self.at..self.at + N) {
            out.copy_from_slice(src);
        }
        self.at += N;
        out
    }
    fn u8(&mut self) -> u8 {
        self.take::<1>()[0]
    }
    fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.take())
    }
    fn i16(&mut self) -> i16 {
        i16::from_le_bytes(self.take())
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.take())
    }
    fn f32(&mut self) -> f32 {
        f32::from_le_bytes(self.take())
    }
}
