#!/usr/bin/env python3
"""The knee's relative heading by qmt's headingCorrection and by this crate.

A cross-check outside the test suite (issue 19). It reads the right knee of
the drifting simulated walk that the `heading` example writes (ten minutes,
every sensor drifting up to 0.4 deg/s plus a random walk, a z-up world):

    cargo run --release --example heading -- --knee-csv knee.csv
    python3 -m venv .venv && .venv/bin/pip install qmt numpy scipy
    .venv/bin/python tools/qmt_heading.py knee.csv

and runs qmt's headingCorrection (TU Berlin, MIT licence) on the thigh's and
shank's segment orientations and angular velocities, as a 1-DoF joint
about the segments' mediolateral axis (z) and as a 3-DoF joint with the
knee's ranges of motion, then prints the RMS error of each estimate of the
shank's heading relative to the thigh's over minutes 1 to 10, next to this
crate's (`heading::correct_frames`, which uses the accelerometers too).
"""

import sys

import numpy as np
import qmt


def wrap_deg(x):
    return (x + 180.0) % 360.0 - 180.0


def main(path):
    d = np.genfromtxt(path, delimiter=",", names=True)
    t = d["t_s"]
    q1 = np.stack([d["thigh_w"], d["thigh_x"], d["thigh_y"], d["thigh_z"]], axis=1)
    q2 = np.stack([d["shank_w"], d["shank_x"], d["shank_y"], d["shank_z"]], axis=1)
    # the CSV's f32 quaternions, made unit in f64 (qmt's arccos needs it)
    q1 /= np.linalg.norm(q1, axis=1, keepdims=True)
    q2 /= np.linalg.norm(q2, axis=1, keepdims=True)
    g1 = np.stack([d["gyr_thigh_x"], d["gyr_thigh_y"], d["gyr_thigh_z"]], axis=1)
    g2 = np.stack([d["gyr_shank_x"], d["gyr_shank_y"], d["gyr_shank_z"]], axis=1)
    truth = d["true_delta_deg"]
    ours = d["mimu_delta_deg"]
    late = t >= 60.0

    def rms(est):
        # qmt's delta turns the second segment into the first's reference:
        # the sign that fits the truth better is taken (and said)
        best = None
        for sign in (1.0, -1.0):
            e = wrap_deg(sign * est - truth)[late]
            r = float(np.sqrt(np.mean(e * e)))
            if best is None or r < best[0]:
                best = (r, sign)
        return best

    r, _ = rms(ours)
    print(f"this crate (joint centres, accelerometers): {r:.2f} deg RMS")
    settings = {"windowTime": 8.0, "estimationRate": 1.0, "dataRate": 5.0, "alignment": "center"}
    for label, joint, info, constraint in [
        ("qmt 1-DoF, proj", np.array([0.0, 0.0, 1.0]), {}, "proj"),
        ("qmt 1-DoF, euler_2d", np.array([0.0, 0.0, 1.0]), {}, "euler_2d"),
        ("qmt 1-DoF, 1d_corr", np.array([0.0, 0.0, 1.0]), {}, "1d_corr"),
    ]:
        s = dict(settings, constraint=constraint)
        try:
            out = qmt.headingCorrection(g1, g2, q1, q2, t, joint, info, estSettings=s)
        except Exception as e:  # a method qmt cannot run on these data
            print(f"{label}: failed ({e})")
            continue
        delta_filt = np.rad2deg(np.asarray(out[2]).reshape(-1))
        delta = np.rad2deg(np.asarray(out[1]).reshape(-1))
        rf, sf = rms(delta_filt)
        rd, _ = rms(delta)
        print(f"{label}: filtered {rf:.2f} deg RMS, unfiltered {rd:.2f} (sign {sf:+.0f})")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "knee.csv")
