"""A division by zero inside the network's kernel, in the rig: the case ends diverged, never a number.

The kernels run with numpy's error model (:mod:`hdm_mj.network.jit`): where a law divides by zero
the kernel gives inf or NaN instead of raising (which stopped the whole run, every other case
with it). The engine must report that case as diverged with K NaN, and the cases beside it must
be what they are alone. A record (the static test's path) gives the non-finite samples, which
``static_test`` refuses (``ComputationError``).
"""

import math

import numpy as np

from hdm_mj.network import Capacitor, FlowSource, Network, OneJunction, Resistor, ZeroJunction
from hdm_mj.rig.engine import CaseBatch, Engine
from hdm_mj.rig.lanes import DIVERGED, SETTLED

COMPLIANCE, CONDUCTANCE = 1e-6, 1e-4  # the Maxwell branch's time constant C / G: 10 ms


def conductance_dividing_by_effort(e):
    """G e, written as G e^2 / e: 0/0 (NaN) at e = 0 exactly, the same number elsewhere."""
    return CONDUCTANCE * (e * e) / e


def maxwell_mount():
    """A spring on the top in parallel with a Maxwell branch (compliance, then the damper)."""
    net = Network("maxwell_dividing")
    top = net.add(OneJunction("top"))
    net.bond(net.add(FlowSource("drive", input="v", integral_input="x")), top)
    net.bond(top, net.add(Capacitor("k", stiffness=2e5)))
    branch = net.add(ZeroJunction("branch"))
    net.bond(top, branch)
    net.bond(branch, net.add(Capacitor("c", compliance=COMPLIANCE)))
    net.bond(branch, net.add(Resistor("r", conductance_law=conductance_dividing_by_effort)))
    return net.compile(outputs=["drive.e"])


def batch(x0):
    N = len(x0)
    omega = 2 * math.pi * 10.0
    return CaseBatch(x0=np.array(x0, float).reshape(N, 1), d0=np.zeros(N), amp=np.full(N, 1e-3),
                     omega=np.full(N, omega), preload=np.zeros(N), steps_per_period=np.full(N, 256),
                     min_windows=np.full(N, 2), max_windows=np.full(N, 60), newton=-np.ones((N, 1, 1)),
                     scales=np.ones((N, 1)), rtol=np.full(N, 1e-6),
                     decay=np.full(N, math.exp(-2 * math.pi / omega / (COMPLIANCE / CONDUCTANCE))))


def engine(c):
    return Engine(c, input_index=(c.input_index("v"), c.input_index("x"), -1), force_output=0)


def test_a_case_whose_kernel_divides_by_zero_ends_diverged_and_its_neighbours_are_unchanged():
    """From q_c = 0 the branch's effort is exactly 0 at the first evaluation, at every step the
    restarts try: diverged, K NaN. From q_c = 1e-9 m it never is: settled, the same bits as alone."""
    c = maxwell_mount()
    eng = engine(c)
    both = eng.run(batch([0.0, 1e-9]), lanes=2)
    assert both.status[0] == DIVERGED and np.isnan(both.K[0])
    assert both.status[1] == SETTLED and np.isfinite(both.K[1])
    alone = eng.run(batch([1e-9]))
    assert alone.K[0] == both.K[1] and np.array_equal(alone.x_end, both.x_end[1:])


def test_a_record_through_a_division_by_zero_gives_non_finite_samples():
    c = maxwell_mount()
    ys, xs, x_end = engine(c).record(np.zeros(1), d0=0.0, amp=1e-3, omega=2 * math.pi * 10.0, preload=0.0,
                                     steps_per_period=64, periods=1)
    assert not np.isfinite(ys).all() and not np.isfinite(x_end).all()
