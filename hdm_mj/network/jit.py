"""The compiled path: the generated source run with numba-compiled laws, then compiled itself.

When every function the model calls can be imported by name (laws defined at module level, as
the package's are), the kernels live in a cache entry (see :mod:`~hdm_mj.network.cache`): a module
file holding a header that imports and compiles the laws, the model's generated source unchanged,
and ``numba.njit(cache=True)`` on the two kernels, so a later process loads their machine code.
Otherwise (a lambda or closure as a law) they are compiled in memory, as fast but every process.

The kernels take the parameter vector as their last argument (see
:mod:`~hdm_mj.network.parameters`), so their text is the network's structure: every network with
that text, whatever its values, gets the same kernels, from the same cache entry or, in memory,
from one compilation per process (keyed by the text and the law functions it calls).
"""

from __future__ import annotations

import logging
import threading
import warnings
from collections.abc import Callable
from dataclasses import dataclass

from . import cache
from .bindings import numba_namespace
from .invert import scalar_inverse_source
from .laws import ScalarLaw, importable_name
from .parameters import parameter_array

__all__ = ["Kernels", "build_kernels", "entry_text", "entry_name"]

log = logging.getLogger(__name__)

#: kernels compiled in memory, by (source text, law functions): one compilation per structure
_IN_MEMORY: dict[tuple, Kernels] = {}
_IN_MEMORY_LOCK = threading.Lock()


@dataclass
class Kernels:
    """``kernel(t, x, u, dx, y, p)`` and ``kernel_many(ts, x, u, dx, y, p)`` compiled by numba.

    ``p`` is a network's parameter vector (``CompiledNetwork.parameters``: read only, float64; the
    kernels are compiled for that type, so pass vectors made by ``CompiledNetwork.parameter_vector``).

    ``module`` is the importable name of the cache entry holding them (None when compiled in
    memory, ``why_not_cached`` then says why): a caller that compiles its own loop around
    ``kernel_many`` can import it from there and be cached too.
    """

    kernel: Callable
    kernel_many: Callable
    module: str | None = None
    why_not_cached: str | None = None


def build_kernels(cn) -> Kernels:
    """numba compilations of a :class:`~hdm_mj.network.compiled.CompiledNetwork`'s kernels."""
    laws = cn.equation_set.laws
    why = _not_importable(laws) or ("the cache is off" if cache.cache_dir() is None else None)
    if why is None:
        try:
            module = cache.cached_module(entry_text(cn), functions=_law_functions(cn))
            return Kernels(module.kernel, module.kernel_many, module=module.__name__)
        except (OSError, RuntimeError) as exc:  # an unwritable cache, or numba finding no place to cache
            why = f"the cache entry could not be written or loaded ({exc})"
            warnings.warn(f"{cn.name}: kernels compiled without the cache: {why}", RuntimeWarning, stacklevel=3)
    log.debug("%s: kernels compiled in memory: %s", cn.name, why)
    return _in_memory(cn, why)


def _law_functions(cn) -> list:
    return [u.law.fn if isinstance(u.law, ScalarLaw) else u.law for u in cn.equation_set.laws.values()] + [parameter_array]


def entry_name(cn) -> str | None:
    """The importable name :func:`build_kernels` gives the network's cache entry (``Kernels.module``),
    found without importing numba or the entry; None where the kernels are not cached (a law that
    cannot be imported by name, the cache off)."""
    if _not_importable(cn.equation_set.laws) or cache.cache_dir() is None:
        return None
    return cache.ENTRY_PREFIX + cache.entry_key(entry_text(cn), cache.source_files(_law_functions(cn)))[:24]


def _in_memory(cn, why: str) -> Kernels:
    import numba

    laws, ids = cn.equation_set.laws, cn.generated.identifiers
    key = (cn.source, tuple((ids[u.bound], u.kind, u.law.fn if isinstance(u.law, ScalarLaw) else u.law)
                            for u in laws.values()))
    with _IN_MEMORY_LOCK:
        found = _IN_MEMORY.get(key)
        if found is None:
            ns = numba_namespace(laws, ids, cn.name)
            exec(compile(cn.source, f"<hdm_mj numba {cn.name}>", "exec"), ns)
            found = Kernels(numba.njit(ns["kernel"]), numba.njit(ns["kernel_many"]), why_not_cached=why)
            _IN_MEMORY[key] = found
        return found


def _not_importable(laws: dict) -> str | None:
    for use in laws.values():
        fn = use.law.fn if isinstance(use.law, ScalarLaw) else use.law
        if importable_name(fn) is None:
            return (f"{use.kind} '{use.hint}' is not a module-level function (a lambda or closure cannot be "
                    f"imported by a cached module)")
    return None


def entry_text(cn) -> str:
    """The cache entry's module: header (imports, compiled laws), the generated source, kernels."""
    laws, ids = cn.equation_set.laws, cn.generated.identifiers
    register = ids.assign(("import", "register"), "register_jitable_helpers")
    tolerant = ids.assign(("import", "tolerate_damage"), "tolerate_damage")
    table = ids.assign(("import", "parameter_array"), "parameter_array_py")
    lines = [f"# hdm_mj kernel cache entry for network {cn.name!r}: written by hdm_mj.network.cache, safe to",
             "# delete (hdm-mj cache clear). Below the header: the model's generated source, unchanged.",
             "import math", "", "import numba", "import numpy as np", "",
             f"from hdm_mj.network.laws import register_jitable_helpers as {register}",
             f"from hdm_mj.network.cache import tolerate_damage as {tolerant}",
             f"from hdm_mj.network.parameters import parameter_array as {table}", "", f"{register}()",
             f"parameter_array = numba.njit({table})"]
    bound: dict[str, None] = {}
    for use in laws.values():
        name = ids[use.bound]
        if use.kind == "inverse" or name in bound:
            continue
        bound[name] = None
        fn = use.law.fn if isinstance(use.law, ScalarLaw) else use.law
        module, qualname = importable_name(fn)
        raw = ids.assign(("import", fn), f"{qualname}_py")
        lines.append(f"from {module} import {qualname} as {raw}")
        lines.append(f"{name} = {raw}" if hasattr(fn, "py_func") else f"{name} = numba.njit({raw})")
    for use in laws.values():
        if use.kind == "inverse":
            name = ids[use.bound]
            law = ids[laws[("law", use.law)].bound]
            lines += scalar_inverse_source(name, law, use.arity - 1 + len(use.constants)).strip("\n").splitlines()
            lines.append(f"{name} = numba.njit({name})")
    lines += ["", "", cn.source, ""]
    lines += [f"kernel = {tolerant}(numba.njit(cache=True)(kernel))",
              f"kernel_many = {tolerant}(numba.njit(cache=True)(kernel_many))", ""]
    return "\n".join(lines)
