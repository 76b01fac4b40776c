"""The files a user runs: bundled scenes, MJCF parts, example mounts, studies and measured data.

In the repository they live at the top level (``scenes/``, ``mjcf/``, ``examples/data/``); the
wheel carries them as ``hdm_mj/_resources/`` with the same layout below it (pyproject.toml maps
the folders into the package), so a scene's ``<include file="../mjcf/...">`` and its relative mount
paths resolve the same in both places. Every command that takes a scene or a study takes a path,
or the name of a bundled one (``powertrain_idle``, ``decouple_6dof``): :func:`scene_path` and
:func:`study_path` are the one place that decides which.
"""

from __future__ import annotations

import os
import shutil
from importlib import resources
from pathlib import Path

from .errors import OutputError, ParameterError

__all__ = ["resource_root", "bundled_scenes", "bundled_studies", "scene_path", "study_path", "copy_examples",
           "is_installed_resource", "EXAMPLE_FOLDERS"]

#: the folders a user edits, relative to the resource root (and to the copy ``hdm-mj examples`` makes)
EXAMPLE_FOLDERS = ("scenes", "mjcf", "examples/data")
_STUDIES = "scenes/studies"


def resource_root() -> Path:
    """The folder holding ``scenes/``, ``mjcf/`` and ``examples/data/``: the installed package's
    ``_resources`` or, run from a source checkout (editable install, ``PYTHONPATH``), the checkout."""
    installed = Path(str(resources.files("hdm_mj"))) / "_resources"
    if (installed / "scenes").is_dir():
        return installed
    checkout = Path(__file__).resolve().parents[1]
    if (checkout / "scenes").is_dir() and (checkout / "mjcf").is_dir():
        return checkout
    raise ParameterError(f"the bundled scenes are missing: neither {installed} nor {checkout / 'scenes'} exists "
                         f"(a broken installation: reinstall hdm-mj)")


def _names(folder: Path, suffix: str) -> list[str]:
    return sorted(p.stem for p in folder.glob(f"*{suffix}") if p.is_file()) if folder.is_dir() else []


def bundled_scenes() -> list[str]:
    """The bundled scenes' names (``hdm-mj simulate NAME``)."""
    return _names(resource_root() / "scenes", ".xml")


def bundled_studies() -> list[str]:
    """The bundled studies' names (``hdm-mj study NAME``)."""
    return _names(resource_root() / _STUDIES, ".toml")


def _resolve(spec, kind: str, folder: str, suffix: str, names: list[str], error: type[Exception]) -> Path:
    if isinstance(spec, bool) or not isinstance(spec, (str, os.PathLike)):
        raise error(f"{kind} = {spec!r}: expected a file path or a bundled {kind}'s name "
                    f"(bundled: {', '.join(names)})")
    path = Path(spec)
    if path.exists():
        return path
    text = os.fspath(spec)
    name = text[:-len(suffix)] if text.endswith(suffix) else text
    if "/" not in text and os.sep not in text and name in names:  # a bare name: the bundled file
        return resource_root() / folder / f"{name}{suffix}"
    raise error(f"{kind} '{text}': no such file, and not a bundled {kind} (bundled: {', '.join(names)}; "
                f"`hdm-mj examples DIR` copies them to edit)")


def scene_path(spec, *, error: type[Exception] = ParameterError) -> Path:
    """The scene file ``spec`` names: an existing path as given, else a bundled scene's name
    (``powertrain_idle`` or ``powertrain_idle.xml``); otherwise ``error`` naming the bundled scenes."""
    return _resolve(spec, "scene", "scenes", ".xml", bundled_scenes(), error)


def study_path(spec, *, error: type[Exception] = ParameterError) -> Path:
    """The study file ``spec`` names: an existing path as given, else a bundled study's name
    (``decouple_6dof``); otherwise ``error`` naming the bundled studies."""
    return _resolve(spec, "study", _STUDIES, ".toml", bundled_studies(), error)


def is_installed_resource(path) -> bool:
    """Whether ``path`` is one of the installed package's own files (an edit there would change the
    installation, and be lost on reinstall); a source checkout's ``scenes/`` is the user's to edit."""
    installed = Path(str(resources.files("hdm_mj"))).resolve() / "_resources"
    return Path(path).resolve().is_relative_to(installed)


def _example_files(root: Path) -> list[Path]:
    """The files to copy, relative to ``root``: the example folders without caches or editor leftovers."""
    out = []
    for folder in EXAMPLE_FOLDERS:
        for p in sorted((root / folder).rglob("*")):
            if p.is_file() and "__pycache__" not in p.parts and p.name != "__init__.py" and p.suffix != ".pyc":
                out.append(p.relative_to(root))
    return out


def copy_examples(dest, *, force: bool = False) -> list[Path]:
    """Copy the bundled scenes, MJCF parts, mounts, studies and example data into ``dest``, in the
    layout they have in the repository (so includes and relative mount paths keep working there).

    Parameters
    ----------
    dest
        The folder to create or fill.
    force
        Write into a folder that is not empty (files of the same name are overwritten).

    Returns
    -------
    list of Path
        The files written.
    """
    dest = Path(dest)
    if dest.exists() and not dest.is_dir():
        raise OutputError(f"examples folder '{dest}' is a file, not a folder")
    if dest.is_dir() and any(dest.iterdir()) and not force:
        raise OutputError(f"examples folder '{dest}' is not empty; choose a new or empty folder, or pass --force to "
                          f"write into it (files of the same name are overwritten)")
    root = resource_root()
    files = _example_files(root)
    created = not dest.exists()
    written = []
    try:
        for rel in files:
            target = dest / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(root / rel, target)
            written.append(target)
    except OSError as exc:
        if created:  # no half-filled folder left behind
            shutil.rmtree(dest, ignore_errors=True)
        raise OutputError(f"examples folder: cannot write '{exc.filename or dest}' ({exc.strerror or exc})") from None
    return written
