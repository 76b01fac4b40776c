"""The one place a study reads and edits MuJoCo scenes (thin on purpose: the scene format is changing).

What it relies on in a scene (the plugin scenes of ``hdm_mj.mj``): a mount is a site on the
powertrain body with a refsite on its base; the refsite's orientation gives the mount's local
axes; each rate is an actuator of that site pair whose gear is a local axis; a rubber axis is an
``hdm_mj.rubber`` plugin actuator (rates from its file) or a native affine actuator
(``biasprm = 0 -k -c``); an HDM axis is an ``hdm_mj.hydromount`` actuator. The mount is named
after its rubber instance, else after its site. An edited scene carries its new rubber rates as
native affine actuators (or, written as files, in new rubber files).

Positions are taken relative to the body's centre of gravity and orientations in the world frame,
both at the scene's design pose (``qpos0``): the reference frame of :mod:`hdm_mj.study.rigid`.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import escape as xml_escape

import mujoco
import numpy as np

from ..errors import ParameterError
from .rigid import RigidBody, RigidLayout, RigidMount

__all__ = ["SceneMount", "read_layout", "edit_spec", "scene_files", "hdm_rate"]


@dataclass(frozen=True)
class SceneMount:
    """Where a rigid mount lives in the scene."""

    name: str
    site: str
    refsite: str
    axes: dict = field(default_factory=dict)  # local axis -> rubber actuator
    hdm_axes: dict = field(default_factory=dict)  # local axis -> HDM actuator
    loss: dict = field(default_factory=dict)  # local axis -> rubber damping per unit rate (s)


def hdm_rate(binding, rate_at: tuple[float, float] | None) -> float:
    """The rate an HDM contributes to a rigid model: its static rate (linearised at 0.01 Hz at its
    static load: rubber plus the fluid path, the rate of ``hdm_mj.pms.rubber_equivalent``), or
    |K*| at ``rate_at = (frequency Hz, amplitude m)`` from the virtual rig."""
    if rate_at is None:
        return float(binding.model.linear_complex_stiffness([0.01], binding.preload)[0].real)
    from ..rig import sweep

    return float(abs(sweep(binding.model, [rate_at[0]], [rate_at[1]], [binding.preload]).K[0]))


def _mat(m, quat_or_xmat) -> np.ndarray:
    return np.asarray(quat_or_xmat, float).reshape(3, 3)


def read_layout(scene, *, body: str = "powertrain", crank_axis=None,
                rate_at: tuple[float, float] | None = None,
                names: dict[str, str] | None = None) -> tuple[RigidLayout, dict[str, SceneMount]]:
    """The rigid layout of a loaded :class:`hdm_mj.mj.Scene` and where each of its mounts lives;
    ``names`` (site -> mount name) keeps the names of a scene whose declarations an edit removed."""
    m = scene.model
    where = f"{scene.path}"
    bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body)
    if bid < 0:
        raise ParameterError(f"{where}: no body '{body}' (the study's 'body', the powertrain)")
    d = mujoco.MjData(m)
    d.qpos[:] = m.qpos0
    mujoco.mj_kinematics(m, d)
    cg = d.xipos[bid].copy()
    Rb = _mat(m, d.ximat[bid])
    inertia = Rb @ np.diag(m.body_inertia[bid]) @ Rb.T
    hdm = {b.actuator_id: b for b in scene.mounts}
    rubber_of_site, plugin_rates = {}, {}
    for name, rb in scene.rubber_mounts.items():
        p = rb.params()
        for k, i in enumerate(rb.actuator_ids):
            rubber_of_site[int(m.actuator_trnid[i, 0])] = name
            plugin_rates[i] = (float(p["stiffness"][k]), float(p["damping"][k]))
    groups: dict[int, list[int]] = {}
    for i in range(m.nu):
        if int(m.actuator_trntype[i]) != int(mujoco.mjtTrn.mjTRN_SITE) or m.actuator_trnid[i, 1] < 0:
            continue
        if scene.actuator_role(i) in ("hdm", "rubber"):
            groups.setdefault(int(m.actuator_trnid[i, 0]), []).append(i)
    mounts, places = [], {}
    for site, acts in groups.items():
        sname = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_SITE, site)
        name = (names or {}).get(sname) or rubber_of_site.get(site, sname)
        if int(m.site_bodyid[site]) != bid:
            raise ParameterError(f"{where}: mount site '{sname}' is not on body '{body}'")
        refs = {int(m.actuator_trnid[i, 1]) for i in acts}
        if len(refs) != 1:
            raise ParameterError(f"{where}: the actuators of mount site '{sname}' use different refsites")
        ref = refs.pop()
        R = _mat(m, d.site_xmat[ref])
        rates, axes, hdm_axes, loss = np.zeros(3), {}, {}, {}
        for i in acts:
            g = np.asarray(m.actuator_gear[i, :3], float)
            aname = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i)
            k = np.flatnonzero(np.abs(g) > 1e-12)
            if len(k) != 1 or abs(abs(g[k[0]]) - 1.0) > 1e-9 or np.any(m.actuator_gear[i, 3:] != 0):
                raise ParameterError(f"{where}: actuator '{aname}': gear {m.actuator_gear[i].tolist()} is not one "
                                     f"local axis (x, y or z of its refsite); a study needs the mount's rates along "
                                     f"its local axes")
            ax = "xyz"[k[0]]
            if ax in axes or ax in hdm_axes:
                raise ParameterError(f"{where}: mount '{name}' has two actuators along its local {ax} axis")
            if i in hdm:
                hdm_axes[ax] = aname
                rates[k[0]] = hdm_rate(hdm[i], rate_at)
            else:
                axes[ax] = aname
                kc = plugin_rates.get(i, (-float(m.actuator_biasprm[i, 1]), -float(m.actuator_biasprm[i, 2])))
                rates[k[0]] = kc[0]
                loss[ax] = kc[1] / kc[0] if kc[0] > 0 else 0.0
        mounts.append(RigidMount(name, d.site_xpos[site] - cg, rates, R))
        places[name] = SceneMount(name, sname, mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_SITE, ref), axes, hdm_axes, loss)
    if not mounts:
        raise ParameterError(f"{where}: no mounts found (site + refsite actuators on body '{body}')")
    if crank_axis is None:  # the scene's, in the body's frame: the layout's is in the reference frame
        crank_axis = _mat(m, d.xmat[bid]) @ np.asarray(scene.crank_axis, float)
    layout = RigidLayout(RigidBody(float(m.body_mass[bid]), inertia), tuple(mounts), np.asarray(crank_axis, float))
    return layout, places


def _world_to_parent(spec_body_pose, world_pos, world_R):
    p, R = spec_body_pose
    return R.T @ (world_pos - p), R.T @ world_R


def _quat(R) -> np.ndarray:
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.asarray(R, float).ravel())
    return q


def _native_axis(spec, name: str, k: float, c: float) -> None:
    """Actuator ``name`` (a rubber plugin axis) as a native affine spring-damper of rate k, damping c."""
    a = spec.actuator(name)
    trn, target, refsite, gear = a.trntype, a.target, a.refsite, np.array(a.gear)
    spec.delete(a)
    bias = np.zeros(10)
    bias[1], bias[2] = -k, -c
    spec.add_actuator(name=name, trntype=trn, target=target, refsite=refsite, gear=gear,
                      gaintype=mujoco.mjtGain.mjGAIN_FIXED, gainprm=np.zeros(10), biastype=mujoco.mjtBias.mjBIAS_AFFINE,
                      biasprm=bias)


def edit_spec(scene, layout: RigidLayout, places: dict[str, SceneMount], *, body: str = "powertrain",
              keep_rubber_texts: bool = False, hdm_sets: dict | None = None):
    """An MjSpec of ``scene`` with the mounts of ``layout``: site and refsite positions, refsite
    orientations, rubber rates (and their damping, same loss per unit rate); ``hdm_sets`` maps an HDM
    actuator to another parameter set (a bundled name or an absolute path).

    The rubber plugin axes become native affine actuators with the new rates (their files would
    reset them) unless ``keep_rubber_texts`` (the caller then writes new rubber files). The stored
    equilibrium is dropped: the loader solves the edited scene's own.
    """
    from ..mj import scene_spec

    m = scene.model
    spec = scene_spec(scene.path, eval_path=scene.eval_path)
    d = mujoco.MjData(m)
    d.qpos[:] = m.qpos0
    mujoco.mj_kinematics(m, d)
    bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body)
    cg = d.xipos[bid]

    def pose_of_site_parent(site_name):
        s = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, site_name)
        b = int(m.site_bodyid[s])
        return d.xpos[b].copy(), _mat(m, d.xmat[b])

    plugin_axes = {n for rb in scene.rubber_mounts.values() for n in rb.actuator_names}
    for mt in layout.mounts:
        pl = places[mt.name]
        world = cg + mt.position
        pos, _ = _world_to_parent(pose_of_site_parent(pl.site), world, np.eye(3))
        spec.site(pl.site).pos = pos
        rpos, rR = _world_to_parent(pose_of_site_parent(pl.refsite), world, mt.rotation)
        ref = spec.site(pl.refsite)
        ref.pos = rpos
        ref.quat = _quat(rR)
        for ax, act in pl.axes.items():
            k = float(mt.rates["xyz".index(ax)])
            if act in plugin_axes:
                if not keep_rubber_texts:
                    _native_axis(spec, act, k, k * pl.loss.get(ax, 0.0))
                continue
            a = spec.actuator(act)
            bp = np.array(a.biasprm, float)
            bp[1], bp[2] = -k, -k * pl.loss.get(ax, 0.0)
            a.biasprm = bp
    if not keep_rubber_texts:
        for inst in [p for p in spec.plugins if p.name in scene.rubber_mounts]:
            spec.delete(inst)
    for b in scene.mounts:
        if b.actuator in (hdm_sets or {}):
            from ..mount import load_model

            inst = next(p for p in spec.plugins if p.name == b.name)
            inst.config = {**inst.config, "mount": hdm_sets[b.actuator], "preload": "0 N"}
            spec.actuator(b.actuator).actdim = load_model(hdm_sets[b.actuator]).compiled.n_states  # the set's own states
    for key in spec.keys:
        key.qpos, key.act = [], []
    return spec


def scene_files(scene, layout: RigidLayout, places: dict[str, SceneMount], *, name: str, folder: Path,
                write, body: str = "powertrain", hdm_sets: dict | None = None) -> dict[str, Path]:
    """Write a scene file (``name``) with the mounts of ``layout``, and the rubber-mount files it
    declares, into ``folder``: the scene ``simulate`` and ``modes`` accept, from any working folder.

    Rubber rates go into new ``kind = "rubber"`` files (``NAME_mounts/MOUNT.toml``) beside the
    scene; an HDM parameter file is referred to by its path relative to ``folder`` (the loader
    resolves a relative path against the scene file's folder). ``write(name, text)`` writes one
    file (``name`` relative to ``folder``) and returns its path; the returned dict maps the names
    to those paths.

    The rubber files are written first: MuJoCo compiles the scene to write its XML, and the
    plugins then read their files, by absolute path (the working folder may be any).
    """
    from ..units import in_unit

    folder = Path(folder).resolve()
    spec = edit_spec(scene, layout, places, body=body, keep_rubber_texts=True, hdm_sets=hdm_sets)
    written: dict[str, Path] = {}
    relative: dict[str, str] = {}  # absolute path given to the compiler -> what the file says
    sub = f"{Path(name).stem}_mounts"
    for inst in spec.plugins:
        mname = inst.name
        if mname in scene.rubber_mounts:
            p = scene.rubber_mounts[mname].rubber
            mt = layout.mount(mname)
            lines = [f"# {mname}: rates from the study of {scene.path.name} (written by hdm-mj study)",
                     'kind = "rubber"', f'name = "{mname}"', f'description = "{p.description or mname} (study result)"',
                     "", "[rates]"]
            for ax in sorted(places[mname].axes):
                lines.append(f'{ax} = "{in_unit(float(mt.rates["xyz".index(ax)]), "N/mm"):.6g} N/mm"')
            lines += ["", "[damping]", f'loss_angle = "{p.loss_angle_deg:g} deg"', f'frequency = "{p.reference_hz:g} Hz"', ""]
            rel = f"{sub}/{mname}.toml"
            written[rel] = write(rel, "\n".join(lines))
            absolute = str(folder / rel)
        elif inst.name in {b.name for b in scene.mounts} and inst.config.get("mount", "").endswith(".toml"):
            absolute = str(Path(inst.config["mount"]).resolve())
            rel = Path(os.path.relpath(absolute, folder)).as_posix()
        else:
            continue
        inst.config = {**inst.config, "mount": absolute}
        relative[absolute] = rel
    text = spec.to_xml()
    for absolute, rel in relative.items():
        text = text.replace(f'value="{xml_escape(absolute, {chr(34): "&quot;"})}"',
                            f'value="{xml_escape(rel, {chr(34): "&quot;"})}"')
    # MJCF cannot say refsite on a plugin actuator (the instances' refsite config gives it)
    written[name] = write(name, re.sub(r'(<plugin\b[^>]*?)\s+refsite="[^"]*"', r"\1", text))
    return written
