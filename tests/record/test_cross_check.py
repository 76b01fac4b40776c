"""One number, one source (issue 24, item 6): what the terminal prints, what report.html shows, what
the CSV holds and what a figure says agree for the same quantity.

Each test runs a command as a user would (``hdm-mj ... --out DIR --report``, in-process) and reads
its outputs back as files: the terminal text, the report's HTML, the CSV. The independent side of
each comparison is the CSV read with the ``csv`` module and reduced here with numpy (the |K*|
range, the lowest absolute pressure, the static slope, the equilibrium load of the first record),
not through the code that wrote the report or the summary.
"""

import csv
import html
import re
from pathlib import Path

import numpy as np
import pytest

from hdm_mj.cli import main

ROOT = Path(__file__).resolve().parents[2]


def _report(folder: Path) -> tuple[dict[str, str], list[list[list[str]]]]:
    """report.html of ``folder``: its definitions (name -> text) and its tables (rows of cells)."""
    text = (folder / "report.html").read_text(encoding="utf-8")
    strip = lambda s: html.unescape(re.sub(r"<[^>]+>", "", s)).strip()  # noqa: E731
    defs = {strip(k): strip(v) for k, v in re.findall(r"<dt>(.*?)</dt><dd>(.*?)</dd>", text, re.S)}
    tables = [[[strip(c) for c in re.findall(r"<t[hd][^>]*>(.*?)</t[hd]>", row, re.S)]
               for row in re.findall(r"<tr>(.*?)</tr>", t, re.S)] for t in re.findall(r"<table>(.*?)</table>", text, re.S)]
    return defs, tables


def _csv(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return {h: np.array([float(r[j]) for r in rows[1:]]) for j, h in enumerate(rows[0])}


def test_sweep_peak_cavitation_and_range_agree_in_terminal_report_and_csv(tmp_path, capsys):
    """On a59f36f the report's peak table read the grid (9 Hz here) where the terminal printed the
    refined peak (8.31 Hz), and the report had no cavitation line."""
    out = tmp_path / "S"
    assert main(["sweep", "wang2005", "--freq", "5,7,9,12,16", "--amp", "0.1", "--out", str(out), "--report",
                 "--no-progress"]) == 0
    term = capsys.readouterr().out
    peak = re.search(r"0\.1 mm, 800 N: peak loss angle ([\d.]+) deg at ([\d.]+) Hz; \|K\*\| (\d+) to (\d+) N/mm", term)
    assert peak, term
    defs, tables = _report(out)
    head, *rows = next(t for t in tables if t and "peak_loss_angle_deg" in t[0])
    row = dict(zip(head, rows[0]))
    assert (row["peak_loss_angle_deg"], row["at_freq_Hz"], row["K_abs_min_N_per_mm"], row["K_abs_max_N_per_mm"]) \
        == peak.groups()
    assert row["found"] == "refined" and float(peak[2]) not in (5, 7, 9, 12, 16)  # between the grid points
    data = _csv(out / "sweep.csv")
    assert f"{data['K_abs_N_per_mm'].min():.0f}" == peak[3] and f"{data['K_abs_N_per_mm'].max():.0f}" == peak[4]
    cavitation = re.search(r"^  cavitation: (.*)$", term, re.M)[1]
    assert defs["cavitation"] == cavitation
    low = re.search(r"lowest absolute pressure ([\d.]+) kPa at ([\d.]+) Hz", cavitation)
    i = int(np.nanargmin(data["p_upper_abs_min_kPa"]))
    assert (f"{data['p_upper_abs_min_kPa'][i]:.1f}", f"{data['freq_Hz'][i]:.4g}") == low.groups()
    assert int(cavitation.split()[0]) == int(np.sum(data["cavitating_share"] > 0))


def test_static_stiffness_agrees_in_terminal_figure_and_csv(tmp_path, capsys, lumped_path, monkeypatch):
    """The static stiffness printed, in static.png's title, and the least-squares slope of static.csv's
    loading half (first half period, 10 s at the 0.05 Hz loading cycle) recomputed here."""
    from hdm_mj.record import figures

    drawn = []
    real = figures.static_figure
    monkeypatch.setattr(figures, "static_figure", lambda st, **kw: drawn.append(real(st, **kw)) or drawn[-1])
    assert main(["static", lumped_path, "--out", str(tmp_path)]) == 0
    printed = re.search(r"static stiffness\s+([\d.]+) N/mm", capsys.readouterr().out)[1]
    titles = [ax.get_title() for ax in drawn[0].axes]
    assert any(t.endswith(f"static stiffness {printed} N/mm") for t in titles), titles
    data = _csv(tmp_path / "static.csv")
    loading = data["t_s"] <= 10.0 * (1 + 1e-12)
    slope = np.polyfit(data["deflection_mm"][loading], data["force_N"][loading], 1)[0]
    assert f"{slope:.2f}" == printed


def test_harmonic_report_shows_what_the_terminal_printed(tmp_path, capsys, lumped_path):
    """``harmonic --report`` was refused by the parser on a59f36f; its K* and trust lines are the
    terminal's, and K* agrees with the first harmonic of harmonic.csv's force over its whole periods."""
    assert main(["harmonic", lumped_path, "--freq", "10", "--amp", "1", "--preload", "800", "--out", str(tmp_path),
                 "--report"]) == 0
    term = capsys.readouterr().out
    defs, _ = _report(tmp_path)
    kline = re.search(r"^  (K\* = .*)$", term, re.M)[1].strip()
    assert defs["complex stiffness"] == kline
    assert defs["trust"] == re.search(r"^  (settled: .*)$", term, re.M)[1].strip()
    data = _csv(tmp_path / "harmonic.csv")
    w = 2 * np.pi * 10.0
    t, x, F = data["t_s"], data["deflection_mm"], data["force_N"]
    # x = x0 + X (1 - cos wt): the first harmonic of x is -X cos wt; K* = F1 / x1
    F1 = 2 * np.mean(F * np.exp(-1j * w * t))
    x1 = 2 * np.mean(x * np.exp(-1j * w * t))
    K = F1 / x1
    re_part, im_part = (float(v) for v in re.search(r"K\* = (-?[\d.]+) \+ (-?[\d.]+)j", kline).groups())
    assert K.real == pytest.approx(re_part, rel=2e-3) and K.imag == pytest.approx(im_part, rel=2e-3)


def test_simulate_static_load_agrees_in_figure_report_terminal_and_csv(tmp_path, capsys, monkeypatch):
    """On a59f36f mounts.png said "static 638 N" (the first sample of the plotted window, here the
    last 0.2 s of an idle run) where the report and the terminal said 601.4 N; mounts.csv's first
    record is the equilibrium, so its force is the static load."""
    from hdm_mj.record import figures

    drawn = []
    real = figures.scene_mounts_figure
    monkeypatch.setattr(figures, "scene_mounts_figure", lambda res, **kw: drawn.append(real(res, **kw)) or drawn[-1])
    out = tmp_path / "P"
    assert main(["simulate", str(ROOT / "scenes" / "powertrain_idle.xml"), "--duration", "0.4", "--excitation", "idle",
                 "--out", str(out), "--report", "--no-rerun"]) == 0
    term = capsys.readouterr().out
    printed = dict(re.findall(r"HDM (\S+) \(\S+\): static load ([\d.]+) N", term))
    assert printed
    defs, _ = _report(out)
    data = _csv(out / "mounts.csv")
    labels = [ax.get_ylabel() for ax in drawn[0].axes if ax.get_ylabel()]
    for name, load in printed.items():
        assert f"static load {load} N" in defs[f"HDM {name}"]
        assert f"{data[f'{name}_force_N'][0]:.1f}" == load
        assert f"{name}\nstatic {load} N" in labels, labels
        static_mm = re.search(r"static deflection ([\d.]+) mm", defs[f"HDM {name}"])[1]
        assert f"{data[f'{name}_deflection_mm'][0]:.3f}" == static_mm
