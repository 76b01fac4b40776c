"""The rig on a classic lumped (linear) mount, against closed forms."""

import numpy as np
import pytest

from hdm_mj.rig import dynamic_test, static_test, sweep

KR, CR, AP, C1, C2, IT, RL = 2.5e5, 100.0, 5e-3, 3e-11, 2e-9, 3.8e6, 1e8


def exact_K(f):
    s = 2j * np.pi * np.asarray(f)
    zt = s * IT + RL + 1 / (s * C2)
    return KR + s * CR + AP**2 * s * zt / (1 + s * C1 * zt)


FREQS = np.geomspace(1, 100, 25)


def test_time_domain_complex_stiffness_equals_the_linear_closed_form(lumped_model):
    res = sweep(lumped_model, FREQS, [0.1e-3, 1e-3], [800.0])
    K = exact_K(res.freq_hz)
    np.testing.assert_allclose(res.K, K, rtol=1e-5)
    assert res.info["settle_time_s"] == pytest.approx(14 * 2 * IT / RL, rel=1e-3)  # 14 tau of the track


def test_linear_method_equals_the_closed_form(lumped_model):
    res = sweep(lumped_model, FREQS, [1e-3], [800.0], method="linear")
    np.testing.assert_allclose(res.K, exact_K(FREQS), rtol=1e-8)


@pytest.mark.parametrize("freq", [3.0, 12.0, 40.0])
def test_loop_area_is_pi_x2_imag_k(lumped_model, freq):
    d = dynamic_test(lumped_model, freq, 1e-3, 800.0, cycles_shown=2)
    dt = d.t[1] - d.t[0]
    area = np.sum(d.outputs["force"] * d.velocity) * dt / 2  # per cycle, over whole cycles
    assert area == pytest.approx(np.pi * (1e-3) ** 2 * d.K.imag, rel=1e-6)


def test_dynamic_test_starts_at_the_preload_with_fluid_at_rest(lumped_model):
    eq = lumped_model.equilibrium(800.0)
    c = lumped_model.compiled
    x0 = lumped_model.initial_state(eq)
    u0 = lumped_model.inputs(v=0.0, x=eq.deflection, preload=800.0)
    force = c.evaluate_outputs(0.0, x0, u0)[0]
    assert force == pytest.approx(800.0, rel=1e-12)
    np.testing.assert_allclose(c.derivatives(0.0, x0, u0), 0.0, atol=1e-12)


def test_static_test_gives_the_static_closed_form(lumped_model):
    st = static_test(lumped_model)
    k0 = KR + AP**2 / (C1 + C2)
    assert st.stiffness == pytest.approx(k0, rel=2e-3)
    assert np.abs(st.track_flow).max() == pytest.approx(AP * 3e-3 * 0.1 * np.pi * C2 / (C1 + C2), rel=0.02)
