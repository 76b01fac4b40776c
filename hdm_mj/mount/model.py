"""The HDM of the paper's Fig. 3(c) as an effort-flow network, built from a parameter set.

Graph (names are the network's; deflection x and force are positive in compression)::

    Sf 'top' (v, x supplied) -> 1 'top_v' -> C 'k_r'      rubber static elasticity F_static(x)
                                        -> R 'c_r'      parallel viscous damping (if any)
                                        -> 0 'mx<i>' -> C 'k_mx<i>', R 'c_mx<i>'   Maxwell branches
                                        -> TF 'A_p' (A_p(x)) -> 0 'upper' -> C 'K_up'  upper chamber
                                                                          -> 1 'track' -> I 'I_f', R 'R_f'
                                                                                       -> 0 'lower' -> C 'K_low'

The top is a co-simulation port: its velocity ``v`` and deflection ``x`` are inputs, so the rubber
spring takes its deflection from ``x`` (never integrated twice) whether the rig or MuJoCo drives
it. The upper-chamber law reads the ``preload`` input (Table 2 interpolation). The force on the top
is the effort of the port: rubber force plus A_p times the upper-chamber gauge pressure.

Users may edit the graph (``MountModel.network``) before compiling: add a leakage resistor between
'upper' and 'lower', a decoupler, another chamber.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.optimize import brentq

from ..network import (
    HYDRAULIC, MECHANICAL, Capacitor, CompiledNetwork, FlowSource, Inertia, Network, OneJunction, Resistor,
    Transformer, ZeroJunction,
)
from ..units import ParameterError
from .chamber import make_lower_chamber_law, make_upper_chamber_law
from .params import LumpedMount, MountParams
from .track import make_track_loss

__all__ = ["MountModel", "Equilibrium", "build_mount_network", "OUTPUTS"]

#: outputs of every compiled mount: (network variable, short name, unit)
OUTPUTS = (
    ("top.e", "force", "N"),
    ("K_up.e", "p_upper", "Pa"),
    ("K_low.e", "p_lower", "Pa"),
    ("I_f.f", "track_flow", "m^3/s"),
    ("K_up.q", "v_upper", "m^3"),
    ("K_low.q", "v_lower", "m^3"),
    ("A_p.m", "piston_area", "m^2"),
)


def build_mount_network(p: MountParams) -> Network:
    """The Fig. 3(c) network for a lumped or identified parameter set."""
    net = Network(p.name)
    top = net.add(OneJunction("top_v", domain=MECHANICAL))
    net.bond(net.add(FlowSource("top", input="v", integral_input="x", domain=MECHANICAL)), top)
    upper = net.add(ZeroJunction("upper", domain=HYDRAULIC))
    track = net.add(OneJunction("track", domain=HYDRAULIC))
    lower = net.add(ZeroJunction("lower", domain=HYDRAULIC))
    if isinstance(p, LumpedMount):
        net.add(Capacitor("k_r", stiffness=p.rubber_stiffness))
        damping = p.rubber_damping
        piston = Transformer("A_p", modulus=p.piston_area, domains=(MECHANICAL, HYDRAULIC))
        net.add(Capacitor("K_up", compliance=p.upper_compliance))
        net.add(Capacitor("K_low", compliance=p.lower_compliance))
        net.add(Inertia("I_f", inertance=p.track_inertance))
        r_lin, r_quad = p.track_resistance, p.track_quadratic_resistance
        if r_quad > 0:
            net.add(Resistor("R_f", resistance_law=lambda q: r_lin * q + r_quad * q * np.abs(q)))
        else:
            net.add(Resistor("R_f", resistance=r_lin))
        branches = ()
    else:
        net.add(Capacitor("k_r", law=p.static_curve.law))
        damping = p.rubber_damping
        piston = Transformer("A_p", modulus=p.piston_curve.law, args=("k_r.q",), domains=(MECHANICAL, HYDRAULIC))
        net.add(Capacitor("K_up", law=make_upper_chamber_law(p.upper), args=("preload",)))
        net.add(Capacitor("K_low", law=make_lower_chamber_law(p.lower)))
        net.add(Inertia("I_f", inertance=p.track.inertance(p.fluid)))
        net.add(Resistor("R_f", resistance_law=make_track_loss(p.track, p.fluid)))
        branches = tuple(zip(p.maxwell.stiffness, p.maxwell.damping)) if p.maxwell is not None else ()
    net.bond(top, "k_r")
    if damping > 0:
        net.add(Resistor("c_r", resistance=damping))
        net.bond(top, "c_r")
    for i, (k, c) in enumerate(branches, start=1):
        j = net.add(ZeroJunction(f"mx{i}"))
        net.add(Capacitor(f"k_mx{i}", stiffness=float(k)))
        net.add(Resistor(f"c_mx{i}", resistance=float(c)))
        net.bond(top, j)
        net.bond(j, f"k_mx{i}")
        net.bond(j, f"c_mx{i}")
    net.add(piston)
    net.bond(top, piston)
    net.bond(piston, upper)
    net.bond(upper, "K_up")
    net.bond(upper, track)
    net.bond(track, "I_f")
    net.bond(track, "R_f")
    net.bond(track, lower)
    net.bond(lower, "K_low")
    return net


@dataclass(frozen=True)
class Equilibrium:
    """Static equilibrium under a preload with the fluid at rest (SI)."""

    preload: float
    deflection: float
    v_upper: float
    v_lower: float
    pressure: float  # gauge, equal in both chambers


def _rest_split(static, piston, upper, lower, preload, d):
    """Chamber volumes and pressure at deflection ``d`` with the fluid at rest (p_upper = p_lower)."""
    up_law = make_upper_chamber_law(upper)
    low_law = make_lower_chamber_law(lower)
    vol = piston.integral(0.0, d)
    if vol == 0.0:
        return 0.0, 0.0, 0.0
    lo, hi = (0.0, vol) if vol > 0 else (vol, 0.0)
    q1 = brentq(lambda q: float(up_law(q, preload)) - float(low_law(vol - q)), lo, hi, xtol=1e-22, rtol=1e-15)
    return q1, vol - q1, float(up_law(q1, preload))


def _equilibrium_parts(static, piston, upper, lower, preload):
    def residual(d):
        _, _, p = _rest_split(static, piston, upper, lower, preload, d)
        return float(static.law(d)) + float(piston.law(d)) * p - preload

    if preload == 0:
        return 0.0, 0.0, 0.0, 0.0
    d_hi = static.x[-1]
    if residual(d_hi) < 0:
        raise ParameterError(
            f"preload {preload:g} N exceeds what the mount carries at the end of its static curve "
            f"({static.x[-1] * 1e3:g} mm): extend the curve"
        )
    d = brentq(residual, 0.0, d_hi, xtol=1e-15, rtol=1e-14)
    q1, q2, p = _rest_split(static, piston, upper, lower, preload, d)
    return d, q1, q2, p


class MountModel:
    """A mount parameter set, its network and the compiled model shared by the rig and MuJoCo."""

    def __init__(self, params: MountParams, *, network: Network | None = None):
        self.params = params
        self.network = network if network is not None else build_mount_network(params)

    @property
    def name(self) -> str:
        return self.params.name

    @cached_property
    def compiled(self) -> CompiledNetwork:
        return self.network.compile(outputs=[o for o, _, _ in OUTPUTS], input_units={"preload": "N"})

    @property
    def output_names(self) -> list[str]:
        return [short for _, short, _ in OUTPUTS]

    def input_index(self) -> tuple[int, int, int]:
        """Positions of v, x and preload in the input vector (preload -1 when no law reads it)."""
        names = self.compiled.input_names
        return names.index("v"), names.index("x"), names.index("preload") if "preload" in names else -1

    def inputs(self, *, v, x, preload):
        """Input vector(s) in the compiled model's order."""
        iv, ix, ip = self.input_index()
        v, x, preload = np.broadcast_arrays(np.asarray(v, float), np.asarray(x, float), np.asarray(preload, float))
        u = np.zeros(v.shape + (len(self.compiled.inputs),))
        u[..., iv], u[..., ix] = v, x
        if ip >= 0:
            u[..., ip] = preload
        return u

    def equilibrium(self, preload: float) -> Equilibrium:
        """Deflection and chamber volumes carrying ``preload`` (N, compression) with the fluid at rest."""
        p = self.params
        p.check_preload(preload)
        if isinstance(p, LumpedMount):
            c = p.upper_compliance + p.lower_compliance
            d = preload / (p.rubber_stiffness + p.piston_area**2 / c)
            pr = p.piston_area * d / c
            return Equilibrium(preload, d, p.upper_compliance * pr, p.lower_compliance * pr, pr)
        d, q1, q2, pr = _equilibrium_parts(p.static_curve, p.piston_curve, p.upper, p.lower, preload)
        return Equilibrium(preload, d, q1, q2, pr)

    def rest(self, deflection: float, preload: float) -> Equilibrium:
        """The fluid at rest at a given deflection (Maxwell branches relaxed); ``preload`` selects the
        Table 2 column. Its force is ``static_force``."""
        p = self.params
        if isinstance(p, LumpedMount):
            c = p.upper_compliance + p.lower_compliance
            pr = p.piston_area * deflection / c
            return Equilibrium(preload, deflection, p.upper_compliance * pr, p.lower_compliance * pr, pr)
        q1, q2, pr = _rest_split(p.static_curve, p.piston_curve, p.upper, p.lower, preload, deflection)
        return Equilibrium(preload, deflection, q1, q2, pr)

    def static_force(self, rest: Equilibrium) -> float:
        """Force of the mount in a rest state (N, compression positive)."""
        x0 = self.initial_state(rest)
        u0 = self.inputs(v=0.0, x=rest.deflection, preload=rest.preload)
        return float(self.compiled.evaluate_outputs(0.0, x0, u0)[0])

    def initial_state(self, eq: Equilibrium) -> np.ndarray:
        """State vector at an equilibrium: chamber volumes set, track at rest, Maxwell branches relaxed."""
        x = np.zeros(self.compiled.n_states)
        names = self.compiled.state_names
        x[names.index("K_up.q")] = eq.v_upper
        x[names.index("K_low.q")] = eq.v_lower
        return x

    def linear_complex_stiffness(self, freq_hz, preload: float) -> np.ndarray:
        """K*(j w) of the model linearised at the preload equilibrium (N/m, complex)."""
        eq = self.equilibrium(preload)
        lin = self.compiled.linearize(self.initial_state(eq), self.inputs(v=0.0, x=eq.deflection, preload=preload))
        return lin.frequency_response(2 * np.pi * np.asarray(freq_hz, float), input={"x": 1.0, "v": lambda s: s}, output="top.e")

    def linearized(self, preload: float):
        eq = self.equilibrium(preload)
        return self.compiled.linearize(self.initial_state(eq), self.inputs(v=0.0, x=eq.deflection, preload=preload))
