"""A user's own powertrain (issue 24, item 10): a 180 kg engine on a free joint, inclined mounts, an
HDM of one's own. Forces and torques on any body, the rules MuJoCo cannot know (zero deflection
at the design pose, a timestep for the mounts' fastest poles), plugin errors said once and carried
in the exception, `equilibrium` printing every mount's load and the body's motion, `actdim` up front."""

import logging
import math
import os

import mujoco
import numpy as np
import pytest

from hdm_mj.cli import main
from hdm_mj.mj import SceneError, compile_model, load_scene
from tests.mj.conftest import DATA

LUMPED = os.path.join(DATA, "lumped_notes.toml")
RUBBER = os.path.join(os.path.dirname(DATA), "..", "scenes", "mounts", "example_m2.toml")
MASS, INERTIA = 180.0, (9.0, 4.0, 8.0)


def _own(tmp_path, *, force='site="crank" gear="0 0 0 1 0 0"', amplitude="100 N*m", timestep="1e-3",
         left_top='pos="0 0.4 0.2" euler="20 0 0"', right_ref="r_base", gravity="0 0 -9.81", name="own.xml"):
    """The engine: free joint, an HDM (lumped, 3 states) inclined 20 deg about x, two rubber mounts
    (one inclined 15 deg about y); a crank torque source on a site at the CG (``force=None``: none,
    the scene then also loads on a59f36f, so that each test fails there for its own defect)."""
    source = f"""<plugin plugin="hdm_mj.force"><instance name="crank"><config key="amplitude" value="{amplitude}"/>
      <config key="frequency" value="0"/></instance></plugin>""" if force else ""
    crank = f'<plugin name="crank" plugin="hdm_mj.force" instance="crank" {force}/>' if force else ""
    keys = '<key name="crank" ctrl="1 0 0 0 0 0 0 0"/>' if force else ""
    xml = f"""<mujoco model="own">
  <option integrator="RK4" timestep="{timestep}" gravity="{gravity}"/>
  <extension>
    {source}
    <plugin plugin="hdm_mj.hydromount"><instance name="left"><config key="mount" value="{LUMPED}"/>
      <config key="refsite" value="l_base"/></instance></plugin>
    <plugin plugin="hdm_mj.rubber">
      <instance name="right"><config key="mount" value="{RUBBER}"/><config key="refsite" value="{right_ref}"/></instance>
      <instance name="rear"><config key="mount" value="{RUBBER}"/><config key="refsite" value="b_base"/></instance>
    </plugin>
  </extension>
  <worldbody>
    <site name="l_base" pos="0 0.4 0.2" euler="20 0 0"/>
    <site name="r_base" pos="0.4 -0.1 -0.17" euler="0 15 0"/>
    <site name="b_base" pos="-0.2 -0.45 -0.07"/>
    <body name="engine">
      <freejoint name="free"/>
      <inertial pos="0 0 0" mass="{MASS}" diaginertia="{' '.join(map(str, INERTIA))}"/>
      <site name="crank" pos="0 0 0"/>
      <site name="offset" pos="0 0.5 0"/>
      <site name="l_top" {left_top}/>
      <site name="r_top" pos="0.4 -0.1 -0.17" euler="0 15 0"/>
      <site name="b_top" pos="-0.2 -0.45 -0.07"/>
    </body>
  </worldbody>
  <actuator>
    {crank}
    <plugin name="left" plugin="hdm_mj.hydromount" instance="left" site="l_top" gear="0 0 -1 0 0 0" actdim="3"/>
    <plugin name="r_x" plugin="hdm_mj.rubber" instance="right" site="r_top" gear="1 0 0 0 0 0"/>
    <plugin name="r_y" plugin="hdm_mj.rubber" instance="right" site="r_top" gear="0 1 0 0 0 0"/>
    <plugin name="r_z" plugin="hdm_mj.rubber" instance="right" site="r_top" gear="0 0 1 0 0 0"/>
    <plugin name="b_x" plugin="hdm_mj.rubber" instance="rear" site="b_top" gear="1 0 0 0 0 0"/>
    <plugin name="b_y" plugin="hdm_mj.rubber" instance="rear" site="b_top" gear="0 1 0 0 0 0"/>
    <plugin name="b_z" plugin="hdm_mj.rubber" instance="rear" site="b_top" gear="0 0 1 0 0 0"/>
  </actuator>
  <keyframe>{keys}</keyframe>
</mujoco>"""
    p = tmp_path / name
    p.write_text(xml)
    return p


def _accelerations(path):
    """qacc of the free body at the design pose, at rest, the source switched on; mounts unloaded
    (zero deflection and velocity), no gravity: only the source acts."""
    m = compile_model(path)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    d.time = 0.5
    mujoco.mj_forward(m, d)
    return d.qacc.copy()


@pytest.mark.parametrize("force, amplitude, expect", [
    # a torque about the site's x axis at the CG: Euler's equation at rest, alpha = T / I_xx
    ('site="crank" gear="0 0 0 1 0 0"', "100 N*m", np.array([0, 0, 0, 100 / INERTIA[0], 0, 0])),
    # a force along the site's z axis through the CG: a = F / m
    ('site="crank" gear="0 0 1 0 0 0"', "90 N", np.array([0, 0, 90 / MASS, 0, 0, 0])),
    # MuJoCo's own free-joint transmission: rotational DOFs about the body's axes
    ('joint="free" gear="0 0 0 0 0 1"', "40 N*m", np.array([0, 0, 0, 0, 0, 40 / INERTIA[2]])),
    # a force along z at 0.5 m along y: a = F / m and the moment r x F = (0.5 F, 0, 0) about x
    ('site="offset" gear="0 0 1 0 0 0"', "90 N", np.array([0, 0, 90 / MASS, 0.5 * 90 / INERTIA[0], 0, 0])),
])
def test_a_force_or_torque_acts_on_a_free_body(tmp_path, force, amplitude, expect):
    """a59f36f refused every force actuator not on a slide or hinge ('must be a slide or hinge joint').
    Reference: Newton-Euler for a body at rest with a diagonal inertia, by hand."""
    qacc = _accelerations(_own(tmp_path, force=force, amplitude=amplitude, gravity="0 0 0"))
    np.testing.assert_allclose(qacc, expect, rtol=1e-9, atol=1e-9)


def test_an_ambiguous_force_is_refused_by_name(tmp_path):
    from hdm_mj.mj import Scene, scene_spec

    where = "hdm_mj.force instance 'crank' \\(actuator 'crank'\\)"
    with pytest.raises(SceneError, match=f"{where}.*both force and torque components.*use two actuators"):
        load_scene(_own(tmp_path, force='site="crank" gear="0 0 1 1 0 0"'))
    spec = scene_spec(_own(tmp_path, name="refsite.xml"))  # MJCF refuses refsite on <plugin>; MjSpec takes it
    spec.actuator("crank").refsite = "l_base"
    with pytest.raises(SceneError, match=f"{where}.*a force acts at its site alone: remove refsite"):
        Scene.from_spec(spec, "refsite.xml")


def test_the_amplitude_unit_follows_the_gear(tmp_path):
    with pytest.raises(SceneError, match="'amplitude' = '100 N\\*m'.*like N"):
        load_scene(_own(tmp_path, force='site="crank" gear="0 0 1 0 0 0"', amplitude="100 N*m"))


@pytest.mark.parametrize("ref, message", [
    ("r_top", "config 'refsite' = 'r_top' is the actuator's own site"),
    ("offset", "site 'r_top' and refsite 'offset' are both on body 'engine'"),
])
def test_a_refsite_on_the_mounted_body_is_refused_by_name(tmp_path, ref, message):
    """a59f36f compiled it and reported a singular stiffness (the mount transmits nothing)."""
    with pytest.raises(SceneError, match=f"hdm_mj.rubber instance 'right' \\(actuator 'r_x'\\): {message}"):
        load_scene(_own(tmp_path, force=None, right_ref=ref))


def test_plugin_errors_are_carried_in_the_exception_and_said_once(tmp_path, caplog, capsys):
    """a59f36f logged the plugin's message and raised it too (printed twice on the terminal). Now
    compile_model and load_scene carry it alone; stock MuJoCo (whose exception says only 'init
    failed') still gets it once through the logger."""
    bad = _own(tmp_path, force='site="crank" gear="0 0 1 1 0 0"')
    with caplog.at_level(logging.ERROR, logger="hdm_mj.mj"):
        with pytest.raises(SceneError, match="both force and torque components"):
            compile_model(bad)
        with pytest.raises(SceneError, match="both force and torque components"):
            load_scene(bad)
        assert main(["equilibrium", str(bad)]) == 2
    assert not [r for r in caplog.records if r.name == "hdm_mj.mj"]
    assert capsys.readouterr().err.count("both force and torque components") == 1
    caplog.clear()
    with caplog.at_level(logging.ERROR, logger="hdm_mj.mj"):
        with pytest.raises(ValueError, match="plugin->init failed"):
            mujoco.MjModel.from_xml_path(str(bad))
    assert [r.getMessage() for r in caplog.records if "both force and torque" in r.getMessage()] and \
        len(caplog.records) == 1


def test_a_gap_between_a_mounts_sites_is_refused_with_the_rule(tmp_path):
    """a59f36f read a 12 mm gap as 12 mm of preloaded compression and loaded the scene silently.
    Reference: the gap written into the file (12 mm along the HDM site's z axis, inclined 20 deg)."""
    top = 'pos="0 0.4 0.2" euler="20 0 0"'
    gapped = _own(tmp_path, force=None, left_top=top.replace('0 0.4 0.2', f'0 {0.4 - 0.012 * math.sin(math.radians(20)):.9f} '
                                                               f'{0.2 + 0.012 * math.cos(math.radians(20)):.9f}'))
    for load in (load_scene, compile_model):
        with pytest.raises(SceneError) as err:
            load(gapped)
        msg = str(err.value)
        assert "mount 'left' (actuator 'left')" in msg and "site 'l_top' is 12.000 mm from its refsite 'l_base'" in msg
        assert "a mount's two sites coincide at the design pose" in msg


def test_a_timestep_too_large_for_the_mounts_fastest_pole_is_named_with_the_recommended_value(tmp_path, caplog):
    """a59f36f said nothing before the run. Reference: the lumped mount's poles -13.16 +- 93.44j 1/s
    (|p| = 94.36 1/s, time constant 10.6 ms: half of it 5.3 ms); the stability limit checked against
    RK4's amplification computed here."""
    with caplog.at_level(logging.WARNING, logger="hdm_mj.mj"):
        s = load_scene(_own(tmp_path, force=None, timestep="8e-3"))
    (a,) = s.timestep_advice
    assert abs(a.fastest_pole) == pytest.approx(math.hypot(13.15789474, 93.43649489), rel=1e-6)
    assert a.recommended == pytest.approx(5.2e-3)
    z = a.stability_limit * np.array([a.fastest_pole, a.fastest_pole.conjugate()])
    assert np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24).max() == pytest.approx(1.0, abs=1e-6)
    msgs = [r.getMessage() for r in caplog.records if "timestep" in r.getMessage()]
    assert len(msgs) == 1 and "HDM 'left'" in msgs[0] and 'Use timestep="0.0052" or less' in msgs[0]
    assert "the fluid states are then integrated inaccurately" in msgs[0]
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="hdm_mj.mj"):
        load_scene(_own(tmp_path, force=None, timestep="5e-2", name="coarse.xml"))
    assert any("stability limit" in r.getMessage() and "will diverge" in r.getMessage() for r in caplog.records)
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="hdm_mj.mj"):
        load_scene(_own(tmp_path, force=None, timestep="1e-3", name="fine.xml"))
    assert not [r for r in caplog.records if "timestep" in r.getMessage()]


def test_equilibrium_prints_every_mounts_load_and_the_free_bodys_motion(tmp_path, capsys):
    """a59f36f printed neither the free joint's motion nor the rubber mounts' loads. Reference: the
    mounts carry the engine's weight (m g, by hand), and the printed body motion is the solved qpos."""
    path = _own(tmp_path, force=None)
    assert main(["equilibrium", str(path)]) == 0
    out = capsys.readouterr().out
    s = load_scene(path)
    dz = (s.equilibrium.qpos[2] - s.model.qpos0[2]) * 1e3
    assert f"{dz:.4f} mm (world x, y, z)" in out and "rotated" in out
    rows = {ln.split()[0]: ln.split() for ln in out.splitlines() if ln.startswith("    ") and not ln.startswith("      ")}
    assert set(rows) == {"l_top", "r_top", "b_top", "total"}
    fz = sum(float(rows[k][3]) for k in ("l_top", "r_top", "b_top"))
    assert fz == pytest.approx(MASS * 9.81, abs=0.02) and float(rows["total"][3]) == pytest.approx(MASS * 9.81, abs=0.01)
    for name in ("HDM left", "rubber r_x (right, x)", "rubber b_z (rear, z)"):
        assert name in out
    assert out.count("deflection") == 7  # the HDM and six rubber axes


def test_graph_prints_the_actdim_a_scene_needs(capsys):
    """Reference: the mount's state count, and the scene of this file that declares it loads."""
    from hdm_mj.mount import load_model

    assert main(["graph", LUMPED]) == 0
    n = load_model(LUMPED).compiled.n_states
    assert f"MuJoCo: actdim = {n} " in capsys.readouterr().out and n == 3
