"""Output folders: checked up front, a manifest per run, stale temporaries and mixed runs detected.

The kill test is a real process killed by SIGKILL inside an atomic write, not a simulated leftover.
"""

import json
import os
import signal
import subprocess
import sys

import pytest

from hdm_mj.cli import main
from hdm_mj.errors import OutputError
from hdm_mj.record.outputs import LOCK, MANIFEST, OutputFolder, atomic_write, check_folder


def test_a_killed_writer_leaves_only_a_temporary_and_the_next_run_removes_it(tmp_path):
    code = ("import os, signal, sys\n"
            "from hdm_mj.record.outputs import atomic_write\n"
            "with atomic_write(sys.argv[1]) as fh:\n"
            "    fh.write('half a result'); fh.flush()\n"
            "    os.kill(os.getpid(), signal.SIGKILL)\n")
    r = subprocess.run([sys.executable, "-c", code, str(tmp_path / "sweep.csv")])
    assert r.returncode == -signal.SIGKILL
    left = [p.name for p in tmp_path.iterdir()]
    assert len(left) == 1 and left[0].startswith(".sweep.csv.") and not (tmp_path / "sweep.csv").exists()
    out = OutputFolder(tmp_path, command="test")
    assert [p.name for p in tmp_path.iterdir()] == [LOCK]  # the run in progress holds the folder
    out.release()
    assert list(tmp_path.iterdir()) == []


def test_a_live_process_temporary_is_kept(tmp_path):
    mine = tmp_path / f".x.csv.{os.getpid()}.abc.tmp"
    mine.write_text("being written")
    OutputFolder(tmp_path, command="test")
    assert mine.exists()


def test_manifest_lists_the_files_of_the_run_and_detects_a_mixed_folder(tmp_path, capsys):
    assert main(["sweep", "tests/data/lumped_notes.toml", "--freq", "5,10", "--amp", "1", "--out", str(tmp_path),
                 "--no-progress"]) == 0
    first = json.loads((tmp_path / MANIFEST).read_text())
    assert {"sweep.csv", "stiffness.png", "storage_loss.png"} <= set(first["files"]) and first["stale_files"] == []
    assert check_folder(tmp_path) == {"changed": [], "missing": [], "foreign": []}
    capsys.readouterr()
    assert main(["static", "tests/data/lumped_notes.toml", "--out", str(tmp_path)]) == 0
    second = json.loads((tmp_path / MANIFEST).read_text())
    assert second["run_id"] != first["run_id"] and set(second["files"]) == {"static.csv", "static.png"}
    assert "sweep.csv" in second["stale_files"] and "sweep.csv" in capsys.readouterr().err
    assert "sweep.csv" in check_folder(tmp_path)["foreign"]
    (tmp_path / "static.csv").write_text("edited by hand\n")
    assert check_folder(tmp_path)["changed"] == ["static.csv"]


def test_atomic_write_leaves_nothing_on_error(tmp_path):
    with pytest.raises(RuntimeError):
        with atomic_write(tmp_path / "a.csv") as fh:
            fh.write("x")
            raise RuntimeError("stop")
    assert list(tmp_path.iterdir()) == []


def test_check_folder_of_a_plain_folder_is_an_error(tmp_path):
    with pytest.raises(OutputError, match="manifest"):
        check_folder(tmp_path)


@pytest.mark.parametrize("foreign", ['[1, 2]', '{"files": 5}', '{"files": {"a.csv": 3}, "stale_files": "a.csv"}',
                                     '{"name": "web app", "files": ["index.html"]}', '\xff not json'])
def test_a_manifest_that_is_not_ours_neither_stops_a_run_nor_counts_as_one(tmp_path, foreign):
    """Another tool's or a damaged manifest.json stopped the run after it had computed everything
    (AttributeError, TypeError: an internal error) and broke check_folder; it is now read as no
    manifest, and the file it named is not of this run: stale, and foreign to check_folder."""
    (tmp_path / MANIFEST).write_bytes(foreign.encode("latin-1"))
    (tmp_path / "a.csv").write_text("old")
    if foreign.startswith('{"files": {'):
        assert check_folder(tmp_path) == {"changed": [], "missing": [], "foreign": ["a.csv"]}
    out = OutputFolder(tmp_path, command="test")
    with atomic_write(out.file("b.csv")) as fh:
        fh.write("new")
    assert out.finish() == ["a.csv"]
    assert check_folder(tmp_path) == {"changed": [], "missing": [], "foreign": ["a.csv"]}
    assert list(json.loads((tmp_path / MANIFEST).read_text())["files"]) == ["b.csv"]


# -- after faults (issue 24, item 11) and paths near the file system's limits (item 9) -------------------------
LUMPED = "tests/data/lumped_notes.toml"


def test_a_killed_run_s_files_are_listed_as_stale_by_the_next_run(tmp_path, capsys):
    """A run killed after writing report.html and graph.svg, before its manifest: on a59f36f the next
    run into the folder kept them unlisted (stale_files: [], no note). Its lock, held when it was
    killed, does not stop the next run (the kernel dropped it)."""
    code = ("import os, signal, sys\n"
            "from hdm_mj.record.outputs import OutputFolder, atomic_write\n"
            "out = OutputFolder(sys.argv[1], command='killed')\n"
            "for name in ('report.html', 'graph.svg'):\n"
            "    with atomic_write(out.file(name)) as fh:\n"
            "        fh.write('of the killed run')\n"
            "os.kill(os.getpid(), signal.SIGKILL)\n")
    assert subprocess.run([sys.executable, "-c", code, str(tmp_path)]).returncode == -signal.SIGKILL
    assert (tmp_path / LOCK).exists() and not (tmp_path / MANIFEST).exists()
    assert main(["static", LUMPED, "--out", str(tmp_path)]) == 0
    man = json.loads((tmp_path / MANIFEST).read_text())
    assert set(man["files"]) == {"static.csv", "static.png"}
    assert man["stale_files"] == ["graph.svg", "report.html"]
    err = capsys.readouterr().err
    assert "graph.svg" in err and "report.html" in err
    assert not (tmp_path / LOCK).exists()  # the finished run gave the folder up
    assert check_folder(tmp_path)["foreign"] == ["graph.svg", "report.html"]


def test_a_second_run_into_a_folder_in_use_is_refused(tmp_path, capsys):
    """On a59f36f two runs into one folder at once both exited 0 and one run's files ended up
    unlisted. The second is refused before it computes (exit 2, naming the run holding the folder);
    once the first has finished, the folder is free again."""
    code = ("import sys\n"
            "from hdm_mj.record.outputs import OutputFolder\n"
            "out = OutputFolder(sys.argv[1], command='hdm-mj sweep first')\n"
            "print('ready', flush=True)\n"
            "sys.stdin.readline()\n"
            "out.finish()\n")
    first = subprocess.Popen([sys.executable, "-c", code, str(tmp_path)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                             text=True)
    try:
        assert first.stdout.readline().strip() == "ready"
        assert main(["static", LUMPED, "--out", str(tmp_path)]) == 2
        err = capsys.readouterr().err
        assert "another hdm-mj run is writing into this folder" in err and f"pid {first.pid}" in err
        assert "hdm-mj sweep first" in err and str(tmp_path) in err
        assert not (tmp_path / "static.csv").exists()
    finally:
        first.communicate("\n", timeout=60)
    assert first.returncode == 0
    assert main(["static", LUMPED, "--out", str(tmp_path)]) == 0


def test_a_run_that_failed_in_this_process_does_not_hold_the_folder(tmp_path):
    """A run that raised before its manifest (its OutputFolder dropped, even in a reference cycle)
    does not lock the folder for the next run of the same process."""
    out = OutputFolder(tmp_path, command="failed")
    out.cycle = out  # kept alive by a cycle until the collector runs
    del out
    OutputFolder(tmp_path, command="next").finish()


def test_folder_paths_near_the_path_limit_are_refused_before_computing(tmp_path, capsys):
    """A folder path that fits but leaves no room for its files' temporaries failed mid-run on
    a59f36f (the temporary's longer name fails first); a name over the limit was an internal error.
    Both are refused before anything is made, naming the path."""
    deep = tmp_path
    while len(str(deep)) < 4040:
        deep = deep / ("d" * 200)
    assert main(["static", LUMPED, "--out", str(deep)]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "give a shorter path" in err and str(tmp_path)[:40] in err and "d" * 60 + "'" in err
    assert not any(tmp_path.iterdir())
    assert main(["static", LUMPED, "--out", str(tmp_path / ("n" * 256))]) == 2
    assert "more than this file system's 255: give a shorter name" in capsys.readouterr().err


def test_an_output_file_name_too_long_for_its_temporary_is_refused(tmp_path, capsys):
    """``graph --draw NAME`` with a 250-byte name: the name fits, its temporary does not."""
    assert main(["graph", LUMPED, "--draw", str(tmp_path / ("g" * 246 + ".svg"))]) == 2
    err = capsys.readouterr().err
    assert "temporary name" in err and "at most 233 bytes" in err
