#!/usr/bin/env python3
"""`mimu vmc` read by python-osc, a marionette nobody here wrote (issue 32).

A cross-check outside the test suite: the Rust tests decode the bundles
with the `vmc` crate, whose OSC layer is `rosc`, the crate the performer
encodes with. Here the OSC layer is python-osc's, the humanoid's joint
rotations are composed with scipy, and the joint angles from them are
compared with `mimu angles` on the same calibration and recording:

    cargo build --release --features cli
    target/release/mimu calibrate tests/data/opensense_walk --method static \
        --forward +z --npose 0:1 -o walk.json
    python3 -m venv .venv && .venv/bin/pip install python-osc numpy scipy
    .venv/bin/python tools/vmc_check.py target/release/mimu walk.json tests/data/opensense_walk

What it checks, frame by frame: every datagram at most 1472 bytes, one
bundle each; the state message (loaded, calibrated); every bone's rotation
a unit quaternion; and the lumbar, hip and knee angles (ISB's Z-X-Y, the
crate's signs: see `mimu_calib::joints`) from the bones' local rotations,
each carried from Unity's frame (x right, y up, z forward, left-handed)
into the crate's body frame (x forward, y up, z right) by swapping x and z,
against the angles `mimu angles` writes. Prints the worst difference per
angle, degrees.
"""

import csv
import socket
import subprocess
import sys
import tempfile
import threading

import numpy as np
from pythonosc.osc_packet import OscPacket
from scipy.spatial.transform import Rotation

MAX_BUNDLE = 1472


def receive(sock, got, done):
    sock.settimeout(0.2)
    while not done.is_set():
        try:
            data, _ = sock.recvfrom(65536)
        except socket.timeout:
            continue
        got.append(data)


def scene_from_unity(q):
    """A Unity (x, y, z, w) rotation as the same turn in the body frame:
    the mirror swapping x and z carries the rotation's axis to minus its
    mirror image: (x, y, z, w) -> (-z, -y, -x, w)."""
    x, y, z, w = q
    return Rotation.from_quat([-z, -y, -x, w])


def zxy_deg(r):
    """Intrinsic Z-X-Y: r = Rz(a) Rx(b) Ry(c), degrees."""
    return r.as_euler("ZXY", degrees=False) * 180.0 / np.pi


def mirrored(r):
    """The left side in the right side's form: through the sagittal plane."""
    x, y, z, w = r.as_quat()
    return Rotation.from_quat([-x, -y, z, w])


def wrap(d):
    return (d + 180.0) % 360.0 - 180.0


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    mimu, cal, rec = sys.argv[1:]
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]
    got, done = [], threading.Event()
    t = threading.Thread(target=receive, args=(sock, got, done))
    t.start()
    subprocess.run(
        [mimu, "vmc", cal, rec, "--to", f"127.0.0.1:{port}", "--speed", "20"],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    import time

    time.sleep(0.5)
    done.set()
    t.join()

    frames = []
    for data in got:
        assert len(data) <= MAX_BUNDLE, len(data)
        packet = OscPacket(data)
        bones, state = {}, None
        for m in packet.messages:
            msg = m.message
            if msg.address == "/VMC/Ext/Bone/Pos":
                name, *v = msg.params
                q = np.array(v[3:7])
                assert abs(np.linalg.norm(q) - 1.0) < 1e-3, (name, q)
                bones[name] = q
            elif msg.address == "/VMC/Ext/OK":
                state = tuple(msg.params)
        assert state is not None and state[0] == 1 and state[1] == 3, state
        frames.append(bones)

    with tempfile.NamedTemporaryFile(suffix=".csv") as out:
        subprocess.run(
            [mimu, "angles", cal, rec, "-o", out.name],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        with open(out.name) as f:
            rows = list(csv.DictReader(f))
    assert len(rows) == len(frames), (len(rows), len(frames))

    def local(bones, name):
        return scene_from_unity(bones[name])

    worst = {}
    for bones, row in zip(frames, rows):
        ours = {}
        # the lumbar joint: thorax (Spine) relative to pelvis (Hips)
        a, b, c = zxy_deg(local(bones, "Spine"))
        ours["lumbar_flexion_deg"] = -a
        ours["lumbar_abduction_deg"] = b
        ours["lumbar_internal_rotation_deg"] = c
        for side, s in (("Right", "r"), ("Left", "l")):
            form = (lambda r: r) if side == "Right" else mirrored
            a, b, c = zxy_deg(form(local(bones, f"{side}UpperLeg")))
            ours[f"{s}_hip_flexion_deg"] = a
            ours[f"{s}_hip_abduction_deg"] = -b
            ours[f"{s}_hip_internal_rotation_deg"] = c
            a, b, c = zxy_deg(form(local(bones, f"{side}LowerLeg")))
            ours[f"{s}_knee_flexion_deg"] = -a
            ours[f"{s}_knee_abduction_deg"] = -b
            ours[f"{s}_knee_internal_rotation_deg"] = c
        for k, v in ours.items():
            d = abs(wrap(v - float(row[k])))
            worst[k] = max(worst.get(k, 0.0), d)
    print(f"{len(frames)} frames, {len(got)} datagrams (each <= {MAX_BUNDLE} bytes)")
    for k, d in worst.items():
        print(f"  {k:32s} worst {d:.4f} deg")
    assert max(worst.values()) < 0.1, worst
    print("every angle within 0.1 deg of mimu angles")


if __name__ == "__main__":
    main()
