"""Reference trajectories as symbolic functions of time."""

from aeromanip.reference.minsnap import MinSnap

__all__ = ["MinSnap"]
