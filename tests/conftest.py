import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

HERE = os.path.dirname(__file__)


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
