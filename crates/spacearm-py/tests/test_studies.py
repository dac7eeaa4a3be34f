"""Ensembles and sweeps from Python: the same values as `spacearm ensemble` and `spacearm
sweep` (one code path, spacearm-study), for any number of threads; errors, Ctrl-C and the GIL."""

import _thread
import threading
import time

import numpy as np
import pandas as pd
import pytest

import spacearm


def read_csv(path):
    # the exact float of each shortest decimal the CLI writes: pandas 3 parses floats exactly
    # by default (and deprecates the option); pandas 2 needs float_precision="round_trip"
    if int(pd.__version__.split(".")[0]) < 3:
        return pd.read_csv(path, float_precision="round_trip")
    return pd.read_csv(path)


def frames_equal(mine, theirs):
    pd.testing.assert_frame_equal(mine, theirs, check_exact=True, check_dtype=False)
    # and the dtypes a user sees: numbers are numbers
    for c in mine.columns:
        assert mine[c].dtype.kind == theirs[c].dtype.kind or {
            mine[c].dtype.kind,
            theirs[c].dtype.kind,
        } <= {"O", "T", "U"}, c


@pytest.fixture(scope="module")
def e4(paper):
    # E4-I1: random base disturbances; 2 s at 250 Hz keeps each run short
    return paper["E4-I1"].with_value("duration", 2.0).with_value("output_rate", 250.0)


@pytest.fixture(scope="module")
def e2(paper):
    return paper["E2-I1"].with_value("duration", 2.0).with_value("output_rate", 250.0)


def write_scenario(tmp_path, s):
    path = tmp_path / f"{s.name}.toml"
    path.write_text(s.to_toml())
    return path


# --- ensembles ----------------------------------------------------------------------------


def test_ensemble_tables_equal_the_cli_csvs(e4, cli, tmp_path):
    e = spacearm.ensemble(e4, runs=24, seed=7)
    out = tmp_path / "ens"
    cli("ensemble", write_scenario(tmp_path, e4), "--runs", 24, "--seed", 7, "--out", out, "--quiet")
    frames_equal(e.runs, read_csv(out / "runs.csv"))
    frames_equal(e.band, read_csv(out / "ensemble.csv"))
    frames_equal(e.psd, read_csv(out / "psd.csv"))
    assert e.n_runs == 24 and list(e.runs.columns[:2]) == ["run", "seed0"]


def test_ensemble_is_the_same_on_any_thread_count(e4):
    one = spacearm.ensemble(e4, runs=10, seed=3, jobs=1)
    two = spacearm.ensemble(e4, runs=10, seed=3, jobs=2)
    for a, b in [(one.runs, two.runs), (one.band, two.band), (one.psd, two.psd)]:
        pd.testing.assert_frame_equal(a, b, check_exact=True)
    other = spacearm.ensemble(e4, runs=10, seed=4)
    assert not other.runs["seed0"].equals(one.runs["seed0"])


def test_ensemble_band_is_the_statistics_of_the_runs(e4):
    e = spacearm.ensemble(e4, runs=12, seed=1)
    # rebuild the runs' signals and take the statistics with NumPy
    dys = []
    for seed in e.runs["seed0"]:
        s = e4.with_value("base.disturbance[0].seed", int(seed))
        dys.append(s.simulate(output="ender")["ender_dy"])
    dys = np.array(dys)
    np.testing.assert_allclose(e.band["ender_dy_mean"], dys.mean(axis=0), rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(e.band["ender_dy_std"], dys.std(axis=0, ddof=1), rtol=1e-9, atol=1e-18)
    # the same linear interpolation between order statistics; NumPy evaluates the lerp from
    # the nearer end, so the two differ by an ulp
    np.testing.assert_allclose(e.band["ender_dy_p50"], np.percentile(dys, 50, axis=0), rtol=4e-15, atol=1e-19)
    np.testing.assert_allclose(e.band["ender_dy_p95"], np.percentile(dys, 95, axis=0), rtol=4e-15, atol=1e-19)


def test_ensemble_without_disturbances_warns_and_gives_identical_runs(e2, cli, tmp_path):
    # the issue's own call: E2-I1 has no [[base.disturbance]]
    with pytest.warns(UserWarning, match="every run is the same"):
        e = spacearm.ensemble(e2, runs=3, seed=7)
    assert list(e.runs.columns[:1]) == ["run"] and len(e.runs) == 3
    assert not any(c.startswith("seed") for c in e.runs.columns)
    metrics = e.runs.drop(columns="run")
    assert (metrics.iloc[1:].to_numpy() == metrics.iloc[0].to_numpy()).all()
    assert (e.band["ender_dy_p05"] == e.band["ender_dy_p95"]).all()
    # as the CLI, which warns on stderr and writes the same runs
    out = tmp_path / "ens"
    cp = cli("ensemble", write_scenario(tmp_path, e2), "--runs", 3, "--seed", 7, "--out", out, "--quiet")
    assert "every run is the same" in cp.stderr
    frames_equal(e.runs, read_csv(out / "runs.csv"))
    # the std columns are all 0 here, which pandas reads from the CSV as integers
    pd.testing.assert_frame_equal(e.band, read_csv(out / "ensemble.csv"), check_exact=True, check_dtype=False)


def test_ensemble_errors(e2, e4):
    with pytest.raises(spacearm.ScenarioError, match="at least 1"):
        spacearm.ensemble(e4, runs=0)
    bad = e4.with_value("solver.max_steps", 3)
    with pytest.raises(spacearm.SimulationError, match="run 0") as info:
        spacearm.ensemble(bad, runs=4, seed=1)
    assert info.value.run == 0


# --- sweeps -------------------------------------------------------------------------------

GRID = {"joint[0].stiffness": [150.0, 250.0, 350.0], "joint[1].stiffness": [150.0, 250.0]}


def sweep_file(tmp_path, scenario_path, body):
    f = tmp_path / "sweep.toml"
    f.write_text(f'scenario = "{scenario_path}"\n{body}')
    return f


def test_grid_sweep_equals_results_csv(e2, cli, tmp_path):
    res = spacearm.sweep(e2, GRID)
    assert list(res["run"]) == list(range(6))
    # the last key varies fastest
    assert list(res["joint[1].stiffness"]) == [150.0, 250.0] * 3
    f = sweep_file(
        tmp_path,
        write_scenario(tmp_path, e2),
        """
[[parameter]]
key = "joint[0].stiffness"
values = [150.0, 250.0, 350.0]
[[parameter]]
key = "joint[1].stiffness"
values = [150.0, 250.0]
""",
    )
    cli("sweep", f, "--out", tmp_path / "out", "--quiet")
    frames_equal(res, read_csv(tmp_path / "out" / "results.csv"))
    assert (res["status"] == "ok").all()


def test_random_sweep_with_failures_and_tables_equals_results_csv(e2, cli, tmp_path):
    params = {
        "joint[0].stiffness": (100.0, 400.0),
        "solver.max_steps": [5, 100000],
        "joint[1].friction": [{"model": "viscous-coulomb", "viscous": 0.5}, {"model": "none"}],
        "joint[0].friction.viscous": (0.0, 2.0),
    }
    res = spacearm.sweep(e2, params, mode="random", runs=12, seed=3)
    f = sweep_file(
        tmp_path,
        write_scenario(tmp_path, e2),
        """mode = "random"
samples = 12
seed = 3
[[parameter]]
key = "joint[0].stiffness"
range = [100.0, 400.0]
[[parameter]]
key = "solver.max_steps"
values = [5, 100000]
[[parameter]]
key = "joint[1].friction"
values = [{ model = "viscous-coulomb", viscous = 0.5 }, { model = "none" }]
[[parameter]]
key = "joint[0].friction.viscous"
range = [0.0, 2.0]
""",
    )
    cli("sweep", f, "--out", tmp_path / "out", "--quiet")
    frames_equal(res, read_csv(tmp_path / "out" / "results.csv"))
    failed = res["status"] != "ok"
    assert failed.any() and (~failed).any(), "both kinds of rows are compared"
    assert res.loc[failed, "status"].str.startswith("failed: more than 5 steps").all()
    assert res.loc[failed, "ender_dy.peak_abs"].isna().all()


def test_sweep_is_the_same_on_any_thread_count(e2):
    one = spacearm.sweep(e2, GRID, jobs=1)
    two = spacearm.sweep(e2, GRID, jobs=2)
    pd.testing.assert_frame_equal(one, two, check_exact=True)


def test_grid_ranges_are_evenly_spaced_with_their_ends(e2):
    res = spacearm.sweep(e2.with_value("duration", 0.2), {"link[0].mass": (1.0, 3.0, 5)})
    assert list(res["link[0].mass"]) == [1.0, 1.5, 2.0, 2.5, 3.0]


def test_sweep_errors_name_the_key_and_run(e2):
    with pytest.raises(KeyError, match="stiffnes"):
        spacearm.sweep(e2, {"joint[0].stiffnes": [1.0]})
    with pytest.raises(spacearm.ScenarioError) as info:
        spacearm.sweep(e2, {"link[0].mass": [2.0, -1.0]})
    assert info.value.key == "link[0].mass" and "run 1" in info.value.message
    with pytest.raises(ValueError, match="count"):
        spacearm.sweep(e2, {"link[0].mass": (1.0, 2.0)})
    with pytest.raises(ValueError, match="runs="):
        spacearm.sweep(e2, {"link[0].mass": (1.0, 2.0)}, mode="random")
    with pytest.raises(ValueError, match="one parameter"):
        spacearm.sweep(e2, {"joint[0].friction": [{"model": "none"}], "joint[0].friction.viscous": [1.0]})
    with pytest.raises(ValueError, match="empty"):
        spacearm.sweep(e2, {"link[0].mass": []})


# --- threads, the GIL and Ctrl-C ----------------------------------------------------------


def long_sweep(paper):
    s = paper["E3-I2"].with_value("duration", 200.0).with_value("output_rate", 20.0)
    return s, {"joint[0].stiffness": list(np.linspace(200.0, 300.0, 40))}


def test_python_threads_run_while_a_sweep_runs(paper):
    s, params = long_sweep(paper)
    params = {"joint[0].stiffness": params["joint[0].stiffness"][:8]}
    done = threading.Event()
    worker = threading.Thread(target=lambda: (spacearm.sweep(s, params, jobs=2), done.set()))
    start = last = time.perf_counter()
    gaps = []
    worker.start()
    while not done.is_set() and worker.is_alive():
        time.sleep(0.001)
        now = time.perf_counter()
        gaps.append(now - last)
        last = now
    worker.join()
    elapsed = time.perf_counter() - start
    assert done.is_set()
    assert elapsed > 0.05, "the sweep is too short to tell"
    assert max(gaps) < 0.5 * elapsed  # with the GIL held, one gap would be the whole sweep


@pytest.mark.parametrize("what", ["sweep", "ensemble"])
def test_ctrl_c_stops_a_sweep_or_ensemble(paper, what):
    s, params = long_sweep(paper)
    s4 = paper["E4-I1"].with_value("duration", 200.0).with_value("output_rate", 20.0)
    timer = threading.Timer(0.2, _thread.interrupt_main)
    start = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            if what == "sweep":
                spacearm.sweep(s, params, jobs=2)
            else:
                spacearm.ensemble(s4, runs=200, jobs=2)
    finally:
        timer.cancel()
    # the runs under way stop within a progress step; the whole would take many seconds
    assert time.perf_counter() - start < 2.0
