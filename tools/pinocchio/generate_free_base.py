#!/usr/bin/env python3
"""Reference data for the free-floating base of spacearm, computed with Pinocchio.

Writes (relative to the repository root):

  crates/spacearm/tests/data/pinocchio_free_dynamics.json
      Single-instant dynamics of planar N-link arms (N = 2, 3) on a free-floating base: the
      (N+3)x(N+3) mass matrix, the generalized accelerations under every generalized force
      of the scenario format (springs, friction, ender load, base load, attitude control),
      the acceleration of the mount point O, the system's momentum and the generalized
      Jacobian J*.
  crates/spacearm/tests/data/pinocchio_free_trajectories.json
      Reference trajectories (scipy DOP853, rtol 1e-12) with base loads, attitude control,
      ender loads, captures moving with the ender and perfectly plastic captures of moving,
      tumbling targets.

The base is the chain PX - PY - RZ of Pinocchio joints at the base's centre of mass (so the
generalized coordinates are x_C, y_C, theta0, theta_1..theta_N); the base body (mass, inertia
about its centre of mass) hangs on the RZ joint, and arm joint 1 sits at `mount` in the RZ
joint's frame. Every dynamic quantity comes from Pinocchio (crba, rnea, frame Jacobians,
centroidal momentum); a hand-written numpy model (``planar_free_*``), Pinocchio's ABA and
momentum conservation are used only to cross-check, and the script aborts if any check fails.
See README.md beside this file.

Run through ``tools/pinocchio/run.sh`` (creates the venv with the pinned versions).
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
import generate_reference as ref  # noqa: E402  (shared force laws, paper arm)
import refdata as rd  # noqa: E402  (scenario text, provenance, JSON files)

SEED = 20251112
GENERATOR = "generate_free_base.py"
N_RANDOM_PER_SIZE = 40

DYNAMICS_PATH = rd.DATA_DIR / "pinocchio_free_dynamics.json"
TRAJECTORIES_PATH = rd.DATA_DIR / "pinocchio_free_trajectories.json"
RTOL, ATOL = 1e-12, 1e-14

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def rot(angle, p):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * p[0] - s * p[1], s * p[0] + c * p[1]])


def perp(p):
    """z x p for a planar vector p."""
    return np.array([-p[1], p[0]])


# --------------------------------------------------------------------------
# Pinocchio model of the free base and the arm
# --------------------------------------------------------------------------


class FreeArm:
    """PX - PY - RZ base at the base's centre of mass, then N RZ joints from `mount`."""

    def __init__(self, links, base, captures=()):
        self.links = [dict(l) for l in links]
        self.n = len(links)
        self.base = dict(base)
        model = pin.Model()
        px = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "base_x")
        py = model.addJoint(px, pin.JointModelPY(), pin.SE3.Identity(), "base_y")
        rz = model.addJoint(py, pin.JointModelRZ(), pin.SE3.Identity(), "base_angle")
        b_inertia = float(base["inertia"])
        model.appendBodyToJoint(
            rz, pin.Inertia(float(base["mass"]), np.zeros(3), b_inertia * np.eye(3)), pin.SE3.Identity()
        )
        self.base_joint = rz
        mount = np.array([float(base["mount"][0]), float(base["mount"][1]), 0.0])
        parent, placement = rz, pin.SE3(np.eye(3), mount)
        for i, link in enumerate(self.links):
            jid = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{i + 1}")
            model.appendBodyToJoint(
                jid,
                pin.Inertia(
                    float(link["mass"]),
                    np.array([float(link["com"]), 0.0, 0.0]),
                    float(link["inertia"]) * np.eye(3),
                ),
                pin.SE3.Identity(),
            )
            parent = jid
            placement = pin.SE3(np.eye(3), np.array([float(link["length"]), 0.0, 0.0]))
        self.last_joint = parent
        l_n = float(self.links[-1]["length"])
        for cap in captures:
            ref.add_capture(model, self.last_joint, l_n, cap)
        frame = lambda name, joint, p: model.addFrame(  # noqa: E731
            pin.Frame(name, joint, pin.SE3(np.eye(3), np.array([p[0], p[1], 0.0])), pin.FrameType.OP_FRAME)
        )
        self.ender = frame("ender", self.last_joint, (l_n, 0.0))
        self.origin = frame("O", rz, (mount[0], mount[1]))
        self.base_com = frame("base_com", rz, (0.0, 0.0))
        self.model = model
        self.model.gravity.linear = np.zeros(3)
        self.data = model.createData()
        self.nv = model.nv

    def mass_matrix(self, q):
        m = pin.crba(self.model, self.data, q).copy()
        return np.triu(m) + np.triu(m, 1).T

    def bias(self, q, v):
        return pin.rnea(self.model, self.data, q, v, np.zeros(self.nv)).copy()

    def frame_jacobian(self, q, frame):
        """Rows (vx, vy, wz), world-aligned, of a frame's Jacobian (all N+3 columns)."""
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        return pin.getFrameJacobian(self.model, self.data, frame, LWA)[[0, 1, 5], :].copy()

    def point_jacobian(self, q, joint, p_local):
        """Rows (vx, vy, wz) of the Jacobian of a point fixed to `joint` at `p_local`, and the
        point's world position: v_p = v_joint + w x r (joint Jacobian, world-aligned)."""
        pin.computeJointJacobians(self.model, self.data, q)
        pin.forwardKinematics(self.model, self.data, q)
        j = pin.getJointJacobian(self.model, self.data, joint, LWA)[[0, 1, 5], :].copy()
        o_m = self.data.oMi[joint]
        p = o_m.act(np.array([p_local[0], p_local[1], 0.0]))[:2]
        r = p - o_m.translation[:2]
        j[0, :] += -r[1] * j[2, :]
        j[1, :] += r[0] * j[2, :]
        return j, p

    def frame_position(self, q, frame):
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        return self.data.oMf[frame].translation[:2].copy()

    def frame_velocity(self, q, v, frame):
        pin.forwardKinematics(self.model, self.data, q, v)
        pin.updateFramePlacements(self.model, self.data)
        return pin.getFrameVelocity(self.model, self.data, frame, LWA).linear[:2].copy()

    def frame_acceleration(self, q, v, a, frame):
        """Classical acceleration of the frame's origin, world components."""
        pin.forwardKinematics(self.model, self.data, q, v, a)
        pin.updateFramePlacements(self.model, self.data)
        return pin.getFrameClassicalAcceleration(self.model, self.data, frame, LWA).linear[:2].copy()

    def ender_in_base_frame(self, q):
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        p = self.data.oMf[self.origin].actInv(self.data.oMf[self.ender]).translation
        return float(p[0]), float(p[1])

    def momentum(self, q, v):
        """(P_x, P_y, L_z about the world origin) from Pinocchio's centroidal momentum."""
        pin.computeCentroidalMomentum(self.model, self.data, q, v)
        hg = self.data.hg
        com = self.data.com[0]
        lin = hg.linear
        ang = hg.angular[2] + com[0] * lin[1] - com[1] * lin[0]
        return np.array([lin[0], lin[1], ang])

    def tau_external(self, q, v, sc_forces):
        """Generalized forces of the ender load, base load and attitude control."""
        f, mz, fb, mb = sc_forces["force"], sc_forces["moment"], sc_forces["base_force"], sc_forces["base_moment"]
        tau = self.frame_jacobian(q, self.ender).T @ np.array([f[0], f[1], mz])
        tau += self.frame_jacobian(q, self.base_com).T @ np.array([fb[0], fb[1], mb])
        att = self.base.get("attitude")
        if att is not None:
            tau[2] += -float(att["kp"]) * (q[2] - float(att["target"])) - float(att["kd"]) * v[2]
        return tau

    def generalized_jacobian(self, q):
        """J* (rows vx, vy, wz of the ender, world) from joint rates at zero total momentum:
        J* = J_a - J_b M_bb^-1 M_ba, in any base coordinates (here the centre of mass)."""
        m = self.mass_matrix(q)
        j = self.frame_jacobian(q, self.ender)
        return j[:, 3:] - j[:, :3] @ np.linalg.solve(m[:3, :3], m[:3, 3:])

    def aba(self, q, v, tau):
        return pin.aba(self.model, self.data, q, v, tau).copy()


def arm_forces(joints, theta, theta_dot):
    return ref.tau_spring(joints, theta) + ref.tau_friction(joints, theta_dot)


# --------------------------------------------------------------------------
# Independent planar model (numpy only) for cross-checks
# --------------------------------------------------------------------------


def planar_free_mass(links, base, captures, q):
    """M = sum over bodies of m J_c^T J_c + I J_w^T J_w, coordinates (x_C, y_C, theta0, theta)."""
    n = len(links)
    th0, theta = q[2], q[3:]
    mount_w = rot(th0, base["mount"])
    m = np.zeros((n + 3, n + 3))
    # the base body: J_c = [I2, 0], J_w = [0, 0, 1, 0...]
    jb = np.zeros((2, n + 3))
    jb[:, :2] = np.eye(2)
    wb = np.zeros(n + 3)
    wb[2] = 1.0
    m += base["mass"] * jb.T @ jb + base["inertia"] * np.outer(wb, wb)
    for k, mass, r, inertia in ref.planar_bodies(links, captures):
        phi = th0 + np.cumsum(theta)
        # point = C_b + R mount + sum_{j<k} l_j e(phi_j) + r e(phi_k)
        p = mount_w.copy()
        segs = [(j, links[j]["length"]) for j in range(k)] + [(k, r)]
        for j, length in segs:
            p = p + length * ref._e(phi[j])
        jac = np.zeros((2, n + 3))
        jac[:, :2] = np.eye(2)
        jac[:, 2] = perp(p)
        o = mount_w.copy()
        for j in range(k + 1):
            jac[:, 3 + j] = perp(p - o)
            o = o + links[j]["length"] * ref._e(phi[j])
        w = np.zeros(n + 3)
        w[2] = 1.0
        w[3 : 3 + k + 1] = 1.0
        m += mass * jac.T @ jac + inertia * np.outer(w, w)
    return m


# --------------------------------------------------------------------------
# Output 1: single-instant dynamics samples
# --------------------------------------------------------------------------


def dynamics_sample(links, joints, base, q, v, forces):
    n = len(links)
    arm = FreeArm(links, base)
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    m = arm.mass_matrix(q)
    b = arm.bias(q, v)
    tau = arm.tau_external(q, v, forces)
    tau[3:] += arm_forces(joints, q[3:], v[3:])
    qdd = np.linalg.solve(m, tau - b)
    a_o = arm.frame_acceleration(q, v, qdd, arm.origin)
    p_o = arm.frame_position(q, arm.origin)
    v_o = arm.frame_velocity(q, v, arm.origin)
    mom = arm.momentum(q, v)
    jstar = arm.generalized_jacobian(q)
    ender_w = arm.frame_position(q, arm.ender)

    # ---- checks -------------------------------------------------------------
    ref.check_close("mass symmetric", m, m.T, rtol=0, atol=1e-14)
    assert np.all(np.linalg.eigvalsh(m) > 0.0), "mass matrix not positive definite"
    ref.check_close("mass vs planar", m, planar_free_mass(links, base, (), q))
    ref.check_close("qdd vs aba", qdd, arm.aba(q, v, tau), rtol=1e-9)
    # the generalized momentum of the base coordinates is (P, L about the base's centre)
    p_gen = m @ v
    c_b = q[:2]
    ref.check_close("momentum linear", mom[:2], p_gen[:2])
    ref.check_close("momentum angular", mom[2], p_gen[2] + c_b[0] * p_gen[1] - c_b[1] * p_gen[0])
    ref.check_close("O position", p_o, c_b + rot(q[2], base["mount"]), atol=1e-13)
    ref.check_close("O velocity", v_o, v[:2] + v[2] * perp(rot(q[2], base["mount"])), atol=1e-12)
    # J* maps joint rates to the ender's velocity when the base moves so that momentum is zero
    w = np.random.default_rng(1).normal(size=n)
    vb = -np.linalg.solve(m[:3, :3], m[:3, 3:] @ w)
    vv = np.concatenate((vb, w))
    ref.check_close("momentum zero", (m @ vv)[:3], np.zeros(3), atol=1e-12)
    ref.check_close("J*", jstar @ w, arm.frame_jacobian(q, arm.ender) @ vv, atol=1e-12)

    return {
        "n": n,
        "links": [{k: float(l[k]) for k in ("length", "com", "mass", "inertia")} for l in links],
        "stiffness": [float(j["stiffness"]) for j in joints],
        "rest_angle": [float(j["rest_angle"]) for j in joints],
        "friction": {k: [float(j["friction"][k]) for j in joints] for k in ref.FRICTION_KEYS},
        "base": {
            "mass": float(base["mass"]),
            "inertia": float(base["inertia"]),
            "mount": [float(x) for x in base["mount"]],
            "attitude": {k: float(base["attitude"][k]) for k in ("kp", "kd", "target")},
        },
        "q": [float(x) for x in q],
        "v": [float(x) for x in v],
        "origin_position": [float(x) for x in p_o],
        "origin_velocity": [float(x) for x in v_o],
        "force": [float(x) for x in forces["force"]],
        "moment": float(forces["moment"]),
        "base_force": [float(x) for x in forces["base_force"]],
        "base_moment": float(forces["base_moment"]),
        "mass_matrix": [[float(x) for x in row] for row in m],
        "qdd": [float(x) for x in qdd],
        "origin_acceleration": [float(x) for x in a_o],
        "momentum": [float(x) for x in mom],
        "generalized_jacobian": [[float(x) for x in row] for row in jstar],
        "ender_position": [float(x) for x in ender_w],
    }


def random_sample(rng, n):
    u = rng.uniform
    links, joints = [], []
    for _ in range(n):
        length = u(0.05, 0.5)
        links.append({"length": length, "com": u(0.2, 0.8) * length, "mass": u(0.5, 5.0), "inertia": u(0.005, 0.1)})
    for _ in range(n):
        joints.append({
            "stiffness": u(50.0, 500.0),
            "rest_angle": u(-math.pi, math.pi),
            "friction": {
                "viscous": u(0.0, 2.0), "coulomb": u(0.0, 2.0), "stribeck": u(0.0, 2.0),
                "coulomb_sharpness": u(0.5, 5.0), "stribeck_sharpness": u(0.5, 5.0),
            },
        })
    base = {
        "mass": math.exp(u(math.log(1.0), math.log(200.0))),
        "inertia": math.exp(u(math.log(0.05), math.log(20.0))),
        "mount": [u(-0.5, 0.5), u(-0.5, 0.5)],
        "attitude": {"kp": u(0.0, 200.0), "kd": u(0.0, 20.0), "target": u(-math.pi, math.pi)},
    }
    q = np.concatenate(([u(-2.0, 2.0), u(-2.0, 2.0), u(-math.pi, math.pi)], u(-math.pi, math.pi, n)))
    v = np.concatenate(([u(-1.0, 1.0), u(-1.0, 1.0), u(-1.0, 1.0)], u(-3.0, 3.0, n)))
    forces = {
        "force": [u(-100.0, 100.0), u(-100.0, 100.0)],
        "moment": u(-10.0, 10.0),
        "base_force": [u(-50.0, 50.0), u(-50.0, 50.0)],
        "base_moment": u(-10.0, 10.0),
    }
    return dynamics_sample(links, joints, base, q, v, forces)


def make_dynamics(rng):
    samples = []
    links, joints = ref.paper_arm()
    base = {"mass": 400.0, "inertia": 60.0, "mount": [0.5, 0.0], "attitude": {"kp": 0.0, "kd": 0.0, "target": 0.0}}
    none = {"force": [0.0, 0.0], "moment": 0.0, "base_force": [0.0, 0.0], "base_moment": 0.0}
    # The paper's arm on the example spacecraft, at rest (O at the world origin) with
    # joint rates (2, 2): the base recoils.
    samples.append(dynamics_sample(links, joints, base, [-0.5, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 2.0, 2.0], none))
    for n in (2, 3):
        for _ in range(N_RANDOM_PER_SIZE):
            samples.append(random_sample(rng, n))
    return samples


# --------------------------------------------------------------------------
# Output 2: trajectories
# --------------------------------------------------------------------------


def scenario_toml(sc):
    """The scenario dict in the spacearm scenario format (with the free-base keys)."""
    b = sc["base"]
    out = rd.toml_head(sc) + rd.toml_arm(sc) + rd.toml_initial(sc) + [
        "",
        "[base]",
        "free = true",
        f"mass = {rd.fmt(b['mass'])}",
        f"inertia = {rd.fmt(b['inertia'])}",
        f"mount = {rd.fmt_vec(b['mount'])}",
        f"velocity = {rd.fmt_vec(b['velocity'])}",
        f"rate = {rd.fmt(b['rate'])}",
    ]
    if b.get("attitude") is not None:
        a = b["attitude"]
        out += ["", "[base.attitude]"] + [f"{k} = {rd.fmt(a[k])}" for k in ("kp", "kd", "target")]
    out += rd.toml_loads("base.load", b.get("load", [])) + rd.toml_loads("load", sc.get("load", []))
    out += rd.toml_captures(sc.get("capture", []))
    return rd.toml_text(out)


def load_scenario(text):
    sc = tomllib.loads(text)
    links = sc.get("link") or [dict(ref.PAPER_LINK) for _ in range(2)]
    joints = sc.get("joint") or [{**ref.PAPER_JOINT, "friction": dict(ref.PAPER_JOINT["friction"])} for _ in links]
    base = sc["base"]
    assert base["free"] is True
    return {
        "name": sc["name"],
        "duration": float(sc["duration"]),
        "output_rate": float(sc["output_rate"]),
        "links": links,
        "joints": joints,
        "theta": np.array(sc["initial"]["angles"], dtype=float),
        "theta_dot": np.array(sc["initial"]["rates"], dtype=float),
        "base": {
            "mass": float(base["mass"]),
            "inertia": float(base["inertia"]),
            "mount": [float(x) for x in base.get("mount", [0.0, 0.0])],
            "velocity": [float(x) for x in base.get("velocity", [0.0, 0.0])],
            "rate": float(base.get("rate", 0.0)),
            "attitude": base.get("attitude"),
        },
        "base_loads": base.get("load", []),
        "loads": sc.get("load", []),
        "captures": sorted(sc.get("capture", []), key=lambda c: c["time"]),
    }


def active(loads, t_mid):
    f, mz = np.zeros(2), 0.0
    for ld in loads:
        if ld["start"] <= t_mid < ld["start"] + ld["duration"]:
            f += np.array(ld["force"], dtype=float)
            mz += float(ld["moment"])
    return f, mz


def segments(sc):
    cuts = {0.0, sc["duration"]}
    for ld in sc["loads"] + sc["base_loads"]:
        cuts |= {float(ld["start"]), float(ld["start"]) + float(ld["duration"])}
    for c in sc["captures"]:
        cuts.add(float(c["time"]))
    cuts = sorted(t for t in cuts if 0.0 <= t <= sc["duration"])
    return list(zip(cuts[:-1], cuts[1:]))


def plastic_capture(sc, before, after, cap, y):
    """M+ v+ = M- v- + J_t^T p_t, p_t = (m_t v_t, I_t w_t): momentum of base + arm + target."""
    nv = before.nv
    q, v = y[:nv], y[nv:]
    m_minus = before.mass_matrix(q)
    m_plus = after.mass_matrix(q)
    l_n = float(sc["links"][-1]["length"])
    jt, p_target = before.point_jacobian(q, before.last_joint, (l_n + float(cap["offset"]), 0.0))
    mt = np.diag([float(cap["mass"]), float(cap["mass"]), float(cap["inertia"])])
    ref.check_close("M+ - M- = J_t^T M_t J_t", m_plus - m_minus, jt.T @ mt @ jt, atol=1e-12)
    p_t = mt @ np.array([cap["velocity"][0], cap["velocity"][1], cap["angular_velocity"]], dtype=float)
    v_plus = np.linalg.solve(m_plus, m_minus @ v + jt.T @ p_t)
    # the target's own momentum (linear; angular about the world origin)
    target = np.array([p_t[0], p_t[1], p_t[2] + p_target[0] * p_t[1] - p_target[1] * p_t[0]])
    return np.concatenate((q, v_plus)), target


def simulate(sc):
    n = len(sc["links"])
    nv = n + 3
    rate = sc["output_rate"]
    k_max = round(sc["duration"] * rate)
    t_out = np.array([k / rate for k in range(k_max + 1)])
    b = sc["base"]
    # t = 0: O at the world origin, base angle 0; the base's centre of mass at -mount
    mount = np.array(b["mount"])
    v_c = np.array(b["velocity"]) - b["rate"] * perp(mount)
    y = np.concatenate(([-mount[0], -mount[1], 0.0], sc["theta"], [v_c[0], v_c[1], b["rate"]], sc["theta_dot"]))
    ts, ys, jumps = [], [], []
    segs = segments(sc)
    eps = 1e-12
    for idx, (ta, tb) in enumerate(segs):
        last = idx == len(segs) - 1
        for cap in [c for c in sc["captures"] if abs(c["time"] - ta) < eps]:
            if "velocity" in cap:
                before = FreeArm(sc["links"], b, [c for c in sc["captures"] if c["time"] < ta - eps])
                after = FreeArm(sc["links"], b, [c for c in sc["captures"] if c["time"] <= ta + eps])
                p0 = before.momentum(y[:nv], y[nv:])
                y, target = plastic_capture(sc, before, after, cap, y)
                p1 = after.momentum(y[:nv], y[nv:])
                # the system's momentum (with the target) jumps by the target's own
                ref.check_close("momentum jump = target momentum", p1 - p0, target, atol=1e-11)
                jumps.append({"time": ta, "before": p0.tolist(), "after": p1.tolist(),
                              "target": target.tolist()})
        captured = [c for c in sc["captures"] if c["time"] <= ta + eps]
        arm = FreeArm(sc["links"], b, captured)
        f, mz = active(sc["loads"], 0.5 * (ta + tb))
        fb, mb = active(sc["base_loads"], 0.5 * (ta + tb))
        forces = {"force": f, "moment": mz, "base_force": fb, "base_moment": mb}

        def rhs(t, yy, arm=arm, forces=forces):
            q, v = yy[:nv], yy[nv:]
            tau = arm.tau_external(q, v, forces)
            tau[3:] += arm_forces(sc["joints"], q[3:], v[3:])
            qdd = np.linalg.solve(arm.mass_matrix(q), tau - arm.bias(q, v))
            return np.concatenate((v, qdd))

        mask = (t_out >= ta - eps) & ((t_out < tb - eps) | (last & (t_out <= tb + eps)))
        t_piece = t_out[mask]
        t_eval = np.unique(np.append(np.clip(t_piece, ta, tb), tb))
        sol = solve_ivp(rhs, (ta, tb), y, method="DOP853", rtol=RTOL, atol=ATOL, t_eval=t_eval)
        if not sol.success:
            raise RuntimeError(f"{sc['name']}: integration failed on [{ta}, {tb}]: {sol.message}")
        ts.append(t_piece)
        ys.append(sol.y.T[: len(t_piece)])
        y = sol.y[:, -1].copy()
    t_all, y_all = np.concatenate(ts), np.concatenate(ys)
    assert len(t_all) == k_max + 1 and np.array_equal(t_all, t_out)
    return t_all, y_all, jumps


def arm_at(sc, t):
    """The Pinocchio model with the targets captured by time t (a sample at a capture time
    shows the state just after it)."""
    return FreeArm(sc["links"], sc["base"], [c for c in sc["captures"] if c["time"] <= t + 1e-12])


def trajectory_record(text):
    sc = load_scenario(text)
    n = len(sc["links"])
    nv = n + 3
    t, y, jumps = simulate(sc)
    rec = {"name": sc["name"], "scenario_toml": text, "t": [float(x) for x in t]}
    cols = {k: [] for k in ("base_x", "base_y", "base_angle", "ender_x", "ender_y", "ender_bx", "ender_by",
                            "momentum_x", "momentum_y", "angular_momentum")}
    for tk, row in zip(t, y):
        arm = arm_at(sc, tk)
        q, v = row[:nv], row[nv:]
        p_o = arm.frame_position(q, arm.origin)
        p_e = arm.frame_position(q, arm.ender)
        eb = arm.ender_in_base_frame(q)
        mom = arm.momentum(q, v)
        for k, x in zip(cols, (p_o[0], p_o[1], q[2], p_e[0], p_e[1], eb[0], eb[1], mom[0], mom[1], mom[2])):
            cols[k].append(float(x))
    rec["theta"] = [[float(x) for x in row[3:nv]] for row in y]
    rec["theta_dot"] = [[float(x) for x in row[nv + 3 :]] for row in y]
    rec.update(cols)
    rec["captures"] = jumps
    return sc, rec, y


def joint(k, rest, bv, bf1, bf2, w1, w2):
    return {"stiffness": k, "rest_angle": rest, "friction": {
        "viscous": bv, "coulomb": bf1, "stribeck": bf2, "coulomb_sharpness": w1, "stribeck_sharpness": w2}}


def scenarios():
    links, joints = ref.paper_arm()
    small_sat = {"mass": 20.0, "inertia": 0.4, "mount": [0.17, 0.02], "velocity": [0.05, -0.02], "rate": 0.1}
    out = []
    # 1. Free floating: no external force, no attitude control. Momentum is conserved.
    out.append({
        "links": links, "joints": joints, "name": "free-drift-2r", "duration": 2.0, "output_rate": 100.0,
        "initial": {"angles": [0.3, -0.4], "rates": [2.0, 2.0]},
        "base": dict(small_sat),
    })
    # 2. Attitude control, base thruster pulses with moments, an ender pulse, a capture that
    #    moves with the ender.
    out.append({
        "links": links, "joints": joints, "name": "free-attitude-loads-capture-2r", "duration": 2.0,
        "output_rate": 100.0,
        "initial": {"angles": [0.0, 0.0], "rates": [0.0, 0.0]},
        "base": {**small_sat, "rate": 0.0, "attitude": {"kp": 40.0, "kd": 6.0, "target": 0.05},
                 "load": [{"start": 0.1, "duration": 0.3, "force": [15.0, -5.0], "moment": 0.8},
                          {"start": 0.9, "duration": 0.2, "force": [-10.0, 20.0], "moment": -1.5}]},
        "load": [{"start": 0.0, "duration": 0.2, "force": [0.0, 100.0], "moment": 0.0}],
        "capture": [{"time": 0.2, "mass": 1.0, "inertia": 0.0, "offset": 0.0}],
    })
    # 3. A plastic capture of a moving, tumbling target on a free base.
    out.append({
        "links": links, "joints": joints, "name": "free-plastic-capture-2r", "duration": 2.0,
        "output_rate": 100.0,
        "initial": {"angles": [0.2, 0.5], "rates": [0.0, 0.0]},
        "base": {"mass": 50.0, "inertia": 3.0, "mount": [0.3, -0.1], "velocity": [0.0, 0.0], "rate": 0.0},
        "capture": [{"time": 0.3, "mass": 2.0, "inertia": 0.02, "offset": 0.03,
                     "velocity": [0.4, -0.3], "angular_velocity": 1.5}],
    })
    # 4. N = 3: everything at once, both kinds of capture.
    out.append({
        "name": "free-three-link-everything", "duration": 1.5, "output_rate": 100.0,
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
        "base": {"mass": 35.0, "inertia": 1.2, "mount": [0.25, 0.05], "velocity": [0.1, -0.05], "rate": -0.2,
                 "attitude": {"kp": 25.0, "kd": 3.0, "target": -0.1},
                 "load": [{"start": 0.3, "duration": 0.5, "force": [8.0, 6.0], "moment": -0.5}]},
        "load": [
            {"start": 0.1, "duration": 0.15, "force": [20.0, -30.0], "moment": 0.0},
            {"start": 0.5, "duration": 0.4, "force": [-10.0, 15.0], "moment": 2.0},
        ],
        "capture": [
            {"time": 0.4, "mass": 0.6, "inertia": 0.004, "offset": 0.02,
             "velocity": [-0.3, 0.2], "angular_velocity": -2.0},
            {"time": 0.7, "mass": 0.8, "inertia": 0.01, "offset": 0.05},
        ],
    })
    return out


# --------------------------------------------------------------------------
# Trajectory checks
# --------------------------------------------------------------------------


def check_trajectory(sc, rec, y):
    n = len(sc["links"])
    nv = n + 3
    b = sc["base"]
    # momentum: constant without external forces, except at captures (the target joins)
    mom = np.column_stack((rec["momentum_x"], rec["momentum_y"], rec["angular_momentum"]))
    if not sc["loads"] and not sc["base_loads"] and b.get("attitude") is None:
        scale = max(1.0, float(np.max(np.abs(mom))))
        cap_times = [c["time"] for c in sc["captures"]]
        for k in range(1, len(rec["t"])):
            if any(rec["t"][k - 1] < tc <= rec["t"][k] for tc in cap_times):
                continue
            d = float(np.max(np.abs(mom[k] - mom[k - 1])))
            assert d < 1e-9 * scale, f"{sc['name']}: momentum changes by {d:e} at t = {rec['t'][k]}"
    # the numpy model's mass matrix at a few samples
    for k in (0, len(y) // 2, len(y) - 1):
        arm = arm_at(sc, rec["t"][k])
        captured = [c for c in sc["captures"] if c["time"] <= rec["t"][k] + 1e-12]
        ref.check_close("trajectory mass vs planar", arm.mass_matrix(y[k][:nv]),
                        planar_free_mass(sc["links"], b, captured, y[k][:nv]))


def main():
    rng = np.random.default_rng(SEED)
    samples = make_dynamics(rng)
    print(f"free dynamics: {len(samples)} samples, all cross-checks passed")
    rd.write_json(DYNAMICS_PATH, {"provenance": rd.provenance(GENERATOR, SEED), "samples": samples})

    cases = []
    for sc_dict in scenarios():
        text = scenario_toml(sc_dict)
        sc, rec, y = trajectory_record(text)
        check_trajectory(sc, rec, y)
        print(f"trajectory {sc['name']}: {len(rec['t'])} samples, {len(rec['captures'])} plastic capture(s)")
        cases.append(rec)
    prov = rd.provenance(GENERATOR, SEED, rd.dop853_integrator(RTOL, ATOL))
    rd.write_json(TRAJECTORIES_PATH, {"provenance": prov, "cases": cases})


if __name__ == "__main__":
    sys.exit(main())
