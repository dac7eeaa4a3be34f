"""The first-class API of issue 14: DataFrames, metrics and summaries, scenarios as dicts and
pickles, NumPy values, tables, modes, linearization and FRFs — each checked against the CLI's
output (the same Rust code) or against physics, not against today's numbers."""

import json
from collections.abc import Mapping
import math
import pickle

import numpy as np
import pandas as pd
import pytest

import spacearm


@pytest.fixture(scope="module")
def e2i1(paper):
    return paper["E2-I1"]


@pytest.fixture(scope="module")
def e2i1_full(e2i1):
    return e2i1.simulate()


# --- Result: DataFrames, metrics, summary -------------------------------------------------


def test_to_pandas_has_one_column_per_output_column_indexed_by_t(e2i1_full):
    r = e2i1_full
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert df.index.name == "t" and list(df.columns) == r.columns[1:]
    np.testing.assert_array_equal(df.index.to_numpy(), r.t)
    for name in r.columns[1:]:
        np.testing.assert_array_equal(df[name].to_numpy(), r[name])
    # a Result is a mapping: dict(r) is {column: array}
    assert isinstance(r, Mapping)
    assert list(dict(r)) == r.columns == list(r.keys()) == list(iter(r))
    plain = pd.DataFrame(dict(r))
    assert list(plain.columns) == r.columns and len(plain) == len(r)
    # and a dict: pd.DataFrame(r) itself has one column per output column (`t` a column too)
    assert isinstance(r, dict) and isinstance(r, spacearm.Result)
    direct = pd.DataFrame(r)
    assert list(direct.columns) == r.columns and len(direct) == len(r) == len(r.t)
    for name in r.columns:
        np.testing.assert_array_equal(direct[name].to_numpy(), r[name])


def test_result_is_read_only(e2i1_full):
    r = e2i1_full
    before = r["theta1"].copy()
    for change in (
        lambda: r.__setitem__("theta1", before),
        lambda: r.__delitem__("theta1"),
        lambda: r.update({"x": before}),
        lambda: r.pop("theta1"),
        r.clear,
    ):
        with pytest.raises(TypeError, match="read-only"):
            change()
    with pytest.raises(ValueError, match="read-only"):
        r["theta1"][0] = 1.0  # NumPy's own refusal
    assert r.columns == list(r) and "theta1" in r
    np.testing.assert_array_equal(r["theta1"], before)
    mine = dict(r)
    mine["extra"] = before  # the copy is an ordinary dict
    assert "extra" not in r


def test_summary_is_summary_json_of_spacearm_run(e2i1_full, cli, tmp_path, paper):
    cli("run", spacearm.PAPER_SCENARIOS_DIR + "/E2-I1.toml", "--out", tmp_path / "run", "--quiet")
    on_disk = json.loads((tmp_path / "run" / "summary.json").read_text())
    mine = e2i1_full.summary()
    # the only run-dependent values: the CLI times every phase, the module only the integration
    assert mine["timing"] == {"integrating_s": e2i1_full.wall_time_s}
    assert set(on_disk["timing"]) == {"building_s", "integrating_s", "metrics_s", "writing_s", "total_s"}
    for d in (on_disk, mine):
        d.pop("timing")
    assert mine == on_disk  # every number bit for bit (JSON floats round-trip)
    assert e2i1_full.metrics() == on_disk["metrics"]


def test_metrics_need_only_the_ender_output(e2i1, e2i1_full):
    ender = e2i1.simulate(output="ender")
    m = ender.metrics()
    assert set(m) == {"tail_s", "band_fraction", "ender_dx", "ender_dy"}
    # the two outputs integrate slightly different states (module test_spacearm): the same
    # offset to the integration error
    assert m["ender_dy"]["final_offset"] == pytest.approx(
        e2i1_full.metrics()["ender_dy"]["final_offset"], rel=1e-6
    )
    with pytest.raises(ValueError, match="full"):
        ender.summary()


def test_result_pickles_exactly(paper):
    r = paper["E1-I3"].simulate()
    again = pickle.loads(pickle.dumps(r))
    assert again.columns == r.columns and len(again) == len(r)
    for name in r.columns:
        np.testing.assert_array_equal(again[name], r[name])
    assert again.stats == r.stats and again.captures == r.captures
    assert again.summary() == r.summary()
    with pytest.raises(ValueError):
        again["t"][0] = 1.0  # still read-only


# --- Scenario: dicts, pickles, NumPy values, tables ---------------------------------------


def test_dict_and_pickle_round_trips(paper):
    for s in paper.values():
        d = s.to_dict()
        assert isinstance(d, dict) and isinstance(d["link"], list)
        assert spacearm.Scenario.from_dict(d).to_toml() == s.to_toml()
        assert pickle.loads(pickle.dumps(s)).to_toml() == s.to_toml()


def test_from_dict_builds_and_validates_a_scenario():
    d = {"name": "mine", "duration": 1.0, "output_rate": np.float64(100.0)}
    s = spacearm.Scenario.from_dict(d)
    assert (s.name, s.duration, s.n_links) == ("mine", 1.0, 2)
    assert spacearm.Scenario.from_dict({"duration": 1.0, "output_rate": 10.0}, name="x").name == "x"
    with pytest.raises(spacearm.ScenarioError) as info:
        spacearm.Scenario.from_dict({"duration": 1.0, "output_rate": -5.0}, name="bad")
    assert (info.value.key, info.value.line, info.value.file) == ("output_rate", 0, "bad")
    with pytest.raises(TypeError):
        spacearm.Scenario.from_dict({"duration": object()})


def test_with_value_accepts_numpy_scalars_and_arrays(e2i1):
    want = e2i1.with_value("joint[0].stiffness", 300.0).to_toml()
    for v in (np.float64(300.0), np.float32(300.0), np.int64(300), np.array(300.0)):
        assert e2i1.with_value("joint[0].stiffness", v).to_toml() == want
    rates = e2i1.with_value("initial.rates", np.array([0.5, -0.25]))
    assert rates.to_toml() == e2i1.with_value("initial.rates", [0.5, -0.25]).to_toml()
    # an integer key keeps every bit of a NumPy integer (no detour through a float)
    s = spacearm.paper_scenarios()["E4-I1"]
    big = np.int64(2**62 + 1)
    assert f"seed = {2**62 + 1}" in s.with_value("base.disturbance[0].seed", big).to_toml()
    with pytest.raises(spacearm.ScenarioError, match="integer"):
        e2i1.with_value("solver.max_steps", np.float64(2.5))


def test_with_table_appends_a_load_pulse(e2i1):
    s = e2i1.with_value("duration", 1.0)
    pulsed = s.with_table("load", {"start": 0.5, "duration": 0.1, "force": [0.0, 50.0]})
    assert pulsed.to_toml().count("[[load]]") == s.to_toml().count("[[load]]") + 1
    r = pulsed.simulate()
    t, fy = r.t, r["load_fy"]
    on = (t >= 0.5) & (t < 0.6)
    assert np.all(fy[on] == 50.0) and np.all(fy[~on] == 0.0)
    # the pulse pushes the ender: the response differs only after it starts (before it, by the
    # integration error only: the pulse's edge cuts the integration into other steps)
    base = s.simulate()["ender_dy"]
    moved = r["ender_dy"]
    scale = np.max(np.abs(base))
    np.testing.assert_allclose(moved[t < 0.5], base[t < 0.5], rtol=0, atol=1e-9 * scale)
    assert np.max(np.abs(moved - base)) > 1e-2 * scale
    # a second table appends again
    twice = pulsed.with_table("load", {"start": 0.8, "duration": 0.05, "moment": 1.0})
    assert twice.to_toml().count("[[load]]") == pulsed.to_toml().count("[[load]]") + 1


def test_with_table_errors_name_the_key(e2i1):
    with pytest.raises(KeyError, match="nothing"):
        e2i1.with_table("nothing.load", {"start": 0.5, "duration": 0.1})
    with pytest.raises(spacearm.ScenarioError, match="not an array of tables"):
        e2i1.with_table("duration", {"start": 0.5})
    with pytest.raises(spacearm.ScenarioError) as info:
        e2i1.with_table("load", {"start": 0.5, "duration": -0.1})
    assert "load[" in info.value.key and "positive" in info.value.message


# --- modes, linearization, FRFs -----------------------------------------------------------


@pytest.mark.parametrize(
    ("case", "args", "kwargs"),
    [
        ("E1-I3", [], {}),
        ("E2-I1", ["--linearization", "viscous"], {"linearization": "viscous"}),
        (
            "E1-I2",
            ["--linearization", "equivalent", "--amplitude", "0.5"],
            {"linearization": "equivalent", "amplitude": 0.5},
        ),
    ],
)
def test_modes_are_modes_json_of_the_cli(paper, cli, case, args, kwargs):
    out = cli("modes", f"{spacearm.PAPER_SCENARIOS_DIR}/{case}.toml", "--json", *args).stdout
    assert paper[case].modes(**kwargs) == json.loads(out)


def test_modes_refuse_a_bad_rule(e2i1):
    with pytest.raises(ValueError, match="amplitude="):
        e2i1.modes(linearization="equivalent")
    with pytest.raises(ValueError, match="tangent"):
        e2i1.modes(linearization="stiff")


def test_linearize_gives_the_matrices_whose_eigenvalues_are_the_poles(paper):
    s = paper["E1-I3"]
    lin = s.linearize()
    n = s.n_links
    assert lin["A"].shape == (2 * n, 2 * n) and lin["B"].shape == (2 * n, 6)
    assert lin["C"].shape == (n + 2, 2 * n) and lin["D"].shape == (n + 2, 6)
    assert lin["state"] == ["theta1", "theta2", "theta1_dot", "theta2_dot"]
    assert lin["outputs"] == ["theta1", "theta2", "ender_dx", "ender_dy"]
    assert lin["inputs"][2] == "base.acceleration_y" and len(lin["input_units"]) == 6
    np.testing.assert_array_equal(lin["D"], 0.0)
    for captured, key in [(False, "poles"), (True, "poles_captured")]:
        ev = np.linalg.eigvals(s.linearize(captured=captured)["A"])
        poles = np.array([p["real"] + 1j * p["imag"] for p in s.modes()[key]])
        # NumPy's LAPACK and the core's eigensolver: equal to rounding
        np.testing.assert_allclose(np.sort_complex(ev), np.sort_complex(poles), rtol=1e-9)


@pytest.mark.parametrize(
    ("case", "args", "kwargs"),
    [
        ("E1-I3", ["--captured"], {"captured": True}),
        ("E2-I1", ["--linearization", "equivalent", "--amplitude", "0.2"], {"linearization": "equivalent", "amplitude": 0.2}),
    ],
)
def test_linearize_is_linearize_json_of_the_cli(paper, cli, case, args, kwargs):
    out = json.loads(cli("linearize", f"{spacearm.PAPER_SCENARIOS_DIR}/{case}.toml", "--json", *args).stdout)
    mine = paper[case].linearize(**kwargs)
    for key in ("A", "B", "C", "D"):
        assert mine[key].tolist() == out.pop(key), key
    assert {k: mine[k] for k in out} == out  # the names, the rule (and amplitude)


def test_frf_is_frf_json_of_the_cli(paper, cli):
    out = json.loads(
        cli(
            "frf", f"{spacearm.PAPER_SCENARIOS_DIR}/E1-I3.toml", "--input", "base.rotation_rate",
            "--output", "theta2", "--from", 0.5, "--to", 30, "--points", 60, "--captured", "--json",
        ).stdout
    )
    h = paper["E1-I3"].frf("base.rotation_rate", "theta2", out["frequency_hz"], captured=True)
    assert h.real.tolist() == out["real"] and h.imag.tolist() == out["imag"]


def test_frf_at_zero_frequency_is_the_static_offset(paper):
    s = paper["E2-I1"]  # base accelerating at a = (5, -5) m/s², joints locked until they settle
    hx = s.frf("base.acceleration_x", "ender_dy", [0.0])
    hy = s.frf("base.acceleration_y", "ender_dy", [0.0])
    assert hx.dtype == np.complex128 and hx.shape == (1,)
    static = (5.0 * hx[0] - 5.0 * hy[0]).real
    final = s.simulate(output="ender")["ender_dy"][-1]
    # the linear model at rest against the settled nonlinear run: second-order terms ≈ 1.3 %
    assert static == pytest.approx(final, rel=0.05)
    # H(0) = −C A⁻¹ B from linearize()
    lin = s.linearize()
    h0 = -(lin["C"] @ np.linalg.solve(lin["A"], lin["B"]))
    assert hy[0].real == pytest.approx(h0[3, 2], rel=1e-12)


def test_frf_peaks_at_the_first_damped_frequency(paper):
    s = paper["E1-I1"]
    f = np.linspace(0.5, 20.0, 4000)
    h = s.frf("load.force_y", "ender_dy", f)
    assert h.shape == f.shape
    first = s.modes()["modes"][0]
    lightly_damped = first["damping_ratio"] < 0.2
    assert lightly_damped, first
    assert f[np.argmax(np.abs(h))] == pytest.approx(first["frequency_hz"], rel=0.05)
    with pytest.raises(ValueError, match="base.rotation_rate"):
        s.frf("base.wobble", "ender_dy", f)
    with pytest.raises(ValueError, match="ender_dy"):
        s.frf("load.force_y", "ender_dz", f)
