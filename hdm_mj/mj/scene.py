"""A loaded scene: the compiled model at its static equilibrium, its mounts and excitations, runs.

``load_scene(path)`` reads the file through :func:`~hdm_mj.mj.spec.scene_spec`, compiles it, solves
the static equilibrium (:mod:`.equilibrium`), stores it in the model (HDM preloads, drive holds,
every keyframe) and compiles again: the resulting ``scene.model`` is what MuJoCo's own compiler
makes of the file once the equilibrium is written into it (``hdm-mj equilibrium SCENE --write``),
and it runs under plain ``mj_step`` with nothing of hdm-mj in the loop.

Excitations are keyframes: each starts at the equilibrium and its ``ctrl`` switches the drive and
force actuators on (1: as declared). :meth:`Scene.set_drive` / :meth:`Scene.set_force` change a
source's parameters in the scene's own data (and switch it on); they survive :meth:`Scene.reset`
and :meth:`Scene.select_excitation` clears them.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from pathlib import Path

import mujoco
import numpy as np

from ..errors import ParameterError
from ..resources import scene_path
from . import equilibrium as E
from . import simulation as S
from .bindings import Bindings, DriveBinding, ForceBinding, MountBinding, PluginBinding, RubberBinding, bind, \
    mount_actuators
from .geometry import MountSite, geometry, mount_sites
from .instances import DRIVE, FORCE, HDM
from .plugin import make_data
from .rules import check_timestep, design_gap_problem, timestep_advice
from .simulation import SimulationResult
from .spec import SceneError, compile_spec, hdm_instances, scene_spec
from ..units import accepts_quantities, to_si

__all__ = ["Scene", "load_scene", "SimulationResult", "EQUILIBRIUM_KEY", "MAX_RESULT_BYTES", "CRANK_AXIS_NUMERIC",
           "scene_crank_axis"]

log = logging.getLogger("hdm_mj.mj")
EQUILIBRIUM_KEY = "equilibrium"
MAX_RESULT_BYTES = 2 << 30  # a run kept in memory (simulate) is refused beyond this; stream it (run) instead
STALE_TOL = 1e-9
#: what a parameter changed on a loaded scene must satisfy (the config rules of :mod:`.instances`)
_OVERRIDE_RULES = {
    (DRIVE, "amplitude"): (lambda v: v >= 0, "an amplitude >= 0 m"),
    (DRIVE, "frequency"): (lambda v: v >= 0, "a frequency >= 0 Hz"),
    (DRIVE, "sign"): (lambda v: v in (1.0, -1.0), "+1 or -1"),
    (DRIVE, "servo"): (lambda v: v > 0, "a servo bandwidth > 0 Hz"),
    (DRIVE, "mass"): (lambda v: v > 0, "a mass > 0 kg"),
    (FORCE, "frequency"): (lambda v: v >= 0, "a frequency >= 0 Hz (0: a step)"),
    (HDM, "preload"): (lambda v: v >= 0, "a static load >= 0 N (compression)"),
}


class Scene:
    """A compiled scene at its static equilibrium (see the module text)."""

    def __init__(self, path, *, eval_path: str = "fast", excitation: str | None = None, spec: mujoco.MjSpec | None = None):
        self.path = Path(path) if spec is not None else scene_path(path, error=SceneError)
        self.eval_path = eval_path
        self.spec = spec if spec is not None else scene_spec(self.path, eval_path=eval_path)
        for inst in hdm_instances(self.spec):
            if inst.plugin_name.startswith(HDM) and not inst.config.get("preload"):
                inst.config = {**inst.config, "preload": "0 N"}  # provisional: the solve below sets it
        first = compile_spec(self.spec, self.path)
        scratch = make_data(first)
        first_bindings = bind(first, scratch)
        problem = design_gap_problem(first, scratch, mount_actuators(first_bindings), str(self.path))
        if problem:
            raise SceneError(problem)
        self.equilibrium = E.solve_equilibrium(first, scratch, first_bindings, str(self.path))
        self._check_stored(first)
        E.store_in_spec(self.spec, self.equilibrium)
        self.model = compile_spec(self.spec, self.path)
        self.crank_axis = scene_crank_axis(self.model, self.path)  # modes, recordings and studies take it; settable
        self.data = make_data(self.model)
        self.bindings: Bindings = bind(self.model, self.data)
        #: the timestep rule for each HDM at its static load (:mod:`.rules`); warned about when broken
        self.timestep_advice = timestep_advice(self.model, self.mounts, self.equilibrium.preloads)
        check_timestep(self.model, self.timestep_advice, str(self.path))
        self._sites = mount_sites(self.model, [i for i in range(self.model.nu) if self.actuator_role(i) in ("hdm", "rubber")])
        self._overrides: dict[str, dict[str, float]] = {}  # set_drive etc.: cleared by select_excitation
        self._solved: dict[str, dict[str, float]] = {}  # preloads and holds of a re-solved equilibrium: kept
        self._ctrl: dict[int, float] = {}
        self.excitation: str | None = None
        self.select_excitation(excitation)

    @classmethod
    def from_spec(cls, spec: mujoco.MjSpec, path, *, eval_path: str = "fast", excitation: str | None = None) -> "Scene":
        """A scene from an edited spec (``path`` names it in messages and results)."""
        return cls(path, eval_path=eval_path, excitation=excitation, spec=spec)

    def _check_stored(self, first) -> None:
        stored = E.stored_equilibrium(first)
        eq = self.equilibrium
        if stored is None or (not stored[1].any() and np.array_equal(stored[0], first.qpos0)):
            log.info(f"{self.path}: no static equilibrium stored in the file (hdm-mj equilibrium {self.path} --write "
                     f"stores it, so that MuJoCo's own tools start the scene at rest)")
            return
        scale = np.maximum(np.abs(eq.act), 1e-12)
        dq = np.abs(stored[0] - eq.qpos).max(initial=0.0)
        da = np.abs((stored[1] - eq.act) / scale).max(initial=0.0)
        if dq > STALE_TOL or da > STALE_TOL:
            log.warning(f"{self.path}: the static equilibrium stored in the file is out of date (the scene changed "
                        f"since it was written): hdm-mj equilibrium {self.path} --write")

    # -- what the scene holds ------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self.path.stem

    @property
    def mounts(self) -> list[MountBinding]:
        return self.bindings.mounts

    @property
    def rubber_mounts(self) -> dict[str, RubberBinding]:
        return self.bindings.rubber

    @property
    def drives(self) -> dict[str, DriveBinding]:
        return self.bindings.drives

    @property
    def forces(self) -> dict[str, ForceBinding]:
        return self.bindings.forces

    @property
    def equilibrium_qpos(self) -> np.ndarray:
        return self.equilibrium.qpos

    @equilibrium_qpos.setter
    def equilibrium_qpos(self, qpos) -> None:
        self.equilibrium.qpos = np.array(qpos, float)
        self._store_keyframes()

    @property
    def equilibrium_act(self) -> np.ndarray:
        return self.equilibrium.act

    @equilibrium_act.setter
    def equilibrium_act(self, act) -> None:
        self.equilibrium.act = np.array(act, float)
        self._store_keyframes()

    def solve_equilibrium(self) -> tuple[np.ndarray, np.ndarray]:
        """Solve the static equilibrium again on the compiled model as it is now (after changing its
        gravity, say): every keyframe, and the HDM preloads and drive holds of this scene's data (as
        overrides), follow it. Returns (qpos, act)."""
        scratch = make_data(self.model)
        eq = E.solve_equilibrium(self.model, scratch, bind(self.model, scratch), str(self.path))
        self.equilibrium = eq
        self._solved = {**{b.name: {"preload": eq.preloads[b.name]} for b in self.mounts},
                        **{b.name: {"hold": eq.holds[b.name]} for b in self.drives.values()}}
        self._store_keyframes()
        return eq.qpos, eq.act

    def _store_keyframes(self) -> None:
        m = self.model
        m.key_qpos[:] = self.equilibrium.qpos
        m.key_qvel[:] = 0.0
        m.key_act[:] = self.equilibrium.act
        self.reset()

    @property
    def excitations(self) -> list[str]:
        """Names of the scene's load cases (its keyframes other than the equilibrium)."""
        return [n for n in self.keyframe_names() if n != EQUILIBRIUM_KEY]

    def excitation_frequencies(self, name: str) -> list[float]:
        """Frequencies (Hz, > 0) of the drives and forces that load case ``name`` switches on."""
        k = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_KEY, name)
        if k < 0:
            raise SceneError(f"{self.path}: no load case '{name}'")
        ctrl = self.model.key_ctrl[k]
        d = self.data_at_equilibrium()
        return [float(b.params(d)["frequency"]) for b in (*self.drives.values(), *self.forces.values())
                if ctrl[b.actuator_id] != 0 and b.params(d)["frequency"] > 0]

    def keyframe_names(self) -> list[str]:
        return [mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_KEY, k) or f"key{k}" for k in range(self.model.nkey)]

    def actuator_names(self) -> list[str]:
        return [self.actuator_name(i) for i in range(self.model.nu)]

    def actuator_name(self, i: int) -> str:
        return mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, int(i)) or f"actuator{int(i)}"

    def actuator_role(self, i: int) -> str:
        """hdm, rubber (an hdm_mj.rubber axis, or a native actuator between a site and a refsite),
        drive, force, or other (any other native MuJoCo actuator)."""
        roles = getattr(self, "_roles", None)
        if roles is None:
            roles = self._roles = {}
            for kind, bs in (("hdm", self.mounts), ("rubber", self.rubber_mounts.values()),
                             ("drive", self.drives.values()), ("force", self.forces.values())):
                for b in bs:
                    roles.update({a: kind for a in b.actuator_ids})
        m = self.model
        if int(i) not in roles and int(m.actuator_trntype[i]) == int(mujoco.mjtTrn.mjTRN_SITE) \
                and m.actuator_trnid[i, 1] >= 0:
            return "rubber"
        return roles.get(int(i), "other")

    def actuator_rotational(self, i: int) -> bool:
        """Whether actuator ``i`` acts on a hinge, or is a torque source (its length in rad, its force in N m)."""
        m = self.model
        for b in self.forces.values():
            if b.actuator_ids[0] == i:
                return b.rotational
        return int(m.actuator_trntype[i]) == int(mujoco.mjtTrn.mjTRN_JOINT) and \
            int(m.jnt_type[m.actuator_trnid[i, 0]]) == int(mujoco.mjtJoint.mjJNT_HINGE)

    def body_names(self) -> list[str]:
        return [mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, b) or "world" for b in range(self.model.nbody)]

    def driven_dofs(self) -> list[int]:
        return [b.dof for b in self.drives.values()]

    def free_dofs(self) -> list[int]:
        driven = set(self.driven_dofs())
        return [k for k in range(self.model.nv) if k not in driven]

    def mount_sites(self) -> list[MountSite]:
        return self._sites

    def geometry(self) -> list[dict]:
        return geometry(self.model)

    def binding(self, name: str) -> PluginBinding:
        """A mount, drive or force by its actuator's or instance's name."""
        for b in self.bindings.all():
            if name in (b.name, *b.actuator_names):
                return b
        raise SceneError(f"{self.path}: no mount, drive or force named '{name}'")

    # -- excitations and parameters ------------------------------------------------------------
    def select_excitation(self, name: str | None) -> None:
        """Start from keyframe ``name`` (None: the equilibrium, excitations off); clears overrides."""
        if name is not None and name not in self.excitations:
            raise SceneError(f"{self.path}: no excitation '{name}' (the scene's keyframes: "
                             f"{', '.join(self.excitations) or 'none besides the equilibrium'})")
        self.excitation = name
        self._overrides.clear()
        self._ctrl.clear()
        self.reset()

    def _set(self, b: PluginBinding, values: dict, *, switch_on: bool) -> None:
        p = b.params()
        unknown = set(values) - set(p.dtype.names) - {"scale"}
        if unknown:
            raise SceneError(f"{self.path}: {b.plugin} '{b.actuator}': unknown parameters {sorted(unknown)} "
                             f"(parameters: {', '.join(p.dtype.names)}, scale)")
        values = {k: self._checked_value(b, k, self._si(b, k, v)) for k, v in values.items()}
        if switch_on or "scale" in values:
            self._ctrl[b.actuator_id] = values.pop("scale", 1.0)
        self._overrides.setdefault(b.name, {}).update(values)
        self._apply_overrides(self.data)

    def _checked_value(self, b: PluginBinding, key: str, value) -> float:
        """``value`` as a finite float inside what the plugin's config accepts (the rules of
        :mod:`.instances`), or a SceneError naming the source, the parameter and the value."""
        where = f"{self.path}: {b.plugin} '{b.actuator}': {key} = {value!r}"
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)) \
                or not np.isfinite(value):
            raise SceneError(f"{where}: expected a finite number (SI)")
        v = float(value)
        rule = _OVERRIDE_RULES.get((b.plugin, key))
        if rule is not None and not rule[0](v):
            raise SceneError(f"{where}: expected {rule[1]}")
        if isinstance(b, MountBinding) and key == "preload":
            try:
                b.model.params.check_preload(v)
            except ParameterError as exc:
                raise SceneError(f"{where}: {exc}") from None
        return v

    def _si(self, b: PluginBinding, key: str, value):
        """A parameter value in SI: a pint Quantity is converted, a number is SI already. Lengths
        and forces of a source on a hinge are angles and torques."""
        if not hasattr(value, "magnitude"):
            return value
        rot = self.actuator_rotational(b.actuator_id)
        unit = {"frequency": "Hz", "servo": "Hz", "start": "s", "preload": "N", "sign": "1", "scale": "1",
                "amplitude": ("rad" if rot else "m") if b.plugin == DRIVE else ("N*m" if rot else "N"),
                "position": "rad" if rot else "m", "hold": "N*m" if rot else "N"}.get(key)
        if unit is None:
            raise SceneError(f"{self.path}: {b.plugin} '{b.actuator}': parameter '{key}' takes a plain number")
        return to_si(value, unit, where=f"{b.plugin} '{b.actuator}'", field=key, kind="parameter")

    def set_drive(self, name: str, **values) -> None:
        """Change drive ``name``'s parameters (amplitude m, frequency Hz, sign, servo Hz, position, hold)
        in the scene's data and switch it on (``scale``, its ctrl, default 1)."""
        b = self.binding(name)
        if b.plugin != DRIVE:
            raise SceneError(f"{self.path}: '{name}' is not a drive")
        self._set(b, values, switch_on=True)

    def set_force(self, name: str, **values) -> None:
        """Change force ``name``'s parameters (amplitude, frequency Hz, start s) and switch it on."""
        b = self.binding(name)
        if b.plugin != FORCE:
            raise SceneError(f"{self.path}: '{name}' is not a force")
        self._set(b, values, switch_on=True)

    def set_mount(self, name: str, *, preload: float) -> None:
        """The static load (N) an HDM's Table 2 column follows, in the scene's data."""
        b = self.binding(name)
        if b.plugin != HDM:
            raise SceneError(f"{self.path}: '{name}' is not an HDM")
        self._set(b, {"preload": preload}, switch_on=False)

    def _apply_overrides(self, data) -> None:
        for b in self.bindings.all():
            for k, v in {**self._solved.get(b.name, {}), **self._overrides.get(b.name, {})}.items():
                b.params(data)[k] = v
        for i, v in self._ctrl.items():
            data.ctrl[i] = v

    # -- state ---------------------------------------------------------------------------------
    def reset(self, *, qpos: np.ndarray | None = None) -> None:
        """Back to the selected keyframe at time 0 (with the overrides); with ``qpos``, at that
        position with every HDM's fluid at rest instead."""
        m, d = self.model, self.data
        key = self.excitation or EQUILIBRIUM_KEY
        mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, key))
        self._apply_overrides(d)
        if qpos is not None:
            qpos = np.asarray(qpos, dtype=float)
            if qpos.shape != (m.nq,) or not np.all(np.isfinite(qpos)):
                raise SceneError(f"{self.path}: reset(qpos=...): expected {m.nq} finite positions (the scene's nq), "
                                 f"got shape {qpos.shape}" + ("" if np.all(np.isfinite(qpos)) else " with NaN or inf"))
            d.qpos[:] = qpos
            E.set_rest_act(m, d, self.mounts)
        mujoco.mj_forward(m, d)

    def data_at_equilibrium(self) -> mujoco.MjData:
        """A new MjData at the static equilibrium, at rest, excitations off, with the overrides."""
        d = make_data(self.model)
        mujoco.mj_resetDataKeyframe(self.model, d, mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_KEY, EQUILIBRIUM_KEY))
        self._apply_overrides(d)
        d.ctrl[:] = 0.0
        mujoco.mj_forward(self.model, d)
        return d

    # -- runs ------------------------------------------------------------------------------------
    @accepts_quantities(duration="s")
    def run(self, duration: float, *, record_every: int = 1, pose_every: int | None = None,
            chunk_records: int = S.DEFAULT_CHUNK_RECORDS, progress=None) -> Iterator[S.SimulationResult]:
        """Step for ``duration`` s from the current state; yield the records chunk by chunk."""
        _check_duration(self, duration, record_every)
        for chunk in S.run(self, duration, record_every=record_every, pose_every=pose_every,
                           chunk_records=chunk_records, progress=progress):
            yield S.result_of(self, chunk)

    @accepts_quantities(duration="s")
    def simulate(self, duration: float, *, record_every: int = 1, pose_every: int | None = None,
                 progress=None) -> S.SimulationResult:
        """:meth:`run` kept in memory as one result (refused beyond :data:`MAX_RESULT_BYTES`)."""
        _check_duration(self, duration, record_every)
        n = int(round(duration / self.model.opt.timestep)) // record_every + 1
        need = n * S.record_bytes(self.model, len(self._sites)) * 2
        if need > MAX_RESULT_BYTES:
            raise SceneError(f"{self.path}: {duration:g} s at {n} records would hold about {need / 2**30:.1f} GiB in "
                             f"memory (limit {MAX_RESULT_BYTES / 2**30:.0f} GiB): stream it with Scene.run (as "
                             f"hdm-mj simulate does) or record every few steps")
        chunks = S.run(self, duration, record_every=record_every, pose_every=pose_every, progress=progress)
        res = S.collect(self, chunks)
        res.flags.update(self.table_flags(res))
        return res

    def table_flags(self, res: S.SimulationResult) -> dict[str, str]:
        """HDMs whose deflection left their identified tables during ``res`` (name -> what happened)."""
        out = {}
        for b in self.mounts:
            x = res.mounts[b.actuator]["deflection"]
            flag = b.table_flag(float(x.min()), float(x.max())) if x.size else None
            if flag:
                out[b.actuator] = flag
        return out


def _check_duration(scene: Scene, duration: float, record_every: int) -> None:
    if not (isinstance(duration, (int, float)) and np.isfinite(duration) and duration >= 0):
        raise SceneError(f"{scene.path}: duration {duration!r}: expected a finite number of seconds >= 0")
    if not (isinstance(record_every, (int, np.integer)) and record_every >= 1):
        raise SceneError(f"{scene.path}: record_every {record_every!r}: expected an integer >= 1")


#: the MJCF custom numeric that holds a scene's crank axis: ``<custom><numeric name="hdm_mj.crank_axis"
#: data="1 0 0"/></custom>``, the direction of the engine torque in the mounted body's frame
CRANK_AXIS_NUMERIC = "hdm_mj.crank_axis"


def scene_crank_axis(model, path) -> np.ndarray:
    """The crank axis a compiled scene declares (unit vector, mounted body's frame), x where none."""
    k = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, CRANK_AXIS_NUMERIC)
    if k < 0:
        return np.array([1.0, 0.0, 0.0])
    adr, size = int(model.numeric_adr[k]), int(model.numeric_size[k])
    v = np.array(model.numeric_data[adr:adr + size], float)
    if size != 3 or not np.all(np.isfinite(v)) or np.linalg.norm(v) == 0:
        raise SceneError(f"{path}: <numeric name=\"{CRANK_AXIS_NUMERIC}\" data=\"{' '.join(f'{c:g}' for c in v)}\">: "
                         f"expected three numbers, not all zero (the crank axis in the mounted body's frame, e.g. \"1 0 0\")")
    return v / np.linalg.norm(v)


def load_scene(path, *, eval_path: str = "fast", excitation: str | None = None) -> Scene:
    """Load an MJCF scene with hdm-mj mounts (see the module text)."""
    return Scene(path, eval_path=eval_path, excitation=excitation)
