"""Raw access to mjModel / mjData arrays from numba-compiled callbacks.

A MuJoCo callback receives bare ``mjModel*`` and ``mjData*``. In mujoco 4.0.x every array field of
both structs is a pointer stored in the struct; the byte offset of each is found at run time by
locating the pointer value numpy reports for the field (``d.act.ctypes.data``) inside the struct
memory at ``d._address``, and verified. Scalar fields (``time``) are located by a sentinel value.
The offsets are version specific, which is why mujoco is pinned.
"""

from __future__ import annotations

import ctypes

import numpy as np
from numba import types
from numba.extending import intrinsic

__all__ = ["field_offsets", "scalar_offset", "ptr_f64", "ptr_i32", "ptr_u64", "addr_of"]

_STEP_WORDS = 512
_MAX_WORDS = 1 << 16


def _words(obj, n: int) -> np.ndarray:
    buf = (ctypes.c_uint64 * n).from_address(obj._address)
    return np.frombuffer(buf, dtype=np.uint64).copy()


def _scan(obj, targets: dict[str, int]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Read the struct in growing windows until every target pointer value has been seen.

    The struct is large (mjData holds its solver statistics inline, ~160 kB before the first array
    pointer), so the window grows in small steps and stops as soon as all targets are found.
    """
    n = _STEP_WORDS
    while True:
        words = _words(obj, n)
        hits = {k: np.flatnonzero(words == np.uint64(v)) for k, v in targets.items()}
        if all(h.size for h in hits.values()) or n >= _MAX_WORDS:
            return words, hits
        n += _STEP_WORDS


def field_offsets(obj, names) -> dict[str, int]:
    """Word offsets (8-byte units) of array fields ``names`` inside the struct behind ``obj``.

    A field whose pointer value appears more than once (zero-size neighbours share an address) is
    placed by the field order of ``mujoco.introspect`` relative to an unambiguous anchor.
    """
    from mujoco.introspect import structs

    struct = {"MjData": "mjData", "MjModel": "mjModel"}[type(obj).__name__]
    order = [f.name for f in structs.STRUCTS[struct].fields]
    targets = {name: getattr(obj, name).ctypes.data for name in names}
    words, hits = _scan(obj, targets)
    anchors = [k for k, h in hits.items() if h.size == 1]
    if not anchors:
        raise RuntimeError(f"{struct}: no array field could be located (mujoco layout changed?)")
    a = anchors[0]
    base = int(hits[a][0]) - order.index(a)
    out = {}
    for name in names:
        off = base + order.index(name)
        if off >= words.size or words[off] != np.uint64(targets[name]):
            raise RuntimeError(f"{struct}.{name}: offset check failed (mujoco layout changed?)")
        out[name] = off
    return out


def scalar_offset(obj, name: str, *, near: int) -> int:
    """Word offset of a float64 scalar field, found by writing a sentinel (searched below ``near``)."""
    old = getattr(obj, name)
    sentinel = 1234567.890123
    setattr(obj, name, sentinel)
    try:
        words = _words(obj, near).view(np.float64)
        hits = np.flatnonzero(words == sentinel)
        if hits.size != 1:
            raise RuntimeError(f"scalar '{name}': found {hits.size} candidate offsets")
        return int(hits[0])
    finally:
        setattr(obj, name, old)


@intrinsic
def addr_of(typingctx, ptr):
    """voidptr -> uint64 address."""
    sig = types.uint64(ptr)

    def codegen(context, builder, signature, args):
        return builder.ptrtoint(args[0], context.get_value_type(types.uint64))

    return sig, codegen


def _caster(dtype):
    @intrinsic
    def cast(typingctx, addr):
        sig = types.CPointer(dtype)(types.uint64)

        def codegen(context, builder, signature, args):
            return builder.inttoptr(args[0], context.get_value_type(types.CPointer(dtype)))

        return sig, codegen

    return cast


ptr_f64 = _caster(types.float64)
ptr_i32 = _caster(types.int32)
ptr_u64 = _caster(types.uint64)
