"""Results as data: every result's frame carries its units (in the column names and ``attrs``), has
the shape of the result, equals the CSV written from it, and a sweep is a grid in xarray.

Independent references: the expected values are computed here from the result's SI fields with
numpy and the literal unit factors (1e3 N/m per N/mm, 1e-3 m per mm), not through the table code;
the CSVs are read back with pandas' own reader.
"""

import numpy as np
import pytest

from hdm_mj.errors import ParameterError
from hdm_mj.frames import MissingExtraError, Table
from hdm_mj.record.tables import write_csv, write_history_csv, write_mounts_csv, write_static_csv, write_sweep_csv

from .synthetic import dynamic_result, modal_result, simulation_result, static_result, sweep_result

pd = pytest.importorskip("pandas")
xr = pytest.importorskip("xarray")

FREQS, AMPS, PRELOADS = (2.0, 5.0, 10.0, 20.0, 50.0), (1e-4, 1e-3), (600.0, 800.0)


def test_a_sweep_frame_has_one_row_per_case_and_its_units():
    res = sweep_result(FREQS, AMPS, PRELOADS)
    df = res.to_dataframe()
    assert df.shape == (len(FREQS) * len(AMPS) * len(PRELOADS), 11)
    assert list(df.columns[:8]) == ["freq_Hz", "amp_mm", "preload_N", "K_abs_N_per_mm", "K_storage_N_per_mm",
                                    "K_loss_N_per_mm", "K_N_per_mm", "loss_angle_deg"]
    units = df.attrs["units"]
    assert units["K_abs_N_per_mm"] == "N/mm" and units["amp_mm"] == "mm" and units["loss_angle_deg"] == "deg"
    assert units["settled"] == "1" and df.attrs["mount"] == "synthetic"
    np.testing.assert_allclose(df["K_abs_N_per_mm"], np.abs(res.K) / 1e3, rtol=1e-14)
    np.testing.assert_allclose(df["amp_mm"], res.amp_m / 1e-3, rtol=1e-14)
    np.testing.assert_allclose(df["loss_angle_deg"], np.degrees(np.angle(res.K)), rtol=1e-13)


@pytest.mark.parametrize("make, write", [
    (lambda: sweep_result(FREQS, AMPS, PRELOADS), write_sweep_csv), (dynamic_result, write_history_csv),
    (static_result, write_static_csv), (simulation_result, write_mounts_csv),
    (modal_result, lambda path, r: write_csv(path, r.table()))])
def test_frame_to_csv_to_frame_round_trips(tmp_path, make, write):
    """The CSV is written from the same table as the frame: read back, it has the frame's columns
    and values to the CSV's 9 significant digits (a sweep's frame has the complex K beside its parts,
    which the CSV holds as K' and K'')."""
    res = make()
    df = res.to_dataframe().drop(columns="K_N_per_mm", errors="ignore")
    back = pd.read_csv(write(tmp_path / "t.csv", res))
    assert list(back.columns) == list(df.columns)
    np.testing.assert_allclose(back.to_numpy(float), df.to_numpy(float), rtol=5e-9, atol=1e-12)


def test_a_sweep_is_a_grid_of_frequency_amplitude_and_preload():
    res = sweep_result(FREQS, AMPS, PRELOADS)
    ds = res.to_xarray()
    assert dict(ds.sizes) == {"freq_Hz": len(FREQS), "amp_mm": len(AMPS), "preload_N": len(PRELOADS)}
    assert ds["K_abs_N_per_mm"].attrs["units"] == "N/mm" and ds["amp_mm"].attrs["units"] == "mm"
    np.testing.assert_allclose(ds["amp_mm"], np.array(AMPS) / 1e-3)
    for F, A, P, K in zip(res.freq_hz, res.amp_m, res.preload_n, res.K):
        v = ds["K_loss_N_per_mm"].sel(freq_Hz=F, amp_mm=A / 1e-3, preload_N=P)
        assert float(v) == pytest.approx(K.imag / 1e3, rel=1e-14)


def test_a_grid_with_two_rows_at_one_point_is_refused():
    t = Table.from_units([("freq", "Hz", [1.0, 1.0]), ("K", "N/mm", [2.0, 3.0])])
    with pytest.raises(ParameterError, match="several rows"):
        t.to_xarray(["freq_Hz"])


def test_a_grid_point_not_swept_is_nan_not_a_number():
    t = Table.from_units([("freq", "Hz", [1.0, 2.0, 1.0]), ("amp", "mm", [0.1, 0.1, 1.0]), ("K", "N/mm", [2.0, 3.0, 4.0])])
    ds = t.to_xarray(["freq_Hz", "amp_mm"])
    assert np.isnan(float(ds["K_N_per_mm"].sel(freq_Hz=2.0, amp_mm=1.0)))


def test_histories_frames_carry_the_conditions_in_attrs():
    d = dynamic_result()
    df = d.to_dataframe()
    assert len(df) == len(d.t) and df.attrs["units"]["p_upper_kPa"] == "kPa"
    assert df.attrs["freq_Hz"] == 10.0 and df.attrs["amp_mm"] == pytest.approx(1.0)
    assert df.attrs["K_abs_N_per_mm"] == pytest.approx(abs(d.K) / 1e3) and df.attrs["status"] == "settled"
    np.testing.assert_allclose(df["deflection_mm"], d.deflection / 1e-3)
    st = static_result()
    assert st.to_dataframe().attrs["static_stiffness_N_per_mm"] == pytest.approx(155.0)


def test_a_scene_run_and_the_modes_as_frames():
    run = simulation_result()
    df = run.to_dataframe()
    assert df.shape[0] == len(run.time) and "m1_hdm_force_N" in df and df.attrs["units"]["m1_hdm_track_flow_cm3_per_s"] == "cm^3/s"
    modes = modal_result().to_dataframe()
    # two methods x three modes; method, mode, f, zeta, decoupling, body share, 3 DOF shares
    assert modes.shape == (6, 6 + 3)
    assert list(modes["method"]) == [0, 0, 0, 1, 1, 1] and modes.attrs["units"]["x_pct"] == "%"
    assert modes.attrs["units"]["body_share_pct"] == "%"


def test_without_pandas_the_error_names_the_extra(monkeypatch):
    import hdm_mj.frames as frames

    real = frames.importlib.import_module

    def no_pandas(name, *args):
        if name == "pandas":
            raise ModuleNotFoundError("No module named 'pandas'")
        return real(name, *args)

    monkeypatch.setattr(frames.importlib, "import_module", no_pandas)
    with pytest.raises(MissingExtraError, match=r"hdm-mj\[data\]"):
        sweep_result().to_dataframe()
