"""Cost of the HDM plugin per MuJoCo step, against plain spring-dampers in its place, in the same run.

1. ``scenes/powertrain_idle.xml`` (6 DOF, RK4): the scene as it is, against the same scene with its
   HDM replaced by a native linear spring-damper of equal static rate (``rubber_equivalent``;
   target ratio <= 1.10), and against a copy where every mount is a native spring-damper;
2. 64 independent masses, each on one wang2005 HDM (RK4), against the same with native
   spring-dampers: ratio (target <= 1.3) and the extra cost per mount-step (target < 0.5 us),
   beside the same extra cost of
   - a plugin that writes the spring-damper's force and has ``actdim`` 0 or 19 act states with a
     zero derivative (``floor``: MuJoCo's plugin calls and its RK4 on the act states, no kernel),
   - the lumped 3-state HDM of ``examples/data/fit_truth_lumped.toml`` (the plugin with a trivial
     kernel),
   and the mount kernel's own cost per evaluation, as the plugin and the rig run it (the network's
   NRT-free form, ``hdm_mj.network.jit``) and in the NRT form (laws compiled apart, reference
   counting on) that a law needing it falls back to, so that the 19-state figure can be read as
   floor + 4 evaluations;
3. the load time of the 64-mount scene (target < 2 s; warm: its kernels already compiled).

Step and kernel timings are CPU time of the measuring thread (``time.thread_time``): on a shared
machine the wall clock also counts the time the thread waited for a core, which is no cost of
the code (cache and core sharing still show). They interleave candidates and baseline, repeat,
and report medians (of the per-repeat ratio or difference), with the load average. Load times
are wall clock (what a user waits).

    python bench/mujoco_step.py [repeats]
"""

from __future__ import annotations

import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np

from hdm_mj.mj import load_scene
from hdm_mj.pms import rubber_equivalent

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "scenes" / "powertrain_idle.xml"
N_MASSES = 64


def per_step(m, d, steps: int) -> float:
    """CPU seconds of this thread per mj_step (from the current state, restored afterwards)."""
    state = np.empty(mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_FULLPHYSICS))
    mujoco.mj_getState(m, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    t0 = time.thread_time()
    for _ in range(steps):
        mujoco.mj_step(m, d)
    dt = (time.thread_time() - t0) / steps
    mujoco.mj_setState(m, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    return dt


def interleaved(pairs, steps: int, repeats: int) -> list[tuple[float, float]]:
    """[(candidate, baseline)] seconds per step, alternating the order each repeat."""
    out = []
    for r in range(repeats):
        row = []
        for (m, d) in (pairs if r % 2 == 0 else pairs[::-1]):
            row.append(per_step(m, d, steps))
        out.append(tuple(row if r % 2 == 0 else row[::-1]))
    return out


def all_native(scene):
    """The scene with the rubber plugin axes also native spring-dampers (a second baseline)."""
    from hdm_mj.mj import Scene

    base = rubber_equivalent(scene)
    spec = base.spec
    names = set(base.rubber_mounts)
    for b in base.rubber_mounts.values():
        for k, name in enumerate(b.actuator_names):
            a = spec.actuator(name)
            trn, target, refsite, gear = a.trntype, a.target, a.refsite, np.array(a.gear)
            spec.delete(a)
            bias = np.zeros(10)
            bias[1], bias[2] = -b.params()["stiffness"][k], -b.params()["damping"][k]
            spec.add_actuator(name=name, trntype=trn, target=target, refsite=refsite, gear=gear,
                              gaintype=mujoco.mjtGain.mjGAIN_FIXED, gainprm=np.zeros(10),
                              biastype=mujoco.mjtBias.mjBIAS_AFFINE, biasprm=bias)
    for inst in [p for p in spec.plugins if p.name in names]:
        spec.delete(inst)
    for key in spec.keys:
        key.qpos, key.act = [], []
    return Scene.from_spec(spec, base.path, excitation=scene.excitation)


FLOOR = "hdm_mj.bench.floor"  # the floor plugin of this script (registered by register_floor)
LUMPED = ROOT / "examples" / "data" / "fit_truth_lumped.toml"
K_LIN, C_LIN = 160000.0, 150.0  # the native spring-damper (N/m, N s/m): wang2005's rate at 800 N


def masses_scene(folder: Path, n: int, *, kind: str, mount: str = "wang2005", actdim: int | None = None) -> Path:
    """n masses of 81.55 kg (800 N), each on its own mount to the world, slide joints, RK4.

    ``kind``: "hdm" (the plugin with ``mount``), "native" (a ``<general>`` spring-damper) or
    "floor" (the floor plugin with ``actdim`` act states and the native spring-damper's force).
    """
    from hdm_mj.mount import load_model

    if kind == "hdm":
        actdim = load_model(mount).compiled.n_states
    bodies, acts, insts = [], [], []
    for k in range(n):
        x = 0.5 * (k % 8)
        y = 0.5 * (k // 8)
        bodies.append(f'<site name="b{k}" pos="{x} {y} 0"/><body name="m{k}" pos="{x} {y} 0.1">'
                      f'<joint name="z{k}" type="slide" axis="0 0 1"/><geom type="box" size=".1 .1 .1" mass="81.54943934760448"/>'
                      f'<site name="t{k}" pos="0 0 -0.1"/></body>')
        if kind == "hdm":
            insts.append(f'<instance name="h{k}"><config key="mount" value="{mount}"/>'
                         f'<config key="refsite" value="b{k}"/></instance>')
        elif kind == "floor":
            insts.append(f'<instance name="h{k}"/>')
        if kind == "native":
            acts.append(f'<general name="a{k}" site="t{k}" refsite="b{k}" gear="0 0 -1 0 0 0" gaintype="fixed" '
                        f'gainprm="0" biastype="affine" biasprm="0 -{K_LIN} -{C_LIN}"/>')
        else:
            plugin = "hdm_mj.hydromount" if kind == "hdm" else FLOOR
            acts.append(f'<plugin name="a{k}" plugin="{plugin}" instance="h{k}" site="t{k}" '
                        f'gear="0 0 -1 0 0 0" actdim="{actdim}"/>')
    plugin = {"hdm": "hdm_mj.hydromount", "floor": FLOOR}.get(kind)
    ext = f'<extension><plugin plugin="{plugin}">{"".join(insts)}</plugin></extension>' if plugin else ""
    xml = (f'<mujoco><option integrator="RK4" timestep="2e-4" gravity="0 0 -9.81"/>{ext}<worldbody>{"".join(bodies)}'
           f'</worldbody><actuator>{"".join(acts)}</actuator><keyframe><key name="equilibrium"/></keyframe></mujoco>')
    path = folder / f"{kind}{actdim or 0}_{Path(mount).stem}.xml"
    path.write_text(xml)
    return path


def register_floor() -> None:
    """The floor plugin: compute writes the native spring-damper's force of its actuator (instance i
    drives actuator i in masses_scene), act_dot leaves MuJoCo's zeros; nothing else.

    Registered through hdm_mj.mj.plugin's own struct registration (a private helper: this is a
    measurement, not an API), with compiled callbacks reading the checked layout.
    """
    import numba
    from numba import cfunc, types

    from hdm_mj.mj import plugin as P
    from hdm_mj.mj.layout import address_of, f64_view, load_u64

    layout = P.register().layout
    O_LEN, O_VEL, O_FRC = (layout.data[k] for k in ("actuator_length", "actuator_velocity", "actuator_force"))

    @numba.njit(inline="always", _nrt=False)
    def at(d, offset, i):
        return f64_view(load_u64(address_of(d) + offset) + np.uint64(8 * i), 1)

    @cfunc(types.void(types.voidptr, types.voidptr, types.int32), _nrt=False)
    def act_dot(m, d, instance):
        pass

    @cfunc(types.void(types.voidptr, types.voidptr, types.int32, types.int32), _nrt=False)
    def compute(m, d, instance, capability):
        at(d, O_FRC, instance)[0] = -(K_LIN * at(d, O_LEN, instance)[0] + C_LIN * at(d, O_VEL, instance)[0])

    @cfunc(types.int32(types.voidptr, types.int32))
    def nstate(m, instance):
        return 0

    init = P._INIT(lambda m, d, instance: 0)
    P._register_struct(FLOOR, (), {"init": init, "nstate": nstate.address, "compute": compute.address,
                                   "actuator_act_dot": act_dot.address})
    _KEEP.extend([act_dot, compute, nstate, init])


_KEEP: list = []  # MuJoCo keeps the floor plugin's pointers for the life of the process


def floor_model(path: Path) -> mujoco.MjModel:
    """The floor scene compiled with each actuator's refsite set through MjSpec (MJCF refuses it on
    <plugin>): the same site-pair transmission as the HDM and native mounts, whose cost it shares."""
    spec = mujoco.MjSpec.from_file(str(path))
    for k, actuator in enumerate(spec.actuators):
        actuator.refsite = f"b{k}"
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    if np.abs(d.actuator_length).max() > 0 or not np.all(m.actuator_trnid[:, 1] >= 0):
        raise RuntimeError(f"{path}: the floor plugin's actuators are not on their site pairs")
    return m


def kernel_cost(spec: str, repeats: int, n: int = 20000) -> dict[str, float]:
    """ns per evaluation of the mount kernel at rest under 800 N, in the NRT form and the
    plugin's (the network's NRT-free form), interleaved (median over repeats)."""
    import numba

    from hdm_mj.mj.kernel import plugin_kernel
    from hdm_mj.mount import load_model
    from hdm_mj.network import cache, jit

    model = load_model(spec)
    c = model.compiled
    p = c.parameters
    x, u = np.zeros(c.n_states), np.zeros(len(c.inputs))
    if "preload" in c.input_names:
        rest = model.equilibrium(800.0)
        x[:], u[:] = model.initial_state(rest), model.inputs(v=0.0, x=rest.deflection, preload=800.0)
    dx, y = np.zeros(c.n_states), np.zeros(len(c.outputs))
    loops = {}
    nrt_form = cache.cached_module(jit.entry_text(c, nrt=True), functions=jit._law_functions(c)).kernel
    for form, kernel in (("nrt", nrt_form), ("plugin", plugin_kernel(c).kernel)):
        @numba.njit
        def loop(n, x, u, dx, y, kernel=kernel):
            v0 = u[0]
            for i in range(n):
                u[0] = v0 + 1e-9 * (i & 1023)  # a velocity that changes, so nothing is hoisted
                kernel(0.0, x, u, dx, y, p)
            u[0] = v0

        loop(10, x, u, dx, y)
        loops[form] = loop
    rows = {form: [] for form in loops}
    for r in range(repeats):
        for form, loop in (list(loops.items()) if r % 2 == 0 else list(loops.items())[::-1]):
            t0 = time.thread_time()
            loop(n, x, u, dx, y)
            rows[form].append((time.thread_time() - t0) / n * 1e9)
    return {form: statistics.median(v) for form, v in rows.items()}


def report(title: str, rows, *, target: float, mounts: int | None = None) -> None:
    ratios = [c / b for c, b in rows]
    med = statistics.median(ratios)
    c = statistics.median(r[0] for r in rows)
    b = statistics.median(r[1] for r in rows)
    extra = f", extra cost per mount-step {extra_per_mount(rows, mounts):.3f} us (target < 0.5)" if mounts else ""
    print(f"{title}: {c * 1e6:8.2f} vs {b * 1e6:8.2f} us/step, median ratio {med:5.3f} (target <= {target}, "
          f"range {min(ratios):.3f}-{max(ratios):.3f}){extra}")


def extra_per_mount(rows, mounts: int) -> float:
    """Median over repeats of (candidate - baseline) / mounts, in us."""
    return statistics.median((c - b) / mounts for c, b in rows) * 1e6


def masses(repeats: int) -> None:
    """Part 2 and 3 of the module text."""
    register_floor()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        hdm_path = masses_scene(folder, N_MASSES, kind="hdm")
        t0 = time.perf_counter()
        load_scene(hdm_path)
        cold = time.perf_counter() - t0
        loads = []
        for _ in range(3):
            t0 = time.perf_counter()
            many = load_scene(hdm_path)
            loads.append(time.perf_counter() - t0)
        print(f"{N_MASSES} masses on one HDM each: load {statistics.median(loads):.2f} s warm (target < 2 s), "
              f"{cold:.2f} s in this process first")
        variants = {"hdm": (many.model, many.data)}
        base = load_scene(masses_scene(folder, N_MASSES, kind="native"))
        variants["native"] = (base.model, base.data)
        for actdim in (0, 19):
            m = floor_model(masses_scene(folder, N_MASSES, kind="floor", actdim=actdim))
            variants[f"floor{actdim}"] = (m, mujoco.MjData(m))
        lumped = load_scene(masses_scene(folder, N_MASSES, kind="hdm", mount=str(LUMPED)))
        variants["lumped"] = (lumped.model, lumped.data)
        for m, d in variants.values():
            per_step(m, d, 200)  # warm up
        names = list(variants)
        times = {k: [] for k in names}
        for r in range(3 * repeats):
            for k in (names if r % 2 == 0 else names[::-1]):
                times[k].append(per_step(*variants[k], 1000))
    rows = {k: list(zip(times[k], times["native"])) for k in names}
    report(f"  {N_MASSES} HDMs vs {N_MASSES} native spring-dampers      ", rows["hdm"], target=1.3, mounts=N_MASSES)
    print("  extra cost per mount-step against the native spring-damper, same run:")
    for key, what in (("floor0", "floor plugin, actdim 0 (MuJoCo's plugin calls)"),
                      ("floor19", "floor plugin, actdim 19 (+ MuJoCo's RK4 on 19 act states)"),
                      ("lumped", f"lumped HDM, {lumped.model.na // N_MASSES} states ({LUMPED.name})"),
                      ("hdm", f"wang2005 HDM, {many.model.na // N_MASSES} states")):
        print(f"    {what:<66s} {extra_per_mount(rows[key], N_MASSES):6.3f} us")
    cost = kernel_cost("wang2005", repeats)
    floor = extra_per_mount(rows["floor19"], N_MASSES)
    print(f"  wang2005 kernel per evaluation: {cost['plugin']:.0f} ns as the plugin and the rig run it, "
          f"{cost['nrt']:.0f} ns in the NRT form (laws apart); floor + 4 evaluations = "
          f"{floor + 4e-3 * cost['plugin']:.3f} us per mount-step")
    base = statistics.median(times["native"]) / N_MASSES * 1e6
    print(f"  the ratio target 1.3 allows {0.3 * base:.3f} us per mount-step over the native {base:.3f} us per "
          f"mass-step; MuJoCo's floor for 19 act states alone takes {floor:.3f} us of it")


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 7
    print(f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())} ({os.cpu_count()} cores)")
    scene = load_scene(SCENE, excitation="idle")
    lin = rubber_equivalent(scene)
    native = all_native(scene)
    for s in (scene, lin, native):
        per_step(s.model, s.data, 500)  # warm up
    print(f"{SCENE.name}: RK4, dt {scene.model.opt.timestep:g} s, {scene.model.na} act states, {scene.model.nu} actuators")
    report("  HDM vs native spring-damper in its place   ",
           interleaved([(scene.model, scene.data), (lin.model, lin.data)], 5000, 3 * repeats), target=1.10)
    report("  HDM vs every mount a native spring-damper   ",
           interleaved([(scene.model, scene.data), (native.model, native.data)], 5000, 3 * repeats), target=1.10)
    masses(repeats)
    print(f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    main()
