//! The wire format (round trips, and refusals of every damaged packet) and
//! the clock synchronisation (against simulated asymmetric, jittery,
//! drifting links).

use mimu_calib::clock::{ClockSync, Exchange};
use mimu_calib::wire::{MAX_PACKET, Packet, PacketFault, Payload};
use mimu_calib::{Error, Quat};
use proptest::prelude::*;

fn packet() -> impl Strategy<Value = Packet> {
    prop_oneof![
        (any::<u16>(), any::<u32>(), any::<u64>(), any::<[i16; 4]>()).prop_map(
            |(sensor, seq, t, q)| {
                Packet::Sample {
                    sensor,
                    seq,
                    device_time_us: t,
                    payload: Payload::Bno055Raw(q),
                }
            }
        ),
        (any::<u16>(), any::<u32>(), any::<u64>(), any::<[u32; 4]>()).prop_map(
            |(sensor, seq, t, q)| {
                Packet::Sample {
                    sensor,
                    seq,
                    device_time_us: t,
                    payload: Payload::F32(q.map(f32::from_bits)),
                }
            }
        ),
        (any::<u16>(), any::<u32>(), any::<u64>()).prop_map(|(sensor, request, t)| {
            Packet::SyncRequest {
                sensor,
                request,
                host_send_us: t,
            }
        }),
        (
            any::<u16>(),
            any::<u32>(),
            any::<u64>(),
            any::<u64>(),
            any::<u64>()
        )
            .prop_map(|(sensor, request, t1, t2, t3)| Packet::SyncResponse {
                sensor,
                request,
                host_send_us: t1,
                device_receive_us: t2,
                device_send_us: t3,
            }),
    ]
}

/// Bitwise equality (NaN payloads included).
fn same(a: &Packet, b: &Packet) -> bool {
    let bits = |p: &Packet| {
        let mut buf = [0u8; MAX_PACKET];
        let n = p.encode(&mut buf).expect("fits");
        buf[..n].to_vec()
    };
    bits(a) == bits(b)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1024))]

    /// decode(encode(p)) = p, bit for bit, and the length is encoded_len.
    #[test]
    fn every_packet_decodes_to_itself(p in packet()) {
        let mut buf = [0u8; MAX_PACKET];
        let n = p.encode(&mut buf).expect("fits");
        prop_assert_eq!(n, p.encoded_len());
        let back = Packet::decode(&buf[..n]).expect("valid");
        prop_assert!(same(&back, &p));
    }

    /// Every shortened packet is Truncated, every lengthened one Oversized.
    #[test]
    fn a_cut_or_padded_packet_is_refused(p in packet(), extra in 1usize..8) {
        let mut buf = [0u8; MAX_PACKET + 8];
        let n = p.encode(&mut buf).expect("fits");
        for cut in 0..n {
            let refused = matches!(Packet::decode(&buf[..cut]), Err(PacketFault::Truncated { .. }));
            prop_assert!(refused, "cut at {}", cut);
        }
        let padded = Packet::decode(&buf[..n + extra]);
        prop_assert_eq!(padded, Err(PacketFault::Oversized { expected: n, got: n + extra }));
    }

    /// Any bytes at all: a packet or a fault, never a panic (and the decoder
    /// has no allocation to make huge: it returns a fixed-size value).
    #[test]
    fn no_bytes_make_the_decoder_panic(bytes in proptest::collection::vec(any::<u8>(), 0..64)) {
        let _ = Packet::decode(&bytes);
        let mut framed = b"MC\x01".to_vec();
        framed.extend_from_slice(&bytes);
        let _ = Packet::decode(&framed);
    }
}

#[test]
fn wrong_magic_version_kind_and_encoding_are_named() {
    let p = Packet::Sample {
        sensor: 1,
        seq: 2,
        device_time_us: 3,
        payload: Payload::F32([1.0, 0.0, 0.0, 0.0]),
    };
    let mut buf = [0u8; MAX_PACKET];
    let n = p.encode(&mut buf).expect("fits");
    let mut b = buf;
    b[0] = b'X';
    assert_eq!(Packet::decode(&b[..n]), Err(PacketFault::BadMagic));
    let mut b = buf;
    b[2] = 9;
    assert_eq!(
        Packet::decode(&b[..n]),
        Err(PacketFault::UnsupportedVersion { found: 9 })
    );
    let mut b = buf;
    b[3] = 7;
    assert_eq!(
        Packet::decode(&b[..n]),
        Err(PacketFault::UnknownKind { kind: 7 })
    );
    let mut b = buf;
    b[18] = 5;
    assert_eq!(
        Packet::decode(&b[..n]),
        Err(PacketFault::UnknownEncoding { encoding: 5 })
    );
    assert_eq!(
        Error::from(PacketFault::BadMagic).to_string(),
        "bad packet: not a mimu-calib packet (bad magic)"
    );
    // too small a buffer to encode into
    assert_eq!(
        p.encode(&mut [0u8; 10]),
        Err(Error::WrongLength {
            expected: 35,
            got: 10
        })
    );
    // the layout is the documented one: sensor id at 4, little-endian
    assert_eq!((buf[4], buf[5], buf[6]), (1, 0, 2));
    assert_eq!(
        Payload::Bno055Raw([-16384, 0, 0, 0]).quat(),
        -Quat::IDENTITY
    );
}

/// A deterministic xorshift, only for the test's link jitter.
struct Jitter(u64);
impl Jitter {
    fn next_unit(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Exponential with the given mean: network queueing.
    fn exp(&mut self, mean: f64) -> f64 {
        -mean * (1.0 - self.next_unit()).ln()
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// A board with an offset, a drift of up to +-100 ppm, an asymmetric
    /// link (2 ms out, 0.5 ms back, plus exponential jitter of 0.05 to 2 ms
    /// mean each way) and 0.1 to 0.3 ms of its own time, asked every 500 ms
    /// for 60 s (the window holds the last 32): the offset at the estimate's
    /// time is within `bound_us` (half the shortest round trip, whatever the
    /// asymmetry), the drift within `drift_bound_ppm`, and a board time
    /// maps back to its host time within
    /// `bound_us + drift_bound_ppm * (time away)`.
    #[test]
    fn clock_offset_error_stays_within_the_derived_bound(
        seed in 1u64..u64::MAX,
        offset_s in -1.0e3f64..1.0e3,
        drift_ppm in -100.0f64..100.0,
        jitter_ms in 0.05f64..2.0,
    ) {
        let mut rng = Jitter(seed);
        let board = |host_us: f64| host_us * (1.0 + drift_ppm * 1e-6) + offset_s * 1e6;
        let mut sync: ClockSync<32> = ClockSync::new();
        for k in 0..120 {
            let t1 = 1.0e6 + f64::from(k) * 5.0e5;
            let out = 2_000.0 + rng.exp(jitter_ms * 1e3);
            let hold = 100.0 + 200.0 * rng.next_unit();
            let back = 500.0 + rng.exp(jitter_ms * 1e3);
            let t2 = board(t1 + out);
            let t3 = board(t1 + out + hold);
            let t4 = t1 + out + hold + back;
            sync.push(Exchange {
                host_send_us: t1.round() as i64,
                device_receive_us: t2.round() as i64,
                device_send_us: t3.round() as i64,
                host_receive_us: t4.round() as i64,
            }).expect("possible timestamps");
        }
        let est = sync.estimate().expect("exchanges");
        let truth = board(est.at_host_us) - est.at_host_us;
        let rounding = 1.0; // the timestamps are whole microseconds
        let err = (est.offset_us - truth).abs();
        prop_assert!(err <= est.bound_us + rounding, "error {} us, bound {} us", err, est.bound_us);
        prop_assert!(est.drift_bound_ppm.is_finite());
        prop_assert!((est.drift_ppm - drift_ppm).abs() <= est.drift_bound_ppm + 0.1,
            "drift {} vs {} (bound {})", est.drift_ppm, drift_ppm, est.drift_bound_ppm);
        let host = 61.0e6;
        let mapped = sync.device_to_host_us(board(host).round() as i64).expect("estimate");
        let away_s = (host - est.at_host_us) / 1e6;
        prop_assert!((mapped - host).abs() <= est.bound_us + est.drift_bound_ppm * away_s.abs() + 2.0 * rounding);
    }
}

#[test]
fn impossible_exchanges_are_refused() {
    let mut sync: ClockSync<4> = ClockSync::new();
    let ok = Exchange {
        host_send_us: 0,
        device_receive_us: 10,
        device_send_us: 20,
        host_receive_us: 40,
    };
    assert_eq!(sync.push(ok), Ok(()));
    for bad in [
        Exchange {
            host_receive_us: -1,
            ..ok
        }, // back before it left
        Exchange {
            device_send_us: 5,
            ..ok
        }, // answered before received
        Exchange {
            device_send_us: 100,
            ..ok
        }, // board time longer than the round trip
    ] {
        assert_eq!(sync.push(bad), Err(Error::BadExchange));
    }
    let est = sync.estimate().expect("one exchange");
    assert_eq!((est.offset_us, est.bound_us, est.trusted), (-5.0, 15.0, 1));
    assert!(est.drift_bound_ppm.is_infinite()); // no drift from one exchange
    assert!(ClockSync::<4>::new().estimate().is_none());
}
