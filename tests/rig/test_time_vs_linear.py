"""Cross-check of the two sweep methods on the bundled mount: the time-domain rig at small amplitude
against the graph's linearisation.

The two share the network but nothing of their arithmetic: the time method integrates the nonlinear
model (RK4, settled to rtol 1e-5) and takes the first harmonic; the linear method differentiates the
network at the static equilibrium (central differences) and evaluates C (jw I - A)^-1 B. The
linearisation is the independent reference: as the amplitude goes to zero the time method must
approach it, the remaining gap being the model's amplitude-dependent (quadratic track) losses, which
fall in proportion to the amplitude.
"""

import numpy as np
import pytest

from hdm_mj.mount import load_model
from hdm_mj.rig import sweep

FREQS = np.array([1.0, 3.0, 7.0, 10.0, 14.0, 30.0, 100.0])
#: stated tolerance at 0.01 mm: measured 1.3e-2 at 10 Hz (the track resonance, where the quadratic
#: losses matter most) and at most 2e-4 elsewhere on wang2005 (24 Dec 2026)
AT_RESONANCE, AWAY = 2e-2, 1e-3


@pytest.fixture(scope="module")
def gaps():
    m = load_model("wang2005")
    out = {}
    for amp in (1e-5, 1e-6):
        t = sweep(m, FREQS, [amp], [800.0])
        lin = sweep(m, FREQS, [amp], [800.0], method="linear")
        assert t.settled.all()
        out[amp] = np.abs(t.K - lin.K) / np.abs(lin.K)
    return out


def test_sweep_time_method_agrees_with_the_linear_method_at_0_01_mm(gaps):
    """At 0.01 mm the time method's K* is within 2 % of the linearisation at the track resonance
    (7-14 Hz) and within 1e-3 away from it (1, 3, 30, 100 Hz)."""
    near = (FREQS >= 7) & (FREQS <= 14)
    assert gaps[1e-5][near].max() < AT_RESONANCE
    assert gaps[1e-5][~near].max() < AWAY


def test_the_gap_between_the_methods_falls_with_the_amplitude(gaps):
    """The gap is the amplitude nonlinearity, not an error of either method: at 0.001 mm it is at most
    0.15 of the gap at 0.01 mm (proportional to the amplitude would be 0.1) wherever the gap at
    0.01 mm stands clear of the time method's tolerance."""
    clear = gaps[1e-5] > 1e-4
    assert clear.any()
    assert np.all(gaps[1e-6][clear] <= 0.15 * gaps[1e-5][clear])
