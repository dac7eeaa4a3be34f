#!/usr/bin/env bash
# Build the Python module `spacearm` into a venv and run its tests.
#
#   crates/spacearm-py/run-tests.sh [pytest arguments]
#
# Needs only Python >= 3.11 (`python3`, or $PYTHON) and cargo; PyPI for the three pinned
# packages on the first run. The venv lives in crates/spacearm-py/.venv (gitignored) and is
# reused: a second run only rebuilds what changed. Exits non-zero when anything fails.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/.venv"
python="${PYTHON:-python3}"

# the pins (build backend, test runner, and the NumPy the tests run against)
pins="maturin==1.16.0 pytest==9.2.0 numpy==2.4.6"

# the venv, made once, re-made when the pins change
if [ ! -x "$venv/bin/python" ]; then
    "$python" -c 'import sys; sys.exit(sys.version_info < (3, 11))' || {
        echo "run-tests.sh: $python is $("$python" --version 2>&1); Python >= 3.11 is needed (set PYTHON=)" >&2
        exit 2
    }
    "$python" -m venv "$venv"
fi
if [ "$(cat "$venv/.pins" 2>/dev/null)" != "$pins" ]; then
    # shellcheck disable=SC2086 # the pins are separate words
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check $pins
    echo "$pins" > "$venv/.pins"
fi

# build (release, the workspace's target/) and install the extension into the venv
VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" \
    "$venv/bin/maturin" develop --release --quiet --manifest-path "$here/Cargo.toml"

# the tests
cd "$here"
exec "$venv/bin/python" -m pytest "$@"
