//! SlimeVR's tracker protocol, byte by byte: what a tracker sends (decoded
//! here, and encoded for the simulated tracker and the tests) and what the
//! server sends back.
//!
//! Read from SlimeVR-Tracker-ESP (`src/network/packets.h`,
//! `src/network/connection.cpp`) and SlimeVR-Server
//! (`server/core/src/main/java/dev/slimevr/tracking/trackers/udp/`:
//! `UDPProtocolParser.kt`, `UDPPacket.kt`, `TrackersUDPServer.kt`); written
//! from the byte layout, not copied.
//!
//! Every number is big-endian. A tracker's packet starts with `u32 type`,
//! `u64 packet number`; the server's with the same header, number 0 (the
//! handshake reply and the sensor-info acknowledgement are the
//! exceptions, see [`handshake_reply`] and [`sensor_info_ack`]).
//!
//! | type | tracker -> server | payload after the 12-byte header |
//! |---|---|---|
//! | 0 | heartbeat (the answer to the server's) | none |
//! | 1 | rotation, old firmware, sensor 0 | `f32 x, y, z, w` |
//! | 3 | handshake | `i32 board, imu, mcu, 3 x i32 unused, i32 protocol version, u8 len + firmware, 6-byte MAC, ...` |
//! | 4 | linear acceleration (gravity removed) | `f32 x, y, z, u8 sensor` |
//! | 10 | the server's ping, echoed | `i32 id` |
//! | 12 | battery | `f32 voltage, f32 level` (or `f32 level`) |
//! | 15 | sensor info | `u8 sensor, u8 status, u8 imu type, u16 config, u8 rest calibrated, u8 position, u8 data type, f32, f32` (each after `status` optional) |
//! | 17 | rotation | `u8 sensor, u8 data type, f32 x, y, z, w, u8 accuracy` |
//! | 19 | signal strength | `u8 sensor, i8 dBm` |
//! | 20 | temperature | `u8 sensor, f32 degrees C` |
//! | 22 | feature flags | flag bytes |
//! | 23 | rotation and acceleration | `u8 sensor, i16 x, y, z, w (Q15), i16 ax, ay, az (1/128 m/s^2)` |
//! | 100 | bundle | repeated `u16 len, u32 type, payload` (inner packets without a number) |
//! | 101 | compact bundle | repeated `u8 len, u8 type, payload` |

use glam::{Quat, Vec3};

/// The UDP port trackers look for the server on (and send from).
pub const PORT: u16 = 6969;

/// The bytes of every packet's header: `u32 type`, `u64 number`.
pub const HEADER_LEN: usize = 12;

/// The largest datagram a tracker sends or the receiver reads: the
/// firmware's packet buffer is 128 bytes, a bundle up to the 1472 of one
/// Ethernet frame.
pub const MAX_DATAGRAM: usize = 1472;

/// The packet types this crate reads or writes.
pub mod kind {
    /// Tracker: answer to a heartbeat. Server: (not sent; see [`HEARTBEAT`]).
    pub const HEARTBEAT_ANSWER: u32 = 0;
    /// Server: heartbeat, every 500 ms. Tracker: old firmware's rotation.
    pub const HEARTBEAT: u32 = 1;
    /// Tracker: old firmware's rotation of sensor 0 (the same number as
    /// the server's heartbeat).
    pub const ROTATION_V1: u32 = 1;
    /// Both ways: handshake.
    pub const HANDSHAKE: u32 = 3;
    /// Tracker: linear acceleration.
    pub const ACCELERATION: u32 = 4;
    /// Both ways: ping and its echo.
    pub const PING: u32 = 10;
    /// Tracker: battery.
    pub const BATTERY: u32 = 12;
    /// Tracker: sensor info. Server: its acknowledgement.
    pub const SENSOR_INFO: u32 = 15;
    /// Tracker: rotation.
    pub const ROTATION: u32 = 17;
    /// Tracker: signal strength.
    pub const SIGNAL_STRENGTH: u32 = 19;
    /// Tracker: temperature.
    pub const TEMPERATURE: u32 = 20;
    /// Both ways: feature flags.
    pub const FEATURE_FLAGS: u32 = 22;
    /// Tracker: rotation and acceleration, fixed point.
    pub const ROTATION_ACCELERATION: u32 = 23;
    /// Tracker: bundle of packets.
    pub const BUNDLE: u32 = 100;
    /// Tracker: compact bundle.
    pub const BUNDLE_COMPACT: u32 = 101;
}

/// The text of the server's handshake reply, after its first byte (3).
pub const HANDSHAKE_TEXT: &[u8; 12] = b"Hey OVR =D 5";

/// The server's feature flag that asks trackers to bundle packets (bit 0
/// of the first flag byte, `PROTOCOL_BUNDLE_SUPPORT`).
pub const FEATURE_BUNDLE: u8 = 0b0000_0001;

/// A tracker's MAC address, as its handshake reports it (self-reported:
/// anyone can claim any MAC).
///
/// Parsed from `aa:bb:cc:00:00:01` or `AA-BB-CC-00-00-01`; shown in lower
/// case with colons.
///
/// # Example
///
/// ```
/// use mimu_calib::live::slimevr::Mac;
///
/// let mac: Mac = "AA-bb-cc-00-00-01".parse()?;
/// assert_eq!(mac.0, [0xaa, 0xbb, 0xcc, 0, 0, 1]);
/// assert_eq!(mac.to_string(), "aa:bb:cc:00:00:01");
/// assert!("aa:bb:cc:00:00".parse::<Mac>().is_err());
/// # Ok::<(), mimu_calib::live::LiveError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Mac(pub [u8; 6]);

impl core::fmt::Display for Mac {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let [a, b, c, d, e, g] = self.0;
        write!(f, "{a:02x}:{b:02x}:{c:02x}:{d:02x}:{e:02x}:{g:02x}")
    }
}

impl core::str::FromStr for Mac {
    type Err = crate::live::LiveError;

    /// Six hexadecimal bytes separated by `:` or `-`, in any case.
    ///
    /// # Errors
    ///
    /// [`LiveError::BadMac`](crate::live::LiveError::BadMac) naming the text.
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let t = text.trim();
        let bad = || crate::live::LiveError::BadMac { text: t.into() };
        let mut out = [0u8; 6];
        let mut parts = t.split([':', '-']);
        for byte in &mut out {
            let part = parts.next().ok_or_else(bad)?;
            if part.len() != 2 {
                return Err(bad());
            }
            *byte = u8::from_str_radix(part, 16).map_err(|_| bad())?;
        }
        if parts.next().is_some() {
            return Err(bad());
        }
        Ok(Self(out))
    }
}

/// What is wrong with a received packet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum SlimeFault {
    /// Shorter than its header, or than its type's payload.
    Truncated {
        /// The packet's type (0 when even the header is short).
        kind: u32,
        /// The bytes its type needs.
        expected: usize,
        /// The bytes there are.
        got: usize,
    },
    /// A bundle whose inner lengths run past its end or are zero.
    BadBundle,
    /// A bundle inside a bundle.
    NestedBundle,
    /// A handshake without a MAC address (or with the all-zero one).
    NoMac,
}

impl core::fmt::Display for SlimeFault {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Truncated {
                kind,
                expected,
                got,
            } => write!(
                f,
                "a type-{kind} packet of {got} bytes, where it needs {expected}"
            ),
            Self::BadBundle => f.write_str("a bundle whose inner lengths do not fit it"),
            Self::NestedBundle => f.write_str("a bundle inside a bundle"),
            Self::NoMac => f.write_str("a handshake without a MAC address"),
        }
    }
}

/// A tracker's handshake: who it says it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Handshake<'a> {
    /// Its board type (SlimeVR's `BOARD_*` numbers).
    pub board: i32,
    /// Its first IMU's type (SlimeVR's `SensorTypeID`: 5 is the BNO055).
    pub imu: i32,
    /// Its microcontroller (1 ESP8266, 2 ESP32).
    pub mcu: i32,
    /// Its protocol version.
    pub protocol_version: i32,
    /// Its firmware's version text (ASCII; not checked).
    pub firmware: &'a [u8],
    /// Its MAC address.
    pub mac: Mac,
}

/// A tracker's sensor info (type 15): one IMU's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SensorInfo {
    /// The IMU's id on its tracker (0 for the first).
    pub sensor: u8,
    /// 0 offline, 1 ok, 2 error.
    pub status: u8,
    /// SlimeVR's `SensorTypeID` (5 is the BNO055), if sent.
    pub imu_type: Option<u8>,
    /// The configuration bits (bit 0: magnetometer enabled, bit 1:
    /// magnetometer supported), if sent (firmware from 2024 on).
    pub config: Option<u16>,
}

impl SensorInfo {
    /// Whether the IMU fuses its magnetometer (9-axis, a heading shared by
    /// every tracker that does), where the tracker says: `None` for older
    /// firmware that does not.
    #[must_use]
    pub fn magnetometer(&self) -> Option<bool> {
        self.config.map(|c| c & 1 != 0)
    }
}

/// One message of a tracker's datagram (a bundle holds several).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Message<'a> {
    /// The answer to a heartbeat (type 0).
    Heartbeat,
    /// A handshake (type 3).
    Handshake(Handshake<'a>),
    /// A rotation (type 17; type 1 from old firmware, as sensor 0, data
    /// type 1), as the crate's `glob_from_sensor` (not yet checked).
    Rotation {
        /// The IMU's id on its tracker.
        sensor: u8,
        /// 1 normal, 2 correction.
        data_type: u8,
        /// The orientation.
        quat: Quat,
        /// The fusion's accuracy byte, as sent.
        accuracy: u8,
    },
    /// A rotation with a linear acceleration (type 23), fixed point.
    RotationAcceleration {
        /// The IMU's id on its tracker.
        sensor: u8,
        /// The orientation (Q15 components; not normalised).
        quat: Quat,
        /// The linear acceleration (gravity removed), m/s^2.
        linear_acc: Vec3,
    },
    /// A linear acceleration, gravity removed (type 4): *not* the
    /// accelerometer's specific force, so never recorded as one.
    Acceleration {
        /// The IMU's id on its tracker.
        sensor: u8,
        /// m/s^2.
        linear_acc: Vec3,
    },
    /// The echo of the server's ping (type 10).
    Pong {
        /// The ping's id.
        id: i32,
    },
    /// Battery (type 12).
    Battery {
        /// Volts, where sent.
        voltage: Option<f32>,
        /// 0 to 1.
        level: f32,
    },
    /// Sensor info (type 15).
    SensorInfo(SensorInfo),
    /// Signal strength (type 19), dBm.
    SignalStrength {
        /// dBm.
        dbm: i8,
    },
    /// Temperature (type 20).
    Temperature {
        /// The IMU's id on its tracker.
        sensor: u8,
        /// Degrees Celsius.
        celsius: f32,
    },
    /// The tracker's feature flags (type 22); it asks for the server's.
    FeatureFlags,
    /// Any other type: read past, counted.
    Other {
        /// The type.
        kind: u32,
    },
}

fn need(kind: u32, p: &[u8], n: usize) -> Result<(), SlimeFault> {
    if p.len() < n {
        Err(SlimeFault::Truncated {
            kind,
            expected: n,
            got: p.len(),
        })
    } else {
        Ok(())
    }
}

fn be_f32(p: &[u8], at: usize) -> f32 {
    f32::from_be_bytes([p[at], p[at + 1], p[at + 2], p[at + 3]])
}

fn be_i32(p: &[u8], at: usize) -> i32 {
    i32::from_be_bytes([p[at], p[at + 1], p[at + 2], p[at + 3]])
}

fn be_i16(p: &[u8], at: usize) -> i16 {
    i16::from_be_bytes([p[at], p[at + 1]])
}

/// One packet's payload of type `kind` (the bytes after its header, or
/// after its type inside a bundle).
fn message(kind: u32, p: &[u8]) -> Result<Message<'_>, SlimeFault> {
    Ok(match kind {
        kind::HEARTBEAT_ANSWER => Message::Heartbeat,
        kind::ROTATION_V1 => {
            need(kind, p, 16)?;
            Message::Rotation {
                sensor: 0,
                data_type: 1,
                quat: Quat::from_xyzw(be_f32(p, 0), be_f32(p, 4), be_f32(p, 8), be_f32(p, 12)),
                accuracy: 0,
            }
        }
        kind::HANDSHAKE => {
            // board, imu, mcu, three unused, protocol version: 7 x i32
            need(kind, p, 29)?;
            let len = usize::from(p[28]);
            need(kind, p, 29 + len + 6)?;
            let firmware = &p[29..29 + len];
            let mut mac = [0u8; 6];
            mac.copy_from_slice(&p[29 + len..29 + len + 6]);
            if mac == [0; 6] {
                return Err(SlimeFault::NoMac);
            }
            Message::Handshake(Handshake {
                board: be_i32(p, 0),
                imu: be_i32(p, 4),
                mcu: be_i32(p, 8),
                protocol_version: be_i32(p, 24),
                firmware,
                mac: Mac(mac),
            })
        }
        kind::ACCELERATION => {
            need(kind, p, 12)?;
            Message::Acceleration {
                // owoTrack's app sends no sensor byte: sensor 0
                sensor: p.get(12).copied().unwrap_or(0),
                linear_acc: Vec3::new(be_f32(p, 0), be_f32(p, 4), be_f32(p, 8)),
            }
        }
        kind::PING => {
            need(kind, p, 4)?;
            Message::Pong { id: be_i32(p, 0) }
        }
        kind::BATTERY => {
            need(kind, p, 4)?;
            if p.len() >= 8 {
                Message::Battery {
                    voltage: Some(be_f32(p, 0)),
                    level: be_f32(p, 4),
                }
            } else {
                Message::Battery {
                    voltage: None,
                    level: be_f32(p, 0),
                }
            }
        }
        kind::SENSOR_INFO => {
            need(kind, p, 2)?;
            Message::SensorInfo(SensorInfo {
                sensor: p[0],
                status: p[1],
                imu_type: p.get(2).copied(),
                config: (p.len() >= 5).then(|| u16::from_be_bytes([p[3], p[4]])),
            })
        }
        kind::ROTATION => {
            need(kind, p, 19)?;
            Message::Rotation {
                sensor: p[0],
                data_type: p[1],
                quat: Quat::from_xyzw(be_f32(p, 2), be_f32(p, 6), be_f32(p, 10), be_f32(p, 14)),
                accuracy: p[18],
            }
        }
        kind::SIGNAL_STRENGTH => {
            need(kind, p, 2)?;
            Message::SignalStrength {
                dbm: i8::from_be_bytes([p[1]]),
            }
        }
        kind::TEMPERATURE => {
            need(kind, p, 5)?;
            Message::Temperature {
                sensor: p[0],
                celsius: be_f32(p, 1),
            }
        }
        kind::FEATURE_FLAGS => Message::FeatureFlags,
        kind::ROTATION_ACCELERATION => {
            need(kind, p, 15)?;
            let q15 = |at: usize| f32::from(be_i16(p, at)) / 32768.0;
            let a7 = |at: usize| f32::from(be_i16(p, at)) / 128.0;
            Message::RotationAcceleration {
                sensor: p[0],
                quat: Quat::from_xyzw(q15(1), q15(3), q15(5), q15(7)),
                linear_acc: Vec3::new(a7(9), a7(11), a7(13)),
            }
        }
        other => Message::Other { kind: other },
    })
}

/// A decoded datagram's header.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Header {
    /// Its type ([`kind::BUNDLE`] for a bundle).
    pub kind: u32,
    /// Its packet number (0 for a handshake and for echoed pings).
    pub number: u64,
}

/// Decodes one datagram from a tracker, calling `each` for every message
/// in it (one, or a bundle's), in order; returns the header.
///
/// A malformed message stops the decoding: the messages before it have
/// been given to `each`. Allocation-free.
///
/// # Errors
///
/// [`SlimeFault`] for a datagram shorter than its header, a message
/// shorter than its type needs, or a bundle that does not add up.
///
/// # Example
///
/// ```
/// use mimu_calib::live::slimevr::packet::{Message, decode, encode_rotation};
/// use mimu_calib::Quat;
///
/// let mut buf = [0u8; 64];
/// let q = Quat::from_rotation_z(0.5);
/// let n = encode_rotation(&mut buf, 7, 0, q);
/// let mut got = Vec::new();
/// let header = decode(&buf[..n], |m| got.push(m))?;
/// assert_eq!(header.number, 7);
/// assert!(matches!(got[0], Message::Rotation { sensor: 0, quat, .. } if quat == q));
/// # Ok::<(), mimu_calib::live::slimevr::SlimeFault>(())
/// ```
pub fn decode<'a>(
    bytes: &'a [u8],
    mut each: impl FnMut(Message<'a>),
) -> Result<Header, SlimeFault> {
    need(0, bytes, HEADER_LEN)?;
    let kind = u32::from_be_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
    let mut n = [0u8; 8];
    n.copy_from_slice(&bytes[4..12]);
    let header = Header {
        kind,
        number: u64::from_be_bytes(n),
    };
    let mut rest = &bytes[HEADER_LEN..];
    match kind {
        kind::BUNDLE => {
            while !rest.is_empty() {
                if rest.len() < 2 {
                    return Err(SlimeFault::BadBundle);
                }
                let len = usize::from(u16::from_be_bytes([rest[0], rest[1]]));
                if len < 4 || rest.len() < 2 + len {
                    return Err(SlimeFault::BadBundle);
                }
                let inner = &rest[2..2 + len];
                let inner_kind = u32::from_be_bytes([inner[0], inner[1], inner[2], inner[3]]);
                if matches!(inner_kind, kind::BUNDLE | kind::BUNDLE_COMPACT) {
                    return Err(SlimeFault::NestedBundle);
                }
                each(message(inner_kind, &inner[4..])?);
                rest = &rest[2 + len..];
            }
        }
        kind::BUNDLE_COMPACT => {
            while !rest.is_empty() {
                let len = usize::from(rest[0]);
                if len < 1 || rest.len() < 1 + len {
                    return Err(SlimeFault::BadBundle);
                }
                let inner = &rest[1..=len];
                let inner_kind = u32::from(inner[0]);
                if matches!(inner_kind, kind::BUNDLE | kind::BUNDLE_COMPACT) {
                    return Err(SlimeFault::NestedBundle);
                }
                each(message(inner_kind, &inner[1..])?);
                rest = &rest[1 + len..];
            }
        }
        _ => each(message(kind, rest)?),
    }
    Ok(header)
}

fn header(buf: &mut [u8], kind: u32, number: u64) -> usize {
    buf[..4].copy_from_slice(&kind.to_be_bytes());
    buf[4..12].copy_from_slice(&number.to_be_bytes());
    HEADER_LEN
}

/// The server's handshake reply: 64 bytes, `3`, `Hey OVR =D 5`, zeros
/// (`UDPProtocolParser.kt`'s `HANDSHAKE_BUFFER`; the tracker checks the
/// text, `connection.cpp` `searchForServer`). Returns its length.
///
/// # Panics
///
/// Never for a `buf` of at least 64 bytes; shorter panics (the receiver's
/// buffers are [`MAX_DATAGRAM`]).
#[must_use]
pub fn handshake_reply(buf: &mut [u8]) -> usize {
    buf[..64].fill(0);
    buf[0] = 3;
    buf[1..13].copy_from_slice(HANDSHAKE_TEXT);
    64
}

/// The server's heartbeat (type 1, number 0): the tracker answers with
/// type 0 and counts the server as alive. Returns its length.
#[must_use]
pub fn heartbeat(buf: &mut [u8]) -> usize {
    header(buf, kind::HEARTBEAT, 0)
}

/// The server's ping (type 10, number 0, `i32 id`): the tracker echoes
/// it. Returns its length.
#[must_use]
pub fn ping(buf: &mut [u8], id: i32) -> usize {
    let n = header(buf, kind::PING, 0);
    buf[n..n + 4].copy_from_slice(&id.to_be_bytes());
    n + 4
}

/// The server's acknowledgement of a sensor info: `i32 15, u8 sensor, u8
/// status`, without a packet number (`writeSensorInfoResponse`; the
/// tracker reads it from byte 4). Returns its length.
#[must_use]
pub fn sensor_info_ack(buf: &mut [u8], sensor: u8, status: u8) -> usize {
    buf[..4].copy_from_slice(&kind::SENSOR_INFO.to_be_bytes());
    buf[4] = sensor;
    buf[5] = status;
    6
}

/// The server's feature flags (type 22, number 0, one flag byte): with
/// `bundle`, [`FEATURE_BUNDLE`], so the tracker bundles its packets.
/// Returns its length.
#[must_use]
pub fn feature_flags(buf: &mut [u8], bundle: bool) -> usize {
    let n = header(buf, kind::FEATURE_FLAGS, 0);
    buf[n] = if bundle { FEATURE_BUNDLE } else { 0 };
    n + 1
}

// ---- what a tracker sends: for the simulated tracker and the tests ----

/// A tracker's handshake as current firmware sends it (number 0):
/// board 22 (SlimeVR v1.2), `imu`, MCU 2 (ESP32), three zeros, protocol version 22, the firmware
/// text, the MAC, then tracker type 0 and five empty vendor strings.
/// Returns its length.
#[must_use]
pub fn encode_handshake(buf: &mut [u8], mac: Mac, imu: i32, firmware: &str) -> usize {
    let mut n = header(buf, kind::HANDSHAKE, 0);
    for v in [22i32, imu, 2, 0, 0, 0, 22] {
        buf[n..n + 4].copy_from_slice(&v.to_be_bytes());
        n += 4;
    }
    let fw = firmware.as_bytes();
    let len = fw.len().min(255);
    #[allow(clippy::cast_possible_truncation)]
    {
        buf[n] = len as u8;
    }
    buf[n + 1..n + 1 + len].copy_from_slice(&fw[..len]);
    n += 1 + len;
    buf[n..n + 6].copy_from_slice(&mac.0);
    n += 6;
    buf[n] = 0; // tracker type: rotation
    n += 1;
    buf[n..n + 5].fill(0); // vendor name, URL, product, update address, update name
    n + 5
}

/// A rotation (type 17, data type 1, accuracy 0) of `sensor`, numbered
/// `number`. Returns its length.
#[must_use]
pub fn encode_rotation(buf: &mut [u8], number: u64, sensor: u8, q: Quat) -> usize {
    let n = header(buf, kind::ROTATION, number);
    n + rotation_payload(&mut buf[n..], sensor, q)
}

fn rotation_payload(buf: &mut [u8], sensor: u8, q: Quat) -> usize {
    buf[0] = sensor;
    buf[1] = 1;
    for (k, c) in [q.x, q.y, q.z, q.w].into_iter().enumerate() {
        buf[2 + 4 * k..6 + 4 * k].copy_from_slice(&c.to_be_bytes());
    }
    buf[18] = 0;
    19
}

/// A linear acceleration (type 4: `f32 x, y, z` in m/s², gravity removed,
/// in the sensor's frame, then the sensor's id) of `sensor`, numbered
/// `number`, as firmware sends it beside its rotations. Returns its length.
#[must_use]
pub fn encode_acceleration(buf: &mut [u8], number: u64, sensor: u8, linear: Vec3) -> usize {
    let n = header(buf, kind::ACCELERATION, number);
    n + acceleration_payload(&mut buf[n..], sensor, linear)
}

fn acceleration_payload(buf: &mut [u8], sensor: u8, linear: Vec3) -> usize {
    for (k, c) in [linear.x, linear.y, linear.z].into_iter().enumerate() {
        buf[4 * k..4 * k + 4].copy_from_slice(&c.to_be_bytes());
    }
    buf[12] = sensor;
    13
}

/// A bundle (type 100) numbered `number` of rotations, then linear
/// accelerations (type 4), one per `(sensor, ...)`. Returns its length.
#[must_use]
pub fn encode_bundle(
    buf: &mut [u8],
    number: u64,
    rotations: &[(u8, Quat)],
    accelerations: &[(u8, Vec3)],
) -> usize {
    let mut n = encode_rotation_bundle(buf, number, rotations);
    for &(sensor, a) in accelerations {
        buf[n..n + 2].copy_from_slice(&17u16.to_be_bytes()); // 4 + 13
        buf[n + 2..n + 6].copy_from_slice(&kind::ACCELERATION.to_be_bytes());
        n += 6 + acceleration_payload(&mut buf[n + 6..], sensor, a);
    }
    n
}

/// A bundle (type 100) numbered `number` of rotations, one per
/// `(sensor, q)`, as firmware that the server asked to bundle sends them.
/// Returns its length.
#[must_use]
pub fn encode_rotation_bundle(buf: &mut [u8], number: u64, rotations: &[(u8, Quat)]) -> usize {
    let mut n = header(buf, kind::BUNDLE, number);
    for &(sensor, q) in rotations {
        buf[n..n + 2].copy_from_slice(&23u16.to_be_bytes()); // 4 + 19
        buf[n + 2..n + 6].copy_from_slice(&kind::ROTATION.to_be_bytes());
        n += 6 + rotation_payload(&mut buf[n + 6..], sensor, q);
    }
    n
}

/// A sensor info (type 15) in the current firmware's layout
/// (`SensorInfoPacket`, 16 bytes): `magnetometer` sets both the enabled
/// and the supported bit. Returns its length.
#[must_use]
pub fn encode_sensor_info(
    buf: &mut [u8],
    number: u64,
    sensor: u8,
    imu_type: u8,
    magnetometer: bool,
) -> usize {
    let n = header(buf, kind::SENSOR_INFO, number);
    let config: u16 = if magnetometer { 0b11 } else { 0b10 };
    buf[n] = sensor;
    buf[n + 1] = 1; // ok
    buf[n + 2] = imu_type;
    buf[n + 3..n + 5].copy_from_slice(&config.to_be_bytes());
    buf[n + 5] = 0; // rest calibration not done
    buf[n + 6] = 0; // position: none
    buf[n + 7] = 0; // data type: rotation
    buf[n + 8..n + 16].fill(0); // the two rates, 0.0
    n + 16
}

/// A bare packet of `kind` with no payload (a heartbeat answer, a feature
/// flags request without flags). Returns its length.
#[must_use]
pub fn encode_empty(buf: &mut [u8], kind: u32, number: u64) -> usize {
    header(buf, kind, number)
}
