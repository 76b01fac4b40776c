"""mjModel / mjData field offsets for compiled plugin callbacks, from MuJoCo's own struct description.

A plugin callback receives bare ``mjModel*`` and ``mjData*``. The byte offset of each field it reads
is taken from ``mujoco.introspect.structs`` (generated from the headers shipped with the installed
MuJoCo), laid out by :mod:`ctypes` with C alignment rules; no memory is searched. The layout is
*checked* before it is used (:func:`check_layout`): on a probe model and data, every pointer field
of both structs that the Python bindings expose as an array must hold the address of that array,
and the size and scalar fields must equal the bindings' values; ``mjtNum`` must be double. A
failed check means the fast path cannot be trusted on this MuJoCo build (see :mod:`.plugin`).

The numba helpers at the bottom turn an address into an array view (``f64_view(addr, n)``) so that
compiled code can read ``f64_view(load_u64(d + OFF_ACT), n)``.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass, field
from functools import lru_cache

import mujoco
import numpy as np
from numba import types
from numba.extending import intrinsic

__all__ = ["Layout", "LayoutError", "build_layout", "check_layout", "struct_type", "view_of", "f64_view", "u8_view",
           "u64_view", "load_u64", "as_voidptr", "address_of", "atomic_add", "call_stage"]

#: C scalar types of the introspected structs
_SCALARS = {
    "int": ctypes.c_int, "unsigned int": ctypes.c_uint, "float": ctypes.c_float, "double": ctypes.c_double,
    "mjtNum": ctypes.c_double, "mjtSize": ctypes.c_int64, "mjtBool": ctypes.c_ubyte, "mjtByte": ctypes.c_ubyte,
    "char": ctypes.c_char, "size_t": ctypes.c_size_t, "uint64_t": ctypes.c_uint64, "uintptr_t": ctypes.c_size_t,
    "int64_t": ctypes.c_int64,
}


class LayoutError(RuntimeError):
    """MuJoCo's struct description could not be laid out, or disagrees with the live structs."""


def _ctype(t, where: str):
    from mujoco.introspect import ast_nodes as A

    if isinstance(t, A.PointerType):
        return ctypes.c_void_p
    if isinstance(t, A.ArrayType):
        inner = _ctype(t.inner_type, where)
        for n in reversed(t.extents):
            inner = inner * int(n)
        return inner
    if isinstance(t, (A.AnonymousStructDecl, A.AnonymousUnionDecl)):
        base = ctypes.Union if isinstance(t, A.AnonymousUnionDecl) else ctypes.Structure
        return type(f"anon_{id(t)}", (base,), {"_fields_": [(f.name, _ctype(f.type, where)) for f in t.fields]})
    if isinstance(t, A.ValueType):
        if t.name in _SCALARS:
            return _SCALARS[t.name]
        from mujoco.introspect import enums, structs

        if t.name in enums.ENUMS:
            return ctypes.c_int
        if t.name in structs.STRUCTS:
            return struct_type(t.name)
    raise LayoutError(f"{where}: no C layout for field type {t!r} (unknown to hdm_mj.mj.layout)")


@lru_cache(maxsize=None)
def struct_type(name: str) -> type[ctypes.Structure]:
    """A ctypes Structure with the fields of MuJoCo struct ``name`` as ``mujoco.introspect`` lists them."""
    from mujoco.introspect import structs

    decl = structs.STRUCTS[name]
    fields = [(f.name, _ctype(f.type, f"{name}.{f.name}")) for f in decl.fields]
    return type(name, (ctypes.Structure,), {"_fields_": fields})


@dataclass(frozen=True)
class Layout:
    """Byte offsets of the fields the plugins use, with the dtype and row shape of each array."""

    model: dict[str, int]
    data: dict[str, int]
    model_arrays: dict[str, tuple[str, np.dtype, tuple]] = field(default_factory=dict)  # name -> (count, dtype, row)
    data_rows: dict[str, int] = field(default_factory=dict)  # mjData array -> values per row (its stride)
    timestep: int = 0  # offset of mjModel.opt.timestep
    gravity: int = 0  # offset of mjModel.opt.gravity[0]
    integrator: int = 0  # offset of mjModel.opt.integrator

    def read_model_array(self, m_addr: int, name: str) -> np.ndarray:
        """A read-only view of mjModel array ``name`` at raw address ``m_addr``."""
        count, dtype, row = self.model_arrays[name]
        n = self.read_model_int(m_addr, count)
        ptr = ctypes.c_void_p.from_address(m_addr + self.model[name]).value
        shape = (n, *row)
        size = int(np.prod(shape)) * dtype.itemsize
        if size == 0 or not ptr:
            return np.zeros(shape, dtype)
        return np.frombuffer((ctypes.c_char * size).from_address(ptr), dtype=dtype).reshape(shape)

    def read_model_int(self, m_addr: int, name: str) -> int:
        ctype = dict(struct_type("mjModel")._fields_)[name]
        return int(ctype.from_address(m_addr + self.model[name]).value)

    def read_timestep(self, m_addr: int) -> float:
        return ctypes.c_double.from_address(m_addr + self.timestep).value

    def read_integrator(self, m_addr: int) -> int:
        return ctypes.c_int.from_address(m_addr + self.integrator).value


#: mjModel arrays the plugins read from Python (init) or compiled code, with their count field
MODEL_ARRAYS = {
    "actuator_plugin": "nu", "actuator_actadr": "nu", "actuator_actnum": "nu", "actuator_trntype": "nu",
    "actuator_trnid": "nu", "actuator_gear": "nu", "actuator_actearly": "nu", "actuator_dyntype": "nu",
    "jnt_bodyid": "njnt", "jnt_type": "njnt", "jnt_qposadr": "njnt", "body_subtreemass": "nbody", "qpos0": "nq",
    "plugin": "nplugin", "site_bodyid": "nsite",
}
MODEL_SIZES = ("nq", "nv", "nu", "na", "njnt", "nbody", "nsite", "nplugin")
#: mjData arrays the compiled callbacks read or write
DATA_ARRAYS = ("act", "act_dot", "actuator_length", "actuator_velocity", "actuator_force", "ctrl", "plugin_data",
               "xaxis", "qpos", "qvel")


def build_layout() -> Layout:
    """Offsets of the used fields, from ``mujoco.introspect`` (raises :class:`LayoutError`)."""
    M, D, O = struct_type("mjModel"), struct_type("mjData"), struct_type("mjOption")
    if mujoco.MjData(_probe_model()).qpos.dtype != np.float64:
        raise LayoutError("mjtNum is not double in this MuJoCo build")
    model = {n: getattr(M, n).offset for n in (*MODEL_ARRAYS, *MODEL_SIZES)}
    data = {n: getattr(D, n).offset for n in (*DATA_ARRAYS, "time", "nplugin")}
    opt = M.opt.offset
    probe = _probe_model()
    arrays = {}
    for name, count in MODEL_ARRAYS.items():
        a = getattr(probe, name)
        arrays[name] = (count, a.dtype, tuple(a.shape[1:]))
    d = mujoco.MjData(probe)
    rows = {n: int(np.prod(getattr(d, n).shape[1:], dtype=int)) for n in DATA_ARRAYS}
    return Layout(model, data, arrays, rows, opt + O.timestep.offset, opt + O.gravity.offset, opt + O.integrator.offset)


@lru_cache(maxsize=1)
def _probe_model():
    xml = ('<mujoco><worldbody><body><joint name="j" type="slide"/><geom size=".1" mass="2"/><site name="s"/></body>'
           '</worldbody><actuator><general joint="j" dyntype="filter" gear="2"/></actuator></mujoco>')
    return mujoco.MjModel.from_xml_string(xml)


@lru_cache(maxsize=1)
def _first_arena_field() -> str:
    """The first mjData field of the arena (per-step scratch, valid only inside a step), from mjdata.h."""
    import os
    import re

    with open(os.path.join(mujoco.HEADERS_DIR, "mjdata.h")) as fh:
        text = fh.read()
    at = text.find("arena-allocated")
    m = re.search(r"^\s*[\w ]+\*\s*(\w+);", text[at:], re.M) if at >= 0 else None
    if m is None:
        raise LayoutError("mjdata.h: no arena-allocated section found")
    return m.group(1)


def check_layout(layout: Layout, model: mujoco.MjModel, data: mujoco.MjData, m_addr: int, d_addr: int) -> None:
    """Check every introspected pointer, size and scalar field against the bindings' own views.

    ``m_addr`` and ``d_addr`` are the raw struct addresses MuJoCo passed to a plugin callback for
    ``model`` and ``data``. The arena fields of mjData (valid only inside a step) are skipped.
    Raises :class:`LayoutError` naming the first disagreement.
    """
    arena = _first_arena_field()
    for struct, obj, addr in (("mjModel", model, m_addr), ("mjData", data, d_addr)):
        S = struct_type(struct)
        checked = 0
        for name, ctype in S._fields_:
            if struct == "mjData" and name == arena:
                break
            off = getattr(S, name).offset
            value = getattr(obj, name, None)
            if ctype is ctypes.c_void_p and isinstance(value, np.ndarray) and value.size:
                got = ctypes.c_void_p.from_address(addr + off).value
                if got != value.ctypes.data:
                    raise LayoutError(f"{struct}.{name}: introspected offset {off} holds {got!r}, the array is at "
                                      f"{value.ctypes.data:#x}")
                checked += 1
            elif ctype in (ctypes.c_int, ctypes.c_int64, ctypes.c_double) and isinstance(value, (int, float)) \
                    and not isinstance(value, bool):
                got = ctype.from_address(addr + off).value
                if got != value:
                    raise LayoutError(f"{struct}.{name}: introspected offset {off} holds {got}, the bindings say {value}")
                checked += 1
        if checked < 20:
            raise LayoutError(f"{struct}: only {checked} fields could be checked")
    if ctypes.c_double.from_address(m_addr + layout.timestep).value != model.opt.timestep:
        raise LayoutError("mjModel.opt.timestep: introspected offset disagrees with the bindings")
    if ctypes.c_int.from_address(m_addr + layout.integrator).value != int(model.opt.integrator):
        raise LayoutError("mjModel.opt.integrator: introspected offset disagrees with the bindings")
    g = np.frombuffer((ctypes.c_double * 3).from_address(m_addr + layout.gravity), np.float64)
    if not np.array_equal(g, model.opt.gravity):
        raise LayoutError("mjModel.opt.gravity: introspected offset disagrees with the bindings")
    for name, (count, dtype, row) in layout.model_arrays.items():
        a = getattr(model, name)
        if a.dtype != dtype or tuple(a.shape[1:]) != row or a.shape[0] != getattr(model, count):
            raise LayoutError(f"mjModel.{name}: dtype {a.dtype} shape {a.shape}, expected {dtype} ({count}, *{row})")


# -- typed pointers for compiled code ---------------------------------------------------------

def view_of(dtype):
    """An intrinsic ``view(addr, n)``: the ``n`` elements of numba type ``dtype`` at the uint64
    address ``addr`` as a 1-D C-contiguous array that owns nothing.

    Unlike ``numba.carray`` (an overloaded function returning the array it makes), it is built in
    place, so code compiled without numba's reference counting (``_nrt=False``, see
    :mod:`.kernel`) can use it: the callbacks run on memory MuJoCo and the blocks own.
    """
    arrty = types.Array(dtype, 1, "C")

    @intrinsic
    def view(typingctx, addr, n):
        if not isinstance(n, types.Integer):
            return None
        sig = arrty(types.uint64, n)

        def codegen(context, builder, signature, args):
            from numba.np.arrayobj import make_array, populate_array

            itemsize = context.get_abi_sizeof(context.get_data_type(dtype))
            data = builder.inttoptr(args[0], context.get_data_type(dtype).as_pointer())
            ary = make_array(arrty)(context, builder)
            populate_array(ary, data=data, shape=[context.cast(builder, args[1], signature.args[1], types.intp)],
                           strides=[context.get_constant(types.intp, itemsize)],
                           itemsize=context.get_constant(types.intp, itemsize), meminfo=None)
            return ary._getvalue()

        return sig, codegen

    return view


f64_view = view_of(types.float64)
u8_view = view_of(types.uint8)
u64_view = view_of(types.uint64)


@intrinsic
def as_voidptr(typingctx, addr):
    """uint64 address -> void*."""
    sig = types.voidptr(types.uint64)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(types.voidptr))

    return sig, codegen


@intrinsic
def address_of(typingctx, ptr):
    """void* -> uint64 address."""
    sig = types.uint64(ptr)

    def codegen(context, builder, signature, args):
        return builder.ptrtoint(args[0], context.get_value_type(types.uint64))

    return sig, codegen


@intrinsic
def load_u64(typingctx, addr):
    """The 8-byte word at ``addr`` (a pointer field of a struct)."""
    sig = types.uint64(types.uint64)

    def codegen(context, builder, signature, args):
        from llvmlite import ir

        p = builder.inttoptr(args[0], ir.IntType(64).as_pointer())
        return builder.load(p)

    return sig, codegen


@intrinsic
def atomic_add(typingctx, addr, value):
    """Atomically add ``value`` to the int64 at ``addr``; returns the old value."""
    sig = types.int64(types.uint64, types.int64)

    def codegen(context, builder, signature, args):
        from llvmlite import ir

        p = builder.inttoptr(args[0], ir.IntType(64).as_pointer())
        return builder.atomic_rmw("add", p, args[1], "seq_cst")

    return sig, codegen


@intrinsic
def call_stage(typingctx, fn, m, d, block, mode):
    """Call the stage function at address ``fn`` as ``void fn(void* m, void* d, uint64 block, int32 mode)``."""
    sig = types.void(types.uint64, types.voidptr, types.voidptr, types.uint64, types.int32)

    def codegen(context, builder, signature, args):
        from llvmlite import ir

        vp = context.get_value_type(types.voidptr)
        fnty = ir.FunctionType(ir.VoidType(), [vp, vp, ir.IntType(64), ir.IntType(32)])
        builder.call(builder.inttoptr(args[0], fnty.as_pointer()), list(args[1:]))
        return context.get_dummy_value()

    return sig, codegen
