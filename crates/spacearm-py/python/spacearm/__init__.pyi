"""spacearm: dynamics of a planar N-link space manipulator with flexible, frictional joints on a
moving spacecraft base.

Load a scenario (`load`, `loads`, `Scenario.from_dict`, `paper_scenarios`), change it
(`Scenario.with_value`, `Scenario.with_table`), simulate it (`Scenario.simulate` -> `Result`),
analyse it (`Scenario.modes`, `linearize`, `frf`), or run many (`ensemble`, `sweep`, in Rust
threads or on Dask with `client=`). The numbers are the `spacearm` CLI's, bit for bit. Units, key
paths and column names are those of docs/scenario.md (SI, angles in rad, indices from 0). See
docs/python.md.
"""

import os
from collections.abc import Iterator, Mapping, Sequence
from typing import Any, Literal, TypedDict, final

import numpy as np
import numpy.typing as npt
import pandas as pd

__version__: str
PAPER_SCENARIOS_DIR: str
"""The paper's scenario files, shipped in the package (`spacearm/paper/*.toml`)."""

_Array = npt.NDArray[np.float64]
_Scalar = bool | int | float | str | np.generic
_Value = _Scalar | Sequence[Any] | npt.NDArray[Any] | dict[str, Any]
_Rule = Literal["tangent", "viscous", "equivalent"]

class ScenarioError(ValueError):
    """A scenario could not be used; `str(e)` is `file:line:col: key: message`."""

    file: str
    """The file name as given (the `name` of `loads`/`from_dict`, the scenario name for edits)."""
    line: int
    """1-based line, 0 when unknown (always 0 for `with_value`, `with_table`, `from_dict`)."""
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
    run: int
    """The run of an ensemble that failed (only for `ensemble`)."""

# Mode, Stats, CaptureRecord, ... exist for type checkers only (the runtime values are dicts).
class Mode(TypedDict):
    frequency_hz: float
    """Undamped natural frequency (Hz)."""
    damped_frequency_hz: float
    """Damped frequency |Im λ|/2π (Hz); 0 for an overdamped mode."""
    damping_ratio: float
    """ζ from the mode's poles."""
    shape: list[float]
    """Undamped mode shape in joint space (N entries, unit length, largest entry positive)."""

class Pole(TypedDict):
    real: float
    """Re λ (rad/s)."""
    imag: float
    """Im λ (rad/s)."""

class Modes(TypedDict, total=False):
    """`Scenario.modes()`: the document `spacearm modes --json` prints."""

    linearization: str
    amplitude: float
    """With `equivalent` only (rad/s)."""
    poles: list[Pole]
    modes: list[Mode]
    poles_captured: list[Pole]
    """With captures only: every target attached."""
    modes_captured: list[Mode]

class LinearModel(TypedDict, total=False):
    """`Scenario.linearize()`: ẋ = A x + B u, y = C x + D u about rest (`spacearm linearize
    --json`, with arrays)."""

    A: _Array
    B: _Array
    C: _Array
    D: _Array
    state: list[str]
    inputs: list[str]
    input_units: list[str]
    outputs: list[str]
    linearization: str
    amplitude: float
    """With `equivalent` only (rad/s)."""

class FitParameter(TypedDict):
    """One parameter of `Scenario.fit()`."""

    value: float
    initial: float
    """The scenario's value (the initial guess)."""
    stderr: float | None
    """Standard error; None when undefined (see `warnings`)."""
    ci95: list[float] | None
    """[low, high]: value ± t₀.₉₇₅,ₘ₋ₚ · stderr."""

class FitResult(TypedDict):
    """`Scenario.fit()`: the fields of `spacearm fit --json` (`fit.json`), and `scenario`."""

    converged: bool
    iterations: int
    evaluations: int
    cost: float
    """½‖r‖² of the weighted residuals."""
    rms_residual: float
    parameters: dict[str, FitParameter]
    correlation: list[list[float | None]]
    warnings: list[str]
    scenario: Scenario
    """The scenario with the fitted values."""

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
    base_velocity_before: list[float]
    """[v_Ox, v_Oy, ω] before the capture (m/s, rad/s)."""
    base_velocity_after: list[float]
    """[v_Ox, v_Oy, ω] after the capture (jumps with a plastic capture on a free base)."""
    momentum_before: list[float]
    """[P_x, P_y, L_z] of the system before, without the target (N·s, N·m·s)."""
    momentum_after: list[float]
    """[P_x, P_y, L_z] after, with the target."""

class BaseState(TypedDict, total=False):
    """A base's state for `Scenario.momentum` (every key optional, zero by default)."""

    position: tuple[float, float]
    """O's position, world frame (m)."""
    angle: float
    """θ₀ (rad)."""
    velocity: tuple[float, float]
    """O's velocity, world frame (m/s)."""
    rate: float
    """ω (rad/s)."""

class Momentum(TypedDict):
    linear: tuple[float, float]
    """P, world frame (N·s)."""
    angular: float
    """L_z about the world origin (N·m·s)."""

@final
class Scenario:
    """A validated scenario, every default filled in. Immutable: `with_value` and `with_table`
    return new ones. Pickles (as its resolved TOML, exactly)."""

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
    @property
    def n_disturbances(self) -> int:
        """The number of `[[base.disturbance]]` tables (an ensemble needs one)."""
    def to_toml(self) -> str:
        """The resolved scenario as TOML text (as `spacearm run` writes `scenario.toml`)."""
    def to_dict(self) -> dict[str, Any]:
        """The resolved scenario as nested dicts and lists; `from_dict` takes it back."""
    @staticmethod
    def from_dict(d: Mapping[str, Any], name: str = "scenario") -> Scenario:
        """A scenario from nested dicts with the keys of a scenario file, validated (NumPy
        values accepted). Raises `ScenarioError` (line 0) or `TypeError`."""
    def with_value(self, key_path: str, value: _Value) -> Scenario:
        """A copy with the value at `key_path` (into `to_toml()`, indices from 0, e.g.
        `link[1].mass`, `joint[0].friction.viscous`, `initial.rates[1]`) replaced, re-validated.
        NumPy scalars and arrays are accepted; a dict replaces a table.

        Raises `KeyError` for a path that does not exist, `ScenarioError` for a value of the
        wrong type or one that fails validation, `TypeError` for a value with no TOML type.
        """
    def with_table(self, key_path: str, table: Mapping[str, Any]) -> Scenario:
        """A copy with `table` appended to the array of tables at `key_path` (`"load"`,
        `"capture"`, `"base.disturbance"`), re-validated. Raises `KeyError` or `ScenarioError`."""
    def simulate(self, output: Literal["full", "ender"] | Sequence[str] | None = None) -> Result:
        """Simulate over [0, duration], releasing the GIL. `None`: the scenario's `[output]
        columns` (every column if it names none); `"full"`: every column; `"ender"`: only `t`,
        the angles and rates, `ender_dx`, `ender_dy`; a list: those groups and columns. Raises
        `ValueError`, `SimulationError` or, on Ctrl-C, `KeyboardInterrupt`."""
    def modes(self, linearization: _Rule = "tangent", amplitude: float | None = None) -> Modes:
        """Poles and modes about rest, as `spacearm modes --json` (friction by `linearization`;
        `equivalent` needs the joint-rate `amplitude`, rad/s). Raises `ValueError`."""
    def modes_captured(self) -> list[Mode]:
        """Modes (`tangent`) with every captured target attached (`modes()["modes"]` without
        captures)."""
    def linearize(
        self, linearization: _Rule = "tangent", amplitude: float | None = None, captured: bool = False
    ) -> LinearModel:
        """The linear model about rest: A, B, C, D and the names of states, inputs, outputs."""
    def frf(
        self,
        input: str,
        output: str,
        frequencies: Sequence[float] | npt.NDArray[np.float64],
        linearization: _Rule = "tangent",
        amplitude: float | None = None,
        captured: bool = False,
    ) -> npt.NDArray[np.complex128]:
        """H(j2πf) from `input` (`base.rotation_rate`, `base.angular_acceleration`,
        `base.acceleration_x`/`_y`, `load.force_x`/`_y`, `load.moment`; a free base:
        `base.force_x`/`_y`, `base.torque` and the `load.*` inputs) to `output` (`theta{i}`,
        `ender_dx`, `ender_dy`) at `frequencies` (Hz). Raises `ValueError`."""
    @property
    def is_free(self) -> bool:
        """True for a free-floating base (`[base] free = true`)."""
    def generalized_jacobian(
        self, angles: Sequence[float], base_angle: float = 0.0, captured: bool = False
    ) -> _Array:
        """J* of a free base, 3×N: joint rates to the ender's velocity (rows v_x, v_y, world)
        and the last link's rate, with the base moving so that the total momentum is zero.
        Raises `ValueError` for a prescribed base or a wrong number of angles."""
    def momentum(
        self,
        angles: Sequence[float],
        rates: Sequence[float],
        base: BaseState | None = None,
        captured: bool = False,
    ) -> Momentum:
        """The system's momentum at a state (N·s; N·m·s about the world origin); for a
        prescribed base, the arm's. Raises `ValueError`, or `KeyError` for a key of `base`."""
    def fit(
        self,
        data: pd.DataFrame | Mapping[str, Sequence[float] | _Array] | None,
        parameters: Sequence[str] | Mapping[str, tuple[float | None, float | None] | None],
        targets: Mapping[str, float] | None = None,
        *,
        signals: Sequence[str] | None = None,
        weights: Mapping[str, float] | None = None,
        jobs: int | None = None,
        max_iterations: int = 50,
    ) -> FitResult:
        """Fit `parameters` (key paths, `KEY=LOW:HIGH` with bounds, or {key: (low, high)}) to
        `data` (a column or index `t` and output columns, NaN missing) and/or `targets`
        ({metric of `summary()`/`modes()`: value}), as `spacearm fit` does; this scenario's
        values are the initial guess. Raises `ValueError` for bad input, `SimulationError`
        when the model cannot be evaluated; a fit that does not converge returns
        `converged` False. See docs/identification.md."""

@final
class Result(dict[str, _Array]):
    """The sampled output of `Scenario.simulate()`: a read-only `dict` {column: float64 array}
    (so `pd.DataFrame(r)` and `dict(r)` work; setting or deleting an item raises TypeError).
    `len(r)` is the number of samples. Pickles."""

    @property
    def t(self) -> _Array:
        """Sample times (s)."""
    @property
    def columns(self) -> list[str]:
        """Column names in order, `t` first (docs/scenario.md, `timeseries.csv`)."""
    @property
    def units(self) -> dict[str, str]:
        """The unit of every column, {name: unit} in column order ("rad", "N·m", ...)."""
    @property
    def name(self) -> str:
        """The scenario's name."""
    @property
    def output(self) -> Literal["full", "ender", "columns"]:
        """The output it was simulated with."""
    @property
    def format(self) -> Literal["csv", "parquet", "npz"]:
        """The scenario's `[output] format`: the file `spacearm run` writes these columns to."""
    @property
    def wall_time_s(self) -> float:
        """Wall-clock time of the simulation (s)."""
    @property
    def stats(self) -> Stats:
        """Solver statistics summed over the event-free segments."""
    @property
    def captures(self) -> list[CaptureRecord]:
        """One record per capture, in time order."""
    def to_dict(self) -> dict[str, _Array]:
        """Every column by name, in column order (the same arrays as `r[name]`)."""
    def to_pandas(self) -> pd.DataFrame:
        """A DataFrame: one column per output column, index `t`. Needs pandas."""
    def metrics(self) -> dict[str, Any]:
        """The `metrics` dict of `summary.json` (both outputs)."""
    def summary(self) -> dict[str, Any]:
        """The whole `summary.json` as a dict (full output only; `null` is `None`)."""
    def __getitem__(self, name: str, /) -> _Array:
        """The column `name`; `KeyError` if there is none."""
    def __contains__(self, name: object, /) -> bool: ...
    def __iter__(self) -> Iterator[str]: ...
    def __len__(self) -> int:
        """The number of samples."""

class Ensemble:
    """`ensemble()`'s result: the tables of `spacearm ensemble` as DataFrames."""

    scenario: Scenario
    seed: int
    runs: pd.DataFrame
    """runs.csv: `run`, `seed0…`, per signal `peak_abs`, `final_offset`, `final_amplitude`,
    `settling_time`, `dominant_frequency_hz`."""
    band: pd.DataFrame
    """ensemble.csv: `t`, then per signal `_mean`, `_std`, `_p05`, `_p50`, `_p95`."""
    psd: pd.DataFrame
    """psd.csv: `frequency_hz`, `ender_dy_psd` (m²/Hz)."""
    @property
    def n_runs(self) -> int: ...

@final
class EnsemblePlan:
    """The checked plan behind `ensemble()` (picklable; for custom schedulers)."""

    IDENTICAL_RUNS: str
    def __init__(self, scenario: Scenario, runs: int, seed: int) -> None: ...
    @property
    def varies(self) -> bool:
        """Whether the runs differ (the scenario has a `[[base.disturbance]]`)."""
    @property
    def runs(self) -> int: ...
    @property
    def seed(self) -> int: ...
    @property
    def scenario(self) -> Scenario: ...
    def run(self, start: int, stop: int, jobs: int | None = None) -> EnsembleChunk:
        """Simulate runs start..stop on `jobs` threads (GIL released)."""
    def finish(self, chunks: Sequence[EnsembleChunk]) -> tuple[Any, Any, Any]:
        """Reduce chunks covering every run: ((columns, data) of runs, band, psd)."""

@final
class EnsembleChunk:
    """Finished runs `start..start + len(chunk)` of an ensemble (picklable, exact)."""

    @property
    def start(self) -> int: ...
    def __len__(self) -> int: ...

@final
class SweepPlan:
    """The checked plan behind `sweep()` (picklable; for custom schedulers)."""

    def __init__(
        self,
        scenario: Scenario,
        parameters: Mapping[str, Any],
        mode: Literal["grid", "random"] = "grid",
        runs: int | None = None,
        seed: int = 0,
        validate: bool = True,
    ) -> None: ...
    @property
    def runs(self) -> int: ...
    @property
    def columns(self) -> list[str]:
        """`run`, the key paths, the metrics, `status` (results.csv)."""
    def values(self, k: int) -> list[Any]:
        """Run k's parameter values as applied."""
    def scenario_of(self, k: int) -> Scenario:
        """Run k's scenario."""
    def rows(self, start: int, stop: int, jobs: int | None = None) -> list[tuple[Any, ...]]:
        """Simulate runs start..stop on `jobs` threads (GIL released); rows in run order."""

def load(path: str | os.PathLike[str]) -> Scenario:
    """Parse and validate a scenario file. Raises `ScenarioError`, or `OSError` if unreadable."""

def loads(toml_text: str, name: str = "scenario") -> Scenario:
    """Parse and validate TOML text; `name` stands for the file in error messages (and its stem
    is the scenario's name when the text has no `name` key). Raises `ScenarioError`."""

def paper_scenarios(directory: str | os.PathLike[str] | None = None) -> dict[str, Scenario]:
    """The paper's 15 cases {name: Scenario} from every `*.toml` in `directory` (default
    `PAPER_SCENARIOS_DIR`, shipped in the package), in file order."""

def ensemble(
    scenario: Scenario,
    runs: int,
    seed: int = 0,
    *,
    jobs: int | None = None,
    client: Any = None,
    chunk_size: int | None = None,
) -> Ensemble:
    """Monte Carlo over the random base disturbances, as `spacearm ensemble`: `jobs` Rust
    threads, or chunks of `chunk_size` runs on a `dask.distributed.Client`. Without
    `[[base.disturbance]]` the runs are identical (a `UserWarning`). Raises
    `ScenarioError`, `SimulationError`, `KeyboardInterrupt`."""

def sweep(
    scenario: Scenario,
    parameters: Mapping[str, Any],
    *,
    mode: Literal["grid", "random"] = "grid",
    runs: int | None = None,
    seed: int = 0,
    jobs: int | None = None,
    client: Any = None,
    chunk_size: int | None = None,
) -> pd.DataFrame:
    """A parameter sweep, as `spacearm sweep`: results.csv as a DataFrame. `parameters`: {key
    path: list of values | (low, high, count) (grid) | (low, high) (random)}. Raises
    `KeyError`, `ScenarioError`, `ValueError`, `KeyboardInterrupt`."""
