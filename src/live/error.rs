//! The live system's error, and the faults of the wire format and the
//! clock it carries (public at [`wire::PacketFault`](crate::live::wire::PacketFault)
//! and [`clock::ExchangeFault`](crate::live::clock::ExchangeFault)). It
//! uses only the session's [`Phase`], so that the receiver, the clock and
//! the wire format can all return it.

use crate::calib::phase::Phase;

/// Why an [`Exchange`](crate::live::clock::Exchange) is refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum ExchangeFault {
    /// A timestamp is negative or above [`MAX_TIME_US`](crate::live::clock::MAX_TIME_US).
    OutOfRange,
    /// The response arrived before the request left (`t4 < t1`).
    ResponseBeforeRequest,
    /// The board answered before it received the request (`t3 < t2`).
    AnsweredBeforeReceived,
    /// The board's time exceeds the round trip (`δ < 0`).
    NegativeDelay,
    /// The round trip `t4 - t1` is longer than the options allow.
    RoundTripTooLong,
}

impl core::error::Error for ExchangeFault {}

impl core::error::Error for PacketFault {}

impl core::fmt::Display for ExchangeFault {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::OutOfRange => "a timestamp is negative or above 2^53 us",
            Self::ResponseBeforeRequest => "the response arrived before the request left",
            Self::AnsweredBeforeReceived => "the board answered before it received the request",
            Self::NegativeDelay => "the board's time exceeds the round trip",
            Self::RoundTripTooLong => "the round trip is too long",
        })
    }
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
    /// Does not start with [`MAGIC`](crate::live::wire::MAGIC): not one of ours.
    BadMagic,
    /// Another version of the format.
    UnsupportedVersion {
        /// The version in the packet.
        found: u8,
    },
    /// The CRC does not match: the packet was corrupted on the way.
    BadChecksum,
    /// An unknown packet kind.
    UnknownKind {
        /// The kind byte.
        kind: u8,
    },
    /// Flag bits or reserved bytes that this version does not define.
    UnknownFlags {
        /// The flags byte.
        flags: u8,
    },
    /// An unknown encoding of a sample (kind 1) or a raw sample (kind 5).
    UnknownEncoding {
        /// The encoding byte.
        encoding: u8,
    },
    /// Boot id 0 from a board (0 means "unknown", and only a host sends it).
    ZeroBootId,
    /// An authenticated packet, but no key to check it with.
    KeyNeeded,
    /// The tag does not match: not made with our key.
    BadTag,
}

/// What went wrong in the live system. Carried by [`Error::Live`](crate::Error::Live).
///
/// # Example
///
/// ```
/// use mimu_calib::Error;
/// use mimu_calib::live::LiveError;
/// use mimu_calib::live::receiver::{Receiver, ReceiverOptions};
///
/// let e = Receiver::new(&[3, 3], ReceiverOptions::default()).unwrap_err();
/// assert_eq!(e, LiveError::DuplicateBoard { board: 3 });
/// assert_eq!(e.to_string(), "board 3 is configured twice");
/// // `?` into the crate's error keeps it, and its text.
/// let e = Error::from(e);
/// assert!(matches!(e, Error::Live(LiveError::DuplicateBoard { board: 3 })));
/// assert_eq!(e.to_string(), "board 3 is configured twice");
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum LiveError {
    /// A frame rate, latency or period that is not positive and finite.
    BadRate,
    /// A board id given twice.
    DuplicateBoard {
        /// The id.
        board: u16,
    },
    /// A clock-synchronisation exchange whose timestamps cannot be.
    BadExchange {
        /// What is wrong with them.
        fault: ExchangeFault,
    },
    /// A received packet is unusable.
    BadPacket {
        /// What is wrong with it.
        fault: PacketFault,
    },
    /// A key file that is not a key.
    BadKey {
        /// What is wrong with it.
        reason: alloc::string::String,
    },
    /// A pose started while boards are not live (a guided session's
    /// button pressed too early).
    BoardsNotLive {
        /// The sensors whose boards are not live, by name.
        not_live: alloc::vec::Vec<alloc::string::String>,
    },
    /// The T-pose started before the N-pose was recorded.
    NPoseFirst,
    /// A pose started while another is being recorded.
    PoseInProgress {
        /// The pose being recorded.
        phase: Phase,
    },
    /// A pose started after the session ended (calibrated or failed).
    SessionEnded,
    /// A key, packet or buffer with the wrong number of bytes.
    WrongLength {
        /// The number of bytes expected (the least, for a buffer or key).
        expected: usize,
        /// The number received.
        got: usize,
    },
    /// A SlimeVR IMU (tracker MAC and sensor id) given twice.
    DuplicateImu {
        /// The IMU, as `mac/sensor`.
        imu: alloc::string::String,
    },
    /// A MAC address that is not six hexadecimal bytes.
    BadMac {
        /// The text given.
        text: alloc::string::String,
    },
    /// A socket (or the key file) failed: binding, receiving, sending.
    #[cfg(feature = "std")]
    #[cfg_attr(docsrs, doc(cfg(feature = "std")))]
    Io {
        /// The kind of the underlying error.
        #[cfg_attr(feature = "serde", serde(with = "crate::math::io::io_kind"))]
        kind: std::io::ErrorKind,
        /// The underlying error, as text, after what was being done where
        /// it is known (`bind 127.0.0.1:5555: ...`).
        reason: alloc::string::String,
        /// The underlying error itself (not serialized).
        #[cfg_attr(feature = "serde", serde(skip))]
        source: crate::math::io::IoSource,
    },
    /// A recording was asked of a live application given no way to open
    /// one ([`LiveOptions::open`](crate::live::app::LiveOptions::open)).
    NoRecording,
    /// A sensor (board) index is out of range.
    NoSuchSensor {
        /// The index that was given.
        sensor: usize,
        /// The number of sensors.
        n_sensors: usize,
    },
}

impl core::fmt::Display for LiveError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::BadRate => f.write_str("a rate, latency or period is not positive and finite"),
            Self::DuplicateBoard { board } => write!(f, "board {board} is configured twice"),
            Self::BadExchange { fault } => write!(f, "impossible clock exchange: {fault}"),
            Self::BadPacket { fault } => write!(f, "bad packet: {fault}"),
            Self::BadKey { reason } => write!(f, "bad key: {reason}"),
            Self::BoardsNotLive { not_live } => write!(
                f,
                "not every board is live yet (waiting for {}): start the pose once they are",
                not_live.join(", ")
            ),
            Self::NPoseFirst => f.write_str("record the N-pose first, then the T-pose"),
            Self::PoseInProgress { phase } => {
                write!(f, "the {phase} is being recorded: wait until it is done")
            }
            Self::SessionEnded => f.write_str("the session has ended: start a new one"),
            Self::WrongLength { expected, got } => {
                write!(f, "expected {expected} elements, got {got}")
            }
            Self::DuplicateImu { imu } => write!(f, "IMU {imu} is configured twice"),
            Self::BadMac { text } => write!(
                f,
                "{text:?} is not a MAC address (six hexadecimal bytes, aa:bb:cc:00:00:01)"
            ),
            Self::NoRecording => f.write_str("this live application records nowhere"),
            #[cfg(feature = "std")]
            Self::Io { reason, .. } => write!(f, "network input/output failed: {reason}"),
            Self::NoSuchSensor { sensor, n_sensors } => write!(
                f,
                "sensor index {sensor} is out of range for {n_sensors} sensors"
            ),
        }
    }
}

impl core::error::Error for LiveError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            #[cfg(feature = "std")]
            Self::Io { source, .. } => source.as_source(),
            Self::BadExchange { fault } => Some(fault),
            Self::BadPacket { fault } => Some(fault),
            _ => None,
        }
    }
}

#[cfg(feature = "std")]
impl LiveError {
    /// A failed socket (or key file) operation, `what` saying which,
    /// keeping `e`.
    pub(crate) fn io(what: &str, e: std::io::Error) -> Self {
        Self::Io {
            kind: e.kind(),
            reason: alloc::format!("{what}: {e}"),
            source: crate::math::io::IoSource::of(e),
        }
    }
}

impl From<PacketFault> for LiveError {
    fn from(fault: PacketFault) -> Self {
        Self::BadPacket { fault }
    }
}
