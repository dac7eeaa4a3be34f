#!/usr/bin/env python3
"""Reference data for spacearm's inputs that move the arm: joint drives, a measured base motion,
half-sine and tabulated ender loads (and half-sine thrusters on a free base), with Pinocchio.

Writes (relative to the repository root):

  crates/spacearm/tests/data/pinocchio_input_dynamics.json
      Single-instant samples: a scenario (TOML text and its table files) with random drives
      (PD on a constant target or a quintic profile, saturated or not; torque tables), a random
      measured base motion (2 to 15 rows: the line, the parabola and not-a-knot splines) and
      random pulses and load tables, a time and a state; the inputs at that time (base motion,
      ender load, drive torques) and the joint accelerations. Prescribed and free bases. Then
      40 samples with joint states: two-mass joints (the drive on the motor) and LuGre
      friction at random motor angles, rates and bristle deflections, with θ̈_m and ż.
  crates/spacearm/tests/data/pinocchio_input_trajectories.json
      Reference trajectories (scipy DOP853, rtol 1e-12, atol 1e-14, piecewise between events).

The input laws are written here from the scenario format (docs/scenario.md, issue 12), not
from spacearm's code: the quintic, the PD law and its clip, linear tables zero outside
[first, last), the half-sine pulse, and SciPy's ``CubicSpline`` (not-a-knot, its default) for
the base motion. Pinocchio gives the rigid-body dynamics (``generate_reference.Arm`` for the
prescribed base, the base's motion entering as the prescribed RZ joint and a uniform field
−a_W; ``generate_free_base.FreeArm`` for the free base, PX–PY–RZ joints), the drives entering
as joint torques. The script parses each scenario's TOML and table text back and simulates what
it parsed. Cross-checks (the script aborts if one fails): the quintic's rate is its derivative,
the spline reproduces its knots, the plastic capture on a moving base matches docs/model.md §6's
formula, the saturation of the `saturates` cases is active on part of the run and inactive on
the rest, and Pinocchio's ABA gives the same accelerations.

Run through ``tools/pinocchio/run.sh`` (``run.sh inputs`` runs this script alone).
"""

from __future__ import annotations

import math
import sys
import tomllib
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

sys.path.insert(0, str(Path(__file__).resolve().parent))
import generate_free_base as free  # noqa: E402  (the free base's Pinocchio model)
import generate_reference as ref  # noqa: E402  (the prescribed base's model, force laws)
import refdata as rd  # noqa: E402  (scenario text, provenance, JSON files)

SEED = 20261215
GENERATOR = "generate_inputs.py"
N_RANDOM_PER_SIZE = 30
N_JOINT_STATE_PER_SIZE = 10
DYNAMICS_PATH = rd.DATA_DIR / "pinocchio_input_dynamics.json"
TRAJECTORIES_PATH = rd.DATA_DIR / "pinocchio_input_trajectories.json"
RTOL, ATOL = 1e-12, 1e-14
EPS = 1e-12


# --------------------------------------------------------------------------
# Input laws (from the scenario format)
# --------------------------------------------------------------------------


def quintic(p, t):
    """(θ_ref, θ̇_ref): from + (to − from)(10s³ − 15s⁴ + 6s⁵), s = clamp((t − start)/duration, 0, 1)."""
    s = min(max((t - p["start"]) / p["duration"], 0.0), 1.0)
    delta = p["to"] - p["from"]
    shape = 10.0 * s**3 - 15.0 * s**4 + 6.0 * s**5
    rate = (30.0 * s**2 - 60.0 * s**3 + 30.0 * s**4) / p["duration"]
    return p["from"] + delta * shape, delta * rate


def linear(times, values, t, inside):
    """Linear between the points, zero outside [first, last); on/off and the segment by `inside`.

    spacearm's last row (at `duration`) takes `inside` in the last piece, so a table ending
    exactly at `duration` is on there (docs/scenario.md); no case here ends at `duration`.
    """
    if inside < times[0] or inside >= times[-1]:
        return 0.0
    j = min(int(np.searchsorted(times, inside, side="right")) - 1, len(times) - 2)
    w = (t - times[j]) / (times[j + 1] - times[j])
    return (1.0 - w) * values[j] + w * values[j + 1]


def pd_unclipped(d, t, q, v):
    r, dr = (d["target"], 0.0) if "target" in d else quintic(d["profile"], t)
    return d["kp"] * (r - q) + d.get("kd", 0.0) * (dr - v)


def drive_torque(d, t, inside, q, v):
    """τ_drive of one joint's drive (0 without one)."""
    if d is None:
        return 0.0
    if d["model"] == "table":
        return linear(d["times"], d["torques"], t, inside)
    tau = pd_unclipped(d, t, q, v)
    m = d.get("max_torque")
    return tau if m is None else min(max(tau, -m), m)


def drive_torques(joints, t, inside, theta, theta_dot):
    return np.array([drive_torque(j.get("drive"), t, inside, theta[i], theta_dot[i]) for i, j in enumerate(joints)])


def drive_power(sc, t, inside, theta, theta_dot):
    """θ̇ᵀ τ_drive: the power the drives put into the arm."""
    return float(theta_dot @ drive_torques(sc["joints"], t, inside, theta, theta_dot))


def saturated(joints, t, theta, theta_dot):
    """Per joint: True when its PD drive's torque is clipped."""
    out = []
    for i, j in enumerate(joints):
        d = j.get("drive")
        ok = d is not None and d["model"] == "pd" and d.get("max_torque") is not None
        out.append(bool(ok and abs(pd_unclipped(d, t, theta[i], theta_dot[i])) > d["max_torque"]))
    return out


def pulse_factor(ld, t, inside):
    """On [start, start + duration) by `inside`: 1 (rectangle) or sin(π(t − start)/duration)."""
    if not (ld["start"] <= inside < ld["start"] + ld["duration"]):
        return 0.0
    if ld.get("shape", "rectangle") == "half-sine":
        return math.sin(math.pi * (t - ld["start"]) / ld["duration"])
    return 1.0


def load_sum(loads, t, inside):
    """(F world, M_z) of the pulses and tables of `loads`."""
    f, mz = np.zeros(2), 0.0
    for ld in loads:
        if "table" in ld:
            tab = ld["table"]
            f += [linear(tab["t"], tab[c], t, inside) for c in ("fx", "fy")]
            mz += linear(tab["t"], tab["mz"], t, inside)
        else:
            k = pulse_factor(ld, t, inside)
            f += k * np.asarray(ld["force"], dtype=float)
            mz += k * float(ld["moment"])
    return f, mz


class Motion:
    """A measured base motion: SciPy's CubicSpline (not-a-knot, the default) through each column."""

    def __init__(self, table):
        self.t = np.asarray(table["t"])
        self.splines = [CubicSpline(self.t, np.asarray(table[c])) for c in ("x", "y", "angle")]
        for s, c in zip(self.splines, ("x", "y", "angle")):
            ref.check_close(f"spline through the {c} knots", s(self.t), table[c], rtol=1e-13, atol=1e-13)

    def state(self, t):
        """{angle, rate, alpha, acceleration, velocity, position} at t."""
        (x, y, a) = [[float(s(t, k)) for k in range(3)] for s in self.splines]
        return {"angle": a[0], "rate": a[1], "alpha": a[2], "acceleration": [x[2], y[2]],
                "velocity": [x[1], y[1]], "position": [x[0], y[0]]}


def prescribed_base(sc, t):
    """The prescribed base at t: the measured motion, or a constant acceleration (no rotation)."""
    if sc["motion"] is not None:
        return sc["motion"].state(t)
    v0, a = sc["base"]["velocity"], sc["base"]["acceleration"]
    return {"angle": 0.0, "rate": 0.0, "alpha": 0.0, "acceleration": list(a),
            "velocity": [v0[0] + a[0] * t, v0[1] + a[1] * t],
            "position": [v0[0] * t + 0.5 * a[0] * t * t, v0[1] * t + 0.5 * a[1] * t * t]}


# --------------------------------------------------------------------------
# Joint states: two-mass joints (Spong) and LuGre bristles (from the scenario format)
# --------------------------------------------------------------------------


def friction_law(fr, v, z=0.0):
    """(f, ż): the friction torque magnitude of any `[joint.friction]` law at rate v (the joint
    feels −f), and LuGre's bristle rate (0 for the laws without a state)."""
    model = fr.get("model", "stribeck-tanh")
    if model == "stribeck-tanh":
        return ref.friction_force(fr, v), 0.0
    if model == "none":
        return 0.0, 0.0
    if model == "viscous-coulomb":
        return fr.get("viscous", 0.0) * v + fr.get("coulomb", 0.0) * math.tanh(v / fr.get("smoothing", 1e-3)), 0.0
    assert model == "lugre", model
    fc, fs, vs = fr["coulomb"], fr["static_friction"], fr["stribeck_velocity"]
    g = fc + (fs - fc) * math.exp(-((v / vs) ** 2))
    zdot = v - fr["sigma0"] * abs(v) * z / g
    return fr["sigma0"] * z + fr.get("sigma1", 0.0) * zdot + fr.get("viscous", 0.0) * v, zdot


def has_states(sc):
    return any(j.get("motor") is not None or j["friction"].get("model") == "lugre" for j in sc["joints"])


def split_states(sc, x):
    """The joint states (θ_m, θ̇_m, z) from the extra part x of the state vector (3N entries;
    θ_m = rest_angle, θ̇_m = 0 at a joint without a motor; z = 0 without LuGre)."""
    n = len(sc["joints"])
    if len(x) == 0:
        return np.array([float(j["rest_angle"]) for j in sc["joints"]]), np.zeros(n), np.zeros(n)
    return x[:n], x[n : 2 * n], x[2 * n : 3 * n]


def joint_forces(sc, t, inside, theta, theta_dot, x):
    """(τ on the links, d/dt of x, τ_drive, τ_motor_friction): springs k(θ_m − θ) (θ_m the
    rest angle without a motor), the link friction, a drive on the link or on the motor
    (reading θ_m, θ̇_m), and J_m θ̈_m = τ_drive − k(θ_m − θ) − f_m(θ̇_m)."""
    th_m, thd_m, z = split_states(sc, x)
    n = len(sc["joints"])
    tau, drive, motor_fric = np.zeros(n), np.zeros(n), np.zeros(n)
    dx = np.zeros(3 * n) if len(x) else np.zeros(0)
    for i, j in enumerate(sc["joints"]):
        k = float(j["stiffness"])
        f, zdot = friction_law(j["friction"], theta_dot[i], z[i])
        m = j.get("motor")
        reads = (th_m[i], thd_m[i]) if m is not None else (theta[i], theta_dot[i])
        drive[i] = drive_torque(j.get("drive"), t, inside, *reads)
        tau[i] = k * (th_m[i] - theta[i]) - f + (0.0 if m is not None else drive[i])
        if len(x):
            dx[2 * n + i] = zdot
        if m is not None:
            fm = friction_law(m["friction"], thd_m[i])[0] if m.get("friction") is not None else 0.0
            motor_fric[i] = -fm
            dx[i] = thd_m[i]
            dx[n + i] = (drive[i] - k * (th_m[i] - theta[i]) - fm) / float(m["inertia"])
    return tau, dx, drive, motor_fric


# --------------------------------------------------------------------------
# Tables as CSV text, and scenarios as TOML text, both read back
# --------------------------------------------------------------------------


def csv_text(comment, columns, data):
    lines = [f"# {comment}", ", ".join(columns)]
    lines += [", ".join(repr(float(data[c][k])) for c in columns) for k in range(len(data[columns[0]]))]
    return "\n".join(lines) + "\n"


def parse_csv(text):
    """The columns of a table file by name (comments and blank lines skipped)."""
    rows = [l for l in text.splitlines() if l.strip() and not l.lstrip().startswith("#")]
    names = [c.strip() for c in rows[0].split(",")]
    vals = [[float(x) for x in r.split(",")] for r in rows[1:]]
    return {c: [r[i] for r in vals] for i, c in enumerate(names)}


def scenario_toml(sc):
    """A scenario dict as spacearm scenario text (the free base through generate_free_base)."""
    if sc["base"].get("free"):
        return free.scenario_toml(sc)
    out = rd.toml_head(sc) + rd.toml_arm(sc) + rd.toml_initial(sc)
    b = sc["base"]
    if "motion" in b:
        out += ["", "[base.motion]", f'file = "{b["motion"]["file"]}"']
    else:
        out += ["", "[base]", f"velocity = {rd.fmt_vec(b['velocity'])}", f"acceleration = {rd.fmt_vec(b['acceleration'])}"]
    out += rd.toml_loads("load", sc.get("load", [])) + rd.toml_captures(sc.get("capture", []))
    return rd.toml_text(out)


def read_drive(d):
    if d is None:
        return None
    d = dict(d)
    if "profile" in d:
        d["profile"] = dict(d["profile"])
        assert d["profile"].get("shape", "quintic") == "quintic"
    return d


def load_scenario(text, tables):
    """Parse the TOML text and its table files (what is simulated is exactly what is written)."""
    sc = tomllib.loads(text)
    joints = [{**j, "drive": read_drive(j.get("drive"))} for j in sc["joint"]]
    assert all(j["friction"]["model"] in ("stribeck-tanh", "lugre") for j in joints)
    assert all(j["friction"]["model"] != "lugre" or "motor" not in j for j in joints)
    loads = []
    for ld in sc.get("load", []):
        ld = dict(ld)
        if "file" in ld:
            ld["table"] = parse_csv(tables[ld.pop("file")])
        loads.append(ld)
    base = sc.get("base", {})
    motion = base.get("motion")
    out = {
        "name": sc["name"], "duration": float(sc["duration"]), "output_rate": float(sc["output_rate"]),
        "links": sc["link"], "joints": joints,
        "theta": np.array(sc["initial"]["angles"], dtype=float),
        "theta_dot": np.array(sc["initial"]["rates"], dtype=float),
        "initial": sc["initial"],
        "loads": loads, "captures": sorted(sc.get("capture", []), key=lambda c: c["time"]),
        "motion": None if motion is None else Motion(parse_csv(tables[motion["file"]])),
        "free": bool(base.get("free", False)),
    }
    if out["free"]:
        out["base"] = {"mass": float(base["mass"]), "inertia": float(base["inertia"]),
                       "mount": [float(x) for x in base.get("mount", [0.0, 0.0])],
                       "velocity": [float(x) for x in base.get("velocity", [0.0, 0.0])],
                       "rate": float(base.get("rate", 0.0)), "attitude": base.get("attitude")}
        out["base_loads"] = base.get("load", [])
    else:
        out["base"] = {"velocity": base.get("velocity", [0.0, 0.0]), "acceleration": base.get("acceleration", [0.0, 0.0])}
        out["base_loads"] = []
    return out


# --------------------------------------------------------------------------
# Dynamics with the inputs, at one instant
# --------------------------------------------------------------------------


def arm_torques(sc, t, inside, theta, theta_dot, x=()):
    """Springs, friction and drives on the joints (x: the joint states, empty without any)."""
    j = sc["joints"]
    if len(x) or has_states(sc):
        return joint_forces(sc, t, inside, theta, theta_dot, x)[0]
    return ref.tau_spring(j, theta) + ref.tau_friction(j, theta_dot) + drive_torques(j, t, inside, theta, theta_dot)


def prescribed_qdd(sc, arm, t, inside, theta, theta_dot, check=False, x=()):
    b = prescribed_base(sc, t)
    f, mz = load_sum(sc["loads"], t, inside)
    mass, bias = arm.dynamics(b["angle"], b["rate"], b["alpha"], b["acceleration"], theta, theta_dot)
    tau = arm_torques(sc, t, inside, theta, theta_dot, x) + arm.tau_load(b["angle"], theta, f, mz)
    qdd = np.linalg.solve(mass, tau - bias)
    if check:
        aba = arm.aba_qdd(b["angle"], b["rate"], b["alpha"], b["acceleration"], theta, theta_dot, tau)
        ref.check_close("qdd vs aba", qdd, aba, rtol=1e-9)
    return qdd, b, f, mz


def free_forces(sc, t, inside):
    f, mz = load_sum(sc["loads"], t, inside)
    fb, mb = load_sum(sc["base_loads"], t, inside)
    return {"force": f, "moment": mz, "base_force": fb, "base_moment": mb}


def free_qdd(sc, arm, t, inside, q, v, check=False, x=()):
    forces = free_forces(sc, t, inside)
    tau = arm.tau_external(q, v, forces)
    tau[3:] += arm_torques(sc, t, inside, q[3:], v[3:], x)
    qdd = np.linalg.solve(arm.mass_matrix(q), tau - arm.bias(q, v))
    if check:
        ref.check_close("free qdd vs aba", qdd, arm.aba(q, v, tau), rtol=1e-9)
    return qdd, forces


# --------------------------------------------------------------------------
# Output 1: single-instant samples
# --------------------------------------------------------------------------


def random_arm(rng, n):
    u = rng.uniform
    links, joints = [], []
    for _ in range(n):
        length = u(0.05, 0.5)
        links.append({"length": length, "com": u(0.2, 0.8) * length, "mass": u(0.5, 5.0), "inertia": u(0.005, 0.1)})
        joints.append({
            "stiffness": 0.0 if u() < 0.25 else u(50.0, 500.0),
            "rest_angle": u(-math.pi, math.pi),
            "friction": {"viscous": u(0.0, 2.0), "coulomb": u(0.0, 2.0), "stribeck": u(0.0, 2.0),
                         "coulomb_sharpness": u(0.5, 5.0), "stribeck_sharpness": u(0.5, 5.0)},
        })
    return links, joints


def random_times(rng, lo, hi, k):
    """k strictly increasing times from lo to hi (spacing at least 1/4 of the mean)."""
    gaps = rng.uniform(0.25, 1.0, k - 1)
    return list(lo + (hi - lo) * np.concatenate(([0.0], np.cumsum(gaps))) / np.sum(gaps))


def random_drive(rng, t, q, v):
    u = rng.uniform
    kind = rng.choice(["target", "quintic", "table", "none"], p=[0.3, 0.35, 0.2, 0.15])
    if kind == "none":
        return None
    if kind == "table":
        k = int(rng.integers(2, 8))
        lo = u(-0.5, 1.5)
        return {"model": "table", "times": random_times(rng, lo, lo + u(0.2, 1.5), k),
                "torques": list(u(-20.0, 20.0, k))}
    d = {"model": "pd", "kp": u(0.0, 500.0), "kd": u(0.0, 30.0)}
    if kind == "target":
        d["target"] = u(-math.pi, math.pi)
    else:
        d["profile"] = {"from": u(-math.pi, math.pi), "to": u(-math.pi, math.pi), "start": u(0.0, 1.5),
                        "duration": u(0.2, 2.0)}
    if u() < 0.7:
        # saturated when the factor is below 1
        d["max_torque"] = max(abs(pd_unclipped(d, t, q, v)), 1e-3) * u(0.2, 2.0)
    return d


def random_loads(rng):
    u = rng.uniform
    loads, tables = [], {}
    for i in range(int(rng.integers(0, 4))):
        if u() < 0.35:
            k = int(rng.integers(2, 9))
            lo = u(-0.5, 1.5)
            name = f"force{i}.csv"
            tables[name] = csv_text("a measured ender load", ["t", "fx", "fy", "mz"], {
                "t": random_times(rng, lo, lo + u(0.2, 1.5), k), "fx": u(-100.0, 100.0, k),
                "fy": u(-100.0, 100.0, k), "mz": u(-10.0, 10.0, k)})
            loads.append({"file": name})
        else:
            loads.append({"start": u(0.0, 1.8), "duration": u(0.05, 0.6), "force": list(u(-100.0, 100.0, 2)),
                          "moment": u(-10.0, 10.0), "shape": str(rng.choice(["rectangle", "half-sine"]))})
    return loads, tables


def random_motion(rng, duration):
    """A base motion table covering [0, duration]: smooth columns with a little noise, 2–15 rows."""
    u = rng.uniform
    k = int(rng.choice([2, 3, 4, 5, 8, 15]))
    t = np.array(random_times(rng, -u(0.0, 0.3), duration + u(0.0, 0.3), k))
    col = lambda amp: (u(-amp, amp) + u(-amp, amp) * t + amp * np.sin(u(0.5, 6.0) * t + u(0.0, 6.0))  # noqa: E731
                       + 0.01 * amp * rng.standard_normal(k))
    return csv_text("a measured base motion", ["t", "x", "y", "angle"],
                    {"t": t, "x": col(0.5), "y": col(0.5), "angle": col(1.0)})


def event_times(sc):
    """Every time where an input switches or an interpolant's knot lies."""
    ev = set()
    for ld in sc["loads"] + sc["base_loads"]:
        ev |= set(ld["table"]["t"]) if "table" in ld else {ld["start"], ld["start"] + ld["duration"]}
    for j in sc["joints"]:
        d = j["drive"]
        if d is not None and d["model"] == "table":
            ev |= set(d["times"])
        elif d is not None and "profile" in d:
            ev |= {d["profile"]["start"], d["profile"]["start"] + d["profile"]["duration"]}
    if sc["motion"] is not None:
        ev |= set(sc["motion"].t)
    ev |= {c["time"] for c in sc["captures"]}
    return ev


def random_scenario(rng, n, free_base):
    """A scenario dict with random drives, loads and (prescribed) base motion or (free) base."""
    u = rng.uniform
    links, joints = random_arm(rng, n)
    sc = {"name": f"sample-{n}r", "duration": 2.0, "output_rate": 100.0, "links": links, "joints": joints,
          "initial": {"angles": [0.0] * n, "rates": [0.0] * n}}
    sc["load"], sc["tables"] = random_loads(rng)
    if free_base:
        sc["base"] = {"free": True, "mass": math.exp(u(math.log(1.0), math.log(200.0))),
                      "inertia": math.exp(u(math.log(0.05), math.log(20.0))),
                      "mount": list(u(-0.5, 0.5, 2)), "velocity": [0.0, 0.0], "rate": 0.0,
                      "attitude": {"kp": u(0.0, 200.0), "kd": u(0.0, 20.0), "target": u(-math.pi, math.pi)},
                      "load": [{"start": u(0.0, 1.8), "duration": u(0.05, 0.6), "force": list(u(-50.0, 50.0, 2)),
                                "moment": u(-10.0, 10.0), "shape": str(rng.choice(["rectangle", "half-sine"]))}
                               for _ in range(int(rng.integers(0, 3)))]}
    elif u() < 0.8:
        sc["tables"]["telemetry.csv"] = random_motion(rng, sc["duration"])
        sc["base"] = {"motion": {"file": "telemetry.csv"}}
    else:
        sc["base"] = {"velocity": list(u(-1.0, 1.0, 2)), "acceleration": list(u(-10.0, 10.0, 2))}
    return sc


def with_drives(rng, sc, t, theta, theta_dot):
    for i, j in enumerate(sc["joints"]):
        j["drive"] = random_drive(rng, t, theta[i], theta_dot[i])
        if j["drive"] is None and j["stiffness"] == 0.0:
            j["stiffness"] = 100.0  # a joint without a drive needs a spring
    return sc


def far_from_events(sc, t):
    """True when t is at least 1e-4 s from every event (on/off is then unambiguous)."""
    return all(abs(e - t) > 1e-4 for e in event_times(sc))


def random_case(rng, n, free_base, q, v):
    """(scenario dict, its TOML, what it parses to, t): drives whose saturation is set against
    their torque at the time t and state (q, v), t away from every event."""
    while True:
        t = rng.uniform(0.01, 1.99)
        sc_dict = with_drives(rng, random_scenario(rng, n, free_base), t, q, v)
        text = scenario_toml(sc_dict)
        sc = load_scenario(text, sc_dict["tables"])
        if far_from_events(sc, t):
            return sc_dict, text, sc, t


def prescribed_sample(rng, n):
    u = rng.uniform
    theta, theta_dot = u(-math.pi, math.pi, n), u(-3.0, 3.0, n)
    sc_dict, text, sc, t = random_case(rng, n, False, theta, theta_dot)
    arm = ref.Arm(sc["links"])
    qdd, b, f, mz = prescribed_qdd(sc, arm, t, t, theta, theta_dot, check=True)
    return {
        "base": "prescribed", "n": n, "scenario_toml": text, "tables": sc_dict["tables"], "t": t,
        "q": list(theta), "v": list(theta_dot),
        "base_state": {k: b[k] for k in ("angle", "rate", "alpha", "acceleration", "velocity")},
        "force": list(f), "moment": mz,
        "tau_drive": list(drive_torques(sc["joints"], t, t, theta, theta_dot)),
        "saturated": saturated(sc["joints"], t, theta, theta_dot),
        "qdd": list(qdd),
    }


def free_sample(rng, n):
    u = rng.uniform
    q = np.concatenate(([u(-2.0, 2.0), u(-2.0, 2.0), u(-math.pi, math.pi)], u(-math.pi, math.pi, n)))
    v = np.concatenate((u(-1.0, 1.0, 3), u(-3.0, 3.0, n)))
    sc_dict, text, sc, t = random_case(rng, n, True, q[3:], v[3:])
    arm = free.FreeArm(sc["links"], sc["base"])
    qdd, forces = free_qdd(sc, arm, t, t, q, v, check=True)
    return {
        "base": "free", "n": n, "scenario_toml": text, "tables": sc_dict["tables"], "t": t,
        "q": list(q), "v": list(v),
        "origin_position": list(arm.frame_position(q, arm.origin)),
        "origin_velocity": list(arm.frame_velocity(q, v, arm.origin)),
        "force": list(forces["force"]), "moment": forces["moment"],
        "base_force": list(forces["base_force"]), "base_moment": forces["base_moment"],
        "tau_drive": list(drive_torques(sc["joints"], t, t, q[3:], v[3:])),
        "saturated": saturated(sc["joints"], t, q[3:], v[3:]),
        "qdd": list(qdd), "origin_acceleration": list(arm.frame_acceleration(q, v, qdd, arm.origin)),
    }


def random_joint_states(rng, sc_dict, t, theta, theta_dot):
    """Give about half the joints a motor (viscous-coulomb motor friction, the drive moved onto
    it and its clip set against its torque at the motor's state) and about half of the others
    LuGre friction; return the joint states x = (θ_m, θ̇_m, z) (θ_m = rest angle, θ̇_m = 0 at
    a joint without a motor, z = 0 without LuGre)."""
    u = rng.uniform
    n = len(sc_dict["joints"])
    th_m, thd_m, z = theta + u(-0.3, 0.3, n), theta_dot + u(-2.0, 2.0, n), np.zeros(n)
    for i, j in enumerate(sc_dict["joints"]):
        if u() < 0.5:
            j["motor"] = {"inertia": u(0.005, 0.2), "friction": {
                "model": "viscous-coulomb", "viscous": u(0.0, 1.0), "coulomb": u(0.0, 1.0), "smoothing": u(1e-3, 0.1)}}
            if j["stiffness"] == 0.0:
                j["stiffness"] = u(50.0, 500.0)  # the spring is the motor's only path to the link
            d = j["drive"]
            if d is not None and d.get("max_torque") is not None:
                d["max_torque"] = max(abs(pd_unclipped(d, t, th_m[i], thd_m[i])), 1e-3) * u(0.2, 2.0)
            continue
        th_m[i], thd_m[i] = j["rest_angle"], 0.0
        if u() < 0.5:
            fc = u(0.1, 2.0)
            j["friction"] = {"model": "lugre", "sigma0": math.exp(u(math.log(1e2), math.log(1e5))),
                             "sigma1": u(0.0, 10.0), "viscous": u(0.0, 2.0), "coulomb": fc,
                             "static_friction": fc * u(1.0, 2.0), "stribeck_velocity": u(0.01, 0.5)}
            z[i] = u(-1.0, 1.0) * j["friction"]["static_friction"] / j["friction"]["sigma0"]
    return np.concatenate((th_m, thd_m, z))


def joint_state_sample(rng, n, free_base):
    """A single-instant sample with two-mass joints and LuGre friction: the joint states as
    well as (q, v), and θ̈_m, ż, the drive on the motor and the motor's friction as well as q̈."""
    u = rng.uniform
    while True:
        q = np.concatenate(([u(-2.0, 2.0), u(-2.0, 2.0), u(-math.pi, math.pi)], u(-math.pi, math.pi, n)))
        v = np.concatenate((u(-1.0, 1.0, 3), u(-3.0, 3.0, n)))
        theta, theta_dot = q[3:], v[3:]
        sc_dict, _, _, t = random_case(rng, n, free_base, theta, theta_dot)
        x = random_joint_states(rng, sc_dict, t, theta, theta_dot)
        text = scenario_toml(sc_dict)
        sc = load_scenario(text, sc_dict["tables"])
        if has_states(sc) and far_from_events(sc, t):
            break
    _, dx, drive, motor_fric = joint_forces(sc, t, t, theta, theta_dot, x)
    is_motor = np.array([j.get("motor") is not None for j in sc["joints"]])
    reads = (np.where(is_motor, x[:n], theta), np.where(is_motor, x[n : 2 * n], theta_dot))
    out = {"n": n, "scenario_toml": text, "tables": sc_dict["tables"], "t": t,
           "joint_states": {"motor_angles": list(x[:n]), "motor_rates": list(x[n : 2 * n]), "bristle": list(x[2 * n :])},
           "tau_drive": list(np.where(is_motor, 0.0, drive)), "motor_drive": list(np.where(is_motor, drive, 0.0)),
           "tau_motor_friction": list(motor_fric), "motor_qdd": list(dx[n : 2 * n]), "bristle_dot": list(dx[2 * n :]),
           "saturated": saturated(sc["joints"], t, *reads)}
    if free_base:
        arm = free.FreeArm(sc["links"], sc["base"])
        qdd, forces = free_qdd(sc, arm, t, t, q, v, check=True, x=x)
        return {"base": "free", **out, "q": list(q), "v": list(v),
                "origin_position": list(arm.frame_position(q, arm.origin)),
                "origin_velocity": list(arm.frame_velocity(q, v, arm.origin)),
                "force": list(forces["force"]), "moment": forces["moment"],
                "base_force": list(forces["base_force"]), "base_moment": forces["base_moment"],
                "qdd": list(qdd), "origin_acceleration": list(arm.frame_acceleration(q, v, qdd, arm.origin))}
    arm = ref.Arm(sc["links"])
    qdd, b, f, mz = prescribed_qdd(sc, arm, t, t, theta, theta_dot, check=True, x=x)
    return {"base": "prescribed", **out, "q": list(theta), "v": list(theta_dot),
            "base_state": {k: b[k] for k in ("angle", "rate", "alpha", "acceleration", "velocity")},
            "force": list(f), "moment": mz, "qdd": list(qdd)}


def check_quintic():
    """The profile's rate is the derivative of its angle; rest at both ends."""
    p = {"from": 0.3, "to": -1.1, "start": 0.4, "duration": 1.3}
    h = 1e-6
    for t in np.linspace(0.0, 2.0, 41):
        fd = (quintic(p, t + h)[0] - quintic(p, t - h)[0]) / (2 * h)
        ref.check_close("quintic rate", quintic(p, t)[1], fd, atol=1e-8)
    assert quintic(p, 0.4) == (0.3, 0.0) and quintic(p, 1.7) == (-1.1, 0.0)


def make_dynamics(rng):
    check_quintic()
    samples = []
    for n in (2, 3):
        samples += [prescribed_sample(rng, n) for _ in range(N_RANDOM_PER_SIZE)]
    for n in (2, 3):
        samples += [free_sample(rng, n) for _ in range(N_RANDOM_PER_SIZE)]
    # joint states from a stream of their own, so the samples above stay as they were
    states = np.random.default_rng(SEED + 2)
    for free_base in (False, True):
        for n in (2, 3):
            samples += [joint_state_sample(states, n, free_base) for _ in range(N_JOINT_STATE_PER_SIZE)]
    return samples


# --------------------------------------------------------------------------
# Output 2: trajectories
# --------------------------------------------------------------------------


def segments(sc):
    cuts = sorted({0.0, sc["duration"]} | {t for t in event_times(sc) if 0.0 <= t <= sc["duration"]})
    return list(zip(cuts[:-1], cuts[1:]))


def plastic_capture_prescribed(sc, t, theta, theta_dot, before, after, cap):
    """Joint-space momentum through a plastic capture on a prescribed, moving base, from
    Pinocchio's full mass matrix with the base as PX–PY–RZ joints at O moving as prescribed:
    (M⁺ q̇⁺)_arm = (M⁻ q̇⁻)_arm + J_t,armᵀ p_t with the base's rates unchanged."""
    b = prescribed_base(sc, t)
    body = {"mass": 1.0, "inertia": 1.0, "mount": [0.0, 0.0]}  # enters the base rows only
    fa, fb = free.FreeArm(sc["links"], body, before), free.FreeArm(sc["links"], body, after)
    q = np.concatenate((b["position"], [b["angle"]], theta))
    v = np.concatenate((b["velocity"], [b["rate"]], theta_dot))
    l_n = float(sc["links"][-1]["length"])
    jt, _ = fa.point_jacobian(q, fa.last_joint, (l_n + float(cap["offset"]), 0.0))
    p_t = np.array([cap["mass"] * cap["velocity"][0], cap["mass"] * cap["velocity"][1],
                    cap["inertia"] * cap.get("angular_velocity", 0.0)])
    m_minus, m_plus = fa.mass_matrix(q), fb.mass_matrix(q)
    rhs = (m_minus @ v)[3:] + jt[:, 3:].T @ p_t - m_plus[3:, :3] @ v[:3]
    v_plus = np.linalg.solve(m_plus[3:, 3:], rhs)
    # docs/model.md §6: M⁺θ̇⁺ = M⁻θ̇⁻ + J_tᵀ m_t (v_t − v_f) + 1·I_t (ω_t − ω), v_f = v_O + ω ẑ × p_t
    v_f = jt[:2, :3] @ v[:3]
    rel = np.array([cap["mass"] * (cap["velocity"][0] - v_f[0]), cap["mass"] * (cap["velocity"][1] - v_f[1]),
                    cap["inertia"] * (cap.get("angular_velocity", 0.0) - b["rate"])])
    ref.check_close("plastic capture vs model.md §6", m_plus[3:, 3:] @ v_plus,
                    m_minus[3:, 3:] @ theta_dot + jt[:, 3:].T @ rel, atol=1e-12)
    return v_plus


def captured_by(sc, t):
    return [c for c in sc["captures"] if c["time"] <= t + EPS]


def initial_states(sc):
    """x(0) = (θ_m, θ̇_m, z) of a scenario with joint states (empty without)."""
    if not has_states(sc):
        return np.zeros(0)
    ini, js = sc["initial"], sc["joints"]
    motor = [j.get("motor") is not None for j in js]
    th_m = [a if m else float(j["rest_angle"]) for a, m, j in zip(ini.get("motor_angles", sc["theta"]), motor, js)]
    thd_m = [r if m else 0.0 for r, m in zip(ini.get("motor_rates", sc["theta_dot"]), motor)]
    z = [b if j["friction"]["model"] == "lugre" else 0.0 for b, j in zip(ini.get("bristle", [0.0] * len(js)), js)]
    return np.array(th_m + thd_m + z, dtype=float)


def power_and_states(sc, t, inside, theta, theta_dot, x):
    """(the drives' power, ẋ): θ̇ᵀτ_drive, with a motor's rate for a drive on a motor."""
    if not len(x):
        return drive_power(sc, t, inside, theta, theta_dot), np.zeros(0)
    _, dx, drive, _ = joint_forces(sc, t, inside, theta, theta_dot, x)
    rates = [x[len(theta) + i] if j.get("motor") is not None else theta_dot[i] for i, j in enumerate(sc["joints"])]
    return float(np.dot(rates, drive)), dx


def simulate(sc):
    """Integrate piecewise between events; (t, y) at t = k/output_rate. y = (θ, θ̇, W) for a
    prescribed base, (q, q̇, W) in Pinocchio's coordinates for a free one, with
    W = ∫ θ̇ᵀ τ_drive dt the drives' work integrated alongside."""
    n = len(sc["links"])
    k_max = round(sc["duration"] * sc["output_rate"])
    t_out = np.array([k / sc["output_rate"] for k in range(k_max + 1)])
    if sc["free"]:
        b = sc["base"]
        mount = np.array(b["mount"])
        v_c = np.array(b["velocity"]) - b["rate"] * free.perp(mount)
        y = np.concatenate(([-mount[0], -mount[1], 0.0], sc["theta"], [v_c[0], v_c[1], b["rate"]], sc["theta_dot"]))
    else:
        y = np.concatenate((sc["theta"], sc["theta_dot"]))
    dof = len(y) // 2
    nx = len(initial_states(sc))
    y = np.concatenate((y, initial_states(sc), [0.0]))
    ts, ys = [], []
    segs = segments(sc)
    for idx, (ta, tb) in enumerate(segs):
        for cap in [c for c in sc["captures"] if abs(c["time"] - ta) < EPS and "velocity" in c]:
            assert not sc["free"], "plastic captures on a free base: generate_free_base.py"
            before = [c for c in sc["captures"] if c["time"] < ta - EPS]
            y[n : 2 * n] = plastic_capture_prescribed(sc, ta, y[:n], y[n : 2 * n], before, captured_by(sc, ta), cap)
        inside = 0.5 * (ta + tb)
        if sc["free"]:
            arm = free.FreeArm(sc["links"], sc["base"], captured_by(sc, ta))

            def rhs(t, yy, arm=arm, inside=inside):
                q, v, x = yy[:dof], yy[dof : 2 * dof], yy[2 * dof : 2 * dof + nx]
                power, dx = power_and_states(sc, t, inside, q[3:], v[3:], x)
                return np.concatenate((v, free_qdd(sc, arm, t, inside, q, v, x=x)[0], dx, [power]))
        else:
            arm = ref.Arm(sc["links"], captured_by(sc, ta))

            def rhs(t, yy, arm=arm, inside=inside):
                th, thd, x = yy[:n], yy[n : 2 * n], yy[2 * n : 2 * n + nx]
                power, dx = power_and_states(sc, t, inside, th, thd, x)
                return np.concatenate((thd, prescribed_qdd(sc, arm, t, inside, th, thd, x=x)[0], dx, [power]))

        last = idx == len(segs) - 1
        mask = (t_out >= ta - EPS) & ((t_out < tb - EPS) | (last & (t_out <= tb + EPS)))
        t_piece = t_out[mask]
        t_eval = np.unique(np.append(np.clip(t_piece, ta, tb), tb))
        sol = solve_ivp(rhs, (ta, tb), y, method="DOP853", rtol=RTOL, atol=ATOL, t_eval=t_eval)
        if not sol.success:
            raise RuntimeError(f"{sc['name']}: integration failed on [{ta}, {tb}]: {sol.message}")
        ts.append(t_piece)
        ys.append(sol.y.T[: len(t_piece)])
        y = sol.y[:, -1].copy()
    t_all, y_all = np.concatenate(ts), np.concatenate(ys)
    assert len(t_all) == k_max + 1 and np.array_equal(t_all, t_out)
    return t_all, y_all


def trajectory_record(sc_dict):
    text = scenario_toml(sc_dict)
    sc = load_scenario(text, sc_dict["tables"])
    n = len(sc["links"])
    t, y = simulate(sc)
    rec = {"name": sc["name"], "scenario_toml": text, "tables": sc_dict["tables"], "t": list(t)}
    off = 3 if sc["free"] else 0
    dof = n + off
    theta, theta_dot = y[:, off:dof], y[:, dof + off : 2 * dof]
    rec["theta"] = theta.tolist()
    rec["theta_dot"] = theta_dot.tolist()
    rec["work_drive"] = list(y[:, -1])
    xs = y[:, 2 * dof : -1]
    def reads(k):
        """What the drives read at sample k: the motor's angle and rate where there is one."""
        if not has_states(sc):
            return theta[k], theta_dot[k]
        th_m, thd_m, _ = split_states(sc, xs[k])
        motor = np.array([j.get("motor") is not None for j in sc["joints"]])
        return np.where(motor, th_m, theta[k]), np.where(motor, thd_m, theta_dot[k])

    sat = np.array([saturated(sc["joints"], tk, *reads(k)) for k, tk in enumerate(t)])
    rec["saturated_fraction"] = list(np.mean(sat, axis=0))
    # the output row at each sample: one instant, every source on or off by t itself (a
    # sample at an event belongs to the piece that starts there)
    cols = {}
    for k, tk in enumerate(t):
        f, mz = load_sum(sc["loads"], tk, tk)
        row = {"load_fx": f[0], "load_fy": f[1], "load_mz": mz}
        if sc["free"]:
            arm = free.FreeArm(sc["links"], sc["base"], captured_by(sc, tk))
            q, v = y[k, :dof], y[k, dof : 2 * dof]
            p_o, p_e = arm.frame_position(q, arm.origin), arm.frame_position(q, arm.ender)
            v_o = arm.frame_velocity(q, v, arm.origin)
            qdd = free_qdd(sc, arm, tk, tk, q, v, x=xs[k])[0]
            row.update(base_x=p_o[0], base_y=p_o[1], base_angle=q[2], base_rate=v[2], base_vx=v_o[0],
                       base_vy=v_o[1], ender_x=p_e[0], ender_y=p_e[1])
            theta_ddot = qdd[3:]
        else:
            b = prescribed_base(sc, tk)
            dx, dy = ref.Arm(sc["links"]).ender_displacement(theta[k])
            arm = ref.Arm(sc["links"], captured_by(sc, tk))
            theta_ddot = prescribed_qdd(sc, arm, tk, tk, theta[k], theta_dot[k], x=xs[k])[0]
            row.update(base_x=b["position"][0], base_y=b["position"][1], base_angle=b["angle"], base_rate=b["rate"],
                       base_vx=b["velocity"][0], base_vy=b["velocity"][1], ender_dx=dx, ender_dy=dy)
        for c, x in row.items():
            cols.setdefault(c, []).append(float(x))
        cols.setdefault("theta_ddot", []).append([float(x) for x in theta_ddot])
        if not has_states(sc):
            cols.setdefault("tau_drive", []).append(list(drive_torques(sc["joints"], tk, tk, theta[k], theta_dot[k])))
            continue
        _, _, drive, motor_fric = joint_forces(sc, tk, tk, theta[k], theta_dot[k], xs[k])
        th_m, thd_m, z = split_states(sc, xs[k])
        for c, x in (("tau_drive", drive), ("tau_motor_friction", motor_fric), ("theta_m", th_m),
                     ("theta_m_dot", thd_m), ("bristle", z)):
            cols.setdefault(c, []).append([float(v) for v in x])
    rec.update(cols)
    return sc, rec


def paper_joint(**kw):
    j = {**ref.PAPER_JOINT, "friction": dict(ref.PAPER_JOINT["friction"])}
    j.update(kw)
    return j


THREE_LINKS = [
    {"length": 0.3, "com": 0.14, "mass": 3.0, "inertia": 0.05},
    {"length": 0.25, "com": 0.11, "mass": 2.0, "inertia": 0.02},
    {"length": 0.2, "com": 0.09, "mass": 1.2, "inertia": 0.008},
]


def three_joints():
    j = free.joint
    return [j(400.0, 0.1, 1.2, 0.3, 0.15, 2.0, 0.8), j(300.0, -0.2, 0.8, 0.25, 0.1, 1.5, 0.6),
            j(150.0, 0.15, 0.5, 0.1, 0.05, 3.0, 1.0)]


def telemetry(t, x, y, angle):
    return csv_text("a measured base motion (O in the world, the base angle)", ["t", "x", "y", "angle"],
                    {"t": t, "x": x, "y": y, "angle": angle})


def scenarios():
    """The trajectory cases; `saturates` names the joints whose clip must act on part of the run."""
    paper_links = [dict(ref.PAPER_LINK) for _ in range(2)]
    rest = {"angles": [0.0, 0.0], "rates": [0.0, 0.0]}
    still = {"velocity": [0.0, 0.0], "acceleration": [0.0, 0.0]}
    common = {"duration": 2.0, "output_rate": 100.0, "links": paper_links, "initial": rest, "tables": {}}
    out = []
    # 1. PD on constant targets, one joint without a spring, no saturation
    out.append({**common, "name": "pd-target-2r", "base": still, "joints": [
        paper_joint(stiffness=0.0, drive={"model": "pd", "kp": 400.0, "kd": 20.0, "target": 0.5}),
        paper_joint(drive={"model": "pd", "kp": 100.0, "kd": 5.0, "target": -0.3})]})
    # 2. a quintic slew with a saturated PD, the other joint held by a saturated PD
    out.append({**common, "name": "pd-quintic-saturated-2r", "base": still, "saturates": [0, 1], "joints": [
        paper_joint(stiffness=0.0, drive={"model": "pd", "kp": 400.0, "kd": 30.0, "max_torque": 3.0,
                                          "profile": {"from": 0.0, "to": 1.2, "start": 0.2, "duration": 0.8}}),
        paper_joint(stiffness=50.0, drive={"model": "pd", "kp": 200.0, "kd": 10.0, "max_torque": 0.4, "target": 0.0})]})
    # 3. N = 3, quintic profiles with staggered events, a limit that never acts
    out.append({**common, "name": "pd-quintic-3r", "duration": 1.5, "links": THREE_LINKS, "base": still,
                "initial": {"angles": [0.1, -0.2, 0.0], "rates": [0.0, 0.0, 0.5]}, "joints": [
        {**three_joints()[0], "drive": {"model": "pd", "kp": 300.0, "kd": 15.0,
                                        "profile": {"from": 0.1, "to": 0.8, "start": 0.1, "duration": 0.9}}},
        {**three_joints()[1], "stiffness": 0.0, "drive": {"model": "pd", "kp": 200.0, "kd": 8.0,
                                        "profile": {"from": -0.2, "to": 0.4, "start": 0.3, "duration": 0.7}}},
        {**three_joints()[2], "drive": {"model": "pd", "kp": 80.0, "kd": 2.0, "max_torque": 500.0, "target": 0.15}}]})
    # 4. torque tables: one inside the run (zero before and after), one that ends with a jump
    out.append({**common, "name": "drive-table-2r", "base": still, "joints": [
        paper_joint(drive={"model": "table", "times": [0.1, 0.3, 0.5, 0.8], "torques": [0.0, 4.0, -3.0, 0.0]}),
        paper_joint(drive={"model": "table", "times": [0.0, 0.4, 1.2], "torques": [1.5, -1.0, 2.0]})]})
    # 5. a measured base motion (irregular rows), a half-sine ender pulse, a plastic capture of a
    #    moving target (the spline's velocity enters)
    tt = np.array([-0.1, 0.0, 0.07, 0.2, 0.31, 0.45, 0.5, 0.62, 0.8, 0.93, 1.1, 1.2, 1.36, 1.5, 1.61, 1.8, 1.9, 2.05, 2.2])
    noise = np.random.default_rng(SEED + 1).standard_normal((3, len(tt))) * 1e-3
    out.append({**common, "name": "base-motion-table-2r", "joints": [paper_joint(), paper_joint()],
                "base": {"motion": {"file": "telemetry.csv"}},
                "tables": {"telemetry.csv": telemetry(
                    tt, 0.3 * np.sin(1.1 * tt) + 0.05 * tt**2 + noise[0], -0.2 * (1 - np.cos(1.7 * tt)) + noise[1],
                    0.4 * np.sin(0.9 * tt + 0.3) - 0.4 * math.sin(0.3) + noise[2])},
                "load": [{"start": 0.2, "duration": 0.3, "force": [30.0, 80.0], "moment": 1.0, "shape": "half-sine"}],
                "capture": [{"time": 1.0, "mass": 1.5, "inertia": 0.01, "offset": 0.02, "velocity": [0.3, -0.4],
                             "angular_velocity": 0.8}]})
    # 6. N = 3 on an accelerating base: half-sine and rectangle pulses that overlap, a load table
    load_t = [0.4, 0.5, 0.55, 0.7, 0.8, 0.95, 1.1]
    out.append({**common, "name": "loads-half-sine-table-3r", "duration": 1.5, "links": THREE_LINKS,
                "joints": three_joints(), "base": {"velocity": [0.1, 0.0], "acceleration": [1.0, -2.0]},
                "initial": {"angles": [0.2, -0.3, 0.4], "rates": [0.5, -1.0, 1.5]},
                "load": [{"start": 0.1, "duration": 0.25, "force": [20.0, -30.0], "moment": 1.0, "shape": "half-sine"},
                         {"start": 0.3, "duration": 0.2, "force": [-5.0, 10.0], "moment": 0.0},
                         {"file": "force.csv"}],
                "tables": {"force.csv": csv_text("a measured ender load", ["t", "fx", "fy", "mz"], {
                    "t": load_t, "fx": [0.0, 12.0, 25.0, 5.0, -8.0, 3.0, 0.0], "fy": [5.0, -20.0, 40.0, 10.0, 0.0, -6.0, 2.0],
                    "mz": [0.0, 0.5, -1.0, 0.2, 0.0, 0.3, -0.1]})}})
    # 7. N = 3, everything: a 4-row motion table, a saturated quintic, a torque table, a target,
    #    both load kinds, a plastic capture and a capture with the ender
    t4 = [-0.05, 0.5, 1.1, 1.6]
    out.append({**common, "name": "everything-3r", "duration": 1.5, "links": THREE_LINKS, "saturates": [0],
                "initial": {"angles": [0.0, 0.1, -0.1], "rates": [0.0, 0.0, 0.0]},
                "joints": [
                    {**three_joints()[0], "stiffness": 50.0, "drive": {"model": "pd", "kp": 500.0, "kd": 25.0, "max_torque": 30.0,
                                                    "profile": {"from": 0.0, "to": 0.6, "start": 0.05, "duration": 0.6}}},
                    {**three_joints()[1], "drive": {"model": "table", "times": [0.2, 0.6, 0.9], "torques": [-2.0, 3.0, 1.0]}},
                    {**three_joints()[2], "drive": {"model": "pd", "kp": 60.0, "kd": 1.0, "target": -0.2}}],
                "base": {"motion": {"file": "telemetry.csv"}},
                "tables": {"telemetry.csv": telemetry(t4, [0.0, 0.05, 0.02, -0.04], [0.0, -0.03, 0.01, 0.06],
                                                      [0.0, 0.12, 0.05, -0.1]),
                           "force.csv": csv_text("a measured ender load", ["t", "fx", "fy", "mz"], {
                               "t": [0.8, 1.0, 1.3], "fx": [10.0, -15.0, 4.0], "fy": [0.0, 25.0, -5.0], "mz": [0.5, 0.0, -0.5]})},
                "load": [{"start": 0.25, "duration": 0.2, "force": [-15.0, 40.0], "moment": -0.5, "shape": "half-sine"},
                         {"file": "force.csv"}],
                "capture": [{"time": 0.4, "mass": 0.6, "inertia": 0.004, "offset": 0.02, "velocity": [-0.3, 0.2],
                             "angular_velocity": -2.0},
                            {"time": 0.7, "mass": 0.8, "inertia": 0.01, "offset": 0.05}]})
    # 8. free base: a saturated quintic slew of joint 1 by 90°, joint 2 held; the spacecraft turns back
    small_sat = {"free": True, "mass": 20.0, "inertia": 0.4, "mount": [0.17, 0.02], "velocity": [0.0, 0.0], "rate": 0.0}
    out.append({**common, "name": "free-slew-pd-2r", "base": small_sat, "saturates": [0], "joints": [
        paper_joint(stiffness=0.0, drive={"model": "pd", "kp": 300.0, "kd": 20.0, "max_torque": 4.0,
                                          "profile": {"from": 0.0, "to": math.pi / 2, "start": 0.1, "duration": 1.0}}),
        paper_joint(drive={"model": "pd", "kp": 50.0, "kd": 2.0, "target": 0.0})]})
    # 9. free base with attitude control: a torque table, a half-sine ender pulse, a load table,
    #    half-sine and rectangle thrusters
    out.append({**common, "name": "free-loads-tables-2r", "initial": {"angles": [0.2, 0.5], "rates": [0.0, 0.0]},
                "base": {"free": True, "mass": 50.0, "inertia": 3.0, "mount": [0.3, -0.1], "velocity": [0.02, 0.0],
                         "rate": 0.05, "attitude": {"kp": 30.0, "kd": 5.0, "target": 0.0},
                         "load": [{"start": 0.3, "duration": 0.4, "force": [15.0, -5.0], "moment": 0.8, "shape": "half-sine"},
                                  {"start": 1.0, "duration": 0.2, "force": [-10.0, 20.0], "moment": -1.5}]},
                "joints": [paper_joint(drive={"model": "table", "times": [0.0, 0.5, 1.0, 1.5], "torques": [0.0, 2.0, -2.0, 0.0]}),
                           paper_joint()],
                "load": [{"start": 0.1, "duration": 0.3, "force": [0.0, 100.0], "moment": 0.0, "shape": "half-sine"},
                         {"file": "force.csv"}],
                "tables": {"force.csv": csv_text("a measured ender load", ["t", "fx", "fy", "mz"], {
                    "t": [0.6, 0.9, 1.4, 1.7], "fx": [0.0, 30.0, -20.0, 0.0], "fy": [10.0, -10.0, 15.0, 5.0],
                    "mz": [0.0, 1.0, 0.0, -1.0]})}})
    # 10. free base, N = 3: quintics (one clipped) and a torque table under attitude control, a
    #     half-sine thruster, a load table and a capture with the ender
    out.append({**common, "name": "free-three-link-drives", "duration": 1.5, "links": THREE_LINKS, "saturates": [1],
                "initial": {"angles": [0.2, -0.3, 0.4], "rates": [0.5, -1.0, 1.5]},
                "base": {"free": True, "mass": 35.0, "inertia": 1.2, "mount": [0.25, 0.05], "velocity": [0.1, -0.05],
                         "rate": -0.2, "attitude": {"kp": 25.0, "kd": 3.0, "target": -0.1},
                         "load": [{"start": 0.3, "duration": 0.5, "force": [8.0, 6.0], "moment": -0.5, "shape": "half-sine"}]},
                "joints": [
                    {**three_joints()[0], "drive": {"model": "pd", "kp": 300.0, "kd": 15.0,
                                                    "profile": {"from": 0.2, "to": 0.9, "start": 0.1, "duration": 0.8}}},
                    {**three_joints()[1], "stiffness": 0.0, "drive": {"model": "pd", "kp": 150.0, "kd": 10.0, "max_torque": 6.0,
                                                    "profile": {"from": -0.3, "to": 0.5, "start": 0.2, "duration": 0.6}}},
                    {**three_joints()[2], "drive": {"model": "table", "times": [0.0, 0.35, 0.9, 1.2], "torques": [0.5, -1.5, 1.0, 0.0]}}],
                "load": [{"file": "force.csv"}],
                "tables": {"force.csv": csv_text("a measured ender load", ["t", "fx", "fy", "mz"], {
                    "t": [0.15, 0.45, 0.6, 1.0], "fx": [0.0, -12.0, 20.0, 0.0], "fy": [5.0, 25.0, -10.0, 0.0],
                    "mz": [0.0, -0.4, 0.6, 0.0]})},
                "capture": [{"time": 0.7, "mass": 0.8, "inertia": 0.01, "offset": 0.05}]})
    out += state_scenarios(common, small_sat)
    return out


def motor(inertia, viscous, coulomb):
    return {"inertia": inertia, "friction": {"model": "viscous-coulomb", "viscous": viscous, "coulomb": coulomb,
                                             "smoothing": 0.01}}


def lugre(sigma0, sigma1):
    return {"model": "lugre", "sigma0": sigma0, "sigma1": sigma1, "viscous": 0.1, "coulomb": 0.3,
            "static_friction": 0.5, "stribeck_velocity": 0.1}


def state_scenarios(common, small_sat):
    """The cases with joint states: two-mass joints (Spong) and LuGre friction."""
    out = []
    # 11. two-mass joints on an accelerating base: a saturated quintic PD on motor 1, a torque
    #     table on motor 2, viscous-coulomb motor friction, motors not at the links at t = 0
    out.append({**common, "name": "motors-pd-table-2r", "saturates": [0],
                "base": {"velocity": [0.0, 0.0], "acceleration": [1.0, -2.0]},
                "initial": {"angles": [0.0, 0.1], "rates": [0.0, 0.0], "motor_angles": [0.05, 0.08],
                            "motor_rates": [0.3, -0.2]},
                "joints": [
                    paper_joint(rest_angle=0.0, motor=motor(0.05, 0.1, 0.05),
                                drive={"model": "pd", "kp": 400.0, "kd": 30.0, "max_torque": 3.0,
                                       "profile": {"from": 0.0, "to": 1.0, "start": 0.2, "duration": 0.8}}),
                    paper_joint(stiffness=120.0, rest_angle=0.0, motor=motor(0.02, 0.05, 0.02),
                                drive={"model": "table", "times": [0.1, 0.5, 0.9, 1.4], "torques": [0.0, 1.5, -1.0, 0.5]})]})
    # 12. free base: two-mass joints, a quintic PD on motor 1, a PD hold on motor 2
    out.append({**common, "name": "free-motors-pd-2r", "base": small_sat,
                "initial": {"angles": [0.0, 0.0], "rates": [0.0, 0.0], "motor_angles": [0.0, 0.02]},
                "joints": [
                    paper_joint(rest_angle=0.0, motor=motor(0.04, 0.2, 0.05),
                                drive={"model": "pd", "kp": 200.0, "kd": 15.0,
                                       "profile": {"from": 0.0, "to": 1.0, "start": 0.1, "duration": 1.0}}),
                    paper_joint(stiffness=150.0, rest_angle=0.0, motor=motor(0.01, 0.05, 0.02),
                                drive={"model": "pd", "kp": 50.0, "kd": 2.0, "target": 0.0})]})
    # 13. LuGre on both joints: torque tables that make them slide, stick and slide back
    out.append({**common, "name": "lugre-stick-slip-2r", "base": {"velocity": [0.0, 0.0], "acceleration": [0.0, 0.0]},
                "sticks": [0, 1],
                "initial": {"angles": [0.0, 0.0], "rates": [0.0, 0.0], "bristle": [0.0, 1e-4]},
                "joints": [
                    paper_joint(stiffness=0.0, rest_angle=0.0, friction=lugre(1e3, 5.0),
                                drive={"model": "table", "times": [0.0, 0.25, 0.4, 0.9, 1.1, 1.3, 2.5],
                                       "torques": [0.0, 1.0, 0.0, 0.0, -1.0, 0.1, 0.1]}),  # ends after the run
                    paper_joint(stiffness=20.0, rest_angle=0.0, friction=lugre(3e3, 10.0),
                                drive={"model": "table", "times": [0.0, 0.4, 0.8, 1.2, 2.0],
                                       "torques": [0.0, 0.8, 0.1, -0.7, 0.0]})]})
    return out


def check_sticking(sc_dict, rec):
    """The `sticks` joints stand still (|θ̇| < 1e-3) on part of the run and slide on part of it."""
    rates = np.abs(np.array(rec["theta_dot"]))
    for i in sc_dict.get("sticks", []):
        frac = float(np.mean(rates[:, i] < 1e-3))
        assert 0.1 < frac < 0.9, f"{rec['name']}: joint {i + 1} sticks on {frac:.0%} of the samples"
        print(f"  joint {i + 1} sticks on {frac:.0%} of the samples")


def check_saturation(sc_dict, rec):
    """The `saturates` joints are clipped on part of the run, not all of it; the others never."""
    for i, frac in enumerate(rec["saturated_fraction"]):
        if i in sc_dict.get("saturates", []):
            assert 0.02 < frac < 0.9, f"{rec['name']}: joint {i + 1} saturated on {frac:.0%} of the samples"
        else:
            assert frac == 0.0, f"{rec['name']}: joint {i + 1} saturated on {frac:.0%} of the samples"


def main():
    rng = np.random.default_rng(SEED)
    samples = make_dynamics(rng)
    sat = sum(any(s["saturated"]) for s in samples)
    print(f"input dynamics: {len(samples)} samples ({sat} with a clipped drive), all cross-checks passed")
    rd.write_json(DYNAMICS_PATH, {"provenance": rd.provenance(GENERATOR, SEED), "samples": samples})
    cases = []
    for sc_dict in scenarios():
        _, rec = trajectory_record(sc_dict)
        check_saturation(sc_dict, rec)
        check_sticking(sc_dict, rec)
        fr = ", ".join(f"{f:.0%}" for f in rec["saturated_fraction"])
        print(f"trajectory {rec['name']}: {len(rec['t'])} samples, saturated ({fr})")
        cases.append(rec)
    prov = rd.provenance(GENERATOR, SEED, rd.dop853_integrator(RTOL, ATOL))
    rd.write_json(TRAJECTORIES_PATH, {"provenance": prov, "cases": cases})


if __name__ == "__main__":
    sys.exit(main())
