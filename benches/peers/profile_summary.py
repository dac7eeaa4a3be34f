"""Summarise two callgrind_annotate listings (inclusive, and self with --threshold=100).

    python3 profile_summary.py INCLUSIVE.txt SELF.txt SETTING REPEATS

Inclusive costs of the few functions that are never inlined (the integrator's solve, the
right-hand side it calls, `forward`) give the split between integrating and writing output rows;
self costs grouped by the source file the instructions come from (which survives inlining: an
inlined `kinematics::update` still reports kinematics.rs) give the stages.
"""

import re
import sys
from collections import defaultdict

LINE = re.compile(r"\s*([\d,]+) \(\s*[\d.]+%\)\s+(.*)")


def rows(path):
    out = []
    with open(path) as f:
        for line in f:
            m = LINE.match(line)
            if m:
                out.append((int(m.group(1).replace(",", "")), m.group(2)))
    return out


def incl(rs, pattern):
    hits = [ir for ir, name in rs if re.search(pattern, name)]
    return max(hits) if hits else 0


def group(name):
    """The bucket of one self-cost line 'file:function [object]'."""
    file, _, func = name.partition(":")
    func = func.split(" [")[0]
    if "libm" in name or "/math/" in file or "ieee754" in file:
        return "libm " + re.sub(r"^__|_fma$", "", func.split("@")[0])
    if "malloc" in file or re.search(r"__rust_(alloc|dealloc|realloc)|__rdl_|alloc/src/alloc\.rs", name):
        return "heap allocation / free"
    if "memmove" in file or "memcpy" in func or "memset" in file:
        return "memcpy / memset"
    m = re.search(r"crates/spacearm/src/(\w+)\.rs", file)
    if m:
        return f"spacearm {m.group(1)}.rs"
    m = re.search(r"spacearm::(\w+)::", func)
    if m and "differential_equations" not in func.split("spacearm::")[0]:
        return f"spacearm {m.group(1)}.rs"
    if "differential-equations" in file or "differential_equations" in func:
        return "differential-equations (stages, error control, dense output)"
    return "other (std, core)"


def main():
    inc, slf, setting, repeats = rows(sys.argv[1]), rows(sys.argv[2]), sys.argv[3], int(sys.argv[4])
    total = incl(inc, r"^PROGRAM TOTALS")
    pct = lambda x: f"{100 * x / total:5.1f} %"
    solve = incl(inc, r"src/ivp\.rs:differential_equations::ivp::IVP<")
    diff = incl(inc, r"spacearm::simulate::Rhs as .*::diff \[")
    forward = incl(inc, r"spacearm::dynamics::forward \[")
    interp = incl(inc, r"Interpolation<T,Y> for .*::interpolate \[")
    print(f"setting {setting}: {total / repeats:,.0f} instructions per 6 s run")
    print()
    print("inclusive:")
    print(f"  {pct(solve)}  integrator (differential-equations solve), of which")
    print(f"  {pct(diff)}    right-hand side called by the integrator (Rhs::diff -> forward)")
    print(f"  {pct(interp)}    dense-output interpolation at the output samples")
    print(f"  {pct(total - solve)}  outside the integrator: output rows (forward again at every sample, the columns)")
    print(f"  {pct(forward)}  forward, all callers")
    print()
    print("self cost by source:")
    buckets = defaultdict(int)
    for ir, name in slf:
        if name.startswith("PROGRAM TOTALS"):
            continue
        buckets[group(name)] += ir
    for name, ir in sorted(buckets.items(), key=lambda kv: -kv[1]):
        if ir / total >= 0.005:
            print(f"  {pct(ir)}  {name}")


if __name__ == "__main__":
    main()
