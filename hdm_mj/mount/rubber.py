"""The rubber spring: static elasticity curve plus a passive viscoelastic model fitted to its
dynamic characteristics (the paper's Fig. 5, rubber spring measured without fluid).

Time-domain model: force = F_static(x) + sum of Maxwell branches (spring k_i in series with damper
c_i, relaxation time tau_i = c_i / k_i). Its complex stiffness about a static state is

    K*(w) = K_0 + sum_i k_i j w tau_i / (1 + j w tau_i),   K_0 = dF_static/dx there,

which with k_i >= 0 is passive at every frequency, and handles any excitation, not only a sine.
The fit fixes the tau_i on a log grid over the table's band and solves a non-negative least-squares
problem for the k_i on the relative errors of the real and imaginary parts (kept in the cache
across processes by its inputs, :mod:`~hdm_mj.mount.fitted`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .fitted import fitted

__all__ = ["MaxwellFit", "fit_maxwell", "maxwell_complex_stiffness"]


@dataclass(frozen=True)
class MaxwellFit:
    """Fitted Maxwell branches (SI) and the fit's errors against its table."""

    stiffness: np.ndarray  # k_i, N/m
    damping: np.ndarray  # c_i, N s/m
    static_stiffness: float  # K_0, N/m
    max_rel_error_abs: float  # max |(|K_fit| - |K|)| / |K|
    max_error_loss_deg: float  # max |loss_fit - loss| in degrees
    rms_rel_error: float

    @property
    def tau(self) -> np.ndarray:
        return self.damping / self.stiffness

    def complex_stiffness(self, freq_hz) -> np.ndarray:
        return maxwell_complex_stiffness(freq_hz, self.static_stiffness, self.stiffness, self.tau)


def maxwell_complex_stiffness(freq_hz, k0, k, tau):
    w = 2 * np.pi * np.asarray(freq_hz, dtype=float)[:, None]
    jwt = 1j * w * np.asarray(tau)[None, :]
    return k0 + (np.asarray(k)[None, :] * jwt / (1 + jwt)).sum(axis=1)


def fit_maxwell(freq_hz, k_abs, loss_deg, static_stiffness: float, *, branches: int = 5) -> MaxwellFit:
    """Fit ``branches`` Maxwell branches to a dynamic-stiffness / loss-angle table (SI stiffness)."""
    f = np.asarray(freq_hz, dtype=float)
    k_abs, loss_deg = np.asarray(k_abs, dtype=float), np.asarray(loss_deg, dtype=float)
    target = k_abs * np.exp(1j * np.radians(loss_deg))
    if np.any(target.real <= 0) or branches < 1:
        raise ValueError("fit_maxwell: table must have positive storage stiffness and branches >= 1")
    inputs = {"freq": f, "k_abs": k_abs, "loss_deg": loss_deg, "static": float(static_stiffness),
              "branches": int(branches)}
    v = fitted("maxwell", inputs, lambda: _fit_maxwell(f, target, loss_deg, float(static_stiffness), int(branches)))
    return MaxwellFit(v["stiffness"], v["damping"], float(static_stiffness), float(v["max_rel_error_abs"]),
                      float(v["max_error_loss_deg"]), float(v["rms_rel_error"]))


def _fit_maxwell(f, target, loss_deg, static_stiffness: float, branches: int) -> dict[str, object]:
    from scipy.optimize import nnls

    f_lo, f_hi = f.min() / 3.0, f.max() * 3.0
    tau = 1.0 / (2 * np.pi * np.geomspace(f_lo, f_hi, branches))
    w = 2 * np.pi * f[:, None]
    jwt = 1j * w * tau[None, :]
    basis = jwt / (1 + jwt)
    scale = np.abs(target)[:, None]
    A = np.vstack([(basis.real / scale), (basis.imag / scale)])
    rhs = np.concatenate([(target.real - static_stiffness) / scale[:, 0], target.imag / scale[:, 0]])
    k, _ = nnls(A, rhs)
    keep = k > 0
    k, tau = k[keep], tau[keep]
    model = maxwell_complex_stiffness(f, static_stiffness, k, tau)
    rel = np.abs(np.abs(model) - np.abs(target)) / np.abs(target)
    dloss = np.abs(np.degrees(np.angle(model)) - loss_deg)
    rms = float(np.sqrt(np.mean(np.abs(model - target) ** 2 / np.abs(target) ** 2)))
    return {"stiffness": k, "damping": k * tau, "max_rel_error_abs": float(rel.max()),
            "max_error_loss_deg": float(dloss.max()), "rms_rel_error": rms}
