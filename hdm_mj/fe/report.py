"""An identification in engineering units: the CSV tables (columns) and the printed summary."""

from __future__ import annotations

import numpy as np

from ..units import column_name as col
from ..units import in_unit

__all__ = ["tables", "convergence_table", "format_summary", "PAPER_TABLE_2", "PAPER_STATIC_STIFFNESS"]

#: the paper's Table 2 (read as Pa/mm^3) and Fig. 14(c), printed beside the FE values for reference
PAPER_TABLE_2 = {"preload": (0, 800, 1200, 1400), "added": (17.36, 18.68, 19.16, 19.34),
                 "added_contact": (23.69, 27.35, 28.99, 29.73), "removed": (17.96, 20.20, 20.66, 19.91)}
PAPER_STATIC_STIFFNESS = 155.36  # N/mm


def _static_columns(res, *, filled: bool) -> dict:
    out = {col("deflection", "mm"): in_unit(res.deflection, "mm"), col("force", "N"): res.force}
    if filled:
        out[col("p_upper", "kPa")] = in_unit(res.pressure, "kPa")
        out[col("volume_to_lower", "mm^3")] = in_unit(-res.volume_change, "mm^3")
    else:
        out[col("piston_area", "mm^2")] = in_unit(res.piston_area, "mm^2")
        out[col("chamber_volume_change", "mm^3")] = in_unit(res.volume_change, "mm^3")
    return out


def _pv_columns(curves, *, upper: bool) -> dict:
    planes = sorted({pl for c in curves for pl in c.contact})
    cols = {col("preload", "N"): [], col("deflection", "mm"): [], col("volume_added", "mm^3"): [],
            col("pressure_change", "kPa"): [], col("base_pressure", "kPa"): []}
    cols.update({f"contact_{pl}": [] for pl in planes})
    for c in curves:
        n = len(c.volume)
        cols[col("preload", "N")] += [c.preload] * n
        cols[col("deflection", "mm")] += [in_unit(c.deflection, "mm")] * n
        cols[col("volume_added", "mm^3")] += list(in_unit(c.volume, "mm^3"))
        cols[col("pressure_change", "kPa")] += list(in_unit(c.pressure, "kPa"))
        cols[col("base_pressure", "kPa")] += [in_unit(c.base_pressure, "kPa")] * n
        for pl in planes:
            cols[f"contact_{pl}"] += list(c.contact.get(pl, np.zeros(n, dtype=bool)).astype(float))
    if not upper:
        for k in (col("preload", "N"), col("deflection", "mm")):
            del cols[k]
    return {k: np.asarray(v, dtype=float) for k, v in cols.items()}


def tables(ident) -> dict:
    """File name -> columns (name with unit -> values) of each CSV of an identification."""
    out = {"rubber_static.csv": _static_columns(ident.rubber, filled=False),
           "mount_static.csv": _static_columns(ident.mount, filled=True),
           "upper_chamber.csv": _pv_columns(ident.upper_curves, upper=True)}
    if ident.lower_curve is not None:
        out["lower_chamber.csv"] = _pv_columns([ident.lower_curve], upper=False)
    if ident.rig is not None:
        r = ident.rig
        out["rig_check.csv"] = {col("deflection", "mm"): in_unit(r["deflection"], "mm"),
                                col("force_fe", "N"): r["force_fe"], col("force_rig", "N"): r["force_rig"],
                                col("deviation", "%"): in_unit(r["deviation"], "%")}
    return out


def convergence_table(study) -> dict:
    return {"size_factor": study.factors, "cells": study.cells.astype(float),
            col("static_stiffness", "N/mm"): in_unit(study.stiffness, "N/mm"),
            col("piston_area", "mm^2"): in_unit(study.piston_area, "mm^2")}


def _row(label: str, values, fmt: str = "{:8.2f}") -> str:
    return f"    {label:28s}" + "".join(fmt.format(v) for v in values)


def format_summary(ident) -> str:
    """The identification's key numbers, the paper's beside them, the checks and the flags."""
    from .pipeline import static_amplitude

    g, m, r, u = ident.geometry, ident.mount, ident.rubber, ident.upper_fit
    # the paper's 0-6 mm measure, over the whole stroke when it is shorter (never beyond the FE range)
    span = 2 * static_amplitude(float(m.deflection[-1]))
    within = m.deflection <= span * (1 + 1e-9)
    k06 = float(np.polyfit(m.deflection[within], m.force[within], 1)[0])
    span_mm = f"{in_unit(span, 'mm'):g} mm"
    cells = " + ".join(f"{v} ({k})" for k, v in ident.cells.items())
    lines = [f"{g.name}: FE identification ({cells} quads)",
             f"  static stiffness, filled, 0-{span_mm:7s}{in_unit(k06, 'N/mm'):8.2f} N/mm"
             f"   (paper {PAPER_STATIC_STIFFNESS} N/mm)"]
    if ident.rig is not None:
        lines.append(f"  static test of the identified file {in_unit(ident.rig['stiffness'], 'N/mm'):8.2f} N/mm")
    contact = "not within the stroke" if r.contact_deflection is None else f"{in_unit(r.contact_deflection, 'mm'):.2f} mm"
    in_contact = (_row("added, decoupler in contact", in_unit(u.added_contact, "Pa/mm^3")) if u.has_contact_stage
                  else f"    {'added, in contact':28s}  no contact stage")
    v_top = min(float(c.volume.max()) for c in ident.upper_curves)
    vb = (f"{in_unit(u.contact_volume, 'mm^3'):.0f} mm^3" if u.has_contact_stage
          else f"none within {in_unit(v_top, 'mm^3'):.0f} mm^3 added")
    lines += [f"  spring meets the track body at     {contact}",
              f"  piston area A_p at 0 / {span_mm:12s}{in_unit(r.piston_area[0], 'mm^2'):.0f} / "
              f"{in_unit(np.interp(span, r.deflection, r.piston_area), 'mm^2'):.0f} mm^2",
              "  upper chamber (Pa/mm^3), preload " + "".join(f"{p:8.0f}" for p in u.preload) + "  N",
              _row("added", in_unit(u.added, "Pa/mm^3")),
              in_contact,
              _row("removed", in_unit(u.removed, "Pa/mm^3")),
              "    (paper, Table 2: added " + " / ".join(f"{v:g}" for v in PAPER_TABLE_2["added"]) + ", in contact "
              + " / ".join(f"{v:g}" for v in PAPER_TABLE_2["added_contact"]) + ", removed "
              + " / ".join(f"{v:g}" for v in PAPER_TABLE_2["removed"]) + ")",
              f"  decoupler contact volume           {vb} (paper 15000)",
              f"  fit residual (RMS / max pressure)  upper {in_unit(u.rms.max(), '%'):.1f} %"]
    if ident.lower_fit is not None:
        c = ident.lower_fit.chamber
        onsets = ", ".join(f"{name} at {in_unit(v, 'mm^3'):+.0f} mm^3" for name, v in ident.lower_fit.onsets.items()
                           if v is not None) or "no contact"
        lines[-1] += f", lower {in_unit(ident.lower_fit.rms, '%'):.1f} %"
        lines.insert(-1, f"  lower chamber                      {in_unit(c.stiffness, 'Pa/mm^3'):.3f} Pa/mm^3; {onsets}"
                         + (f"; +{in_unit(c.contact_stiffness, 'Pa/mm^3'):.2f} Pa/mm^3 in contact"
                            if c.contact_stiffness > 0 else ""))
    if ident.rig is not None:
        lines.append(f"  rig check: the identified file in the static test over 0-{in_unit(m.deflection[-1], 'mm'):g} mm "
                     f"differs from the FE mount curve by at most {in_unit(ident.rig['max_deviation'], '%'):.2f} % "
                     f"(at {in_unit(ident.rig['at'], 'mm'):g} mm)")
    lines.append("  time per analysis: " + ", ".join(f"{k} {v:.1f} s" for k, v in ident.timings.items()))
    lines += [f"  FLAG: {f}" for f in ident.flags]
    return "\n".join(lines)
