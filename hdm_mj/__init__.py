"""hdm-mj: hydraulically damped rubber engine mounts, from effort-flow graphs to MuJoCo scenes."""

__version__ = "0.1.0"
