"""Benchmark: the walking sweep through heelstrike and through MuJoCo, side by side.

(draft)
"""

import argparse
import ctypes
import math
import os
import tempfile
import threading
import time
from pathlib import Path

import mujoco
import numpy as np
from numba import carray, cfunc, njit, prange, types
from numba.extending import intrinsic

import heelstrike
from heelstrike.core import layout as L
from heelstrike.metrics import impact_metrics
from heelstrike.model import pack_parameters

HERE = Path(__file__).resolve().parent
BASE = "walking-linear.toml"
STIFFNESS_KEY = "surface.stiffness"

# --- the MuJoCo model ----------------------------------------------------------------

# per-condition parameters, in mjData.userdata (copied from heelstrike's parameter
# vector P, so both engines read the same numbers)
U_STIFFNESS = 0
U_DAMPING = 1
U_FRICTION = 2          # 0 none, 1 coulomb
U_MU = 3
U_SLIP = 4
U_KP = 5                # 3 values
U_KD = 8                # 3 values
U_GOAL = 11             # 3 values: relative joint angles (the relative-pd goal)
U_SUPPORT = 14          # F0, N
U_SUPPORT_T = 15        # T, s
U_POINTS = 16           # heel u, v, toe u, v, ankle u, v (foot frame, m)
U_LENGTH = 22           # shank and thigh lengths, m
N_USER = 24


def check_supported(scenario):
    """The peer states the MODEL.md linear law, coulomb/no friction, the relative-pd
    controller (or none) and the trailing-leg support; anything else is refused."""
    problems = []
    if scenario.surface.contact != "linear":
        problems.append(f"contact = {scenario.surface.contact!r} (the peer has 'linear')")
    if scenario.control.kind not in ("relative-pd", "none"):
        problems.append(f"control.kind = {scenario.control.kind!r}")
    if scenario.control.gravity_compensation:
        problems.append("control.gravity_compensation")
    if scenario.segments != "all" or scenario.foot_fixed:
        problems.append("segments/foot_fixed")
    if problems:
        raise ValueError("the MuJoCo peer does not model: " + ", ".join(problems))


def mjcf(P, dt, integrator="RK4"):
    """MJCF of the four-segment body whose parameters heelstrike's kernels read (P).

    World y (up) is MuJoCo's z; heelstrike's z (the subject's right) is MuJoCo's -y, so
    every hinge turns about (0, -1, 0) and a positive angle is counter-clockwise in
    the x-z view, as heelstrike's angles. The foot body's origin is its centre of mass,
    so its two slides are x and y of MODEL.md and its hinge is phi; the ankle, knee
    and hip hinges are the relative angles theta1 - phi, theta2 - theta1, theta3 -
    theta2 (each link's x axis runs from its distal joint to its proximal end). No
    geoms (no mass from geometry, no MuJoCo contacts): every force but gravity is the
    passive callback's.
    """
    def inertial(mass, com, inertia):
        # the planar inertia about y; the out-of-plane axes take the same value (any
        # positive value that passes MuJoCo's triangle inequality does not act in the plane)
        return (f'<inertial pos="{float(com)!r} 0 0" mass="{float(mass)!r}" '
                f'diaginertia="{float(inertia)!r} {float(inertia)!r} {float(inertia)!r}"/>')

    def site(name, u, v):
        return f'<site name="{name}" pos="{float(u)!r} 0 {float(v)!r}"/>'

    links = []
    for i, name in enumerate(("shank", "thigh", "trunk")):
        b = L.LINK0 + L.LINK_STRIDE * i
        links.append((name, P[b + L.L_MASS], P[b + L.L_LENGTH], P[b + L.L_INERTIA],
                      P[b + L.L_COM]))
    joints = ("ankle", "knee", "hip")
    ua, va = P[L.ANKLE_U], P[L.ANKLE_V]
    body = (f'<body name="foot" pos="0 0 0">'
            f'<joint name="x" type="slide" axis="1 0 0"/>'
            f'<joint name="y" type="slide" axis="0 0 1"/>'
            f'<joint name="phi" type="hinge" axis="0 -1 0"/>'
            + inertial(P[L.FOOT_MASS], 0.0, P[L.FOOT_INERTIA])
            + site("heel", P[L.HEEL_U], P[L.HEEL_V]) + site("toe", P[L.TOE_U], P[L.TOE_V]))
    tail = "</body>"
    pos = f"{float(ua)!r} 0 {float(va)!r}"
    for (name, mass, length, inertia, frac), joint in zip(links, joints):
        body += (f'<body name="{name}" pos="{pos}">'
                 f'<joint name="{joint}" type="hinge" axis="0 -1 0"/>'
                 + inertial(mass, frac * length, inertia)
                 + site(f"{name}_top", length, 0.0))
        tail += "</body>"
        pos = f"{float(length)!r} 0 0"
    return (f'<mujoco model="heelstrike-peer">'
            f'<compiler angle="radian" inertiafromgeom="false"/>'
            f'<option timestep="{float(dt)!r}" gravity="0 0 {-float(P[L.GRAVITY])!r}" '
            f'integrator="{integrator}"><flag contact="disable" constraint="disable" sensor="disable" actuation="disable"/></option>'
            f'<size nuserdata="{N_USER}"/>'
            f'<worldbody>{body}{tail}</worldbody></mujoco>')


def user_params(P):
    """userdata of one condition, from heelstrike's parameter vector."""
    u = np.zeros(N_USER)
    u[U_STIFFNESS] = P[L.STIFFNESS]
    u[U_DAMPING] = P[L.DAMPING]
    u[U_FRICTION] = P[L.FRICTION]
    u[U_MU] = P[L.MU]
    u[U_SLIP] = P[L.SLIP_VELOCITY]
    gains = P[L.CONTROL] == L.CONTROL_RELATIVE_PD
    u[U_KP:U_KP + 3] = P[L.KP:L.KP + 3] * gains
    u[U_KD:U_KD + 3] = P[L.KD:L.KD + 3] * gains
    u[U_GOAL:U_GOAL + 3] = P[L.GOAL:L.GOAL + 3]
    u[U_SUPPORT] = P[L.SUPPORT_FORCE]
    u[U_SUPPORT_T] = P[L.SUPPORT_DURATION]
    u[U_POINTS:U_POINTS + 6] = P[L.HEEL_U:L.HEEL_U + 6]
    for i in range(2):
        u[U_LENGTH + i] = P[L.LINK0 + L.LINK_STRIDE * i + L.L_LENGTH]
    return u


def to_mujoco(q, qdot):
    """heelstrike (x, y, phi, theta1..3) and rates -> MuJoCo qpos, qvel (relative hinges)."""
    q = np.asarray(q, dtype=float)
    qdot = np.asarray(qdot, dtype=float)
    qpos = np.concatenate([q[:3], np.diff(q[2:])])
    qvel = np.concatenate([qdot[:3], np.diff(qdot[2:])])
    return qpos, qvel


def from_mujoco(qpos, qvel):
    """MuJoCo qpos, qvel (..., 6) -> heelstrike q, qdot (absolute angles)."""
    q = np.concatenate([qpos[..., :2], np.cumsum(qpos[..., 2:], axis=-1)], axis=-1)
    qdot = np.concatenate([qvel[..., :2], np.cumsum(qvel[..., 2:], axis=-1)], axis=-1)
    return q, qdot


@njit(cache=True)
def apply_forces(qpos, qvel, t, u, qfrc):
    """Add the MODEL.md contact, relative-pd and trailing-leg forces at MuJoCo state
    (qpos, qvel, t) to qfrc, as generalized forces on MuJoCo's coordinates; return the
    vertical GRF. In heelstrike's coordinates q = T s (s MuJoCo's), so Q_mujoco =
    T^T Q: the foot's rows as they are, and row j >= 2 the sum of heelstrike's rows j..5."""
    phi = qpos[2]
    c = math.cos(phi)
    s = math.sin(phi)
    w = qvel[2]
    grf = 0.0
    for p in range(2):
        pu = u[U_POINTS + 2 * p]
        pv = u[U_POINTS + 2 * p + 1]
        dx = c * pu - s * pv
        dy = s * pu + c * pv
        depth = -(qpos[1] + dy)
        if depth > 0.0:
            fn = u[U_STIFFNESS] * depth - u[U_DAMPING] * (qvel[1] + w * dx)
            if fn > 0.0:
                ft = 0.0
                if u[U_FRICTION] != 0.0:
                    ft = -u[U_MU] * fn * math.tanh((qvel[0] - w * dy) / u[U_SLIP])
                qfrc[0] += ft
                qfrc[1] += fn
                qfrc[2] += dx * fn - dy * ft
                grf += fn
    # relative-pd: the hinge angles are the joint angles; a joint torque acts on its
    # hinge alone (heelstrike's Q_tau = (0, 0, -ta, ta - tk, tk - th, th) summed as above)
    for j in range(3):
        qfrc[3 + j] += (-u[U_KP + j] * (qpos[3 + j] - u[U_GOAL + j])
                        - u[U_KD + j] * qvel[3 + j])
    T = u[U_SUPPORT_T]
    if T > 0.0 and t < T:
        F = u[U_SUPPORT] * 0.5 * (1.0 + math.cos(math.pi * max(t, 0.0) / T))
        th1 = phi + qpos[3]
        th2 = th1 + qpos[4]
        ankle_x = c * u[U_POINTS + 4] - s * u[U_POINTS + 5]
        j4 = u[U_LENGTH + 1] * math.cos(th2)
        j3 = u[U_LENGTH] * math.cos(th1) + j4
        qfrc[1] += F
        qfrc[2] += F * (ankle_x + j3)
        qfrc[3] += F * j3
        qfrc[4] += F * j4
    return grf


@njit(cache=True)
def vertical_grf(qpos, qvel, u):
    """Vertical GRF of the contact law alone at one MuJoCo state (no forces applied)."""
    scratch = np.zeros(6)
    u_contact = u.copy()
    u_contact[U_KP:U_GOAL + 3] = 0.0
    u_contact[U_SUPPORT_T] = 0.0
    return apply_forces(qpos, qvel, 0.0, u_contact, scratch)


# --- the passive-force callback --------------------------------------------------------

@intrinsic
def _f64_ptr(typingctx, address):
    """An int64 address as a float64 pointer (for numba.carray)."""
    sig = types.CPointer(types.float64)(types.int64)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(signature.return_type))
    return sig, codegen


@intrinsic
def _i64_ptr(typingctx, address):
    sig = types.CPointer(types.int64)(types.int64)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(signature.return_type))
    return sig, codegen


def data_offsets(model):
    """Byte offsets in mjData of `time` and of the qpos, qvel, qfrc_passive and userdata
    pointers, found by scanning a fresh mjData for their values: the bindings give the
    struct's address (MjData._address) and each field as a numpy view of MuJoCo's
    buffer. The scan reads page by page and stops once every field is found, so it
    never reads a page the struct does not reach."""
    data = mujoco.MjData(model)
    data.time = 8765.4321            # a value no other field holds
    targets = {"time": int(np.float64(data.time).view(np.int64))}
    for name in ("qpos", "qvel", "qfrc_passive", "userdata"):
        targets[name] = getattr(data, name).ctypes.data
    hits = {name: [] for name in targets}
    start = pos = data._address
    stop = None
    while stop is None or pos < stop:
        end = (pos // 4096 + 1) * 4096 if stop is None else stop
        words = np.frombuffer(ctypes.string_at(pos, end - pos), dtype=np.int64)
        for name, value in targets.items():
            hits[name].extend(int(pos - start + 8 * i) for i in np.nonzero(words == value)[0])
        pos = end
        if stop is None and all(hits.values()):
            # the pointer of an empty array equals the next array's (mjData.buffer is
            # qpos's, act_dot's is userdata's): such aliases come just before the field,
            # so read a little further and take the last match (the struct goes on for
            # hundreds of pointers after userdata)
            stop = max(pos, start + max(h[-1] for h in hits.values()) + 256)
        if pos - start > 1 << 22:
            raise RuntimeError(f"mjData fields not found: {[n for n in hits if not hits[n]]}")
    return {name: found[-1] for name, found in hits.items()}


def passive_callback(offsets):
    """A C function for mjcb_passive (compiled by numba, called by MuJoCo without the
    GIL from any thread): adds apply_forces() at the current stage's state to
    qfrc_passive, with the parameters of the mjData's userdata."""
    o_time, o_qpos, o_qvel = offsets["time"], offsets["qpos"], offsets["qvel"]
    o_qfrc, o_user = offsets["qfrc_passive"], offsets["userdata"]

    # (const mjModel*, mjData*): pointers are 64-bit integers in the x86-64/aarch64 ABIs
    @cfunc(types.void(types.int64, types.int64), nopython=True)
    def callback(model, data):
        qpos = carray(_f64_ptr(carray(_i64_ptr(data + o_qpos), 1)[0]), 6)
        qvel = carray(_f64_ptr(carray(_i64_ptr(data + o_qvel), 1)[0]), 6)
        qfrc = carray(_f64_ptr(carray(_i64_ptr(data + o_qfrc), 1)[0]), 6)
        user = carray(_f64_ptr(carray(_i64_ptr(data + o_user), 1)[0]), N_USER)
        t = carray(_f64_ptr(data + o_time), 1)[0]
        apply_forces(qpos, qvel, t, user, qfrc)
    return callback


# --- MuJoCo's batch: a compiled loop over conditions calling mj_step -------------------

def _mujoco_library():
    """libmujoco as loaded by the bindings (the same process-wide instance: its
    mjcb_passive is the one mujoco.set_mjcb_passive sets)."""
    folder = Path(mujoco.__file__).parent
    names = sorted(folder.glob("libmujoco.so*")) + sorted(folder.glob("libmujoco*.dylib"))
    lib = ctypes.CDLL(str(names[0]))
    functions = {}
    for name in ("mj_step", "mj_resetData"):
        f = getattr(lib, name)
        # (const mjModel*, mjData*), passed as 64-bit integers (numba calls ctypes
        # functions of integer arguments in nopython mode)
        f.argtypes = [ctypes.c_int64, ctypes.c_int64]
        f.restype = None
        functions[name] = f
    return functions


def make_batch_runner(offsets):
    """A numba-compiled batch: each of nthread threads takes its own mjData and steps
    every nthread-th condition from reset to the end, sampling the vertical GRF from the
    state every `stride` steps and locating first contact within its step."""
    lib = _mujoco_library()
    mj_step, mj_reset = lib["mj_step"], lib["mj_resetData"]
    o_time, o_qpos, o_qvel, o_user = (offsets[k] for k in ("time", "qpos", "qvel", "userdata"))

    @njit(parallel=True)
    def run(model, datas, user, qpos0, qvel0, dt, nsteps, stride, grf, t_contact, states):
        nthread = datas.shape[0]
        n = user.shape[0]
        for w in prange(nthread):
            d = datas[w]
            qpos = carray(_f64_ptr(carray(_i64_ptr(d + o_qpos), 1)[0]), 6)
            qvel = carray(_f64_ptr(carray(_i64_ptr(d + o_qvel), 1)[0]), 6)
            u = carray(_f64_ptr(carray(_i64_ptr(d + o_user), 1)[0]), N_USER)
            clock = carray(_f64_ptr(d + o_time), 1)
            for i in range(w, n, nthread):
                mj_reset(model, d)
                qpos[:] = qpos0[i]
                qvel[:] = qvel0[i]
                u[:] = user[i]
                clock[0] = 0.0
                grf[i, 0] = vertical_grf(qpos, qvel, u)
                if states.shape[0]:
                    states[i, 0, :6] = qpos
                    states[i, 0, 6:] = qvel
                low = lowest_point(qpos, u)
                t_contact[i] = 0.0 if grf[i, 0] > 0.0 else np.nan
                for step in range(1, nsteps + 1):
                    mj_step(model, d)
                    if np.isnan(t_contact[i]):
                        now = lowest_point(qpos, u)
                        if now < 0.0:
                            # linear in the step: where the lowest point crossed y = 0
                            t_contact[i] = dt * (step - 1 + low / (low - now))
                        low = now
                    if step % stride == 0:
                        grf[i, step // stride] = vertical_grf(qpos, qvel, u)
                        if states.shape[0]:
                            states[i, step // stride, :6] = qpos
                            states[i, step // stride, 6:] = qvel
    return run


@njit(cache=True)
def lowest_point(qpos, u):
    """Height of the lower of heel and toe."""
    c = math.cos(qpos[2])
    s = math.sin(qpos[2])
    low = np.inf
    for p in range(2):
        low = min(low, qpos[1] + s * u[U_POINTS + 2 * p] + c * u[U_POINTS + 2 * p + 1])
    return low


class MujocoPeer:
    """The MuJoCo model of a base scenario and a batch runner over conditions."""

    def __init__(self, scenario, dt, integrator="RK4", nthread=2):
        check_supported(scenario)
        self.P = pack_parameters(scenario)
        self.dt = dt
        self.model = mujoco.MjModel.from_xml_string(mjcf(self.P, dt, integrator))
        self.offsets = data_offsets(self.model)
        self.callback = passive_callback(self.offsets)
        mujoco.set_mjcb_passive(self.callback.ctypes)
        self.datas = [mujoco.MjData(self.model) for _ in range(nthread)]
        self.addresses = np.array([d._address for d in self.datas], dtype=np.int64)
        self.runner = make_batch_runner(self.offsets)

    def run(self, scenarios, duration, sample_dt, record=False):
        """Vertical GRF samples (n, m), their times (m,), first contact times (n,) and,
        with `record`, the MuJoCo states (qpos, qvel) at the samples (n, m, 12)."""
        n = len(scenarios)
        user = np.empty((n, N_USER))
        qpos0 = np.empty((n, 6))
        qvel0 = np.empty((n, 6))
        for i, sc in enumerate(scenarios):
            check_supported(sc)
            user[i] = user_params(pack_parameters(sc))
            qpos0[i], qvel0[i] = to_mujoco(sc.q0, sc.qdot0)
        nsteps = int(round(duration / self.dt))
        stride = max(1, int(round(sample_dt / self.dt)))
        times = np.arange(nsteps // stride + 1) * stride * self.dt
        grf = np.zeros((n, len(times)))
        t_contact = np.empty(n)
        states = np.zeros((n if record else 0, len(times), 12))
        self.runner(self.model._address, self.addresses, user, qpos0, qvel0, self.dt,
                    nsteps, stride, grf, t_contact, states)
        return (times, grf, t_contact) + ((states,) if record else ())
