"""spacearm: dynamics of a planar N-link space manipulator with flexible, frictional joints on a
moving spacecraft base.

Load a scenario (`load`, `loads`, `paper_scenarios`), change it (`Scenario.with_value`),
simulate it (`Scenario.simulate` -> `Result` of NumPy arrays) or get its modes
(`Scenario.modes`). Units, key paths and column names are those of docs/scenario.md (SI, angles
in rad, indices from 0). See docs/python.md.
"""

import os
from typing import Literal, TypedDict, final

import numpy as np
import numpy.typing as npt

__version__: str
PAPER_SCENARIOS_DIR: str
"""`scenarios/paper/` of the source tree the module was built from."""

_Array = npt.NDArray[np.float64]
_Scalar = bool | int | float | str

class ScenarioError(ValueError):
    """A scenario could not be used; `str(e)` is `file:line:col: key: message`."""

    file: str
    """The file name as given (the `name` of `loads`, the scenario name for `with_value`)."""
    line: int
    """1-based line, 0 when unknown (always 0 for `with_value`)."""
    column: int
    """1-based column, 0 when unknown."""
    key: str
    """The key path (`link[1].mass`), empty for the whole document."""
    message: str
    """What is wrong and what was expected."""

class SimulationError(RuntimeError):
    """A simulation failed (non-finite state, too many steps, step size too small, ...)."""

    time: float
    """The simulated time (s) where it failed."""

# Mode, Stats and CaptureRecord exist for type checkers only (the runtime values are dicts).
class Mode(TypedDict):
    frequency_hz: float
    """Undamped natural frequency (Hz)."""
    damped_frequency_hz: float
    """Damped frequency |Im λ|/2π (Hz); 0 for an overdamped mode."""
    damping_ratio: float
    """ζ = −Re λ/|λ|."""
    shape: list[float]
    """Undamped mode shape in joint space (N entries, unit length, largest entry positive)."""

class Stats(TypedDict):
    accepted_steps: int
    rejected_steps: int
    function_evaluations: int
    segments: int
    """Event-free pieces integrated."""

class CaptureRecord(TypedDict):
    time: float
    """t_c (s)."""
    rates_before: list[float]
    """Joint rates before the capture (rad/s)."""
    rates_after: list[float]
    """Joint rates after the capture (rad/s)."""
    kinetic_before: float
    """Kinetic energy relative to the base before (J)."""
    kinetic_after: float
    """Kinetic energy relative to the base after (J)."""
    target_impulse: list[float]
    """Impulse received by the target, [x, y], world frame (N·s)."""

@final
class Scenario:
    """A validated scenario, every default filled in. Immutable: `with_value` returns a new one."""

    @property
    def name(self) -> str:
        """The case name (the `name` key, or the file stem)."""
    @property
    def n_links(self) -> int:
        """The number of links (and joints) N."""
    @property
    def duration(self) -> float:
        """The simulated time T (s)."""
    @property
    def output_rate(self) -> float:
        """The output sample rate (Hz)."""
    @property
    def n_samples(self) -> int:
        """The number of output samples, round(T·output_rate) + 1."""
    @property
    def n_captures(self) -> int:
        """The number of `[[capture]]` tables."""
    def to_toml(self) -> str:
        """The resolved scenario as TOML text (as `spacearm run` writes `scenario.toml`)."""
    def with_value(self, key_path: str, value: _Scalar | list[_Scalar]) -> Scenario:
        """A copy with the value at `key_path` (into `to_toml()`, indices from 0, e.g.
        `link[1].mass`, `joint[0].friction.viscous`, `initial.rates[1]`) replaced, re-validated.

        Raises `KeyError` for a path that does not exist, `ScenarioError` for a value of the
        wrong type or one that fails validation, `TypeError` for a value that is not a scalar.
        """
    def simulate(self, output: Literal["full", "ender"] = "full") -> Result:
        """Simulate over [0, duration], releasing the GIL. `"ender"`: only `t`, the angles and
        rates, `ender_dx`, `ender_dy`. Raises `SimulationError` or, on Ctrl-C,
        `KeyboardInterrupt`."""
    def modes(self) -> list[Mode]:
        """Modes about rest, friction replaced by its slope at zero rate, by frequency."""
    def modes_captured(self) -> list[Mode]:
        """Modes with every captured target attached (the same as `modes()` without captures)."""

@final
class Result:
    """The sampled output of `Scenario.simulate()`: one read-only float64 array per column."""

    @property
    def t(self) -> _Array:
        """Sample times (s)."""
    @property
    def columns(self) -> list[str]:
        """Column names in order, `t` first (docs/scenario.md, `timeseries.csv`)."""
    @property
    def name(self) -> str:
        """The scenario's name."""
    @property
    def output(self) -> Literal["full", "ender"]:
        """The output it was simulated with."""
    @property
    def stats(self) -> Stats:
        """Solver statistics summed over the event-free segments."""
    @property
    def captures(self) -> list[CaptureRecord]:
        """One record per capture, in time order."""
    def to_dict(self) -> dict[str, _Array]:
        """Every column by name, in column order (the same arrays as `r[name]`)."""
    def __getitem__(self, name: str, /) -> _Array:
        """The column `name`; `KeyError` if there is none."""
    def __contains__(self, name: str, /) -> bool: ...
    def __len__(self) -> int:
        """The number of samples."""

def load(path: str | os.PathLike[str]) -> Scenario:
    """Parse and validate a scenario file. Raises `ScenarioError`, or `OSError` if unreadable."""

def loads(toml_text: str, name: str = "scenario") -> Scenario:
    """Parse and validate TOML text; `name` stands for the file in error messages (and its stem
    is the scenario's name when the text has no `name` key). Raises `ScenarioError`."""

def paper_scenarios(directory: str | os.PathLike[str] | None = None) -> dict[str, Scenario]:
    """The paper's 15 cases {name: Scenario} from every `*.toml` in `directory` (default
    `PAPER_SCENARIOS_DIR`), in file order."""
