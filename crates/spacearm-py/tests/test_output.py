"""`Scenario.simulate()` honours the scenario's `[output]` table as `spacearm run` does: the
columns it names, computed alone, and the format the CLI writes them in — checked against the
CLI's own file of the same scenario, bit for bit."""

import pickle

import numpy as np
import pytest

import spacearm

OUTPUT = """
[output]
columns = ["ender", "theta{i}", "tau_spring1"]
format = "npz"
"""


@pytest.fixture(scope="module")
def chosen(paper):
    # E1-I1 with an [output] table: the resolved scenario's TOML plus the table
    text = paper["E1-I1"].to_toml()
    assert "[output]" not in text
    return spacearm.loads(text + OUTPUT, name="E1-I1-chosen")


def test_simulate_gives_the_columns_spacearm_run_writes(chosen, cli, tmp_path):
    path = tmp_path / "chosen.toml"
    path.write_text(chosen.to_toml())
    cli("run", path, "--out", tmp_path / "run", "--quiet")
    on_disk = np.load(tmp_path / "run" / "timeseries.npz")
    r = chosen.simulate()
    assert r.output == "columns" and r.format == "npz"
    assert r.columns == list(on_disk.files)
    assert r.columns[:2] == ["t", "theta1"] and "tau_spring1" in r.columns
    assert "tau_spring2" not in r.columns and "kinetic_energy" not in r.columns
    for name in r.columns:
        np.testing.assert_array_equal(r[name], on_disk[name], err_msg=name)


def test_an_explicit_output_overrides_the_table(chosen):
    full = chosen.simulate("full")
    assert full.output == "full" and "tau_spring2" in full.columns
    ender = chosen.simulate("ender")
    assert ender.columns == ["t", "theta1", "theta2", "theta1_dot", "theta2_dot", "ender_dx", "ender_dy"]
    listed = chosen.simulate(["joints"])
    assert listed.output == "columns" and "theta1_ddot" in listed.columns
    assert "ender_dx" not in listed.columns


def test_a_scenario_without_the_table_gives_every_column(paper):
    r = paper["E2-I1"].simulate()
    assert r.output == "full" and r.format == "csv"
    assert r.columns == paper["E2-I1"].simulate("full").columns


def test_bad_outputs_are_value_errors(chosen):
    with pytest.raises(ValueError, match="output must be"):
        chosen.simulate("everything")
    with pytest.raises(ValueError, match="not_a_column"):
        chosen.simulate(["ender", "not_a_column"])


def test_a_columns_result_pickles_exactly(chosen):
    r = chosen.simulate()
    again = pickle.loads(pickle.dumps(r))
    assert again.output == "columns" and again.columns == r.columns
    for name in r.columns:
        np.testing.assert_array_equal(again[name], r[name])
