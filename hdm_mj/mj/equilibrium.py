"""The static equilibrium of a scene under gravity with the fluid at rest, and where it is stored.

Solved on the scene's free DOFs (every DOF not held by a drive; free and ball joints through
``mj_integratePos``), with each HDM's act states at rest for its deflection. Each HDM's Table 2
column follows its static load (iterated to consistency); each drive's ``hold`` becomes the force
that keeps its body at rest besides the weight. The result is stored in the compiled model (the
HDMs' ``preload`` and the drives' ``hold`` config, every keyframe's qpos and act) and, with
:func:`write_equilibrium`, in the scene file, so that any MuJoCo tool starts the scene at rest.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from ..errors import OutputError, ParameterError
from ..textfiles import atomic_write
from .spec import SceneError

__all__ = ["Equilibrium", "solve_equilibrium", "store_in_spec", "write_equilibrium", "set_rest_act", "fmt"]

PRELOAD_TOL_N = 1e-7
MAX_STEP = 2e-3  # Newton steps limited to 2 mm or 2 mrad: the iterate stays inside the mounts' tables


@dataclass
class Equilibrium:
    qpos: np.ndarray
    act: np.ndarray
    preloads: dict[str, float] = field(default_factory=dict)  # HDM instance -> static load (N)
    holds: dict[str, float] = field(default_factory=dict)  # drive instance -> held force (N)
    residual: float = 0.0  # largest free-DOF acceleration left (m/s^2 or rad/s^2)


def fmt(value: float, unit: str = "") -> str:
    """A float written so that it reads back bit for bit."""
    return repr(float(value)) + (f" {unit}" if unit else "")


def set_rest_act(model, data, mounts) -> None:
    """Each HDM's states at rest for its current deflection (positions set, kinematics fresh)."""
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    mujoco.mj_tendon(model, data)
    mujoco.mj_transmission(model, data)
    for b in mounts:
        L = float(data.actuator_length[b.actuator_id])
        rest = b.model.rest(L, b.params(data)["preload"])
        data.act[b.act_adr:b.act_adr + b.n_states] = b.model.initial_state(rest)


class _Residual:
    """Free-DOF accelerations at q = q0 (+) dq, velocities zero, HDMs at rest, excitations off."""

    def __init__(self, model, data, free, mounts):
        self.m, self.d, self.free, self.mounts = model, data, free, mounts
        self.q0 = model.qpos0.copy()
        self.dq = np.zeros(model.nv)

    def qpos(self, x):
        self.dq[:] = 0.0
        self.dq[self.free] = x
        q = self.q0.copy()
        mujoco.mj_integratePos(self.m, q, self.dq, 1.0)
        return q

    def __call__(self, x):
        d = self.d
        d.qpos[:] = self.qpos(x)
        d.qvel[:] = 0.0
        d.ctrl[:] = 0.0
        d.time = 0.0
        set_rest_act(self.m, d, self.mounts)
        mujoco.mj_forward(self.m, d)
        return d.qacc[self.free].copy()


def _coupled_groups(model, data, free: list[int]) -> list[list[int]]:
    """Positions in ``free`` that can affect each other's accelerations: DOFs of one kinematic tree or
    joined by an actuator (a mount between two bodies). Independent groups share Jacobian columns."""
    parent = list(range(len(free)))

    def root(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    pos = {k: n for n, k in enumerate(free)}
    moment = np.zeros((model.nu, model.nv))
    mujoco.mj_forward(model, data)
    mujoco.mju_sparse2dense(moment, data.actuator_moment, data.moment_rownnz, data.moment_rowadr, data.moment_colind)
    links = [[pos[k] for k in free if model.dof_treeid[k] == t] for t in set(int(model.dof_treeid[k]) for k in free)]
    links += [[pos[k] for k in np.flatnonzero(row) if k in pos] for row in moment]
    for group in links:
        for a in group[1:]:
            parent[root(a)] = root(group[0])
    groups: dict[int, list[int]] = {}
    for n in range(len(free)):
        groups.setdefault(root(n), []).append(n)
    return list(groups.values())


def _jacobian(res: _Residual, x, groups, h: float = 1e-7) -> np.ndarray:
    """Central differences, one pair of evaluations per colour: the j-th DOF of every group together."""
    n = len(x)
    J = np.zeros((n, n))
    for c in range(max(len(g) for g in groups)):
        cols = {g[c]: g for g in groups if c < len(g)}
        e = np.zeros(n)
        e[list(cols)] = h
        diff = (res(x + e) - res(x - e)) / (2 * h)
        for col, rows in cols.items():
            J[rows, col] = diff[rows]
    return J


def _newton(res: _Residual, x, where: str, groups, *, tol: float = 1e-10, iterations: int = 100):
    r = res(x)
    for _ in range(iterations):
        if np.abs(r).max() < tol:
            return x
        try:
            dx = -np.linalg.solve(_jacobian(res, x, groups), r)
        except np.linalg.LinAlgError:
            raise SceneError(f"{where}: static equilibrium: singular stiffness (a DOF without mount support?)") from None
        x = x + dx / max(1.0, np.abs(dx).max() / MAX_STEP)
        r = res(x)
    raise SceneError(f"{where}: static equilibrium not found (residual acceleration {np.abs(r).max():.3g}); "
                     f"check the mount rates, positions and the masses")


def solve_equilibrium(model, data, bindings, where: str) -> Equilibrium:
    """The static equilibrium (see the module text); ``data`` is scratch (its blocks are overridden)."""
    driven = {b.dof for b in bindings.drives.values()}
    free = [k for k in range(model.nv) if k not in driven]
    mounts = bindings.mounts
    for b in mounts:
        b.params(data)["preload"] = 0.0
    for b in bindings.drives.values():
        b.params(data)["hold"] = 0.0
    res = _Residual(model, data, free, mounts)
    x = np.zeros(len(free))
    res(x)
    groups = _coupled_groups(model, data, free) if free else []
    for _ in range(8):
        if free:
            x = _newton(res, x, where, groups)
        res(x)
        changed = 0.0
        for b in mounts:
            f = -float(data.actuator_force[b.actuator_id])
            if f < 0:
                raise SceneError(f"{where}: HDM '{b.actuator}' is in tension at equilibrium ({f:.1f} N): check its "
                                 f"orientation (compression must be positive length: gear -1 on a joint, "
                                 f"\"0 0 -1 0 0 0\" on a site pair)")
            try:
                b.model.params.check_preload(f)
            except ParameterError as exc:
                raise SceneError(f"{where}: HDM '{b.actuator}': static load {f:.1f} N: {exc}") from None
            changed = max(changed, abs(f - b.params(data)["preload"]))
            b.params(data)["preload"] = f
        if changed < PRELOAD_TOL_N:
            break
    res(x)
    # what each drive holds besides the weight: the mounts' static reaction on the driven body
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M)
    holds = {}
    for b in bindings.drives.values():
        holds[b.name] = -float(M[b.dof] @ data.qacc)
        b.params(data)["hold"] = holds[b.name]
    r = res(x)
    return Equilibrium(data.qpos.copy(), data.act.copy(), {b.name: float(b.params(data)["preload"]) for b in mounts},
                       holds, float(np.abs(r).max()) if r.size else 0.0)


def store_in_spec(spec: mujoco.MjSpec, eq: Equilibrium) -> None:
    """The equilibrium into the spec: HDM preloads, drive holds, every keyframe (one named 'equilibrium' at least)."""
    for inst in spec.plugins:
        if inst.name in eq.preloads:
            inst.config = {**inst.config, "preload": fmt(eq.preloads[inst.name], "N")}
        elif inst.name in eq.holds:
            inst.config = {**inst.config, "hold": fmt(eq.holds[inst.name], "N")}
    if not any(k.name == "equilibrium" for k in spec.keys):
        spec.add_key(name="equilibrium")
    for k in spec.keys:
        k.qpos = eq.qpos.tolist()
        k.qvel = [0.0] * len(k.qvel) if len(k.qvel) else []
        k.act = eq.act.tolist()
        k.time = 0.0


def stored_equilibrium(model) -> tuple[np.ndarray, np.ndarray] | None:
    """The 'equilibrium' keyframe of a compiled model, if it has one."""
    k = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "equilibrium")
    return (model.key_qpos[k].copy(), model.key_act[k].copy()) if k >= 0 else None


# -- the scene file ----------------------------------------------------------------------------

def _set_config(block: str, key: str, value: str) -> str:
    """``block`` (an <instance> element's text) with config ``key`` set to ``value``."""
    pat = re.compile(r'(<config\s+key="%s"\s+value=")[^"]*(")' % re.escape(key))
    if pat.search(block):
        return pat.sub(lambda m: m.group(1) + value + m.group(2), block, count=1)
    indent = re.search(r"\n([ \t]*)<config", block)
    close = re.search(r"\n?([ \t]*)</instance>", block)
    pad = indent.group(1) if indent else (close.group(1) + "  " if close else "  ")
    line = f'<config key="{key}" value="{value}"/>'
    if close is None:  # <instance name="x"/>: open it up
        return re.sub(r"\s*/>$", f">\n{pad}{line}\n</instance>", block)
    return block[:close.start()] + f"\n{pad}{line}" + block[close.start():]


def _set_key_state(element: str, qpos: str, act: str) -> str:
    """A <key .../> element with its qpos and act replaced (qvel removed: at rest)."""
    body = re.sub(r'\s+(qpos|act|qvel)="[^"]*"', "", element)
    end = re.search(r"\s*/?>$", body)
    return body[:end.start()] + f' qpos="{qpos}" act="{act}"' + body[end.start():]


def write_equilibrium(path, eq: Equilibrium, *, out=None) -> Path:
    """Write ``eq`` into the scene file (or a copy at ``out``): keyframes, HDM preloads, drive holds.

    Edits only those attributes in the text (comments and layout stay); the plugin instances and
    keyframes must be declared in the scene file itself, not in an included part.
    """
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    values = {**{n: ("preload", fmt(v, "N")) for n, v in eq.preloads.items()},
              **{n: ("hold", fmt(v, "N")) for n, v in eq.holds.items()}}
    found = set()

    def instance(m):
        name = re.search(r'name="([^"]*)"', m.group(0)).group(1)
        if name not in values:
            return m.group(0)
        found.add(name)
        return _set_config(m.group(0), *values[name])

    text = re.sub(r"<instance\b[^>]*/>|<instance\b.*?</instance>", instance, text, flags=re.S)
    missing = set(values) - found
    if missing:
        raise SceneError(f"{path}: plugin instances {sorted(missing)} are declared in an included file; move their "
                         f"<extension> declarations into the scene file so that it holds its own equilibrium")
    qpos, act = " ".join(fmt(v) for v in eq.qpos), " ".join(fmt(v) for v in eq.act)
    if not re.search(r'<key\b[^>]*name="equilibrium"', text):
        if "<keyframe>" in text:
            text = re.sub(r"(<keyframe>)(\s*)", r'\1\2<key name="equilibrium"/>\2', text, count=1)
        else:
            text = re.sub(r"(\n?)</mujoco>", '\n  <keyframe>\n    <key name="equilibrium"/>\n  </keyframe>\n</mujoco>',
                          text, count=1)
    text = re.sub(r"<key\b[^>]*>", lambda m: _set_key_state(m.group(0), qpos, act), text)
    try:
        ET.fromstring(text)
    except ET.ParseError as exc:  # pragma: no cover - the edits keep the file well-formed
        raise SceneError(f"{path}: writing the equilibrium would break the file ({exc})") from None
    target = Path(out) if out is not None else path
    _write_atomically(target, text)
    return target


def _write_atomically(path: Path, text: str) -> None:
    """:func:`hdm_mj.textfiles.atomic_write`, a failure named as an :class:`OutputError`. The folder
    must exist: a scene's meshes and mount files are found relative to it, so none is made."""
    if not path.parent.is_dir():
        raise OutputError(f"cannot write '{path}': no such folder '{path.parent}'")
    try:
        with atomic_write(path) as fh:
            fh.write(text)
    except OSError as exc:
        raise OutputError(f"cannot write '{path}': {exc.strerror or exc} (folder '{path.parent}')") from None