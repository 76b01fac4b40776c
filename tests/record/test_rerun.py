"""Rerun recordings: values read back equal the simulation's arrays (the HDM run and its rubber
equivalent in one file); the layout gives each mount its panels and no panel to tiny signals; the
real viewer draws the per-mount panels."""

import glob
import os
import shutil
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

from hdm_mj.cli import main
from tests.mj.conftest import SCENES

RERUN = os.path.join(os.path.dirname(sys.executable), "rerun")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim")
    from hdm_mj.mj import load_scene

    assert main(["simulate", os.path.join(SCENES, "powertrain_idle.xml"), "--duration", "0.3", "--excitation", "idle",
                 "--compare-rubber", "--out", str(out)]) == 0
    # the same run again, to compare against the arrays (the run is deterministic)
    scene = load_scene(os.path.join(SCENES, "powertrain_idle.xml"), excitation="idle")
    res = scene.simulate(0.3)
    return out, res, scene


def _series(path, entity):
    from rerun.chunk import RrdReader

    steps, times, vals = [], [], []
    for c in RrdReader(path).stream().filter(content=entity, is_static=False, components="Scalars:scalars"):
        rb = c.to_record_batch()
        steps.append(np.asarray(rb.column("step").to_pylist()))
        times.append(np.asarray(rb.column("sim_time").cast("int64").to_pylist()))
        vals.append(np.array(rb.column("Scalars:scalars").to_pylist(), dtype=float))
    order = np.argsort(np.concatenate(steps))
    return np.concatenate(steps)[order], np.concatenate(times)[order], np.concatenate(vals)[order]


def test_logged_values_equal_the_simulation_arrays(run):
    out, res, scene = run
    path = str(out / "run.rrd")
    from hdm_mj.record.rerun import recording_strides

    stride = recording_strides(scene.model.opt.timestep)[1]
    rec = res.mounts["m1_hdm"]
    steps, t_ns, force = _series(path, "/mount/m1_hdm/force")
    expected_steps = np.arange(len(res.time))[::stride]
    np.testing.assert_array_equal(steps, expected_steps)
    np.testing.assert_array_equal(t_ns, np.round(res.time[::stride] * 1e9).astype(np.int64))
    np.testing.assert_array_equal(force[:, 0], rec["force"][::stride])
    _, _, p = _series(path, "/mount/m1_hdm/pressure")
    np.testing.assert_allclose(p, np.column_stack([rec["p_upper"], rec["p_lower"]])[::stride] / 1e3, rtol=1e-15)
    _, _, q = _series(path, "/mount/m1_hdm/track_flow")
    np.testing.assert_allclose(q[:, 0], rec["track_flow"][::stride] * 1e6, rtol=1e-15)
    _, _, d = _series(path, "/mount/m1_hdm/deflection")
    np.testing.assert_allclose(d[:, 0], rec["deflection"][::stride] * 1e3, rtol=1e-15)
    _, _, torque = _series(path, "/excitation/crank_torque/signal")
    np.testing.assert_array_equal(torque[:, 0], res.actuators["crank_torque"]["force"][::stride])


def test_the_rubber_run_is_in_the_same_recording_under_its_prefix(run):
    """Reference: the rubber-equivalent scene run again here (deterministic), its m1 stand-in's force
    and the transmitted base force of a mount in vehicle axes."""
    from hdm_mj.pms import rubber_equivalent
    from hdm_mj.record.rerun import recording_strides

    out, _, scene = run
    rubber = rubber_equivalent(scene)
    rubber.reset()
    res = rubber.simulate(0.3)
    stride = recording_strides(scene.model.opt.timestep)[1]
    path = str(out / "run.rrd")
    _, _, force = _series(path, "/rubber/mount/m1_hdm/force")
    np.testing.assert_array_equal(force[:, 0], res.actuators["m1_hdm"]["force"][::stride])
    _, _, base = _series(path, "/rubber/base_force/m2_top")
    np.testing.assert_array_equal(base, res.site_forces["m2_top"][::stride])
    assert (out / "compare_rubber.png").read_bytes()[:4] == b"\x89PNG"


def test_loops_cg_and_torque_roll_axis_are_recorded(run):
    from rerun.chunk import RrdReader

    out, _, _ = run
    reader = RrdReader(str(out / "run.rrd"))
    for entity in ("/loops/m1_hdm", "/rubber/loops/m1_hdm"):
        assert list(reader.stream().filter(content=entity, is_static=False).to_chunks()), entity
    for entity in ("/world/powertrain/cg", "/world/powertrain/torque_roll_axis"):
        assert list(reader.stream().filter(content=entity, is_static=True).to_chunks()), entity


def test_the_torque_roll_axis_drawn_is_the_modal_analysis_one(idle_scene):
    """Reference: the README's TRA of the bundled layout (from hdm_mj.pms.modal_analysis)."""
    from hdm_mj.workflows.scene import recording_layout

    lay = recording_layout(idle_scene, compare_rubber=True)
    assert lay.body == "powertrain" and lay.runs == {"": "HDM", "rubber": "rubber"}
    np.testing.assert_allclose(np.abs(lay.tra), [0.9445, 0.3279, 0.0191], atol=1e-4)
    assert lay.sites["m1_top"] == ["m1_hdm", "m1_x", "m1_y"] and lay.axis["m1_hdm"] == "z"


def test_each_mount_gets_its_panels_and_tiny_signals_none(tmp_path):
    """A drive moving 1e-9 m (the idle scene's base: 1e-6 mm) and a mount direction carrying 1e-6 of
    the largest force get no panel; both runs of a comparison share each mount's panels."""
    from hdm_mj.record.rerun import RecordingLayout, SimulationRecording
    from tests.record.synthetic import simulation_result

    res = simulation_result()
    n = len(res.time)
    wave = np.sin(60 * np.pi * res.time)
    res.actuators = {"shaker": {"length": 1e-9 * wave, "velocity": np.zeros(n), "force": np.zeros(n)},
                     "m2_z": {"length": 1e-4 * wave, "velocity": np.zeros(n), "force": 300 + 50 * wave},
                     "m2_x": {"length": 1e-10 * wave, "velocity": np.zeros(n), "force": 5e-5 * wave}}
    res.roles = {"shaker": "drive", "m2_z": "rubber", "m2_x": "rubber", "m1_hdm": "hdm"}
    res.site_forces = {"m1_top": np.column_stack([wave, wave, 600 + 20 * wave]),
                       "m2_top": np.column_stack([wave, wave, 300 + 50 * wave])}
    lay = RecordingLayout(sites={"m1_top": ["m1_hdm"], "m2_top": ["m2_x", "m2_z"]}, axis={"m2_x": "x"},
                          runs={"": "HDM", "rubber": "rubber"})
    rec = SimulationRecording(tmp_path / "r.rrd", layout=lay)
    rec.append(res)
    rubber = simulation_result()
    rubber.mounts, rubber.actuators = {}, {"m1_hdm": {"length": res.mounts["m1_hdm"]["deflection"], "velocity": np.zeros(n),
                                                     "force": res.mounts["m1_hdm"]["force"] * 0.5}}
    rubber.roles, rubber.site_forces = {"m1_hdm": "rubber"}, res.site_forces
    rec.append(rubber, prefix="rubber")
    panels = rec.panels()
    assert rec.tiny() >= {"excitation/shaker/position", "mount/m2_x/force"}
    assert [t for t, _ in panels["mounts"]] == ["m1_top: mount forces, local axes [N]", "m2_top: mount forces, local axes [N]"]
    assert panels["mounts"][0][1] == ["/mount/m1_hdm/force", "/rubber/mount/m1_hdm/force"]
    assert panels["mounts"][1][1] == ["/mount/m2_z/force"]
    assert "/rubber/base_force/m2_top" in panels["base"][1][1]
    assert not any("Base motion" in t for t, _ in panels["more"])
    rec.close()
    assert subprocess.run([RERUN, "rrd", "verify", str(tmp_path / "r.rrd")], capture_output=True).returncode == 0


def test_recording_has_blueprint_geometry_and_metadata(run):
    from rerun.chunk import RrdReader

    out, _, _ = run
    reader = RrdReader(str(out / "run.rrd"))
    assert len(list(reader.blueprints())) >= 1
    static = list(reader.stream().filter(content="/world/**", is_static=True).to_chunks())
    assert static  # geoms logged once
    poses = list(reader.stream().filter(content="/world/powertrain", is_static=False).to_chunks())
    assert poses
    meta = list(reader.stream().filter(content="/meta", is_static=True).to_chunks())
    text = str(meta[0].to_record_batch().to_pylist())
    for key in ("scene", "mounts", "wang2005", "mujoco", "rerun_sdk", "run_id"):
        assert key in text


def test_rrd_verify_passes(run):
    out, _, _ = run
    r = subprocess.run([RERUN, "rrd", "verify", str(out / "run.rrd")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr


def test_run_ids_are_unique(tmp_path):
    from hdm_mj.record.rerun import new_run_id

    assert len({new_run_id() for _ in range(100)}) == 100


def _vulkan_software_renderer() -> bool:
    return bool(glob.glob("/usr/share/vulkan/icd.d/lvp_icd*.json"))


@pytest.mark.skipif(not _vulkan_software_renderer(), reason="Mesa's Vulkan software renderer (Debian mesa-vulkan-drivers) "
                    "is not installed; .ci/run installs it")
def test_the_real_viewer_draws_the_time_series(run, tmp_path):
    from PIL import Image
    from rerun.experimental import ViewerClient

    out, _, _ = run
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    viewer = ViewerClient.spawn(headless=True, port=port, hide_welcome_screen=True, executable_path=RERUN)
    shot = tmp_path / "viewer.png"

    def measure():
        img = np.asarray(Image.open(shot).convert("RGB")).astype(float)
        h, w, _ = img.shape
        sat = img.max(axis=2) - img.min(axis=2)  # plotted lines are saturated, the background grey
        # the blueprint: the 3D view on the left quarter; right of it a row of per-mount panels (local
        # axes), a row of per-mount base forces (vehicle axes), then the tabs, above the timeline
        left, top, row = int(0.27 * w), int(0.06 * h), int(0.26 * h)
        third = (w - left) // 3
        mounts = [(sat[top:top + row, left + k * third:left + (k + 1) * third] > 80).mean() for k in range(3)]
        base = [(sat[top + row:top + 2 * row, left + k * third:left + (k + 1) * third] > 80).mean() for k in range(3)]
        view3d = img[top:int(0.75 * h), :int(0.24 * w)]
        return img.std(), min(mounts + base), view3d.std()

    try:
        viewer.open(str(out / "run.rrd"))
        viewer.set_time("sim_time", duration=0.25, play_state="paused")
        # the software renderer is slow on a loaded machine: give the views a few chances to draw
        for _ in range(5):
            time.sleep(2)
            viewer.save_screenshot(str(shot))
            overall, lines, view3d = measure()
            if lines > 0.005:
                break
    finally:
        viewer.quit()
    assert overall > 10  # not blank
    assert lines > 0.005, "a per-mount panel drew no lines"
    assert view3d > 5  # the 3D view drew the bodies
    keep = os.environ.get("HDM_MJ_ARTIFACTS")
    if keep:
        shutil.copy(shot, keep)


def test_harmonic_recording_holds_the_rig_histories(tmp_path, lumped_path):
    from hdm_mj.mount import load_model
    from hdm_mj.rig import dynamic_test

    assert main(["harmonic", lumped_path, "--freq", "12", "--amp", "1", "--preload", "800", "--out", str(tmp_path),
                 "--rerun"]) == 0
    d = dynamic_test(load_model(lumped_path), 12.0, 1e-3, 800.0)
    steps, t_ns, force = _series(str(tmp_path / "harmonic.rrd"), "/mount/lumped_notes/force")
    np.testing.assert_array_equal(steps, np.arange(len(d.t)))
    np.testing.assert_array_equal(force[:, 0], d.outputs["force"])
    assert subprocess.run([RERUN, "rrd", "verify", str(tmp_path / "harmonic.rrd")], capture_output=True).returncode == 0
    assert main(["harmonic", lumped_path, "--freq", "12", "--rerun"]) == 2  # needs --out


def test_series_are_named_by_mount_kind_not_all_hdm(tmp_path):
    """Rubber axes, drives and base forces were all labelled 'HDM ...' (the run's label) on a59f36f.
    Reference: the kinds given in the result's roles; the comparison run carries its own label."""
    from hdm_mj.record.rerun import RecordingLayout, SimulationRecording, read_recording
    from tests.record.synthetic import simulation_result

    res = simulation_result()
    n = len(res.time)
    wave = np.sin(60 * np.pi * res.time)
    res.actuators = {"m2_z": {"length": 1e-4 * wave, "velocity": np.zeros(n), "force": 300 + 50 * wave},
                     "shaker": {"length": 1e-4 * wave, "velocity": np.zeros(n), "force": np.zeros(n)}}
    res.roles = {"m2_z": "rubber", "shaker": "drive", "m1_hdm": "hdm"}
    res.site_forces = {"m2_top": np.column_stack([wave, wave, 300 + 50 * wave])}
    lay = RecordingLayout(sites={"m1_top": ["m1_hdm"], "m2_top": ["m2_z"]}, runs={"": "HDM", "rubber": "rubber"})
    rec = SimulationRecording(tmp_path / "r.rrd", layout=lay)
    rec.append(res)
    stand_in = simulation_result()
    stand_in.mounts, stand_in.roles = {}, {"m1_hdm": "rubber"}
    stand_in.actuators = {"m1_hdm": {"length": 1e-4 * wave, "velocity": np.zeros(n), "force": 600 + 10 * wave}}
    rec.append(stand_in, prefix="rubber")
    rec.close()
    names = {e: s.names for e, s in read_recording(tmp_path / "r.rrd").items()}
    assert names["/mount/m1_hdm/force"] == ["HDM m1_hdm force [N]"]
    assert names["/mount/m2_z/force"] == ["rubber m2_z force [N]"]
    assert names["/mount/m2_z/deflection"] == ["rubber m2_z deflection [mm]"]
    assert names["/excitation/shaker/position"] == ["drive shaker position [mm]"]
    assert names["/base_force/m2_top"] == ["m2_top Fx [N]", "m2_top Fy [N]", "m2_top Fz [N]"]
    assert names["/rubber/mount/m1_hdm/force"] == ["rubber run: rubber m1_hdm force [N]"]
    assert not any("HDM" in n for e, ns in names.items() if "m1_hdm" not in e for n in ns)


def test_read_recording_gives_back_what_the_recording_was_made_of(tmp_path):
    """The documented reader (rerun's own RrdReader underneath) returns, for a recording this test
    makes, the logged arrays in the recording's units (reference: the synthetic input, converted by
    hand: m -> mm, Pa -> kPa), the steps and the times; the data frame holds the same numbers."""
    from hdm_mj.errors import ParameterError
    from hdm_mj.record.rerun import read_recording, recording_dataframe, write_simulation_rrd
    from tests.record.synthetic import simulation_result

    res = simulation_result(duration=0.2, n=201)
    path = write_simulation_rrd(tmp_path / "r.rrd", res)
    got = read_recording(path, ["/mount/m1_hdm/force", "mount/m1_hdm/pressure", "/mount/m1_hdm/deflection"])
    m = res.mounts["m1_hdm"]
    np.testing.assert_array_equal(got["/mount/m1_hdm/force"].step, np.arange(201))
    np.testing.assert_allclose(got["/mount/m1_hdm/force"].time_s, res.time, atol=1e-9)
    np.testing.assert_array_equal(got["/mount/m1_hdm/force"].values[:, 0], m["force"])
    np.testing.assert_allclose(got["/mount/m1_hdm/deflection"].values[:, 0], m["deflection"] * 1e3, rtol=1e-15)
    np.testing.assert_allclose(got["/mount/m1_hdm/pressure"].values, np.column_stack([m["p_upper"], m["p_lower"]]) / 1e3,
                               rtol=1e-15)
    assert got["/mount/m1_hdm/pressure"].names == ["HDM m1_hdm upper [kPa]", "HDM m1_hdm lower [kPa]"]
    df = recording_dataframe(path, ["/mount/m1_hdm/force"])
    np.testing.assert_array_equal(df["/mount/m1_hdm/force:HDM m1_hdm force [N]"].to_numpy(), m["force"])
    np.testing.assert_allclose(df["sim_time_s"].to_numpy(), res.time, atol=1e-9)
    with pytest.raises(ParameterError, match="no time series /mount/nope/force"):
        read_recording(path, ["/mount/nope/force"])
    with pytest.raises(ParameterError, match="no such file"):
        read_recording(tmp_path / "missing.rrd")
