"""Figures of a mount fit: measured against fitted complex stiffness, and the residuals per point.

They take a finished fit (``hdm_mj.fit.FitResult``, duck-typed: ``measured`` with ``freq_hz``,
``amp_m``, ``preload_n``, ``K``, ``name`` and ``point_errors``; ``K_fit`` at the measured points;
``model.name``, ``method``, ``rms_relative_error``) and know nothing of how it was made. The overlay
is the package's stiffness figure (:func:`~hdm_mj.record.figures.stiffness_figure`) in both forms,
the fitted model as the computed curves and the data as the measured points. Like every figure
function they return a figure and write nothing (:func:`~hdm_mj.record.figures.save_figure`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..units import in_unit
from .figures import Figure, decade_axis, stiffness_figure

__all__ = ["fit_overlay_figure", "fit_residuals_figure"]


@dataclass(frozen=True)
class _Fitted:
    """The fitted model's K* at the measured points, in the fields the stiffness figure reads."""

    mount: str
    method: str
    freq_hz: np.ndarray
    amp_m: np.ndarray
    preload_n: np.ndarray
    K: np.ndarray


def _fitted(res) -> _Fitted:
    m = res.measured
    return _Fitted(f"{res.model.name} fitted", f"{res.method}", m.freq_hz, m.amp_m, m.preload_n, res.K_fit)


def fit_overlay_figure(res, *, fig=None) -> Figure:
    """|K*| and loss angle (left), K' and K'' (right) against frequency: the fitted model as lines
    with dots, the measured points as open squares in the same colour, per amplitude and preload."""
    f = fig if fig is not None else Figure(figsize=(14.0, 7.5), layout="constrained")
    left, right = f.subfigures(1, 2)
    fitted = _fitted(res)
    stiffness_figure(fitted, measured=res.measured, form="polar", fig=left)
    stiffness_figure(fitted, measured=res.measured, form="rectangular", fig=right)
    failed = getattr(res, "quality", None) is not None and not res.quality.passed
    f.suptitle(f"fit to {res.measured.name}: rms error of K* {in_unit(res.rms_relative_error, '%'):.2g} %"
               + (" - FIT FAILED its quality gate (see the summary)" if failed else ""), fontsize=11,
               color="firebrick" if failed else "black")
    return f


def fit_residuals_figure(res, *, fig=None) -> Figure:
    """Relative error of |K*| (%) and error of the loss angle (deg) per measured point."""
    f = fig if fig is not None else Figure(figsize=(7.5, 6.0), layout="constrained")
    top, bottom = f.subplots(2, 1, sharex=True)
    m = res.measured
    e = m.point_errors(res.K_fit)
    for A, P in sorted({(float(a), float(p)) for a, p in zip(m.amp_m, m.preload_n)}, key=lambda g: (g[1], g[0])):
        idx = np.flatnonzero((m.amp_m == A) & (m.preload_n == P))
        idx = idx[np.argsort(m.freq_hz[idx])]
        label = f"{in_unit(A, 'mm'):g} mm, {P:g} N"
        top.plot(m.freq_hz[idx], in_unit(e["rel_abs"][idx], "%"), "o-", ms=3, lw=0.8, label=label)
        bottom.plot(m.freq_hz[idx], e["loss_deg"][idx], "o-", ms=3, lw=0.8, label=label)
    for ax, ylabel in ((top, "|K*| fitted / measured - 1 (%)"), (bottom, "loss angle fitted - measured (deg)")):
        ax.axhline(0.0, color="k", lw=0.6)
        decade_axis(ax)
        ax.set_ylabel(ylabel)
        ax.grid(True, which="major", alpha=0.35)
    bottom.set_xlabel("frequency f (Hz)")
    top.legend(fontsize=8)
    top.set_title(f"{res.model.name}: residuals of the fit to {m.name} ({res.method} method)", fontsize=10)
    return f
