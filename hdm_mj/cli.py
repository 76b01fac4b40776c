"""The ``hdm-mj`` command line."""

from __future__ import annotations

import argparse
import sys

__all__ = ["main"]


def _cmd_graph(args) -> int:
    from .examples import EXAMPLES

    if args.model not in EXAMPLES:
        print(f"hdm-mj graph: unknown model '{args.model}' (known: {', '.join(sorted(EXAMPLES))})", file=sys.stderr)
        return 2
    build, outputs = EXAMPLES[args.model]
    model = build().compile(outputs=list(outputs))
    print(model.describe())
    if args.source:
        print("\ngenerated source:\n" + model.source)
    return 0


def _cmd_demo(args) -> int:
    import numpy as np

    from .examples import oscillator

    model = oscillator().compile(outputs=["K.q"])
    print(model.describe())
    lin = model.linearize(np.zeros(model.n_states), np.zeros(len(model.inputs)))
    f = np.array([1.0, 5.0, 10.0, 20.0, 50.0])
    H = lin.frequency_response(2 * np.pi * f, input="F", output="K.q")
    print("\nreceptance x/F of the oscillator from its graph:")
    for fi, h in zip(f, H):
        print(f"  {fi:6.1f} Hz   |x/F| = {abs(h) * 1e3:.5f} mm/N   phase {np.degrees(np.angle(h)):7.2f} deg")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="hdm-mj", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    g = sub.add_parser("graph", help="print a model's causal assignment, states and equations")
    g.add_argument("model", nargs="?", default="oscillator", help="model name (default: oscillator)")
    g.add_argument("--source", action="store_true", help="also print the generated Python source")
    g.set_defaults(func=_cmd_graph)
    d = sub.add_parser("demo", help="run the main job on the bundled defaults")
    d.add_argument("--out", default="hdm-mj-out", help="output folder (default: hdm-mj-out)")
    d.set_defaults(func=_cmd_demo)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
