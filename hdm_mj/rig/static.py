"""Static test on the virtual rig (the paper's section 5.1, Fig. 14).

Quasi-static loading X0 = X1 cos(0.1 pi t) - X1 on the top (one 20 s cycle: compression from 0 to
2 X1 and back), from the unloaded state with the fluid at rest. Reported: force-deflection, static
stiffness, chamber pressures, track flow and the fluid volume passed through the track.

The static stiffness is the least-squares slope of force against deflection over the loading half
of the cycle. Table 2 is used at its zero-preload column, since the test starts unloaded.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..mount import MountModel
from .engine import plan_steps, settle_time_constant
from .harmonic import check_stroke, engine_for

__all__ = ["StaticTestResult", "static_test", "DEFAULT_STATIC_AMPLITUDE"]

DEFAULT_STATIC_AMPLITUDE = 3e-3  # X1 (m): the stroke 0..6 mm covers the 800 N preload deflection
LOADING_FREQUENCY = 0.05  # Hz: 0.1 pi rad/s


@dataclass
class StaticTestResult:
    mount: str
    amplitude_m: float
    t: np.ndarray
    deflection: np.ndarray
    force: np.ndarray
    p_upper: np.ndarray
    p_lower: np.ndarray
    track_flow: np.ndarray
    volume_passed: np.ndarray
    stiffness: float  # N/m


def static_test(model: MountModel, *, amplitude_m: float = DEFAULT_STATIC_AMPLITUDE, samples: int = 2001) -> StaticTestResult:
    """Run the quasi-static loading cycle and fit the static stiffness."""
    check_stroke(model, 0.0, 2 * amplitude_m, f"static test of '{model.name}'")
    _, fast = settle_time_constant(model.linearized(0.0).poles())
    plan = plan_steps([LOADING_FREQUENCY], settle_time=0.0, fastest_time=fast, analysis_cycles=1, min_settle_cycles=0,
                      min_steps_per_cycle=4 * (samples - 1))
    every = -(-int(plan.steps_per_cycle[0]) // (samples - 1))
    spc = every * (samples - 1)
    # one extra step so that the sample at the end of the cycle is taken too
    plan = replace(plan, dt=np.array([1.0 / (LOADING_FREQUENCY * spc)]), steps_per_cycle=np.array([spc]),
                   total_steps=np.array([spc + 1]), settle_steps=np.array([0]))
    x0 = np.zeros((1, model.compiled.n_states))
    _, _, hist = engine_for(model).run(x0, plan, d0=0.0, amp=amplitude_m, freq_hz=LOADING_FREQUENCY, preload=0.0,
                                       history_steps=samples, history_every=every, history_start=0)
    t = every * np.arange(samples) * plan.dt[0]
    d = amplitude_m * (1 - np.cos(2 * np.pi * LOADING_FREQUENCY * t))
    out = {name: hist[:, j, 0] for j, name in enumerate(model.output_names)}
    loading = t <= 0.5 / LOADING_FREQUENCY
    k = float(np.polyfit(d[loading], out["force"][loading], 1)[0])
    return StaticTestResult(model.name, amplitude_m, t, d, out["force"], out["p_upper"], out["p_lower"],
                            out["track_flow"], out["v_lower"] - out["v_lower"][0], k)
