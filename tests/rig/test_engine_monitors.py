"""The engine's window statistics (monitors): reductions of an output over each case's last window."""

import numpy as np
import pytest

from hdm_mj.rig.harmonic import engine_for, harmonic_batch


def _case(model, f, amp):
    batch = harmonic_batch(model, np.array([f]), np.array([amp]), np.array([800.0]), rtol=1e-7)
    return batch


def test_monitors_match_numpy_on_a_recorded_period_of_the_settled_orbit(lumped_model):
    """Independent of the in-loop reduction: numpy's min and counts over a separate recording of
    one period from the case's end state (the engine's record path, samples at the start of each
    step). The orbit is settled to 1e-7, so the minimum agrees to that order and each share to one
    sample (a level crossing may fall on either side of a sample)."""
    eng = engine_for(lumped_model)
    batch = _case(lumped_model, 12.0, 1e-3)
    jf = lumped_model.output_names.index("force")
    r0 = eng.run(batch, monitors=())
    ys0, _, _ = eng.record(r0.x_end[0], d0=batch.d0[0], amp=batch.amp[0], omega=batch.omega[0],
                           preload=batch.preload[0], steps_per_period=int(r0.steps_per_period[0]), periods=1)
    level = float(np.median(ys0[:, jf]))
    r = eng.run(batch, monitors=((jf, "min", 0.0), (jf, "share_above", level), (jf, "share_at_or_below", level)))
    assert r.K[0] == r0.K[0]  # monitoring changes nothing of the integration
    n = int(r.steps_per_period[0])
    f = ys0[:, jf]
    assert r.monitors.shape == (1, 3)
    assert r.monitors[0, 0] == pytest.approx(f.min(), rel=1e-6)
    assert abs(r.monitors[0, 1] - np.count_nonzero(f > level) / n) <= 1.0 / n
    assert abs(r.monitors[0, 2] - np.count_nonzero(f <= level) / n) <= 1.0 / n
    assert r.monitors[0, 1] + r.monitors[0, 2] == pytest.approx(1.0)


def test_monitors_are_the_same_whatever_the_batch(lumped_model):
    """A case's statistics, like its K, depend on nothing but the case: alone and among 30 others
    in lanes they are bit for bit equal."""
    eng = engine_for(lumped_model)
    F = np.geomspace(2.0, 80.0, 31)
    batch = harmonic_batch(lumped_model, F, np.full(F.size, 1e-3), np.full(F.size, 800.0), rtol=1e-6)
    jf = lumped_model.output_names.index("force")
    mons = ((jf, "min", 0.0), (jf, "share_above", 800.0))
    wide = eng.run(batch, monitors=mons, lanes=8)
    alone = harmonic_batch(lumped_model, F[[7]], np.array([1e-3]), np.array([800.0]), rtol=1e-6)
    one = eng.run(alone, monitors=mons)
    assert np.array_equal(wide.monitors[7], one.monitors[0])
    assert np.all(np.isfinite(wide.monitors))


@pytest.mark.parametrize("mon, match", [((99, "min", 0.0), "output index"), ((0, "mean", 0.0), "monitor kind")])
def test_a_bad_monitor_is_refused_by_name(lumped_model, mon, match):
    eng = engine_for(lumped_model)
    with pytest.raises(ValueError, match=match):
        eng.run(_case(lumped_model, 10.0, 1e-4), monitors=(mon,))
