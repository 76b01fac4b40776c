"""From FE curves to the mount model's identified laws (the fits, their residuals and flags).

- Upper chamber (the model's stage-linear law, Table 2): per preload, the slope through the origin
  of pressure change against fluid added up to the decoupler's contact volume (``added``), the
  slope beyond it (``added_contact``, continuous at the contact volume) and the slope for fluid
  removed (``removed``), each by least squares over the FE points of its range. The model has one
  contact volume for all preloads: the mean of the FE onsets (each onset interpolated where the
  membrane's gap closes), the spread reported.
- Lower chamber (soft, stiffening in contact): the stiffness by least squares through the origin
  over the points before any contact, the contact volumes where the diaphragm's gaps close, and the
  contact stiffness and onset width by least squares of the model's own law
  (``hdm_mj.mount.chamber.make_lower_chamber_law``) over the points in contact.

Each fit reports its RMS residual relative to the largest pressure of its curve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.optimize import least_squares

from ..mount.chamber import LowerChamber, make_lower_chamber_law
from ..units import in_unit
from .analyses import PVCurve
from .solver import FEError, NotConverged

__all__ = ["UpperFit", "LowerFit", "fit_upper", "fit_lower", "curve_law", "chamber_law"]


def _slope(v: np.ndarray, p: np.ndarray) -> float:
    """Least-squares slope through the origin."""
    return float(np.dot(v, p) / np.dot(v, v))


@dataclass
class UpperFit:
    preload: np.ndarray  # N
    deflection: np.ndarray  # m, the head's position at each preload
    added: np.ndarray  # Pa/m^3
    added_contact: np.ndarray  # equal to ``added`` without a contact stage
    removed: np.ndarray
    contact_volume: float | None  # m^3, the one the model uses; None: no contact stage (the file has none)
    onsets: list  # m^3 per preload (None: no contact stage within the range)
    rms: np.ndarray  # relative RMS residual per preload
    flags: list = field(default_factory=list)

    @property
    def has_contact_stage(self) -> bool:
        return self.contact_volume is not None


#: an onset closer to the preload's state than this fraction of the analysed volume is the base
#: state's own contact (a gap at round-off), not a stage that starts while fluid is added
ONSET_TOLERANCE = 1e-6


def _contact_stage(curve: PVCurve) -> tuple[float | None, list]:
    """(volume where the watched part starts touching while fluid is added, planes it already touches
    at the preload), both from the FE contact state, not from volume differences."""
    i0 = int(np.argmin(np.abs(curve.volume)))  # the base state (0 by construction)
    tol = ONSET_TOLERANCE * float(np.abs(curve.volume).max())
    found, at_base = [], []
    for pl, state in curve.contact.items():
        if state[i0]:
            at_base.append(pl)
        elif state[i0 + 1:].any():
            v = curve.onsets.get(pl)
            if v is not None and v > tol:
                found.append(v)
            else:
                at_base.append(pl)
    return (min(found) if found else None), at_base


def fit_upper(curves: list[PVCurve]) -> UpperFit:
    """The Table 2 columns and the contact volume from the upper chamber's p-V curves.

    A contact stage is where the FE contact state of the watched part (the decoupler, else the
    spring) changes from open at the preload to closed while fluid is added. Without one at any
    preload the fit has no contact stage (``contact_volume`` None): the chamber is one line per
    preload each way.
    """
    stages = [_contact_stage(c) for c in curves]
    onsets = [s[0] for s in stages]
    flags = []
    known = [v for v in onsets if v is not None]
    v_max = min(float(c.volume.max()) for c in curves)
    part = curves[0].watched or "the chamber's wall"
    vb = None
    if known:
        vb = float(np.mean(known))
        if len(known) < len(curves):
            flags.append(f"contact of '{part}' found at {len(known)} of {len(curves)} preloads only; contact volume "
                         f"is their mean")
    else:
        flags.append(f"'{part}' starts touching nothing within the analysed {in_unit(v_max, 'mm^3'):.0f} mm^3 of fluid "
                     f"added: no contact stage (the file has no stiffness_added_contact or contact_volume)")
    for c, (_, at_base) in zip(curves, stages):
        if at_base:
            flags.append(f"at {c.preload:g} N '{part}' already touches '{at_base[0]}' at the preload: its added "
                         f"stiffness there includes that contact")
        down = [pl for pl, v in c.onsets.items() if v is not None and v < 0]
        if down:
            flags.append(f"at {c.preload:g} N '{part}' touches '{down[0]}' while fluid is removed; the model's "
                         f"removal branch is linear")
    ka, kc, kr, rms = [], [], [], []
    for c in curves:
        v, p = c.volume, c.pressure
        top = math.inf if vb is None else vb
        pre, post, neg = (v > 0) & (v <= top), v > top, v < 0
        if not (pre.any() and neg.any()):
            raise FEError(f"upper chamber at {c.preload:g} N: no FE points to fit "
                          + ("while fluid is added" if vb is None else
                             f"before the contact volume ({in_unit(vb, 'mm^3'):.0f} mm^3)") + " or on the removal side")
        a = _slope(v[pre], p[pre])
        b = _slope(v[post] - vb, p[post] - a * vb) if post.any() else a
        r = _slope(v[neg], p[neg])
        model = np.where(v < 0, r * v, a * v + (b - a) * np.maximum(v - top, 0.0))  # continuous at the contact
        ka.append(a), kc.append(b), kr.append(r)
        rms.append(float(np.sqrt(np.mean((model - p) ** 2)) / np.abs(p).max()))
    checked = (("added", ka), ("added in contact", kc), ("removed", kr)) if vb is not None else (("added", ka), ("removed", kr))
    for name, col in checked:
        if min(col) <= 0:
            raise FEError(f"upper chamber: the {name} stiffness is not positive ({min(col):.4g} Pa/m^3): the FE "
                          f"chamber is unstable there")
    return UpperFit(np.array([c.preload for c in curves]), np.array([c.deflection for c in curves]), np.array(ka),
                    np.array(kc), np.array(kr), vb, onsets, np.array(rms), flags)


@dataclass
class LowerFit:
    chamber: LowerChamber
    onsets: dict  # plane -> volume (m^3) or None
    rms: float
    flags: list = field(default_factory=list)


def fit_lower(curve: PVCurve) -> LowerFit:
    """The lower chamber's law from the diaphragm's p-V curve."""
    v, p = curve.volume, curve.pressure
    pos = [o for o in curve.onsets.values() if o is not None and o > 0]
    neg = [o for o in curve.onsets.values() if o is not None and o < 0]
    v_body = min(pos) if pos else math.inf
    v_track = max(neg) if neg else -math.inf
    free = (v > v_track) & (v < v_body) & (v != 0)
    if free.sum() < 2:
        raise FEError("lower chamber: fewer than two FE points before the diaphragm's contact; lower the volume "
                      "increments (analysis.volume_increments) or the contact gaps")
    k = _slope(v[free], p[free])
    if not k > 0:
        raise FEError(f"lower chamber: the stiffness before contact is not positive ({k:.4g} Pa/m^3)")
    flags = []
    touching = ~free & (v != 0)
    if touching.any():
        span = float(v.max() - v.min())

        def resid(x):
            law = make_lower_chamber_law(LowerChamber(k, v_track, v_body, math.exp(x[0]), math.exp(x[1])))
            return (np.array([law(q) for q in v[touching]]) - p[touching]) / np.abs(p).max()

        tip = np.argmax(np.abs(v) * touching)
        kc0 = max(abs(p[tip] / v[tip]) * 5, k)
        sol = least_squares(resid, [math.log(kc0), math.log(span / 50)],
                            bounds=([math.log(k * 1e-3), math.log(span * 1e-4)], [math.log(k * 1e6), math.log(span)]))
        kc, w = math.exp(sol.x[0]), math.exp(sol.x[1])
    else:
        kc, w = 0.0, 1e-7
        flags.append("the diaphragm touches neither plane within the analysed volumes: no contact stage")
    chamber = LowerChamber(k, v_track, v_body, kc, w)
    law = make_lower_chamber_law(chamber)
    rms = float(np.sqrt(np.mean((np.array([law(q) for q in v]) - p) ** 2)) / np.abs(p).max())
    return LowerFit(chamber, dict(curve.onsets), rms, flags)


def curve_law(curve: PVCurve, *, what: str):
    """The FE p-V curve itself as a law: volume received (m^3) -> (pressure (Pa), dp/dV), no extrapolation."""
    spline = PchipInterpolator(curve.volume, curve.pressure)
    slope = spline.derivative()
    lo, hi = float(curve.volume[0]), float(curve.volume[-1])

    def law(q: float):
        if not lo <= q <= hi:  # a Newton iterate may stray; a converged state beyond the range fails the analysis
            raise NotConverged(f"{what}: {in_unit(q, 'mm^3'):.0f} mm^3 received, beyond the analysed range {in_unit(lo, 'mm^3'):.0f} to "
                               f"{in_unit(hi, 'mm^3'):.0f} mm^3; widen the lower chamber's analysed volumes")
        return float(spline(q)), float(slope(q))

    return law


def chamber_law(chamber: LowerChamber):
    """A lower chamber given by its parameters (no diaphragm in the geometry) as a law with its slope."""
    law = make_lower_chamber_law(chamber)
    h = 1e-9  # m^3: the law is C1, a central difference is exact to rounding away from the contact onsets

    def f(q: float):
        return float(law(q)), float((law(q + h) - law(q - h)) / (2 * h))

    return f
