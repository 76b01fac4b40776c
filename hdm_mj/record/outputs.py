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
(:func:`check_folder` does it for any folder later). Stale is every file the folder holds that this
run did not write, whether an earlier manifest names it or not: a run killed before its manifest
leaves files no manifest lists, and the next run names them.

One run at a time per folder: :class:`OutputFolder` holds an exclusive ``flock`` on
``.hdm-mj.lock`` in the folder from its check to its manifest, so a second run into a folder in use
is refused at once, naming the run that holds it. The kernel drops the lock when its process ends,
however it ends, so a killed run leaves no stuck lock (the file it leaves is taken over by the next run).

Paths are checked against the file system's limits up front (:func:`check_output_path`): a file is
first written under a longer temporary name, which would otherwise be what fails, after the computing.
"""

from __future__ import annotations

import atexit
import datetime as _dt
import errno
import gc
import hashlib
import json
import os
import socket
import tempfile
import weakref
from pathlib import Path

try:
    import fcntl
except ImportError:  # not a POSIX system: folders are not locked
    fcntl = None

from ..errors import OutputError
from ..textfiles import TEMPORARY_NAME, atomic_write, temporary_path
from .metadata import new_run_id, package_versions

__all__ = ["OutputFolder", "atomic_write", "temporary_path", "check_folder", "MANIFEST", "LOCK", "remove_stale_temporaries",
           "check_output_path", "LONGEST_FILE_NAME"]

MANIFEST = "manifest.json"
#: the lock file of a folder in use (held by flock; removed when the run finishes)
LOCK = ".hdm-mj.lock"
_TEMP = TEMPORARY_NAME
#: the longest name (bytes) of a file a command writes into its output folder, reserved when the
#: folder's path is checked against the file system's path limit
LONGEST_FILE_NAME = 64
#: what a temporary adds to a file's name (``.NAME.PID.XXXXXXXX.tmp``: dots, a pid of up to 7
#: digits, mkstemp's 8 characters, the suffix)
TEMPORARY_EXTRA = len(".." + "1234567" + "." + "x" * 8 + ".tmp")
#: folders this process holds locked: (device, inode) -> the OutputFolder holding it
_HELD: "weakref.WeakValueDictionary[tuple[int, int], OutputFolder]" = weakref.WeakValueDictionary()


def _limits(path: Path) -> tuple[int, int]:
    """(NAME_MAX, PATH_MAX) of the file system ``path`` is (or will be) on: its nearest existing folder's."""
    def exists(q: Path) -> bool:
        try:
            return q.exists()
        except OSError:  # a name too long for the file system
            return False

    probe = path
    while not exists(probe) and probe != probe.parent:
        probe = probe.parent
    try:
        return os.pathconf(probe, "PC_NAME_MAX"), os.pathconf(probe, "PC_PATH_MAX")
    except (OSError, ValueError):
        return 255, 4096


def _shown(path: Path) -> str:
    """A path for a message: whole, or its start and end where it is too long to read."""
    text = str(path)
    return repr(text) if len(text) <= 160 else repr(f"{text[:70]}...{text[-70:]}")


def check_output_path(path, *, option: str, folder: bool = False) -> Path:
    """Refuse (:class:`OutputError`, naming the path) an output path whose file, or whose temporary,
    would exceed the file system's name or path length; ``folder``: the path is a folder a run
    writes files of up to :data:`LONGEST_FILE_NAME` bytes into."""
    path = Path(path)
    name_max, path_max = _limits(path.absolute())
    where = f"{option} {_shown(path)}"
    for part in path.absolute().parts[1:]:
        if len(part.encode()) > name_max:
            raise OutputError(f"{where}: the name {part[:24]!r}... is {len(part.encode())} bytes, more than this file "
                              f"system's {name_max}: give a shorter name")
    if not folder and len(path.name.encode()) + TEMPORARY_EXTRA > name_max:
        raise OutputError(f"{where}: the file name is {len(path.name.encode())} bytes; it is written first under a "
                          f"temporary name {TEMPORARY_EXTRA} bytes longer (.NAME.PID.XXXXXXXX.tmp), more than this file "
                          f"system's {name_max}: give a name of at most {name_max - TEMPORARY_EXTRA} bytes")
    longest = len(str(path.absolute()).encode()) + TEMPORARY_EXTRA + (1 + LONGEST_FILE_NAME if folder else 0)
    if longest >= path_max:
        what = f"its files' temporaries (names up to {LONGEST_FILE_NAME} bytes)" if folder else "its temporary"
        raise OutputError(f"{where}: the path is {len(str(path.absolute()).encode())} bytes; with {what} it reaches "
                          f"{longest}, more than this file system's limit of {path_max - 1}: give a shorter path")
    return path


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
        self._option = option
        self.run_id = new_run_id()
        self.files: list[Path] = []
        self._lock = None
        self._where = where = f"{option} {_shown(self.path)}"
        check_output_path(self.path, option=option, folder=True)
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
        self._take_lock()
        remove_stale_temporaries(self.path)
        self._previous = _read_manifest(self.path)

    # -- one run at a time ------------------------------------------------------------------------
    def _take_lock(self) -> None:
        """Hold ``LOCK`` exclusively, or refuse naming the run that holds it."""
        if fcntl is None:
            return
        lock = self.path / LOCK
        for _ in range(20):  # the holder may remove the file between our open and our flock: open it again
            try:
                fh = open(lock, "a+", encoding="utf-8")
            except OSError as exc:
                raise OutputError(f"{self._where}: cannot open its lock file {LOCK} ({exc.strerror or exc}); if no "
                                  f"hdm-mj run is writing into the folder, remove that file") from None
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                fh.close()
                if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    raise OutputError(f"{self._where}: cannot lock the folder ({exc.strerror or exc})") from None
                if self._abandoned_here():
                    continue
                raise OutputError(f"{self._where}: another hdm-mj run is writing into this folder ({self._holder(lock)}); "
                                  "wait for it to finish, or give another folder") from None
            try:
                same = os.fstat(fh.fileno()).st_ino == os.stat(lock).st_ino
            except FileNotFoundError:
                same = False
            if not same:
                fh.close()
                continue
            fh.seek(0)
            fh.truncate()
            fh.write(json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "run_id": self.run_id,
                                 "command": self.command,
                                 "since": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")}) + "\n")
            fh.flush()
            self._lock = fh
            st = os.stat(self.path)
            _HELD[(st.st_dev, st.st_ino)] = self
            return
        raise OutputError(f"{self._where}: cannot lock the folder (its lock file keeps being replaced)")

    def _abandoned_here(self) -> bool:
        """Whether the lock is held by an OutputFolder of this process that nothing refers to any
        more (a run that failed before its manifest, not yet collected): collect it, and try again."""
        st = os.stat(self.path)
        if _HELD.get((st.st_dev, st.st_ino)) is None:
            return False
        gc.collect()
        return _HELD.get((st.st_dev, st.st_ino)) is None

    @staticmethod
    def _holder(lock: Path) -> str:
        try:
            info = json.loads(lock.read_text(encoding="utf-8"))
            return f"pid {info['pid']} on {info['host']} since {info['since']}: {info['command']}"
        except (OSError, ValueError, KeyError, TypeError):
            return f"its lock {LOCK} is held"

    def release(self) -> None:
        """Give the folder up (done by :meth:`finish`; a run that fails gives it up when it is
        collected or its process ends)."""
        fh, self._lock = self._lock, None
        if fh is None:
            return
        try:
            os.unlink(self.path / LOCK)  # while still held: a run waiting on it reopens the new file
        except OSError:
            pass
        fh.close()

    def __del__(self):
        # a run that failed leaves no lock file behind (a killed one leaves an unheld one, ignored)
        if getattr(self, "_lock", None) is not None:
            self.release()

    # -- the files of the run ---------------------------------------------------------------------
    def file(self, name: str) -> Path:
        """The path of a file this run writes (registered for the manifest)."""
        p = self.path / name
        check_output_path(p, option=self._option + " folder's file")
        if p not in self.files:
            self.files.append(p)
        return p

    def _present(self, entries) -> set[str]:
        """Files the folder holds (top level, and the subfolders this or the earlier run wrote
        into), as names relative to it, less the manifest, the lock and live temporaries."""
        folders = {self.path} | {(self.path / n).parent for n in entries}
        folders |= {(self.path / n).parent for n in (self._previous or {}).get("files", {})}
        found = set()
        for d in folders:
            if not d.is_dir() or self.path not in (d, *d.parents):
                continue
            for q in d.iterdir():
                if q.is_file() and q.name not in (MANIFEST, LOCK) and not _TEMP.match(q.name):
                    found.add(q.relative_to(self.path).as_posix())
        return found

    def finish(self, *, extra: dict | None = None) -> list[str]:
        """Write the manifest and give the folder up; return the names of the files the folder holds
        that this run did not write (an earlier run's, a killed run's, anyone's)."""
        entries = {}
        for p in self.files:
            if p.is_file():
                entries[p.relative_to(self.path).as_posix()] = {"bytes": p.stat().st_size, "sha256": _sha256(p)}
        stale = sorted(self._present(entries) - set(entries))
        manifest = {
            "run_id": self.run_id,
            "command": self.command,
            "written": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "versions": package_versions(),
            "files": entries,
            "stale_files": stale,
            **(extra or {}),
        }
        try:
            with atomic_write(self.path / MANIFEST) as fh:
                json.dump(manifest, fh, indent=2)
                fh.write("\n")
        finally:
            self.release()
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
                     if p.is_file() and p.name not in (MANIFEST, LOCK) and p.name not in files and not _TEMP.match(p.name))
    return {"changed": changed, "missing": missing, "foreign": foreign}


@atexit.register
def _release_all() -> None:
    for folder in list(_HELD.values()):
        folder.release()
