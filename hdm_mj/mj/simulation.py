"""Running a scene: plain ``mj_step``, records taken chunk by chunk, results in SI.

Each recorded step is followed by ``mj_forward`` on the new state, so that every derived quantity
of a record (transmission lengths, actuator forces, site frames) belongs to the recorded state
(after an RK4 ``mj_step`` they are those of its last stage); the trajectory is unchanged by it.
The run is cut into chunks of at most ``chunk_records`` records: each is checked for divergence
and handed to the sinks (a CSV writer, a recording) before the next, so memory stays flat in the
duration; :func:`collect` joins them when the caller wants one result in memory.

Sign convention, once for every mount direction: ``deflection`` is the actuator's length (for an
HDM, compression), ``force`` is the mount's force resisting it (positive when it pushes back
against positive deflection), i.e. minus MuJoCo's ``actuator_force``. Force sources record the
force or torque they apply; drives record their position.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import mujoco
import numpy as np

from ..frames import Table
from ..rig.results import CAVITATION_OUTPUTS
from ..units import column_name, in_unit
from .divergence import DivergenceWatch, SimulationDiverged
from .geometry import site_forces

__all__ = ["SimulationResult", "Chunk", "run", "collect", "DEFAULT_CHUNK_RECORDS", "record_bytes", "HDM_COLUMNS",
           "mounts_columns"]

#: HDM quantities of a run's table (mounts.csv): (result key, column quantity, unit); those a mount
#: lacks are left out (the cavitation outputs of a mount without the cavitation model)
HDM_COLUMNS = (("deflection", "deflection", "mm"), ("velocity", "velocity", "mm/s"), ("force", "force", "N"),
               ("p_upper", "p_upper", "kPa"), ("p_lower", "p_lower", "kPa"), ("track_flow", "track_flow", "cm^3/s"),
               ("v_upper", "v_upper", "cm^3"), ("v_lower", "v_lower", "cm^3")) + tuple(
    (key, key, unit) for key, unit in CAVITATION_OUTPUTS)


def mounts_columns(result) -> list[tuple[str, str, str, str]]:
    """The columns of a run like ``result`` (mounts.csv): (column name, group, result key, unit).

    Every mount direction (HDM, rubber axis) gives its deflection and the force resisting it (one
    sign convention: positive when the mount pushes back against positive deflection, an HDM's
    compression); an HDM also its chamber pressures, track flow, volumes, cavitation outputs where
    its model has them, and ``in_table`` (1 while its deflection is inside its identified tables). A
    force source gives the force or torque it applies; a drive the position it holds (its force
    carries the table's weight and says nothing about the mounts, so it is left out). Hinge
    quantities are in rad and N m.
    """
    cols = [("t", "", "time", "s")]
    for name, r in result.mounts.items():
        cols += [(f"{name}_{q}", name, key, unit) for key, q, unit in HDM_COLUMNS if key in r]
        if "in_table" in r:
            cols.append((f"{name}_in_table", name, "in_table", "1"))
    for name, r in result.actuators.items():
        role, rot = result.roles.get(name, "other"), result.rotational.get(name, False)
        length, force = ("rad", "N m") if rot else ("mm", "N")
        force_q = f"{name}_{'torque' if rot else 'force'}"
        if role == "drive":
            cols.append((f"{name}_{'angle' if rot else 'position'}", name, "length", length))
        elif role == "force":
            cols.append((force_q, name, "force", force))
        else:
            cols += [(f"{name}_{'rotation' if rot else 'deflection'}", name, "length", length),
                     (force_q, name, "force", force)]
    return [(column_name(q, unit), group, key, unit) for q, group, key, unit in cols]

DEFAULT_CHUNK_RECORDS = 4096


@dataclass
class Chunk:
    """Raw records of consecutive recorded steps (arrays in SI, one row per record)."""

    steps: np.ndarray
    arrays: dict[str, np.ndarray]  # time, qpos, act, length, velocity, actuator_force, site_force
    poses: dict | None = None  # step, time, xpos, xquat, site_pos, site_force (every pose_every steps)


@dataclass
class SimulationResult:
    """Time histories of a run (SI). ``mounts``: per HDM; ``actuators``: per other actuator."""

    scene: str
    time: np.ndarray
    mounts: dict[str, dict[str, np.ndarray]]
    actuators: dict[str, dict[str, np.ndarray]]
    qpos: np.ndarray
    excitation: str | None = None
    steps: np.ndarray | None = None
    poses: dict | None = None
    roles: dict[str, str] = field(default_factory=dict)  # actuator -> hdm, rubber, drive, force, other
    rotational: dict[str, bool] = field(default_factory=dict)  # actuator -> acts on a hinge (rad, N m)
    site_forces: dict[str, np.ndarray] = field(default_factory=dict)  # mount site -> (N, 3) force on the base
    flags: dict[str, str] = field(default_factory=dict)  # actuator -> what is wrong (e.g. outside its tables)

    def table(self) -> Table:
        """The run in engineering units, the columns of ``mounts.csv`` (see :func:`mounts_columns`)."""
        cols = mounts_columns(self)
        values = {name: in_unit(np.asarray(self.time if key == "time" else (self.mounts.get(group) or self.actuators[group])[key],
                                           float), unit) for name, group, key, unit in cols}
        return Table(values, {name: unit for name, _, _, unit in cols}, attrs={"scene": self.scene, "excitation": self.excitation or "none",
                                          "flags": "; ".join(f"{k}: {v}" for k, v in self.flags.items())})

    def to_dataframe(self):
        """The run as a ``pandas.DataFrame``, one row per record (the columns of mounts.csv)."""
        return self.table().to_dataframe()

    def plot(self, **kwargs):
        """Every HDM's deflection, force, pressures and flow (:func:`hdm_mj.record.figures.scene_mounts_figure`)."""
        from ..record.figures import scene_mounts_figure

        return scene_mounts_figure(self, **kwargs)


def _empty(m, n: int, n_sites: int) -> dict[str, np.ndarray]:
    return {"time": np.empty(n), "qpos": np.empty((n, m.nq)), "act": np.empty((n, m.na)),
            "length": np.empty((n, m.nu)), "velocity": np.empty((n, m.nu)), "actuator_force": np.empty((n, m.nu)),
            "site_force": np.empty((n, n_sites, 3))}


def record_bytes(model, n_sites: int) -> int:
    """Bytes one record holds in memory (for refusing runs that would not fit)."""
    return 8 * (1 + model.nq + model.na + 3 * model.nu + 3 * n_sites)


def run(scene, duration: float, *, record_every: int = 1, pose_every: int | None = None,
        chunk_records: int = DEFAULT_CHUNK_RECORDS, progress: Callable[[float], None] | None = None) -> Iterator[Chunk]:
    """Step ``scene.data`` for ``duration`` s from its current state; yield chunks of records.

    Records the state every ``record_every`` steps, the first at the start; with ``pose_every``,
    the body poses and mount forces of the first record in every ``pose_every`` steps too.
    """
    m, d = scene.model, scene.data
    n = int(round(duration / m.opt.timestep))
    watch = DivergenceWatch(scene)
    watch.check_inputs()
    sites = scene.mount_sites()
    mujoco.mj_forward(m, d)
    step, n_records, done = 0, n // record_every + 1, 0
    while done < n_records:
        count = min(chunk_records, n_records - done)
        buf, steps = _empty(m, count, len(sites)), np.empty(count, np.int64)
        poses = {"step": [], "time": [], "xpos": [], "xquat": [], "site_pos": [], "site_force": []} if pose_every else None
        for r in range(count):
            _record(buf, r, m, d, sites)
            steps[r] = step
            if poses is not None and step % pose_every < record_every:
                _pose(poses, step, d, sites, buf["site_force"][r])
            if done + r < n_records - 1:
                step = _advance(m, d, watch, step, record_every)
                mujoco.mj_forward(m, d)
        done += count
        chunk = Chunk(steps, buf, _pose_arrays(poses, len(sites)) if poses is not None else None)
        watch.check_records(int(steps[-1]), chunk)
        if progress is not None:
            progress(min(1.0, int(steps[-1]) / max(n, 1)))
        yield chunk
    if step < n:  # the steps after the last record (duration not a multiple of record_every)
        _advance(m, d, watch, step, n - step)
        mujoco.mj_forward(m, d)


def _advance(m, d, watch, step: int, count: int) -> int:
    for _ in range(count):
        t = d.time
        mujoco.mj_step(m, d)
        watch.check_time(step, t, d.time)
        step += 1
    return step


def _record(buf, r, m, d, sites) -> None:
    buf["time"][r], buf["qpos"][r], buf["act"][r] = d.time, d.qpos, d.act
    buf["length"][r], buf["velocity"][r], buf["actuator_force"][r] = d.actuator_length, d.actuator_velocity, \
        d.actuator_force
    site_forces(m, d, sites, buf["site_force"][r])


def _pose(poses, step, d, sites, F) -> None:
    poses["step"].append(step)
    poses["time"].append(d.time)
    poses["xpos"].append(d.xpos.copy())
    poses["xquat"].append(d.xquat.copy())
    poses["site_pos"].append(np.array([d.site_xpos[s.site] for s in sites]).reshape(len(sites), 3))
    poses["site_force"].append(np.array(F, copy=True).reshape(len(sites), 3))


def _pose_arrays(poses, n_sites) -> dict:
    k = len(poses["step"])
    return {"step": np.array(poses["step"], np.int64), "time": np.array(poses["time"]),
            "xpos": np.array(poses["xpos"]), "xquat": np.array(poses["xquat"]),
            "site_pos": np.array(poses["site_pos"]).reshape(k, n_sites, 3),
            "site_force": np.array(poses["site_force"]).reshape(k, n_sites, 3)}


def result_of(scene, chunk: Chunk) -> SimulationResult:
    """A chunk as a :class:`SimulationResult` (mount outputs evaluated, the sign convention applied)."""
    a = chunk.arrays
    T, L, V, F = a["time"], a["length"], a["velocity"], a["actuator_force"]
    mounts = {}
    for b in scene.mounts:
        i, adr = b.actuator_id, b.act_adr
        u = b.model.inputs(v=V[:, i], x=L[:, i], preload=b.preload)
        _, y = b.model.compiled.evaluate_many(T, a["act"][:, adr:adr + b.n_states], u)
        _check_outputs(scene, b, T, y)
        rec = {name: y[:, j] for j, name in enumerate(b.model.output_names)}
        rec.update(deflection=L[:, i].copy(), velocity=V[:, i].copy(), force_mujoco=-F[:, i])
        rng = b.table_range()
        if rng is not None:
            rec["in_table"] = ((L[:, i] >= rng[0] - 1e-12) & (L[:, i] <= rng[1] + 1e-12)).astype(float)
        mounts[b.actuator] = rec
    others, roles, rotational = {}, {}, {}
    names = scene.actuator_names()
    for i, name in enumerate(names):
        role = scene.actuator_role(i)
        roles[name] = role
        rotational[name] = scene.actuator_rotational(i)
        if role == "hdm":
            continue
        # mounts: the force resisting deflection; sources and drives: what they apply
        sign = -1.0 if role == "rubber" else 1.0
        others[name] = {"length": L[:, i].copy(), "velocity": V[:, i].copy(), "force": sign * F[:, i]}
    sites = {s.name: -a["site_force"][:, k] for k, s in enumerate(scene.mount_sites())}
    poses = None
    if chunk.poses is not None:
        poses = {**chunk.poses, "bodies": scene.body_names(), "sites": [s.name for s in scene.mount_sites()]}
    return SimulationResult(scene.path.stem, T.copy(), mounts, others, a["qpos"].copy(), scene.excitation,
                            steps=chunk.steps.copy(), poses=poses, roles=roles, rotational=rotational,
                            site_forces=sites)


def _check_outputs(scene, binding, T: np.ndarray, y: np.ndarray) -> None:
    """A mount output that is not finite where the run's states are (the divergence watch has
    checked them): a law evaluated outside its domain, e.g. a division by a volume that reached
    zero. Raised as a divergence naming the mount, the output and the time, before the chunk is
    handed to any sink, rather than written to mounts.csv as inf or NaN."""
    bad = ~np.isfinite(y)
    if not bad.any():
        return
    k, j = (int(v[0]) for v in np.nonzero(bad))
    name = binding.model.output_names[j]
    raise SimulationDiverged(
        f"{scene.path}: HDM '{binding.actuator}' output '{name}' is {y[k, j]} at t = {T[k]:.6g} s while its states "
        f"are finite: a law of mount '{binding.model.name}' was evaluated outside its domain there (check its "
        f"parameters, or the excitation that drove it there)")


def join(parts: list[SimulationResult]) -> SimulationResult:
    """Consecutive results of one run (chunks) as one."""
    first = parts[0]
    cat = lambda xs: np.concatenate(xs) if xs else np.zeros(0)  # noqa: E731
    join_group = lambda key: {n: {k: cat([getattr(p, key)[n][k] for p in parts]) for k in getattr(first, key)[n]}  # noqa: E731
                              for n in getattr(first, key)}
    poses = None
    if first.poses is not None:
        poses = {k: (cat([p.poses[k] for p in parts]) if k not in ("bodies", "sites") else first.poses[k])
                 for k in first.poses}
    flags = {}
    for p in parts:
        flags.update(p.flags)
    return SimulationResult(first.scene, cat([p.time for p in parts]), join_group("mounts"), join_group("actuators"),
                            cat([p.qpos for p in parts]), first.excitation, cat([p.steps for p in parts]), poses,
                            first.roles, first.rotational, {s: cat([p.site_forces[s] for p in parts]) for s in first.site_forces},
                            flags)


def since(res: SimulationResult, t0: float) -> SimulationResult:
    """The records of ``res`` from time ``t0`` on (poses too)."""
    keep = res.time >= t0
    sub = lambda g: {n: {k: v[keep] for k, v in r.items()} for n, r in g.items()}  # noqa: E731
    poses = None
    if res.poses is not None:
        pk = res.poses["time"] >= t0
        poses = {k: (v[pk] if k not in ("bodies", "sites") else v) for k, v in res.poses.items()}
    return SimulationResult(res.scene, res.time[keep], sub(res.mounts), sub(res.actuators), res.qpos[keep],
                            res.excitation, res.steps[keep] if res.steps is not None else None, poses, res.roles,
                            res.rotational, {s: F[keep] for s, F in res.site_forces.items()}, dict(res.flags))


def collect(scene, chunks) -> SimulationResult:
    """All chunks of a run as one result in memory."""
    return join([result_of(scene, c) for c in chunks])
