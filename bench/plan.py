"""The rig's per-case planning (``plan_cases``: step plan, periodic start, quasi-Newton start)
against main's, frozen in tests/rig/plan_frozen.py, on the 80 cases of bench/sweep.py (40
frequencies geomspace(1, 100) x 0.1 and 1 mm, 800 N, rtol 1e-5) of its lumped mount (3 states)
and of wang2005 (19 states), and on 1000 cases of wang2005 (100 frequencies x 10 amplitudes
0.1-2 mm, a sweep whose amplitudes share each frequency's plan).

Baseline and candidate alternate call by call (so a change of machine load hits both alike),
``--reps`` times each; printed: each one's median time and the median of the per-pair ratios
old / new. The two plans are checked equal field by field first (the test suite proves it over a
wider sweep, tests/rig/test_plan_bits.py). At wang2005's sizes the baseline's large temporaries
leave glibc's heap trimmed for the candidate, whose fresh pages then cost more than alone (the
1000 cases: 33 ms interleaved, 10 ms in harmonic_batch alone, measured 22 Dec 2026): the ratio
is the conservative one.

    python bench/plan.py [--reps 400]
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from hdm_mj.mount import MountModel, load_model  # noqa: E402
from hdm_mj.mount.params import parse_mount  # noqa: E402
from hdm_mj.rig.harmonic import engine_for, operating_point  # noqa: E402
from hdm_mj.rig.plan import plan_cases  # noqa: E402
from tests.rig import plan_frozen  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sweep import LUMPED, PRELOAD  # noqa: E402

RTOL = 1e-5


def _fields(plan):
    s = plan.steps
    return (s.dt, s.steps_per_period, s.min_windows, s.max_windows, s.linear_error, s.decay,
            plan.x0, plan.newton, plan.scales)


def bench(model, F, A, reps):
    """(main's median time, the new one's, the median of the per-pair ratios)."""
    eq, system = operating_point(model, PRELOAD)
    x_eq, observers = model.initial_state(eq), engine_for(model).observers
    new = lambda: plan_cases(system, x_eq, F, A, rtol=RTOL, observers=observers)  # noqa: E731
    old = lambda: plan_frozen.plan_cases(system, x_eq, F, A, rtol=RTOL, observers=observers)  # noqa: E731
    # main rounds y = c z by batch position at 19 states (see HarmonicDrive): compare with main's
    # plan of each case alone, its per-case value
    alone = [plan_frozen.plan_cases(system, x_eq, F[i:i + 1], A[i:i + 1], rtol=RTOL, observers=observers)
             for i in range(F.size)]
    for name, got in zip(plan_frozen.FIELDS, _fields(new())):
        want = np.concatenate([a[name] for a in alone])
        if not np.array_equal(got, want):
            raise SystemExit(f"{model.name}: field {name} differs from main's plan")
    for _ in range(3):
        old(), new()
    t_old, t_new = np.empty(reps), np.empty(reps)
    for i in range(reps):
        t0 = time.perf_counter()
        old()
        t1 = time.perf_counter()
        new()
        t2 = time.perf_counter()
        t_old[i], t_new[i] = t1 - t0, t2 - t1
    return np.median(t_old), np.median(t_new), np.median(t_old / t_new)


def main(argv):
    reps = int(argv[argv.index("--reps") + 1]) if "--reps" in argv else 400
    print("load: %.2f %.2f %.2f (1, 5, 15 min)" % os.getloadavg())
    sweep_f, sweep_a = np.repeat(np.geomspace(1.0, 100.0, 40), 2), np.tile([1e-4, 1e-3], 40)
    wide_f, wide_a = np.repeat(np.geomspace(1.0, 100.0, 100), 10), np.tile(np.geomspace(1e-4, 2e-3, 10), 100)
    wang = load_model("wang2005")
    for model, F, A, r in ((MountModel(parse_mount(LUMPED, where="bench")), sweep_f, sweep_a, reps),
                           (wang, sweep_f, sweep_a, reps), (wang, wide_f, wide_a, max(5, reps // 40))):
        o, n, ratio = bench(model, F, A, r)
        print(f"{model.name:24s} n = {model.compiled.n_states:2d}, {F.size:4d} cases: plan_cases main {o * 1e3:7.3f} ms, "
              f"now {n * 1e3:7.3f} ms, median ratio main/now {ratio:5.2f} ({r} interleaved pairs)")


if __name__ == "__main__":
    main(sys.argv[1:])
