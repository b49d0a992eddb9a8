"""aeromanip: trajectory control of multirotor aerial manipulators."""

from aeromanip.model import GRAVITY, Model, ModelError, load_urdf
from aeromanip.model import presets

__all__ = ["GRAVITY", "Model", "ModelError", "load_urdf", "presets"]
