#!/usr/bin/env python3
"""The official VQF's accuracy on the BROAD excerpt, by BROAD's own error
definitions (issue 33), beside `cargo run --release --example fusion`.

The error functions are BROAD's `example_code/broad_utils.py` (Daniel
Laidig, MIT OR CC-BY-4.0): the error quaternion q_imu * q_opt^-1 in the
world; total, heading and inclination RMSE over the movement phase.

    python3 -m venv .venv && .venv/bin/pip install vqf==2.1.2 numpy
    .venv/bin/python tools/vqf_accuracy.py
"""

import os

import numpy as np
import vqf

HERE = os.path.join(os.path.dirname(__file__), "..", "tests", "data", "broad")
STEM = os.path.join(HERE, "30_disturbed_stationary_magnet_C_25s")
RATE_HZ = 285.7142857142857


def quatmult(q1, q2):
    w1, x1, y1, z1 = q1.T
    w2, x2, y2, z2 = q2.T
    return np.stack(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ],
        axis=1,
    )


def invquat(q):
    return q * np.array([1, -1, -1, -1])


def rmse_deg(imu, opt, movement):
    imu = imu / np.linalg.norm(imu, axis=1)[:, None]
    opt = opt / np.linalg.norm(opt, axis=1)[:, None]
    e = quatmult(imu, invquat(opt))
    e = e / np.linalg.norm(e, axis=1)[:, None]
    total = 2 * np.arccos(np.clip(np.abs(e[:, 0]), 0, 1))[movement]
    heading = 2 * np.arctan(np.abs(e[:, 3] / e[:, 0]))[movement]
    incl = 2 * np.arccos(np.clip(np.sqrt(e[:, 0] ** 2 + e[:, 3] ** 2), 0, 1))[movement]
    r = lambda x: np.rad2deg(np.sqrt(np.mean(x**2)))  # noqa: E731
    return r(total), r(heading), r(incl)


def main():
    raw = np.loadtxt(STEM + ".csv", delimiter=",", skiprows=1, usecols=range(2, 11))
    acc, gyr, mag = (np.ascontiguousarray(raw[:, k : k + 3]) for k in (0, 3, 6))
    truth = np.loadtxt(STEM + "_truth.csv", delimiter=",", skiprows=1)
    opt, movement = truth[:, :4], truth[:, 4] > 0.5
    out = vqf.VQF(1 / RATE_HZ).updateBatch(gyr, acc, mag)
    t, h, i = rmse_deg(out["quat9D"], opt, movement)
    print(f"official VQF 9D: RMSE total {t:.2f} deg, heading {h:.2f}, inclination {i:.2f}")
    _, _, i6 = rmse_deg(out["quat6D"], opt, movement)
    print(f"official VQF 6D: RMSE inclination {i6:.2f} deg (the heading is its own)")


if __name__ == "__main__":
    main()
