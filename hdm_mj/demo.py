"""The README's main job: the bundled default mount through the whole virtual rig, then the 6-DOF
powertrain idle scene in MuJoCo with its rerun recording."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

__all__ = ["run_demo", "DEFAULT_MOUNT", "DEFAULT_SCENE"]

DEFAULT_MOUNT = "wang2005"
DEFAULT_SCENE = Path(__file__).resolve().parents[1] / "scenes" / "powertrain_idle.xml"
SCENE_SECONDS = 2.0


def run_demo(out: Path, *, mount: str = DEFAULT_MOUNT, scene_path: Path = DEFAULT_SCENE) -> int:
    from tqdm import tqdm

    from .cli import _report_dynamic, record_scene, rerun_settings, run_sweep
    from .mj import load_scene
    from .mount import load_model
    from .record import write_history_csv, write_mounts_csv, write_static_csv
    from .record.figures import plot_histories, plot_loops, plot_static
    from .rig import dynamic_test, static_test

    t0 = time.perf_counter()
    out = Path(out)
    stages = tqdm(total=4, desc="demo", unit="stage", file=sys.stderr, leave=False)
    log = tqdm.write

    model = load_model(mount)
    p = model.params
    log(f"hdm-mj demo: mount '{model.name}' ({p.description})")
    log(f"  network: {model.compiled.n_states} states {model.compiled.state_names}")
    if getattr(p, "maxwell", None) is not None:
        fit = p.maxwell
        log(f"  rubber viscoelastic fit: {len(fit.stiffness)} Maxwell branches, max |K| error "
            f"{fit.max_rel_error_abs * 100:.1f} %, max loss-angle error {fit.max_error_loss_deg:.2f} deg")

    stages.set_description("demo: static test")
    st = static_test(model)
    files = [write_static_csv(out / "static.csv", st), plot_static(out / "static.png", st)]
    log(f"static test: stiffness {st.stiffness / 1e3:.2f} N/mm, |p| <= {np.abs(st.p_upper).max() / 1e3:.2f} kPa, "
        f"|Q| <= {np.abs(st.track_flow).max() * 1e6:.2f} cm^3/s")
    stages.update()

    stages.set_description("demo: dynamic tests")
    tests = []
    for f in (7.0, 10.0, 16.0, 50.0):
        d = dynamic_test(model, f, 1e-3, 800.0)
        tests.append(d)
        log(f"dynamic test {f:g} Hz, 1 mm, 800 N:")
        _report_dynamic(d)
        files.append(write_history_csv(out / f"harmonic_{f:g}Hz.csv", d))
    files += [plot_histories(out / "histories.png", tests), plot_loops(out / "loops.png", tests)]
    stages.update()

    stages.set_description("demo: frequency sweep")
    res, _, sweep_files = run_sweep(model, np.geomspace(1, 100, 40), np.array([0.1e-3, 0.5e-3, 1e-3]),
                                    np.array([800.0]), method="time", out=out, extra_figures=False)
    files += list(sweep_files.values())
    stages.update()

    stages.set_description("demo: 6-DOF idle scene")
    scene = load_scene(scene_path, excitation="idle")
    sim = scene.simulate(SCENE_SECONDS, pose_every=rerun_settings(scene.model.opt.timestep)[0])
    files.append(write_mounts_csv(out / "mounts.csv", sim))
    rrd = record_scene(scene, sim, out / "run.rrd", scene_path.name)
    files.append(rrd)
    stages.update()
    stages.close()

    hdm = sim.mounts[scene.mounts[0].actuator]
    late = sim.time > SCENE_SECONDS / 2
    print("\nsummary")
    print(f"  static stiffness           {st.stiffness / 1e3:8.2f} N/mm")
    print(f"  track natural frequency    {p.track_frequency(800.0):8.2f} Hz (blocked top, 800 N)")
    for A in (0.1e-3, 0.5e-3, 1e-3):
        m = res.select(amp_m=A)
        i = int(np.argmax(res.loss_angle_deg[m]))
        print(f"  peak loss angle {A * 1e3:3.1f} mm    {res.loss_angle_deg[m][i]:8.1f} deg at {res.freq_hz[m][i]:.2f} Hz")
    print(f"  sweep                      {res.K.size} cases in {res.info['wall_s']:.2f} s")
    print(f"  idle scene (30 Hz, 156 N m): HDM '{scene.mounts[0].actuator}' static {scene.mounts[0].preload:.0f} N, "
          f"force {np.ptp(hdm['force'][late]) / 2:.1f} N amplitude, upper chamber "
          f"{np.ptp(hdm['p_upper'][late]) / 2e3:.2f} kPa amplitude")
    print(f"  files in {out}/: " + ", ".join(f.name for f in files))
    print(f"  review the scene run:      rerun {rrd}")
    print(f"  done in {time.perf_counter() - t0:.1f} s")
    return 0
