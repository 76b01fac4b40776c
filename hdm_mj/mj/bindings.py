"""A compiled scene's plugin instances as Python objects: which actuators, which model, which parameters.

:func:`bind` reads every hdm-mj plugin instance of a compiled model (its config from
``mjModel.plugin_attr``, checked by the same :func:`~hdm_mj.mj.instances.prepare` as the plugin's
``init``) and returns one binding per instance. A binding's live parameters are those of the
instance's block in a given ``MjData`` (:meth:`PluginBinding.params`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from . import plugin as P
from .instances import ATTRIBUTES, DRIVE, FORCE, HDM, PLUGIN_NAMES, RUBBER, ModelView, prepare

__all__ = ["PluginBinding", "MountBinding", "RubberBinding", "DriveBinding", "ForceBinding", "Bindings", "bind", "mount_actuators",
           "instance_config"]


@dataclass
class PluginBinding:
    """One plugin instance of a scene."""

    name: str  # the instance's name
    plugin: str  # hdm_mj.hydromount, hdm_mj.rubber, hdm_mj.drive or hdm_mj.force
    instance: int
    actuator_ids: list[int]
    actuator_names: list[str]
    config: dict[str, str]
    data: mujoco.MjData | None = field(default=None, repr=False)  # whose block params() reads by default

    @property
    def actuator(self) -> str:
        return self.actuator_names[0]

    @property
    def actuator_id(self) -> int:
        return self.actuator_ids[0]

    def params(self, data: mujoco.MjData | None = None) -> np.ndarray:
        """The live parameter record of this instance in ``data`` (default: the scene's), in place."""
        blk = P.instance_block(data if data is not None else self.data, self.instance, self.plugin)
        if blk is None:
            raise RuntimeError(f"{self.plugin} instance '{self.name}' has no block in this MjData")
        return blk.params

    def block(self, data: mujoco.MjData | None = None):
        return P.instance_block(data if data is not None else self.data, self.instance, self.plugin)


@dataclass
class MountBinding(PluginBinding):
    """An HDM: one actuator whose act states are the mount model's."""

    model: object = None  # hdm_mj.mount.MountModel
    act_adr: int = 0
    n_states: int = 0

    @property
    def spec(self) -> str:
        return self.config.get("mount", "")

    @property
    def preload(self) -> float:
        """The static load (N) selecting the Table 2 column, in the scene's data."""
        return float(self.params()["preload"])

    @preload.setter
    def preload(self, value: float) -> None:
        self.params()["preload"] = value

    def table_range(self) -> tuple[float, float] | None:
        """Deflections (m) inside the identified tables, or None for a lumped mount (no tables)."""
        p = self.model.params
        curves = [c for c in (getattr(p, "static_curve", None), getattr(p, "piston_curve", None)) if c is not None]
        if not curves:
            return None
        return max(float(c.x[0]) for c in curves), min(float(c.x[-1]) for c in curves)

    def table_flag(self, lo: float, hi: float) -> str | None:
        """What to report when the deflection ran from ``lo`` to ``hi`` (m), or None inside the tables."""
        from ..units import in_unit

        rng = self.table_range()
        if rng is None or (lo >= rng[0] - 1e-12 and hi <= rng[1] + 1e-12):
            return None
        return (f"deflection {in_unit(lo, 'mm'):.2f} to {in_unit(hi, 'mm'):.2f} mm leaves the tables of "
                f"'{self.model.name}' ({in_unit(rng[0], 'mm'):g} to {in_unit(rng[1], 'mm'):g} mm): its force there "
                f"is extrapolated")


@dataclass
class RubberBinding(PluginBinding):
    axes: list[str] = field(default_factory=list)
    rubber: object = None  # hdm_mj.mount.params.RubberMount

    @property
    def source(self) -> str:
        """The parameter file the rates come from."""
        return self.config.get("mount", "")


@dataclass
class DriveBinding(PluginBinding):
    joint: int = -1
    dof: int = -1
    qpos_adr: int = -1


@dataclass
class ForceBinding(PluginBinding):
    joint: int = -1  # -1 where it acts through a site
    rotational: bool = False


@dataclass
class Bindings:
    mounts: list[MountBinding] = field(default_factory=list)
    rubber: dict[str, RubberBinding] = field(default_factory=dict)
    drives: dict[str, DriveBinding] = field(default_factory=dict)
    forces: dict[str, ForceBinding] = field(default_factory=dict)

    def all(self) -> list[PluginBinding]:
        return [*self.mounts, *self.rubber.values(), *self.drives.values(), *self.forces.values()]

    def use_data(self, data: mujoco.MjData) -> None:
        for b in self.all():
            b.data = data


def instance_config(model: mujoco.MjModel, instance: int, plugin: str) -> dict[str, str]:
    """An instance's config strings, in the plugin's attribute order (from ``mjModel.plugin_attr``)."""
    start = int(model.plugin_attradr[instance])
    end = int(model.plugin_attradr[instance + 1]) if instance + 1 < model.nplugin else len(model.plugin_attr)
    values = bytes(model.plugin_attr[start:end]).split(b"\0")
    return {a: values[k].decode() for k, a in enumerate(ATTRIBUTES[plugin])}


def _plugin_of_slot(slot: int) -> str | None:
    for name, s in (P.registration().slots or {}).items():
        if s == slot:
            return name[:-len(P.REFERENCE_SUFFIX)] if name.endswith(P.REFERENCE_SUFFIX) else name
    return None


def mount_actuators(bindings: Bindings) -> dict[str, list[int]]:
    """Each mount instance (HDM and rubber) by name, with its actuators."""
    return {b.name: list(b.actuator_ids) for b in (*bindings.mounts, *bindings.rubber.values())}


def bind(model: mujoco.MjModel, data: mujoco.MjData) -> Bindings:
    """Every hdm-mj plugin instance of ``model``; parameters are read from ``data`` by default."""
    out = Bindings()
    view = ModelView(model)
    reference = {s for n, s in (P.registration().slots or {}).items() if n.endswith(P.REFERENCE_SUFFIX)}
    for i in range(model.nplugin):
        plugin = _plugin_of_slot(int(model.plugin[i]))
        if plugin not in PLUGIN_NAMES:
            continue
        cfg = instance_config(model, i, plugin)
        setup = prepare(plugin, view, i, cfg, reference=int(model.plugin[i]) in reference)
        ids = setup.actuators
        names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or f"actuator{a}" for a in ids]
        common = dict(name=mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_PLUGIN, i) or f"plugin{i}", plugin=plugin,
                      instance=i, actuator_ids=ids, actuator_names=names, config=cfg, data=data)
        if plugin == HDM:
            out.mounts.append(MountBinding(**common, model=setup.kind.model, act_adr=setup.act_adr,
                                           n_states=setup.n_states))
        elif plugin == RUBBER:
            out.rubber[common["name"]] = RubberBinding(**common, axes=setup.notes["axes"], rubber=setup.notes["rubber"])
        elif plugin == DRIVE:
            j = setup.joint
            out.drives[names[0]] = DriveBinding(**common, joint=j, dof=int(model.jnt_dofadr[j]),
                                                qpos_adr=int(model.jnt_qposadr[j]))
        elif plugin == FORCE:
            out.forces[names[0]] = ForceBinding(**common, joint=setup.joint, rotational=setup.notes["unit"] == "N*m")
    return out
