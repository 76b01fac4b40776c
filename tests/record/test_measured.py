"""Measured complex stiffness read from a rig CSV: the rig's own sweep.csv reads back, and every
bad file is one message naming the file, the line and the column.

Checklist: round trip through write_sweep_csv (independent: the writer is the tables module);
polar-only and rectangular-only files give the same K*; comments, blank lines and extra columns
ignored; a byte-order mark, CRLF lines and trailing commas read as the plain file; missing column,
NaN row, text cell, out-of-range value, duplicate point (also within the matching tolerance), a
row with a cell too many or too few, semicolon- or tab-separated files, inconsistent pairs, empty
file, missing file, folder, non-UTF-8 file: each a MeasuredDataError (a ParameterError: exit 2)
with file, line and column; point matching to 0.1 %.
"""

import numpy as np
import pytest

from hdm_mj.errors import ParameterError
from hdm_mj.record import write_sweep_csv
from hdm_mj.measured import MeasuredDataError, read_stiffness_csv
from hdm_mj.record.measured import comparison_table
from tests.record import synthetic as syn


def test_the_rigs_sweep_csv_reads_back_as_measured_points(tmp_path):
    res = syn.sweep_result()
    m = read_stiffness_csv(write_sweep_csv(tmp_path / "sweep.csv", res))
    np.testing.assert_allclose(m.K, res.K, rtol=1e-8)
    np.testing.assert_allclose(m.amp_m, res.amp_m, rtol=1e-9)
    np.testing.assert_array_equal(m.freq_hz, res.freq_hz)
    assert list(m.lines) == list(range(2, 2 + len(res.K))) and m.name == "sweep.csv"


def test_polar_and_rectangular_files_give_the_same_stiffness_and_extras_are_ignored(tmp_path):
    K = complex(300e3 * np.exp(1j * np.radians(40.0)))
    polar = tmp_path / "polar.csv"
    polar.write_text("# rig 3, 23 C\nfreq_Hz,amp_mm,preload_N,K_abs_N_per_mm,loss_angle_deg,temp_C\n\n"
                     "10,1,800,300,40,23.1\n")
    rect = tmp_path / "rect.csv"
    rect.write_text(f"amp_mm,freq_Hz,preload_N,K_storage_N_per_mm,K_loss_N_per_mm\n1,10,800,{K.real / 1e3!r},{K.imag / 1e3!r}\n")
    a, b = read_stiffness_csv(polar), read_stiffness_csv(rect)
    assert a.K[0] == pytest.approx(K, rel=1e-12) and b.K[0] == pytest.approx(K, rel=1e-12)
    assert a.lines[0] == 4  # comments and blank lines count as lines of the file


HEADER = "freq_Hz,amp_mm,preload_N,K_abs_N_per_mm,loss_angle_deg\n"
BAD = {
    "missing column": ("freq_Hz,preload_N,K_abs_N_per_mm,loss_angle_deg\n10,800,300,40\n", ["amp_mm", "missing"]),
    "no stiffness pair": ("freq_Hz,amp_mm,preload_N,K_abs_N_per_mm\n10,1,800,300\n", ["loss_angle_deg", "missing"]),
    "wrong unit": ("freq_Hz,amp_mm,preload_N,K_abs_kN_per_m,loss_angle_deg\n10,1,800,300,40\n",
                   ["K_abs_N_per_mm", "K_abs_kN_per_m"]),
    "NaN row": (HEADER + "10,1,800,300,40\n20,1,800,nan,35\n", ["line 3", "column K_abs_N_per_mm", "'nan'"]),
    "empty cell": (HEADER + "10,1,800,300,\n", ["line 2", "column loss_angle_deg", "''"]),
    "text": (HEADER + "10,1 mm,800,300,40\n", ["line 2", "column amp_mm", "'1 mm'"]),
    "zero frequency": (HEADER + "0,1,800,300,40\n", ["line 2", "column freq_Hz", "> 0 Hz"]),
    "negative amplitude": (HEADER + "10,-1,800,300,40\n", ["line 2", "column amp_mm"]),
    "negative preload": (HEADER + "10,1,-800,300,40\n", ["line 2", "column preload_N"]),
    "angle out of range": (HEADER + "10,1,800,300,400\n", ["line 2", "column loss_angle_deg"]),
    "duplicate point": (HEADER + "10,1,800,300,40\n20,1,800,310,30\n10,1,800,305,41\n",
                        ["lines 2 and 4", "same point", "10 Hz"]),
    "inconsistent pairs": ("freq_Hz,amp_mm,preload_N,K_abs_N_per_mm,loss_angle_deg,K_storage_N_per_mm,K_loss_N_per_mm\n"
                           "10,1,800,300,40,300,0\n", ["line 2", "K_storage_N_per_mm"]),
    "header twice": ("freq_Hz,freq_Hz,amp_mm\n1,2,3\n", ["freq_Hz", "more than once"]),
    # two points within the matching tolerance: both matched one computed case, the second unseen
    "point repeated within 0.1 %": (HEADER + "10,1,800,300,40\n10.005,1,800,310,41\n",
                                    ["lines 2 and 3", "10.005 Hz", "within the 0.1%"]),
    # a cell too many or too few: the values after it were read from the wrong columns, silently
    "a cell too many": (HEADER + "10,1,800,300,5,40\n", ["line 2 has 6 cells, the header 5"]),
    "a cell missing": ("freq_Hz,amp_mm,preload_N,K_abs_N_per_mm,loss_angle_deg,temp_C\n10,1,800,40,23.1\n",
                       ["line 2 has 5 cells, the header 6"]),
    # a European spreadsheet's export: the hint named a unit problem
    "semicolons": (HEADER.replace(",", ";") + "10;1,0;800;300,5;40\n", ["line 1", "separates its columns with semicolons"]),
    "tabs": (HEADER.replace(",", "\t") + "10\t1\t800\t300\t40\n", ["separates its columns with tabs"]),
    "no rows": (HEADER, ["no data rows"]),
    "empty": ("# only a comment\n", ["empty"]),
}


@pytest.mark.parametrize("case", BAD)
def test_a_bad_file_is_one_error_naming_file_line_and_column(tmp_path, case):
    text, expected = BAD[case]
    path = tmp_path / "lab.csv"
    path.write_text(text)
    with pytest.raises(MeasuredDataError) as exc:
        read_stiffness_csv(path)
    assert isinstance(exc.value, ParameterError) and str(path) in str(exc.value)
    for part in expected:
        assert part in str(exc.value)


def test_a_byte_order_mark_crlf_lines_and_trailing_commas_are_read(tmp_path):
    """What spreadsheets and loggers write: the values are those of the plain file."""
    plain, odd = tmp_path / "plain.csv", tmp_path / "odd.csv"
    plain.write_text(HEADER + "10,1,800,300,40\n16,1,800,320,30\n")
    odd.write_bytes(("\ufeff" + HEADER + "10,1,800,300,40,\n16,1,800,320,30,,\n").replace("\n", "\r\n").encode())
    a, b = read_stiffness_csv(plain), read_stiffness_csv(odd)
    np.testing.assert_array_equal(a.K, b.K)
    np.testing.assert_array_equal(a.freq_hz, b.freq_hz)


def test_a_file_that_is_missing_a_folder_or_not_text_is_refused(tmp_path):
    with pytest.raises(MeasuredDataError, match="no such file"):
        read_stiffness_csv(tmp_path / "nope.csv")
    with pytest.raises(MeasuredDataError, match="is a folder"):
        read_stiffness_csv(tmp_path)
    (tmp_path / "latin1.csv").write_bytes("freq_Hz,amp_mm\n10,\xb5\n".encode("latin-1"))
    with pytest.raises(MeasuredDataError, match="not UTF-8"):
        read_stiffness_csv(tmp_path / "latin1.csv")


def test_points_match_to_a_tenth_of_a_percent_and_compare_with_the_model(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text(HEADER + "10.005,1,800,330,44\n20,1,800,300,30\n")
    m = read_stiffness_csv(path)
    assert m.point(10.0, 1e-3, 800.0) == 0 and m.point(10.1, 1e-3, 800.0) is None and m.point(20, 1e-3, 0.0) is None
    cmp = comparison_table(m, np.array([10.0, 50.0]), np.array([1e-3, 1e-3]), np.array([800.0, 800.0]),
                           np.array([300e3 * np.exp(1j * np.radians(40.0)), 1e5]))
    assert list(cmp["freq_Hz"]) == [10.005, 20.0] and list(cmp["model"]) == ["computed", "interpolated"]
    assert cmp["K_abs_error_pct"][0] == pytest.approx(100 * (300 / 330 - 1))
    assert cmp["loss_angle_difference_deg"][0] == pytest.approx(-4.0)
    # two computed frequencies: linear in log f of log |K*| and of the angle (by hand: u = log 2 / log 5)
    u = np.log(2.0) / np.log(5.0)
    assert cmp["K_abs_model_N_per_mm"][1] == pytest.approx(300.0 ** (1 - u) * 100.0 ** u)
    assert cmp["loss_angle_model_deg"][1] == pytest.approx(40.0 * (1 - u))


def test_measured_points_between_computed_frequencies_are_compared_on_the_interpolated_curve():
    """Issue 24 item 8: 44 measured points against a 40-frequency sweep were compared at the 2 that
    coincide. Reference: the linear mount's exact K* at the measured frequencies (its closed-form
    linearisation), so every difference is the interpolation's; points outside the computed
    frequencies are counted, never extrapolated."""
    from hdm_mj.measured import MeasuredStiffness
    from hdm_mj.mount import load_model
    from hdm_mj.record.measured import comparison_line
    from hdm_mj.rig import sweep

    model = load_model("tests/data/lumped_notes.toml")
    res = sweep(model, np.geomspace(1.0, 100.0, 40), [1e-3], [800.0], method="linear")
    f = np.geomspace(0.8, 120.0, 44)
    m = MeasuredStiffness("lab.csv", f, np.full(44, 1e-3), np.full(44, 800.0), model.linear_complex_stiffness(f, 800.0),
                          np.arange(2, 46))
    cmp = comparison_table(m, res.freq_hz, res.amp_m, res.preload_n, res.K)
    assert len(cmp["freq_Hz"]) == 40 and list(cmp["model"]).count("interpolated") == 38
    assert np.abs(cmp["K_abs_error_pct"]).max() < 0.5 and np.abs(cmp["loss_angle_difference_deg"]).max() < 1.0
    line = comparison_line(m, cmp)
    assert "2 at computed cases, 38 interpolated" in line and "cubic spline in log frequency" in line
    assert "4 outside the computed frequencies" in line and "lines 4-9, 12-43" in line
    # the largest differences are those of the compared points, said as such (they read as the others')
    assert "(not compared); the 40 compared: |K*| error up to" in line


LAB = ("Frequency [Hz];Displacement p-p (mm);Preload [kN];Kdyn;Phase [rad];Temp\n"
       "10,0;2,0;0,8;330,0;0,76794487;23,1\n20,0;2,0;0,8;300,0;0,52359878;23,4\n")
LAB_MAP = ("separator=semicolon,decimal=comma,freq=Frequency [Hz],amp_pp=Displacement p-p (mm),preload=Preload [kN],"
           "K_abs=Kdyn[kN/m],loss_angle=Phase [rad]")


def test_a_lab_export_reads_through_a_column_map(tmp_path):
    """A lab export (semicolons, decimal commas, peak-to-peak in mm, kN, kN/m, radians) read through
    --columns text or a TOML file gives the same points as the standard file (its reference,
    written by hand in the tool's own layout and units)."""
    (tmp_path / "lab.csv").write_text(LAB)
    (tmp_path / "std.csv").write_text(HEADER + "10,1,800,330,44\n20,1,800,300,30\n")
    std = read_stiffness_csv(tmp_path / "std.csv")
    (tmp_path / "map.toml").write_text('separator = ";"\ndecimal = ","\n[columns]\nfreq = "Frequency [Hz]"\n'
                                       'amp_pp = "Displacement p-p (mm)"\npreload = "Preload[kN]"\n'
                                       'K_abs = "Kdyn [kN/m]"\nloss_angle = "Phase"\n')
    for columns in (LAB_MAP, str(tmp_path / "map.toml")):
        lab = read_stiffness_csv(tmp_path / "lab.csv", columns=columns)
        np.testing.assert_allclose(lab.K, std.K, rtol=1e-8)
        np.testing.assert_allclose(lab.amp_m, std.amp_m)
        np.testing.assert_allclose(lab.preload_n, std.preload_n)
        assert list(lab.lines) == [2, 3]
    one = read_stiffness_csv(tmp_path / "lab.csv", columns=LAB_MAP.replace("preload=Preload [kN]", "preload=0.8 kN"))
    np.testing.assert_allclose(one.preload_n, [800.0, 800.0])


@pytest.mark.parametrize("columns, needles", [
    (LAB_MAP.replace("Kdyn[kN/m]", "Kdyn"), ["K_abs = 'Kdyn'", "give the column's unit"]),
    (LAB_MAP.replace("Kdyn[kN/m]", "Kdyn[mm]"), ["'mm' is not a unit of K_abs"]),
    (LAB_MAP.replace("Kdyn[kN/m]", "Kdin[kN/m]"), ["no column 'Kdin'", "columns present: Frequency [Hz]"]),
    (LAB_MAP + ",temp=Temp[degC]", ["unknown role 'temp'"]),
    (LAB_MAP + ",amp=1 mm", ["amp (half the peak-to-peak) or amp_pp"]),
    ("separator=semicolon,freq", ["'freq': expected ROLE=HEADER[UNIT]"]),
    (LAB_MAP.replace("decimal=comma,", ""), ["line 2, column Frequency [Hz] = '10,0': expected a number"]),
])
def test_a_bad_column_map_is_one_message_naming_it(tmp_path, columns, needles):
    """Each mistake in a mapping: one MeasuredDataError naming the role, the header or unit given."""
    (tmp_path / "lab.csv").write_text(LAB)
    with pytest.raises(MeasuredDataError) as exc:
        read_stiffness_csv(tmp_path / "lab.csv", columns=columns)
    for needle in needles:
        assert needle in str(exc.value)


def test_a_lab_export_without_a_map_is_told_how_to_map_it(tmp_path):
    """The old refusal (`missing column(s) freq_Hz ...`) gave no way on; now it names --columns."""
    (tmp_path / "lab.csv").write_text("Frequency [Hz],Kdyn\n10,330\n")
    with pytest.raises(MeasuredDataError, match="--columns freq=HEADER"):
        read_stiffness_csv(tmp_path / "lab.csv")


def test_sweep_measured_takes_a_column_map_and_interpolates(tmp_path, capsys):
    """``sweep --measured LAB --columns ...`` end to end: the lab's 10 and 20 Hz points on a sweep
    computed at 5, 15 and 30 Hz are both compared, interpolated, and the output says so."""
    from hdm_mj.cli import main

    (tmp_path / "lab.csv").write_text(LAB)
    rc = main(["sweep", "tests/data/lumped_notes.toml", "--freq", "5,15,30", "--amp", "1", "--preload", "800",
               "--method", "linear", "--measured", str(tmp_path / "lab.csv"), "--columns", LAB_MAP])
    out = capsys.readouterr().out
    assert rc == 0
    assert "2 points from" in out and "0 at computed cases, 2 interpolated on the computed curve (lines 2-3" in out
