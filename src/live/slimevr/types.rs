//! What the SlimeVR receiver takes and gives: the IMUs it listens for, its
//! options, each IMU's status and counters, the outcome of a datagram,
//! and what discovery heard.

use alloc::string::String;
use alloc::vec::Vec;
use core::net::SocketAddr;

use crate::live::receiver::BoardState;
use crate::live::slimevr::packet::{Mac, SlimeFault};

/// One IMU of a SlimeVR tracker: the tracker's MAC and the IMU's id on it
/// (0 for the first; a tracker with an extension IMU has 0 and 1). Each is
/// a sensor of its own in the frames.
///
/// # Example
///
/// ```
/// use mimu_calib::live::slimevr::ImuId;
///
/// let imu = ImuId { mac: "aa:bb:cc:00:00:01".parse()?, sensor: 1 };
/// assert_eq!(imu.to_string(), "aa:bb:cc:00:00:01/1");
/// # Ok::<(), mimu_calib::live::LiveError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ImuId {
    /// The tracker's MAC address.
    pub mac: Mac,
    /// The IMU's id on the tracker.
    pub sensor: u8,
}

impl core::fmt::Display for ImuId {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}/{}", self.mac, self.sensor)
    }
}

/// The SlimeVR receiver's options. The defaults are SlimeVR-Server's own
/// rates where it has one.
#[derive(Debug, Clone)]
pub struct SlimeOptions {
    /// Frames per second.
    pub rate_hz: f64,
    /// How far behind the host clock frames are made, seconds: the time a
    /// bundle of about 10 ms and the network take, with room.
    pub latency_s: f64,
    /// How often each bound tracker gets a heartbeat, seconds (the
    /// server's 500 ms; a tracker that hears nothing for 3 s drops the
    /// connection).
    pub heartbeat_period_s: f64,
    /// How often each bound tracker gets a ping, seconds (the server's
    /// 500 ms): its echo gives the round trip.
    pub ping_period_s: f64,
    /// A tracker from which nothing at all (not even a heartbeat's answer)
    /// has come for this long is stale, seconds (the server's 1 s).
    pub stale_after_s: f64,
    /// A handshake for a bound MAC from another address is refused while
    /// the bound address has been heard within this long, seconds; after
    /// that, the tracker is rebound to the new address (it got a new one).
    /// The default, 1 s, is [`SlimeOptions::stale_after_s`]'s: another
    /// address is refused while the tracker is live. It must stay well
    /// above the heartbeat period: a still tracker is normally silent for
    /// up to 500 ms between its answers.
    pub rebind_silence_s: f64,
    /// How far a value's arrival may trail its measurement within a
    /// bundle, seconds: the firmware bundles about 10 ms of packets.
    pub bundle_jitter_s: f64,
    /// The round trip assumed before a tracker's first ping is answered,
    /// seconds.
    pub assumed_round_trip_s: f64,
    /// An IMU whose value's time bound is wider than this is absent from
    /// the frames, microseconds (a slow network).
    pub max_time_bound_us: f64,
    /// How long a refused source or a reboot shows in the state, seconds.
    pub shown_s: f64,
    /// The seed of the ping ids (any value; fixed for reproducible tests).
    pub seed: u64,
}

impl Default for SlimeOptions {
    fn default() -> Self {
        Self {
            rate_hz: 100.0,
            latency_s: 0.06,
            heartbeat_period_s: 0.5,
            ping_period_s: 0.5,
            stale_after_s: 1.0,
            rebind_silence_s: 1.0,
            bundle_jitter_s: 0.01,
            assumed_round_trip_s: 0.05,
            max_time_bound_us: 100_000.0,
            shown_s: 2.0,
            seed: 0x0073_6c69_6d65_7672,
        }
    }
}

/// One IMU's counters, since the receiver began.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ImuCounters {
    /// Rotations received and kept.
    pub rotations: u64,
    /// Rotations refused by the crate's quaternion rule (NaN, not unit).
    pub invalid: u64,
    /// Linear accelerations received (types 4 and 23): gravity removed, so
    /// not the accelerometer's reading as sent; a frame's
    /// [`acc_sensor`](crate::live::receiver::Frame::acc_sensor) adds gravity
    /// back to the one sent with (or within 20 ms of) its rotation.
    pub linear_accelerations: u64,
    /// Handshakes or packets for its tracker from another address while
    /// the bound one was live: refused.
    pub source_refused: u64,
    /// Handshakes again from the bound address (reboots and reconnects).
    pub reboots: u64,
    /// Packets of its tracker refused because their number was not newer
    /// than the last (late, duplicated or replayed).
    pub out_of_order: u64,
    /// Packets of its tracker lost on the way: the gaps in their numbers
    /// (every packet is numbered, rotations or not).
    pub lost_packets: u64,
    /// Pings sent to its tracker.
    pub pings: u64,
    /// Pings its tracker echoed.
    pub pongs: u64,
}

/// One IMU's status.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ImuStatus {
    /// The IMU.
    pub imu: ImuId,
    /// Its state, in the words of the crate's own receiver
    /// ([`BoardState`]): `Silent` before its tracker's handshake, `Live`,
    /// `Stale` when nothing has come for [`SlimeOptions::stale_after_s`],
    /// `Rebooted` and `SourceRefused` for a while after either.
    pub state: BoardState,
    /// Its counters.
    pub counters: ImuCounters,
    /// Rotations per second over the last second.
    pub rate_hz: f64,
    /// Seconds since its tracker's last packet (infinite if never).
    pub age_s: f64,
    /// The bound on its values' times now, microseconds (infinite before
    /// its tracker is bound).
    pub time_bound_us: f64,
    /// The address its tracker is bound to.
    pub source: Option<SocketAddr>,
    /// Its type, SlimeVR's `SensorTypeID` (5 is the BNO055), where the
    /// tracker said.
    pub imu_type: Option<u8>,
    /// Whether it fuses its magnetometer (9-axis: a heading shared with
    /// every other 9-axis IMU), where the tracker said (firmware from 2024
    /// on); `Some(false)` is 6-axis, its heading its own.
    pub magnetometer: Option<bool>,
    /// Its tracker's round trip, from the last ping, milliseconds.
    pub round_trip_ms: Option<f64>,
}

/// The receiver's own counters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SlimeCounters {
    /// Datagrams handled.
    pub packets: u64,
    /// Datagrams that do not parse.
    pub malformed: u64,
    /// Datagrams from an address no tracker is bound to (other than
    /// handshakes).
    pub unknown_source: u64,
    /// Handshakes from MACs not in the list (no answer sent).
    pub unknown_mac: u64,
    /// Rotations for an IMU id its tracker has but the list does not.
    pub unknown_sensor: u64,
    /// Messages of a type the receiver does not use (read past).
    pub unknown_kind: u64,
    /// Replies dropped because too many were waiting (a flood of
    /// handshakes).
    pub replies_dropped: u64,
}

/// Why a datagram, or a message in it, was not used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum SlimeRefusal {
    /// It does not parse.
    Malformed(SlimeFault),
    /// A handshake from a MAC not in the list.
    UnknownMac(Mac),
    /// From an address no tracker is bound to.
    UnknownSource,
    /// A handshake for a live tracker from another address.
    SourceRefused,
    /// A packet number not newer than the last.
    OutOfOrder,
}

/// What [`SlimeReceiver::handle`](super::SlimeReceiver::handle) did with a
/// datagram.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlimeHandled {
    /// It was taken: this many rotations were kept (0 for a heartbeat's
    /// answer, a sensor info, ...), from this tracker (its index, whose MAC
    /// [`SlimeReceiver::tracker_mac`](super::SlimeReceiver::tracker_mac)
    /// gives).
    Taken {
        /// The tracker's index.
        tracker: usize,
        /// Rotations kept.
        rotations: usize,
    },
    /// A handshake, answered: the tracker is bound to its source.
    Bound {
        /// The tracker's index.
        tracker: usize,
    },
    /// It was refused.
    Refused(SlimeRefusal),
}

/// An IMU that discovery heard: what a `--trackers` line needs, and what
/// the tracker said about it.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Heard {
    /// The IMU.
    pub imu: ImuId,
    /// Its type, SlimeVR's `SensorTypeID`, where said.
    pub imu_type: Option<u8>,
    /// Whether it fuses its magnetometer, where said.
    pub magnetometer: Option<bool>,
    /// Its tracker's firmware version text.
    pub firmware: String,
    /// Its rotations per second, over all the time it was heard.
    pub rotations_per_s: f64,
    /// Where its tracker is.
    pub source: Option<SocketAddr>,
}

/// SlimeVR's name of an IMU type (`SensorTypeID`), `"unknown"` for a
/// number it does not have.
///
/// # Example
///
/// ```
/// use mimu_calib::live::slimevr::imu_type_name;
///
/// assert_eq!(imu_type_name(5), "BNO055");
/// assert_eq!(imu_type_name(200), "unknown");
/// ```
#[must_use]
pub fn imu_type_name(imu_type: u8) -> &'static str {
    // SlimeVR-Tracker-ESP src/consts.h, enum class SensorTypeID
    const NAMES: [&str; 19] = [
        "unknown",
        "MPU9250",
        "MPU6500",
        "BNO080",
        "BNO085",
        "BNO055",
        "MPU6050",
        "BNO086",
        "BMI160",
        "ICM20948",
        "ICM42688",
        "BMI270",
        "LSM6DS3TRC",
        "LSM6DSV",
        "LSM6DSO",
        "LSM6DSR",
        "ICM45686",
        "ICM45605",
        "ADC resistance",
    ];
    NAMES
        .get(usize::from(imu_type))
        .copied()
        .unwrap_or("unknown")
}

/// Reads a trackers file: one line per IMU, `mac,sensor_id,segment`
/// (`aa:bb:cc:00:00:01,0,pelvis`); a header line (`mac,...`), blank lines
/// and `#` comments are allowed; MACs in any case, with `:` or `-`.
///
/// # Errors
///
/// [`FileError::BadCsvLine`](crate::formats::FileError::BadCsvLine)
/// naming the line: a missing field, a MAC or id that does not parse, an
/// IMU or a segment given twice.
///
/// # Example
///
/// ```
/// use mimu_calib::live::slimevr::read_trackers;
///
/// let text = "mac,sensor_id,segment\n# the waist tracker\nAA-BB-CC-00-00-01,0,pelvis\naa:bb:cc:00:00:02,0,r_thigh\n";
/// let lines = read_trackers(text)?;
/// assert_eq!(lines.len(), 2);
/// assert_eq!(lines[0].0.to_string(), "aa:bb:cc:00:00:01/0");
/// assert_eq!(lines[1].1, "r_thigh");
/// assert!(read_trackers("aa:bb:cc:00:00:01,0,pelvis\naa:bb:cc:00:00:01,0,thorax\n").is_err());
/// # Ok::<(), mimu_calib::formats::FileError>(())
/// ```
pub fn read_trackers(text: &str) -> Result<Vec<(ImuId, String)>, crate::formats::FileError> {
    let mut out: Vec<(ImuId, String)> = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let bad = |reason: String| crate::formats::FileError::BadCsvLine { line, reason };
        // a spreadsheet's byte-order mark before the first line is not text
        let raw = if k == 0 {
            raw.trim_start_matches('\u{feff}')
        } else {
            raw
        };
        let t = raw.split('#').next().unwrap_or("").trim();
        if t.is_empty() || (out.is_empty() && t.to_ascii_lowercase().starts_with("mac,")) {
            continue;
        }
        let fields: Vec<&str> = t.split(',').map(str::trim).collect();
        let [mac, sensor, segment] = fields[..] else {
            return Err(bad(alloc::format!(
                "{} fields where a line is mac,sensor_id,segment",
                fields.len()
            )));
        };
        let mac: Mac = mac.parse().map_err(|e| bad(alloc::format!("{e}")))?;
        let sensor: u8 = sensor.parse().map_err(|_| {
            bad(alloc::format!(
                "sensor id {sensor:?} is not a number from 0 to 255"
            ))
        })?;
        if segment.is_empty() {
            return Err(bad("no segment".into()));
        }
        let imu = ImuId { mac, sensor };
        if out.iter().any(|(i, _)| *i == imu) {
            return Err(bad(alloc::format!("IMU {imu} is given twice")));
        }
        if out.iter().any(|(_, s)| s == segment) {
            return Err(bad(alloc::format!("segment {segment:?} is given twice")));
        }
        out.push((imu, segment.into()));
    }
    Ok(out)
}
