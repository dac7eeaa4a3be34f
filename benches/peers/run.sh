#!/usr/bin/env bash
# spacearm beside SciPy and MuJoCo on the peer problem (benches/peers/peers.py has its definition).
#
#   benches/peers/run.sh            # about 3-5 minutes on 2 shared cores
#
# 1. builds benches/peers/.venv from PyPI (pinned: requirements.txt) unless it is already there;
# 2. builds and runs the Rust `work_precision` program (release), which prints spacearm's
#    work-precision CSV and writes the reference run's first second;
# 3. runs peers.py: SciPy solve_ivp and MuJoCo on the same problem, then writes
#    benches/peers/results.csv, docs/figures/work_precision.png and the section of
#    docs/performance.md between <!-- peers:begin --> and <!-- peers:end -->;
# 4. builds the `spacearm` CLI (release) and runs whole_process.py: the same arm over 60 s, each
#    peer one whole process (spacearm run, a MuJoCo script, a SciPy script), into
#    benches/peers/whole_process.csv and the section between <!-- peers-60s:begin --> and
#    <!-- peers-60s:end -->.
#
# Environment: REPEATS (spacearm, default 50), SCIPY_REPEATS (7), MUJOCO_REPEATS (20),
# WHOLE_REPEATS (spacearm processes, 21), WHOLE_PEER_REPEATS (MuJoCo and SciPy processes, 5),
# ONLY=whole (step 4 alone), SPACEARM_REV (the revision named in the doc; default
# `git describe --always --dirty`).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="$here/.venv"
target="${CARGO_TARGET_DIR:-$root/target}"

if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$here/requirements.txt"

# one thread per peer: the comparison is per core
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1

# what was measured: the work tree's commit, "-dirty" if it has uncommitted changes
rev="${SPACEARM_REV:-$(git -C "$root" describe --always --dirty 2>/dev/null || echo unknown)}"

if [ "${ONLY:-}" != whole ]; then
  (cd "$root" && cargo build --release --quiet -p spacearm-bench --bin work_precision)
  work="$(mktemp -d)"
  trap 'rm -rf "$work"' EXIT
  echo "spacearm: work_precision --repeats ${REPEATS:-50}" >&2
  "$target/release/work_precision" --repeats "${REPEATS:-50}" \
    --reference "$work/reference.csv" > "$work/spacearm.csv"

  "$venv/bin/python" "$here/peers.py" --revision "$rev" \
    --spacearm "$work/spacearm.csv" --reference "$work/reference.csv" \
    --scipy-repeats "${SCIPY_REPEATS:-7}" --mujoco-repeats "${MUJOCO_REPEATS:-20}" \
    --out-csv "$here/results.csv" \
    --figure "$root/docs/figures/work_precision.png" \
    --doc "$root/docs/performance.md"
  echo "wrote benches/peers/results.csv, docs/figures/work_precision.png, docs/performance.md" >&2
fi

(cd "$root" && cargo build --release --quiet -p spacearm-cli)
echo "whole process, 60 s: spacearm ${WHOLE_REPEATS:-21}, peers ${WHOLE_PEER_REPEATS:-5} repeats" >&2
"$venv/bin/python" "$here/whole_process.py" --revision "$rev" \
  --spacearm "$target/release/spacearm" \
  --spacearm-repeats "${WHOLE_REPEATS:-21}" --peer-repeats "${WHOLE_PEER_REPEATS:-5}" \
  --out-csv "$here/whole_process.csv" --doc "$root/docs/performance.md"
echo "wrote benches/peers/whole_process.csv, docs/performance.md" >&2
