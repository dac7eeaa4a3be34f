#!/usr/bin/env python3
"""Reference data for the spacearm Rust crate, computed with Pinocchio.

Writes (relative to the repository root):

  crates/spacearm/tests/data/pinocchio_dynamics.json
      Single-instant dynamics of planar N-link arms on a moving base
      (mass matrix, bias, load torque, joint accelerations, ender displacement).
  crates/spacearm/tests/data/pinocchio_trajectories.json
      Reference trajectories integrated with scipy's DOP853, Pinocchio
      evaluating the dynamics at every right-hand-side call.

Every number written comes from Pinocchio (rigid-body algorithms) plus the
joint force laws below.  An independent hand-written planar Newton-Euler
model (``planar_*`` functions, plain numpy, no Pinocchio) and Pinocchio's ABA
on the full model are used only to cross-check; the script aborts if any check
fails.  See README.md beside this file for the conventions.

Run through ``tools/pinocchio/run.sh`` (creates the venv with the pinned
versions); the script itself takes no arguments.
"""

from __future__ import annotations

import math
import sys
import tomllib
from pathlib import Path

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).resolve().parent))
import refdata as rd  # noqa: E402  (scenario text, provenance, JSON files)
from refdata import DATA_DIR, FRICTION_KEYS  # noqa: E402,F401  (also used by the other scripts)

SEED = 20240607
N_RANDOM_PER_SIZE = 40

GENERATOR = "generate_reference.py"
DYNAMICS_PATH = DATA_DIR / "pinocchio_dynamics.json"
TRAJECTORIES_PATH = DATA_DIR / "pinocchio_trajectories.json"

# The paper's arm (used as the default for omitted [[link]]/[[joint]] tables).
PAPER_LINK = {"length": 0.15, "com": 0.075, "mass": 2.0, "inertia": 0.04}
PAPER_JOINT = {
    "stiffness": 250.0,
    "rest_angle": 0.0,
    "friction": {
        "model": "stribeck-tanh",
        "viscous": 1.5,
        "coulomb": 0.2,
        "stribeck": 0.2,
        "coulomb_sharpness": 1.0,
        "stribeck_sharpness": 1.0,
    },
}

# --------------------------------------------------------------------------
# Pinocchio model
# --------------------------------------------------------------------------


class Arm:
    """Pinocchio model of the base joint + N links (+ optional captured targets)."""

    def __init__(self, links, captures=()):
        self.links = [dict(l) for l in links]
        self.n = len(links)
        model = pin.Model()
        # Joint index 1: the base rotation (prescribed), at the world origin.
        parent = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "base")
        # The base body itself is massless: its motion is prescribed, so its
        # inertia never enters rows/cols 1..N.
        placement = pin.SE3.Identity()  # joint 1 sits on the base origin
        for i, link in enumerate(self.links):
            jid = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{i + 1}")
            inertia = pin.Inertia(
                float(link["mass"]),
                np.array([float(link["com"]), 0.0, 0.0]),
                float(link["inertia"]) * np.eye(3),
            )
            model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
            parent = jid
            placement = pin.SE3(np.eye(3), np.array([float(link["length"]), 0.0, 0.0]))
        self.last_joint = parent
        l_n = float(self.links[-1]["length"])
        for cap in captures:
            add_capture(model, self.last_joint, l_n, cap)
        self.ender = model.addFrame(
            pin.Frame(
                "ender",
                self.last_joint,
                pin.SE3(np.eye(3), np.array([l_n, 0.0, 0.0])),
                pin.FrameType.OP_FRAME,
            )
        )
        self.model = model
        self.data = model.createData()
        self.total_length = sum(float(l["length"]) for l in self.links)

    def set_base_acceleration(self, acc):
        # A uniform inertial field -a is equivalent to accelerating the base by a.
        self.model.gravity.linear = np.array([-float(acc[0]), -float(acc[1]), 0.0])

    def mass_matrix_full(self, q):
        m = pin.crba(self.model, self.data, q).copy()
        # crba fills the upper triangle only.
        return np.triu(m) + np.triu(m, 1).T

    def dynamics(self, theta0, omega, alpha, acc, theta, theta_dot):
        """Returns (mass_matrix, bias) on joints 1..N with prescribed base motion."""
        q = np.concatenate(([theta0], theta))
        v = np.concatenate(([omega], theta_dot))
        a = np.zeros(self.n + 1)
        a[0] = alpha
        self.set_base_acceleration(acc)
        m_full = self.mass_matrix_full(q)
        bias_full = pin.rnea(self.model, self.data, q, v, a).copy()
        return m_full[1:, 1:], bias_full[1:]

    def bias_fixed_base(self, theta, theta_dot):
        q = np.concatenate(([0.0], theta))
        v = np.concatenate(([0.0], theta_dot))
        saved = self.model.gravity.linear.copy()
        self.model.gravity.linear = np.zeros(3)
        out = pin.rnea(self.model, self.data, q, v, np.zeros(self.n + 1)).copy()[1:]
        self.model.gravity.linear = saved
        return out

    def ender_jacobian(self, theta0, theta):
        """Rows (vx, vy, wz) of the ender Jacobian in LOCAL_WORLD_ALIGNED, cols of joints 1..N."""
        q = np.concatenate(([theta0], theta))
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        j = pin.getFrameJacobian(
            self.model, self.data, self.ender, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        return j[[0, 1, 5], 1:].copy()

    def tau_load(self, theta0, theta, force, moment):
        j = self.ender_jacobian(theta0, theta)
        return j.T @ np.array([float(force[0]), float(force[1]), float(moment)])

    def ender_displacement(self, theta):
        """Ender position in the base frame minus (sum L, 0)."""
        q = np.concatenate(([0.3], theta))  # any base angle: result is in the base frame
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        p = self.data.oMi[1].actInv(self.data.oMf[self.ender]).translation
        return float(p[0] - self.total_length), float(p[1])

    def aba_qdd(self, theta0, omega, alpha, acc, theta, theta_dot, tau):
        """Cross-check: Pinocchio ABA on the full model, base torque solved so that
        the base's acceleration equals alpha (ABA is affine in the base torque).
        Base and joint 1 are coaxial, so the massless base would give ABA a zero
        articulated inertia to invert: a base inertia is added for this check only
        (with the base motion prescribed it changes the base torque, nothing else)."""
        saved = self.model.inertias[1]
        self.model.inertias[1] = pin.Inertia(10.0, np.zeros(3), np.eye(3))
        try:
            return self._aba_qdd(theta0, omega, alpha, acc, theta, theta_dot, tau)
        finally:
            self.model.inertias[1] = saved

    def _aba_qdd(self, theta0, omega, alpha, acc, theta, theta_dot, tau):
        q = np.concatenate(([theta0], theta))
        v = np.concatenate(([omega], theta_dot))
        self.set_base_acceleration(acc)
        t0 = np.concatenate(([0.0], tau))
        t1 = np.concatenate(([1.0], tau))
        a0 = pin.aba(self.model, self.data, q, v, t0).copy()
        a1 = pin.aba(self.model, self.data, q, v, t1).copy()
        s = (alpha - a0[0]) / (a1[0] - a0[0])
        return (a0 + s * (a1 - a0))[1:]


def add_capture(model, last_joint, l_n, cap):
    """The target becomes part of the last link: mass m_t at lever L_N + d."""
    model.inertias[last_joint] = model.inertias[last_joint] + pin.Inertia(
        float(cap["mass"]),
        np.array([l_n + float(cap["offset"]), 0.0, 0.0]),
        float(cap["inertia"]) * np.eye(3),
    )


# --------------------------------------------------------------------------
# Joint force laws
# --------------------------------------------------------------------------


def tau_spring(joints, theta):
    return np.array(
        [-float(j["stiffness"]) * (theta[i] - float(j["rest_angle"])) for i, j in enumerate(joints)]
    )


def friction_force(fr, v):
    """Stribeck-tanh law (paper eq. 14): f(v) = Bv v + Bf1 tanh(w1 v) + Bf2 tanh(w2 v)."""
    return (
        fr["viscous"] * v
        + fr["coulomb"] * math.tanh(fr["coulomb_sharpness"] * v)
        + fr["stribeck"] * math.tanh(fr["stribeck_sharpness"] * v)
    )


def tau_friction(joints, theta_dot):
    return np.array([-friction_force(j["friction"], theta_dot[i]) for i, j in enumerate(joints)])


# --------------------------------------------------------------------------
# Independent planar model (numpy only) for cross-checks
# --------------------------------------------------------------------------


def _e(phi):
    return np.array([math.cos(phi), math.sin(phi)])


def _ep(phi):
    return np.array([-math.sin(phi), math.cos(phi)])


def planar_bodies(links, captures=()):
    """List of (link index, mass, lever along the link, inertia about own com)."""
    bodies = [(i, l["mass"], l["com"], l["inertia"]) for i, l in enumerate(links)]
    n = len(links)
    for c in captures:
        bodies.append((n - 1, c["mass"], links[-1]["length"] + c["offset"], c["inertia"]))
    return bodies


def planar_point_kinematics(links, theta0, omega, alpha, acc, theta, theta_dot, k, r):
    """World-frame Jacobian (2xN), angular Jacobian (N) and acceleration at zero
    joint acceleration of the point at distance r along link k."""
    n = len(links)
    phi = theta0 + np.cumsum(theta)
    phid = omega + np.cumsum(theta_dot)
    jac = np.zeros((2, n))
    ang = np.zeros(n)
    ang[: k + 1] = 1.0
    acc0 = np.array(acc, dtype=float).copy()
    segs = [(j, links[j]["length"]) for j in range(k)] + [(k, r)]
    for j, length in segs:
        # d/dtheta_m of length*e(phi_j) is length*ep(phi_j) for m <= j
        jac[:, : j + 1] += (length * _ep(phi[j]))[:, None]
        acc0 += length * (alpha * _ep(phi[j]) - phid[j] ** 2 * _e(phi[j]))
    return jac, ang, acc0


def planar_dynamics(links, captures, theta0, omega, alpha, acc, theta, theta_dot):
    """d'Alembert in the world frame: M = sum m J^T J + I A^T A,
    bias = sum J^T m a0 + A^T I alpha (a0: body acceleration at zero joint accel)."""
    n = len(links)
    m = np.zeros((n, n))
    b = np.zeros(n)
    for k, mass, r, inertia in planar_bodies(links, captures):
        jac, ang, a0 = planar_point_kinematics(
            links, theta0, omega, alpha, acc, theta, theta_dot, k, r
        )
        m += mass * jac.T @ jac + inertia * np.outer(ang, ang)
        b += mass * jac.T @ a0 + inertia * ang * alpha
    return m, b


def planar_tau_load(links, theta0, theta, force, moment):
    n = len(links)
    jac, ang, _ = planar_point_kinematics(
        links, theta0, 0.0, 0.0, (0.0, 0.0), theta, np.zeros(n), n - 1, links[-1]["length"]
    )
    return jac.T @ np.array(force, dtype=float) + ang * moment


def planar_ender_displacement(links, theta):
    phi = np.cumsum(theta)
    p = sum(l["length"] * _e(phi[i]) for i, l in enumerate(links))
    return p[0] - sum(l["length"] for l in links), p[1]


def closed_form_mass_2r(links, theta):
    (l1, c1, m1, i1), (_, c2, m2, i2) = [
        (l["length"], l["com"], l["mass"], l["inertia"]) for l in links
    ]
    c = math.cos(theta[1])
    m11 = m1 * c1**2 + m2 * (l1**2 + c2**2 + 2 * l1 * c2 * c) + i1 + i2
    m12 = m2 * (c2**2 + l1 * c2 * c) + i2
    m22 = m2 * c2**2 + i2
    return np.array([[m11, m12], [m12, m22]])


def check_close(what, got, want, rtol=1e-10, atol=1e-10):
    got = np.asarray(got, dtype=float)
    want = np.asarray(want, dtype=float)
    if not np.allclose(got, want, rtol=rtol, atol=atol):
        if got.size > 12:
            diff = float(np.max(np.abs(got - want)))
            raise AssertionError(f"cross-check failed: {what}: max |diff| = {diff:.3e}")
        raise AssertionError(
            f"cross-check failed: {what}\n got  {got}\n want {want}\n diff {got - want}"
        )


# --------------------------------------------------------------------------
# Output 1: single-instant dynamics samples
# --------------------------------------------------------------------------


def dynamics_sample(links, joints, theta, theta_dot, base, force, moment):
    n = len(links)
    arm = Arm(links)
    theta = np.asarray(theta, dtype=float)
    theta_dot = np.asarray(theta_dot, dtype=float)
    th0, om, al, acc = base["angle"], base["rate"], base["alpha"], base["acceleration"]
    mass, bias = arm.dynamics(th0, om, al, acc, theta, theta_dot)
    bias_fb = arm.bias_fixed_base(theta, theta_dot)
    tl = arm.tau_load(th0, theta, force, moment)
    tau = tau_spring(joints, theta) + tau_friction(joints, theta_dot) + tl
    qdd = np.linalg.solve(mass, tau - bias)
    dx, dy = arm.ender_displacement(theta)

    # ---- checks -------------------------------------------------------------
    assert mass.shape == (n, n)
    check_close("mass symmetric", mass, mass.T, rtol=0, atol=1e-14)
    assert np.all(np.linalg.eigvalsh(mass) > 0.0), "mass matrix not positive definite"
    pm, pb = planar_dynamics(links, (), th0, om, al, acc, theta, theta_dot)
    check_close("mass vs planar", mass, pm)
    check_close("bias vs planar", bias, pb)
    _, pb_fb = planar_dynamics(links, (), 0.0, 0.0, 0.0, (0.0, 0.0), theta, theta_dot)
    check_close("bias_fixed_base vs planar", bias_fb, pb_fb)
    check_close("tau_load vs planar", tl, planar_tau_load(links, th0, theta, force, moment))
    check_close("ender vs planar", (dx, dy), planar_ender_displacement(links, theta))
    check_close("qdd vs aba", qdd, arm.aba_qdd(th0, om, al, acc, theta, theta_dot, tau), rtol=1e-9)
    if n == 2:
        check_close("mass vs closed form 2R", mass, closed_form_mass_2r(links, theta))

    return {
        "n": n,
        "links": [{k: float(l[k]) for k in ("length", "com", "mass", "inertia")} for l in links],
        "stiffness": [float(j["stiffness"]) for j in joints],
        "rest_angle": [float(j["rest_angle"]) for j in joints],
        "friction": {k: [float(j["friction"][k]) for j in joints] for k in FRICTION_KEYS},
        "q": [float(x) for x in theta],
        "v": [float(x) for x in theta_dot],
        "base": {
            "angle": float(th0),
            "rate": float(om),
            "alpha": float(al),
            "acceleration": [float(acc[0]), float(acc[1])],
        },
        "force": [float(force[0]), float(force[1])],
        "moment": float(moment),
        "mass_matrix": [[float(x) for x in row] for row in mass],
        "bias": [float(x) for x in bias],
        "bias_fixed_base": [float(x) for x in bias_fb],
        "tau_load": [float(x) for x in tl],
        "qdd": [float(x) for x in qdd],
        "ender_dx": dx,
        "ender_dy": dy,
    }


def random_sample(rng, n):
    u = rng.uniform
    links = []
    for _ in range(n):
        length = u(0.05, 0.5)
        links.append(
            {
                "length": length,
                "com": u(0.2, 0.8) * length,
                "mass": u(0.5, 5.0),
                "inertia": u(0.005, 0.1),
            }
        )
    joints = []
    for _ in range(n):
        joints.append(
            {
                "stiffness": u(50.0, 500.0),
                "rest_angle": u(-math.pi, math.pi),
                "friction": {
                    "viscous": u(0.0, 2.0),
                    "coulomb": u(0.0, 2.0),
                    "stribeck": u(0.0, 2.0),
                    "coulomb_sharpness": u(0.5, 5.0),
                    "stribeck_sharpness": u(0.5, 5.0),
                },
            }
        )
    theta = u(-math.pi, math.pi, n)
    theta_dot = u(-3.0, 3.0, n)
    base = {
        "angle": u(-math.pi, math.pi),
        "rate": u(-1.0, 1.0),
        "alpha": u(-5.0, 5.0),
        "acceleration": [u(-10.0, 10.0), u(-10.0, 10.0)],
    }
    force = [u(-100.0, 100.0), u(-100.0, 100.0)]
    moment = u(-10.0, 10.0)
    return dynamics_sample(links, joints, theta, theta_dot, base, force, moment)


def paper_arm():
    return [dict(PAPER_LINK) for _ in range(2)], [
        {**PAPER_JOINT, "friction": dict(PAPER_JOINT["friction"])} for _ in range(2)
    ]


def make_dynamics(rng):
    samples = []
    links, joints = paper_arm()
    still = {"angle": 0.0, "rate": 0.0, "alpha": 0.0, "acceleration": [0.0, 0.0]}
    # Paper arm, zero state, base acceleration (5, -5).
    samples.append(
        dynamics_sample(
            links, joints, [0.0, 0.0], [0.0, 0.0],
            {**still, "acceleration": [5.0, -5.0]}, [0.0, 0.0], 0.0,
        )
    )
    # Paper arm, zero angles, rates (2, 2), base at rest.
    samples.append(
        dynamics_sample(links, joints, [0.0, 0.0], [2.0, 2.0], still, [0.0, 0.0], 0.0)
    )
    for n in (2, 3):
        for _ in range(N_RANDOM_PER_SIZE):
            samples.append(random_sample(rng, n))
    return samples


# --------------------------------------------------------------------------
# Output 2: trajectories
# --------------------------------------------------------------------------


def scenario_toml(sc):
    """Render a scenario dict in the spacearm scenario TOML format."""
    out = rd.toml_head(sc) + rd.toml_arm(sc) + rd.toml_initial(sc) + [
        "",
        "[base]",
        f"velocity = {rd.fmt_vec(sc['base']['velocity'])}",
        f"acceleration = {rd.fmt_vec(sc['base']['acceleration'])}",
    ]
    rot = sc["base"].get("rotation")
    if rot is not None:
        out += ["", "[base.rotation]"] + [
            f"{k} = {rd.fmt(rot[k])}" for k in ("rate_amplitude", "frequency", "phase")
        ]
    out += rd.toml_loads("load", sc.get("load", [])) + rd.toml_captures(sc.get("capture", []))
    return rd.toml_text(out)


def load_scenario(text):
    """Parse the TOML text (what is simulated is exactly what is written)."""
    sc = tomllib.loads(text)
    links = sc.get("link") or [dict(PAPER_LINK) for _ in range(2)]
    joints = sc.get("joint") or [
        {**PAPER_JOINT, "friction": dict(PAPER_JOINT["friction"])} for _ in links
    ]
    assert len(joints) == len(links)
    for j in joints:
        assert j["friction"]["model"] == "stribeck-tanh"
    base = sc.get("base", {})
    rot = base.get("rotation")
    return {
        "name": sc["name"],
        "duration": float(sc["duration"]),
        "output_rate": float(sc["output_rate"]),
        "links": links,
        "joints": joints,
        "theta": np.array(sc["initial"]["angles"], dtype=float),
        "theta_dot": np.array(sc["initial"]["rates"], dtype=float),
        "acceleration": tuple(float(x) for x in base.get("acceleration", (0.0, 0.0))),
        "rotation": rot,
        "loads": sc.get("load", []),
        "captures": sorted(sc.get("capture", []), key=lambda c: c["time"]),
    }


def base_rotation(rot, t):
    """(theta0, omega, alpha) for omega(t) = A cos(2 pi f t + phi), theta0(0) = 0."""
    if rot is None or rot["rate_amplitude"] == 0.0:
        return 0.0, 0.0, 0.0
    a, f, ph = rot["rate_amplitude"], rot["frequency"], rot["phase"]
    w = 2.0 * math.pi * f
    return (
        a / w * (math.sin(w * t + ph) - math.sin(ph)),
        a * math.cos(w * t + ph),
        -a * w * math.sin(w * t + ph),
    )


def active_load(loads, t_mid):
    f = np.zeros(2)
    mz = 0.0
    for ld in loads:
        if ld["start"] <= t_mid < ld["start"] + ld["duration"]:
            f += np.array(ld["force"], dtype=float)
            mz += float(ld["moment"])
    return f, mz


def segments(sc):
    """Event times cut [0, duration] into pieces with smooth dynamics."""
    cuts = {0.0, sc["duration"]}
    for ld in sc["loads"]:
        cuts |= {float(ld["start"]), float(ld["start"]) + float(ld["duration"])}
    for c in sc["captures"]:
        cuts.add(float(c["time"]))
    cuts = sorted(t for t in cuts if 0.0 <= t <= sc["duration"])
    return list(zip(cuts[:-1], cuts[1:]))


def make_rhs(sc, arm, force, moment, with_power=False, planar_captures=None):
    n = len(sc["links"])
    joints, acc, rot = sc["joints"], sc["acceleration"], sc["rotation"]

    def rhs(t, y):
        theta, theta_dot = y[:n], y[n : 2 * n]
        th0, om, al = base_rotation(rot, t)
        if planar_captures is None:
            mass, bias = arm.dynamics(th0, om, al, acc, theta, theta_dot)
            tl = arm.tau_load(th0, theta, force, moment)
        else:  # independent numpy model, cross-check only
            mass, bias = planar_dynamics(
                sc["links"], planar_captures, th0, om, al, acc, theta, theta_dot
            )
            tl = planar_tau_load(sc["links"], th0, theta, force, moment)
        fr = tau_friction(joints, theta_dot)
        tau = tau_spring(joints, theta) + fr + tl
        qdd = np.linalg.solve(mass, tau - bias)
        out = np.concatenate((theta_dot, qdd))
        if with_power:
            out = np.append(out, -fr @ theta_dot)  # dissipated power >= 0
        return out

    return rhs


def simulate(sc, with_power=False, independent=False):
    """Integrate piecewise between event times; returns (t, y) at t = k/output_rate."""
    rate = sc["output_rate"]
    k_max = round(sc["duration"] * rate)
    t_out = np.array([k / rate for k in range(k_max + 1)])
    y = np.concatenate((sc["theta"], sc["theta_dot"]))
    if with_power:
        y = np.append(y, 0.0)
    ts, ys = [], []
    segs = segments(sc)
    eps = 1e-12
    for idx, (ta, tb) in enumerate(segs):
        last = idx == len(segs) - 1
        captured = [c for c in sc["captures"] if c["time"] <= ta + eps]
        arm = Arm(sc["links"], captured)
        force, moment = active_load(sc["loads"], 0.5 * (ta + tb))
        rhs = make_rhs(sc, arm, force, moment, with_power, captured if independent else None)
        # output samples owned by this piece: [ta, tb) (and tb itself for the last piece)
        mask = (t_out >= ta - eps) & ((t_out < tb - eps) | (last & (t_out <= tb + eps)))
        t_piece = t_out[mask]
        # always evaluate at tb too, to restart the next piece from the exact end state
        t_eval = np.unique(np.append(np.clip(t_piece, ta, tb), tb))
        sol = solve_ivp(rhs, (ta, tb), y, method="DOP853", rtol=1e-12, atol=1e-14, t_eval=t_eval)
        if not sol.success:
            raise RuntimeError(f"{sc['name']}: integration failed on [{ta}, {tb}]: {sol.message}")
        ts.append(t_piece)
        ys.append(sol.y.T[: len(t_piece)])
        # joint angles and rates are continuous through load switches and captures
        y = sol.y[:, -1].copy()
    t_all = np.concatenate(ts)
    y_all = np.concatenate(ys)
    assert len(t_all) == k_max + 1 and np.array_equal(t_all, t_out)
    return t_all, y_all


def trajectory_record(sc_text):
    sc = load_scenario(sc_text)
    arm0 = Arm(sc["links"])
    t, y = simulate(sc)
    n = len(sc["links"])
    disp = [arm0.ender_displacement(row[:n]) for row in y]
    return sc, {
        "name": sc["name"],
        "scenario_toml": sc_text,
        "t": [float(x) for x in t],
        "theta": [[float(x) for x in row[:n]] for row in y],
        "theta_dot": [[float(x) for x in row[n : 2 * n]] for row in y],
        "ender_dx": [d[0] for d in disp],
        "ender_dy": [d[1] for d in disp],
    }


def scenarios():
    links, joints = paper_arm()
    paper = {"links": links, "joints": joints, "duration": 2.0, "output_rate": 100.0}
    still = {"velocity": [0.0, 0.0], "acceleration": [0.0, 0.0]}
    out = []
    out.append({
        **paper, "name": "free-vibration-2r",
        "initial": {"angles": [0.0, 0.0], "rates": [2.0, 2.0]},
        "base": dict(still),
    })
    out.append({
        **paper, "name": "accel-pulse-capture-2r",
        "initial": {"angles": [0.0, 0.0], "rates": [0.0, 0.0]},
        "base": {"velocity": [0.0, 0.0], "acceleration": [5.0, -5.0]},
        "load": [{"start": 0.0, "duration": 0.2, "force": [0.0, 100.0], "moment": 0.0}],
        "capture": [{"time": 0.2, "mass": 1.0, "inertia": 0.0, "offset": 0.0}],
    })
    out.append({
        **paper, "name": "rotation-pulse-2r",
        "initial": {"angles": [0.0, 0.0], "rates": [0.0, 0.0]},
        "base": {**still, "rotation": {"rate_amplitude": 0.5, "frequency": 1.0, "phase": 0.0}},
        "load": [{"start": 0.0, "duration": 0.2, "force": [0.0, 100.0], "moment": 0.0}],
    })

    def joint(k, rest, bv, bf1, bf2, w1, w2):
        return {"stiffness": k, "rest_angle": rest, "friction": {
            "viscous": bv, "coulomb": bf1, "stribeck": bf2,
            "coulomb_sharpness": w1, "stribeck_sharpness": w2}}

    out.append({
        "name": "three-link-everything", "duration": 1.5, "output_rate": 100.0,
        "links": [
            {"length": 0.3, "com": 0.14, "mass": 3.0, "inertia": 0.05},
            {"length": 0.25, "com": 0.11, "mass": 2.0, "inertia": 0.02},
            {"length": 0.2, "com": 0.09, "mass": 1.2, "inertia": 0.008},
        ],
        "joints": [
            joint(400.0, 0.1, 1.2, 0.3, 0.15, 2.0, 0.8),
            joint(300.0, -0.2, 0.8, 0.25, 0.1, 1.5, 0.6),
            joint(150.0, 0.15, 0.5, 0.1, 0.05, 3.0, 1.0),
        ],
        "initial": {"angles": [0.2, -0.3, 0.4], "rates": [0.5, -1.0, 1.5]},
        "base": {"velocity": [0.1, -0.05], "acceleration": [1.0, -2.0],
                 "rotation": {"rate_amplitude": 0.3, "frequency": 0.7, "phase": 0.4}},
        "load": [
            {"start": 0.1, "duration": 0.15, "force": [20.0, -30.0], "moment": 0.0},
            {"start": 0.5, "duration": 0.4, "force": [-10.0, 15.0], "moment": 2.0},
        ],
        "capture": [{"time": 0.7, "mass": 0.8, "inertia": 0.01, "offset": 0.05}],
    })
    return out


# --------------------------------------------------------------------------
# Trajectory checks
# --------------------------------------------------------------------------


def check_scenario_roundtrip(sc_dict, sc):
    """The TOML text parses back to exactly the scenario that was meant."""
    assert sc["name"] == sc_dict["name"]
    assert sc["duration"] == sc_dict["duration"] and sc["output_rate"] == sc_dict["output_rate"]
    assert sc["links"] == sc_dict["links"], (sc["links"], sc_dict["links"])
    for got, want in zip(sc["joints"], sc_dict["joints"]):
        assert got["stiffness"] == want["stiffness"] and got["rest_angle"] == want["rest_angle"]
        assert all(got["friction"][k] == want["friction"][k] for k in FRICTION_KEYS)
    assert list(sc["theta"]) == sc_dict["initial"]["angles"]
    assert list(sc["theta_dot"]) == sc_dict["initial"]["rates"]
    assert list(sc["acceleration"]) == sc_dict["base"]["acceleration"]
    assert sc["rotation"] == sc_dict["base"].get("rotation")
    assert sc["loads"] == sc_dict.get("load", [])
    assert sc["captures"] == sc_dict.get("capture", [])


def check_energy(sc, t, y):
    """No base motion, no load: kinetic + spring energy is non-increasing, and equals
    E(0) minus the friction work (integrated alongside as an extra state)."""
    assert sc["rotation"] is None and sc["acceleration"] == (0.0, 0.0) and not sc["loads"]
    n = len(sc["links"])
    arm = Arm(sc["links"])
    k = np.array([j["stiffness"] for j in sc["joints"]])
    rest = np.array([j["rest_angle"] for j in sc["joints"]])

    def energy(row):
        th, thd = row[:n], row[n : 2 * n]
        m, _ = arm.dynamics(0.0, 0.0, 0.0, (0.0, 0.0), th, thd)
        return 0.5 * thd @ m @ thd + 0.5 * np.sum(k * (th - rest) ** 2)

    e = np.array([energy(row) for row in y])
    assert np.all(np.diff(e) <= 1e-12 * e[0]), "energy increased on a dissipative trajectory"
    assert e[-1] < 0.5 * e[0], "friction should have removed a good part of the energy"
    _, yp = simulate(sc, with_power=True)
    # (the extra state changes the step-size control slightly)
    check_close("trajectory with power state", yp[:, : 2 * n], y, rtol=0, atol=1e-10)
    balance = e + yp[:, -1] - e[0]
    assert np.max(np.abs(balance)) < 1e-9 * e[0], f"energy balance off by {np.max(np.abs(balance))}"
    return float(e[0]), float(e[-1]), float(np.max(np.abs(balance)))


def check_independent(sc, y):
    """Re-integrate with the numpy planar model instead of Pinocchio."""
    _, yi = simulate(sc, independent=True)
    err = float(np.max(np.abs(yi - y)))
    assert err < 1e-8, f"{sc['name']}: Pinocchio vs planar trajectories differ by {err}"
    return err


# --------------------------------------------------------------------------
# main
# --------------------------------------------------------------------------


def main():
    rng = np.random.default_rng(SEED)
    samples = make_dynamics(rng)
    print(f"dynamics: {len(samples)} samples, all cross-checks passed")
    rd.write_json(DYNAMICS_PATH, {"provenance": rd.provenance(GENERATOR, SEED), "samples": samples})

    cases = []
    for sc_dict in scenarios():
        text = scenario_toml(sc_dict)
        sc, rec = trajectory_record(text)
        check_scenario_roundtrip(sc_dict, sc)
        y = np.column_stack((np.array(rec["theta"]), np.array(rec["theta_dot"])))
        err = check_independent(sc, y)
        msg = f"trajectory {sc['name']}: {len(rec['t'])} samples, |pinocchio - planar| = {err:.1e}"
        if sc["name"] == "free-vibration-2r":
            e0, e1, bal = check_energy(sc, rec["t"], y)
            msg += f", energy {e0:.6f} -> {e1:.6f} J (balance error {bal:.1e})"
        print(msg)
        cases.append(rec)
    prov = rd.provenance(GENERATOR, SEED, rd.dop853_integrator())
    rd.write_json(TRAJECTORIES_PATH, {"provenance": prov, "cases": cases})


if __name__ == "__main__":
    sys.exit(main())
