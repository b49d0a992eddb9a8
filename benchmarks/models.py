"""Benchmark models: the hexrotor base with an n-joint serial arm, as URDF text."""

from __future__ import annotations


def chain_urdf(n: int) -> str:
    """Hexrotor base (as the preset) with n revolute links of 0.15 m and 0.1 kg, axes alternating
    y, x, and a tip frame; a generic URDF for benchmarks and scaling."""
    link_i = 0.1 * (3 * 0.01**2 + 0.15**2) / 12
    parts = [
        '<?xml version="1.0"?>',
        f'<robot name="chain{n}">',
        '<link name="base"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.5"/>'
        '<inertia ixx="0.0347" ixy="0" ixz="0" iyy="0.0459" iyz="0" izz="0.0760"/></inertial></link>',
    ]
    parent = "base"
    for i in range(1, n + 1):
        axis = "0 1 0" if i % 2 else "1 0 0"
        parts.append(
            f'<link name="link{i}"><inertial><origin xyz="0 0 -0.075" rpy="0 0 0"/><mass value="0.1"/>'
            f'<inertia ixx="{link_i:.6g}" ixy="0" ixz="0" iyy="{link_i:.6g}" iyz="0" izz="5e-06"/></inertial></link>'
        )
        z = 0.0 if i == 1 else -0.15
        parts.append(
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="link{i}"/>'
            f'<origin xyz="0 0 {z}" rpy="0 0 0"/><axis xyz="{axis}"/>'
            '<limit lower="-3.14" upper="3.14" effort="10" velocity="10"/></joint>'
        )
        parent = f"link{i}"
    parts.append('<link name="tip"/>')
    parts.append(
        f'<joint name="tip_joint" type="fixed"><parent link="{parent}"/><child link="tip"/>'
        '<origin xyz="0 0 -0.15" rpy="0 0 0"/></joint>'
    )
    parts.append("</robot>")
    return "\n".join(parts)
