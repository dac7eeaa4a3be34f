"""SciPy and MuJoCo on the peer problem, beside spacearm's work-precision data.

Run by run.sh (which builds the venv and runs the Rust `work_precision` program first); by hand:

    .venv/bin/python peers.py --spacearm spacearm.csv --reference reference.csv \
        --out-csv results.csv --figure ../../docs/figures/work_precision.png \
        --doc ../../docs/performance.md

The peer problem (spacearm_bench::PEER_SCENARIO): the paper's 2R arm (l = 0.15 m, c = 0.075 m,
m = 2 kg, I = 0.04 kg·m² per link; k = 250 N·m/rad and viscous friction 1.9 N·m·s/rad per joint),
free vibration from θ = 0, θ̇ = (2, 2) rad/s, no base motion, 6 s simulated.

Every run is timed for the whole 6 s with output on a 1 kHz grid (SciPy: t_eval; MuJoCo: every
step recorded by `mujoco.rollout`, whose grid contains the 1 kHz one); its error is the largest
distance between its ender displacement and the reference's (spacearm DOP853 at rtol 1e-13,
written by `work_precision --reference`) over t ≤ 1 s, in metres. Repeats are interleaved over
the settings (round-robin) so that a burst of load on the shared machine spreads over all of
them; the table shows the median and the min–max spread.
"""

import argparse
import csv
import datetime
import os
import platform
import re
import statistics
import subprocess
import sys
import time

import numpy as np
import scipy
from scipy.integrate import solve_ivp

import mujoco
from mujoco import rollout

# --- the problem -----------------------------------------------------------------------------
L1 = L2 = 0.15  # m
C1 = C2 = 0.075  # m
M1 = M2 = 2.0  # kg
I1 = I2 = 0.04  # kg·m² about the mass centre
K = 250.0  # N·m/rad
C = 1.9  # N·m·s/rad
Q0 = (0.0, 0.0)
V0 = (2.0, 2.0)
T_END = 6.0  # s
ERROR_WINDOW = 1.0  # s
GRID = np.linspace(0.0, T_END, 6001)  # the 1 kHz output grid

# closed-form 2R mass matrix: M11 = A + 2B cos θ2, M12 = D + B cos θ2, M22 = D
A = M1 * C1**2 + M2 * (L1**2 + C2**2) + I1 + I2
B = M2 * L1 * C2
D = M2 * C2**2 + I2


def rhs(t, y):
    """dy/dt for y = (θ1, θ2, θ̇1, θ̇2): M θ̈ = −Kθ − Cθ̇ − bias."""
    q1, q2, w1, w2 = y
    c2 = np.cos(q2)
    h = B * np.sin(q2)
    m11 = A + 2.0 * B * c2
    m12 = D + B * c2
    # bias = [−h(2θ̇1θ̇2 + θ̇2²), h θ̇1²]
    r1 = -K * q1 - C * w1 + h * (2.0 * w1 * w2 + w2 * w2)
    r2 = -K * q2 - C * w2 - h * w1 * w1
    det = m11 * D - m12 * m12
    return np.array([w1, w2, (D * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det])


def ender(q1, q2):
    """Ender displacement in the base frame: p_E − (l1 + l2, 0) (m)."""
    x = L1 * np.cos(q1) + L2 * np.cos(q1 + q2) - (L1 + L2)
    y = L1 * np.sin(q1) + L2 * np.sin(q1 + q2)
    return x, y


MJCF = """
<mujoco model="peer-2r-viscous">
  <!-- planar 2R arm: hinges about z, no gravity; joint stiffness and damping are the model's
       springs and viscous friction exactly. Ixx = Iyy = 0.02 are the smallest values that
       MuJoCo's inertia check (A + B >= C) accepts with Izz = 0.04; they take no part in
       planar motion. -->
  <option timestep="{dt}" gravity="0 0 0" integrator="{integrator}"/>
  <worldbody>
    <body name="link1">
      <joint name="joint1" type="hinge" axis="0 0 1" stiffness="250" damping="1.9"/>
      <inertial pos="0.075 0 0" mass="2" diaginertia="0.02 0.02 0.04"/>
      <body name="link2" pos="0.15 0 0">
        <joint name="joint2" type="hinge" axis="0 0 1" stiffness="250" damping="1.9"/>
        <inertial pos="0.075 0 0" mass="2" diaginertia="0.02 0.02 0.04"/>
        <site name="ender" pos="0.15 0 0"/>
      </body>
    </body>
  </worldbody>
  <sensor>
    <framepos name="ender" objtype="site" objname="ender"/>
  </sensor>
</mujoco>
"""


# --- runners: each returns (t, dx, dy) on the 1 kHz grid up to ERROR_WINDOW ------------------
def scipy_runner(method, rtol):
    def run():
        sol = solve_ivp(
            rhs,
            (0.0, T_END),
            [*Q0, *V0],
            method=method,
            t_eval=GRID,
            rtol=rtol,
            atol=rtol * 1e-3,
        )
        if not sol.success:
            raise RuntimeError(f"SciPy {method} rtol {rtol}: {sol.message}")
        return sol

    def track(sol):
        n = int(round(ERROR_WINDOW * 1000)) + 1
        dx, dy = ender(sol.y[0, :n], sol.y[1, :n])
        return sol.t[:n], dx, dy

    return run, track


def mujoco_runner(integrator, dt):
    name = {"RK4": "RK4", "Euler": "Euler", "implicitfast": "implicitfast"}[integrator]
    model = mujoco.MjModel.from_xml_string(MJCF.format(dt=dt, integrator=name))
    data = mujoco.MjData(model)
    data.qpos[:] = Q0
    data.qvel[:] = V0
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state0 = np.zeros(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state0, spec)
    nstep = int(round(T_END / dt))
    stride = int(round(1e-3 / dt))
    assert abs(stride * dt - 1e-3) < 1e-15, f"dt = {dt} does not divide 1 ms"

    def run():
        # sensordata[k] is the site at t = k·dt (sensors are computed before each step's update)
        return rollout.rollout(model, data, state0, nstep=nstep)

    def track(out):
        _, sensordata = out
        n = int(round(ERROR_WINDOW * 1000)) + 1
        p = sensordata[0, : (n - 1) * stride + 1 : stride]
        return GRID[:n], p[:, 0] - (L1 + L2), p[:, 1]

    return run, track


# --- measurement -----------------------------------------------------------------------------
def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def error_against(track, ref):
    t, dx, dy = track
    n = len(ref["t"])
    assert len(t) == n and np.allclose(t, ref["t"], atol=1e-12), "grids differ"
    return float(np.max(np.hypot(dx - ref["dx"], dy - ref["dy"])))


def measure(settings, repeats, ref):
    """settings: list of (peer, method, setting, run, track). Returns result rows."""
    times = [[] for _ in settings]
    outputs = [None] * len(settings)
    for r in range(repeats):
        for i, (_, _, _, run, _) in enumerate(settings):
            t0 = time.perf_counter()
            out = run()
            times[i].append(time.perf_counter() - t0)
            if r == 0:
                outputs[i] = out
        print(f"  repeat {r + 1}/{repeats} done", file=sys.stderr)
    rows = []
    for i, (peer, method, setting, _, track) in enumerate(settings):
        rows.append(
            {
                "peer": peer,
                "method": method,
                "setting": setting,
                "time_s": statistics.median(times[i]),
                "time_min_s": min(times[i]),
                "time_p25_s": float(np.percentile(times[i], 25)),
                "time_p75_s": float(np.percentile(times[i], 75)),
                "time_max_s": max(times[i]),
                "repeats": repeats,
                "error_m": error_against(track(outputs[i]), ref),
            }
        )
    return rows


def machine():
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        rustc = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip()
    except OSError:
        rustc = "rustc (unknown)"
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    return {
        "nproc": os.cpu_count(),
        "cpu": cpu,
        "date": datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
        "load": load,
        "rustc": rustc,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "mujoco": mujoco.__version__,
    }


# --- ratios at equal or better accuracy --------------------------------------------------------
def ratios(rows, peer_prefix):
    """For each peer row: the fastest spacearm row with error <= the peer's, and the ratio."""
    sa = [r for r in rows if r["peer"] == "spacearm"]
    out = []
    for p in rows:
        if f"{p['peer']} {p['method']}" != peer_prefix:
            continue
        ok = [s for s in sa if s["error_m"] <= p["error_m"]]
        best = min(ok, key=lambda s: s["time_s"]) if ok else None
        out.append((p, best, p["time_s"] / best["time_s"] if best else None))
    return out


# --- output ------------------------------------------------------------------------------------
def factor(x):
    """2 significant digits, without exponent notation."""
    return f"{x:.2g}" if x < 100 else f"{x:.0f}"


def fmt_time(t):
    return f"{t * 1e3:.3g} ms" if t < 1 else f"{t:.3g} s"


def spread(r):
    """Quartiles and extremes relative to the median."""
    m = r["time_s"]
    rel = lambda k: (r[k] - m) / m * 100
    return (
        f"{rel('time_p25_s'):+.0f} / {rel('time_p75_s'):+.0f} % "
        f"({rel('time_min_s'):+.0f} / {rel('time_max_s'):+.0f} %)"
    )


def write_csv(rows, path):
    keys = [
        "peer",
        "method",
        "setting",
        "time_s",
        "time_min_s",
        "time_p25_s",
        "time_p75_s",
        "time_max_s",
        "repeats",
        "error_m",
    ]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore", lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{r[k]:.6e}" if isinstance(r[k], float) else r[k]) for k in keys})


def draw(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 6), dpi=110)
    styles = {"spacearm": "-o", "SciPy": "--s", "MuJoCo": ":^"}
    series = {}
    for r in rows:
        series.setdefault((r["peer"], r["method"]), []).append(r)
    for (peer, method), rs in series.items():
        rs = sorted(rs, key=lambda r: r["error_m"])
        ax.loglog(
            [r["error_m"] for r in rs],
            [r["time_s"] for r in rs],
            styles[peer],
            label=f"{peer} {method}",
            markersize=5,
        )
    ax.set_xlabel("max ender-displacement error over the first second (m)")
    ax.set_ylabel("median wall time for 6 s simulated (s)")
    ax.set_title("Work-precision: planar 2R arm, viscous joints (benches/peers)")
    ax.grid(True, which="both", alpha=0.3)
    ax.invert_xaxis()
    ax.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    fig.savefig(path)


def markdown(rows, info, checks, ratio_tables):
    lines = []
    lines.append(
        f"Generated by `benches/peers/run.sh` on {info['date']}, spacearm at "
        f"`{info['revision']}`: {info['nproc']} cores "
        f"({info['cpu']}), load average {info['load']} at the end; {info['rustc']}, "
        f"Python {info['python']}, NumPy {info['numpy']}, SciPy {info['scipy']}, "
        f"MuJoCo {info['mujoco']}. One thread each (OMP/OpenBLAS threads = 1, one MuJoCo data)."
    )
    lines.append("")
    iqr = [(r["time_p75_s"] - r["time_p25_s"]) / r["time_s"] for r in rows]
    rng = [(r["time_max_s"] - r["time_min_s"]) / r["time_s"] for r in rows]
    lines.append(
        f"Noise of the repeats, relative to each row's median: interquartile range "
        f"{statistics.median(iqr) * 100:.0f} % in the median row (largest "
        f"{max(iqr) * 100:.0f} %); min-to-max range {statistics.median(rng) * 100:.0f} % in the "
        f"median row (largest {max(rng) * 100:.0f} %)."
    )
    lines.append("")
    lines.append("Checks:")
    lines.append("")
    for c in checks:
        lines.append(f"- {c}")
    lines.append("")
    lines.append(
        "| peer | method | setting | median time (6 s) | quartiles (min / max) vs median | "
        "repeats | error (m) |"
    )
    lines.append("|---|---|---|---|---|---|---|")
    for r in rows:
        lines.append(
            f"| {r['peer']} | {r['method']} | {r['setting']} | {fmt_time(r['time_s'])} | "
            f"{spread(r)} | {r['repeats']} | {r['error_m']:.2e} |"
        )
    lines.append("")
    lines.append(
        "Ratios at equal or better accuracy (the peer's time over the fastest spacearm setting "
        "whose error is no larger):"
    )
    lines.append("")
    lines.append("| peer setting | its error (m) | its time | fastest spacearm at ≤ that error | time | ratio |")
    lines.append("|---|---|---|---|---|---|")
    for name, table in ratio_tables:
        for p, best, ratio in table:
            if best is None:
                lines.append(
                    f"| {name} {p['setting']} | {p['error_m']:.2e} | {fmt_time(p['time_s'])} | "
                    f"none | – | – |"
                )
            else:
                lines.append(
                    f"| {name} {p['setting']} | {p['error_m']:.2e} | {fmt_time(p['time_s'])} | "
                    f"{best['method']} {best['setting']} ({best['error_m']:.1e} m) | "
                    f"{fmt_time(best['time_s'])} | {ratio:.1f}× |"
                )
    lines.append("")
    for name, table, target in ratio_tables_with_targets(ratio_tables):
        got = [ratio for _, _, ratio in table if ratio]
        missing = [p for p, best, _ in table if best is None]
        if got:
            lo, hi = min(got), max(got)
            if lo >= target:
                verdict = "met"
            elif hi >= target:
                verdict = f"met at some settings, missed by up to {factor(target / lo)}×"
            else:
                verdict = f"missed by {factor(target / hi)}× to {factor(target / lo)}×"
            lines.append(
                f"- **spacearm vs {name}** at equal or better accuracy: {lo:.1f}× to {hi:.1f}× "
                f"faster over {len(got)} settings (target ≥ {target}×: {verdict})"
                + (f"; {len(missing)} settings more accurate than any spacearm run" if missing else "")
                + "."
            )
        else:
            lines.append(f"- **spacearm vs {name}**: no spacearm run is as accurate.")
    lines.append("")
    lines.append("![Work-precision diagram](figures/work_precision.png)")
    return "\n".join(lines)


TARGETS = {"MuJoCo RK4": 100, "SciPy DOP853": 300}


def ratio_tables_with_targets(ratio_tables):
    return [(name, table, TARGETS[name]) for name, table in ratio_tables]


def replace_section(doc_path, body):
    begin, end = "<!-- peers:begin -->", "<!-- peers:end -->"
    text = open(doc_path).read()
    block = f"{begin}\n{body}\n{end}"
    if begin in text and end in text:
        text = re.sub(re.escape(begin) + ".*?" + re.escape(end), lambda _: block, text, flags=re.S)
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    with open(doc_path, "w") as f:
        f.write(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spacearm", required=True, help="CSV of work_precision")
    ap.add_argument("--reference", required=True, help="CSV of work_precision --reference")
    ap.add_argument("--out-csv", required=True)
    ap.add_argument("--figure", required=True)
    ap.add_argument("--doc", required=True, help="docs/performance.md (section between markers)")
    ap.add_argument("--revision", default="unknown", help="the spacearm revision measured")
    ap.add_argument("--scipy-repeats", type=int, default=7)
    ap.add_argument("--mujoco-repeats", type=int, default=20)
    args = ap.parse_args()

    raw = read_csv(args.reference)
    ref = {
        "t": np.array([float(r["t"]) for r in raw]),
        "dx": np.array([float(r["ender_dx"]) for r in raw]),
        "dy": np.array([float(r["ender_dy"]) for r in raw]),
        "q": np.array([[float(r["theta1"]), float(r["theta2"])] for r in raw]),
    }
    checks = []

    # cross-check of the reference: SciPy DOP853 at rtol 1e-13
    run, track = scipy_runner("DOP853", 1e-13)
    sol = run()
    e = error_against(track(sol), ref)
    n = len(ref["t"])
    eq = float(np.max(np.abs(sol.y[:2, :n].T - ref["q"])))
    checks.append(
        f"reference (spacearm DOP853, rtol 1e-13, steps ≤ 0.1 ms) against SciPy DOP853 at rtol "
        f"1e-13 over the first second: ender {e:.1e} m, joint angles {eq:.1e} rad"
    )
    print(checks[-1], file=sys.stderr)
    checks.append(
        "so errors below about 1e-14 m in the table are at the level of the reference itself "
        "(and of round-off over 6000 steps): read them as 'at least as accurate as the reference'"
    )

    # MuJoCo's model against the reference, far below its integrator's error
    run, track = mujoco_runner("RK4", 2e-5)
    e = error_against(track(run()), ref)
    checks.append(
        f"MuJoCo model against the reference: RK4 at dt = 2e-5 s differs by {e:.1e} m over "
        f"the first second (RK4's error at that step), so the MJCF expresses the same equations"
    )
    print(checks[-1], file=sys.stderr)

    settings = []
    for method, rtols in [
        ("RK45", [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]),
        ("DOP853", [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12]),
        ("LSODA", [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12]),
    ]:
        for rtol in rtols:
            run, track = scipy_runner(method, rtol)
            settings.append(("SciPy", method, f"rtol={rtol:.0e}", run, track))
    print(f"SciPy: {len(settings)} settings × {args.scipy_repeats} repeats", file=sys.stderr)
    rows = measure(settings, args.scipy_repeats, ref)

    settings = []
    for integrator in ["RK4", "Euler", "implicitfast"]:
        for dt in [1e-3, 5e-4, 2.5e-4, 1e-4]:
            run, track = mujoco_runner(integrator, dt)
            settings.append(("MuJoCo", integrator, f"dt={dt:.2g}", run, track))
    print(f"MuJoCo: {len(settings)} settings × {args.mujoco_repeats} repeats", file=sys.stderr)
    rows += measure(settings, args.mujoco_repeats, ref)

    sa = []
    for r in read_csv(args.spacearm):
        sa.append(
            {
                "peer": "spacearm",
                "method": r["method"]
                .removeprefix("spacearm-")
                .upper()
                .replace("-HMAX", " step-capped"),
                "setting": r["setting"],
                "time_s": float(r["time_s"]),
                "time_min_s": float(r["time_min_s"]),
                "time_p25_s": float(r["time_p25_s"]),
                "time_p75_s": float(r["time_p75_s"]),
                "time_max_s": float(r["time_max_s"]),
                "repeats": int(r["repeats"]),
                "error_m": float(r["error_m"]),
            }
        )
    rows = sa + rows

    write_csv(rows, args.out_csv)
    os.makedirs(os.path.dirname(os.path.abspath(args.figure)), exist_ok=True)
    draw(rows, args.figure)
    tables = [("MuJoCo RK4", ratios(rows, "MuJoCo RK4")), ("SciPy DOP853", ratios(rows, "SciPy DOP853"))]
    info = machine()
    info["revision"] = args.revision
    replace_section(args.doc, markdown(rows, info, checks, tables))
    for name, table in tables:
        for p, best, ratio in table:
            got = f"{ratio:.1f}×" if ratio else "no spacearm setting that accurate"
            print(f"{name} {p['setting']}: error {p['error_m']:.1e} m, {got}", file=sys.stderr)


if __name__ == "__main__":
    main()
