"""The ``fit`` command: fit free parameters of a mount to measured complex stiffness."""

from __future__ import annotations

import sys

from .arguments import finite_float, positive_int
from .common import add_columns_option, add_command, finish_output, output_folder, typed

__all__ = ["register"]


def register(sub) -> None:
    f = add_command(sub, "fit", help="fit mount parameters (by TOML key) to measured dynamic stiffness")
    f.add_argument("measured", nargs="+",
                   help="measured CSV: complex stiffness (freq_Hz, amp_mm, preload_N and K_abs_N_per_mm, "
                        "loss_angle_deg or K_storage_N_per_mm, K_loss_N_per_mm), or time histories "
                        "(t_s, deflection_mm, force_N, freq_Hz, preload_N), one dynamic test per file")
    add_columns_option(f)
    f.add_argument("--mount", required=True, help="start: a bundled mount name or a mount TOML path")
    f.add_argument("--free", required=True,
                   help="comma list of TOML keys to fit (track.resistance, upper_chamber.compliance, ...); a table "
                        "key fits a scale factor; KEY1+KEY2 ties keys to one scale factor; KEY[i] one table entry")
    f.add_argument("--bounds", nargs="+", action="extend", default=[], metavar="KEY=LO:HI",
                   help="bounds in the parameter's unit as written in the start file (default: a factor 100 "
                        "either way of a positive start)")
    f.add_argument("--method", choices=("time", "linear"), default="time",
                   help="time: the rig's time-domain sweep (nonlinear, amplitude dependent; default); linear: "
                        "the graph's linearisation (exact for a linear mount, much faster)")
    f.add_argument("--starts", type=typed(positive_int, "--starts"), default=None,
                   help="number of starts (the given one plus starts spread over the bounds); default: the given "
                        "start, then spread starts one at a time (up to 8 in all) while the fit fails its quality gate")
    f.add_argument("--noise", type=typed(finite_float, "--noise", unit="%", minimum=0.0, maximum=100.0), default=2.0,
                   metavar="PCT",
                   help="relative noise of the measured K* (one standard deviation of each of its real and "
                        "imaginary parts, %%; default 2) that the quality gate allows, where the data carry no "
                        "standard deviations: a residual's chi-square above its 99.9 %% quantile fails the fit")
    f.add_argument("--global", dest="global_search", action="store_true",
                   help="differential evolution over the bounds before the local fit (for a poor start; about 170 "
                        "evaluations per free parameter: use it with --method linear)")
    f.add_argument("--rubber-table", metavar="RUBBER.csv",
                   help="rubber-only dynamic table (freq_Hz, preload_N and a stiffness pair) that becomes the "
                        "start's [rubber.dynamic] (identified form)")
    f.add_argument("--out", required=True, help="folder for fitted.toml, fit.csv, residuals.csv and the figures")
    f.set_defaults(func=run_fit_command)


def run_fit_command(args) -> int:
    from ..workflows import run_fit

    out = output_folder(args)
    run = run_fit(args.measured, args.mount, args.free.split(","), bounds=args.bounds, method=args.method,
                  starts=args.starts, global_search=args.global_search, rubber_table=args.rubber_table, out=out,
                  noise=args.noise / 100.0, columns=args.columns)
    res = run.result
    print(res.summary())
    finish_output(out, run.files.values())
    if not res.trusted:
        what = [w for w, bad in (("failed its quality gate", res.quality is not None and not res.quality.passed),
                                 ("did not converge", not res.converged),
                                 ("left parameters that the data cannot identify", not res.identifiable)) if bad]
        print(f"hdm-mj fit: the fit {', '.join(what[:-1]) + ' and ' if len(what) > 1 else ''}{what[-1]} (see above); "
              f"the files are written with those values flagged", file=sys.stderr)
        return 3
    return 0
