"""Causality analysis in the SCAP order used by 20-sim.

1. fixed-causality elements (sources), propagating through junctions and two-ports;
2. preferred integral causality for storage elements (C, I), one at a time, propagating after each;
3. indifferent elements (R), one at a time, in the form their law is given in;
4. bonds still open (between junctions), arbitrarily.

Afterwards every storage element is checked; one forced into derivative causality is reported with
the causal path that forced it. Algebraic loops are found later, on the equation graph (see
``compile``), where they are exact rather than guessed from step 3.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from . import elements as el
from .errors import CausalConflictError, DerivativeCausalityError
from .graph import Bond, FlatGraph

__all__ = ["Causality", "assign_causality"]


@dataclass
class Causality:
    """The causal assignment of a flat graph.

    ``effort_setter[bond]`` is the node that computes the bond's effort; the other end computes its
    flow. (In a bond-graph drawing the causal stroke sits at the end that receives the effort.)
    """

    graph: FlatGraph
    effort_setter: dict[Bond, el.Node]
    resistor_form: dict[str, str] = field(default_factory=dict)
    inverted: dict[str, str] = field(default_factory=dict)
    log: list[str] = field(default_factory=list)

    def sets_effort(self, node: el.Node, bond: Bond) -> bool:
        return self.effort_setter[bond] is node

    def report(self) -> str:
        """A readable table of the assignment and of the decisions taken."""
        lines = [f"{'bond':<22} {'from -> to':<36} {'effort by':<18} flow by"]
        for b in self.graph.bonds:
            setter = self.effort_setter[b]
            other = b.other(setter)
            ends = f"{b.tail.name} -> {b.head.name}"
            lines.append(f"{b.name:<22} {ends:<36} {setter!r:<18} {other!r}")
        lines.append("")
        lines += [f"- {entry}" for entry in self.log]
        return "\n".join(lines)


class _Assigner:
    def __init__(self, graph: FlatGraph):
        self.graph = graph
        self.by_node = graph.bonds_of()
        self.setter: dict[Bond, el.Node] = {}
        self.reason: dict[Bond, tuple[el.Node, Bond | None]] = {}
        self.queue: list[el.Node] = []

    def assign(self, bond: Bond, setter: el.Node, by: el.Node, trigger: Bond | None) -> None:
        if bond in self.setter:
            if self.setter[bond] is not setter:
                first, _ = self.reason[bond]
                raise CausalConflictError(
                    f"causal conflict on {bond!r}: {by!r} requires its effort to be computed by "
                    f"{setter!r}, but {first!r} already made {self.setter[bond]!r} compute it. "
                    f"Two elements impose the same variable; remove one or insert an element between them.",
                    node=by.name,
                    bonds=[bond.name],
                )
            return
        self.setter[bond] = setter
        self.reason[bond] = (by, trigger)
        self.queue += [bond.tail, bond.head]

    def propagate(self) -> None:
        while self.queue:
            node = self.queue.pop()
            if node.kind == "0":
                self._junction(node, effort=True)
            elif node.kind == "1":
                self._junction(node, effort=False)
            elif node.kind == "TF":
                self._two_port(node, same=False)
            elif node.kind == "GY":
                self._two_port(node, same=True)

    def _junction(self, j: el.Node, *, effort: bool) -> None:
        # 0-junction: one bond brings the effort in (its other end sets it); 1-junction: one bond
        # brings the flow in, i.e. the junction computes that bond's effort.
        bonds = self.by_node[j]
        open_ = [b for b in bonds if b not in self.setter]
        if effort:
            strong = [b for b in bonds if b in self.setter and self.setter[b] is not j]
        else:
            strong = [b for b in bonds if b in self.setter and self.setter[b] is j]
        what = "effort" if effort else "flow"
        if len(strong) > 1:
            names = " and ".join(f"'{b.name}' (from {self.reason[b][0]!r})" for b in strong)
            raise CausalConflictError(
                f"causal conflict at {j!r}: bonds {names} both impose its {what}. "
                f"At a {'0' if effort else '1'}-junction exactly one bond may set the common {what}; "
                f"remove a source or insert a storage or resistor element.",
                node=j.name,
                bonds=[b.name for b in strong],
            )
        weak_setter = (lambda b: j) if effort else (lambda b: b.other(j))
        strong_setter = (lambda b: b.other(j)) if effort else (lambda b: j)
        if strong:
            for b in open_:
                self.assign(b, weak_setter(b), j, strong[0])
        elif len(open_) == 1:
            last = [b for b in bonds if b in self.setter]
            self.assign(open_[0], strong_setter(open_[0]), j, last[-1] if last else None)
        elif not open_:
            raise CausalConflictError(
                f"causal conflict at {j!r}: no bond imposes its {what} (bonds "
                f"{', '.join(b.name for b in bonds)} all take it from the junction).",
                node=j.name,
                bonds=[b.name for b in bonds],
            )

    def _two_port(self, n: el.Node, *, same: bool) -> None:
        b_in, b_out = [b for b in self.by_node[n] if b.head is n][0], [b for b in self.by_node[n] if b.tail is n][0]
        for known, unknown in ((b_in, b_out), (b_out, b_in)):
            if known in self.setter:
                by_n = self.setter[known] is n
                want = by_n if same else not by_n
                self.assign(unknown, n if want else unknown.other(n), n, known)

    def path_to(self, bond: Bond) -> list[el.Node]:
        nodes = []
        cur: Bond | None = bond
        seen = set()
        while cur is not None and cur not in seen:
            seen.add(cur)
            node, trig = self.reason[cur]
            nodes.append(node)
            cur = trig
        return nodes[::-1]


def assign_causality(graph: FlatGraph) -> Causality:
    """Assign causality to every bond of ``graph`` (see the module docstring for the order)."""
    a = _Assigner(graph)
    log: list[str] = []
    one_port = [n for n in graph.nodes if n.kind in ("Se", "Sf", "C", "I", "R")]
    bond_of = {n: a.by_node[n][0] for n in one_port}

    # 1. fixed causality
    for n in one_port:
        if n.kind == "Se":
            a.assign(bond_of[n], n, n, None)
        elif n.kind == "Sf":
            a.assign(bond_of[n], bond_of[n].other(n), n, None)
        a.propagate()
    # 2. storage, integral causality preferred
    for n in one_port:
        if n.kind in ("C", "I") and bond_of[n] not in a.setter:
            b = bond_of[n]
            a.assign(b, n if n.kind == "C" else b.other(n), n, None)
            a.propagate()
    # 3. resistors
    forms: dict[str, str] = {}
    inverted: dict[str, str] = {}
    chosen_r = []
    for n in one_port:
        if n.kind == "R" and bond_of[n] not in a.setter:
            b = bond_of[n]
            a.assign(b, n if n.preferred_sets_effort else b.other(n), n, None)
            chosen_r.append(n.name)
            a.propagate()
    if chosen_r:
        log.append(
            "resistors given their preferred form after the storage elements (step 3): "
            + ", ".join(chosen_r)
        )
    # 4. what is left is a chain of junctions and two-ports between already-fixed ends
    for b in graph.bonds:
        if b not in a.setter:
            a.assign(b, b.tail, b.tail, None)
            log.append(f"bond '{b.name}' had no causality after step 3; its effort was set arbitrarily by {b.tail!r}")
            a.propagate()

    # derivative-causality check
    derivative = []
    for n in one_port:
        if n.kind in ("C", "I"):
            b = bond_of[n]
            integral = (a.setter[b] is n) == (n.kind == "C")
            if not integral:
                derivative.append(n)
    if derivative:
        n = derivative[0]
        path = a.path_to(bond_of[n])
        if path[-1] is not n:
            path.append(n)
        origin = path[0]
        chain = " -> ".join(repr(p) for p in path)
        var = "effort" if n.kind == "C" else "flow"
        if origin.kind in ("Se", "Sf"):
            fix = (
                f"the source {origin!r} imposes the {var} of {n!r} directly; insert a compliance or "
                f"resistor between them, or remove the storage element (it adds no state)"
            )
        else:
            fix = (
                f"{origin!r} and {n!r} are dependent storage elements (rigidly coupled); merge them "
                f"into one element, or insert a compliance (for masses) or an inertia/resistor "
                f"(for springs) between them"
            )
        others = [m.name for m in derivative[1:]]
        more = f" Also in derivative causality: {', '.join(others)}." if others else ""
        raise DerivativeCausalityError(
            f"{n!r} is forced into derivative causality: its {var} is imposed along the causal path "
            f"{chain}. Fix: {fix}.{more}",
            element=n.name,
            path=[p.name for p in path],
        )

    for n in one_port:
        if n.kind == "R":
            sets_e = a.setter[bond_of[n]] is n
            form = "resistance" if sets_e else "conductance"
            forms[n.name] = form
            given = n.resistance is not None or (n.resistance_law if sets_e else n.conductance_law) is not None
            if not given:
                inverted[n.name] = form
                log.append(
                    f"R '{n.name}' needs its {form} form (computes {'effort' if sets_e else 'flow'}); "
                    f"only the {'conductance' if sets_e else 'resistance'} law was given, so it is inverted numerically"
                )
    return Causality(graph, dict(a.setter), forms, inverted, log)
