"""Type stub of the navfuse module (python/*.cc): the names editors complete."""
import os
from typing import Any, Callable, Dict, ItemsView, KeysView, List, Optional, Sequence, Tuple, Union

import numpy as np

PathLike = Union[str, os.PathLike]
DriveArg = Union["Drive", PathLike, Sequence[PathLike]]
Progress = Callable[[str, int, float], Any]

class Columns:
    """A table of numpy arrays by column name: c.name, c['name'], c.keys(), len(c) rows."""
    def __getattr__(self, name: str) -> np.ndarray: ...
    def __getitem__(self, name: str) -> np.ndarray: ...
    def __contains__(self, name: str) -> bool: ...
    def __len__(self) -> int: ...
    def keys(self) -> KeysView[str]: ...
    def items(self) -> ItemsView[str, np.ndarray]: ...
    def as_dict(self) -> Dict[str, np.ndarray]: ...

class Drive:
    """One recording in memory (navfuse.read). Picklable."""
    @property
    def imu(self) -> Columns:
        """t, gyro (N x 3 rad/s), accel (N x 3 m/s^2), mag (N x 3 gauss), ypr_deg (N x 3)."""
    @property
    def gps(self) -> Columns:
        """t, utc_s, time_of_day_s, lat_deg, lon_deg, alt_m, fix_quality, satellites, hdop,
        speed_m_s, course_deg."""
    @property
    def rejects(self) -> List[Dict[str, Any]]:
        """Rejected lines: source, line, reason, text."""
    @property
    def notes(self) -> List[str]: ...
    @property
    def sources(self) -> List[str]: ...
    def info(self, gap_s: float = 0.5) -> Dict[str, Any]:
        """What `navfuse info --json` prints."""

class Result:
    """What a job computed: summary, calibration, sigma, metrics, flags, trajectory, write()."""
    @property
    def command(self) -> str: ...
    @property
    def summary(self) -> Dict[str, Any]: ...
    @property
    def calibration(self) -> Dict[str, Any]: ...
    @property
    def sigma(self) -> Dict[str, Any]: ...
    @property
    def metrics(self) -> Dict[str, Any]: ...
    @property
    def flags(self) -> List[Dict[str, Any]]: ...
    @property
    def notes(self) -> List[str]: ...
    @property
    def options(self) -> Dict[str, Any]: ...
    @property
    def trajectory(self) -> Optional[Columns]: ...
    @property
    def trajectories(self) -> Dict[str, Columns]: ...
    def write(self, outdir: PathLike) -> List[str]:
        """Writes the command's files into outdir; returns their paths relative to it."""

CalibrationArg = Union[None, PathLike, Result, Dict[str, Any]]

def read(*paths: PathLike, columns: Union[None, str, Dict[str, str]] = None,
         text_imu_rate_hz: float = 40.0, date: str = "",
         msg_path: Union[None, PathLike, Sequence[PathLike]] = None) -> Drive:
    """Reads recordings of any format the command reads into one Drive."""

def calibrate(drive: DriveArg, **options: Any) -> Result:
    """Magnetometer calibration from a circles run (navfuse calibrate)."""

def filter(drive: DriveArg, calibration: CalibrationArg = None,
           progress: Optional[Progress] = None, **options: Any) -> Result:
    """The complementary-filter baseline (navfuse filter)."""

def smooth(drive: DriveArg, calibration: CalibrationArg = None,
           outage: Union[None, bool, str] = "60:180", progress: Optional[Progress] = None,
           **options: Any) -> Result:
    """The factor-graph smoother (navfuse smooth)."""

def compare(drive: DriveArg, calibration: CalibrationArg = None,
            outage: Union[None, bool, str] = "60:180", progress: Optional[Progress] = None,
            **options: Any) -> Result:
    """The smoother beside every other estimator (navfuse compare)."""

def simulate(seed: int = 1, duration_s: float = 600.0, noise_free: bool = False,
             planar: bool = False, **options: Any) -> Tuple[Drive, Dict[str, Any]]:
    """A simulated drive and its truth (TRUTH.json as a dict, 'trajectory' as Columns)."""
