"""The fill against temperature: table interpolation, load_model(temperature=...), and its effect.

References: the table's own entries (interpolation must return them at the knots), the
log-linear interpolation written out by hand between two knots, and the closed forms of the
track: Poiseuille resistance proportional to the viscosity, inertance to the density.
"""

import math

import numpy as np
import pytest

from hdm_mj.mount import ParameterError, load_model, load_mount
from hdm_mj.mount.fluid import GLYCOL_WATER_50_TABLE, CELSIUS_ZERO

C = CELSIUS_ZERO


def test_the_table_returns_its_entries_and_interpolates_viscosity_log_linearly():
    t = GLYCOL_WATER_50_TABLE
    for i, T in enumerate(t.temperature):
        f = t.at(float(T))
        assert f.density == pytest.approx(t.density[i], rel=1e-12)
        assert f.kinematic_viscosity == pytest.approx(t.kinematic_viscosity[i], rel=1e-12)
    f = t.at(C + 30.0)  # halfway between 20 and 40 C
    assert f.kinematic_viscosity == pytest.approx(math.sqrt(3.5e-6 * 2.0e-6), rel=1e-12)
    assert f.vapour_pressure == pytest.approx(math.sqrt(1.75e3 * 5.5e3), rel=1e-12)
    assert f.density == pytest.approx(0.5 * (1070 + 1061), rel=1e-12)


def test_the_bundled_mount_is_at_20_c_unless_asked():
    p = load_mount("wang2005")
    assert p.temperature == pytest.approx(C + 20.0)
    assert p.fluid.kinematic_viscosity == pytest.approx(3.5e-6, rel=1e-12)
    hot = load_mount("wang2005", temperature=C + 80.0)
    assert hot.fluid.kinematic_viscosity == pytest.approx(0.97e-6, rel=1e-12)
    assert hot.vapour_pressure == pytest.approx(35.5e3, rel=1e-12)


@pytest.mark.parametrize("T, needle", [(C + 120.0, "outside the fluid table"), (C - 40.0, "outside the fluid table"),
                                       (math.nan, "expected a finite number")])
def test_temperatures_outside_the_table_are_refused(T, needle):
    with pytest.raises(ParameterError, match=needle):
        load_mount("wang2005", temperature=T)


def test_a_file_without_a_table_refuses_a_temperature(lumped_path):
    with pytest.raises(ParameterError, match="only identified-form mounts with a"):
        load_model(lumped_path, temperature=C + 20.0)


def test_a_hot_fill_damps_the_track_less():
    """The track's Poiseuille resistance scales with the viscosity and its inertance with the
    density (closed forms of eq. (3)'s laminar branch): at 80 C the fill is 3.6 times thinner, so
    the small-amplitude damping peak rises."""
    cold, hot = load_model("wang2005"), load_model("wang2005", temperature=C + 80.0)

    def laminar_resistance(m):  # slope of the compiled track law at zero flow
        node = next(n for n in m.compiled.graph.nodes if n.name == "R_f")
        return node.resistance_law(1e-14) / 1e-14  # the Q|Q| part is 1e-10 of it there

    def inertance(m):
        return next(n for n in m.compiled.graph.nodes if n.name == "I_f").inertance

    assert laminar_resistance(hot) / laminar_resistance(cold) == pytest.approx(1037 * 0.97 / (1070 * 3.5), rel=1e-6)
    assert inertance(hot) / inertance(cold) == pytest.approx(1037 / 1070, rel=1e-12)
    f = np.geomspace(5, 15, 200)
    peak = lambda m: np.degrees(np.angle(m.linear_complex_stiffness(f, 800.0))).max()  # noqa: E731
    assert peak(hot) > peak(cold) + 5.0


def test_the_rig_commands_take_a_temperature(capsys):
    from hdm_mj.cli.main import main

    assert main(["harmonic", "wang2005", "--freq", "9", "--amp", "0.1", "--temperature", "80"]) == 0
    hot = capsys.readouterr().out
    assert main(["harmonic", "wang2005", "--freq", "9", "--amp", "0.1", "--temperature", "353.15K"]) == 0
    assert capsys.readouterr().out == hot  # a bare number is degC
    assert main(["harmonic", "wang2005", "--freq", "9", "--amp", "0.1"]) == 0
    assert capsys.readouterr().out != hot
    assert main(["harmonic", "wang2005", "--freq", "9", "--temperature", "500degC"]) == 2
    assert "outside the fluid table" in capsys.readouterr().err
    assert main(["harmonic", "wang2005", "--freq", "9", "--temperature", "hot"]) == 2
    assert "--temperature 'hot'" in capsys.readouterr().err


def _rig_scene(tmp_path, temperature: str | None):
    """scenes/rig.xml copied (with its include) and the HDM instance given a temperature."""
    import shutil
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    (tmp_path / "scenes").mkdir(exist_ok=True)
    (tmp_path / "mjcf").mkdir(exist_ok=True)
    shutil.copy(root / "mjcf" / "rig.xml", tmp_path / "mjcf" / "rig.xml")
    text = (root / "scenes" / "rig.xml").read_text(encoding="utf-8")
    if temperature is not None:
        old = '<config key="mount" value="wang2005"/>'
        assert old in text
        text = text.replace(old, old + f'\n        <config key="temperature" value="{temperature}"/>')
    path = tmp_path / "scenes" / "rig_hot.xml"
    path.write_text(text, encoding="utf-8")
    return path


def test_a_scene_takes_the_fill_temperature_from_its_hdm_config(tmp_path):
    """The plugin instance's 'temperature' selects the fill: the scene's HDM is the stand-alone
    model at that temperature, and the rig scene (MuJoCo RK4, the compiled plugin) reproduces the
    stand-alone rig's K* of the hot mount (an independent integrator), which differs from 20 C's."""
    from hdm_mj.mj import load_scene
    from hdm_mj.mj.rigtest import scene_dynamic_test
    from hdm_mj.rig import dynamic_test

    scene = load_scene(_rig_scene(tmp_path, "80 degC"))
    hot = load_model("wang2005", temperature=C + 80.0)
    (binding,) = scene.mounts
    assert binding.model is hot and hot.params.fluid.kinematic_viscosity == pytest.approx(0.97e-6, rel=1e-12)
    got = scene_dynamic_test(scene, 9.0, 0.1e-3, 800.0).K
    ref = dynamic_test(hot, 9.0, 0.1e-3, 800.0).K
    cold = dynamic_test(load_model("wang2005"), 9.0, 0.1e-3, 800.0).K
    assert abs(got - ref) / abs(ref) < 1e-5
    assert abs(cold - ref) / abs(ref) > 0.02


@pytest.mark.parametrize("value, needle", [("80", "unit"), ("500 degC", "outside the fluid table"),
                                           ("warm", "temperature")])
def test_a_scene_temperature_without_unit_or_outside_the_table_is_refused(tmp_path, value, needle):
    from hdm_mj.mj import load_scene

    with pytest.raises(ParameterError, match=needle) as err:
        load_scene(_rig_scene(tmp_path, value))
    assert "temperature" in str(err.value)


def test_static_and_sweep_take_a_temperature_too(capsys):
    """Every rig command reads --temperature: the sweep's peak moves with the thinner fill (its
    linear method, so the difference is the fill's alone), the static test refuses one outside the
    table as harmonic does."""
    from hdm_mj.cli.main import main

    sweep = ["sweep", "wang2005", "--freq", "5:15:11", "--amp", "0.1", "--method", "linear", "--no-progress"]
    assert main(sweep) == 0
    cold = capsys.readouterr().out
    assert main(sweep + ["--temperature", "80"]) == 0
    hot = capsys.readouterr().out
    assert "peak loss angle" in hot and hot != cold
    assert main(["static", "wang2005", "--temperature", "150"]) == 2
    assert "outside the fluid table" in capsys.readouterr().err


def test_load_model_takes_a_pint_temperature_in_degc_or_kelvin_and_refuses_a_difference():
    """``load_model(temperature=Q_(80, "degC"))`` is the model at 353.15 K, the same object as for
    the float 353.15 K and for "80 degC"; a temperature difference (delta_degC: what pint's offset
    arithmetic gives) and a length are refused by name. On a59f36f every Quantity raised pint's raw
    DimensionalityError ("to 'dimensionless'"). Reference: 80 degC = 353.15 K by definition, and the
    fill's viscosity from the file's table at 80 degC (0.97 mm^2/s, read from wang2005.toml)."""
    import pint

    from hdm_mj.mount import load_model
    from hdm_mj.units import ureg

    own = pint.UnitRegistry()
    models = [load_model("wang2005", temperature=t) for t in
              (ureg.Quantity(80, "degC"), own.Quantity(80, "degC"), ureg.Quantity(353.15, "K"), "80 degC", 353.15)]
    assert all(m is models[-1] for m in models)
    assert models[0].params.temperature == 353.15
    assert models[0].params.fluid.kinematic_viscosity == pytest.approx(0.97e-6, rel=1e-12)
    for bad, words in ((ureg.Quantity(80, "delta_degC"), "temperature difference"), (ureg.Quantity(1, "m"), "[length]"),
                       (True, "expected a temperature")):
        with pytest.raises(ParameterError, match="load_model: argument 'temperature'") as exc:
            load_model("wang2005", temperature=bad)
        assert words in str(exc.value)
