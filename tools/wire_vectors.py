#!/usr/bin/env python3
"""Test vectors of the crate's wire format, version 2, made independently of
the crate: struct packing, a bitwise CRC-32C and the standard library's
HMAC-SHA-256, from the table in `src/live/wire.rs`.

    python3 tools/wire_vectors.py

prints each vector's name and hex bytes, as `tests/live/wire.rs` holds them.
It also makes the version 2 vectors of kinds 1-4 that the tests held before
kind 5, as a check of this encoder against them.
"""
import hashlib
import hmac
import struct


def crc32c(data: bytes) -> int:
    """CRC-32C (Castagnoli), reflected, bit by bit."""
    crc = 0xFFFFFFFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = (crc >> 1) ^ 0x82F63B78 if crc & 1 else crc >> 1
    return crc ^ 0xFFFFFFFF


KEY = bytes(range(32))


def packet(kind: int, board: int, boot: int, seq: int, body: bytes, keyed: bool) -> bytes:
    head = b"MC" + struct.pack("<BBBBHII", 2, kind, 1 if keyed else 0, 0, board, boot, seq)
    out = head + body
    if keyed:
        out += hmac.new(KEY, out, hashlib.sha256).digest()[:16]
    return out + struct.pack("<I", crc32c(out))


def raw_body(device_us: int, encoding: int, values) -> bytes:
    fmt = {0: "<9h", 1: "<9f", 2: "<6h", 3: "<6f"}[encoding]
    return struct.pack("<QB", device_us, encoding) + struct.pack(fmt, *values)


assert crc32c(b"123456789") == 0xE3069283

# kind 1, as held before: a check of this encoder
old = packet(1, 3, 0xDEADBEEF, 41, struct.pack("<QB4h", 1_234_567, 0, 16384, 0, -8192, 100), False)
assert old.hex() == "4d43020100000300efbeadde2900000087d6120000000000000040000000e064002e8c7e07"

VECTORS = [
    # the BNO055's registers 0x08-0x19: acc 9.81 m/s^2 on z (981), mag
    # 20 uT on y and -40 on z (320, -640), gyro 1 deg/s on x and -2.5 on z
    ("raw_bno055", 5, 4, 0x0BAD_CAFE, 1000,
     raw_body(2_000_000, 0, [0, 0, 981, 0, 320, -640, 16, 0, -40]), False),
    ("raw_f32", 5, 4, 0x0BAD_CAFE, 1001,
     raw_body(2_010_000, 1, [0.0, -9.75, 0.5, 12.0, -3.5, 40.25, 0.125, -1.0, 2.0]), False),
    ("raw_bno055_6_axis", 5, 9, 1, 0xFFFF_FFFF,
     raw_body(1 << 40, 2, [-32768, 32767, 981, 1, -1, 0]), False),
    ("raw_f32_6_axis", 5, 9, 1, 7,
     raw_body(123, 3, [0.25, 0.0, 9.5, -0.5, 0.0, 21.0]), False),
    ("raw_f32_authenticated", 5, 4, 0x0BAD_CAFE, 1001,
     raw_body(2_010_000, 1, [0.0, -9.75, 0.5, 12.0, -3.5, 40.25, 0.125, -1.0, 2.0]), True),
]

for name, kind, board, boot, seq, body, keyed in VECTORS:
    b = packet(kind, board, boot, seq, body, keyed)
    print(f"{name} ({len(b)} bytes): {b.hex()}")
