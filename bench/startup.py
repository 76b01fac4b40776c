"""Start-up cost of a command, cold (empty kernel cache) against warm (cache filled), whole processes.

    python bench/startup.py [--runs 7] [-- COMMAND ...]      (default command: static wang2005)
    python bench/startup.py --demo [--runs 3] [--baseline-tree DIR]

``--demo``: a fresh machine's ``hdm-mj demo`` (issue 26, target <= 20 s on 2 cores): every run with
an empty kernel cache (``HDM_MJ_CACHE_DIR``) and an empty numba cache (``NUMBA_CACHE_DIR``), so
that every kernel is compiled; as it is (the first run's second compiling process where the load
leaves a core free), with it on whatever the load (``HDM_MJ_PRECOMPILE=on``) and off
(``HDM_MJ_PRECOMPILE=off``), and, with ``--baseline-tree DIR`` (a checkout of an older commit,
e.g. ``git worktree add /tmp/old aa0c6be``), the same demo run from that tree, all back to back
in each round so that the machine's load drifts into all alike; medians, the load before and after
(the wall time of a cold start stretches with the load of a shared machine; the CPU time, which
includes the second process, less so).

Each round runs the command with a fresh, empty cache directory and with the shared warm one, each
both ways: as it is (``static`` builds and then imports its ahead-of-time engine, hdm_mj.network.aot)
and with ``HDM_MJ_AOT=off`` (the JIT engine, numba loaded from its cache), back to back, so the
machine's load drifts into all alike; the medians are printed, with the stages of a warm start
measured the same way (interpreter, imports of the command line, the mount loaded with its fitted
laws from the cache, the model compiled, the static test on the ahead-of-time engine) so that what
remains can be read off. Target (issue 15): `hdm-mj static wang2005` warm <= 1.0 s. The processes
run with Python's bytecode cache on, as an installed package has it, even where the calling
environment sets PYTHONDONTWRITEBYTECODE (which would make every process compile every module of
the package again, a few tenths of a second).
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
STAGES = {
    "python -c pass": "pass",
    "import the command line": "import hdm_mj.cli.main",
    "+ mount loaded (fitted laws cached)": "import hdm_mj.cli.main; from hdm_mj.mount import load_model; "
                                           "load_model('wang2005')",
    "+ model compiled (Python path)": "import hdm_mj.cli.main; from hdm_mj.mount import load_model; "
                                      "load_model('wang2005').compiled",
    "+ static test (ahead-of-time engine)": "import hdm_mj.cli.main; from hdm_mj.mount import load_model; "
                                            "from hdm_mj.rig import static_test; "
                                            "static_test(load_model('wang2005'), ahead_of_time=True)",
}
JIT_ONLY = {"HDM_MJ_AOT": "off"}


def _timed(argv: list[str], cache: Path, extra: dict | None = None, cwd: Path = REPO) -> tuple[float, float]:
    """(wall, CPU) seconds of one process; CPU time (user + system) is less sensitive to a loaded machine."""
    env = dict(os.environ, HDM_MJ_CACHE_DIR=str(cache), MPLBACKEND="Agg", **(extra or {}))
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # measure as installed: Python keeps the modules' bytecode
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(argv, cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    elapsed = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed ({proc.returncode}):\n{proc.stderr}")
    return elapsed, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def _load() -> str:
    one, five, _ = os.getloadavg()
    return f"load average {one:.1f} (5 min {five:.1f}) on {os.cpu_count()} cores"


def demo(runs: int, baseline: Path | None) -> None:
    """The fresh-machine demo (see the module text)."""
    ways = {"as it is": (REPO, {}), "second compiling process on": (REPO, {"HDM_MJ_PRECOMPILE": "on"}),
            "second compiling process off": (REPO, {"HDM_MJ_PRECOMPILE": "off"})}
    if baseline is not None:
        ways[f"baseline tree {baseline}"] = (baseline.resolve(), {})
    times: dict[str, list[tuple[float, float]]] = {k: [] for k in ways}
    print(f"hdm-mj demo, empty kernel and numba caches, {runs} run(s) each; {_load()} before")
    with tempfile.TemporaryDirectory(prefix="hdm-mj-startup-demo-") as tmp:
        for r in range(runs):
            for i, (label, (tree, extra)) in enumerate(ways.items()):
                fresh = Path(tmp) / f"r{r}w{i}"
                (fresh / "out").mkdir(parents=True)
                env = {"NUMBA_CACHE_DIR": str(fresh / "numba"), "PYTHONPATH": str(tree), **extra}
                argv = [sys.executable, "-m", "hdm_mj.cli.main", "demo", "--out", str(fresh / "out")]
                times[label].append(_timed(argv, fresh / "cache", env, cwd=fresh))
                print(f"  round {r + 1} {label:<40} wall {times[label][-1][0]:6.1f} s   "
                      f"cpu {times[label][-1][1]:6.1f} s", flush=True)
    print(f"medians ({_load()} after):")
    for label, t in times.items():
        print(f"  {label:<48} wall {statistics.median(x[0] for x in t):6.1f} s   "
              f"cpu {statistics.median(x[1] for x in t):6.1f} s   target wall <= 20 s on 2 cores")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=None, help="rounds (default 7; 3 with --demo)")
    ap.add_argument("--demo", action="store_true", help="the fresh-machine demo, before / after (see the module text)")
    ap.add_argument("--baseline-tree", type=Path, default=None,
                    help="with --demo: a checkout of an older commit to run the same demo from")
    ap.add_argument("command", nargs="*", default=["static", "wang2005"])
    args = ap.parse_args()
    if args.demo:
        return demo(args.runs or 3, args.baseline_tree)
    args.runs = args.runs or 7
    cli = [sys.executable, "-m", "hdm_mj.cli.main"] if not shutil.which("hdm-mj") else [shutil.which("hdm-mj")]
    argv = cli + args.command
    with tempfile.TemporaryDirectory(prefix="hdm-mj-startup-") as tmp:
        warm_dir = Path(tmp) / "warm"
        _timed(argv, warm_dir)  # fill the warm cache: ahead-of-time engine ...
        _timed(argv, warm_dir, JIT_ONLY)  # ... and the JIT one
        cold, cold_jit, warm, warm_jit = [], [], [], []
        stages: dict[str, list[tuple[float, float]]] = {k: [] for k in STAGES}
        for r in range(args.runs):
            cold.append(_timed(argv, Path(tmp) / f"cold{r}"))
            cold_jit.append(_timed(argv, Path(tmp) / f"cold_jit{r}", JIT_ONLY))
            warm.append(_timed(argv, warm_dir))
            warm_jit.append(_timed(argv, warm_dir, JIT_ONLY))
            for label, code in STAGES.items():
                stages[label].append(_timed([sys.executable, "-c", code], warm_dir))

    def med(runs, k):
        return statistics.median(r[k] for r in runs)

    print(f"hdm-mj {' '.join(args.command)}: {args.runs} runs each, medians (wall, and CPU time of the process)")
    print(f"  cold cache                     wall {med(cold, 0):6.2f} s   cpu {med(cold, 1):6.2f} s")
    print(f"  cold cache, JIT only           wall {med(cold_jit, 0):6.2f} s   cpu {med(cold_jit, 1):6.2f} s   "
          f"cold/cold JIT {med(cold, 0) / med(cold_jit, 0):.2f}x (the ahead-of-time build)")
    print(f"  warm cache                     wall {med(warm, 0):6.2f} s   cpu {med(warm, 1):6.2f} s   "
          f"cold/warm {med(cold, 0) / med(warm, 0):.1f}x   target warm <= 1.0 s")
    print(f"  warm cache, JIT only           wall {med(warm_jit, 0):6.2f} s   cpu {med(warm_jit, 1):6.2f} s   "
          f"JIT/ahead-of-time {med(warm_jit, 0) / med(warm, 0):.2f}x")
    print(f"  load average now {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (wall times stretch with it)")
    print("  warm start, cumulative stages (separate processes):")
    for label, times in stages.items():
        print(f"    {label:<42} wall {med(times, 0):6.2f} s   cpu {med(times, 1):6.2f} s")


if __name__ == "__main__":
    main()
