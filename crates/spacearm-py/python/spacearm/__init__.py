"""spacearm: dynamics of a planar N-link space manipulator with flexible, frictional joints on a
moving spacecraft base.

Load a scenario (`load`, `loads`, `Scenario.from_dict`, `paper_scenarios`), change it
(`Scenario.with_value`, `Scenario.with_table`), simulate it (`Scenario.simulate` -> `Result` of
NumPy arrays, `Result.to_pandas`, `Result.metrics`, `Result.summary`), analyse it
(`Scenario.modes`, `Scenario.linearize`, `Scenario.frf`), or run many: `ensemble` (Monte Carlo
over the random base disturbances) and `sweep` (parameter grids and random draws), in Rust
threads or on a Dask cluster (`client=`). Every number comes from the same Rust code as the
`spacearm` command line, so the two agree bit for bit. Units, key paths and column names are
those of docs/scenario.md (SI, angles in rad, indices from 0). See docs/python.md.
"""

from __future__ import annotations

import os as _os
import warnings as _warnings
from pathlib import Path as _Path

from . import _native
from ._native import (
    EnsembleChunk,
    EnsemblePlan,
    Scenario,
    ScenarioError,
    SimulationError,
    SweepPlan,
    __version__,
    load,
    loads,
)

__all__ = [
    "PAPER_SCENARIOS_DIR",
    "Ensemble",
    "Result",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "ensemble",
    "load",
    "loads",
    "paper_scenarios",
    "sweep",
]

PAPER_SCENARIOS_DIR: str = str(_Path(__file__).resolve().parent / "paper")
"""The paper's scenario files, shipped in the package (`spacearm/paper/*.toml`)."""


class Result(dict):
    """The sampled output of `Scenario.simulate()`: a read-only `dict` {column: float64 array}
    of `len(r)` samples at t = k/output_rate (so `pd.DataFrame(r)` and `dict(r)` work).

    Column names and units are those of `timeseries.csv` (docs/scenario.md). The arrays are
    read-only and shared with `r.t`, `r.to_dict()` and `r.to_pandas()`; setting or deleting an
    item raises `TypeError` (`dict(r)` is a mutable copy). `len(r)` is the number of samples,
    as `len(r.to_pandas())`. Pickles exactly. The properties and methods (`t`, `columns`,
    `units`, `name`, `output`, `wall_time_s`, `stats`, `captures`, `to_dict`, `to_pandas`,
    `metrics`, `summary`) are the native result's (`spacearm._native.NativeResult`).
    """

    __slots__ = ("_native",)

    def __init__(self, native: _native.NativeResult):
        if not isinstance(native, _native.NativeResult):
            raise TypeError("Result is made by Scenario.simulate()")
        dict.__init__(self, native.items())
        self._native = native

    def __getattr__(self, name: str):
        if name == "_native":  # not yet set (during unpickling)
            raise AttributeError(name)
        return getattr(self._native, name)

    def __missing__(self, name):
        return self._native[name]  # the KeyError naming the columns

    def __dir__(self):
        return sorted(set(dict.__dir__(self)) | set(dir(self._native)))

    def __len__(self) -> int:
        return len(self._native)

    def __repr__(self) -> str:
        return repr(self._native)

    def __reduce__(self):
        return (Result, (self._native,))

    def _refuse(self, *args, **kwargs):
        raise TypeError("a Result is read-only (dict(r) is a mutable copy)")

    __setitem__ = __delitem__ = __ior__ = _refuse
    clear = pop = popitem = setdefault = update = _refuse

    def __eq__(self, other) -> bool:
        return self is other

    __hash__ = None


def paper_scenarios(directory: str | _os.PathLike[str] | None = None) -> dict[str, Scenario]:
    """The paper's 15 cases (Table 2: Excitations 1–5 × Impacts 1–3) as {name: Scenario}, in
    file order (E1-I1, E1-I2, ...), from every `*.toml` in `directory` (default: the files
    shipped in the package, `PAPER_SCENARIOS_DIR`)."""
    return _native.scenarios_in(_os.fspath(directory) if directory is not None else PAPER_SCENARIOS_DIR)


class Ensemble:
    """The result of `spacearm.ensemble`: the three tables of `spacearm ensemble`, as
    DataFrames with the same columns and values.

    - `runs`: one row per run, the columns of `runs.csv` (`run`, `seed0…`, then per signal
      `peak_abs`, `final_offset`, `final_amplitude`, `settling_time`,
      `dominant_frequency_hz`);
    - `band`: one row per output time, the columns of `ensemble.csv` (`t`, then for `ender_dx`
      and `ender_dy`: `_mean`, `_std`, `_p05`, `_p50`, `_p95`);
    - `psd`: the columns of `psd.csv` (`frequency_hz`, `ender_dy_psd`: the run-averaged Welch
      PSD, m²/Hz).
    """

    def __init__(self, scenario: Scenario, seed: int, runs, band, psd):
        self.scenario = scenario
        self.seed = seed
        self.runs = runs
        self.band = band
        self.psd = psd

    @property
    def n_runs(self) -> int:
        """The number of runs."""
        return len(self.runs)

    def __repr__(self) -> str:
        return f"<spacearm.Ensemble {self.scenario.name!r}: {self.n_runs} runs, seed {self.seed}>"


def _frame(columns, data):
    import pandas as pd

    return pd.DataFrame(data, columns=columns)


def _chunks(n: int, client, chunk_size: int | None) -> list[tuple[int, int]]:
    """(start, stop) of each chunk of n runs: `chunk_size` runs each (default: about four
    chunks per worker thread of the cluster)."""
    if chunk_size is None:
        threads = sum(client.nthreads().values()) or 1
        chunk_size = max(1, -(-n // (4 * threads)))
    if int(chunk_size) < 1:
        raise ValueError(f"chunk_size must be at least 1, got {chunk_size}")
    size = int(chunk_size)
    return [(i, min(i + size, n)) for i in range(0, n, size)]


def _on_dask(client, task, plan, n: int, chunk_size: int | None) -> list:
    """Submit `task(plan, start, stop)` for each chunk, gather the results in run order. The
    plan (a scenario's TOML and the parameters: small) travels pickled with every task."""
    chunks = _chunks(n, client, chunk_size)
    futures = [client.submit(task, plan, a, b, pure=False) for a, b in chunks]
    try:
        return client.gather(futures)
    except BaseException:
        client.cancel(futures)
        raise


def _ensemble_chunk(plan: EnsemblePlan, start: int, stop: int) -> EnsembleChunk:
    # on a worker: one thread per task (Dask runs tasks side by side)
    return plan.run(start, stop, jobs=1)


def _sweep_chunk(plan: SweepPlan, start: int, stop: int) -> list:
    return plan.rows(start, stop, jobs=1)


def ensemble(
    scenario: Scenario,
    runs: int,
    seed: int = 0,
    *,
    jobs: int | None = None,
    client=None,
    chunk_size: int | None = None,
) -> Ensemble:
    """Monte Carlo over the scenario's random base disturbances, as `spacearm ensemble
    SCENARIO --runs RUNS --seed SEED`: the same runs, metrics, band and PSD, bit for bit.

    Local runs use `jobs` Rust threads (default: the available cores) with the GIL released;
    Ctrl-C stops them (`KeyboardInterrupt`). With `client` (a `dask.distributed.Client`),
    chunks of `chunk_size` runs are simulated on its workers (which need spacearm installed)
    and gathered in run order; the result is identical. Needs pandas. A scenario without
    `[[base.disturbance]]` gives identical runs and a `UserWarning` (as the CLI's warning).
    Raises `ScenarioError` for bad `runs` and `SimulationError` naming the first run that
    failed.
    """
    plan = EnsemblePlan(scenario, runs, seed)
    if not plan.varies:
        _warnings.warn(f"{scenario.name}: {EnsemblePlan.IDENTICAL_RUNS}", UserWarning, stacklevel=2)
    if client is None:
        chunks = [plan.run(0, runs, jobs)]
    else:
        chunks = _on_dask(client, _ensemble_chunk, plan, runs, chunk_size)
    (rc, rd), (bc, bd), (pc, pdd) = plan.finish(chunks)
    return Ensemble(scenario, seed, _frame(rc, rd), _frame(bc, bd), _frame(pc, pdd))


def sweep(
    scenario: Scenario,
    parameters: dict,
    *,
    mode: str = "grid",
    runs: int | None = None,
    seed: int = 0,
    jobs: int | None = None,
    client=None,
    chunk_size: int | None = None,
):
    """A parameter sweep, as `spacearm sweep`: a DataFrame with the columns and values of
    `results.csv` (`run`, one column per key path, the metrics of `ender_dx` and `ender_dy`,
    the first damped frequencies, `status`), one row per run in run order.

    `parameters` maps key paths into the resolved scenario (`joint[0].stiffness`) to a list of
    values, `(low, high, count)` (grid: evenly spaced, ends included) or `(low, high)`
    (random: uniform). `mode="grid"` runs every combination (the last key varies fastest);
    `mode="random"` draws `runs` runs, run k from ChaCha8 stream k of `seed`. Every run is
    built and validated before any runs (`KeyError` for a missing key path, `ScenarioError`
    naming the run for a bad value). A run whose simulation fails is a row with NaN metrics and
    `status` `failed: …`.

    Local runs use `jobs` Rust threads (default: the available cores) with the GIL released;
    Ctrl-C stops them. With `client` (a `dask.distributed.Client`), chunks of `chunk_size` runs
    go to its workers and are gathered in run order; the rows are identical. Needs pandas.
    """
    plan = SweepPlan(scenario, parameters, mode, runs, seed)
    if client is None:
        rows = plan.rows(0, plan.runs, jobs)
    else:
        rows = [r for chunk in _on_dask(client, _sweep_chunk, plan, plan.runs, chunk_size) for r in chunk]
    import pandas as pd

    return pd.DataFrame.from_records(rows, columns=plan.columns)


# --- pickling: each native class reduces to one of these and plain data -----------------


def _restore_scenario(toml_text: str) -> Scenario:
    return loads(toml_text)


def _restore_result(state) -> _native.NativeResult:
    return _native.NativeResult._restore(state)


def _restore_ensemble_plan(scenario, runs, seed) -> EnsemblePlan:
    return EnsemblePlan(scenario, runs, seed)


def _restore_ensemble_chunk(data: bytes) -> EnsembleChunk:
    return EnsembleChunk._restore(data)


def _restore_sweep_plan(scenario, parameters, mode, runs, seed) -> SweepPlan:
    # validated where it was made; a worker only rebuilds the plan
    return SweepPlan(scenario, parameters, mode, runs, seed, validate=False)
