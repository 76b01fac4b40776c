"""The rig's hot path: fixed-step RK4 over many imposed-displacement cases at once.

Every case c follows the imposed compression

    x_c(t) = d0_c + X_c (1 - cos w_c t),   v_c(t) = X_c w_c sin w_c t,

(the paper's x = X cos(2 pi f t) - X applied to the top, compression positive), starting from the
state given. The loop is compiled by numba once per mount model and runs all cases interleaved,
so the generated network kernel (``kernel_many``) sees one column per case. It accumulates the
first-harmonic sums of force and deflection over each case's analysis window and, optionally,
records outputs every few steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["StepPlan", "plan_steps", "settle_time_constant", "Engine"]


@dataclass(frozen=True)
class StepPlan:
    """Per-case step size and counts; analysis is over steps [settle_steps, total_steps)."""

    dt: np.ndarray
    steps_per_cycle: np.ndarray
    settle_steps: np.ndarray
    total_steps: np.ndarray
    settle_cycles: np.ndarray
    analysis_cycles: int


def settle_time_constant(poles: np.ndarray) -> tuple[float, float]:
    """(slowest, fastest) decay time constants of a linearisation, skipping conserved modes.

    A displacement-driven mount has a zero pole (the fluid volume balance is conserved); it carries
    the mean, not the first harmonic, so it does not delay settling.
    """
    p = np.asarray(poles)
    if p.size == 0:
        return 0.0, math.inf
    scale = np.abs(p).max()
    moving = np.abs(p) > 1e-9 * scale
    p = p[moving]
    if p.size == 0:
        return 0.0, math.inf
    if np.any(p.real >= 0):
        raise ValueError(f"linearised model has unstable or undamped poles {p[p.real >= 0]}: cannot settle")
    return float(1.0 / (-p.real).min()), float(1.0 / np.abs(p).max())


def plan_steps(freq_hz, *, settle_time: float, fastest_time: float, analysis_cycles: int = 2,
               min_steps_per_cycle: int = 64, min_settle_cycles: int = 3) -> StepPlan:
    """A balanced plan: every case gets about the same number of steps.

    Settling lasts ``settle_time`` (and at least ``min_settle_cycles``) whole cycles. High
    frequencies get ``min_steps_per_cycle``; low frequencies, which need few cycles, spend the same
    step budget on a finer step. The step never exceeds half the fastest time constant.
    """
    f = np.asarray(freq_hz, dtype=float)
    settle_cycles = np.maximum(np.ceil(settle_time * f), min_settle_cycles).astype(np.int64)
    cycles = settle_cycles + analysis_cycles
    budget = int((cycles * min_steps_per_cycle).max())
    spc = np.maximum.reduce([
        np.full(f.shape, min_steps_per_cycle, dtype=np.int64),
        np.ceil(budget / cycles).astype(np.int64),
        np.ceil(1.0 / (f * 0.5 * fastest_time)).astype(np.int64) if math.isfinite(fastest_time) else np.zeros(f.shape, np.int64),
    ])
    return StepPlan(1.0 / (f * spc), spc, settle_cycles * spc, cycles * spc, settle_cycles, analysis_cycles)


class Engine:
    """numba RK4 over cases for one compiled mount model (compiled on first use, then reused)."""

    def __init__(self, compiled, *, input_index: tuple[int, int, int]):
        import numba

        kernel_many = compiled.njit().kernel_many
        nx, ny, nu = compiled.n_states, len(compiled.outputs), len(compiled.inputs)
        iv, ix, ip = input_index
        self.nx, self.ny, self.nu = nx, ny, nu

        @numba.njit(cache=False)
        def inputs_at(u, co, si, d0, X, w, P):
            for c in range(co.shape[0]):
                u[iv, c] = X[c] * w[c] * si[c]
                u[ix, c] = d0[c] + X[c] * (1.0 - co[c])
                if ip >= 0:
                    u[ip, c] = P[c]

        @numba.njit(cache=False)
        def run(x, dt, total, settle, d0, X, w, P, acc, hist, hist_start, hist_every, start, stop):
            n = x.shape[1]
            k1 = np.empty((nx, n))
            k2 = np.empty((nx, n))
            k3 = np.empty((nx, n))
            k4 = np.empty((nx, n))
            xt = np.empty((nx, n))
            y = np.empty((ny, n))
            u = np.empty((nu, n))
            tt = np.empty(n)
            co, si = np.empty(n), np.empty(n)
            co2, si2 = np.empty(n), np.empty(n)
            # the phase advances by w dt/2 per half step: rotate instead of calling sin and cos
            # three times (the exact phase is taken afresh at the start of every step)
            ch, sh = np.cos(0.5 * w * dt), np.sin(0.5 * w * dt)
            H = hist.shape[0]
            for step in range(start, stop):
                for c in range(n):
                    tt[c] = step * dt[c]
                    ph = w[c] * tt[c]
                    co[c] = math.cos(ph)
                    si[c] = math.sin(ph)
                inputs_at(u, co, si, d0, X, w, P)
                kernel_many(tt, x, u, k1, y)
                for c in range(n):
                    if settle[c] <= step < total[c]:
                        acc[0, c] += y[0, c] * co[c]
                        acc[1, c] += y[0, c] * si[c]
                        acc[2, c] += u[ix, c] * co[c]
                        acc[3, c] += u[ix, c] * si[c]
                    if H > 0 and step >= hist_start[c]:
                        k = step - hist_start[c]
                        if k % hist_every == 0 and k // hist_every < H:
                            r = k // hist_every
                            for j in range(ny):
                                hist[r, j, c] = y[j, c]
                            for j in range(nx):
                                hist[r, ny + j, c] = x[j, c]
                for c in range(n):
                    tt[c] = (step + 0.5) * dt[c]
                    co2[c] = co[c] * ch[c] - si[c] * sh[c]
                    si2[c] = si[c] * ch[c] + co[c] * sh[c]
                    for i in range(nx):
                        xt[i, c] = x[i, c] + 0.5 * dt[c] * k1[i, c]
                inputs_at(u, co2, si2, d0, X, w, P)
                kernel_many(tt, xt, u, k2, y)
                for c in range(n):
                    for i in range(nx):
                        xt[i, c] = x[i, c] + 0.5 * dt[c] * k2[i, c]
                kernel_many(tt, xt, u, k3, y)
                for c in range(n):
                    tt[c] = (step + 1.0) * dt[c]
                    co[c] = co2[c] * ch[c] - si2[c] * sh[c]
                    si[c] = si2[c] * ch[c] + co2[c] * sh[c]
                    for i in range(nx):
                        xt[i, c] = x[i, c] + dt[c] * k3[i, c]
                inputs_at(u, co, si, d0, X, w, P)
                kernel_many(tt, xt, u, k4, y)
                for c in range(n):
                    h6 = dt[c] / 6.0
                    for i in range(nx):
                        x[i, c] += h6 * (k1[i, c] + 2.0 * k2[i, c] + 2.0 * k3[i, c] + k4[i, c])
            return 0

        self._run = run

    def run(self, x0, plan: StepPlan, *, d0, amp, freq_hz, preload, history_steps: int = 0, history_every: int = 1,
            history_start=None, progress=None, chunks: int = 1):
        """Integrate all cases; returns (first-harmonic K* per case, final states, history or None).

        ``x0`` is (N, nx). History, if asked, holds outputs then states, shape (H, ny + nx, N),
        sampled every ``history_every`` steps from ``history_start`` (default: the last H samples).
        ``progress`` (a callable of the fraction done) is called after each of ``chunks`` pieces.
        """
        n = len(plan.dt)
        x = np.ascontiguousarray(np.asarray(x0, dtype=float).T.copy())
        acc = np.zeros((4, n))
        hist = np.zeros((history_steps, self.ny + self.nx, n))
        if history_start is None:
            history_start = plan.total_steps - history_steps * history_every
        hstart = np.broadcast_to(np.asarray(history_start, dtype=np.int64), (n,)).copy()
        f = lambda a: np.ascontiguousarray(np.broadcast_to(np.asarray(a, float), (n,)))  # noqa: E731
        args = (f(plan.dt), plan.total_steps.astype(np.int64), plan.settle_steps.astype(np.int64), f(d0), f(amp),
                f(2 * np.pi * np.asarray(freq_hz, float)), f(preload))
        total = int(plan.total_steps.max())
        edges = np.linspace(0, total, max(1, chunks) + 1).astype(np.int64)
        for a, b in zip(edges[:-1], edges[1:]):
            self._run(x, *args, acc, hist, hstart, int(history_every), int(a), int(b))
            if progress is not None:
                progress(b / total)
        K = (acc[0] - 1j * acc[1]) / (acc[2] - 1j * acc[3])
        return K, x.T.copy(), (hist if history_steps else None)
