"""Chamber pressure-volume laws (gauge pressure from the fluid volume added to the chamber).

Upper chamber (the paper's section 4.3.2, Table 2): stage-linear. Adding fluid, stiffness K_a up to
the contact volume (about 15,000 mm^3, the decoupler membrane meets the track body), K_c beyond;
removing fluid, K_r. Each stiffness depends a little on the preload and is interpolated linearly
between the Table 2 columns.

Lower chamber (section 4.3.4): soft, stiffening sharply when the diaphragm meets the track body
(fluid drawn out) or the lower body (fluid pushed in). The contact onset is smoothed over a small
volume so the law stays C1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..network.laws import ScalarLaw
from ..units import ParameterError

__all__ = ["UpperChamberTable", "LowerChamber", "make_upper_chamber_law", "make_lower_chamber_law"]


@dataclass(frozen=True)
class UpperChamberTable:
    """The paper's Table 2 in SI (Pa/m^3) and the contact volume (m^3)."""

    preload: np.ndarray  # N, increasing
    added: np.ndarray  # no contact between decoupler membrane and track
    added_contact: np.ndarray
    removed: np.ndarray
    contact_volume: float

    def stiffness_at(self, preload: float) -> tuple[float, float, float]:
        """(added, added in contact, removed) at ``preload``, linear between the table's columns."""
        if not (self.preload[0] <= preload <= self.preload[-1]):
            raise ParameterError(
                f"preload {preload:g} N is outside the upper-chamber table "
                f"({self.preload[0]:g} to {self.preload[-1]:g} N); the model does not extrapolate"
            )
        return tuple(float(np.interp(preload, self.preload, col)) for col in (self.added, self.added_contact, self.removed))


def make_upper_chamber_law(table: UpperChamberTable):
    """p(q, preload): stage-linear, preload-interpolated."""
    P = np.ascontiguousarray(table.preload, dtype=float)
    Ka = np.ascontiguousarray(table.added, dtype=float)
    Kc = np.ascontiguousarray(table.added_contact, dtype=float)
    Kr = np.ascontiguousarray(table.removed, dtype=float)
    Vb = float(table.contact_volume)

    def upper_chamber(q, preload):
        if q < 0.0:
            return np.interp(preload, P, Kr) * q
        ka = np.interp(preload, P, Ka)
        if q <= Vb:
            return ka * q
        return ka * Vb + np.interp(preload, P, Kc) * (q - Vb)

    return ScalarLaw(upper_chamber)


@dataclass(frozen=True)
class LowerChamber:
    """Lower chamber: soft stiffness, contact volumes (m^3) and the stiffness added in contact (Pa/m^3)."""

    stiffness: float
    contact_volume_track: float = -np.inf  # fluid drawn out (negative): diaphragm meets the track body
    contact_volume_body: float = np.inf  # fluid pushed in: diaphragm meets the lower body
    contact_stiffness: float = 0.0
    contact_width: float = 1e-7  # m^3 over which the contact stiffness builds up


def make_lower_chamber_law(lc: LowerChamber):
    """p(q) of the lower chamber."""
    k, kc, w = lc.stiffness, lc.contact_stiffness, lc.contact_width
    v_hi, v_lo = lc.contact_volume_body, lc.contact_volume_track
    finite_hi = bool(np.isfinite(v_hi)) and kc > 0
    finite_lo = bool(np.isfinite(v_lo)) and kc > 0
    v_hi = v_hi if finite_hi else 0.0
    v_lo = v_lo if finite_lo else 0.0

    def lower_chamber(q):
        # contact: 0 before onset, quadratic over the width, then linear (continuous slope)
        p = k * q
        s = q - v_hi
        if finite_hi and s > 0.0:
            p += kc * s * s / (2.0 * w) if s <= w else kc * (s - 0.5 * w)
        s = v_lo - q
        if finite_lo and s > 0.0:
            p -= kc * s * s / (2.0 * w) if s <= w else kc * (s - 0.5 * w)
        return p

    return ScalarLaw(lower_chamber)
