"""HDM physics: laws, parameter files and the Fig. 3(c) network builder (knows nothing of MuJoCo)."""

from .model import OUTPUTS, Equilibrium, MountModel, build_mount_network
from .params import IdentifiedMount, LumpedMount, MountParams, bundled_mounts, load_mount
from ..units import ParameterError

__all__ = ["MountModel", "Equilibrium", "build_mount_network", "OUTPUTS", "IdentifiedMount", "LumpedMount",
           "MountParams", "bundled_mounts", "load_mount", "ParameterError", "load_model"]


def load_model(spec) -> MountModel:
    """A :class:`MountModel` from a bundled name or a TOML path."""
    return MountModel(load_mount(spec))
