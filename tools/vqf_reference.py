#!/usr/bin/env python3
"""The official VQF's outputs on an excerpt of BROAD, for the parity test (issue 33).

BROAD (Laidig, Caruso, Cereatti, Seel: "BROAD - A Benchmark for Robust
Inertial Orientation Estimation", Data 6 (7), 2021; CC BY 4.0;
github.com/dlaidig/broad) records one IMU's gyroscope (rad/s),
accelerometer (m/s^2) and magnetometer (uT) at 285.7 Hz with optical
truth. This script cuts a 25 s excerpt of one trial, runs the official VQF
(`pip install vqf==2.1.2`, the authors' C++ through its Python batch call,
default parameters, 6D and 9D) over it from its first sample, and writes
into tests/data/broad/:

- `<trial>_<start>s.csv`: the excerpt in the crate's CSV layout,
  `t_s,sensor,ax,ay,az,gx,gy,gz,mx,my,mz` (every value as Python's repr,
  which reads back to the same double);
- `<trial>_<start>s_vqf.csv`: per sample, VQF's `quat6D` and `quat9D`
  (w, x, y, z), `bias` (rad/s), `biasSigma` (deg/s), `restDetected` and
  `magDistDetected` (0/1);
- `<trial>_<start>s_truth.csv`: the optical truth `opt_quat` (w, x, y, z,
  ENU) and BROAD's `movement` flag, for the accuracy figures.

    python3 -m venv .venv && .venv/bin/pip install vqf==2.1.2 h5py numpy
    .venv/bin/python tools/vqf_reference.py BROAD/data_hdf5/30_disturbed_stationary_magnet_C.hdf5 25

With `--speed`, it times the official batch call on the excerpt instead
(best of 30), the figure `cargo bench --bench fusion` is compared with:

    .venv/bin/python tools/vqf_reference.py --speed
"""

import os
import sys

import h5py
import numpy as np
import vqf

EXCERPT_S = 25.0


def speed():
    here = os.path.join(os.path.dirname(__file__), "..", "tests", "data", "broad")
    rows = np.loadtxt(
        os.path.join(here, "30_disturbed_stationary_magnet_C_25s.csv"),
        delimiter=",",
        skiprows=1,
        usecols=range(2, 11),
    )
    acc, gyr, mag = (np.ascontiguousarray(rows[:, k : k + 3]) for k in (0, 3, 6))
    import time

    for name, m in (("9D", mag), ("6D", None)):
        best = float("inf")
        for _ in range(30):
            t = time.perf_counter()
            vqf.VQF(1 / 285.7142857142857).updateBatch(gyr, acc, m)
            best = min(best, time.perf_counter() - t)
        print(f"official VQF {name} batch: {len(gyr) / best / 1e6:.2f} M samples/s")


def main():
    if sys.argv[1:] == ["--speed"]:
        return speed()
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    path, start_s = sys.argv[1], float(sys.argv[2])
    trial = os.path.basename(path).removesuffix(".hdf5")
    f = h5py.File(path, "r")
    fs = float(f.attrs["sampling_rate"])
    s = int(round(start_s * fs))
    e = s + int(round(EXCERPT_S * fs))
    gyr = np.ascontiguousarray(f["imu_gyr"][s:e])
    acc = np.ascontiguousarray(f["imu_acc"][s:e])
    mag = np.ascontiguousarray(f["imu_mag"][s:e])
    truth = f["opt_quat"][s:e]
    movement = f["movement"][s:e]
    ts = 1.0 / fs
    out = vqf.VQF(ts).updateBatch(gyr, acc, mag)

    here = os.path.join(os.path.dirname(__file__), "..", "tests", "data", "broad")
    os.makedirs(here, exist_ok=True)
    stem = os.path.join(here, f"{trial}_{int(start_s)}s")
    n = len(gyr)
    with open(stem + ".csv", "w") as w:
        w.write("t_s,sensor,ax,ay,az,gx,gy,gz,mx,my,mz\n")
        for k in range(n):
            # the time as the sample's index over the rate: the excerpt's
            # own clock, from 0
            values = [k * ts] + list(acc[k]) + list(gyr[k]) + list(mag[k])
            w.write(f"{values[0]!r},imu," + ",".join(repr(float(v)) for v in values[1:]) + "\n")
    with open(stem + "_vqf.csv", "w") as w:
        w.write(
            "q6_w,q6_x,q6_y,q6_z,q9_w,q9_x,q9_y,q9_z,bias_x,bias_y,bias_z,bias_sigma_deg_s,rest,mag_dist\n"
        )
        for k in range(n):
            values = (
                list(out["quat6D"][k])
                + list(out["quat9D"][k])
                + list(out["bias"][k])
                + [out["biasSigma"][k]]
            )
            flags = [int(out["restDetected"][k]), int(out["magDistDetected"][k])]
            w.write(",".join(repr(float(v)) for v in values) + "," + ",".join(map(str, flags)) + "\n")
    with open(stem + "_truth.csv", "w") as w:
        w.write("w,x,y,z,movement\n")
        for k in range(n):
            w.write(",".join(f"{v:.7f}" for v in truth[k]) + f",{int(movement[k])}\n")
    rest, dist = out["restDetected"], out["magDistDetected"]
    print(
        f"{trial} from {start_s} s: {n} samples at {fs:.4f} Hz; rest {rest.mean():.2f} "
        f"({int(np.abs(np.diff(rest.astype(int))).sum())} changes), magnetic disturbance "
        f"{dist.mean():.2f} ({int(np.abs(np.diff(dist.astype(int))).sum())} changes); "
        f"largest |gyr| {np.abs(gyr).max():.1f} rad/s, |acc| {np.abs(acc).max():.1f} m/s^2"
    )


if __name__ == "__main__":
    main()
