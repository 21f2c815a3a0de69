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
//! | [`resample`](crate::resample) | one board's samples resampled at any time (with the math: the offline readers use it too) | `alloc` |
//! | [`receiver`] | the host's whole protocol logic, sans-IO: bytes, addresses and time in; frames, status and packets to send out | `alloc` |
//! | [`session`] | the guided N-pose / raise / T-pose session, as events any UI shows | `alloc` |
//! | `app` | the paper's whole live application, sans-IO: frames and buttons in; the session, the pipeline, the recording's control; what a person is shown out | `std` |
//! | [`slimevr`] | SlimeVR's tracker protocol, received sans-IO like the receiver: existing SlimeVR trackers as sensors | `alloc` |
//! | `host` | the thin UDP wrapper over either receiver (the `Protocol` trait) | `std` |
//! | recordings | streamed to CSV files as they arrive, and read back: [`formats`](crate::formats)`::recording` | `csv` |
//! | `sim` | simulated boards and SlimeVR trackers: sans-IO, and on loopback | `sim` |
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
//! The live parts return [`LiveError`]: the receiver, the clock, the wire
//! format, and the host's and the simulated boards' sockets
//! ([`LiveError::Io`], the `io::Error` kept as its source). The crate's
//! [`Error`](crate::Error) is left to what crosses into the calibration,
//! the pipeline or the recordings (the guided session, the live
//! application); `?` turns a `LiveError` into
//! [`Error::Live`](crate::Error::Live).

#[cfg(feature = "std")]
#[cfg_attr(docsrs, doc(cfg(feature = "std")))]
pub mod app;
pub mod clock;
mod error;
#[cfg(feature = "std")]
#[cfg_attr(docsrs, doc(cfg(feature = "std")))]
pub mod host;
pub mod receiver;
pub mod session;
#[cfg(feature = "sim")]
#[cfg_attr(docsrs, doc(cfg(feature = "sim")))]
pub mod sim;
pub mod slimevr;
pub mod wire;

pub use error::LiveError;
