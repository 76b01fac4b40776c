"""The rig's 80-case nonlinear sweep against scipy, on the default mount and a lumped mount.

Cases: 40 log-spaced frequencies 1-100 Hz x 0.1 and 1 mm, 800 N preload, on
- ``wang2005``, the default mount (its real state count), and
- a lumped mount with quadratic track loss (R_t = 5e12 Pa s^2/m^6; 3 states).

Three computations of the same K* (first harmonic of force over that of deflection over one
period of the periodic steady state), all on the same compiled right-hand side (the network's
numba kernel):
- **rig**: ``hdm_mj.rig.sweep`` on one core (median of runs interleaved with the baseline), at the
  loosest of its tolerances that keeps |K*| within 1e-6 of the reference;
- **LSODA**, the baseline: scipy's LSODA from the rig's start (``--from-rest``: the paper's, the
  preload equilibrium with the fluid at rest; see :data:`FROM_REST`), period after period until K*
  settles by the same criterion as the rig's (change between periods, scaled by the observed
  contraction, below a quarter of 1e-6), at the FASTEST of its tolerances that keeps |K*| within
  1e-6 (all are run: LSODA is not monotonic in its tolerance across the laws' kinks);
- **DOP853** at rtol 1e-11, the reference: Newton shooting on the period map (Jacobian by finite
  differences of whole periods) from the rig's final state until the orbit is periodic to 1e-12;
  where LSODA settled on another member of a history-dependent family of steady states (residual
  air), its case is checked against the reference shot from LSODA's own final state.
Both rig and LSODA must be within 1e-6 in |K*| of the reference.

Also printed: the rig's nanoseconds per case-step against the scalar floor counted from the
generated code (arithmetic operations of the kernel and its laws along the path taken, times the
CPU cycle measured here, plus the measured cost of each transcendental call and table lookup,
four evaluations per RK4 step plus the stage arithmetic). Targets: ratio >= 1000 (default mount,
lumped mount), >= 200 (default mount, issue 12), ns per case-step within 2x of the floor.

    python bench/sweep.py [--quick] [--default-only | --lumped-only] [--from-rest]   # --quick: 10 frequencies
"""

from __future__ import annotations

import ast
import dataclasses
import math
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from hdm_mj.mount import MountModel, load_model
from hdm_mj.mount.params import parse_mount
from hdm_mj.rig import sweep
from hdm_mj.rig.lanes import CONTRACTION_FLOOR, SETTLE_SHARE
from hdm_mj.rig.harmonic import FORCE, engine_for, harmonic_batch, operating_point
from hdm_mj.rig.observers import observer_states

TARGET_ERROR = 1e-6
PRELOAD = 800.0
LSODA_RTOLS = (1e-7, 1e-8, 1e-9, 1e-10)
RIG_RTOLS = (1e-5, 3e-6, 1e-6, 3e-7)
REFERENCE_RTOL = 1e-11
#: CPU seconds a scipy run may take per case: the default mount at 1 mm and high frequency
#: (cavitating, the vapour floor switching within each period) takes LSODA and DOP853 longer than
#: a bench can wait; such a case is reported, its LSODA time counted at the budget (the ratio is
#: then a lower bound) and, without a reference, left out of the accuracy check
LSODA_BUDGET_S = 20.0
REFERENCE_BUDGET_S = 40.0
LUMPED = {
    "name": "bench_lumped_quadratic",
    "rubber": {"stiffness": 2.5e5, "damping": 100.0},
    "piston": {"area": 5e-3},
    "upper_chamber": {"compliance": 3e-11},
    "lower_chamber": {"compliance": 2e-9},
    "track": {"inertance": 3.8e6, "resistance": 1e8, "quadratic_resistance": 5e12},
}


class OverBudget(Exception):
    """A scipy run spent its CPU budget (a case stiff and kinked enough that it would take hours)."""


class DrivenRHS:
    """The compiled network under the rig's motion, as scipy wants it: z' = f(t, z), z = the
    states, then two quadratures of F cos(w t), F sin(w t) (the first-harmonic sums as integrals),
    for ``columns`` copies of the state at once (the Jacobian columns of the shooting)."""

    def __init__(self, model, f, X, preload, *, columns=1, budget_s=math.inf):
        self.deadline, self.calls = time.process_time() + budget_s, 0
        eq = model.equilibrium(preload)
        self.kernel, self.p = model.compiled.njit().kernel_many, model.compiled.parameters
        self.n, self.m = model.compiled.n_states, columns
        self.iv, self.ix, self.ip = model.input_index()
        self.force = model.compiled.output_names.index(FORCE)
        self.w, self.X, self.d0, self.P = 2 * np.pi * f, X, eq.deflection, preload
        self.u = np.zeros((len(model.compiled.inputs), columns))
        self.dx, self.y = np.zeros((self.n, columns)), np.zeros((len(model.compiled.outputs), columns))
        self.t = np.zeros(columns)

    def __call__(self, t, z):
        self.calls += 1
        if self.calls % 2000 == 0 and time.process_time() > self.deadline:
            raise OverBudget
        n, m = self.n, self.m
        x = np.ascontiguousarray(z[:n * m].reshape(n, m))
        c, s = math.cos(self.w * t), math.sin(self.w * t)
        self.u[self.iv], self.u[self.ix] = self.X * self.w * s, self.d0 + self.X * (1 - c)
        if self.ip >= 0:
            self.u[self.ip] = self.P
        self.t[:] = t
        self.kernel(self.t, x, self.u, self.dx, self.y, self.p)
        F = self.y[self.force, 0]
        return np.concatenate([self.dx.ravel(), [F * c, F * s]])

    def K(self, quad):
        """K* from the quadratures over one period: -2 (I_c - j I_s) / (X T)."""
        T = 2 * np.pi / self.w
        return -2 * (quad[0] - 1j * quad[1]) / (self.X * T)


def _scales(model, f, X, orbit):
    """Absolute scales of the states for both scipy solvers' atol: the larger of the linear
    model's harmonic amplitude and half the state's swing over the rig's settled period
    ``orbit`` (n, samples). A state the linearisation at rest does not move (the free air of the
    cavitation model, the cavitation clock) gets its swing in the nonlinear orbit; with the
    linear amplitude alone its atol was 1e-38 and LSODA crawled (a case took over 15 minutes)."""
    sysl = operating_point(model, PRELOAD)[1]
    Z, K = sysl.response(np.array([2 * np.pi * f]))
    swing = 0.5 * np.ptp(orbit, axis=1)
    return np.maximum(np.maximum(np.abs(Z[0]) * X, swing), 1e-15), abs(K[0]) * X, sysl


def settled_period(model, batch, r, c, samples=64):
    """States (n, samples) over case c's settled period, from the rig's end state."""
    n = int(r.steps_per_period[c])
    _, xs, _ = engine_for(model).record(r.x_end[c], d0=batch.d0[c], amp=batch.amp[c], omega=batch.omega[c],
                                        preload=batch.preload[c], steps_per_period=n, periods=1,
                                        every=max(1, n // samples))
    return xs.T


def lsoda_case(model, f, X, rtol, orbit, start=None, *, max_periods=4000):
    """LSODA from ``start`` (default: the preload equilibrium at rest), period by period until K*
    settles; returns (K*, periods, state at the end: a period boundary, right-hand-side calls),
    K* NaN when the case spent its CPU budget :data:`LSODA_BUDGET_S`."""
    rhs = DrivenRHS(model, f, X, PRELOAD, budget_s=LSODA_BUDGET_S)
    try:
        return (*_lsoda_case(rhs, model, f, X, rtol, orbit, start, max_periods), rhs.calls)
    except OverBudget:
        return complex(np.nan, np.nan), -1, None, rhs.calls


def _lsoda_case(rhs, model, f, X, rtol, orbit, start, max_periods):
    D, Kscale, sysl = _scales(model, f, X, orbit)
    T = 1 / f
    atol = np.concatenate([rtol * D, [rtol * Kscale * T] * 2])
    slow = 1 / min(-p.real for p in sysl.poles() if abs(p) > 1e-9 * np.abs(sysl.poles()).max())
    decay = math.exp(-T / slow)
    rest = model.initial_state(model.equilibrium(PRELOAD))
    z = np.concatenate([rest if start is None else np.asarray(start, float), [0.0, 0.0]])
    K_prev, d_prev, K = None, 0.0, np.nan
    for w in range(max_periods):
        sol = solve_ivp(rhs, (w * T, (w + 1) * T), z, method="LSODA", rtol=rtol, atol=atol)
        z = sol.y[:, -1].copy()
        K = rhs.K(z[-2:])
        z[-2:] = 0.0
        if K_prev is not None:
            change = abs(K - K_prev) / abs(K)
            q = max(change / d_prev if w >= 2 and d_prev > 0 else decay, CONTRACTION_FLOOR)
            if q < 1 and change * q / (1 - q) <= SETTLE_SHARE * TARGET_ERROR:
                return K, w + 1, z[:-2]
            d_prev = change
        K_prev = K
    return K, max_periods, z[:-2]


def _period(rhs, z, T, atol):
    # t_eval: keep the end only (the default keeps every step: gigabytes for the shooting columns)
    sol = solve_ivp(rhs, (0.0, T), z, method="DOP853", rtol=REFERENCE_RTOL, atol=atol, t_eval=[T])
    return sol.y[:, -1]


def dop853_reference(model, f, X, z_start, orbit, *, iterations=6):
    """:func:`_dop853_reference`, or (NaN, inf) when it spends its CPU budget :data:`REFERENCE_BUDGET_S`."""
    try:
        return _dop853_reference(model, f, X, z_start, orbit, iterations)
    except OverBudget:
        return complex(np.nan, np.nan), math.inf


def _dop853_reference(model, f, X, z_start, orbit, iterations):
    """K* of the periodic orbit: Newton shooting with DOP853 (Jacobian of the period map by
    forward differences of whole periods, conserved fluid volume kept; the counters no derivative
    reads, such as the cavitation clock, left out); returns (K*, residual)."""
    n = model.compiled.n_states
    D, Kscale, sysl = _scales(model, f, X, orbit)
    periodic = ~observer_states(model.compiled)
    T = 1 / f
    P = sysl.conserved_projector()
    rhs = DrivenRHS(model, f, X, PRELOAD, columns=n + 1, budget_s=REFERENCE_BUDGET_S)
    atol = np.concatenate([np.tile(REFERENCE_RTOL * D[:, None], (1, n + 1)).ravel(), [REFERENCE_RTOL * Kscale * T] * 2])
    z = np.asarray(z_start, float).copy()
    eps = 1e-7 * D
    residual = np.inf
    for _ in range(iterations):
        cols = np.tile(z[:, None], (1, n + 1))
        cols[np.arange(n), np.arange(1, n + 1)] += eps
        end = _period(rhs, np.concatenate([cols.ravel(), [0.0, 0.0]]), T, atol)[:n * (n + 1)].reshape(n, n + 1)
        F = np.where(periodic, end[:, 0] - z, 0.0)
        residual = float(np.max(np.abs(F) / D))
        if residual < 1e-12:
            break
        J = (end[:, 1:] - end[:, :1]) / eps[None, :]
        z = z + np.linalg.solve(np.eye(n) - J + P, F)
    one = DrivenRHS(model, f, X, PRELOAD, budget_s=REFERENCE_BUDGET_S)
    end = _period(one, np.concatenate([z, [0.0, 0.0]]), T, np.concatenate([REFERENCE_RTOL * D,
                                                                         [REFERENCE_RTOL * Kscale * T] * 2]))
    return one.K(end[-2:]), residual


# -- the scalar floor -------------------------------------------------------------------------
TRANSCENDENTAL = {"log10", "log", "exp", "sqrt", "pow", "sin", "cos", "atan2"}
TABLE_LOOKUP = {"interp", "searchsorted"}


def _expression_ops(tree) -> tuple[int, dict]:
    flops, calls = 0, {}
    for node in ast.walk(tree):
        if isinstance(node, ast.BinOp):
            if isinstance(node.op, ast.Pow):
                calls["pow"] = calls.get("pow", 0) + 1
            else:
                flops += 1
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            flops += 1
        elif isinstance(node, ast.AugAssign):
            flops += 1
        elif isinstance(node, ast.Compare):
            flops += len(node.ops)
        elif isinstance(node, ast.Call):
            name = node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", "")
            if name in TRANSCENDENTAL or name in TABLE_LOOKUP:
                calls[name] = calls.get(name, 0) + 1
            elif name == "abs":
                flops += 1
    return flops, calls


def _line_ops(line: str) -> tuple[int, dict]:
    """Arithmetic operations of one executed source line, and its calls to costlier functions
    (a condition line counts its test; loop headers, returns of a name and ``else`` count nothing)."""
    text = line.strip()
    for key in ("if ", "elif ", "while "):
        if text.startswith(key):
            return _expression_ops(ast.parse(text[len(key):].rstrip(":"), mode="eval"))
    if text.startswith(("for ", "def ", "else", "return 0")) or not text or text.startswith("#"):
        return 0, {}
    if text.startswith("return "):
        text = text[len("return "):]
    try:
        return _expression_ops(ast.parse(text))
    except SyntaxError:
        return 0, {}


def count_kernel(model, x, u) -> tuple[int, dict]:
    """Operations executed by one evaluation of the generated kernel and its laws at (x, u),
    counted line by line from their source along the path taken (sys.settrace). The wrapper that
    binds a law's constants (``ScalarLaw.__call__``) is not part of the compiled path and is skipped."""
    import inspect
    import linecache

    c = model.compiled
    gen = c.source.splitlines()
    flops, calls = 0, {}

    def tracer(frame, event, arg):
        nonlocal flops
        code = frame.f_code
        if code.co_name == "__call__" and code.co_filename.endswith("network/laws.py"):
            return None
        if event == "line":
            if code.co_filename == c.kernel.__code__.co_filename:
                line = gen[frame.f_lineno - 1]
            else:
                line = linecache.getline(inspect.getsourcefile(code) or code.co_filename, frame.f_lineno)
            f_, k_ = _line_ops(line)
            flops += f_
            for k, v in k_.items():
                calls[k] = calls.get(k, 0) + v
        return tracer

    dx, y = np.zeros(c.n_states), np.zeros(len(c.outputs))
    sys.settrace(tracer)
    try:
        c.kernel(0.0, x, u, dx, y, c.parameter_values)
    finally:
        sys.settrace(None)
    return flops, calls


def measured_costs() -> dict:
    """ns per cycle (a dependent integer add chain) and per call of each costly function."""
    import numba

    @numba.njit
    def cycle(n):
        a = 0
        for i in range(n):
            a = (a + i) ^ 1
        return a

    @numba.njit
    def calls(n, which):
        s, v = 0.0, 1.000001
        t = np.linspace(0.0, 1.0, 10)
        for i in range(n):
            v = v * 1.0000001
            if which == 0:
                s += math.log10(v)
            elif which == 1:
                s += math.sqrt(v)
            elif which == 2:
                s += v ** 0.9
            elif which == 3:
                s += math.exp(-v)
            elif which == 4:
                s += np.searchsorted(t, v - 1.0)
            else:
                s += v
        return s

    n = 2_000_000
    cycle(10), calls(10, 0)

    def best(fn, *a):  # CPU time, fastest of five: the least disturbed by other processes
        ts = []
        for _ in range(5):
            t0 = time.process_time()
            fn(*a)
            ts.append(time.process_time() - t0)
        return min(ts) / n * 1e9

    base = best(calls, n, 9)
    out = {"cycle": best(cycle, n) / 2}  # two dependent integer operations per iteration
    for k, name in enumerate(("log10", "sqrt", "pow", "exp", "searchsorted")):
        out[name] = max(best(calls, n, k) - base, out["cycle"])
    out["log"], out["interp"] = out["log10"], out["searchsorted"] + 4 * out["cycle"]
    return out


def floor_ns(model, settled, costs, *, samples=8) -> tuple[float, float, dict]:
    """The scalar floor of one RK4 case-step over the sweep (see the module docstring): each case's
    kernel counted at ``samples`` states along its settled period, weighted by the case's steps.
    Returns (ns, operations, costlier calls per evaluation), step-weighted means."""
    batch, r = settled
    eng = engine_for(model)
    nx = model.compiled.n_states
    stage = 13 * nx + 3 * 4 + 2 * 6 + 4  # stage updates, inputs, phase rotations, first-harmonic sums
    w = r.steps / r.steps.sum()
    ns, ops, calls = 0.0, 0.0, {}
    for c in range(w.size):
        n = int(r.steps_per_period[c])
        every = max(1, n // samples)
        _, xs, _ = eng.record(r.x_end[c], d0=batch.d0[c], amp=batch.amp[c], omega=batch.omega[c],
                              preload=batch.preload[c], steps_per_period=n, periods=1, every=every)
        X, wc, d0, P = batch.amp[c], batch.omega[c], batch.d0[c], batch.preload[c]
        phases = 2 * np.pi * every * np.arange(xs.shape[0]) / n
        counted = [count_kernel(model, x, model.inputs(v=X * wc * np.sin(p), x=d0 + X * (1 - np.cos(p)), preload=P))
                   for x, p in zip(xs, phases)]
        f = np.mean([k[0] for k in counted])
        names = {k for _, cl in counted for k in cl}
        cl = {k: float(np.mean([kk.get(k, 0) for _, kk in counted])) for k in names}
        ns += w[c] * (4 * (f * costs["cycle"] + sum(v * costs[k] for k, v in cl.items())) + stage * costs["cycle"])
        ops += w[c] * (4 * f + stage)
        for k, v in cl.items():
            calls[k] = calls.get(k, 0.0) + w[c] * v
    return ns, ops, calls


# -- the comparison ---------------------------------------------------------------------------
def time_rig(model, F, A, rtol, reps=1):
    """CPU seconds of whole sweeps (planning included), of the engine alone and of the planning
    alone (``harmonic_batch``), and the result."""
    sweep(model, F[:2], A[:1], [PRELOAD], rtol=rtol)  # compile outside the timing
    whole, engine, planning, res = [], [], [], None
    for _ in range(reps):
        t0 = time.process_time()
        res = sweep(model, F, A, [PRELOAD], rtol=rtol)
        whole.append(time.process_time() - t0)
        t0 = time.process_time()
        batch = harmonic_batch(model, res.freq_hz, res.amp_m, res.preload_n, rtol=rtol)
        planning.append(time.process_time() - t0)
        t0 = time.process_time()
        engine_for(model).run(batch)
        engine.append(time.process_time() - t0)
    return res, whole, engine, planning


def settled_orbits(model, res, rtol):
    """The rig's cases again, for their states on the settled orbit (a period boundary)."""
    batch = harmonic_batch(model, res.freq_hz, res.amp_m, res.preload_n, rtol=rtol)
    return batch, engine_for(model).run(batch)


def own_orbit_references(model, res, ref, K, ends, orbits):
    """The reference of each case, or, where LSODA's K* misses the rig's orbit's reference but
    LSODA settled, the DOP853 reference of the orbit LSODA settled on: with the residual air of
    the cavitation model the periodic steady state depends on the start (see :data:`FROM_REST`),
    and the accuracy of a solver is judged on the orbit it computed."""
    own = ref.copy()
    miss = np.isfinite(K) & np.isfinite(ref) & (np.abs(np.abs(K) - np.abs(ref)) > TARGET_ERROR * np.abs(ref))
    for i in np.flatnonzero(miss):
        own[i] = dop853_reference(model, res.freq_hz[i], res.amp_m[i], ends[i], orbits[i])[0]
    return own


def abs_error(K, ref):
    """Largest relative error of |K*| over the cases with a reference (NaN K* counts as infinite)."""
    has = np.isfinite(ref)
    e = np.abs(np.abs(K[has]) - np.abs(ref[has])) / np.abs(ref[has])
    return float(np.max(np.where(np.isfinite(e), e, np.inf)))


def bench_mount(name, model, freqs, costs):
    """The rig at the loosest of its tolerances, LSODA at the fastest of its, that keep |K*| within the target of the
    reference, then timed with the rig's runs interleaved between chunks of the baseline."""
    amps = np.array([0.1e-3, 1e-3])
    tight, _, _, _ = time_rig(model, freqs, amps, 0.1 * TARGET_ERROR)
    batch, start = settled_orbits(model, tight, 0.1 * TARGET_ERROR)
    orbits = [settled_period(model, batch, start, c) for c in range(tight.K.size)]
    ref = np.array([dop853_reference(model, f, a, x, o)[0]
                    for f, a, x, o in zip(tight.freq_hz, tight.amp_m, start.x_end, orbits)])
    for rtol in RIG_RTOLS:
        res = sweep(model, freqs, amps, [PRELOAD], rtol=rtol)
        err_rig = abs_error(res.K, ref)
        if err_rig <= TARGET_ERROR:
            break
    rig_whole, rig_engine, rig_planning = [], [], []
    start_batch = harmonic_batch(model, res.freq_hz, res.amp_m, res.preload_n, rtol=rtol)
    runs = []
    for lrtol in LSODA_RTOLS:
        lsoda_t, lsoda_K, periods, ends, calls = [], [], [], [], []
        for i, (f, a) in enumerate(zip(res.freq_hz, res.amp_m)):
            if i % 16 == 0:
                _, w, e, pl = time_rig(model, freqs, amps, rtol)
                rig_whole += w
                rig_engine += e
                rig_planning += pl
            t0 = time.process_time()
            K, p, z_end, n_calls = lsoda_case(model, f, a, lrtol, orbits[i], None if FROM_REST else start_batch.x0[i])
            calls.append(n_calls)
            ends.append(z_end)
            lsoda_t.append(time.process_time() - t0)
            lsoda_K.append(K)
            periods.append(p)
        finished = np.isfinite(np.array(lsoda_K))
        own = own_orbit_references(model, res, ref, np.array(lsoda_K), ends, orbits)
        err = abs_error(np.where(finished, np.array(lsoda_K), own), own)  # over the finished cases
        runs.append((lrtol, float(np.sum(lsoda_t)), err, finished, periods, own, int(np.sum(calls))))
        print(f"  (LSODA rtol {lrtol:g}: {np.sum(lsoda_t):.1f} s CPU, max error {err:.2e}, "
              f"{int((~finished).sum())} cases at the budget)", flush=True)
    # the baseline at its best: the fastest of the tolerances whose finished cases meet the target
    # (LSODA is not monotonic in its tolerance here: across the kinks of the cavitation and friction
    # laws a loose one can take longer than a tight one); if none meets it, the tightest, flagged
    good = [r for r in runs if r[2] <= TARGET_ERROR]
    lrtol, t_lsoda, err_lsoda, finished, periods, own, lsoda_calls = min(good, key=lambda r: r[1]) if good else runs[-1]
    t_rig, t_engine = float(np.median(rig_whole)), float(np.median(rig_engine))
    steps = res.info["steps"]
    ns_step = t_engine / steps * 1e9
    floor, ops, calls = floor_ns(model, settled_orbits(model, res, rtol), costs)
    print(f"\n{name}: {model.compiled.n_states} states, {res.K.size} cases")
    print(f"  rig rtol {rtol:g}, one core, median of {len(rig_whole)}: {t_rig * 1e3:9.1f} ms (engine {t_engine * 1e3:.1f} ms); "
          f"{steps / res.K.size:.0f} steps, {res.info['windows'] / res.K.size:.1f} periods per case; "
          f"settled {int(res.settled.sum())}/{res.K.size}")
    capped = int((~finished).sum())
    bound = ">=" if capped else "  "
    print(f"  LSODA rtol {lrtol:g}, {'from rest' if FROM_REST else 'rig start'}          : {t_lsoda * 1e3:9.1f} ms; "
          f"{np.mean(np.array(periods)[finished]):.1f} periods per finished case; {capped} of {finished.size} cases "
          f"stopped at the {LSODA_BUDGET_S:g} s CPU budget (counted at it)")
    met = "" if err_lsoda <= TARGET_ERROR else f" (LSODA misses the {TARGET_ERROR:g} target even at rtol {lrtol:g})"
    print(f"  speed ratio (CPU time)                : {bound}{t_lsoda / t_rig:7.0f} x{met}")
    print(f"  max |K*| error vs DOP853 {REFERENCE_RTOL:g}     : rig {err_rig:.2e}, LSODA {err_lsoda:.2e} (finished "
          f"cases) (target <= {TARGET_ERROR:g}); {int((~np.isfinite(ref)).sum())} cases without a reference "
          f"(DOP853 over its {REFERENCE_BUDGET_S:g} s budget), not checked; {int(np.sum(own != ref))} LSODA cases "
          f"checked against the reference of the orbit they settled on (history-dependent steady state)")
    print(f"  ns per case-step (engine)             : {ns_step:9.0f}; scalar floor {floor:.0f} ns ({ops:.0f} operations; "
          f"per evaluation {', '.join(f'{k} {v:.1f}' for k, v in sorted(calls.items())) or 'no costly calls'}); "
          f"ratio {ns_step / floor:.2f} (target <= 2)")
    print_budget(model, start_batch, res, t_lsoda, lsoda_calls, t_rig, t_engine, float(np.median(rig_planning)),
                 ns_step, floor)
    return t_lsoda / t_rig


def stability_steps(model, freq_hz) -> np.ndarray:
    """Fewest RK4 steps per period for which every moving pole of the mount linearised at the
    preload is inside RK4's stability region (|R(h lambda)| <= 1): below it any RK4 run diverges."""
    from hdm_mj.rig.linear import moving_poles, rk4_amplification

    p = moving_poles(operating_point(model, PRELOAD)[1].poles())
    n = np.ones(np.shape(freq_hz), np.int64)
    while True:
        bad = np.any(np.abs(rk4_amplification(p[None, :] / (freq_hz * n)[:, None])) > 1.0, axis=1)
        if not bad.any():
            return n
        n[bad] += np.maximum(n[bad] // 64, 1)


def linear_accurate_steps(model, freq_hz, target=TARGET_ERROR) -> np.ndarray:
    """Fewest RK4 steps per period (at least :func:`stability_steps`) at which the mount's model
    linearised at the preload, integrated by RK4, has its periodic K* within ``target`` of its exact
    K* (computed for the discrete map, as the rig's planner does): what a run of the nonlinear mount
    needs at least where it behaves like its linearisation (small amplitudes)."""
    sysl = operating_point(model, PRELOAD)[1]
    w = 2 * np.pi * np.asarray(freq_hz, float)
    _, exact = sysl.response(w)
    n = stability_steps(model, freq_hz).astype(float)
    for _ in range(400):
        _, K = sysl.rk4_response(w, 2 * np.pi / (w * n))
        short = np.abs(K - exact) > target * np.abs(exact)
        if not short.any():
            break
        n[short] = np.ceil(n[short] * 1.02)
    return n


def print_budget(model, batch, res, t_lsoda, lsoda_calls, t_rig, t_engine, t_planning, ns_step, floor):
    """What a 1000x ratio asks of the rig, in steps per case at its measured cost per case-step,
    against three counts of steps per case:
    - the fewest the rig's certified schedule can take: two windows at each of the two levels the
      plan gives every case (one window cannot show K settled, one level cannot estimate the step's
      error), if every case settled at once;
    - two periods at the fewest steps for which the mount's linearisation meets 1e-6 under RK4
      (:func:`linear_accurate_steps`): any fixed-step RK4 run started on the linearisation's
      orbit, which misses the nonlinear one by more than 1e-6 in every case (printed), so one
      window must correct the start before one can give K*; no estimate of the step's error;
    - one period at RK4's stability limit (:func:`stability_steps`);
    - the rig's own steps from a start on its settled orbit (its end states), with its plan and
      linear quasi-Newton start unchanged: what the best start any planner could compute would
      leave of the engine's steps (the windows that certify K* settled and resolved)."""
    N = res.K.size
    n0 = batch.steps_per_period.astype(float)
    budget = t_lsoda / 1000 / N
    planning, rest = t_planning / N, (t_rig - t_engine - t_planning) / N
    allowed = (budget - planning - rest) / (ns_step * 1e-9)
    fewest = float(np.mean(2 * n0 + 2 * 2 * n0))
    taken = res.info["steps"] / N
    two_linear = float(np.mean(2 * linear_accurate_steps(model, res.freq_hz)))
    stable = float(np.mean(stability_steps(model, res.freq_hz)))
    _, K_linear = operating_point(model, PRELOAD)[1].response(2 * np.pi * res.freq_hz)
    start_off = float(np.min(np.abs(K_linear - res.K) / np.abs(res.K)))
    ratio_at = lambda steps, ns, over: t_lsoda / (N * (steps * ns * 1e-9 + over))  # noqa: E731
    print(f"  what 1000x asks                       : LSODA {lsoda_calls / N:.0f} right-hand-side calls per case at "
          f"{t_lsoda / max(lsoda_calls, 1) * 1e6:.1f} us each; 1000x leaves {budget * 1e6:.1f} us per case; the "
          f"rig's planning takes {planning * 1e6:.1f} us and the rest of a sweep outside the engine {rest * 1e6:.1f} us, "
          f"leaving {allowed:.0f} case-steps at {ns_step:.0f} ns")
    print(f"  the rig's steps per case              : {taken:.0f} taken ({ratio_at(taken, ns_step, 0.0):.0f} x if nothing "
          f"but the engine took time); the fewest its certified schedule can take "
          f"(2 + 2 windows at its planned levels) {fewest:.0f}: {ratio_at(fewest, ns_step, planning + rest):.0f} x "
          f"({ratio_at(fewest, ns_step, rest):.0f} x with free planning)")
    _, settled = settled_orbits(model, res, res.info["rtol"])
    best = float(engine_for(model).run(dataclasses.replace(batch, x0=settled.x_end)).steps.mean())
    print(f"  from a start on its settled orbit     : {best:.0f} steps per case: "
          f"{ratio_at(best, ns_step, planning + rest):.0f} x ({ratio_at(best, ns_step, rest):.0f} x with free planning)")
    print(f"  any fixed-step RK4 run                : the linearisation's K* misses the nonlinear K* by at least "
          f"{start_off:.1e} in every case, so a run started on its orbit takes one window to correct the start and one "
          f"to give K*: two periods at the linearisation's 1e-6 step, {two_linear:.0f} steps per case, give at most "
          f"{ratio_at(two_linear, ns_step, 0.0):.0f} x at {ns_step:.0f} ns and {ratio_at(two_linear, floor, 0.0):.0f} x "
          f"at the {floor:.0f} ns floor with free planning (one period at RK4's stability limit alone: {stable:.0f} steps)")


#: LSODA's start: the rig's (the linear model's periodic orbit with the conserved fluid volume of
#: the equilibrium), or with ``--from-rest`` the paper's (the preload equilibrium, fluid at rest).
#: The default mount's steady state depends on its history: a start from rest releases air in its
#: first periods, and the residual air (which does not redissolve, issue 12) stays, so at 1 mm
#: above ~20 Hz LSODA from rest settles on an orbit whose |K*| differs from the rig's by 1.4-1.9e-4
#: (checked with the rig's own RK4 from rest over 60 periods: the offset steady while the period-to-period
#: change fell below 1e-8 up to 44 Hz, 1e-6 to 9e-6 at 70-100 Hz),
#: and the two would not compute the same K*. From the same start they do.
FROM_REST = "--from-rest" in sys.argv


def main():
    quick = "--quick" in sys.argv
    freqs = np.geomspace(1, 100, 10 if quick else 40)
    costs = measured_costs()
    print(f"CPU: {costs['cycle']:.3f} ns per cycle; ns per call: " +
          ", ".join(f"{k} {v:.1f}" for k, v in costs.items() if k != "cycle"))
    ratios = {}
    if "--lumped-only" not in sys.argv:
        ratios["default mount"] = bench_mount("wang2005 (default mount)", load_model("wang2005"), freqs, costs)
    if "--default-only" not in sys.argv:
        ratios["lumped mount"] = bench_mount("lumped mount, quadratic track loss",
                                             MountModel(parse_mount(LUMPED, where="bench")), freqs, costs)
    print("\nratios: " + ", ".join(f"{k} {v:.0f} x" for k, v in ratios.items()) +
          " (targets >= 1000; default mount also >= 200 of issue 12)")


if __name__ == "__main__":
    main()
