"""A study's results on disk: the journal written as evaluations arrive, and the results table.

The journal (``evaluations.jsonl``) is append-only: a header line naming the study (its digest, its
variables and quantities), then one JSON line per evaluation (phase, index, the design point and the
values in SI, full precision, and a status), each written with one ``write`` and flushed as its chunk
arrives. A process killed mid-line leaves at most a torn last line; :class:`Journal` with
``resume=True`` keeps every complete line, rewrites the file without the torn one (atomically) and
hands the rows back, so a resumed study skips them.

The results table (``results.csv``) is written atomically from the journal's rows: one row per
evaluation, variables and quantities in engineering units, the status last (empty when valid).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from pathlib import Path

import numpy as np

from ..errors import OutputError
from ..units import in_unit
from .outputs import atomic_write

__all__ = ["Journal", "write_results_table", "format_study", "JOURNAL", "RESULTS"]

JOURNAL = "evaluations.jsonl"
RESULTS = "results.csv"


def _num(v: float):
    return v if math.isfinite(v) else None


class _NotThisStudy(ValueError):
    pass


def _journal_row(r, nx: int, nq: int):
    """((phase, index), (x, values, status)) of one parsed journal line of a study of ``nx``
    variables and ``nq`` quantities."""
    key = (r["phase"], int(r["index"]))
    row = (np.array(r["x"], float), np.array([math.nan if v is None else v for v in r["values"]], float), r["status"])
    if not isinstance(key[0], str) or not isinstance(row[2], str):
        raise _NotThisStudy("its phase and status must be text")
    if row[0].shape != (nx,) or row[1].shape != (nq,):
        raise _NotThisStudy(f"{row[0].size} variable(s) and {row[1].size} value(s), where the study has {nx} and {nq}")
    return key, row


class Journal:
    """The append-only evaluation journal of one study run (see the module docstring).

    ``header`` identifies the study (digest, variables, quantities); resuming a journal whose
    header differs is refused, since its rows belong to another description.
    """

    def __init__(self, path, *, header: dict, resume: bool = False):
        self.path = Path(path)
        self.header = header
        self.rows: dict[tuple[str, int], tuple[np.ndarray, np.ndarray, str]] = {}
        self.resumed = 0
        lines = []
        if self.path.is_dir():
            raise OutputError(f"{self.path}: is a folder, not a study journal (the study writes its journal there: "
                              f"rename or remove the folder)")
        if resume and self.path.exists():
            lines = self._read()
        elif resume:
            raise OutputError(f"--resume: {self.path} does not exist; nothing to resume (run without --resume)")
        with atomic_write(self.path) as fh:
            fh.write(json.dumps({"journal": "hdm-mj study", **header}) + "\n")
            for line in lines:
                fh.write(line + "\n")
        self.resumed = len(self.rows)
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)

    def _read(self) -> list[str]:
        not_ours = f"--resume: {self.path} is not a study journal (an evaluations.jsonl that hdm-mj study wrote)"
        try:
            text = self.path.read_bytes().decode("utf-8")
        except OSError as exc:
            raise OutputError(f"--resume: {self.path}: cannot be read ({exc.strerror or exc})") from None
        except UnicodeDecodeError as exc:
            raise OutputError(f"{not_ours}: not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at offset "
                              f"{exc.start}); run without --resume to start over") from None
        lines = text.split("\n")
        complete, torn = (lines[:-1], lines[-1]) if not text.endswith("\n") else (lines[:-1], "")
        if not complete:
            raise OutputError(f"--resume: {self.path} has no header line; not a study journal")
        try:
            head = json.loads(complete[0])
        except ValueError:
            head = None
        if not isinstance(head, dict) or head.pop("journal", None) != "hdm-mj study":
            raise OutputError(f"{not_ours}: its first line is not a study journal header; run without --resume "
                              f"to start over")
        nx, nq = len(self.header.get("variables", [])), len(self.header.get("quantities", []))
        for key in ("study", "digest", "variables", "quantities"):
            if head.get(key) != self.header.get(key):
                raise OutputError(f"--resume: {self.path} was written by another study description ({key} "
                                  f"{head.get(key)!r}, now {self.header.get(key)!r}); run without --resume to start over")
        kept = []
        for n, line in enumerate(complete[1:], 2):
            try:
                key, row = _journal_row(json.loads(line), nx, nq)
            except (ValueError, KeyError, TypeError) as exc:
                if n == len(complete):
                    break  # a torn line a kill left before its newline reached the disk
                why = f" ({exc.args[0]})" if isinstance(exc, _NotThisStudy) else ""
                raise OutputError(f"--resume: {self.path} line {n} is not a journal row of this study{why}; the file "
                                  f"is damaged: run without --resume to start over") from None
            self.rows[key] = row
            kept.append(line)
        del torn  # an unterminated last line is never complete
        return kept

    def get(self, phase: str, index: int):
        return self.rows.get((phase, index))

    def append(self, phase: str, index: int, x, values, status: str) -> None:
        x = np.asarray(x, float)
        values = np.asarray(values, float)
        line = json.dumps({"phase": phase, "index": index, "x": [float(v) for v in x],
                           "values": [_num(float(v)) for v in values], "status": status}) + "\n"
        os.write(self._fd, line.encode())
        self.rows[(phase, index)] = (x.copy(), values.copy(), status)

    def close(self) -> None:
        if self._fd is not None:
            os.fsync(self._fd)
            os.close(self._fd)
            self._fd = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def write_results_table(path, rows, *, variables: list[tuple[str, str]], quantities: list[tuple[str, str]],
                        phases: list[str], extra: dict | None = None) -> Path:
    """``rows``: {(phase, index): (x, values, status)}; ``variables``/``quantities``: (column name,
    engineering unit of :mod:`hdm_mj.units`) per column. Rows ordered by phase (in ``phases`` order), then index.
    ``extra``: more columns, {name: {(phase, index): value}} (e.g. feasibility)."""
    extra = extra or {}
    order = sorted(rows, key=lambda k: (phases.index(k[0]) if k[0] in phases else len(phases), k[1]))
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["phase", "eval"] + [c for c, _ in variables] + [c for c, _ in quantities] + list(extra) + ["status"])
    for key in order:
        x, v, s = rows[key]
        cells = [key[0], key[1]]
        cells += ["%.10g" % in_unit(float(xi), u) for xi, (_, u) in zip(x, variables)]
        cells += ["" if not math.isfinite(vi) else "%.10g" % in_unit(float(vi), u) for vi, (_, u) in zip(v, quantities)]
        cells += [extra[name].get(key, "") for name in extra]
        cells.append(s)
        w.writerow(cells)
    with atomic_write(path) as fh:
        fh.write(buf.getvalue())
    return Path(path)


def _fmt(v: float, unit: str) -> str:
    return "  failed" if not math.isfinite(float(v)) else f"{in_unit(float(v), unit):10.4g}"


def format_study(result, *, variables: list[tuple[str, str]], quantities: list[tuple[str, str]],
                 resumed: int = 0, check: dict | None = None) -> str:
    """The terminal summary of a study: nominal against best, the optimiser, robustness."""
    study, obj = result.study, result.objective
    total, failed = result.total, result.failed
    lines = [f"study '{study.name}' on {study.scene.name} ({study.evaluator} evaluator): {total} evaluations"
             + (f", {resumed} taken from the journal (--resume)" if resumed else "")
             + (f"; {failed} could not be evaluated (status column of results.csv)" if failed else "")]
    lines.append(f"  {'':34s} {'nominal':>10s} {'best':>10s}   best from: {result.best_from}")
    for (c, u), x0, x1 in zip(variables, result.phases["nominal"].X[0], result.best_x):
        lines.append(f"  {c:34s} {_fmt(x0, u)} {_fmt(x1, u)}")
    for (c, u), v0, v1 in zip(quantities, result.nominal_values, result.best_values):
        lines.append(f"  {c:34s} {_fmt(v0, u)} {_fmt(v1, u)}")
    lines.append(f"  {'constraints met':34s} {str(obj.feasible(result.nominal_values)):>10s} "
                 f"{str(obj.feasible(result.best_values)):>10s}")
    if result.optimum is not None:
        o = result.optimum
        lines.append(f"  optimiser {o.method}: {o.message} ({o.iterations} iterations, {o.evaluations} evaluations)")
    if result.sensitivity is not None:
        s = result.sensitivity
        for q, row, r2 in zip(s.quantities, s.src, s.r2):
            if np.all(np.isnan(row)):
                continue
            j = int(np.nanargmax(np.abs(row)))
            lines.append(f"  sensitivity: {q} most to {s.variables[j]} (SRC {row[j]:+.2f}, linear R^2 {r2:.2f})")
    if result.robustness is not None:
        r = result.robustness
        lines.append(f"  robustness: {r.n_valid} valid draws; all constraints met in {in_unit(r.probability_all, '%'):.1f} %")
        for (c, u), m, sd in zip(quantities, r.mean, r.std):
            lines.append(f"    {c:32s} mean {_fmt(m, u)}  std {_fmt(sd, u)}")
        for lab, p in zip(r.constraint_labels, r.probability):
            lines.append(f"    P({lab}) = {in_unit(p, '%'):.1f} %")
    if check:
        lines.append(f"  check of the best design in MuJoCo (modal analysis, HDMs at their |K*| at each mode's "
                     f"frequency, {check['amplitude_mm']:g} mm):")
        for k, md in enumerate(check["modes"], 1):
            rates = ", ".join(f"{a} {v:.0f} N/mm" for a, v in md["hdm_rates_N_per_mm"].items())
            lines.append(f"    mode {k}: {md['freq_Hz']:6.2f} Hz  {md['dominant']:>5s} {md['decoupling_pct']:5.1f} %"
                         + (f"   ({rates})" if rates else ""))
        if check.get("tra_angle_deg") is not None:
            lines.append(f"    TRA {check['tra_angle_deg']:.1f} deg from the roll mode")
        lines += check_disagreement(check, quantities, result.best_values, study.hdm_rate)
    return "\n".join(lines)


#: MuJoCo's check and the rigid model disagree when the worst decoupling differs by more (points)
CHECK_DECOUPLING_POINTS = 5.0
#: ... or the TRA angle by more (deg)
CHECK_TRA_DEG = 3.0


def check_disagreement(check: dict, quantities: list[tuple[str, str]], best_values, hdm_rate) -> list[str]:
    """A note where MuJoCo's check of the best design contradicts what the rigid model promised
    (the worst mode's decoupling, the TRA angle): the rigid model takes each HDM at one rate
    (``hdm_rate``), MuJoCo at its |K*| at each mode's own frequency, so a mode far from that
    frequency sees another HDM; without the note the summary shows both numbers as if they agreed."""
    names = [c for c, _ in quantities]
    rate = ("its static rate" if hdm_rate is None
            else f"its |K*| at {hdm_rate[0]:g} Hz, {in_unit(hdm_rate[1], 'mm'):g} mm (hdm_rate)")
    out = []
    if check.get("modes") and "decoupling_min_pct" in names:
        rigid = in_unit(float(best_values[names.index("decoupling_min_pct")]), "%")
        k, worst = min(enumerate(check["modes"], 1), key=lambda m: m[1]["decoupling_pct"])
        if math.isfinite(rigid) and abs(worst["decoupling_pct"] - rigid) > CHECK_DECOUPLING_POINTS:
            out.append(f"  NOTE: MuJoCo's check gives a worst decoupling of {worst['decoupling_pct']:.1f} % (mode {k}, "
                       f"{worst['freq_Hz']:.2f} Hz) where the rigid model promised {rigid:.1f} %: the rigid model takes "
                       f"each HDM at {rate}, MuJoCo at its |K*| at each mode's frequency; judge the design by the check, "
                       f"or set hdm_rate near the mode that differs")
    tra = check.get("tra_angle_deg")
    if tra is not None and "tra_angle_deg" in names:
        rigid = in_unit(float(best_values[names.index("tra_angle_deg")]), "deg")
        if math.isfinite(rigid) and abs(tra - rigid) > CHECK_TRA_DEG:
            out.append(f"  NOTE: MuJoCo's check puts the TRA {tra:.1f} deg from the roll mode where the rigid model "
                       f"promised {rigid:.1f} deg (HDMs at {rate} there)")
    return out
