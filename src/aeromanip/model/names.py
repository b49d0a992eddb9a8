"""Names of the per-joint quantities (record columns, estimates) that no other name can take.

A joint's quantity is named ``<quantity>_<joint>`` (``r_elbow``, ``tau_elbow``), unless another
name could be the same: a joint named like a base axis (``x``, ``y``, ``z``: ``tau_x`` is the base
torque's x component, ``dtau_x`` its estimate) or two joints whose names differ by a quantity's
prefix (``e`` and ``ref_e``: ``r_ref_e`` would be both the reference of ``e`` and the angle of
``ref_e``). Every quantity of such a joint is named ``<quantity>[<joint>]`` (``tau[x]``,
``r_ref[e]``, ``r[ref_e]``).
"""

from __future__ import annotations

#: the quantities named per joint: angle, its reference, rate, torque, torque estimate
JOINT_QUANTITIES = ("r", "r_ref", "rdot", "tau", "dtau")
#: the base's components named like joints' quantities (``tau_x``, ``dtau_x``)
BASE_AXES = ("x", "y", "z")


def joint_suffixes(joint_names) -> dict[str, str]:
    """Each joint's suffix, appended to a quantity's name (:data:`JOINT_QUANTITIES`): ``_<joint>``,
    or ``[<joint>]`` for a joint whose ``_<joint>`` names another quantity too (see the module)."""
    owners: dict[str, set[str]] = {}
    for j in joint_names:
        for q in JOINT_QUANTITIES:
            owners.setdefault(f"{q}_{j}", set()).add(j)
    clash = {j for j in joint_names if j in BASE_AXES} | {j for js in owners.values() if len(js) > 1 for j in js}
    return {j: f"[{j}]" if j in clash else f"_{j}" for j in joint_names}


def joint_name(quantity: str, joint: str, joint_names) -> str:
    """The name of ``quantity`` (one of :data:`JOINT_QUANTITIES`) of ``joint`` among ``joint_names``."""
    return quantity + joint_suffixes(joint_names)[joint]
