"""Design of experiments: full factorial and Latin hypercube designs, and each quantity's
sensitivity to each variable.

Sensitivity is measured two ways over the valid evaluations, both on the variables' own spread:

- the standardised regression coefficient SRC = b sigma_x / sigma_y of a linear least-squares fit
  of the quantity on all variables (signed; sum of SRC^2 ~ R^2 when the variables are uncorrelated,
  which both designs make them); the fit's R^2 says how far a linear reading can be trusted;
- Spearman's rank correlation (signed, monotone effects, robust to non-linearity).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from .description import MAX_DESIGN_POINTS, DoeSpec, Variable

__all__ = ["doe_points", "Sensitivity", "sensitivity", "MAX_FACTORIAL_POINTS"]

MAX_FACTORIAL_POINTS = MAX_DESIGN_POINTS  # a study file's are refused on reading (study.description)


def _levels(v: Variable, n: int) -> np.ndarray:
    if v.is_choice:
        return np.arange(len(v.choices), dtype=float)
    return np.linspace(v.lower, v.upper, n)


def doe_points(variables, spec: DoeSpec) -> np.ndarray:
    """The design points (SI, one row per point) of ``spec`` over the variables' bounds."""
    from ..errors import ParameterError

    if spec.method == "full_factorial":
        levels = [_levels(v, spec.levels) for v in variables]
        count = int(np.prod([len(lv) for lv in levels], dtype=float))
        if count > MAX_FACTORIAL_POINTS:
            raise ParameterError(f"[doe] full_factorial: {spec.levels} levels of {len(variables)} variables make "
                                 f"{count} points (at most {MAX_FACTORIAL_POINTS}); use latin_hypercube")
        return np.array(list(itertools.product(*levels)), float)
    from scipy.stats import qmc

    u = qmc.LatinHypercube(d=len(variables), seed=spec.seed).random(spec.samples)
    X = np.empty_like(u)
    for j, v in enumerate(variables):
        if v.is_choice:
            X[:, j] = np.minimum(np.floor(u[:, j] * len(v.choices)), len(v.choices) - 1)
        else:
            X[:, j] = v.lower + u[:, j] * (v.upper - v.lower)
    return X


@dataclass
class Sensitivity:
    """Per quantity (rows) and variable (columns): SRC and Spearman's rho; R^2 per quantity."""

    quantities: list[str]
    variables: list[str]
    src: np.ndarray
    spearman: np.ndarray
    r2: np.ndarray
    n_valid: int


def sensitivity(X, Y, status, quantities, variables) -> Sensitivity:
    """Sensitivity of each quantity to each variable over the valid rows of a DOE."""
    from scipy.stats import spearmanr

    ok = np.array([s == "" for s in status]) & np.all(np.isfinite(Y), axis=1)
    X, Y = np.asarray(X, float)[ok], np.asarray(Y, float)[ok]
    nq, nv = Y.shape[1], X.shape[1]
    src = np.full((nq, nv), np.nan)
    rho = np.full((nq, nv), np.nan)
    r2 = np.full(nq, np.nan)
    sx = X.std(axis=0)
    if len(X) > nv + 1:
        live = sx > 0
        A = np.column_stack([np.ones(len(X)), X[:, live]])
        for i in range(nq):
            y = Y[:, i]
            sy = y.std()
            if sy == 0:
                src[i] = rho[i] = 0.0
                r2[i] = 1.0
                continue
            b, *_ = np.linalg.lstsq(A, y, rcond=None)
            resid = y - A @ b
            r2[i] = 1.0 - (resid @ resid) / ((y - y.mean()) @ (y - y.mean()))
            src[i, live] = b[1:] * sx[live] / sy
            src[i, ~live] = 0.0
            for j in np.flatnonzero(live):
                rho[i, j] = spearmanr(X[:, j], y).statistic
            rho[i, ~live] = 0.0
    return Sensitivity(list(quantities), [v.name for v in variables], src, rho, r2, int(ok.sum()))
