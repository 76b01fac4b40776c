"""Catching a run that diverged, every step, and saying why.

MuJoCo resets the data itself when an acceleration, velocity or position goes bad (its warning
``mjWARN_BADQACC`` etc.), after which the state is finite again and only ``time`` tells (it
starts over). So the run loop compares each step's time with the last, at the cost of one float
comparison, and each chunk of records is checked for non-finite values and runaway deflections.
The diagnosis names the step and the time at its start, the warning MuJoCo raised and the DOF, and
a likely cause that fits the scene's integrator.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from ..errors import ComputationError

__all__ = ["SimulationDiverged", "DivergenceWatch", "RUNAWAY_FACTOR", "LUMPED_RUNAWAY_M"]

RUNAWAY_FACTOR = 10.0  # a deflection this many times the table's end is a runaway
LUMPED_RUNAWAY_M = 0.1  # the same for a mount without tables

_WARNINGS = {
    int(mujoco.mjtWarning.mjWARN_BADQACC): "acceleration",
    int(mujoco.mjtWarning.mjWARN_BADQVEL): "velocity",
    int(mujoco.mjtWarning.mjWARN_BADQPOS): "position",
    int(mujoco.mjtWarning.mjWARN_BADCTRL): "control",
}


class SimulationDiverged(ComputationError):
    """The simulation produced NaN, a runaway deflection, or MuJoCo reset it."""


class DivergenceWatch:
    """Per-step and per-chunk checks of one run of a scene."""

    def __init__(self, scene):
        self.scene = scene
        m = scene.model
        self.dt = float(m.opt.timestep)
        self.integrator = mujoco.mjtIntegrator(int(m.opt.integrator)).name[len("mjINT_"):]
        self.warn0 = self._warning_counts()
        self.limits = []
        for b in scene.mounts:
            rng = b.table_range()
            self.limits.append((b, RUNAWAY_FACTOR * max(abs(rng[0]), abs(rng[1])) if rng else LUMPED_RUNAWAY_M))

    def _warning_counts(self) -> dict[int, int]:
        d = self.scene.data
        return {k: int(d.warning[k].number) for k in _WARNINGS}

    def _cause(self) -> str:
        advice = [a for a in getattr(self.scene, "timestep_advice", []) if a.recommended < self.dt]
        if self.integrator == "RK4":
            rule = (f" (at most {min(a.recommended for a in advice):g} s: half the fastest time constant of HDM "
                    f"{', '.join(repr(a.mount) for a in advice)})" if advice else "")
            return (f"the timestep {self.dt:g} s is too large for the fastest mode (the mounts' fluid, or a stiff mount "
                    f"on a light body): try a smaller timestep{rule}")
        return (f"{self.integrator} integrates the fluid states at first order (actearly): use RK4 (recommended) or a "
                f"smaller timestep than {self.dt:g} s")

    def fail(self, step: int, what: str, t: float | None = None):
        """Raise :class:`SimulationDiverged`: ``step`` is the step (counted from 0) that failed or the
        record's step, ``t`` the time at its start."""
        d = self.scene.data
        raised = [f"MuJoCo's 'bad {name}' warning at DOF {self._dof_name(int(d.warning[k].lastinfo))}"
                  for k, name in _WARNINGS.items() if int(d.warning[k].number) > self.warn0[k]]
        t = step * self.dt if t is None else t
        msg = (f"{self.scene.path}: simulation diverged at step {step} (t = {t:.6g} s): {what}"
               + (f" ({'; '.join(raised)})" if raised else "") + f". Likely cause: {self._cause()}")
        raise SimulationDiverged(msg)

    def _dof_name(self, dof: int) -> str:
        m = self.scene.model
        if not 0 <= dof < m.nv:
            return str(dof)
        j = int(m.dof_jntid[dof])
        return f"{dof} (joint '{mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) or j}')"

    def check_time(self, step: int, t_before: float, t_after: float) -> None:
        """Step ``step`` took the time from ``t_before`` to ``t_after``: it must have advanced."""
        if not t_after > t_before:
            self.fail(step, f"MuJoCo reset the state (time went from {t_before:.6g} s to {t_after:.6g} s)", t_before)

    def check_records(self, step: int, chunk) -> None:
        """Non-finite records or runaway deflections in a chunk ending at ``step``."""
        for name in ("qpos", "act"):
            a = chunk.arrays[name]
            if a.size and not np.all(np.isfinite(a)):
                self.fail(int(chunk.steps[np.flatnonzero(~np.all(np.isfinite(a.reshape(len(a), -1)), axis=1))[0]]),
                          f"non-finite {name}")
        L = chunk.arrays["length"]
        for b, lim in self.limits:
            x = L[:, b.actuator_id]
            bad = np.flatnonzero(~(np.abs(x) <= lim))
            if bad.size:
                k = int(bad[0])
                self.fail(int(chunk.steps[k]), f"HDM '{b.actuator}' deflection {x[k]:.4g} m (beyond {lim:.3g} m, "
                                               f"{RUNAWAY_FACTOR:g} times its tables)")

    def check_inputs(self) -> None:
        """Excitation parameters and controls must be finite before a run starts."""
        from .spec import SceneError

        d = self.scene.data
        if not np.all(np.isfinite(d.ctrl)):
            i = int(np.flatnonzero(~np.isfinite(d.ctrl))[0])
            raise SceneError(f"{self.scene.path}: ctrl of actuator '{self.scene.actuator_name(i)}' is {d.ctrl[i]}")
        for b in [*self.scene.drives.values(), *self.scene.forces.values()]:
            p = b.params()
            for k in p.dtype.names:
                if not math.isfinite(float(p[k])):
                    raise SceneError(f"{self.scene.path}: {b.plugin} '{b.actuator}': {k} is {float(p[k])} (not a "
                                     f"finite number): the excitation is undefined")
