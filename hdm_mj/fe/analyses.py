"""The FE analyses of the paper's section 4, each on the parts it concerns.

1. :func:`rubber_static`: the rubber spring's force-deflection with the upper chamber holding air at
   atmospheric pressure (the paper's Fig. 4 and its A_p model), and the equivalent piston area
   A_p(x) = -dV/dx from the consistent tangent of the equilibrium path (Fig. 9);
2. :func:`mount_static`: the same stroke with the chamber full of fluid, joined to the lower chamber
   with the fluid at rest (what a quasi-static test of the mount measures, and what
   ``hdm-mj static`` must reproduce from the identified file);
3. :func:`upper_chamber`: at a preload, the head held at that preload's deflection of the filled
   mount, fluid added to and removed from the upper chamber by volume control (Table 2, Fig. 7),
   with the decoupler membrane's contact onset;
4. :func:`lower_chamber`: the lower diaphragm's pressure-volume curve both ways, with its contact
   onsets against the track body and the lower body (Fig. 11).

All results are SI. The states are those the solver converged to; nothing is extrapolated.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import PchipInterpolator

from ..errors import ParameterError
from ..units import in_unit
from .geometry import Geometry, Part
from .mesh import mesh_part
from .model import FEModel
from .solver import Control, FEError, advance, solve_increment

__all__ = ["Problem", "StaticResult", "PVCurve", "upper_problem", "lower_problem", "rubber_static", "mount_static",
           "upper_chamber", "lower_chamber", "preload_deflection"]


@dataclass
class Problem:
    """An FE model of some parts with its unloaded state (restored between analyses)."""

    parts: list
    model: FEModel
    initial: dict
    volume0: float  # chamber volume (the model's measure) in the unloaded state

    def reset(self) -> None:
        self.model.restore(self.initial)

    def layout(self) -> list:
        """(part name, role, cells in the model's point numbering) per part, for drawing deformed meshes."""
        m = self.model
        return [(pm.part.name, pm.part.role, pm.cells + m.offsets[pm.part.name]) for pm in m.meshes]

    @property
    def cells(self) -> int:
        return sum(len(m.cells) for m in self.model.meshes)


def _problem(parts: list[Part], geometry: Geometry, size_factor: float) -> Problem:
    meshes = [mesh_part(p, size_factor=size_factor) for p in parts]
    model = FEModel(meshes, geometry.planes_for(parts))
    return Problem(parts, model, model.checkpoint(), model.chamber_volume())


def upper_problem(geometry: Geometry, *, size_factor: float = 1.0) -> Problem:
    """The rubber spring and the decoupler membrane (if any): the walls of the upper chamber."""
    parts = [geometry.spring] + ([geometry.decoupler] if geometry.decoupler else [])
    return _problem(parts, geometry, size_factor)


def lower_problem(geometry: Geometry, *, size_factor: float = 1.0) -> Problem:
    return _problem([geometry.diaphragm], geometry, size_factor)


@dataclass
class StaticResult:
    """Force-deflection of the spring (compression positive) and the chamber along it."""

    filled: bool
    deflection: np.ndarray  # m
    force: np.ndarray  # N
    pressure: np.ndarray  # Pa (0 for the air-filled chamber)
    volume_change: np.ndarray  # m^3, upper chamber volume minus the unloaded one
    piston_area: np.ndarray | None  # m^2 (rubber_static only)
    contact_deflection: float | None  # m, where the spring first touches a rigid plane (None: not in the stroke)
    iterations: np.ndarray
    control: Control
    shapes: list = field(default_factory=list)  # deformed points (r, z) at each deflection, for figures
    states: list = field(default_factory=list)  # model checkpoints at each deflection (mount_static)


def _deflections(geometry: Geometry) -> np.ndarray:
    a = geometry.analysis
    n = int(round(a.stroke / a.step))
    return np.linspace(0.0, a.stroke, n + 1)


def _spring_gap(problem: Problem) -> float:
    name = problem.parts[0].name
    gaps = [g for (pl, part), g in problem.model.contact_gaps().items() if part == name]
    return min(gaps) if gaps else np.inf


def _onset(x: np.ndarray, gap: np.ndarray) -> float | None:
    """Where a gap (sampled along x) first closes. The penalty contact holds a closed gap at about zero,
    so the onset is extrapolated from the last two open samples (the approach rate), within the step."""
    hit = np.nonzero(gap <= 0.0)[0]
    if hit.size == 0:
        return None
    i = int(hit[0])
    if i == 0:
        return float(x[0])
    if i == 1 or gap[i - 2] <= gap[i - 1]:  # no approach rate known: interpolate in the step
        return float(x[i - 1] + (x[i] - x[i - 1]) * gap[i - 1] / (gap[i - 1] - gap[i]))
    rate = (gap[i - 2] - gap[i - 1]) / (x[i - 1] - x[i - 2])
    return float(min(x[i - 1] + gap[i - 1] / rate, x[i]))


def _static(problem: Problem, geometry: Geometry, control0: Control, *, filled: bool) -> StaticResult:
    problem.reset()
    m = problem.model
    xs = _deflections(geometry)
    rows, gaps, shapes, states = [], [], [], []
    prev = control0
    what = "mount static (filled)" if filled else "rubber static (air in the chamber)"
    for x in xs:
        ctl = Control(x, control0.kind, control0.target, control0.volume_ref, control0.law)
        sol = advance(m, prev, ctl, what=f"{what} at {in_unit(x, 'mm'):.3f} mm", tangent=not filled)
        prev = ctl
        rows.append((sol.force, sol.pressure, sol.volume - problem.volume0,
                     np.nan if sol.dvolume_ddeflection is None else -sol.dvolume_ddeflection, sol.iterations))
        gaps.append(_spring_gap(problem))
        if filled:
            states.append(m.checkpoint())
        shapes.append(m.deformed_rz())
    F, p, dV, ap, it = (np.array(c) for c in zip(*rows))
    return StaticResult(filled, xs, F, p, dV, None if filled else ap, _onset(xs, np.array(gaps)), it.astype(int),
                        control0, shapes, states)


def rubber_static(problem: Problem, geometry: Geometry) -> StaticResult:
    """Force-deflection and A_p(x) with air at atmospheric pressure in the upper chamber."""
    return _static(problem, geometry, Control(0.0, "pressure", 0.0), filled=False)


def mount_static(problem: Problem, geometry: Geometry, lower_law) -> StaticResult:
    """Force-deflection with the upper chamber full, joined to the lower chamber (fluid at rest).

    ``lower_law(v)`` gives the lower chamber's (pressure, dp/dv) for the volume v it has received.
    """
    ctl = Control(0.0, "coupled", 0.0, problem.volume0, lower_law)
    return _static(problem, geometry, ctl, filled=True)


def preload_deflection(curve: StaticResult, preload: float) -> float:
    """Deflection at which the filled mount carries ``preload`` (monotone interpolation of its curve)."""
    if preload == 0:
        return 0.0
    if not preload <= curve.force[-1]:
        raise ParameterError(f"preload {preload:g} N exceeds the mount's force at the end of the stroke "
                             f"({curve.force[-1]:.1f} N at {in_unit(curve.deflection[-1], 'mm'):g} mm): raise analysis.stroke")
    if np.any(np.diff(curve.force) <= 0):
        raise FEError("the filled mount's force does not rise along the stroke: cannot place the preloads")
    return float(PchipInterpolator(curve.force, curve.deflection)(preload))


@dataclass
class PVCurve:
    """Pressure change against fluid volume added (negative: removed) at a fixed head deflection."""

    preload: float  # N (upper chamber) or nan (lower chamber)
    deflection: float  # m
    base_pressure: float  # Pa, the chamber pressure before fluid is added or removed
    volume: np.ndarray  # m^3, ascending, 0 included
    pressure: np.ndarray  # Pa, change from base_pressure
    onsets: dict  # plane name -> volume (m^3) of first contact of the watched part (None: none in the range)
    contact: dict  # plane name -> bool array along volume (watched part touching)
    shapes: dict = field(default_factory=dict)  # "removed" / "added": deformed points (r, z) at the range's ends
    watched: str = ""  # the part whose contact ``onsets`` and ``contact`` follow


def _volume_sweep(problem: Problem, start: Control, volumes: np.ndarray, watch: str, *, what: str):
    """Volume-controlled increments from ``start`` (its state current) through ``volumes`` (monotone)."""
    m = problem.model
    prev = start
    out = []
    for v in volumes:
        ctl = Control(start.deflection, "volume", float(v), start.volume_ref)
        sol = advance(m, prev, ctl, what=f"{what}, {in_unit(v, 'mm^3'):+.0f} mm^3")
        prev = ctl
        gaps = {pl: g for (pl, part), g in m.contact_gaps().items() if part == watch}
        out.append((sol.volume - start.volume_ref, sol.pressure, gaps))
    return out


def _pv(problem: Problem, x: float, base: dict, added: float, removed: float, n: int, watch: str, what: str,
        preload: float) -> PVCurve:
    """Add then (from the same base state) remove fluid; assemble one ascending p-V curve."""
    m = problem.model
    m.restore(base)
    v_ref, p0 = m.chamber_volume(), m.pressure
    start = Control(x, "volume", 0.0, v_ref)
    solve_increment(m, start)  # the base state, re-converged under volume control
    base = m.checkpoint()
    base_gaps = {pl: g for (pl, part), g in m.contact_gaps().items() if part == watch}
    shapes = {}
    up = _volume_sweep(problem, start, np.linspace(0, added, n + 1)[1:], watch, what=f"{what}: adding") if added else []
    shapes["added"] = m.deformed_rz()
    m.restore(base)
    down = (_volume_sweep(problem, start, -np.linspace(0, removed, n + 1)[1:], watch, what=f"{what}: removing")
            if removed else [])
    shapes["removed"] = m.deformed_rz()
    rows = down[::-1] + [(0.0, p0, base_gaps)] + up
    V = np.array([r[0] for r in rows])
    P = np.array([r[1] for r in rows]) - p0
    planes = sorted({pl for r in rows for pl in r[2]})
    contact, onsets = {}, {}
    for pl in planes:
        g = np.array([r[2][pl] for r in rows])
        contact[pl] = g <= 0.0
        i0 = len(down)
        onset_up = _onset(V[i0:], g[i0:])
        onset_down = _onset(-V[: i0 + 1][::-1], g[: i0 + 1][::-1])
        onsets[pl] = onset_up if onset_up is not None else (-onset_down if onset_down is not None else None)
    return PVCurve(preload, x, p0, V, P, onsets, contact, shapes, watch)


def upper_chamber(problem: Problem, geometry: Geometry, mount: StaticResult, preload: float) -> PVCurve:
    """Upper chamber p-V at ``preload``: the head at that preload's deflection of the filled mount."""
    x = preload_deflection(mount, preload)
    i = int(np.searchsorted(mount.deflection, x, side="right") - 1)
    problem.model.restore(mount.states[i])
    c = mount.control
    advance(problem.model, Control(float(mount.deflection[i]), c.kind, c.target, c.volume_ref, c.law),
            Control(x, c.kind, c.target, c.volume_ref, c.law), what=f"upper chamber at {preload:g} N: reaching "
            f"{in_unit(x, 'mm'):.3f} mm")
    a = geometry.analysis
    watch = (geometry.decoupler or geometry.spring).name
    return _pv(problem, x, problem.model.checkpoint(), a.upper_added, a.upper_removed, a.volume_increments, watch,
               f"upper chamber at {preload:g} N", preload)


def lower_chamber(problem: Problem, geometry: Geometry) -> PVCurve:
    """The lower diaphragm's p-V curve, fluid pushed in (positive) and drawn out."""
    problem.reset()
    a = geometry.analysis  # the geometry reader made sure both volumes are given with a diaphragm
    return _pv(problem, 0.0, problem.initial, a.lower_added, a.lower_removed, a.volume_increments,
               geometry.diaphragm.name, "lower chamber", float("nan"))
