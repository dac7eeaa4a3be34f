#!/usr/bin/env bash
# Where spacearm's time goes on the peer problem: callgrind on the work_precision program at one
# setting, counting instructions only inside the timed runs, summarised by stage.
#
#   benches/peers/profile.sh [METHOD:VALUE]     # default dop853:1e-9; needs valgrind
#
# Instruction counts, not time: a cache miss or a slow libm call costs more than its share here,
# but the counts are exact and the same on every run, which wall time on a shared machine is not.
set -euo pipefail
setting="${1:-dop853:1e-9}"
root="$(cd "$(dirname "$0")/../.." && pwd)"
(cd "$root" && cargo build --release --quiet -p spacearm-bench --bin work_precision)
out="$(mktemp)"
trap 'rm -f "$out"' EXIT
valgrind --tool=callgrind --callgrind-out-file="$out" "--toggle-collect=spacearm_bench::time_repeats*" \
  "$root/target/release/work_precision" --only "$setting" --repeats 10 > /dev/null 2>&1
summary="$(dirname "$0")/profile_summary.py"
callgrind_annotate --auto=no --inclusive=yes "$out" 2> /dev/null > "$out.incl"
callgrind_annotate --auto=no --threshold=100 "$out" 2> /dev/null > "$out.self"
python3 "$summary" "$out.incl" "$out.self" "$setting" 10
rm -f "$out.incl" "$out.self"
