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
    URDF unedited; tool frame ``flying_arm_5__gripper``. The file gives no rotor frames: the
    rotors are eagle-mpc's published hextilt platform (:func:`hextilt_rotors`)."""
    model = load_urdf(_DATA / "hextilt_flying_arm_5.urdf", base_link="hextilt__base_link", gravity=gravity)
    model.rotors = hextilt_rotors()
    return model


def hextilt_rotors():
    """The hextilt's six tilted rotors as eagle-mpc publishes them (``data/hextilt_rotors.toml``,
    IRI CSIC-UPC, BSD-3-Clause): positions (m) and thrust axes (the rotor frames' z) in the base
    frame, thrust and drag constants, speed limits 100-1100 rad/s. eagle-mpc's drag torque is
    ``spin_direction * cm/cf`` per newton along the axis, ours ``-spin * km/kt``: spin = -spin_direction."""
    import tomllib

    import numpy as np

    from aeromanip.lie import rot_from_quat
    from aeromanip.rotors import Rotor, RotorLayout

    data = tomllib.loads((_DATA / "hextilt_rotors.toml").read_text())
    rotors = []
    for r in data["rotors"]:
        x, y, z, w = r["orientation"]
        q = np.array([w, x, y, z]) / np.linalg.norm([w, x, y, z])
        axis = np.array(rot_from_quat(q))[:, 2]
        rotors.append(Rotor(np.array(r["translation"]), axis, -int(r["spin_direction"]), data["cf"], data["cm"],
                            data["min_speed"], data["max_speed"]))
    return RotorLayout(tuple(rotors), "hextilt")


PRESETS = {"hexrotor-arm": hexrotor_arm, "quadrotor-arm": quadrotor_arm, "hextilt-arm5": hextilt_arm5}
