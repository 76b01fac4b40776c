"""The README's main job: the bundled default mount through the whole virtual rig."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

__all__ = ["run_demo", "DEFAULT_MOUNT"]

DEFAULT_MOUNT = "wang2005"


def run_demo(out: Path, *, mount: str = DEFAULT_MOUNT) -> int:
    from .cli import _report_dynamic, run_sweep
    from .mount import load_model
    from .record import write_history_csv, write_static_csv
    from .record.figures import plot_histories, plot_loops, plot_static
    from .rig import dynamic_test, static_test

    t0 = time.perf_counter()
    out = Path(out)
    model = load_model(mount)
    p = model.params
    print(f"hdm-mj demo: mount '{model.name}' ({p.description})")
    print(f"  network: {model.compiled.n_states} states {model.compiled.state_names}")

    st = static_test(model)
    files = [write_static_csv(out / "static.csv", st), plot_static(out / "static.png", st)]
    print(f"static test: stiffness {st.stiffness / 1e3:.2f} N/mm, |p| <= {np.abs(st.p_upper).max() / 1e3:.2f} kPa, "
          f"|Q| <= {np.abs(st.track_flow).max() * 1e6:.2f} cm^3/s")

    tests = []
    for f in (7.0, 10.0, 16.0, 50.0):
        d = dynamic_test(model, f, 1e-3, 800.0)
        tests.append(d)
        print(f"dynamic test {f:g} Hz, 1 mm, 800 N:")
        _report_dynamic(d)
        files.append(write_history_csv(out / f"harmonic_{f:g}Hz.csv", d))
    files += [plot_histories(out / "histories.png", tests), plot_loops(out / "loops.png", tests)]

    res, lin, sweep_files = run_sweep(model, np.geomspace(1, 100, 40), np.array([0.1e-3, 0.5e-3, 1e-3]),
                                      np.array([800.0]), method="time", out=out, extra_figures=False)
    files += list(sweep_files.values())

    print("\nsummary")
    print(f"  static stiffness           {st.stiffness / 1e3:8.2f} N/mm")
    print(f"  track natural frequency    {p.track_frequency(800.0):8.2f} Hz (blocked top, 800 N)")
    for A in (0.1e-3, 0.5e-3, 1e-3):
        m = res.select(amp_m=A)
        i = int(np.argmax(res.loss_angle_deg[m]))
        print(f"  peak loss angle {A * 1e3:3.1f} mm    {res.loss_angle_deg[m][i]:8.1f} deg at {res.freq_hz[m][i]:.2f} Hz")
    print(f"  sweep                      {res.K.size} cases in {res.info['wall_s']:.2f} s")
    print(f"  files in {out}/: " + ", ".join(f.name for f in files))
    print(f"  done in {time.perf_counter() - t0:.1f} s")
    return 0
