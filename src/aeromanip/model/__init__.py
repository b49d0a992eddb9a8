"""Model description, URDF import and presets (paper §2, §5)."""

from pathlib import Path

from aeromanip.model.description import ModelError, describe_file
from aeromanip.model.model import GRAVITY, Model


def load_urdf(path, base_link: str | None = None, gravity: float = GRAVITY) -> Model:
    """Load a URDF file as a free-flying :class:`Model`; raise :class:`ModelError` on bad input."""
    return Model(describe_file(Path(path), base_link), gravity=gravity)


__all__ = ["GRAVITY", "Model", "ModelError", "load_urdf"]
