#!/usr/bin/env python3
"""Writes scenarios/free-floating/E*-I*.toml: the paper's 15 cases on a free-floating spacecraft.

Each case keeps the paper's arm, joints and impact (initial state, ender pulse, capture) and
replaces the prescribed base motion of its excitation by the forces that would give the *rigid*
system (the arm locked at rest on the spacecraft) that same motion:

  E1  v = (5, 5) m/s           -> the spacecraft coasts: base velocity (5, 5) m/s at t = 0
  E2  a = (5, -5) m/s^2        -> a thrust F = m_sys a through the system's centre of mass (a
                                  force at the base's centre and the moment that cancels its
                                  lever about the system's centre), for the whole run
  E3  w = 0.5 cos(2 pi t)      -> an undamped attitude loop of 1 Hz, kp = I_sys (2 pi)^2, kd = 0,
                                  started at rate 0.5 rad/s (and the velocity of O that keeps the
                                  system's centre of mass at rest): theta0 = 0.5/(2 pi) sin(2 pi t)
  E4, E5  E3 + a rate noise    -> E3 + a torque noise on the base with the PSD of I_sys dw/dt,
                                  (2 pi f I_sys)^2 S_w(f), as a `table` spectrum

m_sys and I_sys (about the system's centre of mass) are those of the spacecraft with the arm at
rest (and, after a capture, with the target). The spacecraft is an ESPA-class small satellite
(see SPACECRAFT below). The Rust test `free_floating_cases` (crates/spacearm-cli/tests) checks
every one of these relations in the written files, so the files and this description cannot
drift apart.

Run from the repository root: python3 tools/free_floating/make_cases.py (no dependencies).
"""

import math
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "scenarios" / "paper"
OUT = ROOT / "scenarios" / "free-floating"

# An ESPA-class secondary satellite: at most 400 lb (181 kg) in a 24 x 28 x 38 in
# (0.610 x 0.711 x 0.965 m) envelope per port of the EELV Secondary Payload Adapter (Moog CSA
# Engineering, ESPA user's guide). Taken as a uniform box of 180 kg filling the envelope, the
# arm's plane spanned by the 0.965 m and 0.711 m edges, the arm mounted at the centre of a
# 0.711 x 0.610 m face.
BOX = (0.9652, 0.7112)  # m, in the arm's plane (x along the 38 in edge)
MASS = 180.0
INERTIA = round(MASS * (BOX[0] ** 2 + BOX[1] ** 2) / 12.0, 2)  # about z: 21.56 kg m^2
MOUNT = (round(BOX[0] / 2.0, 4), 0.0)  # 0.4826 m

PAPER_LINK = {"length": 0.15, "com": 0.075, "mass": 2.0, "inertia": 0.04}


def rigid(captured):
    """Mass, centre of mass (relative to O, base frame) and inertia about it of the spacecraft
    with the paper's arm at rest (straight along x) and, if `captured`, the 1 kg point target at
    the ender."""
    bodies = [(MASS, (-MOUNT[0], -MOUNT[1]), INERTIA)]
    x = 0.0
    for _ in range(2):
        bodies.append((PAPER_LINK["mass"], (x + PAPER_LINK["com"], 0.0), PAPER_LINK["inertia"]))
        x += PAPER_LINK["length"]
    if captured:
        bodies.append((1.0, (x, 0.0), 0.0))
    m = sum(b[0] for b in bodies)
    c = tuple(sum(b[0] * b[1][k] for b in bodies) / m for k in range(2))
    i = sum(b[2] + b[0] * ((b[1][0] - c[0]) ** 2 + (b[1][1] - c[1]) ** 2) for b in bodies)
    return m, c, i


def g(x):
    """A number as TOML writes it back (shortest round trip; no negative zero)."""
    return repr(float(x) + 0.0)


def vec(v):
    return "[" + ", ".join(g(x) for x in v) + "]"


EXCITATION = {
    "E1": "Excitation 1 on a free base: the spacecraft coasts at v = {5, 5} m/s (no actuator acts).",
    "E2": "Excitation 2 on a free base: a thrust gives the rigid system a = {5, -5} m/s^2: a force\n"
    "# m_sys a at the base's centre of mass and the moment that puts it through the system's\n"
    "# centre of mass, for the whole run (m_sys = spacecraft + arm (+ target once captured)).",
    "E3": "Excitation 3 on a free base: an undamped 1 Hz attitude loop (kp = I_sys (2 pi 1 Hz)^2,\n"
    "# kd = 0) started at omega = 0.5 rad/s rings as omega = 0.5 cos(2 pi t), the paper's rotation,\n"
    "# for the rigid system (I_sys: about the system's centre of mass, arm at rest, no target).",
    "E4": "Excitation 4 on a free base: Excitation 3's attitude loop, plus a random torque on the\n"
    "# base with the PSD of I_sys times the derivative of the paper's narrow-band rate noise\n"
    "# (2 Hz peak, rms 0.5 rad/s): S_tau(f) = (2 pi f I_sys)^2 S_omega(f), tabulated.",
    "E5": "Excitation 5 on a free base: Excitation 3's attitude loop, plus a random torque on the\n"
    "# base with the PSD of I_sys times the derivative of the paper's broad-band rate noise\n"
    "# (0-10 Hz, rms 0.1 rad/s): S_tau(f) = (2 pi f I_sys)^2 S_omega(f), tabulated.",
}

IMPACT = {
    "I1": "Impact 1: at t = 0, theta = {0, 0} rad and theta_dot = {2, 2} rad/s; the joints are locked\n"
    "# suddenly (the springs hold the arm at theta_rest = 0).",
    "I2": "Impact 2: F = {0, 100} N on the ender for 0.2 s (the target slides off).",
    "I3": "Impact 3: the same pulse, then the 1 kg target is captured at the ender (moving with it).",
}


def peak_psd(f, centre, bandwidth, rms):
    """The paper's `peak` rate PSD, a Gaussian truncated at +-4 sigma, scaled to rms."""
    sigma = bandwidth / 2.0
    lo, hi = max(0.0, centre - 4 * sigma), centre + 4 * sigma
    norm = sigma * math.sqrt(2 * math.pi) * 0.5 * (
        math.erf((hi - centre) / (sigma * math.sqrt(2))) - math.erf((lo - centre) / (sigma * math.sqrt(2)))
    )
    return rms**2 * math.exp(-0.5 * ((f - centre) / sigma) ** 2) / norm


def torque_table(dist, i_sys):
    """Frequencies (Hz) and (2 pi f I_sys)^2 S_omega(f) ((N m)^2/Hz) of a paper rate noise."""
    if dist["spectrum"] == "peak":
        c, bw = dist["centre"], dist["bandwidth"]
        lo, hi = max(0.0, c - 2 * bw), c + 2 * bw
        n = 41
        s = lambda f: peak_psd(f, c, bw, dist["rms"])  # noqa: E731
    else:
        lo, hi = dist.get("low", 0.0), dist["high"]
        n = 41
        s = lambda f: dist["rms"] ** 2 / (hi - lo)  # noqa: E731
    freqs = [lo + (hi - lo) * k / (n - 1) for k in range(n)]
    return freqs, [float(f"{(2 * math.pi * f * i_sys) ** 2 * s(f):.6e}") for f in freqs]


def case(name):
    paper = tomllib.loads((PAPER / f"{name}.toml").read_text())
    exc, imp = name.split("-")
    captured_at = [c["time"] for c in paper.get("capture", [])]
    m0, c0, i0 = rigid(False)
    out = [
        f"# Case {name} of Table 2 (Han, Zhang, Liu & Han, JVE 2013) on a free-floating spacecraft.",
        "# The spacecraft: an ESPA-class small satellite, at most 400 lb (181 kg) in the 24 x 28 x 38 in",
        "# (0.610 x 0.711 x 0.965 m) envelope of an EELV Secondary Payload Adapter port (Moog CSA",
        "# Engineering, ESPA user's guide): 180 kg, a uniform box filling the envelope, the arm's plane",
        "# spanned by its 0.965 m and 0.711 m edges: I = m (0.965^2 + 0.711^2)/12 = 21.56 kg m^2 about",
        "# its centre; the arm mounted at the centre of a 0.711 x 0.610 m face, 0.4826 m from it.",
        f"# {EXCITATION[exc]}",
        f"# {IMPACT[imp]}",
        "# The arm and joints are the paper's (Table 1, 3.1). Written by tools/free_floating/make_cases.py;",
        "# the relations above are checked by the test `free_floating_cases`.",
        "",
        f'name = "{name}"',
        f"duration = {g(paper['duration'])}",
        f"output_rate = {g(paper['output_rate'])}",
        "",
        "[base]",
        "free = true",
        f"mass = {g(MASS)}".ljust(27) + " # kg",
        f"inertia = {g(INERTIA)}".ljust(27) + " # kg m^2 about the spacecraft's centre of mass",
        f"mount = {vec(MOUNT)}".ljust(27) + " # joint 1 relative to the spacecraft's centre of mass (m)",
    ]
    velocity, rate = [0.0, 0.0], 0.0
    tables = []
    if exc == "E1":
        velocity = paper["base"]["velocity"]
    if exc in ("E3", "E4", "E5"):
        rot = paper["base"]["rotation"]
        assert rot.get("phase", 0.0) == 0.0
        w0 = 2 * math.pi * rot["frequency"]
        rate = rot["rate_amplitude"]
        # rigid rotation about the system's centre of mass: v_O = omega z x (O - c)
        velocity = [-rate * (0.0 - c0[1]), rate * (0.0 - c0[0])]
        tables.append(
            "\n".join([
                "",
                "[base.attitude]             # the 1 Hz loop that rings as the paper's rotation",
                f"kp = {g(round(i0 * w0 * w0, 6))}".ljust(27) + " # N m/rad: I_sys (2 pi f)^2",
                "kd = 0.0                    # undamped, like the paper's steady rotation",
                "target = 0.0",
            ])
        )
    out += [
        f"velocity = {vec(velocity)}".ljust(27) + " # m/s, O at t = 0, world frame",
        f"rate = {g(rate)}".ljust(27) + " # rad/s at t = 0",
    ]
    out += tables
    if exc == "E2":
        a = paper["base"]["acceleration"]
        edges = [0.0] + captured_at + [paper["duration"]]
        for k, (t0, t1) in enumerate(zip(edges[:-1], edges[1:])):
            m, c, _ = rigid(k > 0)
            # the force at the base's centre (-mount from O) and the moment of its lever about c
            force = [m * a[0], m * a[1]]
            lever = (-MOUNT[0] - c[0], -MOUNT[1] - c[1])
            moment = -(lever[0] * force[1] - lever[1] * force[0])
            label = "with the target" if k > 0 else "spacecraft and arm"
            out += [
                "",
                f"[[base.load]]               # thrust: m_sys a ({label}, m_sys = {g(m)} kg)",
                f"start = {g(t0)}",
                f"duration = {g(round(t1 - t0, 12))}",
                f"force = {vec([round(x, 9) for x in force])}",
                f"moment = {g(round(moment, 9))}".ljust(27) + " # N m: through the system's centre of mass",
            ]
    for d in paper["base"].get("disturbance", []):
        freqs, psd = torque_table(d, i0)
        out += [
            "",
            f"[[base.disturbance]]        # I_sys d(omega)/dt of the paper's {d['spectrum']} rate noise",
            'channel = "torque"',
            'spectrum = "table"',
            f"frequencies = {vec([round(f, 9) for f in freqs])}",
            f"psd = {vec(psd)}  # (N m)^2/Hz",
            f"seed = {d['seed']}",
        ]
    if "initial" in paper:
        out += ["", "[initial]", f"angles = {vec(paper['initial']['angles'])}", f"rates = {vec(paper['initial']['rates'])}"]
    for ld in paper.get("load", []):
        out += ["", "[[load]]", f"start = {g(ld['start'])}", f"duration = {g(ld['duration'])}",
                f"force = {vec(ld['force'])}", f"moment = {g(ld.get('moment', 0.0))}"]
    for c in paper.get("capture", []):
        out += ["", "[[capture]]", f"time = {g(c['time'])}", f"mass = {g(c['mass'])}",
                f"inertia = {g(c.get('inertia', 0.0))}", f"offset = {g(c.get('offset', 0.0))}"]
    return "\n".join(out) + "\n"


def main():
    OUT.mkdir(exist_ok=True)
    for e in range(1, 6):
        for i in range(1, 4):
            name = f"E{e}-I{i}"
            (OUT / f"{name}.toml").write_text(case(name))
    print(f"wrote 15 cases to {OUT.relative_to(ROOT)}; spacecraft {MASS} kg, {INERTIA} kg m^2, mount {MOUNT}")


if __name__ == "__main__":
    main()
