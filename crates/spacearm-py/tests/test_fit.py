"""Scenario.fit: identification from Python, equal to `spacearm fit --json`."""

import json
import math

import numpy as np
import pandas as pd
import pytest

import spacearm

FIELDS = ["converged", "iterations", "evaluations", "cost", "rms_residual", "parameters", "correlation", "warnings"]


def synthetic(paper, stiffness, seed=3):
    """E1-I1 shortened to 1.5 s, simulated at `stiffness` (both joints): every 5th sample of
    ender_dy and theta1 with Gaussian noise of 2 % of each one's spread, a few cells missing."""
    guess = paper["E1-I1"].with_value("duration", 1.5).with_value("output_rate", 200.0)
    truth = guess.with_value("joint[0].stiffness", stiffness).with_value("joint[1].stiffness", stiffness)
    df = truth.simulate().to_pandas()[["ender_dy", "theta1"]].iloc[::5].copy()
    rng = np.random.default_rng(seed)
    for c in df.columns:
        df[c] += 0.02 * df[c].std() * rng.standard_normal(len(df))
    df.iloc[3::13, 1] = np.nan
    return guess, df


def test_fit_recovers_the_stiffness_within_its_interval(paper):
    guess, df = synthetic(paper, 290.0)
    r = guess.fit(df, ["joint[*].stiffness=20:2000"])
    assert list(r)[: len(FIELDS)] == FIELDS and set(r) == {*FIELDS, "scenario"}
    assert r["converged"] is True
    p = r["parameters"]["joint[*].stiffness"]
    assert set(p) == {"value", "initial", "stderr", "ci95"} and p["initial"] == 250.0
    lo, hi = p["ci95"]
    assert lo < 290.0 < hi and hi - lo < 10.0
    # the residuals are scaled by each signal's measured spread: rms ≈ the 2 % noise
    assert 0.015 < r["rms_residual"] < 0.025
    # the fitted scenario holds the value at both joints
    fitted = r["scenario"]
    assert isinstance(fitted, spacearm.Scenario)
    assert [j["stiffness"] for j in fitted.to_dict()["joint"]] == [p["value"]] * 2


def test_fit_is_fit_json_of_the_cli(paper, cli, tmp_path):
    guess, df = synthetic(paper, 310.0)
    scenario = tmp_path / "guess.toml"
    scenario.write_text(guess.to_toml())
    csv = tmp_path / "measured.csv"
    # pandas writes each float's shortest round-trip decimal: the CLI reads the same bits
    df.reset_index().to_csv(csv, index=False)
    # not in alphabetical order: the parameters keep the order given (that of `correlation`)
    keys = ["joint[1].friction.viscous", "joint[*].stiffness=20:2000"]
    out = json.loads(cli("fit", scenario, "--data", csv, *(f"--parameter={k}" for k in keys), "--json", "-q").stdout)
    mine = guess.fit(df, keys)
    mine.pop("scenario")
    assert list(mine) == list(out) == FIELDS
    assert list(mine["parameters"]) == list(out["parameters"]) == ["joint[1].friction.viscous", "joint[*].stiffness"]
    assert mine == out


def test_targets_alone_reach_the_papers_frequency(paper):
    r = paper["E2-I1"].fit(None, {"joint[*].stiffness": (20.0, 2000.0)}, {"modes[0].damped_frequency_hz": 4.3})
    assert r["converged"]
    f = r["scenario"].modes()["modes"][0]["damped_frequency_hz"]
    assert f == pytest.approx(4.3, abs=1e-6)
    # one target, one parameter: no degrees of freedom, so no standard error
    assert r["parameters"]["joint[*].stiffness"]["stderr"] is None
    assert any("no degrees of freedom" in w for w in r["warnings"])


def test_a_mapping_with_a_t_column_is_data_too(paper):
    guess, df = synthetic(paper, 270.0)
    as_dict = {"t": df.index.to_numpy(), "ender_dy": df["ender_dy"].to_numpy()}
    a = guess.fit(as_dict, ["joint[*].stiffness"], signals=["ender_dy"], jobs=1)
    b = guess.fit(df, ["joint[*].stiffness"], signals=["ender_dy"], jobs=2)
    a.pop("scenario"), b.pop("scenario")
    assert a == b


def test_a_fit_that_does_not_converge_returns_its_last_state(paper):
    guess, df = synthetic(paper, 310.0)
    r = guess.fit(df, ["joint[*].stiffness"], max_iterations=1)
    assert r["converged"] is False and r["iterations"] == 1
    assert "did not converge" in r["warnings"][0]
    assert math.isfinite(r["parameters"]["joint[*].stiffness"]["value"])


@pytest.mark.parametrize(
    ("parameters", "targets", "data", "needle"),
    [
        (["joint[0].stiffnes"], None, True, "stiffnes"),
        (["joint[0].friction.model"], None, True, "not a number"),
        ("joint[0].stiffness", None, True, "not one string"),
        (["joint[0].stiffness"], {"modes[7].frequency_hz": 4.0}, False, "no index 7"),
        (["joint[0].stiffness"], None, False, "nothing to fit"),
    ],
)
def test_bad_input_raises_value_error(paper, parameters, targets, data, needle):
    guess, df = synthetic(paper, 300.0)
    with pytest.raises(ValueError, match=needle):
        guess.fit(df if data else None, parameters, targets)


def test_times_outside_the_run_and_unknown_columns_raise_value_error(paper):
    guess, _ = synthetic(paper, 300.0)
    with pytest.raises(ValueError, match="outside the run"):
        guess.fit(pd.DataFrame({"t": [0.1, 2.0], "ender_dy": [0.0, 1.0]}), ["joint[0].stiffness"])
    with pytest.raises(ValueError, match="ender_dz"):
        guess.fit(pd.DataFrame({"t": [0.1, 0.2], "ender_dz": [0.0, 1.0]}), ["joint[0].stiffness"])
