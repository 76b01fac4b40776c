"""A fit's quality gate (issue 24, item 4): a fit that failed says so and exits 3; good defaults
reach the truth from a start 10 times off.

References independent of the fit: the synthetic truth the data were made from (the fit never sees
it), the chi-square quantile of scipy for the residual test, and the bounds the test itself gives.
"""

import csv
import math

import numpy as np
import pytest
from scipy import stats

from hdm_mj.cli import main
from hdm_mj.errors import ParameterError
from hdm_mj.fit import MeasuredStiffness, fit_mount, read_start, read_stiffness_csv
from hdm_mj.fit.keys import free_parameters
from hdm_mj.mount import MountModel
from hdm_mj.mount.params import parse_mount
from hdm_mj.rig import sweep
from tests.fit.test_roundtrip import off_start

LUMPED = "tests/data/lumped_notes.toml"
FREE = ["rubber.stiffness", "rubber.damping", "upper_chamber.compliance", "track.inertance", "track.resistance"]
TRUTH = np.array([250.0, 100.0, 3e-11, 3.8e6, 1e8])
FREQS = np.geomspace(0.5, 100.0, 16)


@pytest.fixture(scope="module")
def lumped_doc():
    return read_start(LUMPED)[0]


@pytest.fixture(scope="module")
def noisy(lumped_doc):
    """Linear synthetic data of the lumped mount with 1 % multiplicative noise (seed 3)."""
    res = sweep(MountModel(parse_mount(lumped_doc, where="truth")), FREQS, [1e-3], [600.0, 1000.0], method="linear")
    rng = np.random.default_rng(3)
    K = res.K * np.exp(0.01 * (rng.standard_normal(res.K.size) + 1j * rng.standard_normal(res.K.size)))
    return MeasuredStiffness("synthetic", res.freq_hz, res.amp_m, res.preload_n, K, np.arange(2, 2 + K.size))


def write_csv(path, data):
    with open(path, "w") as fh:
        fh.write("freq_Hz,amp_mm,preload_N,K_storage_N_per_mm,K_loss_N_per_mm\n")
        for f, a, p, k in zip(data.freq_hz, data.amp_m, data.preload_n, data.K):
            fh.write(",".join(f"{v:.12g}" for v in (f, a * 1e3, p, k.real / 1e3, k.imag / 1e3)) + "\n")
    return path


def write_start(path, doc, factors):
    start, _ = off_start(doc, dict(zip(FREE, factors)))
    lines = [f'name = "start"']
    for section, table in start.items():
        if isinstance(table, dict):
            lines.append(f"[{section}]")
            lines += [f"{k} = {v!r}".replace("'", '"') for k, v in table.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_defaults_reach_the_truth_from_a_start_12_times_off(lumped_doc, noisy):
    """Every free parameter 12 times off (beyond the old default bounds of x10): the default bounds
    (x100) and starts end at the truth, inside every 95 % interval, and the gate passes."""
    start, truth = off_start(lumped_doc, dict(zip(FREE, [1 / 12, 12, 12, 1 / 12, 1 / 12])))
    res = fit_mount(noisy, start, FREE, method="linear")
    np.testing.assert_allclose(truth, TRUTH)
    np.testing.assert_allclose(res.values, truth, rtol=0.15)  # damping is the least determined (~10 % at 95 %)
    assert np.all((res.ci_low <= truth) & (truth <= res.ci_high)), (res.ci_low, res.values, res.ci_high)
    assert res.status() == ["ok"] * 5
    assert res.quality.passed and res.trusted


def test_a_fit_held_by_its_bounds_exits_3_and_says_which(tmp_path, capsys, lumped_doc, noisy):
    """Bounds of x10 around a start 10 times off put the truth on them: the fit ends on the bounds;
    exit 3, the parameters on a bound named (not 'ok'), what to try, and no interval in fit.csv."""
    data = write_csv(tmp_path / "m.csv", noisy)
    start = write_start(tmp_path / "start.toml", lumped_doc, [0.1] * 5)
    bounds = [f"{k}={v / 100:g}:{v:g}" for k, v in zip(FREE, TRUTH)]
    rc = main(["fit", str(data), "--mount", str(start), "--free", ",".join(FREE), "--method", "linear",
               "--starts", "1", "--bounds", *bounds, "--out", str(tmp_path / "o")])
    out, err = capsys.readouterr()
    assert rc == 3, out
    assert "FIT FAILED its quality gate" in out and "held by a bound" in out and "widen --bounds" in out
    assert "quality gate" in err
    rows = {r["parameter"]: r for r in csv.DictReader(open(tmp_path / "o" / "fit.csv"))}
    on_bound = [k for k, r in rows.items() if r["status"] == "at bound"]
    assert on_bound and all(rows[k]["ci_low"] == "" for k in on_bound)
    assert all(r["status"] != "ok" for r in rows.values())
    for k in on_bound:
        assert k in out.split("held by a bound")[1]


def test_a_fit_far_above_its_noise_exits_3_with_what_to_try(tmp_path, capsys):
    """The linear method on the example's amplitude-dependent data (quadratic track loss) leaves a
    residual far above the data's 1 % noise: exit 3 (the old code exited 0 with every status 'ok')."""
    rc = main(["fit", "examples/data/fit_measured_lumped.csv", "--mount", "examples/data/fit_start_lumped.toml",
               "--free", ",".join(FREE), "--method", "linear", "--starts", "1", "--out", str(tmp_path)])
    out, _ = capsys.readouterr()
    assert rc == 3
    assert "FAILS" in out and "--starts 16" in out and "--global" in out and "--method time" in out
    statuses = [r["status"] for r in csv.DictReader(open(tmp_path / "fit.csv"))]
    assert "ok" not in statuses
    assert "FIT FAILED" in (tmp_path / "fitted.toml").read_text()


def test_the_residual_test_is_the_chi_square_quantile():
    """A residual of relative errors over the assumed noise against scipy's chi-square quantile (an
    independent statement of the threshold); with standard deviations the residual is used as is."""
    from hdm_mj.fit.quality import GATE_PROBABILITY, fit_quality

    params = free_parameters(read_start(LUMPED)[0], ["track.resistance"])
    dof = 99
    limit = stats.chi2.ppf(GATE_PROBABILITY, dof)
    just_under = np.full(100, 0.02 * math.sqrt(0.999 * limit / 100))
    z = np.array([0.0])
    q = fit_quality(just_under, dof, params, z, np.array([-1.0]), np.array([1.0]), noise=0.02)
    assert q.residual_ok and q.passed and q.threshold == pytest.approx(limit)
    q = fit_quality(just_under * 1.01, dof, params, z, np.array([-1.0]), np.array([1.0]), noise=0.02)
    assert not q.residual_ok
    q = fit_quality(np.full(100, 1.0), dof, params, z, np.array([-1.0]), np.array([1.0]), noise=None)
    assert q.residual_ok and q.chi2 == pytest.approx(100.0)
    q = fit_quality(np.zeros(100), dof, params, np.array([0.9995]), np.array([-1.0]), np.array([1.0]), noise=0.02)
    assert q.at_upper == ("track.resistance",) and not q.passed


def test_the_weak_note_is_given_once_in_plain_words(lumped_doc):
    """Data at 0.5-3 Hz only hardly see the track: several weak directions, one note."""
    res_truth = sweep(MountModel(parse_mount(lumped_doc, where="truth")), np.geomspace(0.5, 3.0, 8), [1e-3],
                      [600.0, 1000.0], method="linear")
    rng = np.random.default_rng(5)
    K = res_truth.K * np.exp(0.01 * (rng.standard_normal(res_truth.K.size) + 1j * rng.standard_normal(res_truth.K.size)))
    data = MeasuredStiffness("low", res_truth.freq_hz, res_truth.amp_m, res_truth.preload_n, K, np.ones(K.size))
    res = fit_mount(data, lumped_doc, FREE, method="linear", starts=1)
    weak = [c for c in res.stats.combinations if c.kind == "weak"]
    assert len(weak) >= 2
    text = res.summary()
    assert text.count("WEAK") == 1 and "only loosely" in text
    assert res.fitted_toml().count("WEAK") == 1


@pytest.mark.parametrize("call, needle", [
    (lambda d, s: fit_mount(d, s, "track.resistance", method="linear"), "free = 'track.resistance' is one string"),
    (lambda d, s: fit_mount(d, s, ["track.resistance"], bounds="track.resistance=1e7:1e9", method="linear"),
     "bounds = 'track.resistance=1e7:1e9' is one string"),
    (lambda d, s: fit_mount(d, s, [3], method="linear"), "expected a list of strings"),
    (lambda d, s: fit_mount(d, s, ["track.resistance"], method="linear", noise=2), "noise = 2"),
    (lambda d, s: fit_mount(d, s, ["track.resistance", ""], method="linear"), "free parameter 2 of 2 is empty"),
])
def test_a_string_where_a_list_of_keys_is_expected_is_refused(lumped_doc, noisy, call, needle):
    """Issue 24 item 9: "track.resistance" as free keys was read letter by letter."""
    with pytest.raises(ParameterError) as exc:
        call(noisy, lumped_doc)
    assert needle in str(exc.value)


def test_the_cli_refuses_an_empty_key_in_free(tmp_path, capsys, noisy):
    data = write_csv(tmp_path / "m.csv", noisy)
    rc = main(["fit", str(data), "--mount", LUMPED, "--free", "track.resistance,,track.inertance", "--method",
               "linear", "--out", str(tmp_path / "o")])
    assert rc == 2 and "is empty" in capsys.readouterr().err


def test_the_quality_findings_remember_what_the_fit_tried():
    """``res.quality.problems()`` as the README calls it (no arguments) names the starts the fit
    tried and leaves out the advice it already followed (it said 'best of 1 start' after 8)."""
    from hdm_mj.fit.quality import fit_quality

    params = free_parameters(read_start(LUMPED)[0], ["track.resistance"])
    far = np.full(100, 1.0)
    q = fit_quality(far, 99, params, np.array([0.0]), np.array([-1.0]), np.array([1.0]), noise=0.02, starts=16,
                    global_search=True)
    text = q.problems()[0]
    assert "best of 16 starts and --global" in text and "--starts 16" not in text and "try wider --bounds" in text
    assert "best of 2 starts" in q.problems(starts=2, global_search=False)[0]
