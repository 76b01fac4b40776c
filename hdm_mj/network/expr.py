"""The expression structure the element kinds emit and the code generator renders.

Every equation of a compiled network is ``variable = expression`` over a handful of node types:
variables, numbers, parameters (the numbers a network is given, read from its parameter vector:
see :mod:`~hdm_mj.network.parameters`), module-level names (laws), calls, sums, products,
quotients and negation. Rendering is one function with two namings: identifiers for the generated source,
readable variable names for :meth:`~hdm_mj.network.compile.CompiledNetwork.equations`. Parentheses
follow from precedence, so the evaluation order is exactly the structure's and nothing is patched
up afterwards.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterator
from dataclasses import dataclass

__all__ = ["Expr", "Var", "Num", "Param", "Name", "Call", "Sum", "Product", "Quotient", "Neg", "scaled", "signed_sum",
           "render", "variables", "parameters", "substitute"]

# binding strength, loosest first, as Python parses them
_SUM, _PRODUCT, _UNARY, _ATOM = 1, 2, 3, 4


class Expr:
    """Base of the expression nodes (immutable, hashable)."""


@dataclass(frozen=True)
class Var(Expr):
    """A network variable; ``key`` identifies it (see ``equations.VarKey``)."""

    key: Hashable


@dataclass(frozen=True)
class Num(Expr):
    value: float


@dataclass(frozen=True)
class Param(Expr):
    """A parameter of the network (an element's number, a law's constant); ``key`` identifies it in
    the :class:`~hdm_mj.network.parameters.ParameterTable`, which holds its value."""

    key: Hashable


@dataclass(frozen=True)
class Name(Expr):
    """A module-level name of the generated source: a law function (or a constant table of the
    literal form)."""

    key: Hashable


@dataclass(frozen=True)
class Call(Expr):
    """``function(*args)``; ``shown`` args are those printed in readable equations (not the constants)."""

    function: Name
    args: tuple[Expr, ...]
    shown: int


@dataclass(frozen=True)
class Sum(Expr):
    """``s0 t0 + s1 t1 + ...`` evaluated left to right; each sign is +1 or -1."""

    terms: tuple[tuple[int, Expr], ...]


@dataclass(frozen=True)
class Product(Expr):
    left: Expr
    right: Expr


@dataclass(frozen=True)
class Quotient(Expr):
    left: Expr
    right: Expr


@dataclass(frozen=True)
class Neg(Expr):
    operand: Expr


def scaled(factor: float, e: Expr) -> Expr:
    """``factor * e``, with the exact identities 1 * e = e and -1 * e = -e applied."""
    if factor == 1.0:
        return e
    if factor == -1.0:
        return Neg(e)
    return Product(Num(factor), e)


def signed_sum(terms: list[tuple[int, Expr]]) -> Expr:
    """A sum of signed terms; a single positive term is the term itself, no terms is 0."""
    if not terms:
        return Num(0.0)
    if len(terms) == 1:
        sign, e = terms[0]
        return e if sign > 0 else Neg(e)
    return Sum(tuple(terms))


def variables(e: Expr) -> Iterator[Hashable]:
    """Keys of the variables ``e`` reads, in order of appearance (with repeats)."""
    return _keys(e, Var)


def parameters(e: Expr) -> Iterator[Hashable]:
    """Keys of the parameters ``e`` reads, in order of appearance (with repeats)."""
    return _keys(e, Param)


def _keys(e: Expr, leaf: type) -> Iterator[Hashable]:
    if isinstance(e, leaf):
        yield e.key
    elif isinstance(e, Call):
        for a in e.args:
            yield from _keys(a, leaf)
    elif isinstance(e, Sum):
        for _, t in e.terms:
            yield from _keys(t, leaf)
    elif isinstance(e, (Product, Quotient)):
        yield from _keys(e.left, leaf)
        yield from _keys(e.right, leaf)
    elif isinstance(e, Neg):
        yield from _keys(e.operand, leaf)


def substitute(e: Expr, value: Callable[[Hashable], Expr]) -> Expr:
    """``e`` with every variable replaced by ``value(key)`` (another variable, or a number)."""
    if isinstance(e, Var):
        return value(e.key)
    if isinstance(e, Call):
        return Call(e.function, tuple(substitute(a, value) for a in e.args), e.shown)
    if isinstance(e, Sum):
        return Sum(tuple((s, substitute(t, value)) for s, t in e.terms))
    if isinstance(e, (Product, Quotient)):
        return type(e)(substitute(e.left, value), substitute(e.right, value))
    if isinstance(e, Neg):
        return Neg(substitute(e.operand, value))
    return e


def render(e: Expr, var: Callable[[Hashable], str], name: Callable[[Hashable], str], *,
           param: Callable[[Hashable], str] | None = None, readable: bool = False,
           reciprocal: Callable[[Hashable], str | None] | None = None) -> str:
    """Python source of ``e``; ``var``, ``name`` and ``param`` spell variables, module-level names
    and parameters (a parameter spelt as a negative literal binds as a unary minus; without
    ``param`` an expression holding one is refused).

    With ``readable`` a call shows only its ``shown`` arguments (constants are left out).

    With ``reciprocal`` a division by a constant is rendered as a product with its reciprocal:
    ``reciprocal(key)`` spells a parameter's (None: keep the division), a nonzero number's is its
    literal. A product costs a fraction of a division (the rig's engine ran the default mount 1.22x
    faster with its kernel's 24 divisions so written); the result may differ from the division's in the last bit,
    and both forms of a network (literal, vector) give the same bits.
    """
    return _render(e, (var, name, param, reciprocal), readable)[0]


def _render(e, spell, readable) -> tuple[str, int]:
    var, name, param, reciprocal = spell
    if isinstance(e, Var):
        return var(e.key), _ATOM
    if isinstance(e, Param):
        if param is None:
            raise TypeError(f"render: {e!r} needs a spelling for parameters (param=)")
        text = param(e.key)
        return text, (_UNARY if text.startswith("-") else _ATOM)
    if isinstance(e, Num):
        text = repr(float(e.value))
        return text, (_UNARY if text.startswith("-") else _ATOM)
    if isinstance(e, Name):
        return name(e.key), _ATOM
    if isinstance(e, Call):
        args = e.args[: e.shown] if readable else e.args
        return f"{name(e.function.key)}({', '.join(_render(a, spell, readable)[0] for a in args)})", _ATOM
    if isinstance(e, Neg):
        return "-" + _operand(e.operand, _ATOM, spell, readable), _UNARY
    if isinstance(e, Sum):
        first_sign, first = e.terms[0]
        text = _operand(first, _SUM, spell, readable) if first_sign > 0 else \
            "-" + _operand(first, _ATOM, spell, readable)
        for sign, t in e.terms[1:]:
            # the right operand of + and - binds tighter than a sum: a - (b + c) keeps its parentheses
            text += (" + " if sign > 0 else " - ") + _operand(t, _PRODUCT, spell, readable)
        return text, _SUM
    if isinstance(e, Quotient) and reciprocal is not None:
        inverse = None
        if isinstance(e.right, Param):
            inverse = reciprocal(e.right.key)
        elif isinstance(e.right, Num) and float(e.right.value) != 0.0:
            inverse = repr(1.0 / float(e.right.value))
        if inverse is not None:
            return _operand(e.left, _PRODUCT, spell, readable) + " * " + inverse, _PRODUCT
    if isinstance(e, (Product, Quotient)):
        op = " * " if isinstance(e, Product) else " / "
        left = _operand(e.left, _PRODUCT, spell, readable)
        return left + op + _operand(e.right, _UNARY, spell, readable), _PRODUCT
    raise TypeError(f"not an expression: {e!r}")


def _operand(e, at_least, spell, readable) -> str:
    text, strength = _render(e, spell, readable)
    return text if strength >= at_least else f"({text})"
