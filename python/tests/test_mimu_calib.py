"""mimu_calib from Python (issue 22): parity with the `mimu` program on the
test recordings (identical numbers), `apply` against scipy's Rotation in
both quaternion orders, every error kind raised as its class, wrong shapes
and dtypes refused with clear messages, and no Rust panic escaping."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import mimu_calib

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(ROOT, "tests", "data")
WALK = os.path.join(DATA, "opensense_walk")
XIO = os.path.join(DATA, "ximu3", "logged_lower_body")


@pytest.fixture(scope="session")
def mimu_bin():
    """The `mimu` program: $MIMU_BIN, else built here."""
    path = os.environ.get("MIMU_BIN")
    if path:
        assert os.path.isfile(path), f"MIMU_BIN={path} is not a file"
        return path
    subprocess.run(
        ["cargo", "build", "--release", "--features", "cli", "--bin", "mimu"],
        cwd=ROOT,
        check=True,
    )
    return os.path.join(ROOT, "target", "release", "mimu")


@pytest.fixture(scope="session")
def walk():
    return mimu_calib.read(WALK)


@pytest.fixture(scope="session")
def walk_cal(walk):
    return mimu_calib.calibrate(walk, "static", forward="+z", npose="auto")


def run(mimu_bin, *args):
    out = subprocess.run([mimu_bin, *args], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    return out


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [line.strip().split(",") for line in f if line.strip()]
    return header, rows


# ---- the recording --------------------------------------------------------


def test_a_recording_has_its_arrays_in_the_documented_shapes(walk):
    n, s = len(walk), len(walk.names)
    assert (n, s) == (2432, 8)
    assert walk.t.shape == (n,) and walk.t.dtype == np.float64
    assert walk.quat.shape == (n, s, 4) and walk.quat.dtype == np.float64
    assert walk.acc is not None and walk.acc.shape == (n, s, 3)
    assert np.all(np.diff(walk.t) > 0)
    assert np.allclose(np.linalg.norm(walk.quat, axis=2), 1.0, atol=1e-6)
    assert "pelvis_imu" in walk.names and walk.source == WALK


def test_from_arrays_round_trips_and_takes_scipys_order(walk):
    again = mimu_calib.Recording.from_arrays(walk.t, walk.names, walk.quat, walk.acc)
    assert np.array_equal(again.quat, walk.quat)
    assert np.array_equal(again.acc, walk.acc)
    xyzw = walk.quat[..., [1, 2, 3, 0]]
    scipy_order = mimu_calib.Recording.from_arrays(walk.t, walk.names, xyzw, order="xyzw")
    assert np.array_equal(scipy_order.quat, walk.quat)
    assert scipy_order.acc is None


def test_a_recording_written_reads_back_the_same(walk, tmp_path):
    for ext in ("csv", "sto"):
        path = str(tmp_path / f"walk.{ext}")
        walk.write(path)
        back = mimu_calib.read(path)
        assert back.names == walk.names
        assert np.allclose(back.t, walk.t, atol=1e-9)
        # the sign of each quaternion is kept; 9 significant digits in .sto
        assert np.abs(back.quat - walk.quat).max() < 1e-6


# ---- parity with the program ---------------------------------------------


def test_calibrate_is_the_programs_calibration_number_for_number(walk_cal, mimu_bin, tmp_path):
    out = str(tmp_path / "cal.json")
    run(mimu_bin, "calibrate", WALK, "--forward", "+z", "--npose", "auto", "-o", out)
    ours = json.loads(walk_cal.to_json())
    theirs = json.load(open(out))
    # the same offsets, report and metadata (the source path aside)
    ours["metadata"].pop("source", None)
    theirs["metadata"].pop("source", None)
    assert ours == theirs
    assert walk_cal.names == [s["name"] for s in theirs["sensors"]]
    loaded = mimu_calib.load(out)
    assert np.array_equal(loaded.seg_from_sensor, walk_cal.seg_from_sensor)
    assert loaded.report == walk_cal.report


@pytest.mark.parametrize(
    "flags,kwargs",
    [
        ([], {}),
        (["--names", "opensim"], {"names": "opensim"}),
        (["--shoulder", "xzy", "--pronation", "anatomical"], {"shoulder": "xzy", "pronation": "anatomical"}),
        (["--heading", "joints"], {"heading": "joints"}),
    ],
)
def test_angles_are_the_programs_angles_number_for_number(walk, walk_cal, mimu_bin, tmp_path, flags, kwargs):
    cal = str(tmp_path / "cal.json")
    walk_cal.save(cal)
    csv = str(tmp_path / "a.csv")
    run(mimu_bin, "angles", cal, WALK, *flags, "-o", csv)
    header, rows = read_csv(csv)
    ours = mimu_calib.angles(walk_cal, walk, **kwargs)
    assert list(ours) == ["t"] + header[1:]
    assert np.array_equal(ours["t"], np.array([float(r[0]) for r in rows]))
    for k, name in enumerate(header[1:], start=1):
        theirs = np.array([np.float32(r[k]) for r in rows])
        assert np.array_equal(ours[name].astype(np.float32), theirs), name


def test_the_ximu3_log_calibrates_as_the_program_does(mimu_bin, tmp_path):
    rec = mimu_calib.read(XIO)
    cal = mimu_calib.calibrate(rec, "static", forward="-z", world="nwu", npose="auto")
    out = str(tmp_path / "x.json")
    run(mimu_bin, "calibrate", XIO, "--world", "nwu", "--forward", "-z", "--npose", "auto", "-o", out)
    ours, theirs = json.loads(cal.to_json()), json.load(open(out))
    ours["metadata"].pop("source", None)
    theirs["metadata"].pop("source", None)
    assert ours == theirs


def test_raw_samples_read_through_vqf_as_the_program_converts_them(mimu_bin, tmp_path):
    broad = os.path.join(DATA, "broad", "30_disturbed_stationary_magnet_C_25s.csv")
    rec = mimu_calib.read(broad)  # raw only: vqf9d by default, said
    assert any(n.startswith("orientation: vqf9d (the default") for n in rec.notes)
    assert rec.gyr.shape == rec.acc.shape == rec.mag.shape == (len(rec), 1, 3)
    six = mimu_calib.read(broad, orientation="vqf6d")
    assert not np.allclose(six.quat, rec.quat)
    out = tmp_path / "fused.csv"
    subprocess.run([mimu_bin, "convert", broad, str(out), "--orientation", "vqf9d"], check=True)
    back = mimu_calib.read(str(out))  # now recorded: the program's numbers exactly
    np.testing.assert_array_equal(back.quat, rec.quat)
    np.testing.assert_array_equal(back.gyr, rec.gyr)
    with pytest.raises(mimu_calib.BadOption):
        mimu_calib.read(broad, orientation="madgwick")
    with pytest.raises(mimu_calib.FileError):
        mimu_calib.read(broad, orientation="recorded")


# ---- apply against scipy --------------------------------------------------


@pytest.mark.parametrize("order", ["wxyz", "xyzw"])
def test_apply_is_glob_from_sensor_times_sensor_from_seg_as_scipy_computes_it(walk, walk_cal, order):
    # the calibration's sensor order
    idx = [walk.names.index(n) for n in walk_cal.names]
    q = walk.quat[:, idx, :]
    seg_from_sensor = walk_cal.seg_from_sensor
    if order == "xyzw":
        q_in = q[..., [1, 2, 3, 0]]
    else:
        q_in = q
    out = walk_cal.apply(q_in, order=order)
    assert out.shape == q_in.shape
    glob_from_sensor = Rotation.from_quat(q.reshape(-1, 4), scalar_first=True)
    sensor_from_seg = Rotation.from_quat(np.tile(seg_from_sensor, (len(walk), 1)), scalar_first=True).inv()
    expected = (glob_from_sensor * sensor_from_seg).as_quat(scalar_first=(order == "wxyz")).reshape(q.shape)
    got = out.reshape(-1, 4)
    exp = expected.reshape(-1, 4)
    # a rotation is q or -q
    sign = np.sign(np.sum(got * exp, axis=1))[:, None]
    assert np.abs(got - sign * exp).max() < 1e-6
    # one frame: (S, 4) in, (S, 4) out, the same as the frame of many
    one = walk_cal.apply(q_in[100], order=order)
    assert one.shape == q_in[100].shape
    assert np.array_equal(one, out[100])


# ---- errors ---------------------------------------------------------------


def test_every_error_kind_is_raised_as_its_class(walk, walk_cal, tmp_path):
    for cls in (
        mimu_calib.NotStill,
        mimu_calib.BadSample,
        mimu_calib.BadOption,
        mimu_calib.ShapeError,
        mimu_calib.FileError,
        mimu_calib.BadCalibrationFile,
        mimu_calib.CalibrationError,
        mimu_calib.SetupError,
        mimu_calib.QualityError,
        mimu_calib.BodyError,
    ):
        assert issubclass(cls, mimu_calib.Error) and issubclass(cls, ValueError)
    # the calibration's kinds, under CalibrationError
    assert issubclass(mimu_calib.NotStill, mimu_calib.QualityError)
    for cls in (mimu_calib.SetupError, mimu_calib.QualityError):
        assert issubclass(cls, mimu_calib.CalibrationError)
    # NotStill: the walk's N-pose taken from its walking; the N-pose to redo
    with pytest.raises(mimu_calib.NotStill, match="moved during the N-pose") as e:
        mimu_calib.calibrate(walk, "static", forward="+z", npose="5:7")
    assert e.value.redo == ("N-pose",) and e.value.motion is False
    # BadSample: a quaternion that is no rotation
    q = walk.quat.copy()
    q[10, 3] = [np.nan, 0, 0, 0]
    with pytest.raises(mimu_calib.BadSample):
        mimu_calib.Recording.from_arrays(walk.t, walk.names, q)
    bad = walk.quat[:, [walk.names.index(n) for n in walk_cal.names]].copy()
    bad[7, 2] = [2.0, 0, 0, 0]
    with pytest.raises(mimu_calib.BadSample, match="frame 7"):
        walk_cal.apply(bad)
    # BadOption: a method, a world, a window, an order of no known name
    with pytest.raises(mimu_calib.BadOption):
        mimu_calib.calibrate(walk, "dance")
    with pytest.raises(mimu_calib.BadOption, match="needs forward"):
        mimu_calib.calibrate(walk, "static")
    with pytest.raises(mimu_calib.BadOption, match="zup or yup"):
        mimu_calib.calibrate(walk, "static", forward="+z", world="mars")
    with pytest.raises(mimu_calib.BadOption):
        mimu_calib.calibrate(walk, "static", forward="+z", npose="soon")
    with pytest.raises(mimu_calib.BadOption):
        walk_cal.apply(bad, order="zyxw")
    # ShapeError
    with pytest.raises(mimu_calib.ShapeError, match=r"\(N, 8, 4\)"):
        walk_cal.apply(np.zeros((5, 7, 4)))
    # FileError: a path that is not there, a file that breaks its format
    with pytest.raises(mimu_calib.FileError, match="no-such"):
        mimu_calib.read(str(tmp_path / "no-such.csv"))
    broken = tmp_path / "broken.csv"
    broken.write_text("t_s,sensor,w,x,y,z\n0,a,1,0,0,0\n0.01,a,1,0,zero,0\n")
    with pytest.raises(mimu_calib.FileError, match="line 3"):
        mimu_calib.read(str(broken))
    # BadCalibrationFile
    with pytest.raises(mimu_calib.BadCalibrationFile):
        mimu_calib.Calibration.from_json('{"format_version": 99}')
    (tmp_path / "cal.json").write_text("not json")
    with pytest.raises(mimu_calib.BadCalibrationFile, match="cal.json"):
        mimu_calib.load(str(tmp_path / "cal.json"))
    # SetupError (a CalibrationError): the world's up is not this recording's
    with pytest.raises(mimu_calib.SetupError, match="not this world's up"):
        mimu_calib.calibrate(walk, "static", forward="+z", npose="auto", world="yup")
    # BodyError: heading through the joints without accelerometers
    no_acc = mimu_calib.Recording.from_arrays(walk.t, walk.names, walk.quat)
    with pytest.raises(mimu_calib.BodyError, match="accelerometer"):
        mimu_calib.angles(walk_cal, no_acc, heading="joints")


def test_wrong_shapes_and_dtypes_are_refused_saying_what_is_needed(walk):
    n, s = len(walk), len(walk.names)
    with pytest.raises(mimu_calib.ShapeError, match=r"\(N, S, 4\) = \(2432, 8, 4\)"):
        mimu_calib.Recording.from_arrays(walk.t, walk.names, walk.quat[:, :, :3])
    with pytest.raises(mimu_calib.ShapeError, match=r"\(N,\) seconds"):
        mimu_calib.Recording.from_arrays(walk.t[:, None], walk.names, walk.quat)
    with pytest.raises(mimu_calib.ShapeError, match=r"\(N, S, 3\)"):
        mimu_calib.Recording.from_arrays(walk.t, walk.names, walk.quat, acc=np.zeros((n, s, 4)))
    for dtype in (bool, complex, str, object):
        with pytest.raises(TypeError, match="array of real numbers"):
            mimu_calib.Recording.from_arrays(walk.t, walk.names, walk.quat.astype(dtype))
    # integers and float32 are numbers: taken
    ints = np.zeros((2, 1, 4), dtype=np.int32)
    ints[..., 0] = 1
    r = mimu_calib.Recording.from_arrays(np.array([0.0, 0.1], dtype=np.float32), ["a"], ints)
    assert r.quat[0, 0, 0] == 1.0
    # times that do not increase, names twice
    with pytest.raises(mimu_calib.Error):
        mimu_calib.Recording.from_arrays(walk.t[::-1], walk.names, walk.quat)
    with pytest.raises(mimu_calib.Error):
        mimu_calib.Recording.from_arrays(walk.t, ["x"] * s, walk.quat)


def test_no_rust_panic_escapes_whatever_comes_in(walk, walk_cal):
    """Hostile arrays and options: every failure is mimu_calib.Error or
    TypeError, never pyo3's PanicException (a BaseException)."""
    rng = np.random.default_rng(22)
    specials = [np.nan, np.inf, -np.inf, 0.0, 1e300, -1e-300, 1.0]
    s = len(walk_cal.names)
    cases = 0
    for _ in range(300):
        shape = tuple(int(x) for x in rng.integers(0, 4, size=rng.integers(0, 4)))
        if rng.random() < 0.5:
            shape = (int(rng.integers(0, 5)), s, 4)
        a = rng.normal(size=shape)
        if a.size and rng.random() < 0.5:
            a.flat[rng.integers(0, a.size)] = specials[rng.integers(0, len(specials))]
        for call in (
            lambda: walk_cal.apply(a),
            lambda: walk_cal.apply(a, order="xyzw"),
            lambda: mimu_calib.Recording.from_arrays(np.arange(len(a)) * 0.01 if a.ndim else [], walk_cal.names, a),
        ):
            cases += 1
            try:
                call()
            except (mimu_calib.Error, TypeError):
                pass
            except BaseException as e:  # noqa: BLE001 - the point of the test
                pytest.fail(f"{type(e).__module__}.{type(e).__name__} escaped: {e!r} for shape {shape}")
    for kwargs in (
        {"method": "robust"},
        {"method": "paper"},
        {"method": "functional", "npose": (0.0, 0.001)},
        {"method": "static", "forward": [0, 0, 0]},
        {"method": "static", "forward": [np.nan, 1, 0]},
        {"method": "static", "forward": "+z", "npose": (5.0, 1.0)},
        {"method": "static", "forward": "+z", "npose": (1e300, 1e301)},
        {"method": "static", "forward": "+z", "still": ["nobody"]},
        {"method": "static", "forward": "+z", "still_limit": -1.0},
        {"method": "static", "forward": "+z", "height": float("nan")},
        {"method": "static", "forward": "+z", "map": {"pelvis_imu": "elbow"}},
        {"method": "static", "forward": "+z", "motion": "0:1"},
    ):
        cases += 1
        try:
            mimu_calib.calibrate(walk, **kwargs)
        except (mimu_calib.Error, TypeError):
            pass
        except BaseException as e:  # noqa: BLE001
            pytest.fail(f"{type(e).__name__} escaped for {kwargs}: {e!r}")
    empty = mimu_calib.Recording.from_arrays([], ["a"], np.zeros((0, 1, 4)))
    for call in (
        lambda: mimu_calib.calibrate(empty, "static", forward="+z"),
        lambda: mimu_calib.angles(walk_cal, empty),
        lambda: walk_cal.apply(np.zeros((0, s, 4))),
    ):
        cases += 1
        try:
            call()
        except (mimu_calib.Error, TypeError):
            pass
        except BaseException as e:  # noqa: BLE001
            pytest.fail(f"{type(e).__name__} escaped: {e!r}")
    assert cases > 900


def test_help_reads_like_the_rust_docs():
    doc = mimu_calib.calibrate.__doc__
    assert "as `mimu calibrate` does" in doc and "forward" in doc and "npose" in doc
    assert "glob_from_seg" in mimu_calib.Calibration.apply.__doc__
    assert "(N, S, 4)" in mimu_calib.Recording.from_arrays.__doc__
    assert mimu_calib.__version__
    # the stubs and the marker ship with the package
    here = os.path.dirname(mimu_calib.__file__)
    assert os.path.isfile(os.path.join(here, "__init__.pyi"))
    assert os.path.isfile(os.path.join(here, "py.typed"))


def test_the_readmes_example_runs():
    out = subprocess.run(
        [sys.executable, os.path.join(ROOT, "python", "example.py")],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    assert "calibration report" in out.stdout and "knee flexion while walking" in out.stdout
