"""Type stubs of mimu_calib (shapes in the docstrings: N frames, S sensors)."""

from typing import Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Window = Union[str, Tuple[float, float]]
ArrayLike = npt.ArrayLike

class Error(ValueError):
    """What mimu_calib refuses, with the crate's message."""

class BadSample(Error):
    """A quaternion or reading that is no rotation: not finite, not unit, zero."""

class BadOption(Error):
    """An option out of its range or of no known name."""

class ShapeError(Error):
    """An array of the wrong shape."""

class FileError(Error):
    """A file that cannot be read or written, or breaks its format (line named)."""

class BadCalibrationFile(Error):
    """A saved calibration that is malformed or of an unknown format version."""

class CalibrationError(Error):
    """A calibration that failed: its setup, what the person did, or a formula's refusal."""

class SetupError(CalibrationError):
    """A calibration set up wrong: sensors, roles, method, the world's up, offsets."""

class QualityError(CalibrationError):
    """What the person did does not calibrate: redo the poses named."""

    redo: Tuple[str, ...]
    """The poses to record again, in order ('N-pose', 'raise', 'T-pose')."""
    motion: bool
    """Whether the motion is to be recorded again."""

class NotStill(QualityError):
    """A sensor moved during a pose that should be still."""

class BodyError(Error):
    """A skeleton, a joint angle or the heading corrector refused its input."""

class Recording:
    """Named sensors' orientations over time, optionally their accelerometers."""

    @property
    def t(self) -> npt.NDArray[np.float64]:
        """(N,) frame times, seconds; read-only, the same array each time."""
    @property
    def names(self) -> List[str]:
        """The S sensors' names, in the arrays' order."""
    @property
    def quat(self) -> npt.NDArray[np.float64]:
        """(N, S, 4) glob_from_sensor, scalar first (w, x, y, z); read-only, the same array each time."""
    @property
    def acc(self) -> Optional[npt.NDArray[np.float64]]:
        """(N, S, 3) specific force in each sensor's frame, or None; read-only, the same array each time."""
    @property
    def gyr(self) -> Optional[npt.NDArray[np.float64]]:
        """(N, S, 3) angular rate in each sensor's frame, rad/s, or None; read-only."""
    @property
    def mag(self) -> Optional[npt.NDArray[np.float64]]:
        """(N, S, 3) magnetic field in each sensor's frame (the file's unit), or None; read-only."""
    @property
    def source(self) -> Optional[str]:
        """The file it was read from."""
    @property
    def notes(self) -> List[str]:
        """What the reading did that a person should know."""
    @property
    def phases(self) -> List[Tuple[Optional[str], float, float]]:
        """Recorded phases: (phase, start_s, end_s)."""
    @staticmethod
    def from_arrays(
        t: ArrayLike,
        names: Sequence[str],
        quat: ArrayLike,
        acc: Optional[ArrayLike] = None,
        order: str = "wxyz",
    ) -> "Recording":
        """t (N,), quat (N, S, 4) in `order` ("wxyz" or "xyzw"), acc (N, S, 3) or None."""
    def write(self, path: str) -> None:
        """Writes .csv (the crate's layout) or .sto (OpenSim)."""
    def __len__(self) -> int: ...

class Calibration:
    """Every sensor's fixed rotation to its segment, the body's heading, the report."""

    @property
    def report(self) -> str:
        """The quality report, as `mimu calibrate` prints it."""
    @property
    def is_clean(self) -> bool:
        """Whether the report has no warning."""
    @property
    def names(self) -> List[str]:
        """The sensors, in the order `apply` takes."""
    @property
    def seg_from_sensor(self) -> npt.NDArray[np.float64]:
        """(S, 4) every sensor's seg_from_sensor, scalar first."""
    @property
    def segments(self) -> Dict[str, str]:
        """Which segment each sensor is on."""
    @property
    def notes(self) -> List[str]:
        """What the calibration chose without being asked."""
    def to_json(self) -> str:
        """The crate's saved format."""
    @property
    def height_m(self) -> Optional[float]:
        """The subject's height the calibration was made for, metres."""
    @property
    def npose(self) -> Optional[Tuple[float, float]]:
        """The N-pose window it used, (start, end) seconds."""
    @staticmethod
    def from_json(text: Union[str, bytes]) -> "Calibration":
        """A calibration from its JSON (str or UTF-8 bytes), every value checked."""
    def save(self, path: str) -> None:
        """Writes the JSON to `path`."""
    def apply(
        self, quat: ArrayLike, order: str = "wxyz", *, threads: Optional[int] = None
    ) -> npt.NDArray[np.float64]:
        """glob_from_seg for glob_from_sensor `quat`: (N, S, 4) or (S, 4) in, the same
        out, canonical (w >= 0); large batches split over the cores (`threads`)."""

def read(
    path: str,
    map: Optional[str] = None,
    *,
    mappings: Optional[str] = None,
    segments: Optional[str] = None,
    orientation: Optional[str] = None,
) -> Recording:
    """Any recording the crate reads (.csv, .sto, .mvnx, Xsens or x-IMU3 folders)."""

def load(path: str) -> Calibration:
    """A calibration saved as JSON."""

def calibrate(
    rec: Recording,
    method: str = "static",
    *,
    forward: Optional[Union[str, Sequence[float]]] = None,
    world: str = "zup",
    npose: Optional[Window] = None,
    raise_: Optional[Window] = None,
    tpose: Optional[Window] = None,
    motion: Optional[Window] = None,
    segments: Optional[Union[str, Mapping[str, str]]] = None,
    map: Optional[Union[str, Mapping[str, str]]] = None,
    height: float = 1.75,
    still: Optional[Sequence[str]] = None,
    still_limit: Optional[float] = None,
) -> Calibration:
    """Calibrates `rec` as `mimu calibrate` does, with the same meanings."""

def angles(
    cal: Calibration,
    rec: Recording,
    names: str = "isb",
    *,
    shoulder: Optional[str] = None,
    pronation: Optional[str] = None,
    heading: Optional[str] = None,
) -> Dict[str, npt.NDArray[np.float64]]:
    """Joint angles (degrees), one (N,) array per column, and "t"."""
