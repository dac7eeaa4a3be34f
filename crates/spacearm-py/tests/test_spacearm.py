"""Tests of the Python module `spacearm` (run by crates/spacearm-py/run-tests.sh).

They check physics and the binding's contract (types, lengths, errors, the GIL), not today's
numbers: the static offset of E2-I1 against a hand-derived value and its 1/k scaling, the
captured target lowering the natural frequencies, errors located at the right line and key.
"""

import _thread
import math
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import spacearm

REPO = Path(__file__).resolve().parents[3]
PAPER = REPO / "scenarios" / "paper"
DOCS = REPO / "docs" / "python.md"


@pytest.fixture(scope="module")
def e2i1_run(paper):
    return paper["E2-I1"].simulate()


# --- loading -----------------------------------------------------------------------------


def test_paper_scenarios_are_the_15_cases_of_table_2(paper):
    assert list(paper) == [f"E{e}-I{i}" for e in range(1, 6) for i in range(1, 4)]
    assert all(isinstance(s, spacearm.Scenario) for s in paper.values())
    # the package's copy is the source tree's scenarios/paper (package data)
    shipped = sorted(Path(spacearm.PAPER_SCENARIOS_DIR).glob("*.toml"))
    assert [f.name for f in shipped] == sorted(f.name for f in PAPER.glob("*.toml"))
    for f in shipped:
        assert f.read_bytes() == (PAPER / f.name).read_bytes()


def test_paper_scenarios_takes_a_directory(tmp_path):
    (tmp_path / "a.toml").write_text("duration = 1.0\noutput_rate = 10.0\n")
    (tmp_path / "notes.txt").write_text("not a scenario")
    found = spacearm.paper_scenarios(tmp_path)
    assert list(found) == ["a"]  # no `name` key: the file stem
    with pytest.raises(FileNotFoundError, match="pass directory="):
        spacearm.paper_scenarios(tmp_path / "missing")


def test_load_reads_a_file_with_its_properties():
    s = spacearm.load(PAPER / "E2-I1.toml")
    assert (s.name, s.n_links, s.duration, s.output_rate) == ("E2-I1", 2, 8.0, 1000.0)
    assert s.n_samples == 8001 and s.n_captures == 0
    assert spacearm.load(str(PAPER / "E1-I3.toml")).n_captures == 1
    with pytest.raises(FileNotFoundError):
        spacearm.load(PAPER / "no-such-case.toml")


def test_to_toml_round_trips(paper):
    for s in paper.values():
        again = spacearm.loads(s.to_toml())
        assert again.to_toml() == s.to_toml()
        assert again.name == s.name


def test_loads_names_a_scenario_without_name_after_its_file_stem():
    assert spacearm.loads("duration = 1.0\noutput_rate = 10.0\n").name == "scenario"
    s = spacearm.loads("duration = 1.0\noutput_rate = 10.0\n", name="dir/my-case.toml")
    assert s.name == "my-case"


def test_the_example_in_docs_python_md_runs(capsys):
    text = DOCS.read_text()
    example = text.split("```python\n", 1)[1].split("```", 1)[0]
    exec(compile(example, str(DOCS), "exec"), {})
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("8001 ") and "final offset 4.10" in out[0]
    assert out[-1] == "2 output_rate must be positive, got -5"


# --- errors ------------------------------------------------------------------------------

BAD_MASS = """\
duration = 1.0
output_rate = 100.0

[[link]]
length = 0.15
com = 0.075
mass = 2.0
inertia = 0.04

[[link]]
length = 0.15
com = 0.075
mass = -2.0
inertia = 0.04

[[joint]]
stiffness = 250.0

[[joint]]
stiffness = 250.0
"""


def test_a_bad_value_raises_scenario_error_at_its_line_and_key():
    with pytest.raises(spacearm.ScenarioError) as info:
        spacearm.loads(BAD_MASS, name="bad.toml")
    e = info.value
    assert isinstance(e, ValueError)
    assert (e.file, e.line, e.key) == ("bad.toml", 13, "link[1].mass")
    assert e.column > 0
    assert "positive" in e.message and "-2" in e.message
    # the core's `file:line:col: key: message`
    assert str(e) == f"bad.toml:13:{e.column}: link[1].mass: {e.message}"


def test_a_toml_syntax_error_raises_scenario_error_at_its_line():
    with pytest.raises(spacearm.ScenarioError) as info:
        spacearm.loads("duration = 1.0\noutput_rate = = 10\n", name="syntax.toml")
    assert info.value.line == 2 and info.value.file == "syntax.toml"


def test_an_unknown_key_raises_scenario_error_naming_it():
    with pytest.raises(spacearm.ScenarioError) as info:
        spacearm.loads("duration = 1.0\noutput_rate = 10.0\n[solver]\nrtoll = 1e-6\n")
    assert info.value.line == 4
    assert "rtoll" in str(info.value)


def test_a_missing_required_key_is_named():
    with pytest.raises(spacearm.ScenarioError) as info:
        spacearm.loads("duration = 1.0\n")
    assert info.value.key == "output_rate"


def test_a_failed_run_raises_simulation_error(paper):
    s = paper["E2-I1"].with_value("solver.max_steps", 3)
    with pytest.raises(spacearm.SimulationError, match="more than 3 steps") as info:
        s.simulate()
    assert isinstance(info.value, RuntimeError)
    assert 0.0 <= info.value.time < s.duration


def test_an_unknown_output_is_refused(paper):
    with pytest.raises(ValueError, match="full"):
        paper["E2-I1"].simulate(output="everything")


# --- with_value --------------------------------------------------------------------------


def test_with_value_sets_a_value_and_leaves_the_original(paper):
    s = paper["E2-I3"]
    t = s.with_value("link[0].mass", 3)  # an int for a float
    assert "mass = 3.0" in t.to_toml()
    assert t.to_toml().count("mass = 2.0") == s.to_toml().count("mass = 2.0") - 1
    assert t.with_value("initial.rates[1]", 0.5).to_toml() != t.to_toml()
    assert s.with_value("duration", 2).duration == 2.0
    assert s.with_value("name", "other").name == "other"
    # a value given as it already is changes nothing
    assert s.with_value("joint[1].friction.viscous", 1.5).to_toml() == s.to_toml()


def test_with_value_of_a_misspelled_key_raises_key_error(paper):
    with pytest.raises(KeyError, match="masss"):
        paper["E2-I1"].with_value("link[0].masss", 1.0)
    with pytest.raises(KeyError, match="no index 5"):
        paper["E2-I1"].with_value("link[5].mass", 1.0)
    with pytest.raises(KeyError, match="not a table"):
        paper["E2-I1"].with_value("duration.x", 1.0)


def test_with_value_of_a_bad_value_raises_scenario_error(paper):
    with pytest.raises(spacearm.ScenarioError) as info:
        paper["E2-I1"].with_value("link[0].mass", -1.0)
    assert (info.value.key, info.value.line) == ("link[0].mass", 0)
    with pytest.raises(spacearm.ScenarioError, match="expected a float"):
        paper["E2-I1"].with_value("link[0].mass", "heavy")
    with pytest.raises(spacearm.ScenarioError, match="expected an integer"):
        paper["E2-I1"].with_value("solver.max_steps", 2.5)
    with pytest.raises(TypeError):
        paper["E2-I1"].with_value("link[0].mass", object())


# --- results -----------------------------------------------------------------------------


def test_arrays_have_one_float64_sample_per_output_time(paper, e2i1_run):
    r, s = e2i1_run, paper["E2-I1"]
    assert len(r) == s.n_samples == 8001
    assert r.columns[0] == "t" and r.output == "full" and r.name == "E2-I1"
    for name in r.columns:
        a = r[name]
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == (8001,)
    np.testing.assert_array_equal(r.t, np.arange(8001) / 1000.0)
    assert "theta2_ddot" in r and "energy_residual" in r and "nope" not in r
    d = r.to_dict()
    assert list(d) == r.columns and d["ender_dy"] is r["ender_dy"]


def test_arrays_are_read_only(e2i1_run):
    with pytest.raises(ValueError):
        e2i1_run["ender_dy"][0] = 1.0
    e2i1_run["ender_dy"].copy()[0] = 1.0  # a copy can be changed


def test_an_unknown_column_raises_key_error(e2i1_run):
    with pytest.raises(KeyError, match="columns"):
        e2i1_run["ender_dz"]


def test_every_column_has_its_unit_from_the_core_table(e2i1_run):
    r = e2i1_run
    assert list(r.units) == r.columns
    assert r.units["t"] == "s" and r.units["theta2_ddot"] == "rad/s²" and r.units["tau_base1"] == "N·m"
    assert all(r.units.values())


def test_ender_output_has_only_the_ender_columns(paper, e2i1_run):
    r = paper["E2-I1"].simulate(output="ender")
    assert r.columns == ["t", "theta1", "theta2", "theta1_dot", "theta2_dot", "ender_dx", "ender_dy"]
    assert len(r) == 8001
    # the same motion as the full output, to the integration error: the step sequences
    # differ (the full state carries the energy quadratures), and at rtol = 1e-9 two runs
    # agree to ~1e-5 of the peak (measured 4e-6 during the lock transient)
    full = e2i1_run["ender_dy"]
    np.testing.assert_allclose(r["ender_dy"], full, rtol=0, atol=1e-5 * np.max(np.abs(full)))


def test_stats_and_captures(paper, e2i1_run):
    st = e2i1_run.stats
    assert set(st) == {"accepted_steps", "rejected_steps", "function_evaluations", "segments"}
    assert st["segments"] == 1 and st["accepted_steps"] > 0
    assert st["function_evaluations"] >= 12 * st["accepted_steps"]  # DOP853: 12 stages a step
    assert e2i1_run.captures == []
    r = paper["E1-I3"].simulate(output="ender")
    (c,) = r.captures
    assert c["time"] == 0.2 and len(c["rates_before"]) == 2
    # a rate-continuous capture: rates unchanged, no impulse, and T_rel grows with the mass
    assert c["rates_after"] == pytest.approx(c["rates_before"], abs=0.0)
    assert c["target_impulse"] == [0.0, 0.0]
    assert c["kinetic_after"] > c["kinetic_before"] > 0.0
    assert r.stats["segments"] == 2


# --- physics -----------------------------------------------------------------------------


def static_ender_dy(k1, k2):
    """Linear static offset of the paper's arm under the base acceleration a = (5, -5) m/s².

    Each link feels −m·a = (−10, +10) N at its mass centre; at θ = 0 the y-force gives
    τ₁ = 10·(0.075 + 0.225) = 3 N·m and τ₂ = 10·0.075 = 0.75 N·m, balanced by the springs
    (θᵢ = τᵢ/kᵢ), and the ender moves dy = (l₁ + l₂)·θ₁ + l₂·θ₂ (first order in θ).
    """
    th1, th2 = 3.0 / k1, 0.75 / k2
    return 0.3 * th1 + 0.15 * th2


def test_e2_i1_settles_to_its_static_offset(e2i1_run):
    dy = e2i1_run["ender_dy"]
    tail = dy[e2i1_run.t >= 7.0]
    # settled: the last second varies by < 0.1 % of the offset
    assert np.ptp(tail) < 1e-3 * abs(dy[-1])
    # the offset to first order in θ; the x-force on the deflected arm adds ≈ 1.3 % (second
    # order: τ₁ gains 10·Σ y_c ≈ 0.04 N·m), so 5 % bounds the linearization, not the solver
    assert dy[-1] == pytest.approx(static_ender_dy(250.0, 250.0), rel=0.05)
    assert dy[-1] > 0.0  # pushed towards +y by the inertial force +5·m


def test_static_offset_scales_as_one_over_stiffness(paper, e2i1_run):
    stiff = paper["E2-I1"].with_value("joint[0].stiffness", 500.0).with_value(
        "joint[1].stiffness", 500.0
    )
    r = stiff.simulate(output="ender")
    ratio = e2i1_run["ender_dy"][-1] / r["ender_dy"][-1]
    assert ratio == pytest.approx(2.0, rel=0.05)
    assert r["ender_dy"][-1] == pytest.approx(static_ender_dy(500.0, 500.0), rel=0.05)


def test_energy_balance_closes(e2i1_run):
    # T + V − W − D residual: integration error only (rtol 1e-9), against the spring energy
    scale = np.max(np.abs(e2i1_run["spring_energy"]))
    assert np.max(np.abs(e2i1_run["energy_residual"])) < 1e-6 * scale


def test_modes_have_the_documented_fields(paper):
    modes = paper["E2-I1"].modes()["modes"]
    assert len(modes) == 2
    for m in modes:
        assert set(m) == {"frequency_hz", "damped_frequency_hz", "damping_ratio", "shape"}
        assert len(m["shape"]) == 2 and math.isclose(np.linalg.norm(m["shape"]), 1.0)
        assert 0.0 < m["damping_ratio"] < 1.0  # both modes of the paper's arm oscillate
        # ω_d = ω·sqrt(1 − ζ²) holds for a single mode with proportional damping only;
        # the friction damping here is not proportional, so only ω_d < ω is a law
        assert m["damped_frequency_hz"] < m["frequency_hz"]
    assert modes[0]["frequency_hz"] < modes[1]["frequency_hz"]
    # no capture: the captured modes are the modes
    assert paper["E2-I1"].modes_captured() == modes
    assert "modes_captured" not in paper["E2-I1"].modes()


def test_a_captured_target_lowers_every_natural_frequency(paper):
    s = paper["E1-I3"]
    free, captured = s.modes()["modes"], s.modes_captured()
    assert s.modes()["modes_captured"] == captured
    assert len(free) == len(captured) == 2
    # added mass at the tip, same stiffness: each eigenvalue of M⁻¹K decreases (Rayleigh)
    for f, c in zip(free, captured):
        assert c["frequency_hz"] < f["frequency_hz"]


# --- the GIL -----------------------------------------------------------------------------


def test_two_threads_simulate_concurrently_and_agree_with_serial_runs(paper):
    cases = [paper["E2-I1"], paper["E1-I3"], paper["E5-I1"], paper["E3-I2"]] * 2
    serial = [s.simulate(output="ender")["ender_dy"] for s in cases]
    with ThreadPoolExecutor(max_workers=2) as pool:
        parallel = list(pool.map(lambda s: s.simulate(output="ender")["ender_dy"], cases))
    for a, b in zip(serial, parallel):
        np.testing.assert_array_equal(a, b)  # deterministic: bit-identical


def test_python_threads_run_while_a_simulation_runs(paper):
    # a long run (about 0.3 s here): E3-I2 over 600 s, sampled at 100 Hz
    s = paper["E3-I2"].with_value("duration", 600.0).with_value("output_rate", 100.0)
    done = threading.Event()
    failure = []

    def run():
        try:
            s.simulate(output="ender")
        except BaseException as e:  # noqa: BLE001 - reported below
            failure.append(e)
        done.set()

    worker = threading.Thread(target=run)
    start = last = time.perf_counter()
    gaps = []
    worker.start()
    while not done.is_set():
        time.sleep(0.001)
        now = time.perf_counter()
        gaps.append(now - last)
        last = now
    worker.join()
    elapsed = time.perf_counter() - start
    assert not failure
    # with the GIL held, this loop would stop for the whole run: one gap ≈ elapsed
    assert elapsed > 0.05, "the run is too short to tell"
    assert max(gaps) < 0.5 * elapsed


def test_ctrl_c_stops_a_run_with_keyboard_interrupt(paper):
    # a run of about 1 s, interrupted after 50 ms as by Ctrl-C (SIGINT to the main thread)
    s = paper["E3-I2"].with_value("duration", 3000.0).with_value("output_rate", 10.0)
    timer = threading.Timer(0.05, _thread.interrupt_main)
    start = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            s.simulate(output="ender")
    finally:
        timer.cancel()
    assert time.perf_counter() - start < 0.5


# --- the free-floating base ----------------------------------------------------------------

FREE = """
name = "free"
duration = 0.5
output_rate = 200.0
[initial]
angles = [0.3, -0.5]
rates = [1.5, -2.0]
[base]
free = true
mass = 12.0
inertia = 0.3
mount = [0.15, 0.04]
velocity = [0.2, -0.1]
rate = 0.4
"""


def test_a_free_base_conserves_the_momentum_it_reports():
    s = spacearm.loads(FREE)
    assert s.is_free and not spacearm.paper_scenarios()["E1-I1"].is_free
    r = s.simulate()
    for name in ("momentum_x", "momentum_y", "angular_momentum"):
        assert np.ptp(r[name]) < 1e-9 * max(1.0, np.max(np.abs(r[name])))
    # Scenario.momentum at the last sample equals the columns
    k = len(r) - 1
    p = s.momentum(
        [r["theta1"][k], r["theta2"][k]],
        [r["theta1_dot"][k], r["theta2_dot"][k]],
        base={
            "position": (r["base_x"][k], r["base_y"][k]),
            "angle": r["base_angle"][k],
            "velocity": (r["base_vx"][k], r["base_vy"][k]),
            "rate": r["base_rate"][k],
        },
    )
    assert p["linear"] == pytest.approx((r["momentum_x"][k], r["momentum_y"][k]), abs=1e-14)
    assert p["angular"] == pytest.approx(r["angular_momentum"][k], abs=1e-14)
    with pytest.raises(KeyError):
        s.momentum([0.0, 0.0], [0.0, 0.0], base={"spin": 1.0})
    with pytest.raises(ValueError):
        s.momentum([0.0], [0.0])


def test_the_generalized_jacobian_gives_the_ender_velocity_at_zero_momentum():
    s = spacearm.loads(FREE)
    angles, rates = [0.3, -0.5], np.array([1.5, -2.0])
    j = s.generalized_jacobian(angles)
    assert j.shape == (3, 2)
    # choose the base velocity that zeroes the momentum (momentum is linear in the velocities)
    def mom(vb):
        p = s.momentum(angles, list(rates), base={"velocity": (vb[0], vb[1]), "rate": vb[2]})
        return np.array([p["linear"][0], p["linear"][1], p["angular"]])
    m0 = mom(np.zeros(3))
    cols = np.column_stack([mom(e) - m0 for e in np.eye(3)])
    vb = np.linalg.solve(cols, -m0)
    assert np.max(np.abs(mom(vb))) < 1e-12
    # the ender's world velocity from a free simulation started there: 4th-order one-sided
    # differences of its position (as tests/free_base_laws.rs does)
    vx, vy, w = (float(x) for x in vb)
    text = FREE.replace("velocity = [0.2, -0.1]", f"velocity = [{vx!r}, {vy!r}]").replace(
        "rate = 0.4", f"rate = {w!r}"
    )
    h = 1e-5
    text = text.replace("duration = 0.5", f"duration = {4 * h!r}").replace(
        "output_rate = 200.0", f"output_rate = {1 / h!r}"
    )
    text += "\n[solver]\nrtol = 1e-14\natol = 1e-16\n"
    r = spacearm.loads(text).simulate()
    assert len(r) == 5
    # ender world position from the base and the joint angles (paper arm: l = 0.15)
    def ender(k):
        a1 = r["base_angle"][k] + r["theta1"][k]
        a2 = a1 + r["theta2"][k]
        return np.array([
            r["base_x"][k] + 0.15 * (math.cos(a1) + math.cos(a2)),
            r["base_y"][k] + 0.15 * (math.sin(a1) + math.sin(a2)),
        ])
    p = [ender(k) for k in range(5)]
    fd = (-25 * p[0] + 48 * p[1] - 36 * p[2] + 16 * p[3] - 3 * p[4]) / (12 * h)
    assert fd == pytest.approx(j[:2] @ rates, abs=1e-8)
    with pytest.raises(ValueError):
        spacearm.paper_scenarios()["E1-I1"].generalized_jacobian([0.0, 0.0])


def test_the_free_base_example_in_docs_python_md_runs(capsys, monkeypatch):
    text = DOCS.read_text()
    example = text.split("### The free-floating base", 1)[1].split("```python\n", 1)[1]
    example = example.split("```", 1)[0]
    monkeypatch.chdir(REPO)
    exec(compile(example, str(DOCS), "exec"), {})
    out = capsys.readouterr().out.splitlines()
    p0, p1 = (float(x) for x in out[0].split())
    assert p1 - p0 == pytest.approx(20.0, rel=1e-9)  # the pulse (0, 100) N for 0.2 s
    assert out[1].startswith("[")
