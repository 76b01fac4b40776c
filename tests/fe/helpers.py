"""The FE tests need the optional [fe] extra (FElupe, tensortrax, gmsh); without it they skip with
the reason, while the tests of geometry files, fits and parameter files (no FE library) still run."""

import contextlib
import csv
import io

import numpy as np
import pytest


def _fe_available() -> str | None:
    from hdm_mj.fe import FEUnavailable, require_fe

    try:
        require_fe()
    except FEUnavailable as exc:
        return str(exc)
    return None


FE_MISSING = _fe_available()

#: mark for tests that run FE analyses
needs_fe = pytest.mark.skipif(FE_MISSING is not None, reason=f"the [fe] extra is not installed: {FE_MISSING}")


def run_cli(*argv):
    """``hdm-mj ARGV`` in this process: (exit status, stdout, stderr)."""
    from hdm_mj.cli.main import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(list(argv))
    return rc, out.getvalue(), err.getvalue()


def read_csv(path):
    """A CSV of numbers as {column: array}."""
    with open(path) as fh:
        rows = list(csv.reader(fh))
    return {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}


def static_deviation_from_fe(out, tmp_path) -> float:
    """Largest relative difference between the FE's filled-mount static curve (``out/mount_static.csv``,
    the independent reference) and ``hdm-mj static`` of the identified ``out/mount.toml`` over the
    same stroke, at every FE deflection of the loading branch."""
    fe = read_csv(out / "mount_static.csv")
    stroke = fe["deflection_mm"][-1]
    rc, _, err = run_cli("static", str(out / "mount.toml"), "--amp", f"{stroke / 2:g}", "--out", str(tmp_path))
    assert rc == 0, err
    rig = read_csv(tmp_path / "static.csv")
    loading = rig["t_s"] <= rig["t_s"][-1] / 2
    x, f = fe["deflection_mm"][1:], fe["force_N"][1:]
    f_rig = np.interp(x, rig["deflection_mm"][loading], rig["force_N"][loading])
    return float(np.max(np.abs(f_rig / f - 1)))
