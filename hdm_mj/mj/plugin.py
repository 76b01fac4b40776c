"""The hdm-mj MuJoCo plugins and their registration (``import hdm_mj.mj`` registers them).

Four actuator plugins (see :mod:`.instances` for their config)::

    hdm_mj.hydromount   the HDM: fluid and rubber states in act, force from the mount's network
    hdm_mj.rubber       a rubber mount: up to three axis actuators, rates from a kind = "rubber" file
    hdm_mj.drive        prescribed motion of a heavy body on a slide joint (rig ram, shaker table)
    hdm_mj.force        a harmonic or step force or torque (engine excitation)

Each is registered with ``mjp_registerPlugin`` (ctypes; the ``mjpPlugin`` field order is checked
against the shipped ``mjplugin.h``). ``init`` (Python) reads the instance's config, makes or reuses
its kind (:mod:`.kinds`) and prepares a block in ``mjData.plugin_data``; the hot callbacks
(``actuator_act_dot``, ``compute``) and ``reset``/``copy``/``destroy`` are numba cfuncs
(:mod:`.stages`) that read mjModel/mjData at offsets from MuJoCo's own struct description,
checked at registration (:mod:`.layout`). No global MuJoCo callback is installed.

If that check fails (a MuJoCo build whose structs the introspection does not describe), the same
names are registered with the **reference path** instead, with one warning: Python callbacks that
evaluate the same laws through the bindings' arrays. It needs to find the Python ``MjData`` behind
a callback's raw pointer, so it serves only data made by :func:`make_data` (as every hdm-mj
scene does); any other data gets no mount force and a warning. The reference path is also
registered under ``<name>.reference`` on every build, for comparison (``load_scene(...,
eval_path="python")``).

MuJoCo's warnings go to the Python logger ``mujoco`` (unless a handler was already set), so no
MUJOCO_LOG.TXT is written.
"""

from __future__ import annotations

import ctypes
import logging
import re
import threading
import weakref
from contextlib import contextmanager
from dataclasses import dataclass

import mujoco
import numpy as np

from ..errors import ParameterError
from . import blocks as B
from . import kinds
from .instances import ATTRIBUTES, DRIVE, FORCE, HDM, PARAMS, PLUGIN_NAMES, RUBBER, InstanceSetup, ModelView, \
    PluginError, prepare
from .layout import Layout, LayoutError, build_layout, check_layout

__all__ = ["register", "registration", "make_data", "Registration", "reference_name", "instance_block",
           "last_init_error", "errors_carried", "PluginError"]

log = logging.getLogger("hdm_mj.mj")
REFERENCE_SUFFIX = ".reference"
PROBE = "hdm_mj.layout_probe"

_VP = ctypes.c_void_p
_FIELDS = ("name", "nattribute", "attributes", "capabilityflags", "needstage", "nstate", "nsensordata", "init",
           "destroy", "copy", "reset", "compute", "advance", "visualize", "actuator_act_dot", "sdf_distance",
           "sdf_gradient", "sdf_staticdistance", "sdf_attribute", "sdf_aabb")


class _Plugin(ctypes.Structure):
    _fields_ = [("name", ctypes.c_char_p), ("nattribute", ctypes.c_int), ("attributes", ctypes.POINTER(ctypes.c_char_p)),
                ("capabilityflags", ctypes.c_int), ("needstage", ctypes.c_int)] + [(f, _VP) for f in _FIELDS[5:]]


_INIT = ctypes.CFUNCTYPE(ctypes.c_int, _VP, _VP, ctypes.c_int)
_STAGE = ctypes.CFUNCTYPE(None, _VP, _VP, ctypes.c_int)
_COMPUTE = ctypes.CFUNCTYPE(None, _VP, _VP, ctypes.c_int, ctypes.c_int)
_RESET = ctypes.CFUNCTYPE(None, _VP, _VP, _VP, ctypes.c_int)
_COPY = ctypes.CFUNCTYPE(None, _VP, _VP, _VP, ctypes.c_int)
_WARNING = ctypes.CFUNCTYPE(None, ctypes.c_char_p)


@dataclass
class Registration:
    """What :func:`register` did: the path serving the plugin names, and why."""

    path: str  # "fast" or "reference" (the fallback)
    layout: Layout | None
    reason: str = ""
    slots: dict | None = None


_registration: Registration | None = None
_keep: list = []  # every struct, string and callback MuJoCo points to, for the life of the process
_local = threading.local()
_ref_data: dict[int, tuple] = {}  # raw mjData address -> (weakref to MjData, {instance: (Block, InstanceSetup)})
_reg_lock = threading.Lock()


def reference_name(plugin: str) -> str:
    return plugin + REFERENCE_SUFFIX


def registration() -> Registration:
    return register()


def last_init_error() -> str | None:
    """The message of the last plugin ``init`` that failed in this thread (MuJoCo only says that it failed)."""
    return getattr(_local, "error", None)


# -- the plugin struct --------------------------------------------------------------------------

def _check_struct_against_header() -> None:
    """The ctypes mirror of mjpPlugin must list the fields of the shipped mjplugin.h, in order."""
    import os

    header = os.path.join(mujoco.HEADERS_DIR, "mjplugin.h")
    with open(header) as fh:
        text = fh.read()
    body = re.search(r"typedef struct mjpPlugin_ \{(.*?)\} mjpPlugin;", text, re.S)
    if body is None:
        raise LayoutError(f"{header}: no mjpPlugin struct")
    lines = [re.sub(r"//.*", "", ln).strip() for ln in body.group(1).splitlines()]
    names = []
    for ln in filter(None, lines):
        fn = re.search(r"\(\s*\*\s*(\w+)\s*\)", ln)
        names.append(fn.group(1) if fn else re.search(r"(\w+)\s*;", ln).group(1))
    if tuple(names) != _FIELDS:
        raise LayoutError(f"{header}: mjpPlugin fields {names} differ from the registration's {list(_FIELDS)}")


def _register_struct(name: str, attributes, funcs: dict) -> int:
    lib = B.libmujoco()
    p = _Plugin()
    lib.mjp_defaultPlugin(ctypes.byref(p))
    cname = name.encode()
    attrs = (ctypes.c_char_p * max(1, len(attributes)))(*[a.encode() for a in attributes])
    p.name, p.nattribute, p.attributes = cname, len(attributes), attrs
    p.capabilityflags = int(mujoco.mjtPluginCapabilityBit.mjPLUGIN_ACTUATOR)
    for field, f in funcs.items():
        setattr(p, field, f if isinstance(f, int) else ctypes.cast(f, _VP).value)
    _keep.extend([p, cname, attrs, *funcs.values()])
    slot = lib.mjp_registerPlugin(ctypes.byref(p))
    if slot < 0:
        raise RuntimeError(f"mjp_registerPlugin({name}) failed")
    return slot


def _config(m_addr: int, instance: int, attributes) -> dict[str, str]:
    lib = B.libmujoco()
    out = {}
    for a in attributes:
        v = lib.mj_getPluginConfig(m_addr, instance, a.encode())
        out[a] = v.decode() if v else ""
    return out


def _init_failed(plugin: str, exc: BaseException) -> int:
    msg = str(exc) if isinstance(exc, ParameterError) else f"{plugin}: init failed: {type(exc).__name__}: {exc}"
    _local.error = msg
    if not getattr(_local, "carried", False):  # else the caller raises it: printing it here would say it twice
        log.error(msg)
    return -1


@contextmanager
def errors_carried():
    """Plugin ``init`` failures in this block are raised by the caller (with :func:`last_init_error`),
    not logged: MuJoCo's own exception says only ``plugin->init failed for plugin id N``."""
    before = getattr(_local, "carried", False)
    _local.carried, _local.error = True, None
    try:
        yield
    finally:
        _local.carried = before


# -- fast path ------------------------------------------------------------------------------

class RawModelView(ModelView):
    """The facts the checks need, read from a raw ``mjModel*`` through the checked layout."""

    def __init__(self, layout: Layout, m_addr: int):
        self.layout, self.m_addr = layout, m_addr
        lib = B.libmujoco()
        lib.mj_id2name.restype = ctypes.c_char_p
        lib.mj_id2name.argtypes = [_VP, ctypes.c_int, ctypes.c_int]
        lib.mj_name2id.restype = ctypes.c_int
        lib.mj_name2id.argtypes = [_VP, ctypes.c_int, ctypes.c_char_p]
        self.lib = lib

    def array(self, name: str) -> np.ndarray:
        return self.layout.read_model_array(self.m_addr, name)

    def integrator(self) -> int:
        return self.layout.read_integrator(self.m_addr)

    def name(self, obj, i: int) -> str:
        v = self.lib.mj_id2name(self.m_addr, int(obj), int(i))
        return v.decode() if v else f"#{int(i)}"

    def id(self, obj, name: str) -> int:
        return self.lib.mj_name2id(self.m_addr, int(obj), name.encode())


def _fill_block(setup: InstanceSetup, blk: B.Block, *, counter: int) -> None:
    h = blk.header
    h["stage"] = setup.kind.stage_address if counter else 0
    h["counter"] = counter
    h["plugin"] = PLUGIN_NAMES.index(setup.plugin)
    h["n_actuators"] = len(setup.actuators)
    h["actuators"][:len(setup.actuators)] = setup.actuators
    h["joint"], h["act_adr"], h["n_states"] = setup.joint, setup.act_adr, setup.n_states
    blk.params[()] = setup.params
    blk.defaults[()] = setup.params


def _fast_init(plugin: str, layout: Layout):
    attributes = ATTRIBUTES[plugin]

    def init(m_addr, d_addr, instance):
        try:
            cfg = _config(m_addr, instance, attributes)
            with kinds._lock:
                setup = prepare(plugin, RawModelView(layout, m_addr), instance, cfg)
                blk = B.allocate_block(PARAMS[plugin], setup.n_scratch)
                _fill_block(setup, blk, counter=setup.kind.counter)
                kinds.acquire(setup.kind)
            slots = ctypes.c_void_p.from_address(d_addr + layout.data["plugin_data"]).value
            ctypes.c_uint64.from_address(slots + 8 * instance).value = blk.address
            return 0
        except BaseException as exc:  # a ctypes callback must not raise into MuJoCo
            return _init_failed(plugin, exc)

    return _INIT(init)


def _register_fast(layout: Layout) -> dict:
    from . import stages

    entry = stages.build_entry_points(layout)
    _keep.append(entry)
    kinds.set_stage_builder(HDM, lambda kind: stages.build_hdm_stage(layout, kind.model.compiled, kind.model.input_index()))
    for plugin, build in ((RUBBER, stages.build_rubber_stage), (DRIVE, stages.build_drive_stage),
                          (FORCE, stages.build_force_stage)):
        kinds.set_stage_builder(plugin, lambda _kind, build=build: build(layout))
    slots = {}
    for plugin in PLUGIN_NAMES:
        slots[plugin] = _register_struct(plugin, ATTRIBUTES[plugin], {
            "init": _fast_init(plugin, layout), "nstate": entry.address("nstate"),
            "destroy": entry.address("destroy"), "copy": entry.address("copy"), "reset": entry.address("reset"),
            "compute": entry.address("compute"), "actuator_act_dot": entry.address("act_dot")})
    return slots


# -- reference path ---------------------------------------------------------------------------

def _ref_init(plugin: str):
    attributes = ATTRIBUTES[plugin]

    def init(m_addr, d_addr, instance):
        try:
            pending = getattr(_local, "pending", None)
            if pending is not None:
                pending.append((d_addr, instance, plugin, _config(m_addr, instance, attributes)))
            return 0
        except BaseException as exc:
            return _init_failed(plugin, exc)

    return _INIT(init)


def _ref_lookup(d_addr: int, instance: int):
    entry = _ref_data.get(d_addr)
    d = entry[0]() if entry is not None else None
    if d is None:
        if not getattr(_local, "compiling", False) and not _warned_unregistered:
            _warn_unregistered()
        return None, None
    return d, entry[1].get(instance)


_warned_unregistered = False


def rearm_reference_warning() -> None:
    """Let the reference path warn again about data it cannot read (it warns once per process)."""
    global _warned_unregistered
    _warned_unregistered = False


def _warn_unregistered() -> None:
    global _warned_unregistered
    _warned_unregistered = True
    log.warning("hdm_mj reference path: an mjData not made by hdm_mj.mj.make_data gets no mount forces "
                "(the reference path cannot read MuJoCo's structs from a raw pointer)")


def _ref_callbacks() -> dict:
    from . import reference

    def run(d_addr, instance, mode):
        try:
            d, item = _ref_lookup(d_addr, instance)
            if item is not None:
                reference.stage(d, *item, mode)
        except BaseException as exc:  # a ctypes callback must not raise into MuJoCo
            log.error(f"hdm_mj reference path: {type(exc).__name__}: {exc}")

    def act_dot(m_addr, d_addr, instance):
        run(d_addr, instance, B.MODE_ACT_DOT)

    def compute(m_addr, d_addr, instance, capability):
        run(d_addr, instance, B.MODE_COMPUTE)

    def reset(m_addr, state, plugin_data, instance):
        if plugin_data:
            reference.reset_block(int(plugin_data))

    def copy(dest, m_addr, src, instance):
        _, a = _ref_lookup(dest, instance)
        _, b = _ref_lookup(src, instance)
        if a is not None and b is not None:
            reference.copy_block(a[0], b[0])

    return {"actuator_act_dot": _STAGE(act_dot), "compute": _COMPUTE(compute), "reset": _RESET(reset),
            "copy": _COPY(copy)}


def _register_reference(names: dict[str, str]) -> dict:
    from . import stages

    nstate = ctypes.CFUNCTYPE(ctypes.c_int, _VP, ctypes.c_int)(lambda m, i: 0)
    slots = {}
    for plugin, registered in names.items():
        slots[registered] = _register_struct(registered, ATTRIBUTES[plugin],
                                             {"init": _ref_init(plugin), "nstate": nstate, **_ref_callbacks()})
    _ = stages  # the reference stages reuse the signal laws of .stages
    return slots


def make_data(model: mujoco.MjModel) -> mujoco.MjData:
    """``mujoco.MjData(model)``, with the blocks of reference-path instances made and registered.

    For the fast path this is plain ``MjData``; the reference path needs it (see the module text).
    Raises :class:`PluginError` when an instance's config or actuators are wrong.
    """
    _local.pending = []
    try:
        with errors_carried():
            d = mujoco.MjData(model)
    except ValueError as exc:
        raise PluginError(last_init_error() or str(exc)) from None
    finally:
        entries, _local.pending = _local.pending, None
    if not entries:
        return d
    d_addr = entries[0][0]
    view = ModelView(model)
    items, addresses = {}, []
    for _, instance, plugin, cfg in entries:
        setup = prepare(plugin, view, instance, cfg, reference=True)
        blk = B.allocate_block(PARAMS[plugin], setup.n_scratch)
        _fill_block(setup, blk, counter=0)
        d.plugin_data[instance] = blk.address
        items[instance] = (blk, setup)
        addresses.append(blk.address)
    _ref_data[d_addr] = (weakref.ref(d), items)
    weakref.finalize(d, _forget_reference_data, d_addr, addresses)
    return d


def _forget_reference_data(d_addr: int, addresses: list[int]) -> None:
    _ref_data.pop(d_addr, None)
    for a in addresses:
        B.free_block(a)


def instance_block(data: mujoco.MjData, instance: int, plugin: str) -> B.Block | None:
    """The block of ``instance`` in ``data`` (None before init made one)."""
    addr = int(data.plugin_data[instance]) if instance < data.plugin_data.size else 0
    return B.Block(addr, PARAMS[plugin]) if addr else None


# -- registration ---------------------------------------------------------------------------

def _probe_layout() -> tuple[Layout | None, str]:
    """Build the layout and check it on a probe model whose plugin init hands over the raw pointers."""
    seen = []
    init = _INIT(lambda m, d, i: seen.append((m, d)) or 0)
    _register_struct(PROBE, (), {"init": init, "nstate": ctypes.CFUNCTYPE(ctypes.c_int, _VP, ctypes.c_int)(lambda m, i: 0),
                                 "reset": _RESET(lambda *a: None), "compute": _COMPUTE(lambda *a: None)})
    try:
        _check_struct_against_header()
        layout = build_layout()
        xml = (f'<mujoco><option timestep="0.00123" gravity="0.1 -0.2 -9.7" integrator="RK4"/>'
               f'<extension><plugin plugin="{PROBE}"><instance name="probe"/></plugin></extension>'
               '<worldbody><body name="b"><joint name="j" type="slide"/><geom size=".1" mass="2"/><site name="s"/>'
               '</body><body name="c" pos="0 0 1"><joint type="hinge"/><geom size=".1" mass="1"/></body></worldbody>'
               f'<actuator><general joint="j" dyntype="filter" gear="2"/><plugin joint="j" plugin="{PROBE}" '
               'instance="probe" actdim="2"/></actuator><keyframe><key name="k"/></keyframe></mujoco>')
        m = mujoco.MjModel.from_xml_string(xml)
        seen.clear()
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        if len(seen) != 1:
            raise LayoutError(f"probe init ran {len(seen)} times for one MjData")
        check_layout(layout, m, d, *seen[0])
        return layout, ""
    except (LayoutError, AttributeError, KeyError, TypeError) as exc:
        return None, str(exc)


def _route_warnings() -> None:
    """MuJoCo's warnings to the ``mujoco`` logger (not MUJOCO_LOG.TXT), unless someone set a handler."""
    lib = B.libmujoco()
    slot = ctypes.c_void_p.in_dll(lib, "mju_user_warning")
    if slot.value:
        return
    logger = logging.getLogger("mujoco")

    def warn(msg):
        logger.warning(msg.decode(errors="replace") if msg else "")

    handler = _WARNING(warn)
    _keep.append(handler)
    slot.value = ctypes.cast(handler, _VP).value


def register() -> Registration:
    """Register the hdm-mj plugins once per process (idempotent); returns how."""
    global _registration
    with _reg_lock:
        if _registration is not None:
            return _registration
        _route_warnings()
        layout, reason = _probe_layout()
        if layout is not None:
            slots = _register_fast(layout)
            slots.update(_register_reference({p: reference_name(p) for p in PLUGIN_NAMES}))
            _registration = Registration("fast", layout, slots=slots)
        else:
            import warnings

            warnings.warn(f"hdm_mj: MuJoCo {mujoco.__version__}: the struct layout check failed ({reason}); the "
                          f"mounts run on the Python reference path (correct, slower; only data made by "
                          f"hdm_mj.mj.make_data get mount forces)", RuntimeWarning, stacklevel=2)
            slots = _register_reference({p: p for p in PLUGIN_NAMES})
            slots.update(_register_reference({p: reference_name(p) for p in PLUGIN_NAMES}))
            _registration = Registration("reference", None, reason, slots)
        return _registration
