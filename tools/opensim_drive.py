#!/usr/bin/env python3
"""Drive an OpenSim model with a motion file, as OpenSim's GUI does when it
plays a motion: every frame's coordinates set (degrees to radians where the
file says inDegrees=yes), then the model assembled (constraints such as the
Rajagopal knee's patella coupling satisfied). Prints what OpenSim says, the
motion's columns that are no coordinate of the model, and the values that
lie outside a coordinate's range (issue 21's "OpenSim loads the model with
the motion without complaint"; outside the test suite).

    python3 -m venv .venv && .venv/bin/pip install opensim
    cargo run --release --bin mimu --features cli -- angles cal.json \
        tests/data/opensense_walk -o a.mot --names opensim
    .venv/bin/python tools/opensim_drive.py tests/data/opensense_walk/Rajagopal_2015.osim a.mot
"""

import math
import sys

import opensim as osim


def main(model_path, motion_path):
    model = osim.Model(model_path)
    state = model.initSystem()
    motion = osim.TimeSeriesTable(motion_path)
    in_degrees = motion.getTableMetaDataAsString("inDegrees") == "yes"
    coordinates = model.getCoordinateSet()
    columns = list(motion.getColumnLabels())
    unknown = [c for c in columns if not coordinates.contains(c)]
    print(f"{motion.getNumRows()} rows, {len(columns)} columns; not coordinates: {unknown or 'none'}")
    outside = {}
    failures = 0
    for r in range(motion.getNumRows()):
        row = motion.getRowAtIndex(r)
        for k, name in enumerate(columns):
            if name in unknown:
                continue
            c = coordinates.get(name)
            v = row[k]
            if in_degrees and c.getMotionType() == osim.Coordinate.Rotational:
                v = math.radians(v)
            lo, hi = c.getRangeMin(), c.getRangeMax()
            if v < lo - 1e-9 or v > hi + 1e-9:
                worst = outside.get(name, (0, 0.0))
                excess = max(lo - v, v - hi)
                outside[name] = (worst[0] + 1, max(worst[1], math.degrees(excess)))
            c.setValue(state, v, False)
        try:
            model.assemble(state)
        except Exception as e:  # OpenSim raises on an assembly that fails
            failures += 1
            if failures <= 3:
                print(f"row {r}: {e}")
    for name, (n, worst) in sorted(outside.items()):
        print(f"{name}: {n} of {motion.getNumRows()} rows outside the model's range, by up to {worst:.2f} deg")
    print(f"assembly failed in {failures} rows")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
