"""cal.apply on 1 M frames of 10 sensors against the same work in numpy
(vectorised Hamilton products) and in scipy's Rotation: a benchmark, not a
test (issue 22). Prints seconds per run (best of 3) and the ratios.

    .venv/bin/pip install ./python scipy
    .venv/bin/python python/bench.py [frames]
"""

import sys
import time

import numpy as np
from scipy.spatial.transform import Rotation

import mimu_calib

FRAMES = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
SENSORS = 10


def hamilton(a, b):
    """a * b for (..., 4) arrays, scalar first."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def best(f, runs=3):
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main():
    rng = np.random.default_rng(1)
    # a calibration of ten sensors with random mountings
    seg_from_sensor = Rotation.random(SENSORS, random_state=2).as_quat(scalar_first=True)
    t = np.arange(200) / 100.0
    glob = Rotation.random(SENSORS, random_state=3).as_quat(scalar_first=True)
    still = np.broadcast_to(glob, (200, SENSORS, 4)).copy()
    names = ["pelvis", "thorax", "r_upper_arm", "r_forearm", "l_upper_arm", "l_forearm",
             "r_thigh", "r_shank", "l_thigh", "l_shank"]
    rec = mimu_calib.Recording.from_arrays(t, names, still)
    cal = mimu_calib.calibrate(rec, "static", forward="+x", npose="0:1.5")
    seg_from_sensor = cal.seg_from_sensor
    q = Rotation.random(FRAMES * SENSORS, random_state=4).as_quat(scalar_first=True).reshape(FRAMES, SENSORS, 4)
    inverse = seg_from_sensor * np.array([1, -1, -1, -1])

    t_rust, ours = best(lambda: cal.apply(q))
    t_one, _ = best(lambda: cal.apply(q, threads=1))
    t_numpy, theirs = best(lambda: hamilton(q, inverse[None, :, :]))
    # q * r as a 4x4 matrix of r's per sensor, times q: numpy's einsum
    w, x, y, z = np.moveaxis(inverse, -1, 0)
    right = np.stack([
        np.stack([w, -x, -y, -z], -1),
        np.stack([x, w, z, -y], -1),
        np.stack([y, -z, w, x], -1),
        np.stack([z, y, -x, w], -1),
    ], -2)  # (S, 4, 4): right[s] @ q = q * inverse[s]
    t_einsum, by_einsum = best(lambda: np.einsum("sij,nsj->nsi", right, q, optimize=True))
    sensor_from_seg = Rotation.from_quat(np.tile(seg_from_sensor, (FRAMES, 1)), scalar_first=True).inv()
    flat = q.reshape(-1, 4)
    t_scipy, _ = best(lambda: (Rotation.from_quat(flat, scalar_first=True) * sensor_from_seg).as_quat(scalar_first=True))
    sign = np.sign(np.sum(ours * theirs, axis=-1))[..., None]
    worst = np.abs(ours - sign * theirs).max()
    print(f"{FRAMES} frames x {SENSORS} sensors (the same results to {worst:.1e})")
    print(f"  mimu_calib cal.apply : {t_rust:7.3f} s  ({FRAMES / t_rust / 1e6:.2f} M frames/s)")
    print(f"  ... threads=1        : {t_one:7.3f} s")
    print(f"  numpy Hamilton       : {t_numpy:7.3f} s  ({t_numpy / t_rust:.1f}x mimu_calib's time)")
    worst_einsum = np.abs(np.abs(by_einsum) - np.abs(theirs)).max()
    print(f"  numpy einsum 4x4     : {t_einsum:7.3f} s  ({t_einsum / t_rust:.1f}x mimu_calib's time; same to {worst_einsum:.1e})")
    print(f"  scipy Rotation       : {t_scipy:7.3f} s  ({t_scipy / t_rust:.1f}x mimu_calib's time, the Rotation of the offsets made beforehand)")


if __name__ == "__main__":
    main()
