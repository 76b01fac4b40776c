"""The ``study`` command: DOE, optimisation and robustness of a mounting-system layout on Dask."""

from __future__ import annotations

from .arguments import positive_int
from .common import add_command, finish_output, output_folder, typed
from .progress import fraction_bar

__all__ = ["register", "SCHEDULER_HELP"]

SCHEDULER_HELP = ("where evaluations run: 'local' (default: a dask LocalCluster of worker processes, one per core), "
                  "'serial' (this process), or the ADDRESS of a running dask.distributed scheduler "
                  "(e.g. tcp://scheduler-host:8786)")


def register(sub) -> None:
    s = add_command(sub, "study", help="design of experiments, optimisation and robustness of a mount layout")
    s.add_argument("study", help="study description (TOML), or a bundled study's name (e.g. decouple_6dof)")
    s.add_argument("--out", required=True, help="folder for results.csv, the best design's scene, figures")
    s.add_argument("--scheduler", default="local", metavar="ADDRESS", help=SCHEDULER_HELP)
    s.add_argument("--workers", type=typed(positive_int, "--workers"), default=None,
                   help="worker processes of the local cluster (default: the number of cores)")
    s.add_argument("--resume", action="store_true",
                   help="complete the half-finished study in --out (its evaluations.jsonl) without repeating "
                        "finished evaluations")
    s.add_argument("--no-progress", action="store_true", help="no progress bar")
    s.set_defaults(func=run_study)


def run_study(args) -> int:
    from ..record.study_results import format_study
    from ..workflows.study import run_study_job

    out = output_folder(args)
    bar, close = fraction_bar("study", enabled=not args.no_progress)
    progress = (lambda done, expected: bar(min(1.0, done / max(expected, 1)))) if bar else None
    try:
        run = run_study_job(args.study, out, scheduler=args.scheduler, n_workers=args.workers, resume=args.resume,
                            progress=progress)
    finally:
        close()
    print(format_study(run.result, variables=run.variable_columns, quantities=run.quantity_columns,
                       resumed=run.resumed, check=run.check))
    finish_output(out, run.files.values())
    return 0
