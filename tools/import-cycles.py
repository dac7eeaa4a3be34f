#!/usr/bin/env python3
"""Import cycles between sibling modules, at every level of every crate under crates/.

Each .rs file is a module (foo.rs / foo/mod.rs -> foo). A path `crate::a::b::X` or `super::X`
(in `use` lines and in code; comments and #[cfg(test)] mod tests are dropped) is an edge to the
longest module it names. An edge a::x -> a::y::z counts as x -> y between the siblings x, y of a.
Prints the strongly connected components of size > 1 among each module's children and exits 1
if there is one. Usage: tools/import-cycles.py [WORKSPACE_ROOT]"""
import os, re, sys
root = sys.argv[1] if len(sys.argv) > 1 else "."
found = 0
def modpath(src, p):
    parts = os.path.relpath(p, src)[:-3].split(os.sep)
    if parts[-1] in ("mod", "lib", "main"): parts = parts[:-1]
    return tuple(parts)
def expand(g):
    # a::{b, c::{d, e}} -> [a::b, a::c::d, a::c::e] (shallow enough for our uses)
    m = re.match(r"^((?:\w+::)*)\{(.*)\}$", g, re.S)
    if not m: return [g]
    pre, body = m.group(1), m.group(2)
    out, depth, cur = [], 0, ""
    for ch in body:
        if ch == "{": depth += 1
        if ch == "}": depth -= 1
        if ch == "," and depth == 0: out.append(cur); cur = ""
        else: cur += ch
    out.append(cur)
    return [x for part in out if part.strip() for x in expand(pre + part.strip())]
for crate in sorted(os.listdir(os.path.join(root, "crates"))):
    src = os.path.join(root, "crates", crate, "src")
    if not os.path.isdir(src): continue
    files = [os.path.join(d, f) for d, _, fs in os.walk(src) for f in fs if f.endswith(".rs")]
    mods = {modpath(src, f): f for f in files if "/bin/" not in f}
    edges = set()
    for m, f in mods.items():
        text = open(f).read()
        text = re.split(r"#\[cfg\(test\)\]\s*mod tests", text)[0]
        text = re.sub(r"//[^\n]*", "", text)
        for hit in re.finditer(r"\b(crate|super)::((?:\w+::)*(?:\{[^;]*?\}(?=\s*;)|\w+))", text):
            base = () if hit.group(1) == "crate" else m[:-1]  # `super` of module m
            for path in expand(hit.group(2)):
                segs = [s for s in path.split("::") if s and s != "self"]
                t = base
                for s in segs:
                    if s == "super": t = t[:-1]; continue
                    if t + (s,) in mods: t = t + (s,)
                    else: break
                if t != m and t != () and not (m[:len(t)] == t):
                    edges.add((m, t))
    # per parent: edges between its children
    parents = {k[:-1] for k in mods if k}
    for par in sorted(parents):
        kids = {k[len(par)] for k in mods if len(k) > len(par) and k[:len(par)] == par}
        g = {}
        for a, b in edges:
            if a[:len(par)] == par and b[:len(par)] == par and len(a) > len(par) and len(b) > len(par):
                x, y = a[len(par)], b[len(par)]
                if x != y: g.setdefault(x, set()).add(y)
        idx, low, st, on, sccs, c = {}, {}, [], set(), [], [0]
        def dfs(v):
            idx[v] = low[v] = c[0]; c[0] += 1; st.append(v); on.add(v)
            for w in g.get(v, ()):
                if w not in idx: dfs(w); low[v] = min(low[v], low[w])
                elif w in on: low[v] = min(low[v], idx[w])
            if low[v] == idx[v]:
                comp = []
                while True:
                    w = st.pop(); on.discard(w); comp.append(w)
                    if w == v: break
                if len(comp) > 1: sccs.append(sorted(comp))
        for v in list(g):
            if v not in idx: dfs(v)
        for comp in sccs:
            found += 1
            print(f"{crate}: in {'::'.join(('crate',) + par)}: cycle {comp}")
            for a in comp: print("    ", a, "->", sorted(g.get(a, set()) & set(comp)))
    print(f"{crate}: {len(mods)} modules, {len(edges)} import edges")
print("cycles:", found)
sys.exit(1 if found else 0)
