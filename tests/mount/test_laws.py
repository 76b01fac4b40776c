"""Chamber laws, piston area and the viscoelastic (Maxwell) fit of the rubber spring."""

import numpy as np
import pytest

from hdm_mj.mount.chamber import LowerChamber, make_lower_chamber_law, make_upper_chamber_law
from hdm_mj.network import FlowSource, MECHANICAL, Capacitor, Network, OneJunction, Resistor, ZeroJunction


def test_upper_chamber_is_stage_linear_and_preload_interpolated(wang):
    up = wang.params.upper
    law = make_upper_chamber_law(up)
    ka, kc, kr = up.stiffness_at(1000.0)
    assert ka == pytest.approx(0.5 * (18.68e9 + 19.16e9))
    vb = up.contact_volume
    assert law(0.5 * vb, 1000.0) == pytest.approx(ka * 0.5 * vb)
    assert law(vb + 2e-6, 1000.0) == pytest.approx(ka * vb + kc * 2e-6)
    assert law(-3e-6, 1000.0) == pytest.approx(kr * -3e-6)
    q = np.array([-3e-6, 0.5 * vb, vb + 2e-6])
    np.testing.assert_allclose(law(q, np.full(3, 1000.0)), [law(float(v), 1000.0) for v in q])


def test_lower_chamber_stiffens_at_contact_and_stays_c1():
    lc = LowerChamber(stiffness=3e8, contact_volume_track=-1e-5, contact_volume_body=4e-5, contact_stiffness=3e10,
                      contact_width=1e-6)
    law = make_lower_chamber_law(lc)
    assert law(1e-5) == pytest.approx(3e8 * 1e-5)
    slope = lambda q, h=1e-10: (law(q + h) - law(q - h)) / (2 * h)  # noqa: E731
    assert slope(4e-5 + 5e-6) == pytest.approx(3e8 + 3e10, rel=1e-6)
    assert slope(-1e-5 - 5e-6) == pytest.approx(3e8 + 3e10, rel=1e-6)
    for edge in (4e-5, 4e-5 + 1e-6, -1e-5, -1e-5 - 1e-6):  # onset and end of the contact ramp
        assert slope(edge - 1e-12, 1e-13) == pytest.approx(slope(edge + 1e-12, 1e-13), rel=1e-3)


def test_piston_area_drops_after_contact(wang):
    ap = wang.params.piston_curve
    assert ap(13e-3) < 0.5 * ap(8e-3)
    assert ap(4e-3) == pytest.approx(2460e-6, rel=1e-9)  # a table point


def test_viscoelastic_fit_reproduces_its_table_and_is_passive(wang):
    fit = wang.params.maxwell
    tab = wang.params.dynamic_table
    assert np.all(fit.stiffness > 0) and np.all(fit.damping > 0)
    K = fit.complex_stiffness(tab["frequency"])
    rel = np.abs(np.abs(K) - tab["k_abs"]) / tab["k_abs"]
    assert rel.max() == pytest.approx(fit.max_rel_error_abs)
    assert fit.max_rel_error_abs < 0.03
    assert np.abs(np.degrees(np.angle(K)) - tab["loss_deg"]).max() < 2.0


def test_maxwell_branches_as_a_network_give_the_fitted_complex_stiffness(wang):
    fit = wang.params.maxwell
    net = Network("rubber")
    top = net.add(OneJunction("top"))
    net.bond(net.add(FlowSource("drive", input="v", integral_input="x", domain=MECHANICAL)), top)
    net.add(Capacitor("k_static", stiffness=fit.static_stiffness))
    net.bond(top, "k_static")
    for i, (k, c) in enumerate(zip(fit.stiffness, fit.damping)):
        j = net.add(ZeroJunction(f"m{i}"))
        net.add(Capacitor(f"k{i}", stiffness=k))
        net.add(Resistor(f"c{i}", resistance=c))
        net.bond(top, j)
        net.bond(j, f"k{i}")
        net.bond(j, f"c{i}")
    cn = net.compile(outputs=["drive.e"])
    f = np.array([1.0, 10.0, 100.0])
    H = cn.linearize(np.zeros(cn.n_states), np.zeros(2)).frequency_response(
        2 * np.pi * f, input={"x": 1.0, "v": lambda s: s}, output="drive.e")
    np.testing.assert_allclose(H, fit.complex_stiffness(f), rtol=1e-9)
