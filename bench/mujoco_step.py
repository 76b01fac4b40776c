"""Per-step cost of scenes/powertrain_idle.xml with its HDM, against the same scene where the HDM is
a plain linear spring-damper actuator (same integrator, timestep, excitation), in the same run.

Prints the ratio for the fast (numba cfunc) path (target <= 1.3) and the Python path, and the
real-time factors.

    python bench/mujoco_step.py
"""

from __future__ import annotations

import time
from pathlib import Path

import mujoco
import numpy as np

from hdm_mj.mj import actuator as act
from hdm_mj.mj import load_scene
from hdm_mj.pms import rubber_equivalent

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "scenes" / "powertrain_idle.xml"


def per_step(m, d, steps: int, repeat: int = 3) -> float:
    best = np.inf
    state = np.empty(mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_FULLPHYSICS))
    mujoco.mj_getState(m, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    for _ in range(repeat):
        mujoco.mj_setState(m, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        t0 = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(m, d)
        best = min(best, (time.perf_counter() - t0) / steps)
    return best


def main():
    scene = load_scene(SCENE, excitation="idle", eval_path="fast")
    # the same scene with its HDM replaced by a linear spring-damper of equal static rate
    rubber = rubber_equivalent(scene)
    lin, dlin = rubber.model, rubber.data
    dt = scene.model.opt.timestep
    assert lin.opt.timestep == dt and lin.opt.integrator == scene.model.opt.integrator

    act.install("fast")
    rubber.reset()
    scene.reset()
    per_step(scene.model, scene.data, 500, 1)  # warm up
    t_lin = per_step(lin, dlin, 20000)
    t_fast = per_step(scene.model, scene.data, 20000)
    act.install("python")
    scene.reset()
    t_py = per_step(scene.model, scene.data, 1000)
    act.install("fast")
    print(f"scene: {SCENE.name}, RK4, dt {dt:g} s, {scene.model.na} act states, {scene.model.nu} actuators")
    print(f"linear spring-damper baseline : {t_lin * 1e6:7.2f} us/step   real-time factor {dt / t_lin:7.1f}")
    print(f"HDM, fast path (numba cfunc)  : {t_fast * 1e6:7.2f} us/step   real-time factor {dt / t_fast:7.1f}   "
          f"ratio {t_fast / t_lin:5.2f} (target <= 1.3)")
    print(f"HDM, Python reference path    : {t_py * 1e6:7.2f} us/step   real-time factor {dt / t_py:7.1f}   "
          f"ratio {t_py / t_lin:5.2f}")


if __name__ == "__main__":
    main()
