"""Two rules a scene must meet that MuJoCo cannot know, checked when hdm-mj loads it.

**Zero deflection at the design pose.** A mount acting between a site on the mounted body and a
base site (``refsite``) reads the site's offset from the base site, in the base site's axes, as its
deflection. At the design pose (the bodies where the file puts them, ``qpos0``) the two sites must
coincide: the mount is unloaded there and its static deflection is what the equilibrium solve
finds. A gap would silently be read as a preloaded deflection (12 mm of gap: 12 mm of compression,
with its force), so it is refused, naming the mount, the sites and the gap
(:func:`design_gap_problem`, tolerance :data:`GAP_TOL_M`).

**A timestep for the mounts' fastest poles.** The HDM's fluid states have poles of a few hundred
to a few thousand 1/s (wang2005 at 600 N: the fastest 2,464 1/s, a time constant of 0.41 ms).
The rule is the rig's own (:func:`hdm_mj.rig.plan.fixed_settling_plan`): a timestep at most half
the fastest time constant of each mount linearised at its static load; beyond about 2.8 times
that time constant RK4 is unstable for that pole (explicit Euler, with actearly: 2 times) and
the run diverges. A larger timestep is warned about with the recommended value
(:func:`timestep_advice`, :func:`check_timestep`); the run is not refused, since a user may
want to see the divergence.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from ..units import in_unit

__all__ = ["GAP_TOL_M", "design_gaps", "design_gap_problem", "TimestepAdvice", "timestep_advice", "check_timestep",
           "recommended_timestep"]

log = logging.getLogger("hdm_mj.mj")
GAP_TOL_M = 1e-5  # 0.01 mm: MjSpec.to_xml writes 6 significant digits (up to 0.5 um per coordinate of 1 m), a
# rubber mount of 200 N/mm preloaded by 2 N at most
_RK4 = int(mujoco.mjtIntegrator.mjINT_RK4)


def design_gaps(model: mujoco.MjModel, data: mujoco.MjData, actuators) -> list[tuple[int, int, int, np.ndarray]]:
    """(actuator, site, refsite, site - refsite in world axes, m) of each site-pair actuator in
    ``actuators`` at the design pose ``qpos0`` (``data`` is used as scratch)."""
    data.qpos[:] = model.qpos0
    mujoco.mj_kinematics(model, data)
    out = []
    for i in actuators:
        if int(model.actuator_trntype[i]) != int(mujoco.mjtTrn.mjTRN_SITE) or model.actuator_trnid[i, 1] < 0:
            continue
        s, r = (int(v) for v in model.actuator_trnid[i])
        out.append((int(i), s, r, data.site_xpos[s] - data.site_xpos[r]))
    return out


def design_gap_problem(model: mujoco.MjModel, data: mujoco.MjData, mounts: dict[str, list[int]],
                       where: str) -> str | None:
    """The refusal (a message for :class:`~hdm_mj.mj.spec.SceneError`) of the first mount whose site
    and base site do not coincide at the design pose, or None; ``mounts`` maps each mount instance's
    name to its actuators."""
    name = lambda obj, k: mujoco.mj_id2name(model, obj, k) or f"#{k}"  # noqa: E731
    for mount, acts in mounts.items():
        for i, s, r, gap in design_gaps(model, data, acts):
            g = float(np.linalg.norm(gap))
            if g <= GAP_TOL_M:
                continue
            gx, gy, gz = in_unit(gap, "mm")
            return (
                f"{where}: mount '{mount}' (actuator '{name(mujoco.mjtObj.mjOBJ_ACTUATOR, i)}'): its site "
                f"'{name(mujoco.mjtObj.mjOBJ_SITE, s)}' is {in_unit(g, 'mm'):.3f} mm from its refsite "
                f"'{name(mujoco.mjtObj.mjOBJ_SITE, r)}' at the design pose ({gx:.3f}, {gy:.3f}, {gz:.3f} mm in world "
                f"axes); a mount reads that offset as its deflection, so the gap would act as a preload. Rule: a "
                f"mount's two sites coincide at the design pose (the mount unloaded; its static deflection comes from "
                f"the equilibrium): put both sites at the same position (within {in_unit(GAP_TOL_M, 'mm'):g} mm)")
    return None


def recommended_timestep(fastest_time_constant: float) -> float:
    """Half the fastest time constant, rounded down to two significant digits (s)."""
    h = 0.5 * fastest_time_constant
    if not math.isfinite(h) or h <= 0:
        return math.inf
    e = math.floor(math.log10(h)) - 1
    return math.floor(h / 10.0 ** e) * 10.0 ** e


def _stability_limit(poles: np.ndarray, integrator: int) -> float:
    """The largest timestep for which every pole's one-step amplification stays <= 1 (bisection)."""
    from ..rig.linear import rk4_amplification

    amp = (lambda z: np.abs(rk4_amplification(z))) if integrator == _RK4 else (lambda z: np.abs(1 + z))
    if poles.size == 0:
        return math.inf
    hi = 4.0 / float(np.abs(poles).max())
    lo = 0.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if np.all(amp(mid * poles) <= 1.0 + 1e-12):
            lo = mid
        else:
            hi = mid
    return lo


@dataclass
class TimestepAdvice:
    """The timestep rule for one HDM at its static load."""

    mount: str
    fastest_pole: complex  # 1/s
    fastest_time_constant: float  # s
    recommended: float  # s: at most half the fastest time constant
    stability_limit: float  # s: beyond it the integrator is unstable for that pole


def timestep_advice(model: mujoco.MjModel, mounts, preloads: dict[str, float]) -> list[TimestepAdvice]:
    """The timestep rule for each HDM binding in ``mounts`` at its static load ``preloads[name]`` (N)."""
    from ..rig.linear import moving_poles

    out = []
    for b in mounts:
        p = moving_poles(np.asarray(b.model.linearized(float(preloads[b.name])).poles()))
        if p.size == 0:
            continue
        fast = p[np.argmax(np.abs(p))]
        tau = 1.0 / float(abs(fast))
        out.append(TimestepAdvice(b.name, complex(fast), tau, recommended_timestep(tau),
                                  _stability_limit(p, int(model.opt.integrator))))
    return out


def check_timestep(model: mujoco.MjModel, advice: list[TimestepAdvice], where: str) -> list[str]:
    """Warn (logger ``hdm_mj.mj``) where the model's timestep breaks the rule; returns the warnings."""
    h = float(model.opt.timestep)
    integrator = mujoco.mjtIntegrator(int(model.opt.integrator)).name[len("mjINT_"):]
    notes = []
    for a in advice:
        if h <= a.recommended * (1 + 1e-9):
            continue
        worse = (f"above {integrator}'s stability limit {a.stability_limit:.3g} s for that pole: the run will diverge"
                 if h > a.stability_limit else "the fluid states are then integrated inaccurately")
        notes.append(f"{where}: timestep {h:g} s is too large for HDM '{a.mount}', whose fastest pole "
                     f"({abs(a.fastest_pole):.4g} 1/s) has a time constant of {in_unit(a.fastest_time_constant, 'ms'):.3g} "
                     f"ms; {worse}. Use timestep=\"{a.recommended:g}\" or less (rule: at most half the mount's fastest "
                     f"time constant)")
    for n in notes:
        log.warning(n)
    return notes
