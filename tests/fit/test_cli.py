"""``hdm-mj fit`` end to end: the files it writes, that the fitted file is a mount like any other,
and its failures as messages with exit codes.

Independent check of the fitted file: loaded with ``load_model`` (as every command does) it gives
the fitted K* at the measured points through the rig, not through the fit's own evaluator.
"""

import csv

import numpy as np
import pytest

from hdm_mj.cli import main
from hdm_mj.fit import read_stiffness_csv
from hdm_mj.mount import load_model
from hdm_mj.rig import sweep

DATA = "examples/data/fit_measured_lumped.csv"
START = "examples/data/fit_start_lumped.toml"
FREE = "rubber.stiffness,rubber.damping,upper_chamber.compliance,track.inertance,track.resistance,track.quadratic_resistance"


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    # the README's fit (time method: the example's data depend on amplitude, which the linear method
    # cannot see, and its quality gate fails such a fit)
    out = tmp_path_factory.mktemp("fit")
    rc = main(["fit", DATA, "--mount", START, "--free", FREE, "--out", str(out), "--bounds", "rubber.damping=1:1000"])
    return rc, out


def test_the_command_writes_its_files(fitted, capsys):
    rc, out = fitted
    assert rc == 0
    for name in ("fitted.toml", "fit.csv", "residuals.csv", "fit_overlay.png", "fit_residuals.png", "manifest.json"):
        assert (out / name).stat().st_size > 0
    rows = list(csv.DictReader(open(out / "fit.csv")))
    assert [r["parameter"] for r in rows] == FREE.split(",")
    assert list(rows[0]) == ["parameter", "value", "unit", "ci_low", "ci_high", "start", "bounds", "status"]
    damping = rows[1]
    assert (damping["unit"], damping["start"], damping["bounds"]) == ("N*s/m", "250", "1:1000")
    assert float(damping["ci_low"]) < float(damping["value"]) < float(damping["ci_high"])
    text = (out / "fitted.toml").read_text()
    assert text.startswith("# FITTED by hdm-mj fit") and "fit_measured_lumped.csv" in text
    assert "SYNTHETIC" in text and "95 % interval" in text


def test_the_fitted_file_is_a_mount_like_any_other(fitted):
    _, out = fitted
    rows = {r["parameter"]: float(r["value"]) for r in csv.DictReader(open(out / "fit.csv"))}
    m = load_model(out / "fitted.toml")
    assert m.params.rubber_stiffness == pytest.approx(rows["rubber.stiffness"] * 1e3, rel=1e-8)
    assert m.params.track_resistance == pytest.approx(rows["track.resistance"], rel=1e-8)
    assert m.params.piston_area == pytest.approx(5e-3)  # not free: as in the start
    data = read_stiffness_csv(DATA)
    res = sweep(m, np.unique(data.freq_hz)[::5], [1e-4], [600.0], method="time")
    fitted_cols = list(csv.DictReader(open(out / "residuals.csv")))
    by_freq = {float(r["freq_Hz"]): float(r["K_abs_fitted_N_per_mm"]) for r in fitted_cols
               if r["amp_mm"] == "0.1" and r["preload_N"] == "600"}
    for f, k in zip(res.freq_hz, res.k_abs):
        assert k / 1e3 == pytest.approx(by_freq[f], rel=1e-5)  # the rig's tolerance (rtol 1e-5)


def test_an_unidentifiable_set_exits_3_with_the_files_flagged(tmp_path, capsys):
    free = "piston.area,upper_chamber.compliance,lower_chamber.compliance,track.inertance,track.resistance"
    rc = main(["fit", DATA, "--mount", START, "--free", free, "--method", "linear", "--starts", "1", "--out",
               str(tmp_path)])
    assert rc == 3
    cap = capsys.readouterr()
    assert "NOT IDENTIFIABLE" in cap.out and "cannot identify" in cap.err
    rows = {r["parameter"]: r for r in csv.DictReader(open(tmp_path / "fit.csv"))}
    assert rows["piston.area"]["status"] == "not identifiable" and rows["piston.area"]["ci_low"] == ""
    assert "NOT IDENTIFIABLE" in (tmp_path / "fitted.toml").read_text()


BAD = [
    (["fit", "missing.csv", "--mount", START, "--free", "track.resistance", "--out", "{out}"], "missing.csv: no such file"),
    (["fit", DATA, "--mount", "nosuch", "--free", "track.resistance", "--out", "{out}"], "not a bundled parameter set"),
    (["fit", DATA, "--mount", START, "--free", "track.resistence", "--out", "{out}"], "no key 'resistence' in [track]"),
    (["fit", DATA, "--mount", START, "--free", "track.resistance", "--bounds", "track.resistance=1:2", "--out", "{out}"],
     "outside its bounds"),
    (["fit", DATA, "--mount", START, "--free", "track.resistance", "--bounds", "x", "--out", "{out}"], "KEY=LO:HI"),
    (["fit", DATA, "--mount", START, "--free", "track.resistance", "--starts", "0", "--out", "{out}"], "--starts '0'"),
    (["fit", DATA, "--mount", START, "--free", "track.resistance", "--method", "fast", "--out", "{out}"], "invalid choice"),
]


@pytest.mark.parametrize("argv, needle", BAD)
def test_bad_input_is_one_message_and_exit_2(tmp_path, capsys, argv, needle):
    rc = main([a.replace("{out}", str(tmp_path / "o")) for a in argv])
    assert rc == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err
    assert not (tmp_path / "o" / "fitted.toml").exists()


def test_a_rubber_only_table_goes_into_the_fitted_file(tmp_path, wang):
    """Identified form: the measured rubber table replaces the start's, in the fit and in fitted.toml."""
    res = sweep(wang, [2.0, 5.0, 10.0, 20.0, 50.0], [1e-4], [800.0], method="linear")
    lines = ["freq_Hz,amp_mm,preload_N,K_storage_N_per_mm,K_loss_N_per_mm"]
    lines += [f"{f!r},0.1,800,{k.real / 1e3!r},{k.imag / 1e3!r}" for f, k in zip(res.freq_hz.tolist(), res.K.tolist())]
    (tmp_path / "m.csv").write_text("\n".join(lines) + "\n")
    rubber = [(1, 171.0, 4.4), (3, 176.0, 5.2), (10, 184.0, 6.0), (30, 193.5, 6.7), (100, 210.0, 7.8)]
    (tmp_path / "r.csv").write_text("freq_Hz,preload_N,K_abs_N_per_mm,loss_angle_deg\n" +
                                    "".join(f"{f},800,{k},{a}\n" for f, k, a in rubber))
    rc = main(["fit", str(tmp_path / "m.csv"), "--mount", "wang2005", "--free", "track.length", "--method", "linear",
               "--rubber-table", str(tmp_path / "r.csv"), "--out", str(tmp_path / "o")])
    assert rc == 0
    m = load_model(tmp_path / "o" / "fitted.toml")
    np.testing.assert_allclose(m.params.dynamic_table["k_abs"], [k * 1e3 for _, k, _ in rubber])
    assert "from the rubber-only table" in (tmp_path / "o" / "fitted.toml").read_text()
