"""Confidence intervals, correlations and the identifiability diagnosis of a least-squares fit.

All of it is read from the Jacobian J of the residual with respect to the optimiser's variables z
(log of a positive parameter, the value itself otherwise) at the optimum:

- residual variance s^2 = |r|^2 / (m - n), covariance s^2 (J^T J)^-1 (through the SVD of J), 95 %
  intervals z +- t(0.975, m - n) sigma_z, mapped back (a log-scaled parameter's interval is
  multiplicative, so it stays positive);
- rank and condition of J. A singular direction v whose singular value is below ``RANK_TOL`` of
  the largest is a combination the data cannot see at all: moving the parameters along v
  (multiplying log-scaled ones by s^v_j) leaves every residual unchanged, the classic case being
  piston area, chamber compliances and track impedance measured by force alone. A direction that
  is seen, but only to worse than a factor 2 at 95 %, is reported as weakly determined. Either way
  the parameters involved are named and their intervals are not given as confident numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Combination", "FitStatistics", "fit_statistics", "RANK_TOL", "WEAK_FACTOR"]

RANK_TOL = 1e-5  # singular value / largest below this: not seen by the data (finite-difference noise ~1e-7)
WEAK_FACTOR = 2.0  # a combination known only to worse than this factor (95 %) is weakly determined
_INVOLVED = 0.1  # a parameter takes part in a combination if its share is at least this of the largest


@dataclass(frozen=True)
class Combination:
    """A direction in parameter space the data cannot (``unidentified``) or can barely (``weak``) see."""

    kind: str  # "unidentified" or "weak"
    keys: tuple[str, ...]
    exponents: tuple[float, ...]  # along the direction: log-scaled p_j ~ s^e_j, linear p_j shifts by e_j
    log: tuple[bool, ...]
    singular_ratio: float  # its singular value over the largest
    factor: float  # how far (x or /) the lead parameter may move along it at 95 % (inf when unidentified)

    def compensation(self) -> str:
        """How the parameters compensate each other along the direction ("" for a single one)."""
        lead = int(np.argmax(np.abs(self.exponents)))
        moves = []
        for j, (k, e, lg) in enumerate(zip(self.keys, self.exponents, self.log)):
            if j == lead:
                continue
            r = e / self.exponents[lead]
            moves.append(f"{k} x{2.0 ** r:.3g}" if lg else f"{k} by {r:+.3g} per unit of {self.keys[lead]}")
        if not moves:
            return ""
        lead_move = f"{self.keys[lead]} x2" if self.log[lead] else f"a change of {self.keys[lead]}"
        return f"{lead_move} is compensated by {', '.join(moves)}"

    def describe(self) -> str:
        """One line an engineer reads: which parameters, and how they compensate each other."""
        moves = self.compensation()
        if self.kind == "unidentified":
            head = "not separable from these data"
        else:
            head = f"only weakly determined (known to a factor {self.factor:.3g} at 95 %)"
        if not moves:
            return (f"{self.keys[0]}: {head}; it has (almost) no effect on the fitted data: fix it, or add data "
                    f"where it matters")
        return (f"{', '.join(self.keys)}: {head}: {moves}; fix one of "
                f"them (from drawings or FE) or add data that sees them separately (chamber pressure, a "
                f"rubber-only test)")


@dataclass(frozen=True)
class FitStatistics:
    """Intervals (in the optimiser's variables and in values), correlation and identifiability."""

    dof: int
    residual_variance: float
    z_half_width: np.ndarray  # 95 % half-width in z (inf where unidentified)
    correlation: np.ndarray
    singular_values: np.ndarray
    rank: int
    condition: float
    combinations: tuple[Combination, ...]

    def involved(self, key: str) -> list[Combination]:
        return [c for c in self.combinations if key in c.keys]


def _direction(u: np.ndarray, norms: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """(involved mask, exponents, lead) of a singular direction ``u`` of the column-scaled Jacobian.

    A parameter takes part if its share of ``u`` is at least ``_INVOLVED`` of the largest (shares
    in the scaled space, so a parameter the data barely see does not swamp every direction). The
    exponents are the direction in z, d = u / norms, scaled so the smallest involved entry is +-1
    (integer powers then read as such) and the largest is positive; ``lead`` is the largest |d|, how
    far the lead parameter moves along the direction."""
    big = np.abs(u) >= _INVOLVED * np.abs(u).max()
    d = u / norms
    base = float(np.abs(d[big]).min())
    sign = 1.0 if d[big][np.argmax(np.abs(d[big]))] > 0 else -1.0
    return big, sign * d / base, float(np.abs(d[big]).max())


def fit_statistics(J: np.ndarray, r: np.ndarray, keys: list[str], log: list[bool]) -> FitStatistics:
    """Statistics of a least-squares optimum from its Jacobian ``J`` (m x n) and residual ``r``."""
    m, n = J.shape
    dof = m - n
    if dof <= 0:
        raise ValueError(f"{n} free parameters need more than {n} residuals; the data give {m}")
    s2 = float(r @ r) / dof
    # scale the columns so the rank test does not depend on the parameters' units
    norms = np.linalg.norm(J, axis=0)
    norms[norms == 0] = 1.0
    _, S, Vt = np.linalg.svd(J / norms, full_matrices=False)
    smax = S[0] if S.size and S[0] > 0 else 1.0
    ratio = S / smax
    seen = ratio > RANK_TOL
    from scipy import stats  # scipy.stats is slow to import: only when a fit ends

    t = float(stats.t.ppf(0.975, dof))
    # covariance of the scaled variables from the seen directions; unseen ones carry infinite variance
    V = Vt.T
    with np.errstate(divide="ignore"):
        inv_s2 = np.where(seen, 1.0 / np.where(seen, S, 1.0) ** 2, 0.0)
    cov_scaled = (V * inv_s2) @ V.T * s2
    cov = cov_scaled / np.outer(norms, norms)
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    half = t * sd
    combos = []
    for i in range(n):
        big, e, lead = _direction(V[:, i], norms)
        # moving y = z * norms by delta along V[:, i] moves the lead parameter's z by delta * lead
        width = t * math.sqrt(s2) / S[i] * lead if seen[i] else math.inf
        kind = "unidentified" if not seen[i] else ("weak" if width > math.log(WEAK_FACTOR) else None)
        if kind is None:
            continue
        combos.append(Combination(kind, tuple(k for k, b in zip(keys, big) if b), tuple(e[big]),
                                  tuple(lg for lg, b in zip(log, big) if b), float(ratio[i]),
                                  math.exp(width) if width < 700 else math.inf))  # a factor beyond 1e304 is none
        if kind == "unidentified":
            half[big] = math.inf
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(sd, sd)
    corr[~np.isfinite(corr)] = np.nan
    np.fill_diagonal(corr, 1.0)
    cond = float(S[0] / S[-1]) if S[-1] > 0 else math.inf
    return FitStatistics(dof, s2, half, corr, S, int(seen.sum()), cond, tuple(combos))
