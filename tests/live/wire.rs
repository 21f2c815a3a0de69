//! The wire format, version 2: test vectors (packets and their exact
//! bytes, made by an independent Python encoder with its own bitwise
//! CRC-32C and the standard library's HMAC: `tools/wire_vectors.py` makes
//! the raw samples', kind 5), round trips, and refusal of every damaged
//! packet: every single-bit flip, every cut, every pad.

use mimu_calib::Vec3;
use mimu_calib::live::wire::{
    Body, Key, MAX_PACKET, Packet, PacketFault, Payload, RawPayload, crc32c,
};
use proptest::prelude::*;

fn hex(s: &str) -> Vec<u8> {
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).expect("hex"))
        .collect()
}

fn key() -> Key {
    let bytes: Vec<u8> = (0u8..32).collect();
    Key::new(&bytes).expect("32 bytes")
}

/// The vector named `name`.
fn vector(name: &str) -> (&'static str, Packet, bool, Vec<u8>) {
    vectors()
        .into_iter()
        .find(|v| v.0 == name)
        .expect("a vector of that name")
}

/// (name, packet, key?, exact bytes).
fn vectors() -> Vec<(&'static str, Packet, bool, Vec<u8>)> {
    let sample_raw = Packet {
        board: 3,
        boot: 0xdead_beef,
        seq: 41,
        body: Body::Sample {
            device_time_us: 1_234_567,
            payload: Payload::Bno055Raw([16384, 0, -8192, 100]),
        },
    };
    let response = Packet {
        board: 7,
        boot: 0xcafe_f00d,
        seq: 0x0102_0304,
        body: Body::SyncResponse {
            host_send_us: 5_000_000,
            device_receive_us: 9_000_100,
            device_send_us: 9_000_150,
        },
    };
    let raw_f32 = Packet {
        board: 4,
        boot: 0x0bad_cafe,
        seq: 1001,
        body: Body::RawSample {
            device_time_us: 2_010_000,
            payload: RawPayload::F32([0.0, -9.75, 0.5, 12.0, -3.5, 40.25, 0.125, -1.0, 2.0]),
        },
    };
    vec![
        (
            "raw_bno055",
            Packet {
                board: 4,
                boot: 0x0bad_cafe,
                seq: 1000,
                body: Body::RawSample {
                    device_time_us: 2_000_000,
                    payload: RawPayload::Bno055([0, 0, 981, 0, 320, -640, 16, 0, -40]),
                },
            },
            false,
            hex(
                "4d43020500000400fecaad0be803000080841e00000000000000000000d5030000400180fd10000000d8ffe569a5af",
            ),
        ),
        (
            "raw_f32",
            raw_f32,
            false,
            hex(
                "4d43020500000400fecaad0be903000090ab1e0000000000010000000000001cc10000003f00004041000060c0000021420000003e000080bf000000408fa497b6",
            ),
        ),
        (
            "raw_bno055_6_axis",
            Packet {
                board: 9,
                boot: 1,
                seq: u32::MAX,
                body: Body::RawSample {
                    device_time_us: 1 << 40,
                    payload: RawPayload::Bno055SixAxis([-32768, 32767, 981, 1, -1, 0]),
                },
            },
            false,
            hex(
                "4d4302050000090001000000ffffffff0000000000010000020080ff7fd5030100ffff000034e4fbf8",
            ),
        ),
        (
            "raw_f32_6_axis",
            Packet {
                board: 9,
                boot: 1,
                seq: 7,
                body: Body::RawSample {
                    device_time_us: 123,
                    payload: RawPayload::F32SixAxis([0.25, 0.0, 9.5, -0.5, 0.0, 21.0]),
                },
            },
            false,
            hex(
                "4d4302050000090001000000070000007b00000000000000030000803e0000000000001841000000bf000000000000a8417dfa081f",
            ),
        ),
        (
            "raw_f32_authenticated",
            raw_f32,
            true,
            hex(
                "4d43020501000400fecaad0be903000090ab1e0000000000010000000000001cc10000003f00004041000060c0000021420000003e000080bf0000004018a7e3a2172d266ac4981a1a63bcc0abe0e52c6f",
            ),
        ),
        (
            "sample_raw",
            sample_raw,
            false,
            hex("4d43020100000300efbeadde2900000087d6120000000000000040000000e064002e8c7e07"),
        ),
        (
            "sample_f32",
            Packet {
                board: 65535,
                boot: 1,
                seq: u32::MAX,
                body: Body::Sample {
                    device_time_us: 1 << 53,
                    payload: Payload::F32([0.5, -0.5, 0.5, -0.5]),
                },
            },
            false,
            hex(
                "4d4302010000ffff01000000ffffffff0000000000002000010000003f000000bf0000003f000000bfa7c936ea",
            ),
        ),
        (
            "request",
            Packet {
                board: 7,
                boot: 0,
                seq: 0x0102_0304,
                body: Body::SyncRequest {
                    host_send_us: 5_000_000,
                },
            },
            false,
            hex("4d430202000007000000000004030201404b4c00000000003696fa52"),
        ),
        (
            "response",
            response,
            false,
            hex(
                "4d430203000007000df0feca04030201404b4c0000000000a454890000000000d654890000000000662a7fb4",
            ),
        ),
        (
            "hello",
            Packet {
                board: 2,
                boot: 0x1234_5678,
                seq: 0,
                body: Body::Hello {
                    rate_hz: 100,
                    device_time_us: 777,
                },
            },
            false,
            hex("4d43020400000200785634120000000064000903000000000000b12822b8"),
        ),
        (
            "sample_raw_authenticated",
            sample_raw,
            true,
            hex(
                "4d43020101000300efbeadde2900000087d6120000000000000040000000e06400c994b949315c203ae768cb8f22d4d41d2c6eb9a6",
            ),
        ),
        (
            "response_authenticated",
            response,
            true,
            hex(
                "4d430203010007000df0feca04030201404b4c0000000000a454890000000000d6548900000000000395f3fe6a90239971188ea034dd34a09f6ac0cd",
            ),
        ),
    ]
}

#[test]
fn the_bno055_raw_vector_reads_in_si_units_by_the_datasheet_scales() {
    // registers 0x08-0x19: acc 1 LSB = 0.01 m/s^2, mag 1/16 uT, gyro 1/16
    // deg/s (BNO055 datasheet, tables 3-17, 3-19, 3-22)
    let (_, p, _, _) = vector("raw_bno055");
    let Body::RawSample { payload, .. } = p.body else {
        panic!("a raw sample")
    };
    let r = payload.reading();
    assert_eq!(r.acc_m_s2, Vec3::new(0.0, 0.0, 9.81));
    assert_eq!(r.mag_ut, Some(Vec3::new(0.0, 20.0, -40.0)));
    let deg = r.gyr_rad_s * (180.0 / std::f32::consts::PI);
    assert!((deg - Vec3::new(1.0, 0.0, -2.5)).length() < 1e-5, "{deg}");
    assert_eq!(MAX_PACKET, 81); // the authenticated 9-axis f32 raw sample
}

#[test]
fn crc32c_matches_its_published_check_value() {
    assert_eq!(crc32c(b"123456789"), 0xe306_9283); // RFC 3720 B.4 / the CRC catalogue
    assert_eq!(crc32c(b""), 0);
}

#[test]
fn every_test_vector_encodes_to_its_exact_bytes_and_decodes_back() {
    let key = key();
    for (name, packet, authenticated, bytes) in vectors() {
        let k = authenticated.then_some(&key);
        let mut buf = [0u8; MAX_PACKET];
        let n = packet.encode(&mut buf, k).expect("fits");
        assert_eq!(&buf[..n], bytes.as_slice(), "{name}");
        assert_eq!(n, packet.encoded_len(authenticated), "{name}");
        let back = Packet::decode(&bytes, Some(&key)).expect(name);
        assert_eq!(back.packet, packet, "{name}");
        assert_eq!(back.authenticated, authenticated, "{name}");
    }
}

#[test]
fn every_single_bit_flip_of_every_vector_is_refused() {
    let key = key();
    let mut flips = 0;
    for (name, _, _, bytes) in vectors() {
        for bit in 0..bytes.len() * 8 {
            let mut b = bytes.clone();
            b[bit / 8] ^= 1 << (bit % 8);
            let got = Packet::decode(&b, Some(&key));
            assert!(got.is_err(), "{name}: bit {bit} flipped decodes as {got:?}");
            flips += 1;
        }
    }
    assert_eq!(
        flips,
        (47 + 65 + 41 + 53 + 81 + 37 + 45 + 28 + 44 + 30 + 53 + 60) * 8
    );
}

#[test]
fn version_1_and_foreign_packets_are_refused_by_name() {
    // a version 1 sample, as the old host and boards sent it
    let v1 = hex("4d430101030000000000");
    assert_eq!(
        Packet::decode(&v1, None),
        Err(PacketFault::UnsupportedVersion { found: 1 })
    );
    assert_eq!(
        PacketFault::UnsupportedVersion { found: 1 }.to_string(),
        "wire format version 1, this build speaks version 2"
    );
    assert_eq!(
        Packet::decode(b"GET / HTTP/1.1", None),
        Err(PacketFault::BadMagic)
    );
    assert_eq!(
        Packet::decode(b"MC", None),
        Err(PacketFault::Truncated {
            expected: 20,
            got: 2
        })
    );
}

#[test]
fn an_authenticated_packet_needs_the_key_and_the_right_one() {
    let (_, _, _, bytes) = vector("sample_raw_authenticated");
    assert_eq!(Packet::decode(&bytes, None), Err(PacketFault::KeyNeeded));
    let other = Key::new(&[9u8; 32]).expect("32 bytes");
    assert_eq!(
        Packet::decode(&bytes, Some(&other)),
        Err(PacketFault::BadTag)
    );
    // a tag made for one packet does not fit another: re-signing needs the key
    let mut forged = bytes.clone();
    forged[12] ^= 1; // seq 41 -> 40
    let n = forged.len();
    let crc = crc32c(&forged[..n - 4]).to_le_bytes();
    forged[n - 4..].copy_from_slice(&crc); // a forger can fix the CRC, not the tag
    assert_eq!(
        Packet::decode(&forged, Some(&key())),
        Err(PacketFault::BadTag)
    );
    assert!(Key::new(&[1u8; 15]).is_err());
    assert_eq!(format!("{:?}", key()), "Key(..)");
}

#[test]
fn boot_id_zero_flags_and_encodings_are_checked_after_the_crc() {
    let fix = |mut b: Vec<u8>| {
        let n = b.len();
        let crc = crc32c(&b[..n - 4]).to_le_bytes();
        b[n - 4..].copy_from_slice(&crc);
        b
    };
    let (_, _, _, sample) = vector("sample_raw");
    let mut zero_boot = sample.clone();
    zero_boot[8..12].copy_from_slice(&[0; 4]);
    assert_eq!(
        Packet::decode(&fix(zero_boot), None),
        Err(PacketFault::ZeroBootId)
    );
    let mut flags = sample.clone();
    flags[4] = 0x80;
    assert_eq!(
        Packet::decode(&fix(flags), None),
        Err(PacketFault::UnknownFlags { flags: 0x80 })
    );
    let mut kind = sample.clone();
    kind[3] = 9;
    assert_eq!(
        Packet::decode(&fix(kind), None),
        Err(PacketFault::UnknownKind { kind: 9 })
    );
    let mut encoding = sample;
    encoding[24] = 5;
    assert_eq!(
        Packet::decode(&fix(encoding), None),
        Err(PacketFault::UnknownEncoding { encoding: 5 })
    );
    // a raw sample's encodings are 0 to 3, each with its own size
    let (_, _, _, raw) = vector("raw_bno055");
    let mut encoding = raw.clone();
    encoding[24] = 4;
    assert_eq!(
        Packet::decode(&fix(encoding), None),
        Err(PacketFault::UnknownEncoding { encoding: 4 })
    );
    let mut six_axis = raw;
    six_axis[24] = 2; // 9 registers' bytes where 6 belong
    assert_eq!(
        Packet::decode(&fix(six_axis), None),
        Err(PacketFault::Oversized {
            expected: 41,
            got: 47
        })
    );
}

fn packet() -> impl Strategy<Value = Packet> {
    let body = prop_oneof![
        (any::<u64>(), any::<[i16; 4]>()).prop_map(|(t, q)| Body::Sample {
            device_time_us: t,
            payload: Payload::Bno055Raw(q)
        }),
        (any::<u64>(), any::<[u32; 4]>()).prop_map(|(t, q)| Body::Sample {
            device_time_us: t,
            payload: Payload::F32(q.map(f32::from_bits))
        }),
        any::<u64>().prop_map(|t| Body::SyncRequest { host_send_us: t }),
        (any::<u64>(), any::<u64>(), any::<u64>()).prop_map(|(a, b, c)| Body::SyncResponse {
            host_send_us: a,
            device_receive_us: b,
            device_send_us: c
        }),
        (any::<u16>(), any::<u64>()).prop_map(|(r, t)| Body::Hello {
            rate_hz: r,
            device_time_us: t
        }),
        (any::<u64>(), any::<[i16; 9]>()).prop_map(|(t, v)| Body::RawSample {
            device_time_us: t,
            payload: RawPayload::Bno055(v)
        }),
        (any::<u64>(), any::<[u32; 9]>()).prop_map(|(t, v)| Body::RawSample {
            device_time_us: t,
            payload: RawPayload::F32(v.map(f32::from_bits))
        }),
        (any::<u64>(), any::<[i16; 6]>()).prop_map(|(t, v)| Body::RawSample {
            device_time_us: t,
            payload: RawPayload::Bno055SixAxis(v)
        }),
        (any::<u64>(), any::<[u32; 6]>()).prop_map(|(t, v)| Body::RawSample {
            device_time_us: t,
            payload: RawPayload::F32SixAxis(v.map(f32::from_bits))
        }),
    ];
    (any::<u16>(), 1u32.., any::<u32>(), body).prop_map(|(board, boot, seq, body)| Packet {
        board,
        boot,
        seq,
        body,
    })
}

fn bytes_of(p: &Packet, key: Option<&Key>) -> Vec<u8> {
    let mut buf = [0u8; MAX_PACKET];
    let n = p.encode(&mut buf, key).expect("fits");
    buf[..n].to_vec()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// encode(decode(encode(p))) = encode(p), bit for bit (NaN payloads
    /// included), with and without a key.
    #[test]
    fn decode_then_encode_gives_the_same_bytes(p in packet(), keyed in any::<bool>()) {
        let key = key();
        let k = keyed.then_some(&key);
        let bytes = bytes_of(&p, k);
        prop_assert_eq!(bytes.len(), p.encoded_len(keyed));
        let back = Packet::decode(&bytes, Some(&key)).expect("valid");
        prop_assert_eq!(back.authenticated, keyed);
        prop_assert_eq!(bytes_of(&back.packet, k), bytes);
    }

    /// Every cut of a valid packet, and every padding, is refused.
    #[test]
    fn a_cut_or_padded_packet_is_refused(p in packet(), extra in 1usize..8) {
        let bytes = bytes_of(&p, None);
        for cut in 0..bytes.len() {
            prop_assert!(Packet::decode(&bytes[..cut], None).is_err(), "cut at {}", cut);
        }
        let mut padded = bytes.clone();
        padded.extend(std::iter::repeat_n(0u8, extra));
        prop_assert!(Packet::decode(&padded, None).is_err());
    }

    /// Mutations of valid packets (the accept path, not only the first
    /// checks): a flipped bit is always refused; any other mutation either
    /// is refused or re-encodes to exactly the mutated bytes (it was a
    /// valid packet after all). Never a panic.
    #[test]
    fn mutated_valid_packets_are_refused_or_exactly_valid(
        p in packet(),
        keyed in any::<bool>(),
        flips in proptest::collection::vec((any::<prop::sample::Index>(), 0u8..8), 1..4),
        overwrite in proptest::option::of((any::<prop::sample::Index>(), any::<u8>())),
    ) {
        let key = key();
        let k = keyed.then_some(&key);
        let mut bytes = bytes_of(&p, k);
        for (i, bit) in &flips {
            let i = i.index(bytes.len());
            bytes[i] ^= 1 << bit;
        }
        if flips.len() == 1 && overwrite.is_none() {
            prop_assert!(Packet::decode(&bytes, Some(&key)).is_err());
        }
        if let Some((i, v)) = overwrite {
            let i = i.index(bytes.len());
            bytes[i] = v;
        }
        if let Ok(d) = Packet::decode(&bytes, Some(&key)) {
            prop_assert_eq!(bytes_of(&d.packet, d.authenticated.then_some(&key)), bytes);
        }
    }

    /// Any bytes at all, framed as ours or not: a packet or a fault, never a
    /// panic.
    #[test]
    fn no_bytes_make_the_decoder_panic(bytes in proptest::collection::vec(any::<u8>(), 0..80)) {
        let _ = Packet::decode(&bytes, None);
        let mut framed = b"MC\x02".to_vec();
        framed.extend_from_slice(&bytes);
        let _ = Packet::decode(&framed, Some(&key()));
    }
}

/// Time-boxed fuzzing of the decoder's deep paths (`MIMU_FUZZ_SECONDS`,
/// default 2): valid packets of every kind, with and without a tag, mutated
/// (bit flips, overwritten bytes, cuts, pads) and, half the time, their CRC
/// repaired as a forger would, so that every check after the CRC is
/// reached. Nothing panics; whatever is accepted re-encodes to exactly its
/// bytes; a tagged packet changed and re-CRCed is never accepted; and every
/// refusal after the CRC is seen at least once.
#[test]
fn fuzzing_with_repaired_crcs_reaches_every_check_and_never_accepts_a_forgery() {
    let seconds: f64 = std::env::var("MIMU_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2.0);
    let key = key();
    let bases: Vec<(Vec<u8>, bool)> = vectors()
        .into_iter()
        .map(|(_, _, tagged, bytes)| (bytes, tagged))
        .collect();
    let mut rng = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        rng
    };
    let mut seen = std::collections::HashSet::new();
    let (mut cases, mut accepted) = (0u64, 0u64);
    let start = std::time::Instant::now();
    while start.elapsed().as_secs_f64() < seconds {
        let (base, tagged) = &bases[(next() % bases.len() as u64) as usize];
        let mut b = base.clone();
        for _ in 0..1 + next() % 3 {
            match next() % 4 {
                0 | 1 => {
                    let bit = (next() % (b.len() as u64 * 8)) as usize;
                    b[bit / 8] ^= 1 << (bit % 8);
                }
                2 => {
                    let i = (next() % b.len() as u64) as usize;
                    b[i] = next() as u8;
                }
                _ if next() % 2 == 0 && b.len() > 5 => {
                    b.truncate(b.len() - 1 - (next() % 4) as usize);
                }
                _ => b.push(next() as u8),
            }
        }
        let repaired = next() % 2 == 0 && b.len() >= 4;
        if repaired {
            let n = b.len();
            let crc = crc32c(&b[..n - 4]).to_le_bytes();
            b[n - 4..].copy_from_slice(&crc);
        }
        cases += 1;
        match Packet::decode(&b, Some(&key)) {
            Ok(d) => {
                accepted += 1;
                let again = bytes_of(&d.packet, d.authenticated.then_some(&key));
                assert_eq!(again, b, "accepted bytes re-encode exactly");
                if *tagged && repaired && b != *base {
                    assert!(
                        !d.authenticated,
                        "a changed tagged packet passed its tag: {b:?}"
                    );
                }
            }
            Err(fault) => {
                seen.insert(std::mem::discriminant(&fault));
            }
        }
    }
    for fault in [
        PacketFault::BadChecksum,
        PacketFault::UnknownKind { kind: 0 },
        PacketFault::UnknownFlags { flags: 0 },
        PacketFault::UnknownEncoding { encoding: 0 },
        PacketFault::ZeroBootId,
        PacketFault::BadTag,
        PacketFault::BadMagic,
        PacketFault::UnsupportedVersion { found: 0 },
        PacketFault::Truncated {
            expected: 0,
            got: 0,
        },
        PacketFault::Oversized {
            expected: 0,
            got: 0,
        },
    ] {
        assert!(
            seen.contains(&std::mem::discriminant(&fault)),
            "{fault:?} never reached in {cases} cases"
        );
    }
    eprintln!(
        "fuzzed {cases} packets, {accepted} accepted (exact re-encodings), {} kinds of refusal",
        seen.len()
    );
    assert!(
        accepted > 0 && cases > 10_000,
        "{accepted} of {cases} accepted"
    );
}
