"""The mount as a MuJoCo actuator, and the rig's excitation actuators.

An HDM actuator is a ``<general dyntype="user" actdim="N" gaintype="fixed" gainprm="0"
biastype="user">``: its N internal states (fluid volumes, track momentum, Maxwell branch
deflections) live in ``mjData.act``, its deflection and velocity are the transmission's
``actuator_length`` and ``actuator_velocity`` (compression positive: use ``gear`` -1 on a joint or
``"0 0 -1 0 0 0"`` on a site pair), and its force is the mount model's force, with the sign that
resists compression. ``mjcb_act_dyn`` writes the states' derivatives; ``mjcb_act_bias`` returns the
force. Both evaluate the same generated network kernel the rig uses.

The callbacks are process-global, so one dispatcher serves every loaded scene: each actuator is
marked in ``actuator_dynprm`` (set by the loader after compiling)::

    HDM    [7100 + kind, preload N, deflection offset m, 0 ...]     kind = registered mount model
    DRIVE  [7000, mass kg, gravity along joint, X m, f Hz, z0 m, sign, kp, kv, static force N]
    FORCE  [7001, amplitude, f Hz (0: step), t_start s, offset, 0 ...]

DRIVE prescribes z(t) = z0 + sign X (1 - cos 2 pi f t) on a heavy body by feedforward and a stiff
servo (its reaction errors stay below 1e-5 of the motion); FORCE is a harmonic or step force or
torque. Unmarked actuators are left alone.

Two evaluation paths compute the same thing: ``python`` (reference; Python callbacks, which MuJoCo
cannot keep installed while compiling a model, see ``suspended``) and ``fast`` (numba cfuncs that
read the structs through raw pointers, see :mod:`pointers`).
"""

from __future__ import annotations

import math
from contextlib import contextmanager

import mujoco
import numpy as np

from ..mount import MountModel

__all__ = ["MARK_HDM", "MARK_DRIVE", "MARK_FORCE", "register_model", "install", "installed_path", "suspended"]

MARK_DRIVE = 7000.0
MARK_FORCE = 7001.0
MARK_HDM = 7100.0

_models: list[MountModel] = []
_fast = None  # (dyn cfunc, bias cfunc, number of kinds compiled in)
_installed: str | None = None


def register_model(model: MountModel) -> int:
    """The kind index of a mount model (registered once per model object)."""
    for k, m in enumerate(_models):
        if m is model:
            return k
    if len(_models) >= 99:
        raise RuntimeError("more than 99 distinct mount models in one process")
    _models.append(model)
    return len(_models) - 1


# -- the reference (Python) path ------------------------------------------------------------

def _py_inputs(model: MountModel, L: float, V: float, prm) -> list[float]:
    iv, ix, ip = model.input_index()
    u = [0.0] * len(model.compiled.inputs)
    u[iv] = V
    u[ix] = L + prm[2]
    if ip >= 0:
        u[ip] = prm[1]
    return u


def _py_hdm(m, d, i):
    """Evaluate actuator i's mount model: (adr, dx, y), or None if it is not a (consistent) HDM."""
    prm = m.actuator_dynprm[i]
    mark = prm[0]
    if not (MARK_HDM <= mark < MARK_HDM + 100):
        return None
    model = _models[int(mark - MARK_HDM + 0.5)]
    adr, num = int(m.actuator_actadr[i]), int(m.actuator_actnum[i])
    if num != model.compiled.n_states:
        return None
    x = d.act[adr:adr + num].tolist()
    u = _py_inputs(model, float(d.actuator_length[i]), float(d.actuator_velocity[i]), prm)
    dx = [0.0] * num
    y = [0.0] * len(model.compiled.outputs)
    model.compiled.kernel(float(d.time), x, u, dx, y)
    return adr, dx, y


def _py_act_dyn(m, d, i):
    r = _py_hdm(m, d, i)
    if r is not None:
        adr, dx, _ = r
        d.act_dot[adr:adr + len(dx)] = dx
    return 0.0


def _py_act_bias(m, d, i):
    mark = m.actuator_dynprm[i, 0]
    if mark == MARK_DRIVE:
        return _drive(float(d.time), float(d.actuator_length[i]), float(d.actuator_velocity[i]), m.actuator_dynprm[i])
    if mark == MARK_FORCE:
        return _force(float(d.time), m.actuator_dynprm[i])
    r = _py_hdm(m, d, i)
    return -r[2][0] if r is not None else 0.0


def _drive(t, z, zd, prm):
    mass, g, X, f, z0, sign, kp, kv = prm[1], prm[2], prm[3], prm[4], prm[5], prm[6], prm[7], prm[8]
    w = 2.0 * math.pi * f
    c, s = math.cos(w * t), math.sin(w * t)
    z_des = z0 + sign * X * (1.0 - c)
    v_des = sign * X * w * s
    a_des = sign * X * w * w * c
    return mass * (a_des - g) + kp * (z_des - z) + kv * (v_des - zd) + prm[9]


def _force(t, prm):
    amp, f, t0, offset = prm[1], prm[2], prm[3], prm[4]
    if t < t0:
        return offset
    if f == 0.0:
        return offset + amp
    return offset + amp * math.sin(2.0 * math.pi * f * (t - t0))


# -- the fast (numba cfunc) path --------------------------------------------------------------

_FAST_TEMPLATE = '''
def act_dyn(mp, dp, i):
    mw = carray(ptr_u64(addr_of(mp)), (NM,))
    dw = carray(ptr_u64(addr_of(dp)), (ND,))
    prm = carray(ptr_f64(mw[O_DYNPRM] + np.uint64(80 * i)), (10,))
    mark = prm[0]
    if mark < MARK_HDM or mark >= MARK_HDM + 100.0:
        return 0.0
    kind = int(mark - MARK_HDM + 0.5)
    adr = carray(ptr_i32(mw[O_ACTADR] + np.uint64(4 * i)), (1,))[0]
    num = carray(ptr_i32(mw[O_ACTNUM] + np.uint64(4 * i)), (1,))[0]
    L = carray(ptr_f64(dw[O_LEN] + np.uint64(8 * i)), (1,))[0]
    V = carray(ptr_f64(dw[O_VEL] + np.uint64(8 * i)), (1,))[0]
    t = carray(ptr_f64(addr_of(dp) + np.uint64(8 * O_TIME)), (1,))[0]
    x = carray(ptr_f64(dw[O_ACT] + np.uint64(8 * adr)), (num,))
    xd = carray(ptr_f64(dw[O_ACTDOT] + np.uint64(8 * adr)), (num,))
{dyn_branches}
    return 0.0


def act_bias(mp, dp, i):
    mw = carray(ptr_u64(addr_of(mp)), (NM,))
    dw = carray(ptr_u64(addr_of(dp)), (ND,))
    prm = carray(ptr_f64(mw[O_DYNPRM] + np.uint64(80 * i)), (10,))
    mark = prm[0]
    L = carray(ptr_f64(dw[O_LEN] + np.uint64(8 * i)), (1,))[0]
    V = carray(ptr_f64(dw[O_VEL] + np.uint64(8 * i)), (1,))[0]
    t = carray(ptr_f64(addr_of(dp) + np.uint64(8 * O_TIME)), (1,))[0]
    if mark == MARK_DRIVE:
        return drive(t, L, V, prm)
    if mark == MARK_FORCE:
        return force(t, prm)
    if mark < MARK_HDM or mark >= MARK_HDM + 100.0:
        return 0.0
    kind = int(mark - MARK_HDM + 0.5)
    adr = carray(ptr_i32(mw[O_ACTADR] + np.uint64(4 * i)), (1,))[0]
    num = carray(ptr_i32(mw[O_ACTNUM] + np.uint64(4 * i)), (1,))[0]
    x = carray(ptr_f64(dw[O_ACT] + np.uint64(8 * adr)), (num,))
{bias_branches}
    return 0.0
'''

_BRANCH = '''    {kw} kind == {k}:
        if num != {nx}:
            return 0.0
        u = np.empty({nu})
        u[{iv}] = V
        u[{ix}] = L + prm[2]
{pre}        y = np.empty({ny})
        {dxdecl}
        kernel_{k}(t, x, u, {dxname}, y)
{ret}'''


def _build_fast():
    import numba
    from numba import carray, cfunc, types

    from . import pointers as P

    probe_xml = ('<mujoco><worldbody><body><joint name="j" type="slide"/><geom size=".1" mass="1"/></body></worldbody>'
                 '<actuator><general joint="j" dyntype="user" actdim="2" biastype="user"/></actuator></mujoco>')
    with suspended():
        m = mujoco.MjModel.from_xml_string(probe_xml)
    d = mujoco.MjData(m)
    mo = P.field_offsets(m, ["actuator_dynprm", "actuator_actadr", "actuator_actnum"])
    do = P.field_offsets(d, ["act", "act_dot", "actuator_length", "actuator_velocity"])
    o_time = P.scalar_offset(d, "time", near=min(do.values()))
    ns = {
        "np": np, "math": math, "carray": carray, "ptr_u64": P.ptr_u64, "ptr_f64": P.ptr_f64, "ptr_i32": P.ptr_i32,
        "addr_of": P.addr_of, "NM": max(mo.values()) + 1, "ND": max(do.values()) + 1,
        "O_DYNPRM": mo["actuator_dynprm"], "O_ACTADR": mo["actuator_actadr"], "O_ACTNUM": mo["actuator_actnum"],
        "O_ACT": do["act"], "O_ACTDOT": do["act_dot"], "O_LEN": do["actuator_length"], "O_VEL": do["actuator_velocity"],
        "O_TIME": o_time, "MARK_HDM": MARK_HDM, "MARK_DRIVE": MARK_DRIVE, "MARK_FORCE": MARK_FORCE,
        "drive": numba.njit(_drive), "force": numba.njit(_force),
    }
    dyn_b, bias_b = [], []
    for k, model in enumerate(_models):
        c = model.compiled
        ns[f"kernel_{k}"] = c.njit().kernel
        iv, ix, ip = model.input_index()
        common = dict(kw="if" if k == 0 else "elif", k=k, nx=c.n_states, nu=len(c.inputs), iv=iv, ix=ix,
                      ny=len(c.outputs), pre=f"        u[{ip}] = prm[1]\n" if ip >= 0 else "")
        dyn_b.append(_BRANCH.format(**common, dxdecl="", dxname="xd", ret="        return 0.0\n"))
        bias_b.append(_BRANCH.format(**common, dxdecl=f"dx = np.empty({c.n_states})", dxname="dx",
                                     ret="        return -y[0]\n"))
    src = _FAST_TEMPLATE.format(dyn_branches="".join(dyn_b) or "    pass", bias_branches="".join(bias_b) or "    pass")
    exec(compile(src, "<hdm_mj actuator dispatch>", "exec"), ns)
    sig = types.float64(types.voidptr, types.voidptr, types.int32)
    return cfunc(sig)(ns["act_dyn"]), cfunc(sig)(ns["act_bias"]), len(_models)


def install(path: str = "fast") -> None:
    """Install the process-global callbacks of ``path`` ('fast' or 'python') for all registered models."""
    global _fast, _installed
    if path == "fast":
        if _fast is None or _fast[2] != len(_models):
            _fast = _build_fast()
        mujoco.set_mjcb_act_dyn(_fast[0].ctypes)
        mujoco.set_mjcb_act_bias(_fast[1].ctypes)
    elif path == "python":
        mujoco.set_mjcb_act_dyn(_py_act_dyn)
        mujoco.set_mjcb_act_bias(_py_act_bias)
    else:
        raise ValueError(f"evaluation path {path!r} is not 'fast' or 'python'")
    _installed = path


def installed_path() -> str | None:
    return _installed


def uninstall() -> None:
    global _installed
    mujoco.set_mjcb_act_dyn(None)
    mujoco.set_mjcb_act_bias(None)
    _installed = None


@contextmanager
def suspended():
    """Remove Python callbacks while MuJoCo compiles a model (it runs forward on a model that has
    no Python wrapper, and a Python callback then fails); compiled callbacks may stay."""
    was = _installed
    if was == "python":
        mujoco.set_mjcb_act_dyn(None)
        mujoco.set_mjcb_act_bias(None)
    try:
        yield
    finally:
        if was == "python":
            install("python")
