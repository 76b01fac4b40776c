"""Paths shared by the MuJoCo tests (the scene fixtures live in tests/conftest.py)."""

from tests.conftest import DATA, ROOT, SCENES  # noqa: F401
