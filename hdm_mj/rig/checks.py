"""What the rig refuses and what it marks: argument checks, stroke limits, extrapolation.

A bad argument is refused before anything is computed, with a :class:`~hdm_mj.errors.ParameterError`
naming the argument, the value and what was expected. A test that would drive the mount outside
its identified tables is refused the same way (no silent extrapolation of a static curve). A
frequency outside the rubber's identified dynamic data is not refused: the viscoelastic fit is
extrapolated there, and each such case is marked ``extrapolated`` in the result. A case whose plan
needs more RK4 steps than :data:`MAX_CASE_STEPS` (a frequency far above the mount's range, where its
slow fluid poles span millions of periods) is refused before it runs, pointing to the linear method.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from ..errors import ParameterError
from ..units import in_unit

__all__ = ["positive", "positive_number", "non_negative", "positive_int", "tolerance", "harmonic_cases", "check_stroke",
           "extrapolated_frequencies", "check_work", "MAX_RTOL", "MIN_RTOL", "MAX_CASE_STEPS"]

#: the loosest tolerance accepted: beyond it K* would not mean much
MAX_RTOL = 1e-2
#: the tightest tolerance accepted: double-precision RK4 resolves K* to about 1e-11 (on wang2005 at
#: 10 Hz the planned steps per period grow as rtol^-1/4 down to 1e-11, then jump to the cap of
#: 524,288 at 1e-12, where round-off, not the step, limits the error estimate), so a tighter rtol
#: could never be met and would only be refused later as a frequency's work
MIN_RTOL = 1e-10
#: RK4 steps a harmonic case may be planned to take at the most (its settling budget at the coarse
#: and the doubled level): about 10^7 steps take a few minutes of one core on the 20-state default
#: mount; beyond 5e7 (wang2005 above ~3e5 Hz, where its slow fluid poles span millions of periods)
#: a run looks like a hang and, like the 10 kHz case, ends unsettled
MAX_CASE_STEPS = 5e7


def _values(name: str, value) -> np.ndarray:
    try:
        a = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {value!r}: expected a number or an array of numbers") from None
    if a.ndim != 1 or a.size == 0:
        raise ParameterError(f"{name} = {value!r}: expected a number or a non-empty 1-D array of numbers")
    return a


def _refuse(name: str, a: np.ndarray, bad: np.ndarray, unit: str, expected: str):
    v = a[bad][0]
    shown = f"{in_unit(v, unit):g} {unit}" if unit != "1" and math.isfinite(v) else repr(float(v))
    raise ParameterError(f"{name} = {shown}: expected {expected}")


def positive(name: str, value, unit: str = "1") -> np.ndarray:
    """Finite values > 0 (an array); ``unit`` is how the value is shown in the message."""
    a = _values(name, value)
    bad = ~(np.isfinite(a) & (a > 0))
    if bad.any():
        _refuse(name, a, bad, unit, "finite values > 0")
    return a


def positive_number(name: str, value, unit: str = "1") -> float:
    """One finite number > 0."""
    if np.ndim(value) != 0:
        raise ParameterError(f"{name} = {value!r}: expected one number")
    return float(positive(name, value, unit)[0])


def non_negative(name: str, value, unit: str = "1") -> np.ndarray:
    a = _values(name, value)
    bad = ~(np.isfinite(a) & (a >= 0))
    if bad.any():
        _refuse(name, a, bad, unit, "finite values >= 0")
    return a


def positive_int(name: str, value, *, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        raise ParameterError(f"{name} = {value!r}: expected an integer >= {minimum}")
    return int(value)


def tolerance(rtol) -> float:
    """A relative tolerance on K*: finite, from :data:`MIN_RTOL` to :data:`MAX_RTOL`."""
    if isinstance(rtol, bool) or not isinstance(rtol, numbers.Real) or not (MIN_RTOL <= rtol <= MAX_RTOL):
        raise ParameterError(f"rtol = {rtol!r}: expected a relative tolerance from {MIN_RTOL:g} (what double "
                             f"precision resolves) to {MAX_RTOL:g}")
    return float(rtol)


def harmonic_cases(freq_hz, amp_m, preload_n) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Frequencies x amplitudes x preloads as three flat arrays (preload fastest, frequency
    slowest), each checked: frequencies and amplitudes finite > 0, preloads finite >= 0."""
    f = positive("freq_hz", freq_hz, "Hz")
    a = positive("amp_m", amp_m, "mm")
    p = non_negative("preload_n", preload_n, "N")
    # np.meshgrid(f, a, p, indexing="ij") raveled, without its broadcasting machinery (40 us of a
    # 4 ms sweep of a small mount)
    return np.repeat(f, a.size * p.size), np.tile(np.repeat(a, p.size), f.size), np.tile(p, f.size * a.size)


def check_work(freq_hz: np.ndarray, steps_per_period: np.ndarray, max_windows: np.ndarray, *,
               rtol: float | None = None) -> None:
    """Refuse a case whose planned RK4 steps exceed :data:`MAX_CASE_STEPS` (named, before running).

    The steps grow with the frequency and as the tolerance tightens; a tolerance tighter than the
    default is named first, since that is the value the user chose."""
    from .plan import DEFAULT_RTOL

    work = 3.0 * np.asarray(steps_per_period, float) * np.asarray(max_windows, float)  # levels n and 2n
    if np.any(work > MAX_CASE_STEPS):
        k = int(np.argmax(work))
        planned = (f"the time-domain test would be planned for up to {work[k]:.2g} RK4 steps (settling over "
                   f"{int(max_windows[k])} periods of {int(steps_per_period[k])} steps, at two levels), beyond the "
                   f"{MAX_CASE_STEPS:.0e} a case may take")
        if rtol is not None and rtol < DEFAULT_RTOL:
            raise ParameterError(f"rtol = {rtol:g} (--rtol): at freq_hz = {freq_hz[k]:g} Hz {planned}; a tolerance "
                                 f"this tight needs the steps: give a larger rtol (default {DEFAULT_RTOL:g}) or use "
                                 f"the linear method (sweep --method linear)")
        raise ParameterError(f"freq_hz = {freq_hz[k]:g} Hz: {planned}; use the linear method (sweep --method linear) "
                             f"at this frequency")


def check_stroke(model, d_min: float, d_max: float, what: str) -> None:
    """Refuse a test whose deflection leaves the identified tables (no silent extrapolation)."""
    p = model.params
    for attr, label in (("static_curve", "rubber static curve"), ("piston_curve", "piston area table")):
        curve = getattr(p, attr, None)
        if curve is None:
            continue
        if d_min < curve.x[0] - 1e-12 or d_max > curve.x[-1] + 1e-12:
            raise ParameterError(
                f"{what}: deflection range {in_unit(d_min, 'mm'):.3f} to {in_unit(d_max, 'mm'):.3f} mm leaves the "
                f"{label} of '{p.name}' ({in_unit(curve.x[0], 'mm'):g} to {in_unit(curve.x[-1], 'mm'):g} mm); "
                "lower the amplitude or preload")


def extrapolated_frequencies(model, freq_hz) -> np.ndarray:
    """True where a frequency lies outside the rubber's identified dynamic data.

    Asks the model first (``model.frequency_extrapolated(freq_hz)``, the mount layer's verdict when
    it has one), else the frequency range of the parameter set's dynamic table; a mount without
    identified dynamic data (the lumped form: its elements are exactly linear) extrapolates nothing.
    """
    f = np.atleast_1d(np.asarray(freq_hz, float))
    ask = getattr(model, "frequency_extrapolated", None)
    if callable(ask):
        return np.broadcast_to(np.asarray(ask(f), bool), f.shape).copy()
    table = getattr(model.params, "dynamic_table", None)
    if not table or "frequency" not in table:
        return np.zeros(f.shape, bool)
    lo, hi = float(np.min(table["frequency"])), float(np.max(table["frequency"]))
    return (f < lo * (1 - 1e-12)) | (f > hi * (1 + 1e-12))
