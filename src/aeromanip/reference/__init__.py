"""Reference trajectories as symbolic functions of time: minimum-snap through waypoints, a
smooth spline through a sampled trajectory, or a held value."""

from aeromanip.reference.hold import Hold
from aeromanip.reference.minsnap import MinSnap
from aeromanip.reference.sampled import Sampled

__all__ = ["Hold", "MinSnap", "Sampled"]
