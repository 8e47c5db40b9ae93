"""Tolerances and resolutions of the kinematics layer, named once.

Lengths in metres, angles in radians. Tests, the simulator and ``docs/kinematics.md`` refer
to these names; no other module repeats the numbers. Values the geometry layer already names
(the approach sweep, the pre-grasp clearance) are taken from :mod:`iras.geometry.tolerances`.
"""

from iras.geometry.tolerances import APPROACH_SWEEP, FINGER_PREGRASP_CLEARANCE
from iras.geometry.tolerances import CONTACT_SHRINK as GEOMETRY_CONTACT_SHRINK

#: A closed-form IK argument (cosine of the elbow angle) may exceed 1 by this much through
#: rounding and still count as reached (the pose is then on the workspace boundary).
IK_REACH_EPS = 1e-12

#: Below this sin(theta5) the wrist is treated as exactly singular: joint 4 is taken from the
#: reference configuration and joint 6 absorbs the rest of the rotation about the forearm.
WRIST_SINGULAR_EPS = 1e-12

#: A wrapped joint angle this far outside a limit is clipped onto it rather than dropped.
JOINT_LIMIT_EPS = 1e-9

#: Forward-kinematics round trip the IK must meet (position, m; rotation angle, rad).
IK_ROUNDTRIP_POS_TOL = 1e-9
IK_ROUNDTRIP_ROT_TOL = 1e-9

#: Iterative IK (Pinocchio, damped least squares): stop when the 6-D error is below this.
ITERATIVE_IK_TOL = 1e-12
ITERATIVE_IK_MAX_ITER = 200
ITERATIVE_IK_DAMPING = 1e-10

#: Joint-space path checks: the largest change of any joint between two configurations that
#: are checked for collision (rad). At the PUMA 762's 1.39 m flange reach 0.01 rad moves the
#: flange at most 14 mm, less than the smallest gripper finger dimension (12 mm) plus margin.
PATH_JOINT_RESOLUTION = 0.01

#: Straight-line Cartesian moves (approach, retreat): the largest translation (m) and rotation
#: (rad) of the TCP between two poses that are solved by IK and checked for collision.
CARTESIAN_STEP = 0.005
CARTESIAN_ROT_STEP = 0.02

#: Along a Cartesian line, consecutive IK solutions of one configuration family may differ by
#: at most this much in any joint (rad); a larger jump means the line crosses a singularity or
#: a limit and the move is refused.
CARTESIAN_MAX_JOINT_STEP = 0.15
#: A step of a Cartesian line whose joints move more than that is followed through this many
#: finer poses; it is a jump (refused) only if one of them still moves a joint that much
#: (a joint turning fast near a singularity is followed; a wrist flip is not).
LINE_REFINE_STEPS = 4

#: Default approach distance (m): the approach pose is the grasp pose moved back along the
#: gripper's approach axis (-z of the TCP frame) by this much (geometry's sweep length).
APPROACH_DISTANCE = APPROACH_SWEEP

#: The gripper approaches a part opened this much wider than the grasp width (m): a clearance
#: on each finger, as geometry checks its grasps; capped at the gripper's maximum opening.
GRASP_CLEARANCE = 2.0 * FINGER_PREGRASP_CLEARANCE

#: Obstacle boxes (table, fixture boxes, pedestal) are shrunk by this much on every side, so
#: that a gripper resting exactly on a surface (fingertips on the table top) counts as touching,
#: not colliding, whatever the rounding (geometry's contact shrink).
CONTACT_SHRINK = GEOMETRY_CONTACT_SHRINK

#: Joint-space transfers that collide when interpolated directly go through "lifted" via
#: configurations with the TCP raised vertically to this world height (m): above the clamp's
#: approach point (0.30 m) and well clear of parts on the table.
LIFT_Z = 0.35
