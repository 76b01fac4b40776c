"""Every output README.md and the site's pages (docs/**/*.md) print is what the code prints now
(tools/doc_outputs.py).

The reference of each printed block is independent of the doc: the block's own command (or Python
block) is run as a user would, in a separate process in a new folder, on this checkout, and its
output is compared line by line with the doc, numbers within ``doc_outputs.RTOL`` plus one unit of
their last printed digit, timings (the markers' ``mask``) left out. On a59f36f the README's
``modes`` table was stale (8.67 Hz, 81.9 %, 199 N/mm, TRA 28.4 deg against 9.84 Hz, 48.9 %,
445 N/mm, 31.3 deg printed then) and nothing marked it: these tests fail there. A failure is
fixed by ``python tools/doc_outputs.py --update`` (after checking that the new output is right).

The check reruns each marked command once, for all blocks (a module fixture): 32 s of CPU, 64-83 s
wall on the loaded shared 2-core machine; the tool's docstring says what runs and why no expensive
job (a study, an FE identification) does.
"""

import importlib.util
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _tool():
    spec = importlib.util.spec_from_file_location("doc_outputs", ROOT / "tools" / "doc_outputs.py")
    tool = importlib.util.module_from_spec(spec)
    sys.modules["doc_outputs"] = tool
    spec.loader.exec_module(tool)
    return tool


doc_outputs = _tool()
BLOCKS = doc_outputs.all_blocks()
CHECKED = [b for b in BLOCKS if b.kind == "output" or (b.kind == "python" and b.command.startswith("run"))]


def test_every_printed_block_and_python_example_is_marked():
    """Every fenced block without a language and every ``python`` block carries a marker, so a new
    printed example cannot escape the check; and the docs do mark outputs (not a vacuous pass)."""
    assert doc_outputs.unmarked(BLOCKS) == []
    commands = {b.command for b in BLOCKS if b.kind == "output"}
    assert "hdm-mj modes scenes/powertrain_idle.xml" in commands
    assert any(c.startswith("hdm-mj fit ") for c in commands)


def test_every_page_of_the_site_is_scanned():
    """README.md and every markdown page under docs/, subfolders included (the how-to pages are in
    docs/howto/), are scanned, each once; the reference is the file tree itself. On aa0c6be the tool
    read docs/*.md only, so the examples moved to docs/howto/ would have gone unchecked."""
    pages = [ROOT / "README.md"] + sorted((ROOT / "docs").rglob("*.md"))
    assert sorted(doc_outputs.documents()) == sorted(pages)
    assert any(b.doc.parent.name == "howto" and b.kind == "output" for b in BLOCKS)


@pytest.fixture(scope="module")
def results():
    return {(r.block.doc, r.block.line): r for r in doc_outputs.check_blocks(CHECKED)}


@pytest.mark.parametrize("block", CHECKED, ids=[f"{b.where}" for b in CHECKED])
def test_printed_output_is_what_the_code_prints_now(block, results):
    """The block's command runs with the exit status shown and prints what the doc shows (a
    python block: it runs without raising)."""
    r = results[(block.doc, block.line)]
    assert not r.diffs, (f"{block.where} ({block.command}) is stale: run tools/doc_outputs.py --update\n  "
                         + "\n  ".join(r.diffs))


# ---- the comparison itself, on made-up lines (its reference: the stated tolerance rule, by hand)


def _block(**options):
    return doc_outputs.Block(Path("x.md"), 1, "", "output", "cmd", {k: [v] for k, v in options.items()})


def test_a_changed_number_is_a_difference_and_a_rounding_flip_is_not():
    b = _block()
    doc = ["   3     8.67      -   81.9%   HDM m1_hdm 199 N/mm"]
    assert doc_outputs.compare(b, doc, ["   3     9.84      -   48.9%   HDM m1_hdm 445 N/mm"])
    # one unit of the last printed digit either way, column widths free, 0.0 against -0.0
    assert not doc_outputs.compare(b, doc, ["   3      8.68   -  81.8%   HDM m1_hdm 199 N/mm"])
    assert not doc_outputs.compare(b, ["x -0.0 y"], ["x 0.0 y"])
    assert not doc_outputs.compare(b, ["k 1.01634e+08"], ["k 1.01635e+08"])
    assert doc_outputs.compare(b, ["k 1.01634e+08"], ["k 1.01834e+08"])      # 0.2 % > RTOL
    # identifiers with digits are text, not numbers
    assert doc_outputs.compare(b, ["HDM m1_hdm"], ["HDM m2_hdm"])


def test_text_and_line_count_are_compared_exactly():
    b = _block()
    assert doc_outputs.compare(b, ["  4  z  45.7%"], ["  4  yaw  45.7%"])
    assert doc_outputs.compare(b, ["a 1", "b 2"], ["a 1", "b 2", "c 3"])


def test_a_masked_timing_is_not_compared_and_update_keeps_the_docs_value():
    b = _block(mask=r"([0-9.]+) s$")
    doc = ["  70 model evaluations, 8.0 s"]
    now = ["  70 model evaluations, 5.4 s"]
    assert not doc_outputs.compare(b, doc, now)
    assert doc_outputs.updated_lines(b, doc, ["  71 model evaluations, 5.4 s"]) == ["  71 model evaluations, 8.0 s"]


def test_update_rewrites_only_the_stale_block_and_check_then_passes(tmp_path):
    """End to end on a small document: a marked block of a real command (``python -c``) is found
    stale, ``update`` rewrites its lines only (the prose, the other markers and a fresh block stay
    byte for byte), and a second check finds nothing; ``drop`` and ``lines`` select lines."""
    doc = tmp_path / "doc.md"
    text = textwrap.dedent("""\
        Some prose that must not move.

        <!-- output: python -c "print('header'); print('wrote x'); print('value', 2.50); print('tail')"
             drop: ^wrote
             lines: 1-2
        -->
        ```
        header
        value 1.25
        ```

        <!-- output: python -c "print(3.0)" -->
        ```
        3.0
        ```
        Closing prose.""")
    doc.write_text(text)
    blocks = doc_outputs.parse_document(doc)
    assert doc_outputs.unmarked(blocks) == []
    first = doc_outputs.check_blocks(blocks, jobs=1)
    assert [bool(r.diffs) for r in first] == [True, False]
    doc_outputs.update_documents(first)
    assert doc.read_text() == text.replace("value 1.25", "value 2.5")
    assert not any(r.diffs for r in doc_outputs.check_blocks(doc_outputs.parse_document(doc), jobs=1))


def test_an_unmarked_output_or_python_block_is_reported(tmp_path):
    doc = tmp_path / "doc.md"
    doc.write_text("```\nsome output\n```\n\n```python\nprint(1)\n```\n\n```bash\nls\n```\n")
    problems = doc_outputs.unmarked(doc_outputs.parse_document(doc))
    assert len(problems) == 2 and "doc.md:1" in problems[0] and "doc.md:5" in problems[1]


def test_python_blocks_share_a_session_and_what_they_print_is_checked(tmp_path):
    """Two run blocks share names in order; an ``output: python`` block is the stdout of the block
    before it; a block that raises is a difference naming the error; a skipped block is not run."""
    doc = tmp_path / "doc.md"
    doc.write_text(textwrap.dedent("""\
        <!-- python: run -->
        ```python
        x = 21
        ```
        <!-- python: run -->
        ```python
        print("x", 2 * x)
        ```
        <!-- output: python -->
        ```
        x 40
        ```
        <!-- python: skip needs a file the reader has -->
        ```python
        open("absent.csv")
        ```
        <!-- python: run
             session: other
        -->
        ```python
        x
        ```
        """))
    results = doc_outputs.check_blocks(doc_outputs.parse_document(doc), jobs=1)
    assert [r.block.line for r in results if r.diffs] == [10, 20]
    assert "NameError" in results[-1].diffs[0]
    doc_outputs.update_documents(results)
    assert "x 42" in doc.read_text()


def test_measured_and_not_output_markers_need_their_label(tmp_path):
    doc = tmp_path / "doc.md"
    doc.write_text("<!-- measured: -->\n```\n1.2 s\n```\n\n<!-- measured: bench/x.py, 1 Jan, EPYC -->\n```\n1.2 s\n```\n")
    problems = doc_outputs.unmarked(doc_outputs.parse_document(doc))
    assert len(problems) == 1 and "doc.md:2" in problems[0]


def test_the_runs_folder_and_the_repository_print_as_relative_paths(tmp_path):
    """A command that prints absolute paths (its --out folder, a bundled file) gives the same block on
    every machine: the paths as from the repository's root."""
    doc = tmp_path / "doc.md"
    doc.write_text('<!-- output: python -c "import os; print(os.path.join(os.getcwd(), \'out\', \'x.csv\'));'
                   ' print(os.path.realpath(\'scenes\'))" -->\n```\nout/x.csv\nscenes\n```\n')
    assert not doc_outputs.check_blocks(doc_outputs.parse_document(doc), jobs=1)[0].diffs


def test_a_block_inside_a_list_item_keeps_its_indentation(tmp_path):
    doc = tmp_path / "doc.md"
    doc.write_text('- an item:\n\n  <!-- output: python -c "print(2.0)" -->\n  ```\n  1.0\n  ```\n')
    results = doc_outputs.check_blocks(doc_outputs.parse_document(doc), jobs=1)
    assert results[0].diffs
    doc_outputs.update_documents(results)
    assert doc.read_text() == '- an item:\n\n  <!-- output: python -c "print(2.0)" -->\n  ```\n  2.0\n  ```\n'


def test_columns_and_a_blocks_own_tolerance():
    b = doc_outputs.Block(Path("x.md"), 1, "", "output", "cmd", {"columns": ["1-6"], "rtol": ["0.1"]})
    assert doc_outputs.select(b, "  9.84   0.0%\n 10.10   0.0%\n") == ["  9.84", " 10.10"]
    assert not doc_outputs.compare(b, ["10.5"], ["10.0"], 0.1) and doc_outputs.compare(b, ["10.5"], ["10.0"])


def test_update_leaves_a_block_within_the_tolerance_unless_asked(tmp_path):
    doc = tmp_path / "doc.md"
    doc.write_text('<!-- output: python -c "print(1.0004)" -->\n```\n1.000\n```\n')
    results = doc_outputs.check_blocks(doc_outputs.parse_document(doc), jobs=1)
    assert not results[0].diffs and not doc_outputs.update_documents(results)
    assert doc_outputs.update_documents(results, every=True) and "\n1.0004\n" in doc.read_text()
