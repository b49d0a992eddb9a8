"""Preset vehicles, shipped as URDF files and loaded through the same path as a user's URDF."""

from importlib.resources import files

from aeromanip.model import GRAVITY, Model, load_urdf

_DATA = files("aeromanip.model") / "data"


def hexrotor_arm(gravity: float = GRAVITY) -> Model:
    """Hexrotor with the two-link arm of §5, forward kinematics (54)-(56); tip frame ``tip``.

    Parameters and their sources are documented in ``data/hexrotor_arm.urdf``.
    """
    return load_urdf(_DATA / "hexrotor_arm.urdf", gravity=gravity)


def quadrotor_arm(gravity: float = GRAVITY) -> Model:
    """Quadrotor with a 3-joint arm (yaw, shoulder, elbow) below the base; tip frame ``tip``."""
    return load_urdf(_DATA / "quadrotor_arm.urdf", gravity=gravity)


PRESETS = {"hexrotor-arm": hexrotor_arm, "quadrotor-arm": quadrotor_arm}
