"""Static test on the virtual rig (the paper's section 5.1, Fig. 14).

Quasi-static loading X0 = X1 cos(0.1 pi t) - X1 on the top (one 20 s cycle: compression from 0 to
2 X1 and back), from the unloaded state with the fluid at rest. Reported: force-deflection, static
stiffness, chamber pressures, track flow and the fluid volume passed through the track.

The static stiffness is the least-squares slope of force against deflection over the loading half
of the cycle (:func:`static_stiffness`, shared with the MuJoCo rig scene). Table 2 is used at its
zero-preload column, since the test starts unloaded.
"""

from __future__ import annotations

import numpy as np

from ..errors import ComputationError, ParameterError
from ..mount import MountModel
from ..units import accepts_quantities
from . import checks
from .harmonic import engine_for, operating_point, with_likely_cause
from .plan import DEFAULT_RTOL, plan_steps
from .results import StaticTestResult

__all__ = ["static_test", "static_stiffness", "StaticTestResult", "DEFAULT_STATIC_AMPLITUDE", "LOADING_FREQUENCY",
           "LOADING_PERIOD"]

#: X1 (m): the stroke 0..6 mm covers the 800 N preload deflection of the default mount
DEFAULT_STATIC_AMPLITUDE = 3e-3
#: Hz: the paper's 0.1 pi rad/s
LOADING_FREQUENCY = 0.05
LOADING_PERIOD = 1.0 / LOADING_FREQUENCY


def static_stiffness(t, deflection, force) -> float:
    """Least-squares slope of force against deflection over the loading half cycle (N/m)."""
    t, d, f = (np.asarray(a, float) for a in (t, deflection, force))
    loading = t <= 0.5 * LOADING_PERIOD * (1 + 1e-12)
    return float(np.polyfit(d[loading], f[loading], 1)[0])


@accepts_quantities(amplitude_m="m")
def static_test(model: MountModel, *, amplitude_m: float = DEFAULT_STATIC_AMPLITUDE, samples: int = 2001,
                rtol: float = DEFAULT_RTOL, ahead_of_time: bool = False) -> StaticTestResult:
    """Run the quasi-static loading cycle and fit the static stiffness.

    The step is the fewest whole steps per cycle that keep RK4 stable and accurate to ``rtol`` on the
    model linearised unloaded, rounded up to a multiple of ``samples - 1``.

    ``ahead_of_time``: run the cycle on the model's ahead-of-time compiled engine
    (:meth:`~hdm_mj.rig.engine.Engine.ahead_of_time`), built into the cache on the first call for
    a model (about as long as the JIT compilation) and imported by later processes without numba:
    what ``hdm-mj static`` does, so that its warm start stays under a second. Same result bit for
    bit; where it cannot be built (no C compiler) the JIT engine runs, silently. Off by default: a
    caller that goes on to sweeps needs the JIT engine anyway, and would pay for both.
    """
    X1 = checks.positive_number("amplitude_m", amplitude_m, "mm")
    samples = checks.positive_int("samples", samples, minimum=3)
    checks.check_stroke(model, 0.0, 2 * X1, f"static test of '{model.name}'")
    rtol = checks.tolerance(rtol)
    try:
        plan = plan_steps([LOADING_FREQUENCY], operating_point(model, 0.0)[1], rtol=rtol)
    except (ComputationError, ParameterError) as exc:
        raise with_likely_cause(exc, model, [0.0]) from None
    every = -(-2 * int(plan.steps_per_period[0]) // (samples - 1))
    steps = every * (samples - 1)
    dt = LOADING_PERIOD / steps
    x_start = model.initial_state(model.rest(0.0, 0.0))
    engine = engine_for(model)
    if ahead_of_time:
        engine.ahead_of_time()
    ys, _, x_end = engine.record(x_start, d0=0.0, amp=X1, omega=2 * np.pi * LOADING_FREQUENCY, preload=0.0,
                                            steps_per_period=steps, periods=1, every=every)
    # the cycle's last sample (back at zero deflection, at rest) closes the loop
    last = model.compiled.evaluate_outputs(LOADING_PERIOD, x_end, model.inputs(v=0.0, x=0.0, preload=0.0))
    ys = np.vstack([ys, np.asarray(last, float)[None, :]])
    if not np.all(np.isfinite(ys)):
        raise with_likely_cause(ComputationError(f"static test of '{model.name}': the run diverged (non-finite "
                                                 f"outputs at {dt:.3g} s steps)"), model, [0.0])
    t = every * dt * np.arange(samples)
    d = X1 * (1 - np.cos(2 * np.pi * LOADING_FREQUENCY * t))
    out = {name: ys[:, j] for j, name in enumerate(model.output_names)}
    return StaticTestResult(model.name, X1, t, d, out["force"], out["p_upper"], out["p_lower"], out["track_flow"],
                            out["v_lower"] - out["v_lower"][0], static_stiffness(t, d, out["force"]))
