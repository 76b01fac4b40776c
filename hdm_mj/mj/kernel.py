"""The mount's network kernel in the form the HDM plugin runs: one function, no reference counting.

The rig's compiled kernel (``CompiledNetwork.njit().kernel``) calls each law as its own compiled
function and passes the law's tables as numba arrays, so every evaluation makes some twenty calls
to numba's reference counter (``NRT_incref`` / ``NRT_decref``, out of line) besides the calls
themselves. Measured on the 19-state ``wang2005`` mount (2-core shared machine, interleaved,
median): ~239 ns per evaluation in the rig's form against ~130 ns with every law inlined and NRT
off, bit for bit the same numbers (``python bench/mujoco_step.py`` prints both). A plugin
evaluates it four times per RK4 step for every mount, so that difference was most of what the
plugin added to a step beyond MuJoCo's own cost of the 19 act states.

The law helpers that :func:`~hdm_mj.network.laws.jitable` registers (``interp_linear``, the
upper chamber's ``upper_pressure``) stay functions of their own (numba's ``register_jitable``
does not inline them); without NRT a call to them costs no reference counting.

:func:`plugin_kernel` compiles that form once per mount model, from the model's own generated
source (the text the rig and the Python path run too), with

- every law inlined (``numba.njit(inline="always")``), so the kernel is one function that LLVM
  optimises whole, its tables constants;
- no NRT (``_nrt=False``): nothing in a kernel allocates, so there is nothing to count;
- numpy's error model: a division by zero gives inf or NaN instead of raising. A MuJoCo callback
  cannot raise (an exception inside one is printed and the stale force kept); a NaN reaches the
  state, where MuJoCo's own checks and :class:`~hdm_mj.mj.divergence.DivergenceWatch` catch it.
  Away from a zero divisor the numbers are the same bits.

It lives in the kernel cache (:mod:`hdm_mj.network.cache`) as its own entry: the rig's entry
text with the laws rebound to their inlined compilations and ``plugin_kernel`` compiled with
``cache=True``, so a later process loads its machine code (compiling it takes ~2 s). When the
cache is off or a law cannot be imported by name, it is compiled in memory, once per process.
"""

from __future__ import annotations

import logging
import threading
from dataclasses import dataclass

import numba
from numba import types
from numba.core.errors import NumbaError
from numba.core.registry import CPUDispatcher

__all__ = ["PluginKernel", "plugin_kernel", "inline_laws", "KERNEL_OPTIONS", "LAW_OPTIONS", "KERNEL_SIGNATURE"]

log = logging.getLogger("hdm_mj.mj")

#: how the plugin's kernel is compiled (see the module text)
KERNEL_OPTIONS = {"_nrt": False, "error_model": "numpy"}
#: how each law it calls is compiled: inlined into it
LAW_OPTIONS = {"inline": "always", **KERNEL_OPTIONS}
_ARRAY = types.Array(types.float64, 1, "C")
#: ``kernel(t, x, u, dx, y, p)`` as the stage calls it: views of MuJoCo's and the block's memory, and
#: the model's parameter vector as a constant of the stage (numba makes a global array read-only)
KERNEL_SIGNATURE = (types.float64, _ARRAY, _ARRAY, _ARRAY, _ARRAY, types.Array(types.float64, 1, "C", readonly=True))


@dataclass(frozen=True)
class PluginKernel:
    """The kernel a stage calls, the numba options the stage is compiled with to call it, and,
    when the rig's kernel serves instead (a law numba cannot compile without NRT), why."""

    kernel: CPUDispatcher
    options: dict
    fallback: str | None = None


_BUILT: dict[str, PluginKernel] = {}  # the model's source (its values are literals in it) -> kernel
_LOCK = threading.Lock()


def inline_laws(namespace: dict) -> None:
    """Rebind every numba-compiled function of ``namespace`` (a kernel module's globals) to a
    compilation of its Python function that is inlined where it is called (:data:`LAW_OPTIONS`)."""
    for name, value in list(namespace.items()):
        if isinstance(value, CPUDispatcher):
            namespace[name] = numba.njit(**LAW_OPTIONS)(value.py_func)


def plugin_kernel(compiled) -> PluginKernel:
    """The kernel of a :class:`~hdm_mj.network.compiled.CompiledNetwork` as the plugin runs it (see
    the module text), compiled for :data:`KERNEL_SIGNATURE` (from the disk cache where it can be).

    A law that needs NRT (one that allocates an array) cannot be compiled so: then the rig's own
    kernel serves, with one warning, and the stage is compiled with NRT (slower, same numbers).
    """
    with _LOCK:
        found = _BUILT.get(compiled.source)
        if found is None:
            kernel = _cached(compiled) or _in_memory(compiled)
            try:
                kernel.compile(KERNEL_SIGNATURE)
                found = PluginKernel(kernel, dict(KERNEL_OPTIONS))
            except NumbaError as exc:
                why = " ".join(ln.strip() for ln in str(exc).splitlines() if ln.strip())[:300]
                log.warning(f"{compiled.name}: the HDM plugin runs the rig's form of the kernel (slower, same "
                            f"numbers): its laws cannot be compiled without numba's reference counting ({why})")
                found = PluginKernel(compiled.njit().kernel, {}, why)
            _BUILT[compiled.source] = found
        return found


def _entry_text(compiled, rig_text: str) -> str:
    """The rig's entry with the laws rebound to their inlined form and ``plugin_kernel`` compiled."""
    head, found, _ = rig_text.rpartition(compiled.source)
    if not found:
        raise RuntimeError(f"{compiled.name}: the kernel cache entry does not hold the model's source")
    return "\n".join([
        head.rstrip("\n"), "",
        "# hdm_mj.mj.kernel: the plugin's form of the kernel, every law inlined, no NRT, numpy's error model",
        "from hdm_mj.mj.kernel import KERNEL_OPTIONS as _hdm_mj_kernel_options",
        "from hdm_mj.mj.kernel import inline_laws as _hdm_mj_inline_laws",
        "from hdm_mj.network.cache import tolerate_damage as _hdm_mj_tolerate_damage",
        "_hdm_mj_inline_laws(globals())", "", "",
        compiled.source, "",
        "plugin_kernel = _hdm_mj_tolerate_damage(numba.njit(cache=True, **_hdm_mj_kernel_options)(kernel))", ""])


def _cached(compiled) -> CPUDispatcher | None:
    from ..network import cache
    from ..network.jit import entry_text
    from ..network.laws import ScalarLaw
    from ..network.parameters import parameter_array

    if compiled.njit().module is None:  # the rig's kernel is not cached either (its why_not_cached says why)
        return None
    laws = [u.law.fn if isinstance(u.law, ScalarLaw) else u.law for u in compiled.equation_set.laws.values()]
    try:
        module = cache.cached_module(_entry_text(compiled, entry_text(compiled)),
                                     functions=[*laws, parameter_array, inline_laws])
    except (OSError, RuntimeError):
        return None
    return None if module is None else module.plugin_kernel


def _in_memory(compiled) -> CPUDispatcher:
    from ..network.bindings import numba_namespace

    ns = numba_namespace(compiled.equation_set.laws, compiled.generated.identifiers, compiled.name)
    inline_laws(ns)
    exec(compile(compiled.source, f"<hdm_mj plugin kernel {compiled.name}>", "exec"), ns)
    return numba.njit(**KERNEL_OPTIONS)(ns["kernel"])
