"""The whole identification of a geometry: analyses in order, fits, the parameter file, the rig check.

Order: the lower chamber first (the filled mount needs its p-V curve), then the spring with air in
the chamber (static curve, A_p), the filled mount (static curve with the fluid at rest), the upper
chamber at each preload (from the filled mount's state at that preload), the fits, and last the
check that matters to a user of the file: the identified mount, run through the virtual rig's static
test (``hdm-mj static``), against the FE's own filled force-deflection curve.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .analyses import (PVCurve, StaticResult, lower_chamber, lower_problem, mount_static, rubber_static, upper_chamber,
                       upper_problem)
from .geometry import Geometry
from .fits import LowerFit, UpperFit, chamber_law, curve_law, fit_lower, fit_upper
from .paramfile import check_copied_sections, check_parameter_text, parameter_text

__all__ = ["Identification", "identify", "rig_check", "stages", "static_amplitude"]


@dataclass
class Identification:
    """Everything the identification of one geometry produced (SI)."""

    geometry: Geometry
    lower_curve: PVCurve | None
    lower_fit: LowerFit | None
    rubber: StaticResult
    mount: StaticResult
    upper_curves: list
    upper_fit: UpperFit
    parameter_text: str
    timings: dict = field(default_factory=dict)  # analysis -> seconds
    cells: dict = field(default_factory=dict)  # problem ("upper", "lower") -> number of cells
    layouts: dict = field(default_factory=dict)  # problem -> (part, role, cells) per part, for figures
    rig: dict | None = None  # the rig check, see :func:`rig_check`

    @property
    def flags(self) -> list:
        return self.upper_fit.flags + (self.lower_fit.flags if self.lower_fit else [])


def stages(geometry: Geometry, *, with_rig_check: bool = True) -> tuple:
    """Names of the analyses :func:`identify` runs, in order (for progress displays)."""
    names = (["lower chamber"] if geometry.diaphragm else []) + ["rubber static", "mount static"]
    names += [f"upper chamber {p:g} N" for p in geometry.analysis.preloads]
    return tuple(names + (["rig check"] if with_rig_check else []))


def identify(geometry: Geometry, *, size_factor: float = 1.0, progress=None, with_rig_check: bool = True
             ) -> Identification:
    """Run every analysis of ``geometry``; ``progress(name, seconds)`` is called after each."""
    stand_in = check_copied_sections(geometry)
    timings = {}

    def timed(name, fn, *args):
        t0 = time.perf_counter()
        out = fn(*args)
        timings[name] = time.perf_counter() - t0
        if progress is not None:
            progress(name, timings[name])
        return out

    cells, layouts = {}, {}
    lower_curve = lower_fit = None
    if geometry.diaphragm:
        low = lower_problem(geometry, size_factor=size_factor)
        cells["lower"], layouts["lower"] = low.cells, low.layout()
        lower_curve = timed("lower chamber", lower_chamber, low, geometry)
        lower_fit = fit_lower(lower_curve)
        law = curve_law(lower_curve, what="mount static (filled): the lower chamber")
    else:  # the copied [lower_chamber], as the mount model reads it
        law = chamber_law(stand_in.lower)
    up = upper_problem(geometry, size_factor=size_factor)
    cells["upper"], layouts["upper"] = up.cells, up.layout()
    rubber = timed("rubber static", rubber_static, up, geometry)
    mount = timed("mount static", mount_static, up, geometry, law)
    curves = [timed(f"upper chamber {p:g} N", upper_chamber, up, geometry, mount, p) for p in geometry.analysis.preloads]
    upper_fit = fit_upper(curves)
    text = parameter_text(geometry, rubber, upper_fit, lower_fit)
    check_parameter_text(text, where=f"the parameter file identified from {geometry.source}")
    ident = Identification(geometry, lower_curve, lower_fit, rubber, mount, curves, upper_fit, text, timings, cells,
                           layouts)
    if with_rig_check:
        ident.rig = timed("rig check", rig_check, ident)
    return ident


def static_amplitude(stroke: float) -> float:
    """Amplitude X1 (m) of the paper's static-stiffness measure (Fig. 14: 0 to 6 mm) inside an
    identified range of ``stroke``: the rig's default 3 mm, or half the stroke when that is shorter
    (the file's tables end at the stroke and the rig does not extrapolate)."""
    from ..rig.static import DEFAULT_STATIC_AMPLITUDE

    return min(DEFAULT_STATIC_AMPLITUDE, stroke / 2)


def rig_check(ident: Identification) -> dict:
    """The identified file through the virtual rig's static test (what ``hdm-mj static`` runs).

    Over the whole stroke (X1 = stroke / 2), the rig's force on the loading half against the FE
    filled-mount curve at the FE deflections: ``max_deviation`` is the largest relative difference.
    ``stiffness`` is the static stiffness the rig reports at X1 = ``stiffness_amplitude``
    (:func:`static_amplitude`: the paper's Fig. 14 measure at 3 mm, or over the whole stroke when
    it is shorter than 6 mm).
    """
    from ..mount import MountModel
    from ..rig import static_test

    model = MountModel(check_parameter_text(ident.parameter_text, where="identified parameter file"))
    x_fe, f_fe = ident.mount.deflection[1:], ident.mount.force[1:]
    stroke = float(ident.mount.deflection[-1])
    st = static_test(model, amplitude_m=stroke / 2)
    half = st.t <= st.t[-1] / 2
    f_rig = np.interp(x_fe, st.deflection[half], st.force[half])
    dev = np.abs(f_rig - f_fe) / np.abs(f_fe)
    amp = static_amplitude(stroke)
    measure = st if amp == stroke / 2 else static_test(model, amplitude_m=amp)
    return {"deflection": x_fe, "force_fe": f_fe, "force_rig": f_rig, "deviation": dev,
            "max_deviation": float(dev.max()), "at": float(x_fe[int(np.argmax(dev))]),
            "stiffness": measure.stiffness, "stiffness_amplitude": amp}
