"""Fill fluid properties."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Fluid", "GLYCOL_WATER_50"]


@dataclass(frozen=True)
class Fluid:
    """Density (kg/m^3) and kinematic viscosity (m^2/s) of the fill."""

    density: float
    kinematic_viscosity: float
    name: str = "fluid"

    def __post_init__(self):
        if not self.density > 0 or not self.kinematic_viscosity > 0:
            raise ValueError(f"fluid '{self.name}': density and kinematic viscosity must be > 0")


# 50/50 ethylene glycol-water near 20 C: rho ~1070 kg/m^3, mu ~3.7 mPa s (handbook values, typical
# of HDM fills; the paper measured its own fluid but does not print the numbers).
GLYCOL_WATER_50 = Fluid(density=1070.0, kinematic_viscosity=3.5e-6, name="glycol-water 50/50, 20 C")
