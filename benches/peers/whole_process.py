"""The 60 s ringing arm, whole process: spacearm's CLI beside a MuJoCo and a SciPy script.

Run by run.sh after peers.py; by hand (from the repository root, after
`cargo build --release -p spacearm-cli`):

    benches/peers/.venv/bin/python benches/peers/whole_process.py \
        --spacearm target/release/spacearm --doc docs/performance.md \
        --out-csv benches/peers/whole_process.csv

The arm is peers.py's (the paper's 2R arm, k = 250 N·m/rad per joint, from θ = 0,
θ̇ = (2, 2) rad/s, no base motion) with its joint damping lowered from 1.9 to 0.02 N·m·s/rad
(VISCOUS), so that it rings for the whole 60 s (first mode 5.32 Hz, ζ ≈ 0.0013: about 7 % of
its amplitude is left at 60 s) instead of coming to rest within 5 s, which would leave the
adaptive methods 55 s of nearly free steps. Each peer is one operating-system process, timed
from its start to its exit by the parent (`time.perf_counter` around `subprocess.run`); each
reads its model (spacearm: a scenario TOML; MuJoCo: an MJCF string; SciPy: a Python right-hand
side), integrates 60 s and writes the ender displacement (t, ender_dx, ender_dy) on the 1 kHz
grid to an NPZ file. spacearm is `spacearm run` on a scenario whose `[output]` asks for those
columns as NPZ; its process does more than the others' (the metrics and modes of
`summary.json`, the resolved scenario, the manifest).

The error of a run is the largest distance between its ender displacement and the reference's
over all 60 s (60 001 samples); the reference is spacearm's DOP853 at rtol 1e-13,
cross-checked against SciPy's DOP853 at rtol 1e-13 (errors near that check's size are at the
reference's own level). Repeats are interleaved over the
settings (round-robin) so that a burst of load spreads over all of them; spacearm's processes,
being short, are repeated more often than the others'.
"""

import argparse
import csv
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import peers  # the problem's MJCF (peers.py is beside this file)

T_END = 60.0
VISCOUS = 0.02  # N·m·s/rad at each joint: peers.py's arm rings (1.9 there)

SCENARIO = """\
name = "ringing-arm-60s"
duration = {duration}
output_rate = 1000.0

[solver]
method = "dop853"
rtol = {rtol:e}
atol = {atol:e}
{step}

[output]
columns = ["ender_dx", "ender_dy"]
format = "npz"

[[link]]
length = 0.15
com = 0.075
mass = 2.0
inertia = 0.04

[[link]]
length = 0.15
com = 0.075
mass = 2.0
inertia = 0.04

[[joint]]
stiffness = 250.0
[joint.friction]
model = "viscous-coulomb"
viscous = VISCOUS
coulomb = 0.0

[[joint]]
stiffness = 250.0
[joint.friction]
model = "viscous-coulomb"
viscous = VISCOUS
coulomb = 0.0

[initial]
angles = [0.0, 0.0]
rates = [2.0, 2.0]
""".replace("VISCOUS", repr(VISCOUS))

# The MuJoCo process: peers.py's MJCF (pasted in as a literal), RK4 at a fixed step, every step by `rollout`, the 1 kHz
# samples of the ender site written as NPZ.
MUJOCO_SCRIPT = r'''
import sys, time
t0 = time.perf_counter()
import numpy as np
import mujoco
from mujoco import rollout
dt, out = float(sys.argv[1]), sys.argv[2]
MJCF = MJCF_TEMPLATE
t1 = time.perf_counter()
model = mujoco.MjModel.from_xml_string(MJCF.format(dt=repr(dt), integrator="RK4"))
data = mujoco.MjData(model)
data.qpos[:] = (0.0, 0.0)
data.qvel[:] = (2.0, 2.0)
spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
state0 = np.zeros(mujoco.mj_stateSize(model, spec))
mujoco.mj_getState(model, data, state0, spec)
stride = int(round(1e-3 / dt))
# sensordata[k] is the site at t = k·dt (sensors are computed before each step's update), so
# one step more than 60 s / dt gives the sample at t = 60 s
nstep = int(round(T_END / dt)) + 1
_, sensordata = rollout.rollout(model, data, state0, nstep=nstep)
p = sensordata[0, ::stride]
t2 = time.perf_counter()
np.savez(out, t=np.arange(len(p)) * 1e-3, ender_dx=p[:, 0] - 0.3, ender_dy=p[:, 1])
t3 = time.perf_counter()
print(f"{t1 - t0} {t2 - t1} {t3 - t2}")
'''.replace("T_END", repr(T_END)).replace(
    "MJCF_TEMPLATE", repr(peers.MJCF.replace('damping="1.9"', f'damping="{VISCOUS!r}"'))
)

# The SciPy process: peers.py's closed-form right-hand side (written out again, so that the
# process imports only NumPy and SciPy; the check against the reference guards the copy),
# solve_ivp on the 1 kHz grid.
SCIPY_SCRIPT = r'''
import sys, time
t0 = time.perf_counter()
import numpy as np
from scipy.integrate import solve_ivp
rtol, out = float(sys.argv[1]), sys.argv[2]
L1 = L2 = 0.15; C1 = C2 = 0.075; M1 = M2 = 2.0; I1 = I2 = 0.04; K = 250.0; C = VISCOUS
A = M1 * C1**2 + M2 * (L1**2 + C2**2) + I1 + I2
B = M2 * L1 * C2
D = M2 * C2**2 + I2
def rhs(t, y):
    q1, q2, w1, w2 = y
    c2 = np.cos(q2)
    h = B * np.sin(q2)
    m11 = A + 2.0 * B * c2
    m12 = D + B * c2
    r1 = -K * q1 - C * w1 + h * (2.0 * w1 * w2 + w2 * w2)
    r2 = -K * q2 - C * w2 - h * w1 * w1
    det = m11 * D - m12 * m12
    return np.array([w1, w2, (D * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det])
t1 = time.perf_counter()
grid = np.linspace(0.0, T_END, int(round(T_END * 1000)) + 1)
sol = solve_ivp(rhs, (0.0, T_END), [0.0, 0.0, 2.0, 2.0], method="DOP853", t_eval=grid,
                rtol=rtol, atol=rtol * 1e-3)
if not sol.success:
    sys.exit(f"SciPy DOP853 rtol {rtol}: {sol.message}")
q1, q2 = sol.y[0], sol.y[1]
dx = L1 * np.cos(q1) + L2 * np.cos(q1 + q2) - (L1 + L2)
dy = L1 * np.sin(q1) + L2 * np.sin(q1 + q2)
t2 = time.perf_counter()
np.savez(out, t=sol.t, ender_dx=dx, ender_dy=dy)
t3 = time.perf_counter()
print(f"{t1 - t0} {t2 - t1} {t3 - t2}")
'''.replace("T_END", repr(T_END)).replace("VISCOUS", repr(VISCOUS))


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


def spacearm_setting(work, exe, rtol, step=None, name=None):
    name = name or f"sa_{rtol:.0e}"
    scenario = os.path.join(work, f"{name}.toml")
    write(
        scenario,
        SCENARIO.format(
            duration=T_END,
            rtol=rtol,
            atol=rtol * 1e-3,
            step=f"step = {step!r}" if step else "",
        ),
    )
    out = os.path.join(work, f"{name}.out")
    cmd = [exe, "run", scenario, "--out", out, "-q"]

    def result():
        with open(os.path.join(out, "summary.json")) as f:
            timing = json.load(f)["timing"]
        return np.load(os.path.join(out, "timeseries.npz")), timing["total_s"]

    return cmd, result


def python_setting(work, python, script, arg, name):
    path = os.path.join(work, f"{name}.py")
    write(path, script)
    out = os.path.join(work, f"{name}.npz")
    cmd = [python, path, repr(arg), out]
    last = {}

    def result():
        parts = last["stdout"].split()
        return np.load(out), float(parts[1])

    return cmd, result, last


def run_timed(cmd):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({p.returncode}): {p.stderr.strip()}")
    return wall, p.stdout


def error(npz, ref):
    t = npz["t"]
    assert len(t) == len(ref["t"]) and np.max(np.abs(t - ref["t"])) < 1e-9, "grids differ"
    return float(np.max(np.hypot(npz["ender_dx"] - ref["ender_dx"], npz["ender_dy"] - ref["ender_dy"])))


def fmt_time(t):
    return f"{t * 1e3:.3g} ms" if t < 1 else f"{t:.3g} s"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spacearm", required=True, help="the release spacearm executable")
    ap.add_argument("--doc", required=True, help="docs/performance.md (section between markers)")
    ap.add_argument("--out-csv", required=True)
    ap.add_argument("--revision", default="unknown")
    ap.add_argument("--spacearm-repeats", type=int, default=21)
    ap.add_argument("--peer-repeats", type=int, default=5)
    args = ap.parse_args()
    python = sys.executable
    exe = os.path.abspath(args.spacearm)

    with tempfile.TemporaryDirectory() as work:
        # no step cap: over 60 s of ringing a cap of 0.1 ms (600 000 steps) lets round-off
        # grow to 5e-11 m, more than DOP853's own error at rtol 1e-13
        cmd, result = spacearm_setting(work, exe, 1e-13, name="reference")
        run_timed(cmd)
        ref, _ = result()
        ref = {k: ref[k] for k in ("t", "ender_dx", "ender_dy")}
        checks = []
        cmd, result, last = python_setting(work, python, SCIPY_SCRIPT, 1e-13, "scipy_ref")
        _, last["stdout"] = run_timed(cmd)
        e = error(result()[0], ref)
        ref_level = e
        checks.append(
            f"reference (spacearm DOP853, rtol 1e-13, through the CLI) against "
            f"SciPy DOP853 at rtol 1e-13 over the 60 s: ender {e:.1e} m"
        )
        print(checks[-1], file=sys.stderr)
        amp = np.hypot(ref["ender_dx"], ref["ender_dy"])
        first, last = np.max(amp[:1001]), np.max(amp[-1001:])
        checks.append(
            f"the arm rings for the whole run: the reference's largest ender displacement is "
            f"{first * 1e3:.2f} mm over the first second and {last * 1e3:.3f} mm over the last "
            f"({last / first * 100:.1f} %)"
        )
        print(checks[-1], file=sys.stderr)

        settings = []  # (peer, setting, cmd, result, last or None)
        for rtol in [1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12]:
            cmd, result = spacearm_setting(work, exe, rtol)
            settings.append(("spacearm DOP853", f"rtol={rtol:.0e}", cmd, result, None))
        for dt in [1e-3, 5e-4, 2.5e-4]:
            cmd, result, last = python_setting(work, python, MUJOCO_SCRIPT, dt, f"mj_{dt:g}")
            settings.append(("MuJoCo RK4", f"dt={dt:g}", cmd, result, last))
        for rtol in [1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12]:
            cmd, result, last = python_setting(work, python, SCIPY_SCRIPT, rtol, f"sp_{rtol:.0e}")
            settings.append(("SciPy DOP853", f"rtol={rtol:.0e}", cmd, result, last))

        walls = [[] for _ in settings]
        inner = [[] for _ in settings]
        errors = [None] * len(settings)
        for r in range(args.spacearm_repeats):
            for i, (peer, _, cmd, result, last) in enumerate(settings):
                if not peer.startswith("spacearm") and r >= args.peer_repeats:
                    continue
                wall, stdout = run_timed(cmd)
                if last is not None:
                    last["stdout"] = stdout
                npz, inside = result()
                walls[i].append(wall)
                inner[i].append(inside)
                if errors[i] is None:
                    errors[i] = error(npz, ref)
            print(f"  repeat {r + 1}/{args.spacearm_repeats} done", file=sys.stderr)

    rows = []
    for i, (peer, setting, *_rest) in enumerate(settings):
        rows.append(
            {
                "peer": peer,
                "setting": setting,
                "wall_s": statistics.median(walls[i]),
                "wall_min_s": min(walls[i]),
                "wall_max_s": max(walls[i]),
                "inner_s": statistics.median(inner[i]),
                "repeats": len(walls[i]),
                "error_m": errors[i],
            }
        )
    with open(args.out_csv, "w", newline="") as f:
        keys = list(rows[0])
        w = csv.DictWriter(f, fieldnames=keys, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6e}" if isinstance(v, float) else v) for k, v in r.items()})

    sa = [r for r in rows if r["peer"].startswith("spacearm")]
    lines = [
        f"Generated by `benches/peers/run.sh` (`whole_process.py`) on "
        f"{time.strftime('%Y-%m-%d %H:%M %Z')}, spacearm at `{args.revision}`, load average "
        f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} at the end. The arm of the table above "
        f"with its joint damping lowered to {VISCOUS} N·m·s/rad so that it rings for the whole "
        f"60 s. Each row is one process per repeat, timed by the parent from start to exit. "
        f"*After start-up* is the part the process times itself: for MuJoCo and SciPy from the "
        f"end of the imports to the end of the integration and the ender displacement (model "
        f"compilation included, the NPZ write not); for spacearm `timing.total_s` of "
        f"`summary.json` (reading the scenario, building, integrating, the metrics, writing "
        f"every file). spacearm's process also computes the metrics and modes of its "
        f"`summary.json`, which the peers' scripts do not.",
        "",
        "Checks:",
        "",
        *[f"- {c}" for c in checks],
        "",
        "| peer | setting | median wall (60 s simulated) | min / max | after start-up | repeats | error (m) |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['peer']} | {r['setting']} | {fmt_time(r['wall_s'])} | "
            f"{fmt_time(r['wall_min_s'])} / {fmt_time(r['wall_max_s'])} | {fmt_time(r['inner_s'])} | "
            f"{r['repeats']} | {r['error_m']:.2e} |"
        )
    lines += [
        "",
        "Ratios at equal or better accuracy (the peer's median wall time over the fastest "
        "spacearm setting whose error is no larger):",
        "",
        "| peer setting | its error (m) | its wall time | fastest spacearm at ≤ that error | wall time | ratio | target |",
        "|---|---|---|---|---|---|---|",
    ]
    targets = {"MuJoCo RK4": 150, "SciPy DOP853": 300}
    verdicts = {}
    for p in rows:
        if p["peer"] not in targets:
            continue
        ok = [s for s in sa if s["error_m"] <= p["error_m"]]
        target = targets[p["peer"]]
        if not ok:
            lines.append(
                f"| {p['peer']} {p['setting']} | {p['error_m']:.2e} | {fmt_time(p['wall_s'])} | "
                f"none | – | – | ≥ {target}× |"
            )
            continue
        best = min(ok, key=lambda s: s["wall_s"])
        ratio = p["wall_s"] / best["wall_s"]
        verdicts.setdefault(p["peer"], []).append(ratio)
        # an error within twice the reference's own check cannot rank the settings
        level = " (the reference's level)" if p["error_m"] < 2 * ref_level else ""
        lines.append(
            f"| {p['peer']} {p['setting']} | {p['error_m']:.2e}{level} | {fmt_time(p['wall_s'])} | "
            f"{best['setting']} ({best['error_m']:.1e} m) | {fmt_time(best['wall_s'])} | "
            f"{ratio:.0f}× | ≥ {target}× |"
        )
        print(f"{p['peer']} {p['setting']}: {ratio:.0f}×", file=sys.stderr)
    lines.append("")
    for peer, got in verdicts.items():
        target = targets[peer]
        lo, hi = min(got), max(got)
        span = lambda a, b: f"{a:.2g}×" if f"{a:.2g}" == f"{b:.2g}" else f"{a:.2g}× to {b:.2g}×"
        verdict = "met" if lo >= target else (
            f"met at some settings, missed by up to {target / lo:.2g}×" if hi >= target
            else f"missed by {span(target / hi, target / lo)}"
        )
        lines.append(
            f"- **spacearm vs {peer}, whole process**: {span(lo, hi)} over {len(got)} "
            f"settings (target ≥ {target}×: {verdict})."
        )
    body = "\n".join(lines)

    begin, end = "<!-- peers-60s:begin -->", "<!-- peers-60s:end -->"
    text = open(args.doc).read()
    block = f"{begin}\n{body}\n{end}"
    if begin in text and end in text:
        text = re.sub(re.escape(begin) + ".*?" + re.escape(end), lambda _: block, text, flags=re.S)
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    with open(args.doc, "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
