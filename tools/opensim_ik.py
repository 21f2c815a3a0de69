#!/usr/bin/env python3
"""OpenSim's own IMU inverse kinematics on OpenSense's walking trial, against
this crate's knee and hip flexion (issue 20's real-data check, outside the
test suite).

    python3 -m venv .venv && .venv/bin/pip install opensim numpy
    cargo run --release --bin mimu --features cli -- \
        calibrate tests/data/opensense_walk --method functional -o f.json
    cargo run --release --bin mimu --features cli -- angles f.json tests/data/opensense_walk -o f.csv
    cargo run --release --bin mimu --features cli -- convert tests/data/opensense_walk walk.sto
    .venv/bin/python tools/opensim_ik.py walk.sto Rajagopal_2015.osim f.csv [more.csv ...]

It reads the trial's orientations as `mimu convert` writes them for OpenSim
(OpenSim's own XsensDataReader refuses the trial: its eight files differ
in length), places the IMUs on the Rajagopal 2015 model with
IMUPlacer (base IMU pelvis_imu, heading axis z, sensor-to-OpenSim rotation
-90 deg about x, as OpenSense's example does), runs IMUInverseKinematicsTool
over the whole trial, and prints, for each angle table given, the RMS
difference and correlation of its knee and hip flexion with OpenSim's
knee_angle and hip_flexion over walking (from 3 s).
"""

import os
import sys

import numpy as np
import opensim as osim


def opensim_ik(sto, model, work):
    quats = osim.TimeSeriesTableQuaternion(sto)
    rotations = osim.Vec3(-np.pi / 2, 0, 0)
    placer = osim.IMUPlacer()
    placer.set_model_file(model)
    placer.set_orientation_file_for_calibration(sto)
    placer.set_sensor_to_opensim_rotations(rotations)
    placer.set_base_imu_label("pelvis_imu")
    placer.set_base_heading_axis("z")
    placer.run(False)
    calibrated = os.path.join(work, "calibrated.osim")
    placer.getCalibratedModel().printToXML(calibrated)
    ik = osim.IMUInverseKinematicsTool()
    ik.set_model_file(calibrated)
    ik.set_orientations_file(sto)
    ik.set_sensor_to_opensim_rotations(rotations)
    ik.set_results_directory(work)
    times = quats.getIndependentColumn()
    ik.set_time_range(0, times[0])
    ik.set_time_range(1, times[-1])
    ik.run(False)
    mot = [f for f in os.listdir(work) if f.startswith("ik_") and f.endswith(".mot")][0]
    return osim.TimeSeriesTable(os.path.join(work, mot))


def column(table, name):
    return np.array(table.getDependentColumn(name).to_numpy())


def main(sto, model, *ours):
    work = os.path.abspath("opensim_ik_out")
    os.makedirs(work, exist_ok=True)
    ik = opensim_ik(os.path.abspath(sto), os.path.abspath(model), work)
    t_ik = np.array(ik.getIndependentColumn())
    for path in ours:
        d = np.genfromtxt(path, delimiter=",", names=True)
        t = d[d.dtype.names[0]]
        for side in "rl":
            for ours_name, theirs in (
                (f"{side}_knee_flexion_deg", f"knee_angle_{side}"),
                (f"{side}_hip_flexion_deg", f"hip_flexion_{side}"),
            ):
                a = np.interp(t_ik, t - t[0], d[ours_name])
                b = column(ik, theirs)
                walking = t_ik >= 3.0
                rms = np.sqrt(np.mean((a[walking] - b[walking]) ** 2))
                r = np.corrcoef(a[walking], b[walking])[0, 1]
                print(f"{path}: {ours_name} against OpenSim's {theirs}: RMS {rms:.2f} deg, r {r:.3f}")


if __name__ == "__main__":
    main(*sys.argv[1:])
