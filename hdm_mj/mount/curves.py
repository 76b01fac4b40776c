"""Tabulated curves as numpy- and numba-compatible laws."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import PchipInterpolator

from ..network.laws import ScalarLaw

__all__ = ["MonotoneCurve"]


class MonotoneCurve:
    """Smooth monotone interpolation (PCHIP) of a table, linear beyond its ends.

    ``law`` is a :class:`~hdm_mj.network.ScalarLaw` (scalars, arrays, numba kernels). Beyond the table the
    curve continues with its end slopes; callers that must not extrapolate check ``contains``.
    """

    def __init__(self, x, y, *, name: str = "curve"):
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if x.ndim != 1 or x.shape != y.shape or x.size < 2:
            raise ValueError(f"{name}: need two 1-D tables of equal length >= 2")
        if np.any(np.diff(x) <= 0):
            raise ValueError(f"{name}: abscissae must increase strictly")
        self.x, self.y, self.name = x, y, name
        p = PchipInterpolator(x, y, extrapolate=True)
        c = p.c  # (4, n-1): cubic coefficients on each interval, highest power first
        dp = p.derivative()
        self._slopes = (float(dp(x[0])), float(dp(x[-1])))
        c3, c2, c1, c0 = (np.ascontiguousarray(c[k]) for k in range(4))
        xk = x.copy()
        x0, xn, y0, yn = float(x[0]), float(x[-1]), float(y[0]), float(y[-1])
        s0, sn = self._slopes
        last = x.size - 2

        def law(q):
            if q < x0:
                return y0 + s0 * (q - x0)
            if q > xn:
                return yn + sn * (q - xn)
            i = np.searchsorted(xk, q) - 1
            i = 0 if i < 0 else (last if i > last else i)
            d = q - xk[i]
            return ((c3[i] * d + c2[i]) * d + c1[i]) * d + c0[i]

        def slope(q):
            if q < x0:
                return s0
            if q > xn:
                return sn
            i = np.searchsorted(xk, q) - 1
            i = 0 if i < 0 else (last if i > last else i)
            d = q - xk[i]
            return (3.0 * c3[i] * d + 2.0 * c2[i]) * d + c1[i]

        self.law = ScalarLaw(law)
        self.slope = ScalarLaw(slope)
        self.monotone = bool(np.all(np.diff(y) > 0) or np.all(np.diff(y) < 0))

    def __call__(self, q):
        return self.law(q)

    def contains(self, q) -> bool:
        q = np.asarray(q)
        return bool(np.all((q >= self.x[0]) & (q <= self.x[-1])))

    def integral(self, a: float, b: float) -> float:
        """Integral of the curve from a to b (inside the table)."""
        return float(PchipInterpolator(self.x, self.y).integrate(a, b))
