"""CSV tables in engineering units, written atomically (no partial file is ever left behind).

Every result CSV is written from the result's :class:`hdm_mj.frames.Table` (``result.table()``),
the same table its ``to_dataframe()`` is made from: one code path for the file and the frame.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..frames import CSV_FORMAT, Table, csv_rows
from .outputs import atomic_write

__all__ = ["atomic_write", "write_csv", "write_table", "write_sweep_csv", "write_static_csv", "write_history_csv",
           "SWEEP_COLUMNS", "write_mounts_csv", "MountsCsv", "CSV_FORMAT"]

SWEEP_COLUMNS = ("freq_Hz", "amp_mm", "preload_N", "K_abs_N_per_mm", "K_storage_N_per_mm", "K_loss_N_per_mm",
                 "loss_angle_deg")


def write_csv(path, columns: dict[str, np.ndarray] | Table, *, fmt: str = CSV_FORMAT) -> Path:
    """Columns of equal length (a dict, or a :class:`~hdm_mj.frames.Table`) to ``path``
    (header = the column names)."""
    if isinstance(columns, Table):
        columns = columns.columns
    with atomic_write(path) as fh:
        fh.write(",".join(columns) + "\n")
        fh.write(csv_rows(columns, fmt))
    return Path(path)


def write_table(path, table: Table, *, fmt: str = CSV_FORMAT) -> Path:
    """A result's table (``result.table()``) to ``path``."""
    return write_csv(path, table, fmt=fmt)


def write_sweep_csv(path, result) -> Path:
    """A :class:`~hdm_mj.rig.SweepResult` (``sweep.csv``: N/mm, mm, Hz, degrees, trust marks)."""
    return write_table(path, result.table())


def write_static_csv(path, st) -> Path:
    """A :class:`~hdm_mj.rig.StaticTestResult` (``static.csv``)."""
    return write_table(path, st.table())


def write_history_csv(path, dyn) -> Path:
    """A :class:`~hdm_mj.rig.DynamicTestResult`'s recorded periods (``harmonic_<f>Hz.csv``)."""
    return write_table(path, dyn.table())


class MountsCsv:
    """mounts.csv written as the run goes (chunk by chunk, each chunk's ``table()``), moved into
    place when closed."""

    def __init__(self, path, *, fmt: str = CSV_FORMAT):
        self.path, self.fmt = Path(path), fmt
        self._cm = None
        self._fh = None
        self.columns = None

    def append(self, result) -> None:
        table = result.table()
        if self._fh is None:
            self.columns = list(table.columns)
            self._cm = atomic_write(self.path)
            self._fh = self._cm.__enter__()
            self._fh.write(",".join(self.columns) + "\n")
        elif list(table.columns) != self.columns:
            raise ValueError(f"{self.path}: a chunk with other columns than the first")
        self._fh.write(csv_rows(table.columns, self.fmt))

    def close(self) -> Path:
        if self._cm is not None:
            self._cm.__exit__(None, None, None)
            self._cm = self._fh = None
        return self.path

    def abort(self) -> None:
        """Drop what was written (the run failed): no partial file is left."""
        if self._cm is not None:
            exc = RuntimeError("run aborted")
            self._cm.__exit__(type(exc), exc, None)
            self._cm = self._fh = None


def write_mounts_csv(path, result) -> Path:
    """A scene's time histories (``hdm_mj.mj.SimulationResult``) in one go (see its ``table()``)."""
    w = MountsCsv(path)
    w.append(result)
    return w.close()
