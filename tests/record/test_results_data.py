"""Results as data both ways (issue 24, item 7): the trust marks are flags, the complex stiffness is a
column beside K' and K'', a ``sweep.csv`` reads back into the result it was written from, and the
figures take what ``to_dataframe()`` returns; ``plot(ax=...)`` draws into the caller's axes.

The reference of each round trip is the result itself (closed-form standard linear solid of
``synthetic``, so no integration): what comes back must equal what went out."""

import matplotlib.figure as mpl_figure
import numpy as np
import pytest

from hdm_mj.rig import SweepResult
from hdm_mj.rig.lanes import DIVERGED, SETTLED, UNSETTLED

from .synthetic import dynamic_result, modal_result, simulation_result, static_result, sweep_result

pd = pytest.importorskip("pandas")


def _marked():
    """A synthetic sweep with every kind of trust mark and the cavitation columns."""
    r = sweep_result()
    n = r.K.size
    r.status = np.array([SETTLED] * (n - 2) + [UNSETTLED, DIVERGED])
    r.K = r.K.copy()
    r.K[-1] = complex(np.nan, np.nan)
    r.error_estimate = np.linspace(1e-6, 1e-4, n)
    r.extrapolated = np.arange(n) % 3 == 0
    r.cavitation = {"p_upper_abs_min": np.linspace(20e3, 90e3, n), "cavitating_share": np.linspace(0, 0.2, n),
                    "vapour_share": np.zeros(n)}
    r.info["rtol"] = 1e-5
    return r


def _same(a, b, rtol=1e-12):
    """Frames equal to ``rtol``; the complex column compared by numpy (pandas does not take its NaN
    for equal)."""
    np.testing.assert_allclose(a["K_N_per_mm"].to_numpy(), b["K_N_per_mm"].to_numpy(), rtol=rtol)
    pd.testing.assert_frame_equal(a.drop(columns="K_N_per_mm"), b.drop(columns="K_N_per_mm"), rtol=rtol,
                                  check_exact=False)
    assert a.attrs == b.attrs


def test_trust_marks_are_booleans_and_the_complex_stiffness_is_a_column():
    """settled/extrapolated were float64 on a59f36f and no complex column existed; K_N_per_mm must
    equal K' + i K'' of the same frame and the result's K in N/mm."""
    r = _marked()
    df = r.to_dataframe()
    assert df["settled"].dtype == bool and df["extrapolated"].dtype == bool
    assert list(df["settled"]) == list(r.settled) and list(df["extrapolated"]) == list(r.extrapolated)
    assert df["K_N_per_mm"].dtype == complex and df.attrs["units"]["K_N_per_mm"] == "N/mm"
    cols = list(df.columns)
    assert cols.index("K_N_per_mm") == cols.index("K_loss_N_per_mm") + 1
    ok = np.isfinite(r.K)
    np.testing.assert_allclose(df["K_N_per_mm"][ok], (df["K_storage_N_per_mm"] + 1j * df["K_loss_N_per_mm"])[ok])
    np.testing.assert_allclose(df["K_N_per_mm"][ok], r.K[ok] / 1e3)


def test_sweep_csv_reads_back_into_the_same_result(tmp_path):
    """to_csv -> from_csv -> equal frames (to the CSV's 9 digits), trust marks included: an
    unsettled case comes back unsettled, a diverged one (K not finite) diverged."""
    r = _marked()
    path = r.to_csv(tmp_path / "sweep.csv")
    back = SweepResult.from_csv(path, mount=r.mount, rtol=1e-5)
    assert back.method == "time" and list(back.status_name) == list(r.status_name)
    _same(back.to_dataframe(), r.to_dataframe(), rtol=5e-9)


def test_a_data_frame_reads_back_into_the_same_result():
    r = _marked()
    back = SweepResult.from_dataframe(r.to_dataframe())
    assert (back.mount, back.method, back.info) == (r.mount, r.method, r.info)
    _same(back.to_dataframe(), r.to_dataframe())


def test_from_csv_names_the_file_and_the_missing_column(tmp_path):
    from hdm_mj.errors import ParameterError

    bad = tmp_path / "other.csv"
    bad.write_text("freq_Hz,amp_mm\n1,2\n")
    with pytest.raises(ParameterError, match=r"other\.csv: missing column\(s\) preload_N"):
        SweepResult.from_csv(bad)


def test_linear_method_is_recognised_from_the_csv(tmp_path):
    r = sweep_result(method="linear")
    r.error_estimate = 0.0
    assert SweepResult.from_csv(r.to_csv(tmp_path / "s.csv")).method == "linear"


def test_stiffness_figure_takes_what_to_dataframe_returns(tmp_path):
    """On a59f36f stiffness_figure(DataFrame) failed on ``amp_m``; the curves drawn from the frame
    (and from sweep.csv read by pandas) must be the result's own, point for point."""
    from hdm_mj.record.figures import stiffness_figure

    r = sweep_result()
    direct = stiffness_figure(r)
    for source in (r.to_dataframe(), pd.read_csv(r.to_csv(tmp_path / "s.csv"))):
        fig = stiffness_figure(source)
        for a, b in zip(direct.axes, fig.axes):
            for la, lb in zip(a.lines, b.lines):
                np.testing.assert_allclose(lb.get_xydata(), la.get_xydata(), rtol=1e-8)
    with pytest.raises(TypeError, match="columns of sweep.csv"):
        stiffness_figure(pd.DataFrame({"x": [1.0]}))


def test_plot_draws_into_one_axes_as_the_readme_says():
    """README: "pass ax= or fig=". result.plot(ax=ax) raised TypeError on a59f36f; with one axes
    |K*| goes on it and the loss angle on its twin, both in that axes' figure."""
    from hdm_mj.record.figures import Figure

    f = Figure()
    ax = f.subplots()
    assert sweep_result().plot(ax=ax) is f
    assert len(f.axes) == 2 and f.axes[0] is ax and ax.lines
    ax2 = Figure().subplots()
    assert isinstance(dynamic_result().plot(kind="loops", fig=ax2.figure), mpl_figure.Figure)
    for make in (static_result, modal_result, simulation_result):
        with pytest.raises(TypeError, match="pass fig="):
            make().plot(ax=Figure().subplots())


def test_a_bad_cell_after_a_blank_row_is_named_at_its_own_line(tmp_path):
    """read_csv_columns skipped blank rows before numbering the lines, so a bad cell below one was
    reported a line early; the file's own line 4 is the reference."""
    import pytest

    from hdm_mj.errors import ParameterError
    from hdm_mj.frames import read_csv_columns

    (tmp_path / "s.csv").write_text("a,b\n1,2\n\nx,3\n")
    with pytest.raises(ParameterError, match=r"line 4, column a = 'x'"):
        read_csv_columns(tmp_path / "s.csv", ["a"])
