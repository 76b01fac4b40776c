"""Step planning of harmonic time runs: each case its own step, start and settling budget.

A harmonic case (frequency f, amplitude X, preload P) is integrated with fixed-step RK4 at a whole
number n of steps per period. Its plan comes from the mount linearised at its preload
(:class:`~hdm_mj.rig.linear.DrivenLinearSystem`):

- **step**: the smallest n whose RK4 periodic response of the linear model differs from the exact
  response by at most the case's share of the tolerance (computed exactly for the discrete map,
  so resonances, lightly damped modes and fast branches all count), subject to a stability margin
  on every pole (|R(h lambda)| <= |exp(h lambda)|^(1/2));
- **start**: the periodic solution of the linear model (its mean part at the mean deflection
  plus its harmonic part at t = 0), with every conserved quantity (the fluid volume balance) set
  to its value at the preload equilibrium, so the nonlinear run starts where the linear one would
  have settled and converges to the same steady state as a start from rest;
- **settling**: quasi-Newton steps of the period map start from the linear model's (see
  :mod:`hdm_mj.rig.engine`); the window budget is that of the linear model's natural decay
  from the start to the tolerance (a case needing more is reported as unsettled).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .lanes import RESOLUTION_SHARE, RICHARDSON_DIVISOR
from .linear import CONSERVED_POLE_RATIO, DrivenLinearSystem, matrix_powers, rk4_amplification, settle_time_constant

__all__ = ["StepPlan", "CasePlan", "FixedSettlingPlan", "plan_steps", "plan_cases", "fixed_settling_plan",
           "settle_time_constant", "periodic_start", "DEFAULT_N_TAU",
           "DEFAULT_RTOL", "MIN_STEPS_PER_PERIOD"]

#: default relative tolerance on the complex stiffness of a harmonic case
DEFAULT_RTOL = 1e-5
#: settling length, in slowest time constants, of runs that settle for a fixed time (an external
#: integrator such as MuJoCo's, which cannot take the rig's settling steps): exp(-14) ~ 8e-7 of the
#: initial transient is left
DEFAULT_N_TAU = 14.0
#: fewest steps per period: the first harmonic of a nonlinear force is aliased by harmonics
#: n - 1 and n + 1, negligible from here on
MIN_STEPS_PER_PERIOD = 32
MAX_STEPS_PER_PERIOD = 1 << 20


@dataclass(frozen=True)
class StepPlan:
    """Per case: step size, steps per period and window budget (one window = one period)."""

    dt: np.ndarray
    steps_per_period: np.ndarray
    min_windows: np.ndarray
    max_windows: np.ndarray
    linear_error: np.ndarray  # RK4 error of the linear model's K at 2 n0 (relative)
    decay: np.ndarray  # the linear model's natural contraction over one period

    @property
    def max_steps(self) -> np.ndarray:
        return self.steps_per_period * self.max_windows


def _moving_poles(system: DrivenLinearSystem) -> np.ndarray:
    p = system.poles()
    return p[np.abs(p) > CONSERVED_POLE_RATIO * np.abs(p).max()] if p.size else p


#: the step counts per period the stability search tries, in order (32, then each 1.25 times the
#: last, rounded up), and the count it gives a case none of the first 64 suits
_TRIED = [MIN_STEPS_PER_PERIOD]
for _ in range(64):
    _TRIED.append(math.ceil(_TRIED[-1] * 1.25))
_TRIED = np.array(_TRIED, np.int64)


def _stable_steps(freq: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """Fewest steps per period with |R(h lambda)| <= |exp(h lambda)|^(1/2) on every pole: of the
    counts in :data:`_TRIED`, the first that suits every pole.

    The counts are tried a few at a time (2, then 4, 8, ...) for the cases not yet placed, on the
    two fastest poles first (they decide most tries); the others are checked only where those
    pass, and only at each case's first such count until one suits all. Each check is the same
    arithmetic on the same numbers as trying the counts one by one on all poles.
    """
    n = np.full(freq.shape, MIN_STEPS_PER_PERIOD, np.int64)
    if poles.size == 0:
        return n
    order = np.argsort(-np.abs(poles), kind="stable")
    lead, rest = poles[order[:2]], poles[order[2:]]
    todo, k0, width = np.arange(freq.size), 0, 2
    while todo.size and k0 < 64:
        tried = _TRIED[k0:min(k0 + width, 64)]
        h = 1.0 / (freq[todo][:, None] * tried[None, :])
        ok = ~_unstable(h, lead)
        first = np.where(ok.any(axis=1), ok.argmax(axis=1), -1)
        # each case's first count the lead poles suit, checked on the others: where they fail, its next
        pending = np.flatnonzero(first >= 0) if rest.size else first[:0]
        while pending.size:
            pending = pending[_unstable(h[pending, first[pending]], rest)]
            ok[pending, first[pending]] = False
            first[pending] = np.where(ok[pending].any(axis=1), ok[pending].argmax(axis=1), -1)
            pending = pending[first[pending] >= 0]
        placed = first >= 0
        n[todo[placed]] = tried[first[placed]]
        todo, k0, width = todo[~placed], k0 + tried.size, 2 * width
    n[todo] = _TRIED[64]
    return n


def _unstable(h: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """Whether |R(h lambda)| > |exp(h lambda)|^(1/2) on any of ``poles``, for each step in ``h``."""
    z = h[..., None] * poles
    return np.any(np.abs(rk4_amplification(z)) > np.exp(0.5 * z.real), axis=-1)


def plan_steps(freq_hz, system: DrivenLinearSystem, *, rtol: float = DEFAULT_RTOL,
               min_steps_per_period: int = MIN_STEPS_PER_PERIOD, min_windows: int = 2) -> StepPlan:
    """The per-case plan of harmonic runs at ``freq_hz`` of a mount linearised as ``system``.

    ``steps_per_period`` is the coarse level n0 of the engine (which then runs 2 n0, and finer if
    its error estimate asks for it): 2 n0 is the fewest steps for which the linear model's RK4
    error in K lets the engine's estimate pass (:data:`~hdm_mj.rig.lanes.RESOLUTION_SHARE` of
    ``rtol``, the estimate being |K(n0) - K(2 n0)| / 7 and RK4's smooth error falling as n^-4),
    and n0 itself keeps RK4 comfortably stable on every pole. The window budget per level is the
    linear natural decay from the start to ``rtol``.
    """
    f = np.atleast_1d(np.asarray(freq_hz, float))
    return _plan_steps(f, system.harmonic(2 * np.pi * f), rtol, min_steps_per_period, min_windows)[0]


def _plan_steps(f, drive, rtol, min_steps_per_period, min_windows, *, orbit: bool = False):
    """(StepPlan, and with ``orbit`` the RK4 orbit Z and step map R of each case at its n0)."""
    if not (rtol > 0 and math.isfinite(rtol)):
        raise ValueError(f"rtol = {rtol!r}: expected a finite relative tolerance > 0")
    system = drive.system
    target = 0.9 * RESOLUTION_SHARE * rtol * RICHARDSON_DIVISOR / 15.0
    _, K_exact = drive.exact()
    size_exact = np.abs(K_exact)
    stable = np.maximum(_stable_steps(f, _moving_poles(system)), min_steps_per_period)
    n = 2 * stable
    Z0 = R0 = None
    if orbit:
        Z0, R0 = np.empty((f.size, system.n), complex), np.empty((f.size, system.n, system.n))
        at_n0 = np.zeros(f.shape, bool)  # Z0, R0 hold the case's orbit at its final n0
    # a case's response depends on its own n only (see HarmonicDrive), so once its error meets the
    # target it is final and only the cases still short are evaluated again
    todo = None  # None: every case (no gathers on the first pass)
    for _ in range(8):
        f_t, n_t = (f, n) if todo is None else (f[todo], n[todo])
        dt = 1.0 / (f_t * n_t)
        if orbit:
            # each case also at the n0 its n gives, should n be final (the orbit at n0 that
            # plan_cases needs), in the same call: at 3 states numpy's per-call cost is the time
            m = f_t.size
            pair = drive.take(np.tile(np.arange(m) if todo is None else todo, 2))
            n0 = np.maximum(stable if todo is None else stable[todo], (n_t + 1) // 2)
            Z, R = pair.rk4_orbit_and_step_map(np.concatenate([dt, 1.0 / (f_t * n0)]))
            K = pair.output(Z[:m], first=m)
        else:
            _, K, _ = (drive if todo is None else drive.take(todo)).rk4(dt)
        if todo is None:
            err = e = np.abs(K - K_exact) / size_exact
        else:
            e = np.abs(K - K_exact[todo]) / size_exact[todo]
            err[todo] = e
        short = e > target
        if orbit:
            done = ~short
            final = np.flatnonzero(done) if todo is None else todo[done]
            Z0[final], R0[final], at_n0[final] = Z[m:][done], R[m:][done], True
        if not short.any():
            break
        todo, e = np.flatnonzero(short) if todo is None else todo[short], e[short]
        # RK4's error falls as n^-4; aim a little beyond the target
        grow = np.ceil(n[todo] * 1.05 * (e / target) ** 0.25).astype(np.int64)
        n[todo] = np.minimum(np.maximum(grow, n[todo] + 1), MAX_STEPS_PER_PERIOD)
    n0 = np.maximum(stable, (n + 1) // 2)
    slow, _ = system.settle_time_constants()
    natural = np.ceil(math.log(1.0 / rtol) * slow * f).astype(np.int64) + 2
    steps = StepPlan(1.0 / (f * n0), n0, np.full(f.shape, min_windows, np.int64), np.maximum(natural, min_windows + 1),
                     err, np.exp(-1.0 / (f * slow)) if slow > 0 else np.zeros(f.shape))
    if orbit and not at_n0.all():  # still short after the last growth
        rest = np.flatnonzero(~at_n0)
        Z0[rest], R0[rest] = drive.take(rest).rk4_orbit_and_step_map(steps.dt[rest])
    return steps, Z0, R0


@dataclass(frozen=True)
class CasePlan:
    """A :class:`StepPlan` with each case's start state and quasi-Newton start (see the module
    docstring and :mod:`hdm_mj.rig.engine`)."""

    steps: StepPlan
    x0: np.ndarray  # (N, n) start states
    newton: np.ndarray  # (N, n, n) scaled inverse-Jacobian start H0
    scales: np.ndarray  # (N, n) state scales D


@dataclass(frozen=True)
class FixedSettlingPlan:
    """Step and counts of runs settled for a fixed time; analysis over steps [settle_steps, total_steps)."""

    dt: np.ndarray
    steps_per_cycle: np.ndarray
    settle_steps: np.ndarray
    total_steps: np.ndarray
    settle_cycles: np.ndarray
    analysis_cycles: int


def fixed_settling_plan(freq_hz, *, settle_time: float, fastest_time: float, analysis_cycles: int = 2,
                        min_steps_per_cycle: int = 64, min_settle_cycles: int = 3) -> FixedSettlingPlan:
    """For an external integrator that settles for a fixed time (MuJoCo): a balanced plan, every
    case about the same number of steps.

    Settling lasts ``settle_time`` (and at least ``min_settle_cycles``) whole cycles. High
    frequencies get ``min_steps_per_cycle``; low frequencies, which need few cycles, spend the same
    step budget on a finer step. The step never exceeds half the fastest time constant. (The rig's
    own runs use :func:`plan_steps` and settle by convergence.)
    """
    f = np.asarray(freq_hz, dtype=float)
    settle_cycles = np.maximum(np.ceil(settle_time * f), min_settle_cycles).astype(np.int64)
    cycles = settle_cycles + analysis_cycles
    budget = int((cycles * min_steps_per_cycle).max())
    spc = np.maximum.reduce([
        np.full(f.shape, min_steps_per_cycle, dtype=np.int64),
        np.ceil(budget / cycles).astype(np.int64),
        np.ceil(1.0 / (f * 0.5 * fastest_time)).astype(np.int64) if math.isfinite(fastest_time)
        else np.zeros(f.shape, np.int64),
    ])
    return FixedSettlingPlan(1.0 / (f * spc), spc, settle_cycles * spc, cycles * spc, settle_cycles, analysis_cycles)


def plan_cases(system: DrivenLinearSystem, x_eq: np.ndarray, freq_hz, amp_m, *, rtol: float = DEFAULT_RTOL,
               observers: np.ndarray | None = None) -> CasePlan:
    """Step plan, start and quasi-Newton start of each case, the RK4 maps at its step computed once.

    ``observers`` (a mask of the states, :func:`~hdm_mj.rig.observers.observer_states`) are left
    out of the quasi-Newton steps: their scale is 0 and their rows and columns of H0 are 0.
    """
    f = np.atleast_1d(np.asarray(freq_hz, float))
    X = np.broadcast_to(np.asarray(amp_m, float), f.shape)
    # a case's plan is a function of its frequency alone (its amplitude only scales its start, and
    # no case's numbers depend on the cases planned beside it): a frequency that several cases
    # share (a sweep's amplitudes) is planned once
    f_plan, shared = np.unique(f, return_inverse=True)
    if f_plan.size == f.size:
        f_plan, shared = f, None
    drive = system.harmonic(2 * np.pi * f_plan)
    steps, Z, R = _plan_steps(f_plan, drive, rtol, MIN_STEPS_PER_PERIOD, 2, orbit=True)
    M = matrix_powers(R, steps.steps_per_period)
    P = system.conserved_projector()
    H0, D = _newton_start(P, Z, M)
    if observers is not None and observers.any():
        H0[:, observers, :], H0[:, :, observers], D[:, observers] = 0.0, 0.0, 0.0
    if shared is not None:
        shared = shared.reshape(f.shape)
        steps = StepPlan(*(getattr(steps, k)[shared] for k in StepPlan.__dataclass_fields__))
        Z, H0, D = Z[shared], H0[shared], D[shared]
    return CasePlan(steps, _periodic_start(system, P, Z, x_eq, X), H0, D)


def _periodic_start(system, P, Z, x_eq, X):
    """Start states on the linear model's RK4-periodic orbit for x = d0 + X (1 - cos w t): the mean
    part is the response to the mean deflection d0 + X, the harmonic part that to -X cos w t at
    t = 0; every conserved quantity is then set back to its value at ``x_eq`` (at t = 0 the
    deflection is d0, as at the equilibrium)."""
    x0 = x_eq[None, :] + X[:, None] * (system.held_state()[None, :] - Z.real)
    # one matrix-vector product per case (a stacked matmul): a single (n, N) product would let BLAS
    # round each case's start differently with the number of cases batched beside it
    return x0 - (P @ (x0 - x_eq[None, :])[:, :, None])[:, :, 0]


def _newton_start(P, Z, M):
    """(H0, D): the engine's step is z <- z_b - D H0 D^-1 (z_e - z_b), H0 = -D^-1 (I - M + P)^-1 D
    with M the linear RK4 period map and P the conserved projector; D is each state's harmonic
    amplitude per unit drive in the linear model."""
    # in place where the old value is not needed again: at 19 states fresh pages cost more than the
    # arithmetic (H0 *= D is S * D: multiplication commutes exactly)
    T = np.eye(P.shape[0]) - M
    T += P
    D = np.abs(Z)
    D = np.where(D > 0, D, 1.0)
    H0 = np.linalg.inv(T)
    H0 *= D[:, None, :]
    np.negative(H0, out=H0)
    H0 /= D[:, :, None]
    return H0, D


def periodic_start(system: DrivenLinearSystem, x_eq: np.ndarray, amp_m, freq_hz, dt) -> np.ndarray:
    """Start states (N, n) on the linear model's RK4-periodic orbit (see :func:`plan_cases`)."""
    X = np.atleast_1d(np.asarray(amp_m, float))
    f = np.broadcast_to(np.asarray(freq_hz, float), X.shape)
    Z, _ = system.rk4_response(2 * np.pi * f, np.broadcast_to(np.asarray(dt, float), X.shape))
    return _periodic_start(system, system.conserved_projector(), Z, x_eq, X)
