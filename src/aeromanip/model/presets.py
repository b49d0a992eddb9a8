"""Preset vehicles, shipped as URDF files and loaded through the same path as a user's URDF."""

from importlib.resources import files

from aeromanip.model import GRAVITY, Model, load_urdf

_DATA = files("aeromanip.model") / "data"


def hexrotor_arm(gravity: float = GRAVITY) -> Model:
    """Hexrotor with the two-link arm of §5, forward kinematics (54)-(56); tip frame ``tip``.

    Parameters and their sources are documented in ``data/hexrotor_arm.urdf``.
    """
    from aeromanip.rotors import HEXROTOR_Y6, RotorLayout

    model = load_urdf(_DATA / "hexrotor_arm.urdf", gravity=gravity)
    model.rotors = RotorLayout.preset(**HEXROTOR_Y6)
    return model


def quadrotor_arm(gravity: float = GRAVITY) -> Model:
    """Quadrotor with a 3-joint arm (yaw, shoulder, elbow) below the base; tip frame ``tip``."""
    from aeromanip.rotors import RotorLayout

    model = load_urdf(_DATA / "quadrotor_arm.urdf", gravity=gravity)
    model.rotors = RotorLayout.preset("quad-x", arm_length=0.225, kt=1.0e-5, km=1.3e-7, min_speed=100.0, max_speed=1100.0, radius=0.12)
    return model


def hextilt_arm5(gravity: float = GRAVITY) -> Model:
    """A published aerial manipulator: the fixed-tilt hexarotor with a 5-joint arm of
    example-robot-data (LAAS-CNRS, BSD-2-Clause; ``data/hextilt_flying_arm_5.LICENSE.txt``), the
    URDF unedited; tool frame ``flying_arm_5__gripper``. The file gives no rotor frames."""
    return load_urdf(_DATA / "hextilt_flying_arm_5.urdf", base_link="hextilt__base_link", gravity=gravity)


PRESETS = {"hexrotor-arm": hexrotor_arm, "quadrotor-arm": quadrotor_arm, "hextilt-arm5": hextilt_arm5}
