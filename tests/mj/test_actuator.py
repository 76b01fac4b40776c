"""The HDM actuator: two evaluation paths, integration order, state save/restore, bad input."""

import os

import mujoco
import numpy as np
import pytest

from hdm_mj.mj import SceneError, SimulationDiverged, load_scene
from tests.mj.conftest import DATA, ROOT, SCENES


def test_python_and_fast_paths_agree_over_a_scene_run():
    fast = load_scene(os.path.join(SCENES, "quarter_powertrain.xml"), excitation="road", eval_path="fast")
    slow = load_scene(os.path.join(SCENES, "quarter_powertrain.xml"), excitation="road", eval_path="python")
    a = fast.simulate(0.06)
    b = slow.simulate(0.06)
    for key in ("force", "deflection", "p_upper", "track_flow"):
        x, y = a.mounts["mount"][key], b.mounts["mount"][key]
        assert np.max(np.abs(x - y)) <= 1e-12 * np.max(np.abs(y)) + 1e-300, key
    np.testing.assert_allclose(fast.data.act, slow.data.act, rtol=1e-12, atol=1e-300)
    np.testing.assert_allclose(a.qpos, b.qpos, rtol=1e-12, atol=1e-15)


def test_act_is_integrated_at_fourth_order(lumped_scene_path):
    scene = load_scene(lumped_scene_path)
    m = scene.model
    finals = []
    for dt in (4e-4, 2e-4, 1e-4, 2.5e-5):
        m.opt.timestep = dt
        scene.reset()
        scene.simulate(0.2, check_every=10**9)
        finals.append(np.concatenate([scene.data.act / np.abs(scene.equilibrium_act).max(), scene.data.qpos / 1e-3]))
    ref = finals[-1]
    errs = [np.abs(f - ref).max() for f in finals[:-1]]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 3.6), (errs, orders)


def test_state_save_and_restore_reproduce_a_run_bit_for_bit(quarter_scene):
    scene = quarter_scene
    scene.select_excitation("road")
    scene.reset()
    m, d = scene.model, scene.data
    for _ in range(200):
        mujoco.mj_step(m, d)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, state, spec)
    first = scene.simulate(0.02)
    mujoco.mj_setState(m, d, state, spec)
    second = scene.simulate(0.02)
    np.testing.assert_array_equal(first.qpos, second.qpos)
    np.testing.assert_array_equal(first.mounts["mount"]["force"], second.mounts["mount"]["force"])
    scene.select_excitation(None)
    scene.reset()


def test_keyframe_reset_gives_the_equilibrium(quarter_scene):
    m = quarter_scene.model
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "equilibrium"))
    np.testing.assert_array_equal(d.act, quarter_scene.equilibrium_act)
    np.testing.assert_array_equal(d.qpos, quarter_scene.equilibrium_qpos)


def _scene(tmp_path, *, actdim=3, data="lumped_notes.toml", option='integrator="RK4" timestep="1e-3"', extra="",
           site="mount_top", actuator_name="mount", texts=None):
    mounts = os.path.join(ROOT, "mjcf", "mounts.xml")
    lumped = os.path.join(DATA, "lumped_notes.toml")
    if data == "lumped_notes.toml":
        data = lumped
    texts = texts if texts is not None else f'<text name="hdm:{actuator_name}" data="{data}"/>'
    xml = f"""<mujoco>
  <include file="{mounts}"/>
  <option {option} gravity="0 0 -9.81"/>
  <worldbody>
    <body name="base"><site name="mount_base"/><geom type="box" size=".1 .1 .01" pos="0 0 -.02"/></body>
    <body name="pt" pos="0 0 0.1">
      <joint name="pt_z" type="slide" axis="0 0 1"/>
      <geom type="box" size=".1 .1 .1" pos="0 0 .1" mass="81.5"/>
      <site name="mount_top" pos="0 0 -0.1"/>
    </body>
  </worldbody>
  <actuator>
    <general name="mount" class="hdm" site="{site}" refsite="mount_base" gear="0 0 -1 0 0 0" actdim="{actdim}" {extra}/>
  </actuator>
  <custom>{texts}</custom>
</mujoco>"""
    p = tmp_path / "scene.xml"
    p.write_text(xml)
    return p


def test_a_minimal_scene_loads(tmp_path):
    s = load_scene(_scene(tmp_path))
    assert s.mounts[0].preload == pytest.approx(81.5 * 9.81, rel=1e-9)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(data="no_such_mount"), "not a bundled parameter set"),
        (dict(actdim=8), "declares actdim=8 but mount 'lumped_notes' has 3 states"),
        (dict(site="nowhere"), "MuJoCo could not compile it"),
        (dict(texts='<text name="hdm:missing" data="wang2005"/>'), "names actuator 'missing'"),
        (dict(texts=""), "actuator 'mount' has user dynamics \\(class 'hdm'\\) but no parameter set"),
        (dict(option='integrator="Euler" timestep="1e-3"'), "set actearly=\"true\""),
        (dict(option='integrator="implicitfast" timestep="1e-3"'), "use RK4"),
        (dict(option='integrator="RK4" timestep="1e-3"', extra='actearly="true"'), "remove actearly"),
    ],
)
def test_bad_scenes_give_clear_errors(tmp_path, kwargs, message):
    with pytest.raises(SceneError, match=message) as err:
        load_scene(_scene(tmp_path, **kwargs))
    assert "scene.xml" in str(err.value)


def test_euler_with_actearly_is_accepted(tmp_path):
    s = load_scene(_scene(tmp_path, option='integrator="Euler" timestep="1e-4"', extra='actearly="true"'))
    s.simulate(0.01)


def test_a_diverging_scene_stops_with_step_mount_and_cause(tmp_path):
    s = load_scene(_scene(tmp_path, option='integrator="RK4" timestep="0.2"'))
    s.data.qvel[:] = 0.5  # kick it; at 0.2 s per step the track mode explodes
    with pytest.raises(SimulationDiverged, match=r"at step \d+ .*HDM 'mount'.*timestep 0.2 s too large"):
        s.simulate(50.0)


def test_missing_scene_file():
    with pytest.raises(SceneError, match="no such file"):
        load_scene("nope.xml")


def test_mujoco_rollout_sees_the_fluid_states(quarter_scene):
    from mujoco import rollout

    s = quarter_scene
    s.select_excitation("road")
    s.reset()
    m = s.model
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    x0 = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, s.data, x0, spec)
    states, _ = rollout.rollout(m, mujoco.MjData(m), x0[None], nstep=100)
    s.simulate(100 * m.opt.timestep)
    a = 1 + m.nq + m.nv
    np.testing.assert_array_equal(states[0, -1, a:a + m.na], s.data.act)
    np.testing.assert_array_equal(states[0, -1, 1:1 + m.nq], s.data.qpos)
    s.select_excitation(None)
    s.reset()


def test_simulate_cli_writes_mounts_csv(tmp_path, capsys):
    from hdm_mj.cli import main

    rc = main(["simulate", os.path.join(SCENES, "powertrain_idle.xml"), "--duration", "0.05", "--excitation", "idle",
               "--out", str(tmp_path)])
    assert rc == 0
    lines = (tmp_path / "mounts.csv").read_text().splitlines()
    header = lines[0].split(",")
    for col in ("t_s", "m1_hdm_deflection_mm", "m1_hdm_velocity_mm_per_s", "m1_hdm_force_N", "m1_hdm_p_upper_kPa",
                "m1_hdm_p_lower_kPa", "m1_hdm_track_flow_cm3_per_s", "m2_z_force_N"):
        assert col in header
    assert len(lines) == 1 + 251  # 0.05 s at 0.2 ms, both ends
    row = dict(zip(header, map(float, lines[1].split(","))))
    assert 0 < row["m1_hdm_force_N"] < 1400 and 0 < row["m1_hdm_deflection_mm"] < 10
    assert main(["simulate", os.path.join(SCENES, "powertrain_idle.xml"), "--duration", "0.01", "--excitation", "x"]) == 2
    assert "no excitation 'x'" in capsys.readouterr().err


def test_rubber_declarations_set_the_rates_of_their_axis_actuators(idle_scene):
    m = idle_scene.model
    i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "m2_y")
    assert m.actuator_biasprm[i, 1] == pytest.approx(-61e3)
    assert set(idle_scene.rubber_mounts) == {"m1", "m2", "m3"}
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "m1_z") < 0  # m1's axial direction is the HDM


def test_bad_rubber_declarations(tmp_path):
    rubber = tmp_path / "r.toml"
    rubber.write_text('kind = "rubber"\n[rates]\nx = "91 N/mm"\nz = "10 N/mm"\n')
    xml = f"""<mujoco>
  <include file="{os.path.join(ROOT, 'mjcf', 'mounts.xml')}"/>
  <worldbody>
    <body name="base"><site name="b"/><geom type="box" size=".1 .1 .01" pos="0 0 -.02"/></body>
    <body name="pt"><joint name="z" type="slide" axis="0 0 1"/><geom type="box" size=".1 .1 .1" mass="10"/><site name="t"/></body>
  </worldbody>
  <actuator><general name="m_z" class="rubber_mount" site="t" refsite="b" gear="0 0 1 0 0 0"/></actuator>
  <custom>TEXT</custom>
</mujoco>"""
    p = tmp_path / "s.xml"
    p.write_text(xml.replace("TEXT", f'<text name="rubber:m" data="{rubber}"/>'))
    with pytest.raises(SceneError, match="gives a rate along x but the scene has no actuator 'm_x'"):
        load_scene(p)
    p.write_text(xml.replace("TEXT", ""))
    with pytest.raises(SceneError, match="rubber actuator 'm_z' has no rate"):
        load_scene(p)
    p.write_text(xml.replace("TEXT", '<text name="rubber:m" data="wang2005"/>'))
    with pytest.raises(SceneError, match="is not a rubber mount"):
        load_scene(p)


def test_transition_fd_sees_the_fluid_states(lumped_scene_path):
    """mjd_transitionFD refuses RK4; on an Euler + actearly copy its A holds the act states."""
    s = load_scene(lumped_scene_path)
    m = s.model
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
    m.actuator_actearly[:] = 1
    d = mujoco.MjData(m)
    d.qpos[:], d.act[:] = s.equilibrium_qpos, s.equilibrium_act
    mujoco.mj_forward(m, d)
    n = 2 * m.nv + m.na
    A = np.zeros((n, n))
    mujoco.mjd_transitionFD(m, d, 1e-8, 1, A, None, None, None)
    fluid = A[2 * m.nv:, 2 * m.nv:]
    assert np.abs(fluid - np.eye(m.na)).max() > 1e-6  # the fluid states evolve, coupled to the motion
    assert np.abs(A[2 * m.nv:, :2 * m.nv]).max() > 0


def test_simulate_compares_with_rubber(capsys):
    from hdm_mj.cli import main

    assert main(["simulate", os.path.join(SCENES, "quarter_powertrain.xml"), "--duration", "0.2", "--excitation", "road",
                 "--compare-rubber"]) == 0
    out = capsys.readouterr().out
    assert "rubber mounts of equal static rate" in out and "mount_top" in out and "ratio" in out
