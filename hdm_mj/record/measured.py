"""Measured against computed: the comparison table of a report or a sweep's summary.

Measured files are read by :mod:`hdm_mj.measured` (the one reader); this module only compares. A
measured point is compared with the computed case at its frequency, amplitude and preload (to
:data:`~hdm_mj.measured.MATCH_RTOL`) where there is one, else, where its frequency lies between two
computed frequencies of its amplitude and preload, with the computed curve interpolated there
(:data:`INTERPOLATION` says how); a point outside the computed frequencies of its amplitude and
preload is not compared (its count is given, never a number extrapolated).
"""

from __future__ import annotations

import numpy as np

from ..measured import MATCH_RTOL, MeasuredStiffness
from ..units import column_name, in_unit

__all__ = ["comparison_table", "comparison_line", "INTERPOLATION", "COMPUTED", "INTERPOLATED"]

COMPUTED, INTERPOLATED = "computed", "interpolated"
#: how the computed curve is read between its frequencies (said wherever interpolated points are)
INTERPOLATION = ("linear in log frequency of log |K*| and of the loss angle, between the two neighbouring computed "
                 "frequencies at the point's amplitude and preload")


def _model_at(measured: MeasuredStiffness, freq_hz, amp_m, preload_n, K):
    """Per measured point: the computed K* there (or NaN), how it was had, and the index of the
    computed case where it is one."""
    freq_hz, amp_m, preload_n, K = (np.asarray(v) for v in (freq_hz, amp_m, preload_n, K))
    n = len(measured)
    Kc = np.full(n, np.nan + 0j)
    how = np.array([""] * n, dtype=object)
    for i in range(n):
        same = (np.isclose(amp_m, measured.amp_m[i], rtol=MATCH_RTOL, atol=0.0)
                & np.isclose(preload_n, measured.preload_n[i], rtol=MATCH_RTOL, atol=1e-9))
        if not same.any():
            continue
        f, k = freq_hz[same], K[same]
        order = np.argsort(f)
        f, k = f[order], k[order]
        fm = measured.freq_hz[i]
        hit = np.flatnonzero(np.isclose(f, fm, rtol=MATCH_RTOL, atol=0.0))
        if hit.size:
            Kc[i], how[i] = k[hit[0]], COMPUTED
            continue
        if not (f[0] < fm < f[-1]) or not np.all(np.isfinite(k)):
            continue
        j = int(np.searchsorted(f, fm))
        # between neighbours: |K*| and the loss angle vary smoothly in log f, K' and K'' may change sign
        u = (np.log(fm) - np.log(f[j - 1])) / (np.log(f[j]) - np.log(f[j - 1]))
        mag = np.exp((1 - u) * np.log(abs(k[j - 1])) + u * np.log(abs(k[j])))
        a0, a1 = np.angle(k[j - 1]), np.angle(k[j])
        a1 = a0 + np.angle(np.exp(1j * (a1 - a0)))  # the shorter way round
        Kc[i], how[i] = mag * np.exp(1j * ((1 - u) * a0 + u * a1)), INTERPOLATED
    return Kc, how


def comparison_table(measured: MeasuredStiffness, freq_hz, amp_m, preload_n, K) -> dict[str, np.ndarray]:
    """Measured against computed at every measured point the computed cases cover (computed cases
    given as arrays, SI): columns in engineering units, the |K*| error in % of the measured, the
    loss-angle difference, and ``model``: ``computed`` (a computed case) or ``interpolated`` (see
    :data:`INTERPOLATION`); each point's line in the measured file."""
    Kc_all, how_all = _model_at(measured, freq_hz, amp_m, preload_n, K)
    i = np.flatnonzero(how_all != "")
    Km, Kc = measured.K[i], Kc_all[i]
    return {
        "freq_Hz": measured.freq_hz[i], column_name("amp", "mm"): in_unit(measured.amp_m[i], "mm"),
        "preload_N": measured.preload_n[i],
        column_name("K_abs_measured", "N/mm"): in_unit(np.abs(Km), "N/mm"),
        column_name("K_abs_model", "N/mm"): in_unit(np.abs(Kc), "N/mm"),
        column_name("K_abs_error", "%"): in_unit(np.abs(Kc) / np.abs(Km) - 1, "%"),
        "loss_angle_measured_deg": np.degrees(np.angle(Km)), "loss_angle_model_deg": np.degrees(np.angle(Kc)),
        "loss_angle_difference_deg": np.degrees(np.angle(Kc / Km)),
        "model": how_all[i].astype(str), "line": np.asarray(measured.lines)[i],
    }


def _ranges(lines) -> str:
    """Line numbers as ranges: 3-8, 11, 14-20."""
    lines = sorted(int(v) for v in lines)
    out, start = [], None
    for k, v in enumerate(lines):
        if start is None:
            start = v
        if k + 1 == len(lines) or lines[k + 1] != v + 1:
            out.append(f"{start}" if start == v else f"{start}-{v}")
            start = None
    return ", ".join(out)


def comparison_line(measured: MeasuredStiffness, cmp: dict) -> str:
    """The summary of a comparison: how many points at computed cases, how many interpolated (which
    lines, and how), how many not compared, and the largest differences."""
    n = len(cmp["freq_Hz"])
    at = int(np.sum(cmp["model"] == COMPUTED))
    interp = cmp["model"] == INTERPOLATED
    line = f"  measured: {len(measured)} points from {measured.source}, {at} at computed cases"
    if interp.any():
        where = (f"lines {_ranges(cmp['line'][interp])}" if np.all(cmp["line"][interp] > 0)
                 else f"{int(interp.sum())} points")
        line += f", {int(interp.sum())} interpolated on the computed curve ({where}; {INTERPOLATION})"
    if n < len(measured):
        line += (f", {len(measured) - n} outside the computed frequencies of their amplitude and preload (not "
                 f"compared)")
    if n:
        line += (f": |K*| error up to {np.abs(cmp[column_name('K_abs_error', '%')]).max():.1f} %, loss angle up to "
                 f"{np.abs(cmp['loss_angle_difference_deg']).max():.1f} deg")
    return line
