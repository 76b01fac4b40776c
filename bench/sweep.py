"""80-case nonlinear sweep: the rig's compiled, case-interleaved kernel against scipy LSODA.

Mount: the lumped test mount of the reference notes with quadratic track resistance
(R_t = 5e12 Pa s^2/m^6). Cases: 40 log-spaced frequencies 1-100 Hz x 0.1 and 1.0 mm at 800 N.
The reference, written here, integrates a hand-derived ODE with LSODA on scaled states and tight
tolerances, over the same settling time and analysis window. Both run in this process; numba's
one-off compilation is done before timing. Target: >= 200x faster at <= 1e-4 error.

    python bench/sweep.py
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from hdm_mj.mount import MountModel
from hdm_mj.mount.params import parse_mount
from hdm_mj.rig import sweep

KR, CR, AP, C1, C2, IT, RL, RT = 2.5e5, 100.0, 5e-3, 3e-11, 2e-9, 3.8e6, 1e8, 5e12
PRELOAD = 800.0

DOC = {
    "name": "bench_lumped_quadratic",
    "rubber": {"stiffness": KR, "damping": CR},
    "piston": {"area": AP},
    "upper_chamber": {"compliance": C1},
    "lower_chamber": {"compliance": C2},
    "track": {"inertance": IT, "resistance": RL, "quadratic_resistance": RT},
}


def reference_case(f, X, d0, v1_0, v2_0, settle_time, analysis_cycles=2, samples_per_cycle=256):
    w = 2 * np.pi * f
    vs, ps = AP * X, IT * AP * X * w  # state scales: swept volume and the momentum it drives

    def rhs(t, z):
        v1, p, v2 = z[0] * vs, z[1] * ps, z[2] * vs
        vel = X * w * np.sin(w * t)
        q = p / IT
        dv1 = AP * vel - q
        dp = v1 / C1 - RL * q - RT * q * abs(q) - v2 / C2
        return [dv1 / vs, dp / ps, q / vs]

    T = 1 / f
    t_settle = max(np.ceil(settle_time * f), 3) * T
    t_end = t_settle + analysis_cycles * T
    sol = solve_ivp(rhs, (0, t_end), [v1_0 / vs, 0.0, v2_0 / vs], method="LSODA", rtol=1e-10, atol=1e-10,
                    dense_output=True)
    n = analysis_cycles * samples_per_cycle
    t = t_settle + np.arange(n) * T / samples_per_cycle
    z = sol.sol(t)
    x = d0 + X * (1 - np.cos(w * t))
    F = KR * x + CR * X * w * np.sin(w * t) + AP * z[0] * vs / C1
    e = np.exp(-1j * w * t)
    return np.sum(F * e) / np.sum(x * e)


def main():
    model = MountModel(parse_mount(DOC, where="bench"))
    freqs = np.geomspace(1, 100, 40)
    amps = np.array([0.1e-3, 1e-3])
    sweep(model, freqs[:2], amps[:1], [PRELOAD])  # compile the kernels once, outside the timing
    t0 = time.perf_counter()
    res = sweep(model, freqs, amps, [PRELOAD])
    t_fast = time.perf_counter() - t0
    eq = model.equilibrium(PRELOAD)
    settle = res.info["settle_time_s"]
    t0 = time.perf_counter()
    ref = np.array([reference_case(f, a, eq.deflection, eq.v_upper, eq.v_lower, settle)
                    for f, a in zip(res.freq_hz, res.amp_m)])
    t_ref = time.perf_counter() - t0
    err_abs = np.max(np.abs(np.abs(res.K) - np.abs(ref)) / np.abs(ref))
    err_loss = np.max(np.abs(np.angle(res.K) - np.angle(ref)) / np.abs(np.angle(ref)))
    err_loss_deg = np.degrees(np.max(np.abs(np.angle(res.K) - np.angle(ref))))
    print(f"cases: {res.K.size}, settling {settle:.3f} s, {res.info['steps_per_case']} RK4 steps per case")
    print(f"rig kernel (numba, interleaved): {t_fast * 1e3:9.1f} ms")
    print(f"scipy LSODA reference          : {t_ref * 1e3:9.1f} ms")
    print(f"speed ratio                    : {t_ref / t_fast:9.0f} x   (target >= 200)")
    print(f"max relative error |K*|        : {err_abs:9.2e}   (target <= 1e-4)")
    print(f"max relative error loss angle  : {err_loss:9.2e}   ({err_loss_deg:.2e} deg)")


if __name__ == "__main__":
    main()
