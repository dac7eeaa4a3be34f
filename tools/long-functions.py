#!/usr/bin/env python3
"""Functions longer than LIMIT lines (from the `fn` line to its closing brace) under the given
source folders; exits 1 if there is one.

Usage: tools/long-functions.py LIMIT DIR...   (.ci/run: 90 for the core and the CLI)
Braces are counted outside string literals and `//` comments, which is enough for this code."""
import os, re, sys

limit = int(sys.argv[1])
found = 0
for root in sys.argv[2:]:
    for d, _, fs in sorted(os.walk(root)):
        for f in sorted(fs):
            if not f.endswith(".rs"):
                continue
            p = os.path.join(d, f)
            lines = open(p).read().split("\n")
            for i, l in enumerate(lines):
                m = re.match(r"\s*(pub(\([^)]*\))?\s+)?(const\s+)?(async\s+)?(unsafe\s+)?fn\s+(\w+)", l)
                if not m:
                    continue
                depth, started = 0, False
                for j in range(i, len(lines)):
                    s = re.sub(r'"(\\.|[^"\\])*"', '""', lines[j])
                    s = re.sub(r"//.*", "", s)
                    s = re.sub(r"'.'", "", s)
                    if not started and ";" in s and "{" not in s:
                        break  # a declaration without a body
                    depth += s.count("{") - s.count("}")
                    started = started or "{" in s
                    if started and depth <= 0:
                        if j - i + 1 > limit:
                            found += 1
                            print(f"{p}:{i + 1}: {m.group(6)}: {j - i + 1} lines")
                        break
print(f"functions over {limit} lines: {found}")
sys.exit(1 if found else 0)
