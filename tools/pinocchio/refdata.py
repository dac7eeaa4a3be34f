"""What the reference generators of this folder share: scenario TOML text, provenance and the
JSON files they write.

``generate_reference.py`` (prescribed base), ``generate_free_base.py`` (free base) and
``generate_inputs.py`` (drives, measured base motion, half-sine and tabulated loads) each build
their scenarios as dicts, render them here as spacearm scenario text (the keys of
docs/scenario.md), parse that text back and simulate what they parsed. No physics here.
"""

from __future__ import annotations

import datetime as _dt
import json
import platform
from pathlib import Path

import numpy as np
import pinocchio as pin
import scipy

ROOT = Path(__file__).resolve().parents[2]
DATA_DIR = ROOT / "crates" / "spacearm" / "tests" / "data"

FRICTION_KEYS = ("viscous", "coulomb", "stribeck", "coulomb_sharpness", "stribeck_sharpness")
LINK_KEYS = ("length", "com", "mass", "inertia")


# --------------------------------------------------------------------------
# Scenario TOML text
# --------------------------------------------------------------------------


def fmt(x):
    """A float as TOML, exactly (repr round-trips)."""
    return repr(float(x))


def fmt_vec(v):
    return "[" + ", ".join(fmt(x) for x in v) + "]"


def toml_head(sc):
    """name, duration, output_rate and the solver at DOP853 rtol 1e-12 / atol 1e-14."""
    return [
        f'name = "{sc["name"]}"',
        f"duration = {fmt(sc['duration'])}",
        f"output_rate = {fmt(sc['output_rate'])}",
        "",
        "[solver]",
        'method = "dop853"',
        "rtol = 1e-12",
        "atol = 1e-14",
    ]


def toml_drive(d):
    """A joint's `[joint.drive]` (and its `[joint.drive.profile]`)."""
    out = ["", "[joint.drive]", f'model = "{d["model"]}"']
    if d["model"] == "table":
        return out + [f"times = {fmt_vec(d['times'])}", f"torques = {fmt_vec(d['torques'])}"]
    out += [f"kp = {fmt(d['kp'])}", f"kd = {fmt(d['kd'])}"]
    if d.get("max_torque") is not None:
        out.append(f"max_torque = {fmt(d['max_torque'])}")
    if "target" in d:
        return out + [f"target = {fmt(d['target'])}"]
    p = d["profile"]
    return out + ["", "[joint.drive.profile]", 'shape = "quintic"'] + [
        f"{k} = {fmt(p[k])}" for k in ("from", "to", "start", "duration")
    ]


def toml_arm(sc):
    """The `[[link]]` and `[[joint]]` tables (stribeck-tanh friction, an optional drive)."""
    out = []
    for l in sc["links"]:
        out += ["", "[[link]]"] + [f"{k} = {fmt(l[k])}" for k in LINK_KEYS]
    for j in sc["joints"]:
        out += ["", "[[joint]]", f"stiffness = {fmt(j['stiffness'])}", f"rest_angle = {fmt(j['rest_angle'])}"]
        out += toml_friction("joint.friction", j["friction"])
        if j.get("motor") is not None:
            out += ["", "[joint.motor]", f"inertia = {fmt(j['motor']['inertia'])}"]
            if j["motor"].get("friction") is not None:
                out += toml_friction("joint.motor.friction", j["motor"]["friction"])
        if j.get("drive") is not None:
            out += toml_drive(j["drive"])
    return out


def toml_friction(table, fr):
    """A friction table: stribeck-tanh (no `model` in the dict) or the dict's `model` and keys."""
    if "model" not in fr:
        return ["", f"[{table}]", 'model = "stribeck-tanh"'] + [f"{k} = {fmt(fr[k])}" for k in FRICTION_KEYS]
    return ["", f"[{table}]", f'model = "{fr["model"]}"'] + [f"{k} = {fmt(x)}" for k, x in fr.items() if k != "model"]


def toml_initial(sc):
    return [
        "",
        "[initial]",
        f"angles = {fmt_vec(sc['initial']['angles'])}",
        f"rates = {fmt_vec(sc['initial']['rates'])}",
    ] + [f"{k} = {fmt_vec(sc['initial'][k])}" for k in ("motor_angles", "motor_rates", "bristle") if k in sc["initial"]]


def toml_loads(table, loads):
    """`[[load]]` or `[[base.load]]` tables: pulses (an optional `shape`) or a `file`."""
    out = []
    for ld in loads:
        out += ["", f"[[{table}]]"]
        if "file" in ld:
            out.append(f'file = "{ld["file"]}"')
            continue
        out += [
            f"start = {fmt(ld['start'])}",
            f"duration = {fmt(ld['duration'])}",
            f"force = {fmt_vec(ld['force'])}",
            f"moment = {fmt(ld['moment'])}",
        ]
        if "shape" in ld:
            out.append(f'shape = "{ld["shape"]}"')
    return out


def toml_captures(captures):
    """`[[capture]]` tables; a target with `velocity` is captured plastically."""
    out = []
    for c in captures:
        out += [
            "",
            "[[capture]]",
            f"time = {fmt(c['time'])}",
            f"mass = {fmt(c['mass'])}",
            f"inertia = {fmt(c['inertia'])}",
            f"offset = {fmt(c['offset'])}",
        ]
        if "velocity" in c:
            out += [f"velocity = {fmt_vec(c['velocity'])}", f"angular_velocity = {fmt(c['angular_velocity'])}"]
    return out


def toml_text(lines):
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------
# Provenance and JSON files
# --------------------------------------------------------------------------


def provenance(generator, seed, integrator=None):
    """Where a data file comes from: the script, the command, the versions, the date, the seed
    (and, for trajectories, the integrator)."""
    prov = {
        "generator": f"tools/pinocchio/{generator}",
        "command": "tools/pinocchio/run.sh",
        "pinocchio": pin.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "python": platform.python_version(),
        "date": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d"),
        "seed": seed,
    }
    if integrator is not None:
        prov["integrator"] = integrator
    return prov


def dop853_integrator(rtol=1e-12, atol=1e-14):
    return f"scipy.integrate.solve_ivp(method='DOP853', rtol={rtol}, atol={atol}), piecewise between event times"


def write_json(path, obj):
    """Write `obj` as JSON (no NaN) to `path`, relative to the repository root in the message."""
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps(obj, indent=1, allow_nan=False)
    path.write_text(text + "\n")
    print(f"wrote {path.relative_to(ROOT)} ({len(text) / 1024:.0f} KiB)")
