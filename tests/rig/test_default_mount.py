"""The bundled wang2005 reconstruction reproduces the paper's documented targets."""

import numpy as np
import pytest

from hdm_mj.rig import dynamic_test, static_test, sweep


@pytest.fixture(scope="module")
def static(wang):
    return static_test(wang)


def test_static_stiffness_is_155_36_n_per_mm(static):
    assert static.stiffness / 1e3 == pytest.approx(155.36, rel=0.01)


def test_static_test_pressures_near_atmospheric_and_track_flow_small(static, wang):
    assert np.abs(static.p_upper).max() < 10e3  # < 0.1 bar gauge, against ~100 kPa atmosphere
    assert np.abs(static.p_lower).max() < 10e3
    dyn = dynamic_test(wang, 10.0, 1e-3, 800.0)
    # quasi-static flow is two orders below the flow of a 10 Hz, 1 mm test
    assert np.abs(static.track_flow).max() < 0.02 * np.ptp(dyn.outputs["track_flow"]) / 2
    # what passed the track is the piston-swept volume the soft lower chamber took up
    d_end = static.deflection.max()
    swept = wang.params.piston_curve.integral(0.0, d_end)
    assert static.volume_passed.max() == pytest.approx(swept, rel=0.05)


def test_track_natural_frequency_is_10_hz(wang):
    assert wang.params.track_frequency(800.0) == pytest.approx(10.0, abs=0.5)


def test_loss_angle_and_track_flow_peak_between_7_and_13_hz_at_1_mm(wang):
    f = np.geomspace(3, 30, 31)
    res = sweep(wang, f, [1e-3], [800.0])
    f_loss = f[np.argmax(res.loss_angle_deg)]
    flows = [np.ptp(dynamic_test(wang, fi, 1e-3, 800.0).outputs["track_flow"]) / 2 for fi in f[8:24]]
    f_flow = f[8:24][int(np.argmax(flows))]
    assert 7.0 <= f_loss <= 13.0
    assert 7.0 <= f_flow <= 13.0
    assert 3 < np.argmax(flows) < len(flows) - 3  # a true interior peak


def test_equilibrium_is_at_rest_and_carries_the_preload(wang):
    for P in (0.0, 800.0, 1400.0):
        eq = wang.equilibrium(P)
        x0 = wang.initial_state(eq)
        u0 = wang.inputs(v=0.0, x=eq.deflection, preload=P)
        out = dict(zip(wang.output_names, wang.compiled.evaluate_outputs(0.0, x0, u0)))
        assert out["force"] == pytest.approx(P, abs=1e-9 * max(P, 1))
        assert out["p_upper"] == pytest.approx(out["p_lower"], rel=1e-9, abs=1e-9)
        np.testing.assert_allclose(wang.compiled.derivatives(0.0, x0, u0), 0.0, atol=1e-9)


def test_loop_area_equals_pi_x2_imag_k_for_the_nonlinear_mount(wang):
    d = dynamic_test(wang, 9.0, 1e-3, 800.0, cycles_shown=2)
    area = np.sum(d.outputs["force"] * d.velocity) * (d.t[1] - d.t[0]) / 2
    assert area == pytest.approx(np.pi * 1e-6 * d.K.imag, rel=1e-6)


def test_amplitude_dependence_softens_the_damping_peak(wang):
    res = sweep(wang, np.geomspace(5, 15, 12), [0.1e-3, 1e-3], [800.0])
    small, large = res.loss_angle_deg[res.select(amp_m=0.1e-3)], res.loss_angle_deg[res.select(amp_m=1e-3)]
    assert small.max() > large.max()  # turbulent and minor losses grow with flow


def test_stroke_beyond_the_tables_is_refused(wang):
    from hdm_mj.mount import ParameterError

    with pytest.raises(ParameterError, match="leaves the rubber static curve"):
        sweep(wang, [10.0], [6e-3], [800.0])
