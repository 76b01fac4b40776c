"""Pint quantities in the Python API: a quantity and the SI float give the same bits, in any unit
and from any unit registry; a wrong dimension is a ParameterError naming the argument.

Independent: the SI floats are written by hand here (1 mm = 1e-3 m, 0.8 kN = 800 N), and the
quantities come from a unit registry of the test's own as well as from ``hdm_mj.units.ureg``.
"""

import numpy as np
import pint
import pytest

from hdm_mj.errors import ParameterError
from hdm_mj.units import accepts_quantities, to_si, ureg

Q = ureg.Quantity
OWN = pint.UnitRegistry()


def test_to_si_reads_quantities_of_any_registry_scalars_and_arrays():
    assert to_si(Q(1, "mm"), "m", field="amp") == 1e-3
    assert to_si(OWN.Quantity(0.8, "kN"), "N", field="preload") == 800.0
    np.testing.assert_array_equal(to_si(Q([5, 10], "Hz"), "Hz", field="freq"), [5.0, 10.0])
    with pytest.raises(ParameterError, match=r"argument 'amp'.*\[length\]"):
        to_si(Q(1, "s"), "m", field="amp", kind="argument")
    with pytest.raises(ParameterError, match="finite"):
        to_si(Q([1.0, np.nan], "Hz"), "Hz", field="freq")


def test_the_decorator_converts_only_quantities():
    @accepts_quantities(freq="Hz", amp="m")
    def f(freq, amp=1.0, *, other=None):
        return freq, amp, other

    same = np.array([1.0, 2.0])
    assert f(same)[0] is same  # an SI array is passed on untouched
    assert f(Q(2, "kHz"), amp=Q(500, "um")) == (2000.0, 5e-4, None)
    assert f(1.0, amp="500 um")[1] == "500 um"  # left to the function's own checks, which refuse strings
    assert f([1.0, Q(1, "kHz")])[0] == [1.0, 1000.0]
    with pytest.raises(ParameterError, match=r"f: argument 'amp' = <Quantity\(1, 'newton'\)>"):
        f(1.0, Q(1, "N"))


def test_a_static_test_in_millimetres_is_the_static_test_in_metres(lumped_model):
    from hdm_mj.rig import static_test

    a = static_test(lumped_model, amplitude_m=3e-3, samples=101)
    b = static_test(lumped_model, amplitude_m=OWN.Quantity(3, "mm"), samples=101)
    np.testing.assert_array_equal(a.force, b.force)
    assert a.stiffness == b.stiffness


def test_a_sweep_and_a_dynamic_test_take_quantities(lumped_model):
    from hdm_mj.rig import dynamic_test, sweep

    a = sweep(lumped_model, [5.0, 10.0], [1e-3], [800.0], rtol=1e-4)
    b = sweep(lumped_model, Q([5, 10], "Hz"), Q(1, "mm"), Q(0.8, "kN"), rtol=1e-4)
    np.testing.assert_array_equal(a.K, b.K)
    d = dynamic_test(lumped_model, Q(10, "Hz"), Q(1000, "um"), Q(800, "N"), rtol=1e-4)
    assert d.K == a.K[1]
    with pytest.raises(ParameterError, match=r"sweep: argument 'preload_n'"):
        sweep(lumped_model, [5.0], [1e-3], Q(800, "mm"))


def test_a_scene_runs_for_a_duration_in_milliseconds(lumped_scene_path):
    from hdm_mj.mj import load_scene

    scene = load_scene(lumped_scene_path)
    scene.reset()
    a = scene.simulate(0.05)
    scene.reset()
    b = scene.simulate(Q(50, "ms"))
    np.testing.assert_array_equal(a.time, b.time)
    with pytest.raises(ParameterError, match="argument 'duration'"):
        scene.simulate(Q(50, "mm"))


def test_study_inputs_and_scene_sources_take_quantities(lumped_scene_path):
    from hdm_mj.mj import load_scene
    from hdm_mj.study import RigidBody, RigidMount

    a = RigidMount("m2", np.array([0.3, -0.1, 0.2]), np.array([147e3, 61e3, 140e3]))
    b = RigidMount("m2", Q([300, -100, 200], "mm"), OWN.Quantity([147, 61, 140], "N/mm"))
    np.testing.assert_array_equal(a.position, b.position)
    np.testing.assert_array_equal(a.rates, b.rates)
    with pytest.raises(ParameterError, match=r"mount 'm2': field 'rates'"):
        RigidMount("m2", np.zeros(3), Q([1, 2, 3], "mm"))
    assert RigidBody(Q(139.5, "kg"), np.eye(3)).mass == 139.5
    scene = load_scene(lumped_scene_path)
    drive = next(iter(scene.drives))
    scene.set_drive(drive, amplitude=Q(500, "um"), frequency=Q(0.012, "kHz"))
    p = scene.binding(drive).params()
    assert float(p["amplitude"]) == pytest.approx(5e-4, rel=1e-15) and float(p["frequency"]) == pytest.approx(12.0)
    with pytest.raises(ParameterError, match="parameter 'frequency'"):
        scene.set_drive(drive, frequency=Q(1, "mm"))


def test_a_unit_cache_that_cannot_be_read_is_bypassed(monkeypatch):
    """pint's disk cache keeps paths of the environment that wrote it; one that fails to load (here
    made to raise as a deleted environment's did) must not stop a run: the registry is parsed anew."""
    import pint

    from hdm_mj import units

    real = pint.UnitRegistry
    calls = []

    def registry(*args, **kwargs):
        calls.append(kwargs.get("cache_folder"))
        if kwargs.get("cache_folder") is not None:
            raise FileNotFoundError("/gone/.venv/lib/python3.11/site-packages/pint/default_en.txt/constants_en.txt")
        return real(*args, **kwargs)

    monkeypatch.setattr(pint, "UnitRegistry", registry)
    units._registry.cache_clear()
    try:
        ureg = units._registry()
        assert ureg.Quantity(2.0, "mm").to("m").magnitude == 0.002
        assert calls[0] is not None and calls[-1] is None
    finally:
        units._registry.cache_clear()
