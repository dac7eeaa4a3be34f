#!/usr/bin/env python3
"""Reference values of SciPy's not-a-knot cubic spline for spacearm's base-motion tables.

Writes crates/spacearm/tests/data/scipy_spline.json: for several tables (2, 3, 4 and many
points, uneven spacing, a table with a wide range of spacings), the knots, the values, and
`scipy.interpolate.CubicSpline(t, y)` (default bc_type='not-a-knot') with its first and
second derivatives at evaluation points inside and at the knots. The Rust test
crates/spacearm/tests/tables.rs rebuilds each spline with `spacearm::tables::CubicSpline` and
compares. Deterministic (seeded numpy.random.default_rng); only provenance.date_utc changes.

Usage: bash tools/scipy/run_spline.sh   (creates the venv of requirements.txt)
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import platform

import numpy as np
import scipy
from scipy.interpolate import CubicSpline

SEED = 20261212


def case(name, t, y, n_eval, rng):
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    s = CubicSpline(t, y)  # bc_type='not-a-knot', the default
    inside = np.sort(rng.uniform(t[0], t[-1], n_eval))
    x = np.concatenate((t, inside))
    return {
        "name": name,
        "t": t.tolist(),
        "y": y.tolist(),
        "x": x.tolist(),
        "value": s(x).tolist(),
        "first": s(x, 1).tolist(),
        "second": s(x, 2).tolist(),
    }


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--output", required=True)
    args = parser.parse_args()
    rng = np.random.default_rng(SEED)
    cases = [
        case("two-points", [0.0, 2.0], [1.0, -3.0], 5, rng),
        case("three-points", [0.0, 0.4, 1.5], [0.3, 1.1, -0.2], 7, rng),
        case("four-points", [-1.0, 0.0, 0.3, 2.0], [0.0, 1.0, 0.5, 2.5], 9, rng),
    ]
    # a telemetry-like record: uneven sampling of a smooth motion plus measurement noise
    t = np.cumsum(rng.uniform(0.005, 0.02, 400))
    t -= t[0]
    y = 0.2 * np.sin(2 * np.pi * 0.7 * t) + 0.01 * t * t + 1e-4 * rng.standard_normal(t.size)
    cases.append(case("uneven-400", t, y, 200, rng))
    # spacings over four decades
    t = np.concatenate(([0.0], np.cumsum(np.logspace(-4, 0, 30))))
    y = np.cos(3.0 * t) + rng.uniform(-0.1, 0.1, t.size)
    cases.append(case("graded-spacing", t, y, 60, rng))
    out = {
        "provenance": {
            "generator": "tools/scipy/generate_spline_reference.py",
            "command": "bash tools/scipy/run_spline.sh",
            "numpy": np.__version__,
            "scipy": scipy.__version__,
            "python": platform.python_version(),
            "seed": SEED,
            "call": "scipy.interpolate.CubicSpline(t, y) (bc_type='not-a-knot'); s(x), s(x, 1), s(x, 2)",
            "date_utc": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d"),
        },
        "cases": cases,
    }
    with open(args.output, "w") as f:
        json.dump(out, f, indent=1, allow_nan=False)
        f.write("\n")
    print(f"wrote {args.output}: {len(cases)} splines")


if __name__ == "__main__":
    main()
