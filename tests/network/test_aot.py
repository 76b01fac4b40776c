"""Ahead-of-time extensions in the kernel cache: built once, imported by another process without
numba, a damaged file never imported, no C compiler a silent fallback remembered, off by switch."""

import json
import os
import subprocess
import sys
import sysconfig
import textwrap
from pathlib import Path

import numba
import numpy as np
import pytest

from hdm_mj.network import aot
from hdm_mj.network.cache import AOT_DIR, CACHE_ENV, cache_info, clear_cache

REPO = Path(__file__).resolve().parents[2]
SIGNATURE = "f8(f8[::1], f8)"


@numba.njit
def _weight(v, k):
    return k * v * v


@numba.njit
def weighted_sum(x, k):
    """A function calling another njit function: both end up in the extension."""
    s = 0.0
    for v in x:
        s += _weight(v, k)
    return s


KEY = aot.extension_key("weighted_sum test module\n", [Path(__file__)])


def _key(tmp_path: Path) -> str:
    """A key of its own per test: a process imports an extension once, and never unloads it (an
    extension module cannot be unloaded safely), so each test builds and imports a module of its own."""
    return aot.extension_key(f"weighted_sum test module {tmp_path}\n", [Path(__file__)])

LOADER = textwrap.dedent("""
    import json, sys
    import numpy as np
    from hdm_mj.network import aot
    ext = aot.load_extension(sys.argv[1])
    value = None if ext is None else ext.weighted_sum(np.array([1.0, 2.0, 3.0]), 0.5)
    print(json.dumps({"value": value, "numba": "numba" in sys.modules, "llvmlite": "llvmlite" in sys.modules}))
""")


def _load_elsewhere(cache: Path, key: str) -> dict:
    env = dict(os.environ, **{CACHE_ENV: str(cache)}, PYTHONPATH=str(REPO))
    out = subprocess.run([sys.executable, "-c", LOADER, key], cwd=REPO, env=env, capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


@pytest.fixture
def built(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    monkeypatch.delenv(aot.AOT_ENV, raising=False)
    key = _key(tmp_path)
    ext = aot.build_extension(key, {"weighted_sum": (weighted_sum.py_func, SIGNATURE)})
    if ext is None:
        pytest.skip(f"no ahead-of-time extension can be built here: {aot.build_failure(key)}")
    return tmp_path, ext, key


def test_an_extension_built_here_is_imported_by_another_process_without_numba(built):
    """Reference: the JIT compilation of the same function, bit for bit."""
    cache, ext, key = built
    x = np.array([1.0, 2.0, 3.0])
    assert ext.weighted_sum(x, 0.5) == weighted_sum(x, 0.5) == 7.0
    there = _load_elsewhere(cache, key)
    assert there == {"value": 7.0, "numba": False, "llvmlite": False}
    info = cache_info()
    assert info.extensions == 1 and "1 ahead-of-time extension(s)" in str(info)
    assert not [p for p in (cache / "kernels" / AOT_DIR).iterdir() if p.name.startswith(".")]  # no build folder left


BUILDER = textwrap.dedent("""
    import json, sys
    import numpy as np
    from tests.network.test_aot import SIGNATURE, weighted_sum
    from hdm_mj.network import aot
    ext = aot.build_extension(sys.argv[1], {"weighted_sum": (weighted_sum.py_func, SIGNATURE)})
    print(json.dumps({"value": None if ext is None else ext.weighted_sum(np.array([1.0, 2.0, 3.0]), 0.5),
                      "failure": aot.build_failure(sys.argv[1])}))
""")


def test_two_processes_building_the_same_extension_at_once(tmp_path):
    """Both get a working extension; one extension and its digest are left, no build folder."""
    key = _key(tmp_path)
    env = dict(os.environ, **{CACHE_ENV: str(tmp_path)}, PYTHONPATH=str(REPO))
    env.pop(aot.AOT_ENV, None)
    procs = [subprocess.Popen([sys.executable, "-c", BUILDER, key], cwd=REPO, env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(2)]
    results = []
    for proc in procs:
        out, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err
        results.append(json.loads(out))
    if all(r["value"] is None for r in results):
        pytest.skip(f"no ahead-of-time extension can be built here: {results[0]['failure']}")
    assert [r["value"] for r in results] == [7.0, 7.0]
    left = sorted(p.name for p in (tmp_path / "kernels" / AOT_DIR).iterdir())
    suffix = sysconfig.get_config_var("EXT_SUFFIX")
    assert len(left) == 2 and {n.endswith(suffix) for n in left} == {True, False} and left[1].endswith(".sha256")
    assert _load_elsewhere(tmp_path, key)["value"] == 7.0


def test_a_damaged_extension_is_removed_never_imported(built):
    """One flipped byte in the middle of the machine code: the digest no longer matches."""
    cache, _, key = built
    (so,) = (cache / "kernels" / AOT_DIR).glob(f"{aot.EXTENSION_PREFIX}*.so")
    data = bytearray(so.read_bytes())
    data[len(data) // 2] ^= 0xFF
    so.unlink()  # a new file: this process has the extension mapped, and must not see the damage
    so.write_bytes(bytes(data))
    assert _load_elsewhere(cache, key)["value"] is None
    assert not so.exists()


def test_clear_removes_extensions(built):
    cache, _, _ = built
    assert clear_cache().extensions == 1
    folder = cache / "kernels" / AOT_DIR
    assert cache_info().files == 0 and (not folder.exists() or not any(folder.iterdir()))


def test_without_a_c_compiler_no_extension_no_warning_and_the_failure_is_remembered(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    monkeypatch.setenv("CC", str(tmp_path / "no-such-compiler"))
    key = aot.extension_key("no compiler here\n", [])
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert aot.build_extension(key, {"weighted_sum": (weighted_sum.py_func, SIGNATURE)}) is None
    assert aot.build_failure(key) is not None
    # a later run does not try again (it would fail the same way): the recorded failure answers
    monkeypatch.setattr(aot, "_compile", lambda *a: pytest.fail("compiled again despite the recorded failure"))
    assert aot.build_extension(key, {"weighted_sum": (weighted_sum.py_func, SIGNATURE)}) is None
    clear_cache()
    assert aot.build_failure(key) is None


def test_a_full_disk_is_not_remembered_and_the_next_run_builds(tmp_path, monkeypatch):
    """A build that failed on the machine's state (here ENOSPC while writing) leaves no recorded
    failure and nothing half-written; the next call builds and imports the extension."""
    import errno

    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    monkeypatch.delenv(aot.AOT_ENV, raising=False)
    key = _key(tmp_path)
    exports = {"weighted_sum": (weighted_sum.py_func, SIGNATURE)}
    real_compile = aot._compile

    def disk_full(*args):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(aot, "_compile", disk_full)
    assert aot.build_extension(key, exports) is None
    assert aot.build_failure(key) is None
    name, so, digest, failed = aot._paths(key)
    assert list(so.parent.iterdir()) == []  # the build folder is gone, nothing half-written
    monkeypatch.setattr(aot, "_compile", real_compile)
    ext = aot.build_extension(key, exports)
    if ext is None:
        pytest.skip(f"no ahead-of-time extension can be built here: {aot.build_failure(key)}")
    assert ext.weighted_sum(np.array([1.0, 2.0, 3.0]), 0.5) == weighted_sum(np.array([1.0, 2.0, 3.0]), 0.5)


def test_a_tool_failure_on_a_nearly_full_disk_is_not_remembered(tmp_path, monkeypatch):
    """gcc or numba's compiler check failing because the disk is full raise their own errors
    (not OSError): below MIN_FREE_BYTES free, such a failure is not recorded either; with room it is."""
    import shutil
    from collections import namedtuple

    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    monkeypatch.delenv(aot.AOT_ENV, raising=False)
    exports = {"weighted_sum": (weighted_sum.py_func, SIGNATURE)}

    def compiler_failed(*args):
        raise RuntimeError("Attempted to compile AOT function without the compiler used by `numpy.distutils`")

    monkeypatch.setattr(aot, "_compile", compiler_failed)
    usage = namedtuple("usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage", lambda path: usage(10**9, 10**9 - 2**20, 2**20))
    key = aot.extension_key("full disk\n", [])
    assert aot.build_extension(key, exports) is None
    assert aot.build_failure(key) is None
    monkeypatch.setattr(shutil, "disk_usage", lambda path: usage(10**11, 10**10, 9 * 10**10))
    assert aot.build_extension(key, exports) is None
    assert aot.build_failure(key).startswith("RuntimeError: Attempted to compile")


@pytest.mark.parametrize("setting", ["off", "0"])
def test_the_switch_and_the_cache_turn_it_off(tmp_path, monkeypatch, setting):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    monkeypatch.setenv(aot.AOT_ENV, setting)
    monkeypatch.setattr(aot, "_compile", lambda *a: pytest.fail("built although turned off"))
    assert not aot.enabled()
    assert aot.build_extension(KEY, {"weighted_sum": (weighted_sum.py_func, SIGNATURE)}) is None
    monkeypatch.delenv(aot.AOT_ENV)
    monkeypatch.setenv(CACHE_ENV, "none")
    assert not aot.enabled() and aot.load_extension(KEY) is None


def test_the_key_follows_the_text_the_dependencies_and_the_cpu(tmp_path, monkeypatch):
    dep = tmp_path / "dep.py"
    dep.write_text("a = 1\n")
    base = aot.extension_key("text", [dep])
    assert aot.extension_key("text", [dep]) == base
    assert aot.extension_key("other text", [dep]) != base
    dep.write_text("a = 2\n")
    assert aot.extension_key("text", [dep]) != base
    dep.write_text("a = 1\n")
    monkeypatch.setattr(aot, "_cpu", lambda: "another cpu")
    assert aot.extension_key("text", [dep]) != base
