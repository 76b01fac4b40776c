import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

HERE = os.path.dirname(__file__)
ROOT = os.path.dirname(HERE)
SCENES = os.path.join(ROOT, "scenes")
DATA = os.path.join(HERE, "data")


@pytest.fixture(scope="session")
def lumped_path():
    return os.path.join(HERE, "data", "lumped_notes.toml")


@pytest.fixture(scope="session")
def lumped_model(lumped_path):
    from hdm_mj.mount import load_model

    return load_model(lumped_path)


@pytest.fixture(scope="session")
def wang():
    from hdm_mj.mount import load_model

    return load_model("wang2005")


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
