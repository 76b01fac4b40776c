"""The rig's per-case planning gives every case the same bits as main's planning did.

The reference is independent of the code under test: a frozen copy of main's ``plan_cases`` and
``plan_steps`` (tests/rig/plan_frozen.py, the arithmetic as it was at 3d03df1). Main's plan of a
case planned ALONE is the per-case value: main computed y = c z for all cases in one
matrix-vector product, which BLAS rounds by a case's place in the batch, so on wang2005's 19
states main's ``linear_error`` of a case in a batch differed in the last bits from the same case
alone (its step counts and every other field did not, in these sweeps). The planning now computes
y case by case and must match main's plan of each case alone, in any batch.
"""

import numpy as np
import pytest

from hdm_mj.mount import load_model
from hdm_mj.rig import harmonic, linear, plan
from hdm_mj.rig.harmonic import engine_for, harmonic_batch, operating_point
from hdm_mj.rig.plan import plan_cases, plan_steps

from . import plan_frozen

STEP_FIELDS = plan_frozen.FIELDS[:6]


@pytest.fixture(scope="module")
def free_decoupler():
    return load_model("wang2005_free_decoupler")


def _fields(plan):
    s = plan.steps
    return dict(zip(plan_frozen.FIELDS, (*(getattr(s, k) for k in STEP_FIELDS), plan.x0, plan.newton, plan.scales)))


def _wide_cases():
    """Three decades and more of frequency (0.3-300 Hz, 67 values, plans from 32 to thousands of
    steps per period) x four amplitudes (the amplitude moves only the start)."""
    F = np.repeat(np.geomspace(0.3, 300.0, 67), 4)
    A = np.tile([1e-5, 1e-4, 1e-3, 2.5e-3], 67)
    return F, A


def _setting(model, preload):
    eq, system = operating_point(model, preload)
    return system, model.initial_state(eq), engine_for(model).observers


def _assert_same(got, want, what):
    for k in plan_frozen.FIELDS:
        assert np.array_equal(got[k], want[k]), f"{what}: field {k} differs"


@pytest.mark.parametrize("mount, preload, rtol", [
    ("lumped_model", 800.0, 1e-5), ("lumped_model", 0.0, 1e-7),
    ("lumped_model", 800.0, 1e-13),  # beyond RK4's rounding floor: cases still short after the search
    ("wang", 800.0, 1e-5), ("wang", 300.0, 3e-7),
    ("free_decoupler", 800.0, 1e-5),
])
def test_each_case_of_a_wide_batch_has_mains_plan_of_that_case_alone(request, mount, preload, rtol):
    model = request.getfixturevalue(mount)
    system, x_eq, observers = _setting(model, preload)
    F, A = _wide_cases()
    got = _fields(plan_cases(system, x_eq, F, A, rtol=rtol, observers=observers))
    alone = [plan_frozen.plan_cases(system, x_eq, F[i:i + 1], A[i:i + 1], rtol=rtol, observers=observers)
             for i in range(F.size)]
    _assert_same(got, {k: np.concatenate([a[k] for a in alone]) for k in plan_frozen.FIELDS}, model.name)
    # and main's plan of the whole batch, up to the last bits of main's batch-rounded linear_error
    wide = plan_frozen.plan_cases(system, x_eq, F, A, rtol=rtol, observers=observers)
    for k in plan_frozen.FIELDS:
        if k != "linear_error":
            assert np.array_equal(got[k], wide[k]), f"{model.name}: field {k} differs from main's batch plan"
    np.testing.assert_allclose(got["linear_error"], wide["linear_error"], rtol=1e-6)
    assert got["steps_per_period"].max() > 4 * got["steps_per_period"].min()  # a wide plan


@pytest.mark.parametrize("mount", ["lumped_model", "wang", "free_decoupler"])
def test_a_case_planned_alone_equals_it_planned_in_any_batch(request, mount):
    """Alone, in the wide batch, in that batch shuffled and in uneven chunks (as harmonic_batch
    splits a preload's cases over threads)."""
    model = request.getfixturevalue(mount)
    system, x_eq, observers = _setting(model, 800.0)
    F, A = _wide_cases()
    plan = lambda i: _fields(plan_cases(system, x_eq, F[i], A[i], rtol=1e-5, observers=observers))  # noqa: E731
    wide = plan(np.arange(F.size))
    pick = lambda part, idx: {k: v[idx] for k, v in part.items()}  # noqa: E731
    for i in (0, 1, 57, 131, F.size - 1):
        _assert_same(plan(np.array([i])), pick(wide, [i]), f"{model.name} case {i} alone")
    perm = np.random.default_rng(7).permutation(F.size)
    _assert_same(plan(perm), pick(wide, perm), f"{model.name} shuffled")
    for chunk in np.split(np.arange(F.size), [5, 6, 40, 101, 200]):
        _assert_same(plan(chunk), pick(wide, chunk), f"{model.name} chunk of {chunk.size}")


def test_plan_steps_options_keep_mains_plan(wang):
    """The public plan_steps with its own minimum steps and windows (as static tests call it)."""
    system = operating_point(wang, 800.0)[1]
    f = np.geomspace(0.05, 500.0, 40)
    got = plan_steps(f, system, rtol=1e-6, min_steps_per_period=64, min_windows=3)
    for i in range(f.size):
        want = plan_frozen.plan_steps(f[i:i + 1], system, rtol=1e-6, min_steps_per_period=64, min_windows=3)
        for k, w in zip(STEP_FIELDS, want):
            assert np.array_equal(getattr(got, k)[i:i + 1], w), f"case {i}: field {k}"


@pytest.mark.parametrize("n", [4, 12])  # both of matrix_powers' ways (all cases per bit, or the set ones)
def test_matrix_powers_are_mains_repeated_squaring(n):
    """Any exponents, 0 and 1 included, one case or many, against main's loop."""
    rng = np.random.default_rng(3)
    R = np.eye(n) + 0.05 * rng.standard_normal((40, n, n))
    R *= 0.9995 / np.abs(np.linalg.eigvals(R)).max(axis=1)[:, None, None]  # no overflow at 5000 steps
    steps = np.concatenate([[0, 1, 2, 3, 4, 1023, 1024, 4437], rng.integers(0, 5000, 32)])
    np.testing.assert_array_equal(linear.matrix_powers(R, steps), plan_frozen._matrix_powers(R, steps))
    np.testing.assert_array_equal(linear.matrix_powers(R[:3], 0), np.broadcast_to(np.eye(n), (3, n, n)))
    one = R[5:6], steps[5:6]
    np.testing.assert_array_equal(linear.matrix_powers(*one), plan_frozen._matrix_powers(*one))


def test_stable_steps_are_mains_search():
    """Fast, lightly damped and conjugate poles over 10 uHz-10 kHz, a real pole slower than the
    fastest pair but limiting first (the two fastest, checked first, pass where it fails): cases
    placed at the first try, after tens of tries, and none suited within the 64 tries (main's
    count after its last growth)."""
    rng = np.random.default_rng(5)
    slow = -rng.uniform(1, 50, 6) + 1j * rng.uniform(0, 3000, 6)
    poles = np.concatenate([slow, slow.conj(), [-8.5e4, -2.0 + 9e4j, -2.0 - 9e4j, -0.3]])
    f = np.geomspace(1e-5, 1e4, 157)
    got = plan._stable_steps(f, poles)
    want = plan_frozen._stable_steps(f, poles)
    np.testing.assert_array_equal(got, want)
    assert got.min() == 32 and got.max() == plan._TRIED[64]
    for part in (poles[:1], poles[:2], np.array([], complex)):
        np.testing.assert_array_equal(plan._stable_steps(f, part), plan_frozen._stable_steps(f, part))


@pytest.mark.parametrize("two_preloads", [False, True])
def test_harmonic_batch_is_the_same_on_any_number_of_threads(wang, two_preloads, monkeypatch):
    """One or two preloads, a preload's cases planned at once (one thread) or in chunks on three
    (the least number of frequencies per thread lowered so that 67 make chunks)."""
    F, A = _wide_cases()
    P = np.where((np.arange(F.size) % 3 == 0) & two_preloads, 1200.0, 800.0)
    one = harmonic_batch(wang, F, A, P, rtol=1e-5, workers=1)
    calls = []
    monkeypatch.setattr(harmonic, "_FREQUENCIES_PER_THREAD", 8)
    monkeypatch.setattr(harmonic, "plan_cases", lambda *a, **k: calls.append(a[2].size) or plan_cases(*a, **k))
    three = harmonic_batch(wang, F, A, P, rtol=1e-5, workers=3)
    assert len(calls) == (6 if two_preloads else 3) and sum(calls) == F.size
    for k in ("x0", "d0", "amp", "omega", "preload", "steps_per_period", "min_windows", "max_windows",
              "newton", "scales", "rtol", "decay"):
        a, b = getattr(one, k), getattr(three, k)
        assert a.dtype == b.dtype and a.flags.c_contiguous and np.array_equal(a, b), k
