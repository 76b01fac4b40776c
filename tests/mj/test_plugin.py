"""The mounts as registered MuJoCo actuator plugins: plain MuJoCo runs them exactly as hdm-mj does.

The references here are independent of the scene loader: MuJoCo's own compiler on the file, a bare
``mj_step`` loop, MJB files read in a fresh process, ``mujoco.rollout`` on other threads, and the
Python reference path that evaluates the same laws through the bindings' arrays instead of raw
struct offsets.
"""

import copy
import os
import subprocess
import sys
import threading

import mujoco
import numpy as np
import pytest

from hdm_mj.mj import compile_model, load_scene, make_data, registration
from hdm_mj.mj import kinds
from hdm_mj.mj.plugin import instance_block
from tests.mj.conftest import DATA, ROOT, SCENES

BUNDLED = [("rig.xml", "harmonic"), ("quarter_powertrain.xml", "road"), ("quarter_powertrain.xml", "engine"),
           ("powertrain_idle.xml", "idle"), ("powertrain_idle.xml", "road"), ("powertrain_idle.xml", "tipin")]


def plain_run(m, key: str, steps: int, *, start=None):
    """A bare MuJoCo loop: keyframe (its qpos and act replaced by ``start`` when given), then
    mj_step (and mj_forward to read the new state's forces)."""
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, key))
    if start is not None:
        d.qpos[:], d.act[:] = start
    mujoco.mj_forward(m, d)
    q, f = [d.qpos.copy()], [d.actuator_force.copy()]
    for _ in range(steps):
        mujoco.mj_step(m, d)
        mujoco.mj_forward(m, d)
        q.append(d.qpos.copy())
        f.append(d.actuator_force.copy())
    return np.array(q), np.array(f), d.act.copy()


def hdm_mj_run(path, key: str, steps: int):
    s = load_scene(path, excitation=key)
    s.start = (s.data.qpos.copy(), s.data.act.copy())
    res = s.simulate(steps * s.model.opt.timestep)
    forces = np.column_stack([res.mounts[n]["force_mujoco"] * -1 if n in res.mounts else
                              res.actuators[n]["force"] * (-1 if res.roles[n] == "rubber" else 1)
                              for n in s.actuator_names()])
    return res.qpos, forces, s.data.act.copy(), s


def assert_close(a, b, rtol=1e-12):
    scale = np.maximum(np.abs(b).max(axis=0, keepdims=True), 1e-300)
    assert np.abs(a - b).max() <= rtol * scale.max(), np.abs(a - b).max()


def test_plugins_are_registered_on_the_fast_path():
    r = registration()
    assert r.path == "fast", r.reason
    for name in ("hdm_mj.hydromount", "hdm_mj.rubber", "hdm_mj.drive", "hdm_mj.force"):
        assert name in r.slots and name + ".reference" in r.slots


@pytest.mark.parametrize("scene, key", BUNDLED)
def test_plain_mj_step_on_the_compiled_file_matches_load_scene(scene, key):
    """MuJoCo's compiler on the file and a bare loop, against the loader's run, from the same start;
    and the file's stored equilibrium is that start.

    The loader solves the equilibrium again and starts from its own solution. On a machine other than
    the one that wrote the file's keyframe (another CPU, whose instructions numpy's and numba's
    arithmetic follow, or other builds of them) the two differ in the last bits (measured: 3.5e-18 m in qpos, 2e-23 in act), and a mount state at
    rest next to a law's kink at zero flow carries such a difference far (the tip-in's track momentum:
    7e-12 Pa s apart after 250 steps, 2.5e-6 of its largest value): so the run is compared from the
    loader's start, bit-close, and the keyframe against that start separately."""
    path = os.path.join(SCENES, scene)
    steps = 250
    q, f, act, s = hdm_mj_run(path, key, steps)
    m = compile_model(path)
    q0, f0, act0 = plain_run(m, key, steps, start=s.start)
    assert_close(q, q0)
    assert_close(f, f0)
    np.testing.assert_allclose(act, act0, rtol=1e-12, atol=1e-300)
    k = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, key)
    assert np.abs(m.key_qpos[k] - s.start[0]).max() <= 1e-12
    assert np.all(np.abs(m.key_act[k] - s.start[1]) <= 1e-12 * np.maximum(np.abs(s.start[1]), 1e-6))
    assert np.ptp(q) > 0 and s.model.nu  # something moved


def test_a_joint_scene_compiles_with_mujocos_own_xml_loader():
    path = os.path.join(SCENES, "rig.xml")
    q0, f0, _ = plain_run(mujoco.MjModel.from_xml_path(path), "harmonic", 200)
    q1, f1, _ = plain_run(compile_model(path), "harmonic", 200)
    np.testing.assert_array_equal(q0, q1)
    np.testing.assert_array_equal(f0, f1)
    assert np.ptp(f0[:, 1]) > 10  # the ram compressed the mount


_FRESH = """
import sys, numpy as np, mujoco
import hdm_mj.mj  # registers the plugins
from tests.mj.test_plugin import plain_run
m = mujoco.MjModel.from_binary_path(sys.argv[1])
q, f, act = plain_run(m, sys.argv[2], int(sys.argv[3]))
np.savez(sys.argv[4], q=q, f=f, act=act)
"""


@pytest.mark.parametrize("scene, key", [("quarter_powertrain.xml", "road"), ("powertrain_idle.xml", "idle")])
def test_mjb_saved_and_run_in_a_fresh_process(tmp_path, scene, key):
    s = load_scene(os.path.join(SCENES, scene))
    mjb = tmp_path / "scene.mjb"
    mujoco.mj_saveModel(s.model, str(mjb), None)
    out = tmp_path / "run.npz"
    subprocess.run([sys.executable, "-c", _FRESH, str(mjb), key, "200", str(out)], check=True, cwd=ROOT,
                   env={**os.environ, "PYTHONPATH": ROOT}, timeout=600)
    got = np.load(out)
    q, f, act = plain_run(s.model, key, 200)
    np.testing.assert_array_equal(got["q"], q)
    np.testing.assert_array_equal(got["f"], f)
    np.testing.assert_array_equal(got["act"], act)


def test_rollout_on_one_and_two_threads_is_bit_identical_to_serial_stepping():
    from mujoco import rollout

    s = load_scene(os.path.join(SCENES, "powertrain_idle.xml"), excitation="idle")
    m = s.model
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    x0 = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, s.data, x0, spec)
    nstep = 150
    ctrl = np.tile(s.data.ctrl, (nstep, 1))
    d = copy.copy(s.data)
    serial = []
    for _ in range(nstep):
        mujoco.mj_step(m, d)
        st = np.empty_like(x0)
        mujoco.mj_getState(m, d, st, spec)
        serial.append(st)
    serial = np.array(serial)
    one, _ = rollout.rollout(m, mujoco.MjData(m), np.stack([x0, x0]), ctrl[None].repeat(2, 0), nstep=nstep)
    two, _ = rollout.rollout(m, [mujoco.MjData(m), mujoco.MjData(m)], np.stack([x0, x0]), ctrl[None].repeat(2, 0),
                             nstep=nstep)
    for states in (one, two):
        np.testing.assert_array_equal(states[0], serial)
        np.testing.assert_array_equal(states[1], serial)


def test_a_plain_model_with_its_own_user_actuator_and_callback_keeps_its_behaviour():
    """Nothing of hdm-mj is global: a user's dyntype="user" actuator sees only the user's callback."""
    s = load_scene(os.path.join(SCENES, "quarter_powertrain.xml"), excitation="road")
    before = s.simulate(0.02)
    xml = ('<mujoco><worldbody><body><joint name="j" type="slide"/><geom size=".1" mass="1"/></body></worldbody>'
           '<actuator><general joint="j" dyntype="user" actdim="1" gainprm="1"/></actuator></mujoco>')
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    mujoco.set_mjcb_act_dyn(lambda m_, d_, i: 2.5 - d_.act[0])
    try:
        for _ in range(10):
            mujoco.mj_step(m, d)
        h = m.opt.timestep  # Euler on act' = 2.5 - act from 0
        assert d.act[0] == pytest.approx(2.5 * (1 - (1 - h) ** 10), rel=1e-12)
        s.select_excitation("road")
        after = s.simulate(0.02)
    finally:
        mujoco.set_mjcb_act_dyn(None)
    np.testing.assert_array_equal(before.mounts["mount"]["force"], after.mounts["mount"]["force"])


def test_a_run_keeps_its_mount_forces_while_another_thread_loads_scenes():
    s = load_scene(os.path.join(SCENES, "quarter_powertrain.xml"), excitation="road")
    reference = s.simulate(0.3).mounts["mount"]["force"]
    s.select_excitation("road")
    stop = threading.Event()
    loads = []

    def load_repeatedly():
        while not stop.is_set():
            loads.append(load_scene(os.path.join(DATA, "quarter_lumped.xml")))

    t = threading.Thread(target=load_repeatedly)
    t.start()
    try:
        got = s.simulate(0.3).mounts["mount"]["force"]
    finally:
        stop.set()
        t.join()
    assert loads  # the other thread compiled scenes meanwhile
    np.testing.assert_array_equal(got, reference)


def test_one_kernel_evaluation_per_rk4_stage():
    s = load_scene(os.path.join(SCENES, "quarter_powertrain.xml"), excitation="road")
    m, d = s.model, s.data
    b = s.mounts[0]
    blk = instance_block(d, b.instance, b.plugin)
    n0 = int(blk.header["evaluations"])
    for _ in range(25):
        mujoco.mj_step(m, d)
    assert int(blk.header["evaluations"]) - n0 == 4 * 25


def test_reset_restores_the_config_and_copies_carry_the_overrides():
    s = load_scene(os.path.join(SCENES, "quarter_powertrain.xml"))
    m = s.model
    d = mujoco.MjData(m)
    drive = s.drives["shaker"]
    drive.params(d)["frequency"] = 7.0
    d2 = copy.copy(d)
    assert drive.params(d2)["frequency"] == 7.0
    mujoco.mj_resetData(m, d)
    assert drive.params(d)["frequency"] == 12.0  # the file's config


def test_released_kinds_are_forgotten_and_reloading_rebuilds_nothing(tmp_path):
    import gc

    base = open(os.path.join(DATA, "lumped_notes.toml")).read()
    xml = open(os.path.join(DATA, "quarter_lumped.xml")).read()
    for k in range(3):
        (tmp_path / f"m{k}.toml").write_text(base.replace('name = "lumped_notes"', f'name = "m{k}"'))
        (tmp_path / f"s{k}.xml").write_text(xml.replace("lumped_notes.toml", f"m{k}.toml"))
    first = load_scene(tmp_path / "s0.xml")
    kind = next(k for k in kinds.live_kinds() if str(tmp_path / "m0.toml") in k.key)
    again = load_scene(tmp_path / "s0.xml")
    assert next(k for k in kinds.live_kinds() if str(tmp_path / "m0.toml") in k.key) is kind  # nothing rebuilt
    assert kind.live > 0
    scenes = [load_scene(tmp_path / f"s{k}.xml") for k in (1, 2)]
    del first, again, scenes
    gc.collect()
    assert kind.live == 0
    kinds.release_unused(keep=0)
    assert all(str(tmp_path) not in str(k.key) for k in kinds.live_kinds())


def test_fast_and_reference_paths_agree_over_a_scene_run():
    fast = load_scene(os.path.join(SCENES, "quarter_powertrain.xml"), excitation="road", eval_path="fast")
    slow = load_scene(os.path.join(SCENES, "quarter_powertrain.xml"), excitation="road", eval_path="python")
    a, b = fast.simulate(0.06), slow.simulate(0.06)
    for key in ("force", "deflection", "p_upper", "track_flow"):
        x, y = a.mounts["mount"][key], b.mounts["mount"][key]
        assert np.max(np.abs(x - y)) <= 1e-12 * np.max(np.abs(y)) + 1e-300, key
    np.testing.assert_allclose(fast.data.act, slow.data.act, rtol=1e-12, atol=1e-300)


def test_the_layout_check_accepts_the_real_structs_and_refuses_others():
    """The check reads the raw structs at the introspected offsets; given the structs of another
    model and data (the bindings' private addresses, here only to aim it), it must refuse."""
    from hdm_mj.mj.layout import LayoutError, check_layout

    layout = registration().layout
    xml = "<mujoco><worldbody><body><joint name='j'/><geom size='.1'/></body></worldbody><actuator><motor joint='j'/></actuator></mujoco>"
    m1, m2 = mujoco.MjModel.from_xml_string(xml), mujoco.MjModel.from_xml_string(xml)
    d1, d2 = mujoco.MjData(m1), mujoco.MjData(m2)
    check_layout(layout, m1, d1, m1._address, d1._address)
    with pytest.raises(LayoutError, match="mjModel"):
        check_layout(layout, m1, d1, m2._address, d1._address)
    with pytest.raises(LayoutError, match="mjData"):
        check_layout(layout, m1, d1, m1._address, d2._address)


_BROKEN = """
import sys, warnings, numpy as np
from mujoco.introspect import structs, ast_nodes
fields = structs.STRUCTS["mjData"].fields
i = [f.name for f in fields].index("qvel")
structs.STRUCTS["mjData"].fields = fields[:i] + fields[i + 1:]  # the introspection disagrees with the library
with warnings.catch_warnings(record=True) as w:
    warnings.simplefilter("always")
    import hdm_mj.mj as M
print("PATH", M.registration().path, len([x for x in w if "layout check failed" in str(x.message)]))
s = M.load_scene(sys.argv[1], excitation="road")
np.save(sys.argv[2], s.simulate(0.02).mounts["mount"]["force"])
"""


def test_a_failed_layout_check_falls_back_to_the_reference_path_with_one_warning(tmp_path):
    out = tmp_path / "f.npy"
    r = subprocess.run([sys.executable, "-c", _BROKEN, os.path.join(SCENES, "quarter_powertrain.xml"), str(out)],
                       capture_output=True, text=True, cwd=ROOT, env={**os.environ, "PYTHONPATH": ROOT}, timeout=600)
    assert r.returncode == 0, r.stderr
    assert "PATH reference 1" in r.stdout
    ref = load_scene(os.path.join(SCENES, "quarter_powertrain.xml"), excitation="road").simulate(0.02)
    np.testing.assert_allclose(np.load(out), ref.mounts["mount"]["force"], rtol=1e-12)


def test_the_reference_path_gives_no_force_to_data_it_cannot_read_and_says_so(caplog):
    m = compile_model(os.path.join(SCENES, "quarter_powertrain.xml"), eval_path="python")
    d = mujoco.MjData(m)  # not make_data: the reference path cannot find its Python object
    with caplog.at_level("WARNING", logger="hdm_mj.mj"):
        from hdm_mj.mj.plugin import rearm_reference_warning

        rearm_reference_warning()
        mujoco.mj_forward(m, d)
    assert d.actuator_force[2] == 0.0 and "gets no mount forces" in caplog.text
    d2 = make_data(m)
    mujoco.mj_resetDataKeyframe(m, d2, 0)
    mujoco.mj_forward(m, d2)
    assert d2.actuator_force[2] < -700  # the static load
