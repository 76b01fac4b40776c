"""Small networks used by the CLI demo, the docs and the tests.

``oscillator`` is the paper's Fig. 1 kind of system (the figure itself is not in the text; this is
our reading of it): a mass on a spring and a damper to a base whose velocity is imposed, with a
force on the mass.
"""

from __future__ import annotations

from .network import (
    MECHANICAL,
    Capacitor,
    EffortSource,
    FlowSource,
    Inertia,
    Network,
    OneJunction,
    Resistor,
    ZeroJunction,
)

__all__ = ["oscillator", "EXAMPLES"]


def oscillator(*, mass: float = 50.0, stiffness: float = 2.0e5, damping: float = 400.0) -> Network:
    """Mass M at velocity v2 on spring K and damper C to a base at velocity v3 (source), force F on M.

    Built the paper's way: a force-velocity structure (flow-distribution connector, a 1-junction)
    for each velocity, and for the velocity difference v2 - v3 a force-distribution connector
    (0-junction) feeding a 1-junction that carries the spring and the damper.
    Equation: M dv2/dt = F - K (x2 - x3) - C (v2 - v3).
    """
    net = Network("oscillator")
    F = net.add(EffortSource("F", input="F", domain=MECHANICAL))
    vb = net.add(FlowSource("v_base", input="v_base", domain=MECHANICAL))
    v2 = net.add(OneJunction("v2"))
    v3 = net.add(OneJunction("v3"))
    f_sd = net.add(ZeroJunction("f_sd"))  # force distribution of the spring-damper pair
    dv = net.add(OneJunction("dv"))  # relative velocity v2 - v3
    M = net.add(Inertia("M", inertance=mass))
    K = net.add(Capacitor("K", stiffness=stiffness))
    C = net.add(Resistor("C", resistance=damping))
    net.bond(F, v2)
    net.bond(v2, M)
    net.bond(v2, f_sd)
    net.bond(vb, v3)
    net.bond(f_sd, v3)  # power leaves the pair into the base: flow of dv is v2 - v3
    net.bond(f_sd, dv)
    net.bond(dv, K)
    net.bond(dv, C)
    return net


EXAMPLES = {"oscillator": (oscillator, ("K.e", "M.f", "v2.f"))}
