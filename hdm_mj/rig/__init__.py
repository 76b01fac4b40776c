"""The virtual test rig: static, dynamic and frequency-response analyses of a stand-alone mount."""

from .harmonic import DynamicTestResult, SweepResult, dynamic_test, sweep
from .static import StaticTestResult, static_test

__all__ = ["static_test", "StaticTestResult", "dynamic_test", "DynamicTestResult", "sweep", "SweepResult"]
