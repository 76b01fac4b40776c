"""Units at the edge: parse quantities from files and CLI arguments, report in engineering units.

Inside the package everything is SI. Parameter files, the CLI, CSV columns, figures, summaries and
recordings use what engineers use (N/mm, mm, Hz, degrees, kPa, cm^3); the conversions live here
and nowhere else:

- :func:`to_si` reads a file or argument value (a number meaning SI, a string with units read by
  pint, or a pint Quantity) into SI; :func:`accepts_quantities` makes a public function's physical
  arguments take Quantities (the one place the Python API converts them);
- :func:`in_unit` turns an SI value into one of the engineering units of :data:`ENGINEERING_UNITS`
  (``in_unit(1e-3, "mm") == 1.0``), :func:`from_unit` the other way;
- :func:`column_name` spells a CSV column with its unit (``column_name("force", "N")`` ->
  ``"force_N"``, ``column_name("stiffness", "N/mm")`` -> ``"stiffness_N_per_mm"``);
- :func:`to_kelvin` reads a temperature (``"20 degC"``, ``"293.15 K"``); temperatures need their
  unit, since a bare 20 would mean 20 K; :func:`in_celsius` reports one.

NaN and infinite values are refused wherever a value enters (``to_si``, ``to_kelvin``): a file or
argument that says ``nan`` is a mistake, never a number to compute with.
"""

from __future__ import annotations

import functools
import inspect
import math
import re
from functools import lru_cache

import numpy as np

from .errors import ParameterError

__all__ = ["ureg", "to_si", "accepts_quantities", "to_kelvin", "temperature_argument", "in_unit", "from_unit", "in_celsius", "column_name", "ENGINEERING_UNITS",
           "N_PER_MM", "MM", "ParameterError"]

N_PER_MM = 1e3  # N/m per N/mm
MM = 1e-3  # m per mm

#: SI value of one engineering unit (the units of reports, files and the CLI)
ENGINEERING_UNITS: dict[str, float] = {
    # length, velocity
    "m": 1.0, "mm": 1e-3, "um": 1e-6, "mm/s": 1e-3, "m/s": 1.0,
    # force, torque, stiffness, damping
    "N": 1.0, "kN": 1e3, "N m": 1.0, "N/mm": 1e3, "N/m": 1.0, "kN/m": 1e3, "N s/m": 1.0, "N m/rad": 1.0,
    # pressure, volume, flow
    "Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "cm^3": 1e-6, "mm^3": 1e-9, "cm^3/s": 1e-6, "Pa/mm^3": 1e9,
    # area
    "mm^2": 1e-6, "m^2": 1.0, "mm^2/s": 1e-6, "kg/m^4": 1.0,
    # time, frequency, angle, mass
    "s": 1.0, "ms": 1e-3, "Hz": 1.0, "rad": 1.0, "deg": math.pi / 180.0, "kg": 1.0, "%": 1e-2, "1": 1.0,
}


def _factor(unit: str) -> float:
    try:
        return ENGINEERING_UNITS[unit]
    except KeyError:
        raise ValueError(f"unit {unit!r} is not an engineering unit of hdm_mj.units "
                         f"(known: {', '.join(ENGINEERING_UNITS)})") from None


def in_unit(value, unit: str):
    """An SI value (scalar or array) expressed in ``unit`` (a key of :data:`ENGINEERING_UNITS`)."""
    f = _factor(unit)
    return value / f if f != 1.0 else value


def from_unit(value, unit: str):
    """A value given in ``unit`` (a key of :data:`ENGINEERING_UNITS`) in SI."""
    f = _factor(unit)
    return np.multiply(value, f) if not isinstance(value, (int, float)) else value * f


def column_name(quantity: str, unit: str) -> str:
    """A CSV column name carrying its unit: ``force_N``, ``K_abs_N_per_mm``, ``flow_cm3_per_s``."""
    _factor(unit)
    u = unit.replace("^", "").replace(" ", "_").replace("/", "_per_").replace("%", "pct")
    return f"{quantity}_{u}" if unit != "1" else quantity


@lru_cache(maxsize=1)
def _registry():
    import hashlib
    import pickle

    import pint
    from platformdirs import user_cache_path  # pint's own dependency, where its ":auto:" cache lives

    # The parsed definitions are cached on disk (pint's own cache): 0.03 s instead of 0.3 s per
    # process. One folder per pint installation: pint's cache keeps the paths of the files it parsed,
    # so one shared by two environments breaks in both when the first is deleted (FileNotFoundError
    # on the deleted environment's constants_en.txt, met here); a cache that cannot be read is
    # bypassed, never fatal.
    folder = user_cache_path("pint", appauthor=False) / hashlib.sha256(pint.__file__.encode()).hexdigest()[:16]
    try:
        return pint.UnitRegistry(cache_folder=folder)
    except (OSError, EOFError, ValueError, pickle.UnpicklingError):
        return pint.UnitRegistry()


class _LazyRegistry:
    def __getattr__(self, name):
        return getattr(_registry(), name)


ureg = _LazyRegistry()


_LEADING_NUMBER = re.compile(r"\s*[-+]?(\d|\.\d|nan\b|inf)", re.IGNORECASE)


def _finite(v: float, value, label: str) -> float:
    if not math.isfinite(v):
        raise ParameterError(f"{label} = {value!r}: expected a finite number, got {v!r}")
    return v


# -- plain units without pint -------------------------------------------------------------------
# A parameter file is a few hundred quantities in a handful of plain units; reading them through pint
# costs more than the whole static test (pint's import, which also imports dask, and its registry).
# Quantities written as a number and a product of the atoms below are converted here, exactly as
# pint converts them (tests/test_units.py compares the two); anything else goes to pint.

_KG, _M, _S = (1, 0, 0), (0, 1, 0), (0, 0, 1)
_NEWTON, _PASCAL, _HERTZ, _ONE = (1, 1, -2), (1, -1, -2), (0, 0, -1), (0, 0, 0)
#: SI factor and (kg, m, s) exponents of the unit atoms read without pint
_ATOMS: dict[str, tuple[float, tuple[int, int, int]]] = {
    "m": (1.0, _M), "mm": (1e-3, _M), "cm": (1e-2, _M), "um": (1e-6, _M), "km": (1e3, _M),
    "kg": (1.0, _KG), "g": (1e-3, _KG),
    "s": (1.0, _S), "ms": (1e-3, _S), "min": (60.0, _S),
    "Hz": (1.0, _HERTZ), "N": (1.0, _NEWTON), "kN": (1e3, _NEWTON),
    "Pa": (1.0, _PASCAL), "kPa": (1e3, _PASCAL), "MPa": (1e6, _PASCAL), "bar": (1e5, _PASCAL),
    "rad": (1.0, _ONE), "radian": (1.0, _ONE), "deg": (math.pi / 180.0, _ONE), "dimensionless": (1.0, _ONE),
}
_PLAIN_TERM = re.compile(r"\s*([*/]?)\s*([A-Za-z]+)(?:(?:\^|\*\*)([-+]?\d+))?")
_PLAIN_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(\S.*?)\s*$")


@lru_cache(maxsize=256)
def _plain_unit(text: str) -> tuple[float, tuple[int, int, int]] | None:
    """(SI factor, dimension) of a product of atoms such as ``Pa*s/m^3`` or ``N s/m`` (a ``/``
    divides by the next atom only, as pint reads it), or None where pint must read it."""
    factor, dim, pos = 1.0, [0, 0, 0], 0
    while pos < len(text):
        m = _PLAIN_TERM.match(text, pos)
        if m is None or m.end() == pos or m.group(2) not in _ATOMS or (pos == 0 and m.group(1)):
            return None
        f, d = _ATOMS[m.group(2)]
        p = int(m.group(3) or 1) * (-1 if m.group(1) == "/" else 1)
        factor *= f ** p
        dim = [a + p * b for a, b in zip(dim, d)]
        pos = m.end()
    return (factor, tuple(dim)) if pos else None


def _plain_to_si(value: str, si_unit: str, label: str) -> float | None:
    """``value`` in ``si_unit`` where both are plain (see :data:`_ATOMS`), else None."""
    m = _PLAIN_QUANTITY.match(value)
    given = _plain_unit(m.group(2)) if m else None
    target = _plain_unit(si_unit) if given else None
    if target is None or target[1] != given[1]:
        return None  # pint reads it, and words the dimension error
    return _finite(float(m.group(1)) * given[0] / target[0], value, label)


def _is_quantity(value) -> bool:
    # any registry's Quantity (a user's own UnitRegistry, pint's application registry or ours)
    return hasattr(value, "magnitude") and hasattr(value, "units") and hasattr(value, "to")


def _label(where: str, field: str, kind: str = "field") -> str:
    return f"{where}: {kind} '{field}'" if where else f"{kind} '{field}'"


def _from_quantity(q, si_unit: str, label: str, shown=None):
    shown = q if shown is None else shown
    try:
        mag = q.to(si_unit).magnitude
    except Exception:
        raise ParameterError(f"{label} = {shown!r}: expected a quantity of dimension {_registry().Quantity(1.0, si_unit).dimensionality} "
                             f"(like {si_unit}), got {getattr(q, 'dimensionality', 'something else')}") from None
    if np.ndim(mag) == 0:
        return _finite(float(mag), shown, label)
    arr = np.asarray(mag, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{label} = {shown!r}: expected finite numbers")
    return arr


def to_si(value, si_unit: str, *, where: str = "", field: str, kind: str = "field"):
    """Convert ``value`` to a number in ``si_unit``: a number (already SI), a string like
    ``"155.36 N/mm"``, or a pint Quantity (scalar or array, of any registry; an array gives an array).

    Raises :class:`ParameterError` naming ``where`` (a file, or a function) and ``field`` (a
    ``kind``: a field of a file, an argument of a function) when the value has the wrong dimension,
    cannot be read, or is NaN or infinite. Strings in plain units are converted without pint
    (:func:`_plain_unit`), the others by pint.
    """
    label = _label(where, field, kind)
    if _is_quantity(value):
        return _from_quantity(value, si_unit, label)
    if isinstance(value, bool):
        raise ParameterError(f"{label} = {value!r}: expected a quantity in {si_unit}, got a boolean")
    if isinstance(value, (int, float, np.integer, np.floating)):
        return _finite(float(value), value, label)
    if not isinstance(value, str):
        raise ParameterError(f"{label} = {value!r}: expected a number (SI) or a quantity string such as '1 {si_unit}'")
    if not _LEADING_NUMBER.match(value):
        raise ParameterError(f"{label} = {value!r}: expected a number with its unit, such as '1 {si_unit}'")
    plain = _plain_to_si(value, si_unit, label)
    if plain is not None:
        return plain
    reg = _registry()
    try:
        q = reg.Quantity(value)
    except Exception as exc:
        raise ParameterError(f"{label} = {value!r}: cannot read it as a quantity ({exc})") from None
    return _from_quantity(q, si_unit, label, value)


def accepts_quantities(**units: str):
    """Decorate a public function so that the named arguments may be pint Quantities:
    ``@accepts_quantities(freq_hz="Hz", amp_m="m")``.

    Only a Quantity (or a list holding Quantities) is converted (to a float, or an array for an
    array Quantity); any other value, SI floats and arrays included, is passed on untouched, so a
    quantity and its SI float give the same bits, and the function's own checks still see (and
    refuse, by name) anything else, strings included: in the Python API a string is a mistake, the
    unit belongs to a Quantity. A wrong dimension is a :class:`ParameterError` naming the argument.
    """
    def decorate(func):
        sig = inspect.signature(func)
        unknown = set(units) - set(sig.parameters)
        if unknown:
            raise TypeError(f"{func.__qualname__} has no arguments {sorted(unknown)}")

        @functools.wraps(func)
        def wrapper(*args, **kwargs):
            bound = sig.bind_partial(*args, **kwargs)
            for name, unit in units.items():
                value = bound.arguments.get(name)
                where = dict(where=func.__name__, field=name, kind="argument")
                if _is_quantity(value):
                    bound.arguments[name] = to_si(value, unit, **where)
                elif isinstance(value, (list, tuple)) and any(_is_quantity(v) for v in value):
                    bound.arguments[name] = [to_si(v, unit, **where) for v in value]
            return func(*bound.args, **bound.kwargs)

        wrapper.quantity_units = dict(units)
        return wrapper

    return decorate


_TEMPERATURE = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(\S.*?)\s*$")


def to_kelvin(value, *, where: str, field: str) -> float:
    """A temperature string (``"20 degC"``, ``"293.15 K"``, ``"68 degF"``) in kelvin.

    A bare number is refused: in a file or on the command line 20 means 20 degC to an engineer and
    20 K in SI, so the unit must be written.
    """
    if isinstance(value, bool) or not isinstance(value, str):
        raise ParameterError(f"{where}: field '{field}' = {value!r}: expected a temperature with its unit, "
                             f"such as '20 degC' or '293.15 K'")
    m = _TEMPERATURE.match(value)
    if m is None:
        raise ParameterError(f"{where}: field '{field}' = {value!r}: expected a number and a temperature unit, "
                             f"such as '20 degC' or '293.15 K'")
    unit = m.group(2)
    try:
        if unit in ("degC", "K"):  # the two a file uses, without pint (pint's offset: 273.15)
            kelvin = float(m.group(1)) + (273.15 if unit == "degC" else 0.0)
        else:
            kelvin = float(_registry().Quantity(float(m.group(1)), unit).to("kelvin").magnitude)
    except Exception as exc:
        raise ParameterError(f"{where}: field '{field}' = {value!r}: not a temperature ({exc})") from None
    _finite(kelvin, value, _label(where, field))
    if kelvin <= 0:
        raise ParameterError(f"{where}: field '{field}' = {value!r}: below absolute zero")
    return kelvin


def temperature_argument(value, *, where: str, field: str = "temperature") -> float | None:
    """A temperature argument of the Python API in kelvin: None, a real number (K, the package's
    SI), a pint Quantity of temperature (``Q_(80, "degC")``, ``Q_(353.15, "K")``, any registry) or
    a string with its unit (``"80 degC"``).

    pint's offset units are the trap here: ``Q_(80, "degC")`` converts to 353.15 K, but a
    temperature *difference* (``delta_degC``, or what arithmetic on offset quantities gives)
    converts to 80 K; a difference is refused, as are other dimensions, booleans, NaN and
    temperatures at or below absolute zero, each naming ``where`` and ``field``.
    """
    if value is None:
        return None
    label = f"{where}: argument '{field}'"
    if _is_quantity(value):
        units = str(value.units)
        if "delta" in units:
            raise ParameterError(f"{label} = {value!r}: a temperature difference ({units}), not a temperature; "
                                 f"give e.g. Quantity(80, 'degC') or Quantity(353.15, 'K')")
        try:
            kelvin = float(value.to("kelvin").magnitude)
        except Exception:  # pint's DimensionalityError, or an array
            raise ParameterError(f"{label} = {value!r}: expected one temperature (a Quantity in degC, K or degF), "
                                 f"got {getattr(value, 'dimensionality', 'something else')}") from None
    elif isinstance(value, str):
        return to_kelvin(value, where=where, field=field)
    elif isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool):
        kelvin = float(value)
    else:
        raise ParameterError(f"{label} = {value!r}: expected a temperature in K (a number), a pint Quantity "
                             f"(Quantity(80, 'degC')) or a string with its unit ('80 degC')")
    _finite(kelvin, value, label)
    if kelvin <= 0:
        raise ParameterError(f"{label} = {value!r}: at or below absolute zero (a number means kelvin; for "
                             f"degC give Quantity(80, 'degC') or '80 degC')")
    return kelvin


def in_celsius(kelvin):
    """A temperature in kelvin (scalar or array) in degrees Celsius, for reports."""
    return np.subtract(kelvin, 273.15) if not isinstance(kelvin, (int, float)) else kelvin - 273.15
