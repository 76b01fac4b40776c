"""The best design a study writes (a scene with its own rubber-mount files) is complete and usable
from any working folder: the study finishes, the manifest names every file it wrote, and the scene
loads and simulates in MuJoCo."""

import json
import os

import numpy as np
import pytest

from hdm_mj.cli import main
from hdm_mj.units import from_unit
from tests.study.conftest import DATA

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

SMALL = os.path.join(DATA, "decouple_6dof_small.toml")


@pytest.fixture(scope="module")
def small_study(tmp_path_factory):
    """The bundled study's scene and evaluator, cut down, run from an empty folder outside the
    checkout with a relative --out (the bundled study crashed at its last step there: the scene
    was compiled before its rubber files existed, and they were looked up in the working folder)."""
    cwd = os.getcwd()
    work = tmp_path_factory.mktemp("elsewhere")
    os.chdir(work)
    try:
        assert main(["study", SMALL, "--out", "out", "--scheduler", "serial", "--no-progress"]) == 0
    finally:
        os.chdir(cwd)
    return work / "out"


def test_best_design_files_are_all_in_the_manifest(small_study):
    """The manifest names the rubber files by their path in the folder, and check_folder finds
    every file it lists (it reported best_design_mounts/* missing: listed by bare names)."""
    from hdm_mj.record.outputs import check_folder

    files = json.loads((small_study / "manifest.json").read_text())["files"]
    assert {"best_design.xml", "best_design_mounts/m1.toml", "best_design_mounts/m2.toml",
            "best_design_mounts/m3.toml"} <= set(files)
    assert check_folder(small_study) == {"changed": [], "missing": [], "foreign": []}
    text = (small_study / "best_design.xml").read_text()
    assert 'value="best_design_mounts/m2.toml"' in text and str(small_study) not in text  # relocatable


def test_best_design_scene_loads_from_another_folder_and_carries_the_design(small_study, tmp_path, monkeypatch):
    """Loaded from a third folder, the scene carries the best design. Independent reference: the
    rigid model of the layout read back from the written scene (its rubber files and site
    orientations) gives the frequency the study reported for its best design; the rate in the
    written file is the one summary.json reports."""
    from hdm_mj.mj import load_scene
    from hdm_mj.study import load_study
    from hdm_mj.study.rigid import analyse
    from hdm_mj.study.scene_adapter import read_layout

    monkeypatch.chdir(tmp_path)
    summary = json.loads((small_study / "summary.json").read_text())
    best = summary["best"]
    assert best["from"] == "doe" and best["variables"]["m2.rate_z_N_per_mm"] != pytest.approx(140.0)
    study = load_study(SMALL)
    scene = load_scene(small_study / "best_design.xml")
    layout, _ = read_layout(scene, body=study.body, crank_axis=study.crank_axis, rate_at=study.hdm_rate)
    assert layout.mount("m2").rates[2] == pytest.approx(from_unit(best["variables"]["m2.rate_z_N_per_mm"], "N/mm"),
                                                        rel=1e-5)
    modes = analyse(layout)
    assert float(np.max(modes.freq_hz)) == pytest.approx(best["quantities"]["frequency_max_Hz"], rel=1e-4)


def test_best_design_scene_simulates_from_another_folder(small_study, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", str(small_study / "best_design.xml"), "--duration", "0.05", "--out", "sim",
                 "--no-rerun"]) == 0
    assert (tmp_path / "sim" / "mounts.csv").is_file()
    assert "Traceback" not in capsys.readouterr().err


def test_a_check_that_contradicts_the_rigid_model_is_said():
    """The bundled study's best design promised 92.2 % worst decoupling (rigid model, HDM at its
    17.4 Hz rate) where MuJoCo's check found 78.9 % at 7.45 Hz, and the summary printed both
    without a word; now a note names the mode and why. Agreement within the thresholds: no note."""
    import math

    from hdm_mj.record.study_results import check_disagreement

    quantities = [("decoupling_min_pct", "%"), ("tra_angle_deg", "deg")]
    check = {"tra_angle_deg": 5.7, "modes": [{"freq_Hz": 6.52, "decoupling_pct": 96.8},
                                             {"freq_Hz": 7.45, "decoupling_pct": 78.9}]}
    notes = check_disagreement(check, quantities, [0.9217, math.radians(4.98)], (17.4, 1e-4))
    assert len(notes) == 1 and "78.9 % (mode 2, 7.45 Hz)" in notes[0] and "92.2 %" in notes[0]
    assert "17.4 Hz, 0.1 mm" in notes[0]
    assert check_disagreement(check, quantities, [0.80, math.radians(5.0)], None) == []
    tra = check_disagreement(check, quantities, [0.80, math.radians(12.0)], None)
    assert len(tra) == 1 and "TRA 5.7 deg" in tra[0] and "12.0 deg" in tra[0] and "static rate" in tra[0]
