"""Reference trajectories as symbolic functions of time: minimum-snap through waypoints, or a
smooth spline through a sampled trajectory."""

from aeromanip.reference.minsnap import MinSnap
from aeromanip.reference.sampled import Sampled

__all__ = ["MinSnap", "Sampled"]
