import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(__file__)))
SCENES = os.path.join(ROOT, "scenes")
DATA = os.path.join(ROOT, "tests", "data")


@pytest.fixture(scope="session")
def rig_scene():
    from hdm_mj.mj import load_scene

    return load_scene(os.path.join(SCENES, "rig.xml"))


@pytest.fixture(scope="session")
def quarter_scene():
    from hdm_mj.mj import load_scene

    return load_scene(os.path.join(SCENES, "quarter_powertrain.xml"))


@pytest.fixture(scope="session")
def idle_scene():
    from hdm_mj.mj import load_scene

    return load_scene(os.path.join(SCENES, "powertrain_idle.xml"), excitation="idle")


@pytest.fixture
def lumped_scene_path():
    return os.path.join(DATA, "quarter_lumped.xml")
