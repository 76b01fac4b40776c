"""Keep every output printed in README.md and the site's pages (docs/**/*.md) what the code prints now.

    .venv/bin/python tools/doc_outputs.py --check      # rerun every marked example, list differences (exit 1)
    .venv/bin/python tools/doc_outputs.py --update     # rerun them and rewrite the stale printed blocks
    .venv/bin/python tools/doc_outputs.py --update --every   # ... and those within the tolerance too
    .venv/bin/python tools/doc_outputs.py --list       # the marked blocks and their commands

``tests/test_doc_outputs.py`` runs ``--check``'s comparison, so a printed table cannot go stale
unnoticed: after a change to what a command prints, run ``--update`` and commit the docs with it.
``--update`` leaves a block whose numbers all agree within the tolerance as it is (no diff for a
last digit); a block whose command fails or exits otherwise than shown is listed, not rewritten.

Markers
-------
Each printed output is a fenced block with an HTML comment (invisible in the rendered page) on the
line(s) just before it. The first line names the command, further ``key: value`` lines are options::

    <!-- output: hdm-mj modes scenes/powertrain_idle.xml -->
    ```
    ...what the command prints on stdout...
    ```

    <!-- output: hdm-mj fit examples/data/fit_measured_lumped.csv ... --out fit-out
         drop: ^  wrote
         mask: ([0-9.]+) s$
    -->

``hdm-mj ...`` runs the command line interface of this checkout (``python -m`` style, with the
repository first on ``PYTHONPATH``), ``python ...`` this interpreter; arguments are split as a shell
would (``shlex``) but no shell runs. Every command runs in its own new temporary folder that holds
a symbolic link to each top-level entry of the repository (``scenes``, ``examples``, ...), so its
relative paths read the repository's files and its ``--out`` folders are written outside it (so an
example must not write into the repository's own folders); the folder's and the repository's
absolute paths in its output are written relative, as from the repository's root. Options:

``drop: REGEX``     lines of the output matching it are left out (repeatable; e.g. the ``wrote`` lines)
``lines: A-B``      only these lines (1-based, inclusive) of what is left (``A-``: to the end)
``columns: A-B``    only these character columns of each line (1-based, inclusive)
``rtol: X``         this block's relative tolerance instead of ``RTOL`` (say why beside it)
``mask: REGEX``     its group is a machine measurement (a timing): kept as the doc prints it and never
                    compared; ``--update`` keeps the doc's value where the line still has one
``exit: N``         the exit status the example shows (default 0; anything else is a difference)
``setup: COMMAND``  run first in the same folder (through the shell)

``<!-- output: python -->`` marks the stdout of the ``python`` block just before it.
Python blocks are marked ``<!-- python: run -->`` (executed; the run blocks of one file share one
interpreter and namespace, in order, unless ``session: NAME`` gives them their own; ``setup:`` as
above) or ``<!-- python: skip REASON -->``. A fenced block with no language (or ``text``) that is
not an output is marked ``<!-- not-output: REASON -->`` (a diagram), one that is a measurement of a
machine ``<!-- measured: COMMAND, DATE, MACHINE, LOAD -->`` (shown, never rerun). ``--check`` lists every such
block and every python block without a marker, so an example cannot be added unchecked; blocks
in other languages (bash, toml, xml) are inputs and are not marked.

Comparison
----------
Lines are compared one by one, runs of blanks taken as one (column widths follow the numbers).
The text between numbers must be equal; each number must agree within ``RTOL`` of the larger
magnitude plus one unit of its last printed digit (so that a value rounding the other way passes,
``0.0`` against ``-0.0`` included). ``RTOL`` below is the one place the tolerance is stated; a block
needing another says so in its ``rtol:`` option (none does).

What is not checked
-------------------
Timings and every benchmark figure (the ``bench/`` scripts' results in docs/benchmarks.md and
in docs/performance.md) are measurements of one machine on one day: they are labelled with
the machine, date and load where they are printed (a ``measured:`` marker on a block of them, a
``<!-- measured: ... -->`` comment over a section of them), and this tool never reruns or compares
them (a timing inside a checked output is a ``mask``). Numbers quoted in running prose are not
outputs either; they are the author's reading of an output and are not checked.

Cost
----
The check reruns every marked command once per run (a command marked twice runs once), up to four
at a time. Measured on 24 Dec 2026 on the shared 2-core development machine, warm kernel cache:
the six examples (now on the site's pages) take 32 s of CPU in all, 64-83 s wall with other work running (load
4-5.5); alone at load 1.3, ``modes`` took 4.7 s and the example ``fit`` 7.4 s wall, and the
Python blocks are the rest (two sweeps of the rig's example, two fits of the fit example).
Expensive jobs (a study, an FE identification) get no printed block of their full run: where one
is to be shown, the doc prints a reduced example (a small study file, a coarse mesh) whose output
is exactly what the doc shows, so the check stays cheap and self-contained, rather than sharing
the output of another test through a session fixture (which would tie the check to that test's
options and order).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hdm_mj.textfiles import atomic_write  # noqa: E402  (a document is rewritten whole or not at all)

#: relative tolerance of every number in a checked output (plus one unit of its last printed digit)
RTOL = 1e-3
#: the documents scanned: README.md and every page of the documentation site (mkdocs.yml's
#: docs_dir, docs/, and its subfolders: the how-to pages live in docs/howto/)
DOC_GLOBS = ("README.md", "docs/**/*.md")
#: seconds one example may run before it is reported as a failure
COMMAND_TIMEOUT = 600

_FENCE = re.compile(r"^([ \t]*)(`{3,})\s*([\w+-]*)\s*$")
_MARKER_START = re.compile(r"^<!--\s*(output|python|not-output|measured)\s*:\s*(.*)$")
_NUMBER = re.compile(r"(?<![\w.])[-+]?(?:\d+(?:,\d{3})*(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?(?![\w])")
_MASKED = "\x00masked\x00"
#: info strings of fences whose content is printed text rather than an input file
_PLAIN = ("", "text", "console", "output")


@dataclass
class Block:
    """One marked (or unmarked) fenced block of a document."""

    doc: Path
    line: int                      # 1-based line of the opening fence
    lang: str
    kind: str | None               # "output", "python", "not-output", "measured" or None (no marker)
    command: str = ""              # the output's command, "python", or the python marker's run/skip
    options: dict[str, list[str]] = field(default_factory=dict)
    body_start: int = 0            # 0-based index of the first content line
    body_end: int = 0              # 0-based index of the closing fence
    text: str = ""
    indent: str = ""               # a block inside a list item: its lines' indentation

    @property
    def where(self) -> str:
        try:
            name = self.doc.relative_to(ROOT)
        except ValueError:
            name = self.doc
        return f"{name}:{self.line}"

    def option(self, key: str, default: str | None = None) -> str | None:
        values = self.options.get(key)
        return values[-1] if values else default


def parse_document(path: Path) -> list[Block]:
    """The fenced blocks of a markdown file with the marker each carries."""
    lines = path.read_text(encoding="utf-8").split("\n")
    blocks: list[Block] = []
    marker: tuple[str, str, dict] | None = None
    i = 0
    while i < len(lines):
        line = lines[i]
        m = _MARKER_START.match(line.strip())
        if m:
            kind, rest = m.group(1), m.group(2)
            comment = [rest]
            while "-->" not in comment[-1] and i + 1 < len(lines):
                i += 1
                comment.append(lines[i].strip())
            comment[-1] = comment[-1].split("-->")[0]
            command = comment[0].strip()
            options: dict[str, list[str]] = {}
            if kind in ("not-output", "measured"):      # a label, in as many lines as it takes
                command, comment = " ".join(c.strip() for c in comment).strip(), []
            for extra in comment[1:]:
                if not extra.strip():
                    continue
                key, sep, value = extra.partition(":")
                if not sep:
                    raise ValueError(f"{path}:{i + 1}: marker option {extra!r} is not 'key: value'")
                options.setdefault(key.strip(), []).append(value.strip())
            marker = (kind, command, options)
            i += 1
            continue
        f = _FENCE.match(line)
        if f:
            indent, fence, lang = f.group(1), f.group(2), f.group(3)
            j = i + 1
            while j < len(lines) and not lines[j].strip().startswith(fence):
                j += 1
            if j == len(lines):
                raise ValueError(f"{path}:{i + 1}: fenced block never closed")
            kind, command, options = marker if marker else (None, "", {})
            body = [ln[len(indent):] if ln.startswith(indent) else ln.lstrip() for ln in lines[i + 1:j]]
            blocks.append(Block(path, i + 1, lang, kind, command, options, i + 1, j, "\n".join(body), indent))
            marker = None
            i = j + 1
            continue
        if line.strip():
            marker = None          # a marker applies only to the block right after it
        i += 1
    return blocks


def documents(root: Path = ROOT) -> list[Path]:
    """README.md and every markdown page of the site, each once, in a stable order."""
    paths: list[Path] = []
    for pattern in DOC_GLOBS:
        paths.extend(p for p in sorted(root.glob(pattern)) if p.is_file() and p not in paths)
    return paths


def unmarked(blocks: list[Block]) -> list[str]:
    """Problems of marking: printed-looking or python blocks without a marker, markers on the wrong block."""
    problems = []
    for b in blocks:
        if b.kind is None and (b.lang in _PLAIN or b.lang == "python"):
            what = "python block" if b.lang == "python" else "fenced block without a language"
            problems.append(f"{b.where}: {what} has no marker (output:, python: run|skip, not-output: or measured:)")
        elif b.kind == "python" and b.lang != "python":
            problems.append(f"{b.where}: 'python:' marker on a {b.lang or 'plain'} block")
        elif b.kind == "python" and b.command.split()[:1] not in (["run"], ["skip"]):
            problems.append(f"{b.where}: python marker must say 'run' or 'skip REASON', not {b.command!r}")
        elif b.kind in ("output", "measured") and b.lang not in _PLAIN:
            problems.append(f"{b.where}: '{b.kind}:' marker on a {b.lang} block")
        elif b.kind in ("not-output", "measured") and not b.command:
            problems.append(f"{b.where}: '{b.kind}:' marker without its reason or machine")
    return problems


# ---------------------------------------------------------------- running


def _environment() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    env.setdefault("MPLBACKEND", "Agg")
    # a setup command's hdm-mj is the entry point beside this interpreter (the venv's), run with
    # the repository first on PYTHONPATH like the examples themselves
    env["PATH"] = os.pathsep.join([os.path.dirname(sys.executable), env.get("PATH", "")])
    env["PYTHONHASHSEED"] = "0"
    env["PYTHONIOENCODING"] = "utf-8"
    env.pop("COLUMNS", None)
    return env


def _workdir() -> str:
    """A new temporary folder that sees the repository's top-level files through links."""
    d = tempfile.mkdtemp(prefix="hdm-mj-doc-")
    for entry in ROOT.iterdir():
        if not entry.name.startswith("."):
            os.symlink(entry, os.path.join(d, entry.name))
    return d


def _argv(command: str) -> list[str]:
    words = shlex.split(command)
    if not words:
        raise ValueError("empty command")
    if words[0] == "hdm-mj":
        return [sys.executable, "-c", "import sys; from hdm_mj.cli import main; sys.exit(main())"] + words[1:]
    if words[0] in ("python", "python3"):
        return [sys.executable] + words[1:]
    raise ValueError(f"command {command!r}: only 'hdm-mj ...' and 'python ...' are run")


@dataclass
class Run:
    stdout: str
    returncode: int
    seconds: float
    stderr: str = ""


def _run_setup(block: Block, cwd: str, env: dict) -> None:
    for setup in block.options.get("setup", []):
        subprocess.run(setup, shell=True, cwd=cwd, env=env, check=True, timeout=COMMAND_TIMEOUT,
                       stdout=subprocess.DEVNULL)


def run_command(block: Block) -> Run:
    env = _environment()
    cwd = _workdir()
    t0 = time.perf_counter()
    try:
        _run_setup(block, cwd, env)
        t0 = time.perf_counter()
        r = subprocess.run(_argv(block.command), cwd=cwd, env=env, capture_output=True, text=True,
                           encoding="utf-8", errors="replace", timeout=COMMAND_TIMEOUT)
    except subprocess.TimeoutExpired:
        return Run("", -1, time.perf_counter() - t0, f"timed out after {COMMAND_TIMEOUT} s")
    except (subprocess.CalledProcessError, ValueError, OSError) as e:
        return Run("", -1, time.perf_counter() - t0, f"could not run: {e}")
    finally:
        shutil.rmtree(cwd, ignore_errors=True)
    return Run(_relative_paths(r.stdout, cwd), r.returncode, time.perf_counter() - t0, r.stderr)


def _relative_paths(text: str, cwd: str) -> str:
    """The output with the run's folder and the repository written as relative paths, as a user
    running the command from the repository's root would read them (the same on every machine)."""
    for folder in sorted({cwd, os.path.realpath(cwd), str(ROOT), os.path.realpath(ROOT)}, key=len, reverse=True):
        text = text.replace(folder.rstrip(os.sep) + os.sep, "")
    return text


_DRIVER = r"""
import contextlib, io, json, sys, traceback
blocks = json.load(open(sys.argv[1], encoding="utf-8"))
ns = {"__name__": "__main__"}
out = []
for where, code in blocks:
    buf = io.StringIO()
    try:
        with contextlib.redirect_stdout(buf):
            exec(compile(code, where, "exec"), ns)
    except BaseException:
        out.append({"stdout": buf.getvalue(), "error": traceback.format_exc()})
        break
    out.append({"stdout": buf.getvalue(), "error": None})
json.dump(out, open(sys.argv[2], "w", encoding="utf-8"))
"""


def run_python_session(blocks: list[Block]) -> list[Run]:
    """Execute python blocks in order in one interpreter; one Run per block (error text in stderr)."""
    env = _environment()
    cwd = _workdir()
    t0 = time.perf_counter()
    try:
        for b in blocks:
            _run_setup(b, cwd, env)
        src = os.path.join(cwd, ".doc_blocks.json")
        res = os.path.join(cwd, ".doc_results.json")
        with open(src, "w", encoding="utf-8") as f:
            json.dump([[b.where, b.text] for b in blocks], f)
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-c", _DRIVER, src, res], cwd=cwd, env=env, capture_output=True,
                           text=True, encoding="utf-8", errors="replace", timeout=COMMAND_TIMEOUT)
        results = json.load(open(res, encoding="utf-8")) if os.path.exists(res) else []
        for got in results:
            got["stdout"] = _relative_paths(got["stdout"], cwd)
        stderr = r.stderr
    except (subprocess.SubprocessError, OSError) as e:
        results, stderr = [], f"could not run: {e}"
    finally:
        shutil.rmtree(cwd, ignore_errors=True)
    seconds = time.perf_counter() - t0
    runs = []
    for k, b in enumerate(blocks):
        if k < len(results):
            got = results[k]
            runs.append(Run(got["stdout"], 1 if got["error"] else 0, seconds, got["error"] or ""))
        else:
            why = "not run: an earlier block of its session failed" if results else stderr[-2000:]
            runs.append(Run("", 1, seconds, why))
    return runs


# ---------------------------------------------------------------- selecting and comparing


def select(block: Block, stdout: str) -> list[str]:
    """The lines of a command's output the block shows."""
    lines = stdout.rstrip("\n").split("\n") if stdout.strip() else []
    lines = [ln.rstrip() for ln in lines]
    for pattern in block.options.get("drop", []):
        rx = re.compile(pattern)
        lines = [ln for ln in lines if not rx.search(ln)]
    span = block.option("lines")
    if span:
        a, _, b = span.partition("-")
        lines = lines[int(a) - 1:int(b) if b else None]
    span = block.option("columns")
    if span:
        a, _, b = span.partition("-")
        lines = [ln[int(a) - 1:int(b) if b else None].rstrip() for ln in lines]
    return lines


def _masked(block: Block, line: str) -> tuple[str, list[str]]:
    """The line with each mask's group replaced by a placeholder, and the values it had."""
    values: list[str] = []
    for pattern in block.options.get("mask", []):
        rx = re.compile(pattern)

        def hide(m: re.Match) -> str:
            values.append(m.group(1))
            s, e = m.span(1)
            return m.group(0)[:s - m.start()] + _MASKED + m.group(0)[e - m.start():]

        line = rx.sub(hide, line)
    return line, values


def _decimals(token: str) -> float:
    """One unit of the last printed digit of a number token."""
    mant, _, exp = token.lower().replace(",", "").partition("e")
    places = len(mant.split(".")[1]) if "." in mant else 0
    return 10.0 ** (-places + (int(exp) if exp else 0))


def numbers_agree(doc: str, now: str, rtol: float = RTOL) -> bool:
    a, b = float(doc.replace(",", "")), float(now.replace(",", ""))
    return abs(a - b) <= rtol * max(abs(a), abs(b)) + max(_decimals(doc), _decimals(now)) * (1 + 1e-9)


def _split(line: str) -> tuple[list[str], list[str]]:
    """Text between numbers (blank runs collapsed) and the number tokens of a line."""
    parts = _NUMBER.split(line)
    texts = [re.sub(r"\s+", " ", p) for p in parts]
    return texts, _NUMBER.findall(line)


def compare(block: Block, doc_lines: list[str], now_lines: list[str], rtol: float = RTOL) -> list[str]:
    """Differences between the printed block and the output now, one line each (empty: none)."""
    diffs = []
    if len(doc_lines) != len(now_lines):
        diffs.append(f"{len(doc_lines)} lines printed, {len(now_lines)} now")
    for k, (d, n) in enumerate(zip(doc_lines, now_lines), start=1):
        dm, _ = _masked(block, d)
        nm, _ = _masked(block, n)
        dt, dn = _split(dm.strip())
        nt, nn = _split(nm.strip())
        if dt != nt or len(dn) != len(nn):
            diffs.append(f"line {k}: text differs\n    doc: {d.strip()}\n    now: {n.strip()}")
            continue
        bad = [(x, y) for x, y in zip(dn, nn) if not numbers_agree(x, y, rtol)]
        if bad:
            shown = ", ".join(f"{x} -> {y}" for x, y in bad[:6])
            diffs.append(f"line {k}: {shown}\n    doc: {d.strip()}\n    now: {n.strip()}")
    if len(doc_lines) != len(now_lines):
        extra = now_lines[len(doc_lines):] or doc_lines[len(now_lines):]
        label = "now" if len(now_lines) > len(doc_lines) else "doc"
        diffs.extend(f"    {label} only: {ln}" for ln in extra[:10])
    return diffs


def updated_lines(block: Block, doc_lines: list[str], now_lines: list[str]) -> list[str]:
    """The output now, with each masked measurement kept as the doc printed it where it can be matched."""
    out = []
    for k, n in enumerate(now_lines):
        if k < len(doc_lines):
            _, old = _masked(block, doc_lines[k])
            nm, new = _masked(block, n)
            if old and len(old) == len(new):
                for v in old:
                    nm = nm.replace(_MASKED, v, 1)
                n = nm
        out.append(n)
    return out


# ---------------------------------------------------------------- the whole check


@dataclass
class Result:
    block: Block
    run: Run | None
    diffs: list[str]
    now_lines: list[str]


def _python_sessions(blocks: list[Block]) -> dict[tuple[Path, str], list[Block]]:
    sessions: dict[tuple[Path, str], list[Block]] = {}
    for b in blocks:
        if b.kind == "python" and b.command.split()[:1] == ["run"]:
            sessions.setdefault((b.doc, b.option("session", "")), []).append(b)
    return sessions


def _command_key(b: Block) -> tuple[str, tuple]:
    return (b.command, tuple(b.options.get("setup", [])))


def check_blocks(blocks: list[Block], jobs: int | None = None, verbose: bool = False) -> list[Result]:
    """Rerun every marked example of the blocks and compare; one Result per output or python run block.

    The python sessions and the distinct commands run ``jobs`` at a time (default: up to 4, one per
    core), each in its own process and folder, so the order they finish in changes nothing.
    """
    jobs = jobs or max(1, min(4, os.cpu_count() or 1))
    sessions = list(_python_sessions(blocks).values())
    commands: dict[tuple[str, tuple], Block] = {}
    for b in blocks:
        if b.kind == "output" and b.command != "python":
            commands.setdefault(_command_key(b), b)

    def timed(label, fn, arg):
        t0 = time.perf_counter()
        out = fn(arg)
        if verbose:
            print(f"  {time.perf_counter() - t0:6.1f} s  {label}", file=sys.stderr, flush=True)
        return out

    with ThreadPoolExecutor(max_workers=jobs) as pool:
        session_futures = [pool.submit(timed, f"python blocks from {s[0].where} ({len(s)})", run_python_session, s)
                           for s in sessions]
        command_futures = {k: pool.submit(timed, b.command, run_command, b) for k, b in commands.items()}
        python_runs: dict[int, Run] = {}
        for s, fut in zip(sessions, session_futures):
            for b, r in zip(s, fut.result()):
                python_runs[id(b)] = r
        cache = {k: fut.result() for k, fut in command_futures.items()}

    results: list[Result] = []
    previous_python: Block | None = None
    for b in blocks:
        if b.kind == "python":
            previous_python = b
            if id(b) in python_runs:
                r = python_runs[id(b)]
                diffs = [f"raised:\n{r.stderr.rstrip()}"] if r.returncode else []
                results.append(Result(b, r, diffs, []))
            continue
        if b.kind != "output":
            continue
        if b.command == "python":
            if previous_python is None or id(previous_python) not in python_runs:
                results.append(Result(b, None, ["'output: python' follows no executed python block"], []))
                continue
            run = python_runs[id(previous_python)]
        else:
            run = cache[_command_key(b)]
        diffs = []
        expected = int(b.option("exit", "0"))
        if run.returncode != expected:
            diffs.append(f"exit status {run.returncode}, the doc shows {expected}:\n{run.stderr.rstrip()[-3000:]}")
        now = select(b, run.stdout)
        doc = [ln.rstrip() for ln in b.text.split("\n")] if b.text else []
        diffs += compare(b, doc, now, float(b.option("rtol", str(RTOL))))
        results.append(Result(b, run, diffs, now))
    return results


def update_documents(results: list[Result], every: bool = False) -> list[Block]:
    """Rewrite each output block that differs (``every``: each one that ran as shown, also where its
    numbers agree within the tolerance); returns the blocks rewritten."""
    changed: list[Block] = []
    by_doc: dict[Path, list[Result]] = {}
    for r in results:
        if r.block.kind == "output" and (r.diffs or every) and r.run is not None and r.run.returncode == int(
                r.block.option("exit", "0")):
            by_doc.setdefault(r.block.doc, []).append(r)
    for doc, rs in by_doc.items():
        lines = doc.read_text(encoding="utf-8").split("\n")
        for r in sorted(rs, key=lambda r: r.block.body_start, reverse=True):
            b = r.block
            old = [ln.rstrip() for ln in b.text.split("\n")] if b.text else []
            lines[b.body_start:b.body_end] = [(b.indent + ln) if ln else ln for ln in updated_lines(b, old, r.now_lines)]
            changed.append(b)
        with atomic_write(doc) as fh:
            fh.write("\n".join(lines))
    return changed


def all_blocks(root: Path = ROOT) -> list[Block]:
    blocks: list[Block] = []
    for doc in documents(root):
        blocks.extend(parse_document(doc))
    return blocks


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--check", action="store_true", help="rerun the marked examples and list differences")
    g.add_argument("--update", action="store_true", help="rerun them and rewrite stale printed blocks")
    g.add_argument("--list", action="store_true", help="list the marked blocks and their commands")
    p.add_argument("-k", metavar="SUBSTRING", help="only blocks whose command or place contains it")
    p.add_argument("--every", action="store_true",
                   help="with --update: rewrite every block from its output, also those within the tolerance")
    p.add_argument("--jobs", type=int, default=None, help="examples run at once (default: up to 4, one per core)")
    args = p.parse_args(argv)

    blocks = all_blocks()
    problems = unmarked(blocks)
    if args.k:
        chosen = [b for b in blocks if args.k in b.command or args.k in b.where]
        # a python block runs with the blocks of its session before it, and an 'output: python' with its block
        keys = {(b.doc, b.option("session", "")) for b in chosen if b.kind == "python"}
        blocks = [b for b in blocks if b in chosen or (b.kind == "python" and (b.doc, b.option("session", "")) in keys)]
    if args.list:
        for b in blocks:
            if b.kind:
                print(f"{b.where:24s} {b.kind:10s} {b.command}")
        for msg in problems:
            print(msg)
        return 0
    t0 = time.perf_counter()
    results = check_blocks(blocks, jobs=args.jobs, verbose=True)
    stale = [r for r in results if r.diffs]
    if args.update:
        changed = update_documents(results, every=args.every)
        for b in changed:
            print(f"updated {b.where}: {b.command}")
        failed = [r for r in stale if r.block not in changed]
        for r in failed:
            print(f"NOT updated {r.block.where}: {r.block.command}\n  " + "\n  ".join(r.diffs))
        for msg in problems:
            print(msg)
        print(f"{len(results)} examples run in {time.perf_counter() - t0:.1f} s, {len(changed)} blocks rewritten")
        return 1 if failed or problems else 0
    for r in stale:
        print(f"{r.block.where}: {r.block.command}\n  " + "\n  ".join(r.diffs))
    for msg in problems:
        print(msg)
    print(f"{len(results)} examples run in {time.perf_counter() - t0:.1f} s: "
          f"{len(stale)} differ, {len(problems)} marking problems"
          + ("; run tools/doc_outputs.py --update" if stale else ""))
    return 1 if stale or problems else 0


if __name__ == "__main__":
    sys.exit(main())
