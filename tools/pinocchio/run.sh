#!/usr/bin/env bash
# Regenerates the Pinocchio reference data of crates/spacearm/tests/data/:
#   pinocchio_dynamics.json, pinocchio_trajectories.json            (generate_reference.py)
#   pinocchio_free_dynamics.json, pinocchio_free_trajectories.json  (generate_free_base.py)
#   pinocchio_input_dynamics.json, pinocchio_input_trajectories.json (generate_inputs.py)
# `run.sh` runs the three scripts; `run.sh prescribed`, `run.sh free` or `run.sh inputs` runs one.
# Creates tools/pinocchio/.venv (git-ignored) on first use.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/.venv"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$here/requirements.txt"
cd "$here/../.."
which="${1:-all}"
case "$which" in
    all|prescribed|free|inputs) ;;
    *) echo "usage: $0 [all|prescribed|free|inputs]" >&2; exit 2 ;;
esac
if [ "$which" = all ] || [ "$which" = prescribed ]; then
    "$venv/bin/python" tools/pinocchio/generate_reference.py
fi
if [ "$which" = all ] || [ "$which" = free ]; then
    "$venv/bin/python" tools/pinocchio/generate_free_base.py
fi
if [ "$which" = all ] || [ "$which" = inputs ]; then
    "$venv/bin/python" tools/pinocchio/generate_inputs.py
fi
