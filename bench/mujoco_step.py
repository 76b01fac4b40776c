"""Per-step cost of scenes/powertrain_idle.xml with its HDM, against the same scene where the HDM is
a plain linear spring-damper actuator (same integrator, timestep, excitation), in the same run.

Prints the ratio for the fast (numba cfunc) path (target <= 1.3) and the Python path, and the
real-time factors.

    python bench/mujoco_step.py
"""

from __future__ import annotations

import re
import time
from pathlib import Path

import mujoco
import numpy as np

from hdm_mj.mj import actuator as act
from hdm_mj.mj import load_scene

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "scenes" / "powertrain_idle.xml"
PART = ROOT / "mjcf" / "powertrain_6dof.xml"


def linear_variant(tmp: Path, k: float, c: float) -> Path:
    """The same scene with the HDM actuator replaced by an affine spring-damper of its static rate."""
    part = PART.read_text()
    part = re.sub(r'<general name="m1_hdm" class="hdm" ([^/]*) actdim="8"/>',
                  rf'<general name="m1_hdm" class="rubber_mount" \1 biasprm="0 {-k:.6g} {-c:.6g}"/>', part)
    (tmp / "powertrain_6dof_linear.xml").write_text(part)
    scene = SCENE.read_text().replace("../mjcf/powertrain_6dof.xml", str(tmp / "powertrain_6dof_linear.xml"))
    scene = scene.replace("../mjcf/mounts.xml", str(ROOT / "mjcf" / "mounts.xml"))
    scene = re.sub(r'\s*<text name="hdm:[^>]*/>', "", scene)
    p = tmp / "powertrain_idle_linear.xml"
    p.write_text(scene)
    return p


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
    import tempfile

    scene = load_scene(SCENE, excitation="idle", eval_path="fast")
    b = scene.mounts[0]
    k = b.model.linear_complex_stiffness([0.01], b.preload)[0].real
    with tempfile.TemporaryDirectory() as tmp:
        path = linear_variant(Path(tmp), k, 0.02 * k / (2 * np.pi * 10))
        with act.suspended():
            lin = mujoco.MjModel.from_xml_path(str(path))
    # the same excitation actuators, marked the same way
    for name in ("shaker", "crank_torque"):
        i = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        j = mujoco.mj_name2id(lin, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        lin.actuator_dynprm[j] = scene.model.actuator_dynprm[i]
    dlin = mujoco.MjData(lin)
    dlin.qpos[:] = scene.equilibrium_qpos
    mujoco.mj_forward(lin, dlin)
    dt = scene.model.opt.timestep
    assert lin.opt.timestep == dt and lin.opt.integrator == scene.model.opt.integrator

    act.install("fast")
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
