#!/usr/bin/env python3
"""Each knee's hinge axis by qmt's jointAxisEstHingeOlsson and by this crate.

A cross-check outside the test suite (issue 20). It reads OpenSense's
walking trial (the Xsens exports in tests/data/opensense_walk: accelerometer
and orientation matrix per sample, no gyroscope, so the angular velocity is
taken from consecutive orientations) and the functional calibration of the
same trial:

    cargo run --release --bin mimu --features cli -- \
        calibrate tests/data/opensense_walk --method functional -o walk_functional.json
    python3 -m venv .venv && .venv/bin/pip install qmt numpy scipy
    .venv/bin/python tools/qmt_hinge.py tests/data/opensense_walk walk_functional.json

With `--turn SEED FOLDER OUT` it first writes a copy of FOLDER to OUT whose
every sensor's world is turned about the vertical by a heading of its own
(uniform to 180 deg, then drifting up to 0.4 deg/s with a random walk:
6-axis sensors, issue 29); calibrate that copy and compare its axes with
qmt's on the untouched trial (qmt uses each sensor's own accelerations and
angular velocity, which no heading of its world changes):

    .venv/bin/python tools/qmt_hinge.py --turn 1 tests/data/opensense_walk /tmp/turned
    cargo run --release --bin mimu --features cli -- \
        calibrate /tmp/turned --method functional -o turned.json
    .venv/bin/python tools/qmt_hinge.py tests/data/opensense_walk turned.json

The line "the axes' own agreement through the N-pose" uses the untouched
trial's relative orientation, so for a turned calibration it says how well
its two axes, fitted each in its own world, still describe one hinge.

It runs qmt's jointAxisEstHingeOlsson (TU Berlin, Olsson et al. 2020) on
each knee's thigh and shank sensors over the motion after the calibration's
N-pose, then prints the angle between qmt's axis and the crate's (the
calibration report's `axis_in_parent`, `axis_in_child`) in each sensor's
frame, up to sign (qmt's sign is arbitrary).
"""

import glob
import json
import os
import re
import sys

import numpy as np
import qmt
from scipy.spatial.transform import Rotation


def read_xsens(path):
    """Accelerations (N, 3) and glob_from_sensor matrices (N, 3, 3)."""
    with open(path) as f:
        lines = [l for l in f if not l.startswith("//")]
    header = lines[0].rstrip("\n").split("\t")
    rows = [l.rstrip("\n").split("\t") for l in lines[1:] if l.strip()]
    col = {name: i for i, name in enumerate(header)}
    acc = np.array([[float(r[col[f"Acc_{a}"]]) for a in "XYZ"] for r in rows])
    mat = np.zeros((len(rows), 3, 3))
    for i in range(3):
        for j in range(3):
            k = col[f"Mat[{i + 1}][{j + 1}]"]
            mat[:, i, j] = [float(r[k]) for r in rows]
    return acc, mat


def names(folder):
    """Device id -> the mapping's name."""
    text = open(os.path.join(folder, "myIMUMappings.xml")).read()
    pairs = re.findall(
        r'<ExperimentalSensor name="_?([0-9A-F]+)">.*?<name_in_model>(\w+)</name_in_model>',
        text,
        re.S,
    )
    return {dev: name for dev, name in pairs}


def angle_deg(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    c = abs(np.dot(a, b)) / (np.linalg.norm(a) * np.linalg.norm(b))
    return np.degrees(np.arccos(min(1.0, c)))


def main(folder, calibration):
    by_name = {}
    for dev, name in names(folder).items():
        (path,) = glob.glob(os.path.join(folder, "IMUData", f"*{dev}.txt"))
        by_name[name] = read_xsens(path)
    cal = json.load(open(calibration))
    meta = cal.get("metadata", {})
    start = int(round(100 * float(meta.get("npose_end_s", 2.0))))
    rate = 100.0
    for h in cal["report"]["hinges"]:
        sides = []
        for who, axis in ((h["parent"], h["axis_in_parent"]), (h["child"], h["axis_in_child"])):
            acc, mat = by_name[who]
            rot = Rotation.from_matrix(mat)
            # the angular velocity in the sensor's frame, from the orientations
            gyr = (rot[:-1].inv() * rot[1:]).as_rotvec() * rate
            sides.append((acc[start:-1], gyr[start:], axis))
        (a1, g1, ours1), (a2, g2, ours2) = sides
        n = min(len(a1), len(a2))
        a1, g1, a2, g2 = a1[:n], g1[:n], a2[:n], g2[:n]
        for label, settings in (
            ("default", None),
            ("gyroscope only", {"wa": 0.0, "wg": 1.0}),
            ("sample selection", {"useSampleSelection": True}),
        ):
            j1, j2 = qmt.jointAxisEstHingeOlsson(a1, a2, g1, g2, estSettings=settings)[:2]
            j1, j2 = np.ravel(j1), np.ravel(j2)
            # a hinge's two axes are one: the shank's, seen from the thigh
            # at the N-pose, must be the thigh's
            (_, m1), (_, m2) = by_name[h["parent"]], by_name[h["child"]]
            rel_n = Rotation.from_matrix(m1[:start]).mean().inv() * Rotation.from_matrix(m2[:start]).mean()
            print(
                f"  the axes' own agreement through the N-pose: qmt "
                f"{angle_deg(rel_n.apply(j2), j1):.2f} deg, ours {angle_deg(rel_n.apply(ours2), ours1):.2f} deg"
            )
            print(
                f"{h['parent']} -> {h['child']} (qmt {label}): qmt {np.round(j1, 3)} / "
                f"{np.round(j2, 3)}, ours {np.round(ours1, 3)} / {np.round(ours2, 3)}; "
                f"angle {angle_deg(j1, ours1):.2f} deg (thigh), {angle_deg(j2, ours2):.2f} deg (shank)",
                flush=True,
            )


def turn(seed, folder, out):
    """A copy of `folder` with every sensor's world turned about z by its
    own heading: an offset, a rate and a random walk."""
    import shutil

    rng = np.random.default_rng(int(seed))
    os.makedirs(os.path.join(out, "IMUData"), exist_ok=True)
    shutil.copy(os.path.join(folder, "myIMUMappings.xml"), out)
    for path in sorted(glob.glob(os.path.join(folder, "IMUData", "*.txt"))):
        offset, rate = rng.uniform(-180, 180), rng.uniform(-0.4, 0.4)
        with open(path) as f:
            lines = f.readlines()
        body = [i for i, l in enumerate(lines) if not l.startswith("//")]
        header = lines[body[0]].rstrip("\n").split("\t")
        cols = [[header.index(f"Mat[{i + 1}][{j + 1}]") for j in range(3)] for i in range(3)]
        walk = 0.0
        for n, i in enumerate(body[1:]):
            row = lines[i].rstrip("\n").split("\t")
            if len(row) < len(header):
                continue
            walk += 0.05 * np.sqrt(0.01) * rng.standard_normal()
            delta = np.radians(offset + rate * n / 100.0 + walk)
            m = np.array([[float(row[cols[a][b]]) for b in range(3)] for a in range(3)])
            c, s_ = np.cos(delta), np.sin(delta)
            m = np.array([[c, -s_, 0.0], [s_, c, 0.0], [0.0, 0.0, 1.0]]) @ m
            for a in range(3):
                for b in range(3):
                    row[cols[a][b]] = f"{m[a, b]:.6f}"
            lines[i] = "\t".join(row) + "\n"
        with open(os.path.join(out, "IMUData", os.path.basename(path)), "w") as f:
            f.writelines(lines)
        print(f"{os.path.basename(path)}: offset {offset:.1f} deg, drift {rate:.3f} deg/s")


if __name__ == "__main__":
    if sys.argv[1] == "--turn":
        turn(*sys.argv[2:5])
    else:
        main(*sys.argv[1:3])
