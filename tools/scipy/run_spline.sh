#!/usr/bin/env bash
# Regenerates crates/spacearm/tests/data/scipy_spline.json with SciPy's CubicSpline.
#
# Creates (or reuses) the virtual environment tools/scipy/.venv (gitignored) with the pinned
# numpy and scipy of requirements.txt, then runs generate_spline_reference.py.
# Usage: bash tools/scipy/run_spline.sh   (from any directory)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="$here/.venv"

if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet --disable-pip-version-check -r "$here/requirements.txt"

cd "$root"
"$venv/bin/python" tools/scipy/generate_spline_reference.py \
    --output crates/spacearm/tests/data/scipy_spline.json
