"""mkdocs hook: the CLI reference page (docs/cli.md) written from ``hdm_mj.cli.build_parser()``.

The page's source holds only its title and a note; at every build this hook appends each
command's ``--help`` as argparse prints it, so the reference cannot drift from the parsers
(nothing is copied by hand). ``cli_reference_markdown()`` is also what tests/test_docs_site.py
compares the built page with.
"""

from __future__ import annotations

import argparse
import os

#: the help's line width: fixed, so the page does not depend on the terminal that builds it
HELP_WIDTH = 100
PAGE = "cli.md"


def _subcommands(parser: argparse.ArgumentParser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {a.dest: a.help for a in action._choices_actions}
            for name, sub in action.choices.items():
                yield name, helps.get(name), sub


def _help(parser: argparse.ArgumentParser) -> str:
    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = str(HELP_WIDTH)   # argparse reads the width when it formats
    try:
        return parser.format_help().rstrip()
    finally:
        if old is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = old


def _sections(parser: argparse.ArgumentParser, words: list[str], level: int) -> list[str]:
    out = []
    for name, summary, sub in _subcommands(parser):
        full = words + [name]
        out += ["#" * level + f" `{' '.join(full)}`", ""]
        if summary:
            out += [summary[0].upper() + summary[1:] + ("" if summary.endswith(".") else "."), ""]
        out += ["```text", _help(sub), "```", ""]
        out += _sections(sub, full, min(level + 1, 6))
    return out


def cli_reference_markdown() -> str:
    """The generated part of the CLI reference: the top-level help, then every command's."""
    from hdm_mj.cli import build_parser

    parser = build_parser()
    lines = ["## `hdm-mj`", "", "```text", _help(parser), "```", ""]
    lines += _sections(parser, [parser.prog], 2)
    return "\n".join(lines)


def on_page_markdown(markdown: str, page, config, files) -> str:
    if page.file.src_uri != PAGE:
        return markdown
    return markdown.rstrip() + "\n\n" + cli_reference_markdown() + "\n"
