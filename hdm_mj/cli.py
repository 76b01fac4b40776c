"""The ``hdm-mj`` command line.

Arguments are in engineering units (mm, N, Hz); everything inside is SI.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from .units import ParameterError

__all__ = ["main", "parse_freq"]


def parse_freq(text: str) -> np.ndarray:
    """``A:B:N`` -> N log-spaced frequencies from A to B (Hz); ``a,b,c`` -> those values."""
    try:
        if ":" in text:
            a, b, n = text.split(":")
            a, b, n = float(a), float(b), int(n)
            if not (0 < a < b) or n < 2:
                raise ValueError
            return np.geomspace(a, b, n)
        vals = np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise ParameterError(f"--freq {text!r}: expected A:B:N (N log-spaced points, 0 < A < B, N >= 2) or a comma list") from None
    if np.any(vals <= 0):
        raise ParameterError(f"--freq {text!r}: frequencies must be > 0 Hz")
    return vals


def _floats(text: str, what: str, *, positive: bool) -> np.ndarray:
    try:
        vals = np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise ParameterError(f"{what} {text!r}: expected a number or a comma list") from None
    if np.any(vals <= 0 if positive else vals < 0):
        raise ParameterError(f"{what} {text!r}: values must be {'> 0' if positive else '>= 0'}")
    return vals


def _cmd_graph(args) -> int:
    from .examples import EXAMPLES

    if args.model in EXAMPLES:
        build, outputs = EXAMPLES[args.model]
        model = build().compile(outputs=list(outputs))
    else:
        from .mount import load_model

        model = load_model(args.model).compiled
    print(model.describe())
    if args.source:
        print("\ngenerated source:\n" + model.source)
    return 0


def _cmd_static(args) -> int:
    from .mount import load_model
    from .record import write_static_csv
    from .rig import static_test

    model = load_model(args.mount)
    st = static_test(model, amplitude_m=args.amp * 1e-3)
    print(f"{model.name}: static test, X1 = {args.amp:g} mm (stroke 0 to {2 * args.amp:g} mm)")
    print(f"  static stiffness        {st.stiffness / 1e3:10.2f} N/mm")
    print(f"  peak force              {st.force.max():10.1f} N")
    print(f"  peak |p_upper|, |p_lower| {np.abs(st.p_upper).max() / 1e3:8.2f}, {np.abs(st.p_lower).max() / 1e3:.2f} kPa (gauge)")
    print(f"  peak |track flow|       {np.abs(st.track_flow).max() * 1e6:10.3f} cm^3/s")
    print(f"  peak volume passed      {np.abs(st.volume_passed).max() * 1e6:10.3f} cm^3")
    if args.out:
        from .record.figures import plot_static

        out = Path(args.out)
        print(f"  wrote {write_static_csv(out / 'static.csv', st)}")
        print(f"  wrote {plot_static(out / 'static.png', st)}")
    return 0


def _report_dynamic(d) -> None:
    o = d.outputs
    print(f"  K* = {d.K.real / 1e3:.2f} + {d.K.imag / 1e3:.2f}j N/mm   |K*| {abs(d.K) / 1e3:.2f} N/mm   "
          f"loss angle {np.degrees(np.angle(d.K)):.2f} deg")
    print(f"  force {o['force'].min():.1f} to {o['force'].max():.1f} N;  p_upper {o['p_upper'].min() / 1e3:.1f} to "
          f"{o['p_upper'].max() / 1e3:.1f} kPa;  p_lower {o['p_lower'].min() / 1e3:.2f} to {o['p_lower'].max() / 1e3:.2f} kPa;  "
          f"track flow amplitude {np.ptp(o['track_flow']) / 2 * 1e6:.2f} cm^3/s")


def _cmd_harmonic(args) -> int:
    from .mount import load_model
    from .record import write_history_csv
    from .rig import dynamic_test

    model = load_model(args.mount)
    d = dynamic_test(model, args.freq, args.amp * 1e-3, args.preload)
    print(f"{model.name}: dynamic test {args.freq:g} Hz, amplitude {args.amp:g} mm, preload {args.preload:g} N")
    _report_dynamic(d)
    if args.out:
        from .record.figures import plot_histories, plot_loops

        out = Path(args.out)
        print(f"  wrote {write_history_csv(out / 'harmonic.csv', d)}")
        print(f"  wrote {plot_histories(out / 'harmonic.png', [d])}")
        print(f"  wrote {plot_loops(out / 'loop.png', [d])}")
        if args.rerun:
            from .record.rerun import write_dynamic_test_rrd

            p = write_dynamic_test_rrd(out / "harmonic.rrd", d, metadata=versions())
            print(f"  wrote {p}   (open: rerun {p})")
    elif args.rerun:
        raise ParameterError("--rerun needs --out DIR (the recording is written to DIR/harmonic.rrd)")
    return 0


def run_sweep(model, freqs, amps_m, preloads, *, method: str, out: Path | None, progress: bool = True,
              extra_figures: bool = True, quiet: bool = False):
    """The sweep command's work, shared with ``demo``: CSV, figures, and the results."""
    from .record import write_sweep_csv
    from .rig import dynamic_test, static_test, sweep

    bar = None
    if progress and method == "time":
        from tqdm import tqdm

        bar = tqdm(total=100, desc=f"sweep {len(freqs) * len(amps_m) * len(preloads)} cases", unit="%",
                   bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed}", file=sys.stderr)
        last = [0]

        def progress_cb(frac):
            n = int(round(frac * 100))
            bar.update(n - last[0])
            last[0] = n
    else:
        progress_cb = None
    t0 = time.perf_counter()
    res = sweep(model, freqs, amps_m, preloads, method=method, progress=progress_cb)
    if bar is not None:
        bar.close()
    res.info["wall_s"] = time.perf_counter() - t0
    lin = sweep(model, freqs, amps_m[:1], preloads, method="linear") if method == "time" else res
    files = {}
    if out is not None:
        from .record.figures import plot_histories, plot_loops, plot_static, plot_sweep

        files["sweep.csv"] = write_sweep_csv(out / "sweep.csv", res)
        files["stiffness.png"] = plot_sweep(out / "stiffness.png", res, lin if method == "time" else None)
        if extra_figures:
            tests = [dynamic_test(model, f, float(np.max(amps_m)), float(preloads[0])) for f in (7.0, 10.0, 16.0, 50.0)]
            files["loops.png"] = plot_loops(out / "loops.png", tests)
            files["histories.png"] = plot_histories(out / "histories.png", tests)
            files["static.png"] = plot_static(out / "static.png", static_test(model))
    return res, lin, files


def _cmd_sweep(args) -> int:
    from .mount import load_model

    model = load_model(args.mount)
    freqs = parse_freq(args.freq)
    amps = _floats(args.amp, "--amp", positive=True) * 1e-3
    pre = _floats(args.preload, "--preload", positive=False)
    res, _, files = run_sweep(model, freqs, amps, pre, method=args.method, out=Path(args.out) if args.out else None,
                              progress=not args.no_progress)
    print(f"{model.name}: {res.K.size} cases, method {res.method}"
          + (f", {res.info['wall_s']:.2f} s" if "wall_s" in res.info else ""))
    for P in np.unique(res.preload_n):
        for A in np.unique(res.amp_m):
            m = res.select(amp_m=A, preload_n=P)
            i = int(np.argmax(res.loss_angle_deg[m]))
            print(f"  {A * 1e3:g} mm, {P:g} N: peak loss angle {res.loss_angle_deg[m][i]:.1f} deg at "
                  f"{res.freq_hz[m][i]:.2f} Hz; |K*| {res.k_abs[m].min() / 1e3:.0f} to {res.k_abs[m].max() / 1e3:.0f} N/mm")
    for name, path in files.items():
        print(f"  wrote {path}")
    return 0


def rerun_settings(timestep: float) -> tuple[int, int]:
    """(pose_every, stride) for a recording: poses at ~30 frames per simulated second, series at
    2 kHz or more (every step when the timestep is coarser)."""
    return max(1, round(1.0 / (30.0 * timestep))), max(1, int(1.0 / (2000.0 * timestep)))


def _cmd_simulate(args) -> int:
    from .mj import load_scene
    from .record import write_mounts_csv

    if args.duration <= 0:
        raise ParameterError(f"--duration {args.duration:g}: must be > 0 s")
    scene = load_scene(args.scene, eval_path=args.path, excitation=args.excitation)
    t0 = time.perf_counter()
    pose_every = None if (args.no_rerun or not args.out) else rerun_settings(scene.model.opt.timestep)[0]
    res = scene.simulate(args.duration, record_every=args.record_every, pose_every=pose_every)
    wall = time.perf_counter() - t0
    print(f"{args.scene}: {args.duration:g} s simulated in {wall:.2f} s ({args.path} path, excitation "
          f"{args.excitation or 'none'}, timestep {scene.model.opt.timestep:g} s)")
    for b in scene.mounts:
        r = res.mounts[b.actuator]
        print(f"  HDM {b.actuator} ({b.model.name}): static load {b.preload:.1f} N; force {r['force'].min():.1f} to "
              f"{r['force'].max():.1f} N; deflection {r['deflection'].min() * 1e3:.3f} to {r['deflection'].max() * 1e3:.3f} mm; "
              f"|track flow| <= {np.abs(r['track_flow']).max() * 1e6:.2f} cm^3/s")
    from .pms.response import _summary, transmitted_forces

    def force_table(scn, r):
        half = r.time >= r.time[-1] / 2
        return {site: _summary(r.time[half], F[half]) for site, F in transmitted_forces(scn, r).items()}

    table = force_table(scene, res)
    print("  force transmitted to the base over the second half (mean removed):")
    for site, sm in table.items():
        k = int(np.argmax(sm.spectrum[1:])) + 1
        print(f"    {site:<12} RMS {sm.rms_total:8.2f} N  peak {sm.peak_total:8.2f} N  "
              f"(x {sm.rms[0]:.1f}, y {sm.rms[1]:.1f}, z {sm.rms[2]:.1f} N RMS)  strongest line {sm.freq_hz[k]:.1f} Hz")
    if args.compare_rubber and scene.mounts:
        from .pms import rubber_equivalent

        rubber = rubber_equivalent(scene)
        other = force_table(rubber, rubber.simulate(args.duration, record_every=args.record_every))
        print("  the same system on rubber mounts of equal static rate (HDM / rubber, RMS):")
        for site, sm in table.items():
            r = other[site]
            print(f"    {site:<12} {sm.rms_total:8.2f} / {r.rms_total:8.2f} N   ratio {sm.rms_total / r.rms_total:6.3f}")
        scene.activate()
    if args.out:
        print(f"  wrote {write_mounts_csv(Path(args.out) / 'mounts.csv', res)}")
        if not args.no_rerun:
            print(f"  wrote {record_scene(scene, res, Path(args.out) / 'run.rrd', args.scene)}   (open: rerun {Path(args.out) / 'run.rrd'})")
    return 0


def format_modes(r) -> str:
    """The modal table: frequency, damping and kinetic-energy share per DOF, both methods."""
    labels = r.dof_labels
    head = f"{'mode':>4} {'f (Hz)':>8} {'zeta':>6} " + " ".join(f"{lab:>6}" for lab in labels) + f" {'dominant':>9} {'decoup.':>8}"
    lines = [f"(a) mounts as dynamic stiffness at each mode's frequency, amplitude {r.amplitude_m * 1e3:g} mm", head]
    for k, md in enumerate(r.dynamic_stiffness, 1):
        rates = ", ".join(f"{n} {v / 1e3:.0f} N/mm" for n, v in r.hdm_rates.get(k - 1, {}).items())
        lines.append(f"{k:>4} {md.freq_hz:8.2f} {'-':>6} " + " ".join(f"{e:6.1f}" for e in md.energy)
                     + f" {md.dominant:>9} {md.decoupling:7.1f}%   HDM {rates}")
    lines += ["", "(b) full linearisation with the HDM fluid states (complex modes; body = share in the body "
                  "coordinates, the rest is fluid)", head + f" {'body':>6}"]
    for k, md in enumerate(r.linearised, 1):
        lines.append(f"{k:>4} {md.freq_hz:8.2f} {md.damping_ratio:6.3f} " + " ".join(f"{e:6.1f}" for e in md.energy)
                     + f" {md.dominant:>9} {md.decoupling:7.1f}% {md.body_share:5.1f}%")
    if r.tra is not None:
        lines += ["", f"torque roll axis (crank axis x): {np.round(r.tra, 4).tolist()}, "
                      f"{r.tra_roll_angle_deg:.1f} deg from the roll-dominated mode's axis"]
    lines.append("energy shares in % of the mode's kinetic energy (full mass matrix); inertia in tensor convention")
    return "\n".join(lines)


def _cmd_modes(args) -> int:
    from .mj import load_scene
    from .pms import modal_analysis
    from .record import write_csv

    scene = load_scene(args.scene)
    r = modal_analysis(scene, amplitude_m=args.amp * 1e-3)
    print(f"{args.scene}: modes about the static equilibrium")
    print(format_modes(r))
    if args.out:
        out = Path(args.out)
        rows = {"method": [], "mode": [], "freq_Hz": [], "damping_ratio": [], "decoupling_pct": []}
        for lab in r.dof_labels:
            rows[f"{lab}_pct"] = []
        for code, modes in ((0, r.dynamic_stiffness), (1, r.linearised)):
            for k, md in enumerate(modes, 1):
                rows["method"].append(code)
                rows["mode"].append(k)
                rows["freq_Hz"].append(md.freq_hz)
                rows["damping_ratio"].append(md.damping_ratio)
                rows["decoupling_pct"].append(md.decoupling)
                for lab, e in zip(r.dof_labels, md.energy):
                    rows[f"{lab}_pct"].append(e)
        print(f"  wrote {write_csv(out / 'modes.csv', rows)}   (method 0: dynamic stiffness, 1: full linearisation)")
        from .record.figures import plot_modes

        print(f"  wrote {plot_modes(out / 'modes.png', r)}")
    return 0


def versions() -> dict[str, str]:
    import mujoco
    import numpy
    import rerun

    from . import __version__

    return {"hdm_mj": __version__, "mujoco": mujoco.__version__, "rerun_sdk": rerun.__version__, "numpy": numpy.__version__}


def record_scene(scene, res, path: Path, scene_name) -> Path:
    """The run's rerun recording; the simulation must have recorded poses (``pose_every``)."""
    from .record.rerun import write_simulation_rrd

    _, stride = rerun_settings(scene.model.opt.timestep)
    meta = {"scene": str(scene_name), "excitation": scene.excitation or "none",
            "mounts": ", ".join(f"{b.actuator}={b.spec} ({b.preload:.1f} N static)" for b in scene.mounts),
            "timestep_s": f"{scene.model.opt.timestep:g}", **versions()}
    return write_simulation_rrd(path, res, geometry=scene.geometry(), metadata=meta, stride=stride,
                                drives=list(scene.drives), sources=list(scene.forces))


def _cmd_demo(args) -> int:
    from .demo import run_demo

    return run_demo(Path(args.out))


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="hdm-mj", description="Hydraulically damped rubber mounts: graphs, rig, MuJoCo.")
    sub = p.add_subparsers(dest="command", required=True)

    g = sub.add_parser("graph", help="print a model's causal assignment, states and equations")
    g.add_argument("model", nargs="?", default="oscillator", help="'oscillator', a bundled mount or a TOML path")
    g.add_argument("--source", action="store_true", help="also print the generated Python source")
    g.set_defaults(func=_cmd_graph)

    s = sub.add_parser("static", help="quasi-static test (paper Fig. 14)")
    s.add_argument("mount", help="bundled mount name or TOML path")
    s.add_argument("--amp", type=float, default=3.0, help="X1 in mm (stroke 0 to 2 X1; default 3)")
    s.add_argument("--out", help="folder for static.csv and static.png")
    s.set_defaults(func=_cmd_static)

    h = sub.add_parser("harmonic", help="dynamic test at one frequency (paper Figs. 15-17)")
    h.add_argument("mount")
    h.add_argument("--freq", type=float, required=True, help="Hz")
    h.add_argument("--amp", type=float, default=1.0, help="amplitude X in mm (half peak-to-peak; default 1)")
    h.add_argument("--preload", type=float, default=800.0, help="N (default 800)")
    h.add_argument("--out", help="folder for harmonic.csv and figures")
    h.add_argument("--rerun", action="store_true", help="also write DIR/harmonic.rrd")
    h.set_defaults(func=_cmd_harmonic)

    w = sub.add_parser("sweep", help="complex stiffness over frequencies x amplitudes x preloads")
    w.add_argument("mount")
    w.add_argument("--freq", default="1:100:40", help="A:B:N log-spaced (Hz) or a comma list (default 1:100:40)")
    w.add_argument("--amp", default="0.1,1.0", help="amplitudes in mm, comma list (default 0.1,1.0)")
    w.add_argument("--preload", default="800", help="preloads in N, comma list (default 800)")
    w.add_argument("--method", choices=("time", "linear"), default="time")
    w.add_argument("--out", help="folder for sweep.csv and figures")
    w.add_argument("--no-progress", action="store_true")
    w.set_defaults(func=_cmd_sweep)

    m = sub.add_parser("simulate", help="run a MuJoCo scene and write per-mount time histories")
    m.add_argument("scene", help="MJCF scene file (e.g. scenes/powertrain_idle.xml)")
    m.add_argument("--duration", type=float, required=True, help="seconds of simulated time")
    m.add_argument("--out", help="folder for mounts.csv")
    m.add_argument("--excitation", help="a named excitation of the scene (e.g. idle, road, tipin)")
    m.add_argument("--path", choices=("fast", "python"), default="fast", help="mount evaluation path (default fast)")
    m.add_argument("--record-every", type=int, default=1, help="record every N steps (default 1)")
    m.add_argument("--no-rerun", action="store_true", help="do not write DIR/run.rrd")
    m.add_argument("--compare-rubber", action="store_true",
                   help="also run the scene with every HDM replaced by rubber of equal static rate")
    m.set_defaults(func=_cmd_simulate)

    mo = sub.add_parser("modes", help="modes, energy distribution, decoupling and TRA of a scene")
    mo.add_argument("scene")
    mo.add_argument("--amp", type=float, default=0.1, help="HDM amplitude for method (a), mm (default 0.1)")
    mo.add_argument("--out", help="folder for modes.csv and modes.png")
    mo.set_defaults(func=_cmd_modes)

    d = sub.add_parser("demo", help="the main job on the bundled default mount")
    d.add_argument("--out", default="hdm-mj-out", help="output folder (default: hdm-mj-out)")
    d.set_defaults(func=_cmd_demo)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ParameterError as exc:
        print(f"hdm-mj {args.command}: {exc}", file=sys.stderr)
        return 2
    except RuntimeError as exc:  # a diverged simulation names its step, mount and cause
        if type(exc).__name__ != "SimulationDiverged":
            raise
        print(f"hdm-mj {args.command}: {exc}", file=sys.stderr)
        return 3


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
