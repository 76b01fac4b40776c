"""Mount parameter files (TOML with units) and the validated SI parameter sets they give.

Two forms are accepted:

- the **classic lumped** form, exactly these keys, each a quantity::

      [rubber]        stiffness, damping
      [piston]        area
      [upper_chamber] compliance | volumetric_stiffness
      [lower_chamber] compliance | volumetric_stiffness
      [track]         inertance, resistance, quadratic_resistance (optional, default 0)

  track pressure loss = resistance * Q + quadratic_resistance * Q |Q|;

- the **identified** form of the paper's section 4 (curves, tables, track geometry and fluid,
  Table 2 preload data); see ``data/wang2005.toml`` for every key and its meaning.

A quantity is a number (SI) or a string with units (``"155.36 N/mm"``); a table is
``{ values = [...], unit = "mm" }`` or a list of numbers (SI). Top-level ``name`` and
``description`` strings are optional. Every error names the file, the field, the value and what was
expected.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from ..units import ParameterError, to_si
from .chamber import LowerChamber, UpperChamberTable
from .curves import MonotoneCurve
from .fluid import GLYCOL_WATER_50, Fluid
from .rubber import MaxwellFit, fit_maxwell
from .track import TrackGeometry

__all__ = ["LumpedMount", "IdentifiedMount", "RubberMount", "MountParams", "load_mount", "bundled_mounts",
           "ParameterError"]


@dataclass(frozen=True)
class LumpedMount:
    """Classic linear lumped HDM (SI): the model of the paper's Fig. 3(a) with constant parameters."""

    name: str
    rubber_stiffness: float  # N/m
    rubber_damping: float  # N s/m
    piston_area: float  # m^2
    upper_compliance: float  # m^3/Pa
    lower_compliance: float  # m^3/Pa
    track_inertance: float  # kg/m^4
    track_resistance: float  # Pa s/m^3
    track_quadratic_resistance: float = 0.0  # Pa s^2/m^6
    description: str = ""
    source: str = ""
    kind = "lumped"

    def track_frequency(self) -> float:
        """Blocked-top track natural frequency sqrt((K_up + K_low)/I_f) / 2 pi (Hz)."""
        return math.sqrt((1 / self.upper_compliance + 1 / self.lower_compliance) / self.track_inertance) / (2 * math.pi)

    def check_preload(self, preload: float) -> None:
        if preload < 0:
            raise ParameterError(f"{self.name}: preload {preload:g} N must be >= 0 (compression)")


@dataclass(frozen=True)
class IdentifiedMount:
    """The HDM of the paper's Fig. 3(c) with the identified laws of its section 4 (SI)."""

    name: str
    static_curve: MonotoneCurve  # deflection (m, compression +) -> force (N)
    piston_curve: MonotoneCurve  # deflection (m) -> equivalent piston area (m^2)
    upper: UpperChamberTable
    lower: LowerChamber
    track: TrackGeometry
    fluid: Fluid
    maxwell: MaxwellFit | None = None
    dynamic_table: dict | None = None  # frequency (Hz), k_abs (N/m), loss_deg, preload (N)
    rubber_damping: float = 0.0  # N s/m, a parallel viscous damper (0 when the Maxwell fit covers it)
    description: str = ""
    source: str = ""
    kind = "identified"

    def track_frequency(self, preload: float = 800.0) -> float:
        """Blocked-top track natural frequency at ``preload``, small amplitude (Hz)."""
        k_up = self.upper.stiffness_at(preload)[0]
        return math.sqrt((k_up + self.lower.stiffness) / self.track.inertance(self.fluid)) / (2 * math.pi)

    def check_preload(self, preload: float) -> None:
        self.upper.stiffness_at(preload)  # raises outside Table 2


MountParams = LumpedMount | IdentifiedMount


@dataclass(frozen=True)
class RubberMount:
    """A plain rubber mount: three rates along its local axes (N/m) and a loss angle (SI).

    The local axes are the mount's base frame in the scene (the refsite's orientation); damping is
    viscous, c = k tan(loss angle) / (2 pi f_ref), so the loss angle is exact at ``reference_hz``.
    """

    name: str
    rates: dict  # axis -> N/m, for the axes given (x, y, z)
    loss_angle_deg: float = 0.0
    reference_hz: float = 15.0
    description: str = ""
    source: str = ""
    kind = "rubber"

    def damping(self, axis: str) -> float:
        return self.rates[axis] * math.tan(math.radians(self.loss_angle_deg)) / (2 * math.pi * self.reference_hz)


def bundled_mounts() -> list[str]:
    """Names of the parameter sets shipped with the package."""
    return sorted(p.name[:-5] for p in resources.files("hdm_mj.mount.data").iterdir() if p.name.endswith(".toml"))


def load_mount(spec: str | Path) -> MountParams:
    """Load a bundled parameter set by name, or a TOML file by path."""
    spec_s = str(spec)
    if not spec_s.endswith(".toml") and spec_s in bundled_mounts():
        res = resources.files("hdm_mj.mount.data") / f"{spec_s}.toml"
        return parse_mount(tomllib.loads(res.read_text()), where=f"bundled mount '{spec_s}'", default_name=spec_s)
    path = Path(spec)
    if not path.exists():
        raise ParameterError(
            f"mount '{spec}': no such file, and not a bundled parameter set (bundled: {', '.join(bundled_mounts())})"
        )
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: not valid TOML: {exc}") from None
    return parse_mount(data, where=str(path), default_name=path.stem)


class _Reader:
    def __init__(self, data: dict, where: str):
        self.data, self.where = data, where
        self.used: set[str] = set()

    def section(self, name: str, *, required: bool = True) -> dict:
        sec = self.data.get(name)
        if sec is None:
            if required:
                raise ParameterError(f"{self.where}: missing section [{name}]")
            return {}
        if not isinstance(sec, dict):
            raise ParameterError(f"{self.where}: '{name}' must be a section [{name}], got {sec!r}")
        return sec

    def qty(self, sec: str, key: str, unit: str, *, default=None, positive=False, nonneg=False, required=True):
        d = self.section(sec, required=required)
        fld = f"{sec}.{key}"
        if key not in d:
            if default is not None or not required:
                return default
            raise ParameterError(f"{self.where}: missing field '{fld}' (a quantity in {unit})")
        v = to_si(d[key], unit, where=self.where, field=fld)
        if positive and not v > 0:
            raise ParameterError(f"{self.where}: field '{fld}' = {d[key]!r}: expected a positive value")
        if nonneg and v < 0:
            raise ParameterError(f"{self.where}: field '{fld}' = {d[key]!r}: expected a value >= 0")
        return v

    def table(self, sec: str, key: str, unit: str, *, increasing=False, positive=False, required=True):
        d = self.section(sec, required=required)
        fld = f"{sec}.{key}"
        if key not in d:
            if not required:
                return None
            raise ParameterError(f"{self.where}: missing table '{fld}' ({{ values = [...], unit = \"...\" }})")
        raw = d[key]
        if isinstance(raw, dict):
            if set(raw) - {"values", "unit"} or "values" not in raw:
                raise ParameterError(f"{self.where}: table '{fld}' must be {{ values = [...], unit = \"...\" }}, got keys {sorted(raw)}")
            unit_in = raw.get("unit")
            vals = raw["values"]
        else:
            unit_in, vals = None, raw
        if not isinstance(vals, list) or len(vals) < 2:
            raise ParameterError(f"{self.where}: table '{fld}' = {vals!r}: expected a list of at least two numbers")
        out = []
        for i, v in enumerate(vals):
            if isinstance(v, bool) or not isinstance(v, (int, float, str)):
                raise ParameterError(f"{self.where}: table '{fld}'[{i}] = {v!r}: expected a number")
            if unit_in is not None and isinstance(v, (int, float)):
                v = f"{v} {unit_in}"
            out.append(to_si(v, unit, where=self.where, field=f"{fld}[{i}]"))
        arr = np.array(out)
        if increasing and np.any(np.diff(arr) <= 0):
            i = int(np.argmax(np.diff(arr) <= 0))
            raise ParameterError(
                f"{self.where}: table '{fld}' must increase strictly; entry {i + 1} ({vals[i + 1]!r}) "
                f"does not exceed entry {i} ({vals[i]!r})"
            )
        if positive and np.any(arr <= 0):
            i = int(np.argmax(arr <= 0))
            raise ParameterError(f"{self.where}: table '{fld}'[{i}] = {vals[i]!r}: expected a positive value")
        return arr

    def same_length(self, a, b, fa: str, fb: str):
        if len(a) != len(b):
            raise ParameterError(f"{self.where}: tables '{fa}' ({len(a)} values) and '{fb}' ({len(b)} values) must have the same length")


def _name_and_description(data, where, default_name):
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise ParameterError(f"{where}: top-level '{key}' = {data[key]!r}: expected a string")
    return data.get("name", default_name), data.get("description", "")


def parse_mount(data: dict, *, where: str, default_name: str = "mount") -> MountParams:
    """Validate a parsed TOML document and return the SI parameter set."""
    name, desc = _name_and_description(data, where, default_name)
    kind = data.get("kind")
    if kind is not None and kind not in ("hdm", "rubber"):
        raise ParameterError(f"{where}: top-level 'kind' = {kind!r}: expected 'hdm' (default) or 'rubber'")
    if kind == "rubber":
        return _parse_rubber(data, where, name, desc)
    rubber = data.get("rubber")
    if not isinstance(rubber, dict):
        raise ParameterError(f"{where}: missing section [rubber]")
    if "stiffness" in rubber:
        return _parse_lumped(data, where, name, desc)
    return _parse_identified(data, where, name, desc)


def _parse_rubber(data, where, name, desc) -> RubberMount:
    r = _Reader(data, where)
    extra = set(data) - {"name", "description", "kind", "rates", "damping"}
    if extra:
        raise ParameterError(f"{where}: unknown top-level keys {sorted(extra)} for a rubber mount "
                             f"(known: kind, name, description, [rates], [damping])")
    rates_sec = r.section("rates")
    bad = set(rates_sec) - {"x", "y", "z"}
    if bad or not rates_sec:
        raise ParameterError(f"{where}: [rates] takes x, y and/or z (local axes), got {sorted(rates_sec)}")
    rates = {ax: r.qty("rates", ax, "N/m", positive=True) for ax in ("x", "y", "z") if ax in rates_sec}
    loss = math.degrees(r.qty("damping", "loss_angle", "radian", default=0.0, nonneg=True, required=False))
    if not 0 <= loss < 90:
        raise ParameterError(f"{where}: field 'damping.loss_angle' = {loss:g} deg: expected 0 to 90 deg")
    f_ref = r.qty("damping", "frequency", "Hz", default=15.0, positive=True, required=False)
    return RubberMount(name, rates, loss, f_ref, desc, where)


LUMPED_KEYS = {
    "rubber": {"stiffness", "damping"},
    "piston": {"area"},
    "upper_chamber": {"compliance", "volumetric_stiffness"},
    "lower_chamber": {"compliance", "volumetric_stiffness"},
    "track": {"inertance", "resistance", "quadratic_resistance"},
}


def _compliance(r: _Reader, sec: str) -> float:
    d = r.section(sec)
    has_c, has_k = "compliance" in d, "volumetric_stiffness" in d
    if has_c == has_k:
        raise ParameterError(f"{r.where}: section [{sec}] needs exactly one of 'compliance' (m^3/Pa) and 'volumetric_stiffness' (Pa/m^3)")
    if has_c:
        return r.qty(sec, "compliance", "m**3/Pa", positive=True)
    return 1.0 / r.qty(sec, "volumetric_stiffness", "Pa/m**3", positive=True)


def _parse_lumped(data, where, name, desc) -> LumpedMount:
    r = _Reader(data, where)
    for sec, keys in LUMPED_KEYS.items():
        extra = set(r.section(sec)) - keys
        if extra:
            raise ParameterError(f"{where}: section [{sec}] of a lumped mount has unknown keys {sorted(extra)}; allowed: {sorted(keys)}")
    extra_sections = set(data) - set(LUMPED_KEYS) - {"name", "description"}
    if extra_sections:
        raise ParameterError(f"{where}: unknown top-level keys {sorted(extra_sections)} for a lumped mount")
    return LumpedMount(
        name=name,
        description=desc,
        source=where,
        rubber_stiffness=r.qty("rubber", "stiffness", "N/m", positive=True),
        rubber_damping=r.qty("rubber", "damping", "N*s/m", nonneg=True),
        piston_area=r.qty("piston", "area", "m**2", positive=True),
        upper_compliance=_compliance(r, "upper_chamber"),
        lower_compliance=_compliance(r, "lower_chamber"),
        track_inertance=r.qty("track", "inertance", "kg/m**4", positive=True),
        track_resistance=r.qty("track", "resistance", "Pa*s/m**3", nonneg=True),
        track_quadratic_resistance=r.qty("track", "quadratic_resistance", "Pa*s**2/m**6", default=0.0, nonneg=True),
    )


def _parse_identified(data, where, name, desc) -> IdentifiedMount:
    r = _Reader(data, where)
    known = {"name", "description", "rubber", "piston", "upper_chamber", "lower_chamber", "track", "fluid"}
    extra = set(data) - known
    if extra:
        raise ParameterError(f"{where}: unknown top-level keys {sorted(extra)} (known: {sorted(known)})")
    # rubber static curve
    x = r.table("rubber", "static_deflection", "m", increasing=True)
    F = r.table("rubber", "static_force", "N", increasing=True)
    r.same_length(x, F, "rubber.static_deflection", "rubber.static_force")
    static = MonotoneCurve(x, F, name=f"{where}: rubber static curve")
    damping = r.qty("rubber", "damping", "N*s/m", default=0.0, nonneg=True)
    # piston area
    xp = r.table("piston", "deflection", "m", increasing=True)
    ap = r.table("piston", "area", "m**2", positive=True)
    r.same_length(xp, ap, "piston.deflection", "piston.area")
    piston = MonotoneCurve(xp, ap, name=f"{where}: piston area")
    # upper chamber, Table 2
    up = "upper_chamber"
    P = r.table(up, "preload", "N", increasing=True)
    cols = {k: r.table(up, k, "Pa/m**3", positive=True) for k in ("stiffness_added", "stiffness_added_contact", "stiffness_removed")}
    for k, v in cols.items():
        r.same_length(P, v, f"{up}.preload", f"{up}.{k}")
    upper = UpperChamberTable(P, cols["stiffness_added"], cols["stiffness_added_contact"], cols["stiffness_removed"],
                              r.qty(up, "contact_volume", "m**3", positive=True))
    lo = "lower_chamber"
    lower = LowerChamber(
        stiffness=r.qty(lo, "volumetric_stiffness", "Pa/m**3", positive=True),
        contact_volume_track=r.qty(lo, "contact_volume_track", "m**3", default=-math.inf),
        contact_volume_body=r.qty(lo, "contact_volume_body", "m**3", default=math.inf),
        contact_stiffness=r.qty(lo, "contact_stiffness", "Pa/m**3", default=0.0, nonneg=True),
        contact_width=r.qty(lo, "contact_width", "m**3", default=1e-7, positive=True),
    )
    if not lower.contact_volume_track < 0 < lower.contact_volume_body:
        raise ParameterError(f"{where}: [lower_chamber] needs contact_volume_track < 0 < contact_volume_body")
    tr = "track"
    track = TrackGeometry(
        length=r.qty(tr, "length", "m", positive=True),
        area=r.qty(tr, "area", "m**2", positive=True),
        wetted_perimeter=r.qty(tr, "wetted_perimeter", "m", positive=True),
        roughness=r.qty(tr, "roughness", "m", default=0.0, nonneg=True),
        chamber_area=r.qty(tr, "chamber_area", "m**2", default=math.inf, positive=True),
        bend_angle_deg=math.degrees(r.qty(tr, "bend_angle", "radian", default=0.0, nonneg=True)),
        bend_radius=r.qty(tr, "bend_radius", "m", default=math.inf, positive=True),
    )
    if track.chamber_area < track.area:
        raise ParameterError(f"{where}: track.chamber_area must not be smaller than track.area")
    fl = r.section("fluid", required=False)
    fluid = GLYCOL_WATER_50 if not fl else Fluid(
        density=r.qty("fluid", "density", "kg/m**3", default=GLYCOL_WATER_50.density, positive=True),
        kinematic_viscosity=r.qty("fluid", "kinematic_viscosity", "m**2/s", default=GLYCOL_WATER_50.kinematic_viscosity, positive=True),
        name=str(fl.get("name", "fluid")),
    )
    # dynamic characteristics of the rubber spring (no fluid) -> Maxwell branches
    dyn = r.section("rubber", required=True).get("dynamic")
    maxwell = None
    table = None
    if dyn is not None:
        if not isinstance(dyn, dict):
            raise ParameterError(f"{where}: 'rubber.dynamic' must be a section [rubber.dynamic]")
        sub = _Reader({"rubber.dynamic": dyn}, where)
        sec = "rubber.dynamic"
        f = sub.table(sec, "frequency", "Hz", increasing=True, positive=True)
        k = sub.table(sec, "dynamic_stiffness", "N/m", positive=True)
        loss = sub.table(sec, "loss_angle", "radian")
        sub.same_length(f, k, f"{sec}.frequency", f"{sec}.dynamic_stiffness")
        sub.same_length(f, loss, f"{sec}.frequency", f"{sec}.loss_angle")
        loss_deg = np.degrees(loss)
        if np.any((loss_deg < 0) | (loss_deg >= 90)):
            raise ParameterError(f"{where}: 'rubber.dynamic.loss_angle' values must lie in [0, 90) degrees")
        pre = sub.qty(sec, "preload", "N", nonneg=True)
        branches = dyn.get("branches", 5)
        if isinstance(branches, bool) or not isinstance(branches, int) or not 1 <= branches <= 12:
            raise ParameterError(f"{where}: field 'rubber.dynamic.branches' = {branches!r}: expected an integer 1..12")
        d0 = static_deflection(static, piston, upper, lower, pre) if pre > 0 else 0.0
        k0 = float(static.slope(d0))
        if np.any(k * np.cos(loss) <= k0 * 0.999):
            raise ParameterError(
                f"{where}: 'rubber.dynamic.dynamic_stiffness' storage part falls below the static tangent "
                f"stiffness {k0 / 1e3:.1f} N/mm at the {pre:g} N preload: not a passive viscoelastic solid"
            )
        maxwell = fit_maxwell(f, k, loss_deg, k0, branches=branches)
        table = {"frequency": f, "k_abs": k, "loss_deg": loss_deg, "preload": pre}
    return IdentifiedMount(
        name=name, description=desc, source=where, static_curve=static, piston_curve=piston, upper=upper,
        lower=lower, track=track, fluid=fluid, maxwell=maxwell, dynamic_table=table, rubber_damping=damping,
    )


def static_deflection(static: MonotoneCurve, piston: MonotoneCurve, upper: UpperChamberTable, lower: LowerChamber,
                      preload: float) -> float:
    """Deflection at which the mount carries ``preload`` with the fluid at rest (see ``model.equilibrium``)."""
    from .model import _equilibrium_parts

    return _equilibrium_parts(static, piston, upper, lower, preload)[0]
