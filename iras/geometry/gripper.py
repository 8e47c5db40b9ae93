"""The parallel-jaw gripper: its parameters and collision primitives in the TCP frame.

TCP (gripper) frame convention, from ``iras/data/cell.json``: z is the approach direction
(palm towards fingertips), y the closing direction of the jaws, x = y × z. The fingers sit at
y = ±(opening/2 + finger_thickness/2); their inner faces (the jaw pads) at y = ±opening/2.
The cell file gives the force/torque sensor, palm and finger extents along the flange z axis;
:func:`gripper_collision_boxes` turns them into boxes in the TCP frame (the sensor cylinder as
its circumscribing square box, which is conservative).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from iras.errors import InvalidValue
from iras.geometry.transforms import invert, make_transform
from iras.types import Mat4, Vec3


@dataclass(frozen=True)
class GripperModel:
    """Parallel-jaw gripper dimensions (metres; extents along the flange z axis).

    Attributes:
        name: gripper name.
        max_opening: largest distance between the jaw pads (m).
        T_flange_tcp: TCP frame in the robot flange frame.
        ft_radius, ft_z: force/torque sensor cylinder radius and ``(z_min, z_max)``.
        palm_size, palm_z_min: palm box size (x, y, z) and its lowest flange z.
        finger_size, finger_z_min: one finger's box size (x, y = thickness, z = length) and
            its lowest flange z.
    """

    name: str
    max_opening: float
    T_flange_tcp: Mat4
    ft_radius: float
    ft_z: tuple[float, float]
    palm_size: Vec3
    palm_z_min: float
    finger_size: Vec3
    finger_z_min: float

    @property
    def finger_thickness(self) -> float:
        """Finger thickness along the closing axis (m)."""
        return float(self.finger_size[1])

    @property
    def pad_x(self) -> tuple[float, float]:
        """Extent of a jaw pad along TCP x (m)."""
        h = float(self.finger_size[0]) / 2.0
        return (-h, h)

    @property
    def pad_z(self) -> tuple[float, float]:
        """Extent of a jaw pad along the TCP z (approach) axis (m)."""
        z0 = self.finger_z_min - float(self.T_flange_tcp[2, 3])
        return (z0, z0 + float(self.finger_size[2]))


def named_gripper_boxes(gripper: GripperModel, opening: float) -> list[tuple[str, Vec3, Mat4]]:
    """The gripper as boxes ``(name, size (3,), T_tcp_box)`` with the jaws at ``opening`` (m).

    Names: ``ft_sensor``, ``palm``, ``finger_pos`` (at +y), ``finger_neg`` (at -y).

    Raises:
        InvalidValue: ``opening`` is NaN, negative, or above the gripper's maximum opening.
    """
    if not np.isfinite(opening) or opening < 0 or opening > gripper.max_opening + 1e-12:
        raise InvalidValue("gripper opening", opening, f"must be in [0, {gripper.max_opening}] m")
    T_tcp_flange = invert(gripper.T_flange_tcp)
    r = gripper.ft_radius
    z0, z1 = gripper.ft_z
    boxes_flange = [
        ("ft_sensor", np.array([2 * r, 2 * r, z1 - z0]), np.array([0.0, 0.0, (z0 + z1) / 2])),
        (
            "palm",
            gripper.palm_size,
            np.array([0.0, 0.0, gripper.palm_z_min + gripper.palm_size[2] / 2]),
        ),
    ]
    fy = opening / 2.0 + gripper.finger_thickness / 2.0
    fz = gripper.finger_z_min + gripper.finger_size[2] / 2.0
    boxes_flange.append(("finger_pos", gripper.finger_size, np.array([0.0, fy, fz])))
    boxes_flange.append(("finger_neg", gripper.finger_size, np.array([0.0, -fy, fz])))
    return [
        (name, np.asarray(size, dtype=float), T_tcp_flange @ make_transform(None, c))
        for name, size, c in boxes_flange
    ]


def gripper_collision_boxes(
    opening: float, gripper: GripperModel | None = None
) -> list[tuple[Vec3, Mat4]]:
    """The gripper's collision boxes ``(size (3,), T_tcp_box (4, 4))`` at ``opening`` (m).

    Args:
        opening: distance between the jaw pads (m), 0 … ``max_opening``.
        gripper: the gripper; the cell's (:func:`iras.geometry.cell.load_cell`) if None.

    Order: force/torque sensor, palm, finger at +y, finger at -y.
    """
    if gripper is None:
        from iras.geometry.cell import load_cell

        gripper = load_cell().gripper
    return [(size, T) for _, size, T in named_gripper_boxes(gripper, opening)]
