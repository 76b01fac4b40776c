"""The package as users install it: the wheel carries the scenes, MJCF parts, mounts, studies and
example data; scenes and studies are found by name from any folder; ``hdm-mj examples`` copies them
into a folder where they still run."""

from __future__ import annotations

import importlib.resources
import importlib.util
import os
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

from hdm_mj.cli import main
from hdm_mj.errors import OutputError, ParameterError
from hdm_mj.study import load_study
from hdm_mj.resources import (bundled_scenes, bundled_studies, copy_examples, is_installed_resource, resource_root,
                              scene_path, study_path)

ROOT = Path(__file__).resolve().parents[1]
#: what a user runs, as the repository holds it: each must be in the wheel below hdm_mj/_resources/
RESOURCE_FOLDERS = ("scenes", "mjcf", "examples/data")


def _repo_resources() -> list[str]:
    return sorted(p.relative_to(ROOT).as_posix() for folder in RESOURCE_FOLDERS for p in (ROOT / folder).rglob("*")
                  if p.is_file() and "__pycache__" not in p.parts)


def test_pyproject_names_every_package_folder():
    """pyproject.toml lists the packages by hand (the resource folders are mapped into hdm_mj, which
    a package search cannot do): every folder of hdm_mj holding Python files or data is listed, so a
    new subpackage cannot be left out of the wheel. Reference: the folders on disk."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(config["packages"])
    on_disk = {"hdm_mj"} | {".".join(p.relative_to(ROOT).parts) for p in (ROOT / "hdm_mj").rglob("*")
                            if p.is_dir() and p.name != "__pycache__" and any(f.is_file() for f in p.iterdir())}
    assert on_disk <= listed, f"not in pyproject's packages: {sorted(on_disk - listed)}"
    mapped = {name: ROOT / folder for name, folder in config["package-dir"].items()}
    assert {Path(f).as_posix() for f in config["package-dir"].values()} == set(RESOURCE_FOLDERS)
    for name in listed - on_disk:  # a mapped resource package or one below it: its folder exists
        base = max((m for m in mapped if name == m or name.startswith(m + ".")), key=len)
        assert (mapped[base] / Path(*name[len(base):].split(".")[1:])).is_dir(), name


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """The sdist and the wheel, built once as ``.ci/run`` builds them (the wheel from the sdist)."""
    if importlib.util.find_spec("build") is None:
        pytest.skip("the 'build' package is not installed (pip install -e '.[test]' brings it)")
    out = tmp_path_factory.mktemp("dist")
    r = subprocess.run([sys.executable, "-m", "build", "--outdir", str(out), str(ROOT)], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    (wheel,), (sdist,) = out.glob("*.whl"), out.glob("*.tar.gz")
    return wheel, sdist


def test_wheel_carries_every_resource(built):
    """Every file of scenes/, mjcf/ and examples/data/ is in the wheel at hdm_mj/_resources/ in the
    repository's layout (scenes/ beside mjcf/, so "../mjcf/..." includes resolve), with the
    bundled mount and geometry files; the wheel is built from the sdist, so the sdist carries them too.
    Reference: the repository's own file list (this failed before: the wheel held no scene)."""
    wheel, _ = built
    names = set(zipfile.ZipFile(wheel).namelist())
    want = {f"hdm_mj/_resources/{rel}" for rel in _repo_resources()}
    assert want <= names, f"missing from the wheel: {sorted(want - names)}"
    assert {"hdm_mj/mount/data/wang2005.toml", "hdm_mj/fe/data/schematic_hdm.toml", "hdm_mj/resources.py",
            "hdm_mj/cli/examples.py"} <= names
    assert not any(n.startswith(("scenes/", "mjcf/", "tests/", "examples/")) for n in names), \
        "top-level folders in the wheel would install as site-packages/scenes"


def test_scene_and_study_found_by_name_from_any_folder(tmp_path, monkeypatch):
    """From an empty folder, a bundled scene or study is found by its name (with or without its
    suffix), an existing path is taken as given, and an unknown name is refused with the bundled
    names listed. Reference: the files in the repository's scenes/ folder."""
    monkeypatch.chdir(tmp_path)
    assert set(bundled_scenes()) == {p.stem for p in (ROOT / "scenes").glob("*.xml")}
    assert "decouple_6dof" in bundled_studies()
    assert scene_path("powertrain_idle").read_bytes() == (ROOT / "scenes" / "powertrain_idle.xml").read_bytes()
    assert scene_path("rig.xml").samefile(resource_root() / "scenes" / "rig.xml")
    assert study_path("decouple_6dof").read_bytes() == (ROOT / "scenes/studies/decouple_6dof.toml").read_bytes()
    (tmp_path / "powertrain_idle").write_text("a file of that name")  # a path that exists wins over a name
    assert scene_path("powertrain_idle") == Path("powertrain_idle")
    with pytest.raises(ParameterError, match=r"scene 'nope': no such file.*powertrain_idle, quarter_powertrain"):
        scene_path("nope")
    with pytest.raises(ParameterError, match=r"study 'scenes/x.toml': no such file.*bundled: decouple_6dof"):
        study_path("scenes/x.toml")


def test_cli_names_bundled_scenes_on_unknown_name(tmp_path, monkeypatch, capsys):
    """`hdm-mj modes NAME` with an unknown name: exit 2, one message listing the bundled scenes."""
    monkeypatch.chdir(tmp_path)
    assert main(["modes", "powertrain_idel"]) == 2
    err = capsys.readouterr().err
    assert "scene 'powertrain_idel': no such file" in err and "powertrain_idle" in err and "Traceback" not in err


def test_examples_refuses_a_folder_that_is_not_empty(tmp_path):
    """A folder holding a file is left alone without --force (its file untouched); with it, filled."""
    (tmp_path / "mine.txt").write_text("keep")
    with pytest.raises(OutputError, match="not empty.*--force"):
        copy_examples(tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == ["mine.txt"]
    assert copy_examples(tmp_path, force=True) and (tmp_path / "mine.txt").read_text() == "keep"
    assert (tmp_path / "scenes" / "studies" / "decouple_6dof.toml").is_file()


def test_examples_copy_runs_from_the_copy(tmp_path, monkeypatch):
    """`hdm-mj examples DIR` copies the repository's files byte for byte; in DIR the copied scene
    (an include of ../mjcf/ and relative mount files) simulates and the copied study (its scene
    given relative to it) runs, both reading the copy: its files are edited first (a mount's
    name in the scene, the study cut down to seconds) and the runs show the edits."""
    monkeypatch.chdir(tmp_path)
    assert main(["examples", "ex"]) == 0
    ex = tmp_path / "ex"
    copied = sorted(p.relative_to(ex).as_posix() for p in ex.rglob("*") if p.is_file())
    assert copied == _repo_resources()
    assert all((ex / rel).read_bytes() == (ROOT / rel).read_bytes() for rel in copied)
    assert main(["examples", "ex"]) == 2  # not empty now
    monkeypatch.chdir(ex)
    scene = Path("scenes/powertrain_idle.xml")
    scene.write_text(scene.read_text().replace('<plugin name="m1_hdm"', '<plugin name="m1_edited"'))
    assert main(["simulate", str(scene), "--duration", "0.02", "--excitation", "idle", "--out", "run"]) == 0
    assert "m1_edited" in Path("run/mounts.csv").read_text().splitlines()[0]
    study = Path("scenes/studies/decouple_6dof.toml")
    text = study.read_text().replace('name = "decouple_6dof"', 'name = "decouple_copy"')
    text = text.replace("samples = 400", "samples = 6").replace("maxiter = 150", "maxiter = 1") \
        .replace("popsize = 10", "popsize = 2")
    study.write_text(text)
    assert main(["study", str(study), "--out", "study-out", "--scheduler", "serial", "--no-progress"]) == 0
    assert load_study(study).scene == (ex / "scenes" / "powertrain_idle.xml").resolve()  # the edited copy
    assert any("decouple_copy" in p.read_text() for p in Path("study-out").glob("*.json*"))


def test_equilibrium_of_a_bundled_scene_by_name(tmp_path, monkeypatch, capsys):
    """`hdm-mj equilibrium NAME --to FILE` writes the bundled scene's copy (it read the bare name as
    a path); an in-place --write into the installed package's own files is refused, while a source
    checkout's scenes/ stays the user's to rewrite. Reference: the bundled file's text."""
    monkeypatch.chdir(tmp_path)
    assert main(["equilibrium", "rig", "--to", "rig_eq.xml"]) == 0
    assert "hdm_mj.hydromount" in Path("rig_eq.xml").read_text()
    installed = Path(str(importlib.resources.files("hdm_mj"))) / "_resources" / "scenes" / "rig.xml"
    assert is_installed_resource(installed) and not is_installed_resource(ROOT / "scenes" / "rig.xml")
    monkeypatch.setattr("hdm_mj.resources.is_installed_resource", lambda path: True)
    before = scene_path("rig").read_bytes()
    assert main(["equilibrium", "rig", "--write"]) == 2
    assert "not written" in capsys.readouterr().err and scene_path("rig").read_bytes() == before
