"""The component test rig run inside MuJoCo (``scenes/rig.xml``): the stand-alone rig's static and
dynamic tests, with the HDM as an actuator and the ram driven by a prescribed-motion actuator.

The complex stiffness is taken the same way as on the stand-alone rig (first harmonics over whole
settled cycles; the timestep is chosen so that a cycle is a whole number of steps), from the
mount's own force and the deflection MuJoCo reports through the transmission.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..rig.engine import settle_time_constant
from .scene import Scene

__all__ = ["SceneHarmonicResult", "scene_dynamic_test", "scene_static_test"]


@dataclass
class SceneHarmonicResult:
    freq_hz: float
    amp_m: float
    preload_n: float
    K: complex
    t: np.ndarray
    deflection: np.ndarray
    force: np.ndarray


def _binding(scene: Scene, mount: str | None):
    if mount is None:
        return scene.mounts[0]
    return next(b for b in scene.mounts if b.actuator == mount)


def _start(scene: Scene, b, drive: str, deflection: float, preload: float, dt: float) -> None:
    """Ram held at ``deflection`` with the fluid at rest; drive parameters reset."""
    m, d = scene.model, scene.data
    import mujoco

    m.opt.timestep = dt
    b.preload = preload
    i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, drive)
    j = int(m.actuator_trnid[i, 0])
    gear = float(m.actuator_gear[b.actuator_id, 0])  # deflection = gear * ram position
    qadr = int(m.jnt_qposadr[j])
    mujoco.mj_resetData(m, d)
    d.qpos[qadr] = deflection / gear
    rest = b.model.rest(deflection, preload)
    d.act[b.act_adr:b.act_adr + b.n_states] = b.model.initial_state(rest)
    scene._drive_z0[drive] = float(d.qpos[qadr])
    # the mount pushes the ram with gear * (-F); the drive holds it statically with gear * F
    scene._drive_static[drive] = gear * b.model.static_force(rest)
    scene._write_params()
    mujoco.mj_forward(m, d)


def scene_dynamic_test(scene: Scene, freq_hz: float, amp_m: float, preload_n: float, *, drive: str = "ram_drive",
                       mount: str | None = None, n_tau: float = 14.0, max_dt: float = 1e-4,
                       analysis_cycles: int = 2) -> SceneHarmonicResult:
    """Static equilibrium at ``preload_n``, then x = d0 + X (1 - cos 2 pi f t); K* over settled cycles."""
    b = _binding(scene, mount)
    eq = b.model.equilibrium(preload_n)
    spc = max(64, math.ceil(1.0 / (freq_hz * max_dt)))
    dt = 1.0 / (freq_hz * spc)
    slow, _ = settle_time_constant(b.model.linearized(preload_n).poles())
    settle_cycles = max(3, math.ceil(n_tau * slow * freq_hz))
    _start(scene, b, drive, eq.deflection, preload_n, dt)
    scene.set_drive(drive, X=amp_m, f=freq_hz, sign=-1.0)
    res = scene.simulate((settle_cycles + analysis_cycles) / freq_hz, check_every=500)
    rec = res.mounts[b.actuator]
    n = analysis_cycles * spc
    t, x, F = res.time[-n - 1:-1], rec["deflection"][-n - 1:-1], rec["force"][-n - 1:-1]
    e = np.exp(-2j * np.pi * freq_hz * t)
    K = complex(np.sum(F * e) / np.sum(x * e))
    return SceneHarmonicResult(freq_hz, amp_m, preload_n, K, t, x, F)


def scene_static_test(scene: Scene, *, amplitude_m: float = 3e-3, drive: str = "ram_drive", mount: str | None = None,
                      dt: float = 2.5e-4):
    """The quasi-static loading cycle X0 = X1 cos(0.1 pi t) - X1 from the unloaded state; returns
    (deflection, force, static stiffness by the same least-squares fit as the stand-alone rig)."""
    b = _binding(scene, mount)
    _start(scene, b, drive, 0.0, 0.0, dt)
    scene.set_drive(drive, X=amplitude_m, f=0.05, sign=-1.0)
    res = scene.simulate(20.0, check_every=1000)
    rec = res.mounts[b.actuator]
    loading = res.time <= 10.0
    k = float(np.polyfit(rec["deflection"][loading], rec["force"][loading], 1)[0])
    return rec["deflection"], rec["force"], k
