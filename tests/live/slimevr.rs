//! SlimeVR's tracker protocol: byte-exact vectors made from the firmware's
//! and the server's own layouts (each cites its file), and the sans-IO
//! receiver under every fault, deterministically.
//!
//! Sources, read with `fetch`: SlimeVR-Tracker-ESP at 12f4b22
//! (`src/network/packets.h`, `src/network/connection.cpp`) and
//! SlimeVR-Server at 5549763
//! (`server/core/src/main/java/dev/slimevr/tracking/trackers/udp/`).

use std::net::SocketAddr;

use mimu_calib::Quat;
use mimu_calib::live::receiver::BoardState;
use mimu_calib::live::slimevr::packet::{self, Message, kind};
use mimu_calib::live::slimevr::{
    ImuId, Mac, SlimeFault, SlimeHandled, SlimeOptions, SlimeReceiver, SlimeRefusal,
};
use proptest::prelude::*;

const MAC: Mac = Mac([0xaa, 0xbb, 0xcc, 0x00, 0x00, 0x01]);
const MAC2: Mac = Mac([0xaa, 0xbb, 0xcc, 0x00, 0x00, 0x02]);

fn addr(s: &str) -> SocketAddr {
    s.parse().expect("an address")
}

fn decode_all(bytes: &[u8]) -> (Result<packet::Header, SlimeFault>, Vec<Message<'_>>) {
    let mut out = Vec::new();
    let header = packet::decode(bytes, |m| out.push(m));
    (header, out)
}

/// `f32` as the firmware's `BigEndian<float>` puts it on the wire.
fn be(f: f32) -> [u8; 4] {
    f.to_be_bytes()
}

// ---------- byte-exact vectors ----------

/// `RotationDataPacket` (packets.h, struct at line 151): `uint8_t
/// sensorId, uint8_t dataType, BigEndian<float> x, y, z, w, uint8_t
/// accuracyInfo`, after `sendPacketType` (4 bytes: 0, 0, 0, type) and
/// `sendPacketNumber` (u64), connection.cpp lines 150-190.
#[test]
fn a_rotation_packet_is_byte_exact_with_the_firmwares_layout() {
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let mut bytes = vec![0, 0, 0, 17, 0, 0, 0, 0, 0, 0, 0, 5, 1, 1];
    for c in [0.0, 0.0, h, h] {
        bytes.extend(be(c));
    }
    bytes.push(0);
    assert_eq!(bytes.len(), 12 + 19);
    let (header, msgs) = decode_all(&bytes);
    assert_eq!(
        header,
        Ok(packet::Header {
            kind: 17,
            number: 5
        })
    );
    assert_eq!(
        msgs,
        [Message::Rotation {
            sensor: 1,
            data_type: 1,
            quat: Quat::from_xyzw(0.0, 0.0, h, h),
            accuracy: 0
        }]
    );
    // and our simulated tracker writes the same bytes
    let mut buf = [0u8; 64];
    let n = packet::encode_rotation(&mut buf, 5, 1, Quat::from_xyzw(0.0, 0.0, h, h));
    assert_eq!(&buf[..n], &bytes[..]);
    // the accuracy byte is the fusion's, as sent
    bytes[30] = 3;
    assert!(matches!(
        decode_all(&bytes).1[..],
        [Message::Rotation { accuracy: 3, .. }]
    ));
}

/// `sendTrackerDiscovery` (connection.cpp line 356): `sendInt(BOARD)`,
/// `sendInt(imu type)`, `sendInt(HARDWARE_MCU)`, three `sendInt(0)`,
/// `sendInt(PROTOCOL_VERSION)`, `sendShortString(FIRMWARE_VERSION)`, the
/// 6-byte MAC, `sendByte(TRACKER_TYPE)`, five short strings; number 0.
/// Values: `BOARD_SLIMEVR_V1_2` = 22 (consts.h line 97), BNO055 = 5, ESP32 =
/// 2 (consts.h line 148), `PROTOCOL_VERSION` = 22 (debug.h line 99).
#[test]
fn a_handshake_is_byte_exact_with_the_firmwares_layout() {
    let mut bytes = vec![0, 0, 0, 3, 0, 0, 0, 0, 0, 0, 0, 0];
    for v in [22i32, 5, 2, 0, 0, 0, 22] {
        bytes.extend(v.to_be_bytes());
    }
    bytes.push(5);
    bytes.extend(b"0.6.3");
    bytes.extend(MAC.0);
    bytes.push(0); // tracker type
    bytes.extend([0, 0, 0, 0, 0]); // vendor name, URL, product, update address, update name
    let (header, msgs) = decode_all(&bytes);
    assert_eq!(header.map(|h| (h.kind, h.number)), Ok((3, 0)));
    let [Message::Handshake(h)] = msgs[..] else {
        unreachable!("{msgs:?}")
    };
    assert_eq!(
        (h.board, h.imu, h.mcu, h.protocol_version, h.firmware, h.mac),
        (22, 5, 2, 22, &b"0.6.3"[..], MAC)
    );
    let mut buf = [0u8; 128];
    let n = packet::encode_handshake(&mut buf, MAC, 5, "0.6.3");
    assert_eq!(&buf[..n], &bytes[..]);
    // an old tracker's handshake stops after the MAC: still read
    let (_, msgs) = decode_all(&bytes[..bytes.len() - 6]);
    assert!(matches!(msgs[..], [Message::Handshake(h)] if h.mac == MAC));
    // no MAC (or all zeros, as the server treats it): refused
    let cut = bytes.len() - 12;
    assert!(matches!(
        decode_all(&bytes[..cut]).0,
        Err(SlimeFault::Truncated { kind: 3, .. })
    ));
    let mut zero = bytes.clone();
    zero[cut..cut + 6].fill(0);
    assert_eq!(decode_all(&zero).0, Err(SlimeFault::NoMac));
}

/// `endPacket` in bundle mode (connection.cpp line 61): the first inner
/// packet writes `sendPacketType(Bundle)` and `sendPacketNumber()`, then
/// each inner packet is `sendShort(len)` and its bytes: its type (4
/// bytes) and payload, no number (`sendPacketNumber` writes nothing in a
/// bundle, line 158).
#[test]
fn a_bundle_is_byte_exact_with_the_firmwares_layout() {
    let q = |k: u8| Quat::from_rotation_z(f32::from(k) * 0.1);
    let mut bytes = vec![0, 0, 0, 100, 0, 0, 0, 0, 0, 0, 0, 42];
    for sensor in 0..3u8 {
        bytes.extend(23u16.to_be_bytes());
        bytes.extend([0, 0, 0, 17, sensor, 1]);
        let r = q(sensor);
        for c in [r.x, r.y, r.z, r.w] {
            bytes.extend(be(c));
        }
        bytes.push(0);
    }
    // and a heartbeat answer in the same bundle: type only
    bytes.extend(4u16.to_be_bytes());
    bytes.extend([0, 0, 0, 0]);
    let (header, msgs) = decode_all(&bytes);
    assert_eq!(header.map(|h| (h.kind, h.number)), Ok((100, 42)));
    assert_eq!(msgs.len(), 4);
    for (sensor, m) in msgs[..3].iter().enumerate() {
        assert!(
            matches!(m, Message::Rotation { sensor: s, quat, .. } if usize::from(*s) == sensor && *quat == q(*s)),
            "{m:?}"
        );
    }
    assert_eq!(msgs[3], Message::Heartbeat);
    let mut buf = [0u8; 256];
    let n = packet::encode_rotation_bundle(&mut buf, 42, &[(0, q(0)), (1, q(1)), (2, q(2))]);
    assert_eq!(&buf[..n], &bytes[..bytes.len() - 6]);
    // lengths that do not add up are refused, after what came before
    let mut short = bytes.clone();
    short.truncate(bytes.len() - 3);
    let (header, msgs) = decode_all(&short);
    assert_eq!(header, Err(SlimeFault::BadBundle));
    assert_eq!(msgs.len(), 3);
}

/// The compact bundle (type 101), as the server parses it
/// (UDPProtocolParser.kt line 43): repeated `u8 len`, `u8 type`, payload.
#[test]
fn a_compact_bundle_is_read_as_the_server_reads_it() {
    let mut bytes = vec![0, 0, 0, 101, 0, 0, 0, 0, 0, 0, 0, 7];
    bytes.extend([20, 17, 2, 1]);
    for c in [0.0f32, 0.0, 0.0, 1.0] {
        bytes.extend(be(c));
    }
    bytes.push(0);
    bytes.extend([6, 20, 0]);
    bytes.extend(be(36.5)); // temperature
    let (_, msgs) = decode_all(&bytes);
    assert!(matches!(msgs[0], Message::Rotation { sensor: 2, quat, .. } if quat == Quat::IDENTITY));
    assert_eq!(
        msgs[1],
        Message::Temperature {
            sensor: 0,
            celsius: 36.5
        }
    );
}

/// `SensorInfoPacket` (packets.h line 135): `sensorId, sensorState,
/// sensorType, BigEndian<SensorConfigBits> (u16; magEnabled is bit 0 and
/// magSupported bit 1 of the low byte, SensorConfig.h line 179),
/// hasCompletedRestCalibration, sensorPosition, sensorDataType`, two
/// `BigEndian<float>` rates; 16 bytes.
#[test]
fn a_sensor_info_is_byte_exact_with_the_firmwares_layout() {
    let mut bytes = vec![0, 0, 0, 15, 0, 0, 0, 0, 0, 0, 0, 9];
    bytes.extend([1, 1, 5, 0x00, 0b10, 1, 8, 0]);
    bytes.extend(be(100.0));
    bytes.extend(be(99.5));
    let (_, msgs) = decode_all(&bytes);
    let [Message::SensorInfo(info)] = msgs[..] else {
        unreachable!("{msgs:?}")
    };
    assert_eq!(
        (info.sensor, info.status, info.imu_type, info.config),
        (1, 1, Some(5), Some(0b10))
    );
    assert_eq!(info.magnetometer(), Some(false)); // supported, not enabled: 6-axis
    // ours (rates 0) has the same layout
    let mut buf = [0u8; 64];
    let n = packet::encode_sensor_info(&mut buf, 9, 1, 5, true);
    assert_eq!(n, bytes.len());
    assert_eq!(&buf[12..17], &[1, 1, 5, 0x00, 0b11]);
    // an old tracker's (id and status only) still reads, saying nothing of the magnetometer
    let (_, msgs) = decode_all(&bytes[..14]);
    assert!(
        matches!(msgs[..], [Message::SensorInfo(i)] if i.magnetometer().is_none() && i.imu_type.is_none())
    );
}

/// Type 23 as the server reads it (UDPPacket.kt line 341): `u8 sensor`,
/// `i16 x, y, z, w` in Q15, `i16 ax, ay, az` in 1/128 m/s^2; type 4
/// (`AccelPacket`, packets.h line 113): `BigEndian<float> x, y, z, u8
/// sensorId`; type 12 (`BatteryLevelPacket`, line 120).
#[test]
fn fixed_point_rotations_accelerations_and_battery_read_as_the_server_reads_them() {
    let mut bytes = vec![0, 0, 0, 23, 0, 0, 0, 0, 0, 0, 0, 1, 3];
    for v in [0i16, 0, 0, 32767, 128, -256, 0] {
        bytes.extend(v.to_be_bytes());
    }
    let (_, msgs) = decode_all(&bytes);
    let [
        Message::RotationAcceleration {
            sensor: 3,
            quat,
            linear_acc,
        },
    ] = msgs[..]
    else {
        unreachable!("{msgs:?}")
    };
    assert!((quat.w - 32767.0 / 32768.0).abs() < 1e-7 && quat.x == 0.0);
    assert_eq!(linear_acc, mimu_calib::Vec3::new(1.0, -2.0, 0.0));
    let mut acc = vec![0, 0, 0, 4, 0, 0, 0, 0, 0, 0, 0, 2];
    for c in [0.5f32, -0.25, 9.0] {
        acc.extend(be(c));
    }
    acc.push(1);
    assert!(matches!(
        decode_all(&acc).1[..],
        [Message::Acceleration { sensor: 1, linear_acc }] if linear_acc == mimu_calib::Vec3::new(0.5, -0.25, 9.0)
    ));
    let mut battery = vec![0, 0, 0, 12, 0, 0, 0, 0, 0, 0, 0, 3];
    battery.extend(be(3.9));
    battery.extend(be(0.8));
    assert_eq!(
        decode_all(&battery).1,
        [Message::Battery {
            voltage: Some(3.9),
            level: 0.8
        }]
    );
}

/// The old firmware's rotation (type 1: `f32 x, y, z, w`, sensor 0; the
/// server's `UDPPacket1Rotation`, UDPPacket.kt), the signal strength
/// (`SignalStrengthPacket`, packets.h: `u8 sensorId` = 255, `u8
/// signalStrength`, a signed dBm), and the tracker's feature flags (type
/// 22: its flag bytes, `sendFeatureFlags` in connection.cpp).
#[test]
fn old_rotations_signal_strength_and_the_trackers_feature_flags_read_as_sent() {
    let mut old = vec![0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 4];
    for c in [0.0f32, 0.6, 0.0, 0.8] {
        old.extend(be(c));
    }
    assert_eq!(
        decode_all(&old).1,
        [Message::Rotation {
            sensor: 0,
            data_type: 1,
            quat: Quat::from_xyzw(0.0, 0.6, 0.0, 0.8),
            accuracy: 0
        }]
    );
    let rssi = [
        0,
        0,
        0,
        19,
        0,
        0,
        0,
        0,
        0,
        0,
        0,
        5,
        255,
        (-61i8).to_be_bytes()[0],
    ];
    assert_eq!(decode_all(&rssi).1, [Message::SignalStrength { dbm: -61 }]);
    let flags = [0, 0, 0, 22, 0, 0, 0, 0, 0, 0, 0, 6, 0b0000_0110];
    assert_eq!(decode_all(&flags).1, [Message::FeatureFlags]);
    // every type shorter than its payload is refused, naming the type
    for (kind, len) in [
        (1u8, 16usize),
        (4, 12),
        (10, 4),
        (12, 4),
        (17, 19),
        (19, 2),
        (20, 5),
        (23, 15),
    ] {
        let mut short = vec![0, 0, 0, kind, 0, 0, 0, 0, 0, 0, 0, 1];
        short.extend(std::iter::repeat_n(0u8, len - 1));
        assert_eq!(
            decode_all(&short).0,
            Err(SlimeFault::Truncated {
                kind: u32::from(kind),
                expected: len,
                got: len - 1
            }),
            "type {kind}"
        );
    }
}

/// What the server sends: the 64-byte handshake reply (`HANDSHAKE_BUFFER`,
/// UDPProtocolParser.kt line 165; the tracker compares 12 bytes from byte 1,
/// connection.cpp line 564), the heartbeat (type 1, number 0), the ping
/// (type 10, number 0, `i32 id`), the sensor-info acknowledgement (`i32
/// 15, u8 id, u8 status`, no number: `writeSensorInfoResponse`, line 89;
/// the tracker reads it from byte 4, connection.cpp line 705) and the
/// feature flags (type 22, number 0, flags; the tracker reads them from
/// byte 12, line 731).
#[test]
fn what_the_receiver_sends_is_byte_exact_with_what_the_tracker_reads() {
    let mut buf = [0u8; 128];
    let n = packet::handshake_reply(&mut buf);
    let mut want = [0u8; 64];
    want[0] = 3;
    want[1..13].copy_from_slice(b"Hey OVR =D 5");
    assert_eq!(&buf[..n], &want[..]);
    let n = packet::heartbeat(&mut buf);
    assert_eq!(&buf[..n], &[0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0]);
    let n = packet::ping(&mut buf, 0x0102_0304);
    assert_eq!(
        &buf[..n],
        &[0, 0, 0, 10, 0, 0, 0, 0, 0, 0, 0, 0, 1, 2, 3, 4]
    );
    let n = packet::sensor_info_ack(&mut buf, 1, 1);
    assert_eq!(&buf[..n], &[0, 0, 0, 15, 1, 1]);
    let n = packet::feature_flags(&mut buf, true);
    assert_eq!(&buf[..n], &[0, 0, 0, 22, 0, 0, 0, 0, 0, 0, 0, 0, 1]);
    // the tracker echoes the ping as it got it: read as a pong
    let n = packet::ping(&mut buf, -7);
    assert_eq!(decode_all(&buf[..n]).1, [Message::Pong { id: -7 }]);
}

// ---------- the receiver ----------

struct Tracker {
    mac: Mac,
    from: SocketAddr,
    number: u64,
    buf: [u8; packet::MAX_DATAGRAM],
}

impl Tracker {
    fn new(mac: Mac, from: &str) -> Self {
        Self {
            mac,
            from: addr(from),
            number: 0,
            buf: [0; packet::MAX_DATAGRAM],
        }
    }

    fn handshake(&mut self, rx: &mut SlimeReceiver, now_us: u64) -> SlimeHandled {
        self.number = 0;
        let n = packet::encode_handshake(&mut self.buf, self.mac, 5, "0.6.3");
        rx.handle(&self.buf[..n], self.from, now_us)
    }

    fn rotation(
        &mut self,
        rx: &mut SlimeReceiver,
        now_us: u64,
        sensor: u8,
        q: Quat,
    ) -> SlimeHandled {
        self.number += 1;
        let n = packet::encode_rotation(&mut self.buf, self.number, sensor, q);
        rx.handle(&self.buf[..n], self.from, now_us)
    }

    fn bundle(
        &mut self,
        rx: &mut SlimeReceiver,
        now_us: u64,
        rotations: &[(u8, Quat)],
    ) -> SlimeHandled {
        self.number += 1;
        let n = packet::encode_rotation_bundle(&mut self.buf, self.number, rotations);
        rx.handle(&self.buf[..n], self.from, now_us)
    }

    fn heartbeat_answer(&mut self, rx: &mut SlimeReceiver, now_us: u64) -> SlimeHandled {
        self.number += 1;
        let n = packet::encode_empty(&mut self.buf, kind::HEARTBEAT_ANSWER, self.number);
        rx.handle(&self.buf[..n], self.from, now_us)
    }
}

fn imu(mac: Mac, sensor: u8) -> ImuId {
    ImuId { mac, sensor }
}

/// Every packet the receiver sends at `now_us`, as (to, bytes).
fn drain(rx: &mut SlimeReceiver, now_us: u64) -> Vec<(SocketAddr, Vec<u8>)> {
    let mut buf = [0u8; packet::MAX_DATAGRAM];
    let mut out = Vec::new();
    while let Some(t) = rx.poll_transmit(now_us, &mut buf) {
        out.push((t.to, buf[..t.len].to_vec()));
        assert!(out.len() < 1000, "poll_transmit never ends");
    }
    out
}

fn q(k: u32) -> Quat {
    Quat::from_rotation_z(0.001 * k as f32) * Quat::from_rotation_x(0.3)
}

#[test]
fn a_listed_tracker_is_answered_kept_alive_and_its_rotations_fill_the_frames_as_sent() {
    let mut rx =
        SlimeReceiver::new(&[imu(MAC, 0), imu(MAC, 1)], SlimeOptions::default()).expect("valid");
    let mut t = Tracker::new(MAC, "10.0.0.5:6969");
    assert_eq!(
        t.handshake(&mut rx, 1_000),
        SlimeHandled::Bound { tracker: 0 }
    );
    let sent = drain(&mut rx, 1_000);
    // the answer, then a heartbeat and a ping to the tracker
    assert_eq!(sent.len(), 3, "{sent:?}");
    assert!(sent.iter().all(|(to, _)| *to == t.from));
    assert_eq!(&sent[0].1[1..13], b"Hey OVR =D 5");
    assert_eq!(&sent[1].1[..4], &[0, 0, 0, 1]);
    assert_eq!(&sent[2].1[..4], &[0, 0, 0, 10]);
    // the ping's echo gives the round trip
    let ping = sent[2].1.clone();
    assert_eq!(
        rx.handle(&ping, t.from, 3_000),
        SlimeHandled::Taken {
            tracker: 0,
            rotations: 0
        }
    );
    let status = rx.status(0, 3_000).expect("imu 0");
    assert_eq!(status.round_trip_ms, Some(2.0));
    // nothing more until 500 ms later
    assert!(drain(&mut rx, 400_000).is_empty());
    assert_eq!(drain(&mut rx, 501_000).len(), 2);
    // 100 Hz bundles of both IMUs, for a second, the frames made as it goes
    let mut sent_values = Vec::new();
    let mut frame = rx.new_frame();
    let mut frames = Vec::new();
    for k in 0..100u32 {
        let now = 10_000 + 10_000 * u64::from(k);
        let (a, b) = (q(k), q(k + 1000));
        sent_values.push((a, b));
        assert_eq!(
            t.bundle(&mut rx, now, &[(0, a), (1, b)]),
            SlimeHandled::Taken {
                tracker: 0,
                rotations: 2
            }
        );
        if k % 50 == 0 {
            t.heartbeat_answer(&mut rx, now + 1);
        }
        drain(&mut rx, now);
        while rx.next_frame(now + 5_000, &mut frame) {
            frames.push(frame.clone());
        }
    }
    while rx.next_frame(1_100_000, &mut frame) {
        frames.push(frame.clone());
    }
    // one frame per 10 ms from the first value's arrival to 1.04 s
    assert_eq!(frames.len(), 104, "{} frames", frames.len());
    let (sent_a, sent_b): (Vec<Quat>, Vec<Quat>) = sent_values.iter().copied().unzip();
    let (mut ca, mut cb) = (0, 0);
    for f in &frames {
        assert!(f.present[0] && f.present[1]);
        // each value is one that was sent, or slerped between two sent one
        // after the other (the value at the frame's time, issue 31)
        assert!(
            crate::common::on_arc_between(&sent_a, f.glob_from_sensor[0], &mut ca, 1e-5),
            "{f:?}"
        );
        assert!(crate::common::on_arc_between(
            &sent_b,
            f.glob_from_sensor[1],
            &mut cb,
            1e-5
        ));
        // the bound: the round trip (2 ms) and the bundle's 10 ms
        assert!(
            (f.time_bound_us[0] - 12_000.0).abs() < 1e-6,
            "{}",
            f.time_bound_us[0]
        );
    }
    let s = rx.status(1, 1_100_000).expect("imu 1");
    assert_eq!(s.state, BoardState::Live);
    assert_eq!(s.counters.rotations, 100);
    assert_eq!(s.imu_type, None); // sensor 1: only its sensor info would say
    assert_eq!(rx.status(0, 1_100_000).expect("imu 0").imu_type, Some(5)); // from the handshake
}

#[test]
fn an_unlisted_mac_is_never_answered_and_never_enters_the_frames() {
    let mut rx = SlimeReceiver::new(&[imu(MAC, 0)], SlimeOptions::default()).expect("valid");
    let mut stranger = Tracker::new(MAC2, "10.0.0.9:6969");
    assert_eq!(
        stranger.handshake(&mut rx, 0),
        SlimeHandled::Refused(SlimeRefusal::UnknownMac(MAC2))
    );
    assert!(drain(&mut rx, 0).is_empty());
    assert_eq!(
        stranger.rotation(&mut rx, 1_000, 0, q(1)),
        SlimeHandled::Refused(SlimeRefusal::UnknownSource)
    );
    let c = rx.counters();
    assert_eq!((c.unknown_mac, c.unknown_source), (1, 1));
    let mut frame = rx.new_frame();
    assert!(!rx.next_frame(1_000_000, &mut frame));
    assert_eq!(
        rx.status(0, 1_000_000).expect("imu").state,
        BoardState::Silent
    );
}

#[test]
fn a_spoofer_on_another_port_is_refused_while_the_tracker_lives_and_a_reboot_rebinds_at_once() {
    let mut rx = SlimeReceiver::new(&[imu(MAC, 0)], SlimeOptions::default()).expect("valid");
    let mut real = Tracker::new(MAC, "10.0.0.5:6969");
    let mut spoof = Tracker::new(MAC, "10.0.0.5:7000");
    real.handshake(&mut rx, 0);
    drain(&mut rx, 0);
    for k in 0..50u32 {
        real.rotation(&mut rx, 10_000 * u64::from(k), 0, q(k));
    }
    // the spoofer claims the MAC from another port: refused, not answered
    assert_eq!(
        spoof.handshake(&mut rx, 495_000),
        SlimeHandled::Refused(SlimeRefusal::SourceRefused)
    );
    assert!(
        drain(&mut rx, 495_000)
            .iter()
            .all(|(to, b)| *to == real.from && b[3] != 3)
    );
    // and its packets are strangers'
    assert_eq!(
        spoof.rotation(&mut rx, 496_000, 0, Quat::from_rotation_y(1.0)),
        SlimeHandled::Refused(SlimeRefusal::UnknownSource)
    );
    let s = rx.status(0, 497_000).expect("imu");
    assert_eq!(s.state, BoardState::SourceRefused);
    assert_eq!(s.counters.source_refused, 1);
    assert_eq!(s.source, Some(real.from));
    // the real tracker reboots: a handshake from its address rebinds at
    // once, and its numbers start again
    let before = real.number;
    assert_eq!(
        real.handshake(&mut rx, 600_000),
        SlimeHandled::Bound { tracker: 0 }
    );
    assert_eq!(
        real.rotation(&mut rx, 610_000, 0, q(500)),
        SlimeHandled::Taken {
            tracker: 0,
            rotations: 1
        }
    );
    assert!(real.number < before);
    let s = rx.status(0, 611_000).expect("imu");
    assert_eq!(s.counters.reboots, 1);
    // no frame ever holds the spoofer's value
    let mut frame = rx.new_frame();
    while rx.next_frame(700_000, &mut frame) {
        assert!(frame.glob_from_sensor[0].angle_between(Quat::from_rotation_y(1.0)) > 0.1);
    }
}

#[test]
fn a_tracker_that_moved_to_another_address_is_rebound_once_the_old_one_is_silent() {
    let options = SlimeOptions::default();
    let silence = (options.rebind_silence_s * 1e6) as u64;
    let mut rx = SlimeReceiver::new(&[imu(MAC, 0)], options).expect("valid");
    let mut old = Tracker::new(MAC, "10.0.0.5:6969");
    old.handshake(&mut rx, 0);
    old.rotation(&mut rx, 1_000, 0, q(1));
    let mut new = Tracker::new(MAC, "10.0.0.77:6969");
    assert_eq!(
        new.handshake(&mut rx, 1_000 + silence / 2),
        SlimeHandled::Refused(SlimeRefusal::SourceRefused)
    );
    assert_eq!(
        new.handshake(&mut rx, 1_000 + silence + 1),
        SlimeHandled::Bound { tracker: 0 }
    );
    assert_eq!(
        rx.status(0, 1_000 + silence + 2).expect("imu").source,
        Some(new.from)
    );
    assert_eq!(
        old.rotation(&mut rx, 1_000 + silence + 3, 0, q(2)),
        SlimeHandled::Refused(SlimeRefusal::UnknownSource)
    );
}

#[test]
fn late_duplicated_and_replayed_packets_are_refused_by_their_numbers_and_losses_are_harmless() {
    let mut rx = SlimeReceiver::new(&[imu(MAC, 0)], SlimeOptions::default()).expect("valid");
    let mut t = Tracker::new(MAC, "10.0.0.5:6969");
    t.handshake(&mut rx, 0);
    let mut buf = [0u8; 64];
    let mut send = |rx: &mut SlimeReceiver, number: u64, now: u64, k: u32| {
        let n = packet::encode_rotation(&mut buf, number, 0, q(k));
        rx.handle(&buf[..n], t.from, now)
    };
    assert!(matches!(
        send(&mut rx, 1, 10_000, 1),
        SlimeHandled::Taken { rotations: 1, .. }
    ));
    // 2..=4 lost; 5 arrives
    assert!(matches!(
        send(&mut rx, 5, 20_000, 5),
        SlimeHandled::Taken { rotations: 1, .. }
    ));
    // 3 arrives late, 5 again (a duplicate), 1 replayed
    for number in [3, 5, 1] {
        assert_eq!(
            send(&mut rx, number, 30_000, 99),
            SlimeHandled::Refused(SlimeRefusal::OutOfOrder)
        );
    }
    let s = rx.status(0, 40_000).expect("imu");
    assert_eq!((s.counters.rotations, s.counters.out_of_order), (2, 3));
    // 2, 3 and 4 were lost on the way (3 came late: refused, still a gap)
    assert_eq!(s.counters.lost_packets, 3);
    // the frames hold the newest taken, never the late one
    let mut frame = rx.new_frame();
    let mut last = None;
    while rx.next_frame(200_000, &mut frame) {
        last = Some(frame.glob_from_sensor[0]);
    }
    assert_eq!(last, Some(q(5)));
}

#[test]
fn a_still_tracker_that_answers_heartbeats_holds_its_value_and_a_silent_one_leaves_the_frames() {
    let options = SlimeOptions::default();
    let stale = (options.stale_after_s * 1e6) as u64;
    let mut rx = SlimeReceiver::new(&[imu(MAC, 0), imu(MAC2, 0)], options).expect("valid");
    let mut still = Tracker::new(MAC, "10.0.0.5:6969");
    let mut gone = Tracker::new(MAC2, "10.0.0.6:6969");
    still.handshake(&mut rx, 0);
    gone.handshake(&mut rx, 0);
    still.rotation(&mut rx, 1_000, 0, q(7));
    gone.rotation(&mut rx, 1_000, 0, q(8));
    // for three seconds: `still` only answers heartbeats (nothing changed),
    // `gone` sends nothing at all
    let mut frame = rx.new_frame();
    let mut seen = 0;
    for k in 1..=30u64 {
        let now = 100_000 * k;
        if k % 5 == 0 {
            still.heartbeat_answer(&mut rx, now);
        }
        drain(&mut rx, now);
        while rx.next_frame(now, &mut frame) {
            assert!(frame.present[0], "the still tracker held at {}", frame.t_us);
            assert_eq!(frame.glob_from_sensor[0], q(7));
            if frame.t_us > (stale + 100_000) as f64 && now > stale + 200_000 {
                assert!(!frame.present[1], "the silent tracker left the frames");
            }
            seen += 1;
        }
    }
    assert!(seen > 250, "{seen} frames");
    assert_eq!(
        rx.status(0, 3_000_000).expect("still").state,
        BoardState::Live
    );
    assert_eq!(
        rx.status(1, 3_000_000).expect("gone").state,
        BoardState::Stale
    );
    // a tracker that never echoes a ping keeps the assumed round trip
    let s = rx.status(1, 3_000_000).expect("gone");
    assert_eq!(s.round_trip_ms, None);
    assert!(
        s.counters.pings >= 5 && s.counters.pongs == 0,
        "{:?}",
        s.counters
    );
    assert!((s.time_bound_us - 60_000.0).abs() < 1e-6);
}

#[test]
fn sensor_infos_are_acknowledged_and_say_whether_the_imu_fuses_its_magnetometer() {
    let mut rx =
        SlimeReceiver::new(&[imu(MAC, 0), imu(MAC, 1)], SlimeOptions::default()).expect("valid");
    let mut t = Tracker::new(MAC, "10.0.0.5:6969");
    t.handshake(&mut rx, 0);
    drain(&mut rx, 0);
    let mut buf = [0u8; 64];
    let n = packet::encode_sensor_info(&mut buf, 1, 0, 5, true);
    rx.handle(&buf[..n], t.from, 1_000);
    let n = packet::encode_sensor_info(&mut buf, 2, 1, 8, false);
    rx.handle(&buf[..n], t.from, 1_000);
    // feature flags asked: answered with the bundle bit
    let n = packet::encode_empty(&mut buf, kind::FEATURE_FLAGS, 3);
    rx.handle(&buf[..n], t.from, 1_000);
    let sent = drain(&mut rx, 1_000);
    assert_eq!(sent[0].1, [0, 0, 0, 15, 0, 1]);
    assert_eq!(sent[1].1, [0, 0, 0, 15, 1, 1]);
    assert_eq!(sent[2].1, [0, 0, 0, 22, 0, 0, 0, 0, 0, 0, 0, 0, 1]);
    let (a, b) = (
        rx.status(0, 2_000).expect("0"),
        rx.status(1, 2_000).expect("1"),
    );
    assert_eq!((a.imu_type, a.magnetometer), (Some(5), Some(true)));
    assert_eq!((b.imu_type, b.magnetometer), (Some(8), Some(false)));
}

#[test]
fn an_imu_the_list_lacks_linear_accelerations_and_unknown_types_are_counted_never_fatal() {
    let mut rx = SlimeReceiver::new(&[imu(MAC, 0)], SlimeOptions::default()).expect("valid");
    let mut t = Tracker::new(MAC, "10.0.0.5:6969");
    t.handshake(&mut rx, 0);
    t.rotation(&mut rx, 1_000, 1, q(1)); // sensor 1 is not listed
    let mut buf = [0u8; 64];
    let mut n = packet::encode_empty(&mut buf, 4, 9); // acceleration: x, y, z, sensor
    for c in [0.1f32, 0.2, 9.8] {
        buf[n..n + 4].copy_from_slice(&c.to_be_bytes());
        n += 4;
    }
    buf[n] = 0;
    n += 1;
    let r = rx.handle(&buf[..n], t.from, 2_000);
    assert_eq!(
        r,
        SlimeHandled::Taken {
            tracker: 0,
            rotations: 0
        },
        "{:?}",
        &buf[..n]
    );
    let n = packet::encode_empty(&mut buf, 105, 10); // inspection: not used
    assert!(matches!(
        rx.handle(&buf[..n], t.from, 3_000),
        SlimeHandled::Taken { rotations: 0, .. }
    ));
    let c = rx.counters();
    assert_eq!((c.unknown_sensor, c.unknown_kind), (1, 1));
    assert_eq!(
        rx.status(0, 4_000)
            .expect("imu")
            .counters
            .linear_accelerations,
        1
    );
    // a non-unit rotation is refused by the crate's rule
    t.number = 10; // after the packets numbered by hand
    t.rotation(&mut rx, 5_000, 0, Quat::from_xyzw(0.0, 0.0, 0.0, 2.0));
    assert_eq!(rx.status(0, 6_000).expect("imu").counters.invalid, 1);
}

#[test]
fn discovery_answers_every_tracker_and_lists_each_imu_heard() {
    let mut rx = SlimeReceiver::discover(SlimeOptions::default()).expect("valid");
    let mut a = Tracker::new(MAC, "10.0.0.5:6969");
    let mut b = Tracker::new(MAC2, "10.0.0.6:6969");
    assert!(matches!(
        a.handshake(&mut rx, 0),
        SlimeHandled::Bound { .. }
    ));
    assert!(matches!(
        b.handshake(&mut rx, 0),
        SlimeHandled::Bound { .. }
    ));
    for k in 0..=100u32 {
        let now = 10_000 * u64::from(k);
        a.bundle(&mut rx, now, &[(0, q(k)), (1, q(k + 1))]);
        if k % 2 == 0 {
            b.rotation(&mut rx, now, 0, q(k));
        }
    }
    let mut heard = rx.heard();
    heard.sort_by_key(|h| h.imu);
    let ids: Vec<String> = heard.iter().map(|h| h.imu.to_string()).collect();
    assert_eq!(
        ids,
        [
            "aa:bb:cc:00:00:01/0",
            "aa:bb:cc:00:00:01/1",
            "aa:bb:cc:00:00:02/0"
        ]
    );
    assert!(
        (heard[0].rotations_per_s - 100.0).abs() < 1.0,
        "{:?}",
        heard[0]
    );
    assert!(
        (heard[2].rotations_per_s - 50.0).abs() < 1.0,
        "{:?}",
        heard[2]
    );
    assert_eq!(heard[0].firmware, "0.6.3");
}

#[test]
fn the_receiver_allocates_nothing_for_a_listed_trackers_packets() {
    let mut rx =
        SlimeReceiver::new(&[imu(MAC, 0), imu(MAC, 1)], SlimeOptions::default()).expect("valid");
    let mut t = Tracker::new(MAC, "10.0.0.5:6969");
    t.handshake(&mut rx, 0);
    let mut frame = rx.new_frame();
    let mut out = [0u8; packet::MAX_DATAGRAM];
    let info = allocation_counter::measure(|| {
        for k in 0..1000u32 {
            let now = 10_000 * u64::from(k);
            t.bundle(&mut rx, now, &[(0, q(k)), (1, q(k + 1))]);
            while rx.poll_transmit(now, &mut out).is_some() {}
            while rx.next_frame(now, &mut frame) {}
        }
    });
    assert_eq!(info.count_total, 0, "{info:?}");
    assert!(rx.frames_made() > 900);
}

proptest! {
    #[test]
    fn any_bytes_from_anywhere_never_panic_and_never_enter_the_frames_unbound(
        datagrams in proptest::collection::vec(proptest::collection::vec(any::<u8>(), 0..80), 1..40),
        ports in proptest::collection::vec(6960u16..6975, 1..40),
    ) {
        let mut rx = SlimeReceiver::new(&[imu(MAC, 0)], SlimeOptions::default()).expect("valid");
        for (k, d) in datagrams.iter().enumerate() {
            let from = SocketAddr::from(([10, 0, 0, 5], ports[k % ports.len()]));
            let _ = rx.handle(d, from, 1_000 * k as u64);
            let mut buf = [0u8; packet::MAX_DATAGRAM];
            while rx.poll_transmit(1_000 * k as u64, &mut buf).is_some() {}
        }
        // random bytes cannot carry the listed MAC's handshake by chance
        let mut frame = rx.new_frame();
        prop_assert!(!rx.next_frame(10_000_000, &mut frame));
    }

    #[test]
    fn every_prefix_of_a_valid_datagram_is_decoded_or_refused_never_panics(
        k in 0usize..3, cut in 0usize..200,
    ) {
        let mut buf = [0u8; 256];
        let n = match k {
            0 => packet::encode_handshake(&mut buf, MAC, 5, "0.6.3"),
            1 => packet::encode_rotation_bundle(&mut buf, 3, &[(0, q(1)), (1, q(2))]),
            _ => packet::encode_sensor_info(&mut buf, 4, 0, 5, true),
        };
        let cut = cut.min(n);
        let _ = packet::decode(&buf[..cut], |_| {});
    }
}

#[test]
fn discovery_keeps_at_most_256_trackers_of_8_imus_whatever_a_flood_claims() {
    let mut rx = SlimeReceiver::discover(SlimeOptions::default()).expect("valid");
    let mut buf = [0u8; 128];
    for k in 0..1000u32 {
        let [a, b, c, d] = k.to_be_bytes();
        let mac = Mac([0x02, a, b, c, d, 1]);
        let n = packet::encode_handshake(&mut buf, mac, 5, "x");
        let from = SocketAddr::from(([10, 0, 0, 1], 1000 + u16::try_from(k).expect("small")));
        let _ = rx.handle(&buf[..n], from, u64::from(k));
        for sensor in 0..20u8 {
            let n = packet::encode_rotation(&mut buf, u64::from(sensor) + 1, sensor, q(1));
            let _ = rx.handle(&buf[..n], from, u64::from(k));
        }
    }
    let heard = rx.heard();
    assert_eq!(heard.len(), 256 * 8);
    let c = rx.counters();
    assert_eq!(c.unknown_mac, 1000 - 256);
}

#[test]
fn a_tracker_that_reboots_as_real_ones_do_is_back_at_its_first_rotation() {
    // a real reboot: seconds of silence (boot, Wi-Fi), then a handshake
    // from the same address with the numbers from 0, then rotations
    let mut rx = SlimeReceiver::new(&[imu(MAC, 0)], SlimeOptions::default()).expect("valid");
    let mut t = Tracker::new(MAC, "10.0.0.5:6969");
    t.handshake(&mut rx, 0);
    let mut frame = rx.new_frame();
    for k in 0..100u32 {
        let now = 10_000 * u64::from(k);
        t.rotation(&mut rx, now, 0, q(k));
        while rx.next_frame(now, &mut frame) {}
    }
    // silent from 1 s to 4 s: held while live, then stale and out of the
    // frames (a frame with no IMU present is not made)
    let mut last_frame = 0.0;
    for now in (1_000_000..4_000_000u64).step_by(10_000) {
        while rx.next_frame(now, &mut frame) {
            last_frame = frame.t_us;
        }
    }
    assert_eq!(
        rx.status(0, 4_000_000).expect("imu").state,
        BoardState::Stale
    );
    assert!(
        last_frame < 2_100_000.0,
        "a frame at {last_frame} us from a stale tracker"
    );
    // back: the handshake rebinds at once, the first rotation is in the next frame
    assert_eq!(
        t.handshake(&mut rx, 4_000_000),
        SlimeHandled::Bound { tracker: 0 }
    );
    assert_eq!(
        t.rotation(&mut rx, 4_010_000, 0, q(500)),
        SlimeHandled::Taken {
            tracker: 0,
            rotations: 1
        }
    );
    let mut back_at = None;
    for now in (4_010_000..4_200_000u64).step_by(10_000) {
        while rx.next_frame(now, &mut frame) {
            if frame.present[0] && back_at.is_none() {
                back_at = Some(frame.t_us);
                assert_eq!(frame.glob_from_sensor[0], q(500));
            }
        }
    }
    let back_at = back_at.expect("back in the frames");
    assert!(
        back_at - 4_010_000.0 <= 10_000.0,
        "back {} us after its first rotation",
        back_at - 4_010_000.0
    );
    let s = rx.status(0, 4_200_000).expect("imu");
    assert_eq!((s.state, s.counters.reboots), (BoardState::Rebooted, 1));
}

#[test]
fn a_trackers_file_from_a_spreadsheet_reads_with_its_byte_order_mark_and_crlf_lines() {
    let text = "\u{feff}mac,sensor_id,segment\r\nAA:BB:CC:00:00:01,0,pelvis\r\n# extension IMU\r\naa-bb-cc-00-00-01,1,thorax\r\n";
    let lines = mimu_calib::live::slimevr::read_trackers(text).expect("reads");
    assert_eq!(lines.len(), 2);
    assert_eq!(lines[0], (imu(MAC, 0), "pelvis".to_string()));
    assert_eq!(lines[1], (imu(MAC, 1), "thorax".to_string()));
    // a bad line is named by its number
    let e = mimu_calib::live::slimevr::read_trackers("mac,sensor_id,segment\naa:bb,0,pelvis\n")
        .expect_err("bad MAC");
    assert_eq!(
        e.to_string(),
        "line 2: \"aa:bb\" is not a MAC address (six hexadecimal bytes, aa:bb:cc:00:00:01)"
    );
}

/// A type-23 packet (rotation and linear acceleration, fixed point), or a
/// type-4 acceleration (the newest, not older than the rotation by more
/// than 20 ms), gives the frame the IMU's specific force: the linear acceleration (gravity removed, in the
/// sensor's frame, as SlimeVR-Server's `rawRot.sandwich(accel)` reads it)
/// plus gravity up the tracker's z-up world. Below protocol 22 the server
/// turns the acceleration a quarter turn about z first
/// (`SENSOR_OFFSET_CORRECTION`, TrackersUDPServer.kt), and so does this.
#[test]
fn linear_accelerations_become_the_frames_specific_force() {
    use mimu_calib::Vec3;
    // a tracker lying on its side: its sensor's y axis is up
    let q_side = Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    let gravity_in_sensor = q_side.inverse() * Vec3::new(0.0, 0.0, 9.806_65);
    let handshake = |protocol: i32| {
        let mut buf = [0u8; packet::MAX_DATAGRAM];
        let n = packet::encode_handshake(&mut buf, MAC, 5, "0.6.3");
        // the protocol version: the seventh i32 after the 12-byte header
        buf[12 + 24..12 + 28].copy_from_slice(&protocol.to_be_bytes());
        buf[..n].to_vec()
    };
    let type23 = |number: u64, q: Quat, a: Vec3| {
        let mut b = vec![0, 0, 0, 23];
        b.extend(number.to_be_bytes());
        b.push(0);
        #[allow(clippy::cast_possible_truncation)]
        for v in [q.x, q.y, q.z, q.w] {
            b.extend(((v * 32768.0).round().clamp(-32768.0, 32767.0) as i16).to_be_bytes());
        }
        #[allow(clippy::cast_possible_truncation)]
        for v in [a.x, a.y, a.z] {
            b.extend(((v * 128.0).round() as i16).to_be_bytes());
        }
        b
    };
    let type4 = |number: u64, a: Vec3| {
        let mut b = vec![0, 0, 0, 4];
        b.extend(number.to_be_bytes());
        for c in [a.x, a.y, a.z] {
            b.extend(be(c));
        }
        b.push(0);
        b
    };
    for protocol in [22, 21] {
        let mut rx = SlimeReceiver::new(&[imu(MAC, 0)], SlimeOptions::default()).expect("valid");
        let from = addr("10.0.0.5:6969");
        assert_eq!(
            rx.handle(&handshake(protocol), from, 1_000),
            SlimeHandled::Bound { tracker: 0 }
        );
        drain(&mut rx, 1_000);
        let linear = Vec3::new(1.0, -2.0, 0.5);
        let mut frame = rx.new_frame();
        let mut got = Vec::new();
        for k in 1..=50u64 {
            let now = 10_000 * k;
            rx.handle(&type23(k, q_side, linear), from, now);
            while rx.next_frame(now + 5_000, &mut frame) {
                got.push(frame.acc_sensor[0]);
            }
        }
        assert!(!got.is_empty());
        let expected = if protocol >= 22 {
            linear
        } else {
            Quat::from_rotation_z(-std::f32::consts::FRAC_PI_2) * linear
        } + gravity_in_sensor;
        for a in &got {
            let a = a.expect("sent with every rotation");
            assert!(
                (a - expected).length() < 0.02,
                "protocol {protocol}: {a} against {expected}"
            );
        }
        // rotations without accelerations: none in the frames, once the
        // frames (a latency behind) reach them
        let mut later = Vec::new();
        for k in 51..=100u64 {
            let now = 10_000 * k;
            let mut buf = [0u8; 64];
            let n = packet::encode_rotation(&mut buf, k, 0, q_side);
            rx.handle(&buf[..n], from, now);
            while rx.next_frame(now + 5_000, &mut frame) {
                later.push(frame.acc_sensor[0]);
            }
        }
        assert!(
            later.len() > 40 && later[10..].iter().all(Option::is_none),
            "{later:?}"
        );
        // a type-4 acceleration 5 ms after each rotation goes with it
        let mut paired = Vec::new();
        for k in 101..=150u64 {
            let now = 10_000 * k;
            let mut buf = [0u8; 64];
            let n = packet::encode_rotation(&mut buf, 2 * k, 0, q_side);
            rx.handle(&buf[..n], from, now);
            rx.handle(&type4(2 * k + 1, linear), from, now + 5_000);
            while rx.next_frame(now + 8_000, &mut frame) {
                paired.push(frame.acc_sensor[0]);
            }
        }
        let with: Vec<Vec3> = paired.iter().filter_map(|a| *a).collect();
        assert!(with.len() >= paired.len() / 2, "{paired:?}");
        assert!(with.iter().all(|a| (*a - expected).length() < 1e-3));
        // the rotation stays (it changed by less than 1e-4), the
        // accelerations go on: every frame takes the newest that came, with
        // the rotation it holds (an arm starting to move before its
        // rotation sends)
        let ramp = |k: u64| Vec3::new(0.1 * (k - 150) as f32, 0.0, 0.0);
        let mut still = Vec::new();
        for k in 151..=180u64 {
            let now = 10_000 * k;
            rx.handle(&type4(400 + k, ramp(k)), from, now);
            while rx.next_frame(now + 8_000, &mut frame) {
                still.push((frame.t_us, frame.glob_from_sensor[0], frame.acc_sensor[0]));
            }
        }
        let taken: Vec<_> = still.iter().filter(|f| f.0 >= 1_520_000.0).collect();
        assert!(taken.len() >= 20, "{still:?}");
        for (t, q, a) in taken {
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            let k = (t / 10_000.0).floor() as u64;
            let want = if protocol >= 22 {
                ramp(k)
            } else {
                Quat::from_rotation_z(-std::f32::consts::FRAC_PI_2) * ramp(k)
            } + gravity_in_sensor;
            assert_eq!(*q, q_side);
            let a = a.expect("the newest acceleration");
            assert!((a - want).length() < 1e-3, "at {t}: {a} against {want}");
        }
    }
}

/// The simulated tracker's accelerations: type 4 as the firmware lays it
/// out (`f32 x, y, z`, then the sensor id), alone or in a bundle after the
/// rotations, and the simulated person's linear acceleration is its
/// specific force less gravity (zero standing still).
#[test]
fn simulated_accelerations_are_laid_out_as_the_firmware_sends_them() {
    use mimu_calib::Vec3;
    use mimu_calib::live::sim::SimPerson;
    use mimu_calib::sim::{R_SHANK, Session, SessionConfig};
    let a = Vec3::new(0.5, -0.25, 9.0);
    let mut buf = [0u8; packet::MAX_DATAGRAM];
    let n = packet::encode_acceleration(&mut buf, 2, 1, a);
    let mut expected = vec![0, 0, 0, 4, 0, 0, 0, 0, 0, 0, 0, 2];
    for c in [0.5f32, -0.25, 9.0] {
        expected.extend(be(c));
    }
    expected.push(1);
    assert_eq!(&buf[..n], &expected[..]);
    let q = Quat::from_rotation_x(0.3);
    let n = packet::encode_bundle(&mut buf, 7, &[(0, q)], &[(0, a)]);
    let (header, msgs) = decode_all(&buf[..n]);
    assert_eq!(header.map(|h| h.number), Ok(7));
    assert!(
        matches!(
            msgs[..],
            [
                Message::Rotation { sensor: 0, quat, .. },
                Message::Acceleration { sensor: 0, linear_acc },
            ] if quat == q && linear_acc == a
        ),
        "{msgs:?}"
    );
    let session = Session::generate(&SessionConfig::default());
    let person = SimPerson::scripted(session.clone(), 0.0);
    let at = |k: usize| k as f64 * 1e4 + 1.0; // inside frame k
    assert!(person.linear_acceleration(R_SHANK, at(10)).length() < 0.01);
    let k = session.phases.movement.start + 150;
    let g = session.truth.glob_from_seg(k)[R_SHANK] * session.truth.seg_from_sensor[R_SHANK];
    let expected =
        session.specific_force(k)[R_SHANK] - g.inverse() * (9.81 * session.config.up_glob);
    let got = person.linear_acceleration(R_SHANK, at(k));
    assert!(
        (got - expected).length() < 1e-4 && got.length() > 0.1,
        "{got} against {expected}"
    );
}
