#!/usr/bin/env bash
# Regenerates crates/spacearm/tests/data/pinocchio_dynamics.json and
# crates/spacearm/tests/data/pinocchio_trajectories.json with Pinocchio.
# Creates tools/pinocchio/.venv (git-ignored) on first use.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/.venv"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$here/requirements.txt"
cd "$here/../.."
exec "$venv/bin/python" tools/pinocchio/generate_reference.py "$@"
