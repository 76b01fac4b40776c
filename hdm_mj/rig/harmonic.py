"""Dynamic test and frequency response on the virtual rig.

Dynamic test (the paper's section 5.2): static equilibrium at a preload with the fluid at rest,
then the harmonic compression x = d0 + X (1 - cos 2 pi f t) (the paper's x = X cos(2 pi f t) - X
on the top; X is half the peak-to-peak). Frequency response (section 5.3, eq. (4)): the complex
stiffness is the first harmonic of force over that of deflection, over whole cycles after the
transient has settled. Settling is sized from the slowest decay of the model linearised at each
preload (``n_tau`` time constants), never from a fixed cycle count.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..mount import MountModel, ParameterError
from ..mount.params import IdentifiedMount
from .engine import Engine, plan_steps, settle_time_constant

__all__ = ["SweepResult", "DynamicTestResult", "sweep", "dynamic_test", "engine_for", "check_stroke"]

DEFAULT_N_TAU = 14.0  # exp(-14) ~ 8e-7 of the initial transient is left


@dataclass
class SweepResult:
    """Complex stiffness per case (SI), one row per (frequency, amplitude, preload)."""

    mount: str
    method: str
    freq_hz: np.ndarray
    amp_m: np.ndarray
    preload_n: np.ndarray
    K: np.ndarray  # complex, N/m
    info: dict = field(default_factory=dict)

    @property
    def k_abs(self) -> np.ndarray:
        return np.abs(self.K)

    @property
    def k_storage(self) -> np.ndarray:
        return self.K.real

    @property
    def k_loss(self) -> np.ndarray:
        return self.K.imag

    @property
    def loss_angle_deg(self) -> np.ndarray:
        return np.degrees(np.angle(self.K))

    def select(self, *, amp_m=None, preload_n=None) -> np.ndarray:
        m = np.ones(self.K.shape, bool)
        if amp_m is not None:
            m &= np.isclose(self.amp_m, amp_m)
        if preload_n is not None:
            m &= np.isclose(self.preload_n, preload_n)
        return m


@dataclass
class DynamicTestResult:
    """Time histories of one dynamic test over its last cycles (SI) and its complex stiffness."""

    mount: str
    freq_hz: float
    amp_m: float
    preload_n: float
    K: complex
    t: np.ndarray
    deflection: np.ndarray
    velocity: np.ndarray
    outputs: dict[str, np.ndarray]
    states: dict[str, np.ndarray]


def engine_for(model: MountModel) -> Engine:
    """The compiled rig engine of a model, built once and kept on the model."""
    eng = getattr(model, "_rig_engine", None)
    if eng is None:
        eng = Engine(model.compiled, input_index=model.input_index())
        model._rig_engine = eng
    return eng


def check_stroke(model: MountModel, d_min: float, d_max: float, what: str) -> None:
    """Refuse a test whose deflection leaves the identified tables (no silent extrapolation)."""
    p = model.params
    if isinstance(p, IdentifiedMount):
        for curve, label in ((p.static_curve, "rubber static curve"), (p.piston_curve, "piston area table")):
            if d_min < curve.x[0] - 1e-12 or d_max > curve.x[-1] + 1e-12:
                raise ParameterError(
                    f"{what}: deflection range {d_min * 1e3:.3f} to {d_max * 1e3:.3f} mm leaves the {label} of "
                    f"'{p.name}' ({curve.x[0] * 1e3:g} to {curve.x[-1] * 1e3:g} mm); lower the amplitude or preload"
                )


def _cases(freq_hz, amp_m, preload_n):
    F, A, P = np.meshgrid(np.atleast_1d(freq_hz).astype(float), np.atleast_1d(amp_m).astype(float),
                          np.atleast_1d(preload_n).astype(float), indexing="ij")
    F, A, P = F.ravel(), A.ravel(), P.ravel()
    if np.any(F <= 0) or np.any(A <= 0) or np.any(P < 0):
        raise ParameterError("sweep: frequencies and amplitudes must be > 0 and preloads >= 0")
    return F, A, P


def _time_setup(model, F, A, P, n_tau, analysis_cycles, min_steps_per_cycle):
    eqs = {p: model.equilibrium(p) for p in np.unique(P)}
    slow, fast = 0.0, np.inf
    for p, eq in eqs.items():
        s, q = settle_time_constant(model.linearized(p).poles())
        slow, fast = max(slow, s), min(fast, q)
    d0 = np.array([eqs[p].deflection for p in P])
    check_stroke(model, float(d0.min()), float((d0 + 2 * A).max()), f"mount '{model.name}'")
    x0 = np.array([model.initial_state(eqs[p]) for p in P])
    plan = plan_steps(F, settle_time=n_tau * slow, fastest_time=fast, analysis_cycles=analysis_cycles,
                      min_steps_per_cycle=min_steps_per_cycle)
    return d0, x0, plan, {"settle_time_s": n_tau * slow, "slowest_tau_s": slow, "fastest_tau_s": fast,
                          "steps_per_case": int(plan.total_steps.max())}


def sweep(model: MountModel, freq_hz, amp_m, preload_n, *, method: str = "time", n_tau: float = DEFAULT_N_TAU,
          analysis_cycles: int = 2, min_steps_per_cycle: int = 64, progress=None) -> SweepResult:
    """Complex stiffness over frequencies x amplitudes x preloads (SI in, SI out).

    ``method="time"`` integrates every case together (nonlinear, amplitude dependent);
    ``method="linear"`` evaluates the graph's linearisation at each preload (amplitude independent).
    """
    F, A, P = _cases(freq_hz, amp_m, preload_n)
    if method == "linear":
        K = np.empty(F.size, complex)
        for p in np.unique(P):
            m = P == p
            K[m] = model.linear_complex_stiffness(F[m], p)
        return SweepResult(model.name, "linear", F, A, P, K)
    if method != "time":
        raise ParameterError(f"sweep: method {method!r} is not one of 'time', 'linear'")
    d0, x0, plan, info = _time_setup(model, F, A, P, n_tau, analysis_cycles, min_steps_per_cycle)
    chunks = 20 if progress is not None else 1
    K, _, _ = engine_for(model).run(x0, plan, d0=d0, amp=A, freq_hz=F, preload=P, progress=progress, chunks=chunks)
    return SweepResult(model.name, "time", F, A, P, K, info)


def dynamic_test(model: MountModel, freq_hz: float, amp_m: float, preload_n: float, *, cycles_shown: int = 3,
                 n_tau: float = DEFAULT_N_TAU, samples_per_cycle: int = 200) -> DynamicTestResult:
    """One dynamic test with time histories of its last ``cycles_shown`` settled cycles."""
    F, A, P = _cases(freq_hz, amp_m, preload_n)
    d0, x0, plan, info = _time_setup(model, F, A, P, n_tau, max(cycles_shown, 2), 64)
    spc = int(plan.steps_per_cycle[0])
    every = max(1, spc // samples_per_cycle)
    H = cycles_shown * spc // every
    start = int(plan.total_steps[0]) - H * every
    K, _, hist = engine_for(model).run(x0, plan, d0=d0, amp=A, freq_hz=F, preload=P, history_steps=H,
                                       history_every=every, history_start=start)
    t = (start + every * np.arange(H)) * plan.dt[0]
    w = 2 * np.pi * F[0]
    c = model.compiled
    outs = {name: hist[:, j, 0] for j, name in enumerate(model.output_names)}
    states = {name: hist[:, len(c.outputs) + j, 0] for j, name in enumerate(c.state_names)}
    return DynamicTestResult(model.name, float(F[0]), float(A[0]), float(P[0]), complex(K[0]), t,
                             d0[0] + A[0] * (1 - np.cos(w * t)), A[0] * w * np.sin(w * t), outs, states)
