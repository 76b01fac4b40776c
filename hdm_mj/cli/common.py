"""What every command shares: typed options that report bad values by name, the output folder, the
``--report`` and ``--measured`` options, the hint for opening a recording."""

from __future__ import annotations

import argparse
import os
import re
import shlex
import sys
from collections.abc import Callable

from ..errors import ParameterError
from ..record.outputs import OutputFolder

__all__ = ["add_command", "typed", "output_folder", "finish_output", "command_line", "COMMON_OPTIONS",
           "add_report_option", "add_measured_option", "read_measured", "require_out", "recording_hint"]

#: options every command takes, before or after its name
COMMON_OPTIONS = argparse.ArgumentParser(add_help=False)
COMMON_OPTIONS.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                            help="print the full traceback of an internal error")


#: what argparse must read as a value, not an option: a dash and a digit (``-1e-5``, ``-5mm``, ``-.5``).
#: argparse's own pattern takes only ``-1`` and ``-1.5``, so ``--rtol -1e-5`` was "expected one
#: argument" instead of the option's own check of the value; no option of hdm-mj starts with a digit
NEGATIVE_NUMBER = re.compile(r"^-\.?\d")


def add_command(sub, name: str, **kw) -> argparse.ArgumentParser:
    """A subcommand parser with the options every command takes; a negative number (``-1e-5``)
    is a value it hands to the option's type, which refuses it by value and name."""
    parser = sub.add_parser(name, parents=[COMMON_OPTIONS], **kw)
    parser._negative_number_matcher = NEGATIVE_NUMBER  # argparse's hook for this, private but stable
    return parser


def typed(parse: Callable, option: str, **kw) -> Callable[[str], object]:
    """An argparse ``type=`` that reports a :class:`ParameterError` as argparse's own error (exit 2)."""

    def convert(text: str):
        try:
            return parse(text, option, **kw)
        except ParameterError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    convert.__name__ = option.lstrip("-")
    return convert


def command_line(args) -> str:
    return "hdm-mj " + " ".join(getattr(args, "argv", []) or [args.command])


def output_folder(args) -> OutputFolder | None:
    """The command's ``--out`` folder, checked before anything is computed (None without ``--out``)."""
    out = getattr(args, "out", None)
    return OutputFolder(out, command=command_line(args)) if out else None


def finish_output(out: OutputFolder | None, files) -> None:
    """Name the files written, write the manifest, warn about files an earlier run left."""
    if out is None:
        return
    for path in files:
        print(f"  wrote {path}")
    stale = out.finish()
    print(f"  wrote {out.path / 'manifest.json'}   (run {out.run_id[:8]}: the files of this run)")
    if stale:
        print(f"hdm-mj: note: {out.path} also holds files this run did not write (an earlier or killed run's, or "
              f"not hdm-mj's): {', '.join(stale)} (listed as stale_files in manifest.json)", file=sys.stderr)


def add_report_option(parser: argparse.ArgumentParser, holds: str) -> None:
    """``--report``: also write DIR/report.html (needs ``--out``); ``holds`` says what it shows."""
    parser.add_argument("--report", action="store_true",
                        help=f"also write DIR/report.html, readable offline: {holds}, the input files, versions and "
                             f"run id (needs --out)")


def add_measured_option(parser: argparse.ArgumentParser, *, drawn_on: str) -> None:
    """``--measured FILE.csv``: measured complex stiffness to overlay (see hdm_mj.measured)."""
    parser.add_argument("--measured", metavar="FILE.csv",
                        help=f"measured points to overlay on {drawn_on}: a CSV with freq_Hz, amp_mm, preload_N and "
                             f"K_abs_N_per_mm, loss_angle_deg or K_storage_N_per_mm, K_loss_N_per_mm (the columns of "
                             f"sweep.csv)")
    add_columns_option(parser)


def add_columns_option(parser: argparse.ArgumentParser) -> None:
    """``--columns``: how a lab export's columns map to the measured quantities (hdm_mj.measured)."""
    parser.add_argument("--columns", metavar="ROLE=HEADER[UNIT],...|MAP.toml",
                        help="read a measured file in its own layout (a lab export): which column holds what, in "
                             "which unit, e.g. freq=Frequency[Hz],amp_pp=Stroke p-p[mm],preload=600 N,"
                             "K_abs=Kdyn[kN/m],loss_angle=Phase[rad] (roles freq, amp, amp_pp, preload, K_abs, "
                             "loss_angle or K_storage, K_loss, weight, *_sd; separator=semicolon, decimal=comma), "
                             "or a TOML file with these keys")


def require_out(args, option: str, writes: str) -> None:
    """Refuse an option that writes into the output folder when there is none (exit 2)."""
    if getattr(args, option.lstrip("-").replace("-", "_"), None) and not getattr(args, "out", None):
        raise ParameterError(f"{option} needs --out DIR ({writes})")


def read_measured(args):
    """The ``--measured`` file read and checked before anything is computed (None without it)."""
    if not getattr(args, "measured", None):
        return None
    from ..measured import read_stiffness_csv

    return read_stiffness_csv(args.measured, columns=getattr(args, "columns", None))


def recording_hint(path) -> str:
    """The command that opens a recording with the rerun viewer of this environment, working
    without activating it: the ``rerun`` beside this Python, else ``python -m rerun``."""
    viewer = os.path.join(os.path.dirname(os.path.abspath(sys.executable)), "rerun")
    command = [viewer] if os.access(viewer, os.X_OK) else [os.path.abspath(sys.executable), "-m", "rerun"]
    return shlex.join([*command, str(path)])
