"""The rig's per-case planning (``plan_cases``: step plan, periodic start, quasi-Newton start)
against main's, frozen in tests/rig/plan_frozen.py, on the 80 cases of bench/sweep.py (40
frequencies geomspace(1, 100) x 0.1 and 1 mm, 800 N, rtol 1e-5) of its lumped mount (3 states)
and of wang2005 (19 states), and on 1000 cases of wang2005 (100 frequencies x 10 amplitudes
0.1-2 mm, a sweep whose amplitudes share each frequency's plan).

Baseline (the frozen numpy planner) and candidate (the compiled one, hdm_mj.rig.planning_kernels)
alternate call by call (so a change of machine load hits both alike), ``--reps`` times each;
printed: each one's median time and the median of the per-pair ratios old / new, and first how
far the two plans are apart (step counts differing, largest deviation of H0 of a case with equal
counts, in units of its largest entry): the compiled planner's balanced solves are exact to
rounding where the frozen one's raw solves are not (tests/rig/test_plan_bits.py proves both over
a wider sweep). The candidate is compiled (or loaded from numba's cache) before the timing.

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
    """(the frozen planner's median time, the compiled one's, the median of the per-pair ratios)."""
    eq, system = operating_point(model, PRELOAD)
    x_eq, observers = model.initial_state(eq), engine_for(model).observers
    new = lambda: plan_cases(system, x_eq, F, A, rtol=RTOL, observers=observers)  # noqa: E731
    old = lambda: plan_frozen.plan_cases(system, x_eq, F, A, rtol=RTOL, observers=observers)  # noqa: E731
    alone = [plan_frozen.plan_cases(system, x_eq, F[i:i + 1], A[i:i + 1], rtol=RTOL, observers=observers)
             for i in range(F.size)]
    got = dict(zip(plan_frozen.FIELDS, _fields(new())))
    want = {k: np.concatenate([a[k] for a in alone]) for k in plan_frozen.FIELDS}
    same = got["steps_per_period"] == want["steps_per_period"]
    g, w = got["newton"][same].reshape(same.sum(), -1), want["newton"][same].reshape(same.sum(), -1)
    dev = (np.abs(g - w).max(axis=1) / np.abs(w).max(axis=1)).max() if same.any() else 0.0
    print(f"  {model.name}: {np.count_nonzero(~same)} of {F.size} cases with other step counts; H0 of the others "
          f"within {dev:.1e} of the frozen planner's")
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
        print(f"{model.name:24s} n = {model.compiled.n_states:2d}, {F.size:4d} cases: plan_cases frozen {o * 1e3:7.3f} ms, "
              f"compiled {n * 1e3:7.3f} ms, median ratio frozen/compiled {ratio:5.2f} ({r} interleaved pairs)")


if __name__ == "__main__":
    main(sys.argv[1:])
