"""Command-line values with units, help on every argument, --measured, progress, the recording hint.

Checklist: a quantity with a unit and the bare number in the option's unit give identical files
(byte for byte); wrong dimension, unknown unit, angular rate for a frequency: exit 2 naming the
option and the value; every positional and option of every command has help text; a bad
--measured file is refused before computing with file, column and line named; --measured draws
the measured points (read from the drawn artists, compared with the file's values); progress
lines on `modes` without carriage returns when stderr is not a terminal; the printed command for
opening a recording runs with a PATH that does not hold the environment.
"""

import argparse
import os
import shlex
import subprocess

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hdm_mj.cli import main
from hdm_mj.cli.arguments import finite_float, frequency_band, number_list, parse_freq, quantity
from hdm_mj.cli.main import build_parser
from hdm_mj.errors import ParameterError


@pytest.mark.parametrize("text, unit, value", [
    ("10", "Hz", 10.0), ("10Hz", "Hz", 10.0), ("10 Hz", "Hz", 10.0), ("0.01kHz", "Hz", 10.0),
    ("1", "mm", 1.0), ("1mm", "mm", 1.0), ("500um", "mm", 0.5), ("0.1cm", "mm", 1.0),
    ("800", "N", 800.0), ("0.8kN", "N", 800.0), ("2", "s", 2.0), ("500ms", "s", 0.5), ("2min", "s", 120.0),
])
def test_a_value_is_a_bare_number_in_the_options_unit_or_a_quantity(text, unit, value):
    assert quantity(text, "--x", unit) == pytest.approx(value, rel=1e-15)


def test_lists_and_ranges_take_units_item_by_item():
    np.testing.assert_allclose(number_list("100um,1mm,2", "--amp", positive=True, unit="mm"), [0.1, 1.0, 2.0])
    np.testing.assert_allclose(parse_freq("1Hz:0.1kHz:3"), [1.0, 10.0, 100.0])
    assert frequency_band("10Hz:15", "--road-band") == (10.0, 15.0)
    with pytest.raises(ParameterError, match="given twice"):
        number_list("1mm,1000um", "--amp", positive=True, unit="mm")


@pytest.mark.parametrize("text, message", [
    ("10hz", "unit 'hz' is not known"), ("1 m/s", "compatible unit"), ("600rpm", "angular rate"),
    ("1 rad/s", "angular rate"), ("Hz", "expected a number"), ("nan", "finite"), ("inf Hz", "expected a number"),
])
def test_a_value_that_is_not_a_frequency_names_option_and_value(text, message):
    with pytest.raises(ParameterError) as exc:
        finite_float(text, "--freq", unit="Hz", minimum=0.0)
    assert f"--freq {text!r}" in str(exc.value) and message in str(exc.value)


@pytest.mark.parametrize("argv, message", [
    (["harmonic", "wang2005", "--freq", "10", "--amp", "1N"], "--amp '1N'"),
    (["harmonic", "wang2005", "--freq=-10Hz"], "--freq '-10Hz': must be > 0 Hz"),  # argparse reads "-10Hz" as an option
    (["sweep", "wang2005", "--preload=-0.8kN"], "--preload '-0.8kN'"),
    (["simulate", "scenes/rig.xml", "--duration", "2h"], "--duration '2h': must be <= 3600 s"),
    (["modes", "scenes/rig.xml", "--road-band", "15:10"], "--road-band '15:10'"),
])
def test_bad_quantities_on_the_command_line_exit_2_naming_option_and_value(capsys, argv, message):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


@pytest.mark.parametrize("argv, message", [
    (["sweep", "wang2005", "--rtol", "-1e-5"], "--rtol '-1e-5': must be >= 1e-10"),
    (["harmonic", "wang2005", "--freq", "-10Hz"], "--freq '-10Hz': must be > 0 Hz"),
    (["sweep", "wang2005", "--amp", "-0.1", "--method", "linear"], "--amp '-0.1': values must be > 0"),
    (["harmonic", "wang2005", "--freq", "10", "--preload", "-8e2"], "--preload '-8e2': must be >= 0"),
])
def test_a_negative_number_after_its_option_is_refused_by_value_and_name(capsys, argv, message):
    """A negative number written after its option (``--rtol -1e-5``, not ``--rtol=-1e-5``) reaches the
    option's own check, which names option and value; on a59f36f argparse read "-1e-5", "-10Hz" and
    "-8e2" as options and said only "expected one argument". The reference is the option's message
    for the same value written with "=" (the other test above)."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "expected one argument" not in err


def test_a_tolerance_below_what_double_precision_resolves_is_refused_as_rtol(capsys):
    """``--rtol 1e-15`` is refused as an rtol (exit 2, naming --rtol and the floor), before any
    frequency is planned; on a59f36f it was reported as "freq_hz = 10 Hz: ... RK4 steps", a frequency
    problem. The floor is independent of the frequency: the same message at 1 Hz and at 100 Hz."""
    for freq in ("1", "100"):
        assert main(["sweep", "wang2005", "--freq", freq, "--amp", "0.1", "--rtol", "1e-15", "--no-progress"]) == 2
        err = capsys.readouterr().err
        assert "--rtol '1e-15': must be >= 1e-10" in err and "freq_hz" not in err


def _run(tmp_path, name, argv):
    out = tmp_path / name
    assert main([*argv, "--out", str(out)]) == 0
    return out


def test_quantities_and_bare_numbers_give_identical_files(tmp_path, capsys, lumped_path):
    a = _run(tmp_path, "a", ["harmonic", lumped_path, "--freq", "10Hz", "--amp", "1mm", "--preload", "0.8kN"])
    b = _run(tmp_path, "b", ["harmonic", lumped_path, "--freq", "10", "--amp", "1", "--preload", "800"])
    assert (a / "harmonic.csv").read_bytes() == (b / "harmonic.csv").read_bytes()
    c = _run(tmp_path, "c", ["sweep", lumped_path, "--freq", "5Hz,0.01kHz", "--amp", "1000um", "--preload", "0.8kN",
                             "--method", "linear"])
    d = _run(tmp_path, "d", ["sweep", lumped_path, "--freq", "5,10", "--amp", "1", "--preload", "800", "--method",
                             "linear"])
    assert (c / "sweep.csv").read_bytes() == (d / "sweep.csv").read_bytes()


def _actions(parser, path=()):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _actions(sub, (*path, name))
        elif not isinstance(action, (argparse._HelpAction, argparse._VersionAction)):
            yield " ".join(path) or "hdm-mj", action


def test_every_positional_and_option_has_help_text():
    missing = [f"{cmd}: {a.dest}" for cmd, a in _actions(build_parser()) if not (a.help and a.help.strip())]
    assert missing == []


MEASURED_HEADER = "freq_Hz,amp_mm,preload_N,K_abs_N_per_mm,loss_angle_deg\n"
BAD_MEASURED = [
    ("freq_Hz,amp_mm,K_abs_N_per_mm,loss_angle_deg\n10,1,500,110\n", ["preload_N", "missing"]),
    (MEASURED_HEADER + "10,1,800,500,110\n20,1,800,nan,40\n", ["line 3", "K_abs_N_per_mm", "'nan'"]),
    (MEASURED_HEADER + "10,1,800,500,110\n10,1,800,510,111\n", ["lines 2 and 3", "same point"]),
]


@pytest.mark.parametrize("command", ["sweep", "harmonic"])
@pytest.mark.parametrize("text, parts", BAD_MEASURED, ids=["missing column", "NaN row", "duplicate point"])
def test_a_bad_measured_file_exits_2_naming_file_column_and_line_before_computing(tmp_path, capsys, monkeypatch,
                                                                                lumped_path, command, text, parts):
    bad = tmp_path / "lab.csv"
    bad.write_text(text)
    monkeypatch.setattr("hdm_mj.mount.load_model", lambda *_: pytest.fail("computed before reading --measured"))
    argv = [command, lumped_path, "--measured", str(bad)] + (["--freq", "10"] if command == "harmonic" else [])
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and all(p in err for p in parts) and "Traceback" not in err


def test_harmonic_refuses_a_measured_file_without_its_point(tmp_path, capsys, lumped_path):
    lab = tmp_path / "lab.csv"
    lab.write_text(MEASURED_HEADER + "10,1,800,500,110\n")
    assert main(["harmonic", lumped_path, "--freq", "12", "--measured", str(lab)]) == 2
    assert "no point at 12 Hz, 1 mm, 800 N" in capsys.readouterr().err


@pytest.fixture
def drawn(monkeypatch):
    """The figures the commands write, by file name (save_figure still writes them)."""
    from hdm_mj.record import figures

    shown, save = {}, figures.save_figure

    def keep(fig, path, **kw):
        shown[os.path.basename(path)] = fig
        return save(fig, path, **kw)

    monkeypatch.setattr(figures, "save_figure", keep)
    return shown


def test_sweep_measured_points_are_drawn_on_both_stiffness_figures(tmp_path, capsys, lumped_path, drawn):
    lab = tmp_path / "lab.csv"
    lab.write_text("freq_Hz,amp_mm,preload_N,K_storage_N_per_mm,K_loss_N_per_mm\n5,1,800,180,100\n20,1,800,1900,400\n")
    _run(tmp_path, "out", ["sweep", lumped_path, "--freq", "5,10,20", "--amp", "1", "--method", "linear",
                           "--measured", str(lab)])
    K = np.array([180 + 100j, 1900 + 400j])
    expected = {"stiffness.png": (np.abs(K), np.degrees(np.angle(K))), "storage_loss.png": (K.real, K.imag)}
    for name, values in expected.items():
        for ax, y in zip(drawn[name].get_axes(), values):
            pts = [ln for ln in ax.get_lines() if str(ln.get_label()).startswith("measured")]
            assert len(pts) == 1 and "lab.csv" in pts[0].get_label()
            np.testing.assert_allclose(pts[0].get_xdata(), [5.0, 20.0])
            np.testing.assert_allclose(pts[0].get_ydata(), y, rtol=1e-12)
    assert f"measured: 2 points from {lab}, 2 at computed cases" in capsys.readouterr().out


def test_harmonic_measured_point_is_drawn_as_its_first_harmonic_loop(tmp_path, capsys, lumped_path, drawn):
    lab = tmp_path / "lab.csv"
    lab.write_text(MEASURED_HEADER + "10,1,800,500,110\n")
    _run(tmp_path, "out", ["harmonic", lumped_path, "--freq", "10", "--measured", str(lab)])
    assert "measured (lab.csv, line 2): |K*| 500.00 N/mm, loss angle 110.00 deg" in capsys.readouterr().out
    ring = [ln for ln in drawn["loop.png"].get_axes()[0].get_lines() if str(ln.get_label()).startswith("measured")][0]
    x, F = ring.get_xdata(), ring.get_ydata()
    assert x.max() == pytest.approx(1.0) and F.max() == pytest.approx(500.0, rel=1e-3)  # |K*| X in N
    # at the largest deflection the force leads by the loss angle: F(x = X) = |K*| X cos(delta)
    assert F[np.argmax(x)] == pytest.approx(500.0 * np.cos(np.radians(110.0)), rel=1e-6)


def test_modes_reports_progress_by_lines_when_stderr_is_not_a_terminal(tmp_path, capsys):
    assert main(["modes", "tests/data/symmetric_box.xml", "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err
    assert "\r" not in err
    assert [ln for ln in err.splitlines() if ln.startswith("modes: ")] == [
        "modes: scene and static equilibrium", "modes: modal analysis", "modes: table and figure"]
    assert main(["modes", "tests/data/symmetric_box.xml", "--no-progress"]) == 0
    assert "modes: " not in capsys.readouterr().err


def test_the_printed_recording_command_runs_without_the_environment_on_path(tmp_path, capsys):
    assert main(["simulate", "tests/data/quarter_lumped.xml", "--duration", "0.1", "--out", str(tmp_path)]) == 0
    line = [ln for ln in capsys.readouterr().out.splitlines() if "open the recording:" in ln][0]
    argv = shlex.split(line.split("open the recording:", 1)[1])
    assert os.path.isabs(argv[0]) and argv[-1] == str(tmp_path / "run.rrd")
    viewer = argv[:-1] + ["rrd", "verify", argv[-1]]  # the same executable, without opening a window
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH")} | {"PATH": "/usr/bin:/bin"}
    assert subprocess.run(viewer, env=env, capture_output=True).returncode == 0


UNITS = st.sampled_from(["Hz", "kHz", "mm", "um", "N", "kN", "s", "rpm", "degC", "percent", "m/s", "1/s", "Hz**2", "(",
                         "", " ", "e", "°", "µm", "N*m", "1/min"])
WITH_UNITS = st.one_of(
    st.tuples(st.floats(allow_nan=True, allow_infinity=True).map(repr), st.sampled_from(["", " "]), UNITS).map("".join),
    st.tuples(st.integers(-10**4, 10**4).map(str), UNITS, st.text(max_size=4)).map("".join),
    st.text(max_size=12))


@settings(max_examples=400, deadline=None)
@given(WITH_UNITS)
def test_any_text_with_a_unit_is_a_finite_frequency_in_range_or_an_error_naming_option_and_text(text):
    """pint reads whatever follows the number: any failure inside it must come out as the CLI's error."""
    try:
        v = finite_float(text, "--freq", unit="Hz", minimum=0.0, maximum=1e4)
    except ParameterError as exc:
        assert "--freq" in str(exc) and repr(text) in str(exc)
    else:
        assert np.isfinite(v) and 0 < v <= 1e4
