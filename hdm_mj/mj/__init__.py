"""MuJoCo co-simulation: the HDM as an actuator with internal fluid states, and scenes.

Knows mounts (``hdm_mj.mount``), nothing of rerun.
"""

from .scene import MountBinding, Scene, SceneError, SimulationDiverged, SimulationResult, load_scene

__all__ = ["Scene", "MountBinding", "SceneError", "SimulationDiverged", "SimulationResult", "load_scene"]
