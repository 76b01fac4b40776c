"""Output folders: checked before any computing, one manifest per run, no stale temporaries.

Every file hdm-mj writes goes through :func:`atomic_write` (a temporary file beside the target,
moved into place only on success), so a killed run leaves no partial result under a result's name.
A temporary carries the writing process's id; :class:`OutputFolder` removes those whose process is
gone (a run killed by SIGKILL cannot clean up after itself).

:class:`OutputFolder` is made before a command computes anything, so a folder that is a file or
cannot be written is reported at once. When the run has written its files it writes
``manifest.json``: run id, command, package versions, time, and each file of this run with its size
and SHA-256. Files in the folder that an earlier run's manifest lists but this run did not rewrite
are named in the manifest (``stale_files``) and returned, so a mixed set is detectable
(:func:`check_folder` does it for any folder later).
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import os
import tempfile
from pathlib import Path

from ..errors import OutputError
from ..textfiles import TEMPORARY_NAME, atomic_write, temporary_path
from .metadata import new_run_id, package_versions

__all__ = ["OutputFolder", "atomic_write", "temporary_path", "check_folder", "MANIFEST", "remove_stale_temporaries"]

MANIFEST = "manifest.json"
_TEMP = TEMPORARY_NAME


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_temporaries(folder) -> list[Path]:
    """Delete temporaries left in ``folder`` by hdm-mj processes that no longer run."""
    removed = []
    folder = Path(folder)
    if not folder.is_dir():
        return removed
    for p in folder.iterdir():
        m = _TEMP.match(p.name)
        if m and p.is_file() and not _alive(int(m["pid"])):
            try:
                p.unlink()
                removed.append(p)
            except OSError:
                pass
    return removed


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _read_manifest(folder: Path) -> dict | None:
    """The folder's manifest, or None when there is none or it is not one of ours (another tool's
    manifest.json, a damaged or hand-edited file): only its ``files`` entries with a SHA-256 and
    its ``stale_files`` names are used."""
    try:
        doc = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(doc, dict) or not isinstance(doc.get("files"), dict):
        return None
    files = {n: e for n, e in doc["files"].items() if isinstance(e, dict) and isinstance(e.get("sha256"), str)}
    stale = doc.get("stale_files")
    stale = [n for n in stale if isinstance(n, str)] if isinstance(stale, list) else []
    return {**doc, "files": files, "stale_files": stale}


class OutputFolder:
    """The folder a command writes into, checked up front; collects the files of this run.

    Parameters
    ----------
    path : folder to write into (created if missing)
    command : the command line or job that writes it, recorded in the manifest
    option : how the user named the folder (for messages), e.g. ``"--out"``
    """

    def __init__(self, path, *, command: str, option: str = "--out"):
        self.path = Path(path)
        self.command = command
        self.run_id = new_run_id()
        self.files: list[Path] = []
        where = f"{option} {str(path)!r}"
        if self.path.exists() and not self.path.is_dir():
            raise OutputError(f"{where}: is a file, expected a folder (give a folder name, or remove the file)")
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputError(f"{where}: cannot create the folder ({exc.strerror or exc})") from None
        try:
            fd, probe = tempfile.mkstemp(prefix=f".probe.{os.getpid()}.", suffix=".tmp", dir=self.path)
            os.close(fd)
            os.unlink(probe)
        except OSError as exc:
            raise OutputError(f"{where}: cannot write into the folder ({exc.strerror or exc})") from None
        remove_stale_temporaries(self.path)
        self._previous = _read_manifest(self.path)

    def file(self, name: str) -> Path:
        """The path of a file this run writes (registered for the manifest)."""
        p = self.path / name
        if p not in self.files:
            self.files.append(p)
        return p

    def finish(self, *, extra: dict | None = None) -> list[str]:
        """Write the manifest; return the names of files left from an earlier run (not rewritten)."""
        entries = {}
        for p in self.files:
            if p.is_file():
                entries[p.relative_to(self.path).as_posix()] = {"bytes": p.stat().st_size, "sha256": _sha256(p)}
        previous = set((self._previous or {}).get("files", {})) | set((self._previous or {}).get("stale_files", []))
        stale = sorted(n for n in previous - set(entries) if (self.path / n).exists())
        manifest = {
            "run_id": self.run_id,
            "command": self.command,
            "written": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "versions": package_versions(),
            "files": entries,
            "stale_files": stale,
            **(extra or {}),
        }
        with atomic_write(self.path / MANIFEST) as fh:
            json.dump(manifest, fh, indent=2)
            fh.write("\n")
        return stale


def check_folder(folder) -> dict[str, list[str]]:
    """Compare a folder with its manifest: files changed since, missing, or not of that run.

    Returns ``{"changed": [...], "missing": [...], "foreign": [...]}`` (names); ``foreign`` lists
    files an earlier run left (``stale_files``) and files no manifest names.
    """
    folder = Path(folder)
    man = _read_manifest(folder)
    if man is None:
        raise OutputError(f"{folder}: no readable {MANIFEST}; not an hdm-mj output folder, or written before manifests")
    files = man.get("files", {})
    changed = [n for n, e in files.items() if (folder / n).is_file() and _sha256(folder / n) != e["sha256"]]
    missing = [n for n in files if not (folder / n).is_file()]
    foreign = sorted(p.name for p in folder.iterdir()
                     if p.is_file() and p.name != MANIFEST and p.name not in files and not _TEMP.match(p.name))
    return {"changed": changed, "missing": missing, "foreign": foreign}
