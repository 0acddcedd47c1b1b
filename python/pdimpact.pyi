"""pdimpact: bond-based peridynamic simulation of a rigid ball impacting a clamped circular plate.

Type stubs of the compiled module (src/*.rs); the docstrings at run time come from the Rust code.
"""

from collections.abc import Iterator, Mapping, Sequence
from os import PathLike
from typing import Any, Optional, Union

import numpy as np
import numpy.typing as npt

__version__: str

#: A value of `set={...}`: a bool, a number, a string, or a list of them.
Value = Union[bool, int, float, str, Sequence[Union[bool, int, float, str]]]
#: Overrides: {"section.key": value} or ["section.key=value", ...] (as `--set`).
Overrides = Union[Mapping[str, Value], Sequence[str], None]
#: A frame: grid name -> 2-D float32 array (height, width), row 0 at the bottom, NaN = no node.
Frame = dict[str, npt.NDArray[np.float32]]
#: A table: column -> float64 array, bool array (true/false columns) or list of str.
Table = dict[str, Any]

class FramesError(ValueError):
    """A frames file this pdimpact does not read: not a frames file, another version, truncated,
    padded, or a damaged frame. The message names the file (and the frame)."""

def presets() -> list[str]:
    """The names of the embedded presets (`pdimpact presets`)."""

def resolve(preset: str, set: Overrides = None) -> dict[str, Any]:
    """The whole resolved case as a dict: every value a run uses, defaults included
    (`pdimpact presets show --resolved`). ValueError naming the field for a bad key or value."""

def run(
    preset: str,
    set: Overrides = None,
    threads: Optional[int] = None,
    out: Union[str, PathLike[str], None] = None,
) -> Run:
    """Run the case to its end as `pdimpact run --out OUT` does and read the folder back. Without
    `out`, a temporary folder removed when the Run is no longer used. The GIL is released; Ctrl-C
    stops the run, writes the folder marked interrupted and raises KeyboardInterrupt."""

def open(path: Union[str, PathLike[str]]) -> Union[Run, Sweep, Limit, Scorecard, Compare]:
    """Open a folder a pdimpact command wrote. FileNotFoundError if missing, ValueError if
    pdimpact did not write it."""

class Frames:
    """The damage maps of every sample step of a run (RUN_DIR/frames.bin), read on demand."""

    def __init__(self, path: Union[str, PathLike[str]]) -> None:
        """Open a run folder's frames.bin (or the file itself). FileNotFoundError if missing,
        FramesError if it is not a frames file this pdimpact reads."""
    def __len__(self) -> int: ...
    def __getitem__(self, i: int) -> Frame:
        """The grids of frame i (negative: from the end); IndexError names the file and the range."""
    def __iter__(self) -> Iterator[Frame]:
        """Every frame in order, each record inflated once."""
    @property
    def path(self) -> str: ...
    @property
    def times_s(self) -> npt.NDArray[np.float64]:
        """Simulated time of every frame (s)."""
    @property
    def steps(self) -> npt.NDArray[np.uint64]: ...
    @property
    def samples(self) -> dict[str, npt.NDArray[np.float64]]:
        """The time-series row of every frame: the 26 columns of frames.bin (t_s, projectile.z_m,
        …, damage.top_area_mm2, …; booleans as 0.0 / 1.0)."""
    @property
    def delamination_mm2(self) -> npt.NDArray[np.float64]:
        """(frames, interfaces) delaminated area (mm²), bottom interface first."""
    @property
    def layouts(self) -> list[dict[str, Any]]:
        """name, width, height, cell_width_m, cell_height_m, origin_x, origin_y of every grid."""
    @property
    def key_every(self) -> int: ...
    @property
    def end_time_s(self) -> float: ...
    @property
    def dt_s(self) -> float: ...

class Run:
    """A run folder (`pdimpact run --out`, a sweep point, a probe)."""

    @property
    def path(self) -> str: ...
    @property
    def summary(self) -> dict[str, Any]:
        """summary.json."""
    @property
    def timeseries(self) -> dict[str, npt.NDArray[np.float64]]:
        """timeseries.csv as columns (t_s, projectile_z_m, …, top_area_mm2, …)."""
    @property
    def manifest(self) -> dict[str, Any]:
        """manifest.json (program, case, resolved preset, constants, time step, files)."""
    @property
    def frames(self) -> Frames:
        """frames.bin; FileNotFoundError if the run was written with --no-frames."""

class Sweep:
    """A sweep folder (`pdimpact sweep --out`)."""

    @property
    def path(self) -> str: ...
    @property
    def info(self) -> dict[str, Any]:
        """sweep.json (preset, overrides, varied keys, points)."""
    @property
    def table(self) -> Table:
        """sweep.csv as columns (velocity_m_s, top_area_mm2, …, perforated as bool)."""
    @property
    def runs(self) -> list[Run]:
        """The finished points' runs."""

class Limit:
    """A ballistic-limit folder (`pdimpact ballistic-limit --out`)."""

    @property
    def path(self) -> str: ...
    @property
    def limit(self) -> dict[str, Any]:
        """limit.json (bracket_m_s, v_bl_fit_m_s, lambert_jonas, probes, …)."""
    @property
    def table(self) -> Table:
        """limit.csv as columns."""
    @property
    def runs(self) -> list[Run]: ...

class Scorecard:
    """A paper scorecard folder (`pdimpact paper --out`)."""

    @property
    def path(self) -> str: ...
    @property
    def card(self) -> dict[str, Any]:
        """scorecard.json."""
    @property
    def statements(self) -> list[dict[str, Any]]: ...
    @property
    def runs(self) -> list[Run]: ...

class Compare:
    """A compare folder (`pdimpact compare --out`)."""

    @property
    def path(self) -> str: ...
    @property
    def table(self) -> Table:
        """compare.csv as columns."""
    @property
    def runs(self) -> list[Run]: ...

class Simulation:
    """A case stepped from Python; the state as numpy arrays."""

    def __init__(self, preset: str, set: Overrides = None, threads: Optional[int] = None) -> None: ...
    def step(self, n: int = 1) -> int:
        """Advance n steps (fewer at the end of the run); returns the steps taken."""
    @property
    def time_s(self) -> float: ...
    @property
    def step_count(self) -> int: ...
    @property
    def dt_s(self) -> float: ...
    @property
    def end_time_s(self) -> float: ...
    @property
    def is_finished(self) -> bool: ...
    @property
    def nodes(self) -> int: ...
    def damage(self) -> npt.NDArray[np.float64]:
        """(N,) damage φ of every node."""
    def positions(self) -> npt.NDArray[np.float64]:
        """(N, 3) current positions (m)."""
    def displacements(self) -> npt.NDArray[np.float64]:
        """(N, 3) displacements (m)."""
    def velocities(self) -> npt.NDArray[np.float64]:
        """(N, 3) velocities (m/s)."""
    def snapshot(self) -> Frame:
        """The maps now, as a frame of frames.bin."""
    def history(self) -> dict[str, npt.NDArray[np.float64]]:
        """The samples so far, the columns of Frames.samples."""
