//! The UDP wire format between sensor boards and the host: one sensor
//! sample per packet, and the clock-synchronisation exchange. `no_std`, no
//! allocation: boards encode with it too.
//!
//! Every packet is little-endian and starts with a 4-byte header:
//!
//! ```text
//! offset size  field
//! 0      2     magic "MC" (0x4d 0x43)
//! 2      1     version (1)
//! 3      1     kind: 1 sample, 2 sync request, 3 sync response
//!
//! kind 1, sample (27 or 35 bytes)
//! 4      2     sensor id (u16)
//! 6      4     sequence number (u32, +1 per sample, wraps)
//! 10     8     device timestamp, microseconds (u64)
//! 18     1     encoding: 0 BNO055 raw (i16 x 4, 1 LSB = 2^-14), 1 f32 x 4
//! 19     8|16  quaternion, w x y z
//!
//! kind 2, sync request (host -> board, 18 bytes)
//! 4      2     sensor id
//! 6      4     request id (u32)
//! 10     8     t1: host send time, microseconds (echoed back)
//!
//! kind 3, sync response (board -> host, 34 bytes)
//! 4      2     sensor id
//! 6      4     request id
//! 10     8     t1, as received
//! 18     8     t2: device receive time, microseconds
//! 26     8     t3: device send time, microseconds
//! ```
//!
//! The host stamps t4 when a response arrives; [`crate::clock`] turns the
//! four into an offset and a delay. The decoder checks the structure (size,
//! magic, version, kind, encoding) and nothing else: the quaternion is
//! checked where it is used, by the calibrator or the run-time path.

use glam::Quat;

use crate::error::Error;

/// The wire format's version.
pub const VERSION: u8 = 1;

/// The two bytes every packet starts with.
pub const MAGIC: [u8; 2] = *b"MC";

/// The largest packet, in bytes: a buffer this long takes any of them.
pub const MAX_PACKET: usize = 35;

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
    /// use mimu_calib::{Quat, wire::Payload};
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
}

/// One packet.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Packet {
    /// One sensor sample: `glob_from_sensor` at a device time.
    Sample {
        /// The sensor (board) id.
        sensor: u16,
        /// The sequence number: +1 per sample, so that losses show.
        seq: u32,
        /// The device's clock at the sample, microseconds.
        device_time_us: u64,
        /// The quaternion.
        payload: Payload,
    },
    /// The host asks a board for its clock.
    SyncRequest {
        /// The board's id.
        sensor: u16,
        /// Pairs the response with the request.
        request: u32,
        /// t1: the host's clock when sending, microseconds.
        host_send_us: u64,
    },
    /// A board's answer.
    SyncResponse {
        /// The board's id.
        sensor: u16,
        /// The request answered.
        request: u32,
        /// t1, echoed.
        host_send_us: u64,
        /// t2: the device's clock on receiving the request, microseconds.
        device_receive_us: u64,
        /// t3: the device's clock on sending this response, microseconds.
        device_send_us: u64,
    },
}

/// What is wrong with a received packet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum PacketFault {
    /// Shorter than its kind needs.
    Truncated {
        /// The size its kind needs.
        expected: usize,
        /// The size received.
        got: usize,
    },
    /// Longer than its kind allows.
    Oversized {
        /// The size its kind needs.
        expected: usize,
        /// The size received.
        got: usize,
    },
    /// Does not start with [`MAGIC`]: not one of ours.
    BadMagic,
    /// Another version of the format.
    UnsupportedVersion {
        /// The version in the packet.
        found: u8,
    },
    /// An unknown packet kind.
    UnknownKind {
        /// The kind byte.
        kind: u8,
    },
    /// An unknown quaternion encoding.
    UnknownEncoding {
        /// The encoding byte.
        encoding: u8,
    },
}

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
                    "wire format version {found}, this build speaks {VERSION}"
                )
            }
            Self::UnknownKind { kind } => write!(f, "unknown packet kind {kind}"),
            Self::UnknownEncoding { encoding } => {
                write!(f, "unknown quaternion encoding {encoding}")
            }
        }
    }
}

const HEADER: usize = 4;

impl Packet {
    /// The encoded size in bytes.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::wire::{Packet, Payload};
    ///
    /// let p = Packet::Sample { sensor: 3, seq: 0, device_time_us: 0, payload: Payload::Bno055Raw([16384, 0, 0, 0]) };
    /// assert_eq!(p.encoded_len(), 27);
    /// ```
    #[must_use]
    pub const fn encoded_len(&self) -> usize {
        match self {
            Self::Sample {
                payload: Payload::Bno055Raw(_),
                ..
            } => HEADER + 15 + 8,
            Self::Sample {
                payload: Payload::F32(_),
                ..
            } => HEADER + 15 + 16,
            Self::SyncRequest { .. } => HEADER + 14,
            Self::SyncResponse { .. } => HEADER + 30,
        }
    }

    /// Encodes the packet into the front of `buf`; returns its length.
    ///
    /// # Errors
    ///
    /// [`Error::WrongLength`] if `buf` is shorter than
    /// [`encoded_len`](Packet::encoded_len) (expected that, got its length).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::wire::{MAX_PACKET, Packet, Payload};
    ///
    /// let p = Packet::SyncRequest { sensor: 1, request: 7, host_send_us: 123 };
    /// let mut buf = [0u8; MAX_PACKET];
    /// let n = p.encode(&mut buf)?;
    /// assert_eq!(Packet::decode(&buf[..n]), Ok(p));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn encode(&self, buf: &mut [u8]) -> Result<usize, Error> {
        let len = self.encoded_len();
        if buf.len() < len {
            return Err(Error::WrongLength {
                expected: len,
                got: buf.len(),
            });
        }
        let mut w = Writer { buf, at: 0 };
        w.bytes(&MAGIC);
        w.bytes(&[VERSION]);
        match *self {
            Self::Sample {
                sensor,
                seq,
                device_time_us,
                payload,
            } => {
                w.bytes(&[1]);
                w.bytes(&sensor.to_le_bytes());
                w.bytes(&seq.to_le_bytes());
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
            Self::SyncRequest {
                sensor,
                request,
                host_send_us,
            } => {
                w.bytes(&[2]);
                w.bytes(&sensor.to_le_bytes());
                w.bytes(&request.to_le_bytes());
                w.bytes(&host_send_us.to_le_bytes());
            }
            Self::SyncResponse {
                sensor,
                request,
                host_send_us,
                device_receive_us,
                device_send_us,
            } => {
                w.bytes(&[3]);
                w.bytes(&sensor.to_le_bytes());
                w.bytes(&request.to_le_bytes());
                w.bytes(&host_send_us.to_le_bytes());
                w.bytes(&device_receive_us.to_le_bytes());
                w.bytes(&device_send_us.to_le_bytes());
            }
        }
        Ok(w.at)
    }

    /// Decodes one packet: exactly `bytes`, no more, no less.
    ///
    /// # Errors
    ///
    /// [`PacketFault`] for a packet that is truncated, oversized, not ours,
    /// of another version, or of an unknown kind or encoding. Never panics
    /// and never allocates, whatever the bytes.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::wire::{Packet, PacketFault};
    ///
    /// assert_eq!(Packet::decode(b"MC\x02\x01"), Err(PacketFault::UnsupportedVersion { found: 2 }));
    /// assert_eq!(Packet::decode(b"hello"), Err(PacketFault::BadMagic));
    /// ```
    pub fn decode(bytes: &[u8]) -> Result<Self, PacketFault> {
        let got = bytes.len();
        if got < HEADER {
            return Err(PacketFault::Truncated {
                expected: HEADER,
                got,
            });
        }
        if bytes[..2] != MAGIC {
            return Err(PacketFault::BadMagic);
        }
        if bytes[2] != VERSION {
            return Err(PacketFault::UnsupportedVersion { found: bytes[2] });
        }
        let kind = bytes[3];
        let expected = match kind {
            1 => {
                // the encoding byte decides the length
                if got < HEADER + 15 {
                    return Err(PacketFault::Truncated {
                        expected: HEADER + 15,
                        got,
                    });
                }
                match bytes[HEADER + 14] {
                    0 => HEADER + 15 + 8,
                    1 => HEADER + 15 + 16,
                    encoding => return Err(PacketFault::UnknownEncoding { encoding }),
                }
            }
            2 => HEADER + 14,
            3 => HEADER + 30,
            kind => return Err(PacketFault::UnknownKind { kind }),
        };
        if got < expected {
            return Err(PacketFault::Truncated { expected, got });
        }
        if got > expected {
            return Err(PacketFault::Oversized { expected, got });
        }
        let mut r = Reader { bytes, at: HEADER };
        Ok(match kind {
            1 => {
                let sensor = r.u16();
                let seq = r.u32();
                let device_time_us = r.u64();
                let payload = if r.u8() == 0 {
                    Payload::Bno055Raw([r.i16(), r.i16(), r.i16(), r.i16()])
                } else {
                    Payload::F32([r.f32(), r.f32(), r.f32(), r.f32()])
                };
                Self::Sample {
                    sensor,
                    seq,
                    device_time_us,
                    payload,
                }
            }
            2 => Self::SyncRequest {
                sensor: r.u16(),
                request: r.u32(),
                host_send_us: r.u64(),
            },
            _ => Self::SyncResponse {
                sensor: r.u16(),
                request: r.u32(),
                host_send_us: r.u64(),
                device_receive_us: r.u64(),
                device_send_us: r.u64(),
            },
        })
    }
}

struct Writer<'a> {
    buf: &'a mut [u8],
    at: usize,
}

impl Writer<'_> {
    fn bytes(&mut self, b: &[u8]) {
        // `encode` checked the length first.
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
