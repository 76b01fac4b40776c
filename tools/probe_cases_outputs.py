"""Probe cases of the outputs (issue 24, items 6, 7, 9, 11): output paths and names near the file
system's limits, a folder in use by another run, ``--report`` where it needs ``--out``, and results
read back from their CSV or data frame (read by tools/probe_bad_inputs.py, which calls :func:`register`)."""

from __future__ import annotations

SWEEP_CSV = ("freq_Hz,amp_mm,preload_N,K_abs_N_per_mm,K_storage_N_per_mm,K_loss_N_per_mm,loss_angle_deg,settled,"
             "error_estimate,extrapolated\n"
             "5,0.1,800,141.6,135.6,40.9,16.8,1,6e-07,0\n"
             "9,0.1,800,300.1,110.2,279.1,68.4,1,2e-06,0\n")


def _deep(tmp, length: int = 4040):
    """A folder path of about ``length`` bytes under ``tmp`` (components of 200 bytes)."""
    path = tmp
    while len(str(path)) < length:
        path = path / ("d" * 200)
    return path


def _second_run_into_a_folder_in_use(tmp):
    from hdm_mj.record.outputs import OutputFolder

    first = OutputFolder(tmp / "out", command="hdm-mj sweep first")
    try:
        return OutputFolder(tmp / "out", command="hdm-mj static second")
    finally:
        first.release()


def _from_csv(name):
    def call(tmp):
        from hdm_mj.rig import SweepResult

        return SweepResult.from_csv(tmp / name).K

    return call


def _figure_of(make):
    def call(tmp):
        from hdm_mj.record import figures

        return make(figures)

    return call


def _frame_without_columns(figures):
    import pandas as pd

    return figures.stiffness_figure(pd.DataFrame({"freq_Hz": [1.0], "K": [2.0]}))


def _static_into_one_axes(figures):
    import numpy as np

    from hdm_mj.rig import StaticTestResult

    t = np.linspace(0.0, 20.0, 5)
    st = StaticTestResult("m", 3e-3, t, t * 1e-4, t * 10.0, t, t, t, t, 155e3)
    return figures.static_figure(st, ax=figures.Figure().subplots())


def _round_trip(tmp):
    from hdm_mj.rig import SweepResult

    back = SweepResult.from_dataframe(SweepResult.from_csv(tmp / "sweep.csv").to_dataframe())
    return back.K


def register(probe) -> None:
    add_cli, add_api, EITHER, ACCEPT = probe.add_cli, probe.add_api, probe.EITHER, probe.ACCEPT
    long_name = "n" * 256
    add_cli("outputs: --out with a name over the file system's 255 bytes", ["static", "{root}/tests/data/lumped_notes.toml",
            "--out", "{tmp}/" + long_name], "--out", "255")
    add_cli("outputs: --out under a path near PATH_MAX (no room for its files' temporaries)",
            ["static", "{root}/tests/data/lumped_notes.toml", "--out", "{tmp}/" + "/".join(["d" * 200] * 20)],
            "--out", "shorter path")
    add_cli("outputs: graph --draw with a 250-byte name (its temporary is longer than 255)",
            ["graph", "{root}/tests/data/lumped_notes.toml", "--draw", "{tmp}/" + "g" * 246 + ".svg"], "--draw",
            "temporary")
    add_cli("outputs: harmonic --report without --out", ["harmonic", "{root}/tests/data/lumped_notes.toml", "--freq",
            "10", "--report"], "--report", "--out")
    add_cli("outputs: harmonic --report", ["harmonic", "{root}/tests/data/lumped_notes.toml", "--freq", "10",
            "--preload", "800", "--out", "{tmp}/h", "--report"], expect=ACCEPT)
    add_cli("outputs: sweep --out into a folder holding other files (listed as stale)",
            ["sweep", "{root}/tests/data/lumped_notes.toml", "--freq", "5,10", "--amp", "1", "--method", "linear",
             "--out", "{tmp}"], expect=ACCEPT, files={"notes.txt": "my own notes"})
    add_api("outputs: a second run into a folder in use", _second_run_into_a_folder_in_use, "another hdm-mj run",
            "out", "hdm-mj sweep first")
    add_api("outputs: SweepResult.from_csv of a file without the sweep's columns", _from_csv("other.csv"),
            "other.csv", "preload_N", files={"other.csv": "freq_Hz,amp_mm\n1,2\n"})
    add_api("outputs: SweepResult.from_csv with a cell that is not a number", _from_csv("sweep.csv"), "sweep.csv",
            "line 3", "K_abs_N_per_mm", files={"sweep.csv": SWEEP_CSV.replace("300.1", "n/a")})
    add_api("outputs: SweepResult.from_csv of a file that does not exist", _from_csv("nope.csv"), "nope.csv")
    add_api("outputs: SweepResult.from_csv of a file with a byte-order mark", _from_csv("sweep.csv"), expect=ACCEPT,
            files={"sweep.csv": "\ufeff" + SWEEP_CSV})
    add_api("outputs: sweep.csv -> from_csv -> to_dataframe -> from_dataframe", _round_trip, expect=ACCEPT,
            files={"sweep.csv": SWEEP_CSV})
    add_api("outputs: stiffness_figure of a frame without the sweep's columns", _figure_of(_frame_without_columns),
            "columns of sweep.csv", "DataFrame")
    add_api("outputs: static_figure(ax=) of a six-panel figure", _figure_of(_static_into_one_axes), "fig=",
            "six panels", expect=EITHER)
