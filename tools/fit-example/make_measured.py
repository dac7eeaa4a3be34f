#!/usr/bin/env python3
"""Make scenarios/fit/E1-I1-measured.csv, the "measurement" of docs/identification.md.

Simulates scenarios/fit/E1-I1-ground-test.toml with the spacearm CLI (`spacearm run`), keeps
every 5th sample (200 Hz) of `ender_dy` and `theta2` over its 3 s, and adds seeded Gaussian
noise as a sensor would: σ = 0.2 mm on ender_dy (a laser tracker) and σ = 1 mrad on theta2 (a
joint encoder). One ender_dy sample in 25 is a dropout (an empty cell, read as missing).
Python's standard library only; the noise comes from random.Random(2026), so the file is the
same on every machine and Python ≥ 3.2.

    python3 tools/fit-example/make_measured.py [path/to/spacearm]
"""

import csv
import random
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "fit" / "E1-I1-ground-test.toml"
OUT = ROOT / "scenarios" / "fit" / "E1-I1-measured.csv"
NOISE = {"ender_dy": 2e-4, "theta2": 1e-3}


def main() -> None:
    spacearm = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target" / "release" / "spacearm")
    rng = random.Random(2026)
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([spacearm, "run", "-q", str(SCENARIO), "--out", f"{tmp}/run"], check=True)
        with open(f"{tmp}/run/timeseries.csv", newline="") as f:
            rows = list(csv.DictReader(f))[::5]
    with open(OUT, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["t", *NOISE])
        for k, row in enumerate(rows):
            cells = [row["t"]]
            for name, sigma in NOISE.items():
                value = float(row[name]) + sigma * rng.gauss(0.0, 1.0)
                cells.append("" if name == "ender_dy" and k % 25 == 7 else repr(value))
            w.writerow(cells)
    print(f"wrote {OUT} ({len(rows)} samples)")


if __name__ == "__main__":
    main()
