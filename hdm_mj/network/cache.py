"""Compiled kernels cached across processes.

numba can cache a compilation only for a function it finds in a source file. The compiled path
therefore writes each model's kernel module (its generated source with a header that imports the
laws and compiles them) to a file named by the hash of its text, imports it, and lets numba's
``cache=True`` store the machine code beside it. A later process that builds the same model writes
the same text, finds the file, and loads the machine code instead of compiling (about 3 s saved
per model and process).

The key covers everything the machine code depends on: the module text (equations, constants
written as literals, the header naming each law function) and the contents of the source files
the law functions and their helpers live in, so editing a law's module makes a new entry. numba
adds its own checks (its version, the CPU, the Python version) in its index files.

Beside the kernel modules the same directory holds two more kinds of entry, under the same rules:
``fits/`` the fitted quantities of laws (arrays, :func:`load_arrays` / :func:`store_arrays`, used by
:mod:`hdm_mj.mount.fitted`) and ``aot/`` ahead-of-time compiled extensions
(:mod:`hdm_mj.network.aot`). Each entry records the key it was written for and a SHA-256 of its
content; an entry that does not match either is removed and computed again, never used.

Location: ``$HDM_MJ_CACHE_DIR/kernels`` when that variable is set (``none`` or an empty value turns
the cache off), otherwise the user cache directory of the platform (``~/.cache/hdm-mj/kernels`` on
Linux, from ``platformdirs``). :func:`clear_cache` (``hdm-mj cache clear``) empties it; entries are
small (the source and a few hundred kB of machine code per model) and never used stale.

Safe under concurrent processes: a module file is created by writing a temporary file in the same
directory and hard-linking it into place, so no process ever sees a partial file and two that
write the same entry at once write the same bytes; numba writes its own files atomically.

The first run on a machine (the process that creates the cache directory) says so once on stderr
(:data:`FIRST_RUN_NOTE`): it is the run that compiles the kernels for this machine's CPU, tens of
seconds that later runs do not spend. Later runs, warm ones, say nothing.

A damaged cache never stops a run: a module file that is not the entry's text (truncated, other
bytes) is written again; numba's index and machine-code files of the kernels are read through
:func:`tolerate_damage`, which removes files numba cannot read and compiles anew, and reports a
cache it cannot write (a full disk) as a warning while the run goes on with the compiled kernel.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import inspect
import logging
import os
import sys
import tempfile
import threading
import types
import warnings
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["CACHE_ENV", "cache_dir", "cached_module", "entry_key", "load_entry", "source_files", "clear_cache",
           "cache_info", "CacheInfo", "ENTRY_PREFIX", "tolerate_damage", "FITS_DIR", "AOT_DIR", "load_arrays",
           "store_arrays", "package_stamp", "write_atomically", "FIRST_RUN_NOTE", "make_cache_dir", "first_run",
           "on_first_run"]

CACHE_ENV = "HDM_MJ_CACHE_DIR"
ENTRY_PREFIX = "hdm_mj_kernels_"
#: bump when the layout of an entry changes in a way its text does not show
FORMAT = "1"
#: subdirectories of the cache directory: fitted quantities of laws, ahead-of-time extensions
FITS_DIR, AOT_DIR = "fits", "aot"
_LOCK = threading.Lock()
log = logging.getLogger(__name__)
#: what the first run on a machine says, once (on stderr: stdout stays the command's output). The
#: time is the demo's with an empty cache on a 2-core machine (bench/startup.py, docs/performance.md)
FIRST_RUN_NOTE = ("hdm-mj: first run with this cache: compiling the numerical kernels for this machine's CPU into "
                  "{directory} (about 20-30 s in all for the demo, once; later runs load them)")
_NOTED = threading.Event()
_FIRST_RUN_HOOKS: list = []


def cache_dir() -> Path | None:
    """The directory of the kernel entries, or None when the cache is turned off."""
    root = os.environ.get(CACHE_ENV)
    if root is not None:
        if root.strip().lower() in ("", "none"):
            return None
        return Path(root).expanduser() / "kernels"
    import platformdirs

    return Path(platformdirs.user_cache_dir("hdm-mj", appauthor=False)) / "kernels"


def source_files(functions: Iterable) -> list[Path]:
    """Source files of ``functions`` and of every function or package module they call, recursively.

    A law that calls a helper (``interp_linear``) or a function of another module of its package
    depends on those files too: any edit there must change the cache key.
    """
    seen_fn: set[int] = set()
    files: dict[str, None] = {}
    todo = [getattr(f, "py_func", f) for f in functions]
    while todo:
        fn = todo.pop()
        if id(fn) in seen_fn or not isinstance(fn, types.FunctionType):
            continue
        seen_fn.add(id(fn))
        path = inspect.getsourcefile(fn)
        if path:
            files[path] = None
        top = (fn.__module__ or "").split(".")[0]
        for name in _names(fn.__code__):
            obj = fn.__globals__.get(name)
            obj = getattr(obj, "py_func", obj)
            if isinstance(obj, types.FunctionType):
                todo.append(obj)
            elif isinstance(obj, types.ModuleType) and obj.__name__.split(".")[0] == top and getattr(obj, "__file__", None):
                files[obj.__file__] = None
                todo += [v for v in vars(obj).values() if isinstance(v, types.FunctionType) and v.__module__ == obj.__name__]
    return [Path(p) for p in sorted(files)]


def _names(code: types.CodeType) -> Iterable[str]:
    yield from code.co_names
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            yield from _names(const)


def entry_key(text: str, dependencies: Iterable[Path]) -> str:
    """SHA-256 of the module text and the contents of the files it depends on."""
    h = hashlib.sha256(f"hdm_mj kernel cache format {FORMAT}\n".encode())
    h.update(text.encode())
    for path in dependencies:
        h.update(str(path).encode())
        h.update(Path(path).read_bytes())
    return h.hexdigest()


def make_cache_dir(folder: Path) -> None:
    """Create ``folder`` (the cache directory or one inside it); where this creates the cache
    directory itself, the process says :data:`FIRST_RUN_NOTE` (once per process)."""
    if folder.is_dir():
        return
    root = cache_dir()
    fresh = root is not None and not root.is_dir() and (folder == root or root in folder.parents)
    folder.mkdir(parents=True, exist_ok=True)
    if fresh and not _NOTED.is_set():
        _NOTED.set()
        print(FIRST_RUN_NOTE.format(directory=root), file=sys.stderr, flush=True)
        for hook in list(_FIRST_RUN_HOOKS):
            try:
                hook()
            except Exception as exc:  # a head start, never a reason to fail the run
                log.debug("first-run hook %r failed: %s", hook, exc)


def on_first_run(hook) -> None:
    """Call ``hook()`` (no arguments) when this process creates the cache directory, right after
    :data:`FIRST_RUN_NOTE`: a layer above (the rig) starts compiling what it will need then. Called
    at once if that happened already."""
    _FIRST_RUN_HOOKS.append(hook)
    if _NOTED.is_set():
        hook()


def first_run() -> bool:
    """True in the process that created the cache directory (the one that said :data:`FIRST_RUN_NOTE`):
    it compiles every kernel it uses, so it may start compiling those it will need next in another
    process (``hdm_mj.rig.engine``)."""
    return _NOTED.is_set()


def cached_module(text: str, *, functions: Iterable = ()) -> types.ModuleType | None:
    """Import the module ``text`` from the cache (None when the cache is off).

    For code that compiles with ``numba.njit(cache=True)`` around compiled kernels (import them from
    ``Kernels.module``): ``functions`` are the Python functions the text imports, whose source files
    belong in the key. Raises OSError when the cache directory cannot be written.
    """
    directory = cache_dir()
    if directory is None:
        return None
    return load_entry(text, entry_key(text, source_files(functions)), directory)


def load_entry(text: str, key: str, directory: Path) -> types.ModuleType:
    """Import the entry ``key`` (writing ``text`` there first if it is missing or not ``text``)."""
    name = ENTRY_PREFIX + key[:24]
    with _LOCK:
        if name in sys.modules:
            return sys.modules[name]
        make_cache_dir(directory)
        path = directory / f"{name}.py"
        if not path.exists() or path.read_bytes() != text.encode("utf-8"):  # bytes: a damaged file may not decode
            _write_atomically(path, text)
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module  # numba rebuilds a cached function's environment from it by name
        try:
            spec.loader.exec_module(module)
        except BaseException:
            del sys.modules[name]
            raise
        return module


def package_stamp(name: str) -> str:
    """What identifies the installed version of package ``name``, found without importing it: the
    SHA-256 of its version module (``version.py`` or ``_version.py``, which hold the full version
    and build), ``absent`` when it is not installed. importlib.metadata would cost 60 ms."""
    spec = importlib.util.find_spec(name)
    if spec is None or not spec.submodule_search_locations:
        return f"{name} absent"
    root = Path(next(iter(spec.submodule_search_locations)))
    for candidate in ("version.py", "_version.py", "__init__.py"):
        path = root / candidate
        if path.is_file():
            return f"{name} {hashlib.sha256(path.read_bytes()).hexdigest()}"
    return f"{name} at {root}"


def _array_digest(arrays: dict) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name} {a.dtype.str} {a.shape}\n".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def load_arrays(path: Path, key: str) -> dict[str, np.ndarray] | None:
    """The arrays :func:`store_arrays` wrote to ``path`` for ``key``; None when there is no such
    entry. A file that cannot be read, was written for another key or whose content does not match
    its digest is removed (and None returned): the caller computes the values again."""
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except OSError:  # none there, or no directory to hold it
        return None
    except Exception as exc:  # a damaged zip raises many types
        _discard(path, f"unreadable ({type(exc).__name__}: {exc})")
        return None
    stored_key, digest = data.pop("__key__", None), data.pop("__digest__", None)
    if stored_key is None or digest is None or str(stored_key) != key or str(digest) != _array_digest(data):
        _discard(path, "not the entry of its key")
        return None
    return data


def _discard(path: Path, why: str) -> None:
    log.debug("cache entry %s %s: removed", path, why)
    try:
        path.unlink(missing_ok=True)
    except OSError:
        pass


def store_arrays(path: Path, key: str, arrays: dict[str, np.ndarray]) -> None:
    """Write ``arrays`` as the entry of ``key`` (atomically: a reader sees the old file, none, or
    the whole new one). Raises OSError when the directory cannot be written."""
    make_cache_dir(path.parent)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, __key__=np.array(key), __digest__=np.array(_array_digest(arrays)), **arrays)
            fh.flush()
            os.fsync(fh.fileno())
        _share(tmp)
        os.replace(tmp, path)  # two writers of one key write the same values: either file is right
        tmp = None
    finally:
        if tmp is not None:
            os.unlink(tmp)


def _share(path) -> None:
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o644 & ~umask)  # mkstemp makes 0600: a cache shared by a team or CI must be readable


def write_atomically(path: Path, data: bytes) -> None:
    """Put ``data`` at ``path`` through a temporary file in its directory (readers never see a part)."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        _share(tmp)
        os.replace(tmp, path)
        tmp = None
    finally:
        if tmp is not None:
            os.unlink(tmp)


def _write_atomically(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=".tmp")
    _share(tmp)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:  # Python reads the module as UTF-8
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        try:
            os.link(tmp, path)  # fails if another process got there first: its bytes are the same
        except FileExistsError:
            if path.read_bytes() != text.encode("utf-8"):  # a damaged entry (the key says what it must hold)
                os.replace(tmp, path)
                tmp = None
        except OSError:  # a file system without hard links
            os.replace(tmp, path)
            tmp = None
    finally:
        if tmp is not None:
            os.unlink(tmp)


def tolerate_damage(dispatcher):
    """Give a ``numba.njit(cache=True)`` dispatcher an on-disk cache that cannot break a run.

    numba reads its index and machine-code files with ``pickle`` and lets any error through, so a
    truncated or overwritten file would stop every later run with an ``UnpicklingError``; and a
    file it cannot store (a full disk) would stop the run that compiled the kernel. Through this
    cache an unreadable file is removed (with a warning) and the kernel compiled anew, and a failed
    store is a warning: the run goes on with the kernel it compiled.
    """
    from numba.core.caching import FunctionCache

    if isinstance(getattr(dispatcher, "_cache", None), FunctionCache):
        dispatcher._cache = _tolerant_cache_class()(dispatcher.py_func)
    return dispatcher


@functools.cache
def _tolerant_cache_class():
    # made on first use: this module is imported by commands that never compile (hdm-mj cache),
    # which should not pay for importing numba
    from numba.core.caching import FunctionCache

    class TolerantFunctionCache(FunctionCache):
        def __init__(self, py_func):
            super().__init__(py_func)
            self._label = f"{py_func.__module__}.{py_func.__qualname__}"

        def load_overload(self, sig, target_context):
            try:
                return super().load_overload(sig, target_context)
            except Exception as exc:  # pickle's errors on a damaged file are of many types
                removed = _remove_numba_files(self)
                warnings.warn(f"kernel cache: numba's files of {self._label} could not be read "
                              f"({type(exc).__name__}: {exc}); removed {removed} file(s), compiling anew",
                              RuntimeWarning, stacklevel=2)
                return None

        def save_overload(self, sig, data):
            try:
                super().save_overload(sig, data)
            except Exception as exc:
                warnings.warn(f"kernel cache: the machine code of {self._label} could not be stored in "
                              f"{self.cache_path} ({type(exc).__name__}: {exc}); this run goes on with it, "
                              f"later runs compile it again", RuntimeWarning, stacklevel=2)

    return TolerantFunctionCache


def _remove_numba_files(function_cache) -> int:
    """Delete the index and data files of one cached function (numba names them after ``filename_base``)."""
    base = function_cache._impl.filename_base
    removed = 0
    for p in Path(function_cache.cache_path).glob(f"{base}.*"):
        if p.suffix in (".nbi", ".nbc"):
            p.unlink(missing_ok=True)
            removed += 1
    return removed


@dataclass(frozen=True)
class CacheInfo:
    """Where the cache is, how many models, fitted law quantities and ahead-of-time extensions it
    holds, and their size on disk."""

    directory: Path | None
    entries: int
    files: int
    bytes: int
    fits: int = 0
    extensions: int = 0

    def __str__(self) -> str:
        if self.directory is None:
            return f"kernel cache: off ({CACHE_ENV} is 'none')"
        return (f"kernel cache: {self.directory}\n  {self.entries} model(s), {self.fits} fitted law(s), "
                f"{self.extensions} ahead-of-time extension(s), {self.files} file(s), {self.bytes / 1e6:.1f} MB")


def _entry_files(directory: Path) -> list[Path]:
    if not directory.is_dir():
        return []
    found = [p for p in directory.glob(f"{ENTRY_PREFIX}*.py")]
    found += [p for p in directory.glob(f".{ENTRY_PREFIX}*.tmp")]
    pycache = directory / "__pycache__"
    if pycache.is_dir():
        found += [p for p in pycache.iterdir() if p.name.startswith(ENTRY_PREFIX)]
    for sub in (FITS_DIR, AOT_DIR):  # everything in them is ours (entries, digests, build folders)
        if (directory / sub).is_dir():
            found += [p for p in (directory / sub).rglob("*") if not p.is_dir()]
    return found


def cache_info(directory: Path | None = None) -> CacheInfo:
    directory = cache_dir() if directory is None else directory
    if directory is None:
        return CacheInfo(None, 0, 0, 0)
    files = _entry_files(directory)
    entries = sum(p.suffix == ".py" and p.parent == directory for p in files)
    fits = sum(p.suffix == ".npz" and p.parent == directory / FITS_DIR for p in files)
    extensions = sum(p.name.endswith(".sha256") and p.parent == directory / AOT_DIR for p in files)
    return CacheInfo(directory, entries, len(files), sum(p.stat().st_size for p in files if p.exists()), fits,
                     extensions)


def clear_cache(directory: Path | None = None) -> CacheInfo:
    """Delete every entry (kernel sources and numba's files, fitted quantities, ahead-of-time
    extensions); returns what was there."""
    info = cache_info(directory)
    if info.directory is not None:
        for p in _entry_files(info.directory):
            p.unlink(missing_ok=True)
        for sub in (AOT_DIR, FITS_DIR):  # the emptied build folders
            for d in sorted((info.directory / sub).glob("**/"), key=lambda d: -len(d.parts)):
                try:
                    d.rmdir()
                except OSError:
                    pass
        for d in (info.directory / "__pycache__", info.directory):  # emptied: the next run is a first run
            try:  # again (it compiles everything, and says so); a folder with files of others stays
                d.rmdir()
            except OSError:
                pass
    return info
