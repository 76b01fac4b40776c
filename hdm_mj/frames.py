"""Results as tables: named columns in engineering units, and their pandas and xarray forms.

Every result that is written as a CSV (a sweep, a dynamic or static test, a scene run, the modes)
describes its rows once, as a :class:`Table` (column name with its unit -> values in that unit,
the unit of each column, and what the rows are of). The CSV writer
(:func:`hdm_mj.record.tables.write_table`) and ``to_dataframe()`` both start from that table, so a
CSV and a data frame of the same result cannot disagree. pandas and xarray are an optional extra
(``pip install -e ".[data]"``): the CSVs are written without them, and ``to_dataframe()`` /
``to_xarray()`` without them raise :class:`MissingExtraError` naming the extra.

Units are carried twice, as engineers and programs read them: in the column name
(``K_abs_N_per_mm``, :func:`hdm_mj.units.column_name`) and in ``df.attrs["units"]`` (column -> unit
string, ``"1"`` for counts, flags and ratios); an xarray variable carries its unit in
``attrs["units"]``, as the CF conventions have it.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from .errors import HdmMjError, ParameterError
from .units import column_name, in_unit

__all__ = ["Table", "MissingExtraError", "require_extra", "DATA_EXTRA", "read_csv_columns", "csv_rows", "CSV_FORMAT"]

#: the optional extra that brings pandas and xarray
DATA_EXTRA = "data"
#: the number format of every result CSV: 9 significant digits (a frame read back equals the
#: result's frame to 5e-9 relative)
CSV_FORMAT = "%.9g"


class MissingExtraError(HdmMjError, ImportError):
    """An optional dependency is not installed; the message names the extra that brings it."""


def require_extra(module: str, *, extra: str = DATA_EXTRA, what: str = "data frames"):
    """Import ``module`` or raise :class:`MissingExtraError` naming the extra to install."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingExtraError(f"{what} need {module}, which is not installed: pip install 'hdm-mj[{extra}]' "
                                f"(or, in a source tree, pip install -e \".[{extra}]\")") from None


@dataclass(frozen=True)
class Table:
    """Rows of a result in engineering units (see the module docstring).

    ``columns``: column name (with its unit) -> 1-D values in that unit, all of one length;
    ``units``: column name -> unit (a key of :data:`hdm_mj.units.ENGINEERING_UNITS`);
    ``attrs``: what the rows are of (mount, method, conditions), plain values.
    """

    columns: dict[str, np.ndarray]
    units: dict[str, str]
    attrs: dict = field(default_factory=dict)

    @classmethod
    def from_si(cls, spec: Iterable[tuple[str, str, object]], *, attrs: Mapping | None = None) -> "Table":
        """A table from ``(quantity, unit, SI values)`` triples: each column named
        ``column_name(quantity, unit)`` and converted from SI into ``unit``."""
        return cls._build(spec, attrs, convert=True)

    @classmethod
    def from_units(cls, spec: Iterable[tuple[str, str, object]], *, attrs: Mapping | None = None) -> "Table":
        """As :meth:`from_si`, for values already in their unit (percentages of an analysis, counts)."""
        return cls._build(spec, attrs, convert=False)

    @classmethod
    def _build(cls, spec, attrs, *, convert: bool) -> "Table":
        columns, units = {}, {}
        for quantity, unit, values in spec:
            name = column_name(quantity, unit)
            if name in columns:
                raise ValueError(f"column {name!r} twice in one table")
            raw = np.asarray(values)
            if raw.dtype == bool:  # a flag stays a flag (True/False in a data frame, 1/0 in the CSV)
                columns[name] = np.atleast_1d(raw.copy())
            else:
                v = raw.astype(float)
                columns[name] = np.atleast_1d(in_unit(v, unit) if convert else v)
            units[name] = unit
        lengths = {len(v) for v in columns.values()}
        if len(lengths) > 1:
            raise ValueError(f"columns of unequal length: {sorted(lengths)}")
        return cls(columns, units, dict(attrs or {}))

    def __len__(self) -> int:
        return len(next(iter(self.columns.values()))) if self.columns else 0

    def _attrs(self) -> dict:
        return {**self.attrs, "units": dict(self.units)}

    def to_csv(self, path, *, fmt: str = CSV_FORMAT):
        """Write the table to ``path`` (header = the column names, flags as 1/0), atomically."""
        from pathlib import Path

        from .textfiles import atomic_write

        with atomic_write(path) as fh:
            fh.write(",".join(self.columns) + "\n")
            fh.write(csv_rows(self.columns, fmt))
        return Path(path)

    def to_dataframe(self):
        """A ``pandas.DataFrame``: the columns as they are written to the CSV, units in ``attrs``."""
        pd = require_extra("pandas")
        df = pd.DataFrame({name: np.asarray(v) for name, v in self.columns.items()})
        df.attrs.update(self._attrs())
        return df

    def to_xarray(self, dims: Sequence[str]):
        """An ``xarray.Dataset`` on the grid spanned by the columns ``dims`` (e.g. frequency x
        amplitude x preload), the other columns as variables with their unit in ``attrs``.

        Grid points without a row are NaN; two rows at one grid point are refused (the grid would
        have to drop one of them silently).
        """
        xr = require_extra("xarray")
        missing = [d for d in dims if d not in self.columns]
        if missing:
            raise ParameterError(f"to_xarray: no column {missing[0]!r} (columns: {', '.join(self.columns)})")
        coords, index = {}, []
        for d in dims:
            values, inverse = np.unique(self.columns[d], return_inverse=True)
            coords[d] = values
            index.append(inverse.ravel())
        flat = np.ravel_multi_index(index, [len(coords[d]) for d in dims])
        if np.unique(flat).size != flat.size:
            raise ParameterError(f"to_xarray: several rows at one point of the grid {' x '.join(dims)}")
        shape = tuple(len(coords[d]) for d in dims)
        data_vars = {}
        for name, values in self.columns.items():
            if name in dims:
                continue
            grid = np.full(int(np.prod(shape)), np.nan)
            grid[flat] = values
            data_vars[name] = (tuple(dims), grid.reshape(shape), {"units": self.units[name]})
        ds = xr.Dataset(data_vars, coords={d: (d, coords[d], {"units": self.units[d]}) for d in dims})
        ds.attrs.update({k: v for k, v in self.attrs.items() if isinstance(v, (str, int, float, bool))})
        return ds


def csv_rows(columns: Mapping[str, np.ndarray], fmt: str = CSV_FORMAT) -> str:
    """The rows of a result CSV (no header): every column as a number in ``fmt``, flags as 1/0."""
    import io

    names = list(columns)
    # + 0.0 turns -0.0 into 0.0: a table of results shows "0", not a "-0" that reads as a tiny negative
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names]) + 0.0
    buf = io.StringIO()
    np.savetxt(buf, data, fmt=fmt, delimiter=",")
    return buf.getvalue()


def read_csv_columns(path, required: Sequence[str], *, error: type[HdmMjError] = ParameterError) -> dict[str, np.ndarray]:
    """The columns of a result CSV written by hdm-mj (header of column names, rows of numbers) by
    name, as floats; a missing file, a missing ``required`` column or a cell that is not a number is
    one ``error`` naming the file, the line and the column."""
    import csv

    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{path}: cannot read ({getattr(exc, 'strerror', None) or exc})") from None
    if not rows:
        raise error(f"{path}: empty file, expected a header of column names")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in required if c not in header]
    if missing:
        raise error(f"{path}: missing column(s) {', '.join(missing)} (the file has: {', '.join(header)})")
    # each row with its own line number: the message names the line a blank row above does not shift
    data = [(line, r) for line, r in enumerate(rows[1:], start=2) if any(c.strip() for c in r)]
    out = {}
    for j, name in enumerate(header):
        values = np.empty(len(data))
        for i, (line, r) in enumerate(data):
            cell = r[j].strip() if j < len(r) else ""
            try:
                values[i] = float(cell)
            except ValueError:
                raise error(f"{path}: line {line}, column {name} = {cell!r}: expected a number") from None
        out[name] = values
    return out
