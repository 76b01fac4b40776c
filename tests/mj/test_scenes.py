"""MuJoCo scenes: the rig against the stand-alone rig, transmissibility, the 6-DOF powertrain."""

import mujoco
import numpy as np
import pytest

from hdm_mj.mj.rigtest import scene_dynamic_test, scene_static_test
from hdm_mj.mj.transmissibility import transmissibility_linear, transmissibility_time
from hdm_mj.rig import dynamic_test, static_test


@pytest.mark.parametrize("freq", [7.0, 10.0, 16.0, 50.0])
def test_rig_scene_reproduces_the_standalone_complex_stiffness(rig_scene, wang, freq):
    got = scene_dynamic_test(rig_scene, freq, 1e-3, 800.0).K
    ref = dynamic_test(wang, freq, 1e-3, 800.0).K
    assert abs(got - ref) / abs(ref) < 1e-3


def test_rig_scene_static_test_matches_the_standalone_rig(rig_scene, wang):
    _, _, k = scene_static_test(rig_scene)
    assert k == pytest.approx(static_test(wang).stiffness, rel=1e-3)


@pytest.mark.parametrize("freq", [4.0, 7.0, 10.0, 15.0, 30.0])
def test_quarter_powertrain_transmissibility_matches_the_linearised_closed_form(quarter_scene, freq):
    b = quarter_scene.mounts[0]
    assert b.preload == pytest.approx(800.0, rel=1e-6)  # the mass was chosen for the rated preload
    mass = float(quarter_scene.model.body_subtreemass[mujoco.mj_name2id(quarter_scene.model, mujoco.mjtObj.mjOBJ_BODY, "powertrain")])
    T = transmissibility_time(quarter_scene, freq, 1e-6)  # 1 um: the minor track losses stay negligible
    TL = transmissibility_linear(b.model, mass, b.preload, [freq])[0]
    assert abs(T - TL) / abs(TL) < 0.01


def _qacc_free(scene):
    m = scene.model
    d = mujoco.MjData(m)
    d.qpos[:] = scene.equilibrium_qpos
    d.act[:] = scene.equilibrium_act
    mujoco.mj_forward(m, d)
    driven = set(scene._driven_dofs())
    return d, np.array([d.qacc[k] for k in range(m.nv) if k not in driven])


@pytest.mark.parametrize("fixture", ["quarter_scene", "idle_scene"])
def test_scenes_start_at_static_equilibrium_with_the_fluid_at_rest(request, fixture):
    scene = request.getfixturevalue(fixture)
    d, qacc = _qacc_free(scene)
    assert np.abs(qacc).max() < 1e-8
    for b in scene.mounts:
        np.testing.assert_allclose(d.act_dot[b.act_adr:b.act_adr + b.n_states], 0.0, atol=1e-12)
        assert 0 < b.preload < 1400
    k = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_KEY, "equilibrium")
    np.testing.assert_array_equal(scene.model.key_qpos[k], scene.equilibrium_qpos)  # stored as the keyframe
    np.testing.assert_array_equal(scene.model.key_act[k], scene.equilibrium_act)


def test_idle_scene_loads_its_excitations_and_responds(idle_scene):
    assert set(idle_scene.excitations) == {"idle", "road", "tipin"}
    idle_scene.reset()
    res = idle_scene.simulate(0.4)
    dt = res.time[1] - res.time[0]
    roll_acc = np.diff(res.qpos[:, 3], 2) / dt**2  # the start-up transient of the 5-20 Hz modes is weak here
    late = res.time[1:-1] > 0.2
    spec = np.abs(np.fft.rfft(roll_acc[late] - roll_acc[late].mean()))
    freqs = np.fft.rfftfreq(late.sum(), dt)
    assert freqs[np.argmax(spec)] == pytest.approx(30.0, abs=3.0)  # the second-order idle pulsation
    rec = res.mounts["m1_hdm"]
    assert np.all(np.isfinite(rec["p_upper"])) and np.ptp(rec["force"]) > 1.0


@pytest.mark.parametrize("excitation", ["road", "tipin"])
def test_idle_scene_other_excitations(excitation):
    from hdm_mj.mj import load_scene
    from tests.mj.conftest import SCENES

    s = load_scene(f"{SCENES}/powertrain_idle.xml", excitation=excitation)
    res = s.simulate(0.3, record_every=5)
    if excitation == "road":
        assert np.ptp(res.actuators["shaker"]["length"]) == pytest.approx(2 * 5e-4 * (1 - np.cos(2 * np.pi * 12 * 0.3)) / 2, rel=0.5)
        assert np.ptp(res.qpos[:, 2]) > 1e-4
    else:
        before = res.time < 0.1
        assert np.ptp(res.qpos[before, 3]) < 1e-9  # nothing happens before the step
        assert np.ptp(res.qpos[~before, 3]) > 1e-4
