"""Figures (PNG) of the rig's results, in the units engineers read (N/mm, mm, Hz, degrees)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_sweep", "plot_static", "plot_loops", "plot_histories", "plot_modes"]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path) -> Path:
    from .tables import atomic_write

    path = Path(path)
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)
    _plt().close(fig)
    return path


def plot_sweep(path, result, linear=None) -> Path:
    """Dynamic stiffness and loss angle against frequency (log axis), one curve per amplitude and
    preload, the linearised model dashed."""
    plt = _plt()
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7.5, 7), sharex=True)
    for P in np.unique(result.preload_n):
        for A in np.unique(result.amp_m):
            m = result.select(amp_m=A, preload_n=P)
            o = np.argsort(result.freq_hz[m])
            label = f"{A * 1e3:g} mm, {P:g} N"
            ax1.plot(result.freq_hz[m][o], result.k_abs[m][o] / 1e3, "o-", ms=3, label=label)
            ax2.plot(result.freq_hz[m][o], result.loss_angle_deg[m][o], "o-", ms=3, label=label)
        if linear is not None:
            m = linear.select(preload_n=P) & np.isclose(linear.amp_m, linear.amp_m[0])
            o = np.argsort(linear.freq_hz[m])
            ax1.plot(linear.freq_hz[m][o], linear.k_abs[m][o] / 1e3, "k--", lw=1, label=f"linearised, {P:g} N")
            ax2.plot(linear.freq_hz[m][o], linear.loss_angle_deg[m][o], "k--", lw=1, label=f"linearised, {P:g} N")
    ax1.set_xscale("log")
    ax1.set_ylabel("dynamic stiffness |K*| (N/mm)")
    ax2.set_ylabel("loss angle (deg)")
    ax2.set_xlabel("frequency (Hz)")
    for ax in (ax1, ax2):
        ax.grid(True, which="both", alpha=0.3)
    ax1.legend(fontsize=8)
    ax1.set_title(f"{result.mount}: complex stiffness ({result.method} method)")
    fig.tight_layout()
    return _save(fig, path)


def plot_static(path, st) -> Path:
    """The paper's Fig. 14: excitation, force, force-deflection, pressures, track flow, volume passed."""
    plt = _plt()
    fig, ax = plt.subplots(3, 2, figsize=(10, 8))
    a = ax.ravel()
    a[0].plot(st.t, -st.deflection * 1e3)
    a[0].set(xlabel="t (s)", ylabel="top displacement X0 (mm)", title="(a) excitation")
    a[1].plot(st.t, st.force)
    a[1].set(xlabel="t (s)", ylabel="force (N)", title="(b) reaction force")
    a[2].plot(st.deflection * 1e3, st.force)
    a[2].set(xlabel="deflection (mm)", ylabel="force (N)", title=f"(c) static stiffness {st.stiffness / 1e3:.2f} N/mm")
    a[3].plot(st.t, st.p_upper / 1e3, label="upper")
    a[3].plot(st.t, st.p_lower / 1e3, "--", label="lower")
    a[3].set(xlabel="t (s)", ylabel="gauge pressure (kPa)", title="(d) chamber pressures")
    a[3].legend()
    a[4].plot(st.t, st.track_flow * 1e6)
    a[4].set(xlabel="t (s)", ylabel="track flow (cm^3/s)", title="(e) volume flow rate")
    a[5].plot(st.t, st.volume_passed * 1e6)
    a[5].set(xlabel="t (s)", ylabel="volume passed (cm^3)", title="(f) fluid volume through track")
    for x in a:
        x.grid(True, alpha=0.3)
    fig.suptitle(f"{st.mount}: static test, X1 = {st.amplitude_m * 1e3:g} mm")
    fig.tight_layout()
    return _save(fig, path)


def plot_loops(path, tests) -> Path:
    """Force-deflection (Lissajous) loops of dynamic tests, mean removed."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 5.5))
    for d in tests:
        ax.plot((d.deflection - d.deflection.mean()) * 1e3, d.outputs["force"] - d.outputs["force"].mean(),
                label=f"{d.freq_hz:g} Hz, {d.amp_m * 1e3:g} mm (|K*| {abs(d.K) / 1e3:.0f} N/mm)")
    ax.set(xlabel="deflection about mean (mm)", ylabel="force about mean (N)", title="Lissajous loops")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def plot_histories(path, tests) -> Path:
    """The paper's Figs. 15-17: force, chamber pressures and track flow over the settled cycles."""
    plt = _plt()
    fig, ax = plt.subplots(len(tests), 3, figsize=(12, 2.6 * len(tests)), squeeze=False)
    for row, d in zip(ax, tests):
        t = (d.t - d.t[0]) * 1e3
        row[0].plot(t, d.outputs["force"])
        row[0].set(ylabel="force (N)", title=f"{d.freq_hz:g} Hz, {d.amp_m * 1e3:g} mm, {d.preload_n:g} N")
        row[1].plot(t, d.outputs["p_upper"] / 1e3, label="upper")
        row[1].plot(t, d.outputs["p_lower"] / 1e3, "--", label="lower")
        row[1].set(ylabel="gauge pressure (kPa)")
        row[1].legend(fontsize=7)
        row[2].plot(t, d.outputs["track_flow"] * 1e6)
        row[2].set(ylabel="track flow (cm^3/s)")
        for x in row:
            x.grid(True, alpha=0.3)
            x.set_xlabel("t (ms)")
    fig.tight_layout()
    return _save(fig, path)


def plot_modes(path, result) -> Path:
    """Kinetic-energy distribution of each mode (stacked bars), both modal methods."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    for ax, modes, title in ((axes[0], result.dynamic_stiffness, "(a) dynamic stiffness"),
                             (axes[1], result.linearised, "(b) full linearisation")):
        bottom = np.zeros(len(modes))
        for j, lab in enumerate(result.dof_labels):
            vals = np.array([max(md.energy[j], 0.0) for md in modes])
            ax.bar(range(len(modes)), vals, bottom=bottom, label=lab)
            bottom += vals
        ax.set_xticks(range(len(modes)), [f"{md.freq_hz:.1f} Hz" for md in modes], rotation=30)
        ax.set_title(title)
        ax.grid(True, axis="y", alpha=0.3)
    axes[0].set_ylabel("kinetic energy share (%)")
    axes[1].legend(fontsize=8, loc="upper right")
    fig.suptitle(f"{result.scene}: mode energy distribution")
    fig.tight_layout()
    return _save(fig, path)
