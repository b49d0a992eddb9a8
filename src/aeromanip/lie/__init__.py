"""Lie-group tools on SO(3): hat/vee, retractions, their C-maps and differentials (paper §4.2)."""

from aeromanip.lie.so3 import (
    RETRACTIONS,
    Retraction,
    hat,
    quat_from_rot,
    rot_from_quat,
    vee,
)

__all__ = ["RETRACTIONS", "Retraction", "hat", "quat_from_rot", "rot_from_quat", "vee"]
