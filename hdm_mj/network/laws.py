"""Constitutive laws written for scalars, usable on batches and inside compiled kernels.

A law with branches (regimes, tables, contact) is clearest and fastest written for one float with
``if``/``else`` and ``math``. :class:`ScalarLaw` wraps such a function so that the engine can use it
everywhere:

- single-state Python evaluation calls the plain function;
- batch evaluation (numpy arrays) maps it over the elements (``np.vectorize``: about 1 us per
  element, no compilation; for large batches use the compiled ``kernel_many``);
- the compiled kernels call the numba-compiled scalar function (a few ns, no allocation).

Laws written with numpy array operations (``np.abs``, arithmetic) need no wrapper.
"""

from __future__ import annotations

import inspect

import numpy as np

__all__ = ["ScalarLaw", "scalar_law"]


class ScalarLaw:
    """A scalar law usable on scalars, numpy arrays and in numba kernels (see the module docstring)."""

    def __init__(self, fn):
        self.fn = fn
        self.nargs = len(inspect.signature(fn).parameters)
        self._mapped = np.vectorize(fn, otypes=[float])
        self.__name__ = getattr(fn, "__name__", "law")
        self.__doc__ = fn.__doc__

    def __call__(self, *args):
        for a in args:
            if isinstance(a, np.ndarray) and a.ndim > 0:
                return self._mapped(*args)
        return self.fn(*args)

    def __repr__(self) -> str:
        return f"ScalarLaw({self.__name__})"


def scalar_law(fn) -> ScalarLaw:
    """Decorator form of :class:`ScalarLaw`."""
    return ScalarLaw(fn)
