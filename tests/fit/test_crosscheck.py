"""Fit -> sweep: the fitted parameter file, run through the rig's sweep as any mount file is, gives
the K* the fit reported at the measured points (issue 24, cross-checks between methods).

The two are computed by different paths: the fit's evaluator builds trial models from the start
document in the vector form (one compiled engine for all trials) and reports K* at the optimum;
the check reads ``fitted.toml`` back from disk (``load_model``: the values as written, to 12
digits) and runs ``hdm_mj.rig.sweep`` on the literal form, so a fitted file that did not hold the
fitted values, or an evaluator that differed from the rig, would show here. The tolerance is the
rig's own: DEFAULT_RTOL on each case's K* (settling plus discretisation), twice for two runs.
"""

import numpy as np
import pytest

from hdm_mj.fit import read_stiffness_csv
from hdm_mj.mount import load_model
from hdm_mj.record.outputs import OutputFolder
from hdm_mj.rig import DEFAULT_RTOL, sweep
from hdm_mj.workflows import run_fit

DATA = "examples/data/fit_measured_lumped.csv"
START = "examples/data/fit_start_lumped.toml"
FREE = ["rubber.stiffness", "upper_chamber.compliance", "track.inertance", "track.resistance",
        "track.quadratic_resistance"]


@pytest.mark.parametrize("method", ["time", "linear"])
def test_the_fitted_file_through_the_rig_gives_the_fits_curves(tmp_path, method):
    data = read_stiffness_csv(DATA)
    keep = np.isin(data.preload_n, [600.0]) & np.isin(np.round(data.amp_m * 1e3, 6), [0.1, 1.0])
    sub = type(data)(data.source, data.freq_hz[keep], data.amp_m[keep], data.preload_n[keep], data.K[keep],
                     data.lines[keep])
    free = FREE if method == "time" else FREE[:-1]  # the linear method does not see the quadratic loss
    run = run_fit(sub, START, free, method=method, starts=1, out=OutputFolder(tmp_path, command="test"))
    res = run.result
    model = load_model(run.files["fitted.toml"])
    K = np.empty(len(sub), complex)
    for a in np.unique(sub.amp_m):
        m = sub.amp_m == a
        check = sweep(model, sub.freq_hz[m], [a], [600.0], method=method)
        K[m] = [dict(zip(check.freq_hz.tolist(), check.K))[f] for f in sub.freq_hz[m].tolist()]
    tol = 2 * DEFAULT_RTOL if method == "time" else 1e-9
    np.testing.assert_allclose(K, res.K_fit, rtol=tol)
