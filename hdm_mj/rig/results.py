"""Results of the virtual rig (SI), and how far each can be trusted.

Every harmonic result carries, per case, the same three marks (:class:`RunQuality`, keyword-only
fields shared by the sweep, the dynamic test and the MuJoCo rig scene's results):

- ``status``: ``settled`` (K is trustworthy to its ``error_estimate``), ``unsettled`` (the window
  budget ran out before K stopped changing), ``unresolved`` (the step was refined as far as allowed
  and the discretisation error is still above the tolerance) or ``diverged`` (a state or K was not
  finite); only settled cases are numbers to use;
- ``error_estimate``: the estimated relative error of K (settling plus discretisation; NaN where
  the producer of the result did not estimate it);
- ``extrapolated``: the frequency lies outside the rubber's identified dynamic data, so the
  viscoelastic fit is extrapolated there (see :func:`hdm_mj.rig.checks.extrapolated_frequencies`).

Each result describes its rows once (``table()``, a :class:`hdm_mj.frames.Table` in engineering
units): its CSV is written from it and ``to_dataframe()`` (pandas, the ``[data]`` extra) is made
from it; a sweep is also a grid (``to_xarray()``: frequency x amplitude x preload). ``plot()``
draws the result's standard figure through :mod:`hdm_mj.record.figures`, imported only when
called (the one import of the record layer a result may make; see docs/architecture.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..frames import Table
from ..units import column_name, in_unit
from .lanes import SETTLED, STATUS_NAMES

__all__ = ["ComplexStiffness", "RunQuality", "SweepResult", "DynamicTestResult", "StaticTestResult", "HISTORY_OUTPUTS",
           "CAVITATION_OUTPUTS"]


class ComplexStiffness:
    """Views of a complex stiffness ``K`` (N/m, scalar or array): |K*|, K', K'', loss angle."""

    K: complex | np.ndarray

    @property
    def k_abs(self):
        return np.abs(self.K)

    @property
    def k_storage(self):
        return np.real(self.K)

    @property
    def k_loss(self):
        return np.imag(self.K)

    @property
    def loss_angle_deg(self):
        return np.degrees(np.angle(self.K))


@dataclass
class RunQuality:
    """Per-case trust marks of a harmonic result (see the module docstring)."""

    status: np.ndarray | int = field(default=SETTLED, kw_only=True)
    error_estimate: np.ndarray | float = field(default=np.nan, kw_only=True)
    extrapolated: np.ndarray | bool = field(default=False, kw_only=True)
    #: physical-plausibility notes on the mount and the run (hdm_mj.mount.plausibility), each once
    notes: tuple = field(default=(), kw_only=True)

    @property
    def settled(self):
        """True where K is trustworthy (status ``settled``)."""
        return np.asarray(self.status) == SETTLED

    @property
    def status_name(self):
        """``settled``, ``unsettled``, ``unresolved`` or ``diverged`` (per case)."""
        names = np.asarray(STATUS_NAMES)[np.asarray(self.status)]
        return str(names) if names.ndim == 0 else names

    def problems(self) -> list[str]:
        """One line per kind of problem among the cases (empty when all are settled and inside the data)."""
        status = np.atleast_1d(self.status)
        extrap = np.atleast_1d(self.extrapolated)
        lines = []
        for code, name in enumerate(STATUS_NAMES):
            k = int(np.sum(status == code))
            if code != SETTLED and k:
                lines.append(f"{k} of {status.size} cases {name}: their K* is not a converged number")
        if extrap.any():
            lines.append(f"{int(extrap.sum())} of {status.size} cases outside the rubber's identified dynamic data "
                         "(frequency extrapolated by the viscoelastic fit)")
        return lines + list(self.notes)


@dataclass
class SweepResult(ComplexStiffness, RunQuality):
    """Complex stiffness per case (SI), one row per (frequency, amplitude, preload)."""

    mount: str
    method: str
    freq_hz: np.ndarray
    amp_m: np.ndarray
    preload_n: np.ndarray
    K: np.ndarray  # complex, N/m
    info: dict = field(default_factory=dict)
    #: per case over one settled period, for a mount with the cavitation model (else None):
    #: ``p_upper_abs_min`` (Pa, lowest absolute pressure of the upper chamber), ``cavitating_share``
    #: (share of the period below the air-release pressure), ``vapour_share`` (share at the vapour
    #: pressure); NaN for a case that did not settle
    cavitation: dict[str, np.ndarray] | None = field(default=None, kw_only=True)

    def cavitation_line(self) -> str | None:
        """How many cases cavitated and the lowest absolute pressure (None without the model)."""
        if self.cavitation is None:
            return None
        share = self.cavitation["cavitating_share"]
        hit = np.nan_to_num(share) > 0.0
        p = self.cavitation["p_upper_abs_min"]
        if not np.isfinite(p).any():
            return "cavitation: no settled case to report"
        low = int(np.nanargmin(p))
        line = (f"cavitation: {int(hit.sum())} of {share.size} cases below the air-release pressure; lowest absolute "
                f"pressure {in_unit(p[low], 'kPa'):.1f} kPa at {self.freq_hz[low]:.4g} Hz, "
                f"{in_unit(self.amp_m[low], 'mm'):g} mm, {self.preload_n[low]:g} N")
        vapour = np.nan_to_num(self.cavitation["vapour_share"]) > 0.0
        if vapour.any():
            line += f"; {int(vapour.sum())} at the vapour pressure"
        return line

    def select(self, *, amp_m=None, preload_n=None) -> np.ndarray:
        """Mask of the cases at an amplitude and/or a preload."""
        m = np.ones(self.K.shape, bool)
        if amp_m is not None:
            m &= np.isclose(self.amp_m, amp_m)
        if preload_n is not None:
            m &= np.isclose(self.preload_n, preload_n)
        return m

    #: the grid of a sweep: its CSV columns that are dimensions of :meth:`to_xarray`
    GRID = (column_name("freq", "Hz"), column_name("amp", "mm"), column_name("preload", "N"))

    def table(self) -> Table:
        """The cases in engineering units (the sweep CSV), trust marks last: ``settled`` and
        ``extrapolated`` as 1/0, ``error_estimate`` relative."""
        n = self.K.size
        return Table.from_si([
            ("freq", "Hz", self.freq_hz), ("amp", "mm", self.amp_m), ("preload", "N", self.preload_n),
            ("K_abs", "N/mm", self.k_abs), ("K_storage", "N/mm", self.k_storage), ("K_loss", "N/mm", self.k_loss),
            ("loss_angle", "deg", np.angle(self.K)),
            ("settled", "1", np.broadcast_to(self.settled, (n,))),
            ("error_estimate", "1", np.broadcast_to(np.asarray(self.error_estimate, float), (n,))),
            ("extrapolated", "1", np.broadcast_to(np.asarray(self.extrapolated, bool), (n,))),
        ] + self._cavitation_columns(), attrs={"mount": self.mount, "method": self.method, "rtol": float(self.info.get("rtol", np.nan))})

    def _cavitation_columns(self) -> list:
        if self.cavitation is None:
            return []
        c = self.cavitation
        return [("p_upper_abs_min", "kPa", c["p_upper_abs_min"]), ("cavitating_share", "1", c["cavitating_share"]),
                ("vapour_share", "1", c["vapour_share"])]

    def columns(self) -> dict[str, np.ndarray]:
        """The columns of :meth:`table` (what ``sweep.csv`` holds)."""
        return self.table().columns

    def to_dataframe(self):
        """One row per case, as in ``sweep.csv`` (a ``pandas.DataFrame``, units in ``attrs``)."""
        return self.table().to_dataframe()

    def to_xarray(self):
        """The sweep as an ``xarray.Dataset`` over ``freq_Hz`` x ``amp_mm`` x ``preload_N`` (grid
        points not swept are NaN), each variable with its unit in ``attrs["units"]``."""
        return self.table().to_xarray(self.GRID)

    def plot(self, **kwargs):
        """|K*| and loss angle against frequency (``form="rectangular"``: K' and K''); keywords go to
        :func:`hdm_mj.record.figures.stiffness_figure`."""
        from ..record.figures import stiffness_figure

        return stiffness_figure(self, **kwargs)


@dataclass
class DynamicTestResult(ComplexStiffness, RunQuality):
    """One dynamic test: its complex stiffness and the histories of whole settled periods (SI).

    ``t`` runs from 0 at the start of the recorded periods (the drive's phase 0: deflection d0,
    velocity 0); ``outputs`` and ``states`` are the model's, by name.
    """

    mount: str
    freq_hz: float
    amp_m: float
    preload_n: float
    K: complex
    t: np.ndarray
    deflection: np.ndarray
    velocity: np.ndarray
    outputs: dict[str, np.ndarray]
    states: dict[str, np.ndarray]

    @property
    def force(self) -> np.ndarray:
        return self.outputs["force"]

    def table(self) -> Table:
        """The recorded periods in engineering units (``harmonic_<f>Hz.csv``); K* and the trust
        marks in ``attrs``."""
        o = self.outputs
        spec = [("t", "s", self.t), ("deflection", "mm", self.deflection), ("velocity", "mm/s", self.velocity)]
        spec += [(key, unit, o[key]) for key, unit in HISTORY_OUTPUTS if key in o]
        return Table.from_si(spec, attrs={
            "mount": self.mount, column_name("freq", "Hz"): self.freq_hz, column_name("amp", "mm"): in_unit(self.amp_m, "mm"),
            column_name("preload", "N"): self.preload_n, column_name("K_abs", "N/mm"): float(in_unit(self.k_abs, "N/mm")),
            column_name("loss_angle", "deg"): float(self.loss_angle_deg), "status": self.status_name,
            "error_estimate": float(self.error_estimate), "extrapolated": bool(self.extrapolated)})

    def to_dataframe(self):
        """The histories as a ``pandas.DataFrame`` (one row per sample, units in ``attrs``)."""
        return self.table().to_dataframe()

    def plot(self, *, kind: str = "histories", **kwargs):
        """The test's histories (``kind="loops"``: its hysteresis loop) through
        :func:`hdm_mj.record.figures.histories_figure` / ``loops_figure``."""
        from ..record import figures

        if kind not in ("histories", "loops"):
            raise ValueError(f"kind = {kind!r}: expected 'histories' or 'loops'")
        return (figures.histories_figure if kind == "histories" else figures.loops_figure)([self], **kwargs)


#: outputs of an HDM with the cavitation model (absent otherwise): (output, unit); ``cavitating`` is
#: 1 while the upper chamber is below its air-release pressure
CAVITATION_OUTPUTS = (("p_upper_abs", "kPa"), ("free_air", "mm^3"), ("cavitating", "1"))
#: the model outputs of a test's history table: (output, unit); those a mount lacks are left out
HISTORY_OUTPUTS = (("force", "N"), ("p_upper", "kPa"), ("p_lower", "kPa"), ("track_flow", "cm^3/s")) + CAVITATION_OUTPUTS


@dataclass
class StaticTestResult:
    """The quasi-static loading cycle (SI) and its static stiffness (N/m)."""

    mount: str
    amplitude_m: float
    t: np.ndarray
    deflection: np.ndarray
    force: np.ndarray
    p_upper: np.ndarray
    p_lower: np.ndarray
    track_flow: np.ndarray
    volume_passed: np.ndarray
    stiffness: float

    def table(self) -> Table:
        """The loading cycle in engineering units (``static.csv``); the stiffness in ``attrs``."""
        return Table.from_si([
            ("t", "s", self.t), ("deflection", "mm", self.deflection), ("force", "N", self.force),
            ("p_upper", "kPa", self.p_upper), ("p_lower", "kPa", self.p_lower),
            ("track_flow", "cm^3/s", self.track_flow), ("volume_passed", "cm^3", self.volume_passed),
        ], attrs={"mount": self.mount, column_name("amplitude", "mm"): in_unit(self.amplitude_m, "mm"),
                  column_name("static_stiffness", "N/mm"): in_unit(self.stiffness, "N/mm")})

    def to_dataframe(self):
        """The loading cycle as a ``pandas.DataFrame`` (units in ``attrs``)."""
        return self.table().to_dataframe()

    def plot(self, **kwargs):
        """The paper's Fig. 14 panels (:func:`hdm_mj.record.figures.static_figure`)."""
        from ..record.figures import static_figure

        return static_figure(self, **kwargs)
