"""Base-excitation transmissibility of a mass on a mount, from MuJoCo time runs and in closed form."""

from __future__ import annotations

import math

import numpy as np

from ..rig.engine import settle_time_constant
from .scene import Scene

__all__ = ["transmissibility_time", "transmissibility_linear"]


def transmissibility_linear(model, mass: float, preload: float, freq_hz) -> np.ndarray:
    """T(jw) = K*(jw) / (K*(jw) - m w^2), K* the mount's linearisation at ``preload``."""
    f = np.asarray(freq_hz, float)
    K = model.linear_complex_stiffness(f, preload)
    return K / (K - mass * (2 * np.pi * f) ** 2)


def transmissibility_time(scene: Scene, freq_hz: float, amp_m: float, *, drive: str = "shaker", body_joint: str = "pt_z",
                          n_tau: float = 14.0, analysis_cycles: int = 2, max_dt: float = 2e-4) -> complex:
    """First harmonic of the mass's motion over that of the base, after settling."""
    import mujoco

    m = scene.model
    spc = max(64, math.ceil(1.0 / (freq_hz * max_dt)))
    m.opt.timestep = 1.0 / (freq_hz * spc)
    b = scene.mounts[0]
    slow = settle_time_constant(b.model.linearized(b.preload).poles())[0]
    pt = int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, body_joint)])
    i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, drive)
    base = int(m.jnt_qposadr[m.actuator_trnid[i, 0]])
    # the system's own slowest mode (mass on the mount) may be slower than the mount's alone
    settle = max(3, math.ceil(max(n_tau * slow, 3.0) * freq_hz))
    scene.reset()
    scene.set_drive(drive, X=amp_m, f=freq_hz)
    res = scene.simulate((settle + analysis_cycles) / freq_hz, check_every=500)
    n = analysis_cycles * spc
    t = res.time[-n - 1:-1]
    e = np.exp(-2j * np.pi * freq_hz * t)
    return complex(np.sum(res.qpos[-n - 1:-1, pt] * e) / np.sum(res.qpos[-n - 1:-1, base] * e))
