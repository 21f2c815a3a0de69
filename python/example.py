"""Read the OpenSense walk in tests/data, calibrate it, print the report,
and compute its knee angles: mimu_calib's first steps.

    python -m venv .venv && .venv/bin/pip install ./python
    .venv/bin/python python/example.py
"""

import os

import numpy as np

import mimu_calib

here = os.path.dirname(os.path.abspath(__file__))
walk = os.path.join(here, "..", "tests", "data", "opensense_walk")

rec = mimu_calib.read(walk)
print(rec)
# OpenSim's IMU Placer's method: the pelvis sensor's +z points forward,
# the N-pose is found by itself
cal = mimu_calib.calibrate(rec, "static", forward="+z", npose="auto")
for note in cal.notes:
    print("note:", note)
print(cal.report)

a = mimu_calib.angles(cal, rec)
walking = a["t"] - a["t"][0] >= 3.0
for side in ("r", "l"):
    knee = a[f"{side}_knee_flexion_deg"][walking]
    print(f"{side} knee flexion while walking: {knee.min():.1f} to {knee.max():.1f} deg, mean {np.mean(knee):.1f}")
