"""Exact rational arithmetic (fractions.Fraction) on the float inputs of the planning's linear
solves: the reference that tells rounding from result where the compiled planner and the frozen
numpy one (plan_frozen.py) differ. The matrices come from plan_frozen (its RK4 maps and period
map, in numpy), each float taken as the exact number it is; only the solves are exact. Slow (a
19-state complex solve takes about a quarter of a second): a few cases per test."""

from __future__ import annotations

import math
from fractions import Fraction as Fr

import numpy as np

from . import plan_frozen


def _cmul(a, b):
    return a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]


def _cdiv(a, b):
    d = b[0] * b[0] + b[1] * b[1]
    return (a[0] * b[0] + a[1] * b[1]) / d, (a[1] * b[0] - a[0] * b[1]) / d


def solve(S, B):
    """The exact solution X of S X = B (S (n, n), B (n, k), complex floats) as pairs of Fractions."""
    n, k = S.shape[0], B.shape[1]
    rows = [[(Fr(float(S[i, j].real)), Fr(float(S[i, j].imag))) for j in range(n)]
            + [(Fr(float(B[i, j].real)), Fr(float(B[i, j].imag))) for j in range(k)] for i in range(n)]
    zero = (Fr(0), Fr(0))
    for c in range(n):
        p = next(i for i in range(c, n) if rows[i][c] != zero)
        rows[c], rows[p] = rows[p], rows[c]
        for i in range(c + 1, n):
            if rows[i][c] == zero:
                continue
            m = _cdiv(rows[i][c], rows[c][c])
            rows[i] = [(a[0] - t[0], a[1] - t[1]) for a, t in zip(rows[i], (_cmul(m, v) for v in rows[c]))]
    X = [[None] * k for _ in range(n)]
    for i in range(n - 1, -1, -1):
        for j in range(k):
            s = rows[i][n + j]
            for q in range(i + 1, n):
                t = _cmul(rows[i][q], X[q][j])
                s = (s[0] - t[0], s[1] - t[1])
            X[i][j] = _cdiv(s, rows[i][i])
    return X


def to_complex(X):
    return np.array([[complex(float(a[0]), float(a[1])) for a in row] for row in X])


def _output(system, z, w):
    """y = c z + d_x + j w d_v, exactly."""
    c = [Fr(float(v)) for v in system.c]
    return (sum(ci * a[0] for ci, a in zip(c, z)) + Fr(float(system.d_x)),
            sum(ci * a[1] for ci, a in zip(c, z)) + Fr(float(w * system.d_v)))


def _abs(a):
    return math.sqrt(float(a[0] * a[0] + a[1] * a[1]))


def rk4_orbit(system, f, n):
    """(Z exact as pairs, the float S and G it solves) of RK4's periodic orbit at n steps per period."""
    w = np.array([2 * np.pi * f])
    h = np.array([1.0 / (f * n)])
    R, G = plan_frozen._rk4_maps(system.A, system.b_x, system.b_v, w, h)
    S = np.exp(1j * w[0] * h[0]) * np.eye(system.n) - R[0]
    return [row[0] for row in solve(S, G[0][:, None])], R[0].real


def linear_error(system, f, n):
    """|K_rk4(n) - K| / |K| with both solves exact (the planner's linear error at n steps)."""
    w = 2 * np.pi * f
    z, _ = rk4_orbit(system, f, n)
    b = 1j * w * system.b_v + system.b_x
    ze = [row[0] for row in solve(1j * w * np.eye(system.n) - system.A, b[:, None])]
    k, ke = _output(system, z, w), _output(system, ze, w)
    return _abs((k[0] - ke[0], k[1] - ke[1])) / _abs(ke)


def newton_start(system, f, n0, observers):
    """(H0, D) of a case at n0 steps per period: D = |Z| of the exact orbit (1 where 0), H0 from
    the exact inverse of (I - M + P), M the frozen planner's R^n0 (numpy) and P the projector."""
    z, R = rk4_orbit(system, f, n0)
    M = plan_frozen._matrix_powers(R[None], [n0])[0]
    T = np.eye(system.n) - M + system.conserved_projector()
    inv = to_complex(solve(T.astype(complex), np.eye(system.n, dtype=complex))).real
    D = np.array([_abs(a) for a in z])
    D = np.where(D > 0, D, 1.0)
    H0 = -(inv * D[None, :]) / D[:, None]
    H0[observers, :], H0[:, observers], D[observers] = 0.0, 0.0, 0.0
    return H0, D
