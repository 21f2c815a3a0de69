"""mimu_calib: sensor-to-segment calibration of wearable IMU motion capture,
and joint angles, from Python. numpy in and out; the Rust crate mimu-calib
inside (every number comes from the functions the `mimu` program calls).

Conventions (the crate's): quaternions are Hamilton, ``glob_from_sensor``
(a sensor's orientation in its world), scalar first ``(w, x, y, z)`` unless
``order="xyzw"`` (scipy's ``Rotation.from_quat`` default); time in seconds;
angles in degrees.

    >>> import mimu_calib
    >>> rec = mimu_calib.read("tests/data/opensense_walk")           # doctest: +SKIP
    >>> cal = mimu_calib.calibrate(rec, "static", forward="+z", npose="0:1")  # doctest: +SKIP
    >>> print(cal.report)                                            # doctest: +SKIP
    >>> a = mimu_calib.angles(cal, rec)                              # doctest: +SKIP
    >>> a["r_knee_flexion_deg"]                                      # doctest: +SKIP

Errors are ``mimu_calib.Error`` (a ``ValueError``) carrying the crate's
message, or one of its subclasses: ``BadSample``, ``BadOption``,
``ShapeError``, ``FileError``, ``BadCalibrationFile``, ``BodyError``, and
``CalibrationError`` with the calibration's kinds below it: ``SetupError``
(sensors, roles, method, world's up) and ``QualityError`` ("redo this
pose": its ``redo`` attribute names the poses, ``motion`` says whether the
motion too), of which ``NotStill`` is one. Arrays of a dtype that is not
real numbers are a ``TypeError``.
"""

from ._mimu_calib import (
    BadCalibrationFile,
    BadOption,
    BadSample,
    BodyError,
    Calibration,
    CalibrationError,
    Error,
    FileError,
    NotStill,
    QualityError,
    Recording,
    SetupError,
    ShapeError,
    __version__,
    angles,
    calibrate,
    load,
    read,
)

__all__ = [
    "BadCalibrationFile",
    "BadOption",
    "BadSample",
    "BodyError",
    "Calibration",
    "CalibrationError",
    "Error",
    "FileError",
    "NotStill",
    "QualityError",
    "Recording",
    "SetupError",
    "ShapeError",
    "__version__",
    "angles",
    "calibrate",
    "load",
    "read",
]
