"""The HDM plugin's kernel: the network's own NRT-free form, the NRT form's bits, cached, and safe to fall back.

The reference is the NRT form of the network's kernels (laws compiled apart, NRT on:
``tests/network/test_kernel_form.py`` builds it), which the rig and the plugin ran before and
which their tests checked against closed forms and measured data. The plugin's kernel must give
the same bits wherever that form gives a number.
"""

import logging
import os
import subprocess
import sys

import numpy as np
import pytest

from hdm_mj.mj.kernel import KERNEL_OPTIONS, plugin_kernel
from hdm_mj.mount import load_model
from tests.mj.conftest import DATA, ROOT
from tests.network.test_kernel_form import nrt_form, probe_states, reciprocal_damper, spring, spring_that_allocates
from tests.network.test_kernel_form import small_network as _small

LUMPED = os.path.join(DATA, "lumped_notes.toml")


@pytest.mark.parametrize("spec", ["wang2005", "wang2005_free_decoupler", LUMPED])
def test_the_plugin_kernel_is_the_networks_and_gives_the_nrt_forms_bits(spec):
    model = load_model(spec)
    c = model.compiled
    served = plugin_kernel(c)
    assert served.fallback is None and served.options == KERNEL_OPTIONS
    assert served.kernel is c.njit().kernel  # one home: the network's cache entry
    rig = nrt_form(c).kernel
    p = c.parameters
    rng = np.random.default_rng(11)
    for x, u in probe_states(model, rng):
        want_dx, want_y = np.zeros(c.n_states), np.zeros(len(c.outputs))
        got_dx, got_y = np.full(c.n_states, np.nan), np.full(len(c.outputs), np.nan)
        rig(0.0, x, u, want_dx, want_y, p)
        served.kernel(0.0, x, u, got_dx, got_y, p)
        np.testing.assert_array_equal(got_dx, want_dx)
        np.testing.assert_array_equal(got_y, want_y)


def test_one_plugin_kernel_per_model_and_the_stage_calls_the_compiled_signature():
    """A stage calling the kernel with other argument types would compile it again on every
    process start (seconds): after a scene is loaded and stepped the kernel has the one overload."""
    import mujoco

    from hdm_mj.mj import load_scene
    from tests.mj.conftest import SCENES

    c = load_model("wang2005").compiled
    assert plugin_kernel(c) is plugin_kernel(c)
    s = load_scene(os.path.join(SCENES, "quarter_powertrain.xml"))
    mujoco.mj_step(s.model, s.data)
    assert len(plugin_kernel(c).kernel.overloads) == 1


def test_a_division_by_zero_gives_inf_not_an_exception():
    """A MuJoCo callback cannot raise: the non-finite value must reach the state (where the
    divergence checks see it); the Python path (the plugin's reference path) raises instead."""
    c = _small(spring, reciprocal_damper)
    served = plugin_kernel(c)
    x, u = np.zeros(2), np.zeros(len(c.inputs))
    dx, y = np.zeros(2), np.zeros(2)
    served.kernel(0.0, x, u, dx, y, c.parameters)
    assert not np.all(np.isfinite(dx)) and not np.all(np.isfinite(y))
    with pytest.raises(ZeroDivisionError):
        c.kernel(0.0, x.tolist(), u.tolist(), [0.0] * 2, [0.0] * 2, c.parameter_values)


def test_a_law_that_allocates_falls_back_to_the_nrt_form_with_a_warning(caplog):
    c = _small(spring_that_allocates)
    with caplog.at_level(logging.WARNING, logger="hdm_mj.mj"):
        served = plugin_kernel(c)
    assert served.kernel is c.njit().kernel and served.options == {} and "zeros" in served.fallback
    assert "runs the NRT form of the kernel" in caplog.text and "small" in caplog.text
    x, u, dx, y = np.full(2, 0.01), np.zeros(len(c.inputs)), np.zeros(2), np.zeros(2)  # k.q = 0.01 whichever state it is
    served.kernel(0.0, x, u, dx, y, c.parameters)
    assert y[0] == pytest.approx(800.0 * 0.01)


def test_a_later_process_loads_the_plugin_kernel_from_the_cache(tmp_path):
    """numba's own counters in a fresh process: the machine code comes from the cache entry the
    first process wrote (no compilation), and that entry is the network's (the rig's) one."""
    script = ("from hdm_mj.mount import load_model; from hdm_mj.mj.kernel import plugin_kernel\n"
              "from hdm_mj.network.jit import entry_name\n"
              "c = load_model('wang2005').compiled; k = plugin_kernel(c).kernel\n"
              "print(sum(k.stats.cache_hits.values()), sum(k.stats.cache_misses.values()), k.__module__, "
              "entry_name(c))\n")
    env = {**os.environ, "HDM_MJ_CACHE_DIR": str(tmp_path)}
    runs = [subprocess.run([sys.executable, "-c", script], cwd=ROOT, env=env, capture_output=True, text=True,
                           check=True).stdout.split() for _ in range(2)]
    assert runs[0][:2] == ["0", "1"]  # compiled and stored
    assert runs[1][:2] == ["1", "0"]  # loaded
    assert runs[0][2] == runs[1][2] == runs[0][3] and runs[0][2].startswith("hdm_mj_kernels_")
    assert len(list((tmp_path / "kernels").glob("hdm_mj_kernels_*.py"))) == 1  # the network's entry serves both


def test_views_on_raw_addresses_read_and_write_the_memory_without_nrt():
    """The callbacks' only way to memory (MuJoCo's arrays, the blocks): compiled without NRT, a
    view must alias the buffer (reads and writes land there) with the dtype and length asked."""
    import numba

    from hdm_mj.mj import blocks as B
    from hdm_mj.mj.layout import f64_view, view_of

    header_view = view_of(numba.from_dtype(B.HEADER))

    @numba.njit(_nrt=False)
    def touch(addr, n, header):
        v = f64_view(addr, n)
        total = 0.0
        for k in range(n):
            total += v[k]
            v[k] = 2.0 * v[k]
        h = header_view(header, 1)[0]
        h.evaluations += 1
        return total, v.shape[0], h.n_states

    buffer = np.arange(5.0)
    blk = B.allocate_block(B.HDM_PARAMS, 4)
    try:
        blk.header["n_states"] = 19
        total, n, states = touch(np.uint64(buffer.ctypes.data), 5, np.uint64(blk.address))
        assert (total, n, states) == (10.0, 5, 19)
        np.testing.assert_array_equal(buffer, 2.0 * np.arange(5.0))
        assert int(blk.header["evaluations"]) == 1
    finally:
        B.free_block(blk.address)


def test_a_scene_on_the_fallback_kernel_runs_the_same_bits(tmp_path, monkeypatch, caplog):
    """End to end through the stage compiled with NRT around the NRT form of the kernel: a copy of
    the default mount, whose NRT-free kernels are made to be refused, steps the quarter scene
    exactly as the bundled mount on the NRT-free form does."""
    import shutil

    import mujoco

    from hdm_mj.mj import kernel as K
    from hdm_mj.mj import load_scene
    from hdm_mj.network import jit
    from tests.mj.conftest import SCENES

    mount = tmp_path / "copy_of_wang2005.toml"
    shutil.copy(os.path.join(ROOT, "hdm_mj", "mount", "data", "wang2005.toml"), mount)
    text = open(os.path.join(SCENES, "quarter_powertrain.xml")).read()
    text = text.replace("../mjcf/", os.path.join(ROOT, "mjcf") + "/").replace('value="wang2005"', f'value="{mount}"')
    (tmp_path / "quarter.xml").write_text(text)

    monkeypatch.setattr(K, "_BUILT", {})
    monkeypatch.setattr(jit, "_REFUSED", {})  # the bundled mount's entry was found NRT-free before
    monkeypatch.setattr(jit, "_refusal", lambda kernel_many: "refused by the test (np.zeros needs NRT)")
    with caplog.at_level(logging.WARNING, logger="hdm_mj.mj"):
        fallback = load_scene(tmp_path / "quarter.xml", excitation="road")
    assert "runs the NRT form of the kernel" in caplog.text and "refused by the test" in caplog.text
    (served,) = K._BUILT.values()
    assert served.options == {} and served.kernel.targetoptions.get("_nrt", True) is True
    monkeypatch.undo()
    plugin = load_scene(os.path.join(SCENES, "quarter_powertrain.xml"), excitation="road")
    for _ in range(400):
        mujoco.mj_step(fallback.model, fallback.data)
        mujoco.mj_step(plugin.model, plugin.data)
    np.testing.assert_array_equal(fallback.data.qpos, plugin.data.qpos)
    np.testing.assert_array_equal(fallback.data.act, plugin.data.act)
