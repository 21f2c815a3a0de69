"""The Python package speaks Python (issue 30): errors named by the arrays
the caller gave, arrays that are the same read-only object at every access,
warnings where the program notes, distinct names for distinct maps, bytes
where files give bytes, the calibration's choices as attributes, and apply
split over the cores with the same numbers."""

import json
import os
import warnings

import numpy as np
import pytest

import mimu_calib

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
WALK = os.path.join(ROOT, "tests", "data", "opensense_walk")


@pytest.fixture(scope="module")
def walk():
    return mimu_calib.read(WALK)


@pytest.fixture(scope="module")
def cal(walk):
    return mimu_calib.calibrate(walk, "static", forward="+z", npose="auto", height=1.62)


def test_from_arrays_names_the_array_and_index_not_a_csv_line(walk):
    t, names, q = walk.t.copy(), list(walk.names), walk.quat.copy()
    t[5] = t[4]
    with pytest.raises(mimu_calib.BadSample, match=r"t\[5\] = .* is not after t\[4\]") as e:
        mimu_calib.Recording.from_arrays(t, names, q)
    assert "line" not in str(e.value)
    t = walk.t.copy()
    t[7] = np.nan
    with pytest.raises(mimu_calib.BadSample, match=r"t\[7\] = NaN is not finite"):
        mimu_calib.Recording.from_arrays(t, names, q)
    twice = names[:3] + [names[1]] + names[4:]
    with pytest.raises(mimu_calib.BadOption, match=r"names\[3\] \(.*\) repeats names\[1\]") as e:
        mimu_calib.Recording.from_arrays(walk.t, twice, q)
    assert "line" not in str(e.value)
    with pytest.raises(mimu_calib.BadOption, match=r"names\[2\] is empty"):
        mimu_calib.Recording.from_arrays(walk.t, names[:2] + [""] + names[3:], q)
    acc = walk.acc.copy()
    acc[9, 4, 1] = np.inf
    with pytest.raises(mimu_calib.BadSample, match=r"acc\[9, 4\]") as e:
        mimu_calib.Recording.from_arrays(walk.t, names, q, acc)
    assert "line" not in str(e.value)
    q[11, 2] = [0.0, 0.0, 0.0, 0.0]
    with pytest.raises(mimu_calib.BadSample, match=r"quat\[11, 2\]"):
        mimu_calib.Recording.from_arrays(walk.t, names, q)


def test_t_quat_and_acc_are_one_read_only_array_each(walk):
    for name in ("t", "quat", "acc"):
        first, again = getattr(walk, name), getattr(walk, name)
        assert first is again, name
        assert not first.flags.writeable, name
        with pytest.raises(ValueError):
            first[0] = 0.0
        copy = first.copy()  # a copy is the caller's to change
        copy[0] = 0.0
    no_acc = mimu_calib.Recording.from_arrays(walk.t, walk.names, walk.quat)
    assert no_acc.acc is None and no_acc.acc is None


def test_opensim_names_warn_when_they_clamp_as_the_program_notes(walk, cal):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        a = mimu_calib.angles(cal, walk, names="opensim")
    said = [str(w.message) for w in caught if issubclass(w.category, UserWarning)]
    clamped = [c for c in ("knee_angle_r", "knee_angle_l") if a[c].min() == 0.0]
    assert clamped, "the walk straightens a knee past the model's 0"
    for c in clamped:
        assert any(m.startswith(f"{c}: ") and "clamped" in m for m in said), said
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mimu_calib.angles(cal, walk)  # ISB names clamp nothing
    assert not [w for w in caught if "clamped" in str(w.message)]


def test_reads_mappings_and_calibrates_segments_under_their_own_names(walk, tmp_path):
    segments = {n: s for n, s in zip(walk.names, ["pelvis", "thorax"] + [None] * 10) if s}
    segments.update({"femur_r_imu": "r_thigh", "tibia_r_imu": "r_shank"})
    csv = tmp_path / "segments.csv"
    csv.write_text("".join(f"{k},{v}\n" for k, v in segments.items()))
    new = mimu_calib.calibrate(walk, "static", forward="+z", npose="auto", segments=str(csv))
    old = mimu_calib.calibrate(walk, "static", forward="+z", npose="auto", map=str(csv))
    assert new.segments == old.segments == dict(sorted(segments.items()))
    assert new.to_json() == old.to_json()
    with pytest.raises(mimu_calib.BadOption, match="once"):
        mimu_calib.calibrate(walk, "static", forward="+z", segments=str(csv), map=str(csv))
    # read: the segments for calibrate, under the new name and the old
    for rec in (mimu_calib.read(WALK, segments=str(csv)), mimu_calib.read(WALK, str(csv))):
        c = mimu_calib.calibrate(rec, "static", forward="+z", npose="auto")
        assert c.segments == new.segments
    with pytest.raises(mimu_calib.BadOption, match="once"):
        mimu_calib.read(WALK, str(csv), segments=str(csv))


def test_from_json_takes_bytes_as_a_binary_file_gives_them(cal, tmp_path):
    path = tmp_path / "cal.json"
    cal.save(str(path))
    with open(path, "rb") as f:
        from_bytes = mimu_calib.Calibration.from_json(f.read())
    assert from_bytes.to_json() == cal.to_json()
    assert mimu_calib.Calibration.from_json(cal.to_json()).to_json() == cal.to_json()
    with pytest.raises(mimu_calib.BadCalibrationFile, match="UTF-8"):
        mimu_calib.Calibration.from_json(b"\xff\xfe{}")
    with pytest.raises(TypeError, match="str or bytes"):
        mimu_calib.Calibration.from_json(12)


def test_the_height_and_the_npose_window_are_attributes(walk, cal):
    assert cal.height_m == pytest.approx(1.62)
    start, end = cal.npose
    assert 0.0 <= start < end <= walk.t[-1]
    saved = json.loads(cal.to_json())["metadata"]
    assert (saved["npose_start_s"], saved["npose_end_s"]) == (start, end)
    given = mimu_calib.calibrate(walk, "static", forward="+z", npose=(0.2, 0.9))
    assert given.npose == (0.2, 0.9) and given.height_m == pytest.approx(1.75)
    loaded = mimu_calib.Calibration.from_json(cal.to_json())
    assert (loaded.height_m, loaded.npose) == (cal.height_m, cal.npose)


def test_apply_says_canonical_and_gives_it_on_any_number_of_threads(walk, cal):
    assert "canonical" in mimu_calib.Calibration.apply.__doc__
    assert "w >= 0" in mimu_calib.Calibration.apply.__doc__
    q = walk.quat[:, [walk.names.index(n) for n in cal.names]]
    q = np.concatenate([q, -q])  # the sign of an input changes nothing
    one = cal.apply(q, threads=1)
    assert (one[..., 0] >= 0).all()
    for threads in (2, 3, 7, len(q) + 5):
        assert np.array_equal(cal.apply(q, threads=threads), one), threads
    assert np.array_equal(cal.apply(q), one)
    bad = q.copy()
    bad[3000, 1] = [np.nan, 0, 0, 0]
    bad[4000, 2] = [np.nan, 0, 0, 0]
    for threads in (1, 4):  # the first bad frame, whichever thread has it
        with pytest.raises(mimu_calib.BadSample, match="frame 3000, sensor 1"):
            cal.apply(bad, threads=threads)
    with pytest.raises(mimu_calib.BadOption, match="threads"):
        cal.apply(q, threads=0)
