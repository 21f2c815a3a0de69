#!/usr/bin/env python3
"""Elbow flexion of `mimu angles` against the same angle computed from Xsens
MVN's own segment orientations, re-zeroed at the calibration window (issue
21's MVN check; outside the test suite, as the MVN recording may not be
copied into the repository).

    cargo run --release --bin mimu --features cli -- calibrate REC.mvnx \
        --method static --forward -z --npose 0.40:0.63 --still-limit 5 -o c.json
    cargo run --release --bin mimu --features cli -- angles c.json REC.mvnx -o a.csv
    python3 tools/mvn_elbow.py mvn_segment_orientations.csv a.csv 0.40 0.63 [xzy.csv]

MVN's segment frames are x forward, y left, z up; the crate's are x
forward, y up, z right. Each MVN segment is turned to the crate's frame at
the window (its mean orientation there taken as the body frame of MVN's
pelvis heading: every segment zero at the N-pose, as a calibration makes
it), and the elbow's Z-X-Y flexion taken as `joints::elbow_angles` does.
With a fifth argument, the X-Z-Y shoulder columns of that file are
checked for NaN and for jumps between frames.
"""

import csv
import sys

import numpy as np
from scipy.spatial.transform import Rotation as R


def load(path):
    by = {}
    for row in csv.DictReader(open(path)):
        name = row.get("sensor") or row.get("segment")
        by.setdefault(name, []).append(
            (float(row["t_s"]), [float(row[k]) for k in ("w", "x", "y", "z")])
        )
    return by


def mean_rotation(rs):
    return R.from_quat(np.array([r.as_quat() for r in rs])).mean()


def main(segments_csv, angles_csv, start, end, xzy_csv=None):
    seg = load(segments_csv)
    t = np.array([s[0] for s in seg["Pelvis"]])
    win = (t >= start) & (t <= end)
    rot = {k: R.from_quat([q for _, q in v], scalar_first=True) for k, v in seg.items()}
    # the body frame at the window: MVN pelvis heading, crate axes
    px = mean_rotation([rot["Pelvis"][i] for i in np.where(win)[0]]).apply([1, 0, 0])
    heading = np.arctan2(px[1], px[0])
    # crate body axes (x fwd, y up, z right) in MVN's world (z up)
    crate_in_world = R.from_matrix([[1, 0, 0], [0, 0, -1], [0, 1, 0]])  # columns: x, y(up), z(right)
    body = R.from_euler("z", heading) * crate_in_world

    def crate_segment(name):
        m = mean_rotation([rot[name][i] for i in np.where(win)[0]])
        return rot[name] * m.inv() * body  # glob_from_seg, zero at the window

    ours = list(csv.DictReader(open(angles_csv)))
    for side, upper, fore in (("r", "RightUpperArm", "RightForeArm"), ("l", "LeftUpperArm", "LeftForeArm")):
        rel = crate_segment(upper).inv() * crate_segment(fore)
        q = rel.as_quat()  # x y z w
        if side == "l":  # mirrored onto the right: (w, -x, -y, z)
            q = q * np.array([-1, -1, 1, 1])
        # Z-X-Y intrinsic, first angle = flexion
        flexion = R.from_quat(q).as_euler("ZXY", degrees=True)[:, 0]
        mine = np.array([float(r[f"{side}_elbow_flexion_deg"]) for r in ours])
        d = mine - flexion
        print(
            f"{side} elbow flexion: {np.sqrt(np.mean(d**2)):.2f} deg RMS against MVN's segments "
            f"(max {np.max(np.abs(d)):.2f}; range {flexion.min():.1f} to {flexion.max():.1f})"
        )
    if xzy_csv:
        rows = list(csv.DictReader(open(xzy_csv)))
        for c in rows[0]:
            if "shoulder_xzy" in c:
                v = np.array([float(r[c]) for r in rows])
                print(f"{c}: NaN {int(np.isnan(v).sum())}, largest step {np.max(np.abs(np.diff(v))):.2f} deg, "
                      f"range {v.min():.1f} to {v.max():.1f}")
            if c.endswith("near_lock"):
                v = np.array([float(r[c]) for r in rows])
                print(f"{c}: {int(v.sum())} of {len(v)} frames near the lock")


if __name__ == "__main__":
    a = sys.argv
    main(a[1], a[2], float(a[3]), float(a[4]), a[5] if len(a) > 5 else None)
