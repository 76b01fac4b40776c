"""Element units, connectors, transformers and sources of an effort-flow network.

Every node of a network is one of these. They hold parameters and constitutive laws only; the
causality analysis decides which variable each computes and ``compile`` turns that into code.

Sign conventions
----------------
A bond carries power in the direction it was drawn (``Network.bond(a, b)``: from ``a`` to ``b``).
For one-port elements the element's own flow is the bond flow when the bond points into the element
and its negative otherwise, so a capacitor's displacement obeys ``dq/dt = f_in`` and an inertia's
momentum ``dp/dt = e``. A transformer or gyrator has one bond in (port 1) and one out (port 2).

Constitutive laws are plain callables ``law(x, *args)``; ``args`` name other network variables
(a state such as ``"k_r.q"``, an input, or ``"t"``) whose values are passed in order. Laws must
accept numpy arrays for batch evaluation and be numba-compilable for the compiled path (numpy and
math operations on floats are).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from .domains import Domain
from .errors import TopologyError

__all__ = [
    "Node",
    "EffortSource",
    "FlowSource",
    "Capacitor",
    "Inertia",
    "Resistor",
    "Transformer",
    "Gyrator",
    "ZeroJunction",
    "OneJunction",
    "Port",
]

Law = Callable[..., float]
Value = float | Callable[[float], float] | None


def _check_args(name: str, args: Sequence[str]) -> tuple[str, ...]:
    args = tuple(args)
    for a in args:
        if not isinstance(a, str) or not a:
            raise TopologyError(f"{name}: law argument {a!r} must be a variable name (str)")
    return args


@dataclass(eq=False)
class Node:
    """Base of every network node."""

    name: str
    domain: Domain | None = None
    kind = "node"
    symbol = "?"

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name or any(c in self.name for c in " .\t\n"):
            raise TopologyError(f"node name {self.name!r} must be a non-empty string without spaces or dots")

    def prefixed(self, prefix: str) -> "Node":
        """A copy living inside block path ``prefix``: its name, inputs and law arguments move along."""
        import copy

        new = copy.copy(self)
        new.name = prefix + self.name
        for attr in ("input", "integral_input"):
            if getattr(new, attr, None):
                setattr(new, attr, prefix + getattr(new, attr))
        if getattr(new, "args", None):
            new.args = tuple(a if a == "t" else prefix + a for a in new.args)
        return new

    def __repr__(self) -> str:
        return f"{self.symbol} '{self.name}'"


def _value_check(name: str, value: Value, input: str | None) -> None:
    if (value is None) == (input is None):
        raise TopologyError(f"source '{name}': give exactly one of value= (number or function of t) and input=")


@dataclass(eq=False, repr=False)
class EffortSource(Node):
    """Imposes the effort of its bond: a constant, a function of time, or a named input."""

    value: Value = None
    input: str | None = None
    kind = "Se"
    symbol = "Se"

    def __post_init__(self):
        super().__post_init__()
        _value_check(self.name, self.value, self.input)


@dataclass(eq=False, repr=False)
class FlowSource(Node):
    """Imposes the flow of its bond: a constant, a function of time, or a named input.

    ``integral_input`` names a second input carrying the time integral of the flow (a displacement
    that an outside integrator, e.g. a multibody engine, already knows). A capacitor whose flow is
    this source's flow (through 1-junctions and constant transformers) then takes its displacement
    from that input instead of integrating it again.
    """

    value: Value = None
    input: str | None = None
    integral_input: str | None = None
    kind = "Sf"
    symbol = "Sf"

    def __post_init__(self):
        super().__post_init__()
        _value_check(self.name, self.value, self.input)
        if self.integral_input is not None and self.input is None:
            raise TopologyError(f"source '{self.name}': integral_input needs the flow to be an input too")


@dataclass(eq=False, repr=False)
class Capacitor(Node):
    """Stores displacement q (dq/dt = flow); effort = law(q, *args).

    Give exactly one of ``stiffness`` (e = k q), ``compliance`` (e = q / c) or ``law``.
    """

    stiffness: float | None = None
    compliance: float | None = None
    law: Law | None = None
    args: Sequence[str] = ()
    kind = "C"
    symbol = "C"

    def __post_init__(self):
        super().__post_init__()
        given = [v is not None for v in (self.stiffness, self.compliance, self.law)]
        if sum(given) != 1:
            raise TopologyError(f"C '{self.name}': give exactly one of stiffness=, compliance=, law=")
        if self.compliance is not None and not self.compliance > 0:
            raise TopologyError(f"C '{self.name}': compliance must be > 0, got {self.compliance!r}")
        self.args = _check_args(self.name, self.args)


@dataclass(eq=False, repr=False)
class Inertia(Node):
    """Stores momentum p (dp/dt = effort); flow = law(p, *args).

    Give exactly one of ``inertance`` (f = p / I; a mass in the mechanical domain) or ``law``.
    """

    inertance: float | None = None
    law: Law | None = None
    args: Sequence[str] = ()
    kind = "I"
    symbol = "I"

    def __post_init__(self):
        super().__post_init__()
        if (self.inertance is None) == (self.law is None):
            raise TopologyError(f"I '{self.name}': give exactly one of inertance= and law=")
        if self.inertance is not None and not self.inertance > 0:
            raise TopologyError(f"I '{self.name}': inertance must be > 0, got {self.inertance!r}")
        self.args = _check_args(self.name, self.args)


@dataclass(eq=False, repr=False)
class Resistor(Node):
    """Dissipates: effort and flow related by a static law.

    Give ``resistance`` (linear e = R f), or a ``resistance_law`` e = law(f, *args), or a
    ``conductance_law`` f = law(e, *args), or both laws (mutual inverses). When the assigned
    causality needs the form that was not given, the engine inverts the given one numerically
    (the law must be monotone increasing, as a passive resistor is) and says so in its report.
    """

    resistance: float | None = None
    resistance_law: Law | None = None
    conductance_law: Law | None = None
    args: Sequence[str] = ()
    kind = "R"
    symbol = "R"

    def __post_init__(self):
        super().__post_init__()
        if self.resistance is not None:
            if self.resistance_law is not None or self.conductance_law is not None:
                raise TopologyError(f"R '{self.name}': give resistance= or laws, not both")
            if not self.resistance > 0:
                raise TopologyError(f"R '{self.name}': resistance must be > 0, got {self.resistance!r}")
        elif self.resistance_law is None and self.conductance_law is None:
            raise TopologyError(f"R '{self.name}': give resistance=, resistance_law= or conductance_law=")
        self.args = _check_args(self.name, self.args)

    @property
    def preferred_sets_effort(self) -> bool:
        """True when the given form computes effort from flow (resistance causality)."""
        return self.resistance is not None or self.resistance_law is not None


@dataclass(eq=False, repr=False)
class Transformer(Node):
    """Power-conserving e1 = m e2, f2 = m f1 between its in-bond (1) and out-bond (2).

    ``modulus`` is a number, or a callable of ``args`` (a modulated transformer, e.g. a piston area
    that depends on deflection). ``domains`` optionally gives the domain of port 1 and port 2.
    """

    modulus: float | Law = 1.0
    args: Sequence[str] = ()
    domains: tuple[Domain | None, Domain | None] = (None, None)
    kind = "TF"
    symbol = "TF"

    def __post_init__(self):
        super().__post_init__()
        self.args = _check_args(self.name, self.args)
        if not callable(self.modulus) and self.args:
            raise TopologyError(f"TF '{self.name}': args= given but modulus is a constant")

    @property
    def modulated(self) -> bool:
        return callable(self.modulus)


@dataclass(eq=False, repr=False)
class Gyrator(Node):
    """Power-conserving e1 = r f2, e2 = r f1 between its in-bond (1) and out-bond (2)."""

    modulus: float | Law = 1.0
    args: Sequence[str] = ()
    domains: tuple[Domain | None, Domain | None] = (None, None)
    kind = "GY"
    symbol = "GY"

    def __post_init__(self):
        super().__post_init__()
        self.args = _check_args(self.name, self.args)

    @property
    def modulated(self) -> bool:
        return callable(self.modulus)


@dataclass(eq=False, repr=False)
class ZeroJunction(Node):
    """Effort distribution, flow sum-to-zero (the paper's effort-distribution connector pair)."""

    kind = "0"
    symbol = "0"


@dataclass(eq=False, repr=False)
class OneJunction(Node):
    """Flow distribution, effort sum-to-zero (the paper's flow-distribution connector pair)."""

    kind = "1"
    symbol = "1"


@dataclass(eq=False, repr=False)
class Port(Node):
    """An external connection point of a sub-network, replaced by the outer bond when nested."""

    kind = "port"
    symbol = "Port"


ONE_PORT_KINDS = frozenset({"Se", "Sf", "C", "I", "R", "port"})
TWO_PORT_KINDS = frozenset({"TF", "GY"})
JUNCTION_KINDS = frozenset({"0", "1"})
