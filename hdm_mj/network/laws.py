"""Constitutive laws written for scalars, usable on batches and inside compiled kernels.

A law with branches (regimes, tables, contact) is clearest and fastest written for one float with
``if``/``else`` and ``math``. :class:`ScalarLaw` wraps such a function so that the engine can use it
everywhere:

- single-state Python evaluation calls the plain function;
- batch evaluation (numpy arrays) calls a numba ufunc made from it on first use;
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
        self._ufunc = None
        self.__name__ = getattr(fn, "__name__", "law")
        self.__doc__ = fn.__doc__

    @property
    def ufunc(self):
        if self._ufunc is None:
            import numba

            sig = "float64(" + ", ".join(["float64"] * self.nargs) + ")"
            self._ufunc = numba.vectorize([sig], nopython=True)(self.fn)
        return self._ufunc

    def __call__(self, *args):
        for a in args:
            if isinstance(a, np.ndarray) and a.ndim > 0:
                return self.ufunc(*args)
        return self.fn(*args)

    def __repr__(self) -> str:
        return f"ScalarLaw({self.__name__})"


def scalar_law(fn) -> ScalarLaw:
    """Decorator form of :class:`ScalarLaw`."""
    return ScalarLaw(fn)
