#!/usr/bin/env python3
"""Writes scenarios/examples/telemetry.csv and scenarios/examples/push.csv.

telemetry.csv is a synthetic stand-in for base telemetry recorded in flight (columns t, x, y,
angle: O's position in the world frame, m, and the base angle, rad, at 20 Hz over 0-10.5 s): a
slow drift, a 0.4 Hz sway and a 1.5 Hz attitude wobble, rounded to the precision of a typical
telemetry channel (0.1 mm, 10 µrad). push.csv is a measured-looking ender load (t, fx, fy, mz):
a ramped push of the ender over 1-2 s. Plain Python (no packages); deterministic.

Usage: python3 tools/examples/make_telemetry.py
"""

import math
from pathlib import Path

OUT = Path(__file__).resolve().parents[2] / "scenarios" / "examples"


def telemetry():
    rows = ["# synthetic base telemetry (tools/examples/make_telemetry.py): t s, x m, y m, angle rad",
            "t,x,y,angle"]
    for k in range(0, 211):
        t = k * 0.05
        x = 0.002 * t + 0.01 * math.sin(2 * math.pi * 0.4 * t)
        y = -0.001 * t + 0.005 * (1 - math.cos(2 * math.pi * 0.4 * t))
        angle = 0.02 * math.sin(2 * math.pi * 1.5 * t) * math.exp(-0.1 * t)
        rows.append(f"{t:.2f},{x:.4f},{y:.4f},{angle:.5f}")
    return "\n".join(rows) + "\n"


def push():
    rows = ["# a ramped ender push (tools/examples/make_telemetry.py): t s, fx N, fy N, mz N·m",
            "t,fx,fy,mz"]
    for t, f in [(1.0, 0.0), (1.2, 40.0), (1.8, 40.0), (2.0, 0.0)]:
        rows.append(f"{t},{0.0},{f},{0.0}")
    return "\n".join(rows) + "\n"


if __name__ == "__main__":
    (OUT / "telemetry.csv").write_text(telemetry())
    (OUT / "push.csv").write_text(push())
