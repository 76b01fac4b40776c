"""Units at the edge: parse quantities from files and CLI arguments, report in engineering units.

Inside the package everything is SI. Parameter files and reports use what engineers use (N/mm, mm,
Hz, degrees); conversion happens here and nowhere else.
"""

from __future__ import annotations

from functools import lru_cache

__all__ = ["ureg", "to_si", "N_PER_MM", "MM", "ParameterError"]

N_PER_MM = 1e3  # N/m per N/mm
MM = 1e-3  # m per mm


class ParameterError(ValueError):
    """A parameter file or argument is wrong; the message names file, field, value and expectation."""


@lru_cache(maxsize=1)
def _registry():
    import pint

    return pint.UnitRegistry()


class _LazyRegistry:
    def __getattr__(self, name):
        return getattr(_registry(), name)


ureg = _LazyRegistry()


def to_si(value, si_unit: str, *, where: str, field: str):
    """Convert ``value`` (a number meaning SI, or a string like ``"155.36 N/mm"``) to ``si_unit``.

    Raises :class:`ParameterError` naming ``where`` (a file) and ``field`` when the value has the
    wrong dimension or cannot be read.
    """
    reg = _registry()
    if isinstance(value, bool):
        raise ParameterError(f"{where}: field '{field}' = {value!r}: expected a quantity in {si_unit}, got a boolean")
    if isinstance(value, (int, float)):
        return float(value)
    if not isinstance(value, str):
        raise ParameterError(f"{where}: field '{field}' = {value!r}: expected a number (SI) or a quantity string such as '1 {si_unit}'")
    try:
        q = reg.Quantity(value)
    except Exception as exc:
        raise ParameterError(f"{where}: field '{field}' = {value!r}: cannot read it as a quantity ({exc})") from None
    target = reg.Quantity(1.0, si_unit)
    if q.dimensionality != target.dimensionality:
        raise ParameterError(
            f"{where}: field '{field}' = {value!r}: expected a quantity of dimension {target.dimensionality} "
            f"(like {si_unit}), got {q.dimensionality}"
        )
    return float(q.to(si_unit).magnitude)
