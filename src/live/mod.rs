//! The live system: sensor boards stream samples over UDP, the host checks
//! and admits them, keeps every board's clock, and assembles frames on its
//! own clock; a guided session takes a person through the calibration;
//! recordings reach disk as they arrive. A user of the calibration math
//! alone need not read any of this.
//!
//! | module | what | needs |
//! |---|---|---|
//! | [`wire`] | the packet format, version 2: CRC-32C, boot ids, optional HMAC tag | `no_std`, no allocation |
//! | [`clock`] | clock synchronisation with an honest error bound, and step detection | `no_std`, no allocation |
//! | [`assembly`] | one board's samples resampled at any time | `alloc` |
//! | [`receiver`] | the host's whole protocol logic, sans-IO: bytes, addresses and time in; frames, status and packets to send out | `alloc` |
//! | [`session`] | the guided N-pose / raise / T-pose session, as events any UI shows | `alloc` |
//! | `host` | the thin UDP wrapper over the receiver | `std` |
//! | `recording` | recordings streamed to CSV files, and read back in constant memory: moved to [`formats`](crate::formats)`::recording`, and still reachable here | `csv` |
//! | `sim` | simulated boards: sans-IO, and on loopback | `sim` |
//!
//! # What the host trusts
//!
//! - **Where it listens.** [`Host::bind`](host::Host::bind) takes the address;
//!   the programs default to loopback (`127.0.0.1`), and real boards need
//!   `--bind 0.0.0.0` (every interface) or the address of the interface
//!   the boards reach.
//! - **Without a key** the host trusts the network it listens on: only
//!   configured board ids are heard, each board is bound to the first
//!   source address it is heard from and its boot id, another source for
//!   it is refused (and shown), and the CRC catches corruption. Anyone who
//!   can send packets from a board's address can still pose as it.
//! - **With a key** ([`wire::Key`], feature `auth`), every packet carries an
//!   HMAC-SHA-256 tag (truncated to 16 bytes): what the key protects is
//!   *integrity* (no altered packet is accepted), *authenticity* (no packet
//!   made without the key is accepted, and a board is bound only once it
//!   answers a fresh request) and freedom from *replay* (a sequence window
//!   per boot id, and request ids used once). It does **not** give
//!   *confidentiality*: orientations travel in clear.
//! - **How a board gets its key**: 32 random bytes (`head -c 32
//!   /dev/urandom > mimu.key`), given to the host as a file and written into
//!   each board's flash (the ESP32's NVS, say) when it is set up; the key
//!   never travels on the network.
//!
//! # Errors
//!
//! The live parts' errors are one variant of the crate's [`Error`],
//! [`Error::Live`], carrying a [`LiveError`]: so a program has one error
//! type, while the calibration variants are not crowded by the network's.

pub mod assembly;
pub mod clock;
#[cfg(feature = "std")]
#[cfg_attr(docsrs, doc(cfg(feature = "std")))]
pub mod host;
pub mod receiver;
/// The crate's CSV recordings, now at `formats::recording`; this path
/// stays so that code written against it still builds.
#[cfg(feature = "csv")]
#[cfg_attr(docsrs, doc(cfg(feature = "csv")))]
pub use crate::formats::recording;
pub mod session;
#[cfg(feature = "sim")]
#[cfg_attr(docsrs, doc(cfg(feature = "sim")))]
pub mod sim;
pub mod wire;

#[allow(unused_imports)] // linked from the docs
use crate::error::Error;

/// What went wrong in the live system. Carried by [`Error::Live`].
///
/// # Example
///
/// ```
/// use mimu_calib::Error;
/// use mimu_calib::live::LiveError;
/// use mimu_calib::live::receiver::{Receiver, ReceiverOptions};
///
/// let e = Receiver::new(&[3, 3], ReceiverOptions::default()).unwrap_err();
/// assert_eq!(e, Error::Live(LiveError::DuplicateBoard { board: 3 }));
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
        fault: clock::ExchangeFault,
    },
    /// A received packet is unusable.
    BadPacket {
        /// What is wrong with it.
        fault: wire::PacketFault,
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
        phase: crate::Phase,
    },
    /// A pose started after the session ended (calibrated or failed).
    SessionEnded,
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
        }
    }
}

impl From<LiveError> for Error {
    fn from(e: LiveError) -> Self {
        Self::Live(e)
    }
}

impl From<wire::PacketFault> for Error {
    fn from(fault: wire::PacketFault) -> Self {
        Self::Live(LiveError::BadPacket { fault })
    }
}
