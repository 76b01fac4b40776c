"""Figures as objects: every function returns a Figure, draws into a given axis or figure, shows
what it says it shows.

Checklist: a Figure from every function, not registered with pyplot, renders for notebooks; drawn
into a given Axes / SubFigure; no backend chosen by the record layer; every title names mount,
preload and amplitude; columns with units; the drawn data equal the result's (closed-form results
of tests/record/synthetic.py: the expected values are computed here, not read back from the
figure code); the measured overlay and the linearised curve are there; 1-2-5 decade labels; the
hysteresis loop of a linear element encloses pi X^2 K'' (the energy dissipated per cycle, an
identity independent of the drawing code), for the closed form and for the rig's own time
integration of the lumped mount; the modal heat map holds the energy shares with the decoupling
line and the excitations; files written atomically.
"""

import subprocess
import sys

import matplotlib.figure
import numpy as np
import pytest

from hdm_mj.record import figures as fg
from hdm_mj.measured import MeasuredStiffness
from tests.record import synthetic as syn


def measured_points(freqs=(5.0, 20.0), amp=1e-3, preload=800.0):
    f = np.asarray(freqs, float)
    return MeasuredStiffness("lab/measured.csv", f, np.full(f.size, amp), np.full(f.size, preload), syn.sls(f) * 1.1,
                             np.arange(2, f.size + 2))


FIGURES = {
    "stiffness": lambda **kw: fg.stiffness_figure(syn.sweep_result(), **kw),
    "static": lambda **kw: fg.static_figure(syn.static_result(), **kw),
    "loops": lambda **kw: fg.loops_figure([syn.dynamic_result(f) for f in (5.0, 10.0)], **kw),
    "histories": lambda **kw: fg.histories_figure([syn.dynamic_result(f) for f in (5.0, 10.0)], **kw),
    "modes": lambda **kw: fg.modes_figure(syn.modal_result(), **kw),
    "scene_mounts": lambda **kw: fg.scene_mounts_figure(syn.simulation_result(), **kw),
    "compare_rubber": lambda **kw: fg.compare_rubber_figure(syn.compare_runs()[0], motion=syn.compare_runs()[1],
                                                            firing_hz=30.0, body="powertrain", **kw),
}
ONE_PANEL = {"loops"}


def _lines(fig, label_part: str):
    return [ln for ax in fig.get_axes() for ln in ax.get_lines() if label_part in str(ln.get_label())]


def _inside(ax, sub) -> bool:
    f = ax.figure
    while f is not sub and isinstance(f, matplotlib.figure.SubFigure):
        f = f._parent
    return f is sub


def _texts(fig) -> str:
    parts = [fig.get_suptitle()] + [sf.get_suptitle() for sf in fig.subfigs]
    for ax in fig.get_axes():
        parts += [ax.get_title(), ax.get_xlabel(), ax.get_ylabel()]
    return " | ".join(parts)


@pytest.mark.parametrize("name", FIGURES)
def test_every_figure_function_returns_a_figure_not_held_by_pyplot(name):
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    fig = FIGURES[name]()
    assert isinstance(fig, matplotlib.figure.Figure) and fig.get_axes()
    assert plt.get_fignums() == before  # nothing to close, nothing shown twice in a notebook
    assert fig._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n"  # what a notebook displays


@pytest.mark.parametrize("name", FIGURES)
def test_every_figure_function_draws_into_what_it_is_given(name):
    host = matplotlib.figure.Figure()
    if name in ONE_PANEL:
        ax = host.subplots()
        assert FIGURES[name](ax=ax) is host and ax.get_lines()
    else:
        left, right = host.subfigures(1, 2)
        assert FIGURES[name](fig=right) is host
        assert host.get_axes() and all(_inside(ax, right) for ax in host.get_axes())


def test_stiffness_figure_draws_into_two_given_axes():
    host = matplotlib.figure.Figure()
    axes = host.subplots(2, 1)
    assert fg.stiffness_figure(syn.sweep_result(), axes=axes) is host
    assert all(len(ax.get_lines()) == 2 for ax in axes)  # one curve per amplitude


def test_the_record_layer_chooses_no_backend():
    """Drawing and rendering a figure leaves matplotlib's backend unresolved ("auto"), so a
    notebook's inline backend or a desktop's window backend is the one pyplot would pick."""
    import os
    from pathlib import Path

    code = ("import matplotlib\n"
            "from hdm_mj.record import figures\n"
            "from tests.record import synthetic\n"
            "figures.stiffness_figure(synthetic.sweep_result())._repr_png_()\n"
            "print(matplotlib.rcParams._get_backend_or_none())\n")
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=root, check=True)
    assert out.stdout.strip() == "None"


@pytest.mark.parametrize("name", FIGURES)
def test_every_figure_is_titled_with_its_subject_and_conditions(name):
    text = _texts(FIGURES[name]())
    assert "synthetic" in text
    if name in ("stiffness", "loops", "histories"):
        assert "preload 800 N" in text and "amplitude" in text and " mm" in text
    if name == "static":
        assert "preload 0 N" in text and "X1 = 3 mm" in text


def test_sweep_title_lists_every_amplitude_and_preload():
    fig = fg.stiffness_figure(syn.sweep_result(amps=(1e-4, 5e-4, 1e-3), preloads=(400.0, 800.0)))
    assert "preload 400, 800 N, amplitude 0.1, 0.5, 1 mm" in _texts(fig)


@pytest.mark.parametrize("form, expected", [("polar", lambda K: (np.abs(K) / 1e3, np.degrees(np.angle(K)))),
                                            ("rectangular", lambda K: (K.real / 1e3, K.imag / 1e3))])
def test_stiffness_curves_linear_line_and_measured_points_carry_the_data(form, expected):
    res = syn.sweep_result()
    f_lin = np.geomspace(1, 100, 400)
    lin = syn.SweepResult("synthetic", "linear", f_lin, np.full(400, 1e-3), np.full(400, 800.0), syn.sls(f_lin))
    meas = measured_points()
    fig = fg.stiffness_figure(res, linear=lin, measured=meas, form=form)
    top, bottom = fig.get_axes()
    for ax, k in ((top, 0), (bottom, 1)):
        curve = [ln for ln in ax.get_lines() if ln.get_label() == "1 mm, 800 N"][0]
        sel = np.isclose(res.amp_m, 1e-3)
        np.testing.assert_allclose(curve.get_xdata(), res.freq_hz[sel])
        np.testing.assert_allclose(curve.get_ydata(), expected(res.K[sel])[k])
        line = [ln for ln in ax.get_lines() if ln.get_label().startswith("linearised")][0]
        assert len(line.get_xdata()) == 400
        np.testing.assert_allclose(line.get_ydata(), expected(syn.sls(f_lin))[k])
        pts = [ln for ln in ax.get_lines() if ln.get_label().startswith("measured")][0]
        assert pts.get_linestyle() == "None" and "measured.csv" in pts.get_label()
        np.testing.assert_allclose(pts.get_xdata(), meas.freq_hz)
        np.testing.assert_allclose(pts.get_ydata(), expected(meas.K)[k])
        assert pts.get_color() == curve.get_color()  # the measured points take the colour of their amplitude
    labels = " ".join(ax.get_ylabel() for ax in (top, bottom))
    assert ("|K*| (N/mm)" in labels and "loss angle" in labels) if form == "polar" else ("K' (N/mm)" in labels
                                                                                         and "K'' (N/mm)" in labels)


def test_frequency_axes_are_labelled_1_2_5_per_decade():
    fig = fg.stiffness_figure(syn.sweep_result(freqs=(1.0, 100.0)))
    ax = fig.get_axes()[1]
    fig.canvas.draw()
    shown = [t.get_text() for t in ax.get_xticklabels() if 1 <= t.get_position()[0] <= 100]
    assert shown == ["1", "2", "5", "10", "20", "50", "100"]
    assert ax.get_xscale() == "log"


def _enclosed_area(x, y) -> float:
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def test_loops_are_hysteresis_loops_enclosing_the_dissipated_energy():
    d = syn.dynamic_result(10.0, amp_m=1e-3, samples=400, cycles=1)
    meas = measured_points(freqs=(10.0,))
    fig = fg.loops_figure([d], measured=meas)
    ax = fig.get_axes()[0]
    assert "hysteresis loops" in ax.get_title()
    loop = _lines(fig, "10 Hz:")[0]
    assert f"loss angle {np.degrees(np.angle(d.K)):.1f}°" in loop.get_label()
    # the energy a linear element dissipates per cycle is pi X^2 K'' (N mm from mm and N)
    X_mm = 1.0
    # (400 samples a cycle: a polygon's area is short of the ellipse's by (2 pi / 400)^2 / 6 = 4.1e-5)
    assert _enclosed_area(loop.get_xdata(), loop.get_ydata()) == pytest.approx(np.pi * X_mm**2 * d.K.imag / 1e3, rel=1e-4)
    ring = _lines(fig, "measured 10 Hz")[0]
    Km = meas.K[0]
    assert np.max(ring.get_ydata()) == pytest.approx(abs(Km) * 1e-3, rel=2e-4)  # |K*| X (9.8e-5 achieved)
    assert _enclosed_area(ring.get_xdata(), ring.get_ydata()) == pytest.approx(np.pi * X_mm**2 * Km.imag / 1e3, rel=5e-4)


def test_the_rigs_loop_of_the_linear_lumped_mount_matches_its_first_harmonic_ellipse(lumped_model):
    """The lumped mount is linear: its integrated loop and the ellipse drawn from its K* (the
    measured-overlay formula) enclose the same area, pi X^2 K''."""
    from hdm_mj.rig import dynamic_test

    d = dynamic_test(lumped_model, 8.0, 1e-3, 800.0, cycles_shown=1)
    from dataclasses import replace

    as_measured = replace(measured_points(freqs=(8.0,)), K=np.array([d.K]))
    fig = fg.loops_figure([d], measured=as_measured)
    loop, ring = _lines(fig, "8 Hz:")[0], _lines(fig, "measured 8 Hz")[0]
    expected = np.pi * 1.0**2 * d.K.imag / 1e3
    assert _enclosed_area(loop.get_xdata(), loop.get_ydata()) == pytest.approx(expected, rel=3e-3)  # 1.6e-3 achieved
    assert _enclosed_area(ring.get_xdata(), ring.get_ydata()) == pytest.approx(expected, rel=5e-4)  # 2.0e-4 achieved


def test_histories_show_the_imposed_displacement_with_force_pressure_and_flow_under_unit_headers():
    d = syn.dynamic_result(10.0)
    fig = fg.histories_figure([d])
    axes = fig.get_axes()
    heads = [ax.get_title() for ax in axes]
    assert heads == ["imposed displacement x - x0 (mm)", "reaction force F (N)", "chamber gauge pressure p (kPa)",
                     "track flow Q (cm³/s)"]
    x = axes[0].get_lines()[0].get_ydata()
    assert x.min() == pytest.approx(0.0, abs=1e-9) and x.max() == pytest.approx(2.0, rel=1e-4)  # 0 to 2X in mm
    np.testing.assert_allclose(axes[1].get_lines()[0].get_ydata(), d.outputs["force"])
    np.testing.assert_allclose(axes[3].get_lines()[0].get_ydata(), d.outputs["track_flow"] * 1e6)
    assert "10 Hz" in axes[0].get_ylabel() and "|K*|" in axes[0].get_ylabel()


def test_modes_heat_map_holds_the_shares_with_decoupling_line_mode_numbers_and_excitations():
    r = syn.modal_result()
    fig = fg.modes_figure(r, excitations={"idle 30 Hz": 30.0, "road shake 10-15 Hz": (10.0, 15.0)})
    assert len(fig.subfigs) == 2
    for sub, modes in zip(fig.subfigs, (r.dynamic_stiffness, r.linearised)):
        heat, bars, freq = sub.axes
        np.testing.assert_allclose(heat.get_images()[0].get_array(), [md.energy for md in modes])
        assert [t.get_text().split(":")[0] for t in heat.get_yticklabels()] == ["1", "2", "3"]
        assert [t.get_text() for t in heat.get_xticklabels()] == r.dof_labels
        assert any(np.allclose(ln.get_xdata(), 90.0) for ln in bars.get_lines())  # the 90 % line
        np.testing.assert_allclose([p.get_width() for p in bars.patches], [md.decoupling for md in modes])
        idle = [ln for ln in freq.get_lines() if ln.get_label() == "idle 30 Hz"][0]
        assert np.allclose(idle.get_xdata(), 30.0)
        band = [p for p in freq.patches if p.get_label() == "road shake 10-15 Hz"][0]
        x0, x1 = band.get_x(), band.get_x() + band.get_width()
        assert (x0, x1) == pytest.approx((10.0, 15.0))
        np.testing.assert_allclose(freq.get_lines()[0].get_xdata(), [md.freq_hz for md in modes])
    assert "body 90 %" in fig.subfigs[1].axes[0].get_yticklabels()[0].get_text()


def test_scene_mounts_figure_has_a_row_per_hdm_with_the_excitation_in_the_title():
    fig = fg.scene_mounts_figure(syn.simulation_result())
    assert "excitation idle" in fig.get_suptitle() and len(fig.get_axes()) == 4
    assert fig.get_axes()[0].get_title() == "deflection x - x0 (mm), x0 first sample shown"


def test_scene_mounts_figure_labels_the_static_load_it_is_given_and_draws_about_its_deflection():
    """The static load and deflection come from the caller (the scene's equilibrium), not from the
    first sample of the window drawn (issue 24, item 6: mounts.png said 638 N for a 601.4 N load)."""
    res = syn.simulation_result()
    name = next(iter(res.mounts))
    x = res.mounts[name]["deflection"]
    fig = fg.scene_mounts_figure(res, static={name: (601.44, float(x[0]) - 1e-4)})
    ax = fig.get_axes()[0]
    assert ax.get_ylabel() == f"{name}\nstatic 601.4 N" and ax.get_title().endswith("x0 static")
    np.testing.assert_allclose(ax.get_lines()[0].get_ydata(), (x - x[0] + 1e-4) * 1e3, atol=1e-12)


@pytest.mark.parametrize("suffix, magic", [(".png", b"\x89PNG"), (".svg", b"<?xml"), (".pdf", b"%PDF")])
def test_save_figure_writes_the_format_of_the_suffix_and_leaves_no_temporary(tmp_path, suffix, magic):
    path = fg.save_figure(FIGURES["loops"](), tmp_path / f"loops{suffix}")
    assert path.read_bytes()[:len(magic)] == magic
    assert [p.name for p in tmp_path.iterdir()] == [path.name]


def test_the_record_layer_has_no_backend_call():
    from pathlib import Path

    import hdm_mj.record as rec

    for src in Path(rec.__file__).parent.glob("*.py"):
        assert "matplotlib.use(" not in src.read_text(), src


def test_the_rubber_comparison_marks_the_firing_orders_and_finds_the_firing_line():
    """Reference: the synthetic base forces are sines at 30 Hz, the rubber's half the HDM's."""
    runs, motion = syn.compare_runs()
    fig = fg.compare_rubber_figure(runs, motion=motion, firing_hz=30.0, body="powertrain")
    spectrum = fig.get_axes()[1]
    marks = [ln.get_xdata()[0] for ln in spectrum.get_lines() if ln.get_linestyle() == ":"]
    assert marks == [30.0, 60.0, 90.0]
    hdm_z, rubber_z = (ln for ln in spectrum.get_lines() if ln.get_label() in ("HDM Fz", "rubber Fz"))
    peak = lambda ln: ln.get_xdata()[int(np.argmax(ln.get_ydata()))]  # noqa: E731
    assert peak(hdm_z) == pytest.approx(30.0, abs=2.5) and peak(rubber_z) == pytest.approx(30.0, abs=2.5)
    assert np.max(hdm_z.get_ydata()) == pytest.approx(2 * np.max(rubber_z.get_ydata()), rel=1e-6)
    assert len(fig.get_axes()) == 2 * 3 and "CG displacement" in _texts(fig)
